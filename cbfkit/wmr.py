"""A wheeled mobile robot (unicycle, paper A eq. 1) steered through its look-ahead point.

The point ``p = (X + a cos theta, Y + a sin theta)`` (eq. 17, corrected) moves as
``p' = T(theta) (v, omega)`` (eq. 18) with ``det T = a > 0``, so it behaves like a single
integrator ``p' = u_p`` (eq. 2) and every barrier ``h(p)`` has relative degree one.

Per control period the CBF-QP is posed in the point velocity ``u_p``::

    min ||u_p - u_p_ref||^2
    s.t. grad h_j(p) . u_p >= -alpha h_j(p)                  (one row per obstacle)
         v_min <= e(theta) . u_p <= v_max                    (v     = first row of T^-1 u_p)
         -omega_max <= n(theta) . u_p / a <= omega_max       (omega = second row of T^-1 u_p)

with ``e = (cos, sin)``, ``n = (-sin, cos)``; the input bounds are linear in ``u_p`` and are
enforced inside the QP, never by clipping afterwards. Then ``(v, omega) = T^-1 u_p``
(eq. 16, corrected). Since ``(v, omega) = 0`` is admissible and satisfies every CBF row
while all ``h_j >= 0``, the QP is feasible on the safe set; a failure is still reported
with its status.

Body clearance: the body is a disc of radius ``r`` centred at ``(X, Y)`` and
``||(X, Y) - c|| >= ||p - c|| - a``, so keeping the *point* outside the disc of radius
``rho + r + a + margin`` keeps the *body* at least ``margin`` clear of the obstacle.

Sampled data (zero-order hold), chapter 7's theorem. Between samples ``(v, omega)`` is held,
so the point's velocity ``p' = R(omega s) u_p`` turns at the rate ``omega`` and
``p(t_k + s) = p_k + s u_p + e(s)`` with ``|e(s)| <= |omega| |u_p| s^2 / 2 <= |omega| V s^2 / 2``,
``V = sqrt(max(v_max, -v_min)^2 + a^2 omega_max^2)`` the largest admissible point speed. With the
default ``sampling="hold"`` every obstacle row carries the curvature term of that offset::

    grad h . u_p - |grad h| (V dt / 2) |omega| >= -alpha_s max(h, 0),   alpha_s = min(alpha, 1/dt)

and ``|omega| = sigma n(theta) . u_p / a`` is linear because the turn direction ``sigma`` (the sign
of the reference's turn rate, ``+1`` at 0) is fixed for the period by the input row
``sigma omega >= 0`` (:func:`sampled_rows`). ``u_p = 0`` satisfies every row, so the QP is feasible
at every state. For a convex barrier with the distance-like ``g = h / (sqrt(h + rho^2) + rho)``
(``g = ||p - c|| - rho`` for a disc) the row gives, by convexity of ``g`` and concavity in ``s`` of
the lower bound ``g_k + s grad g . u_p - |grad g| |omega| V s^2 / 2``,
``g(p(t_k + s)) >= (1 - alpha_s s) g_k >= 0`` for ``g_k >= 0`` and ``g(t) >= g_k`` for ``g_k < 0``,
at every ``s in [0, dt]``: from a safe start the look-ahead point never enters an inflated disc,
at the samples or between them, so the body keeps ``margin >= 0`` from every obstacle at every
instant (the exact arcs of the held input). ``alpha dt > 1`` is clipped to ``alpha_s = 1/dt``
(:func:`sampled_alpha`); the clip is the only change to the user's gains.
``sampling="none"`` runs the continuous-time rows of the paper (no guarantee between samples).
"""
from __future__ import annotations

import math
from dataclasses import replace
from typing import Callable

import numpy as np

from .barriers import QuadraticBarrier, check_start_safe, disk
from .dynamics import (input_bound_rows, lookahead_point, point_velocity_from_unicycle_input, unicycle,
                       unicycle_input_from_point_velocity)
from .errors import CbfkitError, as_array, check_positive
from .metrics import disk_clearance
from .qp import _check_solver, cbf_qp, cbf_rows
from .scenes import WmrScene
from .sim import ControlStep, Trajectory, rk4_unicycle, simulate
from ._util import pickled_as_call   # the controllers below pickle as their factory call (process pools, Dask)

__all__ = ["obstacle_barriers", "go_to_goal_point", "cbf_controller",
           "nominal_controller", "run", "body_clearance", "point_goal_distance", "time_to_goal",
           "point_velocity", "summary", "sampled_scene", "sampled_alpha", "curvature_gain",
           "point_speed_bound", "curvature_coefficient", "sampled_rows", "sampling_terms", "SAMPLING_MODES",
           "turn_direction", "arc_min_distance"]

SAMPLING_MODES = ("hold", "none")


def point_speed_bound(robot) -> float:
    """``V = sqrt(max(v_max, -v_min)^2 + a^2 omega_max^2)`` (m/s): the largest point speed
    ``||u_p|| = ||(v, a omega)||`` of an admissible input, whatever the heading."""
    return math.hypot(max(robot.v_max, -robot.v_min), robot.lookahead * robot.omega_max)


def sampled_alpha(alpha: float, dt: float) -> float:
    """``alpha_s = min(alpha, 1/dt)`` (1/s): the gain the sampled-data rows use (the theorem of
    the module docstring needs ``alpha_s dt <= 1``; a larger ``alpha`` is clipped, never refused)."""
    return min(float(alpha), 1.0 / float(dt))


def curvature_gain(robot, dt: float) -> float:
    """``kappa_max = dt (v_bar + a omega_max + omega_max dt V / 3) / (2 a)``: the largest factor
    ``|grad h| kappa`` by which the curvature term of :func:`sampled_rows` can lengthen a row
    (``v_bar = max(v_max, -v_min)``, ``V`` :func:`point_speed_bound`); the row-pruning radii of
    :class:`cbfkit.multi_agent.CentralizedCbfQp` use it."""
    vb = max(robot.v_max, -robot.v_min)
    om, a = robot.omega_max, robot.lookahead
    return float(dt) * (vb + a * om + om * float(dt) * point_speed_bound(robot) / 3.0) / (2.0 * a)


def curvature_coefficient(grad: np.ndarray, theta, robot, dt: float) -> np.ndarray:
    """``beta = v_bar |grad . n(theta)| / 2 + a omega_max max(grad . e(theta), 0) / 2
    + omega_max dt V |grad| / 6`` (units of ``grad`` times m/s), ``(K,)``: over one period of the
    held input the point's displacement ``p(t_k + s) - p_k`` differs from ``s u_p`` by ``e(s)``
    with ``grad . e(s) >= -beta |omega| s^2`` (chapter 7, lemma on the arc), for every admissible
    ``(v, omega)``."""
    g = np.asarray(grad, float)
    c, s_ = np.cos(theta), np.sin(theta)
    gn = -g[:, 0] * s_ + g[:, 1] * c
    ge = g[:, 0] * c + g[:, 1] * s_
    vb = max(robot.v_max, -robot.v_min)
    om, a = robot.omega_max, robot.lookahead
    return (vb * np.abs(gn) + a * om * np.maximum(ge, 0.0)) / 2.0 \
        + om * float(dt) * point_speed_bound(robot) * np.sqrt(np.einsum("ij,ij->i", g, g)) / 6.0


def sampled_rows(grad: np.ndarray, h: np.ndarray, theta, sigma, robot, dt: float, alpha: float):
    """The sampled-data CBF rows ``A u_p >= b`` of the module docstring, vectorised.

    Parameters
    ----------
    grad : ``(K, 2)`` barrier gradients at the points; h : ``(K,)`` barrier values
    theta : ``(K,)`` (or scalar) heading of the robot each row belongs to (rad)
    sigma : ``(K,)`` (or scalar) its turn direction ``+-1`` for the period
    robot : :class:`cbfkit.scenes.RobotParams`; dt : s; alpha : :func:`sampled_alpha` (1/s)

    Returns ``A = grad - (dt beta / a) sigma n(theta)`` ``(K, 2)`` (``beta``
    :func:`curvature_coefficient`; ``sigma n . u_p / a = |omega|`` under the turn-direction
    row) and ``b = -alpha max(h, 0)`` ``(K,)``.
    """
    g = np.asarray(grad, float)
    w = float(dt) * curvature_coefficient(g, theta, robot, dt) * sigma / robot.lookahead
    A = np.column_stack([g[:, 0] + w * np.sin(theta), g[:, 1] - w * np.cos(theta)])
    return A, -alpha * np.maximum(h, 0.0)


def sampling_terms(scene: WmrScene, sampling: str = "hold") -> tuple[float, float]:
    """``(alpha_used, kappa)`` of the filter: ``(sampled_alpha, curvature_gain)`` with
    ``sampling="hold"``, ``(alpha, 0)`` with ``"none"``."""
    if sampling not in SAMPLING_MODES:
        raise CbfkitError(f"sampling must be one of {SAMPLING_MODES}, got {sampling!r}")
    if sampling == "none":
        return float(scene.alpha), 0.0
    return sampled_alpha(scene.alpha, scene.dt), curvature_gain(scene.robot, scene.dt)


def sampled_scene(scene: WmrScene) -> WmrScene:
    """``scene`` with the gain the sampled-data filter uses, ``alpha = min(alpha, 1/dt)``
    (:func:`sampled_alpha`); the margin is unchanged (the curvature term of the rows, not a
    wider disc, keeps the body clear between samples)."""
    return replace(scene, alpha=sampled_alpha(scene.alpha, scene.dt))


def obstacle_barriers(scene: WmrScene) -> list[QuadraticBarrier]:
    """Disc barriers on the look-ahead point, inflated by ``r + a + margin`` (m)."""
    return [disk((cx, cy), rad).inflate(scene.inflation) for (cx, cy, rad) in scene.obstacles]


@pickled_as_call
def go_to_goal_point(goal, k: float, v_sat: float) -> Callable[[np.ndarray], np.ndarray]:
    """Nominal point law ``u_p = k (goal - p)`` saturated at ``||u_p|| <= v_sat`` (m/s).

    This is eq. 16 corrected for regulation: the paper's ``k(x^1 - X - a cos + x'^1)`` puts
    the reference velocity inside the gain; the correct law is ``u_p = x*' + k (x* - p)``
    with ``x*' = 0`` for a fixed goal.
    """
    goal = as_array("goal", goal, (2,))

    def law(p: np.ndarray) -> np.ndarray:
        u = k * (goal - p)
        nrm = float(np.linalg.norm(u))
        return u if nrm <= v_sat else u * (v_sat / nrm)
    return law


def turn_direction(theta, up_ref, grad=None, h=None, alpha: float = 0.0) -> np.ndarray | float:
    """The turn direction ``sigma = +-1`` the sampled-data rows fix for one period: the sign of
    ``n(theta) . u_c`` (``+1`` at 0), ``u_c = u_p_ref + sum_j max(0, -alpha h_j - grad_j . u_p_ref)
    grad_j / |grad_j|^2`` the reference pushed out of every continuous-time row it violates
    (``u_c = u_p_ref`` without rows): the robot turns the way the filter would deflect it.

    theta : ``(N,)`` or scalar; up_ref : ``(N, 2)`` or ``(2,)``; grad : ``(N, K, 2)`` or ``(K, 2)``
    rows of each robot (zero rows are ignored); h : ``(N, K)`` or ``(K,)``."""
    u = np.asarray(up_ref, float)
    if grad is not None and np.size(grad):
        g = np.asarray(grad, float)
        gg = np.einsum("...j,...j->...", g, g)
        viol = np.maximum(-alpha * np.maximum(np.asarray(h, float), 0.0) - np.einsum("...kj,...j->...k", g, u), 0.0)
        u = u + np.einsum("...k,...kj->...j", np.where(gg > 0, viol / np.where(gg > 0, gg, 1.0), 0.0), g)
    w = np.cos(theta) * u[..., 1] - np.sin(theta) * u[..., 0]
    return np.where(w >= 0.0, 1.0, -1.0)


def _cost(u, u_ref) -> float:
    """``||u - u_ref||^2``, the QP's objective."""
    return float((u[0] - u_ref[0]) ** 2 + (u[1] - u_ref[1]) ** 2)


def _input_rows(theta: float, rob, sigma: float, sampled: bool):
    """:func:`cbfkit.dynamics.input_bound_rows` with, when ``sampled``, the turn-direction row
    ``sigma omega >= 0`` (one of the two omega bounds becomes 0)."""
    A, b = input_bound_rows(theta, rob)
    if sampled:
        b = b.copy(); b[2 if sigma > 0 else 3] = 0.0
    return A, b


@pickled_as_call
def cbf_controller(scene: WmrScene, *, solver: str = "planar",
                   barriers: list[QuadraticBarrier] | None = None, sampling: str = "hold"):
    """The CBF-QP controller ``(t, x) -> ControlStep`` of the module docstring.

    ``ControlStep.u`` and ``.u_ref`` are ``(v, omega)``; ``u_ref = T^{-1} u_p_ref`` is the
    unfiltered nominal (it may exceed the bounds). ``solver="planar"`` (default) solves the QP
    exactly in the plane (:func:`_planar_controller`: DAQP, then the planar enumeration, then
    OSQP); ``solver="osqp"`` with the sparse warm-started OSQP of
    :class:`cbfkit.multi_agent.CentralizedCbfQp` (N = 1, the same rows); any other string is a
    cvxpy solver name for :func:`cbfkit.qp.cbf_qp`. ``sampling`` as in :func:`run`: ``"hold"``
    (default) the sampled-data rows of the module docstring, ``"none"`` the continuous-time rows.
    """
    rob = scene.robot
    bars = obstacle_barriers(scene) if barriers is None else list(barriers)
    law = go_to_goal_point(scene.goal, scene.k_goal, scene.v_nominal)
    alpha, kappa = sampling_terms(scene, sampling)
    sampled = sampling == "hold"
    if solver == "planar":
        return _planar_controller(scene, bars, sampling)
    if solver != "osqp":
        solver = _check_solver(solver)
    if solver == "osqp":
        from .multi_agent import CentralizedCbfQp
        qp = CentralizedCbfQp(1, bars, rob, scene.alpha, scene.alpha, 0.0,
                              sample_time=scene.dt if sampled else None)

        def ctrl_osqp(t: float, x: np.ndarray) -> ControlStep:
            p = lookahead_point(x, rob.lookahead)
            up_ref = law(p)
            uref_vw = unicycle_input_from_point_velocity(x, up_ref, rob.lookahead)
            st = qp.solve(x[None, :], up_ref[None, :])
            return ControlStep(None if st.vw is None else st.vw[0], uref_vw, st.h, st.status)
        return ctrl_osqp

    def ctrl(t: float, x: np.ndarray) -> ControlStep:
        p = lookahead_point(x, rob.lookahead)
        up_ref = law(p)
        uref_vw = unicycle_input_from_point_velocity(x, up_ref, rob.lookahead)
        th = float(x[2])
        h = np.array([b.value(p) for b in bars])
        G = np.array([b.grad(p) for b in bars]).reshape(len(bars), 2)
        sigma0 = float(turn_direction(th, up_ref, G, h, alpha))
        best = None
        for sigma in ((sigma0, -sigma0) if sampled else (sigma0,)):   # both turn directions: exact
            if bars:
                A_o, b_o = (sampled_rows(G, h, th, sigma, rob, scene.dt, alpha) if sampled
                            else cbf_rows(np.zeros(len(bars)), G, alpha * h))
            else:
                A_o, b_o = np.zeros((0, 2)), np.zeros(0)
            A_u, b_u = _input_rows(th, rob, sigma, sampled)
            res = cbf_qp(up_ref, np.vstack([A_o, A_u]), np.concatenate([b_o, b_u]),
                         method="cvxpy", solver=solver)
            if best is None or (res.ok and (not best.ok or _cost(res.u, up_ref) < _cost(best.u, up_ref))):
                best = res
            if res.ok and (_cost(res.u, up_ref) == 0.0   # (interior-point answers: a tolerance)
                           or sigma * (math.cos(th) * res.u[1] - math.sin(th) * res.u[0])
                           > 1e-6 * rob.lookahead * rob.omega_max):
                break   # strictly inside the half sigma omega > 0: optimal for the QP with |omega|
        res = best
        if not res.ok:
            return ControlStep(None, uref_vw, h, res.status)
        return ControlStep(unicycle_input_from_point_velocity(x, res.u, rob.lookahead), uref_vw, h,
                           res.status)
    return ctrl


def _planar_controller(scene: WmrScene, barriers: list[QuadraticBarrier], sampling: str = "hold"):
    """The CBF-QP of :func:`cbf_controller` solved exactly in the plane (``solver="planar"``).

    The same rows (obstacle rows, :func:`sampled_rows` with ``sampling="hold"``, then
    :func:`cbfkit.dynamics.input_bound_rows` with the turn-direction row), built in place from
    stacked barrier data; DAQP solves the QP (it returns ``u_p_ref`` itself when that satisfies
    every row; :func:`cbfkit.qp.daqp_solve`) and its point is accepted only by
    :func:`cbfkit.qp.satisfies_rows` at :data:`cbfkit.qp.EXACT_RTOL` (skipped when every row
    holds with nonnegative slack, where it is True); otherwise :func:`cbfkit.qp.cbf_qp` with
    ``method="enumerate"`` (exact enumeration, each candidate checked row by row relative to
    that row). If no candidate passes, the step goes to the OSQP filter of
    ``solver="osqp"`` with its retries (warm OSQP, cold OSQP, cvxpy), which decides the status.
    """
    from .qp import EXACT_RTOL, OPTIMAL, daqp_solve

    rob = scene.robot
    a = check_positive("a (look-ahead distance)", rob.lookahead)
    gx, gy = (float(v) for v in as_array("goal", scene.goal, (2,)))
    k_goal, v_sat = float(scene.k_goal), float(scene.v_nominal)
    M = len(barriers)
    C = np.array([b.c for b in barriers]).reshape(M, 2)
    E = np.array([b.Em for b in barriers]).reshape(M, 2, 2)
    rho2 = np.array([b.rho ** 2 for b in barriers])
    alpha, kappa = sampling_terms(scene, sampling)
    sampled = sampling == "hold"
    A = np.empty((M + 4, 2)); b = np.empty(M + 4)
    b_in = input_bound_rows(0.0, rob)[1]                  # the bounds do not depend on theta
    b[M:] = b_in
    H = np.eye(2); upper = np.full(M + 4, 1e30)
    fallback: list = []

    def ctrl(t: float, x: np.ndarray) -> ControlStep:
        th = float(x[2])
        c, s = math.cos(th), math.sin(th)
        p = np.array([float(x[0]) + a * c, float(x[1]) + a * s])
        ux, uy = k_goal * (gx - p[0]), k_goal * (gy - p[1])   # go_to_goal_point on floats
        nrm = math.hypot(ux, uy)
        if nrm > v_sat:
            ux, uy = ux * (v_sat / nrm), uy * (v_sat / nrm)
        up_ref = np.array([ux, uy])

        def solve_rows():
            st, up, _, _ = daqp_solve(H, -up_ref, A, upper, b, u_ref=up_ref, rtol=EXACT_RTOL)
            return up if st == OPTIMAL else cbf_qp(up_ref, A, b, method="enumerate").u
        d = p - C
        Ed = np.einsum("jab,jb->ja", E, d)
        h = np.einsum("ja,ja->j", d, Ed) - rho2
        A[M:] = input_bound_rows(th, rob)[0]                  # T(theta)^-1 rows (eq. 16, corrected)
        if not sampled:
            np.multiply(Ed, 2.0, out=A[:M]); np.multiply(h, -alpha, out=b[:M])   # grad h . u_p >= -alpha h
            up = solve_rows()
        else:   # the exact QP with |omega|: the better of the two turn directions (module docstring)
            sigma0 = float(turn_direction(th, up_ref, 2.0 * Ed, h, alpha))
            up = None
            for sigma in (sigma0, -sigma0):
                A[:M], b[:M] = sampled_rows(2.0 * Ed, h, th, sigma, rob, scene.dt, alpha)
                b[M + 2], b[M + 3] = (0.0, b_in[3]) if sigma > 0 else (b_in[2], 0.0)
                cand = solve_rows()
                if cand is not None and (up is None or _cost(cand, up_ref) < _cost(up, up_ref)):
                    up = cand
                if up is not None and (_cost(up, up_ref) == 0.0 or sigma * (c * up[1] - s * up[0]) > 1e-12):
                    break   # strictly inside the half sigma omega > 0: optimal for the QP with |omega|
        if up is None:
            if not fallback:
                fallback.append(cbf_controller(scene, solver="osqp", barriers=barriers, sampling=sampling))
            return fallback[0](t, x)
        return ControlStep(unicycle_input_from_point_velocity(x, up, a),
                           unicycle_input_from_point_velocity(x, up_ref, a), h, OPTIMAL)
    return ctrl


@pickled_as_call
def nominal_controller(scene: WmrScene):
    """The unfiltered go-to-goal law through the point, ``(v, omega) = T^{-1} u_p_ref``
    (no obstacle rows, no bounds): the reference the CBF-QP corrects."""
    rob = scene.robot
    bars = obstacle_barriers(scene)
    law = go_to_goal_point(scene.goal, scene.k_goal, scene.v_nominal)

    def ctrl(t: float, x: np.ndarray) -> ControlStep:
        p = lookahead_point(x, rob.lookahead)
        u = unicycle_input_from_point_velocity(x, law(p), rob.lookahead)
        return ControlStep(u, u, np.array([b.value(p) for b in bars]))
    return ctrl


def run(scene: WmrScene, *, filtered: bool = True, start=None, on_failure: str = "raise",
        solver: str = "planar", t_final: float | None = None, sampling: str = "hold",
        goal_outside: bool = True) -> Trajectory:
    """Simulate the unicycle (RK4 specialised to the unicycle, :func:`cbfkit.sim.rk4_unicycle`;
    zero-order hold every ``scene.dt``) on ``scene``.

    Parameters
    ----------
    sampling : ``"hold"`` (default): the sampled-data rows of the module docstring (chapter 7's
        theorem: from a safe start the body keeps ``margin`` from every obstacle at every
        instant of the zero-order-hold loop, for any ``alpha`` and ``dt``; ``alpha`` is used as
        ``min(alpha, 1/dt)``); ``"none"``: the continuous-time rows of the paper (the point may
        enter the inflated disc between samples)
    filtered : False runs the nominal law alone (it may collide)
    start : optional ``(3,)`` initial state replacing ``scene.start`` (e.g. a perturbation)
    solver : ``"planar"`` (default: the exact planar QP of :func:`_planar_controller`, about 25x
        faster than OSQP per run), ``"osqp"`` (warm-started sparse OSQP) or a cvxpy solver name
        (e.g. ``"CLARABEL"``); see :func:`cbf_controller`
    t_final : optional horizon (s) replacing ``scene.t_final``
    on_failure : ``"raise"`` (SolverError naming time and status) or ``"stop"``

    goal_outside : the goal must lie outside every inflated obstacle (default), else
        :class:`CbfkitError`: the filter would stop the point on the boundary, short of the
        goal for ever. ``False`` allows such a goal on purpose (a safety test: the robot must
        stop safely at the boundary), as randomized campaigns do.

    The start's look-ahead point must lie outside every inflated obstacle (:class:`CbfkitError`
    otherwise).

    Returns
    -------
    Trajectory with ``x`` ``(T+1, 3)``, ``u`` = applied ``(v, omega)`` ``(T, 2)``, ``h`` the
    point barriers ``(T+1, M)``.
    """
    if sampling not in SAMPLING_MODES:
        raise CbfkitError(f"sampling must be one of {SAMPLING_MODES}, got {sampling!r}")
    x0 = as_array("start", scene.start if start is None else start, (3,))
    bars = obstacle_barriers(scene)
    check_start_safe(bars, lookahead_point(x0, scene.robot.lookahead), name="look-ahead point at start")
    if filtered and goal_outside:   # the filter would stop the point short of the goal for ever
        check_start_safe(bars, as_array("goal", scene.goal, (2,)), name="goal of the look-ahead point",
                         role="goal")
    t_final = scene.t_final if t_final is None else t_final
    ctrl = (cbf_controller(scene, solver=solver, barriers=bars, sampling=sampling) if filtered
            else nominal_controller(scene))
    a = scene.robot.lookahead
    return simulate(unicycle(), ctrl, x0, t_final, scene.dt, on_failure=on_failure, integrator=rk4_unicycle,
                    barrier_values=lambda x: np.array([b.value(lookahead_point(x, a)) for b in bars]))


def body_clearance(scene: WmrScene, res: Trajectory) -> np.ndarray:
    """Clearance (m) between the body disc and each obstacle disc, shape ``(T+1, M)``
    (``(T+1, 0)`` without obstacles)."""
    r = scene.robot.body_radius
    cols = [disk_clearance(res.x[:, :2], (cx, cy), rad + r) for (cx, cy, rad) in scene.obstacles]
    return np.column_stack(cols) if cols else np.zeros((len(res.x), 0))


def point_goal_distance(scene: WmrScene, res: Trajectory) -> np.ndarray:
    """``||p(t) - goal||`` (m), shape ``(T+1,)``."""
    return np.linalg.norm(lookahead_point(res.x, scene.robot.lookahead) - np.asarray(scene.goal), axis=1)


def time_to_goal(scene: WmrScene, res: Trajectory, tol: float | None = None) -> float:
    """First time (s) after which ``||p - goal|| <= tol`` holds to the end; ``nan`` if never."""
    tol = scene.goal_tol if tol is None else tol
    d = point_goal_distance(scene, res)
    outside = np.nonzero(d > tol)[0]
    if outside.size == 0:
        return float(res.t[0])
    k = outside[-1] + 1
    return float(res.t[k]) if k < len(res.t) else float("nan")


def point_velocity(scene: WmrScene, res: Trajectory) -> np.ndarray:
    """Applied point velocity ``u_p = T(theta) (v, omega)`` (m/s), shape ``(T, 2)``."""
    # the heading at each sample, held over the period
    return point_velocity_from_unicycle_input(res.x[: len(res.u)], res.u, scene.robot.lookahead)


def summary(scene: WmrScene, res: Trajectory) -> dict:
    """Scalar results of one run (SI units)."""
    rob = scene.robot
    clr = body_clearance(scene, res)
    viol_v = max(float(np.max(res.u[:, 0] - rob.v_max, initial=0.0)),
                 float(np.max(rob.v_min - res.u[:, 0], initial=0.0)))
    viol_w = float(np.max(np.abs(res.u[:, 1]) - rob.omega_max, initial=0.0))
    return {
        "scene": scene.name,
        "completed": bool(res.completed),
        "min_h": float(res.min_h),
        "min_body_clearance_m": float(clr.min()) if clr.size else float("inf"),
        "final_goal_distance_m": float(point_goal_distance(scene, res)[-1]),
        "time_to_goal_s": time_to_goal(scene, res),
        "max_bound_violation": max(viol_v, viol_w),
        "path_length_m": float(np.sum(np.linalg.norm(np.diff(res.x[:, :2], axis=0), axis=1))),
    }



def arc_min_distance(x: np.ndarray, u: np.ndarray, dt, c, offset: float = 0.0) -> np.ndarray:
    """Minimum distance (m) from ``c`` to the point ``(X, Y) + offset e(theta)`` of a unicycle
    over each zero-order-hold period, exactly on the arcs of the held input (a lower bound).

    With ``(v, omega)`` held from the state ``x_k``, the body centre and every point rigidly
    attached to it rotate about the instantaneous centre ``(X, Y) + (v / omega) n(theta)`` by
    ``omega s``: the point stays on a circle, and the distance to ``c`` is minimal at the foot of
    ``c`` on that circle when its angle lies in the swept arc, else at an end. For
    ``|omega dt| < 1e-6`` the tangent segment ``q_k + s q'(t_k)`` is used instead and the arc's
    largest deviation from it, ``|omega| |q'| dt^2 / 2``, is subtracted (a certified bound, no
    sub-sampling).

    Parameters
    ----------
    x : ``(T, 3)`` states at the samples; u : ``(T, 2)`` held inputs ``(v, omega)``
    dt : s, scalar or ``(T,)``; c : ``(2,)`` point (m); offset : m (0: body centre, ``a``: the
        look-ahead point)

    Returns ``(T,)`` (m).
    """
    x, u = np.asarray(x, float), np.asarray(u, float)
    c = np.asarray(c, float)
    th, v, w = x[:, 2], u[:, 0], u[:, 1]
    dt = np.broadcast_to(np.asarray(dt, float), th.shape)
    e = np.column_stack([np.cos(th), np.sin(th)])
    n = np.column_stack([-e[:, 1], e[:, 0]])
    q0 = x[:, :2] + offset * e
    sweep = w * dt
    out = np.empty(len(th))
    small = np.abs(sweep) < 1e-6
    if np.any(small):                       # chord + certified deviation of the arc from it
        i = np.flatnonzero(small)
        vel = v[i, None] * e[i] + offset * w[i, None] * n[i]
        spd = np.hypot(vel[:, 0], vel[:, 1])       # the tangent q0 + s q'(0), |q(s) - it| <= |w| spd s^2 / 2
        a0, b0 = q0[i] - c, vel * dt[i, None]
        bb = np.einsum("ij,ij->i", b0, b0)
        s = np.clip(-np.einsum("ij,ij->i", a0, b0) / np.where(bb > 0, bb, 1.0), 0.0, 1.0)
        out[i] = np.hypot(*(a0 + s[:, None] * b0).T) - np.abs(w[i]) * spd * dt[i] ** 2 / 2
    j = np.flatnonzero(~small)
    if len(j):
        icr = x[j, :2] + (v[j] / w[j])[:, None] * n[j]
        r0 = q0[j] - icr
        rad = np.hypot(r0[:, 0], r0[:, 1])
        phi0 = np.arctan2(r0[:, 1], r0[:, 0])
        dc = c - icr
        dist_c = np.hypot(dc[:, 0], dc[:, 1])
        psi = np.arctan2(dc[:, 1], dc[:, 0])
        sw = sweep[j]
        # is psi within the arc phi0 .. phi0 + sw (either direction)?
        rel = np.mod((psi - phi0) * np.sign(sw), 2 * np.pi)
        inside = rel <= np.abs(sw)
        q1 = icr + rad[:, None] * np.column_stack([np.cos(phi0 + sw), np.sin(phi0 + sw)])
        ends = np.minimum(np.hypot(*(q0[j] - c).T), np.hypot(*(q1 - c).T))
        out[j] = np.where(inside, np.abs(dist_c - rad), ends)
    return out
