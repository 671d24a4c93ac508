"""cbfkit.tables: the one table helper (book: captioned MyST table; text: nbval and the CLI)."""
import dataclasses

import numpy as np
import pytest

from cbfkit.errors import CbfkitError
from cbfkit.tables import Column, cell, fields_table, mark, table, text

ROWS = [{"item": "cost", "ours": 1104570.0, "paper": 1104570.0, "match": True},
        {"item": "time", "ours": 0.1234567, "paper": 0.12, "match": np.bool_(False)}]


def test_one_number_format_per_column_and_match_marks():
    t = table(ROWS, [Column("item"), Column("ours", fmt=".0f"), Column("paper", fmt=".0f"),
                     Column("match", "ok")])
    assert t.cells() == [["cost", "1104570", "1104570", "✓"], ["time", "0", "0", "✗"]]
    assert mark(None) == "–" and cell(None) == "-" and cell(float("nan")) == "nan"
    assert cell(None, lambda v: f"{v:.2f}") == "-" and cell(None, ".3f") == "-"   # missing: a dash


def test_markdown_is_a_captioned_labelled_myst_table_with_alignment():
    md = table(ROWS, caption="Paper B Table I: ours | paper", name="tab-x").markdown()
    lines = md.splitlines()
    assert lines[0] == "```{table} Paper B Table I: ours \\| paper" and lines[1] == ":name: tab-x"
    assert "|:--|--:|--:|:-:|" in lines and lines[-1] == "```"
    assert "| time | 0.123457 | 0.12 | ✗ |" in lines


def test_text_is_what_the_cli_printed_and_repr_is_text():
    t = table(ROWS)
    assert repr(t) == text(ROWS)
    assert text(ROWS).splitlines()[0].split() == ["item", "ours", "paper", "match"]
    assert text([]) == "(no rows)"
    assert text([{"a": {"k": 0.5}}]).splitlines()[1] == "{k=0.5}"


@pytest.mark.parametrize("kw, msg", [({"columns": ["nope"]}, "occur in no row"),
                                     ({"name": "tab-y"}, "needs a caption")])
def test_bad_input_is_named(kw, msg):
    with pytest.raises(CbfkitError, match=msg):
        table(ROWS, **kw)
    with pytest.raises(CbfkitError, match="align"):
        Column("a", align="middle")


def test_fields_table_puts_dataclass_fields_side_by_side():
    from cbfkit.papers.lian2024.scenario import CASE1, CASE2

    t = fields_table({"case I": CASE1, "case II": CASE2}, caption="Scenarios", name="tab-x")
    lines = t.text().splitlines()
    assert lines[0] == "Scenarios" and lines[1].split() == ["field", "case", "I", "case", "II"]
    moving = next(ln for ln in lines if ln.startswith("moving"))
    assert moving.split()[1] == "-" and "MovingDisk(" in moving  # None in case I, a disk in II
    assert len(lines) == 2 + len(dataclasses.fields(CASE1))
    assert max(map(len, lines)) < len(repr(CASE2))  # narrower than the one-line repr
    assert ":name: tab-x" in t.markdown()
    with pytest.raises(CbfkitError, match="'b' must be a dataclass instance, got dict"):
        fields_table({"a": CASE1, "b": {}}, caption="x")
    with pytest.raises(CbfkitError, match="at least one object"):
        fields_table({}, caption="x")
