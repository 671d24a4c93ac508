"""The per-call float path, the batched closed form and the DAQP path of cbfkit.qp (issue 12).

The oracle of the closed form is the numpy implementation that cbfkit.qp used before the
float path (kept verbatim below); the DAQP path is checked against cvxpy at tight tolerances.
Every "optimal" result must satisfy every row to a tolerance relative to that row (issue 9).
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from cbfkit import qp
from cbfkit.barriers import disk, ellipse
from cbfkit.dynamics import ControlAffine, single_integrator, unicycle
from cbfkit.errors import CbfkitError
from cbfkit.analysis.qp_verification import judge
from cbfkit.qp import EXACT_RTOL, FilterResult, cbf_qp, cbf_qp_batch, satisfies_rows
from cbfkit.filters import make_safety_filter

TIGHT = dict(tol_gap_abs=1e-12, tol_gap_rel=1e-12, tol_feas=1e-12, tol_ktratio=1e-10)


# ---------------------------------------------------------------- oracle: the numpy closed form
def _old_candidates(u_ref, A, b):
    k = A.shape[0]
    viol = b - A @ u_ref
    for i in range(k):
        n2 = A[i] @ A[i]
        if viol[i] <= 0 or not (1e-300 < n2 < np.inf):
            continue
        lam = viol[i] / n2
        act = np.zeros(k, bool); act[i] = True
        mult = np.zeros(k); mult[i] = lam
        yield u_ref + lam * A[i], act, mult
    if k == 2:
        G = A @ A.T
        det = G[0, 0] * G[1, 1] - G[0, 1] ** 2
        if np.isfinite(det) and det > 1e-14 * G[0, 0] * G[1, 1]:
            lam = np.array([G[1, 1] * viol[0] - G[0, 1] * viol[1],
                            G[0, 0] * viol[1] - G[0, 1] * viol[0]]) / det
            if np.all(lam >= 0):
                yield u_ref + A.T @ lam, np.ones(2, bool), lam


def old_closed_form(u_ref, A, b) -> FilterResult:
    k = A.shape[0]
    nrm = qp._row_norms(A)
    zero = nrm == 0.0
    fail = FilterResult(None, "infeasible", np.zeros(k, bool), np.full(k, np.nan))
    if np.any(zero & (b > 0)):
        return fail
    if satisfies_rows(u_ref, A, b, u_ref=u_ref):
        return FilterResult(u_ref.copy(), "optimal", np.zeros(k, bool), np.zeros(k))
    for u, act, mult in _old_candidates(u_ref, A, b):
        if satisfies_rows(u, A, b, u_ref=u_ref):
            return FilterResult(u, "optimal", act, mult)
    sc = np.where(zero, 1.0, nrm)
    for u, act, mult in _old_candidates(u_ref, A / sc[:, None], b / sc):
        if satisfies_rows(u, A, b, u_ref=u_ref):
            return FilterResult(u, "optimal", act, mult / sc)
    return fail


def instances(n, k, m, seed, family):
    """Random ``(u_ref, A, b)`` with ``k <= 2`` rows: generic, near-parallel / parallel /
    opposite / zero rows, and rows (with their offsets) scaled over ten decades."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        u_ref = rng.normal(size=m) * 10.0 ** rng.uniform(-2, 2)
        A = rng.normal(size=(k, m))
        b = rng.normal(size=k) * 2.0
        if family == "degenerate" and k == 2:
            c = rng.integers(5)
            if c == 0:
                A[1] = A[0] * rng.uniform(0.5, 2) + rng.normal(size=m) * 10.0 ** rng.uniform(-15, -7)
            elif c == 1:
                A[1] = A[0] * rng.uniform(0.5, 2)
            elif c == 2:
                A[1] = -A[0] * rng.uniform(0.5, 2)
            elif c == 3:
                A[rng.integers(2)] = 0.0
            else:
                A[1] = A[0]; b[1] = b[0] * (1 + 1e-12 * rng.normal())
        elif family == "degenerate" and k == 1 and rng.random() < 0.3:
            A[0] = 0.0
        if family == "scales":
            s = 10.0 ** rng.uniform(-5, 5, size=k)
            A, b = A * s[:, None], b * s
        out.append((u_ref, A, b))
    return out


CASES = [(k, m, fam) for fam in ("generic", "degenerate", "scales") for k in (0, 1, 2) for m in (1, 2, 3)]


def _same(new: FilterResult, old: FilterResult, A):
    assert new.status == old.status
    if old.u is None:
        assert new.u is None
        return
    np.testing.assert_allclose(new.u, old.u, rtol=1e-12, atol=1e-12 * np.abs(old.u).max())
    np.testing.assert_array_equal(new.active, old.active)
    np.testing.assert_allclose(new.multipliers, old.multipliers, rtol=1e-12,
                               atol=1e-12 * np.abs(old.multipliers).max(initial=0.0))



def _exact_ok(r: FilterResult, u_ref, A, b, lo=None, hi=None) -> bool:
    """The answer is right against the exact rational reference (qp_verification.judge, the
    distance test of the exact paths included)."""
    return judge(r.status, r.u, u_ref, A, b, lo, hi, exact_method=True) == "ok"


@pytest.mark.parametrize("k,m,family", CASES)
def test_float_path_equals_the_numpy_closed_form(k, m, family):
    """The float closed form returns the oracle's answer, except (m <= 2) where the oracle's
    float candidates cannot decide (nearly parallel rows at a borderline point, an infeasible
    QP, a candidate that loses its row to cancellation, issue 25): there the answer is the exact
    minimiser or a certified infeasibility (checked against the exact rational reference)."""
    statuses = set()
    n_exact = 0
    data = instances(300, k, m, 1000 * k + 10 * m + len(family), family)
    for u_ref, A, b in data:
        new, old = cbf_qp(u_ref, A, b), old_closed_form(u_ref, A, b)
        if new.method != "closed_form":
            # m > 2: the closed form declined without a certificate (infeasible to it, or nearly
            # parallel rows at a borderline point): handed to DAQP
            assert m > 2 and not qp._certified_infeasible(A.tolist(), b.tolist())
            assert not new.ok or satisfies_rows(new.u, A, b, rtol=qp.DAQP_RTOL)
            if new.ok and old.ok:
                np.testing.assert_allclose(new.u, old.u, atol=1e-6 * (1 + np.abs(old.u).max()))
            continue
        assert new.method == "closed_form"
        try:
            _same(new, old, A)
        except AssertionError:
            if m <= 2:
                assert _exact_ok(new, u_ref, A, b), (u_ref, A, b, new, old)
            else:                                # nearly parallel rows: the other single-row candidate
                assert k == 2 and qp._near2(A.tolist()) and new.ok and old.ok
                np.testing.assert_allclose(new.u, old.u, rtol=1e-9, atol=1e-9 * np.abs(old.u).max())
            n_exact += 1
        if new.ok:
            assert satisfies_rows(new.u, A, b, rtol=EXACT_RTOL)
        statuses.add(new.status)
    assert "optimal" in statuses
    assert n_exact <= (len(data) // 3 if family == "degenerate" else len(data) // 20)


@pytest.mark.parametrize("k,m,family", [c for c in CASES if c[0] > 0])
def test_batch_equals_per_call(k, m, family):
    data = instances(200, k, m, 7 + 100 * k + m, family)
    U = np.array([d[0] for d in data]); A = np.array([d[1] for d in data]); B = np.array([d[2] for d in data])
    out = cbf_qp_batch(U, A, B)
    assert len(out) == len(data)
    for i, (u_ref, a, b) in enumerate(data):
        r, one = out.result(i), cbf_qp(u_ref, a, b)
        assert (r.status, r.method) == (one.status, one.method)
        if one.u is not None and r.status == "optimal":
            assert r.u.tolist() == one.u.tolist() and r.active.tolist() == one.active.tolist()
        if r.ok:
            assert satisfies_rows(r.u, a, b, rtol=EXACT_RTOL)
        elif r.status != "optimal_inaccurate":
            assert np.all(np.isnan(out.u[i]))


def test_batch_shared_rows_and_errors():
    A, b = np.array([[1.0, 0.0]]), np.array([1.0])
    out = cbf_qp_batch(np.array([[0.0, 0.0], [2.0, 0.0]]), A, b)
    np.testing.assert_allclose(out.u, [[1.0, 0.0], [2.0, 0.0]])
    assert out.ok.tolist() == [True, True] and out.active[:, 0].tolist() == [True, False]
    with pytest.raises(CbfkitError, match="u_ref"):
        cbf_qp_batch(np.array([[np.nan, 0.0]]), A, b)
    with pytest.raises(CbfkitError, match="A"):
        cbf_qp_batch(np.zeros((2, 2)), np.zeros((3, 1, 2)), np.zeros((2, 1)))
    with pytest.raises(CbfkitError, match="closed_form"):
        cbf_qp_batch(np.zeros((2, 2)), A, b, -1.0, 1.0, method="closed_form")


def test_fast_path_still_validates():
    with pytest.raises(CbfkitError, match="u_ref"):
        cbf_qp(np.array([np.nan, 0.0]), np.array([[1.0, 0.0]]), np.array([0.0]))
    with pytest.raises(CbfkitError, match="A"):
        cbf_qp(np.array([0.0, 0.0]), np.array([[np.inf, 0.0]]), np.array([0.0]))
    with pytest.raises(CbfkitError, match="b"):
        cbf_qp(np.array([0.0, 0.0]), np.array([[1.0, 0.0]]), np.array([np.nan]))
    with pytest.raises(CbfkitError, match="method"):
        cbf_qp(np.array([0.0, 0.0]), np.array([[1.0, 0.0]]), np.array([0.0]), method="nope")


# ---------------------------------------------------------------- DAQP: bounds and more rows
def general_instances(n, seed):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        m, k = int(rng.integers(1, 4)), int(rng.integers(0, 6))
        u_ref = rng.normal(size=m) * 2
        A = rng.normal(size=(k, m)) * 10.0 ** rng.uniform(-4, 4, size=(k, 1))
        b = (rng.normal(size=k) - 0.5) * np.abs(A).sum(axis=1)
        lo, hi = (-rng.uniform(0.5, 3, size=m), rng.uniform(0.5, 3, size=m)) if rng.random() < 0.7 else (None, None)
        if lo is None and k <= 2:
            k += 3
            A = np.vstack([A, rng.normal(size=(3, m))]); b = np.concatenate([b, rng.normal(size=3) - 1])
        yield u_ref, A, b, lo, hi


def test_daqp_path_agrees_with_cvxpy():
    """The DAQP path (m = 1, 3) and the planar closed form (m = 2) agree with cvxpy."""
    n_daqp = n_planar = statuses = 0
    seen = set()
    for u_ref, A, b, lo, hi in general_instances(150, 3):
        r = cbf_qp(u_ref, A, b, lo, hi)
        ref = cbf_qp(u_ref, A, b, lo, hi, method="cvxpy", solver_opts=TIGHT)
        assert r.status == ref.status, (u_ref, A, b, lo, hi)
        seen.add(r.status)
        if r.ok:
            n_daqp += r.method == "daqp"
            n_planar += r.method == "closed_form" and u_ref.size == 2 and not np.array_equal(r.u, u_ref)
            assert satisfies_rows(r.u, A, b, lo, hi, u_ref=u_ref, rtol=qp.DAQP_RTOL)
            np.testing.assert_allclose(r.u, ref.u, atol=1e-6 * (1 + np.abs(ref.u).max()))
            np.testing.assert_array_equal(r.multipliers >= 0, True)
    assert n_daqp > 40 and n_planar > 20 and seen == {"optimal", "infeasible"}


def test_daqp_solves_the_clarabel_cycling_instance():
    from tests.test_reliability import CLARABEL_A, CLARABEL_B, CLARABEL_UREF
    r = cbf_qp(CLARABEL_UREF, CLARABEL_A, CLARABEL_B, method="daqp")
    ref = cbf_qp(CLARABEL_UREF, CLARABEL_A, CLARABEL_B, solver="OSQP",
                 solver_opts=dict(eps_abs=1e-10, eps_rel=1e-10, max_iter=100000))
    assert r.ok and r.method == "daqp" and r.retries == 0
    np.testing.assert_allclose(r.u, ref.u, atol=1e-6)
    auto = cbf_qp(CLARABEL_UREF, CLARABEL_A, CLARABEL_B)      # m = 2: the planar closed form
    assert auto.ok and auto.method == "closed_form"
    np.testing.assert_allclose(auto.u, r.u, rtol=1e-12)


def test_wrong_daqp_point_is_rejected_and_retried(monkeypatch):
    import daqp
    real = daqp.solve

    def shifted(*a, **kw):                      # a back end returning a slightly infeasible point
        x, f, flag, info = real(*a, **kw)
        return x - 1e-6, f, flag, info
    monkeypatch.setattr(daqp, "solve", shifted)
    A, b = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]]), np.array([1.0, 1.0, 3.0])
    r = cbf_qp(np.zeros(2), A, b, method="daqp")   # rejected, then polished on its active rows (issue 25)
    assert r.ok and r.method == "daqp" and r.retries == 0
    np.testing.assert_allclose(r.u, [1.5, 1.5], rtol=1e-15)
    A3, b3 = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 1.0]]), np.array([1.0, 1.0, 3.0])
    r = cbf_qp(np.zeros(3), A3, b3)
    assert r.ok and r.method == "daqp"
    np.testing.assert_allclose(r.u, [1.0, 1.0, 1.0], rtol=1e-15)

    def far(*a, **kw):                          # a point the polish cannot start from
        x, f, flag, info = real(*a, **kw)
        return np.full_like(x, np.nan), f, flag, info
    monkeypatch.setattr(daqp, "solve", far)
    r = cbf_qp(np.zeros(3), A3, b3)             # m = 3: rejected, then cvxpy (polished)
    assert r.ok and r.method == "cvxpy" and r.retries >= 1
    assert satisfies_rows(r.u, A3, b3, rtol=qp.DAQP_RTOL)
    r = cbf_qp(np.zeros(2), A, b, method="daqp")   # m = 2: decided exactly
    assert r.ok and r.method == "enumerate" and r.u.tolist() == [1.5, 1.5]
    r = cbf_qp(np.zeros(2), A, b)               # m = 2, "auto": the planar closed form, no DAQP call
    assert r.ok and r.method == "closed_form" and r.u.tolist() == [1.5, 1.5]


def test_daqp_trouble_uses_the_cvxpy_retries(monkeypatch):
    import daqp
    monkeypatch.setattr(daqp, "solve", lambda *a, **kw: (np.full(2, np.nan), 0.0, -3, {"lam": np.zeros(5)}))
    r = cbf_qp([0.0, 0.0], [[1.0, 0.0]], [1.0], -2.0, 2.0, method="daqp")   # m <= 2: decided exactly
    assert r.ok and r.method == "enumerate" and r.retries == 1 and r.u.tolist() == [1.0, 0.0]
    r = cbf_qp([0.0, 0.0], [[1.0, 0.0]], [1.0], -2.0, 2.0)   # "auto": the planar closed form
    assert r.ok and r.method == "closed_form" and r.retries == 0 and r.u.tolist() == [1.0, 0.0]
    r = cbf_qp([0.0], [[1.0]], [3.0], u_min=-2, u_max=2)     # infeasible: certified exactly
    assert r.status == "infeasible" and r.u is None and r.method == "enumerate"
    monkeypatch.setattr(daqp, "solve", lambda *a, **kw: (np.full(3, np.nan), 0.0, -3, {"lam": np.zeros(7)}))
    r = cbf_qp([0.0, 0.0, 0.0], [[1.0, 0.0, 0.0]], [1.0], -2.0, 2.0)
    assert r.ok and r.method == "cvxpy" and r.retries == 1


def test_infeasible_bounded_is_reported():
    r = cbf_qp([0.0], [[1.0]], [3.0], u_min=-2, u_max=2)
    assert r.status == "infeasible" and r.u is None
    assert cbf_qp([0.0, 0.0], [[0.0, 0.0]], [1.0], -1.0, 1.0).status == "infeasible"


def test_solver_request_keeps_cvxpy():
    r = cbf_qp([0.0, 0.0], [[1.0, 0.0]], [1.0], -2.0, 2.0, solver="CLARABEL")
    assert r.ok and r.method == "cvxpy"
    r = cbf_qp([0.0, 0.0], [[1.0, 0.0]], [1.0], -2.0, 2.0, method="daqp")
    assert r.ok and r.method == "daqp"
    np.testing.assert_allclose(r.u, [1.0, 0.0], atol=1e-12)


# ---------------------------------------------------------------- SafetyFilter fast and batched
BARS = [disk((0.0, 0.0), 1.0), disk((2.5, 0.5), 0.8), ellipse((-2.0, 1.0), (1.2, 0.5), 0.4)]


def _generic(filt, x, u_ref):
    """The filter's generic path: its rows, then cbf_qp on arrays."""
    A, b, h = filt.rows(np.asarray(x, float))
    return cbf_qp(u_ref, A, b, filt.u_min, filt.u_max, method=filt.method), h


def _drifting_integrator() -> ControlAffine:
    """``p' = v + u``, ``v' = u``: linear, with a drift in the position rows (``F[:2] != 0``) and
    the input entering ``p'`` (relative degree 1 for a position barrier; the double integrator's
    position barriers have relative degree 2, a filter of relative degree 1 on them is refused)."""
    F = np.zeros((4, 4)); F[0, 2] = F[1, 3] = 1.0
    G = np.vstack([np.eye(2), np.eye(2)])
    return ControlAffine("drifting", 4, 2, lambda x: F @ x, lambda x: G.copy(), linear=(F, G))


@pytest.mark.parametrize("system,nb,dbar,bounds", [
    (single_integrator(2), 1, 0.0, False), (single_integrator(2), 2, 0.3, False),
    (single_integrator(2), 3, 0.0, False), (single_integrator(2), 2, 0.0, True),
    (unicycle(), 2, 0.0, False), (_drifting_integrator(), 2, 0.0, False), (_drifting_integrator(), 1, 0.2, True)])
def test_safety_filter_paths_agree(system, nb, dbar, bounds):
    lim = dict(u_min=-1.5, u_max=1.5) if bounds else {}
    filt = make_safety_filter(system, BARS[:nb], 1.3, disturbance_bound=dbar, **lim)
    assert filt._quad is not None
    rng = np.random.default_rng(nb)
    X = np.column_stack([rng.uniform(-4, 4, (200, 2)), rng.uniform(-3, 3, (200, system.n - 2))])
    U = rng.normal(size=(200, system.m)) * 2
    out, H = filt.batch(X, U)
    for i in range(len(X)):
        r, h = filt(X[i], U[i])
        g, hg = _generic(filt, X[i], U[i])
        np.testing.assert_allclose(h, hg, rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(H[i], hg, rtol=1e-13, atol=1e-13)
        for s in (r, out.result(i)):
            assert s.status == g.status
            if g.u is not None:
                np.testing.assert_allclose(s.u, g.u, rtol=1e-12, atol=1e-12 * (1 + np.abs(g.u).max()))


def test_safety_filter_fast_path_validates():
    filt = make_safety_filter(single_integrator(2), BARS[:1], 1.0)
    with pytest.raises(CbfkitError, match="x"):
        filt(np.array([np.nan, 0.0]), np.zeros(2))
    with pytest.raises(CbfkitError, match="u_ref"):
        filt(np.array([2.0, 0.0]), np.array([np.inf, 0.0]))
    with pytest.raises(CbfkitError, match="U_ref"):
        filt.batch(np.zeros((3, 2)) + 2, np.zeros((2, 2)))


def test_filter_is_validated_once_when_built():
    si = single_integrator(2)
    with pytest.raises(CbfkitError, match="u_min"):
        make_safety_filter(si, BARS[:1], 1.0, u_min=np.array([np.nan, 0.0]))
    with pytest.raises(CbfkitError, match="u_max"):
        make_safety_filter(si, BARS[:1], 1.0, u_max=np.inf)
    with pytest.raises(CbfkitError, match="u_min must be <= u_max"):
        make_safety_filter(si, BARS[:1], 1.0, u_min=1.0, u_max=-1.0)
    # a system that declares a wrong linear form is caught at build, not used silently
    wrong = ControlAffine("wrong", 2, 2, si.f, si.g, linear=(np.eye(2), np.eye(2)))
    with pytest.raises(CbfkitError, match="linear"):
        make_safety_filter(wrong, BARS[:1], 1.0)
    bad_shape = ControlAffine("bad", 2, 2, si.f, si.g, linear=(np.zeros((2, 2)), np.eye(3)))
    with pytest.raises(CbfkitError, match="linear"):
        make_safety_filter(bad_shape, BARS[:1], 1.0)
    # the linear plan skips f and g per call: the same answer as a system without it
    plain = ControlAffine("plain", 2, 2, si.f, si.g)
    assert hash(si) is not None and si == ControlAffine(si.name, 2, 2, si.f, si.g, batched=True)
    x, u = np.array([1.2, 0.4]), np.array([-2.0, 0.3])
    r1, h1 = make_safety_filter(si, BARS[:2], 1.0)(x, u)
    r2, h2 = make_safety_filter(plain, BARS[:2], 1.0)(x, u)
    assert r1.u.tolist() == r2.u.tolist() and r1.multipliers.tolist() == r2.multipliers.tolist()
    assert h1.tolist() == h2.tolist() and r1.method == r2.method == "closed_form"


def test_custom_position_and_alpha_take_the_generic_path():
    filt = make_safety_filter(single_integrator(2), BARS[:1], lambda h: 2.0 * h ** 3,
                              position=lambda x: x[:2] + 0.1, position_jacobian=lambda x: np.eye(2))
    assert filt._quad is None
    x, u = np.array([1.5, 0.2]), np.array([-1.0, 0.0])
    r, h = filt(x, u)
    g, hg = _generic(filt, x, u)
    np.testing.assert_array_equal(r.u, g.u)
    out, H = filt.batch(x[None], u[None])
    np.testing.assert_allclose(out.u[0], g.u, rtol=1e-14)


def test_float_row_check_matches_satisfies_rows():
    """The per-call paths' float check (qp._rows_ok) decides exactly as satisfies_rows, including
    points at the tolerance boundary, bounds, zero rows and non-finite candidates."""
    rng = np.random.default_rng(5)
    n_true = n_false = 0
    for _ in range(3000):
        m, k = int(rng.integers(1, 4)), int(rng.integers(0, 4))
        A = rng.normal(size=(k, m)) * 10.0 ** rng.uniform(-5, 5, size=(k, 1))
        if k and rng.random() < 0.1:
            A[0] = 0.0
        u_ref, u = rng.normal(size=m), rng.normal(size=m)
        b = A @ u + rng.choice([-1, 1, 0], size=k) * rng.choice([1e-15, 1e-13, 1e-9, 1.0]) * (1 + np.abs(A @ u))
        lo = u - np.abs(rng.normal(size=m)) * rng.choice([0, 1]) if rng.random() < 0.5 else None
        hi = u + rng.choice([-1e-14, 1e-3, 1.0]) if rng.random() < 0.5 else None
        if rng.random() < 0.02:
            u[0] = rng.choice([np.nan, np.inf])
        for rtol in (EXACT_RTOL, qp.DAQP_RTOL):
            ref = satisfies_rows(u, A, b, lo, hi, u_ref=u_ref, rtol=rtol)
            got = qp._rows_ok(u.tolist(), A.tolist(), b.tolist(), u_ref.tolist(), rtol,
                              None if lo is None else lo.tolist(), None if hi is None else hi.tolist())
            assert got == ref
            fused = qp._rows_ok_active(u.tolist(), A.tolist(), b.tolist(), u_ref.tolist(), rtol,
                                       None if lo is None else lo.tolist(), None if hi is None else hi.tolist())
            assert (fused is not None) == ref       # the DAQP path's one-pass check and active flags
            if ref:
                assert fused == qp._active_rows(u.tolist(), A.tolist(), b.tolist())
            n_true += ref; n_false += not ref
    assert n_true > 500 and n_false > 500


@pytest.mark.parametrize("k", [1, 2])
@pytest.mark.parametrize("family", ["generic", "degenerate", "scales"])
def test_unrolled_m2_closed_form_is_the_generic_float_path(k, family):
    """qp._closed_form_m2 (the per-call path for m = 2) returns the same bits as the generic float
    enumeration qp._closed_form_floats, or declines (None) only where the generic path needs its
    unit-row stage or finds no candidate; cbf_qp then reports a certified "infeasible" or hands the
    QP to DAQP (rows too ill-conditioned for the candidates' relative row test)."""
    n_declined = n_inactive = n_active = 0
    for u_ref, A, b in instances(1500, k, 2, 77 + k + len(family), family):
        ul, Al, bl = u_ref.tolist(), A.tolist(), b.tolist()
        ref = qp._closed_form_floats(ul, Al, bl)
        got = qp._closed_form_m2(ul[0], ul[1], Al, bl)
        if got is None:
            n_declined += 1
            r = cbf_qp(u_ref, A, b)
            if ref is None:                                # decided exactly (issue 25)
                assert r.method == "closed_form" and _exact_ok(r, u_ref, A, b)
            else:
                assert r.status == ("infeasible" if ref is None else "optimal")
            continue
        assert ref is not None
        assert got.u.tolist() == list(ref[0]) and got.multipliers.tolist() == list(ref[2])
        assert got.active.tolist() == qp._pack_closed(ref, k).active.tolist()
        assert got.method == "closed_form" and got.retries == 0 and got.ok
        rep = replace(got, status="optimal")   # the class defaults read as fields
        assert (rep.method, rep.retries) == ("closed_form", 0) and rep.u is got.u
        n_inactive += ref[1] == -1; n_active += ref[1] != -1
    assert n_inactive > 100 and n_active > 100
    if family == "degenerate" and k == 2:
        assert n_declined > 10


def test_unrolled_path_rejects_non_finite_input():
    u, A, b = np.array([0.5, 0.0]), np.array([[1.0, 0.0], [0.0, 1.0]]), np.array([1.0, -1.0])
    for arr, name in ((u, "u_ref"), (A, "A"), (b, "b")):
        for bad in (np.nan, np.inf, -np.inf):
            for i in range(arr.size):
                args = {"u_ref": u.copy(), "A": A.copy(), "b": b.copy()}
                args[name].flat[i] = bad
                with pytest.raises(CbfkitError, match=name):
                    cbf_qp(args["u_ref"], args["A"], args["b"])
                if name == "u_ref" or i < 2 - (name == "b"):        # an entry of the first row
                    with pytest.raises(CbfkitError, match=name):
                        cbf_qp(args["u_ref"], args["A"][:1], args["b"][:1])


@pytest.mark.parametrize("k", [1, 2])
@pytest.mark.parametrize("m", [1, 2, 3])
@pytest.mark.parametrize("family", ["generic", "degenerate", "scales"])
def test_batch_kernel_is_the_per_call_closed_form(k, m, family):
    """The one batched closed form (qp._closed_form_batch, component form, any m) gives the bits
    of the per-call float closed form (qp._closed_form_floats) on every instance it solves, and
    leaves to the per-call path only instances that path declines or decides with care (nearly
    parallel rows, a zero row, extreme scales)."""
    data = instances(600, k, m, 300 + 10 * m + k + len(family), family)
    U = np.array([d[0] for d in data]); A = np.array([d[1] for d in data]); B = np.array([d[2] for d in data])
    ok, Ub, act, mult = qp._closed_form_batch([U[:, j].copy() for j in range(m)],
                                              [([A[:, i, j].copy() for j in range(m)], B[:, i].copy()) for i in range(k)])
    for i in range(len(data)):
        ref = qp._closed_form_floats(U[i].tolist(), A[i].tolist(), B[i].tolist())
        if not ok[i]:
            assert np.isnan(Ub[i]).all()
            continue
        assert ref is not None
        assert Ub[i].tolist() == list(ref[0]) and mult[i].tolist() == list(ref[2])
        assert act[i].tolist() == qp._pack_closed(ref, k).active.tolist()
    # (two rows of one input are always parallel, and most degenerate pairs nearly so: there only
    # a clearly feasible u_ref is decided here)
    assert ok.sum() > (0.1 if (m == 1 and k == 2) or family == "degenerate" else 0.5) * len(data)
    assert family != "degenerate" or k == 1 or not ok.all()


# ---------------------------------------------------------------- multi_agent solver internals
def test_multi_agent_components_match_scipy():
    import scipy.sparse as sp
    from scipy.sparse.csgraph import connected_components

    from cbfkit.multi_agent import _components
    rng = np.random.default_rng(3)
    for N, E in ((1, 0), (5, 3), (50, 40), (200, 150), (300, 500), (100, 0)):
        e1, e2 = rng.integers(0, N, E), rng.integers(0, N, E)
        nl, lab = _components(N, e1, e2)
        _, ref = connected_components(sp.csr_matrix((np.ones(E), (e1, e2)), shape=(N, N)), directed=False)
        assert lab.shape == (N,) and lab.max(initial=0) < nl
        same, same_ref = lab[:, None] == lab[None, :], ref[:, None] == ref[None, :]
        np.testing.assert_array_equal(same, same_ref)


def test_multi_agent_acceptance_is_satisfies_rows():
    """CentralizedCbfQp._accept (matrix-vector products over all rows) decides as
    satisfies_rows on the violated rows, the test it replaced, at points near the boundary."""
    from cbfkit.dynamics import lookahead_point
    from cbfkit.multi_agent import CentralizedCbfQp, _nominal, obstacle_barriers
    from cbfkit.papers.amertet2025.scenes import benchmark_scene
    sc = benchmark_scene(30)
    qpm = CentralizedCbfQp(30, obstacle_barriers(sc), sc.robot, sc.alpha, sc.alpha_pair, sc.pair_distance)
    S = np.asarray(sc.starts, float).reshape(30, 3)
    up = _nominal(sc, lookahead_point(S, sc.robot.lookahead))
    st = qpm.solve(S, up, solver="auto")
    assert st.status == "optimal"
    vals, lo, hi, _ = qpm._kept_rows(S)
    rng = np.random.default_rng(0)
    seen = set()
    for scale in (0.0, 1e-13, 1e-11, 1e-9, 1e-7, 1e-3):
        for _ in range(20):
            x = st.u_p.ravel() + scale * rng.normal(size=60)
            A = qpm._A_acc
            A.data = np.concatenate([vals, -vals[qpm._inp_entries]])[qpm._perm_acc]
            b = np.concatenate([lo, -hi[qpm._n_cbf:]])
            neg = np.flatnonzero(A @ x < b)
            for tol in (1e-9, 1e-6):
                ref = satisfies_rows(x, A[neg], b[neg], u_ref=up.ravel(), rtol=tol, atol=qpm.u_max)
                assert qpm._accept(x, vals, lo, hi, up, tol) == ref
                seen.add(ref)
    assert seen == {True, False}


def test_planar_closed_form_is_the_general_path():
    """The per-call path for m = 2 with bounds or > 2 rows (qp._daqp_m2: the planar closed form)
    gives the bits of the general path (qp._general, "auto") or declines; for a feasible u_ref
    these are the bits DAQP itself returns, and the planar minimiser is DAQP's point to DAQP's
    tolerance (multipliers included)."""
    rng = np.random.default_rng(11)
    n_same = n_short = n_planar = 0
    for _ in range(400):
        k = int(rng.integers(0, 7))
        u_ref = rng.normal(size=2) * 2
        A = rng.normal(size=(k, 2)) * 10.0 ** rng.uniform(-4, 4, size=(k, 1))
        b = (rng.normal(size=k) - 0.5) * np.abs(A).sum(axis=1)
        c = rng.integers(4)
        lo = -rng.uniform(0.5, 3, size=2) if c in (0, 1) else None
        hi = rng.uniform(0.5, 3, size=2) if c in (0, 2) else None
        ul, Al, bl = u_ref.tolist(), A.tolist(), b.tolist()
        lol, hil = (None if v is None else v.tolist() for v in (lo, hi))
        assert qp._daqp_m2(ul[0], ul[1], Al, bl, lol, hil, False) is None      # "daqp": the general path
        got = qp._daqp_m2(ul[0], ul[1], Al, bl, lol, hil, True)
        ref = qp._general(ul, Al, bl, lol, hil, 2, "auto", None, None)
        if got is None:
            continue
        n_same += 1
        assert got.method == ref.method == "closed_form" and got.ok and got.retries == 0
        for f in ("u", "active", "multipliers"):
            assert getattr(got, f).tolist() == getattr(ref, f).tolist(), f
        assert satisfies_rows(got.u, A, b, lo, hi, u_ref=u_ref, rtol=qp.EXACT_RTOL)
        d = qp._general(ul, Al, bl, lol, hil, 2, "daqp", None, None)
        if qp._rows_ok(ul, Al, bl, ul, qp.EXACT_RTOL, lol, hil):
            n_short += 1                         # u_ref feasible: what DAQP returns, to round-off
            assert d.method == "daqp" and not d.multipliers.any()
            assert got.u.tolist() == d.u.tolist() and got.active.tolist() == d.active.tolist()
        elif d.method == "daqp":                 # the planar minimiser: DAQP's point, to its tolerance
            n_planar += 1
            np.testing.assert_allclose(got.u, d.u, rtol=1e-9, atol=1e-9 * np.abs(d.u).max())
            np.testing.assert_allclose(got.multipliers, d.multipliers, rtol=1e-6,
                                       atol=1e-6 * (1 + np.abs(d.multipliers).max(initial=0.0)))
    assert n_same > 300 and n_short > 50 and n_planar > 100


def test_feasible_u_ref_skips_daqp_with_its_bits():
    """With bounds or > 2 rows, a u_ref that satisfies everything is returned without DAQP
    (method "closed_form"), with the bits of the DAQP path, for every m; near the boundary too."""
    rng = np.random.default_rng(21)
    n_short = 0
    for _ in range(600):
        m, k = int(rng.integers(1, 4)), int(rng.integers(0, 6))
        u = rng.normal(size=m) * 10.0 ** rng.uniform(-3, 3)
        A = rng.normal(size=(k, m)) * 10.0 ** rng.uniform(-4, 4, size=(k, 1))
        b = A @ u - np.abs(rng.normal(size=k)) * 10.0 ** rng.uniform(-15, 0, size=k) * np.abs(A @ u)
        lo, hi = u - np.abs(rng.normal(size=m)), u + np.abs(rng.normal(size=m)) * rng.choice([0.0, 1.0])
        if k <= 2:
            lo = lo if rng.random() < 0.5 else None
            hi = hi if lo is None or rng.random() < 0.5 else None
            if lo is None and hi is None:
                hi = u + 1.0
        r = cbf_qp(u, A, b, lo, hi)
        d = cbf_qp(u, A, b, lo, hi, method="daqp")
        assert r.ok and d.ok and d.method == "daqp"
        assert r.u.tolist() == d.u.tolist() and r.active.tolist() == d.active.tolist()
        np.testing.assert_array_equal(r.multipliers, 0.0)
        np.testing.assert_allclose(d.multipliers, 0.0, atol=1e-12)
        n_short += r.method == "closed_form"
    assert n_short > 500


# ---------------------------------------------------------------- per-call speed paths (issue 12)
def _bits(r):
    return (r.status, r.method, r.retries, None if r.u is None else r.u.tobytes(), r.active.tobytes(),
            r.multipliers.tobytes(), r.u is None or r.u.dtype == np.float64)


@pytest.mark.parametrize("nb", [1, 2])
def test_fused_filter_path_has_the_bits_of_the_float_rows_and_closed_form(nb):
    """SafetyFilter's fused per-call path (rows and closed form in one pass, lazily built arrays)
    returns exactly what its float rows and the general float closed form return."""
    for system in (single_integrator(2), _drifting_integrator()):
        for dbar in (0.0, 0.3):
            filt = make_safety_filter(system, BARS[1:1 + nb] if nb == 1 else BARS[:nb], 1.3, disturbance_bound=dbar)
            assert filt._plan[6] is not None
            rng = np.random.default_rng(nb)
            X = np.column_stack([rng.uniform(-4, 4, (300, 2)), rng.uniform(-3, 3, (300, system.n - 2))])
            for x, u in zip(X, rng.normal(size=(300, 2)) * 3):
                r, h = filt(x, u)
                A, b, hl = filt._float_rows(x, x.tolist())
                ref = qp._pack_closed(qp._closed_form_floats(u.tolist(), A, b), nb)
                assert _bits(r) == _bits(ref) and h.tobytes() == np.array(hl).tobytes()
                r2 = cbf_qp(u, np.array(A), np.array(b))
                assert _bits(r2) == _bits(ref)


@pytest.mark.parametrize("nb", [1, 2])
def test_disk_filter_path_equals_the_general_fused_path(nb):
    """Disks on the single integrator take the fused path without the products by E's and G's
    exact zeros and ones: the same values (== on floats, so up to the sign of a zero) as the
    general fused path with those constants."""
    from cbfkit import filters

    for dbar in (0.0, 0.3):
        filt = make_safety_filter(single_integrator(2), BARS[:nb], 1.3, disturbance_bound=dbar)
        fn, c = filt._plan[6]
        assert fn is filters._fused_disks
        general = (None, 1.0, 0.0, 0.0, 1.0, 1.3, dbar, filt._quad)
        rng = np.random.default_rng(10 + nb)
        n_active = 0
        for x, u in zip(rng.uniform(-4, 4, (400, 2)), rng.normal(size=(400, 2)) * 3):
            r, h = filt(x, u)
            ref = filters._fused_m2(general, x.tolist(), u.tolist())
            if ref is None:
                assert fn(c, x.tolist(), u.tolist()) is None
                continue
            r2, h2 = ref
            assert (r.status, r.method, r.u.tolist(), r.active.tolist(), r.multipliers.tolist(), h.tolist()) == \
                (r2.status, r2.method, r2.u.tolist(), r2.active.tolist(), r2.multipliers.tolist(), h2.tolist())
            n_active += bool(r.active.any())
        assert n_active > 50


def test_lazily_built_results_behave_as_results():
    from dataclasses import asdict
    import pickle

    r = cbf_qp(np.array([1.0, 0.0]), np.array([[-1.0, 0.0]]), np.array([0.5]))
    assert "active" not in vars(r) and "multipliers" not in vars(r)   # built on first read
    assert r.active.tolist() == [True] and "active" in vars(r) and r.active is r.active
    assert r.u.tolist() == [-0.5, 0.0] and r.u is r.u
    s = pickle.loads(pickle.dumps(cbf_qp(np.array([1.0, 0.0]), np.array([[-1.0, 0.0]]), np.array([0.5]))))
    assert asdict(s)["multipliers"].tolist() == [1.5] and s.active.tolist() == [True]
    assert replace(s, retries=2).retries == 2 and replace(s, retries=2).u.tolist() == [-0.5, 0.0]
    with pytest.raises(AttributeError):
        r.u = np.zeros(2)
    plain = FilterResult(np.zeros(2), "optimal")
    assert plain.active.shape == (0,) and plain.u.tolist() == [0.0, 0.0]


@pytest.mark.parametrize("nb", [1, 2])
def test_fused_filter_path_keeps_the_named_errors(nb):
    filt = make_safety_filter(single_integrator(2), BARS[:nb], 1.0)
    for bad in ([np.nan, 0.0], [0.0, np.inf], [np.inf, -np.inf], [-np.inf, 1.0]):
        with pytest.raises(CbfkitError, match="u_ref"):
            filt(np.array([2.0, 0.3]), np.array(bad))
    for bad in ([np.nan, 0.0], [0.0, -np.inf]):
        with pytest.raises(CbfkitError, match="x"):
            filt(np.array(bad), np.zeros(2))
