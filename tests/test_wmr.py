"""The unicycle CBF-QP through the look-ahead point (cbfkit.wmr, paper A eqs. 16-18)."""
from dataclasses import replace

import numpy as np
import pytest

from cbfkit import wmr
from cbfkit.dynamics import input_bound_rows, lookahead_inverse, lookahead_jacobian, lookahead_point
from cbfkit.errors import CbfkitError, SolverError
from cbfkit.papers.amertet2025.scenes import S0, S1, S2
from cbfkit.scenes import RobotParams, WmrScene


@pytest.fixture(scope="module")
def runs():
    # 30 s: the sampled-data rows (chapter 7) reach S2's goal at ~25.3 s, after the paper's 25 s
    return {sc.name: wmr.run(sc, t_final=30.0) for sc in (S1, S2)}


def test_input_rows_are_the_vw_bounds():
    """A u_p >= b holds exactly when (v, omega) = T^-1 u_p respects the bounds."""
    rng = np.random.default_rng(0)
    rob = RobotParams()
    for _ in range(500):
        th = rng.uniform(-np.pi, np.pi)
        up = rng.uniform(-1.5, 1.5, 2)
        A, b = input_bound_rows(th, rob)
        v, w = lookahead_inverse(th, rob.lookahead) @ up
        inside = rob.v_min <= v <= rob.v_max and abs(w) <= rob.omega_max
        assert bool(np.all(A @ up >= b)) == inside


def test_point_velocity_inverts_eq18():
    rng = np.random.default_rng(1)
    for _ in range(50):
        th, a = rng.uniform(-np.pi, np.pi), rng.uniform(0.05, 1.0)
        vw = rng.normal(size=2)
        assert np.allclose(lookahead_inverse(th, a) @ (lookahead_jacobian(th, a) @ vw), vw)


def test_every_lookahead_controller_uses_the_one_conversion():
    """The unicycle controllers of wmr (OSQP), the multi-robot QP, the path
    follower and paper A's point controller all return unicycle_input_from_point_velocity of
    their point velocity, bit for bit (the old matrix and element-wise forms differed in the
    last bit in about half of these states)."""
    from cbfkit.dynamics import unicycle_input_from_point_velocity as conv
    from cbfkit.multi_agent import CentralizedCbfQp
    from cbfkit.papers.amertet2025.experiments import point_controller
    from cbfkit.planning import FollowerParams, PathFollower
    from cbfkit.qp import cbf_qp

    def qp2d(u_ref, A, b):                  # the planar enumeration of the one entry point
        return cbf_qp(u_ref, A, b, method="enumerate").u

    rng = np.random.default_rng(5)
    scene = replace(S1, obstacles=())
    rob, a = scene.robot, scene.robot.lookahead
    osqp = wmr.cbf_controller(scene, solver="osqp")
    qp = CentralizedCbfQp(1, [], rob, scene.alpha, scene.alpha, 0.0)
    fol = PathFollower(np.array([[-3.0, 0.0], [3.0, 0.5]]), rob, FollowerParams())
    law = wmr.go_to_goal_point(scene.goal, scene.k_goal, scene.v_nominal)
    for _ in range(60):
        x = np.r_[rng.uniform(-2, 2, 2), rng.uniform(-np.pi, np.pi)]
        up_ref = law(lookahead_point(x, a))
        assert osqp(0.0, x).u_ref.tolist() == conv(x, up_ref, a).tolist()
        U = rng.normal(size=(3, 2))
        assert qp._to_vw(np.tile(x, (3, 1)), U).tolist() == conv(np.tile(x, (3, 1)), U, a).tolist()
        up = fol.point_velocity(0.0, x)
        fol.progress = 0.0
        A, b = input_bound_rows(float(x[2]), rob)
        assert fol(0.0, x).tolist() == conv(x, qp2d(up, A, b), a).tolist()
        fol.progress = 0.0
        st = point_controller(scene, lambda t, y: U[0], filtered=False)(0.0, x)
        assert st.u.tolist() == conv(x, qp2d(U[0], A, b), a).tolist()
        assert st.u_ref.tolist() == conv(x, U[0], a).tolist()


def test_osqp_matches_cvxpy_controller():
    """Direct OSQP and cvxpy/CLARABEL give the same (v, omega) on random states of S2."""
    rng = np.random.default_rng(2)
    c_osqp = wmr.cbf_controller(S2, solver="osqp")
    c_cvx = wmr.cbf_controller(S2, solver="CLARABEL")
    bars = wmr.obstacle_barriers(S2)
    n = 0
    while n < 15:
        x = np.array([rng.uniform(-4, 4), rng.uniform(-4, 4), rng.uniform(-np.pi, np.pi)])
        if min(b.value(lookahead_point(x, S2.robot.lookahead)) for b in bars) <= 0:
            continue
        a, b = c_osqp(0.0, x), c_cvx(0.0, x)
        assert a.status == b.status == "optimal"
        assert np.allclose(a.u, b.u, atol=2e-4)
        n += 1


@pytest.mark.parametrize("name", ["S1", "S2"])
def test_s1_s2_safe_reach_goal_and_respect_bounds(runs, name):
    sc = {"S1": S1, "S2": S2}[name]
    r = runs[name]
    s = wmr.summary(sc, r)
    assert r.completed
    assert s["min_h"] >= -1e-6
    # the point keeps r + a + margin from each disc, so the body keeps >= margin
    assert s["min_body_clearance_m"] >= sc.margin - 1e-3
    assert s["final_goal_distance_m"] <= sc.goal_tol
    assert np.isfinite(s["time_to_goal_s"]) and s["time_to_goal_s"] < 30.0
    assert s["max_bound_violation"] <= 1e-4
    # the filter actually acted (the straight line is blocked)
    assert np.abs(r.u - r.u_ref).max() > 0.1


def test_nominal_alone_collides_on_s1():
    r = wmr.run(S1, filtered=False)
    assert wmr.body_clearance(S1, r).min() < 0


def test_s0_symmetric_deadlock_and_perturbation():
    """Obstacle centred on the line: the exact symmetric run stops at the boundary
    (an undesired equilibrium of the CBF-QP); a 20 cm lateral shift escapes."""
    r = wmr.run(S0, t_final=25.0)
    s = wmr.summary(S0, r)
    assert np.isnan(s["time_to_goal_s"])
    assert s["final_goal_distance_m"] > 5.0
    assert np.abs(r.u[-50:]).max() < 1e-3           # at rest
    assert abs(r.h[-1, 0]) < 1e-3                     # on the boundary of the safe set
    # a 20 cm lateral shift escapes (with the sampled-data rows a 10 cm shift still ends at rest
    # on the boundary: their curvature term widens the basin of the undesired equilibrium)
    eps = 2e-1
    st = np.array(S0.start) + eps * np.array([1, -1, 0]) / np.sqrt(2)
    r2 = wmr.run(S0, start=st, t_final=30.0)
    s2 = wmr.summary(S0, r2)
    assert s2["final_goal_distance_m"] <= S0.goal_tol
    assert s2["min_body_clearance_m"] >= S0.margin - 1e-3


def test_infeasible_reported_not_nan():
    """The continuous-time rows (sampling="none"): inside an inflated obstacle with a large alpha,
    the bounds cannot meet the CBF row; the failure is reported, never a NaN."""
    sc = replace(S1, alpha=50.0)
    c, _, rad = sc.obstacles[0]
    R = rad + sc.inflation
    a = sc.robot.lookahead
    x = np.array([c + 0.5 * R - a, 0.6, 0.0])      # point at half the inflated radius, facing out
    for solver in ("osqp", "CLARABEL"):
        step = wmr.cbf_controller(sc, solver=solver, sampling="none")(0.0, x)
        assert step.status == "infeasible" and step.u is None
    from cbfkit.sim import simulate
    from cbfkit.dynamics import unicycle
    with pytest.raises(SolverError, match="infeasible"):
        simulate(unicycle(), wmr.cbf_controller(sc, sampling="none"), x, 1.0, sc.dt)


@pytest.mark.parametrize("solver", ["planar", "osqp", "CLARABEL"])
def test_sampled_rows_feasible_below_zero_and_h_never_decreases(solver):
    """The sampled-data rows (default) use max(h, 0): at a state inside an inflated obstacle
    (h < 0; only a start outside the safe set gets there) u_p = 0 satisfies every row, the QP is
    optimal, and along the held arcs the barrier never drops below its value at the sample."""
    from cbfkit.dynamics import unicycle
    from cbfkit.sim import simulate
    sc = replace(S1, alpha=50.0)
    c, cy, rad = sc.obstacles[0]
    R = rad + sc.inflation
    a = sc.robot.lookahead
    for th in np.linspace(-np.pi, np.pi, 9):          # facing out, along, and into the obstacle
        x = np.array([c + 0.5 * R - a * np.cos(th), cy - a * np.sin(th), th])
        step = wmr.cbf_controller(sc, solver=solver)(0.0, x)
        assert step.status == "optimal" and np.all(np.isfinite(step.u))
    r = simulate(unicycle(), wmr.cbf_controller(sc, solver=solver), x, 1.0, sc.dt)
    d0 = np.hypot(*(lookahead_point(x, a) - np.array([c, cy])))
    d = wmr.arc_min_distance(r.x[:-1], r.u, sc.dt, (c, cy), a)
    assert d.min() >= d0 - 1e-9


def test_bad_input():
    with pytest.raises(CbfkitError, match="v_min"):
        RobotParams(v_min=0.5)
    with pytest.raises(CbfkitError, match="lookahead"):
        RobotParams(lookahead=0.0)
    with pytest.raises(CbfkitError, match="radius"):
        WmrScene("bad", (0, 0, 0), (1, 1), ((3.0, 3.0, -1.0),))
    with pytest.raises(CbfkitError, match="inside obstacle"):
        wmr.run(S1, start=(-0.5, 0.6, 0.0))


# The zero-order hold lets the look-ahead point of the continuous-time rows enter the inflated disc
# between samples; the sampled-data rows (default) keep it out at every instant (chapter 7).
_RAND280 = WmrScene(   # seed 280 of the reliability audit's random campaign: body 0.6 mm inside the margin
    "rand280", (-2.0383490916185805, 1.9551945047712778, -3.019335917285494),
    (2.6733641141846345, -1.2103118808683488),
    ((1.907553233118782, -1.031988182791427, 0.9034960650196944),
     (-1.5397660983041384, 1.3468984429700357, 0.25845123002460907),
     (-0.5193629615618128, 0.16887310918142567, 0.26006483799979263),
     (-0.9571056729066354, 0.8307937521330778, 0.7306487170559872),
     (0.033258739485838545, 0.12296724760317956, 0.8687300096633801)),
    robot=RobotParams(body_radius=0.3184340671271295, lookahead=0.24231440367076307,
                      v_min=-1.2549586889693707, v_max=1.4970695884121041, omega_max=1.5660269002891043),
    k_goal=0.4873648804499931, v_nominal=0.9681916188894031, alpha=3.3021437705943613,
    margin=0.03320176277745971, dt=0.012986581453250464, t_final=15.0)


def _arc_h_min(sc, res):
    """min over every held arc of each point barrier (exact, wmr.arc_min_distance), (M,)."""
    a = sc.robot.lookahead
    return np.array([(wmr.arc_min_distance(res.x[:-1], res.u, sc.dt, (cx, cy), a) ** 2).min()
                     - (rad + sc.inflation) ** 2 for cx, cy, rad in sc.obstacles])


def _arc_body_min(sc, res):
    return min(float(wmr.arc_min_distance(res.x[:-1], res.u, sc.dt, (cx, cy), 0.0).min()) - rad
               - sc.robot.body_radius for cx, cy, rad in sc.obstacles)


def test_sampled_rows_keep_body_clear_at_every_instant():
    sc = replace(_RAND280, margin=0.0)                            # margin = 0 is allowed
    bare = wmr.run(sc, sampling="none", goal_outside=False)
    assert bare.h.min() < -1e-6                                   # the bare condition dips below 0
    assert wmr.body_clearance(sc, bare).min() < 0                 # and the body overlaps an obstacle
    res = wmr.run(sc, goal_outside=False)                         # default: the sampled-data rows
    assert res.h.min() >= -1e-9 and _arc_h_min(sc, res).min() >= -1e-9   # at and between samples
    assert _arc_body_min(sc, res) >= -1e-9                        # the body never touches
    r280 = wmr.run(_RAND280, goal_outside=False)
    assert _arc_body_min(_RAND280, r280) >= _RAND280.margin - 1e-9


def test_alpha_dt_above_1_is_clipped_not_refused():
    sc = replace(S1, alpha=30.0, t_final=10.0)                    # alpha dt = 1.5
    assert wmr.sampled_alpha(sc.alpha, sc.dt) == 1.0 / sc.dt == wmr.sampled_scene(sc).alpha
    res = wmr.run(sc)
    assert res.completed and _arc_h_min(sc, res).min() >= -1e-9
    # the clipped filter is the filter of the clipped scene
    np.testing.assert_array_equal(res.x, wmr.run(wmr.sampled_scene(sc)).x)
    with pytest.raises(CbfkitError, match="sampling"):
        wmr.run(S1, sampling="exact")


def test_arc_min_distance_is_a_lower_bound_and_tight():
    """Exact on the arcs (compared with a dense evaluation of the closed-form arc) and a lower
    bound where the certified tangent bound is used (|omega dt| < 1e-6)."""
    rng = np.random.default_rng(3)
    for _ in range(300):
        x = np.r_[rng.uniform(-1, 1, 2), rng.uniform(-np.pi, np.pi)][None]
        w = rng.choice([rng.uniform(-3, 3), 1e-9 * rng.normal(), 0.0])
        u = np.array([[rng.uniform(-1, 1), w]])
        dt, off, c = rng.uniform(0.01, 0.5), rng.choice([0.0, 0.2]), rng.uniform(-1, 1, 2)
        d = wmr.arc_min_distance(x, u, dt, c, off)[0]
        s = np.linspace(0, dt, 4001)
        ph = w * s
        ch = u[0, 0] * s * np.sinc(ph / (2 * np.pi))
        q = np.column_stack([x[0, 0] + ch * np.cos(x[0, 2] + ph / 2) + off * np.cos(x[0, 2] + ph),
                             x[0, 1] + ch * np.sin(x[0, 2] + ph / 2) + off * np.sin(x[0, 2] + ph)])
        brute = np.hypot(*(q - c).T).min()
        assert d <= brute + 1e-9 and d >= brute - 1e-4


def test_curvature_lemma_on_random_arcs():
    """grad . e(s) >= -beta |omega| s^2 (wmr.curvature_coefficient) for random admissible inputs."""
    rng = np.random.default_rng(4)
    for _ in range(2000):
        vmax = rng.uniform(0.3, 1.5)
        rob = RobotParams(body_radius=0.2, lookahead=rng.uniform(0.05, 0.3),
                          v_min=-rng.uniform(0, 1) * vmax * rng.integers(0, 2), v_max=vmax,
                          omega_max=rng.uniform(0.5, 3))
        dt, th = rng.uniform(0.01, 0.3), rng.uniform(-np.pi, np.pi)
        v, w = rng.uniform(rob.v_min, rob.v_max), rng.uniform(-rob.omega_max, rob.omega_max)
        g = rng.normal(size=(1, 2))
        beta = wmr.curvature_coefficient(g, th, rob, dt)[0]
        a = rob.lookahead
        s = np.linspace(0, dt, 100)[1:]
        ph = w * s
        ch = v * s * np.sinc(ph / (2 * np.pi))
        P = np.column_stack([ch * np.cos(th + ph / 2) + a * (np.cos(th + ph) - np.cos(th)),
                             ch * np.sin(th + ph / 2) + a * (np.sin(th + ph) - np.sin(th))])
        u = v * np.array([np.cos(th), np.sin(th)]) + a * w * np.array([-np.sin(th), np.cos(th)])
        assert ((P - s[:, None] * u) @ g[0] + beta * abs(w) * s ** 2).min() >= -1e-12


def test_planar_solver_is_the_exact_qp_and_keeps_the_guarantees():
    """solver="planar" (exact planar QP, OSQP fallback) against cvxpy/CLARABEL on the same rows;
    the sampled-data rows as with the default."""
    from dataclasses import replace

    sc = replace(S1, t_final=6.0)                       # covers the obstacle encounter
    a = wmr.run(sc, solver="planar")
    b = wmr.run(sc, solver="CLARABEL")
    c = wmr.run(sc, solver="osqp")
    assert a.completed and all(s == "optimal" for s in a.step_status)
    # the interior-point solution sits ~3e-4 rad/s off the turn-direction row where the reference
    # lies on it (omega_ref = 0 at the start); OSQP (polished) meets it
    np.testing.assert_allclose(a.x, b.x, atol=2e-3)
    np.testing.assert_allclose(a.x, c.x, atol=1e-6)
    np.testing.assert_allclose(a.h, c.h, atol=1e-5)
    assert wmr.summary(sc, a)["max_bound_violation"] <= 1e-12


def test_rk4_unicycle_is_the_generic_rk4_to_the_last_bit():
    """sim.rk4_unicycle (plain floats) against sim._rk4 over unicycle().f/g, with and without a
    held disturbance: the same numbers exactly, so the default integrator of wmr.run is unchanged."""
    from cbfkit.dynamics import unicycle
    from cbfkit.sim import _rk4, rk4_unicycle

    sys_ = unicycle()
    rng = np.random.default_rng(7)
    for _ in range(200):
        x = rng.uniform(-5, 5, 3); u = rng.uniform(-2, 2, 2); h = float(rng.uniform(1e-3, 0.2))
        d = rng.uniform(-0.3, 0.3, 3)
        assert np.array_equal(rk4_unicycle(x, u, h), _rk4(sys_, x, u, h))
        assert np.array_equal(rk4_unicycle(x, u, h, d), _rk4(sys_, x, u, h, d))


def test_planar_default_chain_daqp_then_enumeration_then_osqp(monkeypatch):
    """The default filter (solver="planar"): with DAQP's answers refused the planar enumeration
    gives the same run; with the enumeration failing too, every step goes to the OSQP filter and
    its status; all three agree with OSQP on its own."""
    import daqp

    from cbfkit import qp

    sc = replace(S2, t_final=8.0)
    ref = wmr.run(sc, solver="osqp")
    default = wmr.run(sc)
    assert default.completed and set(default.step_status) == {"optimal"}
    np.testing.assert_allclose(default.x, ref.x, atol=1e-6)
    orig = daqp.solve
    monkeypatch.setattr(daqp, "solve", lambda *a: (*orig(*a)[:2], -1, {}))   # DAQP "fails" every step
    enum = wmr.run(sc)
    np.testing.assert_allclose(enum.x, default.x, atol=1e-12)
    calls = []
    monkeypatch.setattr(qp, "_enumerate_planar",                              # "infeasible"
                        lambda *a, **k: calls.append(1) or qp.FilterResult(None, "infeasible"))
    fall = wmr.run(sc)
    assert len(calls) == 2 * len(fall.u) and fall.completed          # both turn directions, every step
    np.testing.assert_array_equal(fall.x, ref.x)                                # all OSQP
