#!/usr/bin/env python
"""Differential testing of the CBF-QP core against an exact rational reference (issue 25).

The larger run of ``tests/test_qp_differential.py``: ``N`` instances in all (split evenly over
the families of :data:`cbfkit.analysis.qp_verification.CBF_QP_FAMILIES`), every method of
:func:`cbfkit.qp.cbf_qp` (cvxpy on every ``--cvxpy-every``-th instance) and the batch path,
each answer judged against the exact minimiser in rational arithmetic
(:func:`cbfkit.analysis.qp_verification.judge`). Prints the counts per verdict and per
family/method, writes them as JSON (``--out``, default ``_build/qp_differential.json``) and
exits 1 if any answer is wrong (optimal but violating, optimal but suboptimal, infeasible but
feasible).

    .venv/bin/python scripts/qp_differential.py N SEED [--cvxpy-every 10] [--out FILE]
"""
from __future__ import annotations

import argparse
import json
import pathlib
import sys
import time
import warnings

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from cbfkit.analysis.qp_verification import CBF_QP_FAMILIES, run_cbf_qp_differential  # noqa: E402

WRONG = ("optimal_violating", "optimal_suboptimal", "infeasible_but_feasible")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("n", type=int, help="number of instances in all (>= 9)")
    ap.add_argument("seed", type=int, help="random seed (>= 0)")
    ap.add_argument("--cvxpy-every", type=int, default=10, help="cvxpy on every k-th instance (>= 1)")
    ap.add_argument("--out", default=str(ROOT / "_build" / "qp_differential.json"))
    a = ap.parse_args(argv)
    if a.n < len(CBF_QP_FAMILIES) or a.seed < 0 or a.cvxpy_every < 1:
        ap.error(f"N must be >= {len(CBF_QP_FAMILIES)}, SEED >= 0 and --cvxpy-every >= 1")
    t0 = time.process_time()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = run_cbf_qp_differential(a.n // len(CBF_QP_FAMILIES), a.seed, a.cvxpy_every)
    res["cpu_seconds"] = round(time.process_time() - t0, 1)
    res["seed"] = a.seed
    out = pathlib.Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(res, indent=1) + "\n")
    print(f"{res['instances']} instances, {res['answers']} answers, {res['cpu_seconds']} s CPU (seed {a.seed})")
    print("verdicts:", json.dumps(dict(sorted(res["counts"].items()))))
    for key, c in sorted(res["by"].items()):
        print(f"  {key:28s} " + ", ".join(f"{v} {n}" for v, n in sorted(c.items())))
    wrong = sum(res["counts"].get(v, 0) for v in WRONG)
    print(f"wrong answers: {wrong}" + ("" if not wrong else f" (first: {json.dumps(res['examples'][0])})"))
    print(f"wrote {out}")
    return 1 if wrong else 0


if __name__ == "__main__":
    raise SystemExit(main())
