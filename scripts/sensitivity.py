"""Paper B reproduction mode under whatever casadi is installed: which of the 16 rows change.

Run by ``scripts/sensitivity.sh`` (``make sensitivity``) in a scratch venv with the newest
casadi; prints one line per published row (paper vs ours: steps, total cost, match) and,
with ``--csv PATH``, writes the same table as CSV with a provenance comment line.
"""
from __future__ import annotations

import argparse
import datetime
import sys
import time

import casadi
import numpy as np

from cbfkit.papers.lian2024.audit import row as audit_row
from cbfkit.papers.lian2024.published_mpc import run_paper_mpc
from cbfkit.papers.lian2024.scenario import CASE1, CASE2, PAPER_ROWS


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--csv", default=None, help="write the table to this CSV file")
    args = ap.parse_args(argv)
    head = ("table", "case", "method", "N", "gamma", "paper_steps", "paper_cost",
            "steps", "total_cost", "steps_match", "cost_match", "status",
            "min_clearance_static", "min_clearance_moving", "verdict")
    out = []
    t0 = time.perf_counter()
    for tab, case, method, N, gamma, t_pub, c_pub, v_pub in PAPER_ROWS:
        r = run_paper_mpc(CASE1 if case == 1 else CASE2, method, N, gamma)
        a = audit_row(tab, case, method, N, gamma, r, (t_pub, c_pub, v_pub))
        cost6 = float(f"{r.total_cost:.6g}")
        mm = a["min_clearance_moving"]
        out.append((tab, case, method, N, "" if gamma is None else gamma, round(t_pub / 0.1),
                    c_pub, r.steps, cost6, r.steps == round(t_pub / 0.1), cost6 == c_pub,
                    # failed solves if any (the column the stored CSVs have), else the run's status
                    r.message.split(" (")[0] if r.n_failed else r.status, a["min_clearance_static"], "" if mm is None else mm,
                    a["verdict"]))
        print(" ".join(str(v) for v in out[-1]), flush=True)
    elapsed = time.perf_counter() - t0
    n_ok = sum(o[9] and o[10] for o in out)
    stamp = (f"# produced by `make sensitivity` (scripts/sensitivity.sh) on "
             f"{datetime.date.today().isoformat()} with casadi {casadi.__version__}, "
             f"numpy {np.__version__}, python {sys.version.split()[0]}; "
             f"{n_ok}/16 rows match the paper; {elapsed:.0f} s")
    print(stamp)
    if args.csv:
        with open(args.csv, "w") as f:
            f.write(stamp + "\n" + ",".join(head) + "\n")
            for o in out:
                f.write(",".join(str(v) for v in o) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
