"""Chapter 10: how the CBF-QP guarantee degrades, and how to restore it.

Four studies around the chapter-1 scene (single integrator, one disk, ``alpha(h) = a h``):
disturbance (nominal vs robust CBF), measurement noise (with and without a margin),
sampling period, and an input bound that makes the QP infeasible against a moving obstacle.
"""
from __future__ import annotations

import numpy as np

from ...barriers import disk
from ...dynamics import single_integrator
from ...errors import CbfkitError, SolverError
from ...qp import cbf_qp
from ...filters import make_safety_filter
from .robustness_scenario import ROBUSTNESS, RobustnessScenario
from ...sim import ControlStep, Trajectory, filtered_controller, simulate
from .basics import go_to_goal


def _setup(scn: RobustnessScenario, radius_margin: float = 0.0):
    b = scn.base
    bar_true = disk(b.obstacle_center, b.obstacle_radius)
    bar_ctrl = bar_true.inflate(radius_margin) if radius_margin else bar_true
    return single_integrator(2), bar_true, bar_ctrl, go_to_goal(b.goal, b.k_nominal, b.v_max)


def _min_clearance(res: Trajectory, scn: RobustnessScenario) -> float:
    """Smallest distance (m) from the robot to the true obstacle's surface along a run."""
    c = np.asarray(scn.base.obstacle_center)
    return float((np.linalg.norm(res.x - c, axis=1) - scn.base.obstacle_radius).min())


def worst_case_disturbance(center, d_bar: float):
    """``d(t, p) = -d_bar (p - c)/||p - c||``: pushes straight at the obstacle (m/s)."""
    c = np.asarray(center, dtype=float)

    def d(t, x):
        v = x - c
        return -d_bar * v / max(np.linalg.norm(v), 1e-12)
    return d


def disturbance_run(d_bar: float, robust: bool, scn: RobustnessScenario = ROBUSTNESS) -> Trajectory:
    """Closed loop under the worst-case disturbance; ``robust`` tightens the CBF by ``||dh/dx|| d_bar``."""
    sysm, bar, _, nominal = _setup(scn)
    filt = make_safety_filter(sysm, [bar], scn.alpha, disturbance_bound=d_bar if robust else 0.0)
    return simulate(sysm, filtered_controller(filt, nominal), np.array(scn.base.start), scn.base.t_final,
                    scn.base.dt, barrier_values=lambda x: np.array([bar.value(x)]),
                    disturbance=worst_case_disturbance(scn.base.obstacle_center, d_bar))


def issf_penetration_bound(d_bar: float, a: float, r: float) -> float:
    """Largest possible penetration (m) into a disk of radius ``r`` under ``||d|| <= d_bar``.

    With ``s = ||p - c||`` the nominal closed loop obeys ``h' >= -a h - 2 s d_bar``; on the circle
    ``s = s* = sqrt(r^2 + (d_bar/a)^2) - d_bar/a`` the right side is 0, so ``{s >= s*}`` is forward
    invariant (Nagumo) and the penetration is at most ``r - s*``.
    """
    q = d_bar / a
    return float(r - (np.sqrt(r**2 + q**2) - q))


def disturbance_rows(scn: RobustnessScenario = ROBUSTNESS) -> list[dict]:
    """Min clearance (m) with the nominal and robust CBF, beside the bound :func:`issf_penetration_bound`."""
    out = []
    r = scn.base.obstacle_radius
    for d_bar in scn.disturbance_bounds:
        row = {"d_bar_mps": d_bar,
               "penetration_bound_m": round(issf_penetration_bound(d_bar, scn.alpha, r), 4)}
        for robust in (False, True):
            res = disturbance_run(d_bar, robust, scn)
            row["robust" if robust else "nominal"] = {
                "min_clearance_m": round(_min_clearance(res, scn), 4),
                "final_goal_distance_m": round(float(np.linalg.norm(res.x[-1] - scn.base.goal)), 4)}
        out.append(row)
    return out


def noisy(controller, sigma: float, seed: int):
    """Wrap a controller so it sees ``x + n``, ``n ~ N(0, sigma^2 I)`` (seeded)."""
    rng = np.random.default_rng(seed)

    def ctrl(t, x):
        return controller(t, x + sigma * rng.standard_normal(x.shape))
    return ctrl


def noise_rows(scn: RobustnessScenario = ROBUSTNESS) -> list[dict]:
    """Worst min clearance (m) over seeds, plain filter and filter with a ``3 sigma`` radius margin."""
    out = []
    for sigma in scn.noise_sigmas:
        row = {"sigma_m": sigma}
        for label, margin in (("plain", 0.0), ("margin_3sigma", 3 * sigma)):
            worst = np.inf
            for seed in scn.noise_seeds:
                sysm, bar, bar_ctrl, nominal = _setup(scn, margin)
                filt = make_safety_filter(sysm, [bar_ctrl], scn.alpha)
                res = simulate(sysm, noisy(filtered_controller(filt, nominal), sigma, seed),
                               np.array(scn.base.start), scn.base.t_final, scn.base.dt)
                worst = min(worst, _min_clearance(res, scn))
            row[label] = round(worst, 4)
        out.append(row)
    return out


def sampling_rows(scn: RobustnessScenario = ROBUSTNESS) -> list[dict]:
    """Min clearance (m) against the control period ``dt`` (ZOH) for several gains ``a``."""
    out = []
    for dt in scn.dts:
        row = {"dt_s": dt}
        for a in scn.sampling_alphas:
            sysm, bar, _, nominal = _setup(scn)
            filt = make_safety_filter(sysm, [bar], a)
            res = simulate(sysm, filtered_controller(filt, nominal), np.array(scn.base.start),
                           scn.base.t_final, dt, substeps=max(1, int(round(dt / 0.005))))
            row[f"alpha={a:g}"] = round(_min_clearance(res, scn), 4)
            row[f"a*dt={a:g}"] = round(a * dt, 3)
        out.append(row)
    return out


def chase_run(u_max: float, scn: RobustnessScenario = ROBUSTNESS, on_failure: str = "stop"):
    """A disk of radius ``chase_radius`` drives at the robot (which holds still as nominal) at
    ``chase_speed``; the time-varying CBF row ``2(p-c).u >= 2(p-c).c' - a h`` with ``|u_i| <= u_max``.

    Returns ``(Trajectory, centre(t) function)``. When ``u_max < chase_speed`` the QP becomes
    infeasible and the run stops with that status (``on_failure="stop"``) or raises ``SolverError``.
    """
    sysm = single_integrator(2)
    c0 = np.asarray(scn.chase_start, dtype=float)
    v = np.array([-scn.chase_speed, 0.0])
    r = scn.chase_radius
    center = lambda t: c0 + v * t
    home = np.asarray(scn.base.start, dtype=float)

    def ctrl(t, x):
        c = center(t)
        h = float((x - c) @ (x - c) - r**2)
        u_ref = np.clip(home - x, -u_max, u_max)
        res = cbf_qp(u_ref, [2 * (x - c)], [2 * (x - c) @ v - scn.alpha * h], -u_max, u_max)
        return ControlStep(res.u, u_ref, np.array([h]), res.status)

    res = simulate(sysm, ctrl, home, scn.chase_t_final, scn.chase_dt, on_failure=on_failure)
    return res, center


def chase_rows(scn: RobustnessScenario = ROBUSTNESS) -> list[dict]:
    out = []
    for u_max in scn.u_maxes:
        res, center = chase_run(u_max, scn)
        clr = [float(np.linalg.norm(x - center(t)) - scn.chase_radius) for t, x in zip(res.t, res.x)]
        out.append({"u_max_mps": u_max, "obstacle_speed_mps": scn.chase_speed, "completed": res.completed,
                    "last_status": res.step_status[-1], "t_end_s": round(float(res.t[-1]), 3),
                    "min_clearance_m": round(min(clr), 4)})
    return out


def chase_error_message(scn: RobustnessScenario = ROBUSTNESS) -> str:
    """The error a user gets when the infeasible run is asked to raise."""
    try:
        chase_run(min(scn.u_maxes), scn, on_failure="raise")
    except SolverError as e:
        return str(e)
    return "no failure"


def rows(save_trajectories: str | None = None, scn: RobustnessScenario = ROBUSTNESS) -> list[dict]:
    """All four studies, one row per setting, tagged by ``study``. The studies keep no
    trajectories, so ``save_trajectories`` must be ``None`` (``CbfkitError`` otherwise)."""
    if save_trajectories is not None:
        raise CbfkitError("robustness writes no trajectories (its studies keep only summary rows); "
                          "drop --save-trajectories")
    out = []
    for name, fn in (("disturbance", disturbance_rows), ("noise", noise_rows),
                     ("sampling", sampling_rows), ("input_bound", chase_rows)):
        out += [{"study": name, **r} for r in fn(scn)]
    return out
