"""Tests of the closed-form CLF-CBF QP (paper A eqs. 34-50, corrected): cbfkit.clf_cbf."""
import warnings

import numpy as np
import pytest

from cbfkit import CbfkitError, InfeasibleError
from cbfkit.clf_cbf import QPData, clf_cbf_qp, region_case
from cbfkit.analysis.qp_verification import (FAMILIES, certificate, compare, enumerate_active_sets,
                                             evaluate_symbolic_case, kkt_residual, kkt_symbolic,
                                             random_instances, solve_reference)
from cbfkit import clf_cbf_qp as clf_cbf_qp_top_level

N_PER_GROUP = 560          # 6 families x 3 m x 560 = 10,080 instances against cvxpy
WELL_SCALED = ("generic", "parallel", "antiparallel", "near_parallel", "degenerate")


@pytest.fixture(scope="module")
def verified():
    """All 10,080 instances solved in closed form and with cvxpy/CLARABEL (tight tolerances)."""
    out = []
    for fam in FAMILIES:
        for m in (1, 2, 3):
            data = random_instances(N_PER_GROUP, m, fam)
            sol = clf_cbf_qp(*data)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                ref = solve_reference(data)
            out.append((fam, m, data, sol, compare(sol, data, ref)))
    return out


def test_cvxpy_agreement_on_10000_instances(verified):
    n = sum(len(s.case) for _, _, _, s, _ in verified)
    assert n >= 10_000
    for fam, m, data, sol, cmp in verified:
        conv = cmp["converged"]
        # every QP we call infeasible, CLARABEL calls infeasible too; CLARABEL's false
        # infeasibility claims (a certified optimum exists) occur only on badly scaled data
        assert cmp["infeasible_confirmed"].all(), (fam, m)
        if fam != "badly_scaled":
            assert not cmp["ref_false_infeasible"].any(), (fam, m)
        rel = np.nan_to_num(cmp["rel_err"])
        # every disagreement above 1e-8 is accounted for by magnitudes (ours is certified
        # optimal, test_certificate...): CLARABEL's point misses its own certificate at the
        # tolerance it was solved to (1e-12), or the distance is within what that tolerance allows
        bad = conv & (rel > 1e-8) & ~(cmp["ref_beyond_tol"] | cmp["ref_within_tol"])
        assert not bad.any(), (fam, m, np.flatnonzero(bad)[:5], rel[bad][:5])
        if fam in WELL_SCALED:
            # measured: 99.75 % overall, >= 99.3 % per group; the rest are CLARABEL's (above)
            ok = (rel <= 1e-8)[conv & (sol.case > 1)]
            assert ok.mean() >= 0.97, (fam, m, ok.mean())
            assert np.nanmedian(cmp["rel_err"]) <= 1e-11, (fam, m)
            # case 1: ours is u = 0, delta = 0 (cost 0, the global minimum); CLARABEL's point
            # is within 1e-8 of it (relative to the input scale) on >= 96.9 % per group (measured)
            c1 = cmp["case1_err"][conv & (sol.case == 1)]
            assert (c1 <= 1e-8).mean() >= 0.95, (fam, m)
        assert conv.sum() >= 0.6 * len(conv), (fam, m)


def test_certificate_and_kkt_residual_at_roundoff(verified):
    for fam, m, data, sol, _ in verified:
        feas = sol.case > 0
        res = kkt_residual(sol, data)
        cert = certificate(sol.u, sol.delta, sol.lambda1, sol.lambda2, data)
        assert res[feas].max() <= 1e-14, (fam, m, res.max())
        assert cert["infeasibility"][feas].max() <= 1e-14, (fam, m)
        assert cert["gap"][feas & (sol.case > 1)].max() <= 1e-13, (fam, m)
        assert (sol.lambda1 >= 0).all() and (sol.lambda2 >= 0).all()
        assert np.isfinite(sol.u).all() and np.isfinite(sol.delta).all()


def test_every_case_hit(verified):
    for m in (1, 2, 3):
        cases = np.concatenate([s.case for _, mm, _, s, _ in verified if mm == m])
        for c in (0, 1, 2, 3, 4):
            assert (cases == c).sum() >= 10, (m, c)


def test_region_inequalities_predict_the_case(verified):
    for fam, m, d, sol, _ in verified:
        rc = region_case(d.LfV + d.gamma_V, d.Lfh + d.alpha_h, d.LgV, d.Lgh, d.p)
        assert (rc == sol.case).all(), (fam, m)


def test_sympy_solution_matches_closed_form():
    sym = kkt_symbolic(2)
    u1, u2 = sym["u"]
    # stationarity (eq. 35-36 corrected): u + lambda1 LgV - lambda2 Lgh = 0, p delta - lambda1 = 0
    assert sym["stationarity"][0] == u1 + sym["lam1"] * sym["LgV"][0] - sym["lam2"] * sym["Lgh"][0]
    assert sym["stationarity"][2] == sym["p"] * sym["delta"] - sym["lam1"]
    data = random_instances(400, 2, "generic", seed=3)
    sol = clf_cbf_qp(*data)
    for case in (1, 2, 3, 4):
        for i in np.flatnonzero(sol.case == case)[:3]:
            ev = evaluate_symbolic_case(sym, case, data, i)
            np.testing.assert_allclose(sol.u[i], ev["u"], rtol=1e-12, atol=1e-14)
            for k in ("delta", "lambda1", "lambda2"):
                np.testing.assert_allclose(getattr(sol, k)[i], ev[k], rtol=1e-12, atol=1e-14)


def test_brute_force_active_set_enumeration_agrees():
    # Tie-aware: at a boundary between two cases both active sets are KKT points of the same
    # optimum, so the case may differ; the optimum itself is unique (strictly convex QP).
    # Compare objective values and the KKT certificate, then the points.
    for m in (1, 2, 3):
        data = random_instances(150, m, "generic", seed=5)
        sol = clf_cbf_qp(*data)
        z, case = enumerate_active_sets(data)
        feas = sol.case > 0
        assert np.array_equal(case > 0, feas), m          # the oracle finds every feasible QP
        zz = np.c_[sol.u, sol.delta]
        J = lambda w: 0.5 * (w[:, :m] ** 2).sum(1) + 0.5 * data.p * w[:, m] ** 2
        np.testing.assert_allclose(J(z)[feas], J(zz)[feas], rtol=1e-10, atol=1e-14)
        cert = certificate(sol.u, sol.delta, sol.lambda1, sol.lambda2, data)
        assert cert["gap"][feas & (sol.case > 1)].max(initial=0.0) <= 1e-13
        np.testing.assert_allclose(z[feas], zz[feas], rtol=1e-8, atol=1e-10)
        assert (case == sol.case).mean() > 0.97          # ties at boundaries may pick either


def test_paper_delta_is_negative_and_parallel_inputs_are_fine():
    # eq. 47: Delta = (LgV.Lgh)^2 - (1/p + |LgV|^2)|Lgh|^2 <= -|Lgh|^2/p < 0 (Cauchy-Schwarz)
    d = random_instances(2000, 3, "parallel", seed=1)
    bd = (d.LgV * d.Lgh).sum(1)
    Delta = bd**2 - (1 / d.p + (d.LgV**2).sum(1)) * (d.Lgh**2).sum(1)
    assert (Delta <= -(d.Lgh**2).sum(1) / d.p * (1 - 1e-9)).all()
    # exactly (anti)parallel rows with a huge p: no cancellation
    b = np.array([[1.0, 2.0, -0.5]])
    for s, case in ((1.0, (3, 4)), (-1.0, (2,))):
        sol = clf_cbf_qp(1.0, b, 0.5, -0.3, s * 3 * b, -0.2, 1e12)
        data = QPData(np.array([1.0]), b, np.array([0.5]), np.array([-0.3]), s * 3 * b,
                      np.array([-0.2]), np.array([1e12]))
        assert sol.case[0] in case
        if s > 0:   # the CBF row fixes L_gh u = -c, i.e. u = -c L_gh / |L_gh|^2 (eq. 43)
            np.testing.assert_allclose(sol.u[0], 0.5 * 3 * b[0] / (9 * (b**2).sum()), rtol=1e-14)
        else:       # antiparallel: the CLF input raises h, eq. 39
            np.testing.assert_allclose(sol.u[0], -1.5 * b[0] / (1e-12 + (b**2).sum()), rtol=1e-14)
        assert kkt_residual(sol, data).max() <= 1e-14


def test_infeasible_reported_never_nan():
    sol = clf_cbf_qp(1.0, [1.0, 0.0], 0.2, -1.0, [0.0, 0.0], 0.5, 10.0)   # Lgh = 0, c = -0.5
    assert sol.case == 0 and sol.status == "infeasible" and not sol.ok
    assert np.isfinite(sol.u).all() and np.isfinite(sol.delta)
    with pytest.raises(InfeasibleError, match="L_gh = 0"):
        clf_cbf_qp(1.0, [1.0, 0.0], 0.2, -1.0, [0.0, 0.0], 0.5, 10.0, on_infeasible="raise")
    # Lgh = 0 but c >= 0: the CBF row is void, cases 1/2
    assert clf_cbf_qp(1.0, [1.0, 0.0], 0.2, 1.0, [0.0, 0.0], 0.5, 10.0).case == 2
    assert clf_cbf_qp(-1.0, [1.0, 0.0], 0.2, 1.0, [0.0, 0.0], 0.5, 10.0).case == 1
    # below lgh_tol counts as zero
    assert clf_cbf_qp(1.0, [1.0], 0.2, -1.0, [1e-20], 0.5, 10.0, lgh_tol=1e-12).case == 0


@pytest.mark.parametrize("p", [0.0, -1.0, np.inf, np.nan, [1.0, 0.0]])
def test_p_must_be_positive(p):
    with pytest.raises(CbfkitError, match=r"p must be finite and in \(0, inf\)"):
        clf_cbf_qp([1.0, 1.0], [[1.0], [1.0]], [0.1, 0.1], [0.0, 0.0], [[1.0], [1.0]],
                   [0.1, 0.1], p)


def test_bad_shapes_rejected():
    with pytest.raises(CbfkitError, match="same number m"):
        clf_cbf_qp(1.0, [1.0, 0.0], 0.2, 0.0, [1.0], 0.5, 1.0)
    with pytest.raises(CbfkitError, match="broadcast"):
        clf_cbf_qp(np.ones(3), np.ones((4, 2)), 0.2, 0.0, np.ones((4, 2)), 0.5, 1.0)
    with pytest.raises(CbfkitError, match="finite"):
        clf_cbf_qp(np.nan, [1.0], 0.2, 0.0, [1.0], 0.5, 1.0)


def test_batch_equals_single_calls_and_broadcasts():
    d = random_instances(60, 2, "generic", seed=7)
    batch = clf_cbf_qp(*d)
    for i in range(60):
        one = clf_cbf_qp(d.LfV[i], d.LgV[i], d.gamma_V[i], d.Lfh[i], d.Lgh[i], d.alpha_h[i], d.p[i])
        # the scalar fast path uses the same formulas in another summation order
        assert one.u.shape == (2,) and one.delta.shape == () and int(one.case) == batch.case[i]
        assert np.linalg.norm(one.u - batch.u[i]) <= 1e-12 * np.linalg.norm(batch.u[i])
        for k in ("delta", "lambda1", "lambda2"):
            np.testing.assert_allclose(getattr(one, k), getattr(batch, k)[i], rtol=1e-12, atol=0)
    # leading dims (3, 20), scalar p broadcast
    sh = lambda x: x.reshape((3, 20) + x.shape[1:])
    b2 = clf_cbf_qp(sh(d.LfV), sh(d.LgV), sh(d.gamma_V), sh(d.Lfh), sh(d.Lgh), sh(d.alpha_h), 2.0)
    assert b2.u.shape == (3, 20, 2) and b2.case.shape == (3, 20)
    ref = clf_cbf_qp(d.LfV, d.LgV, d.gamma_V, d.Lfh, d.Lgh, d.alpha_h, 2.0)
    np.testing.assert_array_equal(b2.u.reshape(60, 2), ref.u)
    assert clf_cbf_qp_top_level is clf_cbf_qp


def test_symmetries():
    """Homogeneity in (a, c), invariance to scaling the CBF row, rotation covariance."""
    rng = np.random.default_rng(11)
    d = random_instances(500, 3, "generic", seed=11)
    s0 = clf_cbf_qp(*d)
    t = 10.0 ** rng.uniform(-3, 3, 500)
    s1 = clf_cbf_qp(t * d.LfV, d.LgV, t * d.gamma_V, t * d.Lfh, d.Lgh, t * d.alpha_h, d.p)
    np.testing.assert_allclose(s1.u, t[:, None] * s0.u, rtol=1e-12, atol=0)
    np.testing.assert_allclose(s1.lambda2, t * s0.lambda2, rtol=1e-12, atol=0)
    k = 10.0 ** rng.uniform(-3, 3, 500)
    s2 = clf_cbf_qp(d.LfV, d.LgV, d.gamma_V, k * d.Lfh, k[:, None] * d.Lgh, k * d.alpha_h, d.p)
    np.testing.assert_allclose(s2.u, s0.u, rtol=1e-11, atol=1e-15)
    np.testing.assert_allclose(s2.lambda2 * k, s0.lambda2, rtol=1e-11, atol=1e-15)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    s3 = clf_cbf_qp(d.LfV, d.LgV @ Q.T, d.gamma_V, d.Lfh, d.Lgh @ Q.T, d.alpha_h, d.p)
    np.testing.assert_allclose(s3.u, s0.u @ Q.T, rtol=1e-10, atol=1e-13)
    assert (s3.case == s0.case).all()


def test_solution_is_continuous_across_case_boundaries():
    # sweep c = L_fh + alpha(h) through the case 1 -> 3 and 2 -> 4 boundaries: the largest
    # step of u shrinks in proportion to the grid step (no jump at a case boundary)
    for a in (-1.0, 1.0):
        steps = []
        for n in (401, 4001):
            cs = np.linspace(-2, 2, n)
            sol = clf_cbf_qp(np.full_like(cs, a), np.array([[1.0, 0.5]]), 0.0, cs,
                             np.array([[0.3, -1.0]]), 0.0, 3.0)
            assert len(set(sol.case.tolist())) == 2
            steps.append(np.linalg.norm(np.diff(sol.u, axis=0), axis=1).max())
        assert steps[1] < 0.11 * steps[0]


def test_paper_case1_claim_and_eq50_division_are_wrong():
    # Case 1 (u = 0, delta = 0) holds with gamma(V) > 0 whenever L_fV <= -gamma(V) and c >= 0
    sol = clf_cbf_qp(-2.0, [1.0, 0.0], 1.5, 0.0, [0.0, 1.0], 0.3, 1.0)
    assert sol.case == 1 and np.all(sol.u == 0)
    # case 4 with a = L_fV + gamma(V) < 0: eq. 50's ratio (L_fh+alpha)/(L_fV+gamma) flips the
    # inequalities, so the printed region misses this point (paper: ||Lgh||^2 + 1/p too)
    a, c, b, dd, p = -1.0, -10.0, np.array([1.0]), np.array([1.0]), 1.0
    sol = clf_cbf_qp(a, b, 0.0, c, dd, 0.0, p)
    assert sol.case == 4 and sol.lambda1 > 0 and sol.lambda2 > 0
    r = c / a
    eq50 = (b @ dd * r <= dd @ dd) and (b @ dd >= r * (dd @ dd + 1 / p))
    assert not eq50


def test_printed_regions_of_the_paper():
    from cbfkit.papers.amertet2025.errata import paper_regions
    d = random_instances(3000, 2, "generic", seed=9)
    a, c = d.LfV + d.gamma_V, d.Lfh + d.alpha_h
    rc = region_case(a, c, d.LgV, d.Lgh, d.p)
    pr = paper_regions(a, c, d.LgV, d.Lgh, d.p)
    assert np.array_equal(pr["eq44"], rc == 3)                       # eq. 44 is right
    assert ((rc == 4) & ~pr["eq50"]).any() and ((rc == 2) & ~pr["eq32"]).any()
    # eq. 33 (correct norm) fails only through the division by a: exact where a > 0
    pos = a > 0
    assert np.array_equal(pr["eq33"][pos], (rc == 4)[pos])
    assert not np.array_equal(pr["eq33"][~pos], (rc == 4)[~pos])


def test_planar_example_equilibrium_and_validation():
    from cbfkit.papers.chapters.kkt import PlanarExample
    ex = PlanarExample(wind=(-1.0, 0.0), alpha=0.5)
    X, C = ex.paths(np.array([[-3.5, 1.0], [-3.5, -2.0]]), t_final=10.0, dt=0.02)
    assert X.shape == (501, 2, 2) and C.shape == (501, 2)
    # interior equilibrium of eq. 42: w = 2 p gamma |e|^2 e
    e_star = (1.0 / (2 * ex.p * ex.gamma)) ** (1 / 3)
    np.testing.assert_allclose(np.linalg.norm(X[-1] - np.array(ex.goal), axis=1), e_star, atol=2e-3)
    assert (((X ** 2).sum(-1) - 1.0) >= 0).all()                      # never inside the disk
    for kw in ({"radius": 0.0}, {"p": -1.0}, {"gamma": np.inf}):
        with pytest.raises(CbfkitError):
            PlanarExample(**kw)
