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

Sampled data (zero-order hold). The QP row holds at the sample ``t_k`` only. Between samples
``(v, omega)`` is held, so the point's velocity ``p' = R(omega s) u_p`` turns at the rate
``omega`` and ``p(t_k + s) = p_k + s u_p + e(s)`` with ``|e(s)| <= |omega| |u_p| s^2 / 2``. For
a disc barrier ``h = ||p - c||^2 - rho^2`` (convex), the straight part gives
``h >= (1 - alpha s) h_k`` when ``alpha dt <= 1`` (as for the single integrator), and the
curvature costs at most ``2 rho |e|``. By induction over the samples and inside every period,

    h(t) >= -rho omega_max V dt / alpha,  i.e.  ||p - c|| >= rho - delta_s,
    delta_s = omega_max V dt / alpha,     V = sqrt(max(v_max, -v_min)^2 + a^2 omega_max^2)

(:func:`sampling_penetration`). The point can thus enter an inflated disc by up to
``delta_s`` metres, and the body clearance is only ``>= margin - delta_s``. :func:`run`
therefore uses ``max(margin, delta_s)`` by default (``sampling="widen"``,
:func:`sampled_scene`): the margin then covers the sampling effect and the body never touches
an obstacle, at or between samples. ``sampling="none"`` keeps the given margin (with
``margin < delta_s`` a small overlap is then possible).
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

__all__ = ["obstacle_barriers", "go_to_goal_point", "cbf_controller",
           "nominal_controller", "run", "body_clearance", "point_goal_distance", "time_to_goal",
           "point_velocity", "summary", "sampling_penetration", "sampled_scene"]

SAMPLING_MODES = ("widen", "none")


def sampling_penetration(scene: WmrScene) -> float:
    """Bound ``delta_s = omega_max V dt / alpha`` (m) on how far the look-ahead point can enter
    an inflated disc between samples under a zero-order hold (module docstring), with
    ``V = sqrt(max(v_max, -v_min)^2 + a^2 omega_max^2)`` the largest admissible point speed.

    Valid when ``alpha dt <= 1``, every QP row holds at the samples and the start is safe. The
    barrier itself is then bounded below by ``-rho delta_s`` (m^2) for a disc of inflated radius
    ``rho``.
    """
    rob = scene.robot
    speed = math.hypot(max(rob.v_max, -rob.v_min), rob.lookahead * rob.omega_max)
    return rob.omega_max * speed * scene.dt / scene.alpha


def sampled_scene(scene: WmrScene) -> WmrScene:
    """``scene`` with margin ``max(margin, delta_s)`` (:func:`sampling_penetration`): under a
    zero-order hold the body then keeps ``>= max(margin, delta_s) - delta_s >= 0`` from every
    obstacle at every instant (it never touches one).

    Raises
    ------
    CbfkitError
        If ``alpha dt > 1``, where the sampled CBF condition gives no bound.
    """
    if scene.alpha * scene.dt > 1.0:
        raise CbfkitError(f"alpha * dt must be <= 1 for the sampled-data margin, got alpha = {scene.alpha} 1/s, "
                          f"dt = {scene.dt} s (alpha * dt = {scene.alpha * scene.dt:.3g}); lower dt or alpha")
    return replace(scene, margin=max(scene.margin, sampling_penetration(scene)))


def obstacle_barriers(scene: WmrScene) -> list[QuadraticBarrier]:
    """Disc barriers on the look-ahead point, inflated by ``r + a + margin`` (m)."""
    return [disk((cx, cy), rad).inflate(scene.inflation) for (cx, cy, rad) in scene.obstacles]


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


def cbf_controller(scene: WmrScene, *, solver: str = "planar",
                   barriers: list[QuadraticBarrier] | None = None):
    """The CBF-QP controller ``(t, x) -> ControlStep`` of the module docstring.

    ``ControlStep.u`` and ``.u_ref`` are ``(v, omega)``; ``u_ref = T^{-1} u_p_ref`` is the
    unfiltered nominal (it may exceed the bounds). ``solver="planar"`` (default) solves the QP
    exactly in the plane (:func:`_planar_controller`: DAQP, then the planar enumeration, then
    OSQP); ``solver="osqp"`` with the sparse warm-started OSQP of
    :class:`cbfkit.multi_agent.CentralizedCbfQp` (N = 1, the same rows); any other string is a
    cvxpy solver name for :func:`cbfkit.qp.cbf_qp`.
    """
    rob = scene.robot
    bars = obstacle_barriers(scene) if barriers is None else list(barriers)
    law = go_to_goal_point(scene.goal, scene.k_goal, scene.v_nominal)
    if solver == "planar":
        return _planar_controller(scene, bars)
    if solver != "osqp":
        solver = _check_solver(solver)
    if solver == "osqp":
        from .multi_agent import CentralizedCbfQp
        qp = CentralizedCbfQp(1, bars, rob, scene.alpha, scene.alpha, 0.0)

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
        h = np.array([b.value(p) for b in bars])
        if bars:
            A_o, b_o = cbf_rows(np.zeros(len(bars)), np.array([b.grad(p) for b in bars]), scene.alpha * h)
        else:
            A_o, b_o = np.zeros((0, 2)), np.zeros(0)
        A_u, b_u = input_bound_rows(float(x[2]), rob)
        res = cbf_qp(up_ref, np.vstack([A_o, A_u]), np.concatenate([b_o, b_u]),
                     method="cvxpy", solver=solver)
        if not res.ok:
            return ControlStep(None, uref_vw, h, res.status)
        return ControlStep(unicycle_input_from_point_velocity(x, res.u, rob.lookahead), uref_vw, h,
                           res.status)
    return ctrl


def _planar_controller(scene: WmrScene, barriers: list[QuadraticBarrier]):
    """The CBF-QP of :func:`cbf_controller` solved exactly in the plane (``solver="planar"``).

    The same rows (obstacle rows, then :func:`cbfkit.dynamics.input_bound_rows`), built in place from stacked
    barrier data; DAQP solves the QP (it returns ``u_p_ref`` itself when that satisfies every
    row; :func:`cbfkit.qp.daqp_solve`) and its point is accepted only by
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
    alpha = scene.alpha
    A = np.empty((M + 4, 2)); b = np.empty(M + 4)
    b[M:] = input_bound_rows(0.0, rob)[1]                 # the bounds do not depend on theta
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
        d = p - C
        Ed = np.einsum("jab,jb->ja", E, d)
        h = np.einsum("ja,ja->j", d, Ed) - rho2
        np.multiply(Ed, 2.0, out=A[:M]); np.multiply(h, -alpha, out=b[:M])   # grad h . u_p >= -alpha h
        A[M:] = input_bound_rows(th, rob)[0]                  # T(theta)^-1 rows (eq. 16, corrected)
        st, up, _, _ = daqp_solve(H, -up_ref, A, upper, b, u_ref=up_ref, rtol=EXACT_RTOL)
        if st != OPTIMAL:
            up = cbf_qp(up_ref, A, b, method="enumerate").u
        if up is None:
            if not fallback:
                fallback.append(cbf_controller(scene, solver="osqp", barriers=barriers))
            return fallback[0](t, x)
        return ControlStep(unicycle_input_from_point_velocity(x, up, a),
                           unicycle_input_from_point_velocity(x, up_ref, a), h, OPTIMAL)
    return ctrl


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
        solver: str = "planar", t_final: float | None = None, sampling: str = "widen",
        goal_outside: bool = True) -> Trajectory:
    """Simulate the unicycle (RK4 specialised to the unicycle, :func:`cbfkit.sim.rk4_unicycle`;
    zero-order hold every ``scene.dt``) on ``scene``.

    Parameters
    ----------
    sampling : ``"widen"`` (default) inflates the obstacles by ``r + a + max(margin, delta_s)``
        (:func:`sampled_scene`) so the body never touches an obstacle, between samples too
        (needs ``alpha dt <= 1``); ``"none"`` uses ``r + a + margin`` (the point may enter
        that disc by up to ``delta_s``; body clearance ``>= margin - delta_s``)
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
    point barriers ``(T+1, M)`` (of the widened discs with ``sampling="widen"``).
    """
    if sampling not in SAMPLING_MODES:
        raise CbfkitError(f"sampling must be one of {SAMPLING_MODES}, got {sampling!r}")
    if sampling == "widen" and filtered:
        scene = sampled_scene(scene)
    x0 = as_array("start", scene.start if start is None else start, (3,))
    bars = obstacle_barriers(scene)
    check_start_safe(bars, lookahead_point(x0, scene.robot.lookahead), name="look-ahead point at start")
    if filtered and goal_outside:   # the filter would stop the point short of the goal for ever
        check_start_safe(bars, as_array("goal", scene.goal, (2,)), name="goal of the look-ahead point",
                         role="goal")
    t_final = scene.t_final if t_final is None else t_final
    ctrl = cbf_controller(scene, solver=solver, barriers=bars) if filtered else nominal_controller(scene)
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

