"""Time-varying barriers h(t, x) (issue 24): ``moving_disk``, ``FunctionBarrier(time_varying=True)``,
``filt(x, u_ref, t=t)``, the batched path and ``filtered_controller`` / ``simulate`` passing t on."""
from __future__ import annotations

import numpy as np
import pytest

import cbfkit
from cbfkit import FunctionBarrier, cbf_qp, disk, make_safety_filter, moving_disk, simulate, single_integrator
from cbfkit.errors import CbfkitError

V = np.array([0.2, 0.6])                       # the pedestrian's velocity, m/s
C0 = np.array([0.5, -3.0])                     # its position at t = 0, m
RADIUS = 0.6                                   # pedestrian + robot radius, m


def centre_np(t):
    return C0 + V * t


def velocity_np(t):
    return V.copy()


def _hand_row(x, t, alpha):
    """The CBF row of ``h = |p - c(t)|^2 - r^2`` on ``p' = u``: ``2 d . u >= -(alpha h + dh/dt)``
    with ``d = p - c(t)``, ``dh/dt = -2 d . c'(t)``."""
    d = x - centre_np(t)
    h = d @ d - RADIUS ** 2
    return np.array([2 * d]), np.array([-(alpha * h - 2 * d @ V)]), h


def _ped_ad():
    jnp = pytest.importorskip("jax").numpy
    return moving_disk(lambda t: jnp.asarray(C0) + jnp.asarray(V) * t, RADIUS)


@pytest.mark.parametrize("how", ["velocity given", "velocity by AD", "FunctionBarrier h(t, x) by AD"])
def test_moving_disk_filter_equals_the_hand_built_row(how):
    """At 50 random (t, x): the filter's row, h and answer equal the hand-built row with dh/dt
    (and cbf_qp on it) to 1e-12 relative."""
    if how == "velocity given":
        bar = moving_disk(centre_np, RADIUS, velocity=velocity_np)
    elif how == "velocity by AD":
        bar = _ped_ad()
    else:
        jnp = pytest.importorskip("jax").numpy

        def h(t, p):
            d = p - (jnp.asarray(C0) + jnp.asarray(V) * t)
            return d @ d - RADIUS ** 2
        bar = FunctionBarrier(value=h, output="position", time_varying=True)
    filt = make_safety_filter(single_integrator(2), [bar], alpha=1.5)
    assert filt.time_varying
    rng = np.random.default_rng(0)
    worst = 0.0
    for _ in range(50):
        t, x, u_ref = float(rng.uniform(0, 10)), rng.uniform(-3, 3, 2), rng.uniform(-2, 2, 2)
        A, b, h = filt.rows(x, t)
        Ah, bh, hh = _hand_row(x, t, 1.5)
        res, hv = filt(x, u_ref, t=t)
        ref = cbf_qp(u_ref, Ah, bh)
        assert res.status == ref.status
        rel = lambda a, c: float(np.abs(np.asarray(a) - c).max() / max(1.0, np.abs(c).max()))   # noqa: E731
        worst = max(worst, rel(A, Ah), rel(b, bh), rel(h, [hh]), rel(hv, [hh]),
                    rel(res.u, ref.u) if ref.u is not None else 0.0)
    assert worst <= 1e-12, worst


def test_time_invariant_filters_ignore_t_bit_for_bit():
    """A filter without time-varying barriers: ``t`` is ignored, the same bits."""
    filt = make_safety_filter(single_integrator(2), [disk((1.0, 0.0), 0.5), disk((0.0, 2.0), 0.4)])
    assert not filt.time_varying
    for x in np.random.default_rng(1).uniform(-3, -1, (20, 2)):
        (r0, h0), (r1, h1) = filt(x, np.ones(2)), filt(x, np.ones(2), t=7.0)
        assert r0 == r1 and np.array_equal(h0, h1)


def test_batch_with_times_equals_per_call():
    filt = make_safety_filter(single_integrator(2), [moving_disk(centre_np, RADIUS, velocity_np), disk((3, 3), 0.5)],
                              u_min=-2.0, u_max=2.0)
    rng = np.random.default_rng(2)
    X, U, T = rng.uniform(-3, 0, (12, 2)), rng.uniform(-2, 2, (12, 2)), rng.uniform(0, 5, 12)
    out, h = filt.batch(X, U, t=T)
    for i in range(12):
        r, hi = filt(X[i], U[i], t=T[i])
        assert out.status[i] == r.status and np.array_equal(out.u[i], r.u) and np.array_equal(h[i], hi)
    out1, _ = filt.batch(X, U, t=2.0)
    assert np.array_equal(out1.u[0], filt(X[0], U[0], t=2.0)[0].u)


@pytest.mark.parametrize("call,match", [
    (lambda f: f(np.zeros(2), np.ones(2)), r"t \(the time, s\) is required: barriers\[0\] is time-varying"),
    (lambda f: f(np.zeros(2), np.ones(2), t=np.nan), r"t must be finite"),
    (lambda f: f.batch(np.zeros((3, 2)), np.ones((3, 2)), t=[1.0, 2.0]), r"t must be a float or have shape \(3,\)"),
])
def test_time_is_checked(call, match):
    filt = make_safety_filter(single_integrator(2), [moving_disk(centre_np, RADIUS, velocity_np)])
    with pytest.raises(CbfkitError, match=match):
        call(filt)


def test_bad_time_varying_declarations_are_named_errors():
    with pytest.raises(CbfkitError, match="center must be a callable"):
        moving_disk((0.0, 0.0), 0.5)
    with pytest.raises(CbfkitError, match="radius"):
        moving_disk(centre_np, -1.0, velocity_np)
    with pytest.raises(CbfkitError, match=r"sample_time needs time-invariant barriers .*barriers\[0\] is time-varying"):
        make_safety_filter(single_integrator(2), [moving_disk(centre_np, RADIUS, velocity_np)], sample_time=0.05)
    wrong = FunctionBarrier(value=lambda t, p: 1.0, grad=lambda t, p: np.ones(2), time_varying=True,
                            dt=lambda t, p: np.zeros(2), output="position")
    with pytest.raises(CbfkitError, match=r"barriers\[0\]\.dt must return dh/dt as a real number, shape \(\)"):
        make_safety_filter(single_integrator(2), [wrong])
    with pytest.raises(CbfkitError, match="relative_degree 1"):
        FunctionBarrier(value=lambda t, p: 1.0, grad=lambda t, p: np.ones(2), dt=lambda t, p: 0.0, time_varying=True,
                        relative_degree=2, hess=lambda t, p: np.eye(2))


def _crossing(filtered: bool):
    """A robot driven from (-3, 0) to (4, 0) at gain 1/s (speed capped at 1 m/s) across the path of
    a pedestrian walking at V from C0; 12 s at dt = 0.02 s."""
    goal = np.array([4.0, 0.0])

    def nominal(t, x):
        v = goal - x
        return v / max(1.0, float(np.linalg.norm(v)))
    ped = moving_disk(centre_np, RADIUS, velocity=velocity_np)
    filt = make_safety_filter(single_integrator(2), [ped], alpha=2.0)
    if filtered:
        ctrl = cbfkit.filtered_controller(filt, nominal)
    else:
        ctrl = lambda t, x: cbfkit.ControlStep(nominal(t, x), nominal(t, x), np.array([ped.value(t, x)]))  # noqa: E731
    return simulate(single_integrator(2), ctrl, np.array([-3.0, 0.0]), 12.0, 0.02), goal


def test_robot_crossing_a_pedestrians_path_stays_safe():
    """Filtered: h(t_k, x_k) >= 0 at every sample, every step optimal, the goal reached; the
    nominal law alone walks into the pedestrian (h < 0), so the filter is what keeps it safe."""
    res, goal = _crossing(True)
    assert res.completed and all(s == "optimal" for s in res.step_status)
    assert res.min_h >= 0
    assert float(np.linalg.norm(res.x[-1] - goal)) < 0.05
    free, _ = _crossing(False)
    assert free.min_h < 0
