"""The real-time DCBF MPC path (``solver="rt"``: condensed SQP + DAQP) against the reference
(IPOPT) path on every DCBF row chapter 3 reports: same steps, status and verdict."""
import numpy as np
import pytest

pytest.importorskip("daqp")

from cbfkit.papers.lian2024 import corrected as lc  # noqa: E402
from cbfkit.mpc.dcbf import _verdict_of, run_dcbf_mpc, trajectory_difference  # noqa: E402
from cbfkit.papers.lian2024.scenario import CASE2  # noqa: E402

ROWS = [(t, scn, p["N"], p["gamma"], "stop" if m == "dcbf_mpc_stop" else "none", "squared")
        for t, scn, m, p in lc.specs() if m.startswith("dcbf")]
ROWS += [("barrier-form", CASE2, lc.GAMMA_SWEEP_N, g, "none", "distance") for g in lc.GAMMAS]   # chapter 3 cell 16


def test_rows_cover_chapter_3():
    assert len(ROWS) == 28 and {r[0] for r in ROWS} >= {"I-dcbf", "II-dcbf", "III-dcbf", "IV-dcbf",
                                                         "II-stop", "IV-stop"}


@pytest.mark.parametrize("table, scn, N, gamma, terminal, barrier", ROWS,
                         ids=[f"{r[0]}-N{r[2]}-g{r[3]}-{r[5]}" for r in ROWS])
def test_rt_path_matches_reference(table, scn, N, gamma, terminal, barrier):
    ref = run_dcbf_mpc(scn, N, gamma, terminal=terminal, barrier=barrier)
    rt = run_dcbf_mpc(scn, N, gamma, terminal=terminal, barrier=barrier, solver="rt")
    assert (rt.steps, rt.status) == (ref.steps, ref.status)
    assert _verdict_of(scn, rt.x, rt.centers, rt.radii)[1] == _verdict_of(scn, ref.x, ref.centers, ref.radii)[1]
    # Case I is symmetric about x = y and its stop rows creep along the obstacle, where the
    # last digits of each solve (IPOPT's interior point vs the SQP's vertex) move the creep by
    # centimetres without changing steps, status or verdict; elsewhere the paths agree closely.
    loose = scn.case == 1 and terminal == "stop"
    assert trajectory_difference(rt.x, ref.x, symmetric=scn.case == 1) < (0.05 if loose else 1e-4)
    # The two paths stop at different solver tolerances (IPOPT 1e-8, the SQP's step 1e-9), so
    # their costs agree to what those allow, not to round-off: typically 1e-7 relative, and
    # 1.6e-6 on case I, N = 20 under OpenBLAS Prescott + numpy's baseline SIMD (measured).
    assert rt.total_cost == pytest.approx(ref.total_cost, rel=1e-2 if loose else 1e-5)
    h = rt.h.T                                               # (n_obs, T+1): (DCBF) along the closed loop
    assert np.all(h[:, 1:] >= (1 - gamma) * h[:, :-1] - 1e-6 * (1 + np.abs(h[:, :-1])))


def test_rt_bad_solver_name():
    from cbfkit.errors import CbfkitError

    with pytest.raises(CbfkitError, match="solver"):
        run_dcbf_mpc(CASE2, 10, 0.5, solver="realtime")


@pytest.mark.parametrize("gamma", [0.5, 0.9])
def test_rt_stop_rows_converge_like_newton(gamma):
    """Terminal "stop": the equality rows pin U_{N-1}, so its damping term is ||E (U - U^i)||^2,
    constant on the QP's equality set. The SQP then takes 2 iterations on the median step (the
    proximal term on U_{N-1} alone made it 8, with a step re-solved by IPOPT on each run)."""
    (_, scn, N, g, term, bar), = [r for r in ROWS if r[0] == "II-stop" and r[3] == gamma]
    rt = run_dcbf_mpc(scn, N, g, terminal=term, barrier=bar, solver="rt")
    assert np.median(rt.iterations) <= 2
    assert "re-solved by IPOPT" not in rt.message
    assert len(rt.solve_cpu_ms) == len(rt.solve_ms) == rt.steps and np.all(rt.solve_cpu_ms >= 0)


def test_rt_stop_row_needs_no_eigenvalue_clipping(monkeypatch):
    """Terminal "stop": the equalities v(X_N) = 0 are held by every QP, so the convexification
    ladder penalises them with the active (DCBF) rows; the Lagrangian Hessian is then positive
    definite on the right null space and bench_mpc's stop row needs no eigenvalue clipping
    (without the equalities in the ladder: 29 clipped iterations, ~0.1 ms each)."""
    from cbfkit.mpc import dcbf as M

    calls = []
    orig = M._convexified
    monkeypatch.setattr(M, "_convexified", lambda *a: calls.append(orig(*a)) or calls[-1])
    rt = M.run_dcbf_mpc(CASE2, 10, 0.5, terminal="stop", solver="rt")
    assert rt.status == "completed" and len(calls) > 50
    assert sum(not ok for _, ok in calls) == 0


def test_rt_certified_infeasible_rows_agree_with_ipopt():
    """Chapter 3's case I rows at gamma 0.5 / 0.7 / 0.9 end infeasible at step 14; the
    real-time path proves that itself (no IPOPT: at 0.7 / 0.9 the chain h(X_10) >= (1-gamma)^10
    h(x_0) fails over the reachable box, at 0.5 the single row from X_9 to X_10 does), and the
    reference's IPOPT agrees that step is infeasible."""
    from cbfkit.papers.lian2024.scenario import CASE1

    for g, kind in ((0.5, "the (DCBF) row of obstacle 0 from X_9 to X_10"), (0.7, "obstacle 0 at X_10"),
                    (0.9, "obstacle 0 at X_10")):
        ref = run_dcbf_mpc(CASE1, 10, g)
        rt = run_dcbf_mpc(CASE1, 10, g, solver="rt")
        assert (rt.steps, rt.status) == (ref.steps, ref.status) == (14, "infeasible")
        assert rt.message.startswith(f"the real-time path returned 'Infeasible (reachable-box certificate: {kind} ")
        assert "re-solved by IPOPT" not in rt.message
        assert "IPOPT" in ref.message and "certificate" not in ref.message


def test_row_max_is_the_maximum_over_the_box():
    """_row_max (the single-row certificate) bounds every sampled input sequence (sound) and
    is reached to round-off by a local maximiser from some start (exact for the double
    integrator), on random offsets and decay rates."""
    from scipy.optimize import minimize

    from cbfkit.mpc import dcbf as M

    rt = M._rt_solver(10, 2, "squared", "none", M._scn_key(CASE2))
    G = 2.0 * rt.Gp
    rng = np.random.default_rng(1)
    for _ in range(6):
        D, beta = rng.normal(0.0, 2.0, (1, 11, 2)), rng.uniform(0.0, 1.0)
        bound = M._row_max(D, G, beta)[0]
        for k in (0, 5, 9):
            def row(v):
                p1, p0 = D[0, k + 1] + G[k + 1] @ v, D[0, k] + G[k] @ v
                return p1 @ p1 - beta * (p0 @ p0)
            V = np.vstack([rng.uniform(-1, 1, (500, 20)), rng.choice([-1.0, 1.0], (500, 20))])
            assert max(row(v) for v in V) <= bound[k] + 1e-12
            best = max(-minimize(lambda v: -row(v), rng.uniform(-1, 1, 20), bounds=[(-1, 1)] * 20).fun
                       for _ in range(8))
            assert best >= bound[k] - 1e-9 * (1 + abs(bound[k]))


def test_rt_certificate_is_sound_on_solved_steps():
    """The certificate claims infeasibility only where no input sequence is feasible: at every
    step that a solver solved (a feasible point exists) it must stay silent, on every row."""
    from cbfkit.mpc import dcbf as M

    calls = []
    orig = M._Condensed.solve

    def spy(self, w0, x0, C, rs, gamma, *active):
        sol, st = orig(self, w0, x0, C, rs, gamma, *active)
        calls.append((self, x0.copy(), C.copy(), rs, gamma, st))
        return sol, st

    M._Condensed.solve = spy
    try:
        for (_, scn, N, gamma, terminal, barrier) in ROWS[::3]:
            run_dcbf_mpc(scn, N, gamma, terminal=terminal, barrier=barrier, solver="rt")
    finally:
        M._Condensed.solve = orig
    solved = [c for c in calls if c[5]["success"]]
    assert len(solved) > 500
    for self, x0, C, rs, gamma, _ in solved:
        assert self.infeasibility_certificate(self.Phi @ x0, x0, C, rs, gamma) is None


def test_rt_certificate_fires_on_an_obviously_infeasible_state():
    """1 m from the static disk's surface, heading at it at 8 m/s with |u| <= 2 m/s^2: every
    input sequence enters the disk; both the certificate and IPOPT say so."""
    from cbfkit.mpc import dcbf as M
    from cbfkit.papers.lian2024.scenario import CASE1

    rt = M._rt_solver(10, 1, "squared", "none", M._scn_key(CASE1))
    c, r = np.array([5.0, 5.0]), M.obstacle_radii(CASE1)
    x0 = np.r_[c - (r[0] + 1.0) / np.sqrt(2), 8 / np.sqrt(2), 8 / np.sqrt(2)]
    C = M.obstacle_centers(CASE1, 0, 11)
    cert = rt.infeasibility_certificate(rt.Phi @ x0, x0, C, r, 0.5)
    assert cert is not None and cert[2] < 0
    built = M._fast_solver(10, 1, "squared", "none", M._scn_key(CASE1))
    p = np.r_[x0, 0.5, C[0, :, 0], C[0, :, 1], r[0]]
    built.solver(x0=np.zeros(4 * 11 + 20), p=p, lbg=built.lbg, ubg=built.ubg, lbx=built.lbx, ubx=built.ubx)
    assert "Infeasible" in built.solver.stats()["return_status"]


def test_rt_accepts_a_stall_at_a_stationary_point():
    """Case I, gamma 0.2, step 17-18: the SQP reaches a point that is stationary to 1e-9
    (the same U_0 as IPOPT; the cost-free U_{N-1} at its bound) where the Lagrangian Hessian
    needs eigenvalue clipping; the clipped steps then drift by ~1e-8 per iteration without
    growing. Without accepting that stall the last phase ran out of iterations and IPOPT
    re-solved 2 steps (measured under OpenBLAS Prescott + numpy's baseline SIMD, where the
    round-off lands there; as-is it happened after any change of the QP's round-off)."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    code = ("from cbfkit.mpc.dcbf import run_dcbf_mpc; from cbfkit.papers.lian2024.scenario import CASE1; "
            "r = run_dcbf_mpc(CASE1, 10, 0.2, solver='rt'); print(r.steps, r.status, repr(r.message))")
    root = str(Path(__file__).resolve().parents[1])
    env = {**os.environ, "PYTHONPATH": root + os.pathsep + os.environ.get("PYTHONPATH", ""),
           "OPENBLAS_CORETYPE": "Prescott",
           "NPY_DISABLE_CPU_FEATURES": "X86_V3 X86_V4 AVX512_ICL AVX512_SPR AVX512F AVX2 FMA3"}
    out = subprocess.run([sys.executable, "-c", code], check=True, cwd=root, env=env,
                         capture_output=True, text=True).stdout
    assert out.strip() == "81 completed ''", out
    rt = run_dcbf_mpc(__import__("cbfkit.papers.lian2024.scenario", fromlist=["CASE1"]).CASE1, 10, 0.2, solver="rt")
    assert (rt.steps, rt.status, rt.message) == (81, "completed", "")


def test_plant_matrices_computed_once_per_dt(monkeypatch):
    """run_dcbf_mpc takes A_d, B_d from a per-dt cache: scipy's expm behind them wakes an
    OpenBLAS worker thread that spins for ~0.1 s of CPU, more than a whole real-time run."""
    from cbfkit.mpc import dcbf as M

    M.run_dcbf_mpc(CASE2, 10, 0.5, solver="rt", max_steps=1)
    calls = []
    monkeypatch.setattr(M, "double_integrator_discrete", lambda dt: calls.append(dt))
    M.run_dcbf_mpc(CASE2, 10, 0.5, solver="rt", max_steps=2)
    assert calls == []
    A, B = M._plant(CASE2.dt)
    assert not A.flags.writeable and not B.flags.writeable


def test_discretisation_evaluates_expm_once_per_dt(monkeypatch):
    """dynamics.double_integrator_discrete evaluates scipy's expm once per dt in a process: the
    expm's LU solve wakes scipy's OpenBLAS worker thread, which then spins for ~0.1 s of CPU
    (counted in the first real-time steps after a solver was built). Each call still returns
    fresh writeable copies with the same bits."""
    import scipy.linalg

    from cbfkit.dynamics import double_integrator_discrete

    A1, B1 = double_integrator_discrete(0.0731)
    monkeypatch.setattr(scipy.linalg, "expm", lambda M: (_ for _ in ()).throw(AssertionError("expm called")))
    A2, B2 = double_integrator_discrete(0.0731)
    assert np.array_equal(A1, A2) and np.array_equal(B1, B2)
    A2[0, 0] = B2[0, 0] = 7.0
    A3, B3 = double_integrator_discrete(0.0731)
    assert A3[0, 0] == A1[0, 0] and B3[0, 0] == B1[0, 0] and A3.flags.writeable and B3.flags.writeable


def test_convexified_clips_like_numpy_eigh():
    """The eigenvalue clipping (scipy's eigh) gives numpy's result and a positive definite matrix."""
    from cbfkit.mpc.dcbf import _convexified

    rng = np.random.default_rng(3)
    for n in (20, 40):
        M_ = rng.standard_normal((n, n))
        H = M_ + M_.T
        J = np.zeros((0, n))
        Hc, ladder = _convexified(H, J, np.zeros(n, bool))
        assert not ladder
        ev, V = np.linalg.eigh(H)
        ref = (V * np.maximum(ev, 1e-6 * ev.max())) @ V.T
        assert np.abs(Hc - ref).max() < 1e-10 * np.abs(H).max()
        np.linalg.cholesky(Hc)


BENCH_ROWS = [(c, 10, g, "none") for c in (1, 2) for g in (0.2, 0.5, 0.7, 0.9)] + [(2, 20, 0.5, "none"), (2, 10, 0.5, "stop")]


@pytest.mark.parametrize("case, N, gamma, terminal", BENCH_ROWS)
def test_rt_benchmark_rows_solve_every_step_without_ipopt(case, N, gamma, terminal):
    """scripts/bench_mpc.py's rows: the real-time path re-solves at most two steps with IPOPT,
    and no run ends in IPOPT (the infeasible case I rows end with the path's own certificate;
    before the single-row certificate, case I gamma 0.5's last step went to IPOPT and its
    retries, about 80 ms).

    How many steps fall back is a round-off-sensitive count (the SQP stops at a tolerance):
    0 on every row as-is and under OpenBLAS Prescott + numpy baseline SIMD (there case I
    gamma 0.2 fell back on 2 steps before the stall rule, test above); the verdicts and step
    counts agree with the reference in every variant (the tests above)."""
    import re

    from cbfkit.papers.lian2024.scenario import CASE1

    rt = run_dcbf_mpc({1: CASE1, 2: CASE2}[case], N, gamma, terminal=terminal, solver="rt")
    m = re.search(r"(\d+) step\(s\) re-solved by IPOPT", rt.message)
    assert (int(m.group(1)) if m else 0) in (0, 1, 2)
    assert not rt.message.startswith("IPOPT returned")


def test_rt_kkt_acceptance_is_a_fixed_point():
    """A step the SQP accepts by its least-squares KKT test (``_Condensed._kkt``: before the
    step size falls to ``_RT_KKT_STEP``) is a KKT point of the problem: the convex QP linearised
    there has the zero step as its solution, so re-solving from the accepted inputs returns them
    (to 1e-7 m/s^2); and ``_kkt`` rejects the same point with one input pushed off its bound."""
    from cbfkit.mpc import dcbf as M

    calls, accepted = [], []
    orig_solve, orig_kkt = M._Condensed.solve, M._Condensed._kkt

    def kkt(self, U, lam_qp, J, c, g0):
        ok = orig_kkt(self, U, lam_qp, J, c, g0)
        if ok:
            accepted.append((U.copy(), lam_qp.copy(), J.copy(), c.copy(), g0.copy()))
        return ok

    def solve(self, w0, x0, C, rs, gamma, *active):
        n = len(accepted)
        sol, st = orig_solve(self, w0, x0, C, rs, gamma, *active)
        if len(accepted) > n and st["success"]:
            calls.append((self, x0.copy(), C.copy(), rs, gamma, sol["x"].copy()))
        return sol, st

    M._Condensed._kkt, M._Condensed.solve = kkt, solve
    try:
        run_dcbf_mpc(CASE2, 20, 0.5, solver="rt")
    finally:
        M._Condensed._kkt, M._Condensed.solve = orig_kkt, orig_solve
    assert len(calls) >= 5
    for self, x0, C, rs, gamma, w in calls:
        sol, st = self.solve(w, x0, C, rs, gamma)
        nU = 2 * self.N
        assert st["success"] and np.abs(sol["x"][-nU:] - w[-nU:]).max() < 1e-7
    self = calls[0][0]
    U, lam_qp, J, c, g0 = accepted[-1]
    i = int(np.flatnonzero(lam_qp[:len(U)] != 0.0)[0])             # an input held at a bound
    V = U.copy()
    V[i] *= 0.5
    assert not orig_kkt(self, V, lam_qp, J, c, g0)


def test_rt_refuses_between_samples():
    """The condensed real-time path has only the sample rows: between_samples=True is an
    error naming both options, never a silent fallback to the sample rows."""
    from cbfkit.errors import CbfkitError

    with pytest.raises(CbfkitError, match=r"solver='rt' does not implement between_samples=True"):
        run_dcbf_mpc(CASE2, 10, 0.5, solver="rt", between_samples=True)
