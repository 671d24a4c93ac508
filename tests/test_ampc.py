"""Adaptive MPC for the unicycle (chapter 9): linearisation, half-planes, closed loop."""
import numpy as np
import pytest
from scipy.linalg import expm

from cbfkit import CbfkitError
from cbfkit.mpc.adaptive import AdaptiveMPC, AMPCParams, linearise, tangent_halfplane
from cbfkit.barriers import disk, ellipse
from cbfkit.dynamics import unicycle
from cbfkit.sim import simulate


def test_linearisation_is_the_exact_zoh_of_the_jacobian():
    rng = np.random.default_rng(1)
    for _ in range(10):
        x0 = rng.normal(size=3); u0 = rng.normal(size=2); dt = rng.uniform(0.01, 0.3)
        Ad, Bd = linearise(x0, u0, dt)
        c, s = np.cos(x0[2]), np.sin(x0[2])
        A = np.array([[0, 0, -u0[0] * s], [0, 0, u0[0] * c], [0, 0, 0]])
        B = np.array([[c, 0], [s, 0], [0, 1]])
        M = np.zeros((5, 5)); M[:3, :3] = A; M[:3, 3:] = B
        E = expm(M * dt)
        np.testing.assert_allclose(Ad, E[:3, :3], atol=1e-12)
        np.testing.assert_allclose(Bd, E[:3, 3:], atol=1e-12)


def test_linearisation_predicts_the_unicycle_to_second_order():
    x0 = np.array([0.3, -0.2, 0.7]); u = np.array([0.8, 0.5]); dt = 0.05
    Ad, Bd = linearise(x0, u, dt)
    uni = unicycle()
    # one exact step from x0 (fine RK4) against the linear prediction e1 = Bd u
    x = x0.copy()
    for _ in range(100):
        k1 = uni(x, u); k2 = uni(x + dt / 200 * k1, u); k3 = uni(x + dt / 200 * k2, u); k4 = uni(x + dt / 100 * k3, u)
        x = x + dt / 600 * (k1 + 2 * k2 + 2 * k3 + k4)
    err = np.linalg.norm(x - (x0 + Bd @ u))
    assert err < 1e-4 and err > 0          # O(dt^3) for a model linearised about (x0, u)


def test_tangent_halfplane_lies_inside_the_safe_set():
    rng = np.random.default_rng(2)
    for bar in (disk((1.0, -0.5), 0.7), ellipse((0.0, 1.0), (1.2, 0.4), 0.6)):
        for _ in range(20):
            pbar = bar.c + rng.normal(size=2) * 3
            n, r = tangent_halfplane(bar, pbar)
            P = rng.uniform(-6, 6, size=(4000, 2))
            inside_half = P @ n >= r
            g = np.sqrt(np.einsum("ij,jk,ik->i", P - bar.c, bar.Em, P - bar.c)) - bar.rho
            assert np.all(g[inside_half] >= -1e-12)


def test_tangent_halfplane_of_a_disk_is_its_supporting_line():
    bar = disk((0.0, 0.0), 1.0)
    n, r = tangent_halfplane(bar, (3.0, 0.0))
    np.testing.assert_allclose(n, [1.0, 0.0]); assert r == pytest.approx(1.0)


def test_ampc_closed_loop_reaches_goal_safely_within_bounds():
    bars = [disk((0.0, 0.3), 0.6).inflate(0.35)]
    goal = np.array([2.5, 0.0])
    P = AMPCParams(horizon=15, dt=0.1, a=0.15, v_max=0.8, omega_max=1.5, v_min=0.0)
    ctrl = AdaptiveMPC(goal, bars, P)
    res = simulate(unicycle(), ctrl, np.array([-2.5, 0.0, 0.0]), 12.0, 0.1)
    assert res.completed
    p = res.x[:, :2] + 0.15 * np.column_stack([np.cos(res.x[:, 2]), np.sin(res.x[:, 2])])
    assert np.linalg.norm(p[-1] - goal) < 0.02
    clearance = bars[0].distance_lower_bound(res.x[:, :2])
    assert clearance.min() > -1e-3                 # constraints hold at the samples
    assert res.u[:, 0].min() >= -1e-9 and res.u[:, 0].max() <= 0.8 + 1e-9
    assert np.abs(res.u[:, 1]).max() <= 1.5 + 1e-9
    assert max(ctrl.max_slack) < 1e-3 and len(ctrl.solve_ms) == len(res.u)


def test_ampc_rejects_bad_parameters():
    with pytest.raises(CbfkitError, match="horizon"):
        AMPCParams(horizon=0)
    with pytest.raises(CbfkitError, match="solver"):
        AMPCParams(solver="ECOS")
    with pytest.raises(CbfkitError, match="backend"):
        AMPCParams(backend="casadi")
    with pytest.raises(CbfkitError, match="v_min"):
        AMPCParams(v_min=2.0, v_max=1.0)
    with pytest.raises(CbfkitError, match="goal"):
        AdaptiveMPC((0.0, np.nan), [], AMPCParams())


def test_direct_clarabel_assembly_matches_the_cvxpy_formulation():
    bars = [disk((0.0, 0.3), 0.6).inflate(0.35), disk((1.5, -0.8), 0.4).inflate(0.35)]
    runs = {}
    for be in ("direct", "cvxpy"):
        P = AMPCParams(horizon=10, dt=0.1, a=0.15, v_max=0.8, omega_max=1.5, v_min=0.0, backend=be)
        runs[be] = simulate(unicycle(), AdaptiveMPC((2.5, 0.0), bars, P), np.array([-2.5, 0.0, 0.0]), 4.0, 0.1)
    np.testing.assert_allclose(runs["direct"].u, runs["cvxpy"].u, atol=2e-4)
    np.testing.assert_allclose(runs["direct"].x, runs["cvxpy"].x, atol=2e-5)


@pytest.mark.parametrize("backend", ["direct", "cvxpy"])
def test_an_almost_solved_step_is_reported_inaccurate_not_optimal(backend, monkeypatch):
    """Clarabel's AlmostSolved (cvxpy's optimal_inaccurate) was reported "optimal"; the step
    is now "optimal_inaccurate", its message names the back end's verdict, and simulate ends
    the run there (solver_error) instead of running on."""
    bars = [disk((0.0, 0.3), 0.6).inflate(0.35)]
    goal = np.array([2.5, 0.0])
    x0 = np.array([-2.0, 0.0, 0.0])
    params = AMPCParams(backend=backend)
    if backend == "direct":
        import clarabel

        real = clarabel.DefaultSolver

        class Almost:
            def __init__(self, *a):
                self._s = real(*a)

            def solve(self):
                sol = self._s.solve()
                return type("Sol", (), {"status": "AlmostSolved", "x": sol.x})()

        monkeypatch.setattr(clarabel, "DefaultSolver", Almost)
    else:
        import cbfkit.qp as qpmod

        real = qpmod.cvxpy_solve

        def almost(prob, solver=None, **opts):
            real(prob, solver, **opts)
            return "optimal_inaccurate", f"cvxpy {solver}: optimal_inaccurate"

        monkeypatch.setattr(qpmod, "cvxpy_solve", almost)
    ctrl = AdaptiveMPC(goal, bars, params)
    step = ctrl(0.0, x0)
    assert step.status == "optimal_inaccurate" and step.u is not None and np.all(np.isfinite(step.u))
    assert "AlmostSolved" in ctrl.messages[-1] or "optimal_inaccurate" in ctrl.messages[-1]
    run = simulate(unicycle(), AdaptiveMPC(goal, bars, params), x0, 1.0, params.dt, on_failure="stop")
    assert run.status == "solver_error" and run.step_status[-1] == "optimal_inaccurate" and run.steps == 1
