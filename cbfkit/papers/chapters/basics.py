"""Chapter 1: the CBF-QP safety filter on a single integrator passing a disk."""
from __future__ import annotations

import numpy as np

from ...barriers import check_start_safe, disk
from ...dynamics import single_integrator
from ...filters import make_safety_filter
from .basics_scenario import BASICS, BasicsScenario
from ...sim import Trajectory, filtered_controller, simulate
from ..output import csv_text, save_files


def go_to_goal(goal, k: float, v_max: float):
    """Saturated proportional law ``u = k (p_g - p)``, ``||u|| <= v_max`` (m/s)."""
    goal = np.asarray(goal, dtype=float)

    def nominal(t: float, x: np.ndarray) -> np.ndarray:
        u = k * (goal - x)
        n = np.linalg.norm(u)
        return u if n <= v_max else u * (v_max / n)
    return nominal


def run(alpha: float, scn: BasicsScenario = BASICS) -> Trajectory:
    """Simulate the filtered single integrator for the linear class-K gain ``alpha`` (1/s)."""
    sys = single_integrator(2)
    bar = disk(scn.obstacle_center, scn.obstacle_radius).inflate(scn.robot_radius)
    check_start_safe([bar], scn.start)
    filt = make_safety_filter(sys, [bar], alpha)
    ctrl = filtered_controller(filt, go_to_goal(scn.goal, scn.k_nominal, scn.v_max))
    return simulate(sys, ctrl, np.array(scn.start), scn.t_final, scn.dt,
                    barrier_values=lambda x: np.array([bar.value(x)]))


def run_all(scn: BasicsScenario = BASICS) -> dict[float, Trajectory]:
    return {a: run(a, scn) for a in scn.alphas}


def rows(save_trajectories=None, scn: BasicsScenario = BASICS) -> list[dict]:
    """One row per alpha: min h (m^2), min clearance (m), final distance to goal (m), max ||u - u_ref||.

    ``save_trajectories``: a folder name or :class:`~cbfkit.papers.output.TrajectoryDir`
    receiving ``basics_alpha<alpha>.csv`` (t, x, y), see :func:`~cbfkit.papers.output.save_files`.
    """
    out, files = [], {}
    goal = np.asarray(scn.goal)
    for a, r in run_all(scn).items():
        clearance = np.linalg.norm(r.x - np.asarray(scn.obstacle_center), axis=1) - scn.obstacle_radius
        out.append({
            "alpha": a,
            "min_h": round(r.min_h, 6),
            "min_clearance_m": round(float(clearance.min()), 6),
            "final_goal_distance_m": round(float(np.linalg.norm(r.x[-1] - goal)), 6),
            "max_filter_correction": round(float(np.linalg.norm(r.u - r.u_ref, axis=1).max()), 6),
        })
        files[f"basics_alpha{a}.csv"] = csv_text([r.t, r.x[:, 0], r.x[:, 1]], "t,x,y")
    save_files(save_trajectories, files)
    return out
