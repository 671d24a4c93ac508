"""Corrected formulations on paper B's scenarios: DCBF MPC (fast and slow paths) and HOCBF CBF-QP."""
import numpy as np
import pytest

from cbfkit.errors import CbfkitError
from cbfkit.papers.lian2024 import corrected as lc
from cbfkit.hocbf import hocbf_row, moving_center, obstacles_at, run_hocbf_qp
from cbfkit.mpc.dcbf import barrier_value, obstacle_centers, obstacle_radii, run_dcbf_mpc, trajectory_difference
from cbfkit.status import COMPLETED, INFEASIBLE
from cbfkit.papers.lian2024.scenario import CASE1, CASE2


@pytest.fixture(scope="module")
def case2_run():
    return run_dcbf_mpc(CASE2, 10, 0.5, max_steps=35)


def test_dcbf_invariance_along_run(case2_run):
    r = case2_run
    h = r.h.T                                          # (n_obs, T+1), obstacle at the same sample
    assert h.shape == (2, len(r.x))
    tol = 1e-6 * (1 + np.abs(h[:, :-1]))
    assert np.all(h[:, 1:] >= (1 - r.gamma) * h[:, :-1] - tol)
    assert np.all(h > 0) and np.all(r.clearance > 0)
    # the moving obstacle really moves and is paired with the state's own time
    assert np.allclose(r.centers[1, :3], [CASE2.moving.center(j) for j in range(3)])
    assert np.ptp(r.centers[1, :, 0]) > 1.5


def test_dcbf_constraint_binds_and_decays():
    """With gamma = 0.2 the closed loop obeys h_j >= 0.8^j h_0 (the DT-CBF theorem)."""
    r = run_dcbf_mpc(CASE1, 10, 0.2, max_steps=60)
    assert r.status in (COMPLETED, "max_steps")
    h = r.h[:, 0]
    j = np.arange(len(h))
    assert np.all(h >= 0.8**j * h[0] - 1e-6)
    ratio = h[1:] / h[:-1]
    assert ratio.min() == pytest.approx(0.8, abs=1e-4)      # the constraint is active somewhere


def test_prediction_differs_from_freezing():
    C = obstacle_centers(CASE2, 5, 11)
    assert C.shape == (2, 11, 2)
    assert np.allclose(C[0], [2.0, 4.0])
    assert not np.allclose(C[1, 0], C[1, -1])            # predicted, not frozen
    assert np.allclose(C[1, :, 0], [CASE2.moving.center(5 + k)[0] for k in range(11)])


def test_fast_equals_slow(case2_run):
    slow = run_dcbf_mpc(CASE2, 10, 0.5, fast=False, max_steps=35)
    assert slow.status == case2_run.status
    assert trajectory_difference(case2_run.x, slow.x) < 1e-6
    assert slow.total_cost == pytest.approx(case2_run.total_cost, rel=1e-8)


def test_sqp_fast_path_equals_slow(case2_run):
    q = run_dcbf_mpc(CASE2, 10, 0.5, solver="sqp", max_steps=35)
    assert q.status == case2_run.status and q.steps == case2_run.steps
    assert trajectory_difference(q.x, case2_run.x) < 1e-4
    with pytest.raises(CbfkitError, match="solver"):
        run_dcbf_mpc(CASE2, 10, 0.5, solver="osqp")


def test_mirror_difference():
    x = np.array([[0, 1, 2, 3.0], [4, 5, 6, 7]])
    assert trajectory_difference(x, x[:, [1, 0, 3, 2]]) > 0
    assert trajectory_difference(x, x[:, [1, 0, 3, 2]], symmetric=True) == 0
    assert trajectory_difference(x, x[:1]) == np.inf


@pytest.mark.parametrize("gamma", [0.0, -0.1, 1.5, float("nan"), "a"])
def test_gamma_out_of_range(gamma):
    with pytest.raises(CbfkitError, match=r"gamma.*\(0(\.0)?, 1(\.0)?\]"):
        run_dcbf_mpc(CASE1, 10, gamma)


@pytest.mark.parametrize("N", [0, -3, 2.5, True])
def test_bad_horizon(N):
    with pytest.raises(CbfkitError, match="N"):
        run_dcbf_mpc(CASE1, N, 0.5)


def test_bad_options():
    with pytest.raises(CbfkitError, match="barrier"):
        run_dcbf_mpc(CASE1, 10, 0.5, barrier="cubic")
    with pytest.raises(CbfkitError, match="terminal"):
        run_dcbf_mpc(CASE1, 10, 0.5, terminal="maybe")
    bad = CASE1.__class__(case=1, static=CASE1.static.__class__(0.5, 0.5, 1.0), moving=None)
    with pytest.raises(CbfkitError, match="inside"):
        run_dcbf_mpc(bad, 5, 0.5)
    with pytest.raises(CbfkitError, match="a1"):
        run_hocbf_qp(CASE1, 0.0, 1.0)


def test_infeasible_is_explicit():
    """Case 1, N = 5: the DCBF MPC loses feasibility; the row says so and stops."""
    r = run_dcbf_mpc(CASE1, 5, 0.5)
    assert r.status == INFEASIBLE and "Infeasible" in r.message
    assert len(r.x) == r.steps and len(r.u) == r.steps - 1   # no state invented for the failed solve
    assert np.all(np.isfinite(r.x))


def test_terminal_stop_restores_feasibility():
    r = run_dcbf_mpc(CASE1, 5, 0.5, terminal="stop", max_steps=60)
    assert r.status != INFEASIBLE
    assert np.all(r.clearance > -1e-6)


def test_barrier_forms():
    p, c = np.array([3.0, 4.0]), np.zeros(2)
    assert barrier_value(p, c, 2.0, "squared") == pytest.approx(21.0)
    assert barrier_value(p, c, 2.0, "distance") == pytest.approx(3.0)
    r = run_dcbf_mpc(CASE2, 10, 0.5, barrier="distance", max_steps=20)
    h = r.h.T                                          # (n_obs, T+1)
    assert np.array_equal(r.h, r.clearance)
    assert np.all(h[:, 1:] >= 0.5 * h[:, :-1] - 1e-6)


def test_hocbf_row_matches_finite_difference():
    """2 d.u + 2||w||^2 + (a1+a2) h' + a1 a2 h = psi1' + a2 psi1 (numerically, along a path)."""
    rng = np.random.default_rng(3)
    a1, a2, rs = 1.3, 0.7, 2.5
    for _ in range(5):
        x = rng.normal(size=4) * 3; u = rng.normal(size=2); c0 = rng.normal(size=2); cd = rng.normal(size=2)
        a, b, h, psi = hocbf_row(x, c0, cd, rs, a1, a2)
        eps = 1e-6
        x2 = x + eps * np.r_[x[2:], u]
        _, _, h2, psi2 = hocbf_row(x2, c0 + eps * cd, cd, rs, a1, a2)
        assert (h2 - h) / eps == pytest.approx(psi - a1 * h, rel=1e-4, abs=1e-4)
        assert a @ u - b == pytest.approx((psi2 - psi) / eps + a2 * psi, rel=1e-4, abs=1e-3)


def test_moving_center_time_convention():
    c, v = moving_center(CASE2, 0.0)
    assert np.allclose(c, CASE2.moving.center(0)) and np.allclose(v, [1.0, 0.0])
    c, v = moving_center(CASE2, 2.0)                      # sample 20: reversal, heading back
    assert np.allclose(c, [9.0, 6.0]) and np.allclose(v, [-1.0, 0.0])
    c, _ = moving_center(CASE2, 0.35)                     # between samples: linear
    assert np.allclose(c, [7.35, 6.0])


def test_hocbf_rows_satisfy_constraint():
    r = run_hocbf_qp(CASE2, 1.0, 1.0, t_max=4.0)
    assert r.status in ("completed", "max_steps")
    assert np.all(np.abs(r.u) <= CASE2.u_max + 1e-6)
    for k in range(len(r.u)):
        t = k * CASE2.dt
        for c, cd, rs in obstacles_at(CASE2, t):
            a, b, _, _ = hocbf_row(r.x[k], c, cd, rs, 1.0, 1.0)
            assert a @ r.u[k] >= b - 1e-5 * (1 + abs(b))
    assert np.all(r.clearance > 0)


def test_hocbf_infeasible_reported():
    r = run_hocbf_qp(CASE2, 4.0, 4.0, t_max=5.0)
    assert r.status == "infeasible" and "infeasible" in r.message
    assert len(r.x) == len(r.u) + 1


def test_row_keys_and_types(case2_run):
    row = lc.row("IV-dcbf", CASE2, "dcbf_mpc", {"N": 10, "gamma": 0.5}, case2_run)
    need = {"table", "case", "method", "N", "gamma", "steps", "time_s", "total_cost",
            "min_clearance_static", "min_clearance_moving", "verdict", "status"}
    assert need <= set(row)
    assert row["verdict"] == "clear" and row["min_clearance_moving"] is not None
    assert row["time_s"] == pytest.approx(row["steps"] * 0.1)
    assert row["paper"] == {"table": "IV", "time_s": 11.4, "total_cost": 2016030, "verdict": "no"}
    names = [lc.trajectory_name(s, m, p) for _, s, m, p in lc.specs()]
    assert len(set(names)) == len(names)
    assert "case2_dcbf_mpc_N10_gamma0.7.csv" in names


def test_save_trajectory(tmp_path, case2_run):
    path = tmp_path / "t.csv"
    lc.save_trajectory(str(path), CASE2, case2_run)
    data = np.genfromtxt(path, delimiter=",", names=True)
    assert data.dtype.names[:7] == ("t", "x", "y", "vx", "vy", "ux", "uy")
    assert len(data) == len(case2_run.x) and data["t"][0] == 0
    assert np.allclose(data["moving_cx"], case2_run.centers[1, :, 0])


# ----------------------------------------------------------------------------- between samples
def _random_segments(rng, n):
    """``n`` random zero-order-hold segments near a unit disk: states, inputs, moving centres."""
    x0 = np.c_[rng.uniform(-2, 2, (n, 2)), rng.normal(0, 3, (n, 2))]
    u = rng.uniform(-2, 2, (n, 2))
    c0, c1 = rng.normal(0, 0.3, (n, 2)), rng.normal(0, 0.3, (n, 2))
    return x0, u, c0, c1


def _dense_min(x0, u, c0, c1, r, dt, m=20001):
    s = np.linspace(0.0, dt, m)[:, None]
    p = x0[:2] + x0[2:] * s + u * s * s / 2
    c = c0 + (c1 - c0) * s / dt
    return float(np.min(np.sum((p - c) ** 2, axis=1)) - r * r), float(np.max(np.abs(x0[2:]) + np.abs(u) * dt + np.abs(c1 - c0) / dt))


def test_segment_min_h_is_exact_and_bernstein_rows_bound_it():
    """segment_min_h equals a 20001-point dense minimum to its sampling error and is never
    above it; min(b_1, b_2, b_3) - r^2 (with h at both ends) is a lower bound on it."""
    from cbfkit.mpc.dcbf import bernstein_rows, segment_min_h

    rng = np.random.default_rng(7)
    dt, r = 0.3, 1.0
    X0, U, C0, C1 = _random_segments(rng, 300)
    A, B = np.eye(4), np.zeros((4, 2))
    A[0, 2] = A[1, 3] = dt
    B[:2], B[2:] = dt * dt / 2 * np.eye(2), dt * np.eye(2)
    for x0, u, c0, c1 in zip(X0, U, C0, C1):
        x1 = A @ x0 + B @ u
        exact = segment_min_h(np.array([x0, x1]), u[None], np.array([c0, c1]), r, dt)[0]
        dense, speed = _dense_min(x0, u, c0, c1, r, dt)
        # the dense grid misses the minimiser by at most dt/20000 along a path of this speed
        assert exact <= dense + 1e-12
        assert exact >= dense - 2 * (3 + speed) * speed * dt / 20000 - 1e-12
        rows = bernstein_rows(x0, x1, c0, c1, r, dt)
        ends = [float(np.sum((x0[:2] - c0) ** 2) - r * r), float(np.sum((x1[:2] - c1) ** 2) - r * r)]
        assert min(rows + ends) <= exact + 1e-9


def test_segment_min_h_cuts_the_disk_between_safe_samples():
    """A chord between two samples outside the disk that passes through it (the theory
    review's M2): both ends have h > 0, the segment's minimum is negative, and the inner rows
    see it (b_2 < r^2)."""
    from cbfkit.mpc.dcbf import bernstein_rows, segment_min_h

    x0, u, dt = np.array([-1.5, 0.5, 30.0, 0.0]), np.zeros(2), 0.1   # 3 m per period past a unit disk
    x1 = x0 + np.r_[x0[2:] * dt, 0, 0]
    c = np.zeros((2, 2))
    assert np.sum(x0[:2] ** 2) > 1 and np.sum(x1[:2] ** 2) > 1
    m = segment_min_h(np.array([x0, x1]), u[None], c, 1.0, dt)[0]
    assert m == pytest.approx(0.25 - 1.0, abs=1e-12)                 # closest point (0, 0.5)
    assert bernstein_rows(x0, x1, c[0], c[1], 1.0, dt)[1] < 0


@pytest.fixture(scope="module")
def case2_g09():
    return (run_dcbf_mpc(CASE2, 10, 0.9), run_dcbf_mpc(CASE2, 10, 0.9, between_samples=True))


def test_between_samples_removes_the_inter_sample_dip(case2_g09):
    """Case II, N = 10, gamma = 0.9: the DCBF MPC is clear at the samples and cuts into a disk
    between them by millimetres; with the inter-sample rows it is clear at every instant."""
    old, new = case2_g09
    assert old.status == new.status == COMPLETED
    assert old.clearance.min() > 0 and old.info["clearance_between"].min() < -1e-3
    assert new.info["between_samples"] and not old.info["between_samples"]
    assert new.clearance.min() > 0 and new.info["clearance_between"].min() > 0
    assert new.info["clearance_between"].shape == (len(new.u), 2)


def test_between_samples_rows_hold_along_the_closed_loop(case2_g09):
    from cbfkit.mpc.dcbf import bernstein_rows

    new = case2_g09[1]
    for o in range(2):
        c = new.centers[o]
        for j in range(len(new.u)):
            rows = bernstein_rows(new.x[j], new.x[j + 1], c[j], c[j + 1], new.radii[o], CASE2.dt)
            assert min(rows) > -1e-6, (o, j, rows)


def test_between_samples_sqp_and_slow_paths_agree():
    ref = run_dcbf_mpc(CASE2, 10, 0.9, between_samples=True, max_steps=30)
    slow = run_dcbf_mpc(CASE2, 10, 0.9, between_samples=True, fast=False, max_steps=30)
    sqp = run_dcbf_mpc(CASE2, 10, 0.9, between_samples=True, solver="sqp", max_steps=30)
    assert trajectory_difference(slow.x, ref.x) < 1e-6
    assert sqp.steps == ref.steps and trajectory_difference(sqp.x, ref.x) < 1e-4


def test_between_samples_refused_by_rt_and_checked():
    with pytest.raises(CbfkitError, match="solver='rt' does not implement between_samples"):
        run_dcbf_mpc(CASE2, 10, 0.5, solver="rt", between_samples=True)
    with pytest.raises(CbfkitError, match="between_samples"):
        run_dcbf_mpc(CASE2, 10, 0.5, between_samples="yes")


def test_between_samples_shifted_plan_at_rest_is_feasible():
    """The recursive-feasibility argument with the inter-sample rows: after a solve with
    v(X_N) = 0, the plan shifted and held at rest satisfies every row of the next problem."""
    from cbfkit.mpc.dcbf import _fast_solver, _plant, _scn_key, _shift, backup_violation

    scn, N, gamma = CASE1, 10, 0.5
    built = _fast_solver(N, 1, "squared", "stop", _scn_key(scn), between=True)
    radii = obstacle_radii(scn)
    A, B = _plant(scn.dt)
    p_of = lambda x: np.r_[x, gamma, np.full(N + 1, scn.static.cx), np.full(N + 1, scn.static.cy), radii[0]]  # noqa: E731
    run = run_dcbf_mpc(scn, N, gamma, terminal="stop", between_samples=True, max_steps=40)
    checked = 0
    for j in range(0, 40, 3):
        x = run.x[j]
        sol = built.solver(x0=np.zeros(built.lbx.size), p=p_of(x), lbg=built.lbg, ubg=built.ubg,
                           lbx=built.lbx, ubx=built.ubx)
        assert built.solver.stats()["return_status"] in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
        w = np.asarray(sol["x"]).ravel()
        x1 = w[4:8]
        assert backup_violation(built, _shift(w, N, A, B, rest=True), p_of(x1)) <= 1.0
        checked += 1
    assert checked == 14


def test_certify_dcbf_mpc_checks_between_samples():
    from cbfkit.certify import dcbf_mpc_scene, scenario_outcome
    from cbfkit.mpc.dcbf import segment_min_h

    for seed in (3, 5):
        o = scenario_outcome("dcbf-mpc", seed)
        assert not (o.violation or o.raised or o.nan or o.solver_failure), o
        scn, N, gamma = dcbf_mpc_scene(seed)
        run = run_dcbf_mpc(scn, N, gamma, terminal="stop", between_samples=True, max_steps=80)
        between = segment_min_h(run.x, run.u, run.centers[0], run.radii[0], scn.dt)
        assert o.worst_h == min(run.min_h, between.min()) and o.worst_h > -1e-6
