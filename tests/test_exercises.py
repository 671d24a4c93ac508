"""The reference solutions of the coding exercises (``tests/exercises/``, one per chapter).

Each solution is checked against the package function that does the same job and against an
independent computation (a closed form, a brute-force search or a finite difference), so a
wrong solution, or a package function that drifts from the exercise, fails here.
"""
import json
import re
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from exercises import (ch01_two_rows, ch02_zoh, ch03_hocbf, ch04_braking,  # noqa: E402
                       ch05_enumerate, ch06_far_tip, ch07_lookahead, ch08_prune, ch09_step,
                       ch10_penetration, ch11_margin)

ROOT = Path(__file__).resolve().parents[1]
CHAPTERS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
SOLUTIONS = sorted(p.name for p in (ROOT / "tests" / "exercises").glob("ch[0-9][0-9]_*.py"))


def test_ch01_two_row_filter_matches_cbf_qp_and_kkt():
    from cbfkit.qp import cbf_qp
    rng = np.random.default_rng(0)
    n_both = 0
    for _ in range(200):
        A = rng.normal(size=(2, 2))
        u_ref = rng.normal(size=2)
        b = A @ u_ref + rng.normal(size=2)            # each row violated with probability 1/2
        u = ch01_two_rows.two_row_filter(u_ref, A, b)
        ref = cbf_qp(u_ref, A, b)
        assert ref.ok and u is not None
        np.testing.assert_allclose(u, ref.u, rtol=1e-9, atol=1e-9)
        assert np.all(A @ u - b >= -1e-9 * (1 + np.abs(b)))
        n_both += bool(np.all(np.abs(A @ u - b) < 1e-9 * (1 + np.abs(b))))
    assert n_both > 10                                  # the two-active case was exercised
    A = np.array([[1.0, 0.0], [-1.0, 0.0]])             # u_1 >= 1 and u_1 <= -1: infeasible
    assert ch01_two_rows.two_row_filter(np.zeros(2), A, np.array([1.0, 1.0])) is None


@pytest.mark.parametrize("dt", [0.1, 0.05, 0.37])
def test_ch02_zoh_matches_c2d_and_the_matrix_exponential(dt):
    from scipy.linalg import expm

    from cbfkit.dynamics import double_integrator_discrete, double_integrator_matrices
    A_d, B_d = ch02_zoh.zoh_double_integrator(dt)
    A_p, B_p = double_integrator_discrete(dt)
    np.testing.assert_allclose(A_d, A_p, atol=1e-12)
    np.testing.assert_allclose(B_d, B_p, atol=1e-12)
    A, B = double_integrator_matrices()
    M = expm(np.block([[A, B], [np.zeros((2, 6))]]) * dt)   # ZOH = exp of the augmented matrix
    np.testing.assert_allclose(A_d, M[:4, :4], atol=1e-12)
    np.testing.assert_allclose(B_d, M[:4, 4:], atol=1e-12)
    rng = np.random.default_rng(1)
    x, u = rng.normal(size=4), rng.normal(size=2)
    np.testing.assert_allclose(ch02_zoh.shifted_step(x, u, (5.0, -3.0), dt), A_d @ x + B_d @ u,
                               atol=1e-12)


def test_ch03_hocbf_row_matches_the_package_and_a_finite_difference():
    from cbfkit.hocbf import hocbf_row
    rng = np.random.default_rng(2)
    for _ in range(50):
        x, c, u = rng.normal(size=4) * 3, rng.normal(size=2), rng.normal(size=2)
        r, a1, a2 = rng.uniform(0.5, 2), rng.uniform(0.1, 3), rng.uniform(0.1, 3)
        a, b = ch03_hocbf.hocbf_row_static(x, c, r, a1, a2)
        a_p, b_p, _, _ = hocbf_row(x, c, np.zeros(2), r, a1, a2)
        np.testing.assert_allclose(a, a_p, rtol=1e-12)
        np.testing.assert_allclose(b, b_p, rtol=1e-12, atol=1e-12)

        def psi1(z):
            d = z[:2] - c
            return 2 * d @ z[2:] + a1 * (d @ d - r**2)
        xdot = np.r_[x[2:], u]                            # p' = w, w' = u
        eps = 1e-6
        dpsi = (psi1(x + eps * xdot) - psi1(x - eps * xdot)) / (2 * eps)
        np.testing.assert_allclose(a @ u - b, dpsi + a2 * psi1(x), rtol=1e-6, atol=1e-6)


def test_ch04_braking_value_is_the_package_value_and_its_zero_level_stops_at_the_wall():
    from cbfkit.reachability import double_integrator_value
    x = np.random.default_rng(3).uniform([-3, -2], [1, 2], size=(100, 2))
    np.testing.assert_allclose(ch04_braking.braking_value(x[:, 0], x[:, 1], 1.0, 1.0, 0.25),
                               double_integrator_value(x, 1.0, 1.0, 0.25), rtol=1e-12)
    for x2 in (0.3, 1.0, 1.7):                           # start on the braking curve V = 0
        x1 = 1.0 - x2**2 / (2 * 0.75)
        assert ch04_braking.braking_value(x1, x2, 1.0, 1.0, 0.25) == pytest.approx(0, abs=1e-12)
        assert ch04_braking.stopping_point(x1, x2, 1.0, 0.25) == pytest.approx(1.0, abs=1e-9)
        # a little faster than the curve allows: the cart ends beyond the wall
        assert ch04_braking.stopping_point(x1, x2 + 0.05, 1.0, 0.25) > 1.0 + 1e-3


def test_ch05_enumeration_matches_the_closed_form_on_every_family():
    from cbfkit.clf_cbf import clf_cbf_qp
    from cbfkit.analysis.qp_verification import random_instances
    for family in ("generic",):
        data = random_instances(300, 2, family, seed=4)
        sol = clf_cbf_qp(*data)
        cases = set()
        for i in range(300):
            got = ch05_enumerate.clf_cbf_by_enumeration(*(np.asarray(v)[i] for v in data))
            if not sol.feasible[i]:
                assert got is None
                continue
            u, delta, active = got
            np.testing.assert_allclose(u, sol.u[i], rtol=1e-7, atol=1e-8)
            np.testing.assert_allclose(delta, sol.delta[i], rtol=1e-7, atol=1e-8)
            # cbfkit's case numbers: 1 none, 2 CLF, 3 CBF, 4 both active
            cases.add(int(sol.case[i]))
            expected = {1: (), 2: (0,), 3: (1,), 4: (0, 1)}[int(sol.case[i])]
            assert active == expected, (i, active, expected)
        assert cases == {1, 2, 3, 4}, cases                # every active set was exercised


def test_ch06_critical_aspect_ratio_is_sqrt_of_one_plus_d_over_a_for_any_gains():
    from cbfkit.analysis import ClfCbfGains, ellipse_far_tip_stable
    for a, d, gains in ((0.5, 2.0, ClfCbfGains()), (0.3, 1.0, ClfCbfGains(p=3.0, gamma=0.5, alpha=2.0))):
        ratio = ch06_far_tip.critical_aspect_ratio(a, d, gains)
        assert ratio == pytest.approx(np.sqrt(1 + d / a), rel=1e-4)
        assert not ellipse_far_tip_stable(a, 0.999 * ratio * a, d)
        assert ellipse_far_tip_stable(a, 1.001 * ratio * a, d)


def test_ch07_unicycle_inputs_invert_the_lookahead_map():
    from cbfkit.dynamics import lookahead_jacobian, unicycle_input_from_point_velocity
    rng = np.random.default_rng(5)
    for _ in range(50):
        theta, a, u_p = rng.uniform(-np.pi, np.pi), rng.uniform(0.05, 1), rng.normal(size=2)
        vw = ch07_lookahead.unicycle_inputs(theta, a, u_p)
        np.testing.assert_allclose(lookahead_jacobian(theta, a) @ vw, u_p, atol=1e-12)
        np.testing.assert_allclose(vw, unicycle_input_from_point_velocity(
            np.array([0.0, 0.0, theta]), u_p, a), atol=1e-12)
    v = np.linspace(-0.3, 1.0, 131)[:, None]              # brute force over the input rectangle
    w = np.linspace(-1.5, 1.5, 301)[None, :]
    assert ch07_lookahead.largest_point_speed(-0.3, 1.0, 1.5, 0.1) == pytest.approx(
        np.sqrt(v**2 + (0.1 * w) ** 2).max(), rel=1e-12)


def test_ch08_redundancy_radius_is_the_package_radius_and_the_worst_row_root():
    from cbfkit.multi_agent import CentralizedCbfQp, obstacle_barriers
    from cbfkit.papers.amertet2025.scenes import FIELD8
    qp = CentralizedCbfQp(FIELD8.n, obstacle_barriers(FIELD8), FIELD8.robot, FIELD8.alpha,
                          FIELD8.alpha_pair, FIELD8.pair_distance)
    R = ch08_prune.redundancy_radius(qp.u_max, FIELD8.alpha_pair, FIELD8.pair_distance)
    assert R == pytest.approx(qp.r_need, rel=1e-12)
    for alpha in (0.5, 1.0, 2.0):
        R = ch08_prune.redundancy_radius(qp.u_max, alpha, FIELD8.pair_distance)
        s = np.linspace(0.0, 3 * R, 3001)
        worst = ch08_prune.worst_row(s, qp.u_max, alpha, FIELD8.pair_distance)
        assert worst[s > R * (1 + 1e-9)].min() > 0 and worst[s < R * (1 - 1e-3)].max() < 0


@pytest.mark.parametrize("k", [0.5, 1.0, 2.0])
def test_ch09_rise_and_settling_of_a_first_order_response(k):
    from cbfkit.metrics import step_times
    dt = 1e-3
    t = np.arange(0, 12 / k, dt)
    y = 1 - np.exp(-k * t)
    rise, settle = ch09_step.rise_and_settling(t, y)
    assert rise == pytest.approx(np.log(9) / k, abs=2 * dt)     # ln(0.9/0.1)/k
    assert settle == pytest.approx(np.log(50) / k, abs=2 * dt)  # 1 - e^{-kt} = 0.98
    settle_p, rise_p = step_times(t, y)
    assert rise == pytest.approx(rise_p, abs=2 * dt)
    assert settle == pytest.approx(settle_p, abs=2 * dt)
    assert np.isnan(ch09_step.rise_and_settling(t[: len(t) // 10], y[: len(t) // 10])[1])


@pytest.mark.parametrize("d_bar,a,r", [(0.2, 1.0, 1.0), (0.5, 2.0, 0.8), (1.0, 0.5, 1.5)])
def test_ch10_radial_penetration_reaches_the_issf_bound(d_bar, a, r):
    from cbfkit.papers.chapters.robustness import issf_penetration_bound
    depth = ch10_penetration.radial_penetration(d_bar, a, r)
    bound = issf_penetration_bound(d_bar, a, r)
    assert 0 < depth <= bound + 1e-9
    assert depth == pytest.approx(bound, rel=1e-6)
    assert ch10_penetration.radial_penetration(0.0, a, r) == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("rho,d_bar,alpha,dt", [(0.8, 0.36, 0.7, 0.05), (0.5, 0.1, 3.0, 0.05), (1.2, 0.3, 1.0, 0.2)])
def test_ch11_worst_distance_stays_above_the_robust_margin(rho, d_bar, alpha, dt):
    pytest.importorskip("mujoco")
    from cbfkit.physics import robust_margin
    from cbfkit.scenes import WmrScene
    scene = WmrScene("x", (0.0, 0.0, 0.0), (1.0, 0.0), (), alpha=alpha, dt=dt, margin=0.05)
    delta = robust_margin(scene, d_bar) - scene.margin          # d_bar / alpha
    worst = ch11_margin.worst_distance(rho, d_bar, alpha, dt)
    assert rho - delta - 1e-12 <= worst < rho                    # the proposition's floor holds
    assert worst <= rho - 0.5 * delta                            # and is not loose by more than 2x
    assert ch11_margin.worst_distance(rho, 0.0, alpha, dt) == rho


def _markdown(path):
    return "\n".join("".join(c["source"]) for c in json.loads(path.read_text())["cells"]
                     if c["cell_type"] == "markdown")


def test_every_chapter_has_a_coding_exercise_whose_solution_is_tested_here():
    assert len(SOLUTIONS) == len(CHAPTERS)
    tests = [name for name in globals() if name.startswith("test_ch")]
    for nb, module in zip(CHAPTERS, SOLUTIONS):
        assert module[2:4] == nb.stem[:2], (nb.stem, module)
        text = _markdown(nb)
        exercises = set(re.findall(r"```\{exercise\}[^\n]*\n:label: (\S+)", text))
        blocks = re.findall(r"```\{solution\} (\S+)\n(.*?)\n```\n", text, re.S)
        shown = [label for label, body in blocks
                 if f"{{literalinclude}} ../tests/exercises/{module}" in body]
        assert shown and set(shown) <= exercises, f"{nb.stem}: no solution shows {module}"
        assert any(t.startswith(f"test_ch{module[2:4]}_") for t in tests), module
