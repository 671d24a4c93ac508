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
    return {sc.name: wmr.run(sc) for sc in (S1, S2)}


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
    assert np.isfinite(s["time_to_goal_s"]) and s["time_to_goal_s"] < sc.t_final
    assert s["max_bound_violation"] <= 1e-4
    # the filter actually acted (the straight line is blocked)
    assert np.abs(r.u - r.u_ref).max() > 0.1


def test_nominal_alone_collides_on_s1():
    r = wmr.run(S1, filtered=False)
    assert wmr.body_clearance(S1, r).min() < 0


def test_s0_symmetric_deadlock_and_perturbation():
    """Obstacle centred on the line: the exact symmetric run stops at the boundary
    (an undesired equilibrium of the CBF-QP); a 10 cm lateral shift escapes."""
    r = wmr.run(S0, t_final=25.0)
    s = wmr.summary(S0, r)
    assert np.isnan(s["time_to_goal_s"])
    assert s["final_goal_distance_m"] > 5.0
    assert np.abs(r.u[-50:]).max() < 1e-3           # at rest
    assert abs(r.h[-1, 0]) < 1e-3                     # on the boundary of the safe set
    eps = 1e-1
    st = np.array(S0.start) + eps * np.array([1, -1, 0]) / np.sqrt(2)
    r2 = wmr.run(S0, start=st, t_final=30.0)
    s2 = wmr.summary(S0, r2)
    assert s2["final_goal_distance_m"] <= S0.goal_tol
    assert s2["min_body_clearance_m"] >= S0.margin - 1e-3


def test_infeasible_reported_not_nan():
    """Inside an inflated obstacle with a large alpha, the bounds cannot meet the CBF row."""
    sc = replace(S1, alpha=50.0)
    c, _, rad = sc.obstacles[0]
    R = rad + sc.inflation
    a = sc.robot.lookahead
    x = np.array([c + 0.5 * R - a, 0.6, 0.0])      # point at half the inflated radius, facing out
    for solver in ("osqp", "CLARABEL"):
        step = wmr.cbf_controller(sc, solver=solver)(0.0, x)
        assert step.status == "infeasible" and step.u is None
    from cbfkit.sim import simulate
    from cbfkit.dynamics import unicycle
    with pytest.raises(SolverError, match="infeasible"):
        simulate(unicycle(), wmr.cbf_controller(sc), x, 1.0, sc.dt)


def test_bad_input():
    with pytest.raises(CbfkitError, match="v_min"):
        RobotParams(v_min=0.5)
    with pytest.raises(CbfkitError, match="lookahead"):
        RobotParams(lookahead=0.0)
    with pytest.raises(CbfkitError, match="radius"):
        WmrScene("bad", (0, 0, 0), (1, 1), ((3.0, 3.0, -1.0),))
    with pytest.raises(CbfkitError, match="inside obstacle"):
        wmr.run(S1, start=(-0.5, 0.6, 0.0))


# Issue 9 item 5: the zero-order hold lets the look-ahead point enter the inflated disc by up to
# delta_s = omega_max V dt / alpha; run() uses max(margin, delta_s) so the body never touches.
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


def test_sampled_margin_keeps_body_clear():
    sc = replace(_RAND280, margin=0.0)                            # margin = 0 is allowed
    bare = wmr.run(sc, sampling="none", goal_outside=False)
    delta = wmr.sampling_penetration(sc)
    rho = np.array([o[2] + sc.inflation for o in sc.obstacles])
    assert bare.h.min() < -1e-6                                   # the bare condition dips below 0
    assert (bare.h.min(axis=0) >= -rho * delta).all()             # ... but within the derived bound
    assert wmr.body_clearance(sc, bare).min() < 0                 # and the body overlaps an obstacle
    res = wmr.run(sc, goal_outside=False)                         # default: margin max(margin, delta_s)
    assert wmr.sampled_scene(sc).margin == delta
    assert wmr.body_clearance(sc, res).min() >= 0                 # the body never touches
    # with the audit's margin (> delta_s) the body keeps margin - delta_s (it came 0.6 mm inside)
    r280 = wmr.run(_RAND280, goal_outside=False)
    assert wmr.body_clearance(_RAND280, r280).min() >= _RAND280.margin - delta


def test_sampled_margin_needs_alpha_dt_le_1():
    with pytest.raises(CbfkitError, match="alpha \\* dt"):
        wmr.run(replace(S1, alpha=30.0))
    with pytest.raises(CbfkitError, match="sampling"):
        wmr.run(S1, sampling="exact")


def test_planar_solver_is_the_exact_qp_and_keeps_the_guarantees():
    """solver="planar" (exact planar QP, OSQP fallback) against cvxpy/CLARABEL on the same rows;
    the sampled-data margin is widened as with the default."""
    from dataclasses import replace

    sc = replace(S1, t_final=6.0)                       # covers the obstacle encounter
    a = wmr.run(sc, solver="planar")
    b = wmr.run(sc, solver="CLARABEL")
    assert a.completed and all(s == "optimal" for s in a.step_status)
    np.testing.assert_allclose(a.x, b.x, atol=1e-6)
    np.testing.assert_allclose(a.h, b.h, atol=1e-5)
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
    assert len(calls) == len(fall.u) and fall.completed
    np.testing.assert_array_equal(fall.x, ref.x)                                # all OSQP
