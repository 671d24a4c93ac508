#!/usr/bin/env python
"""Benchmark: the DCBF MPC real-time path (condensed SQP + DAQP) vs its reference path (IPOPT).

Issue 12: the corrected DCBF MPC of chapter 3 at <= 0.5 ms per closed-loop step with the
same verdicts and step counts as the reference path. Both paths run in this process on the
same rows (chapter 3's gamma sweeps at N = 10, the N = 20 horizon row and a terminal "stop"
row); the reference is ``run_dcbf_mpc(..., solver="ipopt")`` (one parametric IPOPT solver,
warm-started); both paths' solvers are built (a 2-step run each) outside the timing.

Timing rule (the same for both paths): each path's closed loop runs ``REPEATS`` = 3 times
(interleaved: ours, reference, ours, ...). A run is deterministic, and the repeats are
asserted to agree exactly in steps, status and trajectory; so step ``j`` is the same work in
every repeat and the other processes of a shared machine can only add to its time. The
figure per step is therefore the least CPU time over the repeats (Python's ``timeit`` rule),
and a row reports the mean and the median over steps of those per-step minima, for ours and
for the baseline alike (every record's name says "min of 3 repeats per step"). CPU rather
than wall time (the runs' ``solve_cpu_ms``; every step, the IPOPT re-solves of failed
real-time steps included) because on a loaded machine the wall time of a 0.3 ms step is
mostly other processes. Per row also: the mean without the step that ends an infeasible run
(there both paths spend 0.2-0.9 s in IPOPT's infeasibility detection and its retries, unless
the real-time path certifies the infeasibility itself), the wall median (per-step minima of
wall time), and whether steps, status and verdict agree; the table adds the real-time path's
run-ending step, its SQP iterations (median/max per step, an IPOPT re-solve counts IPOPT's)
and how many steps it re-solved with IPOPT. Writes ``_build/bench/mpc.json``.
``--table`` prints instead paper B's reproduction mode against the DCBF paths
(:func:`cbfkit.papers.lian2024.speed.speed_rows`, issue 3).

    .venv/bin/python scripts/bench_mpc.py [--quick] [--table [--gamma 0.2] [--max-steps K] ...]
"""
from __future__ import annotations

import argparse
import re
import time

import numpy as np

from _benchlib import record, write
from cbfkit.tables import text as table_text
from cbfkit.mpc.dcbf import _verdict_of, run_dcbf_mpc
from cbfkit.papers.lian2024.speed import speed_rows
from cbfkit.papers.lian2024.scenario import CASE1, CASE2

TARGET_MS = 0.5
IDLE_S = 0.3
"""Pause (s) before each timed run: after a BLAS call that used its worker threads, OpenBLAS
keeps them spinning for about 0.1 s, and that CPU (process CPU time counts every thread) would
otherwise be charged to the first steps of the next run, whichever path it is."""
REPEATS = 3
"""Closed-loop runs per path and row; a step's figure is its least time over them."""
FALLBACKS = re.compile(r"(\d+) step\(s\) re-solved by IPOPT")


def step_min(runs, field: str) -> np.ndarray:
    """Per closed-loop step, the least of ``run.info[field]`` (ms) over the repeated ``runs``."""
    return np.min(np.array([r.info[field] for r in runs]), axis=0)


def rt_rows(quick: bool) -> list[dict]:
    if quick:
        rows = [(CASE2, 10, 0.2, "none")]
    else:
        rows = [(scn, 10, g, "none") for scn in (CASE1, CASE2) for g in (0.2, 0.5, 0.7, 0.9)]
        rows += [(CASE2, 20, 0.5, "none"), (CASE2, 10, 0.5, "stop")]
    out, table = [], []
    for scn, N, g, term in rows:
        for solver in ("ipopt", "rt"):                                       # build outside the timing
            run_dcbf_mpc(scn, N, g, terminal=term, max_steps=2, solver=solver)
        label = f"case {scn.case} N={N} gamma={g}" + (" stop" if term == "stop" else "")
        runs = {"rt": [], "ipopt": []}
        for _ in range(REPEATS):
            for solver in ("rt", "ipopt"):
                time.sleep(IDLE_S)
                runs[solver].append(run_dcbf_mpc(scn, N, g, terminal=term, solver=solver))
        for solver, rs in runs.items():                                      # deterministic repeats
            if any((r.steps, r.status) != (rs[0].steps, rs[0].status) or not np.array_equal(r.x, rs[0].x)
                   for r in rs[1:]):
                raise SystemExit(f"bench_mpc: the {solver} path's {REPEATS} runs differ on {label}")
        rt, ref = runs["rt"][0], runs["ipopt"][0]
        same = (rt.steps == ref.steps and rt.status == ref.status
                and _verdict_of(scn, rt.x, rt.centers, rt.radii)[1] == _verdict_of(scn, ref.x, ref.centers, ref.radii)[1])
        cut = (lambda a: a[:-1]) if ref.status != "completed" else (lambda a: a)     # the run-ending failed step
        rc, fc = step_min(runs["rt"], "solve_cpu_ms"), step_min(runs["ipopt"], "solve_cpu_ms")
        rw, fw = step_min(runs["rt"], "solve_ms"), step_min(runs["ipopt"], "solve_ms")
        table.append({"row": label, "steps": ref.steps, "status": ref.status, "same_verdict_steps": same,
                      "ref_cpu_mean_ms": round(float(np.mean(fc)), 3), "rt_cpu_mean_ms": round(float(np.mean(rc)), 3),
                      "rt_cpu_mean_before_end_ms": round(float(np.mean(cut(rc))), 3),
                      "rt_cpu_median_ms": round(float(np.median(rc)), 3),
                      "rt_wall_median_ms": round(float(np.median(rw)), 3),
                      "rt_cpu_end_step_ms": round(float(rc[-1]), 3),
                      "rt_sqp_iter_median_max": f"{int(np.median(rt.iterations))}/{int(np.max(rt.iterations))}",
                      "rt_ipopt_fallbacks": int(m.group(1)) if (m := FALLBACKS.search(rt.message)) else 0,
                      "rt_message": rt.message})
        if not same:
            raise SystemExit(f"bench_mpc: real-time path differs from the reference on {label}")
        rule = f"min of {REPEATS} repeats per step"
        out.append(record(f"dcbf mpc real-time step, {label} (mean CPU over steps, {rule})", float(np.mean(rc)),
                          float(np.mean(fc)), "ms", TARGET_MS))
        if ref.status != "completed":
            out.append(record(f"dcbf mpc real-time step, {label} (mean CPU without the run-ending infeasible step, "
                              f"{rule})", float(np.mean(cut(rc))), float(np.mean(cut(fc))), "ms", TARGET_MS))
        out.append(record(f"dcbf mpc real-time step, {label} (median CPU, {rule})", float(np.median(rc)),
                          float(np.median(fc)), "ms", TARGET_MS))
        out.append(record(f"dcbf mpc real-time step, {label} (median wall, {rule})", float(np.median(rw)),
                          float(np.median(fw)), "ms", TARGET_MS))
    print(table_text(table))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one row (case 2, N = 10, gamma = 0.2)")
    ap.add_argument("--table", action="store_true", help="paper B's reproduction mode vs the DCBF paths")
    ap.add_argument("--gamma", type=float, default=0.2)
    ap.add_argument("--max-steps", type=int, default=None, help="truncate every run (--table)")
    ap.add_argument("--horizons", type=int, nargs="+", default=[10, 20])
    ap.add_argument("--cases", type=int, nargs="+", default=[1, 2], choices=[1, 2])
    ap.add_argument("--no-slow", action="store_true", help="skip the rebuild-every-step DCBF path")
    ap.add_argument("--no-sqp", action="store_true", help="skip the SQP (qpOASES) fast path")
    a = ap.parse_args()
    if not a.table:
        write("mpc", rt_rows(a.quick))
        return
    cases = [{1: CASE1, 2: CASE2}[c] for c in a.cases]
    rows = speed_rows(cases, tuple(a.horizons), a.gamma, slow=not a.no_slow, sqp=not a.no_sqp,
                      max_steps=a.max_steps)
    print(table_text(rows))
    for mode in ("dcbf_fast", "dcbf_fast_sqp"):
        fast = [r for r in rows if r["mode"] == mode]
        if fast:
            print(f"\n{mode} vs reproduction mode, median ms/step ratio:",
                  ", ".join(f"case {r['case']} N={r['N']}: {r['ratio_median']:.1f}x" for r in fast))


if __name__ == "__main__":
    main()
