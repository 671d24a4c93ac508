"""Tests of the cbfkit core: dynamics, barriers, the CBF-QP filter, simulation, CLI."""
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cbfkit import CbfkitError, SolverError
from cbfkit.barriers import QuadraticBarrier, check_start_safe, disk, ellipse, lie_derivatives
from cbfkit.dynamics import (double_integrator_discrete, double_integrator_matrices, input_bound_rows,
                             lookahead_inverse, lookahead_jacobian, lookahead_point,
                             point_velocity_from_unicycle_input, single_integrator, unicycle,
                             unicycle_input_from_point_velocity)
from cbfkit.scenes import RobotParams
from cbfkit.qp import cbf_qp, cbf_rows
from cbfkit.filters import make_safety_filter
from cbfkit.sim import ControlStep, filtered_controller, simulate

# ---------------------------------------------------------------- dynamics

def test_c2d_matches_paper_b_matrices():
    A, B = double_integrator_discrete(0.1)
    A_paper = np.array([[1, 0, .1, 0], [0, 1, 0, .1], [0, 0, 1, 0], [0, 0, 0, 1]])
    B_paper = np.array([[.005, 0], [0, .005], [.1, 0], [0, .1]])
    np.testing.assert_allclose(A, A_paper, rtol=0, atol=1e-15)
    np.testing.assert_allclose(B, B_paper, rtol=0, atol=1e-15)


def test_zoh_is_bit_identical_to_python_control_c2d():
    control = pytest.importorskip("control")
    A0, B0 = double_integrator_matrices()
    rng = np.random.default_rng(0)
    dts = [0.1, 0.05, 0.02, 0.2, 0.01, 0.5, 1.0, *rng.uniform(1e-4, 1.0, 30), *10 ** rng.uniform(-6, 1.5, 20)]
    for dt in dts:
        ref = control.c2d(control.ss(A0, B0, np.eye(4), np.zeros((4, 2))), float(dt), method="zoh")
        A, B = double_integrator_discrete(float(dt))
        assert np.array_equal(A, np.asarray(ref.A)) and np.array_equal(B, np.asarray(ref.B)), dt


def test_discretising_does_not_import_python_control():
    code = ("import sys; from cbfkit.dynamics import double_integrator_discrete; import cbfkit.mpc.dcbf; "
            "double_integrator_discrete(0.1); assert 'control' not in sys.modules, 'control imported'")
    root = str(Path(__file__).resolve().parents[1])
    env = {**os.environ, "PYTHONPATH": root + os.pathsep + os.environ.get("PYTHONPATH", "")}
    subprocess.run([sys.executable, "-c", code], check=True, cwd=root, env=env)


def test_c2d_rejects_bad_dt():
    for dt in (0.0, -0.1, np.nan, np.inf):
        with pytest.raises(CbfkitError, match="dt"):
            double_integrator_discrete(dt)


def test_lookahead_jacobian_is_derivative_and_inverse():
    rng = np.random.default_rng(0)
    uni = unicycle()
    for _ in range(20):
        x = rng.normal(size=3)
        u = rng.normal(size=2)
        a = rng.uniform(0.05, 1.0)
        eps = 1e-6
        p_dot = (lookahead_point(x + eps * uni(x, u), a) - lookahead_point(x - eps * uni(x, u), a)) / (2 * eps)
        np.testing.assert_allclose(p_dot, lookahead_jacobian(x[2], a) @ u, atol=1e-8)
        np.testing.assert_allclose(lookahead_inverse(x[2], a) @ lookahead_jacobian(x[2], a), np.eye(2), atol=1e-12)


def test_lookahead_conversion_is_one_form_bit_for_bit():
    """THE conversion (v, omega) = T^-1 u_p: the entries of lookahead_inverse applied one by
    one (no BLAS product), the rows of input_bound_rows, a batch row by row equal to single
    calls, and the forward map its inverse; all compared with ==."""
    rng = np.random.default_rng(3)
    n = 400
    X = rng.uniform(-5, 5, (n, 3)); X[:, 2] = rng.uniform(-7, 7, n)
    U = rng.normal(size=(n, 2))
    rob = RobotParams(lookahead=0.2)
    a = rob.lookahead
    batch = unicycle_input_from_point_velocity(X, U, a)
    assert batch.shape == (n, 2)
    for x, u, vw in zip(X, U, batch):
        Ti = lookahead_inverse(x[2], a)
        one = unicycle_input_from_point_velocity(x, u, a)
        assert one.tolist() == vw.tolist()
        assert one.tolist() == [Ti[0, 0] * u[0] + Ti[0, 1] * u[1], Ti[1, 0] * u[0] + Ti[1, 1] * u[1]]
        A, b = input_bound_rows(x[2], rob)
        assert A.tolist() == [Ti[0].tolist(), (-Ti[0]).tolist(), Ti[1].tolist(), (-Ti[1]).tolist()]
        assert b.tolist() == [rob.v_min, -rob.v_max, -rob.omega_max, -rob.omega_max]
    fwd = point_velocity_from_unicycle_input(X, batch, a)
    np.testing.assert_allclose(fwd, U, rtol=0, atol=1e-12)
    np.testing.assert_allclose(fwd, np.einsum("nij,nj->ni", [lookahead_jacobian(t, a) for t in X[:, 2]], batch),
                               rtol=0, atol=1e-12)
    with pytest.raises(CbfkitError, match="look-ahead"):
        unicycle_input_from_point_velocity(X[0], U[0], 0.0)


def test_lookahead_rejects_nonpositive_distance():
    with pytest.raises(CbfkitError, match="look-ahead"):
        lookahead_point(np.zeros(3), 0.0)

# ---------------------------------------------------------------- barriers

def test_disk_value_grad_hess():
    b = disk((1.0, 2.0), 0.5)
    p = np.array([2.0, 2.0])
    assert b.value(p) == pytest.approx(1.0 - 0.25)
    np.testing.assert_allclose(b.grad(p), [2.0, 0.0])
    np.testing.assert_allclose(b.hess(), 2 * np.eye(2))
    # batch shapes
    P = np.zeros((3, 4, 2))
    assert b.value(P).shape == (3, 4) and b.grad(P).shape == (3, 4, 2)


def test_barrier_gradient_finite_difference():
    b = ellipse((0.3, -0.2), (2.0, 0.5), angle=0.7)
    rng = np.random.default_rng(1)
    for _ in range(10):
        p = rng.normal(size=2)
        e = 1e-6
        fd = np.array([(b.value(p + e * d) - b.value(p - e * d)) / (2 * e) for d in np.eye(2)])
        np.testing.assert_allclose(b.grad(p), fd, atol=1e-7)


def test_ellipse_semi_axes_and_boundary():
    b = ellipse((0, 0), (3.0, 1.0), angle=np.pi / 6)
    np.testing.assert_allclose(sorted(b.semi_axes), [1.0, 3.0])
    tip = 3.0 * np.array([np.cos(np.pi / 6), np.sin(np.pi / 6)])
    assert abs(b.value(tip)) < 1e-12


def test_disk_inflation_is_exact():
    b = disk((0, 0), 1.0).inflate(0.5)
    assert b.rho == pytest.approx(1.5)
    assert abs(b.value([1.5, 0.0])) < 1e-12


@settings(max_examples=60, deadline=None)
@given(a=st.floats(0.2, 5.0), b=st.floats(0.2, 5.0), ang=st.floats(0, np.pi), r=st.floats(0.0, 2.0),
       phi=st.floats(0, 2 * np.pi))
def test_ellipse_inflation_is_conservative(a, b, ang, r, phi):
    """Every point within distance r of the ellipse lies inside the inflated ellipse."""
    e = ellipse((0, 0), (a, b), ang)
    big = e.inflate(r)
    # a boundary point of the ellipse, pushed r along its outward normal
    R = np.array([[np.cos(ang), -np.sin(ang)], [np.sin(ang), np.cos(ang)]])
    q = R @ np.array([a * np.cos(phi), b * np.sin(phi)])
    n = e.grad(q); n /= np.linalg.norm(n)
    assert big.value(q + r * n) <= 1e-9


def test_naive_ellipse_inflation_is_not_conservative():
    """The documented counterexample: semi-axes (a+r, b+r) miss oblique points."""
    a, b, r = 10.0, 1.0, 1.0
    e = ellipse((0, 0), (a, b))
    naive = ellipse((0, 0), (a + r, b + r))
    phi = np.linspace(0, 2 * np.pi, 721)
    q = np.stack([a * np.cos(phi), b * np.sin(phi)], 1)
    n = e.grad(q); n /= np.linalg.norm(n, axis=1, keepdims=True)
    assert naive.value(q + r * n).max() > 0.05


def test_barrier_validation():
    with pytest.raises(CbfkitError, match="radius"):
        disk((0, 0), 0.0)
    with pytest.raises(CbfkitError, match="radius"):
        disk((0, 0), -1.0)
    with pytest.raises(CbfkitError, match="center"):
        disk((0, np.nan), 1.0)
    with pytest.raises(CbfkitError, match="shape"):
        disk((0, 0, 0), 1.0)
    with pytest.raises(CbfkitError, match="positive definite"):
        QuadraticBarrier((0, 0), ((1, 0), (0, -1)), 1.0)
    with pytest.raises(CbfkitError, match="inside obstacle 0"):
        check_start_safe([disk((0, 0), 1.0)], (0.5, 0.0))


def test_lie_derivatives():
    Lf, Lg = lie_derivatives(np.array([1.0, 2.0]), np.array([3.0, 4.0]), np.eye(2))
    assert Lf == 11.0
    np.testing.assert_allclose(Lg, [1.0, 2.0])

# ---------------------------------------------------------------- CBF-QP

TIGHT = dict(tol_gap_abs=1e-12, tol_gap_rel=1e-12, tol_feas=1e-12, tol_ktratio=1e-10)


def _random_instance(rng, k, m):
    u_ref = rng.normal(size=m) * 10 ** rng.uniform(-2, 2)
    A = rng.normal(size=(k, m)) * 10 ** rng.uniform(-2, 2, size=(k, 1))
    b = rng.normal(size=k) * 10 ** rng.uniform(-2, 2)
    if k == 2 and rng.uniform() < 0.2:      # (anti)parallel rows
        A[1] = A[0] * rng.choice([-1, 1]) * rng.uniform(0.5, 2)
    return u_ref, A, b


@settings(max_examples=150, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), k=st.sampled_from([1, 2]), m=st.sampled_from([1, 2, 3]))
def test_closed_form_equals_cvxpy(seed, k, m):
    rng = np.random.default_rng(seed)
    u_ref, A, b = _random_instance(rng, k, m)
    cf = cbf_qp(u_ref, A, b, method="closed_form")
    cv = cbf_qp(u_ref, A, b, method="cvxpy", solver_opts=TIGHT)
    if cv.status == "infeasible":
        assert cf.status == "infeasible"
        return
    if cv.status != "optimal":      # solver did not converge to tolerance: nothing to compare
        return
    assert cf.ok, (u_ref, A, b)
    scale = np.linalg.norm(u_ref) + np.abs(b).max() / np.abs(A).max() + 1e-300
    assert np.linalg.norm(cf.u - cv.u) <= 1e-6 * scale
    # closed form is the exact optimum: its cost is never above the solver's, up to round-off
    # relative to the cost itself (nearly parallel rows give huge multipliers and costs)
    J_cf, J_cv = np.sum((cf.u - u_ref) ** 2), np.sum((cv.u - u_ref) ** 2)
    assert J_cf <= J_cv + 1e-9 * (scale**2 + J_cv)


@settings(max_examples=300, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), k=st.sampled_from([1, 2]), m=st.sampled_from([1, 2, 3]))
def test_filtered_input_satisfies_cbf_and_kkt(seed, k, m):
    rng = np.random.default_rng(seed)
    u_ref, A, b = _random_instance(rng, k, m)
    r = cbf_qp(u_ref, A, b)
    if not r.ok:
        assert r.u is None and r.status == "infeasible"
        return
    tol = 1e-9 * (1 + np.abs(A).max() * (1 + np.abs(r.u).max()) + np.abs(b).max())
    assert np.all(A @ r.u >= b - tol)                           # primal feasibility
    assert np.all(r.multipliers >= 0)                           # dual feasibility
    # stationarity, up to the round-off of evaluating A^T lam (the multipliers of a far wedge tip
    # of two rows anti-parallel only to round-off are ~1e34: the exact minimiser, issue 25)
    np.testing.assert_allclose(r.u - u_ref, A.T @ r.multipliers,
                               atol=tol * 10 + 1e-14 * float(np.abs(A).T @ np.abs(r.multipliers) @ np.ones(m)))
    assert np.all(np.abs(r.multipliers * (A @ r.u - b)) <= tol * (1 + r.multipliers.max()) * 10)


def test_infeasible_qp_reports_status_not_nan():
    r = cbf_qp([0.0, 0.0], [[0.0, 0.0]], [1.0])               # 0 >= 1
    assert r.status == "infeasible" and r.u is None
    r = cbf_qp([0.0], [[1.0], [-1.0]], [1.0, 0.0])             # u >= 1 and u <= 0
    assert r.status == "infeasible" and r.u is None
    r = cbf_qp([0.0], [[1.0]], [3.0], u_min=-2, u_max=2)       # u >= 3 but |u| <= 2
    assert r.status == "infeasible" and r.u is None


def test_input_bounds_respected():
    r = cbf_qp([5.0, 0.0], [[1.0, 1.0]], [1.0], u_min=-1, u_max=1)
    assert r.ok and np.all(np.abs(r.u) <= 1 + 1e-8)


def test_qp_validation():
    with pytest.raises(CbfkitError, match="u_ref"):
        cbf_qp([np.nan, 0.0], [[1, 0]], [0])
    with pytest.raises(CbfkitError, match="A must have shape"):
        cbf_qp([0.0, 0.0], [[1, 0, 0]], [0])
    with pytest.raises(CbfkitError, match="b must have shape"):
        cbf_qp([0.0, 0.0], [[1, 0]], [0, 1])
    with pytest.raises(CbfkitError, match="u_min must be <= u_max"):
        cbf_qp([0.0], [[1.0]], [0.0], u_min=1, u_max=-1)
    with pytest.raises(CbfkitError, match="alpha gain"):
        make_safety_filter(single_integrator(), [disk((0, 0), 1)], alpha=-1.0)


def test_cbf_rows_sign_convention():
    A, b = cbf_rows([1.0], [[2.0, 0.0]], [0.5])
    np.testing.assert_allclose(A, [[2.0, 0.0]]); np.testing.assert_allclose(b, [-1.5])

# ---------------------------------------------------------------- simulation

def _goal_law(goal):
    return lambda t, x: np.clip(goal - x, -1.5, 1.5)


@settings(max_examples=25, deadline=None)
@given(x0=st.floats(-6, -2), y0=st.floats(-2, 2), alpha=st.floats(0.3, 10.0))
def test_invariance_over_random_starts(x0, y0, alpha):
    """The filtered single integrator never leaves {h >= 0} (up to integration error)."""
    sysm = single_integrator(2)
    bar = disk((0.0, 0.0), 1.0)
    filt = make_safety_filter(sysm, [bar], alpha)
    res = simulate(sysm, filtered_controller(filt, _goal_law(np.array([4.0, 0.3]))),
                   np.array([x0, y0]), 8.0, 0.02, barrier_values=lambda x: np.array([bar.value(x)]))
    assert res.completed
    assert res.min_h >= -1e-6


def test_simulate_validation_and_failure_reporting():
    sysm = single_integrator(2)
    ctrl = lambda t, x: ControlStep(np.zeros(2), np.zeros(2), np.array([1.0]))
    with pytest.raises(CbfkitError, match="dt"):
        simulate(sysm, ctrl, np.zeros(2), 1.0, 0.0)
    with pytest.raises(CbfkitError, match="x0"):
        simulate(sysm, ctrl, np.array([np.inf, 0.0]), 1.0, 0.1)
    with pytest.raises(CbfkitError, match="x0 must have shape"):
        simulate(sysm, ctrl, np.zeros(3), 1.0, 0.1)
    bad = lambda t, x: ControlStep(None, np.zeros(2), np.array([1.0]), "infeasible")
    with pytest.raises(SolverError, match="infeasible"):
        simulate(sysm, bad, np.zeros(2), 1.0, 0.1)
    res = simulate(sysm, bad, np.zeros(2), 1.0, 0.1, on_failure="stop")
    assert not res.completed and res.status == "infeasible" and res.step_status == ("infeasible",) and res.u.shape == (0, 2)


def test_simulate_rk4_exact_for_constant_input():
    sysm = single_integrator(2)
    ctrl = lambda t, x: ControlStep(np.array([1.0, -2.0]), np.zeros(2), np.array([0.0]))
    res = simulate(sysm, ctrl, np.zeros(2), 1.0, 0.1)
    np.testing.assert_allclose(res.x[-1], [1.0, -2.0], atol=1e-12)
    assert res.t.shape == (11,) and res.x.shape == (11, 2) and res.u.shape == (10, 2)

# ---------------------------------------------------------------- CLI

def test_cli_help_and_basics_json():
    out = subprocess.run([sys.executable, "-m", "cbfkit", "--help"], capture_output=True, text=True)
    assert out.returncode == 0 and "reproduce" in out.stdout
    out = subprocess.run([sys.executable, "-m", "cbfkit", "reproduce", "basics", "--json"],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    rows = [json.loads(l) for l in out.stdout.splitlines()]
    assert len(rows) == 4 and all(r["min_h"] >= -1e-6 for r in rows)


def test_cli_unknown_experiment_fails_cleanly():
    out = subprocess.run([sys.executable, "-m", "cbfkit", "reproduce", "nope"], capture_output=True, text=True)
    assert out.returncode == 2 and "invalid choice" in out.stderr
