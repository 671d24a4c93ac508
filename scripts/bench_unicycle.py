#!/usr/bin/env python
"""Benchmark: the unicycle CBF-QP loop (wmr.run, 2000 steps, 5 obstacles) vs a minimal loop.

Issue 12: ``wmr.run`` within 2x of a minimal numpy + DAQP loop on the same scene (target
<= 0.25 s for 2000 steps). Measured in one run, order rotated every round, process CPU time,
best of the rounds: ``wmr.run`` with its default filter (``solver="planar"``: DAQP, one
relative row check per step, RK4 specialised to the unicycle), ``wmr.run(solver="osqp")``
and the minimal loop (same widened discs, rows, RK4 and zero-order hold, DAQP on the
2-variable QP, no checks). The trajectories are compared too. Records: each run against the
minimal loop (target 0.25 s for the default at 2000 steps) and the default's ratio to the
minimal loop as its own record (unit "x", target 2).
Writes ``_build/bench/unicycle.json``.

    .venv/bin/python scripts/bench_unicycle.py [--quick]
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from _benchlib import record, write
from cbfkit import wmr
from cbfkit.scenes import WmrScene

OBS = ((-0.5, 0.6, 1.0), (2.2, 1.5, 0.7), (1.5, -1.5, 0.6), (-2.5, 1.5, 0.5), (3.0, 3.0, 0.4))
TARGET_S = 0.25
RATIO_TARGET = 2.0


def minimal_loop(scene: WmrScene) -> np.ndarray:
    """The same closed loop written plainly (limit estimate): states ``(T+1, 3)``."""
    import daqp

    sc = wmr.sampled_scene(scene)
    rob, a, dt = sc.robot, sc.robot.lookahead, sc.dt
    n = int(round(sc.t_final / dt))
    C = np.array([o[:2] for o in sc.obstacles]); R2 = (np.array([o[2] for o in sc.obstacles]) + sc.inflation) ** 2
    g = np.array(sc.goal); x = np.array(sc.start, float)
    X = np.empty((n + 1, 3)); X[0] = x
    H = 2.0 * np.eye(2); aw = a * rob.omega_max; M = len(C)
    bu = np.r_[np.full(M, 1e30), rob.v_max, aw]; bl = np.r_[np.zeros(M), rob.v_min, -aw]
    for k in range(n):
        c, s = np.cos(x[2]), np.sin(x[2])
        p = x[:2] + a * np.array([c, s])
        u = sc.k_goal * (g - p); nu = np.hypot(*u)
        if nu > sc.v_nominal:
            u *= sc.v_nominal / nu
        d = p - C
        bl[:M] = -sc.alpha * (np.einsum("ij,ij->i", d, d) - R2)
        up = daqp.solve(H, -2.0 * u, np.vstack([2.0 * d, [c, s], [-s, c]]), bu, bl)[0]
        v, w = c * up[0] + s * up[1], (-s * up[0] + c * up[1]) / a
        hs = dt / 4
        for _ in range(4):
            f = lambda z: np.array([v * np.cos(z[2]), v * np.sin(z[2]), w])
            k1 = f(x); k2 = f(x + 0.5 * hs * k1); k3 = f(x + 0.5 * hs * k2); k4 = f(x + hs * k3)
            x = x + hs / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        X[k + 1] = x
    return X


def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="400 steps, 2 rounds")
    a = ap.parse_args(argv)
    t_final, rounds = (20.0, 2) if a.quick else (100.0, 3)
    sc = WmrScene("S5", (-4.0, -4.0, float(np.pi / 4)), (4.0, 4.0), OBS, t_final=t_final)
    methods = {"osqp": lambda: wmr.run(sc, solver="osqp").x, "planar": lambda: wmr.run(sc).x,
               "minimal": lambda: minimal_loop(sc)}
    T = {m: [] for m in methods}; X = {}
    for r in range(rounds):
        names = list(methods)[r % 3:] + list(methods)[:r % 3]
        for m in names:
            t0 = time.process_time(); X[m] = methods[m](); T[m].append(time.process_time() - t0)
    best = {m: min(v) for m, v in T.items()}
    steps = len(X["osqp"]) - 1
    for m in ("planar", "minimal"):
        print(f"max state difference {m} vs osqp: {np.abs(X[m] - X['osqp']).max():.3g}")
    target = TARGET_S if steps == 2000 else None
    rows = [record(f"unicycle wmr.run {steps} steps 5 obstacles, default solver='planar' (CPU)", best["planar"],
                   best["minimal"], "s", target),
            record(f"unicycle wmr.run {steps} steps 5 obstacles, solver='osqp' (CPU)", best["osqp"],
                   best["minimal"], "s", None),
            record(f"unicycle wmr.run {steps} steps, default / minimal loop (CPU ratio)",
                   best["planar"] / best["minimal"], 1.0, "x", RATIO_TARGET)]
    write("unicycle", rows)
    return rows


if __name__ == "__main__":
    main()
