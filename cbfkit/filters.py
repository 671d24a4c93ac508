"""Safety filters: a control-affine system, barriers and a class-K gain, built once, then called per state.

:func:`make_safety_filter` checks everything once (system, barriers and their relative degrees, gains,
bounds) and returns a :class:`SafetyFilter`; calling it with ``(x, u_ref)`` builds the CBF rows
(relative degree 1: ``L_f h + L_g h u >= -alpha(h)``; relative degree 2: the HOCBF row on
``psi1 = L_f h + alpha1 h``) and solves the CBF-QP with :func:`cbfkit.qp.cbf_qp`'s back ends,
:meth:`SafetyFilter.batch` does the same for an array of states. This is the Robotarium's
barrier-certificate factory in cbfpy's config-then-filter form.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from operator import mul
from typing import Callable, Sequence

import numpy as np

from .errors import CbfkitError, CbfkitWarning, as_array, check_positive, is_complex
from .qp import (DAQP_RTOL, EXACT_RTOL, _METHODS, FilterBatch, FilterResult, LinearAlpha, _F64, _ND,
                 _array, _as_bound, _batch, _bound_floats, _cf1, _cf2, _closed_batch_result, _closed_form_batch_m2,
                 _closed_form_m2, _closed_or_general, _daqp_m2, _general, as_alpha, cbf_qp,
                 cbf_rows, satisfies_rows)
from .status import INACCURATE, OPTIMAL, SOLVER_ERROR

_empty = np.empty

def _planar_position(x):
    """Default position output: the first two state coordinates."""
    return x[:2]


@dataclass(frozen=True)
class _PlanarSelector:
    """Jacobian ``[I 0]`` (``(2, n)``) of :func:`_planar_position`."""

    n: int

    def __call__(self, x) -> np.ndarray:
        sel = np.zeros((2, self.n)); sel[0, 0] = sel[1, 1] = 1.0
        return sel


@dataclass(frozen=True)
class SafetyFilter:
    """A CBF-QP safety filter for any :class:`cbfkit.barriers.Barrier`: barriers on a position
    output ``p = pi(x)`` or on the full state, of relative degree 1 or 2.

    Built by :func:`make_safety_filter` (built directly or by ``dataclasses.replace`` it runs
    the same checks); call it as ``filt(x, u_ref) -> (FilterResult, h)``
    where ``h`` is the ``(k,)`` vector of barrier values at ``x``, or over many states with
    :meth:`batch`. Row ``j`` is ``L_f h_j + L_g h_j u >= -alpha(h_j)`` for a barrier of
    relative degree 1 and, for relative degree 2 (``L_g h_j = 0``), the high-order CBF row
    ``L_f psi_j + L_g psi_j u >= -alpha(psi_j)`` with ``psi_j = L_f h_j + alpha1 h_j``. A
    filter on the default position with quadratic barriers of relative degree 1 and a linear
    class-K function evaluates its rows and (at most two rows, no bounds) its QP on Python
    floats, the checks of the inputs having been done when it was built.

    With a time-varying barrier (``h(t, y)``, e.g. :func:`cbfkit.barriers.moving_disk`) the
    filter is called as ``filt(x, u_ref, t=t)`` and its row carries ``dh/dt``
    (:attr:`time_varying`); with ``weight`` it minimises ``(u - u_ref)^T W (u - u_ref)``
    (:func:`_weighted_qp`). :attr:`derivative_check` holds the build-time comparison of
    hand-written derivatives with JAX's (see :class:`cbfkit.barriers.FunctionBarrier`).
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
    alpha1: float = 1.0
    sample_time: float | None = None
    sampled_bounds: "SampledDataBounds | None" = None
    weight: np.ndarray | None = None
    sample_margin: float = field(default=0.0, init=False, compare=False)
    sampling_note: str = field(default="", init=False, compare=False)
    _quad: tuple | None = field(default=None, init=False, repr=False, compare=False)
    _plan: tuple | None = field(default=None, init=False, repr=False, compare=False)
    _kinds: tuple | None = field(default=None, init=False, repr=False, compare=False)
    _weight: "_Weight | None" = field(default=None, init=False, repr=False, compare=False)
    _bars: tuple = field(default=(), init=False, repr=False, compare=False)
    _tv: tuple | None = field(default=None, init=False, repr=False, compare=False)
    derivative_check: tuple = field(default=(), init=False, compare=False)

    def __post_init__(self):
        from .barriers import QuadraticBarrier

        _check_parameters(self)
        object.__setattr__(self, "_weight", _check_weight(self.weight, self.system.m))
        kinds = _barrier_kinds(self)
        object.__setattr__(self, "_bars", _in_float64(self, kinds))
        tv = _time_varying(self, kinds)
        if tv is not None:
            object.__setattr__(self, "_tv", tv)
        if tv is not None or any(kind != (False, 1, False) for kind in kinds):
            object.__setattr__(self, "_kinds", kinds)
        _check_relative_degrees(self, kinds)
        object.__setattr__(self, "derivative_check", _derivative_check(self, kinds))
        if self.sample_time is not None:
            _configure_sampling(self, kinds)           # may clip alpha or set sample_margin
        if (not self.sample_margin and self._weight is None and self.position is _planar_position and isinstance(self.alpha, LinearAlpha) and self._kinds is None
                and all(isinstance(bar, QuadraticBarrier) for bar in self.barriers)):
            # (cx, cy, E00, E01, E10, E11, rho^2) per barrier, for the float and batched rows
            quad = tuple((*bar.center, *bar.E[0], *bar.E[1], bar.rho ** 2) for bar in self.barriers)
            object.__setattr__(self, "_quad", quad)
            object.__setattr__(self, "_plan", self._float_plan())

    def _float_plan(self):
        """What the per-call float path needs, checked once here: the state and input shapes,
        the bounds as floats (or None), the first two rows of ``F`` (None if zero) and ``G`` of a
        linear system (``system.linear``, verified against ``f`` and ``g`` at a probe state), or
        None to call ``f`` and ``g``. None (no float path) when a bound is not finite."""
        n, m = self.system.n, self.system.m
        lo, hi = _bound_floats(self.u_min, m), _bound_floats(self.u_max, m)
        if lo is False or hi is False:
            return None
        lin = _linear_form(self.system)
        if lin is not None:
            F, G = lin
            lin = (None if not F[:2].any() else F[:2].tolist(), G[:2].tolist())
        closed = lo is None and hi is None and m == 2 and len(self._quad) <= 2 and self.method in ("auto", "closed_form")
        fused = None
        if closed and lin is not None and len(self._quad) in (1, 2):
            (g00, g01), (g10, g11) = lin[1]
            if lin[0] is None and (g00, g01, g10, g11) == (1.0, 0.0, 0.0, 1.0) and all(
                    q[2:6] == (1.0, 0.0, 0.0, 1.0) for q in self._quad):
                # no drift on the position, G's position rows I, disks: the rows without their
                # products by exact zeros and ones (the same values, up to the sign of a zero)
                fused = (_fused_disks, (self.alpha.gain, self.disturbance_bound,
                                        tuple((q[0], q[1], q[6]) for q in self._quad)))
            else:
                fused = (_fused_m2, (lin[0], g00, g01, g10, g11, self.alpha.gain, self.disturbance_bound,
                                     self._quad))
        return (n,), (m,), lo, hi, lin, closed, fused

    @property
    def time_varying(self) -> bool:
        """True if some barrier is time-varying (``h(t, y)``): the filter is then called with the
        time, ``filt(x, u_ref, t=t)``."""
        return self._tv is not None

    def rows(self, x: np.ndarray, t: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(A, b, h)`` of the CBF rows at state ``x`` (and time ``t`` in s, required with a
        time-varying barrier, ignored otherwise): ``A (k, m)``, ``b (k,)``, the barrier values
        ``h (k,)``."""
        if self._kinds is not None:
            return self._general_rows(x, t)
        p = self.position(x)
        J = self.position_jacobian(x)          # (2, n)
        f, g = self.system.f(x), self.system.g(x)
        h = np.array([bar.value(p) for bar in self._bars])
        grads = np.array([bar.grad(p) @ J for bar in self._bars]).reshape(len(self.barriers), -1)
        Lfh, Lgh = grads @ f, grads @ g
        A, b = cbf_rows(Lfh, Lgh, self.alpha(h))
        if self.disturbance_bound:
            # robust CBF for x' = f + g u + d, ||d|| <= d_bar: worst case dh/dx . d = -||dh/dx|| d_bar
            b = b + np.linalg.norm(grads, axis=1) * self.disturbance_bound
        if self.sample_margin:                         # sampled-data margin (SampledDataBounds)
            b = b + self.sample_margin
        return A, b, h

    def _general_rows(self, x: np.ndarray, t: float | None = None):
        """:meth:`rows` with barriers on the state, of relative degree 2 or time-varying: per
        barrier the gradient ``dh/dx`` (``dh/dy J`` on the position), then for relative degree 2
        the row of ``psi = L_f h + alpha1 h`` in place of that of ``h``; a time-varying barrier's
        row ``dh/dt + L_f h + L_g h u >= -alpha(h)`` (its methods called at ``(t, y)``)."""
        if self._tv is not None:
            return self._tv_rows(x, _check_time(t, self._tv))
        kinds = self._kinds
        pos = any(not st for st, _, _ in kinds)
        p = self.position(x) if pos else None
        J = self.position_jacobian(x) if pos else None
        f, g = self.system.f(x), self.system.g(x)
        k, n = len(kinds), self.system.n
        h = np.array([float(bar.value(x if st else p)) for bar, (st, _, _) in zip(self._bars, kinds)])
        grads = np.array([np.asarray(bar.grad(x), dtype=float) if st else bar.grad(p) @ J
                          for bar, (st, _, _) in zip(self._bars, kinds)]).reshape(k, n)
        Lf, Lg = grads @ f, grads @ g
        z = h.copy()                                   # the argument of alpha: h, or psi
        for j, (bar, (st, rd, lie2)) in enumerate(zip(self._bars, kinds)):
            if rd == 2:
                Lfh, Lf2h, LgLfh = _second_order(bar, st, lie2, x, p, J, f, g, grads[j], self.system)
                z[j] = Lfh + self.alpha1 * h[j]        # psi_1 = L_f h + alpha_1 h
                Lf[j] = Lf2h + self.alpha1 * Lfh       # L_f psi_1
                Lg[j] = LgLfh                          # L_g psi_1 (L_g h = 0)
        A, b = cbf_rows(Lf, Lg, self.alpha(z))
        if self.disturbance_bound:                     # relative degree 1 only (checked when built)
            b = b + np.linalg.norm(grads, axis=1) * self.disturbance_bound
        if self.sample_margin:                         # sampled-data margin (relative degree 1 only)
            b = b + self.sample_margin
        return A, b, h

    def _tv_rows(self, x: np.ndarray, t: float):
        """:meth:`_general_rows` of a filter with time-varying barriers (relative degree 1, checked
        when built) at time ``t`` (s): ``b_j`` lowered by ``dh_j/dt``."""
        kinds, tv = self._kinds, self._tv
        frozen = tuple(_AtTime(bar, t) if v else bar for bar, v in zip(self._bars, tv))
        A, b, h = SafetyFilter._general_rows(_Rows(self, frozen), x)
        dt = np.array([float(bar.dt(t, x if st else self.position(x))) if v else 0.0
                       for bar, v, (st, _, _) in zip(self._bars, tv, kinds)])
        return A, b - dt, h

    def _float_rows(self, x: np.ndarray, xl: list):
        """:meth:`rows` on Python floats (quadratic barriers, default position, linear alpha)."""
        lin = self._plan[4]
        if lin is None:
            f, g = self.system.f(x).tolist(), self.system.g(x).tolist()
            f0, f1, g0, g1 = f[0], f[1], g[0], g[1]
        else:
            F, (g0, g1) = lin
            f0, f1 = (0.0, 0.0) if F is None else (sum(map(mul, r, xl)) for r in F)
        px, py = xl[0], xl[1]
        gain, dbar = self.alpha.gain, self.disturbance_bound
        A, b, h = [], [], []
        two = len(g0) == 2
        if two:
            g00, g01, g10, g11 = g0[0], g0[1], g1[0], g1[1]
        for cx, cy, e00, e01, e10, e11, r2 in self._quad:
            dx, dy = px - cx, py - cy
            ex, ey = e00 * dx + e01 * dy, e10 * dx + e11 * dy      # E (p - c)
            hi = dx * ex + dy * ey - r2
            gx, gy = 2.0 * ex, 2.0 * ey                            # dh/dp
            bi = -(gx * f0 + gy * f1 + gain * hi)                  # -(L_f h + alpha(h))
            if dbar:
                bi += math.hypot(gx, gy) * dbar
            # L_g h
            A.append([gx * g00 + gy * g10, gx * g01 + gy * g11] if two else [gx * u + gy * v for u, v in zip(g0, g1)])
            b.append(bi)
            h.append(hi)
        return A, b, h

    def __call__(self, x, u_ref, t: float | None = None) -> tuple[FilterResult, np.ndarray]:
        """The filtered input at state ``x (n,)`` for the nominal ``u_ref (m,)`` (at time ``t`` in
        s: required with a time-varying barrier, ignored otherwise): ``(FilterResult, h (k,))``."""
        plan = self._plan
        # float64 by identity, or by value: an unpickled array (a worker's) has its own dtype object
        if (plan is not None and type(x) is _ND and type(u_ref) is _ND and (x.dtype is _F64 or x.dtype == _F64)
                and (u_ref.dtype is _F64 or u_ref.dtype == _F64) and x.shape == plan[0] and u_ref.shape == plan[1]):
            xl, ul = x.tolist(), u_ref.tolist()
            t = sum(xl)
            if plan[6] is not None and t - t == 0.0:
                # linear system, m = 2, 1-2 rows, no bounds; a u_ref that is not finite makes some
                # b_i - a_i . u_ref non-finite, which the closed form declines (checked below)
                fn, c = plan[6]
                out = fn(c, xl, ul)
                if out is not None:
                    return out
            t += sum(ul)
            if t - t == 0.0:                   # finite (an overflowing sum: the checks below)
                A, b, h = self._float_rows(x, xl)
                if plan[5]:                    # m = 2, <= 2 rows, no bounds: unrolled closed form
                    r = _closed_form_m2(ul[0], ul[1], A, b)
                    if r is not None:
                        return r, _array(h)
                m, lo, hi = len(ul), plan[2], plan[3]
                if not math.isfinite(sum(b) + sum([sum(a) for a in A])):
                    return self._validated_call(x, u_ref)          # rows not finite: reported
                if len(A) <= 2 and lo is None and hi is None and self.method in ("auto", "closed_form"):
                    return _closed_or_general(ul, A, b, self.method), _array(h)
                if self.method in ("auto", "daqp") and (lo is None or hi is None
                                                        or all(x <= y for x, y in zip(lo, hi))):
                    r = _daqp_m2(ul[0], ul[1], A, b, lo, hi, self.method == "auto") if m == 2 else None
                    return (r or _general(ul, A, b, lo, hi, m, self.method, None, None)), _array(h)
                return cbf_qp(u_ref, np.array(A).reshape(len(A), -1), np.array(b), self.u_min, self.u_max,
                              method=self.method), np.array(h)
        return self._validated_call(x, u_ref, t)

    def _validated_call(self, x, u_ref, t: float | None = None) -> tuple[FilterResult, np.ndarray]:
        """The checked path of :meth:`__call__` (what it does when the float path declines):
        ``x`` and ``u_ref`` checked and named, the rows of :meth:`rows`, then :func:`cbf_qp`. Rows
        that are not finite at ``x`` (a barrier's value or derivatives NaN or inf there, or an
        overflow) give the result ``"solver_error"`` with ``u = None``: a reported failure, not
        a CbfkitError about ``A`` or ``b``, which the caller did not pass."""
        x = self.system.check_state(x)
        as_array("u_ref", u_ref, (self.system.m,))          # named; cbf_qp takes u_ref as given
        A, b, h = self.rows(x, t)
        if not (np.all(np.isfinite(A)) and np.all(np.isfinite(b))):
            k = len(self.barriers)
            return FilterResult(None, SOLVER_ERROR, np.zeros(k, bool), np.full(k, np.nan),
                                message="the CBF rows are not finite at x (a barrier's value or derivatives "
                                        "NaN or inf there, or an overflow)"), h
        if self._weight is not None:
            return _weighted_qp(self._weight, u_ref, A, b, self.u_min, self.u_max, self.method), h
        return cbf_qp(u_ref, A, b, self.u_min, self.u_max, method=self.method), h

    def batch_rows(self, X, t=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`rows` at each of ``X (N, n)`` (and time ``t``: a float or ``(N,)``, s, for a
        time-varying barrier): ``A (N, k, m)``, ``b (N, k)``, ``h (N, k)``.

        Vectorised for quadratic barriers on the default position with a linear class-K
        function when the system's ``f``, ``g`` accept a batch (``system.batched``); else one
        :meth:`rows` call per state."""
        X = as_array("X", X, (None, self.system.n))
        N, k, m = X.shape[0], len(self.barriers), self.system.m
        if self._quad is None or not getattr(self.system, "batched", False):
            T = [None] * N if self._tv is None else np.broadcast_to(_check_time(t, self._tv, N), (N,))
            out = [self.rows(x, ti) for x, ti in zip(X, T)]
            return (np.array([o[0] for o in out]).reshape(N, k, m), np.array([o[1] for o in out]).reshape(N, k),
                    np.array([o[2] for o in out]).reshape(N, k))
        q = np.array(self._quad)                                    # (k, 7)
        F, G = self.system.f(X), self.system.g(X)                  # (N, n), (N, n, m)
        D = X[:, None, :2] - q[None, :, :2]                         # (N, k, 2)
        ex = q[:, 2] * D[..., 0] + q[:, 3] * D[..., 1]
        ey = q[:, 4] * D[..., 0] + q[:, 5] * D[..., 1]
        h = D[..., 0] * ex + D[..., 1] * ey - q[:, 6]
        gx, gy = 2.0 * ex, 2.0 * ey
        b = -(gx * F[:, None, 0] + gy * F[:, None, 1] + self.alpha.gain * h)
        if self.disturbance_bound:
            b = b + np.hypot(gx, gy) * self.disturbance_bound
        A = gx[..., None] * G[:, None, 0, :] + gy[..., None] * G[:, None, 1, :]
        return A, b, h

    def batch(self, X, U_ref, t=None) -> tuple[FilterBatch, np.ndarray]:
        """The filter at ``N`` states at once: ``X (N, n)``, ``U_ref (N, m)`` (``t``: a float or
        ``(N,)`` times in s, for a time-varying barrier) ->
        ``(FilterBatch, h (N, k))`` (instance ``i`` as ``filt(X[i], U_ref[i])``; where the rows
        are not finite at a state, that instance is ``"solver_error"`` with ``u`` NaN)."""
        plan = self._plan
        if plan is not None and plan[5] and plan[4] is not None:
            # linear system, m = 2, <= 2 rows, no bounds: rows and QP in component form
            X = as_array("X", X, (None, self.system.n))
            U = as_array("U_ref", U_ref, (X.shape[0], 2))
            with np.errstate(over="ignore", invalid="ignore"):    # rows not finite: reported below
                rows, h = self._component_rows(X)
            if all(np.all(np.isfinite(a0)) and np.all(np.isfinite(a1)) and np.all(np.isfinite(bi))
                   for a0, a1, bi in rows):
                return self._component_batch(rows, U), h
            ok = np.logical_and.reduce([np.isfinite(v) for r in rows for v in r])
            sub = self._component_batch([tuple(v[ok] for v in r) for r in rows], U[ok]) if ok.any() else None
            return _with_failed_rows(sub, ok, len(rows), 2), h
        with np.errstate(over="ignore", invalid="ignore"):
            A, b, h = self.batch_rows(X, t)
        U = as_array("U_ref", U_ref, (A.shape[0], self.system.m))
        solve = _batch if self._weight is None else self._weight.batch
        if np.all(np.isfinite(A)) and np.all(np.isfinite(b)):
            return solve(U, A, b, self.u_min, self.u_max, self.method), h
        ok = np.isfinite(A).all(axis=(1, 2)) & np.isfinite(b).all(axis=1)
        sub = solve(U[ok], A[ok], b[ok], self.u_min, self.u_max, self.method) if ok.any() else None
        return _with_failed_rows(sub, ok, A.shape[1], self.system.m), h

    def _component_batch(self, rows: list, U: np.ndarray) -> FilterBatch:
        """The batched closed form on :meth:`_component_rows`' finite rows (``U (N, 2)``)."""
        res = _closed_form_batch_m2(U[:, 0].copy(), U[:, 1].copy(), rows)
        return _closed_batch_result(*res, U, lambda i: ([[float(a0[i]), float(a1[i])] for a0, a1, _ in rows],
                                                        [float(bi[i]) for _, _, bi in rows]), self.method)

    def _component_rows(self, X: np.ndarray):
        """:meth:`batch_rows` of a linear system with ``m = 2`` as component arrays: a list of
        ``(a0, a1, b)`` per barrier (``(N,)`` each) and ``h (N, k)``. The same formulas, with
        the products by the constant coefficients that are exactly 0 or 1 left out (the same
        values up to the sign of a zero)."""
        F, (g0, g1) = self._plan[4]
        cols = [np.ascontiguousarray(X[:, j]) for j in range(X.shape[1])]
        px, py = cols[0], cols[1]
        f0, f1 = (None, None) if F is None else (_lin_comb(r, cols) for r in F)
        gain, dbar = self.alpha.gain, self.disturbance_bound
        rows, h = [], np.empty((X.shape[0], len(self._quad)))
        for i, (cx, cy, e00, e01, e10, e11, r2) in enumerate(self._quad):
            dx, dy = px - cx, py - cy
            ex, ey = _lin_comb((e00, e01), (dx, dy)), _lin_comb((e10, e11), (dx, dy))   # E (p - c)
            hi = dx * ex + dy * ey - r2
            h[:, i] = hi
            gx, gy = 2.0 * ex, 2.0 * ey                                                  # dh/dp
            t = hi if gain == 1.0 else gain * hi
            bi = -(t if F is None else gx * f0 + gy * f1 + t)                           # -(L_f h + alpha(h))
            if dbar:
                bi = bi + np.hypot(gx, gy) * dbar
            rows.append((_lin_comb((g0[0], g1[0]), (gx, gy)), _lin_comb((g0[1], g1[1]), (gx, gy)), bi))   # L_g h
        return rows, h


def _fused_m2(c: tuple, xl: list, ul: list):
    """:meth:`SafetyFilter._float_rows` and :func:`_closed_form_m2` in one pass for a linear system
    with ``m = 2`` and one or two quadratic barriers (``c``: the constants of the plan), unrolled:
    the same expressions in the same order (the same bits), the rows kept as floats. Returns
    ``(FilterResult, h)``, or ``None`` when the unrolled closed form decides nothing (the caller
    then takes the general float path)."""
    F, g00, g01, g10, g11, gain, dbar, quad = c
    if F is None:
        f0 = f1 = 0.0
    else:
        f0, f1 = sum(map(mul, F[0], xl)), sum(map(mul, F[1], xl))
    px, py = xl[0], xl[1]
    u0, u1 = ul
    cx, cy, e00, e01, e10, e11, r2 = quad[0]                   # barrier 0
    dx, dy = px - cx, py - cy
    ex, ey = e00 * dx + e01 * dy, e10 * dx + e11 * dy          # E (p - c)
    h0 = dx * ex + dy * ey - r2
    gx, gy = 2.0 * ex, 2.0 * ey                                # dh/dp
    b0 = -(gx * f0 + gy * f1 + gain * h0)                      # -(L_f h + alpha(h))
    if dbar:
        b0 += math.hypot(gx, gy) * dbar
    a0, a1 = gx * g00 + gy * g10, gx * g01 + gy * g11          # L_g h
    if len(quad) == 1:
        r = _cf1(u0, u1, a0, a1, b0)
        return None if r is None else (r, _array([h0]))
    cx, cy, e00, e01, e10, e11, r2 = quad[1]                   # barrier 1, the same expressions
    dx, dy = px - cx, py - cy
    ex, ey = e00 * dx + e01 * dy, e10 * dx + e11 * dy
    h1 = dx * ex + dy * ey - r2
    gx, gy = 2.0 * ex, 2.0 * ey
    b1 = -(gx * f0 + gy * f1 + gain * h1)
    if dbar:
        b1 += math.hypot(gx, gy) * dbar
    r = _cf2(u0, u1, a0, a1, b0, gx * g00 + gy * g10, gx * g01 + gy * g11, b1)
    return None if r is None else (r, _array([h0, h1]))


def _with_failed_rows(sub: FilterBatch | None, ok: np.ndarray, k: int, m: int) -> FilterBatch:
    """The :class:`FilterBatch` of all ``N = len(ok)`` instances: ``sub``'s (solved on the
    instances ``ok``) and, where the CBF rows are not finite (a barrier NaN or inf at the state,
    or an overflow), ``"solver_error"`` with ``u`` and ``multipliers`` NaN, as the per-call
    filter reports them."""
    n = ok.shape[0]
    u, mult = np.full((n, m), np.nan), np.full((n, k), np.nan)
    status = np.full(n, SOLVER_ERROR, dtype=f"<U{len(INACCURATE)}")
    act, meth, retries = np.zeros((n, k), bool), np.full(n, "closed_form", dtype="<U11"), np.zeros(n, int)
    if sub is not None:
        u[ok], mult[ok], status[ok], act[ok], meth[ok], retries[ok] = (
            sub.u, sub.multipliers, sub.status, sub.active, sub.method, sub.retries)
    return FilterBatch(u, status, act, mult, meth, retries)


def _fused_disks(c: tuple, xl: list, ul: list):
    """:func:`_fused_m2` for disks ``|p - c|^2 - rho^2`` on a system with ``p' = u`` (no drift on
    the position, ``G``'s position rows the identity), as the single integrator's: the same
    expressions without the products by the exact zeros and ones of ``E`` and ``G`` (the same
    values, up to the sign of a zero). ``c``: ``(gain, disturbance bound, ((cx, cy, rho^2), ...))``."""
    gain, dbar, disks = c
    px, py = xl[0], xl[1]
    u0, u1 = ul
    cx, cy, r2 = disks[0]                                      # barrier 0
    dx, dy = px - cx, py - cy
    h0 = dx * dx + dy * dy - r2
    a0, a1 = 2.0 * dx, 2.0 * dy                                # dh/dp = L_g h
    b0 = -(gain * h0)                                          # -(L_f h + alpha(h)), L_f h = 0
    if dbar:
        b0 += math.hypot(a0, a1) * dbar
    if len(disks) == 1:
        r = _cf1(u0, u1, a0, a1, b0)
        if r is None:
            return None
        h = _empty(1)
        h[0] = h0
        return r, h
    cx, cy, r2 = disks[1]                                      # barrier 1, the same expressions
    dx, dy = px - cx, py - cy
    h1 = dx * dx + dy * dy - r2
    c0, c1 = 2.0 * dx, 2.0 * dy
    b1 = -(gain * h1)
    if dbar:
        b1 += math.hypot(c0, c1) * dbar
    r = _cf2(u0, u1, a0, a1, b0, c0, c1, b1)
    if r is None:
        return None
    h = _empty(2)
    h[0] = h0
    h[1] = h1
    return r, h


def _linear_form(system) -> tuple[np.ndarray, np.ndarray] | None:
    """``(F (n, n), G (n, m))`` of ``system.linear`` (``f(x) = F x``, ``g(x) = G``), checked against
    ``f`` and ``g`` at a probe state, or None when the system declares none."""
    lin = getattr(system, "linear", None)
    if lin is None:
        return None
    n, m = system.n, system.m
    F, G = (np.asarray(M, dtype=float) for M in lin)
    if F.shape != (n, n) or G.shape != (n, m) or not (np.all(np.isfinite(F)) and np.all(np.isfinite(G))):
        raise CbfkitError(f"system.linear must be finite (F, G) of shapes ({n}, {n}), ({n}, {m}), "
                          f"got shapes {F.shape}, {G.shape}")
    probe = np.linspace(0.5, 1.5, n)
    if not (np.allclose(system.f(probe), F @ probe, rtol=1e-12, atol=1e-12)
            and np.allclose(system.g(probe), G, rtol=1e-12, atol=1e-12)):
        raise CbfkitError("system.linear = (F, G) does not match f(x) = F x, g(x) = G at a probe state")
    return F, G


def _check_parameters(filt) -> None:
    """The checks of a filter's parameters (:func:`make_safety_filter`'s arguments), run by
    :meth:`SafetyFilter.__post_init__`: a filter built directly, or by ``dataclasses.replace``, is
    checked as one built by the factory. Stores the normalised values (``barriers`` a tuple,
    ``alpha`` a callable, the bounds ``(m,)`` float arrays, the gains floats); raises
    :class:`CbfkitError` naming the parameter."""
    def put(name, value):
        object.__setattr__(filt, name, value)

    system = filt.system
    n, m = getattr(system, "n", None), getattr(system, "m", None)
    if (isinstance(n, bool) or isinstance(m, bool) or not isinstance(n, (int, np.integer))
            or not isinstance(m, (int, np.integer)) or n < 1 or m < 1
            or not (callable(getattr(system, "f", None)) and callable(getattr(system, "g", None)))):
        raise CbfkitError(f"system must be a control-affine system with integer n, m >= 1 and callables f, g "
                          f"(cbfkit.dynamics.ControlAffine), got {system!r}")
    put("disturbance_bound", check_positive("disturbance_bound", filt.disturbance_bound, allow_zero=True))
    put("alpha1", check_positive("alpha1", filt.alpha1))
    barriers = filt.barriers
    if not isinstance(barriers, (list, tuple)):
        raise CbfkitError(f"barriers must be a list or tuple of barriers (e.g. [disk(...)]), got "
                          f"{type(barriers).__name__}")
    if len(barriers) == 0:
        raise CbfkitError("barriers must contain at least one barrier")
    put("barriers", tuple(barriers))
    alpha = filt.alpha
    if isinstance(alpha, LinearAlpha):
        check_positive("alpha gain", alpha.gain)
    elif not callable(alpha):
        put("alpha", as_alpha(alpha))               # a gain: "alpha gain must be ..." if not > 0
    else:
        _check_class_k(alpha)
    if filt.method not in _METHODS:
        raise CbfkitError(f"method must be one of {_METHODS}, got {filt.method!r}")
    if filt.method == "cvxpy":                      # a missing extra is reported when the filter is built
        from ._optional import require

        require("cvxpy", "cvxpy", "make_safety_filter(method='cvxpy')")
    for name in ("position", "position_jacobian"):
        if not callable(getattr(filt, name)):
            raise CbfkitError(f"{name} must be a callable of the state x (position: x -> (2,), "
                              f"position_jacobian: x -> (2, n)), got {getattr(filt, name)!r}")
    u_min, u_max = _as_bound("u_min", filt.u_min, m), _as_bound("u_max", filt.u_max, m)
    if u_min is not None and u_max is not None and np.any(u_min > u_max):
        raise CbfkitError(f"u_min must be <= u_max elementwise, got {u_min} and {u_max}")
    put("u_min", u_min)
    put("u_max", u_max)
    bounded, k = u_min is not None or u_max is not None, len(barriers)
    if filt.method == "closed_form" and (bounded or k > 2):
        raise CbfkitError("method='closed_form' handles at most 2 barriers and no input bounds; got "
                          f"{k} barriers and bounds={bounded}")
    if filt.method == "enumerate" and not ((m == 1 and k <= 1) or (m == 2 and not bounded)):
        raise CbfkitError("method='enumerate' handles m = 1 with at most one barrier (bounds allowed) or "
                          f"m = 2 without input bounds; got m = {m}, {k} barriers and bounds={bounded}")


def _barrier_kinds(filt) -> tuple:
    """Per barrier ``(on_state, relative_degree, uses_lie2)``, checked against the
    :class:`cbfkit.barriers.Barrier` protocol (missing ``output`` / ``relative_degree``: the
    position, 1) and against the filter (errors name ``barriers[j]`` or the filter's parameter)."""
    from .barriers import OUTPUTS, check_relative_degree

    kinds = []
    for j, bar in enumerate(filt.barriers):
        if not (callable(getattr(bar, "value", None)) and callable(getattr(bar, "grad", None))):
            raise CbfkitError(f"barriers[{j}] must have value(y) and grad(y) (the cbfkit.barriers.Barrier "
                              f"protocol), got {bar!r}")
        out = getattr(bar, "output", "position")
        if out not in OUTPUTS:
            raise CbfkitError(f"barriers[{j}].output must be one of {OUTPUTS}, got {out!r}")
        rd = check_relative_degree(getattr(bar, "relative_degree", 1), f"barriers[{j}].relative_degree")
        lie2 = rd == 2 and callable(getattr(bar, "lie2", None))
        if rd == 2:
            if filt.disturbance_bound:
                raise CbfkitError(f"disturbance_bound must be 0 with a barrier of relative degree 2 "
                                  f"(barriers[{j}]): the robust term is for relative degree 1, "
                                  f"got {filt.disturbance_bound!r}")
            if not lie2:
                if not callable(getattr(bar, "hess", None)) and _linear_form(filt.system) is not None:
                    raise CbfkitError(f"barriers[{j}] has relative_degree 2 and needs hess(y) or lie2(x), "
                                      f"got neither")
                if out == "position" and filt.position is not _planar_position and _linear_form(filt.system) is not None:
                    raise CbfkitError(f"position must be the default (the first two state coordinates) for "
                                      f"barriers[{j}], of relative degree 2 on the position given by hess; "
                                      f"give it on the state (output='state') or with lie2")
                if _linear_form(filt.system) is None:
                    lie2 = _lie2_by_autodiff(j, bar, out == "state", filt)
        kinds.append((out == "state", rd, lie2))
    return tuple(kinds)


def _second_order(bar, on_state: bool, lie2, x, p, J, f, g, gx, system):
    """``(L_f h, L_f^2 h, L_g L_f h (m,))`` of a barrier of relative degree 2 at ``x``: from the
    barrier's ``lie2`` (``lie2 is True``) or the filter's :class:`cbfkit.autodiff.AutoLie2`
    (``lie2`` that callable), else from its Hessian and the linear ``f = F x``:
    ``d(L_f h)/dx = H f + F^T dh/dx``, ``L_f^2 h = d(L_f h)/dx . f``, ``L_g L_f h = d(L_f h)/dx g``."""
    if lie2:
        Lfh, Lf2h, LgLfh = (bar.lie2 if lie2 is True else lie2)(x)
        return float(Lfh), float(Lf2h), np.asarray(LgLfh, dtype=float).reshape(system.m)
    H = np.asarray(bar.hess(x if on_state else p), dtype=float)
    if not on_state:
        H = J.T @ H @ J                              # the default position is linear: d^2 pi = 0
    F = np.asarray(system.linear[0], dtype=float)
    dLf = H @ f + gx @ F                             # d(L_f h)/dx
    return float(gx @ f), float(dLf @ f), dLf @ g


def _lie2_by_autodiff(j: int, bar, on_state: bool, filt):
    """The Lie derivatives of ``barriers[j]`` (relative degree 2, no ``lie2``, a nonlinear system)
    by JAX: a :class:`cbfkit.autodiff.AutoLie2` of the barrier's ``h`` and the system's ``f``,
    ``g`` (and the filter's position output), compiled once here. A :class:`CbfkitError` naming
    ``barriers[j]`` when JAX is absent or cannot trace ``h``, ``f``, ``g`` or the position."""
    from .autodiff import INSTALL_HINT, AutoLie2, jax_module, traceable
    from .barriers import user_function

    name = getattr(filt.system, "name", filt.system)
    need = (f"system must be linear (system.linear = (F, G)) for barriers[{j}], of relative degree 2 given by "
            f"hess (L_f^2 h needs df/dx); got {name!r}: give the barrier lie2(x) (L_f h, L_f^2 h, L_g L_f h), or "
            f"write h, f and g with jax.numpy for JAX to derive them")
    try:
        jax_module()
    except CbfkitError:
        raise CbfkitError(f"{need} ({INSTALL_HINT})") from None
    lie = AutoLie2(user_function(bar.value), filt.system.f, filt.system.g, None if on_state else filt.position)
    why = traceable(lie._build(jax_module()), np.linspace(0.5, 1.5, filt.system.n))
    if why:
        raise CbfkitError(f"{need}; JAX could not trace them: {why}")
    return lie


#: relative disagreement of a hand-written derivative with JAX's above which it is reported as
#: disagreeing (with a CbfkitWarning): both are exact up to round-off for a smooth h (~1e-15)
_AD_RTOL = 1e-9


# --------------------------------------------------------------------------- time-varying barriers
@dataclass(frozen=True)
class _AtTime:
    """A time-varying barrier at the time ``t`` (s): the protocol's time-invariant view
    (``value(y) = bar.value(t, y)``, ``grad(y) = bar.grad(t, y)``), for the rows and the probes."""

    bar: object
    t: float

    @property
    def output(self) -> str:
        return getattr(self.bar, "output", "position")

    relative_degree = 1

    def value(self, y):
        return self.bar.value(self.t, y)

    def grad(self, y):
        return self.bar.grad(self.t, y)


@dataclass(frozen=True)
class _Rows:
    """What :meth:`SafetyFilter._general_rows` reads of a filter, with the barriers replaced (the
    time-varying ones at a time): one row kernel for both kinds of barrier."""

    filt: SafetyFilter
    _bars: tuple

    _tv = None

    def __getattr__(self, name):
        return getattr(self.filt, name)


def _time_varying(filt, kinds) -> tuple | None:
    """Per barrier whether it is time-varying (``time_varying = True``: methods of ``(t, y)`` and
    ``dt(t, y) = dh/dt``), or None when none is. Checked: relative degree 1, a callable ``dt``, no
    ``sample_time`` (errors name ``barriers[j]``)."""
    tv = tuple(getattr(bar, "time_varying", False) is True for bar in filt.barriers)
    if not any(tv):
        return None
    for j, (bar, v, (_, rd, _)) in enumerate(zip(filt.barriers, tv, kinds)):
        if not v:
            continue
        if not callable(getattr(bar, "dt", None)):
            raise CbfkitError(f"barriers[{j}] is time-varying and needs dt(t, y) (dh/dt), got none")
        if rd != 1:
            raise CbfkitError(f"barriers[{j}] is time-varying with relative_degree {rd}: time-varying barriers "
                              f"of relative degree 1 only")
        if filt.sample_time is not None:
            raise CbfkitError(f"sample_time needs time-invariant barriers (the sampled-data bounds assume "
                              f"h(x)); barriers[{j}] is time-varying")
        x = np.linspace(0.5, 1.5, filt.system.n)
        try:                                           # dt's type and shape at a probe (t = 0)
            y = x if getattr(bar, "output", "position") == "state" else filt.position(x)
            _probe_array(j, "dt", _probe_call(j, "dt", lambda y: bar.dt(0.0, y), y), (), "dh/dt as a real number, shape")
        except _Unevaluable:
            pass
    return tv


def _check_time(t, tv: tuple, n: int | None = None):
    """The time ``t`` (s) of a call of a filter with time-varying barriers: a finite float (or, for
    ``n`` states, a float or ``(n,)``); else a :class:`CbfkitError` naming ``t``."""
    if t is None:
        raise CbfkitError(f"t (the time, s) is required: barriers[{tv.index(True)}] is time-varying; call "
                          f"filt(x, u_ref, t=t)")
    if n is None:
        return float(as_array("t", t, ()))
    t = as_array("t", t)
    if t.shape not in ((), (n,)):
        raise CbfkitError(f"t must be a float or have shape ({n},), got shape {t.shape}")
    return t


def _probe_bars(filt) -> tuple:
    """The barriers as the build-time probes see them: time-varying ones at ``t = 0``."""
    if filt._tv is None:
        return filt._bars
    return tuple(_AtTime(bar, 0.0) if v else bar for bar, v in zip(filt._bars, filt._tv))


def _jax_array(value) -> bool:
    """True for a JAX array (what a ``jax.numpy`` function returns; float32 unless x64 is on)."""
    return type(value).__module__.split(".")[0] in ("jax", "jaxlib")


def _in_float64(filt, kinds) -> tuple:
    """The barriers the filter evaluates: ``filt.barriers``, except that a
    :class:`~cbfkit.barriers.FunctionBarrier` whose hand-written ``value`` (``grad``, ``hess``)
    returns a JAX array at the first probe state (written with ``jax.numpy``, hence float32 by
    JAX's default) is evaluated through :class:`cbfkit.autodiff.AutoDerivative` of kind
    ``"value"`` (compiled once, float64). Only when JAX is already imported; the given barrier
    objects are not changed."""
    import dataclasses
    import sys

    from .barriers import FunctionBarrier

    if "jax" not in sys.modules:
        return filt.barriers
    from .autodiff import AutoDerivative

    x = np.linspace(0.5, 1.5, filt.system.n)
    out = []
    for bar, (st, _, _) in zip(filt.barriers, kinds):
        swap = {}
        if isinstance(bar, FunctionBarrier) and not isinstance(bar.value, AutoDerivative):
            try:
                y = x if st else np.asarray(filt.position(x), dtype=float)
                with sys.modules["jax"].enable_x64(True):        # no float32 truncation warning
                        swap = {name: AutoDerivative(fn, "value") for name in ("value", "grad", "hess")
                            if (fn := getattr(bar, name)) is not None and not isinstance(fn, AutoDerivative)
                            and _jax_array(fn(y))}
            except Exception:            # noqa: BLE001  (the probes report a barrier that cannot be evaluated)
                swap = {}
        out.append(dataclasses.replace(bar, **swap) if swap else bar)
    return tuple(out)


def _derivative_check(filt, kinds) -> tuple[str, ...]:
    """For each :class:`cbfkit.barriers.FunctionBarrier` with hand-written ``grad`` (and ``hess``)
    whose ``h`` JAX can trace, when JAX is already imported (``h`` written with ``jax.numpy``;
    the check never imports JAX): the largest relative difference, over the probe states of
    :func:`_check_relative_degrees`, between the hand-written derivatives and JAX's of ``h``. One
    line per barrier checked, ``"barriers[j]: grad agrees with JAX ... to 2.2e-16"`` or
    ``"... DISAGREES ..."`` (also a :class:`CbfkitWarning`: above :data:`_AD_RTOL`)."""
    import sys

    from .barriers import FunctionBarrier, user_function

    if "jax" not in sys.modules:
        return ()
    from .autodiff import AutoDerivative, traceable

    n = filt.system.n
    probes = [np.linspace(0.5, 1.5, n)] + [np.random.default_rng(s).uniform(-2.0, 2.0, n) for s in _PROBE_SEEDS]
    notes = []
    for j, (given, bar, (st, rd, _)) in enumerate(zip(filt.barriers, filt._bars, kinds)):
        if not isinstance(given, FunctionBarrier) or isinstance(given.grad, AutoDerivative):
            continue
        h = user_function(bar.value)
        ys = [np.asarray(x if st else filt.position(x), dtype=float) for x in probes]
        if traceable(h, ys[0]):
            continue
        hand = {"grad": bar.grad} | ({"hess": bar.hess} if rd == 2 and given.hess is not None
                                     and not isinstance(given.hess, AutoDerivative) else {})
        for name, fn in hand.items():
            auto, worst, used = AutoDerivative(h, name), 0.0, 0
            for y in ys:
                try:
                    a, b = np.asarray(fn(y), dtype=float), auto(y)
                except Exception:            # noqa: BLE001  (a probe outside h's domain)
                    continue
                if a.shape != b.shape or not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
                    continue
                used += 1
                worst = max(worst, float(np.abs(a - b).max() / max(float(np.abs(b).max()), 1e-300)))
            if not used:
                continue
            ok = worst <= _AD_RTOL
            note = (f"barriers[{j}]: {name} {'agrees with' if ok else 'DISAGREES with'} JAX's {name} of value to "
                    f"{worst:.1e} relative ({used} probe states)")
            if not ok:
                warnings.warn(note, CbfkitWarning, stacklevel=4)
            notes.append(note)
    return tuple(notes)


class _Unevaluable(Exception):
    """A barrier's method raised, or returned a non-finite value, at a probe state (the state may
    lie outside its domain): that probe is skipped for the barrier."""


def _probe_call(j: int, name: str, fn, arg):
    """``fn(arg)``, a barrier's method ``name``; its own exception becomes :class:`_Unevaluable`."""
    try:
        return fn(arg)
    except CbfkitError:
        raise
    except Exception as e:       # noqa: BLE001  (perhaps a probe outside the barrier's domain)
        raise _Unevaluable(f"barriers[{j}].{name} raised {type(e).__name__}: {e}") from e


def _probe_array(j: int, name: str, value, shape: tuple, what: str) -> np.ndarray:
    """A barrier method's return value as a float array of ``shape`` (else a :class:`CbfkitError`
    naming ``barriers[j].name``, the shape expected and the value got); non-finite entries:
    :class:`_Unevaluable`."""
    if is_complex(value):
        raise CbfkitError(f"barriers[{j}].{name} must return real values, got complex {value!r}"[:300])
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        a = None
    if a is None or a.shape != shape or value is None or isinstance(value, (str, bytes)):
        bad_type = a is None or value is None or isinstance(value, (str, bytes))
        got = f"{type(value).__name__} {value!r}"[:120] if bad_type else f"shape {a.shape}"
        raise CbfkitError(f"barriers[{j}].{name} must return {what} {shape}, got {got}")
    if not np.all(np.isfinite(a)):
        raise _Unevaluable(f"barriers[{j}].{name} returned non-finite values {a.tolist()}")
    return a


def _probe_barrier(j: int, bar, kind: tuple, x, pos, f, g, system):
    """Barrier ``j`` at the probe state ``x`` (``pos``: the position and its Jacobian there), every
    method the filter will call checked for the shape and type of its result: ``(dh/dx, L_g h,
    L_g L_f h or None)``. A wrong shape or type is a :class:`CbfkitError` naming the method; an
    exception raised by the method or a non-finite result is :class:`_Unevaluable`."""
    st, rd, lie2 = kind
    m = system.m
    y = x if st else pos[0]
    out = "state" if st else "position"
    hy = _probe_array(j, "value", _probe_call(j, "value", bar.value, y), (), f"h(y) (y the {out}) as a real number, shape")
    gy = _probe_array(j, "grad", _probe_call(j, "grad", bar.grad, y), np.shape(y),
                      f"the shape of its output ({out})")
    _check_gradient(j, bar, np.asarray(y, dtype=float), float(hy), gy, out)
    gx = gy if st else gy @ pos[1]
    second = None
    if rd == 2 and lie2:
        r = _probe_call(j, "lie2", bar.lie2 if lie2 is True else lie2, x)
        if not isinstance(r, (tuple, list)) or len(r) != 3:
            raise CbfkitError(f"barriers[{j}].lie2 must return the 3-tuple (L_f h, L_f^2 h, L_g L_f h of shape "
                              f"({m},)), got {type(r).__name__} {r!r}"[:300])
        _probe_array(j, "lie2 (its L_f h)", r[0], (), "a real number, shape")
        _probe_array(j, "lie2 (its L_f^2 h)", r[1], (), "a real number, shape")
        second = _probe_array(j, "lie2 (its L_g L_f h)", r[2], (m,), "an array of shape")
    elif rd == 2:
        d = np.shape(y)[0]
        _probe_array(j, "hess", _probe_call(j, "hess", bar.hess, y), (d, d), f"d^2h/dy^2 (y the {out}) of shape")
        p, J = (None, None) if pos is None else pos
        second = _second_order(bar, st, lie2, x, p, J, f, g, gx, system)[2]
    return gx, gx @ g, second


#: central-difference step, relative to ``max(1, ||y||)``: about eps^(1/3), which balances the
#: truncation error (step^2 times the third derivative) against the rounding error (eps |h| / step)
_FD_STEP = 6e-6
#: relative disagreement of ``grad`` with the central difference that makes it an error: far above
#: the difference's own error for a smooth barrier (~1e-10), far below a wrong sign or factor
_FD_RTOL = 1e-3


def _fd_directions(d: int) -> np.ndarray:
    """Unit directions of the gradient check: the coordinate axes (``d <= 8``), else 4 seeded
    random directions (each check costs two ``value`` calls per direction)."""
    if d <= 8:
        return np.eye(d)
    v = np.random.default_rng(0).normal(size=(4, d))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def _check_gradient(j: int, bar, y: np.ndarray, hy: float, gy: np.ndarray, out: str) -> None:
    """``barriers[j].grad`` at the probe ``y`` against central differences of ``barriers[j].value``
    (audit 3, finding 8: a gradient of the wrong sign was accepted, and the filter then let the
    robot into the obstacle). Along each direction ``v`` of :func:`_fd_directions`, with
    ``s = _FD_STEP max(1, ||y||)``: ``|grad . v - (h(y + s v) - h(y - s v)) / (2 s)|`` must not
    exceed ``_FD_RTOL (||grad|| + |difference|)`` plus the difference's rounding error
    ``64 eps max|h| / s``. A :class:`CbfkitError` names ``barriers[j].grad``, the state and the
    two values; a probe where ``value`` cannot be evaluated nearby is skipped."""
    if y.ndim != 1 or y.size == 0:
        return
    s = _FD_STEP * max(1.0, float(np.linalg.norm(y)))
    gn = float(np.linalg.norm(gy))
    for v in _fd_directions(y.size):
        try:
            hp = float(_probe_array(j, "value", _probe_call(j, "value", bar.value, y + s * v), (), "a real number, shape"))
            hm = float(_probe_array(j, "value", _probe_call(j, "value", bar.value, y - s * v), (), "a real number, shape"))
        except _Unevaluable:
            return
        fd, an = (hp - hm) / (2.0 * s), float(gy @ v)
        tol = _FD_RTOL * (gn + abs(fd)) + 64 * np.finfo(float).eps * max(abs(hy), abs(hp), abs(hm)) / s
        if not abs(an - fd) <= tol:
            raise CbfkitError(
                f"barriers[{j}].grad does not match barriers[{j}].value at the probe {out} y = "
                f"{np.round(y, 6).tolist()}: along {np.round(v, 3).tolist()} grad gives {an:.6g}, the central "
                f"difference of value {fd:.6g} (step {s:.1e}; discrepancy {abs(an - fd):.3g} > tolerance "
                f"{tol:.3g}); grad must return dh/dy")


#: probe values of h at which a callable alpha is checked to be (extended) class K
_ALPHA_PROBES = np.array([-10.0, -1.0, -0.1, -1e-3, 0.0, 1e-3, 0.1, 1.0, 10.0])


def _check_class_k(alpha) -> None:
    """A callable ``alpha`` evaluated at :data:`_ALPHA_PROBES` (as one array, the way the filter
    calls it): it must return real values of the same shape with ``alpha(0) = 0`` and be
    strictly increasing there (so ``alpha(h) > 0`` for ``h > 0``): an extended class-K function
    (audit 3, finding 8: ``lambda h: -h`` was accepted). Else a :class:`CbfkitError` naming alpha."""
    z = _ALPHA_PROBES.copy()
    try:
        a = alpha(z.copy())
        bad = is_complex(a)
        a = np.asarray(a, dtype=float)
    except Exception as e:       # noqa: BLE001 - reported with the function's own error
        raise CbfkitError(f"alpha (class-K function) must map an array of barrier values h to an array of the "
                          f"same shape; alpha({z.tolist()}) raised {type(e).__name__}: {e}"[:400]) from None
    if bad or a.shape != z.shape:
        raise CbfkitError(f"alpha (class-K function) must return a real array of the shape of h; alpha({z.tolist()}) "
                          f"returned {'a complex array' if bad else f'shape {a.shape}'}")
    if not np.all(np.isfinite(a)):
        raise CbfkitError(f"alpha (class-K function) must be finite for every real h (h < 0 outside the safe set); "
                          f"alpha({z.tolist()}) = {a.tolist()}")
    zero = int(np.flatnonzero(z == 0.0)[0])
    if abs(a[zero]) > 1e-12 * float(np.max(np.abs(a))) or not np.all(np.diff(a) > 0):
        raise CbfkitError(f"alpha must be an extended class-K function (alpha(0) = 0, strictly increasing, so "
                          f"alpha(h) > 0 for h > 0); at h = {z.tolist()} it gives {a.tolist()}")


#: seeds of the random probe states of the build-time relative-degree check (besides a fixed one)
_PROBE_SEEDS = (1, 2)


def _check_relative_degrees(filt, kinds) -> None:
    """The barriers checked at three probe states, where the system and the position can be
    evaluated.

    * Every method a filter calls (``value``, ``grad``, ``hess`` or ``lie2``, and the filter's
      ``position_jacobian``) must return the right type and shape: else a :class:`CbfkitError`
      naming ``barriers[j].<method>`` (or ``position_jacobian``), the shape expected and got.
    * A method may raise or return non-finite values at some probes (outside its domain): those
      probes are skipped for that barrier; at all of them, a :class:`CbfkitError` naming the method.
    * A barrier of relative degree 1 must not have ``L_g h = 0`` at all of them (the input would
      not enter its row), one of relative degree 2 must have ``L_g h = 0`` (to round-off) at each
      and ``L_g L_f h != 0`` at some.
    """
    sysm, n = filt.system, filt.system.n
    probes = [np.linspace(0.5, 1.5, n)] + [np.random.default_rng(s).uniform(-2.0, 2.0, n) for s in _PROBE_SEEDS]
    seen = [[False, False, False] for _ in kinds]      # some probe: Lg h != 0, Lg h == 0 (grad != 0), LgLf h != 0
    failed = [None] * len(kinds)                       # why barrier j could not be evaluated (a probe)
    evaluated = [False] * len(kinds)
    usable = False
    for x in probes:
        try:
            f, g = np.asarray(sysm.f(x), float), np.asarray(sysm.g(x), float)
            pos = (filt.position(x), filt.position_jacobian(x)) if not all(st for st, _, _ in kinds) else None
        except Exception:        # noqa: BLE001  (a probe outside the system's domain)
            continue
        if pos is not None:
            p = np.asarray(pos[0], dtype=float)
            try:
                J = np.asarray(pos[1], dtype=float)
            except (TypeError, ValueError):
                J = np.zeros(0)
            if p.ndim != 1 or J.shape != (p.size, n):
                raise CbfkitError(f"position_jacobian must return d position / dx of shape ({p.size}, {n}) for a "
                                  f"position of shape {p.shape}, got shape {J.shape}")
            if not (np.all(np.isfinite(p)) and np.all(np.isfinite(J))):
                continue
            pos = pos[0], J
        usable = True
        gnorm = float(np.linalg.norm(g))
        for j, (bar, (st, rd, lie2)) in enumerate(zip(_probe_bars(filt), kinds)):
            try:
                gx, Lgh, second = _probe_barrier(j, bar, (st, rd, lie2), x, pos, f, g, sysm)
            except _Unevaluable as e:
                failed[j] = failed[j] or f"{e} at x = {np.round(x, 3).tolist()}"
                continue
            evaluated[j] = True
            gn = float(np.linalg.norm(gx))
            if not (np.all(np.isfinite(Lgh)) and np.isfinite(gn)) or gn == 0.0:
                continue
            zero = bool(np.all(np.abs(Lgh) <= 1e-12 * gn * gnorm))
            seen[j][0] |= not zero
            seen[j][1] |= zero
            if rd == 2 and not zero:
                raise CbfkitError(
                    f"barriers[{j}] has relative_degree 2 but L_g h = {np.round(Lgh, 6).tolist()} != 0 at the probe "
                    f"state x = {np.round(x, 3).tolist()}: the input enters h' (relative degree 1 on "
                    f"{getattr(sysm, 'name', 'this system')}); declare relative_degree=1")
            if second is not None and np.all(np.isfinite(second)) and np.any(second != 0.0):
                seen[j][2] = True
    for j, (_, rd, _) in enumerate(kinds):
        if usable and not evaluated[j]:
            raise CbfkitError(f"barriers[{j}] cannot be evaluated at any of the {len(probes)} probe states (its "
                              f"methods must return finite values): {failed[j]}")
        if rd == 1 and seen[j][1] and not seen[j][0]:
            raise CbfkitError(
                f"barriers[{j}] has relative_degree 1 but L_g h = 0 at every probe state (the input does not "
                f"enter h' on {getattr(sysm, 'name', 'this system')}, so its row could not act); declare "
                f"relative_degree=2 (e.g. disk(..., relative_degree=2))")
        if rd == 2 and seen[j][1] and not seen[j][2]:
            raise CbfkitError(
                f"barriers[{j}] has relative_degree 2 but L_g L_f h = 0 at every probe state (relative degree "
                f"above 2 on {getattr(sysm, 'name', 'this system')}: not supported)")


def _lin_comb(coef, arrays) -> np.ndarray:
    """``sum_j coef_j arrays_j`` left to right over ``(N,)`` arrays, the terms with a coefficient
    exactly 0 left out and those with exactly 1 not multiplied: the same value as the full sum
    (up to the sign of a zero) for finite arrays. A result may be one of ``arrays`` (not a copy)."""
    out = None
    for c, a in zip(coef, arrays):
        if c == 0.0:
            continue
        t = a if c == 1.0 else c * a
        out = t if out is None else out + t
    return np.zeros_like(arrays[0]) if out is None else out


def make_safety_filter(system, barriers: Sequence, alpha=1.0, *, position=None,
                       position_jacobian=None, u_min=None, u_max=None,
                       method: str = "auto", disturbance_bound: float = 0.0,
                       alpha1: float = 1.0, sample_time: float | None = None,
                       sampled_bounds: "SampledDataBounds | None" = None, weight=None) -> SafetyFilter:
    """Factory for a CBF-QP filter (Robotarium-style) over barriers of relative degree 1 or 2.

    Parameters
    ----------
    system : :class:`cbfkit.dynamics.ControlAffine`
    barriers : sequence of :class:`cbfkit.barriers.Barrier` (e.g. :func:`~cbfkit.barriers.disk`,
        already inflated, or :class:`~cbfkit.barriers.FunctionBarrier`); each is checked against
        ``system`` here, at probe states (a declared relative degree the system does not have is
        an error, and so is a method returning the wrong shape or type, or one finite at no probe)
    alpha : float or callable  class-K function of the last row (a float means
        ``alpha(h) = alpha * h``, 1/s): applied to ``h`` (relative degree 1) or ``psi_1``
    alpha1 : float > 0  gain (1/s) of ``psi_1 = L_f h + alpha1 h`` for relative degree 2
        (poles ``-alpha1`` and ``-alpha`` of the exponential CBF); unused otherwise
    position : ``x -> (2,)``; default the first two state coordinates
    position_jacobian : ``x -> (2, n)``; default ``[I 0]``
    disturbance_bound : float >= 0
        Bound ``d_bar`` on an additive disturbance ``x' = f + g u + d``, ``||d|| <= d_bar``;
        each row is tightened by ``||dh/dx|| d_bar`` (a robust CBF; relative degree 1 only).
        0 gives the nominal filter.
    sample_time : float > 0 or None
        The period ``dt`` (s) of the zero-order-hold loop the filter runs in (``u`` computed at
        ``t_k`` and held on ``[t_k, t_k + dt)``). Given, the filter guarantees ``h >= 0`` at every
        instant of that loop, not only at the samples (see :func:`_configure_sampling`):

        * driftless system with constant ``g`` (the single integrator ``p' = u``) and convex
          barriers (disks, ellipses, barriers with ``convex = True``): the class-K function is
          clipped to ``min(alpha(h), h / dt)`` (a gain ``alpha > 1/dt`` becomes ``1/dt``, with
          a :class:`~cbfkit.errors.CbfkitWarning` and :attr:`SafetyFilter.sampling_note`), since
          ``h(x_k + s g u) >= h_k + s dh/dx g u >= (1 - alpha s) h_k >= 0`` on the period; the
          filter's ``alpha`` attribute is the clipped function;
        * otherwise, with ``sampled_bounds`` (:class:`SampledDataBounds`), every row is tightened
          by the margin :meth:`SampledDataBounds.margin` that bounds how much the CBF condition can
          change over one period;
        * otherwise a :class:`~cbfkit.errors.CbfkitError` naming what is needed: the library
          never falls back to the continuous-time rows.

        ``None`` (the default): the continuous-time rows, exactly as without the argument.
    sampled_bounds : :class:`SampledDataBounds` or None
        Bounds over the set the closed loop can reach in one period; used only with
        ``sample_time`` when the convexity theorem does not apply.
    weight : ``(m,)`` positive array, ``(m, m)`` symmetric positive definite matrix, or None
        The objective's weight ``W``: the filter minimises ``(u - u_ref)^T W (u - u_ref)`` (units:
        those of ``u`` to the power -2, e.g. ``(1, 0.1)`` for a unicycle's ``(v in m/s, omega in
        rad/s)`` makes a change of turn rate ten times cheaper than one of speed); a 1-D array
        is the diagonal of ``W``. ``None`` or the identity: ``||u - u_ref||^2`` (today's filter,
        the same bits). Solved by the change of variables ``v = L^T u`` (``W = L L^T``): see
        :func:`_weighted_qp`.

    Examples
    --------
    A disk of radius 0.5 m, 1 m ahead of a double integrator ``(x, y, vx, vy)`` moving at 0.5 m/s
    towards it: ``h = ||p - c||^2 - r^2`` has relative degree 2, and the row of
    ``psi_1 = h' + alpha1 h`` brakes the nominal zero input.

    >>> import numpy as np
    >>> import cbfkit
    >>> post = cbfkit.disk((1.0, 0.0), 0.5, relative_degree=2)
    >>> filt = cbfkit.make_safety_filter(cbfkit.double_integrator(), [post], alpha=2.0, alpha1=2.0)
    >>> res, h = filt(np.array([0.0, 0.0, 0.5, 0.0]), np.zeros(2))
    >>> res.status, res.u.tolist(), h.tolist()
    ('optimal', [-0.25, 0.0], [0.75])
    """
    if position is None:
        position, position_jacobian = _planar_position, _PlanarSelector(getattr(system, "n", 0))
    elif position_jacobian is None:
        raise CbfkitError("position_jacobian is required when position is given")
    return SafetyFilter(system, barriers, alpha, position, position_jacobian,         # checked there
                        u_min, u_max, method, disturbance_bound, alpha1, sample_time, sampled_bounds, weight)


@dataclass(frozen=True)
class SampledDataBounds:
    """Bounds for the sampled-data margin of :func:`make_safety_filter` (``sample_time``), over the
    set ``R`` of states the zero-order-hold loop can reach within one period of a safe sample.

    With ``u`` held on ``[t_k, t_k + dt]`` and ``c(x) = L_f h(x) + L_g h(x) u + a h(x)`` (``a`` the
    linear gain), ``|c(x(t)) - c(x_k)| <= L_c ||x(t) - x_k|| <= L_c V dt`` with
    ``L_c = K V + G (L_f + L_g u_bar) + a G``. Enforcing ``c(x_k) >= L_c V dt`` at the samples
    therefore gives ``h' >= -a h`` at every instant, hence ``h >= 0`` between samples (Breeden,
    Garg and Panagou, L-CSS 2021, Thm. 2, in this Lipschitz form).

    Attributes
    ----------
    speed : ``V >= sup ||f(x) + g(x) u||`` over ``R`` and the admissible inputs (state units/s)
    grad : ``G >= sup ||dh/dx||`` over ``R``, every barrier
    curvature : ``K >= sup ||d^2h/dx^2||`` (spectral norm) over ``R``, every barrier
    f_lipschitz : ``L_f``, a Lipschitz constant of ``f`` on ``R`` (1/s)
    g_lipschitz : ``L_g``, a Lipschitz constant of ``g`` on ``R`` (needs input bounds)
    """

    speed: float
    grad: float
    curvature: float
    f_lipschitz: float = 0.0
    g_lipschitz: float = 0.0

    def __post_init__(self):
        for name in ("speed", "grad", "curvature", "f_lipschitz", "g_lipschitz"):
            object.__setattr__(self, name, check_positive(f"sampled_bounds.{name}", getattr(self, name),
                                                          allow_zero=True))

    def margin(self, dt: float, gain: float, u_bar: float = 0.0) -> float:
        """``L_c V dt`` (the units of ``h``/s): the tightening of each CBF row."""
        lc = self.curvature * self.speed + self.grad * (self.f_lipschitz + self.g_lipschitz * u_bar) \
            + gain * self.grad
        return lc * self.speed * dt


@dataclass(frozen=True)
class _SampledAlpha:
    """``min(alpha(h), h / dt)`` where ``h >= 0`` (``alpha(h)`` elsewhere): a class-K function
    for the sampled-data filter of a driftless system with convex barriers."""

    alpha: Callable
    dt: float

    def __call__(self, h) -> np.ndarray:
        h = np.asarray(h, dtype=float)
        a = np.asarray(self.alpha(h), dtype=float)
        clip = (h >= 0) & (a > h / self.dt)
        if np.any(clip) and not getattr(self, "_warned", False):
            object.__setattr__(self, "_warned", True)
            warnings.warn(f"sample_time: alpha(h) > h/dt at h = {h[clip].ravel()[0]:.3g}; the filter uses "
                          f"h/dt there (dt = {self.dt:g} s)", CbfkitWarning, stacklevel=3)
        return np.where(clip, h / self.dt, a)


def _convex(bar) -> bool:
    """A barrier known convex in its argument: a quadratic one (``E`` is positive definite) or one
    that declares ``convex = True``."""
    from .barriers import QuadraticBarrier

    return isinstance(bar, QuadraticBarrier) or getattr(bar, "convex", False) is True


def _configure_sampling(filt, kinds) -> None:
    """The sampled-data guarantee of a filter built with ``sample_time`` (called when it is built).

    1. Driftless with constant ``g`` (``system.linear = (0, G)``), no disturbance bound, every
       barrier convex, relative degree 1, on the state or the default (linear) position: on the
       period ``x(t_k + s) = x_k + s G u``, and convexity gives
       ``h(x_k + s G u) >= h_k + s dh/dx(x_k) G u >= (1 - a s) h_k`` for a row
       ``dh/dx G u >= -a h_k``, which is ``>= 0`` for all ``s <= dt`` iff ``a dt <= 1``. The gain
       is clipped to ``1/dt`` (a linear alpha) or alpha to ``min(alpha(h), h/dt)``.
    2. Else, with ``sampled_bounds``: each row tightened by :meth:`SampledDataBounds.margin`
       (relative degree 1, a linear alpha).
    3. Else a :class:`CbfkitError` naming what is needed.
    """
    from .qp import LinearAlpha

    dt = check_positive("sample_time", filt.sample_time)
    object.__setattr__(filt, "sample_time", dt)
    lin = _linear_form(filt.system)
    name = getattr(filt.system, "name", "this system")
    driftless = lin is not None and not np.any(lin[0])
    on_linear = all(st or filt.position is _planar_position for st, _, _ in kinds)
    rd1 = all(rd == 1 for _, rd, _ in kinds)
    convex = [_convex(bar) for bar in filt.barriers]
    if driftless and not filt.disturbance_bound and on_linear and rd1 and all(convex):
        a = filt.alpha
        if isinstance(a, LinearAlpha):
            if a.gain * dt > 1.0:
                note = (f"alpha*dt = {a.gain * dt:.3g} > 1: the sampled-data filter uses alpha = 1/dt = "
                        f"{1.0 / dt:.4g} 1/s (safe between samples needs alpha*dt <= 1)")
                object.__setattr__(filt, "alpha", LinearAlpha(1.0 / dt))
                object.__setattr__(filt, "sampling_note", note)
                warnings.warn(note, CbfkitWarning, stacklevel=4)
        elif not isinstance(a, _SampledAlpha):
            object.__setattr__(filt, "alpha", _SampledAlpha(a, dt))
            object.__setattr__(filt, "sampling_note", "alpha(h) is clipped to h/dt where it exceeds it")
        return
    sb = filt.sampled_bounds
    why = ("the system has a drift or a state-dependent g" if not driftless else
           "a disturbance bound is set" if filt.disturbance_bound else
           "a barrier is on a non-default position output" if not on_linear else
           "a barrier has relative degree 2" if not rd1 else
           f"barriers[{convex.index(False)}] is not known convex (declare convex = True if it is)")
    if sb is None:
        raise CbfkitError(
            f"sample_time on {name}: the library cannot bound the change of the CBF condition between samples "
            f"({why}); give sampled_bounds=SampledDataBounds(speed, grad, curvature, f_lipschitz, g_lipschitz), "
            f"bounds over the states reachable in one period")
    if not isinstance(sb, SampledDataBounds):
        raise CbfkitError(f"sampled_bounds must be a cbfkit.filters.SampledDataBounds, got {sb!r}")
    if not rd1:
        j = next(j for j, (_, rd, _) in enumerate(kinds) if rd != 1)
        raise CbfkitError(f"sample_time with sampled_bounds needs barriers of relative degree 1; barriers[{j}] "
                          f"has relative degree 2 (the inter-sample change of its HOCBF row is not bounded here)")
    if filt.disturbance_bound:
        raise CbfkitError("sample_time with sampled_bounds needs disturbance_bound = 0 (the margin assumes the "
                          f"nominal flow), got {filt.disturbance_bound!r}")
    if not isinstance(filt.alpha, LinearAlpha):
        raise CbfkitError("sample_time with sampled_bounds needs a linear alpha (a gain, 1/s): the margin uses "
                          f"its Lipschitz constant; got {filt.alpha!r}")
    u_bar = 0.0
    if sb.g_lipschitz:
        if filt.u_min is None or filt.u_max is None:
            raise CbfkitError("sample_time with sampled_bounds.g_lipschitz > 0 needs input bounds u_min and u_max "
                              "(the margin uses the largest input norm)")
        u_bar = float(np.linalg.norm(np.maximum(np.abs(filt.u_min), np.abs(filt.u_max))))
    object.__setattr__(filt, "sample_margin", sb.margin(dt, filt.alpha.gain, u_bar))
    object.__setattr__(filt, "sampling_note", f"sampled-data margin {filt.sample_margin:.3g} on every row")


# --------------------------------------------------------------------------- weighted objective
@dataclass(frozen=True)
class _Weight:
    """The objective weight ``W = L L^T`` of a filter (checked by :func:`_check_weight`), for the
    change of variables ``v = L^T u`` that turns ``min (u - u_ref)^T W (u - u_ref)`` into the
    library's ``min ||v - v_ref||^2``.

    ``scale (m,)``: ``sqrt(diag W)`` for a diagonal ``W`` (``L = diag(scale)``), else None;
    ``L (m, m)``: the lower Cholesky factor of a full ``W``, else None.
    """

    scale: np.ndarray | None
    L: np.ndarray | None

    def to_v(self, u: np.ndarray) -> np.ndarray:
        """``v = L^T u`` for ``u (..., m)``."""
        return u * self.scale if self.L is None else u @ self.L

    def to_u(self, v: np.ndarray) -> np.ndarray:
        """``u = L^{-T} v`` for ``v (m,)`` (a triangular solve for a full ``W``)."""
        if self.L is None:
            return v / self.scale
        from scipy.linalg import solve_triangular

        return solve_triangular(self.L.T, v, lower=False)

    def problem(self, u_ref, A, b, u_min, u_max):
        """The QP in ``v``: ``(v_ref, A', b', v_min, v_max)`` with ``A' = A L^{-T}`` (``A (k, m)``).
        Diagonal ``W``: the bounds scale per coordinate; full ``W``: the bounds on ``u = L^{-T} v``
        become general rows, appended after the ``k`` CBF rows."""
        if self.L is None:
            s = self.scale
            return (u_ref * s, A / s, b, None if u_min is None else u_min * s, None if u_max is None else u_max * s)
        from scipy.linalg import solve_triangular

        M = solve_triangular(self.L, np.eye(self.L.shape[0]), lower=True).T      # L^{-T}
        rows, rhs = [A @ M], [b]
        if u_min is not None:
            rows.append(M); rhs.append(u_min)
        if u_max is not None:
            rows.append(-M); rhs.append(-u_max)
        return self.to_v(u_ref), np.vstack(rows), np.concatenate(rhs), None, None

    def batch(self, U, A, b, u_min, u_max, method) -> FilterBatch:
        """:func:`cbfkit.qp._batch`'s contract for the weighted QP: :func:`_weighted_qp` per instance."""
        res = [_weighted_qp(self, U[i], A[i], b[i], u_min, u_max, method) for i in range(U.shape[0])]
        n, k, m = A.shape
        Uo = np.array([np.full(m, np.nan) if r.u is None else r.u for r in res]).reshape(n, m)
        return FilterBatch(Uo, np.array([r.status for r in res]), np.array([r.active for r in res]).reshape(n, k),
                           np.array([r.multipliers for r in res]).reshape(n, k),
                           np.array([r.method for r in res]), np.array([r.retries for r in res]))


def _check_weight(weight, m: int) -> _Weight | None:
    """``weight`` (a filter's objective weight) as a :class:`_Weight`, or None for no weight or the
    identity (the unweighted filter, bit for bit). A :class:`CbfkitError` names ``weight`` and the
    allowed range: a finite ``(m,)`` array of entries > 0 (the diagonal), or a finite ``(m, m)``
    matrix, symmetric (to 1e-12 relative) and positive definite (a Cholesky factor exists)."""
    if weight is None:
        return None
    w = as_array("weight", weight)
    if w.shape == (m,):
        if not np.all(w > 0):
            raise CbfkitError(f"weight (the diagonal of W) must have every entry > 0, got {w.tolist()}")
        if np.all(w == 1.0):
            return None
        return _Weight(np.sqrt(w), None)
    if w.shape != (m, m):
        raise CbfkitError(f"weight must be a positive (m,) array (the diagonal of W) or a symmetric positive "
                          f"definite (m, m) matrix with m = {m}, got shape {w.shape}")
    if not np.allclose(w, w.T, rtol=0.0, atol=1e-12 * float(np.abs(w).max())):
        raise CbfkitError(f"weight must be symmetric (W = W^T), got {w.tolist()}")
    if np.array_equal(w, np.eye(m)):
        return None
    if np.count_nonzero(w - np.diag(np.diag(w))) == 0:
        return _check_weight(np.diag(w).copy(), m)
    try:
        L = np.linalg.cholesky(0.5 * (w + w.T))
    except np.linalg.LinAlgError:
        raise CbfkitError(f"weight must be positive definite (every eigenvalue > 0), got eigenvalues "
                          f"{np.linalg.eigvalsh(w).tolist()}") from None
    return _Weight(None, L)


#: the acceptance tolerance (:func:`cbfkit.qp.satisfies_rows`) of each back end's "optimal"
_ACCEPT_RTOL = {"closed_form": EXACT_RTOL, "enumerate": EXACT_RTOL, "daqp": DAQP_RTOL, "cvxpy": DAQP_RTOL}


def _weighted_qp(weight: _Weight, u_ref, A, b, u_min, u_max, method: str) -> FilterResult:
    """``min (u - u_ref)^T W (u - u_ref)`` s.t. ``A u >= b``, ``u_min <= u <= u_max``: the QP of
    :meth:`_Weight.problem` in ``v = L^T u`` solved by :func:`cbfkit.qp.cbf_qp` (``method``), its
    point mapped back, ``u = L^{-T} v``, and checked against the ORIGINAL rows and bounds with the
    back end's acceptance tolerance (:data:`_ACCEPT_RTOL`), so that "optimal" keeps its meaning;
    a point that fails there is reported ``"optimal_inaccurate"`` with the violation in
    ``message``. The CBF rows' multipliers are those of the weighted QP
    (``W (u - u_ref) = A^T lambda`` is ``v - v_ref = A'^T lambda``); with a full ``W`` the
    bound rows' are dropped from ``multipliers`` and ``active``.

    Parameters
    ----------
    u_ref : ``(m,)``; A : ``(k, m)``; b : ``(k,)``; u_min, u_max : ``(m,)`` or None
    """
    k = A.shape[0]
    v_ref, Av, bv, lo, hi = weight.problem(np.asarray(u_ref, dtype=float), A, b, u_min, u_max)
    r = cbf_qp(v_ref, Av, bv, lo, hi, method=method)
    act, mult = np.asarray(r.active)[:k], np.asarray(r.multipliers)[:k]
    if r.u is None:
        return FilterResult(None, r.status, act, mult, r.method, r.retries, r.message)
    u = weight.to_u(np.asarray(r.u, dtype=float))
    status, msg = r.status, r.message
    if status == OPTIMAL and not satisfies_rows(u, A, b, u_min, u_max, rtol=_ACCEPT_RTOL[r.method]):
        from .qp import row_violation

        status = INACCURATE
        msg = (f"weighted objective: u = L^-T v violates the original rows or bounds by "
               f"{float(row_violation(u, A, b, u_min, u_max).max()):.3g} relative "
               f"(> {_ACCEPT_RTOL[r.method]:g}, the acceptance tolerance of {r.method})")
    return FilterResult(u, status, act, mult, r.method, r.retries, msg)
