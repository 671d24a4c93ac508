"""Benchmark: the centralized CBF-QP for N unicycles against the Robotarium's barrier certificates.

For each N the closed loop runs ``--steps`` control periods on :func:`benchmark_scene` (a
jittered grid, random goals, small ellipses) with ``CentralizedCbfQp.solve`` (``--solver``,
default ``auto``: dense DAQP for N <= 20, the split DAQP above); every ``qp.solve`` is timed
whole (pruning, rows, back end, acceptance test, all barrier values), as CPU time of this
process (``time.process_time``; the machine is shared, wall time is reported beside it) and
the median over the steps after the first (the first builds the pattern) is reported.
Safety is checked at every sample, untimed: every barrier (all pairs, every robot and
obstacle) has ``h >= -1e-6`` relative to its scale (``D^2`` for pairs, ``rho_j^2`` for
obstacles), every step is ``"optimal"``, and, for N <= ``--full-rows-max`` (default 200), the
answer satisfies every row of the *unpruned* QP to 1e-9 (:func:`cbfkit.qp.row_violation`), checked
after the loop on the stored states and answers (between two timed steps its 8 MB matrix at
N = 100 evicted the solver's data from the cache: 1.9 -> 2.6 ms per step).

Baseline, measured in the same run: the Robotarium simulator's
``create_single_integrator_barrier_certificate`` (package ``robotarium-python-simulator`` from
the registry, cvxopt, every pair, no obstacle or unicycle rows, its own settings
``reltol = feastol = 1e-2``), called on the same look-ahead points and nominal point velocities
(pre-scaled by it to its ``magnitude_limit = 0.2`` m/s) by a worker in its **own** virtual
environment (a user cache folder, :func:`bench_env_dir`, created on first use with ``python -m venv`` + pip, or
``--robotarium-python PATH``), never the book's. Its dense ``C(N, 2) x 2N`` matrix limits it to
N <= ``--robotarium-max-n`` (100 with ``--quick``: 0.4 s per call there; 10 s at N = 200).

Writes ``_build/bench/multi_agent.json`` (relative to the repository root): a list of
``{"name", "ours", "baseline", "unit", "ratio", "target", "met", ...}`` with ``ratio = ours /
baseline``; targets (issue 12): N = 100 <= 3 ms and N = 1,000 <= 60 ms per step, 0 violations.

    .venv/bin/python scripts/bench_multi_agent.py --quick        # N = 10 ... 1000, a few seconds each
    .venv/bin/python scripts/bench_multi_agent.py --n 100 1000 --steps 40 --robotarium-max-n 200
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
QUICK_N = (10, 20, 50, 100, 200, 500, 1000)
TARGETS_MS = {100: 3.0, 1000: 60.0}
REL_H_TOL = 1e-6
ROWS_TOL = 1e-9
RPS_PACKAGES = ("robotarium-python-simulator==0.0.0", "cvxopt==1.3.3")
RPS_GAIN, RPS_LIMIT = 100.0, 0.2     # the Robotarium's default gain; its largest allowed speed (m/s)


# ------------------------------------------------------------------ ours
def measure_ours(n: int, steps: int, solver: str = "auto", full_rows_max: int = 200, keep: int = 0) -> dict:
    """Closed loop of ``steps`` periods on ``benchmark_scene(n)``; per-step CPU/wall ms of
    ``qp.solve``, safety checks, and the first ``keep`` (look-ahead points, nominal point
    velocities) for the baseline."""
    import numpy as np

    from cbfkit.dynamics import lookahead_point
    from cbfkit.multi_agent import CentralizedCbfQp, _nominal, obstacle_barriers, unicycles
    from cbfkit.qp import OPTIMAL
    from cbfkit.papers.amertet2025.scenes import benchmark_scene
    from cbfkit.sim import _rk4

    sc = benchmark_scene(n)
    bars = obstacle_barriers(sc)
    mk = lambda prune: CentralizedCbfQp(n, bars, sc.robot, sc.alpha, sc.alpha_pair,  # noqa: E731
                                        sc.pair_distance, prune=prune)
    qp = mk(True)
    full = mk(False) if n <= full_rows_max else None
    scale = np.concatenate([np.tile([b.rho ** 2 for b in bars], n), np.full(n * (n - 1) // 2, sc.pair_distance ** 2)])
    a = sc.robot.lookahead
    x = np.asarray(sc.starts, float).ravel()
    uni = unicycles(n)
    cpu, wall, used, kept_rows, statuses = [], [], {}, [], set()
    min_rel_h, max_row_viol, points, n_viol, checks = np.inf, 0.0, [], 0, []
    for k in range(steps):
        S = x.reshape(n, 3)
        up = _nominal(sc, lookahead_point(S, a))
        c0, t0 = time.process_time(), time.perf_counter()
        st = qp.solve(S, up, solver=solver)
        wall.append(time.perf_counter() - t0); cpu.append(time.process_time() - c0)
        statuses.add(st.status)
        used[st.solver] = used.get(st.solver, 0) + 1
        kept_rows.append(qp.m_rows)
        rel = float(np.min(st.h / scale, initial=np.inf))
        min_rel_h = min(min_rel_h, rel)
        n_viol += int(rel < -REL_H_TOL) + int(st.status != OPTIMAL)
        if k < keep:
            points.append((lookahead_point(S, a).T.tolist(), up.T.tolist()))
        if st.status != OPTIMAL:
            break
        if full is not None:             # checked after the loop (module docstring)
            checks.append((S.copy(), st.u_p.copy()))
        for _ in range(4):
            x = _rk4(uni, x, st.vw.ravel(), sc.dt / 4)
    for S, u_p in checks:
        rv = float(np.max(full.row_violations(S, u_p), initial=0.0))
        max_row_viol = max(max_row_viol, rv)
        n_viol += int(rv > ROWS_TOL)
    rel = float(np.min(qp.barrier_values(x.reshape(n, 3)) / scale, initial=np.inf))
    min_rel_h = min(min_rel_h, rel)
    n_viol += int(rel < -REL_H_TOL)
    ms = lambda v: 1e3 * float(np.median(v[1:] if len(v) > 1 else v))  # noqa: E731
    return {"n": n, "steps": len(cpu), "solver": solver, "used": used, "statuses": sorted(statuses),
            "first_cpu_ms": 1e3 * cpu[0], "cpu_ms": ms(cpu), "wall_ms": ms(wall),
            "rows_kept": int(np.median(kept_rows)), "rows_unpruned": n * len(bars) + n * (n - 1) // 2 + 2 * n,
            "pattern_rebuilds": qp.rebuilds, "min_rel_h": min_rel_h,
            "max_row_violation_unpruned": max_row_viol if full is not None else None,
            "violations": n_viol,
            "_points": points}


# ------------------------------------------------------------------ the Robotarium, in its own venv
def bench_env_dir() -> Path:
    """Where the Robotarium's environment lives: ``$CBFKIT_BENCH_ENV`` if set, else
    ``$XDG_CACHE_HOME/cbfkit-book/bench-env-<pins>`` (``~/.cache`` by default), outside the
    clone so that ``make book`` (which empties ``_build``) and fresh clones reuse it; ``<pins>``
    is a hash of ``RPS_PACKAGES``, so changing a pin makes a new one."""
    if os.environ.get("CBFKIT_BENCH_ENV"):
        return Path(os.environ["CBFKIT_BENCH_ENV"])
    cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    tag = hashlib.sha256(" ".join(RPS_PACKAGES).encode()).hexdigest()[:10]
    return cache / "cbfkit-book" / f"bench-env-{tag}"


def robotarium_python(path: str | None = None, create: bool = True) -> tuple[str | None, str]:
    """The interpreter of the benchmark's own environment with the Robotarium simulator:
    ``path`` if given, else :func:`bench_env_dir` (created with ``python -m venv`` and pip on
    first use when ``create``). Returns ``(python or None, note)``."""
    if path:
        return (path, "given") if Path(path).exists() else (None, f"--robotarium-python {path}: no such file")
    env = bench_env_dir()
    py = env / ("Scripts/python.exe" if os.name == "nt" else "bin/python")
    probe = [str(py), "-c", "import rps.utilities.barrier_certificates, cvxopt"]
    if py.exists() and subprocess.run(probe, capture_output=True).returncode == 0:
        return str(py), "existing " + str(env)
    if not create:
        return None, f"no {env} (run scripts/bench_multi_agent.py once to create it)"
    try:
        subprocess.run([sys.executable, "-m", "venv", str(env)], check=True, capture_output=True)
        subprocess.run([str(py), "-m", "pip", "install", "-q", *RPS_PACKAGES], check=True,
                       capture_output=True, timeout=900)
    except (subprocess.CalledProcessError, subprocess.TimeoutExpired, OSError) as e:
        err = getattr(e, "stderr", b"") or b""
        return None, f"could not create {env}: {e} {err.decode(errors='replace')[-300:]}"
    return str(py), f"created {env} (" + ", ".join(RPS_PACKAGES) + ")"


WORKER = r'''
import json, sys, time, warnings
import numpy as np
warnings.filterwarnings("ignore")
import rps.utilities.barrier_certificates as bc
spec = json.load(open(sys.argv[1]))
out = []
for case in spec["cases"]:
    D, gain, lim = case["D"], case["gain"], case["limit"]
    cert = bc.create_single_integrator_barrier_certificate(barrier_gain=gain, safety_radius=D, magnitude_limit=lim)
    cpu, wall, own = [], [], 0.0
    for P, V in case["points"]:
        P, V = np.array(P), np.array(V)
        c0, t0 = time.process_time(), time.perf_counter()
        U = cert(V.copy(), P)
        wall.append(time.perf_counter() - t0); cpu.append(time.process_time() - c0)
        n = P.shape[1]; i, j = np.triu_indices(n, 1)
        d = P[:, i] - P[:, j]; h = np.sum(d * d, 0) - D ** 2
        own = max(own, float(np.max(-gain * h ** 3 - 2 * np.sum(d * (U[:, i] - U[:, j]), 0), initial=0.0)))
    out.append({"n": case["n"], "calls": len(cpu), "cpu_ms": 1e3 * float(np.median(cpu)),
                "wall_ms": 1e3 * float(np.median(wall)), "rows": int(case["n"] * (case["n"] - 1) // 2),
                "own_row_violation": own})
json.dump(out, open(sys.argv[2], "w"))
'''


def measure_robotarium(py: str, cases: list[dict]) -> list[dict]:
    """Time the Robotarium's certificate in its own interpreter ``py`` on ``cases``
    (``{"n", "D", "points": [(P 2xN, V 2xN), ...]}``)."""
    with tempfile.TemporaryDirectory() as d:
        spec, res, wk = Path(d, "spec.json"), Path(d, "out.json"), Path(d, "worker.py")
        wk.write_text(WORKER)
        spec.write_text(json.dumps({"cases": [{**c, "gain": RPS_GAIN, "limit": RPS_LIMIT} for c in cases]}))
        r = subprocess.run([py, str(wk), str(spec), str(res)], capture_output=True, text=True,
                           env={**os.environ, "PYTHONPATH": ""})
        if r.returncode:
            raise RuntimeError(f"Robotarium worker failed: {r.stderr[-500:]}")
        return json.loads(res.read_text())


# ------------------------------------------------------------------ report
def run(ns, steps: int, solver: str = "auto", robotarium_max_n: int = 100, robotarium_calls: int = 3,
        robotarium_py: str | None = None, use_robotarium: bool = True, full_rows_max: int = 200) -> dict:
    """Measure ours at every N, then the Robotarium at N <= ``robotarium_max_n`` on the
    same states; returns ``{"ours": [...], "robotarium": [...], "robotarium_note": str}``."""
    from cbfkit.papers.amertet2025.scenes import benchmark_scene

    ours = [measure_ours(n, steps, solver, full_rows_max,
                         keep=robotarium_calls if use_robotarium and n <= robotarium_max_n else 0) for n in ns]
    rps, note = [], "not requested (--no-robotarium)"
    if use_robotarium:
        py, note = robotarium_python(robotarium_py)
        cases = [{"n": o["n"], "D": benchmark_scene(o["n"]).pair_distance, "points": o["_points"]}
                 for o in ours if o["_points"]]
        if py and cases:
            rps = measure_robotarium(py, cases)
    for o in ours:
        o.pop("_points")
    return {"ours": ours, "robotarium": rps, "robotarium_note": note}


def records(res: dict) -> list[dict]:
    """The COMMON.md benchmark records (one per N)."""
    base = {r["n"]: r for r in res["robotarium"]}
    out = []
    for o in res["ours"]:
        b = base.get(o["n"])
        target = TARGETS_MS.get(o["n"])
        rec = {"name": f"multi_agent N={o['n']}: CPU ms per step, CentralizedCbfQp ({o['solver']}) "
                       f"vs Robotarium barrier certificate",
               "ours": o["cpu_ms"], "baseline": b["cpu_ms"] if b else None, "unit": "ms",
               "ratio": o["cpu_ms"] / b["cpu_ms"] if b else None, "target": target,
               "met": (o["cpu_ms"] <= target and o["violations"] == 0) if target else None,
               "violations": o["violations"], "details": o}
        if b:
            rec["baseline_details"] = b
        else:
            rec["baseline_note"] = (res["robotarium_note"] if not res["robotarium"] else
                                    f"not run above N = {max(base, default=0)}: dense C(N,2) x 2N cvxopt QP "
                                    f"({o['n'] * (o['n'] - 1) // 2} x {2 * o['n']})")
        out.append(rec)
    return out


def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help=f"N = {', '.join(map(str, QUICK_N))}, 6 steps")
    ap.add_argument("--n", type=int, nargs="+", default=None)
    ap.add_argument("--steps", type=int, default=None, help="control periods per N (default 20, quick 6)")
    ap.add_argument("--solver", default="auto", help="CentralizedCbfQp.solve back end (auto, daqp, split, osqp)")
    ap.add_argument("--robotarium-python", default=None, help="interpreter with robotarium-python-simulator")
    ap.add_argument("--robotarium-max-n", type=int, default=None, help="largest N for the baseline (quick 100)")
    ap.add_argument("--no-robotarium", action="store_true")
    ap.add_argument("--full-rows-max", type=int, default=200, help="check the unpruned rows up to this N")
    ap.add_argument("--out", default=str(ROOT / "_build" / "bench" / "multi_agent.json"))
    args = ap.parse_args(argv)
    ns = args.n or list(QUICK_N)
    steps = args.steps or (6 if args.quick else 20)
    if steps < 2 or min(ns) < 1:
        ap.error("--steps must be >= 2 and every --n >= 1")
    rmax = args.robotarium_max_n if args.robotarium_max_n is not None else (100 if args.quick else 200)
    try:
        res = run(ns, steps, args.solver, rmax, 3, args.robotarium_python,
                  not args.no_robotarium, args.full_rows_max)
    except RuntimeError as e:
        ap.exit(2, f"bench_multi_agent: {e}\n")
    recs = records(res)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(recs, indent=1))
    print(f"Robotarium: {res['robotarium_note']}")
    print(f"{'N':>5} {'rows':>7} {'ours CPU ms':>12} {'(wall)':>8} {'Robotarium ms':>14} {'ratio':>8} "
          f"{'target':>7} {'met':>5} {'viol':>5}  back ends")
    for r in recs:
        d = r["details"]
        print(f"{d['n']:>5} {d['rows_kept']:>7} {r['ours']:>12.2f} {d['wall_ms']:>8.2f} "
              f"{r['baseline'] if r['baseline'] is None else round(r['baseline'], 2)!s:>14} "
              f"{'-' if r['ratio'] is None else format(r['ratio'], '.4f'):>8} "
              f"{r['target']!s:>7} {r['met']!s:>5} {r['violations']:>5}  {d['used']}")
    print(f"wrote {os.path.relpath(args.out, ROOT)}")
    return recs


if __name__ == "__main__":
    main()
