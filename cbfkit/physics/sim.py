"""The book's unicycle filter driving the MuJoCo robot: control at the filter's rate, physics at
MuJoCo's, and the measured gap between them.

Every ``terrain.control_dt`` the filter (:func:`cbfkit.wmr.cbf_controller`, the look-ahead point
CBF-QP of chapter 7) maps the measured pose ``(X, Y, theta)`` to ``(v, omega)``; the command
is applied ``terrain.delay`` periods later as wheel-speed set points of the velocity servos
(:func:`cbfkit.physics.model.wheel_speeds`); MuJoCo steps every ``PHYSICS_DT`` in between.

Two filters, the same rows with different inflations ``r + a + margin``:

``"kinematic"``
    chapter 7's continuous-time rows (``sampling="none"``) with the margin widened to
    ``max(margin, delta_s)``, ``delta_s = omega_max V dt / alpha`` (:func:`sampling_penetration`):
    safe for the kinematic unicycle under a zero-order hold when ``alpha dt <= 1``.
``"robust"``
    margin ``margin + dbar / alpha`` (:func:`robust_margin`), where ``dbar`` (m/s) bounds the
    look-ahead point's mean velocity error over every partial control period,
    ``||p(t_k + s) - p_k - s u_k|| <= s dbar`` (the deviation of the realised point from the
    straight line of the commanded point velocity ``u_k = T(theta_k) (v_k, omega_k)``,
    :func:`deviations`). Chapter 11 derives that the body then keeps ``margin`` clear of every
    obstacle; :data:`DISTURBANCE_BOUND` is the bound measured on the terrain variants.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, replace

import numpy as np

from .. import wmr
from ..dynamics import lookahead_point, point_velocity_from_unicycle_input
from ..errors import CbfkitError, check_positive
from ..scenes import WmrScene
from ..status import OPTIMAL
from .model import PHYSICS_DT, Terrain, build_model, load_mujoco, wheel_speeds

__all__ = ["FILTERS", "DISTURBANCE_BOUND", "BAND", "PhysicsRun", "robust_margin", "filter_scene", "run",
           "deviations", "realised_vw", "gap"]

FILTERS = ("kinematic", "robust")
#: m/s, bound on the look-ahead point's mean velocity error over a partial control period near an
#: obstacle, measured on the terrain variants: :func:`cbfkit.physics.campaign.calibrate` on the
#: 200 scenes of seeds 10**6 .. 10**6 + 199 with the kinematic filter gives at most 0.288 m/s
#: (99th percentile 0.265, median 0.041); the bound is 1.25 times that, rounded up
DISTURBANCE_BOUND = 0.36
#: m: the error bound is needed only for periods starting within BAND of an inflated disc (the
#: point moves at most ~ 1.1 m/s * 0.05 s = 0.055 m in a period; checked per run)
BAND = 0.1
_CONTACT_CHECK = 0.05    # m: MuJoCo's contacts are read when the planar clearance is below this


def robust_margin(scene: WmrScene, dbar: float = DISTURBANCE_BOUND) -> float:
    """``margin + dbar / alpha`` (m): the input-to-state-safe margin of chapter 11 for a point
    velocity error of mean at most ``dbar`` (m/s) over every partial control period."""
    check_positive("dbar (disturbance bound, m/s)", dbar, allow_zero=True)
    return scene.margin + dbar / scene.alpha


def sampling_penetration(scene: WmrScene) -> float:
    """Bound ``delta_s = omega_max V dt / alpha`` (m) on how far the look-ahead point can enter an
    inflated disc between samples under a zero-order hold with the continuous-time rows, with
    ``V`` the largest admissible point speed (:func:`cbfkit.wmr.point_speed_bound`)
    (valid for ``alpha dt <= 1``; chapter 11 uses it for its kinematic filter, chapter 7's
    held-arc rows need no widening)."""
    rob = scene.robot
    return rob.omega_max * wmr.point_speed_bound(rob) * scene.dt / scene.alpha


def filter_scene(scene: WmrScene, filter: str = "robust", dbar: float = DISTURBANCE_BOUND) -> WmrScene:
    """The scene whose inflation the filter uses: ``max(margin, delta_s)``
    (``"kinematic"``) or :func:`robust_margin` (``"robust"``)."""
    if filter not in FILTERS:
        raise CbfkitError(f"filter must be one of {FILTERS}, got {filter!r}")
    if scene.alpha * scene.dt > 1.0:
        raise CbfkitError(f"alpha * dt must be <= 1, got {scene.alpha * scene.dt:.3g}")
    if filter == "kinematic":
        return replace(scene, margin=max(scene.margin, sampling_penetration(scene)))
    return replace(scene, margin=robust_margin(scene, dbar))


@dataclass(frozen=True, eq=False)
class PhysicsRun:
    """One MuJoCo run (SI units); ``S`` physics steps, ``K`` control periods.

    Attributes
    ----------
    scene : the filter's scene (its margin is the filter's); terrain : :class:`Terrain`
    t : ``(S+1,)`` s; x : ``(S+1, 3)`` pose ``(X, Y, theta)`` at every physics step
    u : ``(K, 2)`` the filter's ``(v, omega)`` at each sample (``(0, 0)`` where it failed)
    u_applied : ``(K, 2)`` the command the servos received in each period (after the delay)
    clearance : ``(S+1,)`` m, smallest planar gap between the body disc and an obstacle
    contact_depth : ``(S+1,)`` m, deepest MuJoCo contact between a robot geom and an obstacle
        (0 without contact)
    failures : samples where the QP did not return an optimal point
    reached : time (s) the look-ahead point came within ``scene.goal_tol`` of the goal and
        stayed (nan if never)
    """

    scene: WmrScene
    terrain: Terrain
    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    u_applied: np.ndarray
    clearance: np.ndarray
    contact_depth: np.ndarray
    failures: int
    reached: float

    @property
    def contact(self) -> bool:
        """Did MuJoCo report a contact between the robot and an obstacle?"""
        return bool(np.any(self.contact_depth > 0))

    @property
    def substeps(self) -> int:
        return self.terrain.substeps


def _yaw(q: np.ndarray) -> np.ndarray:
    """Heading (rad) of quaternions ``(w, x, y, z)``, shape ``(..., 4) -> (...)``."""
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def run(scene: WmrScene, terrain: Terrain, *, filter: str = "robust", dbar: float = DISTURBANCE_BOUND,
        t_final: float | None = None, stop_at_goal: bool = True) -> PhysicsRun:
    """Run ``scene`` (``scene.dt`` must equal ``terrain.control_dt``) on the MuJoCo robot.

    The run ends at ``t_final`` (default ``scene.t_final``), or, with ``stop_at_goal``, once the
    point is within ``scene.goal_tol`` of the goal with the body slower than 2 cm/s.
    """
    mujoco = load_mujoco()
    if abs(scene.dt - terrain.control_dt) > 1e-12:
        raise CbfkitError(f"scene.dt ({scene.dt} s) must equal terrain.control_dt ({terrain.control_dt} s)")
    fs = filter_scene(scene, filter, dbar)
    bars = wmr.obstacle_barriers(fs)
    ctrl = wmr.cbf_controller(fs, barriers=bars, sampling="none")   # the rows of the proofs
    model, obs_ids, rob_ids = build_model(terrain, scene.obstacles, scene.start)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    n = terrain.substeps
    K = int(math.ceil((scene.t_final if t_final is None else t_final) / scene.dt - 1e-9))
    obs = np.array(scene.obstacles, float).reshape(-1, 3)
    reach = obs[:, 2] + scene.robot.body_radius
    is_obs = np.zeros(model.ngeom, bool); is_obs[obs_ids] = True
    is_rob = np.zeros(model.ngeom, bool); is_rob[rob_ids] = True
    a, goal = scene.robot.lookahead, np.asarray(scene.goal, float)
    Q = np.empty((K * n + 1, 7)); depth = np.zeros(K * n + 1)
    U = np.zeros((K, 2)); UA = np.zeros((K, 2))
    queue = deque([np.zeros(2)] * terrain.delay)
    failures, i, qpos = 0, 0, data.qpos
    Q[0] = qpos[:7]
    k_end = K
    for k in range(K):
        q = Q[i]
        x = np.array([q[0], q[1], float(_yaw(q[3:7]))])
        step = ctrl(k * scene.dt, x)
        if step.u is None or step.status != OPTIMAL or not np.all(np.isfinite(step.u)):
            failures += 1
            u = np.zeros(2)
        else:
            u = np.asarray(step.u, float)
        U[k] = u
        queue.append(u)
        UA[k] = ua = queue.popleft()
        data.ctrl[:] = wheel_speeds(float(ua[0]), float(ua[1]))
        for _ in range(n):
            mujoco.mj_step(model, data)
            i += 1
            Q[i] = qpos[:7]
            if obs.size and np.min(np.hypot(Q[i, 0] - obs[:, 0], Q[i, 1] - obs[:, 1]) - reach) < _CONTACT_CHECK:
                con = data.contact
                if data.ncon:
                    g1, g2 = con.geom1[:data.ncon], con.geom2[:data.ncon]
                    hit = (is_obs[g1] & is_rob[g2]) | (is_rob[g1] & is_obs[g2])
                    if np.any(hit):
                        depth[i] = max(0.0, float(-np.min(con.dist[:data.ncon][hit])))
                        depth[i] = depth[i] if depth[i] > 0 else 1e-12   # touching counts
        if not np.all(np.isfinite(Q[i])):
            k_end = k + 1
            break
        if stop_at_goal:
            p = Q[i, :2] + a * np.array([math.cos(_yaw(Q[i, 3:7])), math.sin(_yaw(Q[i, 3:7]))])
            if np.linalg.norm(p - goal) <= scene.goal_tol and np.linalg.norm(data.qvel[:2]) < 0.02:
                k_end = k + 1
                break
    S = k_end * n
    Q, depth, U, UA = Q[:S + 1], depth[:S + 1], U[:k_end], UA[:k_end]
    X = np.column_stack([Q[:, 0], Q[:, 1], _yaw(Q[:, 3:7])])
    clr = (np.min(np.hypot(X[:, :1] - obs[:, 0], X[:, 1:2] - obs[:, 1]) - reach, axis=1)
           if obs.size else np.full(S + 1, np.inf))
    t = np.arange(S + 1) * PHYSICS_DT
    dist = np.linalg.norm(lookahead_point(X, a) - goal, axis=1)
    out = np.nonzero(dist > scene.goal_tol)[0]
    reached = float(t[0]) if out.size == 0 else (float(t[out[-1] + 1]) if out[-1] + 1 < len(t) else math.nan)
    return PhysicsRun(fs, terrain, t, X, U, UA, clr, depth, failures, reached)


def deviations(res: PhysicsRun) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per control period ``k``: the mean point-velocity error ``max_s ||p(t_k + s) - p_k - s u_k|| / s``
    (m/s) over the physics steps ``s`` of the period, the largest displacement
    ``max_s ||p(t_k + s) - p_k||`` (m), and whether the period starts within :data:`BAND` of an
    inflated disc of the filter. Shapes ``(K,)``."""
    n, K = res.substeps, len(res.u)
    P = lookahead_point(res.x, res.scene.robot.lookahead)
    up = point_velocity_from_unicycle_input(res.x[: K * n : n], res.u, res.scene.robot.lookahead)   # (K, 2)
    idx = np.arange(K)[:, None] * n + np.arange(1, n + 1)[None, :]                                    # (K, n)
    s = np.arange(1, n + 1) * PHYSICS_DT
    d = P[idx] - P[: K * n : n][:, None, :]
    dev = np.linalg.norm(d - s[None, :, None] * up[:, None, :], axis=2) / s
    obs = np.array(res.scene.obstacles, float).reshape(-1, 3)
    Pk = P[: K * n : n]
    gapk = (np.min(np.hypot(Pk[:, :1] - obs[:, 0], Pk[:, 1:2] - obs[:, 1]) - (obs[:, 2] + res.scene.inflation), axis=1)
            if obs.size else np.full(K, np.inf))
    return dev.max(axis=1), np.linalg.norm(d, axis=2).max(axis=1), gapk < BAND


def realised_vw(res: PhysicsRun) -> np.ndarray:
    """Realised ``(v, omega)`` per physics step (m/s, rad/s), ``(S, 2)``: the forward speed of the
    axle midpoint and the yaw rate, from the poses' finite differences."""
    dX = np.diff(res.x[:, :2], axis=0)
    th = res.x[:-1, 2]
    v = (dX[:, 0] * np.cos(th) + dX[:, 1] * np.sin(th)) / PHYSICS_DT
    w = np.diff(np.unwrap(res.x[:, 2])) / PHYSICS_DT
    return np.column_stack([v, w])


def gap(res: PhysicsRun) -> dict:
    """The model-to-physics gap of one run: commanded ``(v, omega)`` (the filter's, before the
    delay) against realised, RMS over the physics steps, and the point's mean velocity error per
    period (:func:`deviations`), all periods and near the obstacles."""
    vw = realised_vw(res)
    cmd = np.repeat(res.u, res.substeps, axis=0)[: len(vw)]
    err = vw - cmd
    dev, step, near = deviations(res)
    return {"v_rms": float(np.sqrt(np.mean(err[:, 0] ** 2))), "omega_rms": float(np.sqrt(np.mean(err[:, 1] ** 2))),
            "v_max": float(np.max(np.abs(err[:, 0]))), "omega_max": float(np.max(np.abs(err[:, 1]))),
            "point_dev_max": float(dev.max()), "point_dev_near": float(dev[near].max(initial=0.0)),
            "step_max": float(step.max()), "near_periods": int(near.sum())}
