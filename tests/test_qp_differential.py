"""Differential testing of the CBF-QP core against an exact rational reference (issue 25).

Every method of :func:`cbfkit.qp.cbf_qp` (auto, closed_form, enumerate, daqp, cvxpy) and
:func:`cbfkit.qp.cbf_qp_batch` on random instances of
:data:`cbfkit.analysis.qp_verification.CBF_QP_FAMILIES` (scale, large nominal inputs, nearly
parallel and anti-parallel rows, wedge tips, duplicates, tight boxes, one input), each answer
judged by :func:`cbfkit.analysis.qp_verification.judge` against the exact minimiser in
``fractions.Fraction`` (every candidate of the finite candidate set, the feasible one of least
exact cost): 0 optimal-but-violating (a row or bound broken by more than 1e-9 of its own terms),
0 optimal-but-suboptimal (cost above ``J* (1 + 1e-9)``; for the exact paths also a distance
above 1e-9 relative), 0 infeasible-but-feasible (the rows loosened by 1e-9 of themselves admit a
point). A larger run: ``scripts/qp_differential.py``.

The reproducers of the reliability audit (``../shared/reviews/reliability-audit.md``, findings
2, 3, 4, audited commit 9b3cf7a) are tests here; each fails on 9b3cf7a (noted per test) and
passes now.
"""
from __future__ import annotations

import warnings

import numpy as np
import pytest

from cbfkit import cbf_qp, disk, filtered_controller, make_safety_filter, simulate, single_integrator
from cbfkit.analysis.qp_verification import (CBF_QP_FAMILIES, exact_cbf_qp, exact_violation, judge,
                                             run_cbf_qp_differential)
from cbfkit.errors import CbfkitError
from cbfkit.qp import daqp_solve

WRONG = ("optimal_violating", "optimal_suboptimal", "infeasible_but_feasible")


# ---------------------------------------------------------------- the harness
@pytest.mark.parametrize("family", CBF_QP_FAMILIES)
def test_differential_harness(family):
    """Every method and the batch path, 110 instances per family (cvxpy on every 6th): no
    wrong answer against the exact reference."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = run_cbf_qp_differential(110, seed=2025, cvxpy_every=6, families=(family,))
    wrong = {v: n for v, n in res["counts"].items() if v in WRONG}
    assert not wrong, (wrong, res["examples"][:3])
    assert res["counts"].get("ok", 0) >= 0.97 * res["answers"]      # "missed" (inaccurate) stays rare
    methods = {key.split("/")[1] for key in res["by"]}
    assert {"auto", "daqp", "cvxpy"} <= methods


def test_reference_is_exact_on_known_answers():
    """The reference itself: a box corner, a projection, a wedge tip, an infeasible slab."""
    u, J = exact_cbf_qp(np.array([3.0, 3.0]), np.zeros((0, 2)), np.zeros(0), -1.0, 1.0)
    assert [float(x) for x in u] == [1.0, 1.0] and J == 8
    u, _ = exact_cbf_qp(np.array([0.0, 0.0]), np.array([[1.0, 1.0]]), np.array([2.0]))
    assert [float(x) for x in u] == [1.0, 1.0]
    u, _ = exact_cbf_qp(np.array([0.0, -5.0]), np.array([[1.0, 1e-3], [-1.0, 1e-3]]), np.array([0.0, 0.0]))
    assert [float(x) for x in u] == [0.0, 0.0]                        # the tip of the wedge |u0| <= 1e-3 u1
    assert exact_cbf_qp(np.zeros(1), np.array([[1.0], [-1.0]]), np.array([1.0, -0.5]))[0] is None
    assert exact_violation(np.array([0.5]), np.array([[1.0]]), np.array([1.0])) == pytest.approx(1 / 3)


# ---------------------------------------------------------------- finding 2: u_ref in the scale
def test_large_nominal_input_does_not_loosen_the_rows():
    """Audit finding 2, minimal case: the QP ``u0 >= 1.001``, ``|u| <= 1`` is infeasible; with
    ``u_ref = (1e5, 1e5)`` every method said "optimal" at ``u0 = 1.0005`` (row and bound broken by
    5e-4) on 9b3cf7a. Now: "infeasible", certified."""
    for method in ("auto", "daqp", "cvxpy"):
        r = cbf_qp(np.array([1e5, 1e5]), np.array([[1.0, 0.0]]), np.array([1.001]), -1.0, 1.0, method=method)
        assert r.status == "infeasible" and r.u is None, (method, r)
    r = cbf_qp(np.array([1e5, 1e5]), np.array([[1.0, 0.0]]), np.array([0.999]), -1.0, 1.0, method="cvxpy")
    assert r.ok and exact_violation(r.u, np.array([[1.0, 0.0]]), np.array([0.999]), -1.0, 1.0) <= 1e-12
    np.testing.assert_allclose(r.u, [1.0, 1.0], rtol=1e-12)


def test_hugeref_worst_seed_of_the_audit():
    """Audit finding 2, family hugeref of qp_campaign.py: ``u_ref`` 1e6..1e12 with bounds gave
    "optimal" points breaking a bound by its full size (e.g. seed 700003) on 9b3cf7a."""
    rng = np.random.default_rng(700003)
    for _ in range(40):
        m, k = 2, int(rng.integers(1, 5))
        ur = rng.normal(size=m) * 10.0 ** rng.uniform(6, 12)
        A, b = rng.normal(size=(k, m)), rng.normal(size=k)
        c, w = rng.normal(size=m), np.abs(rng.normal(size=m)) + 0.1
        for method in ("auto", "daqp", "cvxpy"):
            r = cbf_qp(ur, A, b, c - w, c + w, method=method)
            assert judge(r.status, r.u, ur, A, b, c - w, c + w) == "ok", (method, ur, A, b, c - w, c + w, r)


def test_high_gain_nominal_law_stays_out_of_the_disk_with_cvxpy():
    """Audit finding 2, closed loop (closed_loop_hugeref.py): single integrator, three disks,
    ``|u_i| <= 1``, ``method="cvxpy"``, nominal ``u = 1e8 (goal - x)``. In the audit's run of
    9b3cf7a the robot entered the disk (min h = -0.125 m^2, |u| 23 % over its bound) while every
    step said "optimal". On this machine 9b3cf7a stays safe in this loop (CLARABEL's points there
    violate nothing by more than 4e-17), so this test does NOT fail on 9b3cf7a here: it is the
    closed-loop regression test; the step-level reproducers of finding 2 above and below do fail
    there. Every step is "optimal", each answer satisfies its rows and bounds to 1e-12 of their
    own terms, and the sampled run stays safe (h >= 0 at every sample)."""
    robot = single_integrator(2)
    goal = np.array([3.0, 0.0])
    filt = make_safety_filter(robot, [disk((1.0, 0.0), 0.5), disk((1.0, 3.0), 0.5), disk((1.0, -3.0), 0.5)], 1.0,
                              u_min=-1.0, u_max=1.0, method="cvxpy")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        run = simulate(robot, filtered_controller(filt, lambda t, x: 1e8 * (goal - x)), np.array([-0.2, 1e-3]),
                       1.2, 0.01, on_failure="stop")
    assert run.status == "completed" and all(s == "optimal" for s in run.step_status)
    for x in run.x[:-1:10]:
        r, _ = filt(x, 1e8 * (goal - x))
        A, b, _ = filt.rows(x)
        assert r.ok and exact_violation(r.u, A, b, -1.0, 1.0) <= 1e-12
    h = np.sum((run.x - [1.0, 0.0]) ** 2, axis=1) - 0.25
    assert h.min() >= 0.0 and np.abs(run.u).max() <= 1.0 + 1e-12
    assert run.x[-1, 0] > 0.4                                     # it did reach the obstacle's side


# ---------------------------------------------------------------- finding 3: daqp_solve views
def test_daqp_solve_copies_strided_reversed_and_fortran_views():
    """Audit finding 3 (daqp_probe.py, daqp_oob.py): DAQP read the raw buffer of views. On
    9b3cf7a a reversed ``f`` gave ``x = [0.5, -1.6e-322]`` (read past the array) and a strided
    ``f`` ``[0.5, 0.0]``, both "optimal"; a Fortran-order non-symmetric ``H`` was read transposed."""
    H, A = np.eye(2), np.array([[1.0, 0.0]])
    st, x, _, _ = daqp_solve(H, np.array([-2.0, -1.0])[::-1], A, np.array([0.5]), np.array([-1e30]))
    assert st == "optimal" and x.tolist() == [0.5, 2.0]
    f = np.zeros(4); f[::2] = (-1.0, -2.0)
    A3 = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    lo, up = np.array([-1e30, -1e30, -1e30]), np.array([0.5, 1e30, 1e30])
    ref = daqp_solve(H, np.array([-1.0, -2.0]), A3, up, lo, check=False)[1]
    assert daqp_solve(H, f[::2], A3, up, lo, check=False)[1].tolist() == ref.tolist() == [0.5, 2.0]
    Ab = np.zeros((3, 4)); Ab[:, ::2] = A3
    ub, lb = np.zeros(6), np.zeros(6); ub[::2], lb[::2] = up, lo
    assert daqp_solve(H, np.array([-1.0, -2.0]), Ab[:, ::2], ub[::2], lb[::2], check=False)[1].tolist() == ref.tolist()
    Hn = np.array([[1.0, 0.9], [0.0, 1.0]])
    assert (daqp_solve(np.asfortranarray(Hn), np.array([-1.0, -2.0]), A3, up, lo, check=False)[1].tolist()
            == daqp_solve(Hn, np.array([-1.0, -2.0]), A3, up, lo, check=False)[1].tolist())
    k = 1000                                                       # a long reversed bounds view
    st, x, _, _ = daqp_solve(H, np.array([-1.0, -2.0]), np.tile([[1.0, 1.0]], (k, 1)), np.full(k, 1e30)[::-1],
                             np.full(k, -1e30)[::-1])
    assert st == "optimal" and x.tolist() == [1.0, 2.0]
    with pytest.raises(CbfkitError, match="f"):
        daqp_solve(H, np.zeros((2, 1)), A, np.array([0.5]), np.array([-1e30]))


# ---------------------------------------------------------------- finding 4: anti-parallel rows
AUDIT_401175 = (np.array([83.74955168065586, 3.4119316669390654]),
                np.array([[92.56214478828781, 19.275372453700836], [-1225.2094303092529, -255.14067502392805]]),
                np.array([96.54780875194093, -1277.966127810762]))


def test_nearly_antiparallel_rows_of_audit_seed_401175():
    """Audit finding 4, seed 401175: a thin wedge of two nearly anti-parallel rows. On 9b3cf7a
    ``method="enumerate"`` said "infeasible" and auto / daqp / cvxpy returned ``(3.80, -13.24)``,
    47 away from the minimiser ``(-5.5725, 31.7684)``. Now every method returns the exact
    minimiser to 1e-12."""
    u_ref, A, b = AUDIT_401175
    us, _ = exact_cbf_qp(u_ref, A, b)
    us = np.array([float(x) for x in us])
    for method in ("auto", "closed_form", "enumerate", "daqp", "cvxpy"):
        r = cbf_qp(u_ref, A, b, method=method)
        assert r.ok, (method, r)
        np.testing.assert_allclose(r.u, us, rtol=1e-12, err_msg=method)
    np.testing.assert_allclose(us, [-5.5725, 31.7684], atol=1e-4)


def test_wedge_tip_is_a_candidate():
    """Audit finding 4: pairs with ``|det| <= 1e-12 |a_i||a_j|`` were skipped, so the tip of a
    wedge narrower than that was never a candidate (``method="enumerate"`` said "infeasible" on
    9b3cf7a). The wedge ``|u0| <= 1e-14 (u1 - 1)`` with ``u_ref`` below its tip."""
    A = np.array([[1.0, 1e-14], [-1.0, 1e-14]])
    b = np.array([1e-14, 1e-14])
    for method in ("auto", "closed_form", "enumerate", "daqp"):
        r = cbf_qp(np.array([0.0, -3.0]), A, b, method=method)
        assert r.ok and r.u.tolist() == [0.0, 1.0], (method, r)
    r = cbf_qp(np.array([0.0, -3.0]), A, b, -5.0, 5.0)                  # with bounds (DAQP path)
    assert r.ok and r.u.tolist() == [0.0, 1.0]


def test_infeasible_only_with_a_certificate_that_survives_loosening():
    """A slab infeasible by 1e-12 of its rows is not certified "infeasible" (loosened by 1e-9 it
    is feasible): the answer is the loosened problem's point, "optimal_inaccurate"; a slab
    infeasible by 1e-6 is certified. (On 9b3cf7a the first was "infeasible".)"""
    A = np.array([[1.0, 0.0], [-1.0, 0.0]])
    for method in ("closed_form", "enumerate", "auto", "daqp"):
        r = cbf_qp(np.zeros(2), A, np.array([1.0, -(1.0 - 1e-12)]), method=method)
        assert r.status != "infeasible" and (r.u is None or abs(r.u[0] - 1.0) <= 1.1e-9), (method, r)
        r = cbf_qp(np.zeros(2), A, np.array([1.0, -(1.0 - 1e-6)]), method=method)
        assert r.status == "infeasible" and "loosened" in r.message, (method, r)


def test_enumerate_nearly_antiparallel_pair_of_seed_2026():
    """scripts/qp_differential.py 20000 2026 found method="enumerate" returning the vertex of two
    nearly anti-parallel rows (both tight to 1e-14 of their terms: the thin-wedge band was 8 eps)
    where the minimiser is the projection on one of them, 300 away; the band is now the planar
    closed form's (1e-8), and such a point is decided exactly."""
    u = np.array([-1110.9801263942754, -350.5792956395508])
    A = np.array([[-148.65653389025246, -46.70336592899848], [0.005546125035586049, 0.0017424239637941672]])
    b = np.array([276.4052845770125, -0.01031221587537108])
    ref = exact_cbf_qp(u, A, b)
    for method in ("enumerate", "auto", "closed_form", "daqp"):
        r = cbf_qp(u, A, b, method=method)
        assert judge(r.status, r.u, u, A, b, exact_method=method in ("enumerate", "closed_form"),
                     ref=(ref, exact_cbf_qp(u, A, b, None, None, 1e-9))) == "ok", method
