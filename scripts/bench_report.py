#!/usr/bin/env python
"""Merge the benchmark results ``_build/bench/*.json`` into ``_build/bench.json`` and print one table.

Each ``scripts/bench_<topic>.py`` writes ``_build/bench/<topic>.json``: a JSON list of objects
``{"name", "ours", "baseline", "unit", "ratio", "target", "met"}`` (``ratio = ours / baseline``,
both measured in the same run; ``target`` the issue's target in ``unit`` or null; ``met`` a bool
or null). ``_build/bench.json`` is the list of all of them, each with its ``topic`` added.

When ``--dir`` holds ``pass1/``, ``pass2/``, ... (``make bench`` runs every script
``BENCH_PASSES`` times, default 3, one pass after the other), each figure is taken from the pass
where ``ours`` is least, with that pass's baseline and ratio (the two measured together), and
``ours_passes`` lists ``ours`` of every pass. On this shared 2-core VM a fixed loop runs up to
1.7x slower for tens of seconds at a time, longer than one script takes: the passes, minutes
apart, give each figure quiet windows (interference only adds time). A target counts as met
when that pass meets it and no pass reports a violation (``violations``, the many-robot rows).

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
        rows += [{"topic": f.stem, **{k: r[k] for k in KEYS},
                  **({"violations": r["violations"]} if "violations" in r else {})} for r in data]
    return rows


def merge_passes(passes: list[list[dict]]) -> list[dict]:
    """One row per ``(topic, name)`` over the passes (in the first pass's order): the pass's row
    with the least ``ours`` (its baseline and ratio), ``ours_passes`` the ``ours`` of each pass
    that has the figure, ``met`` False if any pass's row has ``violations`` > 0."""
    by: dict = {}
    for rows in passes:
        for r in rows:
            by.setdefault((r["topic"], r["name"]), []).append(r)
    out = []
    for rs in by.values():
        best = min(rs, key=lambda r: math.inf if r["ours"] is None else r["ours"])
        row = {k: best[k] for k in ("topic", *KEYS)}
        if row["met"] is not None and any((r.get("violations") or 0) > 0 for r in rs):
            row["met"] = False
        row["ours_passes"] = [r["ours"] for r in rs]
        out.append(row)
    return out


def load_all(directory: pathlib.Path) -> tuple[list[dict], int]:
    """:func:`load` of ``directory``, or of its ``pass*/`` folders merged (:func:`merge_passes`);
    returns the rows and the number of passes (1 without pass folders)."""
    dirs = sorted((d for d in directory.glob("pass*") if d.is_dir()), key=lambda d: (len(d.name), d.name))
    if not dirs:
        return load(directory), 1
    return merge_passes([load(d) for d in dirs]), len(dirs)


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
        rows, n_pass = load_all(pathlib.Path(a.dir))
    except (ValueError, OSError) as e:
        print(f"bench_report: {e}", file=sys.stderr)
        return 2
    pathlib.Path(a.out).write_text(json.dumps(rows, indent=1) + "\n")
    print(table(rows, a.markdown))
    met = [r["met"] for r in rows if r["met"] is not None]
    how = f" (each from the least of {n_pass} passes)" if n_pass > 1 else ""
    print(f"\n{len(rows)} figures from {len({r['topic'] for r in rows})} benchmarks{how}; "
          f"targets met: {sum(met)} of {len(met)}; wrote {a.out}")
    if n_pass > 1:
        every = sum(all(v is not None and v <= r["target"] for v in r["ours_passes"])
                    for r in rows if r["target"] is not None)
        print(f"targets met in every one of the {n_pass} passes: {every} of {len(met)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
