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
from .._optional import require

VERDICTS = ("supported", "supported with corrections", "refuted", "not testable as stated")
PAPERS = ("A", "B")
PAPER_NAMES = {"A": "Paper A (Amertet and Gebresenbet 2025, CBF-QP for wheeled robots)",
               "B": "Paper B (Lian 2024, MPC-DC versus MPC-CBF)"}
FIELDS = ("id", "paper", "section", "kind", "where", "claim", "verdict", "reason", "numbers", "evidence")
OPTIONAL = ("correction", "evidence")
CORRECTIONS = ("typo fixed", "partly true", "reinterpreted")
KINDS = ("method", "math", "result", "comparison", "scope", "benefit", "figure", "provenance")
OMITTED_KINDS = ("background", "motivation", "organisation", "definition", "future work")
RUBRIC = {
    "supported": "the claim, read as the paper writes it, holds in the linked check, and the"
                 " reason quotes the number that decides it.",
    "supported with corrections": "the claim holds only after a stated correction, of one of"
                                  " three kinds: *typo fixed* (a misprinted symbol, sign, index"
                                  " or digit, the intended statement being unambiguous), *partly"
                                  " true* (one part or one reading holds, another does not), or"
                                  " *reinterpreted* (the statement as written is ill-posed or"
                                  " misattributed and we test the nearest well-posed reading,"
                                  " which the reason names); the reason quotes the deciding number.",
    "refuted": "the claim as written, or its central part, fails in the linked check; the reason"
               " quotes the counterexample or the number that contradicts it.",
    "not testable as stated": "the paper gives no scene, gains, metric, definition or"
                              " experiment against which the sentence could fail (a benefit"
                              " never measured, a figure whose data are not given, a formula"
                              " that cannot be evaluated as printed); the reason says what is"
                              " missing and, where one exists, what the book measures instead."
                              " No deciding number is required.",
}
_SINGLE_DIGIT = re.compile(r"^-?\d%?$")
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
    section: str
    kind: str
    where: str
    claim: str
    verdict: str
    reason: str
    numbers: tuple[str, ...]
    chapter: str | None = None
    check: str | None = None
    test: str | None = None
    correction: str | None = None

    def as_dict(self) -> dict:
        d = asdict(self)
        d["numbers"] = list(self.numbers)
        ev = {k: d.pop(k) for k in ("chapter", "check", "test")}
        d["evidence"] = {k: v for k, v in ev.items() if v is not None}
        if d["correction"] is None:
            d.pop("correction")
        return d


@dataclass(frozen=True)
class Omitted:
    """A sentence of a paper that the ledger leaves out on purpose, with the kind of sentence."""

    paper: str
    where: str
    kind: str
    opening: str


@dataclass(frozen=True)
class Ledger:
    """The whole ledger: the entries, the sentences left out, and each paper's section order."""

    claims: tuple[Claim, ...]
    omitted: tuple[Omitted, ...]
    sections: dict
    revisions: tuple[dict, ...] = ()


def _problems(raw: object, sections: dict | None = None) -> list[str]:
    """Every defect of the raw YAML entries (a list of mappings), as readable strings.

    ``sections`` maps each paper to its allowed section headings (``None``: not checked).
    """
    if not isinstance(raw, list) or not raw:
        return ["the ledger must be a non-empty list under 'claims'"]
    out, seen = [], set()
    for k, e in enumerate(raw):
        name = e.get("id", f"entry {k}") if isinstance(e, dict) else f"entry {k}"
        if not isinstance(e, dict):
            out.append(f"{name}: not a mapping")
            continue
        untestable = e.get("verdict") == VERDICTS[3]
        missing = [f for f in FIELDS if f not in e or e[f] in (None, "")]
        missing = [f for f in missing if not (f == "numbers" and e.get(f) == [])
                   and not (f == "evidence" and untestable and "evidence" not in e)]
        out += [f"{name}: missing '{f}'" for f in missing]
        extra = sorted(set(e) - set(FIELDS) - set(OPTIONAL))
        if extra:
            out.append(f"{name}: unknown field(s) {extra}")
        if not re.fullmatch(r"[AB]\d{2}", str(e.get("id", ""))):
            out.append(f"{name}: id must be A01..A99 or B01..B99")
        elif name in seen:
            out.append(f"{name}: duplicate id")
        seen.add(name)
        if e.get("paper") not in PAPERS or not str(e.get("id", "")).startswith(str(e.get("paper"))):
            out.append(f"{name}: paper must be 'A' or 'B' and match the id, got {e.get('paper')!r}")
        elif sections is not None and e.get("section") not in sections.get(e["paper"], ()):
            out.append(f"{name}: section {e.get('section')!r} is not one of paper {e['paper']}'s "
                       f"sections {list(sections.get(e['paper'], ()))}")
        if "kind" in e and e["kind"] not in KINDS:
            out.append(f"{name}: unknown kind {e['kind']!r}, allowed {list(KINDS)}")
        if "verdict" in e and e["verdict"] not in VERDICTS:
            out.append(f"{name}: unknown verdict {e['verdict']!r}, allowed {list(VERDICTS)}")
        if e.get("verdict") == VERDICTS[1] and e.get("correction") not in CORRECTIONS:
            out.append(f"{name}: a 'supported with corrections' verdict needs 'correction', one of "
                       f"{list(CORRECTIONS)}, got {e.get('correction')!r}")
        if e.get("verdict") != VERDICTS[1] and "correction" in e:
            out.append(f"{name}: 'correction' belongs only to 'supported with corrections'")
        nums = e.get("numbers", [])
        if not isinstance(nums, list) or not all(isinstance(n, str) and n for n in nums):
            out.append(f"{name}: 'numbers' must be a list of strings")
            nums = []
        reason = str(e.get("reason", ""))
        out += [f"{name}: number {n!r} does not occur in the reason" for n in nums if n not in reason]
        out += [f"{name}: deciding number {n!r} is a bare single digit, which matches almost any "
                f"output; quote it with the words the output prints next to it (e.g. '{n} violated')"
                for n in nums if _SINGLE_DIGIT.match(n)]
        if not nums and e.get("verdict") in VERDICTS[:3]:
            out.append(f"{name}: a '{e['verdict']}' verdict needs the number that decides it")
        ev = e.get("evidence")
        if ev is None:
            continue
        if not isinstance(ev, dict):
            out.append(f"{name}: 'evidence' must be a mapping with chapter and check and/or test")
            continue
        if set(ev) - {"chapter", "check", "test"}:
            out.append(f"{name}: unknown evidence field(s) {sorted(set(ev) - {'chapter', 'check', 'test'})}")
        if (ev.get("check") or "chapter" in ev) and not re.fullmatch(
                r"notebooks/(\d\d|appendix)_[a-z0-9_]+", str(ev.get("chapter", ""))):
            out.append(f"{name}: evidence needs a chapter 'notebooks/NN_name' or 'notebooks/appendix_name' (the notebook whose box "
                       f"cites it; optional only for a test alone), got {ev.get('chapter')!r}")
        if not ev.get("check") and not ev.get("test"):
            out.append(f"{name}: evidence needs a check label or a test node id")
        if ev.get("check") and not re.fullmatch(r"check-[a-z0-9-]+", str(ev["check"])):
            out.append(f"{name}: check label must look like 'check-...', got {ev['check']!r}")
        if ev.get("test") and not _TEST.match(str(ev["test"])):
            out.append(f"{name}: test must be 'tests/test_x.py::test_y', got {ev['test']!r}")
    return out


def _omitted_problems(raw: object) -> list[str]:
    if not isinstance(raw, list):
        return ["'omitted' must be a list of {paper, where, kind, opening}"]
    out = []
    for k, e in enumerate(raw):
        if not isinstance(e, dict) or set(e) != {"paper", "where", "kind", "opening"}:
            out.append(f"omitted entry {k}: needs exactly paper, where, kind, opening")
        elif e["paper"] not in PAPERS or e["kind"] not in OMITTED_KINDS or not e["opening"]:
            out.append(f"omitted entry {k} ({e.get('opening')!r}): paper must be A or B and kind one "
                       f"of {list(OMITTED_KINDS)}")
    return out


def validate(raw: object, sections: dict | None = None) -> list[Claim]:
    """Check the raw ledger entries and return them as :class:`Claim` objects.

    Raises
    ------
    CbfkitError
        Listing every defect: a missing field, an unknown verdict, kind, section or paper, a
        bad or duplicate id, a deciding number absent from the reason or a bare single digit,
        a correction kind missing, evidence without a check or test.
    """
    bad = _problems(raw, sections)
    if bad:
        raise CbfkitError(f"claims ledger has {len(bad)} problem(s):\n  - " + "\n  - ".join(bad))
    out = []
    for e in raw:
        ev = e.get("evidence") or {}
        out.append(Claim(id=e["id"], paper=e["paper"], section=e["section"], kind=e["kind"],
                         where=e["where"], claim=e["claim"], verdict=e["verdict"],
                         reason=e["reason"], numbers=tuple(e["numbers"]),
                         chapter=ev.get("chapter"), check=ev.get("check"), test=ev.get("test"),
                         correction=e.get("correction")))
    return out


def _read(path: str | Path | None) -> dict:
    yaml = require("yaml", "claims", "the claims ledger")

    text = (Path(path).read_text(encoding="utf-8") if path is not None
            else resources.files("cbfkit.papers").joinpath("claims.yaml").read_text(encoding="utf-8"))
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as err:
        raise CbfkitError(f"claims ledger is not valid YAML: {err}") from None
    return data if isinstance(data, dict) else {"claims": data}


def load_ledger(path: str | Path | None = None) -> Ledger:
    """The whole ledger: entries, omitted sentences and section order, validated."""
    data = _read(path)
    sections = data.get("sections")
    if not isinstance(sections, dict) or set(sections) != set(PAPERS):
        raise CbfkitError("claims ledger needs 'sections' with the section headings of A and B")
    claims = validate(data.get("claims"), sections)
    bad = _omitted_problems(data.get("omitted", []))
    if bad:
        raise CbfkitError(f"claims ledger has {len(bad)} problem(s):\n  - " + "\n  - ".join(bad))
    omitted = tuple(Omitted(**e) for e in data.get("omitted", []))
    revisions = data.get("revisions", [])
    ids = {c.id for c in claims}
    bad = [f"revision {r.get('id')!r}: needs id (of an entry), was (a verdict) and why"
           for r in revisions if not isinstance(r, dict) or set(r) != {"id", "was", "why"}
           or r["id"] not in ids or r["was"] not in VERDICTS or not r["why"]]
    if bad:
        raise CbfkitError(f"claims ledger has {len(bad)} problem(s):\n  - " + "\n  - ".join(bad))
    return Ledger(tuple(claims), omitted, {p: tuple(sections[p]) for p in PAPERS}, tuple(revisions))


def load(path: str | Path | None = None) -> list[Claim]:
    """Load and validate the ledger's entries (default: the ``claims.yaml`` shipped with cbfkit)."""
    return list(load_ledger(path).claims)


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


def _cell_text(c: dict) -> str:
    """The stored text outputs of one code cell (stream text, plain text and markdown)."""
    parts = []
    for o in c.get("outputs", []):
        data = o.get("data", {})
        t = o.get("text") or data.get("text/markdown") or data.get("text/plain") or ""
        parts.append("".join(t))
    return "\n".join(parts)


def check_block(nb: dict, label: str) -> tuple[list[int], str] | None:
    """The code cells after the markdown cell labelled ``label`` (up to the next markdown
    cell) and their stored outputs, outputs of ``nbval-ignore-output`` cells excluded (nbval
    does not compare them, so a number there is not checked when the book is tested).
    ``None`` if the label is absent."""
    cells = nb["cells"]
    for i, c in enumerate(cells):
        src = "".join(c["source"]).splitlines()
        m = _LABEL.match(src[0]) if c["cell_type"] == "markdown" and src else None
        if not m or m.group(1) != label:
            continue
        j, idx, text = i + 1, [], []
        while j < len(cells) and cells[j]["cell_type"] == "code":
            idx.append(j)
            if "nbval-ignore-output" not in cells[j].get("metadata", {}).get("tags", []):
                text.append(_cell_text(cells[j]))
            j += 1
        return idx, "\n".join(text)
    return None


def test_source(root: Path, test: str) -> str | None:
    """The source of the test function ``tests/test_x.py::test_y`` (``None`` if absent)."""
    m = _TEST.match(test)
    f = root / m.group(1)
    if not f.exists():
        return None
    src = f.read_text(encoding="utf-8")
    for n in ast.parse(src).body:
        if isinstance(n, ast.FunctionDef) and n.name == m.group(2):
            return ast.get_source_segment(src, n)
    return None


def occurs(number: str, text: str) -> bool:
    """Whether ``number`` occurs in ``text`` as a whole number: not as part of a longer one
    (``0.287`` is not found in ``10.2875``), with or without a leading minus."""
    core = re.escape(number.lstrip("-"))
    return re.search(r"(?<![\d.])-?" + core + r"(?![\d])", text) is not None


def check_evidence(claims: list[Claim], root: str | Path) -> list[str]:
    """Resolve every entry's evidence in a source checkout ``root``; return the problems.

    Checked: the chapter notebook exists; the check label exists in that chapter, exactly
    once in the book, and its code block holds an assert; the test function exists; every
    *deciding* number occurs in the stored output of the check's own code cells or in the
    source of the test function (where the test asserts it); every other number written in
    the reason occurs somewhere in the chapter's outputs or assert cells or in the test file;
    every chapter box cites the claims of its chapter with the ledger's verdict and cites no
    claim with another verdict. Each problem names the entry, and the number or label.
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
        if c.chapter is None:
            continue
        nb = nbs.get(c.chapter)
        if nb is None:
            out.append(f"{c.id}: chapter {c.chapter} does not exist")
            continue
        text, own, where = _evidence_text(nb), "", []
        if c.check:
            checks = notebook_checks(nb)
            if c.check not in checks:
                out.append(f"{c.id}: label {c.check} not found in {c.chapter}")
            elif not checks[c.check]:
                out.append(f"{c.id}: the code after {c.check} in {c.chapter} has no assert")
            blk = check_block(nb, c.check)
            if blk is not None:
                own += blk[1]
                where.append(f"the output of the cells after {c.check} in {c.chapter} "
                             f"(cells {blk[0][0]}-{blk[0][-1]})" if blk[0] else f"{c.check} (no code cell)")
        if c.test:
            m = _TEST.match(c.test)
            f = root / m.group(1)
            if not f.exists():
                out.append(f"{c.id}: test file {m.group(1)} does not exist")
            else:
                fn = test_source(root, c.test)
                if fn is None:
                    out.append(f"{c.id}: test {c.test} does not exist")
                else:
                    own += "\n" + fn
                    where.append(f"the source of {c.test}")
                text += "\n" + f.read_text(encoding="utf-8")
        for n in c.numbers:
            if where and not occurs(n, own):
                out.append(f"{c.id}: deciding number {n!r} is not in " + " nor in ".join(where)
                           + " (outputs of nbval-ignore-output cells do not count)")
        rest = [n for n in dict.fromkeys(_NUMBER.findall(c.reason)) if not any(n in d for d in c.numbers)]
        out += [f"{c.id}: number {n!r} of the reason occurs in no stored output or assert of {c.chapter}"
                + (f" nor in {c.test}" if c.test else "")
                for n in rest if n not in text and n.lstrip("-") not in text]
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
TERMS = {
    "S0": ("claims-term-scenes", "S0, S1, S2",
           "the single-unicycle scenes of {doc}`chapter 7 <../notebooks/07_unicycle>` (table"
           " *tab-ch07-runs*): S0 has one obstacle centred exactly on the straight line from start to"
           " goal, S1 one obstacle beside it, S2 two obstacles; chapter 9 runs the baselines on the same"
           " scenes."),
    "FIELD8": ("claims-term-field8", "FIELD8",
               "the multi-robot scene of {doc}`chapter 8 <../notebooks/08_multi_robot>`: eight"
               " unicycles crossing a square field between five ellipses."),
    "sampled-data margin": ("claims-term-margin", "sampled-data margin",
                            "the inflation of an obstacle by the distance a robot can travel"
                            " inside one control period, which makes a CBF designed in"
                            " continuous time safe under a held (zero-order-hold) input"
                            " ({doc}`chapter 7 <../notebooks/07_unicycle>`)."),
    "viability kernel": ("claims-term-kernel", "viability kernel",
                         "the set of states from which some admissible control keeps the"
                         " system safe forever, the largest control-invariant subset of the"
                         " safe set ({doc}`chapter 4 <../notebooks/04_hj_reachability>`)."),
}
_TERM_RE = re.compile(r"(?<![\w{`<-])(S0|S1|S2|FIELD8|sampled-data margin|viability kernel)(?![\w>`])")


def _link_terms(s: str) -> str:
    def sub(m):
        key = m.group(1) if m.group(1) in TERMS else "S0"
        return f"{{ref}}`{m.group(1)} <{TERMS[key][0]}>`"
    parts = re.split(r"(\$[^$]*\$)", s)          # never inside math
    return "".join(p if p.startswith("$") else _TERM_RE.sub(sub, p) for p in parts)


def anchor(cid: str) -> str:
    """The page target of an entry, e.g. ``claim-a07``."""
    return f"claim-{cid.lower()}"


def check_title(label: str) -> str:
    """Link text naming a check: ``check-ch09-ranking`` -> ``ch. 9, ranking check``."""
    m = re.fullmatch(r"check-ch(\d\d)-(.+)", label)
    if not m:
        return label
    return f"ch. {int(m.group(1))}, {m.group(2).replace('-', ' ')} check"


def _evidence_md(c: Claim) -> str:
    parts = []
    if c.check:
        parts.append(f"{{ref}}`{check_title(c.check)} <{c.check}>`")
    if c.test:
        f, fn = c.test.split("::")
        parts.append(f"test {{download}}`{fn} <../{f}>` in `{f}`")  # the source, shipped with the book
    if not parts and c.chapter:
        parts.append(f"{{doc}}`chapter {int(c.chapter.split('/')[1][:2])} <../{c.chapter}>`")
    return " and ".join(parts) if parts else "none (nothing in the book can decide it)"


def _verdict_md(c: Claim) -> str:
    return f"**{c.verdict}**" + (f" ({c.correction})" if c.correction else "")


def scope_sentence(ledger: Ledger) -> str:
    """The page's opening sentence, with every count taken from the ledger's data."""
    cl, om = ledger.claims, ledger.omitted
    per = {p: sum(c.paper == p for c in cl) for p in PAPERS}
    left = {p: [o for o in om if o.paper == p] for p in PAPERS}

    def kinds(rows):
        ks = [(k, sum(r.kind == k for r in rows)) for k in OMITTED_KINDS]
        return ", ".join(f"{n} {k}" for k, n in ks if n)

    return (f"This page records, one entry per claim, every sentence, equation and figure of the two"
            f" papers that asserts something about the method, the results, the comparisons, the"
            f" scope or the benefits: {per['A']} entries for paper A and {per['B']} for paper B,"
            f" from a section-by-section pass over both papers. It leaves out {len(left['A'])}"
            f" sentences of paper A ({kinds(left['A'])}) and {len(left['B'])} of paper B"
            f" ({kinds(left['B'])}), listed at the end of the page: background that cites other"
            f" work or states textbook facts, motivation, the papers' descriptions of their own"
            f" organisation, definitions that assert nothing, and future work that proposes"
            f" rather than claims.")


def to_markdown(ledger: Ledger | list[Claim]) -> str:
    """The book page ``book/claims.md``: scope, rubric, index, terms, entries by paper section."""
    if not isinstance(ledger, Ledger):
        secs = {p: tuple(dict.fromkeys(c.section for c in ledger if c.paper == p)) for p in PAPERS}
        ledger = Ledger(tuple(ledger), (), secs)
    cl = ledger.claims
    lines = [
        "# What the papers claim, and what we found", "",
        "<!-- Generated from cbfkit/papers/claims.yaml by `python scripts/claims_sync.py`;"
        " do not edit by hand (tests/test_claims.py compares). -->", "",
        scope_sentence(ledger), "",
        "Each entry quotes the claim (paraphrased), gives our verdict and the reason, and links the"
        " check that decides it: a labelled notebook cell whose `assert` checks the deciding"
        " numbers and whose stored output prints them, or a unit test that computes and asserts"
        " them. `tests/test_claims.py` refuses an entry whose deciding number is missing from"
        " the linked cell's own output (or the linked test's source), so every number below is"
        " recomputed whenever the book is tested. Each chapter's box *Reproduced / differs, and"
        " why* cites the claims it decides as `[A07: refuted]`. The same list comes out of"
        " `python -m cbfkit claims` (`--json`, `--paper A|B`, `--verdict V`).", "",
        "(claims-rubric)=",
        "## How a verdict is decided", "",
        "| Verdict | What it requires |", "|---|---|",
    ]
    lines += [f"| **{v}** | {RUBRIC[v]} |" for v in VERDICTS]
    lines += ["", "Timings are asserted only as bounds with a stated margin (for instance ten times"
              " below a control period), never as values, so that they hold on any machine.", ""]
    if ledger.revisions:
        by = {c.id: c for c in cl}
        lines += ["## Verdicts revisited", "",
                  "An independent review of an earlier version of this ledger disputed these verdicts;"
                  " each was decided again against the rubric, with the reasoning below.", "",
                  "| Entry | Was | Now | Why |", "|---|---|---|---|"]
        lines += [f"| {{ref}}`{r['id']} <{anchor(r['id'])}>` | {r['was']} | {_verdict_md(by[r['id']])} | "
                  f"{_cell(r['why'])} |" for r in ledger.revisions]
        lines.append("")
    lines += ["## Index by verdict", "", "| Verdict | Paper A | Paper B |", "|---|---|---|"]
    for v in VERDICTS:
        cells = [", ".join(f"{{ref}}`{c.id} <{anchor(c.id)}>`" for c in cl
                           if c.paper == p and c.verdict == v) or "none" for p in PAPERS]
        lines.append(f"| {v} ({sum(c.verdict == v for c in cl)}) | {cells[0]} | {cells[1]} |")
    lines += ["", "## Terms used in the reasons", ""]
    for key, (lab, name, text) in TERMS.items():
        lines += [f"({lab})=", f"**{name}**: {text}", ""]
    for paper in PAPERS:
        sel = select(list(cl), paper)
        counts = ", ".join(f"{sum(c.verdict == v for c in sel)} {v}" for v in VERDICTS)
        lines += [f"## {PAPER_NAMES[paper]}", "", f"{len(sel)} entries: {counts}.", ""]
        for sec in ledger.sections[paper]:
            rows = [c for c in sel if c.section == sec]
            if not rows:
                continue
            lines += [f"### {sec}", ""]
            for c in rows:
                lines += [f"({anchor(c.id)})=",
                          f"**{c.id}** · {c.where} · *{c.kind}* · {_verdict_md(c)}", "",
                          f"> {c.claim}", "",
                          f"{_link_terms(c.reason)}", "",
                          f"Check: {_evidence_md(c)}.", ""]
    lines += ["## Sentences left out", "",
              "| Paper | Where | Kind | Sentence (opening words) |", "|---|---|---|---|"]
    lines += [f"| {o.paper} | {_cell(o.where)} | {o.kind} | {_cell(o.opening)} … |" for o in ledger.omitted]
    lines.append("")
    return "\n".join(lines)


def _cell(s: str) -> str:
    return s.replace("|", "\\|").replace("\n", " ")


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
    ledger = load_ledger()
    claims = list(ledger.claims)
    if args.markdown:
        print(to_markdown(ledger))
        return 0
    sel = select(claims, args.paper, args.verdict)
    if args.json:
        for c in sel:
            print(json.dumps(c.as_dict()))
    else:
        print(format_table(sel))
    return 0
