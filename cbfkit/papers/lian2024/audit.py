"""Paper B (Lian 2024) Tables I-IV in reproduction mode, with a clearance audit.

Each published row is re-run with :func:`cbfkit.papers.lian2024.published_mpc.run_paper_mpc` and audited from its
closed-loop trajectory. Clearance is centre distance minus both radii (m). The moving
obstacle is paired with the state the way the simulation pairs them: ``x[i]`` (time
``i dt``, the ``X_1`` of solve ``i``) with ``m(i)``, the centre solve ``i`` used, which is
also the obstacle's position at time ``i dt`` (1 m/s, 0.1 m per step); ``x[0]`` with ``m(0)``.
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..._util import quiet_stdout
from ...metrics import disk_clearance, verdict
from ...sim import Trajectory
from .published_mpc import run_paper_mpc
from .scenario import CASE1, CASE2, PAPER_ROWS, LianScenario

DATA_DIR = Path(__file__).resolve().parents[2] / "data"   # cbfkit/data (package data)
"""Package data: results of ``make sensitivity`` (installed with the package, also on Colab)."""

PAPER_VERDICTS = {"barely": "barely", "yes": "avoided", "no": "collision"}
"""The paper's "Collision Avoidance" column: *Barely* (Table I), check mark, cross."""


def sensitivity_csv() -> Path:
    """The stored ``make sensitivity`` table for the newest CasADi, ``lian_sensitivity_casadi<version>.csv``.

    Read from the package data (:data:`DATA_DIR`), so it does not depend on the working
    directory. Raises FileNotFoundError if no table is stored.
    """
    def version(p: Path) -> tuple[int, ...]:
        return tuple(int(k) for k in re.findall(r"\d+", p.stem.removeprefix("lian_sensitivity_casadi")))

    files = sorted(DATA_DIR.glob("lian_sensitivity_casadi*.csv"), key=version)
    if not files:
        raise FileNotFoundError(f"no lian_sensitivity_casadi*.csv in {DATA_DIR}; run make sensitivity")
    return files[-1]


def scenario(case: int) -> LianScenario:
    """``CASE1`` or ``CASE2``."""
    return CASE1 if case == 1 else CASE2


def clearances(run: Trajectory, scn: LianScenario) -> tuple[np.ndarray, np.ndarray | None]:
    """Clearance (m) to the static and to the moving obstacle at every state ``x[i]``.

    Returns ``(static (T+1,), moving (T+1,) or None)``; moving uses ``m(i)`` for ``x[i]``.
    """
    p = run.x[:, :2]
    s = scn.static
    cs = disk_clearance(p, (s.cx, s.cy), s.r + scn.robot_radius)
    cm = None
    if scn.moving is not None:
        cm = disk_clearance(p, run.moving_centers, scn.moving.r + scn.robot_radius)
    return cs, cm


def clearance_solve_start(run: Trajectory, scn: LianScenario) -> np.ndarray | None:
    """Alternative pairing for the moving obstacle: ``X_0 = x[i-1]`` of solve ``i`` with ``m(i)``.

    Shape ``(T,)``; ``None`` without a moving obstacle. (Solve ``i`` constrains both
    ``X_0`` and ``X_1`` against ``m(i)``; this pairing is the one its k = 0 row checks.)
    """
    if scn.moving is None:
        return None
    return disk_clearance(run.x[:-1, :2], run.moving_centers[1:], scn.moving.r + scn.robot_radius)


def matches_paper(steps: int, total_cost: float, time_pub: float, cost_pub: float, dt: float = 0.1) -> bool:
    """Steps equal to ``time / dt`` and the cost equal after rounding to 6 significant digits."""
    return steps == round(time_pub / dt) and float(f"{total_cost:.6g}") == float(cost_pub)


def trajectory_name(case: int, method: str, N: int, gamma: float | None) -> str:
    """CSV name, e.g. ``case2_mpc_cbf_N10_gamma0.7.csv`` or ``case1_mpc_dc_N5.csv``."""
    g = "" if gamma is None else f"_gamma{gamma}"
    return f"case{case}_{method}_N{N}{g}.csv"


def write_states_csv(path: str, dt: float, x: np.ndarray, u: np.ndarray, centers: dict) -> None:
    """Write :func:`states_csv_text` to ``path`` (atomically, see
    :func:`cbfkit.papers.output.write_text_atomic`; an existing file is replaced)."""
    from ..output import write_text_atomic

    write_text_atomic(path, states_csv_text(dt, x, u, centers), force=True)


def states_csv_text(dt: float, x: np.ndarray, u: np.ndarray, centers: dict) -> str:
    """CSV ``t,x,y,vx,vy,ux,uy,<centre columns>``, one line per sample from ``t = 0``.

    x : ``(T+1, 4)`` states; u : ``(T', 2)`` inputs with ``T' <= T`` (lines without an applied
    input, at least the last, have empty ``ux, uy``); centers : name -> ``(T+1, 2)`` or ``(2,)``
    obstacle centres (m), written as ``<name>_cx, <name>_cy``.
    """
    x = np.asarray(x, dtype=float)
    n = len(x)
    u_full = np.full((n, 2), np.nan)
    u_full[: len(u)] = u
    cols = [np.arange(n) * dt, x[:, 0], x[:, 1], x[:, 2], x[:, 3], u_full[:, 0], u_full[:, 1]]
    head = ["t", "x", "y", "vx", "vy", "ux", "uy"]
    for name, c in centers.items():
        c = np.broadcast_to(np.asarray(c, dtype=float), (n, 2))
        cols += [c[:, 0], c[:, 1]]
        head += [f"{name}_cx", f"{name}_cy"]
    lines = [",".join(head)]
    for r in np.column_stack(cols):
        lines.append(",".join("" if np.isnan(v) else repr(float(v)) for v in r))
    return "\n".join(lines) + "\n"


def trajectory_text(run: Trajectory, scn: LianScenario) -> str:
    """CSV of a reproduction run (:func:`states_csv_text`): ``ux, uy`` on line ``i`` is the
    input applied from ``t_i`` to ``t_{i+1}``; the moving centre on line ``i`` is ``m(i)``
    (see module docstring)."""
    centers = {"static": (scn.static.cx, scn.static.cy)}
    if run.moving_centers is not None:
        centers["moving"] = run.moving_centers
    return states_csv_text(scn.dt, run.x, run.u, centers)


def row(table: str, case: int, method: str, N: int, gamma: float | None, run: Trajectory,
        paper: tuple[float, float, str]) -> dict:
    """The JSON row of issue 3's Interfaces (plus ``status``, ``message``, ``failed_solves``, ``matches_paper``)."""
    scn = scenario(case)
    cs, cm = clearances(run, scn)
    worst = float(cs.min()) if cm is None else float(min(cs.min(), cm.min()))
    t_pub, c_pub, v_pub = paper
    return {
        "table": table, "case": case, "method": method, "N": N, "gamma": gamma,
        "steps": run.steps, "time_s": run.time_s, "total_cost": run.total_cost,
        "min_clearance_static": round(float(cs.min()), 6),
        "min_clearance_moving": None if cm is None else round(float(cm.min()), 6),
        "verdict": verdict(worst),
        "paper": {"time_s": t_pub, "total_cost": c_pub, "verdict": PAPER_VERDICTS[v_pub]},
        "matches_paper": matches_paper(run.steps, run.total_cost, t_pub, c_pub, scn.dt),
        "status": run.status,
        "message": run.message,
        "failed_solves": run.n_failed,
        "max_model_defect": float(f"{model_defect(run, scn.dt).max():.3g}"),
    }


def _run_spec(spec) -> Trajectory:
    scn, method, N, gamma = spec
    return run_paper_mpc(scn, method, N, gamma)


_WORKER_QUIET = []   # the worker's quiet_stdout context, entered once and never left


def _quiet() -> None:
    """Worker initialiser: silence IPOPT's banner for the worker's lifetime (CasADi routes it
    to ``sys.stdout``, and a forked Jupyter kernel's ``sys.stdout`` still writes into the
    notebook cell)."""
    _WORKER_QUIET.append(quiet_stdout())
    _WORKER_QUIET[-1].__enter__()


def run_specs(specs, processes: int = 1) -> list[Trajectory]:
    """Run ``[(scn, method, N, gamma), ...]`` with :func:`run_paper_mpc`, in order.

    ``processes > 1`` uses worker processes (fork); every run is a deterministic function
    of its own inputs (a fresh solver per step), so the results are identical to a serial
    run. Larger horizons and case II are started first so the workers finish together.
    """
    specs = list(specs)
    if processes <= 1 or len(specs) < 2:
        return [_run_spec(sp) for sp in specs]
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    weight = lambda j: -(specs[j][2] + 5) * (2 if specs[j][0].moving is not None else 1)  # noqa: E731
    order = sorted(range(len(specs)), key=weight)
    with ProcessPoolExecutor(processes, mp_context=mp.get_context("fork"), initializer=_quiet) as ex:
        res = dict(zip(order, ex.map(_run_spec, [specs[j] for j in order])))
    return [res[j] for j in range(len(specs))]


def paper_specs(selection=None) -> list[tuple]:
    """``(scn, method, N, gamma)`` of the published rows (all, or the indices in ``selection``)."""
    idx = range(len(PAPER_ROWS)) if selection is None else selection
    return [(scenario(PAPER_ROWS[j][1]),) + tuple(PAPER_ROWS[j][2:5]) for j in idx]


def run_rows(selection=None, processes: int = 1) -> list[tuple[tuple, Trajectory]]:
    """Run the published rows (all, or the indices in ``selection``) -> ``[(paper_row, run)]``."""
    idx = list(range(len(PAPER_ROWS)) if selection is None else selection)
    return list(zip([PAPER_ROWS[j] for j in idx], run_specs(paper_specs(idx), processes)))


def rows_from_runs(runs, save_trajectories=None) -> list[dict]:
    """Table rows from :func:`run_rows` output; ``save_trajectories`` (a folder or a
    :class:`~cbfkit.papers.output.TrajectoryDir`) receives one CSV per row."""
    from ..output import save_files

    out, files = [], {}
    for pr, run in runs:
        table, case, method, N, gamma, t_pub, c_pub, v_pub = pr
        out.append(row(table, case, method, N, gamma, run, (t_pub, c_pub, v_pub)))
        files[trajectory_name(case, method, N, gamma)] = trajectory_text(run, scenario(case))
    save_files(save_trajectories, files)
    return out


def rows(save_trajectories=None) -> list[dict]:
    """All 16 rows of Tables I-IV (about 2-4 minutes on one core); stdout is silenced so
    IPOPT's one-time banner does not corrupt the JSON lines of ``python -m cbfkit reproduce lian --json``."""
    with quiet_stdout():
        runs = run_rows()
    return rows_from_runs(runs, save_trajectories)


def translated(scn: LianScenario, d) -> LianScenario:
    """The same scene moved by the constant offset ``d = (dx, dy)`` (m): start, goal, obstacles.

    The dynamics, the cost (a function of ``x - x_g``) and every distance are unchanged, so
    a translation-invariant controller gives the same trajectory shifted by ``d``.
    """
    import dataclasses

    dx, dy = float(d[0]), float(d[1])
    sh = lambda s: (s[0] + dx, s[1] + dy) + tuple(s[2:])  # noqa: E731
    static = dataclasses.replace(scn.static, cx=scn.static.cx + dx, cy=scn.static.cy + dy)
    moving = None
    if scn.moving is not None:
        m = scn.moving
        moving = dataclasses.replace(m, x_lo=m.x_lo + dx, x_hi=m.x_hi + dx, y=m.y + dy)
    return dataclasses.replace(scn, static=static, moving=moving, start=sh(scn.start), goal=sh(scn.goal))


def intersample_path(run: Trajectory, dt: float = 0.1, n_sub: int = 50) -> tuple[np.ndarray, np.ndarray]:
    """Positions along the continuous ZOH path: ``p_i + v_i s + u_i s^2 / 2`` for ``s`` in [0, dt).

    Returns ``(t (T n_sub + 1,), P (T n_sub + 1, 2))``, ending with the last sample.
    """
    T = run.steps
    s = np.linspace(0.0, dt, n_sub, endpoint=False)
    p0, v0, u = run.x[:-1, None, :2], run.x[:-1, None, 2:], run.u[:, None, :]
    P = (p0 + v0 * s[None, :, None] + 0.5 * u * s[None, :, None] ** 2).reshape(-1, 2)
    P = np.vstack([P, run.x[-1, :2]])
    t = np.append((np.arange(T)[:, None] * dt + s[None, :]).ravel(), T * dt)
    return t, P


def model_defect(run: Trajectory, dt: float = 0.1) -> np.ndarray:
    """``||x[i+1] - (A_d x[i] + B_d u[i])||_2`` per step, shape ``(T,)``.

    Zero to round-off when the solve succeeded; after an infeasible solve the applied ``X_1``
    is IPOPT's last iterate, which need not satisfy the dynamics: the closed loop then jumps.
    """
    from .published_mpc import paper_matrices

    A, B = paper_matrices(dt)
    return np.linalg.norm(run.x[1:] - (run.x[:-1] @ A.T + run.u @ B.T), axis=1)


def intersample_clearance(run: Trajectory, scn: LianScenario, n_sub: int = 50,
                          defect_tol: float | None = 1e-6):
    """Clearance (m) along the continuous path between samples (ZOH double integrator).

    The moving centre goes linearly from ``m(i)`` to ``m(i+1)`` (1 m/s) between samples.
    Steps whose :func:`model_defect` exceeds ``defect_tol`` have no continuous path that
    ends at ``x[i+1]``; their points are NaN (use ``np.nanmin``). Returns
    ``(t (T n_sub + 1,), static, moving or None)``.
    """
    dt = scn.dt
    t, P = intersample_path(run, dt, n_sub)
    s = np.linspace(0.0, dt, n_sub, endpoint=False)
    st = scn.static
    cs = disk_clearance(P, (st.cx, st.cy), st.r + scn.robot_radius)
    cm = None
    if scn.moving is not None:
        c0, c1 = run.moving_centers[:-1, None, :], run.moving_centers[1:, None, :]
        C = (c0 + (c1 - c0) * (s / dt)[None, :, None]).reshape(-1, 2)
        C = np.vstack([C, run.moving_centers[-1]])
        cm = disk_clearance(P, C, scn.moving.r + scn.robot_radius)
    if defect_tol is not None:
        bad = np.append(np.repeat(model_defect(run, dt) > defect_tol, n_sub), False)
        cs = np.where(bad, np.nan, cs)
        cm = None if cm is None else np.where(bad, np.nan, cm)
    return t, cs, cm


def animation_clearance(run: Trajectory, scn: LianScenario) -> np.ndarray | None:
    """Clearance (m) to the moving obstacle as the author's animation draws it.

    Frame ``f`` shows the robot at ``x[f+1]`` and the obstacle at
    :func:`cbfkit.papers.lian2024.scenario.animation_center` ``(f)`` (2 m/s instead of 1 m/s).
    Shape ``(T,)``; ``None`` without a moving obstacle.
    """
    from .scenario import animation_center

    if scn.moving is None:
        return None
    C = np.array([animation_center(f) for f in range(run.steps)])
    return disk_clearance(run.x[1:, :2], C, scn.moving.r + scn.robot_radius)


def code_cbf_row(p, p_next, centre, radius_sum: float, gamma: float) -> float:
    """The published MPC-CBF row ``2(p - c) . p_next + gamma h(p)`` (m^2), ``h = |p-c|^2 - R^2``."""
    p, p_next, c = (np.asarray(v, dtype=float) for v in (p, p_next, centre))
    return float(2 * (p - c) @ p_next + gamma * ((p - c) @ (p - c) - radius_sum ** 2))


def dcbf_row(p, p_next, centre, radius_sum: float, gamma: float) -> float:
    """Discrete-time CBF row ``h(p_next) - h(p) + gamma h(p)`` (m^2) (Zeng et al. 2021)."""
    p, p_next, c = (np.asarray(v, dtype=float) for v in (p, p_next, centre))
    h = lambda q: (q - c) @ (q - c) - radius_sum ** 2  # noqa: E731
    return float(h(p_next) - h(p) + gamma * h(p))
