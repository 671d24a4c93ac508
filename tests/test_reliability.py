"""Reliability (issue 9, library half): every "optimal" QP answer satisfies every row to a
tolerance relative to that row, on every QP path; easy QPs are retried before a failure is
reported; bad input gets a named CbfkitError at the door.

The reproducers come from the reliability audit (``shared/reviews/reliability-audit.md``):
defect 1 (far obstacle), defect 2 (CLARABEL cycling, warm OSQP at max iterations), defects
3, 4, 8-10, 12, 13 and the bad inputs of its Appendix A, each stored here as data.
"""
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from cbfkit import CbfkitError, wmr
from cbfkit.barriers import QuadraticBarrier, disk, ellipse
from cbfkit.dynamics import single_integrator
from cbfkit.clf_cbf import clf_cbf_qp
from cbfkit.multi_agent import CentralizedCbfQp
from cbfkit.qp import cbf_qp, row_violation, satisfies_rows
from cbfkit.filters import make_safety_filter
from cbfkit.papers.amertet2025.scenes import S1
from cbfkit.scenes import RobotParams, WmrScene
from cbfkit.papers.chapters.basics_scenario import BasicsScenario
from cbfkit.papers.lian2024.scenario import CASE1, LianScenario
from cbfkit.scenes import Disk, MovingDisk
from cbfkit.sim import ControlStep, filtered_controller, simulate

nan = float("nan")


# ------------------------------------------------------------ defect 1: relative row tolerance
def test_far_obstacle_does_not_hide_a_violated_near_row():
    """Audit defect 1 / Q16: the far disk's row made the old single tolerance ~1e2."""
    f = make_safety_filter(single_integrator(2), [disk((3.0, 0.0), 1.0), disk((-1e6, 0.0), 1.0)], 1.0)
    x = np.array([1.9, 0.0])
    res, _ = f(x, np.array([1.0, 0.0]))
    A, b, _ = f.rows(x)
    assert res.ok
    assert not np.allclose(res.u, [1.0, 0.0])            # u_ref violates the near row by 1.99
    assert A[0] @ res.u - b[0] >= -1e-12
    assert satisfies_rows(res.u, A, b)


@pytest.mark.parametrize("far", [1e5, 1e6])
def test_far_obstacle_closed_loop_stays_out_of_the_near_disk(far):
    """The old filter let the robot 0.04 m (far = 1e5) or 0.975 m (1e6) into the near disk."""
    sysm, goal = single_integrator(2), np.array([6.0, 0.0])

    def nom(t, x):
        u = goal - x
        n = np.linalg.norm(u)
        return u if n <= 1.5 else 1.5 * u / n
    filt = make_safety_filter(sysm, [disk((3.0, 0.0), 1.0), disk((-far, 0.0), 1.0)], 1.0)
    r = simulate(sysm, filtered_controller(filt, nom), np.array([0.0, 0.05]), 12.0, 0.02)
    clearance = np.linalg.norm(r.x - [3.0, 0.0], axis=1) - 1.0
    assert set(r.step_status) == {"optimal"}
    assert clearance.min() > -1e-9


def test_closed_form_huge_magnitudes_is_exact():
    """Audit Q11: rows of size 1e12 / 1e24; the old answer violated row 0 by 1e12."""
    A = np.array([[1e12, 1e12], [1e12, -1e12]]); b = np.array([1e12, 3e24])
    r = cbf_qp([1e12, -1e12], A, b)
    assert r.ok and r.active.all()
    assert np.all(A @ r.u >= b * (1 - 1e-9))


def test_cvxpy_path_feasible_qp_scaled_1e12_is_not_infeasible():
    """Audit Q12: CLARABEL said "infeasible" on the unnormalised problem."""
    A = np.array([[1e12, 1e12], [1e12, -1e12]]); b = np.array([1e12, 3e24])
    r = cbf_qp([1e12, -1e12], A, b, -1e13, 1e13)
    assert r.ok
    assert satisfies_rows(r.u, A, b, -1e13, 1e13, rtol=1e-6)


def test_zero_rows_are_explicit():
    assert cbf_qp([0.0, 0.0], [[0.0, 0.0]], [1.0]).status == "infeasible"
    assert cbf_qp([1.0, 2.0], [[0.0, 0.0]], [-1.0]).ok
    assert cbf_qp([1.0, 2.0], [[0.0, 0.0], [1.0, 0.0]], [0.0, 2.0]).u[0] == pytest.approx(2.0)


def test_row_violation_is_invariant_to_row_scaling():
    rng = np.random.default_rng(3)
    for _ in range(50):
        A, b, u = rng.normal(size=(3, 2)), rng.normal(size=3), rng.normal(size=2)
        s = 10.0 ** rng.uniform(-8, 8, size=3)
        np.testing.assert_allclose(row_violation(u, A * s[:, None], b * s), row_violation(u, A, b),
                                   rtol=1e-12, atol=0)


def test_planar_enumeration_uses_relative_rows():
    """The planar enumeration (was ``planning.qp2d``): the old absolute tolerance
    1e-10 (1 + max|b|) accepted u_ref."""
    A = np.array([[-2.2, 0.0], [2e6, 0.0]]); b = np.array([-0.21, -1e12])
    u = cbf_qp(np.array([1.0, 0.0]), A, b, method="enumerate").u
    assert u is not None and satisfies_rows(u, A, b)
    np.testing.assert_allclose(u, [0.21 / 2.2, 0.0], rtol=1e-12)


def test_scalar_box_qp_bounds_relative():
    """The scalar box QP (was ``reachability.scalar_box_qp``): u = 5e-13 broke the bound
    u <= 1e-13 by 400 %."""
    def box(u_ref, a, b, lo, hi):
        r = cbf_qp(np.array([u_ref]), np.array([[a]]), np.array([b]), lo, hi, method="enumerate")
        return (None if r.u is None else float(r.u[0])), r.status
    assert box(0.0, 1.0, 5e-13, -1e-13, 1e-13) == (None, "infeasible")
    assert box(0.5, 1.0, 0.2, -1.0, 1.0) == (0.5, "optimal")
    assert box(0.0, -2.0, 1.0, -1.0, 1.0) == (-0.5, "optimal")


def test_osqp_answer_is_checked_against_every_row(monkeypatch):
    """Fault injection: an OSQP point that breaks the obstacle row is never "optimal";
    the step retries (cold OSQP, then cvxpy) and returns the true minimiser."""
    import osqp

    orig = osqp.OSQP.solve

    class Shifted:
        def __init__(self, r):
            self.info, self.x = r.info, np.asarray(r.x) + np.array([0.3, 0.0])
    monkeypatch.setattr(osqp.OSQP, "solve", lambda self, **kw: Shifted(orig(self, **kw)))
    q = CentralizedCbfQp(1, [disk((0.0, 0.0), 1.0)], RobotParams(v_min=-1.0), 1.0, 1.0, 0.0)
    x = np.array([[-1.6, 0.0, 0.0]])
    st_ = q.solve(x, np.array([[0.8, 0.0]]))
    A, b, _ = q.dense_rows(x)
    assert st_.status == "optimal" and st_.retries >= 2
    assert satisfies_rows(st_.u_p.ravel(), A, b, rtol=1e-6, atol=1e-7)
    # p = (-1.45, 0): the row -2.9 u_x >= -1.1025 is active, u = (1.1025 / 2.9, 0)
    np.testing.assert_allclose(st_.u_p.ravel(), [1.1025 / 2.9, 0.0], atol=1e-6)


# ------------------------------------------------------------ defect 2: retries
# the seed-268 QP of the audit's probe_clarabel.py (rounded data): CLARABEL cycles to max_iter
CLARABEL_A = np.array([[-1.0214, -2.7381], [-1.2198, -1.3327], [-2.6931, -1.3931], [-1.4281, -1.4551]])
CLARABEL_B = np.array([-4.117195, -1.756168, -2.10103, -0.167698])
CLARABEL_UREF = np.array([2.1709, -0.7829])


def test_clarabel_cycling_is_retried():
    r = cbf_qp(CLARABEL_UREF, CLARABEL_A, CLARABEL_B, method="cvxpy")   # old: status "solver_error"
    assert r.ok and r.retries >= 1
    assert satisfies_rows(r.u, CLARABEL_A, CLARABEL_B, rtol=1e-6, atol=1e-7)
    ref = cbf_qp(CLARABEL_UREF, CLARABEL_A, CLARABEL_B, solver="OSQP",
                 solver_opts=dict(eps_abs=1e-10, eps_rel=1e-10, max_iter=100000))
    np.testing.assert_allclose(r.u, ref.u, atol=1e-6)


def test_first_attempt_accepted_reports_no_retry():
    r = cbf_qp([0.0, 0.0], [[1.0, 0.0]], [1.0], -2.0, 2.0)
    assert r.ok and r.retries == 0
    assert cbf_qp([0.0, 0.0], [[1.0, 0.0]], [1.0]).retries == 0


# audit seed 28 of random_safety.py wmr: warm OSQP stops at max iterations at step 25
SEED28 = WmrScene(
    name="rand28", start=(3.0080302196578073, 3.6070360825897527, 0.20490503880064326),
    goal=(2.281043236754793, -1.3653089283649402),
    obstacles=((1.785468438872125, -0.2466441767388833, 0.9700621260742575),
               (2.496560226499291, 1.5871359746966118, 0.6158011719300209),
               (2.581853931488753, 0.4111420201232416, 0.31893834266540744),
               (3.3748002314328778, 1.417167800956085, 0.6824705954813994),
               (4.059100368675219, 2.3624600432525624, 0.5828179816303076)),
    robot=RobotParams(body_radius=0.36546788622305904, lookahead=0.2414271316393914, v_min=0.0,
                      v_max=1.3222007231785893, omega_max=0.6254993183206696),
    k_goal=0.5901015449801268, v_nominal=1.4637486080181197, alpha=9.436194307847439,
    margin=0.03294150344639729, dt=0.07950436379253108, t_final=15.0, goal_tol=0.05)


@pytest.mark.parametrize("sampling", ["none", "hold"])
def test_warm_osqp_max_iterations_is_retried(monkeypatch, sampling):
    """The audit's seed 28 hit OSQP's iteration limit on a warm solve at step 25 (the old code then
    raised). Whether a warm solve hits the limit there depends on round-off (it does not under
    OpenBLAS Sandybridge or Haswell), so the limit is forced: every warm solve gets max_iter = 1,
    and each must be retried cold and end "optimal"."""
    retries = []
    orig = CentralizedCbfQp.solve

    def spy(self, *a, **kw):
        if getattr(self, "_osqp", None) is not None:
            self._osqp.update_settings(max_iter=1)       # the warm solver fails at its limit
        st_ = orig(self, *a, **kw)
        retries.append(st_.retries)
        return st_
    monkeypatch.setattr(CentralizedCbfQp, "solve", spy)
    # the audit drew this goal inside an obstacle, which wmr.run now refuses (W11): run the
    # same filter through simulate, as wmr.run did
    from cbfkit.dynamics import lookahead_point, unicycle
    bars = wmr.obstacle_barriers(SEED28)
    a = SEED28.robot.lookahead
    # the continuous-time rows this test was written for (sampling="none") and the held-arc rows
    # (default): their right-hand side max(h, 0) only forbids a decrease below 0, and before
    # OSQP's points were made exact on their active rows (CentralizedCbfQp._refine) its tolerance
    # let h creep to -1.2e-6 here; now every accepted point holds each row to 1e-9 relative
    res = simulate(unicycle(), wmr.cbf_controller(SEED28, solver="osqp", sampling=sampling), np.array(SEED28.start), SEED28.t_final,
                   SEED28.dt, barrier_values=lambda x: np.array([b.value(lookahead_point(x, a)) for b in bars]))
    # old: SolverError "controller failed at t = 1.988 s (step 25) ... osqp maximum iterations"
    assert res.completed and set(res.step_status) == {"optimal"}
    assert max(retries) >= 1
    assert res.min_h > -1e-9
    assert wmr.body_clearance(SEED28, res).min() > 0


# ------------------------------------------------------------ defect 3, 4, 8-10, 12, 13: the door
def _si_ctrl():
    f = make_safety_filter(single_integrator(2), [disk((3.0, 0.0), 1.0)], 1.0)
    return filtered_controller(f, lambda t, x: np.clip(np.array([6.0, 0.25]) - x, -1.5, 1.5))


def _cq(**kw):
    args = dict(n=1, barriers=[disk((0.0, 0.0), 0.5)], robot=RobotParams(), alpha=1.0, alpha_pair=1.0,
                pair_distance=0.0)
    args.update(kw)
    return CentralizedCbfQp(args.pop("n"), args.pop("barriers"), args.pop("robot"), args.pop("alpha"),
                            args.pop("alpha_pair"), args.pop("pair_distance"), **args)


A1, B1 = np.array([[1.0, 0.0]]), np.array([1.0])
SI = single_integrator(2)

# (audit id, call, word the message must contain): every input the audit classed as
# generic, named-other, silent-wrong, wrong-status, silent-nan or hang that has a door
BAD = [
    ("B10", lambda: ellipse((0, 0), (1.0, 2.0), nan), "angle"),
    ("B16", lambda: disk((3.0, 0.0), 1.0).value(np.zeros(3)), "shape"),
    ("D6", lambda: single_integrator(0), "n"),
    ("D7", lambda: single_integrator(-1), "n"),
    ("D8", lambda: single_integrator(2.5), "n"),
    ("Q13", lambda: cbf_qp([0, 0], A1, B1, -1, 1, solver="NOPE"), "solver"),
    ("Q14", lambda: cbf_qp([0, 0], A1, B1, -1, 1, solver_opts={"bogus_option": 1}), "solver_opts"),
    ("Q15", lambda: cbf_qp([0, 0], A1, B1, np.zeros(3), None), "u_min"),
    ("F7", lambda: make_safety_filter(SI, [disk((3.0, 0.0), 1.0)], 1.0, u_min=np.zeros(3)), "u_min"),
    ("S5", lambda: simulate(SI, _si_ctrl(), np.zeros(2), 0.01, 0.1), "t_final"),
    ("S6", lambda: simulate(SI, _si_ctrl(), np.zeros(2), 1.0, 1e12), "t_final"),
    ("S12", lambda: simulate(SI, _si_ctrl(), np.zeros(2), 1e12, 1e-3), "max_steps"),
    ("S17", lambda: simulate(SI, lambda t, x: ControlStep(np.zeros(2), np.zeros(2), np.array([nan])),
                             np.zeros(2), 1.0, 0.1), "h"),
    ("K15", lambda: clf_cbf_qp(np.full(1, 1e160), np.full((1, 2), 1e160), np.full(1, 1e160),
                               np.full(1, 1e160), np.full((1, 2), 1e160), np.full(1, 1e160), 1.0), "LgV"),
    ("K16", lambda: clf_cbf_qp(1e160, [1e160, 0.0], 1.0, 1.0, [1.0, 0.0], 1.0, 1.0), "LgV"),
    ("W11", lambda: wmr.run(replace(S1, goal=(-0.5, 0.6))), "goal"),
    ("W13", lambda: WmrScene("x", (0, 0, 0), (1, 1), (), k_goal="fast"), "k_goal"),
    ("W15", lambda: wmr.run(S1, solver="NOPE"), "solver"),
    ("M2", lambda: _cq(alpha=0.0), "alpha"),
    ("M3", lambda: _cq(alpha_pair=0.0), "alpha_pair"),
    ("M4", lambda: _cq(alpha=-1.0), "alpha"),
    ("M5", lambda: _cq(pair_distance=-0.75), "pair_distance"),
    ("M8", lambda: _cq(eps=0.0), "eps"),
    ("M-rho", lambda: _cq(rho=0.0), "rho"),
    ("M-buffer", lambda: _cq(buffer=-1.0), "buffer"),
    ("P10", lambda: replace(CASE1, dt=0.0), "dt"),
    ("P11", lambda: replace(CASE1, u_max=-2.0), "u_max"),
    ("P12", lambda: replace(CASE1, goal=(nan, 10.0, 0.0, 0.0)), "goal"),
    ("C10", lambda: replace(CASE1, start=(nan, 0.0, 0.0, 0.0)), "start"),
    ("L-shape", lambda: replace(CASE1, start=(0.0, 0.0)), "start"),
    ("X7", lambda: replace(CASE1, robot_radius=-0.5), "robot_radius"),
    ("X8", lambda: Disk(5.0, 5.0, -2.0), "r"),
    ("X8b", lambda: Disk(nan, 5.0, 2.0), "cx"),
    ("MD", lambda: MovingDisk(r=0.0), "r"),
    ("MD2", lambda: MovingDisk(x_lo=9.0, x_hi=7.0), "x_lo"),
    ("MD3", lambda: MovingDisk(period_steps=0), "period_steps"),
    ("L-case", lambda: replace(CASE1, case=3), "case"),
    ("L-R", lambda: replace(CASE1, R=(0.0, 1.0)), "R"),
]


@pytest.mark.parametrize("cid,call,word", BAD, ids=[c[0] for c in BAD])
def test_bad_input_gets_a_named_error(cid, call, word):
    with pytest.raises(CbfkitError) as e:
        call()
    assert word.lower() in str(e.value).lower()


def test_paper_mpc_entry_points_validate_before_casadi():
    from cbfkit.papers.lian2024.published_mpc import run_paper_mpc
    from cbfkit.mpc.dcbf import run_dcbf_mpc
    with pytest.raises(CbfkitError, match="scn"):
        run_paper_mpc(object(), "mpc_dc", 5)
    with pytest.raises(CbfkitError, match="scn"):
        run_dcbf_mpc(object(), 5, 0.5)
    with pytest.raises(CbfkitError, match="goal"):        # audit P13: goal at the obstacle centre
        run_paper_mpc(replace(CASE1, goal=(5.0, 5.0, 0.0, 0.0)), "mpc_cbf", 5, 0.5, max_steps=3)


def test_numeric_strings_are_converted_at_the_door():
    """Audit defect 8 (W13, W14, X5): strings passed the check and failed deep in numpy."""
    s = WmrScene("x", (-4.0, -4.0, 0.785), (4.0, 4.0), ((-0.5, 0.6, 1.0),), k_goal="1", alpha="1")
    assert s.k_goal == 1.0 and isinstance(s.k_goal, float) and isinstance(s.alpha, float)
    assert BasicsScenario(k_nominal="1").k_nominal == 1.0
    assert replace(CASE1, dt="0.1").dt == 0.1
    assert Disk("1", 2, 3).cx == 1.0
    s2 = replace(S1, k_goal="1", t_final=1.0)
    assert wmr.run(s2).completed


def test_lian_scenarios_keep_their_exact_values():
    """Validation must not retype the paper's values (paper B's rows are bit-exact)."""
    assert CASE1.start == (0.0, 0.0, 0.0, 0.0) and CASE1.Q == (10.0, 10.0, 2.0, 2.0)
    s = LianScenario(case=1, static=Disk(5, 5, 2), moving=None, start=(0, 0, 0, 0))
    assert s.start == (0, 0, 0, 0) and isinstance(s.start[0], int)


def test_wmr_summary_without_obstacles():
    """Audit defect 10 / W12."""
    s = replace(S1, obstacles=(), t_final=2.0)
    res = wmr.run(s)
    assert wmr.body_clearance(s, res).shape == (len(res.t), 0)
    assert wmr.summary(s, res)["min_body_clearance_m"] == float("inf")


def test_simulate_step_cap_is_a_parameter():
    r = simulate(SI, _si_ctrl(), np.zeros(2), 1.0, 0.1, max_steps=10)
    assert len(r.t) == 11
    with pytest.raises(CbfkitError, match="max_steps"):
        simulate(SI, _si_ctrl(), np.zeros(2), 1.0, 0.1, max_steps=9)


def test_quadratic_barrier_grad_shape_named():
    with pytest.raises(CbfkitError, match="shape"):
        QuadraticBarrier((0, 0), ((1, 0), (0, 1)), 1.0).grad(np.zeros(3))


def test_near_circular_ellipse_inflation_is_conservative():
    """An ellipse with semi-axes (2.00001, 2) passed ``np.isclose`` as a disk, and the disk
    formula inflated it by less than r in one direction (test_core's hypothesis case)."""
    a, b, r, phi = 2.00001, 2.0, 1.0, 1.0
    e = ellipse((0, 0), (a, b))
    q = np.array([a * np.cos(phi), b * np.sin(phi)])
    n = e.grad(q); n /= np.linalg.norm(n)
    assert e.inflate(r).value(q + r * n) <= 1e-9


# ------------------------------------------------------------ property family: ten decades of row scales
def _instance(seed, k, m, spread=5.0):
    rng = np.random.default_rng(seed)
    u_ref = rng.normal(size=m)
    A = rng.normal(size=(k, m))
    b = A @ u_ref + rng.normal(size=k)                    # about half the rows violated at u_ref
    s = 10.0 ** rng.uniform(-spread, spread, size=k)       # each row scaled over ten decades
    return u_ref, A * s[:, None], b * s, A, b


def _reference(u_ref, A, b, u_min=None, u_max=None):
    """cvxpy + CLARABEL at tight tolerances on the unit-row problem (None if not optimal)."""
    import cvxpy as cp
    u = cp.Variable(u_ref.size)
    cons = [A @ u >= b]
    if u_min is not None:
        cons += [u >= u_min, u <= u_max]
    p = cp.Problem(cp.Minimize(cp.sum_squares(u - u_ref)), cons)
    try:
        p.solve(solver="CLARABEL", tol_gap_abs=1e-12, tol_gap_rel=1e-12, tol_feas=1e-12)
    except cp.error.SolverError:
        return None, "error"
    return (np.asarray(u.value) if p.status == "optimal" else None), p.status


def _unit(A, b):
    n = np.linalg.norm(A, axis=1)
    return A / n[:, None], b / n


def _well_conditioned(A):
    """The reference is trusted when the unit rows are not nearly parallel."""
    An, _ = _unit(A, np.zeros(len(A)))
    G = An @ An.T
    return np.all(np.abs(G - np.eye(len(A)))[~np.eye(len(A), dtype=bool)] < 0.99)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), k=st.sampled_from([1, 2]), m=st.sampled_from([1, 2, 3]))
@example(seed=716, k=2, m=2)      # the old single tolerance returned a point 0.8 % outside row 1
def test_property_closed_form_row_scales(seed, k, m):
    u_ref, A, b, A0, b0 = _instance(seed, k, m)
    r = cbf_qp(u_ref, A, b, method="closed_form")
    An, bn = _unit(A0, b0)
    ref, st_ = _reference(u_ref, An, bn)
    if r.ok:
        assert satisfies_rows(r.u, A, b)
        if ref is not None and _well_conditioned(A0):
            np.testing.assert_allclose(r.u, ref, atol=1e-6 * (1 + np.abs(ref).max()))
    else:
        assert r.status == "infeasible"
        if _well_conditioned(A0):
            assert st_ != "optimal"


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), k=st.sampled_from([2, 3, 4]))
def test_property_cvxpy_row_scales(seed, k):
    u_ref, A, b, A0, b0 = _instance(seed, k, 2)
    lo, hi = -10.0, 10.0
    r = cbf_qp(u_ref, A, b, lo, hi)
    An, bn = _unit(A0, b0)
    ref, st_ = _reference(u_ref, An, bn, np.full(2, lo), np.full(2, hi))
    if r.ok:
        assert satisfies_rows(r.u, A, b, lo, hi, u_ref=u_ref, rtol=1e-6, atol=1e-7)
        if ref is not None and _well_conditioned(A0):
            np.testing.assert_allclose(r.u, ref, atol=1e-4 * (1 + np.abs(ref).max()))
    if st_ == "optimal" and _well_conditioned(A0):
        assert r.ok                                        # no spurious failure on a feasible QP


def _robot_rows_case(seed, n_obs):
    """A unicycle look-ahead point among ``n_obs`` disks of radii spread over ten decades
    (so the obstacle rows' scales, ~ the radius, spread likewise)."""
    rng = np.random.default_rng(seed)
    rob = RobotParams(v_min=-1.0, v_max=1.0, omega_max=2.0)
    x = np.array([0.0, 0.0, rng.uniform(-np.pi, np.pi)])
    p = x[:2] + rob.lookahead * np.array([np.cos(x[2]), np.sin(x[2])])
    bars = []
    for _ in range(n_obs):
        rad = 10.0 ** rng.uniform(-5, 5)
        d = rng.uniform(0.02, 1.0) * rad + rad          # point outside, at up to 2 radii
        ang = rng.uniform(-np.pi, np.pi)
        bars.append(disk(p + (d) * np.array([np.cos(ang), np.sin(ang)]), rad))
    up_ref = rng.normal(size=2)
    return rob, x, bars, up_ref


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n_obs=st.sampled_from([1, 2, 3]))
def test_property_unicycle_and_multirobot_osqp_row_scales(seed, n_obs):
    rob, x, bars, up_ref = _robot_rows_case(seed, n_obs)
    q = CentralizedCbfQp(1, bars, rob, 1.0, 1.0, 0.0, prune=False)
    s = q.solve(x[None], up_ref[None])
    A, b, _ = q.dense_rows(x[None])
    ref, st_ = _reference(up_ref, A, b)
    if s.status == "optimal":
        assert satisfies_rows(s.u_p.ravel(), A, b, u_ref=up_ref, rtol=1e-4, atol=1e-4)
        if ref is not None:
            np.testing.assert_allclose(s.u_p.ravel(), ref, atol=1e-4)
    if st_ == "optimal":
        assert s.status == "optimal"


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n_obs=st.sampled_from([1, 3]))
def test_property_unicycle_cvxpy_filter_row_scales(seed, n_obs):
    """``wmr.cbf_controller(solver="CLARABEL")``: the cvxpy unicycle filter."""
    rob, x, bars, up_ref = _robot_rows_case(seed, n_obs)
    scene = WmrScene("p", tuple(x), (50.0, 50.0), (), robot=rob)
    ctrl = wmr.cbf_controller(scene, solver="CLARABEL", barriers=bars)
    step = ctrl(0.0, x)
    q = CentralizedCbfQp(1, bars, rob, scene.alpha, scene.alpha, 0.0, prune=False)
    A, b, _ = q.dense_rows(x[None])
    if step.status == "optimal":
        from cbfkit.dynamics import lookahead_jacobian
        u_p = lookahead_jacobian(x[2], rob.lookahead) @ step.u
        assert satisfies_rows(u_p, A, b, rtol=1e-6, atol=1e-6)


# ----------------------------------------------------------------- audit S14, S15 (issue 9)
def _s14_s15_setup():
    from cbfkit.barriers import disk
    from cbfkit.dynamics import single_integrator
    from cbfkit.filters import make_safety_filter
    si = single_integrator(2)
    D = disk((3.0, 0.0), 1.0)
    law = lambda g: (lambda t, x: np.clip(1.0 * (np.asarray(g) - x), -1.5, 1.5))
    return si, D, make_safety_filter(si, [D], 1.0), law


def test_simulate_warns_when_the_start_is_outside_the_safe_set():
    """Audit S14: a start inside the obstacle (h(x0) = -0.75) ran without a word."""
    import warnings

    from cbfkit import CbfkitWarning
    from cbfkit.sim import filtered_controller, simulate
    si, D, fz, law = _s14_s15_setup()
    with pytest.warns(CbfkitWarning, match=r"outside the safe set: h\(x0\) = \[-0.75\]"):
        r = simulate(si, filtered_controller(fz, law((6.0, 0.25))), np.array([3.5, 0.0]), 2.0, 0.02)
    assert not r.start_safe
    with warnings.catch_warnings():
        warnings.simplefilter("error", CbfkitWarning)
        ok = simulate(si, filtered_controller(fz, law((6.0, 0.25))), np.zeros(2), 2.0, 0.02)
    assert ok.start_safe


def test_a_goal_inside_the_obstacle_shows_as_stalled():
    """Audit S15: with the nominal goal inside the obstacle the run 'completed' 0.81 m from the
    goal with nothing to say so; ``Trajectory.stalled`` now does (the filter removes >= 99 % of
    the nominal input at the end), and it is False for a reachable goal."""
    from cbfkit.sim import filtered_controller, simulate
    si, D, fz, law = _s14_s15_setup()
    bad = simulate(si, filtered_controller(fz, law((3.0, 0.2))), np.zeros(2), 12.0, 0.02,
                   barrier_values=lambda x: np.array([D.value(x)]))
    assert bad.completed and bad.stalled and bad.start_safe
    good = simulate(si, filtered_controller(fz, law((6.0, 0.25))), np.zeros(2), 12.0, 0.02)
    assert good.completed and not good.stalled


def test_dcbf_mpc_goal_inside_the_static_obstacle_is_named():
    """Audit C12: a goal at the static obstacle's centre ran 22 steps into an 'infeasible' stop."""
    from cbfkit.mpc.dcbf import run_dcbf_mpc
    with pytest.raises(CbfkitError, match=r"goal \(5.0, 5.0\) is inside the static obstacle"):
        run_dcbf_mpc(replace(CASE1, goal=(5.0, 5.0, 0.0, 0.0)), 5, 0.5, max_steps=60)
