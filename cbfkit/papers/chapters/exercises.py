"""The book's coding exercises (exercise N.4 of every chapter) and the checks that grade them.

``tests/test_exercises.py`` runs these checks on the reference solutions
(``tests/exercises/``) and requires full marks; ``python -m cbfkit grade`` (:mod:`cbfkit.grading`)
runs them on a student's file. Each check compares the student's function with the package
function that does the same job or with an independent computation (a closed form, a brute-force
search, a finite difference), and says, when it fails, for which input and what was expected.
"""
from __future__ import annotations

import numpy as np

from ...grading import Check, Exercise


def _close(got, want, what: str, rtol: float = 1e-9, atol: float = 1e-9) -> None:
    """Assert ``got`` is ``want`` to tolerance, with a message naming ``what``."""
    if got is None:
        raise AssertionError(f"{what}: returned None, expected {np.round(np.asarray(want, float), 6).tolist()}")
    try:
        g, w = np.asarray(got, dtype=float), np.asarray(want, dtype=float)
    except (TypeError, ValueError):
        raise AssertionError(f"{what}: returned {got!r}, not numbers") from None
    if g.shape != w.shape:
        raise AssertionError(f"{what}: returned shape {g.shape}, expected {w.shape}")
    if not np.allclose(g, w, rtol=rtol, atol=atol):
        raise AssertionError(f"{what}: expected {np.round(w, 6).tolist()}, got {np.round(g, 6).tolist()}")


def _fmt(v) -> str:
    return str(np.round(np.asarray(v, dtype=float), 4).tolist())


# ---- chapter 1: the two-row filter by active sets ----

def _ch01_instances(n=200, seed=0):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        A = rng.normal(size=(2, 2))
        u_ref = rng.normal(size=2)
        yield u_ref, A, A @ u_ref + rng.normal(size=2)     # each row violated with probability 1/2


def _ch01_one_active(m):
    from cbfkit.qp import cbf_qp
    for u_ref, A, b in _ch01_instances():
        ref = cbf_qp(u_ref, A, b)
        if np.sum(np.abs(A @ ref.u - b) < 1e-9 * (1 + np.abs(b))) <= 1:
            _close(m.two_row_filter(u_ref, A, b), ref.u, f"two_row_filter(u_ref={_fmt(u_ref)}, A={_fmt(A)}, b={_fmt(b)}) "
                   "(at most one row active)")


def _ch01_both_active(m):
    from cbfkit.qp import cbf_qp
    n = 0
    for u_ref, A, b in _ch01_instances():
        ref = cbf_qp(u_ref, A, b)
        if np.all(np.abs(A @ ref.u - b) < 1e-9 * (1 + np.abs(b))):
            n += 1
            _close(m.two_row_filter(u_ref, A, b), ref.u, f"two_row_filter(u_ref={_fmt(u_ref)}, A={_fmt(A)}, b={_fmt(b)}) "
                   "(both rows active: solve A u = b)")
    assert n > 10, "internal: too few two-active instances"


def _ch01_feasible(m):
    for u_ref, A, b in _ch01_instances(50, seed=7):
        u = m.two_row_filter(u_ref, A, b)
        assert u is not None, f"two_row_filter(u_ref={_fmt(u_ref)}, A={_fmt(A)}, b={_fmt(b)}) returned None for a feasible pair"
        viol = A @ np.asarray(u, float) - b
        assert np.all(viol >= -1e-9 * (1 + np.abs(b))), (
            f"two_row_filter returned u={_fmt(u)}, which violates A u >= b by {_fmt(np.minimum(viol, 0))}")


def _ch01_infeasible(m):
    A = np.array([[1.0, 0.0], [-1.0, 0.0]])                # u_1 >= 1 and u_1 <= -1
    got = m.two_row_filter(np.zeros(2), A, np.array([1.0, 1.0]))
    assert got is None, f"rows u_1 >= 1 and u_1 <= -1 cannot both hold: expected None, got {got!r}"


# ---- chapter 2: paper B's discrete double integrator by hand ----

def _ch02_matches_package(m):
    from cbfkit.dynamics import double_integrator_discrete
    for dt in (0.1, 0.05, 0.37):
        A_d, B_d = m.zoh_double_integrator(dt)
        A_p, B_p = double_integrator_discrete(dt)
        _close(A_d, A_p, f"zoh_double_integrator({dt})[0] (A_d)", atol=1e-12)
        _close(B_d, B_p, f"zoh_double_integrator({dt})[1] (B_d)", atol=1e-12)


def _ch02_matches_expm(m):
    from scipy.linalg import expm

    from cbfkit.dynamics import double_integrator_matrices
    A, B = double_integrator_matrices()
    for dt in (0.1, 0.37):
        M = expm(np.block([[A, B], [np.zeros((2, 6))]]) * dt)   # ZOH = exp of the augmented matrix
        A_d, B_d = m.zoh_double_integrator(dt)
        _close(B_d, M[:4, 4:], f"B_d at dt={dt} against expm of the augmented matrix", atol=1e-12)
        _close(A_d, M[:4, :4], f"A_d at dt={dt} against expm(A dt)", atol=1e-12)


def _ch02_shift(m):
    from cbfkit.dynamics import double_integrator_discrete
    rng = np.random.default_rng(1)
    for dt in (0.1, 0.37):
        A_d, B_d = double_integrator_discrete(dt)
        x, u = rng.normal(size=4), rng.normal(size=2)
        _close(m.shifted_step(x, u, (5.0, -3.0), dt), A_d @ x + B_d @ u,
               f"shifted_step(x={_fmt(x)}, u={_fmt(u)}, shift=(5, -3), dt={dt}) (a shift must not change the step)",
               atol=1e-12)


# ---- chapter 3: the HOCBF row ----

def _ch03_cases(n=50):
    rng = np.random.default_rng(2)
    for _ in range(n):
        x, c, u = rng.normal(size=4) * 3, rng.normal(size=2), rng.normal(size=2)
        yield x, c, u, rng.uniform(0.5, 2), rng.uniform(0.1, 3), rng.uniform(0.1, 3)


def _ch03_package(m):
    from cbfkit.hocbf import hocbf_row
    for x, c, _, r, a1, a2 in _ch03_cases():
        a, b = m.hocbf_row_static(x, c, r, a1, a2)
        a_p, b_p, _, _ = hocbf_row(x, c, np.zeros(2), r, a1, a2)
        what = f"hocbf_row_static(x={_fmt(x)}, c={_fmt(c)}, r={r:.3f}, a1={a1:.3f}, a2={a2:.3f})"
        _close(a, a_p, what + " row a", rtol=1e-12, atol=1e-12)
        _close(b, b_p, what + " right side b", rtol=1e-12, atol=1e-12)


def _ch03_finite_difference(m):
    for x, c, u, r, a1, a2 in _ch03_cases(20):
        a, b = m.hocbf_row_static(x, c, r, a1, a2)

        def psi1(z):
            d = z[:2] - c
            return 2 * d @ z[2:] + a1 * (d @ d - r**2)
        xdot = np.r_[x[2:], u]
        eps = 1e-6
        dpsi = (psi1(x + eps * xdot) - psi1(x - eps * xdot)) / (2 * eps)
        _close(np.asarray(a, float) @ u - b, dpsi + a2 * psi1(x),
               f"a . u - b at x={_fmt(x)}, u={_fmt(u)} against psi_1' + a2 psi_1 by finite differences",
               rtol=1e-6, atol=1e-6)


# ---- chapter 4: the braking curve of the disturbed cart ----

def _ch04_value(m):
    from cbfkit.reachability import double_integrator_value
    x = np.random.default_rng(3).uniform([-3, -2], [1, 2], size=(100, 2))
    _close(m.braking_value(x[:, 0], x[:, 1], 1.0, 1.0, 0.25), double_integrator_value(x, 1.0, 1.0, 0.25),
           "braking_value on 100 states (x_wall=1, u_max=1, d_max=0.25)", rtol=1e-12, atol=1e-12)


def _ch04_zero_level(m):
    for x2 in (0.3, 1.0, 1.7):
        x1 = 1.0 - x2**2 / (2 * 0.75)
        _close(m.braking_value(x1, x2, 1.0, 1.0, 0.25), 0.0,
               f"braking_value({x1:.4f}, {x2}, 1, 1, 0.25) on the braking curve", atol=1e-12)


def _ch04_stops_at_wall(m):
    for x2 in (0.3, 1.0, 1.7):
        x1 = 1.0 - x2**2 / (2 * 0.75)
        _close(m.stopping_point(x1, x2, 1.0, 0.25), 1.0,
               f"stopping_point({x1:.4f}, {x2}, 1, 0.25) from the braking curve (the wall is at 1)", atol=1e-9)
        beyond = m.stopping_point(x1, x2 + 0.05, 1.0, 0.25)
        assert beyond > 1.0 + 1e-3, (f"stopping_point({x1:.4f}, {x2 + 0.05}, 1, 0.25), faster than the curve "
                                     f"allows, should end beyond the wall at 1; got {beyond}")


# ---- chapter 5: the CLF-CBF QP by brute force ----

def _ch05_data():
    from cbfkit.analysis.qp_verification import random_instances
    from cbfkit.clf_cbf import clf_cbf_qp
    data = random_instances(300, 2, "generic", seed=4)
    return data, clf_cbf_qp(*data)


def _ch05_each(m, want_active: bool):
    data, sol = _ch05_data()
    cases = set()
    for i in range(300):
        args = [np.asarray(v)[i] for v in data]
        got = m.clf_cbf_by_enumeration(*args)
        if not sol.feasible[i]:
            assert got is None, f"instance {i} is infeasible: expected None, got {got!r}"
            continue
        assert got is not None, f"instance {i} is feasible (case {int(sol.case[i])}) but None was returned"
        u, delta, active = got
        case = int(sol.case[i])
        cases.add(case)
        if want_active:
            expected = {1: (), 2: (0,), 3: (1,), 4: (0, 1)}[case]
            assert tuple(active) == expected, (f"instance {i}: active rows {tuple(active)}, expected {expected} "
                                               "(0 the CLF row, 1 the CBF row)")
        else:
            _close(u, sol.u[i], f"instance {i} (case {case}): u", rtol=1e-7, atol=1e-8)
            _close(delta, sol.delta[i], f"instance {i} (case {case}): delta", rtol=1e-7, atol=1e-8)
    assert cases == {1, 2, 3, 4}, f"internal: cases exercised {sorted(cases)}"


# ---- chapter 6: the far tip's stability threshold ----

_CH06 = ((0.5, 2.0, None), (0.3, 1.0, dict(p=3.0, gamma=0.5, alpha=2.0)))


def _ch06_formula(m):
    from cbfkit.analysis import ClfCbfGains
    for a, d, g in _CH06:
        gains = ClfCbfGains(**(g or {}))
        ratio = m.critical_aspect_ratio(a, d, gains)
        _close(ratio, np.sqrt(1 + d / a), f"critical_aspect_ratio(a={a}, d={d}, {gains}) against sqrt(1 + d/a)",
               rtol=1e-4, atol=0)


def _ch06_sides(m):
    from cbfkit.analysis import ClfCbfGains, ellipse_far_tip_stable
    for a, d, g in _CH06:
        ratio = m.critical_aspect_ratio(a, d, ClfCbfGains(**(g or {})))
        assert not ellipse_far_tip_stable(a, 0.999 * ratio * a, d), (
            f"a={a}, d={d}: just below your ratio {ratio:.5f} the far tip is already stable")
        assert ellipse_far_tip_stable(a, 1.001 * ratio * a, d), (
            f"a={a}, d={d}: just above your ratio {ratio:.5f} the far tip is still not stable")


# ---- chapter 7: from point velocity to wheel commands ----

def _ch07_inverse(m):
    from cbfkit.dynamics import lookahead_jacobian, unicycle_input_from_point_velocity
    rng = np.random.default_rng(5)
    for _ in range(50):
        theta, a, u_p = rng.uniform(-np.pi, np.pi), rng.uniform(0.05, 1), rng.normal(size=2)
        vw = m.unicycle_inputs(theta, a, u_p)
        what = f"unicycle_inputs(theta={theta:.3f}, a={a:.3f}, u_p={_fmt(u_p)})"
        _close(lookahead_jacobian(theta, a) @ np.asarray(vw, float), u_p, what + ": T(theta) (v, omega) must be u_p",
               atol=1e-12)
        _close(vw, unicycle_input_from_point_velocity(np.array([0.0, 0.0, theta]), u_p, a), what, atol=1e-12)


def _ch07_speed(m):
    for v_min, v_max, w_max, a in ((-0.3, 1.0, 1.5, 0.1), (0.0, 0.5, 2.0, 0.3)):
        v = np.linspace(v_min, v_max, 131)[:, None]       # brute force over the input rectangle
        w = np.linspace(-w_max, w_max, 301)[None, :]
        _close(m.largest_point_speed(v_min, v_max, w_max, a), np.sqrt(v**2 + (a * w) ** 2).max(),
               f"largest_point_speed({v_min}, {v_max}, {w_max}, {a}) against a grid search", rtol=1e-12)


# ---- chapter 8: the redundancy radius ----

def _ch08_qp():
    from cbfkit.multi_agent import CentralizedCbfQp, obstacle_barriers
    from cbfkit.papers.amertet2025.scenes import FIELD8
    qp = CentralizedCbfQp(FIELD8.n, obstacle_barriers(FIELD8), FIELD8.robot, FIELD8.alpha,
                          FIELD8.alpha_pair, FIELD8.pair_distance)
    return qp, FIELD8


def _ch08_package(m):
    qp, f = _ch08_qp()
    _close(m.redundancy_radius(qp.u_max, f.alpha_pair, f.pair_distance), qp.r_need,
           f"redundancy_radius(u_max={qp.u_max}, alpha_pair={f.alpha_pair}, D={f.pair_distance}) "
           "against cbfkit.multi_agent's pruning radius", rtol=1e-12, atol=0)


def _ch08_root(m):
    qp, f = _ch08_qp()
    for alpha in (0.5, 1.0, 2.0):
        R = m.redundancy_radius(qp.u_max, alpha, f.pair_distance)
        s = np.linspace(0.0, 3 * R, 3001)
        worst = np.asarray(m.worst_row(s, qp.u_max, alpha, f.pair_distance), float)
        assert worst[s > R * (1 + 1e-9)].min() > 0, (
            f"alpha_pair={alpha}: worst_row is not positive beyond your radius R={R:.5f}")
        assert worst[s < R * (1 - 1e-3)].max() < 0, (
            f"alpha_pair={alpha}: worst_row is not negative just inside your radius R={R:.5f}")


# ---- chapter 9: rise and settling times from samples ----

def _ch09_times(m, which: int):
    dt = 1e-3
    for k in (0.5, 1.0, 2.0):
        t = np.arange(0, 12 / k, dt)
        y = 1 - np.exp(-k * t)
        got = m.rise_and_settling(t, y)
        want = (np.log(9) / k, np.log(50) / k)[which]    # ln(0.9/0.1)/k; 1 - e^{-kt} = 0.98
        name = ("rise time (10 % to 90 %)", "settling time (2 % band)")[which]
        _close(got[which], want, f"{name} of y = 1 - exp(-{k} t)", atol=2 * dt, rtol=0)


def _ch09_package_and_unsettled(m):
    from cbfkit.metrics import step_times
    dt, k = 1e-3, 1.0
    t = np.arange(0, 12 / k, dt)
    y = 1 - np.exp(-k * t)
    rise, settle = m.rise_and_settling(t, y)
    settle_p, rise_p = step_times(t, y)
    _close((rise, settle), (rise_p, settle_p), "(rise, settling) against cbfkit.metrics.step_times", atol=2 * dt, rtol=0)
    n = len(t) // 10
    got = m.rise_and_settling(t[:n], y[:n])[1]
    assert np.isnan(got), f"a response that never settles (first {t[n - 1]:.2f} s) must give settling NaN, got {got}"


# ---- chapter 10: the worst-case penetration, simulated ----

_CH10 = ((0.2, 1.0, 1.0), (0.5, 2.0, 0.8), (1.0, 0.5, 1.5))


def _ch10_bound(m):
    from cbfkit.papers.chapters.robustness import issf_penetration_bound
    for d_bar, a, r in _CH10:
        depth = m.radial_penetration(d_bar, a, r)
        bound = issf_penetration_bound(d_bar, a, r)
        assert 0 < depth <= bound + 1e-9, (f"radial_penetration({d_bar}, {a}, {r}) = {depth}: must be in "
                                           f"(0, {bound:.6f}], the ISSf bound")
        _close(depth, bound, f"radial_penetration({d_bar}, {a}, {r}): the worst case reaches the ISSf bound",
               rtol=1e-6, atol=0)


def _ch10_zero(m):
    _close(m.radial_penetration(0.0, 1.0, 1.0), 0.0, "radial_penetration without disturbance (d_bar = 0)", atol=1e-9)


# ---- chapter 11: the sampled recursion behind the robust margin ----

_CH11_CASES = ((0.8, 0.36, 0.7, 0.05), (0.5, 0.1, 3.0, 0.05), (1.2, 0.3, 1.0, 0.2))


def _ch11_floor(m):
    for rho, d_bar, alpha, dt in _CH11_CASES:
        delta = d_bar / alpha                                   # the robust margin's widening (m)
        worst = m.worst_distance(rho, d_bar, alpha, dt)
        assert rho - delta - 1e-12 <= worst < rho, (
            f"worst_distance({rho}, {d_bar}, {alpha}, {dt}) = {worst}: must lie in [rho - d_bar/alpha, rho) "
            f"= [{rho - delta:.6f}, {rho})")
        assert worst <= rho - 0.5 * delta, (
            f"worst_distance({rho}, {d_bar}, {alpha}, {dt}) = {worst}: the worst case should come within "
            f"a factor 2 of the floor, i.e. at most {rho - 0.5 * delta:.6f}")


def _ch11_zero(m):
    _close(m.worst_distance(0.8, 0.0, 1.0, 0.05), 0.8, "worst_distance without error (d_bar = 0)", atol=1e-12)


def _c(name, points, fn):
    return Check(name, points, fn)


EXERCISES: dict[str, Exercise] = {ex.key: ex for ex in (
    Exercise("ch01", "1.4", "Exercise 1.4 (the two-row filter by active sets)", ("two_row_filter",), (
        _c("one row active or none: matches cbfkit.qp.cbf_qp on random instances", 3, _ch01_one_active),
        _c("both rows active: matches cbfkit.qp.cbf_qp", 3, _ch01_both_active),
        _c("the returned input satisfies both rows", 2, _ch01_feasible),
        _c("infeasible rows give None", 2, _ch01_infeasible)), "ch01_two_rows"),
    Exercise("ch02", "2.4", "Exercise 2.4 (paper B's discrete double integrator by hand)",
             ("zoh_double_integrator", "shifted_step"), (
        _c("A_d, B_d equal cbfkit.dynamics.double_integrator_discrete", 4, _ch02_matches_package),
        _c("A_d, B_d equal the exponential of the augmented matrix", 3, _ch02_matches_expm),
        _c("a shifted step is the same step", 3, _ch02_shift)), "ch02_zoh"),
    Exercise("ch03", "3.4", "Exercise 3.4 (the HOCBF row)", ("hocbf_row_static",), (
        _c("row (a, b) equals cbfkit.hocbf.hocbf_row", 5, _ch03_package),
        _c("a . u - b equals psi_1' + a2 psi_1 by finite differences", 5, _ch03_finite_difference)), "ch03_hocbf"),
    Exercise("ch04", "4.4", "Exercise 4.4 (the braking curve of the disturbed cart)",
             ("braking_value", "stopping_point"), (
        _c("braking_value equals cbfkit.reachability.double_integrator_value", 4, _ch04_value),
        _c("braking_value is zero on the braking curve", 2, _ch04_zero_level),
        _c("stopping_point: from the curve the cart stops at the wall, faster it does not", 4, _ch04_stops_at_wall)),
        "ch04_braking"),
    Exercise("ch05", "5.4", "Exercise 5.4 (the CLF-CBF QP by brute force)", ("clf_cbf_by_enumeration",), (
        _c("(u, delta) equal the closed form on 300 random QPs, None when infeasible", 6,
           lambda m: _ch05_each(m, want_active=False)),
        _c("the active rows are the closed form's case", 4, lambda m: _ch05_each(m, want_active=True))),
        "ch05_enumerate"),
    Exercise("ch06", "6.4", "Exercise 6.4 (the far tip's stability threshold, numerically)",
             ("critical_aspect_ratio",), (
        _c("the critical b/a is sqrt(1 + d/a) for any gains", 6, _ch06_formula),
        _c("the far tip is a saddle just below it and stable just above", 4, _ch06_sides)), "ch06_far_tip"),
    Exercise("ch07", "7.4", "Exercise 7.4 (from point velocity to wheel commands)",
             ("unicycle_inputs", "largest_point_speed"), (
        _c("(v, omega) inverts the look-ahead map", 6, _ch07_inverse),
        _c("the largest point speed equals a grid search over the input box", 4, _ch07_speed)), "ch07_lookahead"),
    Exercise("ch08", "8.4", "Exercise 8.4 (the redundancy radius)", ("redundancy_radius", "worst_row"), (
        _c("the radius equals cbfkit.multi_agent's pruning radius", 5, _ch08_package),
        _c("the worst pair row changes sign at the radius", 5, _ch08_root)), "ch08_prune"),
    Exercise("ch09", "9.4", "Exercise 9.4 (rise and settling times from samples)", ("rise_and_settling",), (
        _c("rise time of a first-order response is ln(9)/k", 3, lambda m: _ch09_times(m, 0)),
        _c("settling time (2 % band) is ln(50)/k", 3, lambda m: _ch09_times(m, 1)),
        _c("agrees with cbfkit.metrics.step_times; NaN when the response never settles", 4,
           _ch09_package_and_unsettled)), "ch09_step"),
    Exercise("ch10", "10.4", "Exercise 10.4 (the worst-case penetration, simulated)", ("radial_penetration",), (
        _c("the simulated depth reaches the ISSf bound and never exceeds it", 8, _ch10_bound),
        _c("no disturbance, no penetration", 2, _ch10_zero)), "ch10_penetration"),
    Exercise("ch11", "11.4", "Exercise 11.4 (the worst sampled distance under a bounded error)",
             ("worst_distance",), (
        _c("the worst distance stays above rho - d_bar/alpha and comes within 2x of it", 8, _ch11_floor),
        _c("no error, no loss of distance", 2, _ch11_zero)), "ch11_margin"),
)}
