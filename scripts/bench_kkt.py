"""Benchmark: closed-form CLF-CBF QP (cbfkit.clf_cbf.clf_cbf_qp) against cvxpy/CLARABEL.

Measured in one run on the same random instances: the closed form batched (one vectorised
call for all N instances), the closed form one call per instance, and a parametrised cvxpy
problem (DPP, compiled once) solved per instance with CLARABEL, both at its default and at
the tight tolerances used for verification. Prints microseconds per instance and ratios.

    .venv/bin/python scripts/bench_kkt.py [--quick] [--n 2000] [--m 2] [--n-cvxpy 300]

Writes ``_build/bench/kkt.json`` (the format of ``scripts/bench_report.py``; no targets).
"""
from __future__ import annotations

import argparse
import json
import pathlib
import time
import warnings

import numpy as np

from _benchlib import record

from cbfkit.clf_cbf import clf_cbf_qp
from cbfkit.analysis.qp_verification import CvxpyReference, random_instances


def best_of(fn, repeat: int) -> float:
    """Minimum wall time (s) of ``repeat`` calls of ``fn``."""
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return min(ts)


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=2000, help="instances for the closed form")
    ap.add_argument("--m", type=int, default=2, help="number of inputs")
    ap.add_argument("--n-cvxpy", type=int, default=300, help="instances solved with cvxpy")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--quick", action="store_true", help="500 instances, 50 cvxpy solves, 2 repeats")
    ap.add_argument("--out", default=str(pathlib.Path(__file__).resolve().parents[1] / "_build" / "bench" / "kkt.json"))
    args = ap.parse_args(argv)
    if args.quick:
        args.n, args.n_cvxpy, args.repeat = 500, 50, 2
    d = random_instances(args.n, args.m, "generic", seed=42)
    a, c = d.LfV + d.gamma_V, d.Lfh + d.alpha_h

    t_batch = best_of(lambda: clf_cbf_qp(*d), args.repeat) / args.n
    k = min(args.n, 500)

    def singles():
        for i in range(k):
            clf_cbf_qp(d.LfV[i], d.LgV[i], d.gamma_V[i], d.Lfh[i], d.Lgh[i], d.alpha_h[i], d.p[i])
    t_single = best_of(singles, max(1, args.repeat // 2)) / k

    out = {"m": args.m, "n_closed_form": args.n, "n_cvxpy": args.n_cvxpy,
           "closed_batched_us": t_batch * 1e6, "closed_single_us": t_single * 1e6}
    for label, opts in (("cvxpy_default", {"verbose": False}), ("cvxpy_tight", {})):
        ref = CvxpyReference(args.m, "CLARABEL", **opts)
        ref.solve(a[0], d.LgV[0], c[0], d.Lgh[0], d.p[0])          # compile once (DPP)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            t0 = time.perf_counter()
            for i in range(args.n_cvxpy):
                ref.solve(a[i], d.LgV[i], c[i], d.Lgh[i], d.p[i])
            out[f"{label}_us"] = (time.perf_counter() - t0) / args.n_cvxpy * 1e6
    print(f"CLF-CBF QP, m = {args.m}: time per instance (us)")
    print(f"  closed form, batched over {args.n}   {out['closed_batched_us']:10.3f}")
    print(f"  closed form, one call per instance  {out['closed_single_us']:10.3f}")
    for label in ("cvxpy_default", "cvxpy_tight"):
        t = out[f"{label}_us"]
        print(f"  {label:34s} {t:10.1f}   ratio vs batched {t / out['closed_batched_us']:9.0f}x, "
              f"vs single {t / out['closed_single_us']:7.1f}x")
    rows = [record(f"CLF-CBF QP m={args.m}, closed form {mode}, vs cvxpy DPP CLARABEL {label[6:]}",
                   out[key], out[f"{label}_us"], "us per instance")
            for mode, key in (("batched", "closed_batched_us"), ("per call", "closed_single_us"))
            for label in ("cvxpy_default", "cvxpy_tight")]
    path = pathlib.Path(args.out)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(rows, indent=1) + "\n")
    return out


if __name__ == "__main__":
    main()
