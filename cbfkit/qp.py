"""The CBF-QP: one entry point (:func:`cbf_qp`), its back ends and the row checks.

    u*(x) = argmin_u ||u - u_ref||^2   s.t.   a_i . u >= b_i  (i = 1..k),   u_min <= u <= u_max

with one row per barrier, ``a_i = L_g h_i(x)`` and ``b_i = -(L_f h_i(x) + alpha(h_i(x)))`` (the
CBF condition ``L_f h + L_g h u + alpha(h) >= 0``); for a barrier of relative degree 2 the same
row for ``psi = L_f h + alpha1 h`` (built by :class:`cbfkit.filters.SafetyFilter`). Without
input bounds and with at most two rows, and for two inputs with any rows and bounds
(:func:`_planar_m2`), the QP is solved in closed form by enumerating active sets (its KKT
conditions), on Python floats; otherwise (and where no closed-form candidate is certified) by
DAQP (a dual active-set QP solver) with cvxpy as the fallback. Every result carries a ``status``; an infeasible QP is reported as
``"infeasible"`` with ``u`` set to ``None``, never as NaN. :func:`cbf_qp_batch` and
:meth:`cbfkit.filters.SafetyFilter.batch` solve many instances at once (vectorised closed form).
``method="enumerate"`` is the exact active-set enumeration for one control with bounds or two
controls with any number of rows (the planar QP of the unicycle chapters).

Back ends: :func:`daqp_solve` (a general-Hessian DAQP solve) and :func:`cvxpy_solve` (one
cvxpy ``Problem.solve``) are the package's only calls into DAQP and cvxpy; both report a
status of :mod:`cbfkit.status` with the back end's own verdict in a separate message.

What "optimal" means (issue 25), for every method and the batch path: the point satisfies
every row to a tolerance relative to that row's own terms at the point (``|b_i| + sum_j
|a_ij| |u_j|``; the nominal input is not in the scale) and every bound in units of the bound
(:func:`row_violation`, :func:`satisfies_rows`; :data:`EXACT_RTOL` for the closed form and
the enumeration, :data:`DAQP_RTOL` for DAQP and cvxpy), and the KKT conditions hold
(:func:`_kkt_ok`, :func:`_daqp_kkt_ok`: stationarity with nonnegative multipliers, to
:data:`KKT_RTOL`). A back end's point that fails is polished (:func:`_polish`: an active-set
refinement in the original scaling), then retried scaled (cvxpy), and only then reported
``"optimal_inaccurate"`` or ``"solver_error"`` with the reason in ``message``. For one or two
inputs the QP has a finite candidate set, and floating point never has the last word: where
no float candidate is certified, where two nearly parallel or anti-parallel constraints hold
to round-off at the point (a thin wedge, whose exact tip may be far away), and where a back
end fails or claims infeasibility, :func:`_exact_result` decides in rational arithmetic
(``fractions.Fraction`` on the floats' exact values): the exact minimiser rounded to float64,
or ``"infeasible"`` only when the rows and bounds loosened by :data:`CERT_RTOL` of themselves
are still infeasible. ``tests/test_qp_differential.py`` checks all of it against an
independent exact reference (:func:`cbfkit.analysis.qp_verification.exact_cbf_qp`).

Speed (issue 12; ``scripts/bench_qp.py``): a :class:`cbfkit.filters.SafetyFilter` checks its
bounds, its system's linear form and its barriers' relative degrees once when it is built; per call,
float64 inputs of two controls (``m = 2``) take an unrolled float closed form for one or two
rows (for a linear system and one or two quadratic barriers, rows and QP in one pass) and the
planar closed form (:func:`_planar_m2`) with bounds or more rows, computing exactly what the
general float paths compute (the tests compare the bits), with the result's arrays built on
first read, and handing every other case (non-finite input, infeasible, extreme scales, thin
wedges) to the validated general path. Batches take one closed form for every ``m``
(:func:`_closed_form_batch`, in component form: the per-call path's candidates, arithmetic
and acceptance test, elementwise).
"""
from __future__ import annotations

import math
from fractions import Fraction
from dataclasses import dataclass, field, replace
from operator import le, mul
from typing import Callable

import numpy as np

from ._util import fields_equal
from .errors import CbfkitError, as_array, check_positive
from .status import INACCURATE, INFEASIBLE, OPTIMAL, SOLVER_ERROR
from ._optional import require


@dataclass(frozen=True)
class FilterResult:
    """Outcome of one safety-filter QP.

    Attributes
    ----------
    u : ``(m,)`` or ``None``  filtered input (``None`` if infeasible or failed; kept for
        ``"optimal_inaccurate"``, which is not ``ok``)
    status : ``"optimal" | "optimal_inaccurate" | "infeasible" | "solver_error"``
    active : ``(k,)`` bool  which CBF rows hold with equality
    multipliers : ``(k,)``  KKT multipliers of the CBF rows (>= 0)
    method : ``"closed_form" | "daqp" | "cvxpy" | "enumerate"``
    retries : number of solver attempts after the first (0 when the first was accepted; a
        rejected DAQP attempt counts as one; see :func:`_general` and :func:`_cvxpy`)
    message : why a result is not ``"optimal"`` (the back ends' own verdicts, or which test
        failed); ``""`` for an optimal result

    A result of the per-call closed form for two inputs builds its arrays ``active`` and
    ``multipliers`` when they are first read (the same values; then plain attributes).
    """

    u: np.ndarray | None
    status: str
    active: np.ndarray = field(default_factory=lambda: np.zeros(0, bool))
    multipliers: np.ndarray = field(default_factory=lambda: np.zeros(0))
    method: str = "closed_form"
    retries: int = 0
    message: str = ""

    @property
    def ok(self) -> bool:
        return self.status == OPTIMAL

    __eq__ = fields_equal        # field-wise, arrays by value (NaN == NaN); audit 3 finding 10


class _Built:
    """The fields ``active`` and ``multipliers`` of a :class:`FilterResult` from the per-call
    float closed forms (:func:`_pack_m2`, :func:`_planar_m2`), which hold ``_lazy = (builder,
    *floats)``: the array ``builder(name, *floats)`` is built when first read and stored in the instance (a non-data descriptor, so later reads,
    and every read of a result built with its arrays, are plain attribute reads)."""

    __slots__ = ("name",)

    def __init__(self, name: str):
        self.name = name

    def __get__(self, obj, cls=None):
        if obj is None:
            return self
        d = obj.__dict__
        try:
            lazy = d["_lazy"]
        except KeyError:
            raise AttributeError(self.name) from None
        v = d[self.name] = lazy[0](self.name, *lazy[1:])
        return v


def _closed_arrays(name: str, code: int, l0, l1, k: int) -> np.ndarray:
    """``active`` or ``multipliers`` of a closed-form result (:func:`_pack_m2`): the active code
    (-1 none, ``i`` row ``i`` alone, 2 both) and the rows' multipliers (``l0`` None: all zero)."""
    if name == "active":
        return _ACTIVE_BY_CODE[k][code].copy()
    return _ZEROS[k].copy() if l0 is None else _array([l0] if k == 1 else [l0, l1])


for _name in ("active", "multipliers"):
    setattr(FilterResult, _name, _Built(_name))
del _name


@dataclass(frozen=True)
class LinearAlpha:
    """Extended class-K function ``alpha(h) = gain * h`` (gain > 0, 1/s); a callable.

    A class rather than a closure so that a filter can see the gain and evaluate it on floats.
    """

    gain: float

    def __call__(self, h) -> np.ndarray:
        return self.gain * np.asarray(h, dtype=float)


def linear_alpha(gain: float) -> Callable[[np.ndarray], np.ndarray]:
    """Extended class-K function ``alpha(h) = gain * h`` (gain > 0, 1/s)."""
    return LinearAlpha(check_positive("alpha gain", gain))


def as_alpha(alpha) -> Callable[[np.ndarray], np.ndarray]:
    """Accept a positive number (linear class-K gain) or a callable."""
    return alpha if callable(alpha) else linear_alpha(alpha)


def cbf_rows(Lfh, Lgh, alpha_h) -> tuple[np.ndarray, np.ndarray]:
    """Rows ``A u >= b`` of ``L_f h + L_g h u + alpha(h) >= 0``.

    Parameters
    ----------
    Lfh : ``(k,)``, Lgh : ``(k, m)``, alpha_h : ``(k,)``
    """
    Lgh = np.atleast_2d(np.asarray(Lgh, dtype=float))
    b = -(np.atleast_1d(np.asarray(Lfh, dtype=float)) + np.atleast_1d(np.asarray(alpha_h, dtype=float)))
    return Lgh, b


#: relative tolerance of the exact (closed-form / enumeration) paths: a few hundred
#: round-offs of the row's own terms (see :func:`row_violation`)
EXACT_RTOL = 1e-13
#: relative and absolute (in units of ``u``, on unit-norm rows) tolerance accepted from an
#: iterative solver (CLARABEL's default feasibility tolerance is 1e-8)
SOLVER_RTOL = 1e-6
SOLVER_ATOL = 1e-7


def row_violation(u, A, b, u_min=None, u_max=None, *, u_ref=None, atol: float = 0.0) -> np.ndarray:
    """Violation of each row of ``A u >= b`` (then of ``u >= u_min``, ``u <= u_max``), relative
    to that row alone.

    For row ``i`` the violation ``max(b_i - a_i . u, 0)`` is divided by the row's own
    scale ``|b_i| + sum_j |a_ij| |u_j| + atol ||a_i||``: the size of the terms that make up the
    row at the point ``u`` (its componentwise backward error); a bound's violation by
    ``|lim| + |u_j| + atol`` (units of the bound). The nominal input is not in the scale (issue
    25: a large ``u_ref`` must not loosen the test); the keyword ``u_ref`` is accepted and ignored. The
    measure is invariant to multiplying a row by a positive constant, so one large or far
    row does not loosen the test of another. A zero row (``a_i = 0``) reads ``0 >= b_i``: its
    violation is 1 if ``b_i > 0``, else 0. ``atol`` (units of ``u``) is an absolute floor for
    iterative solvers whose tolerance is partly absolute (0 for the exact paths).

    Parameters
    ----------
    u : ``(m,)`` candidate, or ``(n, m)`` candidates (dense ``A`` only)
    A : ``(k, m)`` (dense or scipy.sparse), b : ``(k,)``; u_min, u_max : ``(m,)`` or None
    u_ref : ignored (kept for callers that pass it; see above)

    Returns
    -------
    ``(..., k + number of bounds)`` relative violations (0 where satisfied; inf for NaN)
    """
    u = np.asarray(u, dtype=float)
    m = u.shape[-1]
    w = np.abs(u)
    b = np.asarray(b, dtype=float).reshape(-1)
    if _issparse(A):
        parts = [(np.asarray(A @ u).reshape(-1) - b,
                  np.abs(b) + np.asarray(abs(A) @ w).reshape(-1) + atol * _row_norms(A))]
    else:
        A = np.asarray(A, dtype=float).reshape(-1, m)
        parts = [(u @ A.T - b, np.abs(b) + w @ np.abs(A).T + atol * _row_norms(A))]
    for v, sign in ((u_min, 1.0), (u_max, -1.0)):
        if v is not None:
            lim = np.broadcast_to(np.asarray(v, float), (m,))
            parts.append((sign * (u - lim), np.abs(lim) + w + atol))
    slack = np.concatenate([np.broadcast_to(p[0], u.shape[:-1] + p[0].shape[-1:]) for p in parts], axis=-1)
    scale = np.concatenate([np.broadcast_to(p[1], u.shape[:-1] + p[1].shape[-1:]) for p in parts], axis=-1)
    viol = np.maximum(-slack, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.where(viol > 0, viol / np.where(scale > 0, scale, 1.0), 0.0)
    rel = np.where((viol > 0) & ~(scale > 0), np.inf, rel)
    return np.where(np.isnan(slack), np.inf, rel)


def satisfies_rows(u, A, b, u_min=None, u_max=None, *, u_ref=None, rtol: float = EXACT_RTOL,
                   atol: float = 0.0) -> bool:
    """True if ``u`` satisfies every row to the relative tolerance ``rtol`` of :func:`row_violation`.

    The feasibility half of the acceptance rule of every QP path of the package (closed form,
    DAQP, cvxpy, OSQP, the planar enumeration, the scalar box QP): a result is reported
    ``"optimal"`` only if it passes (and, for the iterative back ends, the KKT test; see the
    module docstring).
    """
    if u is None or not np.all(np.isfinite(u)):
        return False
    v = row_violation(u, A, b, u_min, u_max, u_ref=u_ref, atol=atol)
    return bool(np.all(v <= rtol))


def _issparse(A) -> bool:
    return hasattr(A, "tocsr") and hasattr(A, "nnz")


def _row_norms(A: np.ndarray) -> np.ndarray:
    """Euclidean norm of each row without overflow or underflow (rows of any scale)."""
    if _issparse(A):
        return np.sqrt(np.asarray(A.multiply(A).sum(axis=1), dtype=float).reshape(-1))
    A = np.asarray(A, dtype=float)
    s = np.abs(A).max(axis=1, initial=0.0) if A.size else np.zeros(A.shape[0])
    safe = np.where(s > 0, s, 1.0)
    return s * np.sqrt(np.einsum("ij,ij->i", A / safe[:, None], A / safe[:, None]))


def _rows_ok(u: list, A: list, b: list, uref: list, rtol: float = EXACT_RTOL,
             lo: list | None = None, hi: list | None = None) -> bool:
    """:func:`satisfies_rows` (``atol = 0``) on Python floats: the same relative measure of
    :func:`row_violation` per row ``a . u >= b`` and per bound, with ``w = |u|`` (``uref`` is
    not in the scale; the argument is kept for the callers); also requires ``u`` finite. (The per-call paths use it because a numpy
    evaluation on 1-5 rows costs more than the whole QP; ``tests/test_qp_fast.py`` checks it
    against :func:`satisfies_rows`.)"""
    t = sum(u)
    if t - t != 0.0 and not all(-math.inf < x < math.inf for x in u):   # some entry inf or NaN
        return False
    w = None
    for a, bi in zip(A, b):
        slack = sum(map(mul, a, u)) - bi
        if slack >= 0.0:
            continue
        if slack != slack or slack == -math.inf:
            return False
        if w is None:
            w = [abs(x) for x in u]
        if not -slack <= rtol * (abs(bi) + sum(map(mul, map(abs, a), w))):
            return False
    return lo is None and hi is None or _bounds_ok(u, uref, rtol, lo, hi)


def _bounds_ok(u: list, uref: list, rtol: float, lo: list | None, hi: list | None) -> bool:
    """``lo <= u <= hi`` componentwise to ``rtol`` relative to ``|lim| + |u|`` (units of the
    bound; a bound of None is absent); the bound half of :func:`_rows_ok` and
    :func:`_rows_ok_active` (``uref`` unused)."""
    for lim, sign in ((lo, 1.0), (hi, -1.0)):
        if lim is None:
            continue
        for x, y in zip(u, lim):
            slack = sign * (x - y)
            if slack < 0.0 and not -slack <= rtol * (abs(y) + abs(x)):
                return False
    return True


# --------------------------------------------------------------------------- exact small QPs
# For m = 1 and m = 2 the QP has a finite candidate set (u_ref, the projection on each
# constraint's line, each vertex of two lines): solved here in rational arithmetic
# (fractions.Fraction, exact on float data), the arbiter of every path where floating point
# cannot decide (nearly parallel or anti-parallel rows, the wedge tip, a point that no float
# candidate certifies, an infeasibility). Only those rare cases pay for it (~0.1-2 ms).

#: rows whose angle has ``sin^2 <= NEAR_PARALLEL`` (``(a x c)^2 <= NEAR_PARALLEL |a|^2 |c|^2``)
#: are "nearly parallel": where both hold with equality to round-off, round-off can hide that
#: the exact feasible set is a thin wedge whose tip is far away (issue 25, finding 4); such a
#: point is not accepted from floating point (a row within ``EXACT_RTOL`` moves a vertex of two
#: lines at angle ``theta`` by ``EXACT_RTOL / sin(theta) <= 1e-9`` relative)
NEAR_PARALLEL = 1e-8
#: an ``"infeasible"`` verdict must survive loosening every row and bound by this much of
#: itself (``b_i - CERT_RTOL |b_i|``, ``u_min - CERT_RTOL |u_min|``, ``u_max + CERT_RTOL |u_max|``)
CERT_RTOL = 1e-9
_EPS = 2.220446049250313e-16
#: a two-rows vertex from the Gram matrix is refined once where ``det G < _REFINE G_00 G_11``
#: (``sin^2`` of the rows' angle below 1e-4: there its error ``eps / sin^2`` would exceed 1e-12)
_REFINE = 1e-4
#: a row is "borderline" at a point where its slack is below this many of its own terms
_BORDER = 8 * _EPS


def _as_rows(A: list, b: list, lo: list | None, hi: list | None, m: int) -> list:
    """The rows ``(a, b)`` and then the finite bounds as rows (``u_j >= lo_j``: ``e_j``;
    ``u_j <= hi_j``: ``-e_j . u >= -hi_j``), Python floats."""
    C = [(a, bi) for a, bi in zip(A, b)]
    for lim, sg in ((lo, 1.0), (hi, -1.0)):
        if lim is not None:
            for j, v in enumerate(lim):
                if -math.inf < v < math.inf:
                    e = [0.0] * m
                    e[j] = sg
                    C.append((e, sg * v))
    return C


def _exact_kkt(u_ref: list, C: list, loosen: bool = False):
    """The exact minimiser of ``||u - u_ref||^2`` s.t. ``a . u >= b`` for ``(a, b)`` in ``C``
    (``m = 1`` or ``2``; rational arithmetic on the floats' exact values), or None if infeasible.

    A candidate is returned as soon as it is feasible and its multipliers are >= 0 (the KKT
    conditions, sufficient for this strictly convex QP): ``u_ref``; the projection on one line
    (multiplier ``(b - a . u_ref) / |a|^2 > 0``); the vertex of two non-parallel lines (its two
    multipliers by Cramer's rule). The optimum is always one of them (its active normals span a
    cone that ``u* - u_ref`` lies in, which at most ``m`` independent normals of it also span).
    ``loosen``: every ``b`` lowered by ``CERT_RTOL |b|`` (the certificate test).

    Returns ``(u, S, lam)``: Fractions, the indices of the active set used, its multipliers.
    """
    Fr = Fraction
    tol = Fr(CERT_RTOL) if loosen else 0
    F = []
    for a, bi in C:
        fb = Fr(bi)
        F.append(([Fr(x) for x in a], fb - tol * abs(fb) if loosen else fb))
    ur = [Fr(x) for x in u_ref]

    def feasible(u):
        for a, bi in F:
            if sum([x * y for x, y in zip(a, u)]) < bi:
                return False
        return True

    if feasible(ur):
        return ur, (), []
    for i, (a, bi) in enumerate(F):
        n2 = sum([x * x for x in a])
        if n2:
            lam = (bi - sum([x * y for x, y in zip(a, ur)])) / n2
            if lam > 0:
                u = [x + lam * y for x, y in zip(ur, a)]
                if feasible(u):
                    return u, (i,), [lam]
    if len(ur) == 2:
        for i in range(len(F)):
            (p0, p1), bp = F[i]
            for j in range(i + 1, len(F)):
                (q0, q1), bq = F[j]
                det = p0 * q1 - p1 * q0
                if not det:
                    continue
                u = [(bp * q1 - p1 * bq) / det, (p0 * bq - q0 * bp) / det]
                d0, d1 = u[0] - ur[0], u[1] - ur[1]          # [p q] (li, lj) = u - u_ref
                li, lj = (d0 * q1 - q0 * d1) / det, (p0 * d1 - d0 * p1) / det
                if li >= 0 and lj >= 0 and feasible(u):
                    return u, (i, j), [li, lj]
    return None


def _exact_result(u_ref: list, A: list, b: list, lo: list | None, hi: list | None, method: str,
                  retries: int = 0, why: str = "") -> FilterResult:
    """:func:`_exact_kkt` on the CBF-QP (``m <= 2``) as a :class:`FilterResult`: ``"optimal"``
    with the exact minimiser rounded to float64 (and its rows' multipliers); ``"infeasible"``
    only when the rows and bounds loosened by :data:`CERT_RTOL` are still infeasible; else
    (infeasible only by less than that) ``"optimal_inaccurate"`` with the loosened problem's
    minimiser. ``why``: what sent the QP here (put in ``message`` of a non-optimal result)."""
    m, k = len(u_ref), len(A)
    C = _as_rows(A, b, lo, hi, m)
    sol = _exact_kkt(u_ref, C)
    status, note = OPTIMAL, ""
    if sol is None:
        sol = _exact_kkt(u_ref, C, loosen=True)
        if sol is None:
            return FilterResult(None, INFEASIBLE, np.zeros(k, bool), np.full(k, np.nan), method, retries,
                                (why + "; " if why else "") + "exact enumeration (rational arithmetic): certified "
                                f"infeasible, also with every row and bound loosened by {CERT_RTOL:g} of itself")
        status = INACCURATE
        note = (f"exact enumeration: infeasible, but feasible with every row and bound loosened by {CERT_RTOL:g} "
                "of itself: the point is that problem's minimiser")
    u, S, lam = sol
    try:
        uf = [float(x) for x in u]
    except OverflowError:
        uf = [math.inf]
    if not all(-math.inf < x < math.inf for x in uf):
        return FilterResult(None, SOLVER_ERROR, np.zeros(k, bool), np.full(k, np.nan), method, retries,
                            "exact enumeration: the minimiser overflows float64")
    mult = [0.0] * k
    for i, l in zip(S, lam):
        if i < k:
            mult[i] = float(l)
    msg = "; ".join(x for x in (why, note) if x) if status != OPTIMAL else ""
    return FilterResult(np.array(uf), status, np.array(_active_rows(uf, A, b), bool), np.array(mult, float),
                        method, retries, msg)


def _suspect(u: list, C: list, band: float) -> bool:
    """True if two constraints of ``C`` that hold at ``u`` with a slack below ``band`` of
    their own terms are nearly parallel (:data:`NEAR_PARALLEL`; ``m = 2``): there floating
    point cannot tell the exact minimiser (a thin wedge; see :func:`_exact_kkt`)."""
    if len(u) != 2:
        return False
    u0, u1 = u
    near = []
    for (a0, a1), bi in C:
        s = (a0 * u0 + a1 * u1) - bi
        if s <= band * (abs(bi) + abs(a0 * u0) + abs(a1 * u1)):
            near.append((a0, a1))
    for i in range(len(near)):
        p0, p1 = near[i]
        for q0, q1 in near[i + 1:]:
            if _near_parallel(p0, p1, q0, q1):
                return True
    return False


def _near_parallel(p0: float, p1: float, q0: float, q1: float) -> bool:
    """``sin^2`` of the angle of two rows of ``m = 2`` at most :data:`NEAR_PARALLEL` (rows
    scaled to their largest entry first: no overflow or underflow; a zero row is not parallel)."""
    sp, sq = max(abs(p0), abs(p1)), max(abs(q0), abs(q1))
    if not (0.0 < sp < math.inf and 0.0 < sq < math.inf):
        return False
    p0, p1, q0, q1 = p0 / sp, p1 / sp, q0 / sq, q1 / sq
    cr = p0 * q1 - p1 * q0
    return cr * cr <= NEAR_PARALLEL * (p0 * p0 + p1 * p1) * (q0 * q0 + q1 * q1)


def _candidates(u_ref: list, A: list, viol: list, b: list, near: bool = False):
    """KKT candidates of ``min ||u - u_ref||^2 s.t. A u >= b`` for ``k <= 2`` rows (Python
    floats; ``viol = b - A u_ref``), in order: each violated row alone active (projection on its
    line), then both rows active (``G lam = viol``, ``G = A A^T``; not for ``near`` rows, see
    :func:`_near2`; where ``det G < _REFINE G_00 G_11`` refined by one step ``G d = b - A u``,
    which makes the vertex accurate to ``eps / sin(angle)``, not ``eps / sin^2``). Returns a list of ``(u, active, multipliers)`` with ``active`` -1 (none),
    ``i`` (row ``i`` alone) or 2 (both)."""
    k = len(A)
    out = []
    G = [sum(map(mul, a, a)) for a in A]
    for i in range(k):
        n2 = G[i]
        if viol[i] <= 0 or not (1e-300 < n2 < math.inf):
            continue
        lam = viol[i] / n2               # u = u_ref + lam_i a_i, lam_i = viol_i / ||a_i||^2
        out.append(([x + lam * y for x, y in zip(u_ref, A[i])], i,
                    [lam] if k == 1 else [lam, 0.0] if i == 0 else [0.0, lam]))
    if k == 2 and not near:
        g00, g11 = G
        g01 = sum(map(mul, A[0], A[1]))
        det = g00 * g11 - g01 * g01
        if -math.inf < det < math.inf and det > 1e-14 * g00 * g11:
            l0 = (g11 * viol[0] - g01 * viol[1]) / det
            l1 = (g00 * viol[1] - g01 * viol[0]) / det
            if l0 >= 0 and l1 >= 0:
                u = [x + l0 * y + l1 * z for x, y, z in zip(u_ref, A[0], A[1])]
                if det < _REFINE * g00 * g11:    # one refinement step on the rows' residual
                    r0, r1 = [bi - sum(map(mul, a, u)) for a, bi in zip(A, b)]
                    d0, d1 = (g11 * r0 - g01 * r1) / det, (g00 * r1 - g01 * r0) / det
                    u = [x + d0 * y + d1 * z for x, y, z in zip(u, A[0], A[1])]
                    l0, l1 = l0 + d0, l1 + d1
                out.append((u, 2, [l0, l1]))
    return out


def _row_norm(a: list) -> float:
    """Euclidean norm of one row without overflow or underflow (``math.hypot``)."""
    return math.hypot(*a)


def _near2(A: list) -> bool:
    """Two rows (any ``m``) nearly parallel or anti-parallel: ``sin^2`` of their angle at most
    :data:`NEAR_PARALLEL` (:func:`_near_parallel` for ``m = 2``; always for ``m = 1``; the
    Gram determinant of the rows scaled to their largest entry otherwise). A zero row is not."""
    a, c = A
    if len(a) == 2:
        return _near_parallel(a[0], a[1], c[0], c[1])
    sa, sc = max(map(abs, a)), max(map(abs, c))
    if not (0.0 < sa < math.inf and 0.0 < sc < math.inf):
        return False
    if len(a) == 1:
        return True
    a, c = [x / sa for x in a], [x / sc for x in c]
    g00, g11, g01 = sum(map(mul, a, a)), sum(map(mul, c, c)), sum(map(mul, a, c))
    return g00 * g11 - g01 * g01 <= NEAR_PARALLEL * g00 * g11


def _clear(u: list, a: list, bi: float) -> bool:
    """Row ``a . u >= b`` holds at ``u`` with a slack of at least :data:`_BORDER` of its own
    terms (so also in exact arithmetic)."""
    return sum(map(mul, a, u)) - bi >= _BORDER * (abs(bi) + sum([abs(x * y) for x, y in zip(a, u)]))


def _closed_form_floats(u_ref: list, A: list, b: list):
    """Active-set enumeration for at most two rows (the KKT conditions), on Python floats.

    Returns ``(u, active, multipliers)`` (``active``: -1 none, ``i`` row ``i`` alone, 2 both)
    or ``None`` when no candidate is certified (the caller then decides exactly,
    :func:`_exact_result`, or reports it). Every candidate is accepted only if it satisfies
    each row to a tolerance relative to that row at the candidate (:func:`_rows_ok`, the float
    form of :func:`satisfies_rows`, with :data:`EXACT_RTOL`). The candidates are formed first
    from the rows as given, then, if none passes (rows of extreme scale: overflow, underflow or
    round-off), from the rows scaled to unit norm (same feasible set). Two nearly parallel rows
    (:func:`_near2`) give no two-rows candidate, and a candidate is accepted there only where
    the row it does not project on holds clearly (:func:`_clear`; ``u_ref``: one of the two):
    otherwise the tip of a thin wedge may be the minimiser (issue 25, finding 4). A zero row
    ``0 >= b_i`` with ``b_i > 0`` is infeasible.
    """
    # u_ref itself: the row check of _rows_ok with w = |u_ref| (u_ref is finite), computing
    # viol = b - A u_ref = -slack on the way (a zero row with b_i > 0 never passes: violation 1)
    k = len(A)
    viol, feasible = [], True
    for a, bi in zip(A, b):
        v = bi - sum(map(mul, a, u_ref))
        viol.append(v)
        if (v > 0.0 or v != v) and feasible:
            feasible = v != math.inf and v <= EXACT_RTOL * (abs(bi) + sum(map(mul, map(abs, a), map(abs, u_ref))))
    near = k == 2 and _near2(A)
    if feasible and not (near and not _clear(u_ref, A[0], b[0]) and not _clear(u_ref, A[1], b[1])):
        return u_ref, -1, [0.0] * k
    for a, bi in zip(A, b):
        if bi > 0 and not any(a):
            return None
    for u, act, mu in _candidates(u_ref, A, viol, b, near):
        if _rows_ok(u, A, b, u_ref) and not (near and act < 2 and not _clear(u, A[1 - act], b[1 - act])):
            return u, act, mu
    sc = [_row_norm(a) or 1.0 for a in A]
    As = [[x / s for x in a] for a, s in zip(A, sc)]
    bs = [bi / s for bi, s in zip(b, sc)]
    for u, act, mu in _candidates(u_ref, As, [bi - sum(map(mul, a, u_ref)) for a, bi in zip(As, bs)], bs, near):
        if _rows_ok(u, A, b, u_ref) and not (near and act < 2 and not _clear(u, A[1 - act], b[1 - act])):
            return u, act, [x / s for x, s in zip(mu, sc)]
    return None


_INF = math.inf


def _ok_row(s: float, bi: float, a0: float, a1: float, w0: float, w1: float) -> bool:
    """One row of :func:`_rows_ok` for ``m = 2`` (slack ``s = a . u - b`` < 0, ``w`` as there)."""
    return s == s and s != -_INF and -s <= EXACT_RTOL * (abs(bi) + (abs(a0) * w0 + abs(a1) * w1))


def _closed_form_m2(u0: float, u1: float, A: list, b: list) -> FilterResult | None:
    """:func:`_closed_form_floats` for ``m = 2`` and ``k = 1`` or ``2`` rows, unrolled: the same
    candidates in the same order, the same arithmetic (so the same bits) and the same
    acceptance test, packed as :func:`_pack_closed` does. Returns ``None`` when the unrolled
    first stage decides nothing: some ``b_i - a_i . u_ref`` is not finite (so some input is NaN
    or inf, or the products overflow), or no candidate passes (an infeasible QP, a zero row,
    extreme scales); the caller then takes the validated path (:func:`_closed_form_floats`,
    which also decides infeasibility, or the named error). The work is done by :func:`_cf1`
    (one row) and :func:`_cf2` (two rows) on the rows' floats."""
    if len(A) == 1:
        (a0, a1), = A
        return _cf1(u0, u1, a0, a1, b[0])
    (a0, a1), (c0, c1) = A
    b0, b1 = b
    return _cf2(u0, u1, a0, a1, b0, c0, c1, b1)


def _cf1(u0: float, u1: float, a0: float, a1: float, b0: float) -> FilterResult | None:
    """:func:`_closed_form_m2` for the one row ``a0 u0 + a1 u1 >= b0``."""
    au0, au1 = abs(u0), abs(u1)
    v = b0 - (a0 * u0 + a1 * u1)
    if not -_INF < v < _INF:
        return None
    if v <= 0.0 or v <= EXACT_RTOL * (abs(b0) + (abs(a0) * au0 + abs(a1) * au1)):
        return _pack_m2(u0, u1, -1, None, None, 1)
    n2 = a0 * a0 + a1 * a1
    if not 1e-300 < n2 < _INF:
        return None
    lam = v / n2
    x0, x1 = u0 + lam * a0, u1 + lam * a1
    if not (-_INF < x0 < _INF and -_INF < x1 < _INF):
        return None
    s = (a0 * x0 + a1 * x1) - b0
    if s >= 0.0 or _ok_row(s, b0, a0, a1, abs(x0), abs(x1)):
        return _pack_m2(x0, x1, 0, lam, None, 1)
    return None


def _cf2(u0: float, u1: float, a0: float, a1: float, b0: float, c0: float, c1: float,
         b1: float) -> FilterResult | None:
    """:func:`_closed_form_m2` for the two rows ``a . u >= b0``, ``c . u >= b1`` (the decisions of
    :func:`_closed_form_floats`, nearly parallel rows included, in the same order)."""
    au0, au1 = abs(u0), abs(u1)
    v0 = b0 - (a0 * u0 + a1 * u1)
    v1 = b1 - (c0 * u0 + c1 * u1)
    if not (-_INF < v0 < _INF and -_INF < v1 < _INF):
        return None
    near = None                                 # _near_parallel of the rows, when first needed
    if ((v0 <= 0.0 or v0 <= EXACT_RTOL * (abs(b0) + (abs(a0) * au0 + abs(a1) * au1)))
            and (v1 <= 0.0 or v1 <= EXACT_RTOL * (abs(b1) + (abs(c0) * au0 + abs(c1) * au1)))):
        if (-v0 >= _BORDER * (abs(b0) + (abs(a0 * u0) + abs(a1 * u1)))
                or -v1 >= _BORDER * (abs(b1) + (abs(c0 * u0) + abs(c1 * u1)))
                or not _near_parallel(a0, a1, c0, c1)):
            return _pack_m2(u0, u1, -1, None, None, 2)
        near = True
    n0, n1 = a0 * a0 + a1 * a1, c0 * c0 + c1 * c1
    if v0 > 0 and 1e-300 < n0 < _INF:           # row 0 alone
        lam = v0 / n0
        x0, x1 = u0 + lam * a0, u1 + lam * a1
        if _ok2(x0, x1, au0, au1, a0, a1, b0, c0, c1, b1):
            if ((c0 * x0 + c1 * x1) - b1 >= _BORDER * (abs(b1) + (abs(c0 * x0) + abs(c1 * x1)))
                    or not (near if near is not None else _near_parallel(a0, a1, c0, c1))):
                return _pack_m2(x0, x1, 0, lam, 0.0, 2)
            near = True
    if v1 > 0 and 1e-300 < n1 < _INF:           # row 1 alone
        lam = v1 / n1
        x0, x1 = u0 + lam * c0, u1 + lam * c1
        if _ok2(x0, x1, au0, au1, a0, a1, b0, c0, c1, b1):
            if ((a0 * x0 + a1 * x1) - b0 >= _BORDER * (abs(b0) + (abs(a0 * x0) + abs(a1 * x1)))
                    or not (near if near is not None else _near_parallel(a0, a1, c0, c1))):
                return _pack_m2(x0, x1, 1, 0.0, lam, 2)
            near = True
    if near if near is not None else _near_parallel(a0, a1, c0, c1):
        return None                             # no two-rows candidate: the exact path decides
    g01 = a0 * c0 + a1 * c1
    det = n0 * n1 - g01 * g01
    if -_INF < det < _INF and det > 1e-14 * n0 * n1:
        l0 = (n1 * v0 - g01 * v1) / det
        l1 = (n0 * v1 - g01 * v0) / det
        if l0 >= 0 and l1 >= 0:
            x0, x1 = u0 + l0 * a0 + l1 * c0, u1 + l0 * a1 + l1 * c1
            if det < _REFINE * n0 * n1:         # one refinement step (as _candidates)
                r0, r1 = b0 - (a0 * x0 + a1 * x1), b1 - (c0 * x0 + c1 * x1)
                d0, d1 = (n1 * r0 - g01 * r1) / det, (n0 * r1 - g01 * r0) / det
                x0, x1 = x0 + d0 * a0 + d1 * c0, x1 + d0 * a1 + d1 * c1
                l0, l1 = l0 + d0, l1 + d1
            if _ok2(x0, x1, au0, au1, a0, a1, b0, c0, c1, b1):
                return _pack_m2(x0, x1, 2, l0, l1, 2)
    return None


def _ok2(x0, x1, au0, au1, a0, a1, b0, c0, c1, b1) -> bool:
    """:func:`_rows_ok` (:data:`EXACT_RTOL`) of the candidate ``x`` on two rows, ``m = 2``."""
    if not (-_INF < x0 < _INF and -_INF < x1 < _INF):
        return False
    s0 = (a0 * x0 + a1 * x1) - b0
    s1 = (c0 * x0 + c1 * x1) - b1
    if s0 >= 0.0 and s1 >= 0.0:
        return True
    w0, w1 = abs(x0), abs(x1)
    return (s0 >= 0.0 or _ok_row(s0, b0, a0, a1, w0, w1)) and (s1 >= 0.0 or _ok_row(s1, b1, c0, c1, w0, w1))


_ACTIVE = {key: np.array(v, bool) for key, v in {
    (1, -1): (False,), (1, 0): (True,), (2, -1): (False, False), (2, 0): (True, False),
    (2, 1): (False, True), (2, 2): (True, True), (0, -1): ()}.items()}   # templates, copied per result
_new_result = object.__new__
_CERTIFIED = ("closed form: certified infeasible (a zero row with b > 0, or two anti-parallel rows whose "
              "half-spaces do not meet)")


def _pack_closed(sol, k: int) -> FilterResult:
    """A :class:`FilterResult` from :func:`_closed_form_floats` (built without the frozen
    dataclass's per-field ``__setattr__``: the per-call cost of the fast path)."""
    r = _new_result(FilterResult)
    if sol is None:
        r.__dict__.update(u=None, status=INFEASIBLE, active=np.zeros(k, bool), multipliers=np.full(k, np.nan),
                          method="closed_form", retries=0, message=_CERTIFIED)
    else:
        r.__dict__.update(u=np.array(sol[0]), status=OPTIMAL, active=_ACTIVE[k, sol[1]].copy(),
                          multipliers=np.array(sol[2]), method="closed_form", retries=0)
    return r


_ZEROS = {k: np.zeros(k) for k in range(3)}
#: ``_ACTIVE_BY_CODE[k][code]``: the templates of ``_ACTIVE`` indexed by the active code (-1 last)
_ACTIVE_BY_CODE = {1: [_ACTIVE[1, 0], _ACTIVE[1, -1]],
                   2: [_ACTIVE[2, 0], _ACTIVE[2, 1], _ACTIVE[2, 2], _ACTIVE[2, -1]]}
_array = np.array
_empty = np.empty


def _pack_m2(x0: float, x1: float, code: int, l0: float | None, l1: float | None, k: int) -> FilterResult:
    """:func:`_pack_closed` for ``m = 2``: the point ``(x0, x1)``, the active code, the multipliers
    ``l0`` (and ``l1`` for ``k = 2``; ``l0`` None: all zero); ``method`` and ``retries`` are the
    class defaults ``"closed_form"`` and 0. The arrays ``active`` and ``multipliers`` are built
    when first read (:class:`_Built`): the same values, without the cost of two small arrays
    per call when a caller reads only ``u`` or ``ok``."""
    r = _new_result(FilterResult)
    d = r.__dict__
    u = d["u"] = _empty(2)                        # (two item stores: faster than np.array of a list)
    u[0] = x0
    u[1] = x1
    d["status"] = OPTIMAL
    d["_lazy"] = (_closed_arrays, code, l0, l1, k)
    return r


def _certified_infeasible(A: list, b: list) -> bool:
    """The infeasibilities of at most two rows without bounds: a zero row ``0 . u >= b_i`` with
    ``b_i > 0``, or two rows anti-parallel to round-off (unit rows with ``|a_0/|a_0| + a_1/|a_1||
    <= 8 eps``, i.e. ``a_1 = -c a_0`` computed in floating point) whose half-spaces do not meet,
    ``b_0/|a_0| + b_1/|a_1| > 0``. (Rows further from anti-parallel always meet.)"""
    if any(bi > 0 and not any(a) for a, bi in zip(A, b)):
        return True
    if len(A) != 2:
        return False
    a, c = A
    na, nc = _row_norm(a), _row_norm(c)
    if not (0.0 < na < math.inf and 0.0 < nc < math.inf):
        return False
    if _row_norm([x / na + y / nc for x, y in zip(a, c)]) > 8 * 2.220446049250313e-16:
        return False
    return b[0] / na + b[1] / nc > 0


def _closed_or_general(u_ref: list, A: list, b: list, method: str) -> FilterResult:
    """The float closed form (at most two rows, no bounds), packed as a :class:`FilterResult`.

    When no float candidate is certified (:func:`_closed_form_floats`: an infeasible QP, nearly
    parallel rows at a borderline point, extreme scales, a large ``u_ref`` whose projection
    loses the row to cancellation), an active-set refinement from ``u_ref`` (:func:`_polish`,
    rows and KKT certified) is tried, then the QP is decided exactly for ``m <= 2``
    (:func:`_exact_result`: the exact minimiser, or ``"infeasible"`` with a certificate that
    survives loosening the rows by :data:`CERT_RTOL`). For ``m > 2`` a zero row with ``b > 0``
    or two rows anti-parallel to round-off whose half-spaces do not meet certify
    infeasibility (:func:`_certified_infeasible`); otherwise ``method="auto"`` hands the QP to
    DAQP and cvxpy (:func:`_general`) and ``method="closed_form"`` reports ``"solver_error"``.
    """
    sol = _closed_form_floats(u_ref, A, b)
    if sol is not None:
        return _pack_closed(sol, len(A))
    if not any(bi > 0 and not any(a) for a, bi in zip(A, b)):
        # an active-set refinement from u_ref (a large u_ref's projection loses its row to
        # cancellation; the refinement step on the row's residual restores it)
        pol = _polish(u_ref, A, b, None, None, u_ref)
        if pol is not None and not (len(u_ref) == 2 and len(A) == 2 and _suspect(pol[0].tolist(), list(zip(A, b)), 1e-8)):
            return FilterResult(pol[0], OPTIMAL, pol[2], pol[1])
    if len(u_ref) <= 2:
        return _exact_result(u_ref, A, b, None, None, "closed_form",
                             why="closed form: no float candidate is certified")
    if _certified_infeasible(A, b):
        return _pack_closed(sol, len(A))
    if method == "auto":
        return _general(u_ref, A, b, None, None, len(u_ref), "daqp", None, None)
    k = len(A)
    return FilterResult(None, SOLVER_ERROR, np.zeros(k, bool), np.full(k, np.nan), "closed_form",
                        message="closed form: no candidate passes the row test and no infeasibility certificate "
                                "applies (method='auto' hands such a QP to DAQP and cvxpy)")


def _closed_form(u_ref: np.ndarray, A: np.ndarray, b: np.ndarray, method: str = "auto") -> FilterResult:
    """:func:`_closed_or_general` on validated arrays."""
    return _closed_or_general(u_ref.tolist(), A.tolist(), b.tolist(), method)


def _dot_c(x: list, y: list):
    """``sum_j x_j y_j`` over lists of ``(n,)`` component arrays (no reduction over a tiny axis)."""
    s = x[0] * y[0]
    for p, q in zip(x[1:], y[1:]):
        s = s + p * q
    return s


def _near2_c(a: list, c: list) -> np.ndarray:
    """:func:`_near2` per instance on component arrays (rows ``a``, ``c``: ``m`` arrays ``(n,)``
    each), elementwise the same arithmetic (so the same decisions)."""
    with np.errstate(invalid="ignore", over="ignore", under="ignore", divide="ignore"):
        sa, sc = np.abs(a[0]), np.abs(c[0])
        for x, y in zip(a[1:], c[1:]):
            sa, sc = np.maximum(sa, np.abs(x)), np.maximum(sc, np.abs(y))
        valid = (sa > 0) & (sa < np.inf) & (sc > 0) & (sc < np.inf)
        if len(a) == 1:
            return valid
        a, c = [x / sa for x in a], [x / sc for x in c]
        if len(a) == 2:
            cr = a[0] * c[1] - a[1] * c[0]
            return valid & (cr * cr <= NEAR_PARALLEL * (a[0] * a[0] + a[1] * a[1]) * (c[0] * c[0] + c[1] * c[1]))
        g00, g11, g01 = _dot_c(a, a), _dot_c(c, c), _dot_c(a, c)
        return valid & (g00 * g11 - g01 * g01 <= NEAR_PARALLEL * g00 * g11)


_ACT_ROWS = {1: {0: (True,)}, 2: {0: (True, False), 1: (False, True), 2: (True, True)}}


def _accept_c(x: list, rows: list) -> np.ndarray:
    """:func:`satisfies_rows` per instance (rows only, :data:`EXACT_RTOL`) in component form:
    candidate ``x`` (``m`` arrays ``(n,)``), ``rows`` tuples ``(a, b, |a|, |b|)`` (``a``, ``|a|``
    ``m`` arrays ``(n,)``; finite)."""
    ok = np.isfinite(x[0])
    for y in x[1:]:
        ok &= np.isfinite(y)
    w = [np.abs(y) for y in x]
    for a, bi, absa, absb in rows:
        slack = _dot_c(a, x) - bi
        # (slack >= 0) | (-slack <= tol), with one test less: the tolerance is >= 0 (not NaN)
        # wherever x is finite, so slack >= 0 passes -slack <= tol
        ok &= (-slack <= EXACT_RTOL * (absb + _dot_c(absa, w))) & (slack > -np.inf)
    return ok


def _closed_form_batch(ur: list, rows: list):
    """:func:`_closed_form_floats` over a batch, in component form: ``ur`` the nominal inputs
    (``m`` arrays ``(n,)``), ``rows`` ``k <= 2`` tuples ``(a, b)`` (``a``: ``m`` arrays ``(n,)``,
    ``b (n,)``; finite). The candidates of the per-call path in its order, with its arithmetic
    and acceptance test, elementwise: ``u_ref``; each violated row alone; both rows (refined
    where the per-call path refines); on the instances still open, the same from the rows
    scaled to unit norm (accepted against the original rows). Two nearly parallel rows
    (:func:`_near2_c`) are left to the per-call path unless ``u_ref`` is accepted with a row
    that holds clearly (:data:`_BORDER`). Returns ``(ok (n,), U (n, m), active (n, k),
    mult (n, k))``; ``U`` and ``mult`` are NaN where ``ok`` is False (infeasible, a zero row,
    extreme scales, nearly parallel rows: the caller decides per instance)."""
    m, k, n = len(ur), len(rows), ur[0].shape[0]
    U = np.empty((n, m))
    for j, x in enumerate(ur):
        U[:, j] = x
    act = np.zeros((n, k), bool)
    mult = np.zeros((n, k))
    ok = np.ones(n, bool)
    with np.errstate(invalid="ignore", over="ignore", under="ignore", divide="ignore"):
        aur = [np.abs(x) for x in ur]
        V, done, B = [], np.ones(n, bool), []
        tmp = np.empty(n)
        for a, bi in rows:                # u_ref itself: viol = b - A u_ref = -slack, w = |u_ref|
            v = a[0] * ur[0]              # v = b - a . u_ref and t = |b| + |a| . |u_ref| (_dot_c's
            t = np.abs(a[0])              # order of the sums), in place
            t *= aur[0]
            for x, y, ay in zip(a[1:], ur[1:], aur[1:]):
                v += np.multiply(x, y, out=tmp)
                t += np.multiply(np.abs(x, out=tmp), ay, out=tmp)
            np.subtract(bi, v, out=v)
            t += np.abs(bi, out=tmp)
            if k == 2:                    # borderline at u_ref: -v < _BORDER (row's terms), as _cf2
                B.append(v > t * -_BORDER)
            # (v <= 0) | (v <= RTOL terms): the tolerance is finite and >= 0, so v <= 0 passes it
            t *= EXACT_RTOL
            done &= v <= t
            V.append(v)
        if k == 2:                    # nearly parallel rows: decided per instance (_closed_form_floats),
            j = np.flatnonzero(~done | (B[0] & B[1]))     # where _cf2 would ask (_near_parallel)
            if j.size:
                nj = j[_near2_c([x[j] for x in rows[0][0]], [x[j] for x in rows[1][0]])]
                if nj.size:
                    ok[nj] = False
                    done[nj] = True
                    U[nj], mult[nj] = np.nan, np.nan
        idx = np.flatnonzero(~done)
        if idx.size == 0:
            return ok, U, act, mult
        ui = [x[idx] for x in ur]
        R = []
        for (a, bi), v in zip(rows, V):
            a, bi = [x[idx] for x in a], bi[idx]
            R.append((a, bi, [np.abs(x) for x in a], np.abs(bi), v[idx]))
        chk = [r[:4] for r in R]
        still = _batch_stage(idx, ui, [(a, bi, v, None) for a, bi, _, _, v in R], chk, U, act, mult)
        if still.any():               # the unit-row stage on the instances still open
            dead = np.zeros(idx.size, bool)   # a zero row with b_i > 0: no point passes its check
            for a, bi, _, _, _ in R:
                z = bi > 0
                for x in a:
                    z &= x == 0.0
                dead |= z
            o = np.flatnonzero(still & ~dead)
            if o.size:
                uo = [x[o] for x in ui]
                cand = []
                for a, bi, _, _, _ in R:  # rows to unit norm, as _row_norms (no overflow)
                    a, bi = [x[o] for x in a], bi[o]
                    s = np.abs(a[0])
                    for x in a[1:]:
                        s = np.maximum(s, np.abs(x))
                    s1 = np.where(s > 0, s, 1.0)
                    nr = s * np.sqrt(_dot_c([x / s1 for x in a], [x / s1 for x in a]))
                    nr = np.where(nr == 0.0, 1.0, nr)
                    a, bi = [x / nr for x in a], bi / nr
                    cand.append((a, bi, bi - _dot_c(a, uo), nr))
                chko = [([x[o] for x in a], bi[o], [x[o] for x in absa], absb[o]) for a, bi, absa, absb in chk]
                still[o] = _batch_stage(idx[o], uo, cand, chko, U, act, mult)
            rest = idx[still]
            ok[rest] = False
            U[rest], act[rest], mult[rest] = np.nan, False, np.nan
    return ok, U, act, mult


def _batch_stage(idx, ur, cand, chk, U, act, mult) -> np.ndarray:
    """One stage of :func:`_closed_form_batch` on the instances ``idx``: each row alone, then both
    rows (``k = 2``), formed from the rows ``cand`` (``(a, b, b - a . u_ref, scale or None)``)
    and accepted against the original rows ``chk`` (:func:`_accept_c`); writes the solved
    instances into ``U``, ``act``, ``mult`` (multipliers divided by the scale) and returns the
    mask of those still open."""
    k = len(cand)
    G = [_dot_c(a, a) for a, _, _, _ in cand]
    still = np.ones(idx.size, bool)
    for i, (a, _, v, nr) in enumerate(cand):       # row i alone
        valid = (v > 0) & (G[i] > 1e-300) & (G[i] < np.inf) & still
        if not valid.any():
            continue
        lam = np.where(valid, v / np.where(valid, G[i], 1.0), 0.0)
        x = [y + lam * z for y, z in zip(ur, a)]
        take = valid & _accept_c(x, chk)
        jj = idx[take]
        for c, y in enumerate(x):
            U[jj, c] = y[take]
        act[jj] = _ACT_ROWS[k][i]
        mult[jj, i] = (lam if nr is None else lam / nr)[take]
        still &= ~take
    p = np.flatnonzero(still) if k == 2 else ()
    if len(p):                        # both rows, on the instances still open
        (a, b0, v0, r0), (c, b1, v1, r1) = [([x[p] for x in a], bi[p], v[p], None if nr is None else nr[p])
                                            for a, bi, v, nr in cand]
        n0, n1 = G[0][p], G[1][p]
        g01 = _dot_c(a, c)
        det = n0 * n1 - g01 * g01
        valid = np.isfinite(det) & (det > 1e-14 * n0 * n1)
        d = np.where(valid, det, 1.0)
        l0 = (n1 * v0 - g01 * v1) / d
        l1 = (n0 * v1 - g01 * v0) / d
        valid &= (l0 >= 0) & (l1 >= 0)
        if valid.any():
            x = [y[p] + l0 * z + l1 * w for y, z, w in zip(ur, a, c)]
            ref = valid & (det < _REFINE * n0 * n1)
            if ref.any():             # one refinement step (as _candidates)
                s0, s1 = b0 - _dot_c(a, x), b1 - _dot_c(c, x)
                d0, d1 = (n1 * s0 - g01 * s1) / d, (n0 * s1 - g01 * s0) / d
                x = [np.where(ref, y + d0 * z + d1 * w, y) for y, z, w in zip(x, a, c)]
                l0, l1 = np.where(ref, l0 + d0, l0), np.where(ref, l1 + d1, l1)
            take = valid & _accept_c(x, [([y[p] for y in aa], bi[p], [y[p] for y in ab], abb[p])
                                         for aa, bi, ab, abb in chk])
            jj = idx[p[take]]
            for j, y in enumerate(x):
                U[jj, j] = y[take]
            act[jj] = _ACT_ROWS[k][2]
            mult[jj, 0] = (l0 if r0 is None else l0 / r0)[take]
            mult[jj, 1] = (l1 if r1 is None else l1 / r1)[take]
            still[p[take]] = False
    return still


def _closed_form_batch_m2(u0: np.ndarray, u1: np.ndarray, rows: list):
    """:func:`_closed_form_batch` for ``m = 2`` with rows ``(a0, a1, b)`` of ``(n,)`` arrays
    (the layout of :meth:`cbfkit.filters.SafetyFilter.batch`)."""
    return _closed_form_batch([u0, u1], [([a0, a1], bi) for a0, a1, bi in rows])


#: relative tolerance of the KKT test of a back end's point (:func:`_kkt_ok`): stationarity
#: ``u - u_ref = sum_i lam_i c_i`` over the active rows and bounds ``c_i``, to this much of
#: ``|u| + |u_ref| + sum_i |lam_i| |c_i|`` per component, and ``lam_i |c_i| >= -KKT_RTOL |u - u_ref|``
KKT_RTOL = 1e-9


def _kkt_ok(u, u_ref, M, lam) -> bool:
    """The KKT conditions of the point ``u`` (``(m,)``) with multipliers ``lam`` (``(p,)``) on
    the active constraint normals ``M`` (``(p, m)``), to :data:`KKT_RTOL` (see there)."""
    step = u - u_ref
    if not lam.size:
        return bool(np.all(np.abs(step) <= KKT_RTOL * (np.abs(u) + np.abs(u_ref))))
    nrm = _row_norms(M)
    if np.any(lam * nrm < -KKT_RTOL * float(np.linalg.norm(step))):
        return False
    res = step - lam @ M
    return bool(np.all(np.abs(res) <= KKT_RTOL * (np.abs(u) + np.abs(u_ref) + np.abs(lam) @ np.abs(M))))


def _polish(u_ref, A, b, lo, hi, u):
    """:func:`_polish_once`, with a failed linear-algebra kernel (an SVD that does not converge
    on data of extreme scale) a point not certified (None), not an exception."""
    try:
        with np.errstate(over="ignore", invalid="ignore", under="ignore"):
            return _polish_once(u_ref, A, b, lo, hi, u)
    except np.linalg.LinAlgError:
        return None


def _polish_once(u_ref, A, b, lo, hi, u):
    """Active-set refinement of a back end's point ``u`` in the original scaling (issue 25).

    Starts from the rows and bounds that hold at ``u`` to ``1e-6`` of their terms; on that set
    solves ``min ||x - u_ref||^2`` s.t. the set's rows hold with equality (``x = u_ref + M^T lam``,
    ``M M^T lam = r - M u_ref``, then three refinement steps ``M M^T d = r - M x`` on the
    residual of the rows, which remove the cancellation of a large ``u_ref``), adds the most violated
    constraint or drops the most negative multiplier, and repeats (at most ``2 (k + 2m)``
    times). At a degenerate vertex (more active rows than free directions, e.g. robots at rest
    between obstacles) the least-squares multipliers may be negative although nonnegative ones
    exist: before a row is dropped, the nonnegative least squares of ``x - u_ref = M_S^T lam``
    decides (then solved again on its support, or accepted if every row of the set holds at
    ``x``); and a component below the rounding error of the terms that formed it (:data:`_SNAP`)
    is set to zero when the point fails only that way. Returns ``(x, multipliers of the rows (k,), active rows (k,) bool)`` when ``x``
    passes :func:`satisfies_rows` at :data:`DAQP_RTOL` and :func:`_kkt_ok`, else None."""
    u_ref = np.asarray(u_ref, float)
    m, k = u_ref.size, len(b)
    rows, rhs = [np.asarray(A, float).reshape(k, m)], [np.asarray(b, float)]
    for lim, sg in ((lo, 1.0), (hi, -1.0)):
        if lim is not None:
            lim = np.broadcast_to(np.asarray(lim, float), (m,))
            j = np.flatnonzero(np.isfinite(lim))
            rows.append(sg * np.eye(m)[j]); rhs.append(sg * lim[j])
    M, r = np.concatenate(rows), np.concatenate(rhs)
    absM = np.abs(M)
    x = np.asarray(u, float)
    if not np.all(np.isfinite(x)):
        return None

    def rel_viol(x):
        with np.errstate(invalid="ignore", divide="ignore"):
            sl = M @ x - r
            sc = np.abs(r) + absM @ np.abs(x)
            return np.where(sl < 0, -sl / np.where(sc > 0, sc, 1.0), 0.0), sl, sc

    _, sl, sc = rel_viol(x)
    S = [int(i) for i in np.flatnonzero(sl <= 1e-6 * sc)]
    for _ in range(2 * len(r) + 2):
        if S:
            MS = M[S]
            G = MS @ MS.T
            c = r[S] - MS @ u_ref
            if not (np.all(np.isfinite(G)) and np.all(np.isfinite(c))):
                return None                  # (products overflow: no refinement in this scaling)
            lam = np.linalg.lstsq(G, c, rcond=None)[0]
            x = u_ref + lam @ MS
            for _ in range(3):               # refinement steps on the active rows' residual
                d = np.linalg.lstsq(G, r[S] - MS @ x, rcond=None)[0]
                x, lam = x + d @ MS, lam + d
        else:
            x, lam = u_ref.copy(), np.zeros(0)
        if not np.all(np.isfinite(x)):
            return None
        v, _, _ = rel_viol(x)
        worst = int(np.argmax(v)) if v.size else -1
        if worst >= 0 and v[worst] > DAQP_RTOL and S:
            # a component that cancelled to below the rounding error of the terms that formed it
            # (x_j = u_ref_j + sum_i lam_i M_ij: |x_j| <= _SNAP (|u_ref_j| + sum_i |lam_i M_ij|)) is
            # zero as far as floating point can tell; set to 0 it satisfies the rows through it
            # exactly (at a degenerate vertex at rest, x = 1e-66 breaks rows "a . x >= 0" by all
            # of their own terms, which are that 1e-66; issue 25). Kept only if it passes.
            floor = _SNAP * (np.abs(u_ref) + np.abs(lam) @ absM[S])
            xs = np.where(np.abs(x) <= floor, 0.0, x)
            vs, _, _ = rel_viol(xs)
            if np.max(vs) <= DAQP_RTOL:
                x, v, worst = xs, vs, -1
        if worst >= 0 and v[worst] > DAQP_RTOL:
            if worst in S:
                return None
            S.append(worst)
            continue
        if lam.size and np.min(lam) < 0 and not _kkt_ok(x, u_ref, M[S], lam):
            # a degenerate vertex (more active rows than the point's free directions, e.g. robots
            # at rest): the least-squares multipliers are one of many and may be negative where
            # a nonnegative set exists; the nonnegative least squares of the stationarity
            # u - u_ref = M_S^T lam decides (issue 25), and only then is a row dropped
            from scipy.optimize import nnls
            try:
                lam_nn = nnls(M[S].T, x - u_ref)[0]
            except (ValueError, RuntimeError):       # (non-convergence: the drop below)
                lam_nn = None
            if lam_nn is None or not _kkt_ok(x, u_ref, M[S], lam_nn):
                S.pop(int(np.argmin(lam)))
                continue
            P = [S[i] for i in np.flatnonzero(lam_nn > 0)]
            if len(P) < len(S):                      # its support: solved again on those rows
                S = P
                continue
            _, sl, sc = rel_viol(x)                  # complementarity: every row of S holds at x
            if np.any(np.abs(sl[S]) > DAQP_RTOL * sc[S]):
                S.pop(int(np.argmin(lam)))
                continue
            lam = lam_nn
        if not _kkt_ok(x, u_ref, M[S], lam):
            return None
        mult = np.zeros(k)
        for i, l in zip(S, lam):
            if i < k:
                mult[i] = max(float(l), 0.0)
        return x, mult, np.array(_active_rows(x.tolist(), np.asarray(A, float).reshape(k, m).tolist(),
                                               np.asarray(b, float).tolist()), bool)
    return None


#: a component of a polished point below this much of the terms that formed it is zero to
#: round-off (:func:`_polish`: a few roundings of the sum ``u_ref_j + sum_i lam_i M_ij`` and its
#: three refinement steps)
_SNAP = 8 * _EPS


_FALLBACK_OPTS = {"OSQP": {"eps_abs": 1e-10, "eps_rel": 1e-10, "polishing": True, "max_iter": 200000},
                  "CLARABEL": {}}


def _cvxpy_attempt(u_ref, A, b, u_min, u_max, solver: str, solver_opts: dict, scaled: bool):
    """One cvxpy solve (:func:`cvxpy_solve`); returns ``(status, u, multipliers, message)`` in
    the original units.

    ``scaled``: rows divided by their norms and ``u = s w`` with ``s`` the size of ``u``
    (``max |u_ref|``; else of the bounds, else of the rows' offsets): the same minimiser, and
    the solver sees O(1) data."""
    cp = require("cvxpy", "cvxpy", "cbf_qp's cvxpy back end (method='cvxpy', solver=..., DAQP's fallback)")

    m, k = u_ref.size, A.shape[0]
    if scaled:
        nrm = _row_norms(A)
        n = np.where(nrm > 0, nrm, 1.0)
        A_, b_ = A / n[:, None], b / n
        # the size of u: the nominal input, else the bounds, else the rows' offsets
        s = 0.0
        for mags in ([u_ref], [v for v in (u_min, u_max) if v is not None], [b_]):
            s = float(np.max(np.abs(np.concatenate(mags)), initial=0.0)) if mags else 0.0
            if s > 0:
                break
        s = s if s > 0 else 1.0
    else:
        n, A_, b_, s = np.ones(k), A, b, 1.0
    w = cp.Variable(m)
    cons = [A_ @ w >= b_ / s] if k else []
    if u_min is not None:
        cons.append(w >= u_min / s)
    if u_max is not None:
        cons.append(w <= u_max / s)
    prob = cp.Problem(cp.Minimize(cp.sum_squares(w - u_ref / s)), cons)
    status, message = cvxpy_solve(prob, solver, **solver_opts)
    if status == INFEASIBLE:
        return INFEASIBLE, None, None, message
    if status == SOLVER_ERROR or w.value is None:
        return SOLVER_ERROR, None, None, message
    # cvxpy's dual of "A u >= b" for sum_squares (= ||.||^2, not 1/2||.||^2) is 2*lam of 1/2||.||^2 form
    mult = np.asarray(cons[0].dual_value, dtype=float) * s / (2.0 * n) if k else np.zeros(0)
    return status, np.asarray(w.value, float) * s, mult, message


def _cvxpy(u_ref, A, b, u_min, u_max, solver: str | None, solver_opts: dict | None = None) -> FilterResult:
    """cvxpy path with retries.

    Attempts, in order, until one returns a point that, polished by an active-set refinement
    in the original scaling (:func:`_polish`), satisfies every row and bound to
    :data:`DAQP_RTOL` of its own terms and the KKT conditions (:func:`_kkt_ok`; the acceptance
    rule of every back end): (1) the rows as given with the
    requested solver (default CLARABEL) and ``solver_opts``; (2) the same solver on the
    normalised problem (unit rows, ``u`` scaled to O(1)); (3) a second backend (OSQP at
    tolerance 1e-10 with polishing, or CLARABEL when OSQP was requested) on the normalised
    problem. Attempts 2-3 run only when the previous one failed, was inaccurate, was
    rejected by the check, or reported ``"infeasible"`` (confirmed before it is reported).
    ``FilterResult.retries`` counts them. A solve that no attempt accepts is reported as
    ``"infeasible"`` if some attempt certified infeasibility, else ``"optimal_inaccurate"``
    (with its point) if some attempt's unpolished point satisfies the rows to the solver's own
    tolerance (:data:`SOLVER_RTOL`, :data:`SOLVER_ATOL`), else ``"solver_error"``; ``message``
    gives every attempt's verdict. (For ``m <= 2`` :func:`_general` then decides exactly.)
    """
    k = A.shape[0]
    primary = (solver or "CLARABEL").upper()
    other = "CLARABEL" if primary == "OSQP" else "OSQP"
    attempts = [(primary, dict(solver_opts or {}), False), (primary, dict(solver_opts or {}), True),
                (other, _FALLBACK_OPTS[other], True)]
    seen, inaccurate, notes = [], None, []
    for n_try, (slv, opts, scaled) in enumerate(attempts):
        try:
            status, uv, mult, msg = _cvxpy_attempt(u_ref, A, b, u_min, u_max, slv, opts, scaled)
        except TypeError as e:
            status, uv, mult, msg = SOLVER_ERROR, None, None, f"TypeError: {e}"
        if (status == SOLVER_ERROR and n_try == 0 and solver_opts
                and (msg.startswith("TypeError") or "setting" in msg.lower())):
            raise CbfkitError(f"solver_opts {solver_opts!r} are not accepted by solver {primary!r}: "
                              f"{msg.removeprefix('TypeError: ')}") from None
        seen.append(status)
        notes.append(f"{msg}{' (normalised)' if scaled else ''}")
        if uv is not None:
            pol = _polish(u_ref, A, b, u_min, u_max, uv)
            if pol is not None:                  # certified: rows, bounds and KKT (the one rule)
                return FilterResult(pol[0], OPTIMAL, pol[2], pol[1], "cvxpy", n_try)
            notes[-1] += ", point not certified after polishing"
            if satisfies_rows(uv, A, b, u_min, u_max, rtol=SOLVER_RTOL, atol=SOLVER_ATOL):
                inaccurate = inaccurate or (uv, mult, n_try)
    nan_k = np.full(k, np.nan)
    why = "; ".join(notes)                   # every attempt's verdict (a rejected point: its solver's status)
    if INFEASIBLE in seen:
        return FilterResult(None, INFEASIBLE, np.zeros(k, bool), nan_k, "cvxpy", len(attempts) - 1, why)
    if inaccurate is not None:
        # an inaccurate solve keeps its point but is not "optimal": callers must decide
        uv, mult, _ = inaccurate
        return FilterResult(uv, INACCURATE, np.zeros(k, bool), mult, "cvxpy", len(attempts) - 1, why)
    return FilterResult(None, SOLVER_ERROR, np.zeros(k, bool), nan_k, "cvxpy", len(attempts) - 1, why)


#: relative tolerance (:func:`row_violation`) at which a DAQP point is accepted: DAQP is an
#: exact active-set method run at primal tolerance 1e-12 on unit-norm rows, so its point
#: satisfies every row to round-off of the active-set solve; anything looser goes to cvxpy
DAQP_RTOL = 1e-9
_DAQP_INF = 1e30          # DAQP's "no bound"
_DAQP_OPTS = {"primal_tol": 1e-12}


def _daqp_attempt(u_ref: list, A: list, b: list, lo: list | None, hi: list | None, A_arr=None,
                  raw: list | None = None):
    """One DAQP solve on the normalised problem (unit rows, ``u = s w`` as in
    :func:`_cvxpy_attempt` with ``scaled=True``), on validated Python-float data (``A_arr``:
    optionally ``A`` as a float64 ``(k, m)`` array, saving its conversion). Returns
    ``(u, multipliers, active)`` (lists, original units; ``active`` as :func:`_active_rows`), or
    ``None`` if DAQP is not installed, fails, reports infeasibility, or its point does not pass
    the row check (:func:`_rows_ok`, :data:`DAQP_RTOL`) and the KKT test (:func:`_daqp_kkt_ok`);
    a rejected point is appended to ``raw`` (if given)."""
    m, k = len(u_ref), len(A)
    s = max(map(abs, u_ref))
    nrm = [math.hypot(*a) or 1.0 for a in A]
    bn = [bi / n for bi, n in zip(b, nrm)]
    if m == 2:                                # the unit rows on floats (no array division)
        An = _array([v for (a0, a1), n in zip(A, nrm) for v in (a0 / n, a1 / n)]).reshape(k, 2)
    else:
        An = (_array(A) if A_arr is None else A_arr) / _array(nrm)[:, None] if k else np.zeros((0, m))
    if s == 0.0:
        mags = [abs(v) for lim in (lo, hi) if lim is not None for v in lim] or [abs(v) for v in bn]
        s = max(mags, default=0.0) or 1.0
    lower = [v / s for v in bn]
    if lo is not None or hi is not None:     # simple bounds come first in DAQP's bounds
        upper = _array(([_DAQP_INF] * m if hi is None else [v / s for v in hi]) + [_DAQP_INF] * k)
        lower = ([-_DAQP_INF] * m if lo is None else [v / s for v in lo]) + lower
    else:
        upper = _DAQP_UPPER.get(k)
        if upper is None:
            upper = _DAQP_UPPER.setdefault(k, np.full(k, _DAQP_INF))
    st, w, lam, _ = daqp_solve(_EYE[m] if m < len(_EYE) else np.eye(m), _array([-v / s for v in u_ref]),
                               An, upper, _array(lower), check=False, opts=_DAQP_OPTS)
    if st is not OPTIMAL:
        return None
    wl = w.tolist()
    u = [v * s for v in wl]
    active = _rows_ok_active(u, A, b, u_ref, DAQP_RTOL, lo, hi)
    lam = lam.tolist()
    if active is None or not _daqp_kkt_ok(wl, [-v / s for v in u_ref], An.reshape(-1).tolist(), lam, len(lam) - k):
        if raw is not None:                   # the rejected point, for the polish (_polish)
            raw.append(u)
        return None
    lam = lam[-k:] if k else []
    # DAQP: H w + f + A^T lam = 0 with lam <= 0 at a lower bound
    return u, _row_multipliers(lam, nrm, s), active


#: a constraint is "tight" at a candidate of :func:`_planar_m2` where its slack is below this much
#: of its own terms; two tight constraints that are nearly parallel send the QP to the general
#: path (a thin wedge: see :data:`NEAR_PARALLEL`)
_TIGHT = 1e-8


def _planar_m2(u0: float, u1: float, A: list, b: list, lo: list | None, hi: list | None):
    """The float closed form for ``m = 2`` with any number of rows and input bounds (the bounds
    as rows ``u_j >= lo_j``, ``-u_j >= -hi_j``; finite bounds given as two floats or None).

    The KKT candidates of the planar QP, each accepted only if it satisfies every row and bound
    to :data:`EXACT_RTOL` of its own terms (:func:`_rows_ok`) with multipliers >= 0
    (stationarity holds by construction, ``u = u_ref + sum_i lam_i c_i``), so an accepted
    candidate is the minimiser (the KKT conditions suffice for this strictly convex QP).
    Candidates, in order: ``u_ref`` (returned as the DAQP path returns it, ``(u / s) s`` with
    ``s = max |u_ref_j|``: the bits of :func:`_general`); the projection on each constraint
    violated at ``u_ref``, the farthest first; for each, the vertex with each constraint its
    projection violates (Cramer's rule on the Gram matrix, refined once as in
    :func:`_candidates`; not for nearly parallel pairs). At the optimum some active constraint
    is violated at ``u_ref``, and with two active each is violated at the other's projection,
    so the search is complete; it is what a dual active-set method (DAQP) does for two unknowns,
    without the call. ``method`` is ``"closed_form"``; ``active`` the rows holding to ``1e-6``
    (:func:`_active_rows`, as the DAQP path) and ``multipliers`` the rows' (both built when
    first read).

    Returns the :class:`FilterResult`; ``False`` if some ``b_i - c_i . u_ref`` is not finite (a
    NaN or inf in the data, or an overflow: the caller validates); ``None`` (the caller takes
    DAQP and the exact path) when no candidate is certified or two nearly parallel constraints
    are tight at it (:data:`_TIGHT`; at ``u_ref``: :func:`_suspect`), a thin wedge whose exact
    tip may be elsewhere.
    """
    if not (-_INF < u0 < _INF and -_INF < u1 < _INF):
        return False
    au0, au1 = abs(u0), abs(u1)
    C = []                                  # the rows (c0, c1, q, |c0|, |c1|, |q|): c . u >= q
    V = []                                  # (distance^2, i, violation, |c|^2) of the violated ones
    tight = False                           # some constraint violated within the tolerance
    for (p0, p1), q in zip(A, b):
        c = (p0, p1, q, abs(p0), abs(p1), abs(q))
        v = q - (p0 * u0 + p1 * u1)
        if v > 0.0:
            if not v < _INF:
                return False
            if v <= EXACT_RTOL * (c[5] + (c[3] * au0 + c[4] * au1)):
                tight = True
            else:
                n2 = p0 * p0 + p1 * p1
                if not 1e-300 < n2 < _INF:
                    return None
                V.append((v / n2 * v, len(C), v, n2))
        elif not v > -_INF:
            return False
        C.append(c)
    k = len(C)
    B = None                                # the bounds: constraints k .. k + 3 (lo_0, lo_1, -hi_0, -hi_1)
    if lo is not None or hi is not None:
        B = [None] * 4
        for j, lim, sg in ((k, lo, 1.0), (k + 2, hi, -1.0)):
            if lim is None:
                continue
            y0, y1 = lim
            B[j - k], B[j - k + 1] = (sg, 0.0, sg * y0), (0.0, sg, sg * y1)
            v = sg * (y0 - u0)              # violated beyond the tolerance, or within it (as a row)
            if v > 0.0 and not v <= EXACT_RTOL * (abs(y0) + au0):
                V.append((v * v, j, v, 1.0))
            elif v > 0.0:
                tight = True
            v = sg * (y1 - u1)
            if v > 0.0 and not v <= EXACT_RTOL * (abs(y1) + au1):
                V.append((v * v, j + 1, v, 1.0))
            elif v > 0.0:
                tight = True
    if not V:                               # u_ref satisfies every row and bound
        if tight and _suspect([u0, u1], _as_rows(A, b, lo, hi, 2), _BORDER):
            return None                     # a thin wedge at u_ref: the general path decides
        s = au0 if au0 >= au1 else au1
        if s:
            u0, u1 = u0 / s * s, u1 / s * s
        return _planar_result(u0, u1, A, b, k, -1, 0.0, -1, 0.0)
    if len(V) > 1:
        V.sort(reverse=True)                # the farthest constraint first (as a dual active set)
    for _, i, v, n2 in V:
        lam = v / n2                        # constraint i alone active: its projection
        p0, p1, bp = C[i][:3] if i < k else B[i - k]
        x0, x1 = u0 + lam * p0, u1 + lam * p1
        bad = _planar_check(x0, x1, C, lo, hi)
        if bad is None:
            return _planar_result(x0, x1, A, b, k, i, lam, -1, 0.0)
        if bad is False:
            continue
        for j in bad:                       # constraints i and j active: their vertex (j is
            q0, q1, bq = C[j][:3] if j < k else B[j - k]    # violated at i's projection if the vertex is u*)
            vj = bq - (q0 * u0 + q1 * u1)
            nj = q0 * q0 + q1 * q1
            g = p0 * q0 + p1 * q1
            det = n2 * nj - g * g           # = n2 nj sin^2: no vertex of nearly parallel rows
            if not (-_INF < det < _INF and det > NEAR_PARALLEL * n2 * nj):
                continue
            li, lj = (nj * v - g * vj) / det, (n2 * vj - g * v) / det
            if not (li >= 0.0 and lj >= 0.0):
                continue
            y0, y1 = u0 + li * p0 + lj * q0, u1 + li * p1 + lj * q1
            if det < _REFINE * n2 * nj:     # one refinement step on the pair's residual
                r0, r1 = bp - (p0 * y0 + p1 * y1), bq - (q0 * y0 + q1 * y1)
                d0, d1 = (nj * r0 - g * r1) / det, (n2 * r1 - g * r0) / det
                y0, y1 = y0 + d0 * p0 + d1 * q0, y1 + d0 * p1 + d1 * q1
                li, lj = li + d0, lj + d1
                if not (li >= 0.0 and lj >= 0.0):
                    continue
            if _planar_check(y0, y1, C, lo, hi) is None:
                return _planar_result(y0, y1, A, b, k, i, li, j, lj)
    return None


_BOUND_AXES = ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0))


def _planar_check(x0: float, x1: float, C: list, lo, hi):
    """The row test of :func:`_planar_m2` at ``(x0, x1)`` over the rows ``C`` (``(p0, p1,
    q, |p0|, |p1|, |q|)``: ``p . x >= q``) and the bounds (constraints ``k .. k + 3``: ``lo_0, lo_1,
    hi_0, hi_1``): None if every one holds to :data:`EXACT_RTOL` of its own terms and no
    two nearly parallel ones are tight (:data:`_TIGHT`); else the violated ones' indices (a
    list), or False (not finite, or a thin wedge: no candidate here)."""
    if not (-_INF < x0 < _INF and -_INF < x1 < _INF):
        return False
    w0, w1 = abs(x0), abs(x1)
    bad = tight = None
    i = 0
    for p0, p1, q, a0, a1, aq in C:
        s = (p0 * x0 + p1 * x1) - q
        t = aq + (a0 * w0 + a1 * w1)
        if s < 0.0 and not -s <= EXACT_RTOL * t:
            if bad is None:
                bad = [i]
            else:
                bad.append(i)
        elif s <= _TIGHT * t:
            if tight is None:
                tight = [i]
            else:
                tight.append(i)
        i += 1
    if lo is not None:                      # the bounds (constraints k .. k + 3), in units of the bound
        y = lo[0]
        if x0 < y and not y - x0 <= EXACT_RTOL * (abs(y) + w0):
            bad = [i] if bad is None else bad + [i]
        elif x0 - y <= _TIGHT * (abs(y) + w0):
            tight = [i] if tight is None else tight + [i]
        y = lo[1]
        if x1 < y and not y - x1 <= EXACT_RTOL * (abs(y) + w1):
            bad = [i + 1] if bad is None else bad + [i + 1]
        elif x1 - y <= _TIGHT * (abs(y) + w1):
            tight = [i + 1] if tight is None else tight + [i + 1]
    if hi is not None:
        y = hi[0]
        if x0 > y and not x0 - y <= EXACT_RTOL * (abs(y) + w0):
            bad = [i + 2] if bad is None else bad + [i + 2]
        elif y - x0 <= _TIGHT * (abs(y) + w0):
            tight = [i + 2] if tight is None else tight + [i + 2]
        y = hi[1]
        if x1 > y and not x1 - y <= EXACT_RTOL * (abs(y) + w1):
            bad = [i + 3] if bad is None else bad + [i + 3]
        elif y - x1 <= _TIGHT * (abs(y) + w1):
            tight = [i + 3] if tight is None else tight + [i + 3]
    if tight is not None and len(tight) > 1:
        k = len(C)
        for n, i in enumerate(tight):
            p0, p1 = C[i][:2] if i < k else _BOUND_AXES[i - k]
            for j in tight[n + 1:]:
                q0, q1 = C[j][:2] if j < k else _BOUND_AXES[j - k]
                if _near_parallel(p0, p1, q0, q1):
                    return False
    return bad


def _planar_result(x0: float, x1: float, A: list, b: list, k: int, i: int, li: float, j: int,
                   lj: float) -> FilterResult:
    """The :class:`FilterResult` of :func:`_planar_m2`: constraints ``i`` (and ``j`` >= 0) active
    with multipliers ``li`` (``lj``); ``active`` and ``multipliers`` built when first read
    (:func:`_planar_arrays`)."""
    r = _new_result(FilterResult)
    d = r.__dict__
    u = d["u"] = _empty(2)
    u[0] = x0
    u[1] = x1
    d["status"] = OPTIMAL
    d["_lazy"] = (_planar_arrays, x0, x1, A, b, k, i, li, j, lj)
    return r


def _planar_arrays(name: str, x0: float, x1: float, A: list, b: list, k: int, i: int, li: float, j: int,
                   lj: float) -> np.ndarray:
    """``active`` or ``multipliers`` of a result of :func:`_planar_m2`: the rows holding with
    equality at ``(x0, x1)`` (:func:`_active_rows`), or the rows' multipliers (constraints ``i``
    and ``j`` with ``li``, ``lj``; bounds, indices >= ``k``, are not rows)."""
    if name == "active":
        return _array(_active_rows([x0, x1], A, b), bool)
    lam = [0.0] * k
    if 0 <= i < k:
        lam[i] = li
    if 0 <= j < k:
        lam[j] = lj
    return _array(lam, float)


def _daqp_m2(u0: float, u1: float, A: list, b: list, lo: list | None, hi: list | None,
             shortcut: bool = True) -> FilterResult | None:
    """The per-call path of :func:`_general` for ``m = 2`` on validated floats (the name is kept
    for :mod:`cbfkit.filters`): with ``shortcut`` (``method="auto"``) the planar closed form
    (:func:`_planar_m2`); ``None`` where it declines or without ``shortcut``, and the caller
    takes :func:`_general` (DAQP, cvxpy, the exact enumeration)."""
    if not shortcut:
        return None
    return _planar_m2(u0, u1, A, b, lo, hi) or None


def _daqp_kkt_ok(w: list, f: list, An: list, lam: list, ms: int) -> bool:
    """The KKT conditions of a DAQP point on the normalised problem (``H = I``; ``An`` the unit
    rows, flat, ``k x m``; ``lam`` DAQP's multipliers, the ``ms`` simple bounds' first):
    stationarity ``w + f + [I_ms 0; An]^T lam = 0`` per component to :data:`KKT_RTOL` of the
    sum of the terms' magnitudes, and the rows' multipliers ``<= 0`` (DAQP's sign at an active
    lower bound; the rows have no upper bound) to :data:`KKT_RTOL` of ``|w| + |f|``."""
    m = len(w)
    r = [x + y for x, y in zip(w, f)]
    t = [abs(x) + abs(y) for x, y in zip(w, f)]
    floor = KKT_RTOL * sum(t)
    for j in range(ms):
        r[j] += lam[j]
        t[j] += abs(lam[j])
    for i, li in enumerate(lam[ms:]):
        if li > floor:
            return False
        if li:
            for j in range(m):
                e = li * An[i * m + j]
                r[j] += e
                t[j] += abs(e)
    return all(abs(x) <= KKT_RTOL * y for x, y in zip(r, t))


def _row_multipliers(lam: list, nrm: list, s: float) -> list:
    """The CBF rows' multipliers in original units from DAQP's on the normalised problem (unit
    rows ``a_i / n_i``, ``u = s w``; DAQP: ``H w + f + A^T lam = 0`` with ``lam <= 0`` at a lower
    bound): ``max(-lam_i, 0) s / n_i``, with ``max``'s zeros (``-0.0`` for ``lam_i = 0``) and NaN
    but without its call per row."""
    return [(-l * s / n if not l > 0.0 else 0.0) for l, n in zip(lam, nrm)]


def _rows_ok_active(u: list, A: list, b: list, uref: list, rtol: float, lo: list | None,
                    hi: list | None) -> list | None:
    """:func:`_rows_ok` and :func:`_active_rows` in one pass over the rows: the active flags if
    ``u`` passes the row check, else None."""
    t = sum(u)
    if t - t != 0.0 and not all(-math.inf < x < math.inf for x in u):   # some entry inf or NaN
        return None
    w, active = None, []
    for a, bi in zip(A, b):
        slack = sum(map(mul, a, u)) - bi
        active.append(abs(slack) <= 1e-6 * (1 + abs(bi)))
        if slack >= 0.0:
            continue
        if slack != slack or slack == -math.inf:
            return None
        if w is None:
            w = [abs(x) for x in u]
        if not -slack <= rtol * (abs(bi) + sum(map(mul, map(abs, a), w))):
            return None
    if (lo is not None or hi is not None) and not _bounds_ok(u, uref, rtol, lo, hi):
        return None
    return active


_DAQP_UPPER: dict = {}     # k -> (k,) array of DAQP's "no bound" (DAQP does not write its inputs)


_DAQP = []


def _daqp_module():
    """The ``daqp`` module, or None if it is not installed (imported once)."""
    if not _DAQP:
        try:
            import daqp
        except ImportError:
            daqp = None
        _DAQP.append(daqp)
    return _DAQP[0]


_EYE = [np.eye(i) for i in range(9)]


# --------------------------------------------------------------------------- the back ends
# The one place the package calls DAQP and cvxpy. Every other module reaches them through
# daqp_solve and cvxpy_solve (tests/test_qp_paths.py scans the sources), so the acceptance
# rule (satisfies_rows) and the status vocabulary (cbfkit.status) are the same everywhere.

def daqp_solve(H, f, A, bupper, blower, sense=None, *, check: bool = True, u_ref=None,
               rtol: float = DAQP_RTOL, opts: dict | None = None):
    """One DAQP solve of ``min 1/2 x^T H x + f^T x`` s.t. ``blower <= (x_1..x_ms, A x) <= bupper``.

    Every argument is passed to DAQP as a C-contiguous float64 array (``sense``: intc), copied
    when it is not one (DAQP reads the raw buffer: a strided, reversed or Fortran-order view
    would be read wrongly). DAQP's own layout: the first ``ms = len(bupper) - A.shape[0]`` entries of the bounds are
    simple bounds on ``x_1..x_ms``, the rest belong to the rows of ``A``; ``|bound| >= 1e30``
    is no bound; ``sense`` (``(len(bupper),)`` ``np.intc``) marks equalities or a warm start
    (DAQP's flags; None: all inequalities, cold).

    Parameters
    ----------
    H : ``(n, n)`` positive definite, f : ``(n,)``, A : ``(k, n)``;
    bupper, blower : ``(ms + k,)``; sense : optional ``(ms + k,)`` intc
    check : accept the point only if it satisfies every row and bound to ``rtol`` relative
        to that row (:func:`satisfies_rows`, with ``u_ref`` entering the row scale, as for
        the CBF-QP ``u_ref = -f`` when ``H = I``). ``False`` for callers that check their
        final point themselves (a subproblem of a decomposition or of an SQP iteration).
    opts : DAQP settings (e.g. ``{"primal_tol": 1e-12}``)

    Returns
    -------
    ``(status, x, lam, message)``: ``status`` from :mod:`cbfkit.status` (``"optimal"``;
    ``"infeasible"`` for DAQP's exit flag -1; else ``"solver_error"``), ``x`` ``(n,)`` and
    DAQP's multipliers ``lam`` ``(ms + k,)`` (``H x + f + [I; A]^T lam = 0``, ``lam < 0`` at a
    lower bound) when optimal, else None; ``message`` the back end's own verdict ("" when
    optimal).
    """
    try:                  # DAQP reads the raw buffers: shapes, float64 and C order (issue 25, finding 3)
        n, nb = len(f), len(bupper)
        layout = (H.shape == (n, n) and A.shape[1] == n and len(blower) == nb and 0 <= nb - len(A) <= n
                  and (sense is None or (len(sense) == nb and sense.dtype == _INTC and sense.flags.c_contiguous))
                  and H.dtype is _F64 and f.dtype is _F64 and A.dtype is _F64 and bupper.dtype is _F64
                  and blower.dtype is _F64 and H.flags.c_contiguous and f.flags.c_contiguous
                  and A.flags.c_contiguous and bupper.flags.c_contiguous and blower.flags.c_contiguous)
    except (AttributeError, IndexError, TypeError):     # not arrays (lists, scalars)
        layout = False
    if not layout:
        H, f, A, bupper, blower, sense = _daqp_arrays(H, f, A, bupper, blower, sense)
        _check_daqp_layout(H, f, A, bupper, blower, sense)
    daqp = _DAQP[0] if _DAQP else _daqp_module()
    if daqp is None:
        return SOLVER_ERROR, None, None, "daqp is not installed"
    try:
        if sense is None:
            x, _, flag, info = (daqp.solve(H, f, A, bupper, blower) if opts is None
                                else daqp.solve(H, f, A, bupper, blower, **opts))
        else:
            x, _, flag, info = (daqp.solve(H, f, A, bupper, blower, sense) if opts is None
                                else daqp.solve(H, f, A, bupper, blower, sense, **opts))
    except Exception as e:       # noqa: BLE001  (a crash of the back end is a failed solve)
        typed = _daqp_typed(H, f, A, bupper, blower, sense)
        args = (H, f, A, bupper, blower, sense) if typed else _daqp_arrays(H, f, A, bupper, blower, sense)
        _check_daqp_layout(*args)            # bad input (e.g. a 2-d f) is a CbfkitError, not a failed solve
        if not typed:                        # e.g. int arrays: solved once converted
            return daqp_solve(*args[:5], args[5], check=check, u_ref=u_ref, rtol=rtol, opts=opts)
        return SOLVER_ERROR, None, None, f"daqp raised {type(e).__name__}: {e}"
    if flag != 1 and flag != 2:          # 1 optimal, 2 optimal with soft rows relaxed
        _check_daqp_bounds(bupper, blower)   # (only here: not on the solved path)
        return (INFEASIBLE if flag == -1 else SOLVER_ERROR), None, None, f"daqp exit flag {flag}"
    if check and not _daqp_point_ok(x, A, bupper, blower, u_ref, rtol):
        _check_daqp_bounds(bupper, blower)
        return SOLVER_ERROR, None, None, "daqp point violates a row beyond tolerance"
    return OPTIMAL, x, info["lam"], ""


_INTC = np.dtype(np.intc)


def _daqp_arrays(H, f, A, bupper, blower, sense):
    """:func:`daqp_solve`'s arguments as the arrays DAQP takes (float64; ``sense`` intc), or a
    :class:`CbfkitError` naming the one that is not numeric (NaN / inf are left to DAQP)."""
    out = []
    for name, v in (("H", H), ("f", f), ("A", A), ("bupper", bupper), ("blower", blower)):
        try:
            out.append(np.ascontiguousarray(v, dtype=float))
        except (TypeError, ValueError):
            raise CbfkitError(f"daqp_solve: {name} must be a numeric array, got {v!r}"[:300]) from None
    if sense is not None:
        try:
            sense = np.ascontiguousarray(sense, dtype=_INTC)
        except (TypeError, ValueError, OverflowError):
            raise CbfkitError(f"daqp_solve: sense must be an array of DAQP's int flags, got {sense!r}"[:300]) from None
    return (*out, sense)


def _daqp_typed(H, f, A, bupper, blower, sense) -> bool:
    """True if :func:`daqp_solve`'s arguments are float64 arrays (``sense`` intc or None)."""
    return (all(type(v) is _ND and v.dtype is _F64 for v in (H, f, A, bupper, blower))
            and (sense is None or (type(sense) is _ND and sense.dtype == _INTC)))


def _check_daqp_layout(H, f, A, bupper, blower, sense) -> None:
    """A :class:`CbfkitError` naming the first argument of :func:`daqp_solve` (arrays) that does
    not fit DAQP's layout (``H (n, n)``, ``f (n,)``, ``A (k, n)``, bounds ``(ms + k,)`` with
    ``0 <= ms <= n``, ``sense`` like the bounds)."""
    if H.ndim != 2 or H.shape[0] != H.shape[1]:
        raise CbfkitError(f"daqp_solve: H must have shape (n, n), got {H.shape}")
    n = H.shape[0]
    if f.shape != (n,):
        raise CbfkitError(f"daqp_solve: f must have shape ({n},) for H of shape ({n}, {n}), got {f.shape}")
    if A.ndim != 2 or A.shape[1] != n:
        raise CbfkitError(f"daqp_solve: A must have shape (k, {n}) for H of shape ({n}, {n}), got {A.shape}")
    k = A.shape[0]
    if bupper.ndim != 1 or not k <= bupper.shape[0] <= k + n:
        raise CbfkitError(f"daqp_solve: bupper must have shape (ms + k,) with 0 <= ms <= n (k = {k} rows of A, "
                          f"n = {n}), got {bupper.shape}")
    if blower.shape != bupper.shape:
        raise CbfkitError(f"daqp_solve: blower must have the shape of bupper {bupper.shape}, got {blower.shape}")
    if sense is not None and sense.shape != bupper.shape:
        raise CbfkitError(f"daqp_solve: sense must have the shape of bupper {bupper.shape}, got {sense.shape}")


def _check_daqp_bounds(bupper, blower) -> None:
    """``blower <= bupper`` entrywise, else a :class:`CbfkitError` naming the first crossed entry
    (crossed bounds are a caller's error, not an infeasible problem)."""
    bad = np.flatnonzero(blower > bupper)
    if bad.size:
        i = int(bad[0])
        raise CbfkitError(f"daqp_solve: blower must be <= bupper entrywise, got blower[{i}] = {float(blower[i])!r} > "
                          f"bupper[{i}] = {float(bupper[i])!r} ({bad.size} entries)")


def _daqp_point_ok(x, A, bupper, blower, u_ref, rtol: float) -> bool:
    """:func:`satisfies_rows` on DAQP's layout (two-sided rows and simple bounds; a bound of
    magnitude >= 1e30 is absent), after the exact test (every slack >= 0: then it is True)."""
    k, n = A.shape[0], x.shape[0]
    ms = len(bupper) - k
    r = A @ x
    lo_r, hi_r = (blower[ms:], bupper[ms:]) if ms else (blower, bupper)
    if ((r >= lo_r).all() and (r <= hi_r).all() and math.isfinite(x @ x)
            and (not ms or ((x[:ms] >= blower[:ms]).all() and (x[:ms] <= bupper[:ms]).all()))):
        return True                  # (x @ x finite: every entry finite; else the full test decides)
    has_lo, has_hi = lo_r > -_DAQP_INF, hi_r < _DAQP_INF
    if np.all(has_lo) and not np.any(has_hi):
        rows, rhs = A, lo_r
    else:
        rows = np.concatenate([A[has_lo], -A[has_hi]])
        rhs = np.concatenate([lo_r[has_lo], -hi_r[has_hi]])
    u_min = u_max = None
    if ms:
        u_min = np.full(n, -np.inf); u_max = np.full(n, np.inf)
        u_min[:ms] = np.where(blower[:ms] > -_DAQP_INF, blower[:ms], -np.inf)
        u_max[:ms] = np.where(bupper[:ms] < _DAQP_INF, bupper[:ms], np.inf)
    return satisfies_rows(x, rows, rhs, u_min, u_max, u_ref=u_ref, rtol=rtol)


#: cvxpy's statuses in the vocabulary of :mod:`cbfkit.status` (anything else: solver_error)
_CVXPY_STATUS = {"optimal": OPTIMAL, "optimal_inaccurate": INACCURATE,
                 "infeasible": INFEASIBLE, "infeasible_inaccurate": INFEASIBLE}


def cvxpy_solve(prob, solver: str | None = None, **opts) -> tuple[str, str]:
    """Solve the cvxpy problem ``prob`` with ``solver`` and its options: ``(status, message)``.

    ``status`` is cvxpy's verdict in the vocabulary of :mod:`cbfkit.status` (``"optimal"``,
    ``"optimal_inaccurate"``, ``"infeasible"`` for cvxpy's infeasible or
    infeasible-inaccurate, else ``"solver_error"``, also when the solver raised
    ``cvxpy.error.SolverError``); ``message`` carries cvxpy's own status or the error text.
    The caller checks the point (:func:`satisfies_rows`) before it reports ``"optimal"``.
    A ``TypeError`` (options the solver does not accept) propagates.
    """
    cp = require("cvxpy", "cvxpy", "cbf_qp's cvxpy back end (method='cvxpy', solver=..., DAQP's fallback)")

    try:
        prob.solve(solver=solver, **opts)
    except cp.error.SolverError as e:
        return SOLVER_ERROR, f"cvxpy {solver}: {e}"
    st = prob.status
    return _CVXPY_STATUS.get(st, SOLVER_ERROR), f"cvxpy {solver}: {st}"


def _active_rows(u: list, A: list, b: list) -> list:
    """Rows holding with equality (the test of the cvxpy path)."""
    return [abs(sum(map(mul, a, u)) - bi) <= 1e-6 * (1 + abs(bi)) for a, bi in zip(A, b)]


def _general(u_ref: list, A: list, b: list, lo, hi, m: int, method: str, solver, solver_opts,
             A_arr=None) -> FilterResult:
    """Bounds or more than two rows (validated data as float lists): ``u_ref`` itself if it
    satisfies every row and bound (``method`` ``"auto"`` without a cvxpy solver request; the
    test of the closed form, :data:`EXACT_RTOL`; reported as ``"closed_form"``, with the bits the
    DAQP path returns for it, ``(u_ref / s) s``), else for ``m = 2`` and ``"auto"`` the planar
    closed form (:func:`_planar_m2`), else DAQP
    (``"auto"`` without a cvxpy solver request, or ``"daqp"``), with the cvxpy path and its
    retries (:func:`_cvxpy`) when DAQP is unavailable, fails, reports infeasibility (then
    confirmed or not by cvxpy) or returns a point the row check rejects; the DAQP attempt then
    counts as one retry.

    For ``m <= 2`` floating point never has the last word (issue 25): a point at which two
    nearly parallel constraints hold to round-off (:func:`_suspect`), a DAQP failure or
    rejection (instead of cvxpy), and any cvxpy answer that is not a certified point go to the
    exact enumeration (:func:`_exact_result`, ``method = "enumerate"``), which returns the
    exact minimiser or a certified ``"infeasible"``."""
    if solver is not None or solver_opts is not None:
        solver, solver_opts = _check_solver(solver), _check_solver_opts(solver_opts)
    tried = 0
    C = _as_rows(A, b, lo, hi, m) if m == 2 else None
    if method == "auto" and solver is None and not solver_opts:
        if _rows_ok(u_ref, A, b, u_ref, EXACT_RTOL, lo, hi):     # u_ref satisfies every row and bound
            if not (C is not None and _suspect(u_ref, C, _BORDER)):
                s = max(map(abs, u_ref))
                u = [v / s * s for v in u_ref] if s else list(u_ref)   # as the DAQP path returns it
                return FilterResult(np.array(u), OPTIMAL, np.array(_active_rows(u, A, b), bool), np.zeros(len(A)))
        elif m == 2:                          # the planar closed form
            r = _planar_m2(u_ref[0], u_ref[1], A, b, lo, hi)
            if r:
                return r
    why = ""
    if method == "daqp" or (method == "auto" and solver is None and not solver_opts):
        raw = []
        sol = _daqp_attempt(u_ref, A, b, lo, hi, A_arr, raw)
        if sol is None and raw:               # rejected (e.g. cancellation of a large u_ref): polished
            pol = _polish(u_ref, A, b, lo, hi, raw[0])
            if pol is not None:
                sol = (pol[0].tolist(), pol[1].tolist(), pol[2].tolist())
        if sol is not None and C is not None and _suspect(sol[0], C, 1e-8):
            sol, why = None, "daqp: nearly parallel constraints hold at its point to round-off"
        if sol is not None:
            r = _new_result(FilterResult)
            d = r.__dict__
            d["u"] = _array(sol[0])
            d["status"] = OPTIMAL
            d["active"] = _array(sol[2], bool)
            d["multipliers"] = _array(sol[1])
            d["method"] = "daqp"
            return r
        tried = 1
        if m <= 2:
            return _exact_result(u_ref, A, b, lo, hi, "enumerate", 1, why or "daqp: no certified point")
    arr = lambda v: None if v is None else np.array(v, dtype=float)   # noqa: E731
    res = _cvxpy(np.array(u_ref), np.array(A, dtype=float).reshape(len(A), m), np.array(b, dtype=float),
                 arr(lo), arr(hi), solver, solver_opts)
    if m <= 2 and (res.status != OPTIMAL or (C is not None and _suspect(res.u.tolist(), C, 1e-8))):
        why = res.message or "cvxpy: nearly parallel constraints hold at its point to round-off"
        return _exact_result(u_ref, A, b, lo, hi, "enumerate", res.retries + tried + 1, why)
    return replace(res, retries=res.retries + tried) if tried else res


def _enumerate(u_ref: np.ndarray, A: np.ndarray, b: np.ndarray, u_min, u_max) -> FilterResult:
    """``method="enumerate"``: the exact active-set enumeration for one or two controls
    (:func:`_enumerate_scalar` for ``m = 1``, at most one row, bounds allowed;
    :func:`_enumerate_planar` for ``m = 2``, any number of rows, no bounds)."""
    m, k = u_ref.size, A.shape[0]
    if m == 1 and k <= 1:
        lo = -math.inf if u_min is None else float(u_min[0])
        hi = math.inf if u_max is None else float(u_max[0])
        a, bb = (float(A[0, 0]), float(b[0])) if k else (0.0, -math.inf)
        u = _enumerate_scalar(float(u_ref[0]), a, bb, lo, hi)
        if u is None:                        # infeasible only with the exact certificate
            return _exact_result(u_ref.tolist(), A.tolist(), b.tolist(), None if u_min is None else u_min.tolist(),
                                 None if u_max is None else u_max.tolist(), "enumerate",
                                 why="enumeration: no float candidate satisfies every row and bound")
        act = abs(a * u - bb) <= 1e-6 * (1 + abs(bb)) if k else False
        lam = max((u - float(u_ref[0])) / a, 0.0) if k and act and a != 0.0 else 0.0
        return FilterResult(np.array([u]), OPTIMAL, np.array([act] * k, bool), np.full(k, lam), "enumerate")
    if m == 2 and u_min is None and u_max is None:
        return _enumerate_planar(u_ref, A, b)
    bounds = u_min is not None or u_max is not None
    raise CbfkitError("method='enumerate' handles m = 1 with at most one CBF row (bounds allowed) or "
                      f"m = 2 without input bounds; got m = {m}, {k} rows and bounds={bounds}")


def _enumerate_scalar(u_ref: float, a: float, b: float, lo: float, hi: float) -> float | None:
    """``min (u - u_ref)^2  s.t.  a u >= b,  lo <= u <= hi`` for scalar ``u`` in closed form;
    ``None`` if infeasible.

    A zero row ``0 u >= b`` is satisfied exactly when ``b <= 0`` and infeasible otherwise; any
    other row (however small ``a``) is solved, and the answer is accepted only if it satisfies
    the row and both bounds to a tolerance relative to each (:func:`satisfies_rows`)."""
    if a == 0.0:
        return float(np.clip(u_ref, lo, hi)) if b <= 0.0 else None
    bound = b / a
    low, high = (max(lo, bound), hi) if a > 0 else (lo, min(hi, bound))
    if low > high + 1e-12 * (1 + abs(low)):
        return None
    high = max(high, low)   # round-off: an (almost) single feasible point
    u = float(np.clip(u_ref, low, high))
    if not satisfies_rows(np.array([u]), np.array([[a]]), np.array([b]), lo, hi, u_ref=np.array([u_ref])):
        return None
    return u


def _enumerate_planar(u_ref: np.ndarray, A: np.ndarray, b: np.ndarray,
                      tol: float = EXACT_RTOL) -> FilterResult:
    """Exact solution of ``min ||u - u_ref||^2 s.t. A u >= b`` for ``u in R^2``.

    In the plane the minimiser of a strictly convex QP has at most two active rows
    (generically), so enumerating the empty set, every single row (projection on its line)
    and every pair (intersection of the two lines) and keeping the feasible candidate of
    least cost is exact. ``k`` rows cost ``O(k^2)`` candidates; for the handful of rows of
    a unicycle (4 bounds + obstacles) this is microseconds, against milliseconds for cvxpy.
    A candidate is feasible if it satisfies every row to the relative tolerance ``tol`` of
    :func:`row_violation` (each row measured against its own scale). The multipliers are
    those of the chosen candidate's active rows (``u - u_ref = A_act^T lam``).
    """
    k = len(b)
    cands, sets = [u_ref], [()]
    n2 = np.einsum("ij,ij->i", A, A)
    for i in range(k):
        if n2[i] > 1e-300:
            cands.append(u_ref + (b[i] - A[i] @ u_ref) / n2[i] * A[i]); sets.append((i,))
    for i in range(k):
        for j in range(i + 1, k):
            M = A[[i, j]]
            det = M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]
            if abs(det) > 1e-12 * np.sqrt(n2[i] * n2[j]):
                cands.append(np.linalg.solve(M, b[[i, j]])); sets.append((i, j))
    C = np.array(cands)
    feas = np.all(row_violation(C, A, b) <= tol, axis=1) if k else np.ones(len(C), bool)
    exact = lambda why: _exact_result(u_ref.tolist(), A.tolist(), b.tolist(), None, None,  # noqa: E731
                                      "enumerate", why=why)
    if not feas.any():                      # infeasible only with the exact certificate
        return exact("enumeration: no float candidate satisfies every row")
    cost = np.einsum("ij,ij->i", C - u_ref, C - u_ref)
    cost[~feas] = np.inf
    best = int(np.argmin(cost))
    u = C[best].copy()
    act, lam = np.zeros(k, bool), np.zeros(k)
    rows = sets[best]
    if len(rows) == 1:                      # u = u_ref + lam_i a_i
        i = rows[0]
        act[i], lam[i] = True, float((b[i] - A[i] @ u_ref) / n2[i])
    elif rows:                              # A_act^T lam = u - u_ref (2 x 2, Cramer)
        i, j = rows
        (p0, p1), (q0, q1) = A[i].tolist(), A[j].tolist()
        d0, d1 = (u - u_ref).tolist()
        det = p0 * q1 - q0 * p1
        act[[i, j]] = True
        lam[i], lam[j] = (d0 * q1 - q0 * d1) / det, (p0 * d1 - d0 * p1) / det
    # the float answer is certified by the KKT conditions (feasible, multipliers >= 0) unless
    # two nearly parallel rows are tight there (a thin wedge; the band of the planar closed
    # form, _TIGHT: with _BORDER = 8 eps two nearly anti-parallel rows holding to 1e-14 of their
    # terms passed, and the wrong vertex was returned, differential seed 2026): then decided exactly
    if not np.all(lam >= 0.0) or _suspect(u.tolist(), list(zip(A.tolist(), b.tolist())), _TIGHT):
        return exact("")
    return FilterResult(u, OPTIMAL, act, lam + 0.0, "enumerate")


_METHODS = ("auto", "closed_form", "daqp", "cvxpy", "enumerate")
_F64 = np.dtype(np.float64)
_ND = np.ndarray
_SHAPE2, _SHAPE12, _SHAPE2_2 = (2,), (1, 2), (2, 2)


def _floats(v, ndim: int):
    """``v`` as nested Python floats if it is a float64 ndarray of that ``ndim`` with finite
    entries (checked through their sum; an overflowing sum just declines), else ``None``."""
    if type(v) is not np.ndarray or v.dtype is not _F64 or v.ndim != ndim:
        return None
    out = v.tolist()
    t = sum(out) if ndim == 1 else sum([sum(r) for r in out])
    return out if t - t == 0.0 else None


def _bound_floats(v, m: int):
    """A bound as ``m`` Python floats (a finite scalar or ``(m,)`` float64 array), ``None`` for no
    bound, or ``False`` when it needs the full validation."""
    if v is None:
        return None
    if type(v) is float or type(v) is int or isinstance(v, np.floating):
        f = float(v)
        return [f] * m if -math.inf < f < math.inf else False
    out = _floats(v, 1)
    return out if out is not None and len(out) == m else False


def _fast(u_ref, A, b, u_min, u_max, method, solver, solver_opts):
    """Per-call fast path: float64 arrays (and scalar or array bounds) that pass the checks on
    their Python floats go straight to the float closed form or the DAQP path. ``None`` hands
    the call to the full validation (which then raises the named error or takes the same path)."""
    if (type(u_ref) is not np.ndarray or type(A) is not np.ndarray or type(b) is not np.ndarray
            or u_ref.dtype is not _F64 or A.dtype is not _F64 or b.dtype is not _F64
            or u_ref.ndim != 1 or A.ndim != 2 or b.ndim != 1 or A.shape[1] != u_ref.shape[0]
            or b.shape[0] != A.shape[0] or not u_ref.shape[0]):
        return None
    ul, Al, bl = u_ref.tolist(), A.tolist(), b.tolist()
    t = sum(ul) + sum(bl) + sum(map(sum, Al))
    if t - t != 0.0:                      # NaN or inf (or an overflowing sum): full validation
        return None
    m, k = len(ul), len(Al)
    if u_min is None and u_max is None and k <= 2 and method in ("auto", "closed_form"):
        return _closed_or_general(ul, Al, bl, method)
    if method not in ("auto", "daqp"):
        return None
    lo, hi = _bound_floats(u_min, m), _bound_floats(u_max, m)
    if lo is False or hi is False or (lo is not None and hi is not None and not all(map(le, lo, hi))):
        return None
    if m == 2 and solver is None and solver_opts is None:
        r = _daqp_m2(ul[0], ul[1], Al, bl, lo, hi, method == "auto")
        if r is not None:
            return r
    return _general(ul, Al, bl, lo, hi, m, method, solver, solver_opts, A)


def cbf_qp(u_ref, A, b, u_min=None, u_max=None, *, method: str = "auto",
           solver: str | None = None, solver_opts: dict | None = None) -> FilterResult:
    """Solve the CBF-QP ``min ||u - u_ref||^2`` subject to ``A u >= b``, ``u_min <= u <= u_max``.

    Parameters
    ----------
    u_ref : ``(m,)``  nominal input
    A : ``(k, m)``, b : ``(k,)``  CBF rows (see :func:`cbf_rows`)
    u_min, u_max : ``(m,)`` or scalar, optional  input bounds
    method : ``"auto"`` (closed form when ``k <= 2`` and no bounds, or ``m = 2``; else DAQP,
        falling back to cvxpy; cvxpy directly when ``solver`` or ``solver_opts`` is given), ``"closed_form"``,
        ``"daqp"`` (DAQP, falling back to cvxpy), ``"cvxpy"``, ``"enumerate"`` (the exact
        active-set enumeration for ``m = 1`` with at most one row and any bounds, or ``m = 2``
        with any number of rows and no bounds; ``method = "enumerate"`` in the result)
    solver : cvxpy solver name (default CLARABEL)
    solver_opts : keyword options passed to the cvxpy solver (e.g. tolerances)
    """
    if (type(u_ref) is _ND and type(A) is _ND and type(b) is _ND and u_ref.dtype is _F64 and A.dtype is _F64
            and b.dtype is _F64 and u_ref.shape == _SHAPE2):
        sh = A.shape
        bounded = u_min is not None or u_max is not None
        if not bounded and (sh == _SHAPE12 or sh == _SHAPE2_2) and (method == "auto" or method == "closed_form"):
            # m = 2 and one or two rows: the unrolled closed form on the floats
            if b.shape == sh[:1]:
                u0, u1 = u_ref.tolist()
                r = _closed_form_m2(u0, u1, A.tolist(), b.tolist())     # finiteness checked there
                if r is not None:
                    return r
        elif (method == "auto" and solver is None and solver_opts is None and len(sh) == 2 and sh[1] == 2
              and b.shape == sh[:1] and (bounded or sh[0] > 2)):
            # m = 2 with bounds or more than two rows: the planar closed form, else DAQP (_daqp_m2)
            lo, hi = _bound_floats(u_min, 2), _bound_floats(u_max, 2)
            if (lo is not False and hi is not False
                    and (lo is None or hi is None or (lo[0] <= hi[0] and lo[1] <= hi[1]))):
                u0, u1 = ul = u_ref.tolist()
                Al, bl = A.tolist(), b.tolist()
                r = _planar_m2(u0, u1, Al, bl, lo, hi)
                if r:
                    return r
                if r is None:                  # (False: not finite, validated below)
                    return _general(ul, Al, bl, lo, hi, 2, method, None, None, A)
    fast = _fast(u_ref, A, b, u_min, u_max, method, solver, solver_opts)
    if fast is not None:
        return fast
    u_ref = as_array("u_ref", u_ref, (None,))
    m = u_ref.size
    A = as_array("A", A)                                      # a ragged A: named, not numpy's error
    A = np.atleast_2d(A) if A.size else np.zeros((0, m))
    if A.ndim != 2 or A.shape[1] != m:
        raise CbfkitError(f"A must have shape (k, {m}) for u_ref of shape ({m},) (one column per input), "
                          f"got {A.shape}")
    b = as_array("b", np.atleast_1d(as_array("b", b)), (A.shape[0],))
    u_min, u_max = (_as_bound(name, v, m) for name, v in (("u_min", u_min), ("u_max", u_max)))
    if u_min is not None and u_max is not None and np.any(u_min > u_max):
        raise CbfkitError(f"u_min must be <= u_max elementwise, got {u_min} and {u_max}")
    has_bounds = u_min is not None or u_max is not None
    if method not in _METHODS:
        raise CbfkitError("method must be 'auto', 'closed_form', 'daqp', 'cvxpy' or 'enumerate', "
                          f"got {method!r}")
    if method == "enumerate":
        return _enumerate(u_ref, A, b, u_min, u_max)
    if method == "closed_form" and (has_bounds or A.shape[0] > 2):
        raise CbfkitError("method='closed_form' handles at most 2 CBF rows and no input bounds; "
                          f"got {A.shape[0]} rows and bounds={has_bounds}")
    if method == "closed_form" or (method == "auto" and not has_bounds and A.shape[0] <= 2):
        return _closed_form(u_ref, A, b, method)
    return _general(u_ref.tolist(), A.tolist(), b.tolist(), None if u_min is None else u_min.tolist(),
                    None if u_max is None else u_max.tolist(), m, method, solver, solver_opts)


@dataclass(frozen=True)
class FilterBatch:
    """Outcome of :func:`cbf_qp_batch` / :meth:`cbfkit.filters.SafetyFilter.batch`: one CBF-QP per instance.

    Attributes
    ----------
    u : ``(n, m)``  filtered inputs; NaN in the rows whose status is not ``"optimal"``
        (``"optimal_inaccurate"`` keeps its point), never read those without the status
    status : ``(n,)`` str  the statuses of :class:`FilterResult`
    active : ``(n, k)`` bool, multipliers : ``(n, k)``
    method : ``(n,)`` str  ``"closed_form" | "daqp" | "cvxpy" | "enumerate"``
    retries : ``(n,)`` int
    """

    u: np.ndarray
    status: np.ndarray
    active: np.ndarray
    multipliers: np.ndarray
    method: np.ndarray
    retries: np.ndarray

    @property
    def ok(self) -> np.ndarray:
        """``(n,)`` bool: status ``"optimal"``."""
        return self.status == OPTIMAL

    __eq__ = fields_equal        # field-wise, arrays by value (NaN == NaN); audit 3 finding 10

    def __len__(self) -> int:
        return self.u.shape[0]

    def result(self, i: int) -> FilterResult:
        """Instance ``i`` as a :class:`FilterResult`."""
        st = str(self.status[i])
        u = None if st not in (OPTIMAL, INACCURATE) else self.u[i].copy()
        return FilterResult(u, st, self.active[i].copy(), self.multipliers[i].copy(),
                            str(self.method[i]), int(self.retries[i]))


def cbf_qp_batch(u_ref, A, b, u_min=None, u_max=None, *, method: str = "auto") -> FilterBatch:
    """:func:`cbf_qp` for ``n`` instances at once.

    Parameters
    ----------
    u_ref : ``(n, m)``  nominal inputs
    A : ``(n, k, m)`` or ``(k, m)`` (shared), b : ``(n, k)`` or ``(k,)``  CBF rows
    u_min, u_max : ``(m,)`` or scalar, optional  input bounds (shared by all instances)
    method : as :func:`cbf_qp`; ``"auto"`` and ``"closed_form"`` with ``k <= 2`` and no bounds
        are vectorised (same candidates and acceptance test as the per-call closed form),
        anything else loops over :func:`cbf_qp`.

    Returns
    -------
    FilterBatch  (``result(i)`` is what ``cbf_qp`` returns for instance ``i``)
    """
    U = as_array("u_ref", u_ref, (None, None))
    n, m = U.shape
    A = as_array("A", A)                                      # a ragged A: named, not numpy's error
    A = A if A.size else np.zeros((n, 0, m))
    if A.ndim == 2:
        A = np.broadcast_to(A, (n,) + A.shape)
    A = as_array("A", A, (n, None, m))
    k = A.shape[1]
    b = as_array("b", b)
    if b.ndim == 1 and b.shape != (k,):
        raise CbfkitError(f"b must have shape ({k},) or ({n}, {k}), got {b.shape}")
    b = as_array("b", np.broadcast_to(b, (n, k)) if b.ndim == 1 else b, (n, k))
    if method not in _METHODS:
        raise CbfkitError(f"method must be one of {_METHODS}, got {method!r}")
    bounded = u_min is not None or u_max is not None
    if method == "closed_form" and (bounded or k > 2):
        raise CbfkitError("method='closed_form' handles at most 2 CBF rows and no input bounds; "
                          f"got {k} rows and bounds={bounded}")
    return _batch(U, A, b, u_min, u_max, method)


def _closed_batch_result(ok, U, act, mult, U_ref, rows_of, method: str) -> FilterBatch:
    """The :class:`FilterBatch` of a batched closed form. An instance the vectorised closed form
    did not solve is solved again on its own by :func:`_closed_or_general` (a certified
    infeasibility, DAQP/cvxpy for ``"auto"``, or ``"solver_error"``), never reported infeasible
    without a certificate; ``rows_of(i)`` gives its rows ``(A, b)`` as float lists."""
    n = ok.shape[0]
    status = np.full(n, OPTIMAL, dtype=f"<U{len(INACCURATE)}")
    meth = np.full(n, "closed_form", dtype="<U11")
    retries = np.zeros(n, int)
    for i in np.flatnonzero(~ok):
        r = _closed_or_general(U_ref[i].tolist(), *rows_of(i), method)
        status[i], meth[i], retries[i] = r.status, r.method, r.retries
        act[i], mult[i] = r.active, r.multipliers
        U[i] = np.nan if r.u is None else r.u
    return FilterBatch(U, status, act, mult, meth, retries)


def _batch(U, A, b, u_min, u_max, method) -> FilterBatch:
    n, k, m = A.shape
    if method in ("auto", "closed_form") and u_min is None and u_max is None and k <= 2:
        ok, Uo, act, mult = _closed_form_batch([U[:, j].copy() for j in range(m)],
                                               [([A[:, i, j].copy() for j in range(m)], b[:, i].copy()) for i in range(k)])
        return _closed_batch_result(ok, Uo, act, mult, U, lambda i: (A[i].tolist(), b[i].tolist()), method)
    res = [cbf_qp(U[i], A[i], b[i], u_min, u_max, method=method) for i in range(n)]
    Uo = np.array([np.full(m, np.nan) if r.u is None else r.u for r in res]).reshape(n, m)
    return FilterBatch(Uo, np.array([r.status for r in res]), np.array([r.active for r in res]).reshape(n, k),
                       np.array([r.multipliers for r in res]).reshape(n, k),
                       np.array([r.method for r in res]), np.array([r.retries for r in res]))


def _as_bound(name: str, value, m: int) -> np.ndarray | None:
    """An input bound as a finite ``(m,)`` array (a scalar is broadcast), or None."""
    if value is None:
        return None
    a = as_array(name, value)
    if a.shape not in ((), (1,), (m,)):
        raise CbfkitError(f"{name} must be a scalar or have shape ({m},), got shape {a.shape}")
    return np.broadcast_to(a, (m,)).astype(float)


def _check_solver(solver: str | None) -> str | None:
    """``solver`` must name an installed cvxpy solver (case-insensitive), or be None."""
    if solver is None:
        return None
    cp = require("cvxpy", "cvxpy", "cbf_qp's cvxpy back end (method='cvxpy', solver=..., DAQP's fallback)")

    installed = cp.installed_solvers()
    if not isinstance(solver, str) or solver.upper() not in installed:
        raise CbfkitError(f"solver must be an installed cvxpy solver, one of {installed}, got {solver!r}")
    return solver.upper()


def _check_solver_opts(solver_opts) -> dict | None:
    if solver_opts is not None and not isinstance(solver_opts, dict):
        raise CbfkitError(f"solver_opts must be a dict of solver settings, got {solver_opts!r}")
    return solver_opts
