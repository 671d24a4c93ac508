"""Randomized safety campaign of every controller (:mod:`cbfkit.certify`), >= 1,000 scenarios each.

Runs seeds ``--seed .. --seed + --scenarios - 1`` of each controller with joblib worker
processes (``--jobs``), or on a Dask cluster (``--scheduler tcp://HOST:PORT``), prints one
JSON line per controller as it finishes and then the table (violations at any instant, raised
errors, NaNs, solver failures, worst h, the binomial zero-failure bound, one failing seed per
kind). This is a campaign, not a timing benchmark; the wall seconds are printed only to plan
larger runs.

``--cost`` instead measures the cost of the single integrator's sampled-data guarantee
(:func:`cbfkit.certify.cost_of_guarantee`): the same scenes with the filter built with
``sample_time`` and with the continuous-time filter, over all scenes and over those with
``0.05 <= alpha*dt <= 5``.

    .venv/bin/python scripts/certify_campaign.py [--scenarios 1000] [--seed 0] [--jobs 2]
        [--controllers single-integrator unicycle multi-robot dcbf-mpc] [--scheduler ADDR] [--cost]
"""
from __future__ import annotations

import argparse
import json
import sys
import time

from cbfkit.certify import CONTROLLERS, cost_of_guarantee, cost_rows, run_campaign, table_text


def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--jobs", type=int, default=-1, help="joblib processes (default: all cores)")
    ap.add_argument("--scheduler", default=None, help="Dask scheduler address tcp://HOST:PORT")
    ap.add_argument("--controllers", nargs="+", choices=CONTROLLERS, default=list(CONTROLLERS))
    ap.add_argument("--cost", action="store_true", help="the single integrator's cost of the guarantee")
    args = ap.parse_args(argv)
    if args.cost:
        t0 = time.perf_counter()
        rows = cost_rows(args.scenarios, args.seed, n_jobs=args.jobs)
        out = [cost_of_guarantee(rows, rng) for rng in ((0.0, float("inf")), (0.05, 5.0))]
        for r in out:
            print(json.dumps({**r, "wall_s": round(time.perf_counter() - t0, 1)}), flush=True)
        return out
    results = []
    for c in args.controllers:
        t0 = time.perf_counter()
        r = run_campaign(c, args.scenarios, args.seed, scheduler=args.scheduler, n_jobs=args.jobs).as_dict()
        results.append(r)
        print(json.dumps({**r, "wall_s": round(time.perf_counter() - t0, 1)}), flush=True)
    sys.stdout.write(table_text(results))
    return results


if __name__ == "__main__":
    main()
