"""The randomized safety campaign (cbfkit.certify, issue 9): scenarios are pure functions of
their seed, the counts do not depend on the engine (joblib, Dask), and a small campaign of every
controller finds no violation outside the documented limitations."""
import math

import numpy as np
import pytest

from cbfkit import certify
from cbfkit.certify import CONTROLLERS, run_campaign, scenario_outcome, segment_min_h

SMALL = dict.fromkeys(CONTROLLERS, 100)   # the same campaign as chapter 10 (about a minute)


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
    assert set(d) == {"controller", "scenarios", "violations", "violations_outside_limits", "raised", "nan",
                      "solver_failures", "worst_h", "failing_seeds", "bound"}
    assert d["bound"]["beta"] == certify.BETA
    if d["violations_outside_limits"] + d["raised"] + d["nan"] + d["solver_failures"] == 0:
        assert d["bound"]["epsilon"] == pytest.approx(math.log(1 / certify.BETA) / 4)
    # the bound is withheld when anything failed
    bad = certify.Campaign("x", camp.outcomes + (certify.Outcome(99, raised=True, message="boom"),))
    assert bad.as_dict()["bound"]["epsilon"] is None
    assert bad.as_dict()["failing_seeds"]["raised"] == {"seed": 99, "message": "boom"}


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
def test_small_campaign_no_violation_outside_documented_limits(controller):
    d = run_campaign(controller, SMALL[controller], 0, n_jobs=2).as_dict()
    assert d["scenarios"] == SMALL[controller]
    assert d["violations_outside_limits"] == 0, d["failing_seeds"]
    assert d["nan"] == 0 and d["raised"] == 0, d["failing_seeds"]


@pytest.mark.parametrize("controller, seed", [("dcbf-mpc", 21), ("single-integrator", 923),
                                              ("unicycle", 364), ("multi-robot", 428)])
def test_campaign_seeds_with_spurious_failures_now_solve(controller, seed):
    """Seeds of the 1,000-scenario campaign that stopped on a solver failure although the
    problem was feasible (IPOPT 'Infeasible_Problem_Detected' from a warm start; cvxpy and
    warm OSQP at their iteration limits): a retry now solves them."""
    out = scenario_outcome(controller, seed)
    assert not out.solver_failure and not out.violation_outside_limits, out
