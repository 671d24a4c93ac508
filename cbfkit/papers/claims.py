"""The claims ledger: every claim of the two papers, its verdict and the check that decides it.

The data live in ``cbfkit/papers/claims.yaml`` (shipped with the package). This module loads and
validates them, resolves their evidence against a source checkout (notebooks and tests),
renders the book page ``book/claims.md`` and provides the ``claims`` command of the CLI::

    python -m cbfkit claims [--json] [--paper A|B] [--verdict V] [--markdown]

Conventions checked by ``tests/test_claims.py``:

* a *check* is a MyST target ``(check-...)=`` on the first line of a markdown cell; the code
  cells that follow it, up to the next markdown cell, must hold an ``assert``;
* a *test* is a node id ``tests/test_x.py::test_y`` naming a test function of that file;
* each chapter's "Reproduced / differs, and why" box cites the claims whose evidence is in
  that chapter as ``[A07: refuted]``, with the ledger's verdict.
"""
from __future__ import annotations

import ast
import json
import re
from dataclasses import asdict, dataclass
from importlib import resources
from pathlib import Path

from ..errors import CbfkitError
from ..tables import Column, text as text_table

VERDICTS = ("supported", "supported with corrections", "refuted", "not testable as stated")
PAPERS = ("A", "B")
PAPER_NAMES = {"A": "Paper A (Amertet and Gebresenbet 2025, CBF-QP for wheeled robots)",
               "B": "Paper B (Lian 2024, MPC-DC versus MPC-CBF)"}
FIELDS = ("id", "paper", "where", "claim", "verdict", "reason", "numbers", "evidence")
BOX_TITLE = "Reproduced / differs, and why"
CITATION = re.compile(r"\[([AB]\d{2}): ([^\]]+)\]")
_LABEL = re.compile(r"^\((check-[a-z0-9-]+)\)=\s*$")
_ASSERT = re.compile(r"^\s*assert\b", re.M)
_NUMBER = re.compile(r"-?\d+(?:[.,]\d+)*(?:e-?\d+)?")
_TEST = re.compile(r"^(tests/test_[A-Za-z0-9_]+\.py)::(test_[A-Za-z0-9_]+)(\[.*\])?$")


@dataclass(frozen=True)
class Claim:
    """One ledger entry (see the header of ``claims.yaml`` for the meaning of each field)."""

    id: str
    paper: str
    where: str
    claim: str
    verdict: str
    reason: str
    numbers: tuple[str, ...]
    chapter: str
    check: str | None = None
    test: str | None = None

    def as_dict(self) -> dict:
        d = asdict(self)
        d["numbers"] = list(self.numbers)
        ev = {k: d.pop(k) for k in ("chapter", "check", "test")}
        d["evidence"] = {k: v for k, v in ev.items() if v is not None}
        return d


def _problems(raw: object) -> list[str]:
    """Every defect of the raw YAML data (a list of entries), as readable strings."""
    if not isinstance(raw, list) or not raw:
        return ["the ledger must be a non-empty list under 'claims'"]
    out, seen = [], set()
    for k, e in enumerate(raw):
        name = e.get("id", f"entry {k}") if isinstance(e, dict) else f"entry {k}"
        if not isinstance(e, dict):
            out.append(f"{name}: not a mapping")
            continue
        missing = [f for f in FIELDS if f not in e or e[f] in (None, "")]
        missing = [f for f in missing if not (f == "numbers" and e.get(f) == [])]
        out += [f"{name}: missing '{f}'" for f in missing]
        extra = sorted(set(e) - set(FIELDS))
        if extra:
            out.append(f"{name}: unknown field(s) {extra}")
        if not re.fullmatch(r"[AB]\d{2}", str(e.get("id", ""))):
            out.append(f"{name}: id must be A01..A99 or B01..B99")
        elif name in seen:
            out.append(f"{name}: duplicate id")
        seen.add(name)
        if e.get("paper") not in PAPERS or not str(e.get("id", "")).startswith(str(e.get("paper"))):
            out.append(f"{name}: paper must be 'A' or 'B' and match the id, got {e.get('paper')!r}")
        if "verdict" in e and e["verdict"] not in VERDICTS:
            out.append(f"{name}: unknown verdict {e['verdict']!r}, allowed {list(VERDICTS)}")
        nums = e.get("numbers", [])
        if not isinstance(nums, list) or not all(isinstance(n, str) and n for n in nums):
            out.append(f"{name}: 'numbers' must be a list of strings")
            nums = []
        reason = str(e.get("reason", ""))
        out += [f"{name}: number {n!r} does not occur in the reason" for n in nums if n not in reason]
        if not nums and e.get("verdict") in VERDICTS[:3]:
            out.append(f"{name}: a '{e['verdict']}' verdict needs the number that decides it")
        ev = e.get("evidence")
        if "evidence" in e and not isinstance(ev, dict):
            out.append(f"{name}: 'evidence' must be a mapping with chapter and check and/or test")
        elif isinstance(ev, dict):
            if set(ev) - {"chapter", "check", "test"}:
                out.append(f"{name}: unknown evidence field(s) {sorted(set(ev) - {'chapter', 'check', 'test'})}")
            if not re.fullmatch(r"notebooks/\d\d_[a-z0-9_]+", str(ev.get("chapter", ""))):
                out.append(f"{name}: evidence needs a chapter 'notebooks/NN_name', got {ev.get('chapter')!r}")
            if not ev.get("check") and not ev.get("test"):
                out.append(f"{name}: evidence needs a check label or a test node id")
            if ev.get("check") and not re.fullmatch(r"check-[a-z0-9-]+", str(ev["check"])):
                out.append(f"{name}: check label must look like 'check-...', got {ev['check']!r}")
            if ev.get("test") and not _TEST.match(str(ev["test"])):
                out.append(f"{name}: test must be 'tests/test_x.py::test_y', got {ev['test']!r}")
    return out


def validate(raw: object) -> list[Claim]:
    """Check the raw ledger data and return the entries as :class:`Claim` objects.

    Raises
    ------
    CbfkitError
        Listing every defect: a missing field, an unknown verdict or paper, a bad or duplicate
        id, a deciding number absent from the reason, evidence without a check or test.
    """
    bad = _problems(raw)
    if bad:
        raise CbfkitError(f"claims ledger has {len(bad)} problem(s):\n  - " + "\n  - ".join(bad))
    return [Claim(id=e["id"], paper=e["paper"], where=e["where"], claim=e["claim"],
                  verdict=e["verdict"], reason=e["reason"], numbers=tuple(e["numbers"]),
                  chapter=e["evidence"]["chapter"], check=e["evidence"].get("check"),
                  test=e["evidence"].get("test")) for e in raw]


def load(path: str | Path | None = None) -> list[Claim]:
    """Load and validate the ledger (default: the ``claims.yaml`` shipped with cbfkit)."""
    import yaml

    text = (Path(path).read_text(encoding="utf-8") if path is not None
            else resources.files("cbfkit.papers").joinpath("claims.yaml").read_text(encoding="utf-8"))
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as err:
        raise CbfkitError(f"claims ledger is not valid YAML: {err}") from None
    return validate(data.get("claims") if isinstance(data, dict) else data)


def select(claims: list[Claim], paper: str | None = None, verdict: str | None = None) -> list[Claim]:
    """The entries of one paper and/or with one verdict (``None`` = no filter)."""
    return [c for c in claims if (paper is None or c.paper == paper)
            and (verdict is None or c.verdict == verdict)]


# ----------------------------------------------------------------------------- evidence
def _notebook(root: Path, chapter: str) -> dict | None:
    p = root / f"{chapter}.ipynb"
    return json.loads(p.read_text(encoding="utf-8")) if p.exists() else None


def notebook_checks(nb: dict) -> dict[str, bool]:
    """Labels ``check-...`` of a notebook -> whether their code block holds an ``assert``.

    The block of a label is the run of code cells after its markdown cell, up to the next
    markdown cell.
    """
    cells, out = nb["cells"], {}
    for i, c in enumerate(cells):
        src = "".join(c["source"]).splitlines()
        m = _LABEL.match(src[0]) if c["cell_type"] == "markdown" and src else None
        if not m:
            continue
        j, ok = i + 1, False
        while j < len(cells) and cells[j]["cell_type"] == "code":
            ok = ok or bool(_ASSERT.search("".join(cells[j]["source"])))
            j += 1
        out[m.group(1)] = ok
    return out


def _evidence_text(nb: dict) -> str:
    """Stored text outputs of every code cell and the sources of the cells with an assert."""
    parts = []
    for c in nb["cells"]:
        if c["cell_type"] != "code":
            continue
        if _ASSERT.search("".join(c["source"])):
            parts.append("".join(c["source"]))
        for o in c.get("outputs", []):
            t = o.get("text") or o.get("data", {}).get("text/plain") or ""
            parts.append("".join(t))
    return "\n".join(parts)


def box_citations(nb: dict) -> list[tuple[str, str]]:
    """The ``[Axx: verdict]`` citations in a notebook's "Reproduced / differs" box."""
    out = []
    for c in nb["cells"]:
        src = "".join(c["source"])
        if c["cell_type"] == "markdown" and BOX_TITLE in src:
            out += CITATION.findall(src[src.index(BOX_TITLE):])
    return out


def check_evidence(claims: list[Claim], root: str | Path) -> list[str]:
    """Resolve every entry's evidence in a source checkout ``root``; return the problems.

    Checked: the chapter notebook exists; the check label exists in that chapter, exactly
    once in the book, and its code block holds an assert; the test function exists; every
    number written in the reason, and every deciding number (with or without a leading minus),
    occurs in the chapter's stored outputs or assert cells, or in the test file; every chapter box cites the claims of its chapter
    with the ledger's verdict and cites no claim with another verdict.
    """
    root = Path(root)
    out, nbs, labels = [], {}, {}
    for p in sorted((root / "notebooks").glob("*.ipynb")):
        nbs[f"notebooks/{p.stem}"] = nb = json.loads(p.read_text(encoding="utf-8"))
        for lab in notebook_checks(nb):
            labels.setdefault(lab, []).append(f"notebooks/{p.stem}")
    out += [f"label {lab} defined in {where}" for lab, where in labels.items() if len(where) > 1]
    by_id = {c.id: c for c in claims}
    for c in claims:
        nb = nbs.get(c.chapter)
        if nb is None:
            out.append(f"{c.id}: chapter {c.chapter} does not exist")
            continue
        text = _evidence_text(nb)
        if c.check:
            checks = notebook_checks(nb)
            if c.check not in checks:
                out.append(f"{c.id}: label {c.check} not found in {c.chapter}")
            elif not checks[c.check]:
                out.append(f"{c.id}: the code after {c.check} in {c.chapter} has no assert")
        if c.test:
            m = _TEST.match(c.test)
            f = root / m.group(1)
            if not f.exists():
                out.append(f"{c.id}: test file {m.group(1)} does not exist")
            else:
                src = f.read_text(encoding="utf-8")
                names = {n.name for n in ast.parse(src).body if isinstance(n, ast.FunctionDef)}
                if m.group(2) not in names:
                    out.append(f"{c.id}: test {c.test} does not exist")
                text += "\n" + src
        written = dict.fromkeys([*c.numbers, *_NUMBER.findall(c.reason)])
        out += [f"{c.id}: number {n!r} occurs in no stored output or assert of {c.chapter}"
                + (f" nor in {c.test}" if c.test else "")
                for n in written if n not in text and n.lstrip("-") not in text and "-" + n not in text]
    for chapter, nb in nbs.items():
        cited = box_citations(nb)
        for cid, verdict in cited:
            if cid not in by_id:
                out.append(f"{chapter}: box cites unknown claim {cid}")
            elif verdict != by_id[cid].verdict:
                out.append(f"{chapter}: box says [{cid}: {verdict}], the ledger says {by_id[cid].verdict!r}")
        ids = {cid for cid, _ in cited}
        out += [f"{chapter}: box does not cite {c.id}" for c in claims
                if c.chapter == chapter and c.id not in ids]
    return out


# ----------------------------------------------------------------------------- output
def _cell(s: str) -> str:
    return s.replace("|", "\\|").replace("\n", " ")


def _evidence_md(c: Claim) -> str:
    chap = int(c.chapter.split("/")[1][:2])
    parts = [f"{{ref}}`chapter {chap} <{c.check}>`" if c.check
             else f"{{doc}}`chapter {chap} <../{c.chapter}>`"]
    if c.test:
        parts.append(f"`{c.test}`")
    return ", ".join(parts)


def to_markdown(claims: list[Claim]) -> str:
    """The book page ``book/claims.md``: a table per paper, each row linked to its check."""
    lines = [
        "# What the papers claim, and what we found", "",
        "<!-- Generated from cbfkit/papers/claims.yaml by `python -m cbfkit claims --markdown`;"
        " do not edit by hand (tests/test_claims.py compares). -->", "",
        "This page lists every claim of the two papers (abstracts, methods, results, discussions"
        " and conclusions) with our verdict and the check that decides it. The verdicts are"
        " " + ", ".join(f"*{v}*" for v in VERDICTS) + "; the last one is used where the paper"
        " gives no scene, gains or definitions to test against. Each reason quotes the number"
        " that decides it, computed when the book is built: the link in the last column goes to"
        " the cells whose `assert` checks it (or names the unit test that does). Each chapter's"
        " box *Reproduced / differs, and why* cites the claims it decides as `[A07: refuted]`,"
        " and a test keeps the two in agreement. The same list comes out of"
        " `python -m cbfkit claims` (`--json`, `--paper A|B`, `--verdict V`).", "",
    ]
    for paper in PAPERS:
        sel = select(claims, paper)
        counts = ", ".join(f"{sum(c.verdict == v for c in sel)} {v}" for v in VERDICTS)
        lines += [f"## {PAPER_NAMES[paper]}", "", f"{len(sel)} claims: {counts}.", "",
                  "| Id | Where | Claim | Verdict | Why | Check |", "|---|---|---|---|---|---|"]
        lines += [f"| {c.id} | {_cell(c.where)} | {_cell(c.claim)} | **{c.verdict}** | "
                  f"{_cell(c.reason)} | {_evidence_md(c)} |" for c in sel]
        lines.append("")
    return "\n".join(lines)


def format_table(claims: list[Claim]) -> str:
    """Plain-text listing: id, verdict, where, claim (one line per entry; :func:`cbfkit.tables.text`)."""
    rows = [{"id": c.id, "verdict": c.verdict, "claim": f"{c.where}: {c.claim}"} for c in claims]
    return text_table(rows, [Column("id"), Column("verdict"), Column("claim", "where: claim")])


def add_parser(subparsers) -> None:
    """Register the ``claims`` command on an argparse sub-parser collection."""
    p = subparsers.add_parser("claims", help="list the papers' claims, verdicts and evidence",
                              description="The claims ledger (cbfkit/papers/claims.yaml).")
    p.add_argument("--paper", choices=PAPERS, help="only the claims of paper A or B")
    p.add_argument("--verdict", choices=VERDICTS, help="only the claims with this verdict")
    fmt = p.add_mutually_exclusive_group()
    fmt.add_argument("--json", action="store_true", help="one JSON object per claim (JSON lines)")
    fmt.add_argument("--markdown", action="store_true", help="the book page (ignores the filters)")


def run(args) -> int:
    """Execute the ``claims`` command for parsed ``args``; returns the exit status."""
    claims = load()
    if args.markdown:
        print(to_markdown(claims))
        return 0
    sel = select(claims, args.paper, args.verdict)
    if args.json:
        for c in sel:
            print(json.dumps(c.as_dict()))
    else:
        print(format_table(sel))
    return 0
