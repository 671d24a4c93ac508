"""Paper B's scenarios with corrected formulations (issue 3, section 4).

Tables (same columns as the ``lian`` experiment, plus ``status``):

* ``I-dcbf``   case 1, DCBF MPC, N in (5, 9, 13, 20), gamma = 0.5   (horizon sweep, cf. Table I)
* ``II-dcbf``  case 1, DCBF MPC, N = 10, gamma in (0.2, 0.5, 0.7, 0.9) (cf. Table II)
* ``III-dcbf`` case 2, DCBF MPC, N in (5, 8, 13, 20), gamma = 0.5   (cf. Table III)
* ``IV-dcbf``  case 2, DCBF MPC, N = 10, gamma sweep                 (cf. Table IV)
* ``II-stop``, ``IV-stop``  the same gamma sweeps with the terminal constraint v(X_N) = 0
* ``V-hocbf``  cases 1 and 2, LQR + HOCBF CBF-QP, (a1, a2) in GAINS; case 1 starts
  :data:`SYMMETRY_OFFSET` off the symmetry line (see there)

:func:`between_rows` re-runs every DCBF MPC row with the inter-sample rows
(``run_dcbf_mpc(..., between_samples=True)``) and puts both runs side by side, with the
minimum clearance at the samples and between them (chapter 3, safety between samples).

``total_cost`` is paper B's accounting (sum of the optimal MPC objectives) for the MPC rows and
``None`` for the CBF-QP (it has no horizon objective); ``closed_loop_cost`` is, for every row,
``sum_j (x_j - x_g)'Q(x_j - x_g) + u_j'R u_j`` over the applied steps, which is comparable
across methods. ``paper`` is the published row of the same case and N / gamma when one exists.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from ...errors import CbfkitError
from ...hocbf import run_hocbf_qp
from ...metrics import disk_clearance, verdict
from ...mpc.dcbf import run_dcbf_mpc
from .scenario import CASE1, CASE2, PAPER_ROWS, LianScenario

GAMMAS = (0.2, 0.5, 0.7, 0.9)
HORIZONS = {1: (5, 9, 13, 20), 2: (5, 8, 13, 20)}
GAMMA_SWEEP_N = 10
HORIZON_SWEEP_GAMMA = 0.5
GAINS = ((0.5, 0.5), (1.0, 1.0), (2.0, 2.0), (4.0, 4.0))
_ROMAN = {1: ("I", "II"), 2: ("III", "IV")}
#: m. Case 1's start, goal and static centre lie on the line ``x = y``, which the LQR nominal
#: follows straight into the boundary equilibrium of the HOCBF CBF-QP. From the exact start
#: the robot stalls there until round-off (about 1e-16 m) pushes it off the line, so its
#: exit time and closest approach depend on the CPU and even on the run (chapter 3 measures
#: about 1.3 s more per tenfold smaller offset). The case-1 ``V-hocbf`` rows therefore start
#: this far off the line, perpendicular to it: far above round-off, far below any tolerance.
SYMMETRY_OFFSET = 1e-6


def specs() -> list[tuple]:
    """``(table, scenario, method, params)`` of every corrected row, in table order."""
    out = []
    for scn in (CASE1, CASE2):
        t_h, t_g = _ROMAN[scn.case]
        out += [(f"{t_h}-dcbf", scn, "dcbf_mpc", dict(N=N, gamma=HORIZON_SWEEP_GAMMA)) for N in HORIZONS[scn.case]]
        out += [(f"{t_g}-dcbf", scn, "dcbf_mpc", dict(N=GAMMA_SWEEP_N, gamma=g)) for g in GAMMAS]
    for scn in (CASE1, CASE2):
        t_g = _ROMAN[scn.case][1]
        out += [(f"{t_g}-stop", scn, "dcbf_mpc_stop", dict(N=GAMMA_SWEEP_N, gamma=g)) for g in GAMMAS]
    for scn in (CASE1, CASE2):
        off = SYMMETRY_OFFSET if scn.case == 1 else 0.0
        out += [("V-hocbf", scn, "hocbf_qp", dict(a1=a1, a2=a2, offset=off)) for a1, a2 in GAINS]
    return out


def offset_start(scn: LianScenario, offset: float) -> LianScenario:
    """``scn`` with its start moved ``offset`` (m) perpendicular to the diagonal ``x = y``,
    towards ``(+1, -1)``; ``offset = 0`` returns ``scn`` unchanged."""
    if offset == 0.0:
        return scn
    x, y, vx, vy = scn.start
    d = offset / np.sqrt(2.0)
    return replace(scn, start=(x + d, y - d, vx, vy))


def run_spec(scn: LianScenario, method: str, params: dict):
    """Run one row's controller; returns its :class:`~cbfkit.sim.Trajectory`."""
    if method == "dcbf_mpc":
        return run_dcbf_mpc(scn, params["N"], params["gamma"])
    if method == "dcbf_mpc_stop":
        return run_dcbf_mpc(scn, params["N"], params["gamma"], terminal="stop")
    if method == "hocbf_qp":
        return run_hocbf_qp(offset_start(scn, params.get("offset", 0.0)), params["a1"], params["a2"])
    raise CbfkitError(f"method must be 'dcbf_mpc', 'dcbf_mpc_stop' or 'hocbf_qp', got {method!r}")


def run_between(scn: LianScenario, method: str, params: dict):
    """A DCBF MPC row (``method`` ``"dcbf_mpc"`` or ``"dcbf_mpc_stop"``) re-run with the
    inter-sample rows (``between_samples=True``)."""
    if method not in ("dcbf_mpc", "dcbf_mpc_stop"):
        raise CbfkitError(f"method must be 'dcbf_mpc' or 'dcbf_mpc_stop', got {method!r}")
    return run_dcbf_mpc(scn, params["N"], params["gamma"], between_samples=True,
                        terminal="stop" if method == "dcbf_mpc_stop" else "none")


def _clearances(run) -> tuple[float, float]:
    """``(at the samples, between them)``: the run's smallest clearance over all obstacles (m)."""
    cb = run.info["clearance_between"]
    return float(run.clearance.min()), float(cb.min()) if cb.size else float("inf")


def between_rows(runs: list | None = None) -> list[dict]:
    """Every DCBF MPC row of :func:`run_all` (``runs`` reuses its output) beside the same row
    with ``between_samples=True``: steps, status, the smallest clearance at the samples and
    between them (exact, :func:`cbfkit.mpc.dcbf.segment_min_h`) and the verdict on the
    smaller of the two (m), for both runs."""
    runs = run_all() if runs is None else runs
    out = []
    for table, scn, method, params, run in runs:
        if not method.startswith("dcbf"):
            continue
        new = run_between(scn, method, params)
        r = {"table": table, "case": scn.case, "N": params["N"], "gamma": params["gamma"],
             "terminal": run.info["terminal"]}
        for tag, x in (("old", run), ("new", new)):
            cs, cb = _clearances(x)
            r.update({f"steps_{tag}": int(x.steps), f"status_{tag}": x.status,
                      f"cl_samples_{tag}": cs, f"cl_between_{tag}": cb,
                      f"verdict_{tag}": verdict(min(cs, cb))})
        out.append(r)
    return out


def run_all() -> list[tuple]:
    """``(table, scenario, method, params, run)`` for every row (about a minute)."""
    return [(t, scn, m, p, run_spec(scn, m, p)) for t, scn, m, p in specs()]


def closed_loop_cost(scn: LianScenario, x: np.ndarray, u: np.ndarray) -> float:
    """``sum_j (x_j - x_g)' Q (x_j - x_g) + u_j' R u_j`` over the ``len(u)`` applied steps."""
    e = x[: len(u)] - np.asarray(scn.goal)
    return float(np.sum(e**2 * np.asarray(scn.Q)) + np.sum(u**2 * np.asarray(scn.R)))


def _paper(scn, method, params):
    for tab, case, meth, N, g, t, cost, v in PAPER_ROWS:
        if case != scn.case:
            continue
        if method.startswith("dcbf") and "gamma" in params and params["N"] == GAMMA_SWEEP_N \
                and meth == "mpc_cbf" and g == params["gamma"]:
            return {"table": tab, "time_s": t, "total_cost": cost, "verdict": v}
        if method == "dcbf_mpc" and meth == "mpc_dc" and N == params["N"] and params["N"] != GAMMA_SWEEP_N:
            return {"table": tab, "time_s": t, "total_cost": cost, "verdict": v}
    return None


def row(table: str, scn: LianScenario, method: str, params: dict, run) -> dict:
    """One JSON-serialisable row (keys as the ``lian`` experiment, plus status/a1/a2/...)."""
    # clearance of x_j from each obstacle at the same sample j (run.centers[:, j])
    clear = [disk_clearance(run.x[:, :2], run.centers[j], run.radii[j]) for j in range(len(run.radii))]
    cs = float(clear[0].min())
    cm = float(clear[1].min()) if scn.moving is not None else None
    is_mpc = "total_cost" in run.info
    return {
        "table": table, "case": scn.case, "method": method,
        "N": params.get("N"), "gamma": params.get("gamma"),
        "a1": params.get("a1"), "a2": params.get("a2"), "start_offset_m": params.get("offset"),
        "steps": int(run.steps), "time_s": float(run.time_s),
        "total_cost": round(float(run.total_cost), 1) if is_mpc else None,
        "closed_loop_cost": round(closed_loop_cost(scn, run.x, run.u), 1),
        "min_clearance_static": round(cs, 9),
        "min_clearance_moving": None if cm is None else round(cm, 9),
        "verdict": verdict(min(cs, cm) if cm is not None else cs),
        "status": run.status,
        "message": run.message,
        "paper": _paper(scn, method, params),
    }


def trajectory_name(scn: LianScenario, method: str, params: dict) -> str:
    """CSV name, e.g. ``case2_dcbf_mpc_N10_gamma0.7.csv`` or ``case1_hocbf_qp_a1_1.0_a2_1.0.csv``."""
    if method.startswith("dcbf"):
        return f"case{scn.case}_{method}_N{params['N']}_gamma{params['gamma']}.csv"
    return f"case{scn.case}_{method}_a1_{params['a1']}_a2_{params['a2']}.csv"


def trajectory_text(scn: LianScenario, run) -> str:
    """One line per sample from t = 0 (:func:`cbfkit.papers.lian2024.audit.states_csv_text`):
    t, x, y, vx, vy, ux, uy (empty where no input was applied), obstacle centres."""
    from .audit import states_csv_text

    centers = {"static": run.centers[0]}
    if scn.moving is not None:
        centers["moving"] = run.centers[1]
    return states_csv_text(scn.dt, run.x, run.u, centers)


def save_trajectory(path: str, scn: LianScenario, run) -> None:
    """Write :func:`trajectory_text` to ``path`` (atomically; an existing file is replaced)."""
    from ..output import write_text_atomic

    write_text_atomic(path, trajectory_text(scn, run), force=True)


def rows(save_trajectories=None, runs: list | None = None) -> list[dict]:
    """All corrected rows (see the module docstring); ``runs`` reuses :func:`run_all` output;
    ``save_trajectories`` (a folder or a :class:`~cbfkit.papers.output.TrajectoryDir`)
    receives one CSV per row."""
    from ..output import save_files

    runs = run_all() if runs is None else runs
    out, files = [], {}
    for table, scn, method, params, run in runs:
        out.append(row(table, scn, method, params, run))
        files[trajectory_name(scn, method, params)] = trajectory_text(scn, run)
    save_files(save_trajectories, files)
    return out
