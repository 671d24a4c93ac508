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
DATA = yaml.safe_load((ROOT / "cbfkit" / "papers" / "claims.yaml").read_text(encoding="utf-8"))
RAW = DATA["claims"]
SECTIONS = DATA["sections"]


@pytest.fixture(scope="module")
def ledger():
    return C.load()


def test_ledger_covers_both_papers_with_known_verdicts(ledger):
    assert len(C.select(ledger, "A")) >= 60 and len(C.select(ledger, "B")) >= 25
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
    ({"section": "Section 9"}, "is not one of paper A's sections"),
    ({"kind": "opinion"}, "unknown kind"),
    ({"correction": "typo fixed"}, "'correction' belongs only to"),
    ({"verdict": "supported with corrections"}, "needs 'correction', one of"),
    ({"numbers": ["5"], "reason": "gain 5"}, "deciding number '5' is a bare single digit"),
    ({"numbers": ["-0"], "reason": "h = -0"}, "bare single digit"),
])
def test_validate_rejects_defective_entries(change, message):
    k = next(i for i, e in enumerate(RAW) if e["verdict"] == "refuted" and e["paper"] == "A")
    with pytest.raises(CbfkitError, match=message):
        C.validate(_mutate(k, **change), SECTIONS)


def test_validate_accepts_a_digit_with_its_words_and_untestable_without_evidence():
    k = next(i for i, e in enumerate(RAW) if e["verdict"] == "refuted")
    C.validate(_mutate(k, numbers=["6 violated"], reason="it lists 6 violated conditions"), SECTIONS)
    u = next(i for i, e in enumerate(RAW) if e["verdict"] == "not testable as stated")
    C.validate(_mutate(u, evidence=None, numbers=[]), SECTIONS)
    with pytest.raises(CbfkitError, match="missing 'evidence'"):
        C.validate(_mutate(k, evidence=None), SECTIONS)


def test_every_correction_names_its_kind_and_every_entry_its_section(ledger):
    for c in ledger:
        assert (c.correction in C.CORRECTIONS) == (c.verdict == "supported with corrections"), c.id
        assert c.section in SECTIONS[c.paper] and c.kind in C.KINDS, c.id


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
    assert any(p.startswith(f"{c.id}: deciding number '31415.9265' is not in the output of the cells "
                            f"after {c.check} in {c.chapter}") for p in probs), probs
    probs = C.check_evidence(_with(ledger, c.id, reason=c.reason + " (27182.818 m)"), ROOT)
    assert any("'27182.818' of the reason occurs in no stored output" in p for p in probs)


def test_a_deciding_number_must_be_in_the_linked_cells_own_output(ledger):
    """A number printed elsewhere in the chapter does not decide: the message names the entry,
    the number, the label and the cells searched."""
    c = next(c for c in ledger if c.id == "A32")
    moved = dataclasses.replace(c, numbers=("92.86",), reason=c.reason + " 92.86")  # ch. 9 arithmetic cell
    probs = C.check_evidence([moved], ROOT)
    assert any(p.startswith("A32: deciding number '92.86' is not in the output of the cells after "
                            "check-ch09-claims in notebooks/09_baselines (cells ") for p in probs), probs
    # a number that is only part of a longer one does not count either
    assert C.occurs("0.287", "min 0.287 m") and not C.occurs("0.287", "10.2875")
    assert C.occurs("-6.2", "change -6.2 %") and C.occurs("6.2", "change -6.2 %")
    assert not C.occurs("6.2", "16.2") and C.occurs("6 violated", "lists 6 violated conditions")


def test_a_deciding_number_of_a_test_must_be_in_that_test_function(ledger):
    c = next(c for c in ledger if c.test == "tests/test_claims_evidence.py::"
             "test_a29_worst_disturbance_penetrates_within_the_issf_bound")
    probs = C.check_evidence([dataclasses.replace(c, numbers=("0.2500",), reason=c.reason + " 0.2500")], ROOT)
    assert any("A29: deciding number '0.2500' is not in the source of tests/test_claims_evidence.py::"
               "test_a29" in p for p in probs), probs


def test_outputs_of_nbval_ignored_cells_do_not_count():
    nb = _nb([("markdown", "(check-demo)=\nText."), ("code", "assert True")])
    nb["cells"][1]["outputs"] = [{"output_type": "stream", "name": "stdout", "text": ["time 12.5 ms\n"]}]
    assert "12.5" in C.check_block(nb, "check-demo")[1]
    nb["cells"][1]["metadata"]["tags"] = ["nbval-ignore-output"]
    assert "12.5" not in C.check_block(nb, "check-demo")[1]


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
    claim = C.Claim("A01", "A", "Abstract", "result", "Abstract", "c", "refuted", "r 12", ("12",),
                    "notebooks/01_demo", "check-demo")
    other = C.Claim("A02", "A", "Abstract", "result", "Abstract", "c", "refuted", "r 12", ("12",),
                    "notebooks/01_demo", None, "tests/test_x.py::test_y")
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


def test_committed_page_is_the_generated_one():
    full = C.load_ledger()
    page = (ROOT / "book" / "claims.md").read_text(encoding="utf-8")
    assert page == C.to_markdown(full) + "\n", "regenerate: python scripts/claims_sync.py"
    for c in full.claims:
        assert f"({C.anchor(c.id)})=\n**{c.id}**" in page
        if c.check:
            assert f"{{ref}}`{C.check_title(c.check)} <{c.check}>`" in page
        if c.test:  # linked to its source, shown by function name (no path to wrap mid-word)
            f, fn = c.test.split("::")
            assert f"test {{download}}`{fn} <../{f}>`" in page


def test_page_states_its_scope_from_the_data_and_has_the_rubric_and_an_index():
    full = C.load_ledger()
    page = (ROOT / "book" / "claims.md").read_text(encoding="utf-8")
    first = page.split("-->\n\n")[1].split("\n")[0]
    n = {p: sum(c.paper == p for c in full.claims) for p in C.PAPERS}
    left = {p: sum(o.paper == p for o in full.omitted) for p in C.PAPERS}
    assert f"{n['A']} entries for paper A and {n['B']} for paper B" in first
    assert f"It leaves out {left['A']} sentences of paper A" in first and f"and {left['B']} of paper B" in first
    assert "lists every claim" not in page
    rubric = page.split("## How a verdict is decided")[1].split("\n## ")[0]
    for v in C.VERDICTS:
        assert f"| **{v}** |" in rubric
    for k in C.CORRECTIONS:
        assert f"*{k}*" in rubric
    index = page.split("## Index by verdict")[1].split("\n## ")[0]
    assert all(f"<{C.anchor(c.id)}>`" in index for c in full.claims)
    for p in C.PAPERS:  # one subheading per paper section that has entries, in the paper's order
        heads = [s for s in full.sections[p] if any(c.section == s and c.paper == p for c in full.claims)]
        body = page.split(f"## {C.PAPER_NAMES[p]}")[1].split("\n## ")[0]
        pos = [body.index(f"\n### {s}\n") for s in heads]
        assert pos == sorted(pos) and len(heads) >= 6
    assert "{ref}`S1 <claims-term-scenes>`" in page and "(claims-term-scenes)=" in page
    assert "{ref}`FIELD8 <claims-term-field8>`" in page
    assert ">=" not in page.split("## Paper A")[1] and "m^2" not in page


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
    assert main(["claims", "--paper", "A", "--verdict", "refuted", "--json"]) == 0
    ids = [json.loads(line)["id"] for line in capsys.readouterr().out.splitlines()]
    assert ids == [c.id for c in ledger if c.paper == "A" and c.verdict == "refuted"]
    assert main(["claims", "--json", "--paper", "B", "--verdict", "refuted"]) == 0
    rows = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert rows and all(r["paper"] == "B" and r["verdict"] == "refuted" for r in rows)
    assert len(rows) == len(C.select(ledger, "B", "refuted"))
    assert set(rows[0]) == {"id", "paper", "section", "kind", "where", "claim", "verdict", "reason",
                            "numbers", "evidence"}
    assert rows[0]["evidence"]["chapter"].startswith("notebooks/")


@pytest.mark.parametrize("args", [["--paper", "C"], ["--verdict", "true"], ["--json", "--markdown"]])
def test_cli_bad_option_is_an_argparse_error(args):
    r = subprocess.run([sys.executable, "-m", "cbfkit", "claims", *args], capture_output=True,
                       text=True, cwd=ROOT)
    assert r.returncode == 2 and r.stdout == ""
    assert "error:" in r.stderr and "Traceback" not in r.stderr


def test_the_nine_disputed_verdicts_are_revisited_with_reasons():
    full = C.load_ledger()
    revs = {r["id"]: r for r in full.revisions}
    assert set(revs) == {"A01", "A14", "B07", "A27", "A08", "A12", "A21", "A20", "B16"}
    by = {c.id: c for c in full.claims}
    assert all(len(r["why"]) > 80 and r["was"] in C.VERDICTS for r in revs.values())
    # B07 and B03 are the same contact profile: judged alike, both rest on the same check
    assert by["B07"].check == by["B03"].check == "check-ch02-contact"
    assert by["B07"].verdict != "refuted" and by["B03"].verdict != "refuted"
    bad = copy.deepcopy(DATA)
    bad["revisions"][0]["id"] = "A99"
    with pytest.raises(CbfkitError, match="revision 'A99'"):
        C.load_ledger(_dump(bad))


def _dump(data):
    import tempfile
    f = tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False, encoding="utf-8")
    yaml.safe_dump(data, f, allow_unicode=True)
    f.close()
    return f.name


def test_sync_check_reports_nothing_on_a_clean_tree(capsys):
    """scripts/claims_sync.py --check: the one command the integrator runs after merging."""
    import importlib.util
    spec = importlib.util.spec_from_file_location("claims_sync", ROOT / "scripts" / "claims_sync.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert mod.main(["--check"]) == 0, capsys.readouterr().out
