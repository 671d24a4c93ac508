"""The real-time DCBF MPC path (``solver="rt"``: condensed SQP + DAQP) against the reference
(IPOPT) path on every DCBF row chapter 3 reports: same steps, status and verdict."""
import numpy as np
import pytest

pytest.importorskip("daqp")

from cbfkit.papers.lian2024 import corrected as lc  # noqa: E402
from cbfkit.mpc_dcbf import _verdict_of, run_dcbf_mpc, trajectory_difference  # noqa: E402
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
    h = rt.h()                                               # (DCBF) along the closed loop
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
