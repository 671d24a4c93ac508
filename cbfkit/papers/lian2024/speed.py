"""Paper B's reproduction mode against the DCBF MPC: per-step wall time in one run.

Used by chapter 3 and ``scripts/bench_mpc.py``; the ratios are measured against the published
formulation (:mod:`cbfkit.papers.lian2024.published_mpc`) in the same run.
"""
from __future__ import annotations

import numpy as np

from ...mpc.dcbf import (_fast_solver, _verdict_of, obstacle_centers, obstacle_radii, run_dcbf_mpc,
                         trajectory_difference)
from .published_mpc import run_paper_mpc
from .scenario import CASE1, CASE2


def speed_rows(cases=None, horizons=(10, 20), gamma: float = 0.2, *, slow: bool = True,
               sqp: bool = True, max_steps: int | None = None) -> list[dict]:
    """Per-step wall time of paper B's reproduction mode vs the DCBF MPC, measured in one run.

    For every scenario and horizon: ``paper`` = :func:`~cbfkit.papers.lian2024.published_mpc.run_paper_mpc` (MPC-CBF,
    a new solver and a zero initial guess at every step), ``dcbf_slow`` = :func:`cbfkit.mpc.dcbf.run_dcbf_mpc` with
    ``fast=False`` (a new solver every step, warm start), ``dcbf_fast`` (one parametric solver,
    built once: its build time is reported separately and in ``amortised_ms``) with IPOPT and,
    with ``sqp``, ``dcbf_fast_sqp`` (SQP + qpOASES, IPOPT fallback). Ratios are ``paper``
    median (min) over the mode's median (min). ``max_dx_vs_slow`` is the largest state
    difference from the slow DCBF trajectory (m, m/s; case 1 up to its mirror symmetry).
    ``max_steps`` truncates every run (same steps for all modes, e.g. to keep a notebook short).
    Timings depend on the machine and its load; nothing here is asserted in tests.
    """
    cases = (CASE1, CASE2) if cases is None else cases
    out = []
    for scn in cases:
        radii = obstacle_radii(scn)
        for N in horizons:
            kw = {} if max_steps is None else {"max_steps": max_steps}
            pr = run_paper_mpc(scn, "mpc_cbf", N, gamma, **kw)
            pms = np.asarray(pr.solve_time_s) * 1e3
            pc = obstacle_centers(scn, 0, len(pr.x))
            if pr.moving_centers is not None:
                pc[1] = pr.moving_centers
            runs = [("paper", pms, 0.0, pr.steps, pr.status, _verdict_of(scn, pr.x, pc, radii))]
            _fast_solver.cache_clear()
            fr = run_dcbf_mpc(scn, N, gamma, **kw)
            qr = run_dcbf_mpc(scn, N, gamma, solver="sqp", **kw) if sqp else None
            sr = run_dcbf_mpc(scn, N, gamma, fast=False, **kw) if slow else None
            if sr is not None:
                runs.append(("dcbf_slow", sr.solve_ms, 0.0, sr.steps, sr.status,
                             _verdict_of(scn, sr.x, sr.centers, sr.radii)))
            runs.append(("dcbf_fast", fr.solve_ms, fr.build_ms, fr.steps, fr.status,
                         _verdict_of(scn, fr.x, fr.centers, fr.radii)))
            if qr is not None:
                runs.append(("dcbf_fast_sqp", qr.solve_ms, qr.build_ms, qr.steps, qr.status,
                             _verdict_of(scn, qr.x, qr.centers, qr.radii)))
            ref = sr if sr is not None else fr
            xs = {"dcbf_slow": None if sr is None else sr.x, "dcbf_fast": fr.x,
                  "dcbf_fast_sqp": None if qr is None else qr.x}
            for mode, ms, build, steps, status, (mc, v) in runs:
                dx = None
                if mode != "paper" and (mode != "dcbf_slow" or sr is not None):
                    dx = trajectory_difference(xs[mode], ref.x, symmetric=scn.case == 1)
                out.append({
                    "case": scn.case, "N": N, "gamma": gamma, "mode": mode, "steps": int(steps),
                    "ms_median": round(float(np.median(ms)), 3), "ms_min": round(float(np.min(ms)), 3),
                    "build_ms": round(build, 1),
                    "amortised_ms": round(float((np.sum(ms) + build) / len(ms)), 3),
                    "ratio_median": round(float(np.median(pms) / np.median(ms)), 2),
                    "ratio_min": round(float(np.min(pms) / np.min(ms)), 2),
                    "min_clearance": round(mc, 6), "verdict": v, "status": status,
                    "max_dx_vs_slow": dx if sr is not None else None,
                })
    return out
