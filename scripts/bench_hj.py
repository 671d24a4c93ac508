#!/usr/bin/env python
"""Benchmark: HJ solve_avoid compiled once per (grid, dynamics) vs recompiling every call (issue 12).

Baseline (today's code before the cache, measured in the same run): ``hj_reachability.solve``
with a new value post-processor closed over ``l`` at every call, so JAX traces and compiles
the solver each time. Ours: :func:`cbfkit.reachability.solve_avoid`, second call on the same
grid and dynamics with another target function. Wall time (JAX is multi-threaded). Also
records the traces of the second call (target 0) and checks the values are bit-identical.

    .venv/bin/python scripts/bench_hj.py [--quick]
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from _benchlib import record, write
from cbfkit import reachability as R
from cbfkit.reachability import hj as RH  # noqa: E402  (its private cache counters)


def _direct(model, spec, l, horizon):
    import hj_reachability as hj
    import jax.numpy as jnp

    lj = jnp.asarray(l)
    settings = hj.SolverSettings.with_accuracy("medium", value_postprocessor=lambda t, v: jnp.minimum(v, lj))
    times = jnp.array([0.0, -(horizon - 0.5), -horizon])
    return np.asarray(hj.solve(settings, model.hj_dynamics, spec.to_hj(), times, lj, progress_bar=False))[-1]


def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="51 x 51 grid, 2 repeats (a few seconds)")
    a = ap.parse_args(argv)
    R.configure_jax(True)
    n, reps, horizon = (51, 2, 2.0) if a.quick else (101, 3, 3.0)
    spec = R.GridSpec((-2.0, -2.0), (2.0, 2.0), (n, n))
    X = spec.states()
    model = R.double_integrator_model(1.0)
    R.solve_avoid(model, spec, 1.0 - X[..., 0], horizon)          # first call: compiles
    ours, base, traces, same = [], [], [], True
    for k in range(reps):                                          # interleaved, new target each time
        l = (0.9 - 0.05 * k) - X[..., 0]
        n0 = RH.AVOID_TRACES[0]
        t0 = time.perf_counter()
        vf = R.solve_avoid(model, spec, l, horizon)
        ours.append(time.perf_counter() - t0)
        traces.append(RH.AVOID_TRACES[0] - n0)
        t0 = time.perf_counter()
        V = _direct(model, spec, l, horizon)
        base.append(time.perf_counter() - t0)
        same &= bool(np.array_equal(V, vf.values))
    if not same:
        raise SystemExit("bench_hj: cached and direct values differ")
    rows = [record(f"hj solve_avoid {n}x{n} double integrator, repeated call (wall, median)",
                   float(np.median(ours)), float(np.median(base)), "s"),
            record(f"hj solve_avoid {n}x{n} traces per repeated call (baseline: hj.solve with a new l)",
                   max(traces), 1.0, "traces", target=0.0)]
    print(f"values bit-identical to hj.solve in {reps} calls")
    write("hj", rows)
    return rows


if __name__ == "__main__":
    main()
