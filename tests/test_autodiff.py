"""Barriers by automatic differentiation (issue 24): ``FunctionBarrier(value=h)`` with ``h`` in
``jax.numpy``, its gradient, Hessian and (on a nonlinear system) Lie derivatives derived by JAX,
against the hand-written ones of a disk, an ellipse and a dynamic unicycle to 1e-12; the filter's
rows and answers against the hand-written filter's; compiled once; float64 without touching
JAX's global setting; a named error without JAX; the build-time agreement check."""
from __future__ import annotations

import pickle
import sys
import warnings

import numpy as np
import pytest

jax = pytest.importorskip("jax")
jnp = jax.numpy

import cbfkit  # noqa: E402
from cbfkit import FunctionBarrier, disk, double_integrator, ellipse, make_safety_filter, single_integrator  # noqa: E402
from cbfkit.autodiff import AutoDerivative, AutoLie2, jax_system  # noqa: E402
from cbfkit.errors import CbfkitError, CbfkitWarning  # noqa: E402

C, R = np.array([2.0, 0.3]), 0.5
E = np.array([[1.3, 0.4], [0.4, 0.7]])


def disk_h(p):
    """``|p - C|^2 - R^2`` in jax.numpy (module level: picklable)."""
    d = p[:2] - jnp.asarray(C)
    return d @ d - R ** 2


def ellipse_h(p):
    d = p - jnp.asarray(C)
    return d @ jnp.asarray(E) @ d - 0.25


def _rel(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.abs(a - b).max() / max(np.abs(b).max(), 1e-300))


def test_gradient_and_hessian_of_disk_and_ellipse_equal_the_hand_written_ones():
    """At 50 random points: AD value, gradient and Hessian of the disk and of an ellipse
    (``(p - c)^T E (p - c) - rho^2``, cbfkit.barriers.QuadraticBarrier) to 1e-12 relative."""
    rng = np.random.default_rng(0)
    hand_disk = disk(tuple(C), R)
    hand_ell = cbfkit.barriers.QuadraticBarrier(tuple(C), tuple(map(tuple, E.tolist())), 0.5)
    for h, hand in ((disk_h, hand_disk), (ellipse_h, hand_ell)):
        ad = FunctionBarrier(value=h, relative_degree=2, output="position")
        assert isinstance(ad.grad, AutoDerivative) and isinstance(ad.hess, AutoDerivative)
        worst = 0.0
        for p in rng.uniform(-3, 3, (50, 2)):
            assert abs(ad.value(p) - float(hand.value(p))) <= 1e-12 * max(1.0, abs(float(hand.value(p))))
            worst = max(worst, _rel(ad.grad(p), hand.grad(p)), _rel(ad.hess(p), hand.hess(p)))
        assert worst <= 1e-12, worst


# ------------------------------------------------------------ a nonlinear system, relative degree 2
def _f(x):
    return jnp.array([x[3] * jnp.cos(x[2]), x[3] * jnp.sin(x[2]), 0.0, 0.0])


def _g(x):
    return jnp.array([[0.0, 0.0], [0.0, 0.0], [0.0, 1.0], [1.0, 0.0]])


def _lie2_by_hand(x):
    """Dynamic unicycle ``(x, y, theta, v)``, ``u = (a, omega)``, disk ``h``: ``L_f h = 2 v d.e``,
    ``L_f^2 h = 2 v^2``, ``L_g L_f h = (2 d.e, 2 v d.e_perp)`` (``e = (cos, sin)``)."""
    d = x[:2] - C
    e, ep = np.array([np.cos(x[2]), np.sin(x[2])]), np.array([-np.sin(x[2]), np.cos(x[2])])
    return 2 * x[3] * d @ e, 2 * x[3] ** 2, np.array([2 * d @ e, 2 * x[3] * d @ ep])


def _numpy_unicycle():
    return cbfkit.ControlAffine("dyn_unicycle", 4, 2,
                                lambda x: np.array([x[3] * np.cos(x[2]), x[3] * np.sin(x[2]), 0.0, 0.0]),
                                lambda x: np.array([[0.0, 0.0], [0.0, 0.0], [0.0, 1.0], [1.0, 0.0]]))


def _hand_barrier():
    return FunctionBarrier(value=lambda x: float((x[:2] - C) @ (x[:2] - C) - R ** 2),
                           grad=lambda x: np.r_[2 * (x[:2] - C), 0.0, 0.0], relative_degree=2, lie2=_lie2_by_hand)


def test_lie_derivatives_of_a_nonlinear_system_by_autodiff():
    """The AD filter of ``h`` alone on the dynamic unicycle (f, g in jax.numpy): the Lie
    derivatives, the HOCBF rows and the filtered input equal the hand-written filter's to 1e-12
    at 40 random states."""
    sysj = jax_system("dyn_unicycle", 4, 2, _f, _g)
    ad = make_safety_filter(sysj, [FunctionBarrier(value=disk_h, relative_degree=2)], alpha=2.0, alpha1=1.5,
                            u_min=-2.0, u_max=2.0)
    hand = make_safety_filter(_numpy_unicycle(), [_hand_barrier()], alpha=2.0, alpha1=1.5, u_min=-2.0, u_max=2.0)
    lie = ad._kinds[0][2]
    assert isinstance(lie, AutoLie2)
    rng = np.random.default_rng(1)
    worst_lie = worst_rows = worst_u = 0.0
    for _ in range(40):
        x = np.r_[rng.uniform(-1, 1, 2), rng.uniform(-np.pi, np.pi), rng.uniform(0.1, 1.5)]
        a, b = lie(x), _lie2_by_hand(x)
        worst_lie = max(worst_lie, *(_rel(s, t) for s, t in zip(a, b)))
        (A1, b1, h1), (A2, b2, h2) = ad.rows(x), hand.rows(x)
        worst_rows = max(worst_rows, _rel(A1, A2), _rel(b1, b2), _rel(h1, h2))
        u_ref = rng.uniform(-1, 1, 2)
        r1, r2 = ad(x, u_ref)[0], hand(x, u_ref)[0]
        assert r1.status == r2.status == "optimal"
        worst_u = max(worst_u, float(np.abs(r1.u - r2.u).max() / max(1.0, np.abs(r2.u).max())))
    assert max(worst_lie, worst_rows, worst_u) <= 1e-12, (worst_lie, worst_rows, worst_u)


def test_hessian_path_on_a_linear_system():
    """Relative degree 2 on the double integrator (linear): the AD Hessian's rows equal those of
    ``disk(..., relative_degree=2)`` to 1e-12."""
    ad = make_safety_filter(double_integrator(), [FunctionBarrier(value=disk_h, relative_degree=2, output="position")])
    hand = make_safety_filter(double_integrator(), [disk(tuple(C), R, relative_degree=2)])
    for x in np.random.default_rng(2).uniform(-1, 1, (20, 4)):
        for s, t in zip(ad.rows(x), hand.rows(x)):
            assert _rel(s, t) <= 1e-12


def test_derivatives_are_compiled_once_and_float64_without_global_x64():
    """``h`` is traced once per derivative kind however often the filter is called; results are
    float64 (a float32 trace would differ by ~1e-8); JAX's global x64 flag is untouched."""
    traces = []

    def h(p):
        traces.append(1)                       # runs at trace time only
        return jnp.sum((p - 1.0 / 3.0) ** 2) - 0.01

    before = jax.config.read("jax_enable_x64")
    filt = make_safety_filter(single_integrator(2), [FunctionBarrier(value=h, output="position")])
    n0 = len(traces)
    for x in np.random.default_rng(3).uniform(1, 2, (30, 2)):
        res, hv = filt(x, np.ones(2))
        assert abs(hv[0] - (((x - 1 / 3) ** 2).sum() - 0.01)) <= 1e-15 * max(1.0, abs(hv[0]))
    assert len(traces) == n0
    assert jax.config.read("jax_enable_x64") == before
    assert jnp.ones(1).dtype == (jnp.float64 if before else jnp.float32)


def test_nontraceable_dynamics_is_a_named_error():
    with pytest.raises(CbfkitError, match=r"barriers\[0\].*jax.numpy.*JAX could not trace"):
        make_safety_filter(_numpy_unicycle(), [FunctionBarrier(value=disk_h, relative_degree=2)])


def test_without_jax_a_named_error_says_what_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "jax", None)          # import jax -> ImportError
    with pytest.raises(CbfkitError, match=r"pip install 'cbfkit-book\[ad\]'"):
        FunctionBarrier(value=disk_h)
    FunctionBarrier(value=disk_h, grad=lambda x: 2 * (x - C))   # hand-written: no JAX needed


def test_build_time_check_states_whether_hand_and_autodiff_agree():
    good = FunctionBarrier(value=disk_h, grad=lambda p: 2 * (p - C), output="position")
    filt = make_safety_filter(single_integrator(2), [good])
    assert len(filt.derivative_check) == 1 and "grad agrees with JAX" in filt.derivative_check[0]
    bad = FunctionBarrier(value=disk_h, grad=lambda p: 2 * (p - C) * (1 + 1e-6), output="position")
    with pytest.warns(CbfkitWarning, match="DISAGREES"):
        filt = make_safety_filter(single_integrator(2), [bad])
    assert "DISAGREES" in filt.derivative_check[0]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert make_safety_filter(single_integrator(2), [disk(tuple(C), R)]).derivative_check == ()


def test_autodiff_barrier_pickles_and_gives_the_same_bits():
    b = FunctionBarrier(value=disk_h, output="position")
    p = np.array([0.3, -0.2])
    g0 = b.grad(p)                                  # compiled
    b2 = pickle.loads(pickle.dumps(b))
    assert b2 == b and np.array_equal(b2.grad(p), g0)


def test_autodiff_filter_pickles_and_gives_the_same_bits():
    """A relative-degree-2 AD filter on a jax.numpy system (module-level functions) pickles (the
    compiled functions are dropped and rebuilt) and answers with the same bits."""
    filt = make_safety_filter(jax_system("dyn_unicycle", 4, 2, _f, _g), [FunctionBarrier(value=disk_h, relative_degree=2)])
    x, u = np.array([0.0, 0.0, 0.1, 1.0]), np.array([1.0, 0.0])
    r0, h0 = filt(x, u)
    r1, h1 = pickle.loads(pickle.dumps(filt))(x, u)
    assert r0 == r1 and np.array_equal(h0, h1)
