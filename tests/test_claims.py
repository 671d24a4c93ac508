"""The claims ledger (cbfkit/papers/claims.yaml): validity, evidence, chapter boxes, book page, CLI."""
from __future__ import annotations

import copy
import dataclasses
import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from cbfkit.papers import claims as C
from cbfkit.cli import main
from cbfkit.errors import CbfkitError

ROOT = Path(__file__).resolve().parents[1]
RAW = yaml.safe_load((ROOT / "cbfkit" / "papers" / "claims.yaml").read_text(encoding="utf-8"))["claims"]


@pytest.fixture(scope="module")
def ledger():
    return C.load()


def test_ledger_covers_both_papers_with_known_verdicts(ledger):
    assert 30 <= len(ledger) <= 60
    assert {c.paper for c in ledger} == {"A", "B"}
    assert all(c.verdict in C.VERDICTS for c in ledger)
    assert len({c.id for c in ledger}) == len(ledger)
    # the claims the issue names explicitly
    text = " ".join(f"{c.where} {c.claim}" for c in ledger).lower()
    for phrase in ("abstract", "rrt", "adaptive mpc", "93 %", "75-99 %", "disturbances", "scalab",
                   "real-time", "globally asymptotically stable", "hji", "kkt", "eqs. 4-7",
                   "horizon n", "gamma", "both cases", "easier", "future work"):
        assert phrase in text, phrase


def _mutate(k: int, **change):
    raw = copy.deepcopy(RAW)
    for key, value in change.items():
        if value is None:
            raw[k].pop(key)
        else:
            raw[k][key] = value
    return raw


@pytest.mark.parametrize("change, message", [
    ({"verdict": None}, "missing 'verdict'"),
    ({"verdict": "partly true"}, "unknown verdict"),
    ({"evidence": None}, "missing 'evidence'"),
    ({"evidence": {"chapter": "notebooks/09_baselines"}}, "needs a check label or a test"),
    ({"evidence": {"check": "check-ch09-ranking"}}, "needs a chapter"),
    ({"evidence": {"chapter": "notebooks/09_baselines", "test": "test_x"}}, "test must be"),
    ({"paper": "B"}, "paper must be"),
    ({"numbers": ["12345.6"]}, "does not occur in the reason"),
    ({"numbers": []}, "needs the number that decides it"),
    ({"reason": ""}, "missing 'reason'"),
])
def test_validate_rejects_defective_entries(change, message):
    k = next(i for i, e in enumerate(RAW) if e["verdict"] == "refuted")
    with pytest.raises(CbfkitError, match=message):
        C.validate(_mutate(k, **change))


def test_validate_rejects_duplicate_ids():
    raw = copy.deepcopy(RAW)
    raw[1]["id"] = raw[0]["id"]
    with pytest.raises(CbfkitError, match="duplicate id"):
        C.validate(raw)


def test_every_entry_resolves_to_an_executed_check(ledger):
    """Chapters, labels (with an assert in their code block), test ids, numbers and boxes."""
    assert C.check_evidence(ledger, ROOT) == []


def _with(ledger, cid, **kw):
    return [dataclasses.replace(c, **kw) if c.id == cid else c for c in ledger]


def test_check_evidence_finds_missing_chapter_label_test_and_number(ledger):
    c = next(c for c in ledger if c.check)
    probs = C.check_evidence(_with(ledger, c.id, chapter="notebooks/99_missing"), ROOT)
    assert any("does not exist" in p for p in probs)
    probs = C.check_evidence(_with(ledger, c.id, check="check-no-such-label"), ROOT)
    assert any("check-no-such-label not found" in p for p in probs)
    probs = C.check_evidence(_with(ledger, c.id, test="tests/test_core.py::test_no_such_test"), ROOT)
    assert any("test_no_such_test does not exist" in p for p in probs)
    probs = C.check_evidence(_with(ledger, c.id, test="tests/test_none.py::test_x"), ROOT)
    assert any("test_none.py does not exist" in p for p in probs)
    probs = C.check_evidence(_with(ledger, c.id, numbers=("31415.9265",),
                                   reason=c.reason + " 31415.9265"), ROOT)
    assert any("'31415.9265' occurs in no stored output" in p for p in probs)
    probs = C.check_evidence(_with(ledger, c.id, reason=c.reason + " (27182.818 m)"), ROOT)
    assert any("'27182.818' occurs in no stored output" in p for p in probs)


def _nb(cells):
    return {"cells": [{"cell_type": t, "source": [s], "metadata": {}, "outputs": []} if t == "code"
                      else {"cell_type": t, "source": [s], "metadata": {}} for t, s in cells],
            "metadata": {}, "nbformat": 4, "nbformat_minor": 5}


def test_label_without_assert_and_contradicting_box_are_found(tmp_path):
    (tmp_path / "notebooks").mkdir()
    nb = _nb([("markdown", "(check-demo)=\nText."), ("code", "x = 1"), ("markdown", "More."),
              ("code", "assert x == 1"),
              ("markdown", "```{admonition} Reproduced / differs, and why\n[Z01: x] [A01: supported]\n```")])
    (tmp_path / "notebooks" / "01_demo.ipynb").write_text(json.dumps(nb))
    claim = C.Claim("A01", "A", "Abstract", "c", "refuted", "r 1", ("1",), "notebooks/01_demo", "check-demo")
    other = C.Claim("A02", "A", "Abstract", "c", "refuted", "r 1", ("1",), "notebooks/01_demo",
                    None, "tests/test_x.py::test_y")
    probs = C.check_evidence([claim, other], tmp_path)
    assert "A01: the code after check-demo in notebooks/01_demo has no assert" in probs
    assert "notebooks/01_demo: box says [A01: supported], the ledger says 'refuted'" in probs
    assert "notebooks/01_demo: box does not cite A02" in probs
    assert any("test file tests/test_x.py does not exist" in p for p in probs)
    # the assert two cells later, after a markdown cell, does not count; before one, it does
    assert C.notebook_checks(nb) == {"check-demo": False}
    nb["cells"][2] = {"cell_type": "code", "source": ["y = 2"], "metadata": {}, "outputs": []}
    assert C.notebook_checks(nb) == {"check-demo": True}


def test_boxes_cite_their_claims_with_the_ledger_verdict(ledger):
    by_id = {c.id: c for c in ledger}
    for p in sorted((ROOT / "notebooks").glob("*.ipynb")):
        cited = C.box_citations(json.loads(p.read_text(encoding="utf-8")))
        chapter = f"notebooks/{p.stem}"
        assert {cid for cid, _ in cited} >= {c.id for c in ledger if c.chapter == chapter}, p.name
        assert all(by_id[cid].verdict == v for cid, v in cited), p.name


def test_committed_page_is_the_generated_one(ledger):
    page = (ROOT / "book" / "claims.md").read_text(encoding="utf-8")
    assert page == C.to_markdown(ledger) + "\n", "regenerate: python scripts/claims_sync.py"
    for c in ledger:
        assert f"| {c.id} |" in page
        if c.check:
            assert f"<{c.check}>`" in page


def test_page_is_in_the_toc_and_linked_from_the_status_table():
    assert "- file: book/claims" in (ROOT / "_toc.yml").read_text()
    intro = (ROOT / "book" / "intro.md").read_text()
    table = intro.split("## Status of every published table and figure")[1].split("\n## ")[0]
    assert "{doc}`claims`" in table


def test_ledger_ships_as_package_data():
    import tomllib
    pkg = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]
    assert "claims.yaml" in pkg["cbfkit.papers"]
    assert C.load(ROOT / "cbfkit" / "papers" / "claims.yaml") == C.load()


def test_cli_lists_claims_as_text_and_json(ledger, capsys):
    assert main(["claims"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert len(out) == 1 + len(ledger) and out[1].startswith("A01")
    assert main(["claims", "--json", "--paper", "B", "--verdict", "refuted"]) == 0
    rows = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert rows and all(r["paper"] == "B" and r["verdict"] == "refuted" for r in rows)
    assert len(rows) == len(C.select(ledger, "B", "refuted"))
    assert set(rows[0]) == {"id", "paper", "where", "claim", "verdict", "reason", "numbers", "evidence"}
    assert rows[0]["evidence"]["chapter"].startswith("notebooks/")


@pytest.mark.parametrize("args", [["--paper", "C"], ["--verdict", "true"], ["--json", "--markdown"]])
def test_cli_bad_option_is_an_argparse_error(args):
    r = subprocess.run([sys.executable, "-m", "cbfkit", "claims", *args], capture_output=True,
                       text=True, cwd=ROOT)
    assert r.returncode == 2 and r.stdout == ""
    assert "error:" in r.stderr and "Traceback" not in r.stderr
