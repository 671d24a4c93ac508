"""The relaxed CLF-CBF QP in closed form (paper A, section 3.3, eqs. 34-50, corrected).

For one state the controller solves, over ``u`` (m,) and the CLF slack ``delta``,

    min  1/2 ||u||^2 + 1/2 p delta^2
    s.t. L_fV + L_gV u + gamma(V) <= delta           (CLF, multiplier lambda1 >= 0)
         L_fh + L_gh u + alpha(h) >= 0               (CBF, multiplier lambda2 >= 0)

With ``a = L_fV + gamma(V)``, ``b = L_gV``, ``c = L_fh + alpha(h)``, ``d = L_gh`` the
Lagrangian is (paper eq. 34 with ``L_fh`` in the CBF term and ``delta`` for ``omega``)

    L = 1/2||u||^2 + 1/2 p delta^2 + lambda1 (a + b.u - delta) - lambda2 (c + d.u)

and the KKT conditions are ``u = -lambda1 b + lambda2 d``, ``p delta = lambda1``, primal
and dual feasibility and complementary slackness. The cost is strictly convex and the
constraints are linear, so whenever the QP is feasible it has exactly one solution and
the KKT conditions characterise it. The four active sets (paper "cases") hold on

    case 1 (none active)   a <= 0 and c >= 0                     u = 0, delta = 0
    case 2 (CLF only)      a > 0 and a (b.d) <= c (1/p + |b|^2)   u = -a b / (1/p + |b|^2)
    case 3 (CBF only)      c < 0 and a |d|^2 <= c (b.d)           u = -c d / |d|^2
    case 4 (both)          a |d|^2 > c (b.d) and a (b.d) > c (1/p + |b|^2)

The QP is infeasible exactly when ``d = 0`` and ``c < 0`` (no input changes ``h``-dot and
the CBF condition fails); this is reported as ``status == "infeasible"`` and case 0.

Case 4 is evaluated through the Schur complement on the CBF hyperplane,
``u = -c d/|d|^2 - lambda1 b_perp`` with ``b_perp = b - (b.d/|d|^2) d`` and
``lambda1 = a' / (1/p + |b_perp|^2)``, ``a' = a - c (b.d)/|d|^2``; this is algebraically the
paper's eq. 49 (Cramer's rule on eq. 46, determinant eq. 47,
``Delta = (b.d)^2 - (1/p + |b|^2)|d|^2 = -(|d|^2/p + |b|^2|d|^2 - (b.d)^2) < 0``) but has no
cancellation when ``b`` and ``d`` are (anti)parallel and ``p`` is large.

Everything is vectorised over leading (batch) dimensions. The tools that verify this solver
(random instance families, a parametrised cvxpy reference, KKT residuals, duality certificates,
a brute-force active-set enumeration and the sympy derivation of the four cases) are in
:mod:`cbfkit.analysis.qp_verification`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .errors import CbfkitError, InfeasibleError, as_array, check_positive
from .status import INFEASIBLE, OPTIMAL


CASE_NAMES = {0: "infeasible", 1: "none active", 2: "CLF active", 3: "CBF active", 4: "both active"}


@dataclass(frozen=True)
class CLFCBFSolution:
    """Solution of (a batch of) relaxed CLF-CBF QPs.

    Attributes
    ----------
    u : ``(..., m)``  control input
    delta : ``(...)``  CLF slack
    case : ``(...)`` int  active set: 1 none, 2 CLF, 3 CBF, 4 both, 0 infeasible
    lambda1, lambda2 : ``(...)``  KKT multipliers of the CLF and CBF constraints (>= 0)
    status : ``(...)`` str  ``"optimal"`` or ``"infeasible"``

    Infeasible entries (case 0) have ``u``, ``delta`` and the multipliers set to 0: they are
    not solutions; test ``feasible`` (or ``ok`` for the whole batch).
    """

    u: np.ndarray
    delta: np.ndarray
    case: np.ndarray
    lambda1: np.ndarray
    lambda2: np.ndarray
    status: np.ndarray

    @property
    def feasible(self) -> np.ndarray:
        return self.case > 0

    @property
    def ok(self) -> bool:
        return bool(np.all(self.case > 0))


class QPData(NamedTuple):
    """Inputs of :func:`clf_cbf_qp` for a batch: scalars ``(N,)``, vectors ``(N, m)``."""

    LfV: np.ndarray
    LgV: np.ndarray
    gamma_V: np.ndarray
    Lfh: np.ndarray
    Lgh: np.ndarray
    alpha_h: np.ndarray
    p: np.ndarray


def _check_p(p) -> np.ndarray:
    if np.ndim(p) == 0:
        return np.asarray(check_positive("p", p))
    try:
        pa = np.asarray(p, dtype=float)
    except (TypeError, ValueError):
        raise CbfkitError(f"p must be a real number or array, got {p!r}") from None
    bad = ~np.isfinite(pa) | (pa <= 0)
    if np.any(bad):
        raise CbfkitError(f"p must be finite and in (0, inf), got {pa[bad].ravel()[:3]!r} "
                          f"at {int(bad.sum())} entries")
    return pa


def _single(LfV, LgV, gamma_V, Lfh, Lgh, alpha_h, p, lgh_tol) -> CLFCBFSolution | None:
    """Scalar fast path of :func:`clf_cbf_qp` (same formulas, Python floats; ~20x faster per call).

    Returns ``None`` when an input needs the full validation (non-finite, bad p or lgh_tol,
    mismatched m), so the array path raises the proper error.
    """
    try:
        a = float(LfV) + float(gamma_V)
        c = float(Lfh) + float(alpha_h)
        p = float(p)
        b = [float(x) for x in LgV]
        d = [float(x) for x in Lgh]
        tol = float(lgh_tol)
    except (TypeError, ValueError):
        return None
    m = len(b)
    if (m == 0 or len(d) != m or not (p > 0) or p == np.inf or not (tol >= 0) or tol == np.inf
            or not all(math.isfinite(v) for v in [a, c, float(LfV), float(Lfh)] + b + d)):
        return None
    bb = sum(x * x for x in b)
    dd = sum(x * x for x in d)
    bd = sum(x * y for x, y in zip(b, d))
    if not (math.isfinite(bb) and math.isfinite(dd) and math.isfinite(bd)):
        return None                      # overflow: the array path raises the named error
    dzero = dd <= tol * tol if tol > 0 else dd == 0.0
    ip = 1.0 / p
    l1 = l2 = 0.0
    u = [0.0] * m
    if dzero and c < 0:
        case = 0
    elif a <= 0 and c >= 0:
        case = 1
    else:
        lam = a / (ip + bb)
        if a > 0 and c - lam * bd >= 0:
            case, l1 = 2, lam
            u = [-lam * x for x in b]
        else:
            t = bd / dd
            bp = [x - t * y for x, y in zip(b, d)]
            s = sum(x * y for x, y in zip(bp, d)) / dd
            bp = [x - s * y for x, y in zip(bp, d)]
            a_red = a - c * t
            case = 3 if a_red <= 0 else 4
            l1 = max(a_red, 0.0) / (ip + sum(x * x for x in bp))
            l2 = (l1 * bd - c) / dd
            k = c / dd
            u = [-k * y - l1 * x for x, y in zip(bp, d)]
    if not all(math.isfinite(v) for v in u + [l1, l2, l1 * ip]):
        return None
    return CLFCBFSolution(np.array(u), np.array(l1 * ip), np.array(case), np.array(l1), np.array(l2),
                          np.array(INFEASIBLE if case == 0 else OPTIMAL))


def _check_no_overflow(finite: np.ndarray) -> None:
    """The closed form squares ``L_gV`` and ``L_gh``: entries beyond ~1e154 overflow, and
    then no case (or status) can be trusted, so such data get a named error."""
    if not np.all(finite):
        raise CbfkitError(f"LgV and Lgh are too large for the closed form: |L_gV|^2, |L_gh|^2, "
                          f"L_gV . L_gh or the solution overflow to inf in floating point at "
                          f"{int(np.size(finite) - np.count_nonzero(finite))} batch entries "
                          "(entries must stay below ~1e154; rescale the problem)")


def clf_cbf_qp(LfV, LgV, gamma_V, Lfh, Lgh, alpha_h, p, *, lgh_tol: float = 0.0,
               on_infeasible: str = "status") -> CLFCBFSolution:
    """Closed-form solution of the relaxed CLF-CBF QP (paper A eqs. 34-50, corrected).

    Parameters
    ----------
    LfV : ``(...)``  drift Lie derivative of the CLF V
    LgV : ``(..., m)``  control Lie derivative of V
    gamma_V : ``(...)``  gamma(V(x)) (class-K function of V, already evaluated)
    Lfh : ``(...)``  drift Lie derivative of the barrier h
    Lgh : ``(..., m)``  control Lie derivative of h
    alpha_h : ``(...)``  alpha(h(x)) (extended class-K function of h, already evaluated)
    p : float or ``(...)``  slack weight, in (0, inf)
    lgh_tol : float  ``||L_gh|| <= lgh_tol`` counts as ``L_gh = 0`` (default: exactly 0)
    on_infeasible : ``"status"`` (report case 0) or ``"raise"`` (:class:`InfeasibleError`)

    Returns
    -------
    CLFCBFSolution
        with batch shape the broadcast of the scalar inputs and ``LgV.shape[:-1]``.
    """
    if (np.ndim(LgV) == 1 and np.ndim(Lgh) == 1 and on_infeasible == "status"
            and all(np.ndim(v) == 0 for v in (LfV, gamma_V, Lfh, alpha_h, p))):
        fast = _single(LfV, LgV, gamma_V, Lfh, Lgh, alpha_h, p, lgh_tol)
        if fast is not None:
            return fast
    LgV = np.asarray(as_array("LgV", LgV), dtype=float)
    Lgh = np.asarray(as_array("Lgh", Lgh), dtype=float)
    if LgV.ndim == 0 or Lgh.ndim == 0:
        raise CbfkitError(f"LgV and Lgh must have a trailing input axis (..., m), got shapes "
                          f"{LgV.shape} and {Lgh.shape}")
    if LgV.shape[-1] != Lgh.shape[-1] or LgV.shape[-1] < 1:
        raise CbfkitError(f"LgV and Lgh must have the same number m >= 1 of inputs, got "
                          f"{LgV.shape[-1]} and {Lgh.shape[-1]}")
    LfV = as_array("LfV", LfV)
    gamma_V = as_array("gamma_V", gamma_V)
    Lfh = as_array("Lfh", Lfh)
    alpha_h = as_array("alpha_h", alpha_h)
    p = _check_p(p)
    lgh_tol = check_positive("lgh_tol", lgh_tol, allow_zero=True)
    if on_infeasible not in ("status", "raise"):
        raise CbfkitError(f"on_infeasible must be 'status' or 'raise', got {on_infeasible!r}")
    try:
        shape = np.broadcast_shapes(LfV.shape, gamma_V.shape, Lfh.shape, alpha_h.shape, p.shape,
                                    LgV.shape[:-1], Lgh.shape[:-1])
    except ValueError:
        raise CbfkitError("inputs do not broadcast: LfV %s, LgV %s, gamma_V %s, Lfh %s, Lgh %s, "
                          "alpha_h %s, p %s" % (LfV.shape, LgV.shape, gamma_V.shape, Lfh.shape,
                                                Lgh.shape, alpha_h.shape, p.shape)) from None
    m = LgV.shape[-1]
    b = np.broadcast_to(LgV, shape + (m,))
    d = np.broadcast_to(Lgh, shape + (m,))
    a = np.broadcast_to(LfV + gamma_V, shape)                   # L_fV + gamma(V)
    c = np.broadcast_to(Lfh + alpha_h, shape)                   # L_fh + alpha(h)
    ip = np.broadcast_to(1.0 / p, shape)                        # p^{-1}

    bb = np.einsum("...i,...i->...", b, b)
    dd = np.einsum("...i,...i->...", d, d)
    bd = np.einsum("...i,...i->...", b, d)
    _check_no_overflow(np.isfinite(bb) & np.isfinite(dd) & np.isfinite(bd))
    dzero = (dd <= lgh_tol**2) if lgh_tol > 0 else (dd == 0.0)
    dds = np.where(dzero, 1.0, dd)

    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        # case 2, eq. 39: lambda1 = a / (p^-1 + |b|^2), u = -lambda1 b, delta = lambda1 / p
        lam1_2 = a / (ip + bb)
        c_at_u2 = c - lam1_2 * bd                               # CBF value at the case-2 input
        # cases 3-4 on the CBF hyperplane d.u = -c (eqs. 43, 46-49 via the Schur complement)
        t = bd / dds
        bperp = b - t[..., None] * d
        # second Gram-Schmidt pass ("twice is enough"): makes d.bperp ~ eps |d||bperp|, so the
        # CBF row stays active to round-off even when lambda1 |b| >> |u| (near-parallel b, d)
        bperp = bperp - (np.einsum("...i,...i->...", bperp, d) / dds)[..., None] * d
        bpp = np.einsum("...i,...i->...", bperp, bperp)         # |b|^2|d|^2-(b.d)^2 over |d|^2
        a_red = a - c * t                                       # a' = a - c (b.d)/|d|^2
        lam1_4 = np.maximum(a_red, 0.0) / (ip + bpp)
        lam2_34 = (lam1_4 * bd - c) / dds
        uh = -(c / dds)[..., None] * d

    infeasible = dzero & (c < 0)
    case1 = (a <= 0) & (c >= 0)
    case2 = ~case1 & (a > 0) & (c_at_u2 >= 0)
    rest = ~(infeasible | case1 | case2)
    case3 = rest & (a_red <= 0)
    case4 = rest & (a_red > 0)
    case = np.select([case1, case2, case3, case4], [1, 2, 3, 4], 0).astype(int)

    lam1 = np.select([case2, case4], [lam1_2, lam1_4], 0.0)
    lam2 = np.where(case3 | case4, lam2_34, 0.0)
    u2 = -lam1_2[..., None] * b
    u4 = uh - lam1_4[..., None] * bperp                          # = uh when case 3 (lam1_4 = 0)
    u = np.where(case2[..., None], u2, np.where((case3 | case4)[..., None], u4, 0.0))
    delta = lam1 * ip                                           # eq. 36: p delta = lambda1
    if on_infeasible == "raise" and np.any(infeasible):
        idx = tuple(int(i) for i in np.argwhere(infeasible)[0]) if shape else ()
        raise InfeasibleError(
            f"CLF-CBF QP infeasible at batch index {idx}: L_gh = 0 and L_fh + alpha(h) = "
            f"{float(c[idx]):.4g} < 0")
    _check_no_overflow(np.all(np.isfinite(u), axis=-1) & np.isfinite(lam1) & np.isfinite(lam2)
                       & np.isfinite(delta))
    status = np.where(infeasible, INFEASIBLE, OPTIMAL)
    return CLFCBFSolution(np.array(u), np.array(delta), case, np.array(lam1), np.array(lam2), status)


def region_case(a, c, b, d, p) -> np.ndarray:
    """Active case predicted by the region inequalities alone (no solve), for checking.

    ``a = L_fV + gamma(V)``, ``c = L_fh + alpha(h)``, ``b = L_gV``, ``d = L_gh``; the
    inequalities are those of the module docstring (the corrected eqs. 32-33, 44, 50).
    """
    a, c, p = (np.asarray(v, dtype=float) for v in (a, c, p))
    b, d = np.asarray(b, dtype=float), np.asarray(d, dtype=float)
    bb, dd, bd = (b * b).sum(-1), (d * d).sum(-1), (b * d).sum(-1)
    ip = 1.0 / p
    c1 = (a <= 0) & (c >= 0)
    c2 = ~c1 & (a > 0) & (a * bd <= c * (ip + bb))
    c3 = ~c1 & ~c2 & (dd > 0) & (c < 0) & (a * dd <= c * bd)
    c4 = ~c1 & ~c2 & (dd > 0) & (a * dd > c * bd) & (a * bd > c * (ip + bb))
    return np.select([c1, c2, c3, c4], [1, 2, 3, 4], 0)
