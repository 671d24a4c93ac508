"""Shared by the ``scripts/bench_*.py``: timing and the ``_build/bench/<topic>.json`` record.

Each record is ``{"name", "ours", "baseline", "unit", "ratio", "target", "met"}`` with
``ratio = ours / baseline`` (times, both measured in the same run), ``target`` the issue's
target in ``unit`` (or None) and ``met`` whether ``ours <= target`` (None without a target).
"""
from __future__ import annotations

import json
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def cpu_time(fn, repeat: int = 1) -> tuple[float, object]:
    """Smallest process-CPU time (s) of ``repeat`` calls of ``fn`` and the last result."""
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.process_time()
        out = fn()
        best = min(best, time.process_time() - t0)
    return best, out


def record(name: str, ours: float, baseline: float, unit: str, target: float | None = None) -> dict:
    """One benchmark record (see the module docstring)."""
    return {"name": name, "ours": float(ours),
            "baseline": None if baseline is None else float(baseline), "unit": unit,
            "ratio": float(ours) / float(baseline) if baseline else None,
            "target": target, "met": None if target is None else bool(ours <= target)}


def write(topic: str, rows: list[dict]) -> Path:
    """Write ``rows`` to ``_build/bench/<topic>.json`` under the repository root and print them."""
    path = ROOT / "_build" / "bench" / f"{topic}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(rows, indent=1) + "\n")
    for r in rows:
        ratio = "-" if r["ratio"] is None else f"{r['ratio']:.3g}"
        met = "" if r["met"] is None else ("  target met" if r["met"] else "  target NOT met")
        tgt = "" if r["target"] is None else f" (target <= {r['target']:g})"
        print(f"{r['name']}: {r['ours']:.4g} vs baseline {r['baseline']:.4g} {r['unit']}, "
              f"ratio {ratio}{tgt}{met}")
    print(f"wrote {path.relative_to(ROOT)}")
    return path
