"""Bring the book in line with the claims ledger (cbfkit/papers/claims.yaml).

Rewrites ``book/claims.md`` from the ledger and, in every chapter notebook, the line
``**Claims ledger** (...): [A07: refuted]; ...`` at the end of the "Reproduced / differs, and
why" box, citing the claims whose evidence is in that chapter with their verdicts. Only
markdown cell sources change; code cells and stored outputs are written back untouched (the
notebooks are re-serialised exactly as nbformat writes them: indent 1, UTF-8). With
``--check`` nothing is written; the script also resolves every entry's evidence
(``cbfkit.papers.claims.check_evidence``: labels, tests, each deciding number in the linked
check's own output or test function) and prints one line per problem, naming the entry and
the number; the exit status is 1 if anything is out of date or unresolved.

    .venv/bin/python scripts/claims_sync.py [--check]
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from cbfkit.papers import claims as C

ROOT = Path(__file__).resolve().parents[1]
PREFIX = "**Claims ledger**"


def box_with_citations(source: str, ledger: list[C.Claim], chapter: str) -> str:
    """``source`` of a box cell with its ledger line replaced by the current one."""
    lines = [ln for ln in source.split("\n") if not ln.startswith(PREFIX)]
    start = next(i for i, ln in enumerate(lines) if C.BOX_TITLE in ln)
    end = next(i for i in range(start + 1, len(lines)) if lines[i].strip() == "```")
    cites = "; ".join(f"[{c.id}: {c.verdict}]" for c in ledger if c.chapter == chapter)
    if cites:
        new = [f"{PREFIX} ({{doc}}`../book/claims`): {cites}."]
        lines[end:end] = new if lines[end - 1].strip() == "" else [""] + new
    return "\n".join(lines)


def _split(text: str) -> list[str]:
    parts = text.split("\n")
    return [p + "\n" for p in parts[:-1]] + ([parts[-1]] if parts[-1] else [])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="only report what is out of date")
    args = ap.parse_args(argv)
    full = C.load_ledger()
    ledger = list(full.claims)
    stale = []
    page = ROOT / "book" / "claims.md"
    text = C.to_markdown(full) + "\n"
    if page.read_text(encoding="utf-8") != text:
        stale.append(page)
        if not args.check:
            page.write_text(text, encoding="utf-8")
    for path in sorted((ROOT / "notebooks").glob("*.ipynb")):
        raw = path.read_text(encoding="utf-8")
        nb = json.loads(raw)
        for cell in nb["cells"]:
            src = "".join(cell["source"])
            if cell["cell_type"] == "markdown" and C.BOX_TITLE in src:
                cell["source"] = _split(box_with_citations(src, ledger, f"notebooks/{path.stem}"))
        out = json.dumps(nb, indent=1, ensure_ascii=False) + "\n"
        if out != raw:
            stale.append(path)
            if not args.check:
                path.write_text(out, encoding="utf-8")
    for p in stale:
        print(("out of date: " if args.check else "updated: ") + str(p.relative_to(ROOT)))
    problems = C.check_evidence(ledger, ROOT) if args.check else []
    for p in problems:
        print("evidence: " + p)
    return 1 if args.check and (stale or problems) else 0


if __name__ == "__main__":
    sys.exit(main())
