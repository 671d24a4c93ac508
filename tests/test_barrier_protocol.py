"""The Barrier protocol and the filter over any barrier (issue 10): barriers on the full state,
user functions with their derivatives, relative degree 2 (HOCBF rows), and the named errors
of a barrier that does not fit its system."""
from __future__ import annotations

import numpy as np
import pytest

import cbfkit
from cbfkit.barriers import Barrier, FunctionBarrier, QuadraticBarrier, disk, ellipse
from cbfkit.dynamics import ControlAffine, double_integrator, single_integrator, unicycle
from cbfkit.errors import CbfkitError
from cbfkit.hocbf import hocbf_row
from cbfkit.qp import cbf_qp
from cbfkit.filters import make_safety_filter
from cbfkit.sim import filtered_controller, simulate

DISKS = [((1.0, 0.2), 0.6), ((-1.5, 1.0), 0.4)]


class Plain:
    """A barrier written before the protocol: only value and grad on the position."""

    def value(self, p):
        return float(np.asarray(p) @ np.asarray(p)) - 1.0

    def grad(self, p):
        return 2.0 * np.asarray(p, float)


def _disk_on_state(c, r, rd=2, *, lie2=False):
    """``||p - c||^2 - r^2`` as a FunctionBarrier on the double integrator's state, by its
    Hessian or (``lie2``) by its Lie derivatives."""
    c = np.asarray(c, float)

    def lie(x):
        d, v = x[:2] - c, x[2:]
        return 2.0 * d @ v, 2.0 * v @ v, 2.0 * d
    hess = np.zeros((4, 4)); hess[0, 0] = hess[1, 1] = 2.0
    return FunctionBarrier(value=lambda x: float((x[:2] - c) @ (x[:2] - c) - r * r),
                           grad=lambda x: np.r_[2.0 * (x[:2] - c), 0.0, 0.0], relative_degree=rd,
                           hess=None if lie2 else (lambda x: hess), lie2=lie if lie2 else None)


def test_the_protocol_is_satisfied():
    for bar in (disk((0, 0), 1.0), ellipse((0, 0), (2.0, 1.0), 0.3), _disk_on_state((0, 0), 1.0), Plain()):
        assert isinstance(bar, Barrier)
    assert not isinstance(object(), Barrier)
    assert disk((0, 0), 1.0).relative_degree == 1 and disk((0, 0), 1.0).output == "position"
    assert disk((0, 0), 1.0, relative_degree=2).inflate(0.2).relative_degree == 2
    assert ellipse((0, 0), (2.0, 1.0), relative_degree=2).relative_degree == 2
    assert cbfkit.Barrier is Barrier and cbfkit.FunctionBarrier is FunctionBarrier


@pytest.mark.parametrize("a1,a2", [(1.0, 1.0), (0.7, 2.5)])
def test_rd2_rows_equal_the_hocbf_rows(a1, a2):
    """Relative degree 2 on the double integrator: the filter's rows (disk on the position, the
    same disk on the state by its Hessian and by its Lie derivatives) are cbfkit.hocbf's rows."""
    di = double_integrator()
    filters = [make_safety_filter(di, [disk(c, r, relative_degree=2) for c, r in DISKS], a2, alpha1=a1),
               make_safety_filter(di, [_disk_on_state(c, r) for c, r in DISKS], a2, alpha1=a1),
               make_safety_filter(di, [_disk_on_state(c, r, lie2=True) for c, r in DISKS], a2, alpha1=a1)]
    rng = np.random.default_rng(3)
    for x in np.column_stack([rng.uniform(-4, 4, (100, 2)), rng.uniform(-2, 2, (100, 2))]):
        ref = [hocbf_row(x, np.asarray(c), np.zeros(2), r, a1, a2) for c, r in DISKS]
        A_ref, b_ref = np.array([q[0] for q in ref]), np.array([q[1] for q in ref])
        d, w = x[:2] - np.array([c for c, _ in DISKS]), x[2:]
        hd = 2.0 * d @ w
        scale = 2.0 * w @ w + (a1 + a2) * np.abs(hd) + a1 * a2 * np.abs([q[2] for q in ref])
        for filt in filters:
            A, b, h = filt.rows(x)
            np.testing.assert_allclose(A, A_ref, rtol=1e-12, atol=0)
            assert np.all(np.abs(b - b_ref) <= 1e-12 * scale)
            np.testing.assert_allclose(h, [q[2] for q in ref], rtol=1e-12)


def test_rd2_filter_keeps_the_double_integrator_safe():
    """Closed loop: a PD law to a goal behind a disk would cross it; the RD2 filter keeps h >= 0
    (with the rows active on the way, so the check can fail)."""
    di = double_integrator()
    c, r = (0.0, 0.0), 1.0
    goal = np.array([3.0, 0.0])
    nominal = lambda t, x: np.clip(-1.0 * (x[:2] - goal) - 1.5 * x[2:], -3.0, 3.0)   # noqa: E731
    bar = disk(c, r, relative_degree=2)
    x0 = np.array([-3.0, 0.05, 0.0, 0.0])
    free = simulate(di, lambda t, x: cbfkit.ControlStep(nominal(t, x), nominal(t, x), np.array([bar.value(x[:2])])),
                    x0, 12.0, 0.02)
    assert free.min_h < -0.5                               # the nominal law alone goes through the disk
    filt = make_safety_filter(di, [bar], alpha=2.0, alpha1=2.0)
    run = simulate(di, filtered_controller(filt, nominal), x0, 12.0, 0.02,
                   barrier_values=lambda x: np.array([bar.value(x[:2])]))
    assert run.completed and set(run.step_status) == {"optimal"}
    assert run.min_h >= 0.0
    assert np.abs(run.u - run.u_ref).max() > 0.1           # the filter acted
    assert np.linalg.norm(run.x[-1, :2] - goal) < 0.5       # and the robot went round the disk


def test_state_barrier_rows_and_mixed_outputs():
    """A relative-degree-1 barrier on the full state beside a disk on the position: the rows
    are L_f h + L_g h u >= -alpha h for each, computed by hand."""
    # p' = v + u, v' = u: both the position and the speed are relative degree 1
    F = np.zeros((4, 4)); F[0, 2] = F[1, 3] = 1.0
    G = np.vstack([np.eye(2), np.eye(2)])
    sysm = ControlAffine("drifting", 4, 2, lambda x: F @ x, lambda x: G, linear=(F, G))
    speed = FunctionBarrier(lambda x: 1.0 - x[2] ** 2 - x[3] ** 2, lambda x: np.array([0, 0, -2 * x[2], -2 * x[3]]))
    post = disk((2.0, 0.0), 0.5)
    filt = make_safety_filter(sysm, [post, speed], 1.5)
    x = np.array([0.5, 0.3, 0.4, -0.2])
    A, b, h = filt.rows(x)
    for j, (gx, hv) in enumerate([(np.r_[post.grad(x[:2]), 0, 0], post.value(x[:2])),
                                  (speed.grad(x), speed.value(x))]):
        np.testing.assert_allclose(A[j], gx @ G, rtol=1e-14)
        np.testing.assert_allclose(b[j], -(gx @ F @ x + 1.5 * hv), rtol=1e-14)
    np.testing.assert_allclose(h, [post.value(x[:2]), speed.value(x)], rtol=1e-15)
    res, _ = filt(x, np.array([3.0, 0.0]))
    assert res.ok and np.all(A @ res.u - b >= -1e-12 * (1 + np.abs(b)))
    out, H = filt.batch(x[None], np.array([[3.0, 0.0]]))
    np.testing.assert_array_equal(out.u[0], res.u)


def test_plain_objects_keep_the_old_path_and_bits():
    """An object with only value and grad (no protocol attributes) is a relative-degree-1
    position barrier: the same rows, bit for bit, as the generic code computes them."""
    si = single_integrator(2)
    filt = make_safety_filter(si, [Plain()], 1.0)
    assert filt._kinds is None and filt._quad is None
    x = np.array([1.5, 0.5])
    A, b, h = filt.rows(x)
    g = Plain().grad(x)
    assert A.tolist() == [g.tolist()] and b.tolist() == [-(0.0 + Plain().value(x))]
    res, _ = filt(x, np.array([-1.0, 0.0]))
    assert res.u.tolist() == cbf_qp(np.array([-1.0, 0.0]), A, b).u.tolist()


@pytest.mark.parametrize("make,match", [
    (lambda: make_safety_filter(double_integrator(), [disk((1, 0), 0.5)]), r"barriers\[0\] has relative_degree 1"),
    (lambda: make_safety_filter(single_integrator(2), [disk((1, 0), 0.5), disk((1, 0), 0.5, relative_degree=2)]),
     r"barriers\[1\] has relative_degree 2 but L_g h"),
    (lambda: make_safety_filter(unicycle(), [disk((1, 0), 0.5, relative_degree=2)]), r"system must be linear"),
    (lambda: disk((1, 0), 0.5, relative_degree=3), r"relative_degree must be 1 or 2, got 3"),
    # (issue 24: grad and hess are optional, derived by JAX when omitted; value is required)
    (lambda: FunctionBarrier(None), r"value must be a callable"),
    (lambda: FunctionBarrier(lambda x: 1.0, "grad"), r"grad must be a callable or None"),
    (lambda: FunctionBarrier(lambda x: 1.0, lambda x: x, output="velocity"), r"output must be one of"),
    (lambda: make_safety_filter(double_integrator(), [disk((1, 0), 0.5, relative_degree=2)], disturbance_bound=0.1),
     r"disturbance_bound must be 0"),
    (lambda: make_safety_filter(double_integrator(), [disk((1, 0), 0.5, relative_degree=2)], alpha1=-1.0),
     r"alpha1"),
    (lambda: make_safety_filter(double_integrator(), [disk((1, 0), 0.5, relative_degree=2)],
                                position=lambda x: x[:2], position_jacobian=lambda x: np.eye(2, 4)),
     r"position must be the default"),
    (lambda: make_safety_filter(single_integrator(2), [object()]), r"barriers\[0\] must have value"),
    (lambda: make_safety_filter(double_integrator(), [FunctionBarrier(lambda x: 1.0, lambda x: x[:2])]),
     r"barriers\[0\]\.grad must return the shape"),
    # h = x0 on x' = (x1, x2, 0) + e3 u has relative degree 3
    (lambda: make_safety_filter(
        ControlAffine("chain", 3, 1, lambda x: np.array([x[1], x[2], 0.0]), lambda x: np.array([[0.0], [0.0], [1.0]]),
                      linear=(np.eye(3, k=1), np.array([[0.0], [0.0], [1.0]]))),
        [FunctionBarrier(lambda x: x[0], lambda x: np.array([1.0, 0, 0]), relative_degree=2,
                         hess=lambda x: np.zeros((3, 3)))]), r"L_g L_f h = 0"),
])
def test_bad_barriers_give_named_errors(make, match):
    with pytest.raises(CbfkitError, match=match):
        make()


def test_quadratic_barrier_keeps_its_equality_and_fast_path():
    assert disk((0, 0), 1.0) == QuadraticBarrier((0.0, 0.0), ((1.0, 0.0), (0.0, 1.0)), 1.0)
    assert disk((0, 0), 1.0) != disk((0, 0), 1.0, relative_degree=2)
    assert make_safety_filter(single_integrator(2), [disk((0, 0), 1.0)])._plan is not None
    assert make_safety_filter(double_integrator(), [disk((0, 0), 1.0, relative_degree=2)])._plan is None
