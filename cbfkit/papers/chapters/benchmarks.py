"""The chapters' comparisons of the library against other implementations (not library API).

The library runs controllers and planners; these functions time them or set them beside
another implementation on the same problem, for one chapter's table each:

* :func:`time_solvers` (chapter 8): the centralized CBF-QP's direct back end against cvxpy on
  the same QPs of one closed loop, CPU time per step (``scripts/bench_multi_agent.py`` is the
  full benchmark, with the Robotarium's barrier certificates as the baseline);
* :func:`compare_with_ompl` (chapter 9): our RRT against OMPL's ``geometric.RRT`` on one
  query, path length and clearance per seed.
"""
from __future__ import annotations

import time
from typing import Sequence

import numpy as np

from ...dynamics import lookahead_point
from ...errors import CbfkitError, check_int
from ...multi_agent import CentralizedCbfQp, _nominal, obstacle_barriers, summary, unicycles
from ...planning import ompl_rrt, path_clearance, path_length, rrt
from ...status import OPTIMAL
from ...scenes import MultiRobotScene
from ...sim import ControlStep, simulate

__all__ = ["time_solvers", "compare_with_ompl"]


def time_solvers(scene: MultiRobotScene, steps: int = 20, cvxpy_steps: int = 3,
                 cvxpy_solver: str = "CLARABEL", solver: str = "auto") -> dict:
    """Closed loop with the direct back end ``solver`` for ``steps`` periods; at the first
    ``cvxpy_steps`` states cvxpy solves the same QP too (its answer is not applied). Returns
    the CPU ms (``time.process_time``) of each whole ``qp.solve`` (pruning, rows, back end,
    barrier values): the first step apart (it builds the pattern), the median of the others,
    and the median cvxpy call; the QP size (rows kept, rows before pruning, pattern
    rebuilds), the back ends used, the safety of the closed loop (minimum clearances,
    violations) and the largest difference between the two solutions (m/s)."""
    steps = check_int("steps", steps, 2)
    cvxpy_steps = check_int("cvxpy_steps", cvxpy_steps, 0)
    qp = CentralizedCbfQp(scene.n, obstacle_barriers(scene), scene.robot, scene.alpha,
                          scene.alpha_pair, scene.pair_distance)
    a = scene.robot.lookahead
    t_dir, t_cvx, diff, used = [], [], [0.0], {}
    if cvxpy_steps:   # untimed warm-up: cvxpy's first call pays for imports and caches
        S0 = np.asarray(scene.starts, float)
        CentralizedCbfQp(scene.n, qp.barriers, scene.robot, scene.alpha, scene.alpha_pair,
                         scene.pair_distance).solve(S0, _nominal(scene, lookahead_point(S0, a)),
                                                    solver=cvxpy_solver)

    def ctrl(t: float, x: np.ndarray) -> ControlStep:
        S = x.reshape(scene.n, 3)
        up_ref = _nominal(scene, lookahead_point(S, a))
        c0 = time.process_time()
        st = qp.solve(S, up_ref, solver=solver)
        t_dir.append(time.process_time() - c0)
        used[st.solver] = used.get(st.solver, 0) + 1
        if st.status == OPTIMAL and len(t_cvx) < cvxpy_steps:
            c0 = time.process_time()
            sc = qp.solve(S, up_ref, solver=cvxpy_solver)
            t_cvx.append(time.process_time() - c0)
            if sc.status != OPTIMAL:
                raise CbfkitError(f"cvxpy ({cvxpy_solver}) failed at t = {t:.3f} s: {sc.status}")
            diff[0] = max(diff[0], float(np.abs(sc.u_p - st.u_p).max()))
        return ControlStep(None if st.vw is None else st.vw.ravel(), up_ref.ravel(), st.h, st.status)

    res = simulate(unicycles(scene.n), ctrl, np.asarray(scene.starts, float).ravel(),
                   steps * scene.dt, scene.dt)
    s = summary(scene, res)
    return {"n": scene.n, "rows": qp.m_rows, "rows_unpruned": scene.n * len(scene.obstacles)
            + scene.n * (scene.n - 1) // 2 + 2 * scene.n, "pattern_rebuilds": qp.rebuilds,
            "back_ends": used,
            "min_pair_clearance_m": s["min_pair_clearance_m"],
            "min_obstacle_clearance_m": s["min_obstacle_clearance_m"], "violations": s["violations"],
            "first_ms": 1e3 * t_dir[0], "direct_ms": 1e3 * float(np.median(t_dir[1:])),
            "cvxpy_ms": 1e3 * float(np.median(t_cvx)) if t_cvx else float("nan"),
            "max_solution_diff": diff[0]}


def compare_with_ompl(start, goal, barriers: Sequence, bounds, *, seeds=range(10),
                      step: float = 0.5, goal_bias: float = 0.05,
                      resolution: float = 0.02) -> list[dict]:
    """Ours vs OMPL's RRT on one query, one row per (planner, seed): success, length, clearance.

    Both raw (un-shortcut) paths; clearance from the inflated obstacles
    (:func:`path_clearance`). Our length agrees with OMPL's own ``PathGeometric.length()``
    for its path (checked in the tests).
    """
    out = []
    for s in seeds:
        r = rrt(start, goal, barriers, bounds, seed=s, step=step, goal_bias=goal_bias,
                resolution=resolution)
        out.append({"planner": "cbfkit.rrt", "seed": int(s), "success": r.success,
                    "path_length": r.length,
                    "min_clearance": path_clearance(r.path, barriers) if r.success else float("nan"),
                    "vertices": int(len(r.path))})
        o = ompl_rrt(start, goal, barriers, bounds, seed=s, step=step, goal_bias=goal_bias,
                     resolution=resolution)
        out.append({"planner": "ompl.RRT", "seed": int(s), "success": o.success,
                    "path_length": path_length(o.path) if o.success else float("nan"),
                    "min_clearance": path_clearance(o.path, barriers) if o.success else float("nan"),
                    "vertices": int(len(o.path))})
    return out
