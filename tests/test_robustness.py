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


# ------------------------------------------------------------------ sampled-data filter (issue 20)
def _segment_min(x, u, dt, c, r):
    """Exact min over s in [0, dt] of ||x + s u - c||^2 - r^2."""
    from cbfkit.certify import segment_min_h
    return float(segment_min_h(np.array([x, x + dt * u]), c, r)[0])


def test_sample_time_none_is_the_continuous_filter_bit_for_bit():
    sysm, bars = single_integrator(2), [disk((0.0, 0.0), 1.0), disk((2.5, 0.3), 0.7)]
    f0 = make_safety_filter(sysm, bars, 3.0)
    f1 = make_safety_filter(sysm, bars, 3.0, sample_time=None)
    assert f1.sample_margin == 0.0 and f1.sampling_note == "" and f1._plan == f0._plan
    rng = np.random.default_rng(4)
    for _ in range(200):
        x, u = rng.uniform(-3, 4, 2), rng.normal(0, 3, 2)
        (r0, h0), (r1, h1) = f0(x, u), f1(x, u)
        assert r0.u.tobytes() == r1.u.tobytes() and h0.tobytes() == h1.tobytes()


def test_sampled_filter_clips_alpha_dt_to_one_and_says_so():
    from cbfkit.errors import CbfkitWarning
    sysm = single_integrator(2)
    with pytest.warns(CbfkitWarning, match=r"alpha\*dt = 2.5 > 1"):
        f = make_safety_filter(sysm, [disk((0.0, 0.0), 1.0)], 5.0, sample_time=0.5)
    assert f.alpha.gain == 2.0 and "1/dt" in f.sampling_note
    g = make_safety_filter(sysm, [disk((0.0, 0.0), 1.0)], 1.5, sample_time=0.5)   # a dt = 0.75: kept
    assert g.alpha.gain == 1.5 and g.sampling_note == ""
    with pytest.raises(CbfkitError, match="sample_time"):
        make_safety_filter(sysm, [disk((0.0, 0.0), 1.0)], 1.0, sample_time=-0.1)


@pytest.mark.parametrize("a_dt", [0.05, 0.9, 1.0, 1.6, 3.0, 5.0])
def test_sampled_filter_is_safe_between_samples(a_dt):
    """The theorem: h(x_k + s u) >= (1 - a s) h_k >= 0 on every period, for random states
    outside two disks and random references, at alpha*dt up to 5 (the unguarded filter at the same
    alpha cuts into a disk when alpha*dt > 1)."""
    import warnings
    dt, sysm = 0.1, single_integrator(2)
    disks = [((0.0, 0.0), 1.0), ((2.2, 0.4), 0.6)]
    bars = [disk(c, r) for c, r in disks]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        f = make_safety_filter(sysm, bars, a_dt / dt, sample_time=dt)
    plain = make_safety_filter(sysm, bars, a_dt / dt)
    rng = np.random.default_rng(1)
    worst, worst_plain = np.inf, np.inf
    for _ in range(400):
        x = rng.uniform(-2, 4, 2)
        if min(np.linalg.norm(x - c) - r for c, r in disks) < 1e-3:
            continue
        u_ref = rng.normal(0, 1, 2) * rng.choice([1.0, 30.0])
        u, up = f(x, u_ref)[0].u, plain(x, u_ref)[0].u
        worst = min(worst, *(_segment_min(x, u, dt, c, r) for c, r in disks))
        worst_plain = min(worst_plain, *(_segment_min(x, up, dt, c, r) for c, r in disks))
    assert worst >= -1e-12
    if a_dt > 1.5:
        assert worst_plain < -1e-3


@pytest.mark.parametrize("a_dt", [0.9, 1.2, 1.6, 3.0])
def test_radial_worst_case_is_the_sharpness_formula(a_dt):
    """Theory review section 4: with u_ref at the centre the continuous-time filter returns the
    radial u = -(a h_k / (2 D^2)) (x_k - c), and h_{k+1} = (1 - a dt) h_k + (a dt)^2 h_k^2 / (4 D^2),
    negative for 1 < a dt < 2D/(D - r) as h_k -> 0; the sampled-data filter's is >= 0."""
    dt, r, D = 0.1, 1.0, 1.05
    sysm, bar = single_integrator(2), disk((0.0, 0.0), r)
    x = np.array([D, 0.0])
    hk = D * D - r * r
    u = make_safety_filter(sysm, [bar], a_dt / dt)(x, np.array([-50.0, 0.0]))[0].u
    h1 = float(bar.value(x + dt * u))
    assert h1 == pytest.approx((1 - a_dt) * hk + a_dt ** 2 * hk ** 2 / (4 * D * D), rel=1e-12)
    assert (h1 < 0) == (a_dt > 2 * D / (D + r))
    us = make_safety_filter(sysm, [bar], min(a_dt, 1.0) / dt, sample_time=dt)(x, np.array([-50.0, 0.0]))[0].u
    assert float(bar.value(x + dt * us)) >= 0.0


def test_sampled_filter_needs_bounds_where_it_cannot_bound_the_change():
    from cbfkit.dynamics import ControlAffine, double_integrator, unicycle
    from cbfkit.filters import SampledDataBounds
    with pytest.raises(CbfkitError, match=r"sampled_bounds=SampledDataBounds\(speed, grad, curvature"):
        make_safety_filter(unicycle(), [disk((0.0, 0.0), 1.0)], 1.0, sample_time=0.1)
    with pytest.raises(CbfkitError, match="relative degree 1"):
        make_safety_filter(double_integrator(), [disk((0.0, 0.0), 1.0, relative_degree=2)], 1.0,
                           sample_time=0.1, sampled_bounds=SampledDataBounds(2.0, 6.0, 2.0))
    with pytest.raises(CbfkitError, match="disturbance"):
        make_safety_filter(single_integrator(2), [disk((0.0, 0.0), 1.0)], 1.0, disturbance_bound=0.1,
                           sample_time=0.1)
    # x' = -x + u: a drift, so the margin L_c V dt with L_c = K V + G L_f + a G
    leaky = ControlAffine("leaky", 2, 2, lambda x: -np.asarray(x, float), lambda x: np.eye(2),
                          linear=(-np.eye(2), np.eye(2)))
    with pytest.raises(CbfkitError, match="drift"):
        make_safety_filter(leaky, [disk((0.0, 0.0), 1.0)], 1.0, sample_time=0.1)
    sb = SampledDataBounds(speed=8.0, grad=12.0, curvature=2.0, f_lipschitz=1.0)
    f = make_safety_filter(leaky, [disk((0.0, 0.0), 1.0)], 2.0, sample_time=0.05, sampled_bounds=sb,
                           u_min=-np.full(2, 3.0), u_max=np.full(2, 3.0))
    nu = (2.0 * 8.0 + 12.0 * 1.0 + 2.0 * 12.0) * 8.0 * 0.05
    assert f.sample_margin == pytest.approx(nu)
    f0 = make_safety_filter(leaky, [disk((0.0, 0.0), 1.0)], 2.0, u_min=-np.full(2, 3.0), u_max=np.full(2, 3.0))
    x = np.array([1.5, 0.5])
    assert f.rows(x)[1][0] - f0.rows(x)[1][0] == pytest.approx(nu)
    with pytest.raises(CbfkitError, match="sampled_bounds.speed"):
        SampledDataBounds(speed=-1.0, grad=1.0, curvature=1.0)


def test_margin_filter_keeps_a_drifting_plant_safe_between_samples():
    """x' = -x + u (exact flow x(s) = e^-s x_k + (1 - e^-s) u), |u_i| <= 3, a disk of radius 1
    centred 2.5 m away: with the margin the fine-grid h stays >= 0 on every period."""
    from cbfkit.dynamics import ControlAffine
    from cbfkit.filters import SampledDataBounds
    leaky = ControlAffine("leaky", 2, 2, lambda x: -np.asarray(x, float), lambda x: np.eye(2),
                          linear=(-np.eye(2), np.eye(2)))
    c = np.array([2.5, 0.0])
    bar = disk(tuple(c), 1.0)
    # on |x| <= 4.5 (the scene): ||f + g u|| <= 4.5 + 3 sqrt 2 < 8.8, ||grad h|| <= 2 (4.5 + 2.5) = 14
    sb = SampledDataBounds(speed=8.8, grad=14.0, curvature=2.0, f_lipschitz=1.0)
    dt = 0.02
    f = make_safety_filter(leaky, [bar], 3.0, sample_time=dt, sampled_bounds=sb,
                           u_min=-np.full(2, 3.0), u_max=np.full(2, 3.0))
    x, s = np.array([0.0, 0.05]), np.linspace(0, dt, 21)[:, None]
    worst = np.inf
    for _ in range(300):
        res, _ = f(x, 3.0 * (np.array([4.5, 0.0]) - x) / max(1.0, np.linalg.norm(np.array([4.5, 0.0]) - x)))
        assert res.ok, res.message
        path = np.exp(-s) * x + (1 - np.exp(-s)) * res.u
        worst = min(worst, float(np.min(np.sum((path - c) ** 2, axis=1) - 1.0)))
        x = path[-1]
    assert worst >= 0.0


def test_sampled_filter_clips_a_nonlinear_alpha_to_h_over_dt():
    """alpha(h) = 40 h |h| exceeds h/dt for h > 1/(40 dt): there the row uses h/dt (one warning)."""
    import warnings
    from cbfkit.errors import CbfkitWarning
    dt, sysm, bar = 0.1, single_integrator(2), disk((0.0, 0.0), 1.0)
    f = make_safety_filter(sysm, [bar], lambda h: 40.0 * h * np.abs(h), sample_time=dt)
    assert "h/dt" in f.sampling_note
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        for D in (1.1, 1.3, 2.0):                   # h = 0.21 (alpha kept), 0.69 and 3 (clipped: h > 0.25)
            x = np.array([D, 0.0])
            u = f(x, np.array([-100.0, 0.0]))[0].u
            hk = D * D - 1.0
            assert 2 * D * -u[0] == pytest.approx(min(40.0 * hk * hk, hk / dt))   # the active row
            assert _segment_min(x, u, dt, (0.0, 0.0), 1.0) >= 0.0
    assert sum(issubclass(x.category, CbfkitWarning) for x in w) == 1
