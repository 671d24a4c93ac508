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


def test_pm_one_format_for_mean_and_std_and_no_std_for_one_run():
    from cbfkit.tables import pm

    assert pm(14.55, 0.388) == "14.55 ± 0.39" and pm(2.82, 2.0) == "2.82 ± 2.00"
    assert pm(15.45) == pm(15.45, 0.0) == "15.45" and pm(float("nan")) == pm(None) == "undef."


def test_paper_a_tables_one_format_per_column_and_no_std_over_one_run():
    """Chapter 9's Tables 1-2 (issue 11): '% ours' mixed -6.19 / -8.2 / -3.06e+03, and the
    AMPC caption read 'std over 1 runs'."""
    import re

    from cbfkit.papers.amertet2025 import experiments as exp

    rows = []
    for method, runs, std in (("CBF-QP", 1, 0.0), ("RRT", 10, 0.388), ("AMPC", 1, 0.0)):
        for sig in exp.SIGNALS:
            rows.append({"scene": "S1", "method": method, "signal": sig, "runs": runs,
                         "settling_s": 15.45 if method == "CBF-QP" else 0.55,
                         "settling_s_std": std, "rise_s": 12.4, "rise_s_std": std,
                         "error": 0.00264 if method == "CBF-QP" else 1e-9, "error_std": 0.0})
    for base in ("RRT", "AMPC"):
        t = exp.paper_table(rows, "S1", base)
        heads = [c.title for c in t.columns]
        cols = {h: [r[j] for r in t.cells()] for j, h in enumerate(heads)}
        nums = [x for x in cols["% ours"] if x not in ("~0", "n/a")]
        assert nums and all(re.fullmatch(r"-?\d+\.\d", x) for x in nums), nums
        for h in ("CBF-QP ours", f"{base} ours"):
            assert all(re.fullmatch(r"(-?\d+\.\d{3}( ± \d+\.\d{3})?|< 0\.001)", x) for x in cols[h]), cols[h]
        assert "over 1 " not in t.caption
    assert "n = 1, no std" in exp.paper_table(rows, "S1", "AMPC").caption
    assert "14.550 ± 0.388" not in exp.paper_table(rows, "S1", "RRT").text()  # RRT mean is 0.55
    assert "0.550 ± 0.388" in exp.paper_table(rows, "S1", "RRT").text()
