"""Robustness studies (chapter 10): the properties the chapter claims."""
from dataclasses import replace

import numpy as np
import pytest

from cbfkit import CbfkitError, SolverError
from cbfkit.barriers import disk
from cbfkit.dynamics import single_integrator
from cbfkit.papers.chapters import robustness as R
from cbfkit.filters import make_safety_filter
from cbfkit.papers.chapters.robustness_scenario import ROBUSTNESS
from cbfkit.papers.chapters.basics_scenario import BasicsScenario

FAST = replace(ROBUSTNESS, base=BasicsScenario(t_final=5.0, dt=0.02))


@pytest.mark.parametrize("d_bar", [0.1, 0.3])
def test_robust_cbf_safe_and_nominal_within_issf_bound(d_bar):
    c = np.asarray(FAST.base.obstacle_center)
    nom = R.disturbance_run(d_bar, False, FAST)
    rob = R.disturbance_run(d_bar, True, FAST)
    clr = lambda res: np.linalg.norm(res.x - c, axis=1) - FAST.base.obstacle_radius
    bound = R.issf_penetration_bound(d_bar, FAST.alpha, FAST.base.obstacle_radius)
    assert clr(rob).min() >= -1e-6
    assert -bound - 1e-3 <= clr(nom).min() < 0


def test_issf_bound_formula():
    assert R.issf_penetration_bound(0.0, 2.0, 1.0) == 0.0
    # small d_bar/a: r - s* ~ d_bar/a
    assert R.issf_penetration_bound(1e-4, 1.0, 1.0) == pytest.approx(1e-4, rel=1e-3)
    # s* solves s^2 + 2 q s - r^2 = 0
    q, r = 0.3, 2.0
    s = r - R.issf_penetration_bound(q, 1.0, r)
    assert s**2 + 2 * q * s - r**2 == pytest.approx(0.0, abs=1e-12)


def test_robust_row_is_tighter_by_gradient_norm_times_bound():
    sysm = single_integrator(2)
    bar = disk((0, 0), 1.0)
    x = np.array([2.0, 1.0])
    _, b0, _ = make_safety_filter(sysm, [bar], 1.0).rows(x)
    _, b1, _ = make_safety_filter(sysm, [bar], 1.0, disturbance_bound=0.5).rows(x)
    assert b1[0] - b0[0] == pytest.approx(np.linalg.norm(bar.grad(x)) * 0.5)
    with pytest.raises(CbfkitError, match="disturbance_bound"):
        make_safety_filter(sysm, [bar], 1.0, disturbance_bound=-0.1)


def test_input_bound_infeasibility_is_reported():
    res, _ = R.chase_run(0.6, ROBUSTNESS)
    assert not res.completed and res.status == res.step_status[-1] == "infeasible"
    assert np.all(np.isfinite(res.x))
    with pytest.raises(SolverError, match="infeasible"):
        R.chase_run(0.6, ROBUSTNESS, on_failure="raise")
    ok, _ = R.chase_run(1.5, replace(ROBUSTNESS, chase_t_final=5.0))
    assert ok.completed and ok.min_h >= -1e-6


def test_scenarios_reject_bad_parameters():
    with pytest.raises(CbfkitError, match="dt must be finite and in"):
        BasicsScenario(dt=0.0)
    with pytest.raises(CbfkitError, match=r"alphas\[1\]"):
        BasicsScenario(alphas=(1.0, -2.0))
    with pytest.raises(CbfkitError, match="goal must have shape"):
        BasicsScenario(goal=(1.0, 2.0, 3.0))
    with pytest.raises(CbfkitError, match=r"u_maxes\[0\]"):
        replace(ROBUSTNESS, u_maxes=(0.0,))
    with pytest.raises(CbfkitError, match="chase_speed"):
        replace(ROBUSTNESS, chase_speed=float("nan"))
