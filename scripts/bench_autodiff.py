#!/usr/bin/env python
"""Benchmark: the per-call cost of a safety filter whose barrier derivatives come from automatic
differentiation (JAX, issue 24), as a ratio to the same filter with hand-written derivatives,
both timed in this run.

Scenes (each a filter call ``filt(x, u_ref)`` at 200 fixed states, the least process-CPU time of
``--rounds`` rounds after a warm-up round that also compiles, the two variants alternated every
round, as ``_benchlib.cpu_time``: interference only adds time):

* ``disk, relative degree 1``: single integrator, ``h = |p - c|^2 - r^2`` on the position;
  AD: ``FunctionBarrier(value=h)`` in jax.numpy; baseline: ``FunctionBarrier(value, grad)`` in numpy
  (the same general path; ``cbfkit.disk``'s unrolled float path is reported as a second baseline);
* ``dynamic unicycle, relative degree 2``: ``(x, y, theta, v)``, ``u = (a, omega)``, the same disk;
  AD: ``h``, ``f``, ``g`` in jax.numpy (``cbfkit.autodiff.jax_system``, Lie derivatives by JAX);
  baseline: numpy ``f``, ``g`` and a hand-written ``lie2``.

The AD and hand-written answers must agree to 1e-12 (relative to max(1, |u|)) or the script
fails. Writes ``_build/bench/autodiff.json``.

    .venv/bin/python scripts/bench_autodiff.py [--quick] [--rounds 15]
"""
from __future__ import annotations

import argparse
import sys

import numpy as np

from _benchlib import cpu_time, record, write

import cbfkit
from cbfkit.autodiff import jax_system

C, R = np.array([2.0, 0.3]), 0.5


def _scenes():
    import jax.numpy as jnp

    def h_jax(p):
        d = p[:2] - jnp.asarray(C)
        return d @ d - R ** 2

    def h_np(p):
        d = p[:2] - C
        return float(d @ d - R ** 2)

    si = cbfkit.single_integrator(2)
    disk_ad = cbfkit.make_safety_filter(si, [cbfkit.FunctionBarrier(value=h_jax, output="position")])
    disk_hand = cbfkit.make_safety_filter(si, [cbfkit.FunctionBarrier(value=h_np, grad=lambda p: 2.0 * (p - C),
                                                                      output="position")])
    disk_fast = cbfkit.make_safety_filter(si, [cbfkit.disk(tuple(C), R)])

    def lie2(x):
        d = x[:2] - C
        e, ep = np.array([np.cos(x[2]), np.sin(x[2])]), np.array([-np.sin(x[2]), np.cos(x[2])])
        return 2 * x[3] * d @ e, 2 * x[3] ** 2, np.array([2 * d @ e, 2 * x[3] * d @ ep])

    G = np.array([[0.0, 0.0], [0.0, 0.0], [0.0, 1.0], [1.0, 0.0]])
    uni_j = jax_system("dyn_unicycle", 4, 2, lambda x: jnp.array([x[3] * jnp.cos(x[2]), x[3] * jnp.sin(x[2]), 0.0, 0.0]),
                       lambda x: jnp.asarray(G))
    uni_n = cbfkit.ControlAffine("dyn_unicycle", 4, 2, lambda x: np.array([x[3] * np.cos(x[2]), x[3] * np.sin(x[2]),
                                                                           0.0, 0.0]), lambda x: G.copy())
    kw = dict(alpha=2.0, alpha1=1.5, u_min=-2.0, u_max=2.0)
    uni_ad = cbfkit.make_safety_filter(uni_j, [cbfkit.FunctionBarrier(value=h_jax, relative_degree=2)], **kw)
    uni_hand = cbfkit.make_safety_filter(uni_n, [cbfkit.FunctionBarrier(
        value=h_np, grad=lambda x: np.r_[2 * (x[:2] - C), 0.0, 0.0], relative_degree=2, lie2=lie2)], **kw)
    rng = np.random.default_rng(0)
    P = rng.uniform(-1.0, 1.0, (200, 2))
    X2 = np.c_[P, rng.uniform(-np.pi, np.pi, 200), rng.uniform(0.1, 1.5, 200)]
    U = rng.normal(0.0, 1.0, (200, 2))
    return [("disk, relative degree 1", disk_ad, disk_hand, disk_fast, P, U),
            ("dynamic unicycle, relative degree 2", uni_ad, uni_hand, None, X2, U)]


def _loop(filt, X, U):
    return lambda: [filt(x, u)[0] for x, u in zip(X, U)]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="3 rounds, 50 states")
    ap.add_argument("--rounds", type=int, default=15)
    args = ap.parse_args(argv)
    try:
        scenes = _scenes()
    except cbfkit.errors.CbfkitError as e:
        print(f"bench_autodiff.py: {e}", file=sys.stderr)
        return 2
    rounds, N = (3, 50) if args.quick else (args.rounds, 200)
    rows = []
    for name, ad, hand, fast, X, U in scenes:
        X, U = X[:N], U[:N]
        ra, rh = _loop(ad, X, U)(), _loop(hand, X, U)()        # warm-up (compiles)
        worst = max(float(np.abs(a.u - b.u).max() / max(1.0, np.abs(b.u).max())) for a, b in zip(ra, rh))
        if not all(a.status == b.status == "optimal" for a, b in zip(ra, rh)) or worst > 1e-12:
            print(f"bench_autodiff.py: {name}: AD and hand-written filters disagree ({worst:.3g})", file=sys.stderr)
            return 1
        best = {"ad": np.inf, "hand": np.inf, "fast": np.inf}
        for _ in range(rounds):
            for key, filt in (("ad", ad), ("hand", hand), ("fast", fast)):
                if filt is not None:
                    best[key] = min(best[key], cpu_time(_loop(filt, X, U))[0])
        us = {k: v / N * 1e6 for k, v in best.items()}
        rows.append(record(f"{name}: AD filter call vs hand-written derivatives (agree to {worst:.0e})",
                           us["ad"], us["hand"], "us/call"))
        if fast is not None:
            rows.append(record(f"{name}: AD filter call vs cbfkit.disk's unrolled float path",
                               us["ad"], us["fast"], "us/call"))
    write("autodiff", rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
