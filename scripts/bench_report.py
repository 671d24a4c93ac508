#!/usr/bin/env python
"""Merge the benchmark results ``_build/bench/*.json`` into ``_build/bench.json`` and print one table.

Each ``scripts/bench_<topic>.py`` writes ``_build/bench/<topic>.json``: a JSON list of objects
``{"name", "ours", "baseline", "unit", "ratio", "target", "met"}`` (``ratio = ours / baseline``,
both measured in the same run; ``target`` the issue's target in ``unit`` or null; ``met`` a bool
or null). ``_build/bench.json`` is the list of all of them, each with its ``topic`` added.

    python scripts/bench_report.py [--dir _build/bench] [--out _build/bench.json] [--markdown]
"""
from __future__ import annotations

import argparse
import json
import math
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
KEYS = ("name", "ours", "baseline", "unit", "ratio", "target", "met")


def load(directory: pathlib.Path) -> list[dict]:
    """Every row of every ``<topic>.json`` in ``directory`` (sorted by topic), with ``topic``;
    a file that is not a list of objects with the seven keys raises ``ValueError`` naming it."""
    rows = []
    for f in sorted(directory.glob("*.json")):
        data = json.loads(f.read_text())
        if not isinstance(data, list) or not all(isinstance(r, dict) and set(KEYS) <= set(r) for r in data):
            raise ValueError(f"{f}: expected a JSON list of objects with keys {', '.join(KEYS)}")
        rows += [{"topic": f.stem, **{k: r[k] for k in KEYS}} for r in data]
    return rows


def _num(v) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return f"{v:.3g}"


def table(rows: list[dict], markdown: bool = False) -> str:
    """The rows as a text table (or a Markdown table): :mod:`cbfkit.tables`, one row per figure."""
    from cbfkit.tables import Column, table as make_table

    cols = [Column("topic"), Column("name", "figure"), Column("ours", fmt=_num, align="right"),
            Column("baseline", fmt=_num, align="right"), Column("unit", align="left"),
            Column("ratio", "ours/baseline", _num, "right"), Column("target", fmt=_num, align="right"),
            Column("met", fmt=lambda v: "yes" if v else "no", align="center")]
    t = make_table(rows, cols)
    return t.markdown() if markdown else t.text()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dir", default=str(ROOT / "_build" / "bench"))
    ap.add_argument("--out", default=str(ROOT / "_build" / "bench.json"))
    ap.add_argument("--markdown", action="store_true", help="print a Markdown table")
    a = ap.parse_args(argv)
    try:
        rows = load(pathlib.Path(a.dir))
    except (ValueError, OSError) as e:
        print(f"bench_report: {e}", file=sys.stderr)
        return 2
    pathlib.Path(a.out).write_text(json.dumps(rows, indent=1) + "\n")
    print(table(rows, a.markdown))
    met = [r["met"] for r in rows if r["met"] is not None]
    print(f"\n{len(rows)} figures from {len({r['topic'] for r in rows})} benchmarks; "
          f"targets met: {sum(met)} of {len(met)}; wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
