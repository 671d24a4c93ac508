#!/usr/bin/env python
"""Benchmark: the CBF-QP safety filter per call, with bounds / more rows, and batched (issue 12).

Every figure is timed in this run against its baseline, in process CPU time, methods rotated
every round, the least time over 25 rounds after a warm-up round (as ``_benchlib.cpu_time`` and
Python's ``timeit``: interference only adds time). This shared machine runs a fixed loop up to
1.7x slower for seconds at a time (``time.process_time`` per 0.1 s over 40 s); the least of 30
samples spread over 2 s was within 1.07x of the fastest in 19 of 20 windows, while the median of
5 rounds moved figures of a few microseconds by up to 2x between runs:

* "vs today's path": the previous ``cbfkit/qp.py`` (commit ``BASELINE_COMMIT``, loaded from git,
  numpy validation per call, cvxpy for bounds and more than two rows); the speedup;
* "vs DAQP direct" / "vs minimal numpy": the arithmetic limit of the issue, a DAQP call on the
  prepared QP data or a bare vectorised closed form without any check. With input bounds or
  more than two rows the target is a ratio (issue 25: within ``DAQP_RATIO_TARGET`` = 1.5x of
  DAQP direct, both timed in this run; the row's target in us is 1.5 times DAQP's time).

Scene: 2-D single integrator ``x' = u``, disks ``c = (0, 0), r = 1`` and ``c = (2.5, 0.5),
r = 0.8`` (and three more for the five-row case), ``alpha = 1``, states drawn outside the disks,
``u_ref ~ N(0, 4 I)``. The new paths must agree with the baseline (closed form: 1e-12; DAQP vs
cvxpy: 1e-6) or the script fails. Writes ``_build/bench/qp.json``.

    .venv/bin/python scripts/bench_qp.py [--quick] [--rounds 25]
"""
from __future__ import annotations

import argparse
import importlib.util
import json
import os
import pathlib
import subprocess
import sys
import time
import warnings

import numpy as np

from _benchlib import record

from cbfkit import qp
from cbfkit import filters
from cbfkit.barriers import disk
from cbfkit.dynamics import single_integrator

BASELINE_COMMIT = "05d37c6"          # cbfkit/qp.py before the float / DAQP / batched paths
DAQP_RATIO_TARGET = 1.5              # issue 25: bounds or > 2 rows within 1.5x of DAQP direct
ROOT = pathlib.Path(__file__).resolve().parents[1]
DISKS = [((0.0, 0.0), 1.0), ((2.5, 0.5), 0.8), ((-2.5, 1.0), 0.6), ((0.5, 3.0), 0.7), ((1.0, -2.5), 0.5)]


def baseline_module(name: str = "qp"):
    """Today's ``cbfkit.<name>`` module (``BASELINE_COMMIT``), or None outside a git checkout."""
    try:
        src = subprocess.run(["git", "-C", str(ROOT), "show", f"{BASELINE_COMMIT}:cbfkit/{name}.py"],
                             capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    # the modules it imports are today's; the one renamed since (kkt.py -> clf_cbf.py) by its new name
    src = src.replace("from .kkt import", "from .clf_cbf import")
    spec = importlib.util.spec_from_loader(f"cbfkit._{name}_baseline", loader=None)
    mod = importlib.util.module_from_spec(spec)
    mod.__package__ = "cbfkit"
    sys.modules[spec.name] = mod
    exec(compile(src, f"{BASELINE_COMMIT}:cbfkit/{name}.py", "exec"), mod.__dict__)
    return mod


def scene(n_states: int, n_disks: int, seed: int = 0):
    """States outside the first ``n_disks`` disks and nominal inputs: ``X (n, 2)``, ``U (n, 2)``."""
    rng = np.random.default_rng(seed)
    C = np.array([c for c, _ in DISKS[:n_disks]]); R = np.array([r for _, r in DISKS[:n_disks]])
    X = np.empty((0, 2))
    while len(X) < n_states:
        P = rng.uniform(-4, 4, (2 * n_states, 2))
        P = P[np.all(np.linalg.norm(P[:, None] - C[None], axis=2) > R + 0.05, axis=1)]
        X = np.vstack([X, P])
    return X[:n_states], rng.normal(0.0, 2.0, (n_states, 2))


def timed(methods: dict, rounds: int) -> dict:
    """The least over ``rounds`` of the process CPU time (s) of each zero-argument callable,
    after one untimed warm-up round (the first round of a process ran up to 1.5x slower: cold
    caches, first calls); the order of the methods rotates every round."""
    names, out = list(methods), {m: [] for m in methods}
    for m in names:
        methods[m]()
    for r in range(rounds):
        for m in names[r % len(names):] + names[:r % len(names)]:
            t0 = time.process_time()
            methods[m]()
            out[m].append(time.process_time() - t0)
    return {m: float(min(v)) for m, v in out.items()}


def row(name, ours, baseline, unit, target):
    return record(name, ours, baseline, unit, target)


def daqp_direct(U, A, b, lo=None, hi=None):
    """The QP ``min 1/2|u|^2 - u_ref.u, A u >= b (, lo <= u <= hi)`` straight into DAQP."""
    import daqp
    H, m = np.eye(U.shape[1]), U.shape[1]
    k = A.shape[1]
    nb = m if lo is not None else 0
    bu, bl = np.full(nb + k, 1e30), np.zeros(nb + k)
    if lo is not None:
        bu[:m], bl[:m] = hi, lo
    def run():
        for i in range(len(U)):
            bl[-k:] = b[i]
            daqp.solve(H, -U[i], A[i], bu, bl)
    return run


def minimal_numpy(X, U, n_disks):
    """A bare vectorised closed form (rows and QP, no checks): the batched limit."""
    C = np.array([c for c, _ in DISKS[:n_disks]]); R2 = np.array([r for _, r in DISKS[:n_disks]]) ** 2
    def run():
        D = X[:, None, :] - C[None]
        h = (D * D).sum(-1) - R2
        A = 2 * D; b = -h                                      # alpha = 1, f = 0, g = I
        viol = b - (A * U[:, None]).sum(-1)
        n2 = (A * A).sum(-1)
        lam = np.maximum(viol, 0) / n2
        if n_disks == 1:
            return U + lam[:, 0, None] * A[:, 0]
        best = U.copy()
        ok = np.all(viol <= 0, axis=1)
        for i in range(2):
            ui = U + lam[:, i, None] * A[:, i]
            fi = np.all((A * ui[:, None]).sum(-1) >= b - 1e-12, axis=1) & ~ok
            best[fi] = ui[fi]; ok |= fi
        g01 = (A[:, 0] * A[:, 1]).sum(-1); det = n2[:, 0] * n2[:, 1] - g01 ** 2
        l0 = (n2[:, 1] * viol[:, 0] - g01 * viol[:, 1]) / det
        l1 = (n2[:, 0] * viol[:, 1] - g01 * viol[:, 0]) / det
        both = ~ok
        best[both] = (U + l0[:, None] * A[:, 0] + l1[:, None] * A[:, 1])[both]
        return best
    return run


def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="few instances and rounds (a few seconds)")
    ap.add_argument("--rounds", type=int, default=None)
    ap.add_argument("--out", default=str(ROOT / "_build" / "bench" / "qp.json"))
    a = ap.parse_args(argv)
    rounds = a.rounds or (2 if a.quick else 25)
    n_call, n_cvx, n_batch = (100, 3, 10_000) if a.quick else (1000, 40, 10_000)
    old = baseline_module("qp")
    si = single_integrator(2)
    rows = []
    warnings.simplefilter("ignore")

    for nd in (1, 2):
        X, U = scene(n_batch, nd, seed=nd)
        bars = [disk(c, r) for c, r in DISKS[:nd]]
        new_f = filters.make_safety_filter(si, bars, 1.0)
        A, b, _ = new_f.batch_rows(X)
        Xc, Uc, Ac, bc = X[:n_call], U[:n_call], A[:n_call], b[:n_call]
        meth = {"ours": lambda: [qp.cbf_qp(Uc[i], Ac[i], bc[i]) for i in range(n_call)],
                "daqp": daqp_direct(Uc, Ac, bc),
                "ours_filter": lambda: [new_f(Xc[i], Uc[i]) for i in range(n_call)],
                "ours_filter_u": lambda: [new_f(Xc[i], Uc[i])[0].u for i in range(n_call)]}
        if old is not None:
            old_f = old.make_safety_filter(si, bars, 1.0)
            meth["old"] = lambda: [old.cbf_qp(Uc[i], Ac[i], bc[i]) for i in range(n_call)]
            meth["old_filter"] = lambda: [old_f(Xc[i], Uc[i]) for i in range(n_call)]
            meth["old_filter_u"] = lambda: [old_f(Xc[i], Uc[i])[0].u for i in range(n_call)]
            err = max(float(np.abs(qp.cbf_qp(Uc[i], Ac[i], bc[i]).u - old.cbf_qp(Uc[i], Ac[i], bc[i]).u).max())
                      for i in range(n_call))
            assert err <= 1e-12, f"fast path differs from today's by {err}"
        t = {m: v / n_call * 1e6 for m, v in timed(meth, rounds).items()}
        lbl = f"{nd} disk{'s' * (nd > 1)}"
        if old is not None:
            rows.append(row(f"cbf_qp per call, {lbl}, vs today's cbf_qp", t["ours"], t["old"], "us", 3.0))
            rows.append(row(f"SafetyFilter per call, {lbl}, vs today's SafetyFilter", t["ours_filter"],
                            t["old_filter"], "us", 3.0))
            # the same calls reading the filtered input (a result's arrays may be built on first read)
            rows.append(row(f"SafetyFilter per call reading .u, {lbl}, vs today's", t["ours_filter_u"],
                            t["old_filter_u"], "us", 3.0))
        rows.append(row(f"cbf_qp per call, {lbl}, vs DAQP direct (limit)", t["ours"], t["daqp"], "us", 3.0))

        # batched: 10^4 states, rows + QP
        scale = 10_000 / n_batch
        bmeth = {"ours": lambda: new_f.batch(X, U), "minimal": minimal_numpy(X, U, nd)}
        nl = n_batch if not a.quick else 200
        tb = timed(bmeth, rounds)
        if old is not None:           # (1 s per round: fewer rounds)
            tb.update(timed({"old_loop": lambda: [old_f(X[i], U[i]) for i in range(nl)]}, min(rounds, 3)))
        ours_ms = tb["ours"] * 1e3 * scale
        out, _ = new_f.batch(X, U)
        ref = minimal_numpy(X, U, nd)()
        assert np.abs(out.u - ref).max() <= 1e-9, "batched filter differs from the minimal closed form"
        if old is not None:
            rows.append(row(f"SafetyFilter.batch, 10^4 states, {lbl}, vs today's SafetyFilter loop",
                            ours_ms, tb["old_loop"] * 1e3 * 10_000 / nl, "ms", 2.0))
        rows.append(row(f"SafetyFilter.batch, 10^4 states, {lbl}, vs minimal numpy (limit)",
                        ours_ms, tb["minimal"] * 1e3 * scale, "ms", 2.0))

    # input bounds (2 disks, |u_i| <= 1.5) and five rows without bounds: DAQP path vs cvxpy
    for nd, bounds in ((2, True), (5, False)):
        X, U = scene(n_call, nd, seed=10 + nd)
        filt = filters.make_safety_filter(si, [disk(c, r) for c, r in DISKS[:nd]], 1.0)
        A, b, _ = filt.batch_rows(X)
        lo, hi = (-1.5, 1.5) if bounds else (None, None)
        meth = {"ours": lambda: [qp.cbf_qp(U[i], A[i], b[i], lo, hi) for i in range(n_call)],
                "daqp": daqp_direct(U, A, b, lo, hi)}
        t = {m: v / n_call * 1e6 for m, v in timed(meth, rounds).items()}
        lbl = "2 disks + input bounds" if bounds else "5 disks"
        if old is not None:
            old.cbf_qp(U[0], A[0], b[0], lo, hi)            # cvxpy's import and first compile
            tc = timed({"old": lambda: [old.cbf_qp(U[i], A[i], b[i], lo, hi) for i in range(n_cvx)]}, 1)
            err = max(float(np.abs(qp.cbf_qp(U[i], A[i], b[i], lo, hi).u - old.cbf_qp(U[i], A[i], b[i], lo, hi).u).max())
                      for i in range(n_cvx) if old.cbf_qp(U[i], A[i], b[i], lo, hi).ok)
            assert err <= 1e-6, f"DAQP path differs from today's cvxpy path by {err}"
            rows.append(row(f"cbf_qp per call, {lbl}, vs today's cvxpy path", t["ours"],
                            tc["old"] / n_cvx * 1e6, "us", 15.0))
        # issue 25: within 1.5x of a direct DAQP solve of the same QPs, timed beside it (the target
        # in us is 1.5 times DAQP's time in this run, so "met" is "ratio <= 1.5")
        rows.append(row(f"cbf_qp per call, {lbl}, vs DAQP direct (target ratio 1.5)", t["ours"], t["daqp"], "us",
                        DAQP_RATIO_TARGET * t["daqp"]))

    # CLF-CBF QP (paper A eqs. 34-50) per call: kkt.clf_cbf_qp's float path vs today's and vs DAQP
    from cbfkit.clf_cbf import clf_cbf_qp
    from cbfkit.analysis.qp_verification import random_instances
    import daqp
    d = random_instances(n_call, 2, "generic", seed=42)
    args = [(float(d.LfV[i]), d.LgV[i], float(d.gamma_V[i]), float(d.Lfh[i]), d.Lgh[i], float(d.alpha_h[i]),
             float(d.p[i])) for i in range(n_call)]
    Hs = [np.diag([1.0, 1.0, x[6]]) for x in args]
    As = [np.array([[*x[1], -1.0], [*x[4], 0.0]]) for x in args]
    bus = [np.array([-(x[0] + x[2]), 1e30]) for x in args]
    bls = [np.array([-1e30, -(x[3] + x[5])]) for x in args]
    f0 = np.zeros(3)
    meth = {"ours": lambda: [clf_cbf_qp(*x) for x in args],
            "daqp": lambda: [daqp.solve(Hs[i], f0, As[i], bus[i], bls[i]) for i in range(n_call)]}
    oldk = baseline_module("kkt")
    if oldk is not None:
        meth["old"] = lambda: [oldk.clf_cbf_qp(*x) for x in args]
        err = max(float(np.abs(clf_cbf_qp(*x).u - oldk.clf_cbf_qp(*x).u).max()) for x in args)
        assert err <= 1e-12, f"CLF-CBF float path differs from today's by {err}"
    t = {m: v / n_call * 1e6 for m, v in timed(meth, rounds).items()}
    if oldk is not None:
        rows.append(row("clf_cbf_qp per call, m = 2, vs today's clf_cbf_qp", t["ours"], t["old"], "us", None))
    rows.append(row("clf_cbf_qp per call, m = 2, vs DAQP direct (limit)", t["ours"], t["daqp"], "us", None))

    path = pathlib.Path(a.out)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(rows, indent=1) + "\n")
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"CBF-QP filter (process CPU, least of {rounds} rounds; load average {load:.1f})")
    for r in rows:
        print(f"  {r['name']:<72} {r['ours']:9.3g} {r['unit']:<3} baseline {r['baseline'] or float('nan'):9.3g} "
              f"ratio {r['ratio'] or float('nan'):7.3g}  target {r['target']}  met {r['met']}")
    print(f"wrote {path}")
    return rows


if __name__ == "__main__":
    main()
