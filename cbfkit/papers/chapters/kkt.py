"""Chapter 5: the closed-form CLF-CBF QP (paper A eqs. 34-50) checked against cvxpy (CLARABEL),
and the chapter's planar example (:class:`PlanarExample`).

``rows()`` builds deterministic random instances (6 families x m = 1, 2, 3), solves them
in closed form (one batched call per group) and with a parametrised cvxpy problem, and
returns one row per group plus a final ``all`` row: instances, cases hit, the largest
relative error against cvxpy where CLARABEL reported optimal, how many disagreements
exceed 1e-8 and how each is attributed by magnitudes (CLARABEL's point fails its own
certificate at the tolerance it was asked for, or the disagreement is within what that
tolerance allows; ours carries a duality-gap certificate at round-off), the largest KKT residual,
and the time per instance of the closed form (batched and one call per instance) against
cvxpy, with the ratios.
"""
from __future__ import annotations

import sys
import time
import warnings
from dataclasses import dataclass

import numpy as np

from ...errors import CbfkitError, as_array, check_positive, check_positive_fields
from ...clf_cbf import CLFCBFSolution, clf_cbf_qp
from ...analysis.qp_verification import (FAMILIES, REF_TOL, certificate, compare, kkt_residual,
                                         random_instances, solve_reference)
from ...sim import rk4_step

#: instances per (family, m) group: 6 families x 3 m x 560 = 10,080 instances
N_PER_GROUP = 560
MS = (1, 2, 3)


def _take(sol: CLFCBFSolution, i: int) -> CLFCBFSolution:
    return CLFCBFSolution(*(getattr(sol, f)[i] for f in ("u", "delta", "case", "lambda1", "lambda2", "status")))


def verify(n_per_group: int = N_PER_GROUP, families=FAMILIES, ms=MS, seed: int = 0,
           n_single: int = 200) -> tuple[list[dict], dict]:
    """Run the verification; returns ``(group_rows, totals)`` (see module docstring).

    ``n_single`` instances per group are also solved one call at a time to time the
    per-instance closed form.
    """
    rows, acc = [], dict(t_batch=0.0, t_single=0.0, n_single=0, t_cvx=0.0, n=0)
    allv = {k: [] for k in ("rel", "c1", "lam", "res", "gap", "inf", "beyond", "bcert", "within", "conv",
                            "case", "conf", "false")}
    for fam in families:
        for m in ms:
            data = random_instances(n_per_group, m, fam, seed)
            t0 = time.perf_counter()
            sol = clf_cbf_qp(*data)
            acc["t_batch"] += time.perf_counter() - t0
            k = min(n_single, n_per_group)
            t0 = time.perf_counter()
            for i in range(k):
                clf_cbf_qp(data.LfV[i], data.LgV[i], data.gamma_V[i], data.Lfh[i], data.Lgh[i],
                           data.alpha_h[i], data.p[i])
            acc["t_single"] += time.perf_counter() - t0
            acc["n_single"] += k
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")          # cvxpy "solution may be inaccurate"
                t0 = time.perf_counter()
                ref = solve_reference(data)
                acc["t_cvx"] += time.perf_counter() - t0
            acc["n"] += n_per_group
            cmp = compare(sol, data, ref)
            cert = certificate(sol.u, sol.delta, sol.lambda1, sol.lambda2, data)
            res = kkt_residual(sol, data)
            feas = sol.case > 0
            rel = cmp["rel_err"]
            big = np.nan_to_num(rel) > 1e-8
            row = {
                "family": fam, "m": m, "instances": n_per_group,
                "cases": {str(c): int((sol.case == c).sum()) for c in (1, 2, 3, 4)},
                "infeasible": int((~feas).sum()),
                "infeasible_confirmed": bool(cmp["infeasible_confirmed"].all()),
                "cvxpy_false_infeasible": int(cmp["ref_false_infeasible"].sum()),
                "cvxpy_optimal": int(cmp["converged"].sum()),
                "max_rel_err": float(np.nanmax(rel, initial=0.0)),
                "median_rel_err": float(np.nanmedian(rel)) if np.isfinite(rel).any() else 0.0,
                "n_rel_err_gt_1e-8": int(big.sum()),
                "n_gt_1e-8_cvxpy_beyond_tol": int((big & cmp["ref_beyond_tol"]).sum()),
                "n_gt_1e-8_within_tol": int((big & cmp["ref_within_tol"]).sum()),
                "max_case1_err": float(np.nanmax(cmp["case1_err"], initial=0.0)),
                "max_kkt_residual": float(res[feas].max(initial=0.0)),
                "max_duality_gap": float(cert["gap"][feas & (sol.case > 1)].max(initial=0.0)),
                "max_infeasibility": float(cert["infeasibility"][feas].max(initial=0.0)),
            }
            rows.append(row)
            allv["rel"].append(rel); allv["c1"].append(cmp["case1_err"])
            allv["lam"].append(cmp["lam_rel_err"]); allv["res"].append(res[feas])
            allv["gap"].append(cert["gap"][feas & (sol.case > 1)])
            allv["inf"].append(cert["infeasibility"][feas]); allv["beyond"].append(big & cmp["ref_beyond_tol"])
            allv["bcert"].append(np.maximum(cmp["ref_gap"], cmp["ref_infeasibility"])[big & cmp["ref_beyond_tol"]])
            allv["within"].append(big & cmp["ref_within_tol"])
            allv["conv"].append(cmp["converged"]); allv["case"].append(sol.case)
            allv["conf"].append(cmp["infeasible_confirmed"]); allv["false"].append(cmp["ref_false_infeasible"])
    cat = {k: np.concatenate(v) for k, v in allv.items()}
    rel = cat["rel"]
    big = np.nan_to_num(rel) > 1e-8
    t_cf = acc["t_batch"] / acc["n"]
    t_single = acc["t_single"] / max(acc["n_single"], 1)
    t_cvx = acc["t_cvx"] / acc["n"]
    totals = {
        "family": "all", "m": "1-3", "instances": int(acc["n"]),
        "cases": {str(c): int((cat["case"] == c).sum()) for c in (1, 2, 3, 4)},
        "infeasible": int((cat["case"] == 0).sum()),
        "infeasible_confirmed": bool(cat["conf"].all()),
        "cvxpy_false_infeasible": int(cat["false"].sum()),
        "cvxpy_optimal": int(cat["conv"].sum()),
        "max_rel_err": float(np.nanmax(rel, initial=0.0)),
        "median_rel_err": float(np.nanmedian(rel)),
        "n_rel_err_gt_1e-8": int(big.sum()),
        "n_gt_1e-8_cvxpy_beyond_tol": int(cat["beyond"].sum()),
        "n_gt_1e-8_within_tol": int(cat["within"].sum()),
        # how far CLARABEL's point misses its own certificate where that decides a disagreement
        "median_cvxpy_certificate_beyond_tol": float(np.median(cat["bcert"])) if cat["bcert"].size else 0.0,
        "max_case1_err": float(np.nanmax(cat["c1"], initial=0.0)),
        "max_kkt_residual": float(cat["res"].max(initial=0.0)),
        "max_duality_gap": float(cat["gap"].max(initial=0.0)),
        "max_infeasibility": float(cat["inf"].max(initial=0.0)),
        "max_lambda_rel_err": float(np.nanmax(cat["lam"], initial=0.0)),
        "t_closed_batched_us": t_cf * 1e6,
        "t_closed_single_us": t_single * 1e6,
        "t_cvxpy_us": t_cvx * 1e6,
        "ratio_cvxpy_over_batched": t_cvx / t_cf,
        "ratio_cvxpy_over_single": t_cvx / t_single,
    }
    return rows, totals


def _round(row: dict) -> dict:
    out = {}
    for k, v in row.items():
        out[k] = float(f"{v:.4g}") if isinstance(v, float) else v
    return out


def rows(save_trajectories: str | None = None, n_per_group: int = N_PER_GROUP) -> list[dict]:
    """Verification summary of the closed-form CLF-CBF QP (one row per family and m, then ``all``).

    Nothing is simulated, so ``save_trajectories`` must be ``None`` (``CbfkitError`` otherwise).
    """
    if save_trajectories is not None:
        raise CbfkitError("kkt writes no trajectories (nothing is simulated); drop --save-trajectories")
    group_rows, totals = verify(n_per_group)
    out = [_round(r) for r in group_rows] + [_round(totals)]
    t = totals
    print(f"CLF-CBF QP closed form vs cvxpy/CLARABEL: {t['instances']} instances, cases hit "
          f"{t['cases']}, infeasible {t['infeasible']} (cvxpy confirms: {t['infeasible_confirmed']}; "
          f"cvxpy wrongly infeasible on {t['cvxpy_false_infeasible']}); "
          f"max rel. error {t['max_rel_err']:.2e} (median {t['median_rel_err']:.1e}; "
          f"{t['n_rel_err_gt_1e-8']} > 1e-8: {t['n_gt_1e-8_cvxpy_beyond_tol']} where cvxpy's point fails "
          f"its own certificate at {REF_TOL:g}, {t['n_gt_1e-8_within_tol']} within what that tolerance "
          f"allows); max KKT residual {t['max_kkt_residual']:.1e}; "
          f"cvxpy / closed form time: {t['ratio_cvxpy_over_batched']:.0f}x batched, "
          f"{t['ratio_cvxpy_over_single']:.0f}x per call", file=sys.stderr, flush=True)
    return out


# --------------------------------------------------------------------------- planar example
@dataclass(frozen=True)
class PlanarExample:
    """Single integrator ``x' = w + u`` in the plane with one disk obstacle (chapter 5 example).

    ``V(x) = ||x - goal||^2`` (m^2), ``gamma(V) = gamma V``; ``h(x) = ||x - center||^2 - radius^2``
    (m^2), ``alpha(h) = alpha h``; ``w`` is a constant drift (m/s, "wind"; 0 = driftless).
    """

    goal: tuple[float, float] = (3.0, 0.0)
    center: tuple[float, float] = (0.0, 0.0)
    radius: float = 1.0
    gamma: float = 1.0
    alpha: float = 1.0
    p: float = 10.0
    wind: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self):
        check_positive_fields(self, "radius", "gamma", "alpha", "p")
        for name in ("goal", "center", "wind"):
            as_array(name, getattr(self, name), (2,))

    def qp(self, x) -> CLFCBFSolution:
        """CLF-CBF QP at positions ``x`` of shape ``(..., 2)`` (m)."""
        x = np.asarray(x, dtype=float)
        w = np.asarray(self.wind, dtype=float)
        e = x - np.asarray(self.goal)
        q = x - np.asarray(self.center)
        V = np.einsum("...i,...i->...", e, e)
        h = np.einsum("...i,...i->...", q, q) - self.radius**2
        return clf_cbf_qp(2 * e @ w, 2 * e, self.gamma * V, 2 * q @ w, 2 * q, self.alpha * h, self.p)

    def velocity(self, x) -> np.ndarray:
        """Closed-loop velocity ``w + u(x)`` (m/s), shape ``(..., 2)``; 0 where the QP is infeasible."""
        sol = self.qp(x)
        return np.where(sol.feasible[..., None], np.asarray(self.wind) + sol.u, 0.0)

    def paths(self, starts, t_final: float = 8.0, dt: float = 0.02) -> tuple[np.ndarray, np.ndarray]:
        """Closed-loop paths from ``starts`` ``(K, 2)`` by classical RK4 (QP solved at each stage).

        Returns ``(X, case)`` with ``X`` of shape ``(T+1, K, 2)`` (m) and the active case at each
        sample ``(T+1, K)``; all K paths are integrated together (one batched QP per stage).
        """
        check_positive("t_final", t_final)
        check_positive("dt", dt)
        x = np.array(as_array("starts", starts, (None, 2)))
        steps = int(round(t_final / dt))
        X = np.empty((steps + 1,) + x.shape)
        C = np.empty((steps + 1, x.shape[0]), int)
        X[0], C[0] = x, self.qp(x).case
        for k in range(steps):
            x = rk4_step(self.velocity, x, dt)
            X[k + 1], C[k + 1] = x, self.qp(x).case
        return X, C
