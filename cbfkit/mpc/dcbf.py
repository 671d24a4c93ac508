"""MPC with a discrete-time control barrier function (DCBF) on paper B's scenarios.

Zeng, Zhang and Sreenath (2021) impose, for every obstacle and every step of the horizon,

    h(X_{k+1}, c_{k+1}) >= (1 - gamma) h(X_k, c_k),     k = 0..N-1,   0 < gamma <= 1,   (DCBF)

where ``c_k`` is the obstacle centre *at the time of* ``X_k``: a moving obstacle is predicted
along the horizon with its known motion instead of being frozen at its current position.
Along the closed loop (only ``k = 0`` is applied) this gives
``h(x_j) >= (1 - gamma)^j h(x_0) > 0``: the discrete-time safe set is forward invariant.

Everything else is paper B's problem so the tables are comparable (a :class:`cbfkit.scenes.DiskScene`, e.g. ``cbfkit.papers.lian2024.scenario.CASE1``):
dt = 0.1 s, the discrete double integrator as the plant, ``|u_i| <= 2``, the cost
``sum_{k=0}^{N-2} (X_k-x_g)'Q(X_k-x_g) + U_k'RU_k + (X_{N-1}-x_g)'H(X_{N-1}-x_g)`` with
``Q = diag(10,10,2,2)``, ``R = I``, ``H = 100 I`` (as in the public code: ``X_N`` and ``U_{N-1}``
carry no cost), the stop test ``||x - x_g|| <= 0.1`` evaluated on the state a solve starts
from (so one solve happens after the goal region is reached), time = solves * dt and total
cost = sum of the optimal objective values.

Time convention (the same as :mod:`cbfkit.papers.lian2024.published_mpc`): the closed-loop state ``x_j`` (time ``j dt``,
``j = 0, 1, ...``) is paired with the moving centre ``m(j)`` of
:meth:`cbfkit.scenes.MovingDisk.center`, the obstacle's position at time ``j dt``
(paper B's solve ``i``, which starts from ``x_{i-1}``, uses ``m(i)``, the centre at the time of
its ``X_1 = x_i``). Predicted state ``X_k`` of the solve from ``x_j`` is at time ``(j + k) dt``,
hence paired with ``m(j + k)``: with paper B's 1-based step counter ``i = j + 1`` that is
``m(i - 1 + k)``, and the paper's frozen ``m(i)`` is right only for ``k = 1``.

Between samples (``between_samples=True``): the (DCBF) rows constrain the samples only, and
under the zero-order hold the position between them follows ``p_k + v_k s + u_k s^2/2``, which
can cut a disk between two safe samples. :func:`bernstein_rows` adds three inner rows per
predicted segment and obstacle (the Bernstein coefficients of the squared distance, which
bound it from below on the whole segment), so the closed loop keeps ``h >= 0`` at every
instant; with ``terminal="stop"`` the plan shifted and held at rest still satisfies them
(chapter 3, ``ch3-thm-between``, ``ch3-prop-terminal-between``). :func:`segment_min_h` is the
exact minimum over a segment, used to check runs.

Two code paths solve the same problem:

* fast (default): one ``casadi.nlpsol`` (IPOPT, expanded to SX) built once per
  ``(N, number of obstacles, barrier)`` with parameters for the current state, ``gamma``, the
  obstacle centres over the horizon and the radii; warm-started from the previous solution
  shifted by one step;
* slow (``fast=False``): a new MX solver with the numbers baked in at every closed-loop step,
  as paper B's code does. With the same initial guess the two give the same trajectory to
  solver tolerance (tested).
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .._util import quiet_stdout
from ..dynamics import double_integrator_discrete
from ..errors import CbfkitError, check_int, check_interval
from ..scenes import DiskScene, check_disk_scene
from ..sim import Trajectory
from ..status import COMPLETED, INACCURATE, INFEASIBLE, MAX_STEPS, OPTIMAL, SOLVER_ERROR
from .._optional import require

_SUCCESS = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
BARRIERS = ("squared", "distance")
TERMINALS = ("none", "stop")
_IPOPT_OPTS = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes"}


# ----------------------------------------------------------------------------- scenario data
def obstacle_radii(scn: DiskScene) -> np.ndarray:
    """``(n_obs,)`` radius sums robot + obstacle (m): static first, then the moving disk."""
    r = [scn.static.r + scn.robot_radius]
    if scn.moving is not None:
        r.append(scn.moving.r + scn.robot_radius)
    return np.array(r)


def obstacle_centers(scn: DiskScene, j0: int, K: int) -> np.ndarray:
    """Centres ``(n_obs, K, 2)`` (m) of every obstacle at closed-loop samples ``j0 .. j0+K-1``.

    Sample ``j`` (time ``j dt``) uses the moving centre ``m(j)`` (the module's convention).
    """
    out = [np.tile([scn.static.cx, scn.static.cy], (K, 1))]
    if scn.moving is not None:
        out.append(np.array([scn.moving.center(j) for j in range(j0, j0 + K)], dtype=float))
    return np.array(out, dtype=float)


def barrier_value(p, c, rsum, barrier: str = "squared"):
    """``h`` for a disc robot at ``p (..., 2)`` and a disc obstacle at ``c`` (m).

    ``"squared"``: ``||p - c||^2 - rsum^2`` (m^2, paper B's h); ``"distance"``: ``||p - c|| - rsum`` (m).
    """
    d = np.asarray(p, float) - np.asarray(c, float)
    s = np.sum(d * d, axis=-1)
    return s - rsum**2 if barrier == "squared" else np.sqrt(s) - rsum


def bernstein_rows(x0, x1, c0, c1, rsum, dt: float) -> list:
    """The three inner rows ``b_i - r_s^2`` (m^2), ``i = 1, 2, 3``, of one zero-order-hold segment.

    Over one period the double integrator moves along ``p(s) = p_0 + v_0 s + u s^2/2``, a
    quadratic Bezier curve in ``tau = s/dt`` with control points ``P_0 = p_0``,
    ``P_1 = p_0 + v_0 dt/2``, ``P_2 = p_1``; the obstacle centre moves linearly from ``c0`` to
    ``c1`` (control points ``c0``, ``(c0 + c1)/2``, ``c1``). With ``A_i = P_i - C_i`` the squared
    distance is the quartic ``sum_i b_i B_i^4(tau)`` in the Bernstein basis, with
    ``b_0 = |A_0|^2``, ``b_1 = A_0.A_1``, ``b_2 = (A_0.A_2 + 2|A_1|^2)/3``, ``b_3 = A_1.A_2``,
    ``b_4 = |A_2|^2`` (chapter 3, eq. ch3-eq-bernstein). The basis is nonnegative and sums to
    one, so ``h(p(s), c(s)) >= min_i b_i - r_s^2`` on the whole segment: rows ``b_1, b_2, b_3``
    together with ``h >= 0`` at both samples (``b_0``, ``b_4``) keep ``h >= 0`` between them.

    ``x0``, ``x1``: states ``(x, y, vx, vy)`` at both ends (numbers or casadi expressions; only
    ``x0``'s velocity is used), ``c0``, ``c1``: centres ``(cx, cy)``, ``rsum`` (m), ``dt`` (s).
    Returns ``[b_1 - r^2, b_2 - r^2, b_3 - r^2]``.
    """
    a0 = (x0[0] - c0[0], x0[1] - c0[1])
    a1 = (x0[0] + 0.5 * dt * x0[2] - 0.5 * (c0[0] + c1[0]), x0[1] + 0.5 * dt * x0[3] - 0.5 * (c0[1] + c1[1]))
    a2 = (x1[0] - c1[0], x1[1] - c1[1])
    dot = lambda p, q: p[0] * q[0] + p[1] * q[1]  # noqa: E731
    r2 = rsum * rsum
    return [dot(a0, a1) - r2, (dot(a0, a2) + 2 * dot(a1, a1)) / 3 - r2, dot(a1, a2) - r2]


def segment_min_h(x: np.ndarray, u: np.ndarray, centers: np.ndarray, rsum: float, dt: float) -> np.ndarray:
    """Exact minimum of ``||p(s) - c(s)||^2 - r_s^2`` over each zero-order-hold segment (m^2).

    ``x (T+1, 4)`` states at the samples, ``u (T, 2)`` the inputs held over each period
    (``T`` may be ``len(x) - 1`` or less), ``centers (T+1, 2)`` the obstacle centre at the
    samples (linear in between), ``rsum`` (m), ``dt`` (s); returns ``(T,)``. On segment ``k``,
    ``d(tau) = a + b tau + e tau^2`` (``tau = s/dt`` in [0, 1]) with ``a = p_k - c_k``,
    ``b = (v_k - (c_{k+1} - c_k)/dt) dt``, ``e = u_k dt^2/2``; the quartic ``|d|^2`` is smallest
    at an end or at a real root of its cubic derivative, so ``|d|^2`` is evaluated (at the point
    itself, not through the polynomial) at both ends and at the real part of every root
    (``numpy.roots``) clipped to [0, 1]: every candidate is a point of the segment, and the
    true minimiser is one of them to the roots' round-off.
    """
    x, u, c = np.asarray(x, float), np.asarray(u, float), np.asarray(centers, float)
    T = len(u)
    if T == 0:
        return np.zeros(0)
    a = x[:T, :2] - c[:T]
    b = (x[:T, 2:4] - (c[1:T + 1] - c[:T]) / dt) * dt
    e = u * (0.5 * dt * dt)
    out = np.empty(T)
    for k in range(T):
        ak, bk, ek = a[k], b[k], e[k]
        der = [4 * ek @ ek, 6 * bk @ ek, 2 * (bk @ bk + 2 * ak @ ek), 2 * ak @ bk]
        tau = [0.0, 1.0]
        if np.any(der):
            tau += list(np.clip(np.real(np.roots(der)), 0.0, 1.0))
        t = np.array(tau)[:, None]
        d = ak + bk * t + ek * t * t
        out[k] = np.min(np.einsum("ij,ij->i", d, d))
    return out - rsum * rsum


# ----------------------------------------------------------------------------- problem
def _check(N, gamma, barrier, terminal="none", *, fast: bool = True, warm_start: bool = True,
           solver: str = "ipopt", between_samples: bool = False):
    """:func:`run_dcbf_mpc`'s arguments checked (a :class:`CbfkitError` naming the argument):
    returns ``(N, gamma)``. ``solver`` chooses the fast path's solver, so a solver other than
    ``"ipopt"`` with ``fast=False`` (the slow path, a new IPOPT solver each step) is refused,
    and so is ``solver="rt"`` with ``between_samples=True`` (the condensed path has no
    inter-sample rows)."""
    for name, flag in (("fast", fast), ("warm_start", warm_start), ("between_samples", between_samples)):
        if not isinstance(flag, (bool, np.bool_)):
            raise CbfkitError(f"{name} must be True or False, got {flag!r}")
    if solver not in SOLVERS:
        raise CbfkitError(f"solver must be one of {SOLVERS}, got {solver!r}")
    if not fast and solver != "ipopt":
        raise CbfkitError(f"solver={solver!r} needs fast=True (the solver is chosen for the fast path; "
                          f"fast=False builds a new IPOPT solver each step), got fast=False: "
                          f"pass fast=True, or solver='ipopt' for the slow path")
    if between_samples and solver == "rt":
        raise CbfkitError("solver='rt' does not implement between_samples=True (the condensed real-time "
                          "path has only the sample rows): pass solver='ipopt' or solver='sqp', "
                          "or between_samples=False")
    N = check_int("N (prediction horizon)", N, 1)
    try:
        gamma = check_interval("gamma (DCBF decay rate)", gamma, 0.0, 1.0, lo_open=True)
    except CbfkitError:
        raise CbfkitError(f"gamma (DCBF decay rate) must be a real number in (0, 1], got {gamma!r}") from None
    if barrier not in BARRIERS:
        raise CbfkitError(f"barrier must be one of {BARRIERS}, got {barrier!r}")
    if terminal not in TERMINALS:
        raise CbfkitError(f"terminal must be one of {TERMINALS}, got {terminal!r}")
    return N, gamma


def _problem(ca, sym, N: int, n_obs: int, barrier: str, terminal: str, A, B, Q, R, H, xg, P,
             between: bool = False):
    """Objective and constraints of the DCBF MPC in the casadi type ``sym`` (SX or MX).

    ``P`` = [x_current (4), gamma, then per obstacle: cx_0..cx_N, cy_0..cy_N, rsum].
    Returns ``(w, f, g, lbg, ubg)`` with ``w = [X_0..X_N, U_0..U_{N-1}]``. With ``between``
    each predicted segment ``X_k -> X_{k+1}`` also gets the three inner Bernstein rows of
    :func:`bernstein_rows` per obstacle (safety between samples, chapter 3).
    """
    nx, nu = 4, 2
    X = sym.sym("X", nx * (N + 1))
    U = sym.sym("U", nu * N)
    x0, gamma = P[0:4], P[4]
    obs = []
    off = 5
    for _ in range(n_obs):
        obs.append((P[off:off + N + 1], P[off + N + 1:off + 2 * (N + 1)], P[off + 2 * (N + 1)]))
        off += 2 * (N + 1) + 1
    xk = lambda k: X[k * nx:(k + 1) * nx]
    uk = lambda k: U[k * nu:(k + 1) * nu]

    def h(k, j):
        cx, cy, rs = obs[j]
        dx, dy = xk(k)[0] - cx[k], xk(k)[1] - cy[k]
        s = dx * dx + dy * dy
        return s - rs * rs if barrier == "squared" else ca.sqrt(s) - rs

    g, lbg, ubg = [xk(0) - x0], [0.0] * nx, [0.0] * nx
    f = 0
    for k in range(N):
        g.append(xk(k + 1) - (ca.mtimes(A, xk(k)) + ca.mtimes(B, uk(k))))
        lbg += [0.0] * nx; ubg += [0.0] * nx
        for j in range(n_obs):          # (DCBF)  h(X_{k+1}) - (1 - gamma) h(X_k) >= 0
            g.append(h(k + 1, j) - (1 - gamma) * h(k, j))
            lbg.append(0.0); ubg.append(np.inf)
        if between:                     # (ch3-eq-bernstein)  b_1, b_2, b_3 >= r_s^2 on segment k
            dt = float(A[0, 2])
            for j in range(n_obs):
                cx, cy, rs = obs[j]
                g += bernstein_rows(xk(k), xk(k + 1), (cx[k], cy[k]), (cx[k + 1], cy[k + 1]), rs, dt)
                lbg += [0.0] * 3; ubg += [np.inf] * 3
        e = xk(k) - xg
        if k < N - 1:                   # paper B's stage cost
            f = f + ca.mtimes(e.T, ca.mtimes(Q, e)) + ca.mtimes(uk(k).T, ca.mtimes(R, uk(k)))
        else:                           # paper B's terminal cost, on X_{N-1}
            f = f + ca.mtimes(e.T, ca.mtimes(H, e))
    if terminal == "stop":              # X_N at rest: a control invariant set for static obstacles
        g.append(xk(N)[2:4]); lbg += [0.0, 0.0]; ubg += [0.0, 0.0]
    return ca.vertcat(X, U), f, ca.vertcat(*g), lbg, ubg


def _matrices(scn: DiskScene):
    A, B = double_integrator_discrete(scn.dt)
    return A, B, np.diag(scn.Q), np.diag(scn.R), scn.H * np.eye(4), np.asarray(scn.goal, float)


def _n_params(N: int, n_obs: int) -> int:
    return 5 + n_obs * (2 * (N + 1) + 1)


@dataclass(frozen=True)
class _Built:
    solver: object
    lbg: np.ndarray
    ubg: np.ndarray
    lbx: np.ndarray
    ubx: np.ndarray
    build_s: float
    g: object = None        # casadi Function (w, p) -> (g, f): rows and objective, to check a guess


# SQP with qpOASES on a convexified (eigenvalue-clipped) Hessian: a few QP iterations per step
_SQP_OPTS = {"qpsol": "qpoases", "qpsol_options": {"printLevel": "none", "error_on_fail": False},
             "convexify_strategy": "eigen-clip", "max_iter": 15, "error_on_fail": False,
             "print_time": False, "print_iteration": False, "print_header": False, "print_status": False}
SOLVERS = ("ipopt", "sqp", "rt")


@lru_cache(maxsize=32)
def _fast_solver(N: int, n_obs: int, barrier: str, terminal: str, scn_key: tuple,
                 method: str = "ipopt", between: bool = False) -> _Built:
    """One parametric solver per (N, n_obs, barrier, terminal, model, method, between), cached."""
    ca = require("casadi", "mpc")

    scn = _SCN_BY_KEY[scn_key]
    t0 = time.perf_counter()
    P = ca.SX.sym("P", _n_params(N, n_obs))
    w, f, g, lbg, ubg = _problem(ca, ca.SX, N, n_obs, barrier, terminal, *_matrices(scn), P, between)
    nlp = {"x": w, "f": f, "g": g, "p": P}
    if method == "sqp":
        with quiet_stdout():             # qpOASES prints its licence banner when it is created
            solver = ca.nlpsol("dcbf_mpc_sqp", "sqpmethod", nlp, dict(_SQP_OPTS))
    else:
        solver = ca.nlpsol("dcbf_mpc", "ipopt", nlp, dict(_IPOPT_OPTS))
    lbx, ubx = _bounds(N, scn.u_max)
    g_fun = ca.Function("dcbf_mpc_gf", [w, P], [g, f])
    return _Built(solver, np.array(lbg), np.array(ubg), lbx, ubx, time.perf_counter() - t0, g_fun)


BACKUP_RTOL = 1e-6
"""Relative tolerance for the backup plan (:func:`backup_violation`): row ``i`` may miss its
bound by ``BACKUP_RTOL * (1 + |g_i|)``, an input bound by ``BACKUP_RTOL * u_max``."""


def backup_violation(built: _Built, w: np.ndarray, p: np.ndarray) -> float:
    """Largest relative constraint violation of the candidate ``w`` in the problem ``p``.

    Rows (dynamics, DCBF, terminal rest) are measured against ``1 + |g_i|``, the inputs against
    their bound; a value <= 1 means ``w`` satisfies every constraint within :data:`BACKUP_RTOL`."""
    g = np.asarray(built.g(w, p)[0], float).ravel()
    over = np.maximum(built.lbg - g, g - built.ubg)
    rows = np.max(np.maximum(over, 0.0) / (BACKUP_RTOL * (1.0 + np.abs(g))), initial=0.0)
    bound = np.max(np.abs(built.ubx[np.isfinite(built.ubx)]), initial=1.0)
    over_x = np.maximum(built.lbx - w, w - built.ubx)
    inputs = np.max(np.maximum(over_x[np.isfinite(over_x)], 0.0), initial=0.0) / (BACKUP_RTOL * bound)
    return float(max(rows, inputs))


_SCN_BY_KEY: dict = {}


def _scn_key(scn: DiskScene) -> tuple:
    key = (scn.dt, scn.Q, scn.R, scn.H, scn.goal, scn.u_max)
    _SCN_BY_KEY[key] = scn
    return key


def _bounds(N: int, u_max: float):
    lbx = np.r_[np.full(4 * (N + 1), -np.inf), np.full(2 * N, -u_max)]
    ubx = np.r_[np.full(4 * (N + 1), np.inf), np.full(2 * N, u_max)]
    return lbx, ubx


def _slow_solve(scn, N, n_obs, barrier, terminal, p, w0, between: bool = False):
    """Build a new MX solver with the numbers of ``p`` baked in, and solve (paper B's style)."""
    ca = require("casadi", "mpc")

    w, f, g, lbg, ubg = _problem(ca, ca.MX, N, n_obs, barrier, terminal, *_matrices(scn), ca.DM(p), between)
    solver = ca.nlpsol("dcbf_mpc_slow", "ipopt", {"x": w, "f": f, "g": g}, dict(_IPOPT_OPTS))
    lbx, ubx = _bounds(N, scn.u_max)
    sol = solver(x0=w0, lbg=lbg, ubg=ubg, lbx=lbx, ubx=ubx)
    return sol, solver.stats()


# ----------------------------------------------------------------------------- real-time path
_RT_TOL = 1e-9           # SQP stop: max |U_{i+1} - U_i| (m/s^2)
_RT_MAX_ITER = 25
_RT_PROX = 1.0           # U_{N-1} carries no cost (paper B's cost): proximal weight on its step
_RT_PROX_PHASES = (1.0, 1e-2)   # factors on _RT_PROX; the second phase continues a drift the first damps
_RT_KKT_STEP = 1e-6      # below this step, a point that is stationary to _RT_KKT_RTOL is accepted
_RT_KKT_RTOL = 1e-9
_RT_KKT_GATE = 1e-3      # below this step, a KKT point to _RT_KKT_RTOL with multipliers fitted at it is accepted
_RT_CREEP = 0.9         # a phase whose steps shrink by less than this factor hands over early
_RT_STALL = 1.5         # last phase: steps growing by less than this factor are a stall, not an escape
_RT_CERT_SLACK = 1e-2   # per (DCBF) row, units of h: IPOPT's acceptable_constr_viol_tol (default)


class _Condensed:
    """The DCBF MPC condensed over the horizon and solved by SQP with DAQP (``solver="rt"``).

    With the linear model, ``X = Phi x_0 + Gam U`` eliminates the states: the variables are
    the ``2N`` inputs alone, the cost is a fixed quadratic in ``U`` and every (DCBF) row
    ``h(X_{k+1}, c_{k+1}) - (1 - gamma) h(X_k, c_k) >= 0`` is a function of ``U``. Each SQP
    iteration solves the dense QP in ``U`` (exact Lagrangian Hessian when it is positive
    definite, else eigenvalue-clipped; the rows linearised; the input box as simple bounds;
    ``v(X_N) = 0`` as equalities) with DAQP; the iteration stops when the step is below
    ``_RT_TOL``. ``U_{N-1}`` has no cost in paper B's objective (it only moves ``X_N``), so its
    step carries a proximal term ``_RT_PROX ||U_{N-1} - U_{N-1}^i||^2``, which vanishes at the
    fixed point: the limit is a KKT point of the unmodified problem. With ``terminal="stop"``
    the equalities ``v(X_N) = 0`` pin ``U_{N-1}``; the term is then ``||E (U - U^i)||^2``
    (``E`` the equality rows, scaled alike), which is constant on the QP's equality set, so the
    step is the exact Newton step and the iteration keeps its fast local convergence (the
    proximal term made it linear: 5-8 iterations per step instead of 2). Where the step is
    not zero on the damped direction (an active row at ``X_N`` with almost every input at its
    bound) the damping makes the iterates creep (0.15 m/s^2 per iteration across the box, or
    1.5e-8 per iteration above the stop): a phase whose steps shrink by less than
    ``_RT_CREEP`` per iteration (or that does not converge in ``_RT_MAX_ITER`` iterations)
    hands its iterate and multipliers to the next of ``_RT_PROX_PHASES`` (weight 1e-2), which
    converges; chapter 3's runs keep their steps, status and trajectories. Two more ways to
    stop, each at a KKT point of the problem IPOPT solves: an iteration with no active row
    multiplier before and after solved that problem exactly with the rows dropped, so a point
    satisfying the rows is accepted without a confirming iteration; a step below
    ``_RT_KKT_STEP`` is accepted if the point is stationary to ``_RT_KKT_RTOL`` with the QP's
    multipliers and either the Lagrangian Hessian needed no eigenvalue clipping (the last
    phase's creep along a flat direction) or, in the last phase, the steps have stalled (grow
    by less than ``_RT_STALL`` per iteration; a saddle being left grows ~3x). A step below
    ``_RT_KKT_GATE`` (under the same second-order or stall condition) is also accepted when
    :meth:`_kkt` finds the point a KKT point on the QP's active set with multipliers fitted at
    the point itself (the QP's multipliers belong to the previous linearisation, which leaves
    an O(step) residual): stationarity to ``_RT_KKT_RTOL``, the held rows active, the
    multipliers of the right signs; this saves the confirming iteration of most steps (N = 20:
    181 -> 162 SQP iterations). Each QP starts
    DAQP from the previous one's active set (:func:`_working_set`), which saves most of its
    active-set iterations when many inputs sit at a bound. A step whose QP fails or that does
    not converge is reported unsuccessful (the caller re-solves it with IPOPT), unless
    :meth:`infeasibility_certificate` proves the problem infeasible: then it is reported
    infeasible (``stats["certified"]``) without IPOPT.
    """

    def __init__(self, N: int, n_obs: int, barrier: str, terminal: str, scn: DiskScene):
        A, B, Q, R, H, xg = _matrices(scn)
        self.N, self.n_obs, self.barrier, self.terminal = N, n_obs, barrier, terminal
        self.u_max, self.xg = float(scn.u_max), xg
        nu = 2 * N
        Phi = np.zeros((N + 1, 4, 4)); Gam = np.zeros((N + 1, 4, nu))
        Phi[0] = np.eye(4)
        for k in range(N):                                   # X_{k+1} = A X_k + B U_k
            Phi[k + 1] = A @ Phi[k]
            Gam[k + 1] = A @ Gam[k]
            Gam[k + 1][:, 2 * k:2 * k + 2] = B
        self.Phi, self.Gam = Phi, Gam
        W = np.array([Q] * (N - 1) + [H])                    # weights of X_0..X_{N-1}
        Rb = np.zeros((nu, nu))
        for k in range(N - 1):
            Rb[2 * k:2 * k + 2, 2 * k:2 * k + 2] = R
        # f(U) = sum_k (X_k - xg)' W_k (X_k - xg) + U'Rb U:  grad = Hf U + Gf (Phi x0 - xg)
        self.Hf = 2.0 * (np.einsum("kam,kab,kbn->mn", Gam[:N], W, Gam[:N]) + Rb)
        self.Gg = 2.0 * np.einsum("kam,kab->mkb", Gam[:N], W).reshape(nu, 4 * N)   # Gf, (2N, 4N)
        self.W, self.Rb = W, Rb
        self.Eq = Gam[N, 2:4, :] if terminal == "stop" else None
        if self.Eq is None:
            self.prox = np.zeros((nu, nu))
            self.prox[nu - 2:, nu - 2:] = 2.0 * _RT_PROX * np.eye(2)
        else:   # v(X_N) = 0 pins U_{N-1}: a term constant on the QP's equality set (exact Newton step)
            Bv = self.Eq[:, nu - 2:]
            self.prox = (2.0 * _RT_PROX / float(np.linalg.norm(Bv, 2)) ** 2) * (self.Eq.T @ self.Eq)
        self.Gp = Gam[:, :2, :]                              # positions (N+1, 2, 2N)
        self.M2 = 2.0 * np.einsum("kam,kan->kmn", self.Gp, self.Gp)  # Hessian of ||p_k - c||^2
        # flattened once, so that each SQP iteration is a few matrix-vector products
        self.Gam2 = np.ascontiguousarray(Gam.reshape(-1, nu))       # ((N+1)*4, 2N)
        self.Gp2 = np.ascontiguousarray(self.Gp.reshape(-1, nu))    # ((N+1)*2, 2N)
        self.sense = np.zeros(nu + n_obs * N + (2 if self.Eq is not None else 0), np.int32)
        self.sense[nu + n_obs * N:] = 5                              # the equalities v(X_N) = 0
        self.ub = np.concatenate([np.full(nu, self.u_max), np.full(len(self.sense) - nu, 1e30)])
        self.free = self.sense == 0                                  # DAQP's inequalities
        self.u_bound = self.u_max * (1.0 - 1e-12)                    # an input at its bound
        self.Wd = np.einsum("kaa->ka", W).copy()                     # W_k = diag(Wd_k): Q, H diagonal
        self.H0 = {pf: self.Hf + pf * self.prox for pf in _RT_PROX_PHASES}   # positive definite
        self.dH0 = {pf: -pf * self.prox for pf in _RT_PROX_PHASES}            # Hf - H0
        self._M2d: dict = {}                                          # per gamma, see solve

    def _rows(self, U, X0, C, rs, gamma, out=None):
        """Row values ``(n_obs, N)``, their Jacobian ``(n_obs, N, 2N)`` (written to ``out``,
        ``(n_obs * N, 2N)``, if given), the differences ``D = p_k - c_k`` and ``s = |D|^2``
        (``X0 = Phi x_0``, the free response, ``(N+1, 4)``)."""
        N, beta = self.N, 1.0 - gamma
        D = (X0[:, :2] + (self.Gp2 @ U).reshape(N + 1, 2)) - C          # (n_obs, N+1, 2)
        s = np.einsum("jka,jka->jk", D, D)
        if self.barrier == "squared":
            h = s - (rs * rs)[:, None]
            G = 2.0 * D
        else:
            h = np.sqrt(s) - rs[:, None]
            G = D / np.sqrt(s)[..., None]
        Jh = np.matmul(G[..., None, :], self.Gp)[..., 0, :]             # (n_obs, N+1, 2N)
        c = h[:, 1:] - beta * h[:, :-1]
        J = np.multiply(Jh[:, :-1], beta, out=None if out is None else out.reshape(self.n_obs, N, 2 * N))
        J = np.subtract(Jh[:, 1:], J, out=J)
        return c, J, D, s

    def _row_values(self, U, X0, C, rs, gamma):
        """The row values of :meth:`_rows` alone (the same arithmetic), ``(n_obs, N)``."""
        D = (X0[:, :2] + (self.Gp2 @ U).reshape(self.N + 1, 2)) - C
        s = np.einsum("jka,jka->jk", D, D)
        h = s - (rs * rs)[:, None] if self.barrier == "squared" else np.sqrt(s) - rs[:, None]
        return h[:, 1:] - (1.0 - gamma) * h[:, :-1]

    def _cost(self, X, U):
        """Paper B's objective."""
        e = X[:self.N] - self.xg
        return float(np.sum(self.Wd * e * e) + U @ (self.Rb @ U))

    def solve(self, w0, x0, C, rs, gamma, active=None):
        """SQP from the guess ``w0 = [X, U]``: ``(sol, stats)`` shaped like casadi's.

        ``active`` (optional, ``(n_obs * N,)`` bool): (DCBF) rows the first QP's DAQP starts
        from as active (the caller passes the previous step's ``stats["active"]`` shifted by
        one stage); a warm start of DAQP only, the QP and its solution are the same."""
        from ..qp import OPTIMAL, daqp_solve

        N, nu, n_obs = self.N, 2 * self.N, self.n_obs
        m = n_obs * N
        U = np.minimum(np.maximum(np.asarray(w0[4 * (N + 1):], float), -self.u_max), self.u_max)
        lam = np.zeros(m)
        ws = self.sense.copy()                                  # DAQP warm start (_working_set):
        ws[:nu][U >= self.u_max] = 1                            # the guess's inputs at a bound
        ws[:nu][U <= -self.u_max] = 3
        if active is not None:                                  # and the rows active one step ago
            ws[nu:nu + m][active] = 3
        X0 = self.Phi @ x0                                      # free response Phi x_0, (N+1, 4)
        g0 = self.Gg @ (X0[:N] - self.xg).ravel()               # cost gradient at U = 0
        lb = np.empty(len(self.sense))
        lb[:nu] = -self.u_max
        ub = self.ub.copy()
        A = np.empty((len(self.sense) - nu, nu))                # QP rows: (DCBF) Jacobian, then Eq
        Jm = A[:m]
        if self.Eq is not None:
            A[m:] = self.Eq
            eq_rows = np.ones(len(self.Eq), bool)
            veq = self.Phi[N, 2:4] @ x0
        M2d = self._M2d.get(gamma)
        if M2d is None and self.barrier == "squared":
            M2d = self._M2d[gamma] = (self.M2[1:] - (1.0 - gamma) * self.M2[:-1]).reshape(N, nu * nu)
        it = 0
        rows = None          # _rows at the current U (c, J in Jm, D, s) when already evaluated
        for pf in _RT_PROX_PHASES:       # a phase that does not converge hands its iterate to the next
            H0, dH0 = self.H0[pf], self.dH0[pf]
            prev = np.inf
            for k_phase in range(_RT_MAX_ITER):
                it += 1
                c, _, D, s = rows if rows is not None else self._rows(U, X0, C, rs, gamma, out=Jm)
                lb[nu:nu + m] = Jm @ U - c.ravel()
                if self.Eq is not None:
                    beq = self.Eq @ U - (self.Eq @ U + veq)
                    lb[nu + m:] = beq; ub[nu + m:] = beq
                exact_qp = not lam.any()
                second_order = True          # HL positive definite on the active rows' null space
                if not exact_qp:                                 # exact Lagrangian Hessian
                    lj = lam.reshape(n_obs, N)
                    if self.barrier == "squared":              # sum_k lam_k (M2_{k+1} - (1-gamma) M2_k)
                        HL = H0 - (lj.sum(0) @ M2d).reshape(nu, nu)
                    else:
                        nd = np.sqrt(s)
                        n = D / nd[..., None]
                        S = (np.eye(2)[None, None] - n[..., :, None] * n[..., None, :]) / nd[..., None, None]
                        wj = np.zeros((n_obs, N + 1))
                        wj[:, 1:] += lj; wj[:, :-1] -= (1.0 - gamma) * lj
                        Sk = np.einsum("jk,jkab->kab", wj, S)
                        HL = H0 - np.einsum("kam,kab,kbn->mn", self.Gp, Sk, self.Gp)
                    # (DAQP is no test of convexity: it returns exit 1 on some indefinite HL)
                    # the rows held active: the (DCBF) rows with a multiplier and v(X_N) = 0
                    act = A[np.concatenate([lam > 0, eq_rows])] if self.Eq is not None else Jm[lam > 0]
                    Hq, second_order = _convexified(HL, act, np.abs(U) >= self.u_bound)
                    st, Un, lam_qp, msg = daqp_solve(Hq, (self.Hf - Hq) @ U + g0, A, ub, lb, ws, check=False)
                else:                                            # the cost's Hessian: positive definite
                    st, Un, lam_qp, msg = daqp_solve(H0, dH0 @ U + g0, A, ub, lb, ws, check=False)
                if st != OPTIMAL:
                    return None, self._failed(it, msg, X0, x0, C, rs, gamma)
                lam = np.maximum(-lam_qp[nu:nu + m], 0.0)
                ws = _working_set(self.sense, lam_qp, self.free)  # the next QP starts from this one's
                step = float(abs(Un - U).max())
                U = Un
                rows = None
                # With no multiplier before or after, this QP was the exact problem with the
                # rows dropped (cost Hessian, the damping decoupled or constant on the
                # equalities): if its solution satisfies the rows it is a KKT point, and the
                # next iteration would return it again (step 0); the test below accepts it.
                # Or the step is small, the Lagrangian Hessian is positive definite on the active
                # rows' null space (no eigenvalue clipping: not a saddle the iteration is leaving)
                # and U satisfies the problem's own first-order condition (the damping creeps at
                # ~1e-8 per iteration along a flat direction: KKT to 1e-10 relative).
                # In the last phase, a stall (steps below _RT_KKT_STEP that do not grow
                # geometrically, _RT_STALL) at a stationary point is accepted without the
                # second-order test: a saddle being left shows steps growing ~3x per iteration
                # (case I, gamma 0.2), while here the clipping keeps a ~1e-8 drift going for
                # all the remaining iterations (a first-order KKT point, as IPOPT accepts).
                stalled = pf == _RT_PROX_PHASES[-1] and k_phase >= 2 and step <= _RT_STALL * prev
                done = step <= _RT_TOL or (exact_qp and not lam.any())
                if done:                     # the rows' values suffice (feasibility, below)
                    c = self._row_values(U, X0, C, rs, gamma)
                elif step <= _RT_KKT_GATE and (second_order or stalled):
                    # the rows at the new U, once: for the tests here and the next iteration's QP
                    rows = self._rows(U, X0, C, rs, gamma, out=Jm)
                    c = rows[0]
                    done = (step <= _RT_KKT_STEP and self._stationary(U, lam_qp, Jm, g0)) \
                        or self._kkt(U, lam_qp, Jm, c, g0)
                if done:
                    viol = float(np.max(-c, initial=0.0))
                    if viol > 1e-9 * (1.0 + float(np.max(np.abs(c), initial=0.0))):
                        if step > _RT_TOL:                       # a row the linearisation missed
                            continue
                        return None, self._failed(it, "sqp stopped at an infeasible point", X0, x0, C, rs, gamma)
                    X = X0 + (self.Gam2 @ U).reshape(X0.shape)
                    w = np.concatenate([X.ravel(), U])
                    return {"x": w, "f": self._cost(X, U)}, {"success": True, "iter_count": it,
                                                             "return_status": "Solve_Succeeded",
                                                             "active": lam_qp[nu:nu + m] != 0.0}
                if pf != _RT_PROX_PHASES[-1] and k_phase >= 2 and step > _RT_CREEP * prev:
                    break                    # creeping (linear rate > _RT_CREEP): on to the next phase
                prev = step
        return None, self._failed(it, "sqp did not converge", X0, x0, C, rs, gamma)

    def _stationary(self, U, lam_qp, J, g0) -> bool:
        """Whether ``U`` with the QP's multipliers ``lam_qp`` (DAQP's sign convention: inputs,
        rows, equalities) satisfies the stationarity of the unmodified problem to
        ``_RT_KKT_RTOL * (1 + max|grad f|)``: ``grad f(U) + [I; J(U); E]' lam = 0`` (``J``
        the rows' Jacobian at ``U``, ``(n_obs * N, 2N)``)."""
        nu, m = 2 * self.N, self.n_obs * self.N
        grad = self.Hf @ U + g0
        r = grad + lam_qp[:nu] + J.T @ lam_qp[nu:nu + m]
        if self.Eq is not None:
            r += self.Eq.T @ lam_qp[nu + m:]
        return float(abs(r).max()) <= _RT_KKT_RTOL * (1.0 + float(abs(grad).max()))

    def _kkt(self, U, lam_qp, J, c, g0) -> bool:
        """Whether ``U`` is a KKT point of the unmodified problem on the QP's active set, with
        multipliers fitted at ``U`` itself (least squares) rather than the QP's, which belong
        to the previous iterate's linearisation: every (DCBF) row the QP held active is active
        at ``U`` (``|c_j| <= 1e-9 (1 + max|c|)``, the feasibility tolerance), its multiplier is
        >= 0, every input the QP held at a bound is at it with a multiplier of the bound's
        sign, and the stationarity residual on the free inputs is <= ``_RT_KKT_RTOL * (1 +
        max|grad f|)`` (the meaning of :meth:`_stationary`'s test). ``J`` ``(n_obs * N, 2N)``
        and ``c`` are the rows' Jacobian and values at ``U``; the caller checks feasibility."""
        nu, m = 2 * self.N, self.n_obs * self.N
        grad = self.Hf @ U + g0
        act = lam_qp[nu:nu + m] != 0.0                  # DAQP: < 0 at the rows' lower bound
        cv = c.ravel()
        if np.any(np.abs(cv[act]) > 1e-9 * (1.0 + float(np.max(np.abs(cv), initial=0.0)))):
            return False
        G = J[act] if self.Eq is None else np.vstack([J[act], self.Eq])
        at = lam_qp[:nu] != 0.0                          # inputs held at a bound
        fr = ~at
        mu = np.zeros(G.shape[0])
        if G.shape[0] and fr.any():                      # least squares by the normal equations
            Gf = G[:, fr]
            Mf, rhs = Gf @ Gf.T, -(Gf @ grad[fr])
            if len(Mf) == 1:
                if not Mf[0, 0] > 0.0:
                    return False
                mu = rhs / Mf[0, 0]
            else:
                try:
                    mu = np.linalg.solve(Mf, rhs)
                except np.linalg.LinAlgError:            # dependent active rows: not decided here
                    return False
        if np.any(mu[:int(act.sum())] > 0.0):            # DAQP's sign: <= 0 at a lower bound
            return False
        r = grad + G.T @ mu
        if float(np.max(np.abs(r[fr]), initial=0.0)) > _RT_KKT_RTOL * (1.0 + float(abs(grad).max())):
            return False
        Ub, lb_ = U[at], -r[at]                          # the bounds' multipliers, > 0 at u_max
        return bool(np.all(((Ub >= self.u_bound) & (lb_ >= 0.0)) | ((Ub <= -self.u_bound) & (lb_ <= 0.0))))

    def _failed(self, it, why, X0, x0, C, rs, gamma):
        """Stats of a failed SQP: ``certified`` (the caller reports the step infeasible without
        IPOPT) when :meth:`infeasibility_certificate` proves the problem infeasible."""
        cert = self.infeasibility_certificate(X0, x0, C, rs, gamma)
        if cert is None:
            return {"success": False, "iter_count": it, "return_status": why}
        o, k, gap, kind = cert
        what = (f"obstacle {o} at X_{k} misses its bound" if kind == "chain" else
                f"the (DCBF) row of obstacle {o} from X_{k - 1} to X_{k} misses 0")
        return {"success": False, "iter_count": it, "certified": True,
                "return_status": f"Infeasible (reachable-box certificate: {what} by {-gap:.3g} "
                                 "for every input in the box)"}

    def infeasibility_certificate(self, X0, x0, C, rs, gamma):
        """A proof that no input sequence satisfies the (DCBF) rows, or ``None``.

        Two necessary conditions, each checked over the input box ``|U| <= u_max``:

        * the chain: the rows ``h(X_{j+1}) >= (1 - gamma) h(X_j)`` from ``X_0 = x_0`` give
          ``h(X_k, c_k) >= (1 - gamma)^k h(x_0, c_0)`` for every ``k`` and obstacle.
          ``X_k = Phi_k x_0 + Gam_k U`` puts the position of ``X_k`` in the box
          ``a_k +- u_max |Gp_k| 1`` (exact for the double integrator, an outer bound for any
          linear model), and ``h`` (convex in the position, increasing in the distance) is
          largest over that box at the corner farthest from ``c_k``;
        * one row (squared barrier): the largest value of a single row over the box,
          :func:`_row_max` (exact for the double integrator, whose x and y inputs are
          separate; an upper bound otherwise).

        If either misses its bound, the problem is infeasible. The margin covers what IPOPT
        accepts: rows violated by up to ``_RT_CERT_SLACK`` each (its acceptable constraint
        violation 1e-2, so ``k`` of them in the chain) and the input box widened by its bound
        relaxation (1e-8 relative), plus 1e-9 relative round-off. Returns
        ``(obstacle, k, gap, kind)`` (``gap < 0``, units of ``h``; ``kind`` ``"chain"``: ``h``
        at ``X_k``, or ``"row"``: the row from ``X_{k-1}`` to ``X_k``) or ``None``.
        """
        N = self.N
        umax = self.u_max * (1.0 + 1e-7)
        w = umax * np.abs(self.Gp).sum(-1)                                # (N+1, 2) half-widths
        d = np.abs(X0[None, :, :2] - C) + w[None]
        smax = np.einsum("jka,jka->jk", d, d)                             # (n_obs, N+1)
        D0 = x0[:2] - C[:, 0]
        s0 = np.einsum("ja,ja->j", D0, D0)
        if self.barrier == "squared":
            hmax, h0 = smax - (rs ** 2)[:, None], s0 - rs ** 2
        else:
            hmax, h0 = np.sqrt(smax) - rs[:, None], np.sqrt(s0) - rs
        k = np.arange(N + 1)
        req = (1.0 - gamma) ** k[None, :] * h0[:, None]
        gap = (hmax - req + _RT_CERT_SLACK * k[None, :] + 1e-9 * (1.0 + np.abs(req)))[:, 1:]
        if gap.min() < 0.0:
            o, kk = np.unravel_index(int(np.argmin(gap)), gap.shape)
            return int(o), int(kk) + 1, float(gap[o, kk]), "chain"
        if self.barrier != "squared":
            return None
        rmax = _row_max(X0[:, :2] - C, self.Gp * umax, 1.0 - gamma) - gamma * (rs ** 2)[:, None]
        gap = rmax + _RT_CERT_SLACK + 1e-9 * (1.0 + smax[:, 1:] + smax[:, :-1] + (rs ** 2)[:, None])
        if gap.min() < 0.0:
            o, kk = np.unravel_index(int(np.argmin(gap)), gap.shape)
            return int(o), int(kk) + 1, float(gap[o, kk]), "row"
        return None


def _row_max(D: np.ndarray, G: np.ndarray, beta: float) -> np.ndarray:
    """Upper bound ``(n_obs, N)`` of ``|p_{k+1} - c_{k+1}|^2 - beta |p_k - c_k|^2`` over
    ``|v| <= 1``, where ``p_k - c_k = D[:, k] + G[k] v`` (``D (n_obs, N+1, 2)``,
    ``G (N+1, 2, n)``, ``0 <= beta <= 1``): the (DCBF) row of the squared barrier without its
    constant ``-(1 - beta) r^2``.

    Per axis ``a`` the term ``(D_{k+1,a} + s)^2 - beta (D_{k,a} + t)^2`` depends on ``v`` only
    through ``(s, t) = (G[k+1, a] v, G[k, a] v)``, which ranges over a zonotope (a convex
    polygon: its vertices by sorting the generators' directions). The term is convex in ``s``,
    so for each ``t`` its largest value is on the polygon's boundary, where it is a quadratic
    along each edge: the edge maxima give the axis maximum exactly. The sum of the two axis
    maxima bounds the row (exact when the axes have separate inputs, as the double
    integrator's)."""
    V = np.stack([G[1:], G[:-1]], axis=-1)                                # generators (N, 2, n, 2)
    V = np.where(((V[..., 1] < 0.0) | ((V[..., 1] == 0.0) & (V[..., 0] < 0.0)))[..., None], -V, V)
    order = np.argsort(np.arctan2(V[..., 1], V[..., 0]), axis=-1, kind="stable")  # directions in [0, pi)
    V = np.take_along_axis(V, order[..., None], axis=2)
    lower = -V.sum(2, keepdims=True) + 2.0 * np.concatenate(
        [np.zeros(V.shape[:2] + (1, 2)), np.cumsum(V, axis=2)], axis=2)      # (N, 2, n+1, 2)
    P = np.concatenate([lower, -lower[:, :, 1:]], axis=2)                  # closed boundary walk
    P0, dP = P[:, :, :-1], np.diff(P, axis=2)                              # edges (N, 2, 2n, 2)
    al = D[:, 1:, :, None] + P0[None, ..., 0]                              # (n_obs, N, 2, 2n)
    de = D[:, :-1, :, None] + P0[None, ..., 1]
    qa = (dP[..., 0] ** 2 - beta * dP[..., 1] ** 2)[None]
    qb = 2.0 * (al * dP[None, ..., 0] - beta * de * dP[None, ..., 1])
    with np.errstate(divide="ignore", invalid="ignore"):
        tau = np.where(qa < 0.0, np.clip(-qb / (2.0 * qa), 0.0, 1.0), 0.0)
    f0 = al ** 2 - beta * de ** 2                 # every vertex starts an edge of the closed walk
    edge = np.maximum(np.maximum(f0, f0 + qa + qb), f0 + (qa * tau + qb) * tau)
    return edge.max(-1).sum(-1)


def _working_set(sense: np.ndarray, lam: np.ndarray, free: np.ndarray | None = None) -> np.ndarray:
    """DAQP's ``sense`` with a warm start: each inequality (``sense`` 0) with ``lam > 0`` marked
    active at its upper bound (1), with ``lam < 0`` at its lower bound (1 + 2), the rest as
    given. DAQP then begins from that working set instead of an empty one: from the previous
    SQP iteration's active set (or, first, the inputs at their bounds) a QP with 34 of 40
    inputs at a bound (N = 20) takes a few active-set iterations instead of 36 (2.3x less DAQP
    time on the N = 20 row); the QP and its solution are the same (to DAQP's tolerances)."""
    ws = sense.copy()
    if free is None:
        free = sense == 0
    ws[free & (lam > 0.0)] = 1
    ws[free & (lam < 0.0)] = 3
    return ws


def _convexified(H: np.ndarray, J_act: np.ndarray, at_bound: np.ndarray) -> tuple[np.ndarray, bool]:
    """``H + sigma (J_act' J_act + diag(at_bound))`` for the smallest ``sigma`` in a short
    ladder that makes it positive definite (eigenvalue clipping if none does), and whether
    the ladder sufficed (then ``H`` is positive definite on the null space of the active rows
    and bounds, to the ladder's resolution).

    On the rows active in the previous QP (held as equalities by the linearisation) the added
    term is constant, so the SQP step is that of the exact Hessian and Newton's convergence is
    kept; the exact Lagrangian Hessian is often indefinite off that null space. The clipping
    uses LAPACK's ``dsyev`` (the QR algorithm) through scipy, without scipy's argument checks:
    numpy's ``eigh`` with eigenvectors wakes its OpenBLAS worker thread at N = 20 (40 x 40),
    which then spins for about 50 ms of CPU, and ``dsyevr`` (what ``scipy.linalg.eigh`` calls)
    took 0.6-1.2 ms of CPU on the N = 20 row's clipped Hessians against 0.1-0.16 ms for
    ``dsyev`` (measured; the same decomposition to round-off). Only the clipped eigenpairs are
    added back (``H + V_c (floor - ev_c) V_c'``), so no 40 x 40 x 40 product wakes OpenBLAS's
    threads either.
    """
    from scipy.linalg.lapack import dpotrf, dsyev    # dpotrf: a quarter of np.linalg.cholesky's cost

    # (a matrix with a diagonal entry <= 0 is not positive definite: no factorisation needed)
    d = H.diagonal()
    if d.min() > 0.0 and dpotrf(H, lower=1, clean=0)[1] == 0:     # info 0: positive definite (sigma = 0)
        return H, True
    K = J_act.T @ J_act
    K.flat[::len(K) + 1] += at_bound
    kd = K.diagonal()
    kmax = float(kd.max(initial=0.0))               # K is positive semidefinite: its largest entry
    scale = max(float(abs(H).max()), 1.0) / max(kmax, 1e-300)
    for sigma in ((1.0, 1e2, 1e4) if kmax > 0.0 else ()):          # K = 0: every rung is H
        if (d + (sigma * scale) * kd).min() <= 0.0:
            continue
        Hs = H + (sigma * scale) * K
        if dpotrf(Hs, lower=1, clean=0)[1] == 0:
            return Hs, True
    ev, V, info = dsyev(H, compute_v=1, lower=1)
    if info != 0:
        raise np.linalg.LinAlgError(f"dsyev info {info}")
    # V max(ev, floor) V' = H + V_c (floor - ev_c) V_c' over the clipped eigenpairs alone (a
    # few): a 40 x k product instead of a 40 x 40 x 40 one, which wakes OpenBLAS's threads
    lift = np.maximum(ev, 1e-6 * float(ev.max())) - ev
    Vc = V[:, lift > 0.0]
    return H + (Vc * lift[lift > 0.0]) @ Vc.T, False


@lru_cache(maxsize=8)
def _plant(dt: float) -> tuple[np.ndarray, np.ndarray]:
    """:func:`cbfkit.dynamics.double_integrator_discrete` (``A_d (4, 4)``, ``B_d (4, 2)``), cached
    per ``dt`` (s) and read-only (no copy per run; the function itself evaluates its ``expm``,
    whose LU solve wakes scipy's OpenBLAS worker thread for ~0.1 s of CPU, once per ``dt``)."""
    A, B = double_integrator_discrete(dt)
    A.flags.writeable = B.flags.writeable = False
    return A, B


@lru_cache(maxsize=32)
def _rt_solver(N: int, n_obs: int, barrier: str, terminal: str, scn_key: tuple) -> _Condensed:
    """One condensed real-time solver per (N, n_obs, barrier, terminal, model), cached."""
    return _Condensed(N, n_obs, barrier, terminal, _SCN_BY_KEY[scn_key])

# ----------------------------------------------------------------------------- closed loop
def ipopt_solve_status(return_status: str) -> str:
    """The solve status (:mod:`cbfkit.status`) of an IPOPT-style ``return_status``."""
    if return_status == "Solve_Succeeded":
        return OPTIMAL
    if return_status == "Solved_To_Acceptable_Level":
        return INACCURATE
    return INFEASIBLE if "Infeasible" in return_status else SOLVER_ERROR


def _shift(w: np.ndarray, N: int, A, B, *, rest: bool = False) -> np.ndarray:
    """Previous solution shifted one step: X_1..X_N, A X_N + B U_{N-1}; U_1..U_{N-1}, U_{N-1}.

    With ``rest`` the appended input is zero instead (``X_{N+1} = A X_N``): if the previous
    plan ended at rest (terminal constraint ``v(X_N) = 0``) this guess is feasible again,
    static obstacles assumed (the recursive-feasibility argument of the terminal constraint)."""
    X = w[:4 * (N + 1)].reshape(N + 1, 4)
    U = w[4 * (N + 1):].reshape(N, 2)
    u_last = np.zeros((1, 2)) if rest else U[-1:]
    Xs = np.vstack([X[1:], A @ X[-1] + B @ u_last[0]])
    Us = np.vstack([U[1:], u_last])
    return np.concatenate([Xs.ravel(), Us.ravel()])


def run_dcbf_mpc(scn: DiskScene, N: int = 10, gamma: float = 0.5, *, barrier: str = "squared",
                 terminal: str = "none", fast: bool = True, warm_start: bool = True, max_steps: int = 600,
                 solver: str = "ipopt", between_samples: bool = False) -> Trajectory:
    """Closed-loop DCBF MPC on a disc scene (see the module docstring).

    Parameters
    ----------
    scn : a :class:`~cbfkit.scenes.DiskScene` (or paper B's ``CASE1``, ``CASE2``: same fields)
    N : int >= 1  prediction horizon (steps)
    gamma : float in (0, 1]  DCBF decay rate (``gamma = 1`` is the distance constraint h(X_{k+1}) >= 0)
    barrier : ``"squared"`` (m^2, paper B's h) or ``"distance"`` (m)
    terminal : ``"none"`` (paper B's problem) or ``"stop"`` (add ``v(X_N) = 0``: the robot must be
        able to stop inside the horizon; this makes the MPC recursively feasible for static obstacles)
    fast : build one parametric solver (cached) instead of a new one each step (``False``: a new
        IPOPT solver each step; ``solver`` must then be ``"ipopt"``, else a CbfkitError)
    warm_start : initial guess = previous solution shifted (else zeros, as paper B)
    max_steps : int  stop with status ``"max_steps"`` after this many solves
    solver : fast path only: ``"ipopt"`` (default) or ``"sqp"`` (CasADi ``sqpmethod`` + qpOASES,
        convexified Hessian; a step where it does not converge is re-solved by IPOPT, which then
        decides the status; the run's ``message`` counts these fallbacks) or ``"rt"`` (the real-time
        path: the problem condensed over the horizon and solved by SQP with DAQP, warm-started,
        :class:`_Condensed`; a step where it fails is re-solved by IPOPT in the same way, unless
        its reachable-box certificate proves the step infeasible, which then ends the run)
    between_samples : add, on every predicted segment and for every obstacle, the three inner
        Bernstein rows of :func:`bernstein_rows`: the zero-order-hold path then keeps ``h >= 0``
        at every instant, not only at the samples (chapter 3, ``ch3-thm-between``; the moving
        centre taken linear between samples). ``False`` (default) is Zeng et al.'s DCBF MPC,
        the problem of chapter 3's tables; ``solver="rt"`` refuses ``True`` (CbfkitError)

    Returns
    -------
    Trajectory
        ``x (T+1, 4)`` states at ``t = 0, dt, ...``, ``u (T, 2)`` applied inputs (``u_ref`` is
        ``u``: the MPC has no separate nominal law), ``h (T+1, n_obs)`` the run's own
        barrier with the obstacle at the same time; ``status`` ``"completed"`` (goal
        reached), ``"max_steps"``, or ``"infeasible"`` / ``"solver_error"`` (a failed solve
        ended the run: the trajectory up to that step is kept, nothing is invented);
        ``step_status`` one solve status per closed-loop step (IPOPT's
        ``Solved_To_Acceptable_Level`` is ``"optimal_inaccurate"``). ``info``:

        * ``centers (n_obs, T+1, 2)`` obstacle centres at the samples (static first),
          ``radii (n_obs,)`` radius sums (m), ``clearance (T+1, n_obs)`` centre distance
          minus both radii (m); ``clearance_between (T, n_obs)`` the exact minimum of that
          clearance over each applied zero-order-hold segment (:func:`segment_min_h`, the
          centre linear between samples);
        * ``time_s`` = ``steps * dt`` (s), ``total_cost`` sum of the optimal objectives;
        * ``gamma``, ``N``, ``barrier``, ``terminal``, ``between_samples``: the arguments;
        * ``solve_ms (steps,)`` wall time per closed-loop step (ms; the slow path includes
          building its solver), ``solve_cpu_ms (steps,)`` process CPU time of the same steps
          (ms; it does not count the time other processes held the CPU), ``build_ms`` one-time
          build of the fast solver (0 if cached), ``iterations (steps,)`` solver iterations.
 On the fast path a failed
    IPOPT solve is first retried from zeros, then by the SQP method (warm, then cold): only a
    solve that every retry fails ends the run; ``message`` counts the retries that succeeded.
    With ``terminal="stop"``, a step where every solve fails applies the previous plan shifted
    and held at rest, if it satisfies every constraint to :data:`BACKUP_RTOL` (relative): the
    recursively feasible backup, needed when the solvers' ~1e-8 tolerances leave the new problem
    infeasible by that much; ``message`` counts these steps.
    """
    check_disk_scene(scn)
    N, gamma = _check(N, gamma, barrier, terminal, fast=fast, warm_start=warm_start, solver=solver,
                      between_samples=between_samples)
    bs = bool(between_samples)
    max_steps = check_int("max_steps", max_steps, 1)
    A, B = _plant(scn.dt)
    radii = obstacle_radii(scn)
    n_obs = len(radii)
    x = np.asarray(scn.start, float)
    c_now = obstacle_centers(scn, 0, 1)[:, 0]
    if np.any(barrier_value(x[:2], c_now, radii) <= 0):
        raise CbfkitError(f"start {tuple(x[:2])} is inside an obstacle (h <= 0); it must be outside")
    goal = np.asarray(scn.goal, float)
    if barrier_value(goal[:2], c_now[0], radii[0]) <= 0:
        raise CbfkitError(f"goal {tuple(map(float, goal[:2]))} is inside the static obstacle grown by the robot "
                          f"radius (centre {tuple(map(float, c_now[0]))}, radius {radii[0]:g} m): the robot cannot reach it; "
                          "it must be outside")
    built = None
    build_ms = 0.0
    sqp = rt = None
    fallbacks = 0
    retries = 0          # failed solves that a retry (cold start, SQP) solved
    backups = 0          # steps that applied the previous plan's tail (terminal "stop" only)
    if fast:
        hits = _fast_solver.cache_info().hits
        built = _fast_solver(N, n_obs, barrier, terminal, _scn_key(scn), between=bs)
        build_ms = 0.0 if _fast_solver.cache_info().hits > hits else built.build_s * 1e3
        rt = _rt_solver(N, n_obs, barrier, terminal, _scn_key(scn)) if solver == "rt" else None
        if solver == "sqp":
            hits = _fast_solver.cache_info().hits
            sqp = _fast_solver(N, n_obs, barrier, terminal, _scn_key(scn), "sqp", between=bs)
            build_ms += 0.0 if _fast_solver.cache_info().hits > hits else sqp.build_s * 1e3
    xs, us, times, iters, cpu, solves = [x.copy()], [], [], [], [], []
    total_cost, status, message = 0.0, MAX_STEPS, ""
    w0 = np.zeros(4 * (N + 1) + 2 * N)
    rt_active = None
    for j in range(max_steps):
        C = obstacle_centers(scn, j, N + 1)                      # (n_obs, N+1, 2): m(j+k)
        # the parametric solvers' parameters (the real-time path needs them only if it fails)
        params = lambda: np.r_[x, gamma, np.concatenate([np.r_[C[o, :, 0], C[o, :, 1], radii[o]]  # noqa: E731
                                                         for o in range(n_obs)])]
        p = None if rt is not None else params()
        t0, c0 = time.perf_counter(), time.process_time()
        if fast:
            stats = {}
            if rt is not None:                                   # real-time path, IPOPT if it fails
                sol, stats = rt.solve(w0, x, C, radii, gamma, rt_active)
                rt_active = None
                if stats.get("active") is not None:       # the rows active at the end, one step on
                    a_ = stats["active"].reshape(n_obs, N)
                    rt_active = np.concatenate([a_[:, 1:], np.zeros((n_obs, 1), bool)], axis=1).ravel()
                if not stats["success"] and not stats.get("certified"):
                    fallbacks += 1
            if p is None and not stats.get("success") and not stats.get("certified"):
                p = params()
            if sqp is not None:
                sol = sqp.solver(x0=w0, p=p, lbg=sqp.lbg, ubg=sqp.ubg, lbx=sqp.lbx, ubx=sqp.ubx)
                stats = dict(sqp.solver.stats())
                if stats.get("success"):
                    stats["return_status"] = "Solve_Succeeded"
                else:
                    fallbacks += 1
            if not stats.get("success") and not stats.get("certified"):
                sol = built.solver(x0=w0, p=p, lbg=built.lbg, ubg=built.ubg, lbx=built.lbx, ubx=built.ubx)
                stats = built.solver.stats()
            if stats.get("return_status", "") not in _SUCCESS and not stats.get("certified"):
                # Before a failure is reported: IPOPT can declare a feasible problem infeasible
                # from an unlucky warm start. Retry from zeros, then with the SQP method (warm,
                # then cold); a retry that succeeds is used, and the run says how many it took.
                sqp_r = sqp if sqp is not None else _fast_solver(N, n_obs, barrier, terminal, _scn_key(scn),
                                                                 "sqp", between=bs)
                starts = [(built, np.zeros_like(w0)), (sqp_r, w0), (sqp_r, np.zeros_like(w0))]
                if terminal == "stop" and j > 0:
                    # the recursively feasible guess: the previous plan shifted, then at rest
                    starts.insert(0, (built, _shift(w, N, A, B, rest=True)))
                for slv, x0 in starts:
                    sol_r = slv.solver(x0=x0, p=p, lbg=slv.lbg, ubg=slv.ubg, lbx=slv.lbx, ubx=slv.ubx)
                    st_r = dict(slv.solver.stats())
                    if slv is sqp_r and st_r.get("success"):
                        st_r["return_status"] = "Solve_Succeeded"
                    if st_r.get("return_status", "") in _SUCCESS:
                        sol, stats = sol_r, st_r
                        retries += 1
                        break
            if stats.get("return_status", "") not in _SUCCESS and terminal == "stop" and j > 0 \
                    and not stats.get("certified"):
                # Every solve failed. With the terminal rest constraint the previous plan, shifted
                # and held at rest, is feasible in exact arithmetic (recursive feasibility); the
                # solver's tolerances can leave the new problem infeasible by ~1e-8. Apply that
                # plan if it satisfies every constraint to BACKUP_RTOL (the run counts these steps).
                wb = _shift(w, N, A, B, rest=True)
                if backup_violation(built, wb, p) <= 1.0:
                    sol = {"x": wb, "f": float(built.g(wb, p)[1])}
                    stats = {"return_status": "Solve_Succeeded", "iter_count": 0}
                    backups += 1
        else:
            sol, stats = _slow_solve(scn, N, n_obs, barrier, terminal, p, w0, bs)
        times.append((time.perf_counter() - t0) * 1e3)
        cpu.append((time.process_time() - c0) * 1e3)
        iters.append(int(stats.get("iter_count", -1)))
        rs = stats.get("return_status", "")
        solves.append(ipopt_solve_status(rs))
        if rs not in _SUCCESS:
            status = INFEASIBLE if "Infeasible" in rs else SOLVER_ERROR
            message = (f"{'the real-time path' if stats.get('certified') else 'IPOPT'} returned {rs!r} "
                       f"at step {j + 1} from state {np.round(x, 6).tolist()}")
            break
        w = np.asarray(sol["x"]).ravel()
        total_cost += float(sol["f"])
        if np.linalg.norm(x - goal) <= scn.goal_tol:             # paper B's stop test, on X_0
            u0 = w[4 * (N + 1):4 * (N + 1) + 2]
            us.append(u0); x = A @ x + B @ u0; xs.append(x.copy())
            status = COMPLETED
            break
        u0 = w[4 * (N + 1):4 * (N + 1) + 2]
        x = A @ x + B @ u0                                       # the plant: discrete model
        xs.append(x.copy()); us.append(u0)
        w0 = _shift(w, N, A, B) if warm_start else np.zeros_like(w)
    X = np.array(xs)
    if sqp is not None and fallbacks:
        message = (message + "; " if message else "") + f"{fallbacks} step(s) re-solved by IPOPT after SQP failed"
    if rt is not None and fallbacks:
        message = (message + "; " if message else "") + \
            f"{fallbacks} step(s) re-solved by IPOPT after the real-time SQP failed"
    if retries:
        message = (message + "; " if message else "") + f"{retries} failed solve(s) solved by a retry (cold start or SQP)"
    if backups:
        message = (message + "; " if message else "") + (
            f"{backups} step(s) applied the previous plan's tail held at rest (every solve failed; "
            f"that plan satisfies every constraint to a relative {BACKUP_RTOL:g})")
    centers = obstacle_centers(scn, 0, len(X))
    U = np.array(us).reshape(-1, 2)
    h = np.array([barrier_value(X[:, :2], centers[j], radii[j], barrier) for j in range(n_obs)]).T
    clearance = np.array([barrier_value(X[:, :2], centers[j], radii[j], "distance") for j in range(n_obs)]).T
    # exact minimum over each applied segment: min |d|^2 = (min |d|)^2, so the clearance follows
    between = np.array([np.sqrt(np.maximum(segment_min_h(X, U, centers[j], radii[j], scn.dt) + radii[j]**2, 0.0))
                        - radii[j] for j in range(n_obs)]).T.reshape(len(U), n_obs)
    info = {"centers": centers, "radii": radii, "clearance": clearance, "clearance_between": between,
            "time_s": round(len(times) * scn.dt, 10), "total_cost": total_cost, "gamma": gamma, "N": N,
            "barrier": barrier, "terminal": terminal, "between_samples": bs, "solve_ms": np.array(times),
            "solve_cpu_ms": np.array(cpu), "build_ms": build_ms, "iterations": np.array(iters)}
    return Trajectory(np.arange(len(X)) * scn.dt, X, U, U.copy(), h.reshape(len(X), n_obs), status,
                      tuple(solves), message, info)


# ----------------------------------------------------------------------------- comparing runs
def _verdict_of(scn: DiskScene, x: np.ndarray, centers: np.ndarray, radii: np.ndarray) -> tuple[float, str]:
    from ..metrics import disk_clearance, verdict

    m = min(float(disk_clearance(x[:, :2], centers[j], radii[j]).min()) for j in range(len(radii)))
    return m, verdict(m)


def _mirror(x: np.ndarray) -> np.ndarray:
    """Reflect states about the diagonal x = y (swap x<->y and vx<->vy)."""
    return x[:, [1, 0, 3, 2]]


def trajectory_difference(a: np.ndarray, b: np.ndarray, *, symmetric: bool = False) -> float:
    """Largest state difference between two runs (``inf`` if their lengths differ).

    With ``symmetric`` (case 1 is symmetric about x = y) the mirror image of ``b`` counts as
    the same trajectory: on that symmetric problem round-off decides which side is taken.
    """
    if a.shape != b.shape:
        return float("inf")
    d = float(np.abs(a - b).max())
    return min(d, float(np.abs(a - _mirror(b)).max())) if symmetric else d
