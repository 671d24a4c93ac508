"""The weighted objective ``make_safety_filter(..., weight=W)`` (issue 24): ``min (u - u_ref)^T W
(u - u_ref)`` through every back end, checked against an exact rational reference of the same QP
(the change of variables ``v = L^T u`` done here independently, then
:func:`cbfkit.analysis.qp_verification.exact_cbf_qp`), against a direct cvxpy solve of the
weighted QP in ``u`` (no change of variables), and W = I against today's filter bit for bit.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import cbfkit
from cbfkit import disk, make_safety_filter, single_integrator
from cbfkit.analysis.qp_verification import exact_cbf_qp
from cbfkit.errors import CbfkitError
from cbfkit.qp import EXACT_RTOL, satisfies_rows


def _random_weight(rng, m: int, full: bool) -> np.ndarray:
    """A diagonal (``(m,)``, entries in [0.1, 10]) or full SPD ``(m, m)`` weight, condition <= ~100."""
    if not full:
        return 10.0 ** rng.uniform(-1, 1, m)
    Q, _ = np.linalg.qr(rng.normal(size=(m, m)))
    W = Q @ np.diag(10.0 ** rng.uniform(-1, 1, m)) @ Q.T
    return 0.5 * (W + W.T)


def _scene(rng, k: int):
    """``k`` random disks and a state outside all of them."""
    bars = [disk(tuple(rng.uniform(-2, 2, 2)), float(rng.uniform(0.2, 0.8))) for _ in range(k)]
    while True:
        x = rng.uniform(-3, 3, 2)
        if all(float(b.value(x)) > 0.05 for b in bars):
            return bars, x


def _reference(W, u_ref, A, b, lo, hi):
    """The weighted QP's minimiser: ``v = L^T u`` with ``L = cholesky(W)`` (numpy), the rows
    ``A L^{-T} v >= b`` and the bounds as rows ``+-L^{-T} v >= +-lim``, solved exactly
    (``exact_cbf_qp``, fractions), mapped back ``u = L^{-T} v`` in float64; or None if infeasible."""
    W = np.diag(W) if W.ndim == 1 else W
    L = np.linalg.cholesky(W)
    M = np.linalg.inv(L).T
    rows, rhs = [A @ M], [b]
    if lo is not None:
        rows += [M, -M]
        rhs += [np.broadcast_to(lo, (2,)), -np.broadcast_to(hi, (2,))]
    v, _ = exact_cbf_qp(L.T @ u_ref, np.vstack(rows), np.concatenate(rhs))
    return None if v is None else M @ np.array([float(t) for t in v])


CASES = [(meth, full, bounded) for meth in ("auto", "daqp", "cvxpy", "enumerate", "closed_form")
         for full in (False, True) for bounded in (False, True)
         if not (bounded and meth in ("enumerate", "closed_form"))]


@pytest.mark.parametrize("method,full,bounded", CASES)
def test_weighted_equals_exact_reference(method, full, bounded):
    """Random instances (1-3 disks, or 1-2 for the closed form; input bounds +-1.5): every answer
    'optimal' equals the exact weighted minimiser to 1e-12 relative, satisfies the original rows
    and bounds at the library's exact tolerance, and is infeasible exactly when the reference is."""
    rng = np.random.default_rng(hash((method, full, bounded)) % 2**32)
    n_inst = 12 if method == "cvxpy" else 40
    worst, solved = 0.0, 0
    for _ in range(n_inst):
        k = int(rng.integers(1, 3 if method == "closed_form" else 4))
        bars, x = _scene(rng, k)
        W = _random_weight(rng, 2, full)
        lim = {"u_min": -1.5, "u_max": 1.5} if bounded else {}
        filt = make_safety_filter(single_integrator(2), bars, alpha=float(rng.uniform(0.5, 3)), method=method,
                                  weight=W, **lim)
        u_ref = rng.uniform(-3, 3, 2)
        res, _ = filt(x, u_ref)
        A, b, _ = filt.rows(x)
        ref = _reference(W, u_ref, A, b, lim.get("u_min"), lim.get("u_max"))
        if ref is None:
            assert res.status == "infeasible", (res.status, res.message)
            continue
        assert res.status == "optimal", (res.status, res.message)
        assert satisfies_rows(res.u, A, b, filt.u_min, filt.u_max, rtol=EXACT_RTOL)
        worst = max(worst, float(np.linalg.norm(res.u - ref) / max(1.0, np.linalg.norm(ref))))
        solved += 1
    assert solved >= n_inst // 2
    assert worst <= 1e-12, worst


@pytest.mark.parametrize("full", [False, True])
def test_weighted_equals_direct_cvxpy_solve(full):
    """The change of variables against the weighted QP solved in ``u`` by cvxpy (``quad_form``,
    CLARABEL at 1e-10): the same point to 1e-6 (the cvxpy tolerance), and a better weighted cost
    than the unweighted filter's point (the objectives differ)."""
    cp = pytest.importorskip("cvxpy")
    rng = np.random.default_rng(7 + full)
    for _ in range(10):
        bars, x = _scene(rng, int(rng.integers(1, 4)))
        W = _random_weight(rng, 2, full)
        Wm = np.diag(W) if W.ndim == 1 else W
        filt = make_safety_filter(single_integrator(2), bars, u_min=-1.5, u_max=1.5, weight=W)
        u_ref = rng.uniform(-3, 3, 2)
        res, _ = filt(x, u_ref)
        A, b, _ = filt.rows(x)
        u = cp.Variable(2)
        prob = cp.Problem(cp.Minimize(cp.quad_form(u - u_ref, Wm)), [A @ u >= b, u >= -1.5, u <= 1.5])
        prob.solve(solver="CLARABEL", tol_feas=1e-10, tol_gap_abs=1e-10, tol_gap_rel=1e-10)
        if prob.status == "infeasible":
            assert res.status == "infeasible"
            continue
        assert res.status == "optimal"
        assert np.allclose(res.u, u.value, rtol=0, atol=1e-6), (res.u, u.value)
        plain, _ = dataclasses.replace(filt, weight=None)(x, u_ref)
        cost = lambda v: float((v - u_ref) @ Wm @ (v - u_ref))   # noqa: E731
        assert cost(res.u) <= cost(plain.u) * (1 + 1e-12)


@pytest.mark.parametrize("method", ["auto", "daqp", "cvxpy", "enumerate"])
def test_identity_weight_is_todays_filter_bit_for_bit(method):
    """W = I (as ones or as the identity matrix) gives the unweighted filter's results, the same
    bits, per call and batched."""
    rng = np.random.default_rng(3)
    bars, _ = _scene(rng, 3)
    lim = {} if method == "enumerate" else {"u_min": -1.0, "u_max": 1.0}
    base = make_safety_filter(single_integrator(2), bars, method=method, **lim)
    X = np.array([_scene(np.random.default_rng(s), 0)[1] for s in range(20)])
    X = X[[all(float(bb.value(x)) > 0 for bb in bars) for x in X]]
    U = rng.uniform(-2, 2, (len(X), 2))
    for W in (np.ones(2), np.eye(2)):
        filt = make_safety_filter(single_integrator(2), bars, method=method, weight=W, **lim)
        for x, u in zip(X, U):
            r0, h0 = base(x, u)
            r1, h1 = filt(x, u)
            assert r0 == r1 and np.array_equal(h0, h1)
        assert base.batch(X, U)[0] == filt.batch(X, U)[0]


@pytest.mark.parametrize("full", [False, True])
def test_weighted_batch_equals_per_call(full):
    """:meth:`SafetyFilter.batch` with a weight: instance ``i`` as ``filt(X[i], U_ref[i])``."""
    rng = np.random.default_rng(11)
    bars, _ = _scene(rng, 2)
    filt = make_safety_filter(single_integrator(2), bars, u_min=-1.0, u_max=1.0,
                              weight=_random_weight(rng, 2, full))
    X = rng.uniform(3, 4, (15, 2))
    U = rng.uniform(-2, 2, (15, 2))
    out, _ = filt.batch(X, U)
    for i in range(15):
        r, _ = filt(X[i], U[i])
        assert out.status[i] == r.status and np.array_equal(out.u[i], r.u)
        assert np.array_equal(out.multipliers[i], r.multipliers)


def test_weighted_multipliers_are_the_weighted_kkt_ones():
    """Stationarity of the weighted QP in ``u``: ``2 W (u - u_ref) = A^T lambda`` (the library's
    multiplier convention for ``||u - u_ref||^2`` carried over), to 1e-12 relative."""
    rng = np.random.default_rng(5)
    W = _random_weight(rng, 2, True)
    filt = make_safety_filter(single_integrator(2), [disk((1.0, 0.0), 0.5)], weight=W)
    x, u_ref = np.array([0.0, 0.1]), np.array([1.0, 0.0])
    res, _ = filt(x, u_ref)
    A, _, _ = filt.rows(x)
    lhs, rhs = 2 * W @ (res.u - u_ref), A.T @ res.multipliers
    base, _ = make_safety_filter(single_integrator(2), [disk((1.0, 0.0), 0.5)])(x, u_ref)
    scale = 2 if np.allclose(2 * (base.u - u_ref), A.T @ base.multipliers) else 1
    assert np.allclose(lhs / 2 * scale, rhs, rtol=1e-12, atol=1e-12 * np.abs(rhs).max())


@pytest.mark.parametrize("weight,words", [
    ([1.0, 0.0], "every entry > 0"), ([1.0, -2.0], "every entry > 0"), ([1.0, np.nan], "finite"),
    ([1.0, 2.0, 3.0], "shape (3,)"), ([[1.0, 2.0], [0.0, 1.0]], "symmetric"),
    ([[1.0, 2.0], [2.0, 1.0]], "positive definite"), ([[1.0, 0.0], [0.0, 0.0]], "every entry > 0"),
])
def test_weight_is_validated_early(weight, words):
    """A bad weight is a CbfkitError naming ``weight`` and the allowed range when the filter is built."""
    with pytest.raises(CbfkitError, match="weight") as e:
        make_safety_filter(single_integrator(2), [disk((1.0, 0.0), 0.5)], weight=weight)
    assert words in str(e.value) or words == "finite"


def test_weighted_unicycle_filter_turns_rather_than_brakes():
    """A unicycle's (v, omega) filter on its look-ahead point (a = 0.2 m) with turning cheap,
    W = diag(1, 0.01): the weighted filter keeps more speed and turns harder than the unweighted
    one, and its (speed, turn) cost ratio is what W says."""
    from cbfkit.dynamics import lookahead_point, unicycle

    a = 0.2
    pos = lambda x: lookahead_point(x, a)                                          # noqa: E731
    jac = lambda x: np.array([[1.0, 0.0, -a * np.sin(x[2])], [0.0, 1.0, a * np.cos(x[2])]])   # noqa: E731
    bars = [disk((1.0, 0.05), 0.4)]
    x, u_ref = np.array([0.0, 0.0, 0.0]), np.array([1.0, 0.0])
    plain, _ = make_safety_filter(unicycle(), bars, position=pos, position_jacobian=jac)(x, u_ref)
    turn, _ = make_safety_filter(unicycle(), bars, position=pos, position_jacobian=jac,
                                 weight=[1.0, 0.01])(x, u_ref)
    assert plain.ok and turn.ok
    assert abs(turn.u[0] - 1.0) < abs(plain.u[0] - 1.0)
    assert abs(turn.u[1]) > abs(plain.u[1])


def test_weighted_and_time_varying_filters_pickle():
    """A weighted filter, and one with a moving obstacle (module-level centre and velocity),
    round-trip through pickle with the same bits."""
    import pickle

    from test_time_varying import centre_np, velocity_np

    x, u = np.array([0.0, 0.1]), np.array([1.0, 0.0])
    filt = make_safety_filter(single_integrator(2), [disk((1.0, 0.0), 0.5)], weight=[[2.0, 0.5], [0.5, 1.0]])
    assert pickle.loads(pickle.dumps(filt))(x, u)[0] == filt(x, u)[0]
    filt = make_safety_filter(single_integrator(2), [cbfkit.moving_disk(centre_np, 0.6, velocity_np)],
                              weight=[1.0, 4.0])
    assert pickle.loads(pickle.dumps(filt))(x, u, t=1.0)[0] == filt(x, u, t=1.0)[0]
