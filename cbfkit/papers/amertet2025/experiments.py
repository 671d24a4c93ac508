"""Paper A Tables 1-2: CBF-QP against RRT + path following, adaptive MPC and CBF-RRT.

All four controllers drive the same unicycle (:class:`cbfkit.scenes.RobotParams`:
body radius, look-ahead distance ``a``, bounds ``v_min <= v <= v_max``, ``|omega| <=
omega_max``) from the same start to the same goal of the look-ahead point, on the scenes
:data:`~cbfkit.papers.amertet2025.scenes.S1` and :data:`~cbfkit.papers.amertet2025.scenes.S2`, sampled
every ``scene.dt`` s with zero-order hold and integrated by RK4 (:func:`cbfkit.sim.simulate`):

* ``CBF-QP``  -- the controller of :func:`cbfkit.wmr.cbf_controller` (go-to-goal nominal on
  the point, CBF rows, input bounds inside the QP), solved by :func:`cbfkit.qp.cbf_qp` with
  ``method="enumerate"`` (the exact planar enumeration);
* ``RRT``     -- our seeded RRT (:func:`cbfkit.planning.rrt`, then :func:`~cbfkit.planning.shortcut`)
  for the look-ahead point against the same inflated discs, tracked by
  :class:`cbfkit.planning.PathFollower` (same gain and saturation as the CBF-QP nominal,
  same input-bound rows, no obstacle rows);
* ``AMPC``    -- :class:`cbfkit.mpc.adaptive.AdaptiveMPC` regulating the same point, obstacle
  half-planes on the axle midpoint against discs inflated by ``r + margin``;
* ``CBF-RRT`` -- the RRT path follower as the nominal of the CBF-QP (same rows as ``CBF-QP``,
  solved exactly in the plane by ``cbf_qp(..., method="enumerate")``): the hybrid paper A recommends.

RRT and CBF-RRT are run for several seeds; a row carries the mean and the standard deviation.
Metrics: :func:`cbfkit.metrics.step_response_metrics` (definitions there and in chapter 9).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ...mpc.adaptive import AdaptiveMPC, AMPCParams
from ...barriers import disk
from ...dynamics import input_bound_rows, lookahead_point, unicycle, unicycle_input_from_point_velocity
from ...metrics import percent_change, step_response_metrics
from ...planning import FollowerParams, PathFollower, path_length, rrt, shortcut
from ...qp import cbf_qp, cbf_rows
from ...scenes import WmrScene
from .scenes import S1, S2
from .tables import PAPER_A_TABLE_1, PAPER_A_TABLE_2
from ...tables import pm
from ...sim import ControlStep, Trajectory, simulate
from ... import wmr

METHODS = ("CBF-QP", "RRT", "AMPC", "CBF-RRT")
SIGNALS = ("position", "velocity", "control")

#: Paper A Table 1 (CBF-QP vs RRT) and Table 2 (vs AMPC), keyed by (method, signal):
#: (settling s, rise s, error), and the printed "% change in CBF-QP over ..." columns in %.
_SIGNAL_OF_ROW = {"Position (m)": "position", "Velocity (m/s)": "velocity", "Control gain (J)": "control"}
PAPER: dict = {}
PAPER_PERCENT: dict = {}
for _tab in (PAPER_A_TABLE_1, PAPER_A_TABLE_2):
    for _row, _cbf, _base, _pct in _tab.rows:
        PAPER[("CBF-QP", _SIGNAL_OF_ROW[_row])] = tuple(map(float, _cbf))
        PAPER[(_tab.baseline, _SIGNAL_OF_ROW[_row])] = tuple(map(float, _base))
        PAPER_PERCENT[(_tab.baseline, _SIGNAL_OF_ROW[_row])] = tuple(_pct)
METRICS = ("settling_s", "rise_s", "error")


@dataclass(frozen=True)
class BaselineConfig:
    """Everything the baselines need beyond the scene (SI units).

    seeds : RRT seeds; bounds : RRT sampling box (m); rrt_step : RRT range (m);
    goal_bias : RRT goal-sampling probability; shortcut_iters : shortcutting attempts (0: none);
    carrot : carrot distance of the path follower (m); ``None``: ``v_nominal / k_goal``, so
        that on a straight path the point law ``k (carrot - p)`` reaches the saturation and
        the follower cruises at ``v_nominal`` like the go-to-goal law far from the goal (its
        gain and saturation are the scene's ``k_goal`` and ``v_nominal``). A longer carrot
        cuts corners more (chapter 9 shows a collision with 1 m);
    ampc_horizon, ampc_q, ampc_q_terminal : adaptive-MPC horizon and weights;
    ampc_v_max : the AMPC's speed bound (m/s); ``None``: ``v_nominal``, the cruise speed of
        the three look-ahead controllers (the robot's own bound ``v_max`` is larger), so that
        no method wins by driving faster
    """

    seeds: tuple[int, ...] = tuple(range(10))
    bounds: tuple[tuple[float, float], tuple[float, float]] = ((-6.0, 6.0), (-6.0, 6.0))
    rrt_step: float = 0.5
    goal_bias: float = 0.05
    shortcut_iters: int = 100
    carrot: float | None = None
    ampc_v_max: float | None = None
    ampc_horizon: int = 20
    ampc_q: float = 1.0
    ampc_q_terminal: float = 10.0


CONFIG = BaselineConfig()


@dataclass(frozen=True)
class Run:
    """One closed loop: method, scene name, seed (``None`` if deterministic), the simulation,
    the planned path (RRT methods), per-step controller times (ms) and planning time (ms)."""

    method: str
    scene: str
    seed: int | None
    sim: Trajectory
    path: np.ndarray | None
    step_ms: np.ndarray
    plan_ms: float = 0.0
    raw_path_length: float = float("nan")


def _timed(ctrl):
    times: list[float] = []

    def wrapped(t, x):
        t0 = time.perf_counter()
        out = ctrl(t, x)
        times.append(1e3 * (time.perf_counter() - t0))
        return out
    return wrapped, times


def _simulate(scene: WmrScene, ctrl) -> Trajectory:
    bars = wmr.obstacle_barriers(scene)
    a = scene.robot.lookahead
    return simulate(unicycle(), ctrl, np.array(scene.start), scene.t_final, scene.dt, on_failure="stop",
                    barrier_values=lambda x: np.array([b.value(lookahead_point(x, a)) for b in bars]))


def point_controller(scene: WmrScene, nominal, *, filtered: bool = True):
    """``(t, x) -> ControlStep`` on the look-ahead point with a nominal ``u_p = nominal(t, x)``.

    ``filtered=True``: the CBF-QP of :func:`cbfkit.wmr.cbf_controller` -- the same obstacle
    rows ``grad h_j(p) . u_p >= -alpha h_j(p)`` and the same input-bound rows
    (:func:`cbfkit.dynamics.input_bound_rows`) -- solved exactly in the plane by
    :func:`cbfkit.qp.cbf_qp` with ``method="enumerate"`` instead of cvxpy (same minimiser,
    checked in the tests, and far faster). ``filtered=False``: only the input-bound rows (the
    projection of the nominal onto the admissible point velocities). ``u = (v, omega) = T^{-1} u_p``.
    """
    bars = wmr.obstacle_barriers(scene)
    rob = scene.robot

    def ctrl(t, x):
        p = lookahead_point(x, rob.lookahead)
        up_ref = np.asarray(nominal(t, x), dtype=float)
        h = np.array([b.value(p) for b in bars])
        A_u, b_u = input_bound_rows(float(x[2]), rob)
        if filtered:
            A_o, b_o = cbf_rows(np.zeros(len(bars)), np.array([b.grad(p) for b in bars]), scene.alpha * h)
            A, b = np.vstack([A_o, A_u]), np.concatenate([b_o, b_u])
        else:
            A, b = A_u, b_u
        uref_vw = unicycle_input_from_point_velocity(x, up_ref, rob.lookahead)
        res = cbf_qp(up_ref, A, b, method="enumerate")
        if res.u is None:
            return ControlStep(None, uref_vw, h, res.status)
        return ControlStep(unicycle_input_from_point_velocity(x, res.u, rob.lookahead), uref_vw, h, res.status)
    return ctrl


def go_to_goal_nominal(scene: WmrScene):
    """The CBF-QP's nominal (:func:`cbfkit.wmr.go_to_goal_point`) as ``(t, x) -> u_p``."""
    law = wmr.go_to_goal_point(scene.goal, scene.k_goal, scene.v_nominal)
    a = scene.robot.lookahead
    return lambda t, x: law(lookahead_point(x, a))


def run_cbf_qp(scene: WmrScene, *, solver: str = "qp2d") -> Run:
    """The CBF-QP of :mod:`cbfkit.wmr` on ``scene``; ``solver="qp2d"`` (exact planar
    enumeration, default) or a cvxpy solver name for :func:`cbfkit.wmr.cbf_controller` itself,
    both on the paper's continuous-time rows (``sampling="none"``)."""
    if solver == "qp2d":
        ctrl = point_controller(scene, go_to_goal_nominal(scene), filtered=True)
    else:
        ctrl = wmr.cbf_controller(scene, solver=solver, sampling="none")   # the same (paper's) rows
    ctrl, times = _timed(ctrl)
    return Run("CBF-QP", scene.name, None, _simulate(scene, ctrl), None, np.array(times))


def plan(scene: WmrScene, seed: int, cfg: BaselineConfig = CONFIG) -> tuple[np.ndarray, float, float]:
    """RRT (+ shortcutting) for the look-ahead point: ``(path (K, 2), raw length m, plan ms)``.

    Raises :class:`RuntimeError` naming the seed if the RRT finds no path.
    """
    bars = wmr.obstacle_barriers(scene)
    p0 = lookahead_point(np.array(scene.start), scene.robot.lookahead)
    t0 = time.perf_counter()
    res = rrt(p0, scene.goal, bars, cfg.bounds, seed=seed, step=cfg.rrt_step, goal_bias=cfg.goal_bias)
    if not res.success:
        raise RuntimeError(f"RRT found no path on {scene.name} with seed {seed} "
                           f"after {res.iterations} samples")
    path = shortcut(res.path, bars, seed=seed, iterations=cfg.shortcut_iters) if cfg.shortcut_iters else res.path
    return path, res.length, 1e3 * (time.perf_counter() - t0)


def run_rrt(scene: WmrScene, seed: int, cfg: BaselineConfig = CONFIG, *, filtered: bool = False) -> Run:
    """RRT + path following (``filtered=False``) or CBF-RRT (``True``) for one seed."""
    path, raw, plan_ms = plan(scene, seed, cfg)
    carrot = cfg.carrot if cfg.carrot is not None else scene.v_nominal / scene.k_goal
    fol = PathFollower(path, scene.robot, FollowerParams(carrot, scene.k_goal, scene.v_nominal))
    ctrl, times = _timed(point_controller(scene, fol.point_velocity, filtered=filtered))
    return Run("CBF-RRT" if filtered else "RRT", scene.name, int(seed), _simulate(scene, ctrl), path,
               np.array(times), plan_ms, raw)


def ampc_params(scene: WmrScene, cfg: BaselineConfig = CONFIG) -> AMPCParams:
    """The AMPC settings for ``scene``: same period, point and bounds as the CBF-QP."""
    rob = scene.robot
    return AMPCParams(horizon=cfg.ampc_horizon, dt=scene.dt, a=rob.lookahead, q=cfg.ampc_q,
                      q_terminal=cfg.ampc_q_terminal,
                      v_max=scene.v_nominal if cfg.ampc_v_max is None else cfg.ampc_v_max,
                      omega_max=rob.omega_max,
                      v_min=rob.v_min)


def ampc_barriers(scene: WmrScene):
    """Discs inflated by ``r + margin`` for the axle midpoint (the AMPC constrains the body)."""
    r = scene.robot.body_radius + scene.margin
    return [disk((cx, cy), rad).inflate(r) for (cx, cy, rad) in scene.obstacles]


def run_ampc(scene: WmrScene, cfg: BaselineConfig = CONFIG) -> Run:
    ctrl = AdaptiveMPC(scene.goal, ampc_barriers(scene), ampc_params(scene, cfg))
    wrapped, times = _timed(ctrl)
    return Run("AMPC", scene.name, None, _simulate(scene, wrapped), None, np.array(times))


def run_scene(scene: WmrScene, cfg: BaselineConfig = CONFIG) -> list[Run]:
    """All four methods on ``scene`` (RRT methods once per seed)."""
    runs = [run_cbf_qp(scene), run_ampc(scene, cfg)]
    for s in cfg.seeds:
        runs.append(run_rrt(scene, s, cfg, filtered=False))
        runs.append(run_rrt(scene, s, cfg, filtered=True))
    return runs


def evaluate(scene: WmrScene, run: Run) -> dict:
    """Scalar results of one run: step metrics per channel, clearance, success, lengths, timing."""
    res = run.sim
    a = scene.robot.lookahead
    P = lookahead_point(res.x, a)
    up = wmr.point_velocity(scene, res)
    m = step_response_metrics(res.t, P, scene.goal, res.u, up)
    s = wmr.summary(scene, res)
    success = bool(res.completed and s["min_body_clearance_m"] >= 0.0
                   and s["final_goal_distance_m"] <= scene.goal_tol)
    return {"metrics": m, "clearance": s["min_body_clearance_m"], "success": success,
            "path_length": s["path_length_m"], "compute_ms_per_step": float(np.mean(run.step_ms)),
            "plan_ms": run.plan_ms, "completed": bool(res.completed),
            "planned_length": path_length(run.path) if run.path is not None else float("nan"),
            "raw_length": run.raw_path_length}


def _agg(vals):
    v = np.asarray(vals, dtype=float)
    ok = v[np.isfinite(v)]
    return (float(ok.mean()) if ok.size else float("nan"),
            float(ok.std()) if ok.size > 1 else 0.0, int(v.size - ok.size))


def table_rows(scene: WmrScene, runs: list[Run]) -> list[dict]:
    """One row per (method, signal): means (and standard deviations over seeds) of the metrics."""
    evals: dict[str, list[dict]] = {}
    for r in runs:
        if r.scene == scene.name:
            evals.setdefault(r.method, []).append(evaluate(scene, r))
    out = []
    for method in METHODS:
        ev = evals.get(method, [])
        if not ev:
            continue
        for sig in SIGNALS:
            row = {"scene": scene.name, "method": method, "signal": sig, "runs": len(ev)}
            for key in METRICS:
                mean, std, nan = _agg([e["metrics"][sig][key] for e in ev])
                row[key] = mean
                row[key + "_std"] = std
                row[key + "_undefined"] = nan
            row["clearance"] = float(min(e["clearance"] for e in ev))
            row["clearance_mean"] = float(np.mean([e["clearance"] for e in ev]))
            row["success"] = float(np.mean([e["success"] for e in ev]))
            row["path_length"], row["path_length_std"], _ = _agg([e["path_length"] for e in ev])
            row["compute_ms_per_step"] = float(np.mean([e["compute_ms_per_step"] for e in ev]))
            row["plan_ms"] = float(np.mean([e["plan_ms"] for e in ev]))
            pv = PAPER.get((method, sig))
            row["paper"] = None if pv is None else dict(zip(METRICS, pv))
            out.append(row)
    return out


def percent_rows(rows: list[dict]) -> list[dict]:
    """Percent change of CBF-QP over RRT and AMPC: ours, and recomputed from the paper's cells
    beside the printed percentages (``paper_printed``), with a flag where they disagree."""
    by = {(r["scene"], r["method"], r["signal"]): r for r in rows}
    out = []
    for (scene, method, sig), r in by.items():
        if method not in ("RRT", "AMPC"):
            continue
        cbf = by[(scene, "CBF-QP", sig)]
        row = {"scene": scene, "baseline": method, "signal": sig}
        for i, key in enumerate(METRICS):
            row[f"ours_{key}"] = percent_change(cbf[key], r[key])
            recomputed = percent_change(PAPER[("CBF-QP", sig)][i], PAPER[(method, sig)][i])
            printed = PAPER_PERCENT[(method, sig)][i]
            row[f"paper_recomputed_{key}"] = recomputed
            row[f"paper_printed_{key}"] = printed
            row[f"paper_consistent_{key}"] = bool(round(recomputed) == printed)
        out.append(row)
    return out


def paper_arithmetic() -> list[dict]:
    """The paper's percentage columns recomputed from its own cells (no simulation), via
    :func:`cbfkit.papers.amertet2025.tables.table_percent_changes` (the same check the errata page cites)."""
    from .tables import table_percent_changes

    out = []
    for tab in (PAPER_A_TABLE_1, PAPER_A_TABLE_2):
        for c, key in zip(table_percent_changes(tab), METRICS * len(tab.rows)):
            out.append({"baseline": tab.baseline, "signal": _SIGNAL_OF_ROW[c["row"]], "metric": key,
                        "cbf_qp": float(c["cbf"]), "baseline_value": float(c["baseline"]),
                        "recomputed_pct": c["computed_pct"], "printed_pct": c["printed_pct"],
                        "consistent": c["ok"]})
    return out


def _json_clean(v):
    if isinstance(v, float):
        return None if not np.isfinite(v) else round(v, 6)
    if isinstance(v, dict):
        return {k: _json_clean(x) for k, x in v.items()}
    return v


def rows(save_trajectories=None, scenes=(S1, S2), cfg: BaselineConfig = CONFIG) -> list[dict]:
    """One row per (scene, method, signal) with keys method, signal, settling_s, rise_s, error,
    clearance (min body clearance over runs, m), success (fraction), path_length (m),
    compute_ms_per_step, ``paper`` (the paper's values, or None for CBF-RRT) and, for RRT and
    AMPC, ``pct_change`` (CBF-QP over the baseline: ours, the paper's printed and recomputed %).
    Each metric also has ``<metric>_std`` (over seeds) and ``<metric>_undefined`` (runs where
    it is undefined, e.g. never settled). ``save_trajectories`` (folder or
    :class:`~cbfkit.papers.output.TrajectoryDir`) receives one ``t,X,Y,theta`` CSV per run."""
    from ..output import csv_text, save_files

    out, files = [], {}
    for scn in scenes:
        runs = run_scene(scn, cfg)
        trs = table_rows(scn, runs)
        pct = {(p["baseline"], p["signal"]): p for p in percent_rows(trs)}
        for r in trs:
            p = pct.get((r["method"], r["signal"]))
            if p is not None:   # % change of CBF-QP over this baseline: ours, paper printed, recomputed
                r["pct_change"] = {k: {"ours": p[f"ours_{k}"], "paper_printed": p[f"paper_printed_{k}"],
                                       "paper_recomputed": p[f"paper_recomputed_{k}"]} for k in METRICS}
        out.extend(trs)
        for r in runs:
            tag = f"amertet_{scn.name}_{r.method}" + ("" if r.seed is None else f"_seed{r.seed}")
            files[tag + ".csv"] = csv_text([r.sim.t, *r.sim.x.T], "t,X,Y,theta")
    save_files(save_trajectories, files)
    return [_json_clean(r) for r in out]


# --------------------------------------------------------------------------- text tables
_UNITS = {"position": "Position (m)", "velocity": "Velocity (m/s)", "control": "Control gain (J)"}


ERROR_FLOOR = 1e-3   # errors below this (m, m/s, m^2/s^2) count as zero: no % change of them


def _fmt_metric(key: str, v, std=None) -> str:
    """A table cell, ``.3f`` (with ``± std`` for RRT): an ``error`` below :data:`ERROR_FLOOR`
    (mean + std for RRT) is printed as the bound ``< 0.001``: its digits are set by the solver
    tolerances and round-off, not by the controller, and change from one CPU to another."""
    if key == "error" and v is not None and np.isfinite(v) and v + (std or 0.0) < ERROR_FLOOR:
        return f"< {ERROR_FLOOR:.3f}"
    return pm(v, std, ".3f")


_METRIC_NAMES = {"settling_s": "Ts [s]", "rise_s": "Tr [s]", "error": "error"}


def paper_table(rows: list[dict], scene: str, baseline: str):
    """Paper A Table 1 (``baseline="RRT"``) or Table 2 (``"AMPC"``), one row per signal and
    metric: ours beside the paper's for both methods, then the % change of CBF-QP over the
    baseline (ours, the paper's printed value, the value recomputed from the paper's own cells,
    and whether printed and recomputed agree).

    One format per column: our cells ``.3f`` (an ``error`` below :data:`ERROR_FLOOR` is the
    bound ``< 0.001``: its digits are round-off), our % change ``.1f``, the recomputed % ``.2f``,
    the paper's cells as printed. Our % change of an error cell is ``~0`` when both of our
    errors are below the floor and ``n/a`` when only the baseline's is. RRT cells are mean ±
    std over the seeds; a baseline with one run (AMPC, deterministic) has no std.
    Returns a :class:`cbfkit.tables.Table` (a captioned table in the book, text elsewhere).
    """
    from ...tables import Column, table

    by = {(r["scene"], r["method"], r["signal"]): r for r in rows}
    out = []
    for sig in SIGNALS:
        c, b = by[(scene, "CBF-QP", sig)], by[(scene, baseline, sig)]
        pc, pb = PAPER[("CBF-QP", sig)], PAPER[(baseline, sig)]
        for i, key in enumerate(METRICS):
            ours = percent_change(c[key], b[key]) if np.isfinite(c[key]) and np.isfinite(b[key]) else float("nan")
            rec = percent_change(pc[i], pb[i])
            printed = PAPER_PERCENT[(baseline, sig)][i]
            if key == "error" and max(abs(c[key]), abs(b[key])) < ERROR_FLOOR:
                mine = "~0"          # both converged: a percentage would measure round-off
            elif key == "error" and abs(b[key]) < ERROR_FLOOR:
                mine = "n/a"         # baseline converged, CBF-QP not: % of a round-off number
            else:
                mine = pm(ours, None, ".1f")
            out.append({"signal": _UNITS[sig] if i == 0 else "", "metric": _METRIC_NAMES[key],
                        "cbf": _fmt_metric(key, c[key], c[key + "_std"]), "cbf_paper": f"{pc[i]:g}",
                        "base": _fmt_metric(key, b[key], b[key + "_std"]), "base_paper": f"{pb[i]:g}",
                        "pct": mine, "pct_printed": printed, "pct_rec": f"{rec:.2f}",
                        "ok": round(rec) == printed})
    runs = by[(scene, baseline, "position")]["runs"]
    table_no = 1 if baseline == "RRT" else 2
    spread = (f"{baseline} ours: mean ± std over {runs} seeds" if runs > 1 else
              f"{baseline} ours: one deterministic run, n = 1, no std")
    cols = [Column("signal", "signal"), Column("metric", "metric"),
            Column("cbf", "CBF-QP ours", align="right"), Column("cbf_paper", "CBF-QP paper", align="right"),
            Column("base", f"{baseline} ours", align="right"),
            Column("base_paper", f"{baseline} paper", align="right"),
            Column("pct", "% ours", align="right"), Column("pct_printed", "% paper"),
            Column("pct_rec", "% recomputed", align="right"), Column("ok", "✓")]
    return table(out, cols, name=f"tab-ch09-{scene.lower()}-{baseline.lower()}",
                 caption=f"Paper A Table {table_no}, scene {scene}: CBF-QP vs {baseline}, ours beside the "
                         f"paper's ({spread}; % = change of CBF-QP over {baseline}; "
                         f"✓ = the paper's printed % equals its recomputed value)")


def table_text(rows: list[dict], scene: str, baseline: str) -> str:
    """:func:`paper_table` as plain text."""
    return paper_table(rows, scene, baseline).text()


def summary_table(rows: list[dict], scene: str, *, timing: bool = False, caption: str | None = None,
                  name: str | None = None):
    """Success rate, minimum and mean body clearance (m), executed path length (m) per method;
    with ``timing``, controller ms per step and planning ms (wall clock, machine dependent).
    Returns a :class:`cbfkit.tables.Table`."""
    from ...tables import Column, table

    by = {(r["scene"], r["method"]): r for r in rows if r["signal"] == "position"}
    out = [{"method": m, "runs": r["runs"], "success": r["success"], "clearance": r["clearance"],
            "clearance_mean": r["clearance_mean"],
            "path": pm(r["path_length"], r["path_length_std"], ".2f"),
            "ms": r["compute_ms_per_step"], "plan": r["plan_ms"]}
           for m in METHODS if (r := by.get((scene, m))) is not None]
    cols = [Column("method", "method"), Column("runs", "runs", "d"), Column("success", "success", ".0%"),
            Column("clearance", "min clear. [m]", ".4f"), Column("clearance_mean", "mean clear. [m]", ".4f"),
            Column("path", "path [m]", align="right")]
    if timing:
        cols += [Column("ms", "ms/step", ".2f"), Column("plan", "plan ms", ".1f")]
    return table(out, cols, caption=caption or f"Scene {scene}: success, body clearance and path length",
                 name=name)


def summary_text(rows: list[dict], scene: str, *, timing: bool = False) -> str:
    """:func:`summary_table` as plain text, headed by the scene."""
    return f"{scene}\n" + summary_table(rows, scene, timing=timing).text()
