"""The unified QP back ends (issue 10) reproduce the old ones bit for bit.

SHA-256 of the trajectories (states, inputs, nominal inputs, per-step statuses) that the QP
back ends produce on the chapters' instances (ch. 3 HOCBF, ch. 7 ``wmr``, ch. 8 multi-robot,
ch. 9 baselines with the planar enumeration and AMPC, ch. 10 robustness) and on random QPs,
compared with ``tests/data/qp_path_hashes.json``, written by ``python tests/test_qp_paths.py
--write`` on main 8b68147, before the QP paths were unified (the HOCBF entry, states and
inputs only, recomputed on 8b68147 after the run types became one Trajectory; the ch. 7 OSQP,
ch. 8 and ch. 9 entries re-pinned on main b79c5f9, whose one look-ahead conversion moved their
last bits, computed there with main's own QP paths). Floating-point bits depend on
the platform and the back ends' versions: on another than the one recorded in the file
(``"platform"``) the comparison is skipped (re-pin there from a checkout of 8b68147).

Issue 25 (branch qpcore) moves the bits of four entries, compared with 9b3cf7a on the same
machine (the pinned platform was not available; 15 of 19 digests identical there):
``ch7 wmr.run S0 planar`` (349 of 1200 steps differ by <= 1.6e-15 in u: wmr's DAQP points are
checked without u_ref in the row scale, so more go to the planar enumeration; statuses equal),
``ch3 run_hocbf_qp CASE1`` (<= 1.1e-14: DAQP points off by eps |u_ref| at the rows' own scale
are polished on their active rows), ``ch8 multi_agent.run n=4 CLARABEL`` and ``cbf_qp
daqp/cvxpy random 200`` (cvxpy points polished by the active-set refinement, <= 1.5e-6; the
infeasible m = 2 instances certified by the exact enumeration). Re-pin these four on the
pinned platform (``python tests/test_qp_paths.py --write`` there, after checking that only
they change).
"""
from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

import numpy as np

import pytest

OUT = Path(__file__).resolve().parent / "data" / "qp_path_hashes.json"


def digest(*arrays) -> str:
    h = hashlib.sha256()
    for a in arrays:
        a = np.ascontiguousarray(np.asarray(a, dtype=float))
        h.update(str(a.shape).encode()); h.update(a.tobytes())
    return h.hexdigest()


def sim_digest(res) -> str:
    """The states, inputs and nominal inputs of a simulation, and its per-step statuses."""
    st = "|".join(map(str, res.step_status if hasattr(res, "step_status") else res.status))
    return digest(res.x, res.u, res.u_ref) + ":" + hashlib.sha256(st.encode()).hexdigest()[:16]


def instances() -> dict:
    """name -> zero-argument callable returning the digest (cheap instances of ch. 4, 7-10)."""
    from cbfkit import multi_agent as ma
    from cbfkit import wmr
    from cbfkit.papers.amertet2025 import experiments as exp
    from cbfkit.papers.amertet2025.scenes import FIELD8, S0, S1, S2, benchmark_scene
    from cbfkit.papers.chapters import robustness as R
    from cbfkit.papers.chapters.robustness_scenario import ROBUSTNESS

    def ma_run(solver, n, steps):
        scn = benchmark_scene(n)
        return sim_digest(ma.run(scn, solver=solver, t_final=steps * scn.dt, straight_lines=False))

    return {
        "ch7 wmr.run S0 planar": lambda: sim_digest(wmr.run(S0)),
        "ch7 wmr.run S1 planar": lambda: sim_digest(wmr.run(S1)),
        "ch7 wmr.run S2 planar": lambda: sim_digest(wmr.run(S2)),
        "ch7 wmr.run S1 osqp": lambda: sim_digest(wmr.run(S1, solver="osqp")),
        "ch8 multi_agent.run FIELD8": lambda: sim_digest(ma.run(FIELD8)),
        "ch8 multi_agent.run n=10 daqp": lambda: ma_run("daqp", 10, 40),
        "ch8 multi_agent.run n=30 split": lambda: ma_run("split", 30, 40),
        "ch8 multi_agent.run n=10 osqp": lambda: ma_run("osqp", 10, 20),
        "ch8 multi_agent.run n=4 CLARABEL": lambda: ma_run("CLARABEL", 4, 5),
        "ch9 run_cbf_qp S1 qp2d": lambda: sim_digest(exp.run_cbf_qp(S1).sim),
        "ch9 run_cbf_qp S2 qp2d": lambda: sim_digest(exp.run_cbf_qp(S2).sim),
        "ch9 run_rrt S1 seed 0 filtered": lambda: sim_digest(exp.run_rrt(S1, 0, filtered=True).sim),
        "ch9 run_ampc S1": lambda: sim_digest(exp.run_ampc(S1).sim),
        "qp2d random 400": _qp2d_random,
        "scalar_box_qp random 2000": _scalar_random,
        "cbf_qp daqp/cvxpy random 200": _cbf_qp_random,
        "ch3 run_hocbf_qp CASE1": lambda: digest(*_hocbf()),
        "ch10 chase_run 1.0": lambda: sim_digest(R.chase_run(1.0, ROBUSTNESS)[0]),
        "ch10 disturbance_run robust": lambda: sim_digest(R.disturbance_run(0.2, True, ROBUSTNESS)),
    }


def _qp2d_random():
    from cbfkit.qp import cbf_qp       # the planar enumeration (was planning.qp2d)

    rng = np.random.default_rng(0)
    out = []
    for _ in range(400):
        k = int(rng.integers(1, 8))
        u = cbf_qp(rng.normal(size=2), rng.normal(size=(k, 2)), rng.normal(size=k), method="enumerate").u
        out.append(np.full(2, np.nan) if u is None else u)
    return digest(np.nan_to_num(np.array(out), nan=7.0))


def _scalar_random():
    from cbfkit.qp import cbf_qp       # the scalar box QP (was reachability.scalar_box_qp)

    rng = np.random.default_rng(1)
    out = []
    for _ in range(2000):
        a = float(rng.choice([0.0, 1e-15, 1.0])) * rng.normal()
        u_ref, b, hi = float(rng.normal()), float(rng.normal()), float(rng.uniform(-0.5, 1.0))
        r = cbf_qp(np.array([u_ref]), np.array([[a]]), np.array([b]), -1.0, hi, method="enumerate")
        out.append([7.0 if r.u is None else float(r.u[0]), float(r.status == "optimal")])
    return digest(np.array(out))


def _cbf_qp_random():
    from cbfkit.qp import cbf_qp

    rng = np.random.default_rng(2)
    out = []
    for i in range(200):
        k, m = int(rng.integers(3, 7)), int(rng.integers(2, 4))
        r = cbf_qp(rng.normal(size=m), rng.normal(size=(k, m)), rng.normal(size=k) - 1.0,
                   -2.0, 2.0, method="cvxpy" if i % 10 == 0 else "auto")
        out.append(np.concatenate([np.full(m, 7.0) if r.u is None else r.u, np.nan_to_num(r.multipliers, nan=7.0),
                                   [float(r.ok), r.retries], np.zeros(4 - m)]))
    return digest(*out)


def _hocbf():
    from cbfkit.hocbf import run_hocbf_qp
    from cbfkit.papers.lian2024.scenario import CASE1

    r = run_hocbf_qp(CASE1, 1.0, 1.0)
    return [r.x, r.u, r.u_ref]


def _numeric_kernels() -> list[str]:
    """The numpy SIMD features in use and the OpenBLAS kernels loaded (numpy's and scipy's): the
    last bits of a product depend on them, so another CPU, ``NPY_DISABLE_CPU_FEATURES`` or
    ``OPENBLAS_CORETYPE`` is another fingerprint (../shared/tools/numeric-variants)."""
    import ctypes

    import numpy as np
    import scipy.linalg  # noqa: F401  (loads scipy's OpenBLAS)

    try:
        from numpy._core._multiarray_umath import __cpu_features__ as feats
    except ImportError:                                   # numpy < 2
        from numpy.core._multiarray_umath import __cpu_features__ as feats
    cores = []
    try:
        libs = sorted({ln.split()[-1] for ln in open("/proc/self/maps") if "openblas" in ln.lower()
                       and ("/numpy.libs/" in ln or "/scipy.libs/" in ln)})    # not other packages' copies
    except OSError:
        libs = []
    for path in libs:
        lib = ctypes.CDLL(path)
        for sym in ("scipy_openblas_get_corename64_", "scipy_openblas_get_corename", "openblas_get_corename"):
            fn = getattr(lib, sym, None)
            if fn is not None:
                fn.restype = ctypes.c_char_p
                cores.append(fn().decode())
                break
    return [f"numpy {np.__version__} SIMD " + ",".join(sorted(k for k, v in feats.items() if v)),
            "OpenBLAS " + ",".join(sorted(set(cores)) or ["?"])]     # one entry per kernel name


def fingerprint() -> str:
    """The platform, back-end versions and numeric kernels the bits depend on (hashes are pinned
    on one; elsewhere the comparison is skipped and the chapters' nbval checks decide)."""
    import platform
    from importlib.metadata import version

    pkgs = ("numpy", "scipy", "daqp", "cvxpy", "clarabel", "osqp")
    return "; ".join([sys.platform, platform.machine(), platform.python_version()]
                     + [f"{p} {version(p)}" for p in pkgs] + _numeric_kernels())


FINGERPRINT = "platform"


@pytest.fixture(scope="module")
def pinned() -> dict:
    data = json.loads(OUT.read_text())
    if data[FINGERPRINT] != fingerprint():
        pytest.skip(f"hashes pinned on {data[FINGERPRINT]!r}, not {fingerprint()!r}")
    return data


@pytest.mark.parametrize("name", sorted(k for k in json.loads(OUT.read_text()) if k != FINGERPRINT))
def test_bit_identical_to_main(name, pinned):
    assert instances()[name]() == pinned[name]


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    got = {name: fn() for name, fn in instances().items()}
    got[FINGERPRINT] = fingerprint()
    if "--write" in argv:
        OUT.write_text(json.dumps(got, indent=1, sort_keys=True) + "\n")
        print(f"wrote {OUT}")
    for k, v in got.items():
        print(f"{k:40s} {v}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
