"""CBF-QP with a relative-degree-two (higher-order / exponential) CBF on the double integrator.

The CBF-QP that paper B names as future work, on its scenarios. The plant is the continuous
2-D double integrator ``p'' = u`` (state ``x = (p, v)``), the controller is sampled every
``dt = 0.1`` s with zero-order hold (:func:`cbfkit.sim.simulate`, RK4).

For a disc obstacle with centre ``c(t)`` (velocity ``c'``, piecewise constant) and radius sum
``rs`` (robot + obstacle), with ``d = p - c`` and ``w = v - c'``::

    h      = ||d||^2 - rs^2                       (m^2)
    h'     = 2 d.w                                (does not depend on u: relative degree 2)
    h''    = 2 ||w||^2 + 2 d.u                    (c'' = 0 between reversals)
    psi_1  = h' + a1 h                             (HOCBF, Xiao & Belta 2019; exponential CBF,
    psi_1' + a2 psi_1 >= 0                          Nguyen & Sreenath 2016, with poles -a1, -a2)

so the QP row is ``2 d.u >= -(2||w||^2 + (a1 + a2) h' + a1 a2 h)``. If ``h(x_0) > 0`` and
``psi_1(x_0) >= 0`` then (in continuous time, with the row satisfied at every instant) both stay
non-negative. The nominal input is LQR on the continuous model, ``u_nom = -K (x - x_g)`` with
``K`` from ``control.lqr(A_c, B_c, Q, R)`` and paper B's ``Q = diag(10,10,2,2)``, ``R = I``;
``|u_i| <= 2`` makes the QP go through cvxpy (:func:`cbfkit.qp.cbf_qp`), and an infeasible QP
(bounds and CBF rows incompatible) is reported with status ``"infeasible"``.

Time convention, shared with :mod:`cbfkit.papers.lian2024.published_mpc` and :mod:`cbfkit.mpc.dcbf`: at time ``t`` the
moving centre is ``m(t/dt)`` (paper B's ``m(i)`` with a real argument, so at the samples
``t_j = j dt`` it is exactly the centre paired with ``x_j``). Its velocity ``c'`` is the one-sided (forward) slope,
+-1 m/s; at the reversals ``c'' `` is an impulse the HOCBF does not model.
"""
from __future__ import annotations

import numpy as np

from .dynamics import double_integrator, double_integrator_matrices
from .errors import CbfkitError, check_positive
from .qp import cbf_qp
from .scenes import DiskScene
from .sim import ControlStep, Trajectory, simulate
from .status import COMPLETED, MAX_STEPS
from ._optional import require


def lqr_gain(scn: DiskScene) -> np.ndarray:
    """``K (2, 4)`` of continuous LQR (``control.lqr``) with paper B's ``Q`` and ``R``."""
    control = require("control", "control", "cbfkit.hocbf.lqr_gain")

    A, B = double_integrator_matrices()
    K, _, _ = control.lqr(A, B, np.diag(scn.Q), np.diag(scn.R))
    return np.asarray(K)


def moving_center(scn: DiskScene, t: float) -> tuple[np.ndarray, np.ndarray]:
    """Centre ``(2,)`` (m) and forward velocity ``(2,)`` (m/s) of the moving disk at time ``t``."""
    mv = scn.moving
    s = t / scn.dt
    s_r = round(s)
    if abs(s - s_r) < 1e-9:          # on a sample: use the exact integer index
        s = s_r
    c = np.array(mv.center(s), dtype=float)
    half = mv.period_steps // 2
    q = s % mv.period_steps
    speed = (mv.x_hi - mv.x_lo) / (half * scn.dt)
    vx = speed if q < half else -speed
    return c, np.array([vx, 0.0])


def obstacles_at(scn: DiskScene, t: float):
    """List of ``(centre (2,), velocity (2,), radius sum)`` of every obstacle at time ``t``."""
    out = [(np.array([scn.static.cx, scn.static.cy]), np.zeros(2), scn.static.r + scn.robot_radius)]
    if scn.moving is not None:
        c, cd = moving_center(scn, t)
        out.append((c, cd, scn.moving.r + scn.robot_radius))
    return out


def hocbf_row(x, c, c_dot, rsum: float, a1: float, a2: float):
    """One HOCBF row ``a.u >= b`` for a disc obstacle (see the module docstring).

    Parameters
    ----------
    x : ``(4,)`` state (m, m/s); c, c_dot : ``(2,)`` obstacle centre (m) and velocity (m/s)
    rsum : radius sum (m); a1, a2 : class-K gains (1/s)

    Returns
    -------
    a ``(2,)``, b float, h (m^2), psi_1 (m^2/s)
    """
    d = np.asarray(x[:2], float) - c
    w = np.asarray(x[2:4], float) - c_dot
    h = float(d @ d - rsum**2)
    hd = float(2.0 * d @ w)
    psi1 = hd + a1 * h
    b = -(2.0 * float(w @ w) + (a1 + a2) * hd + a1 * a2 * h)
    return 2.0 * d, b, h, psi1


def run_hocbf_qp(scn: DiskScene, a1: float = 1.0, a2: float = 1.0, *, t_max: float = 60.0,
                 substeps: int = 4, solver: str | None = None) -> Trajectory:
    """Simulate LQR + HOCBF CBF-QP (``|u_i| <= u_max``) on a :class:`~cbfkit.scenes.DiskScene` (e.g. paper B's).

    The stop test is paper B's (``||x - x_g|| <= 0.1`` on the state a control step starts
    from, so one step is applied after the goal region is reached); ``time_s = steps * dt``.
    A start with ``h <= 0`` or ``psi_1 < 0`` raises :class:`CbfkitError`; an infeasible QP ends
    the run with ``status = "infeasible"`` (the trajectory up to there is kept).

    Returns
    -------
    Trajectory
        ``x (T+1, 4)``, ``u, u_ref (T, 2)``, ``h (T+1, n_obs)`` (m^2, recomputed at every
        sample, the final state included); ``status`` ``"completed"`` (goal reached),
        ``"max_steps"`` (``t_max`` used up) or the QP's ``"infeasible"`` / ``"solver_error"``.
        ``info``: ``centers (n_obs, T+1, 2)`` obstacle centres at the samples (static first),
        ``radii (n_obs,)`` radius sums (m), ``psi1 (T+1, n_obs)`` (m^2/s),
        ``clearance (T+1, n_obs)`` centre distance minus both radii (m), ``time_s``
        (``steps * dt``, s), ``a1``, ``a2`` (1/s).
    """
    a1 = check_positive("a1 (HOCBF gain)", a1)
    a2 = check_positive("a2 (HOCBF gain)", a2)
    t_max = check_positive("t_max", t_max)
    sys = double_integrator()
    K = lqr_gain(scn)
    goal = np.asarray(scn.goal, float)
    x0 = np.asarray(scn.start, float)
    for j, (c, cd, rs) in enumerate(obstacles_at(scn, 0.0)):
        _, _, h0, p0 = hocbf_row(x0, c, cd, rs, a1, a2)
        if h0 <= 0 or p0 < 0:
            raise CbfkitError(f"start must satisfy h > 0 and psi_1 >= 0 for obstacle {j}; "
                              f"got h = {h0:.4g}, psi_1 = {p0:.4g} (a1 = {a1})")

    def controller(t: float, x: np.ndarray) -> ControlStep:
        u_ref = -K @ (x - goal)
        rows = [hocbf_row(x, c, cd, rs, a1, a2) for c, cd, rs in obstacles_at(scn, t)]
        A = np.array([r[0] for r in rows]); b = np.array([r[1] for r in rows])
        res = cbf_qp(u_ref, A, b, -scn.u_max, scn.u_max, solver=solver)
        return ControlStep(res.u, u_ref, np.array([r[2] for r in rows]), res.status)

    reached = {"flag": False}

    def stop(t: float, x: np.ndarray) -> bool:   # paper B: test the state the step started from
        was = reached["flag"]
        reached["flag"] = bool(np.linalg.norm(x - goal) <= scn.goal_tol)
        return was

    # the state at t = 0 is tested too (it is not at the goal in either case)
    res = simulate(sys, controller, x0, t_max, scn.dt, substeps=substeps, on_failure="stop", stop=stop)
    T = len(res.x)
    ts = np.arange(T) * scn.dt
    obs = [obstacles_at(scn, t) for t in ts]
    centers = np.array([[o[j][0] for o in obs] for j in range(len(obs[0]))])
    radii = np.array([o[2] for o in obs[0]])
    hs = np.zeros((len(radii), T)); ps = np.zeros((len(radii), T))
    for k in range(T):
        for j, (c, cd, rs) in enumerate(obs[k]):
            _, _, hs[j, k], ps[j, k] = hocbf_row(res.x[k], c, cd, rs, a1, a2)
    steps = res.steps
    if not res.completed:
        status = res.status
        msg = f"CBF-QP {res.step_status[-1]} at t = {(steps - 1) * scn.dt:.1f} s"
    elif T >= 2 and np.linalg.norm(res.x[-2] - goal) <= scn.goal_tol:
        status, msg = COMPLETED, ""
    else:
        status, msg = MAX_STEPS, f"goal not reached within t_max = {t_max} s"
    clearance = np.array([np.linalg.norm(res.x[:, :2] - centers[j], axis=1) - radii[j]
                          for j in range(len(radii))])
    info = {"centers": centers, "radii": radii, "psi1": ps.T, "clearance": clearance.T,
            "time_s": round(steps * scn.dt, 10), "a1": a1, "a2": a2}
    return Trajectory(ts, res.x, res.u, res.u_ref, hs.T, status, res.step_status, msg, info)
