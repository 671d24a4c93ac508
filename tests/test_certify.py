"""The randomized safety campaign (cbfkit.certify, issues 9 and 20): scenarios are pure functions
of their seed, the counts do not depend on the engine (joblib, Dask), every violation is a
failure (no exclusions), and a small campaign finds none."""
import math

import numpy as np
import pytest

from cbfkit import certify
from cbfkit.certify import CONTROLLERS, run_campaign, scenario_outcome, segment_min_h

# Chapter 10, executed and checked by nbval in the same make test, runs 100 scenarios of each
# controller with these assertions; this test keeps the pipeline honest on a quarter of them.
SMALL = dict.fromkeys(CONTROLLERS, 25)


def test_segment_min_h_is_exact_between_samples():
    P = np.array([[-2.0, 0.5], [2.0, 0.5], [2.0, 3.0]])         # passes 0.5 m from the centre
    h = segment_min_h(P, (0.0, 0.0), 1.0)
    assert h[0] == pytest.approx(0.25 - 1.0)                     # minimum inside the segment
    assert h[1] == pytest.approx(4.0 + 0.25 - 1.0)               # minimum at the end point
    assert min(np.sum(P ** 2, axis=1) - 1.0) > 0                 # the samples alone look safe


def test_scenarios_are_pure_functions_of_the_seed():
    for c in ("single-integrator", "unicycle"):
        assert scenario_outcome(c, 7) == scenario_outcome(c, 7)


def test_bound_and_keys():
    camp = run_campaign("single-integrator", 4, 11, n_jobs=1)
    d = camp.as_dict()
    assert set(d) == {"controller", "scenarios", "violations", "raised", "nan",
                      "solver_failures", "worst_h", "failing_seeds", "bound"}
    assert d["bound"]["beta"] == certify.BETA
    assert d["violations"] + d["raised"] + d["nan"] + d["solver_failures"] == 0, d["failing_seeds"]
    # N = 4 < ln(1/beta) = 6.9: the bound would exceed 1, so it is capped and called vacuous
    assert d["bound"]["epsilon"] == 1.0 and d["bound"]["vacuous"], d["bound"]
    assert "vacuous" in d["bound"]["statement"] and "N must be at least 7" in d["bound"]["statement"]
    # the bound is withheld when anything failed
    bad = certify.Campaign("x", camp.outcomes + (certify.Outcome(99, raised=True, message="boom"),))
    assert bad.as_dict()["bound"]["epsilon"] is None
    assert bad.as_dict()["failing_seeds"]["raised"] == {"seed": 99, "message": "boom"}
    # a violation alone voids the bound: there are no documented exclusions
    viol = certify.Campaign("x", tuple(certify.Outcome(s, 0.1) for s in range(9))
                            + (certify.Outcome(9, -0.2, violation=True),))
    assert viol.as_dict()["bound"]["epsilon"] is None and viol.as_dict()["bound"]["failures"] == 1
    assert not hasattr(certify.Outcome(0), "violation_outside_limits")


def test_zero_failure_bound_names_its_event_and_caps_at_one():
    b = certify.zero_failure_bound(100, 0, 1e-3)
    assert b["epsilon"] == pytest.approx(math.log(1e3) / 100) and not b["vacuous"]
    assert "binomial zero-failure bound" in b["statement"] and "scenario approach" not in b["statement"]
    assert "violation at any instant" in b["statement"]
    # (1 - eps)^N <= beta: the defining property of the bound
    assert (1 - b["epsilon"]) ** 100 <= 1e-3
    assert certify.zero_failure_bound(6, 0, 1e-3)["vacuous"] and certify.zero_failure_bound(7, 0, 1e-3)["epsilon"] < 1


def test_campaign_table_is_a_captioned_table_with_one_format_per_column():
    ok = {"controller": "a", "scenarios": 100, "violations": 0,
          "raised": 0, "nan": 0, "solver_failures": 0, "worst_h": 0.25, "failing_seeds": {},
          "bound": {"beta": 1e-3, "epsilon": math.log(1e3) / 100}}
    bad = {**ok, "controller": "b", "violations": 7, "worst_h": -0.177,
           "failing_seeds": {"violation": {"seed": 11, "message": "alpha*dt = 1.27"}}}
    void = {**ok, "controller": "c", "raised": 1, "worst_h": -0.00504,
            "bound": {"beta": 1e-3, "epsilon": None}}
    t = certify.campaign_table([ok, bad, void], caption="Campaign", name="tab-x")
    cells = t.cells()
    assert [r[6] for r in cells] == ["≥ -1.00e-06", "-1.77e-01", "-5.04e-03"]   # worst h: .2e
    assert [r[7] for r in cells] == ["0.0691", "0.0691", "-"] and len(cells[0]) == 8  # one beta
    other = {**ok, "controller": "d", "bound": {"beta": 1e-2, "epsilon": math.log(1e2) / 100}}
    assert [r[8] for r in certify.campaign_table([ok, other]).cells()] == ["1e-03", "1e-02"]
    few = {**ok, "controller": "e", "scenarios": 3, "bound": certify.zero_failure_bound(3, 0)}
    assert certify.campaign_table([few]).cells()[0][7] == "vacuous"
    assert ":name: tab-x" in t.markdown() and "| worst h |" in t.markdown()
    seeds = certify.failing_seeds_table([ok, bad, void]).cells()
    assert seeds == [["b", "violation", "11", "alpha*dt = 1.27"]]
    txt = certify.table_text([ok, bad])
    assert txt.splitlines()[0].split()[:2] == ["controller", "scenarios"]
    assert "  b, violation: seed 11: alpha*dt = 1.27" in txt


def test_dask_localcluster_counts_equal_single_process():
    distributed = pytest.importorskip("distributed")
    seeds = {"single-integrator": (0, 8), "unicycle": (18, 4)}   # seed 18: a sampled-data dip
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        for c, (s0, n) in seeds.items():
            on_dask = run_campaign(c, n, s0, scheduler=client, chunk_size=3)
            local = run_campaign(c, n, s0, n_jobs=1)
            assert on_dask.outcomes == local.outcomes
            assert on_dask.as_dict() == local.as_dict()


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_small_campaign_has_no_violation(controller):
    d = run_campaign(controller, SMALL[controller], 0, n_jobs=2).as_dict()
    assert d["scenarios"] == SMALL[controller]
    assert d["nan"] == 0 and d["raised"] == 0 and d["solver_failures"] == 0, d["failing_seeds"]
    assert d["violations"] == 0, d["failing_seeds"]


def test_single_integrator_campaign_is_safe_between_samples_for_alpha_dt_up_to_5():
    """The sampled-data filter on 80 scenes whose alpha*dt ranges past 1 (up to 6): the exact
    minimum of h over every segment stays >= -TOL, where the continuous-time filter on the same
    scenes cuts into a disk."""
    rows = certify.cost_rows(80, 0, n_jobs=1)
    assert max(r["alpha_dt"] for r in rows) > 3 and sum(r["alpha_dt"] > 1 for r in rows) >= 10
    all_ = certify.cost_of_guarantee(rows)
    assert all_["violations"] == 0 and all_["plain_violations"] >= 5, all_
    # the guarantee's cost: the sampled-data filter reaches >= 85 % of the goals the
    # unguarded filter reaches, on the scenes with 0.05 <= alpha*dt <= 5
    mid = certify.cost_of_guarantee(rows, (0.05, 5.0))
    assert mid["plain_reached"] >= 10 and mid["ratio"] >= 0.85, mid
    assert mid["violations"] == 0


@pytest.mark.parametrize("controller, seed", [("dcbf-mpc", 21), ("single-integrator", 923),
                                              ("unicycle", 364), ("multi-robot", 428)])
def test_campaign_seeds_with_spurious_failures_now_solve(controller, seed):
    """Seeds of the 1,000-scenario campaign that stopped on a solver failure although the
    problem was feasible (IPOPT 'Infeasible_Problem_Detected' from a warm start; cvxpy and
    warm OSQP at their iteration limits): a retry now solves them."""
    out = scenario_outcome(controller, seed)
    assert not out.solver_failure and not out.raised, out


def test_dcbf_seed_23_uses_the_recursively_feasible_backup():
    """Seed 23 (N = 10, gamma 0.28) reaches a state where the MPC with ``v(X_N) = 0`` is
    infeasible by ~1e-8: the previous solutions use IPOPT's relaxed input bounds
    (|u| = 2 + 2e-8). Every solve and retry fails there; the previous plan shifted and held at
    rest satisfies every constraint to 1e-6 relative, so the run applies it and goes on to the
    goal, instead of ending on a solver failure."""
    from cbfkit.mpc import dcbf as mpc_dcbf

    out = scenario_outcome("dcbf-mpc", 23)
    assert not out.solver_failure and not out.raised, out
    scn, N, gamma = certify.dcbf_mpc_scene(23)
    run = mpc_dcbf.run_dcbf_mpc(scn, N, gamma, terminal="stop", max_steps=80)
    assert run.status == "completed" and "previous plan's tail" in run.message, run.message
    assert run.min_h > 0


def test_backup_violation_measures_relative_rows():
    """The backup check: a solved plan passes, the same plan with one input past its bound by
    1e-4 u_max or a state moved 1e-3 m off its dynamics does not."""
    import numpy as np

    from cbfkit.mpc import dcbf as mpc_dcbf
    from cbfkit.papers.lian2024.scenario import CASE1

    N = 8
    built = mpc_dcbf._fast_solver(N, 1, "squared", "stop", mpc_dcbf._scn_key(CASE1))
    C = mpc_dcbf.obstacle_centers(CASE1, 0, N + 1)
    r = mpc_dcbf.obstacle_radii(CASE1)
    p = np.r_[np.asarray(CASE1.start, float), 0.5, C[0, :, 0], C[0, :, 1], r[0]]
    sol = built.solver(x0=np.zeros(6 * N + 4), p=p, lbg=built.lbg, ubg=built.ubg, lbx=built.lbx, ubx=built.ubx)
    assert built.solver.stats()["return_status"] in mpc_dcbf._SUCCESS
    w = np.asarray(sol["x"]).ravel()
    assert mpc_dcbf.backup_violation(built, w, p) <= 1.0
    w_u = w.copy(); w_u[4 * (N + 1)] = CASE1.u_max * (1 + 1e-4)
    assert mpc_dcbf.backup_violation(built, w_u, p) > 1.0
    w_x = w.copy(); w_x[4 * 3] += 1e-3
    assert mpc_dcbf.backup_violation(built, w_x, p) > 1.0
