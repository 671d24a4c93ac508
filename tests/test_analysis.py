"""Tests of cbfkit.analysis: equilibria of the CLF-CBF QP closed loop, and paper A's tables."""
import numpy as np
import pytest

from cbfkit import CbfkitError
from cbfkit import analysis as A
from cbfkit.papers.amertet2025 import tables as T
from cbfkit.barriers import disk, ellipse
from cbfkit.sim import simulate

GAINS = A.ClfCbfGains(p=10.0, gamma=1.0, alpha=1.0)


def _random_ellipse(rng):
    """A random ellipse whose closure does not contain the origin (the goal)."""
    while True:
        ab = rng.uniform(0.2, 2.0, size=2)
        c = rng.uniform(-4, 4, size=2)
        bar = ellipse(tuple(c), tuple(ab), float(rng.uniform(0, np.pi)))
        if bar.value(np.zeros(2)) > 0.2:
            return bar


# ---------------------------------------------------------------- equilibria

@pytest.mark.parametrize("bar", [disk((2.0, 0.0), 0.6), ellipse((2.0, 0.0), (0.5, 1.0)),
                                 ellipse((2.0, 0.0), (0.5, 1.5)),
                                 ellipse((2.0, 0.3), (0.5, 2.5), 0.3)])
def test_located_equilibria_are_roots_and_match_prediction(bar):
    pr = A.GoalObstacleProblem(bar, GAINS)
    roots = A.locate_equilibria(pr)
    assert np.all(np.linalg.norm(pr.field(roots), axis=1) <= 1e-9)
    assert np.linalg.norm(roots[0]) < 1e-6                          # the goal comes first
    pred = A.boundary_equilibria(bar)
    assert len(roots) == 1 + len(pred)                              # nothing else (no interior ones)
    for q in pred:
        assert np.min(np.linalg.norm(roots[1:] - q, axis=1)) < 1e-7
    np.testing.assert_allclose(bar.value(roots[1:]), 0.0, atol=1e-9)  # on the boundary
    assert np.all(pr.case(roots[1:]) == 4)


def test_every_obstacle_has_a_boundary_equilibrium_at_its_far_point():
    """Existence theorem: the point of the obstacle farthest from the goal is an equilibrium."""
    rng = np.random.default_rng(3)
    for _ in range(25):
        bar = _random_ellipse(rng)
        pred = A.boundary_equilibria(bar)
        assert len(pred) >= 1
        w, Q = np.linalg.eigh(bar.Em)
        s = np.linspace(0, 2 * np.pi, 20001)
        pts = bar.c + (np.stack([np.cos(s), np.sin(s)], -1) @ (bar.rho * Q @ np.diag(w ** -0.5)).T)
        far = pts[np.argmax(np.sum(pts ** 2, axis=1))]
        assert np.min(np.linalg.norm(pred - far, axis=1)) < 1e-3
        pr = A.GoalObstacleProblem(bar, GAINS)
        assert np.all(np.linalg.norm(pr.field(pred), axis=1) <= 1e-9)


def test_symbolic_far_tip_eigenvalues_and_classification():
    sym = A.symbolic_far_tip()
    S = sym["symbols"]
    assert all(e == 0 for e in sym["field"])
    import sympy as sp
    evs = [sp.lambdify([S[k] for k in ("a", "b", "d", "p", "gamma", "alpha")], e) for e in sym["eigenvalues"]]
    rng = np.random.default_rng(1)
    n_saddle = n_stable = 0
    for _ in range(12):
        a, d = rng.uniform(0.2, 1.0), rng.uniform(0.5, 3.0)
        b = np.sqrt(a * (a + d)) * rng.choice([0.5, 0.8, 1.25, 2.0])
        g = A.ClfCbfGains(p=10 ** rng.uniform(-1, 2), gamma=rng.uniform(0.2, 3), alpha=rng.uniform(0.2, 3))
        pr = A.GoalObstacleProblem(ellipse((d, 0.0), (a, b)), g)
        x = np.array([d + a, 0.0])
        ev_num = np.sort(np.linalg.eigvals(A.jacobian(pr.field, x)).real)
        ev_sym = np.sort([float(f(a, b, d, g.p, g.gamma, g.alpha)) for f in evs])
        np.testing.assert_allclose(ev_num, ev_sym, rtol=1e-5, atol=1e-6)
        np.testing.assert_allclose(A.predicted_boundary_eigenvalues(pr, x), ev_sym, rtol=1e-9)
        kind = A.classify(ev_num)
        if A.ellipse_far_tip_stable(a, b, d):
            assert kind == "stable node"; n_stable += 1
        else:
            assert kind == "saddle"; n_saddle += 1
    assert n_saddle and n_stable


def test_disk_boundary_equilibrium_is_a_saddle_for_all_gains():
    rng = np.random.default_rng(2)
    for _ in range(10):
        d, r = rng.uniform(1, 4), rng.uniform(0.1, 0.9)
        g = A.ClfCbfGains(p=10 ** rng.uniform(-2, 3), gamma=10 ** rng.uniform(-1, 1), alpha=10 ** rng.uniform(-1, 1))
        pr = A.GoalObstacleProblem(disk((d, 0.0), r * d), g)
        x = np.array([d * (1 + r), 0.0])
        ev = np.linalg.eigvals(A.jacobian(pr.field, x, eps=1e-7 * d)).real
        mu = 2 * g.p * g.gamma * d * (d + r * d) ** 2 / (r * d)
        np.testing.assert_allclose(np.sort(ev), np.sort([-g.alpha, mu]), rtol=1e-4)
        assert A.classify(ev) == "saddle"


def test_predicted_eigenvalues_random_ellipses_point_and_unicycle():
    rng = np.random.default_rng(4)
    for _ in range(6):
        bar = _random_ellipse(rng)
        for model in ("point", "unicycle"):
            pr = A.GoalObstacleProblem(bar, GAINS, model=model, ell=float(rng.uniform(0.1, 0.8)))
            for xs in A.boundary_equilibria(bar):
                th = float(rng.uniform(-np.pi, np.pi))
                X = xs if model == "point" else np.array([xs[0] - pr.ell * np.cos(th), xs[1] - pr.ell * np.sin(th), th])
                assert np.linalg.norm(pr.field(X)) <= 1e-9
                ev = np.sort(np.linalg.eigvals(A.jacobian(pr.field, X, eps=1e-7)).real)
                pred = A.predicted_boundary_eigenvalues(pr, xs, None if model == "point" else th)
                np.testing.assert_allclose(ev, pred, rtol=1e-4, atol=1e-5 * np.abs(pred).max())


def test_case_lemmas_hold_on_random_states():
    """Cases 1 and 3 decrease V at rate >= gamma V (no equilibrium but 0); case 4 gives h' = -alpha h.

    For these driftless plants case 1 holds only at the goal and case 3 only inside the obstacle.
    """
    rng = np.random.default_rng(5)
    bar = ellipse((2.0, 0.3), (0.6, 1.4), 0.4)
    gam, alp, p = 0.2, 5.0, 3.0
    pr = A.GoalObstacleProblem(bar, A.ClfCbfGains(p=p, gamma=gam, alpha=alp))
    X = np.concatenate([np.zeros((1, 2)), rng.uniform(-3, 5, size=(4000, 2))])
    F = pr.field(X)
    case = pr.case(X)
    V, gV = np.sum(X ** 2, 1), 2 * X
    Vdot = np.sum(gV * F, 1)
    hdot = np.sum(bar.grad(X) * F, 1)
    for k in (1, 2, 3, 4):
        assert np.any(case == k), f"case {k} not hit"
    assert np.all(np.linalg.norm(X[case == 1], axis=1) == 0)
    assert np.all(bar.value(X[case == 3]) < 0)
    m13 = np.isin(case, (1, 3))
    assert np.all(Vdot[m13] <= -gam * V[m13] + 1e-9)
    m4 = case == 4
    np.testing.assert_allclose(hdot[m4], -alp * bar.value(X[m4]), atol=1e-9)
    m2 = case == 2                                   # eq. 39: V' = -gamma V |LgV|^2 / (1/p + |LgV|^2)
    n2 = np.sum(gV[m2] ** 2, 1)
    np.testing.assert_allclose(Vdot[m2], -gam * V[m2] * n2 / (1 / p + n2), rtol=1e-10)


def test_field_matches_cvxpy_reference():
    """The closed loop built on cbfkit.clf_cbf_qp equals an independent cvxpy solve."""
    import cvxpy as cp
    rng = np.random.default_rng(6)
    bar = ellipse((2.0, 0.0), (0.5, 1.5))
    for model in ("point", "unicycle"):
        pr = A.GoalObstacleProblem(bar, GAINS, model=model, ell=0.3)
        for _ in range(5):
            x = np.r_[rng.uniform(-1, 4, 2), rng.uniform(-np.pi, np.pi)][:pr.n]
            if bar.value(pr.position(x)) <= 0:
                continue
            LfV, LgV, gV, Lfh, Lgh, ah = pr.qp_terms(x)
            u, dl = cp.Variable(2), cp.Variable()
            prob = cp.Problem(cp.Minimize(0.5 * cp.sum_squares(u) + 0.5 * GAINS.p * dl ** 2),
                              [LfV + LgV @ u + gV <= dl, Lfh + Lgh @ u + ah >= 0])
            prob.solve(solver="CLARABEL", tol_gap_abs=1e-12, tol_gap_rel=1e-12, tol_feas=1e-12)
            u_ours, _ = pr.control(x)
            np.testing.assert_allclose(u_ours, u.value, rtol=1e-6, atol=1e-7)


def test_free_space_distance_matches_simulation():
    bar = disk((0.0, 5.0), 0.5)                       # far off the path along the x axis
    pr = A.GoalObstacleProblem(bar, A.ClfCbfGains(p=2.0, gamma=1.5, alpha=1.0))
    res = simulate(pr.system, pr.controller(), np.array([2.0, 0.0]), 6.0, 0.01,
                   barrier_values=pr.barrier_values)
    exact = A.free_space_distance(2.0, res.t, pr.gains)
    np.testing.assert_allclose(np.linalg.norm(res.x, axis=1), exact, rtol=1e-2)   # ZOH, dt = 0.01 s
    xf = A.flow(pr.field, np.array([[2.0, 0.0]]), 6.0, 0.01)                      # exact field, RK4
    assert abs(np.linalg.norm(xf) - exact[-1]) < 1e-7
    late = A.free_space_distance(2.0, 1e4, pr.gains)   # algebraic tail ~ 1/sqrt(4 p gamma t)
    assert abs(late * np.sqrt(4 * 2.0 * 1.5 * 1e4) - 1) < 0.05


def test_symbolic_origin_is_non_hyperbolic():
    J = A.symbolic_origin_jacobian()
    assert all(e == 0 for e in J)
    pr = A.GoalObstacleProblem(disk((2.0, 0.0), 0.6), GAINS)
    ev = np.linalg.eigvals(A.jacobian(pr.field, np.zeros(2), eps=1e-4))
    assert np.all(np.abs(ev) < 1e-6)
    assert A.classify(ev).startswith("non-hyperbolic")


def test_classify_types():
    assert A.classify([-1, -2]) == "stable node"
    assert A.classify([1, 2]) == "unstable node"
    assert A.classify([-1, 2]) == "saddle"
    assert A.classify([-1 + 1j, -1 - 1j]) == "stable focus"
    assert A.classify([1j, -1j]) == "center"
    assert A.classify([-1, 3, 1e-12], drop_zero=1) == "saddle"
    assert A.classify([-1, 1e-12]).startswith("non-hyperbolic (1 zero, 1 negative")


def test_find_equilibria_simple_field():
    f = lambda X: np.stack([X[..., 0] ** 2 - 1, X[..., 1]], -1)
    r = A.find_equilibria(f, [[3.0, 1.0], [-2.0, -1.0], [0.8, 0.1]])
    np.testing.assert_allclose(np.sort(r[:, 0]), [-1, 1], atol=1e-9)


# ---------------------------------------------------------------- paper A tables

def test_table_arithmetic_flags_only_table2_position_error():
    cells = T.table_percent_changes(T.PAPER_A_TABLE_1) + T.table_percent_changes(T.PAPER_A_TABLE_2)
    assert len(cells) == 18
    bad = [c for c in cells if not c["ok"]]
    assert [(c["table"], c["row"], c["column"]) for c in bad] == [("Table 2", "Position (m)", "error")]
    assert bad[0]["computed_pct"] == pytest.approx(98.75)
    one = {(c["table"], c["row"], c["column"]): c for c in cells}
    assert one[("Table 1", "Position (m)", "settling time")]["computed_pct"] == pytest.approx(100 * 0.12 / 1.1)
    assert one[("Table 2", "Position (m)", "settling time")]["computed_pct"] == pytest.approx(100 * 0.72 / 1.7)
    assert T.cells_with_printed([T.PAPER_A_TABLE_1, T.PAPER_A_TABLE_2], 93) == [
        ("Table 1", "Control gain (J)", "error")]


def test_table_transcription_agrees_with_baselines_module():
    am = pytest.importorskip("cbfkit.papers.amertet2025.experiments")
    sig = {"Position (m)": "position", "Velocity (m/s)": "velocity", "Control gain (J)": "control"}
    for tab, base in ((T.PAPER_A_TABLE_1, "RRT"), (T.PAPER_A_TABLE_2, "AMPC")):
        for row, cbf, other, printed in tab.rows:
            assert tuple(cbf) == tuple(am.PAPER[("CBF-QP", sig[row])])
            assert tuple(other) == tuple(am.PAPER[(base, sig[row])])
            assert tuple(printed) == tuple(am.PAPER_PERCENT[(base, sig[row])])


# ---------------------------------------------------------------- validation

def test_validation_errors():
    with pytest.raises(CbfkitError, match="p must"):
        A.ClfCbfGains(p=0.0)
    with pytest.raises(CbfkitError, match="gamma"):
        A.ClfCbfGains(gamma=-1.0)
    with pytest.raises(CbfkitError, match="alpha"):
        A.ClfCbfGains(alpha=np.nan)
    with pytest.raises(CbfkitError, match="goal"):
        A.GoalObstacleProblem(disk((0.5, 0.0), 1.0))
    with pytest.raises(CbfkitError, match="model"):
        A.GoalObstacleProblem(disk((2.0, 0.0), 0.5), model="car")
    with pytest.raises(CbfkitError, match="ell"):
        A.GoalObstacleProblem(disk((2.0, 0.0), 0.5), model="unicycle", ell=0.0)
    with pytest.raises(CbfkitError, match="barrier"):
        A.GoalObstacleProblem("disk")
    pr = A.GoalObstacleProblem(disk((2.0, 0.0), 0.5))
    with pytest.raises(CbfkitError, match=r"shape \(\.\.\., 2\)"):
        pr.field(np.zeros(3))
    with pytest.raises(CbfkitError, match="finite"):
        pr.field([np.nan, 0.0])
    with pytest.raises(CbfkitError, match="drop_zero"):
        A.classify([1.0, 2.0], drop_zero=2)
    with pytest.raises(CbfkitError, match="n_grid"):
        A.boundary_equilibria(pr.barrier, n_grid=3)
    with pytest.raises(CbfkitError, match="theta"):
        A.predicted_boundary_eigenvalues(A.GoalObstacleProblem(pr.barrier, model="unicycle"), [2.5, 0.0])
    with pytest.raises(CbfkitError, match="point"):
        A.locate_equilibria(A.GoalObstacleProblem(pr.barrier, model="unicycle"))
    with pytest.raises(CbfkitError, match="PaperTable"):
        T.table_percent_changes({"rows": []})
    bad = T.PaperTable("T", "X", ("a",), (("r", (1.0,), (0.0,), (0,)),))
    with pytest.raises(CbfkitError, match="baseline value"):
        T.table_percent_changes(bad)
    with pytest.raises(CbfkitError, match="r0"):
        A.free_space_distance(0.0, 1.0, GAINS)


def test_controller_reports_infeasible_at_obstacle_centre():
    pr = A.GoalObstacleProblem(disk((2.0, 0.0), 0.5))
    step = pr.controller()(0.0, np.array([2.0, 0.0]))
    assert step.u is None and step.status == "infeasible"


def test_boundary_multiplier_is_mu_times_lambda1_at_the_disk_far_point():
    # chapter 6: at x* = (d + r) c_hat, lambda1 = p gamma V(x*) and lambda2 = mu lambda1 with
    # mu = ||grad V|| / ||grad h|| = (d + r) / r (the book once divided by mu: lambda1 / mu)
    d, r, p, gamma = 2.0, 0.6, 10.0, 1.0
    bar = disk((d, 0.0), r)
    prob = A.GoalObstacleProblem(bar, A.ClfCbfGains(p=p, gamma=gamma, alpha=1.0))
    x_star = np.array([d + r, 0.0])
    sol = prob.solve(x_star)
    _, mu, _ = A.boundary_tangent_curvature(bar, x_star)
    assert int(sol.case) == 4 and mu == pytest.approx((d + r) / r, rel=1e-12)
    assert float(sol.lambda1) == pytest.approx(p * gamma * (d + r) ** 2, rel=1e-12)
    assert float(sol.lambda2) == pytest.approx(mu * float(sol.lambda1), rel=1e-12)
    assert float(sol.lambda2) == pytest.approx(p * gamma * (d + r) ** 3 / r, rel=1e-12)
    assert float(sol.lambda2) != pytest.approx(float(sol.lambda1) / mu, rel=1e-3)
