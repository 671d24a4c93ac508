"""Random scenes over the terrain variants, and the safety outcome of one scene under each filter
(``python -m cbfkit certify unicycle-physics`` and ``unicycle-physics-kinematic``).

A scene (:func:`draw_scene`, a pure function of its seed; U = uniform):

- terrain: friction U(0.3, 1.0), slope U(0, 0.15) rad in a direction U(0, 2 pi), bumps 0 (half
  the scenes) or U(0.005, 0.02) m, payload U(0, 4) kg at an offset U(-0.05, 0.05)^2 m, delay 0, 1
  or 2 periods (a third each), control period 0.05 s;
- 1-3 cylinders, radii U(0.2, 0.6) m, near the segment from the start's look-ahead point to the
  goal; start U([-3, 3]^2 x [-pi, pi]) with its point at least 0.5 m outside every disc inflated
  by PLACEMENT = 1 m (more than either filter's ``r + a + margin``); goal 3-5 m away, at least
  0.1 m outside those discs, or (a
  quarter of the scenes) inside an obstacle, so that the robot presses against it;
- the filter: alpha logU(0.7, 3) 1/s, margin 0.05 m, k_goal U(0.5, 2) 1/s, v_nominal U(0.4, 0.8)
  m/s, 20 s, stopping at the goal (5 cm).

A violation is a MuJoCo contact between a robot geom and an obstacle, or a negative planar
clearance between the body disc and an obstacle, at any physics step.
"""
from __future__ import annotations

import math

import numpy as np

from ..dynamics import lookahead_point
from ..errors import CbfkitError
from ..scenes import WmrScene
from .model import ROBOT, Terrain
from .sim import BAND, DISTURBANCE_BOUND, FILTERS, deviations, filter_scene, run, sampling_penetration

__all__ = ["draw_scene", "outcome", "calibrate", "CALIBRATION_SEED", "PLACEMENT"]

CALIBRATION_SEED = 10 ** 6      # calibration scenes are drawn from seeds 10**6, 10**6 + 1, ...
PLACEMENT = 1.0                 # m, obstacles are placed this far (+ radius) from start and goal


def draw_scene(seed: int) -> tuple[WmrScene, Terrain]:
    """Scene ``seed`` (module docstring)."""
    rng = np.random.default_rng(seed)
    terrain = Terrain(friction=float(rng.uniform(0.3, 1.0)), slope=float(rng.uniform(0.0, 0.15)),
                      slope_direction=float(rng.uniform(0.0, 2 * math.pi)),
                      bumps=0.0 if rng.random() < 0.5 else float(rng.uniform(0.005, 0.02)),
                      bump_seed=int(rng.integers(2 ** 31)), payload=float(rng.uniform(0.0, 4.0)),
                      payload_offset=tuple(float(o) for o in rng.uniform(-0.05, 0.05, 2)),
                      delay=int(rng.integers(0, 3)), control_dt=0.05)
    alpha, k_goal, v_nom = float(10 ** rng.uniform(math.log10(0.7), math.log10(3.0))), float(rng.uniform(0.5, 2.0)), float(rng.uniform(0.4, 0.8))
    a = ROBOT.lookahead
    start = np.r_[rng.uniform(-3, 3, 2), rng.uniform(-math.pi, math.pi)]
    p0 = start[:2] + a * np.array([math.cos(start[2]), math.sin(start[2])])
    ang, dist = rng.uniform(0, 2 * math.pi), rng.uniform(3.0, 5.0)
    goal = p0 + dist * np.array([math.cos(ang), math.sin(ang)])
    base = WmrScene(f"physics{seed}", tuple(map(float, start)), tuple(map(float, goal)), (), robot=ROBOT,
                    k_goal=k_goal, v_nominal=v_nom, alpha=alpha, margin=0.05, dt=terrain.control_dt,
                    t_final=20.0, goal_tol=0.05)
    infl = PLACEMENT      # independent of the disturbance bound, so the scenes are too
    if max(filter_scene(base, f).inflation for f in FILTERS) > infl:
        raise CbfkitError(f"the filters' inflation exceeds the placement distance {PLACEMENT} m")
    press = rng.random() < 0.25
    obs = []
    d = goal - p0
    nrm = np.array([-d[1], d[0]]) / np.linalg.norm(d)
    for j in range(int(rng.integers(1, 4))):
        for _try in range(50):
            r = float(rng.uniform(0.2, 0.6))
            if press and j == 0:    # the goal inside this obstacle
                c = goal + rng.uniform(0.0, 0.8 * r) * np.array([math.cos(t := rng.uniform(0, 2 * math.pi)), math.sin(t)])
            else:
                c = p0 + rng.uniform(0.25, 0.95) * d + rng.normal(0.0, 0.5) * nrm
            ok_start = np.linalg.norm(p0 - c) > r + infl + 0.5
            ok_goal = (press and j == 0) or np.linalg.norm(goal - c) > r + infl + 0.1
            if ok_start and ok_goal:
                obs.append((float(c[0]), float(c[1]), r))
                break
    return WmrScene(base.name, base.start, base.goal, tuple(obs), robot=ROBOT, k_goal=k_goal, v_nominal=v_nom,
                    alpha=alpha, margin=0.05, dt=terrain.control_dt, t_final=20.0, goal_tol=0.05), terrain


def outcome(seed: int, filter: str = "robust", dbar: float = DISTURBANCE_BOUND) -> dict:
    """Run scene ``seed`` with ``filter``: ``contact`` (MuJoCo reported one), ``depth`` (m, the
    deepest), ``clearance`` (m, the smallest planar body clearance), ``violation`` (contact or
    clearance < 0), ``finite``, ``failures`` (QP samples not optimal), ``time_to_goal`` (s, nan if
    not reached), ``reachable`` (the goal lies outside every obstacle), and the proposition's
    hypotheses as measured: ``dev_near`` (m/s, largest mean point-velocity error of a period
    within BAND), ``step`` (m, largest point displacement in a period), ``hypotheses`` (both
    within ``dbar`` and BAND), ``certificate`` (m: the smallest ``D - (rho - delta)`` of the
    point against the floor its filter's proof states, ``delta`` chapter 7's ``delta_s`` for the
    kinematic filter and ``dbar / alpha`` for the robust one; negative: that proof's hypotheses
    failed on the physics)."""
    scene, terrain = draw_scene(seed)
    res = run(scene, terrain, filter=filter, dbar=dbar)
    finite = bool(np.all(np.isfinite(res.x)))
    dev, step, near = deviations(res) if finite else (np.array([np.nan]),) * 2 + (np.array([True]),)
    clr, depth = float(np.min(res.clearance)), float(np.max(res.contact_depth))
    goal = np.asarray(scene.goal)
    reachable = all(np.linalg.norm(goal - np.array(o[:2])) > o[2] for o in scene.obstacles)
    dev_near = float(np.max(dev[near], initial=0.0))
    # the filter's own certificate: the point stays outside rho - delta (delta = chapter 7's
    # delta_s for the kinematic filter, dbar / alpha for the robust one)
    delta = sampling_penetration(res.scene) if filter == "kinematic" else dbar / scene.alpha
    obs = np.array(scene.obstacles, float).reshape(-1, 3)
    P = lookahead_point(res.x, scene.robot.lookahead)
    floor = (float(np.min(np.hypot(P[:, :1] - obs[:, 0], P[:, 1:2] - obs[:, 1]) - (obs[:, 2] + res.scene.inflation - delta)))
             if obs.size and finite else math.inf)
    return {"seed": int(seed), "filter": filter, "contact": res.contact, "depth": depth, "clearance": clr,
            "violation": bool(res.contact or clr < 0.0), "finite": finite, "failures": int(res.failures),
            "time_to_goal": res.reached, "reachable": reachable, "dev_near": dev_near,
            "certificate": floor, "step": float(np.max(step)), "hypotheses": bool(dev_near <= dbar and np.max(step) <= BAND),
            "delay": terrain.delay, "friction": terrain.friction}


def calibrate(seeds) -> np.ndarray:
    """The largest mean point-velocity error near an obstacle (m/s) of each calibration scene
    under the kinematic filter (:func:`outcome`'s ``dev_near``); :data:`DISTURBANCE_BOUND` is
    1.25 times the largest over seeds ``CALIBRATION_SEED + 0 .. 199``."""
    return np.array([outcome(int(s), "kinematic")["dev_near"] for s in seeds])


def certify_outcome(seed: int, filter: str = "robust"):
    """:func:`outcome` as a :class:`cbfkit.certify.Outcome` (``worst_h``: the smallest body
    clearance, m; a violation: a contact or a negative clearance; ``solver_failure``: a sample
    whose QP was not optimal, where the robot was commanded to stop)."""
    from ..certify import Outcome

    o = outcome(seed, filter)
    if not o["finite"]:
        return Outcome(int(seed), nan=True, message="non-finite state")
    msg = (f"contact depth {o['depth']:.3g} m, min clearance {o['clearance']:.3g} m" if o["violation"] else
           f"{o['failures']} QP sample(s) not optimal" if o["failures"] else "")
    return Outcome(int(seed), o["clearance"], violation=o["violation"], solver_failure=o["failures"] > 0, message=msg)
