"""The CBF-QP safety filter.

    u*(x) = argmin_u ||u - u_ref||^2   s.t.   a_i . u >= b_i  (i = 1..k),   u_min <= u <= u_max

with one row per barrier, ``a_i = L_g h_i(x)`` and ``b_i = -(L_f h_i(x) + alpha(h_i(x)))``
(the CBF condition ``L_f h + L_g h u + alpha(h) >= 0``). Without input bounds and with at
most two rows the QP is solved in closed form by enumerating active sets (its KKT
conditions); otherwise through cvxpy. Every result carries a ``status``; an infeasible QP is
reported as ``"infeasible"`` with ``u`` set to ``None``, never as NaN.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from .errors import CbfkitError, as_array, check_positive

OPTIMAL = "optimal"
INFEASIBLE = "infeasible"
SOLVER_ERROR = "solver_error"
INACCURATE = "optimal_inaccurate"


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
    method : ``"closed_form" | "cvxpy"``
    retries : number of solver attempts after the first (0 when the first was accepted;
        see :func:`_cvxpy` for the sequence)
    """

    u: np.ndarray | None
    status: str
    active: np.ndarray = field(default_factory=lambda: np.zeros(0, bool))
    multipliers: np.ndarray = field(default_factory=lambda: np.zeros(0))
    method: str = "closed_form"
    retries: int = 0

    @property
    def ok(self) -> bool:
        return self.status == OPTIMAL


def linear_alpha(gain: float) -> Callable[[np.ndarray], np.ndarray]:
    """Extended class-K function ``alpha(h) = gain * h`` (gain > 0, 1/s)."""
    gain = check_positive("alpha gain", gain)
    return lambda h: gain * np.asarray(h, dtype=float)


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
    scale ``|b_i| + sum_j |a_ij| w_j + atol ||a_i||``, with ``w_j = max(|u_j|, |u_ref_j|)``:
    the size of the terms that make up the row (its componentwise backward error). The
    measure is invariant to multiplying a row by a positive constant, so one large or far
    row does not loosen the test of another. A zero row (``a_i = 0``) reads ``0 >= b_i``: its
    violation is 1 if ``b_i > 0``, else 0. ``atol`` (units of ``u``) is an absolute floor for
    iterative solvers whose tolerance is partly absolute (0 for the exact paths).

    Parameters
    ----------
    u : ``(m,)`` candidate, or ``(n, m)`` candidates (dense ``A`` only)
    A : ``(k, m)`` (dense or scipy.sparse), b : ``(k,)``; u_min, u_max : ``(m,)`` or None
    u_ref : ``(m,)`` optional nominal input (its size enters ``w``)

    Returns
    -------
    ``(..., k + number of bounds)`` relative violations (0 where satisfied; inf for NaN)
    """
    u = np.asarray(u, dtype=float)
    m = u.shape[-1]
    w = np.abs(u) if u_ref is None else np.maximum(np.abs(u), np.abs(np.asarray(u_ref, dtype=float)))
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

    The one acceptance test of every QP path of the package (closed form, cvxpy, OSQP,
    the planar enumeration, the scalar box QP): a result is reported ``"optimal"`` only if
    it passes.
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


def _candidates(u_ref: np.ndarray, A: np.ndarray, b: np.ndarray):
    """KKT candidates of ``min ||u - u_ref||^2 s.t. A u >= b`` for ``k <= 2`` rows: each
    violated row alone active (projection on its line), then both rows active.
    Yields ``(u, active, multipliers)``."""
    k = A.shape[0]
    viol = b - A @ u_ref
    for i in range(k):
        n2 = A[i] @ A[i]
        if viol[i] <= 0 or not (1e-300 < n2 < np.inf):
            continue
        lam = viol[i] / n2               # u = u_ref + lam_i a_i, lam_i = viol_i / ||a_i||^2
        act = np.zeros(k, bool); act[i] = True
        mult = np.zeros(k); mult[i] = lam
        yield u_ref + lam * A[i], act, mult
    if k == 2:  # both rows active: G lam = viol, G = A A^T
        G = A @ A.T
        det = G[0, 0] * G[1, 1] - G[0, 1] ** 2
        if np.isfinite(det) and det > 1e-14 * G[0, 0] * G[1, 1]:
            lam = np.array([G[1, 1] * viol[0] - G[0, 1] * viol[1],
                            G[0, 0] * viol[1] - G[0, 1] * viol[0]]) / det
            if np.all(lam >= 0):
                yield u_ref + A.T @ lam, np.ones(2, bool), lam


def _closed_form(u_ref: np.ndarray, A: np.ndarray, b: np.ndarray) -> FilterResult:
    """Active-set enumeration for at most two rows (the KKT conditions).

    Every candidate is accepted only through :func:`satisfies_rows` (each row to a
    tolerance relative to that row, :data:`EXACT_RTOL`). The candidates are formed first
    from the rows as given (the same arithmetic as before the relative test, so results
    are unchanged where they were right), then, if none passes (rows of extreme scale:
    overflow, underflow or round-off), from the rows scaled to unit norm (same feasible
    set). A zero row ``0 >= b_i`` with ``b_i > 0`` is infeasible.
    """
    k = A.shape[0]
    nrm = _row_norms(A)
    zero = nrm == 0.0
    fail = FilterResult(None, INFEASIBLE, np.zeros(k, bool), np.full(k, np.nan))
    if np.any(zero & (b > 0)):
        return fail
    if satisfies_rows(u_ref, A, b, u_ref=u_ref):
        return FilterResult(u_ref.copy(), OPTIMAL, np.zeros(k, bool), np.zeros(k))
    for u, act, mult in _candidates(u_ref, A, b):
        if satisfies_rows(u, A, b, u_ref=u_ref):
            return FilterResult(u, OPTIMAL, act, mult)
    sc = np.where(zero, 1.0, nrm)
    for u, act, mult in _candidates(u_ref, A / sc[:, None], b / sc):
        if satisfies_rows(u, A, b, u_ref=u_ref):
            return FilterResult(u, OPTIMAL, act, mult / sc)
    return fail


_FALLBACK_OPTS = {"OSQP": {"eps_abs": 1e-10, "eps_rel": 1e-10, "polishing": True, "max_iter": 200000},
                  "CLARABEL": {}}


def _cvxpy_attempt(u_ref, A, b, u_min, u_max, solver: str, solver_opts: dict, scaled: bool):
    """One cvxpy solve; returns ``(status, u, multipliers)`` in the original units.

    ``scaled``: rows divided by their norms and ``u = s w`` with ``s`` the size of ``u``
    (``max |u_ref|``; else of the bounds, else of the rows' offsets): the same minimiser, and
    the solver sees O(1) data."""
    import cvxpy as cp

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
    prob.solve(solver=solver, **solver_opts)
    if prob.status in ("infeasible", "infeasible_inaccurate"):
        return INFEASIBLE, None, None
    if prob.status not in ("optimal", "optimal_inaccurate") or w.value is None:
        return SOLVER_ERROR, None, None
    # cvxpy's dual of "A u >= b" for sum_squares (= ||.||^2, not 1/2||.||^2) is 2*lam of 1/2||.||^2 form
    mult = np.asarray(cons[0].dual_value, dtype=float) * s / (2.0 * n) if k else np.zeros(0)
    return (OPTIMAL if prob.status == "optimal" else INACCURATE), np.asarray(w.value, float) * s, mult


def _cvxpy(u_ref, A, b, u_min, u_max, solver: str | None, solver_opts: dict | None = None) -> FilterResult:
    """cvxpy path with retries.

    Attempts, in order, until one returns a point that :func:`satisfies_rows` accepts
    (tolerances :data:`SOLVER_RTOL`, :data:`SOLVER_ATOL`): (1) the rows as given with the
    requested solver (default CLARABEL) and ``solver_opts``; (2) the same solver on the
    normalised problem (unit rows, ``u`` scaled to O(1)); (3) a second backend (OSQP at
    tolerance 1e-10 with polishing, or CLARABEL when OSQP was requested) on the normalised
    problem. Attempts 2-3 run only when the previous one failed, was inaccurate, was
    rejected by the check, or reported ``"infeasible"`` (confirmed before it is reported).
    ``FilterResult.retries`` counts them. A solve that no attempt accepts is reported as
    ``"infeasible"`` if some attempt certified infeasibility, else ``"optimal_inaccurate"``
    (with its point) if some attempt was inaccurate, else ``"solver_error"``.
    """
    import cvxpy as cp

    k = A.shape[0]
    primary = (solver or "CLARABEL").upper()
    other = "CLARABEL" if primary == "OSQP" else "OSQP"
    attempts = [(primary, dict(solver_opts or {}), False), (primary, dict(solver_opts or {}), True),
                (other, _FALLBACK_OPTS[other], True)]
    seen, inaccurate = [], None
    for n_try, (slv, opts, scaled) in enumerate(attempts):
        try:
            status, uv, mult = _cvxpy_attempt(u_ref, A, b, u_min, u_max, slv, opts, scaled)
        except (TypeError, cp.error.SolverError) as e:
            if n_try == 0 and solver_opts and (isinstance(e, TypeError) or "setting" in str(e).lower()):
                raise CbfkitError(f"solver_opts {solver_opts!r} are not accepted by solver {primary!r}: "
                                  f"{e}") from None
            status, uv, mult = SOLVER_ERROR, None, None
        seen.append(status)
        if uv is not None and satisfies_rows(uv, A, b, u_min, u_max, u_ref=u_ref,
                                             rtol=SOLVER_RTOL, atol=SOLVER_ATOL):
            if status == OPTIMAL:
                active = np.abs(A @ uv - b) <= 1e-6 * (1 + np.abs(b)) if k else np.zeros(0, bool)
                return FilterResult(uv, OPTIMAL, active, mult, "cvxpy", n_try)
            inaccurate = inaccurate or (uv, mult, n_try)
    nan_k = np.full(k, np.nan)
    if INFEASIBLE in seen:
        return FilterResult(None, INFEASIBLE, np.zeros(k, bool), nan_k, "cvxpy", len(attempts) - 1)
    if inaccurate is not None:
        # an inaccurate solve keeps its point but is not "optimal": callers must decide
        uv, mult, _ = inaccurate
        return FilterResult(uv, INACCURATE, np.zeros(k, bool), mult, "cvxpy", len(attempts) - 1)
    return FilterResult(None, SOLVER_ERROR, np.zeros(k, bool), nan_k, "cvxpy", len(attempts) - 1)


def cbf_qp(u_ref, A, b, u_min=None, u_max=None, *, method: str = "auto",
           solver: str | None = None, solver_opts: dict | None = None) -> FilterResult:
    """Solve the CBF-QP ``min ||u - u_ref||^2 s.t. A u >= b, u_min <= u <= u_max``.

    Parameters
    ----------
    u_ref : ``(m,)``  nominal input
    A : ``(k, m)``, b : ``(k,)``  CBF rows (see :func:`cbf_rows`)
    u_min, u_max : ``(m,)`` or scalar, optional  input bounds
    method : ``"auto"`` (closed form when ``k <= 2`` and no bounds), ``"closed_form"``, ``"cvxpy"``
    solver : cvxpy solver name (default CLARABEL)
    solver_opts : keyword options passed to the cvxpy solver (e.g. tolerances)
    """
    u_ref = as_array("u_ref", u_ref, (None,))
    m = u_ref.size
    A = as_array("A", np.atleast_2d(A) if np.size(A) else np.zeros((0, m)), (None, m))
    b = as_array("b", np.atleast_1d(b), (A.shape[0],))
    u_min, u_max = (_as_bound(name, v, m) for name, v in (("u_min", u_min), ("u_max", u_max)))
    if u_min is not None and u_max is not None and np.any(u_min > u_max):
        raise CbfkitError(f"u_min must be <= u_max elementwise, got {u_min} and {u_max}")
    has_bounds = u_min is not None or u_max is not None
    if method not in ("auto", "closed_form", "cvxpy"):
        raise CbfkitError(f"method must be 'auto', 'closed_form' or 'cvxpy', got {method!r}")
    if method == "closed_form" and (has_bounds or A.shape[0] > 2):
        raise CbfkitError("method='closed_form' handles at most 2 CBF rows and no input bounds; "
                          f"got {A.shape[0]} rows and bounds={has_bounds}")
    if method == "closed_form" or (method == "auto" and not has_bounds and A.shape[0] <= 2):
        return _closed_form(u_ref, A, b)
    return _cvxpy(u_ref, A, b, u_min, u_max, _check_solver(solver), _check_solver_opts(solver_opts))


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
    import cvxpy as cp

    installed = cp.installed_solvers()
    if not isinstance(solver, str) or solver.upper() not in installed:
        raise CbfkitError(f"solver must be an installed cvxpy solver, one of {installed}, got {solver!r}")
    return solver.upper()


def _check_solver_opts(solver_opts) -> dict | None:
    if solver_opts is not None and not isinstance(solver_opts, dict):
        raise CbfkitError(f"solver_opts must be a dict of solver settings, got {solver_opts!r}")
    return solver_opts


@dataclass(frozen=True)
class SafetyFilter:
    """A CBF-QP safety filter for barriers defined on a position output ``p = pi(x)``.

    Built by :func:`make_safety_filter`; call it as ``filt(x, u_ref) -> (FilterResult, h)``
    where ``h`` is the ``(k,)`` vector of barrier values at ``x``.
    """

    system: object
    barriers: tuple
    alpha: Callable
    position: Callable[[np.ndarray], np.ndarray]
    position_jacobian: Callable[[np.ndarray], np.ndarray]
    u_min: np.ndarray | None = None
    u_max: np.ndarray | None = None
    method: str = "auto"
    disturbance_bound: float = 0.0

    def rows(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(A, b, h)`` of the CBF rows at state ``x``."""
        p = self.position(x)
        J = self.position_jacobian(x)          # (2, n)
        f, g = self.system.f(x), self.system.g(x)
        h = np.array([bar.value(p) for bar in self.barriers])
        grads = np.array([bar.grad(p) @ J for bar in self.barriers]).reshape(len(self.barriers), -1)
        Lfh, Lgh = grads @ f, grads @ g
        A, b = cbf_rows(Lfh, Lgh, self.alpha(h))
        if self.disturbance_bound:
            # robust CBF for x' = f + g u + d, ||d|| <= d_bar: worst case dh/dx . d = -||dh/dx|| d_bar
            b = b + np.linalg.norm(grads, axis=1) * self.disturbance_bound
        return A, b, h

    def __call__(self, x, u_ref) -> tuple[FilterResult, np.ndarray]:
        x = self.system.check_state(x)
        A, b, h = self.rows(x)
        return cbf_qp(u_ref, A, b, self.u_min, self.u_max, method=self.method), h


def make_safety_filter(system, barriers: Sequence, alpha=1.0, *, position=None,
                       position_jacobian=None, u_min=None, u_max=None,
                       method: str = "auto", disturbance_bound: float = 0.0) -> SafetyFilter:
    """Factory for a relative-degree-one CBF-QP filter (Robotarium-style).

    Parameters
    ----------
    system : :class:`cbfkit.dynamics.ControlAffine`
    barriers : sequence of :class:`cbfkit.barriers.QuadraticBarrier` (already inflated)
    alpha : float or callable  class-K function (a float means ``alpha(h) = alpha * h``)
    position : ``x -> (2,)``; default the first two state coordinates
    position_jacobian : ``x -> (2, n)``; default ``[I 0]``
    disturbance_bound : float >= 0
        Bound ``d_bar`` on an additive disturbance ``x' = f + g u + d``, ``||d|| <= d_bar``;
        each row is tightened by ``||dh/dx|| d_bar`` (a robust CBF). 0 gives the nominal filter.
    """
    disturbance_bound = check_positive("disturbance_bound", disturbance_bound, allow_zero=True)
    if len(barriers) == 0:
        raise CbfkitError("barriers must contain at least one barrier")
    if position is None:
        sel = np.zeros((2, system.n)); sel[0, 0] = sel[1, 1] = 1.0
        position, position_jacobian = (lambda x: x[:2]), (lambda x: sel)
    elif position_jacobian is None:
        raise CbfkitError("position_jacobian is required when position is given")
    return SafetyFilter(system, tuple(barriers), as_alpha(alpha), position, position_jacobian,
                        _as_bound_lazy("u_min", u_min, system.m), _as_bound_lazy("u_max", u_max, system.m),
                        method, disturbance_bound)
def _as_bound_lazy(name: str, value, m: int):
    """Shape-check a bound at construction; NaN is reported at the first call (by :func:`cbf_qp`)."""
    if value is None:
        return None
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise CbfkitError(f"{name} must be a numeric array, got {value!r}") from None
    if a.shape not in ((), (1,), (m,)):
        raise CbfkitError(f"{name} must be a scalar or have shape ({m},), got shape {a.shape}")
    return np.broadcast_to(a, (m,))


from .kkt import clf_cbf_qp  # noqa: E402,F401  (paper A eqs. 34-50)
