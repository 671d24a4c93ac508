"""Paper A (Amertet & Gebresenbet 2025), Tables 1-2: the printed tables and their arithmetic.

:data:`PAPER_A_TABLE_1` (CBF-QP vs RRT) and :data:`PAPER_A_TABLE_2` (CBF-QP vs AMPC) are
transcribed from the paper (inputs, not results); :func:`table_percent_changes` recomputes
each printed "% change" cell as ``100 (baseline - CBF) / baseline`` (the errata page cites it).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ...errors import CbfkitError
from ...metrics import percent_change


@dataclass(frozen=True)
class PaperTable:
    """A results table of paper A as printed: for each row, the CBF-QP values, the
    baseline's values and the printed "% change" (settling time s, rise time s, error)."""

    name: str
    baseline: str
    columns: tuple[str, ...]
    rows: tuple[tuple[str, tuple[float, ...], tuple[float, ...], tuple[float, ...]], ...]


# Transcribed from paper A (Amertet & Gebresenbet 2025), Tables 1 and 2: inputs, not results.
PAPER_A_TABLE_1 = PaperTable(
    "Table 1", "RRT", ("settling time", "rise time", "error"),
    (("Position (m)", (0.98, 0.67, 0.005), (1.1, 1.02, 0.02), (11, 34, 75)),
     ("Velocity (m/s)", (0.88, 0.66, 0.003), (1.2, 1.05, 0.5), (27, 37, 99)),
     ("Control gain (J)", (10, 9, 0.05), (20, 22, 0.7), (50, 59, 93))))
PAPER_A_TABLE_2 = PaperTable(
    "Table 2", "AMPC", ("settling time", "rise time", "error"),
    (("Position (m)", (0.98, 0.67, 0.005), (1.7, 1.6, 0.4), (42, 58, 98)),
     ("Velocity (m/s)", (0.88, 0.66, 0.003), (1.9, 1.7, 0.3), (54, 61, 99)),
     ("Control gain (J)", (10, 9, 0.05), (100, 110, 0.9), (90, 92, 94))))


def _round_half_up(x: float) -> int:
    return int(np.floor(x + 0.5))


def table_percent_changes(table: PaperTable) -> list[dict]:
    """Recompute every "% change" cell as ``100 (baseline - CBF) / baseline``.

    Returns one dict per cell: ``table, row, column, cbf, baseline, printed_pct,
    computed_pct`` (unrounded), ``rounded_pct`` (half-up integer) and ``ok``
    (``rounded_pct == printed_pct``).
    """
    if not isinstance(table, PaperTable):
        raise CbfkitError(f"table must be a PaperTable, got {type(table).__name__}")
    out = []
    for row, cbf, base, printed in table.rows:
        if not (len(cbf) == len(base) == len(printed) == len(table.columns)):
            raise CbfkitError(f"row {row!r} must have {len(table.columns)} values in each group")
        for col, a, b, pr in zip(table.columns, cbf, base, printed):
            if b <= 0:
                raise CbfkitError(f"baseline value in {row!r}/{col!r} must be > 0, got {b}")
            pct = percent_change(a, b)                       # 100 (baseline - CBF) / baseline
            out.append({"table": table.name, "row": row, "column": col, "cbf": a, "baseline": b,
                        "printed_pct": pr, "computed_pct": pct, "rounded_pct": _round_half_up(pct),
                        "ok": _round_half_up(pct) == pr})
    return out


def cells_with_printed(tables: Sequence[PaperTable], value: float) -> list[tuple[str, str, str]]:
    """``(table, row, column)`` of every cell whose printed % change equals ``value``."""
    return [(c["table"], c["row"], c["column"]) for t in tables for c in table_percent_changes(t)
            if c["printed_pct"] == value]
