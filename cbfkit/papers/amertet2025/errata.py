"""Paper A (Amertet & Gebresenbet 2025): its printed CLF-CBF QP case regions, for the errata.

The corrected regions are :func:`cbfkit.clf_cbf.region_case`; the book's errata page and chapter 5
compare them with :func:`paper_regions`, the inequalities of eqs. 32-33, 44 and 50 as printed.
"""
from __future__ import annotations

import numpy as np


def paper_regions(a, c, b, d, p) -> dict:
    """Paper A's case regions *as printed*, for the errata (boolean arrays, shape ``(...)``).

    ``eq32`` (CLF active, CBF inactive): ``a >= 0`` and ``(b.d) a < c (1/p + ||b||)``
    (norm not squared); ``eq33`` / ``eq50`` (both active): ``(b.d) c/a <= ||d||^2`` and
    ``b.d >= c/a (||b||^2 + 1/p)`` resp. ``c/a (||d||^2 + 1/p)``; ``eq44`` (CBF active, CLF
    inactive): ``c <= 0`` and ``(b.d) c > a ||d||^2``. Compare with :func:`cbfkit.clf_cbf.region_case`.
    """
    a, c, p = (np.asarray(v, dtype=float) for v in (a, c, p))
    b, d = np.asarray(b, dtype=float), np.asarray(d, dtype=float)
    bb, dd, bd = (b * b).sum(-1), (d * d).sum(-1), (b * d).sum(-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = c / a
        return dict(
            eq32=(a >= 0) & (bd * a < c * (1 / p + np.sqrt(bb))),
            eq33=(bd * r <= dd) & (bd >= r * (bb + 1 / p)),
            eq44=(c <= 0) & (bd * c > a * dd),
            eq50=(bd * r <= dd) & (bd >= r * (dd + 1 / p)),
        )
