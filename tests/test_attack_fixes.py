"""Defects found by attacking the API with hostile input (session 4 of 2026-12-15); each test fails
on the code before its fix."""
from __future__ import annotations

import numpy as np
import pytest

from cbfkit import disk, make_safety_filter, single_integrator
from cbfkit.qp import cbf_qp, cbf_qp_batch, satisfies_rows


def _gap_rows(angle: float):
    """Two rows at ``angle`` rad from anti-parallel, both active at the optimum: a robot in a gap."""
    a0 = np.array([1.0, 0.0])
    a1 = np.array([-np.cos(angle), np.sin(angle)])
    return np.array([a0, a1]), np.array([0.1, -0.1])


def test_gap_between_two_disks_is_not_reported_infeasible():
    """Nearly anti-parallel rows (two obstacles either side of the robot) are feasible; the closed
    form's Gram-matrix candidate used to fail the 1e-13 row test and the QP was called infeasible."""
    filt = make_safety_filter(single_integrator(), [disk((-1, .01), .999), disk((1, .01), .999)])
    res, _ = filt(np.zeros(2), np.array([0.3, 1.0]))
    assert res.status == "optimal"
    A, b, _ = filt.rows(np.zeros(2))
    assert satisfies_rows(res.u, A, b, u_ref=np.array([0.3, 1.0]))
    for method in ("auto", "daqp", "enumerate"):
        r = cbf_qp(np.array([0.3, 1.0]), A, b, method=method)
        assert r.status == "optimal" and satisfies_rows(r.u, A, b, u_ref=np.array([0.3, 1.0])), method
    batch, _ = filt.batch(np.zeros((3, 2)), np.tile([0.3, 1.0], (3, 1)))
    assert list(batch.status) == ["optimal"] * 3


@pytest.mark.parametrize("angle", [1e-2, 1e-3, 1e-4])
def test_nearly_antiparallel_rows_never_infeasible(angle):
    rng = np.random.default_rng(int(-np.log10(angle)))
    bad = []
    for _ in range(300):
        A, b = _gap_rows(angle * (1 + rng.random()))
        th = rng.uniform(0, 2 * np.pi)
        R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
        A = A @ R.T * rng.uniform(0.1, 10, (2, 1))
        u_ref = rng.normal(size=2) * 3
        r = cbf_qp(u_ref, A, b)
        if r.status != "optimal" or not satisfies_rows(r.u, A, b, u_ref=u_ref):
            bad.append((r.status, A.tolist(), b.tolist(), u_ref.tolist()))
        rc = cbf_qp(u_ref, A, b, method="closed_form")
        assert rc.status in ("optimal", "solver_error")          # never an uncertified infeasible
        if rc.status == "optimal":
            assert satisfies_rows(rc.u, A, b, u_ref=u_ref)
    assert not bad, bad[:3]
    U = np.tile(np.array([0.3, 1.0]), (4, 1))
    A, b = _gap_rows(angle)
    assert set(cbf_qp_batch(U, A, b).status) == {"optimal"}


def test_truly_infeasible_rows_stay_infeasible():
    A = np.array([[1.0, 0.0], [-1.0, 0.0]])
    assert cbf_qp(np.zeros(2), A, np.array([1.0, 0.0])).status == "infeasible"
    assert cbf_qp(np.zeros(2), np.array([[0.0, 0.0]]), np.array([1.0])).status == "infeasible"
    assert cbf_qp(np.zeros(2), A, np.array([1.0, 0.0]), method="closed_form").status in ("infeasible",
                                                                                          "solver_error")


def test_enumerate_scalar_tiny_row_is_a_row():
    """``1e-15 u >= 1e-15`` (u >= 1) was treated as the zero row ``0 >= 1e-15`` and u = 0 marked optimal."""
    r = cbf_qp(np.zeros(1), np.array([[1e-15]]), np.array([1e-15]), method="enumerate")
    assert r.status == "optimal" and satisfies_rows(r.u, np.array([[1e-15]]), np.array([1e-15]))
    assert cbf_qp(np.zeros(1), np.array([[0.0]]), np.array([1e-15]), method="enumerate").status == "infeasible"


def test_simulate_checks_u_ref_and_statuses():
    from cbfkit import ControlStep, CbfkitError, Trajectory, simulate

    si = single_integrator()
    bad_shape = lambda t, x: ControlStep(np.zeros(2), np.zeros(5), np.zeros(0))      # noqa: E731
    with pytest.raises(CbfkitError, match="u_ref"):
        simulate(si, bad_shape, np.zeros(2), 0.5, 0.05)
    nan_ref = lambda t, x: ControlStep(np.zeros(2), np.full(2, np.nan), np.zeros(0))  # noqa: E731
    with pytest.raises(CbfkitError, match="u_ref"):
        simulate(si, nan_ref, np.zeros(2), 0.5, 0.05)
    odd = lambda t, x: ControlStep(np.zeros(2), np.zeros(2), np.zeros(0), "ok")      # noqa: E731
    with pytest.raises(CbfkitError, match="status 'ok'"):
        simulate(si, odd, np.zeros(2), 0.5, 0.05)
    t, x = np.array([0.0, 1.0]), np.zeros((2, 2))
    u = np.zeros((1, 2))
    with pytest.raises(CbfkitError, match="step_status"):
        Trajectory(t, x, u, u, np.zeros((2, 0)), "completed", ("weird",))
    with pytest.raises(CbfkitError, match="step_status"):
        Trajectory(t, x, u, u, np.zeros((2, 0)), "completed", "optimal")


def test_make_safety_filter_checks_method_and_barriers_when_built():
    from cbfkit import CbfkitError

    si = single_integrator()
    with pytest.raises(CbfkitError, match="method must be one of"):
        make_safety_filter(si, [disk((1, 0), 0.5)], method="bogus")
    with pytest.raises(CbfkitError, match="closed_form"):
        make_safety_filter(si, [disk((1, 0), 0.5)], method="closed_form", u_min=-1, u_max=1)
    with pytest.raises(CbfkitError, match="list or tuple"):
        make_safety_filter(si, disk((1, 0), 0.5))
    with pytest.raises(CbfkitError, match="list or tuple"):
        make_safety_filter(si, (disk((1, 0), r) for r in (0.5,)))
    res, _ = make_safety_filter(si, [disk((1, 0), 0.5)], method="enumerate")(np.zeros(2), np.array([1.0, 0]))
    assert res.status == "optimal"


# --------------------------------------------------------------------- session 5 (helper "clean")
from dataclasses import replace  # noqa: E402

from cbfkit import CbfkitError, FunctionBarrier, double_integrator  # noqa: E402
from cbfkit.filters import SafetyFilter, _planar_position, _PlanarSelector  # noqa: E402
from cbfkit.qp import LinearAlpha  # noqa: E402

_X4 = np.array([0.0, 0.0, 0.5, 0.0])


def _pos_barrier(**kw):
    """``x0^2 - 1`` on the double integrator's state (relative degree 2), with the given hess / lie2."""
    return FunctionBarrier(lambda x: x[0] ** 2 - 1.0, lambda x: np.array([2 * x[0], 0.0, 0.0, 0.0]),
                           relative_degree=2, **kw)


def _speed_barrier(value=None, grad=None):
    """``1 - vx^2 - vy^2`` (relative degree 1 on the double integrator), value / grad replaceable."""
    return FunctionBarrier(value or (lambda x: 1.0 - x[2] ** 2 - x[3] ** 2),
                           grad or (lambda x: np.array([0.0, 0.0, -2 * x[2], -2 * x[3]])))


@pytest.mark.parametrize("bar,kw,match", [
    # each built a filter whose first call raised a numpy ValueError / TypeError
    (_pos_barrier(lie2=lambda x: (1.0, 2.0, np.zeros(3))), {},
     r"barriers\[0\]\.lie2 \(its L_g L_f h\).*\(2,\), got shape \(3,\)"),
    (_pos_barrier(lie2=lambda x: (1.0, 2.0)), {}, r"barriers\[0\]\.lie2 must return the 3-tuple"),
    (_pos_barrier(lie2=lambda x: np.zeros(3)), {}, r"barriers\[0\]\.lie2 must return the 3-tuple"),
    (_pos_barrier(hess=lambda x: np.eye(3)), {}, r"barriers\[0\]\.hess .*\(4, 4\), got shape \(3, 3\)"),
    (_pos_barrier(hess=lambda x: 2.0), {}, r"barriers\[0\]\.hess .*\(4, 4\), got shape \(\)"),
    (FunctionBarrier(lambda p: p[0] ** 2 - 1, lambda p: np.array([2 * p[0], 0.0]), relative_degree=2,
                     output="position", hess=lambda p: np.eye(3)), {}, r"barriers\[0\]\.hess .*\(2, 2\)"),
    (_speed_barrier(value=lambda x: np.array([1.0, 2.0])), {}, r"barriers\[0\]\.value .*got shape \(2,\)"),
    (_speed_barrier(value=lambda x: None), {}, r"barriers\[0\]\.value .*got NoneType"),
    (_speed_barrier(value=lambda x: "1.0"), {}, r"barriers\[0\]\.value .*got str"),
    (_speed_barrier(grad=lambda x: [[0.0], [1.0, 2.0]]), {}, r"barriers\[0\]\.grad must return"),
    # non-finite at every probe: never usable
    (_speed_barrier(value=lambda x: np.nan), {}, r"barriers\[0\] cannot be evaluated.*barriers\[0\]\.value"),
    (_pos_barrier(lie2=lambda x: (np.nan, 2.0, np.ones(2))), {}, r"barriers\[0\] cannot be evaluated.*lie2"),
    (_speed_barrier(grad=lambda x: 1 / 0), {}, r"barriers\[0\] cannot be evaluated.*grad raised ZeroDivisionError"),
    (disk((3.0, 0.0), 1.0), {"position": lambda x: x[:2], "position_jacobian": lambda x: np.eye(3)},
     r"position_jacobian must return .*\(2, 4\).*got shape \(3, 3\)"),
])
def test_probe_checks_every_barrier_method(bar, kw, match):
    with pytest.raises(CbfkitError, match=match):
        make_safety_filter(double_integrator(), [bar], **kw)


def test_probe_skips_states_outside_a_barriers_domain():
    """A barrier that is NaN (or raises) at some probes but not all still builds, as before."""
    def value(x):
        if x[2] < 0:
            raise ValueError("outside the domain")
        return 1.0 - x[2] ** 2 - x[3] ** 2
    filt = make_safety_filter(double_integrator(), [_speed_barrier(value=value)])
    res, h = filt(_X4, np.zeros(2))
    assert res.status == "optimal" and h.tolist() == [0.75]


def test_non_finite_rows_at_call_time_are_a_reported_failure():
    """A barrier finite at the probes but NaN at the state: status solver_error, u None (the
    checked path of __call__; it raised "A must be finite" about an argument the caller never passed)."""
    grad = lambda x: np.array([0.0, 0.0, -2 * x[2], -2 * x[3]]) if x[2] != 0.5 else np.full(4, np.nan)  # noqa: E731
    value = lambda x: 1.0 - x[2] ** 2 - x[3] ** 2 if x[2] != 0.25 else np.inf      # noqa: E731
    filt = make_safety_filter(double_integrator(), [_speed_barrier(value, grad)])
    for x in (_X4, np.array([0.0, 0.0, 0.25, 0.0])):
        res, _ = filt._validated_call(x, np.zeros(2))
        assert res.status == "solver_error" and res.u is None and not res.ok
    res, _ = filt._validated_call(np.array([0.0, 0.0, 0.1, 0.0]), np.zeros(2))
    assert res.status == "optimal"
    with pytest.raises(CbfkitError, match="u_ref must have shape"):
        filt._validated_call(_X4, np.zeros(3))


def _direct(**kw):
    args = dict(system=single_integrator(), barriers=(disk((3.0, 0.0), 1.0),), alpha=LinearAlpha(1.0),
                position=_planar_position, position_jacobian=_PlanarSelector(2))
    args.update(kw)
    return SafetyFilter(**args)


@pytest.mark.parametrize("kw,match", [
    ({"alpha1": -1.0}, r"alpha1 must be finite and in \(0, inf\), got -1"),
    ({"disturbance_bound": np.nan}, r"disturbance_bound must be finite"),
    ({"u_min": np.ones(2), "u_max": -np.ones(2)}, r"u_min must be <= u_max"),
    ({"u_min": np.ones(3)}, r"u_min must be a scalar or have shape \(2,\)"),
    ({"method": "bogus"}, r"method must be one of"),
    ({"method": "closed_form", "u_max": 1.0}, r"method='closed_form' handles"),
    ({"method": "enumerate", "u_max": 1.0}, r"method='enumerate' handles"),
    ({"barriers": ()}, r"barriers must contain at least one"),
    ({"barriers": disk((3.0, 0.0), 1.0)}, r"barriers must be a list or tuple"),
    ({"alpha": LinearAlpha(-1.0)}, r"alpha gain must be finite"),
    ({"alpha": "fast"}, r"alpha gain must be a real number"),
    ({"position": None}, r"position must be a callable"),
    ({"system": object()}, r"system must be a control-affine system"),
])
def test_safety_filter_built_directly_is_checked(kw, match):
    """SafetyFilter(...) built directly skipped every check of make_safety_filter (alpha1=-1,
    disturbance_bound=nan, u_min > u_max were accepted)."""
    with pytest.raises(CbfkitError, match=match):
        _direct(**kw)


def test_direct_and_replaced_filters_equal_the_factorys():
    made = make_safety_filter(single_integrator(), [disk((3.0, 0.0), 1.0)], 1.0, u_min=-1, u_max=1)
    direct = _direct(alpha=1.0, barriers=[disk((3.0, 0.0), 1.0)], u_min=-1, u_max=[1, 1])
    assert direct.barriers == made.barriers and isinstance(direct.alpha, LinearAlpha)
    assert direct.u_min.tolist() == made.u_min.tolist() == [-1.0, -1.0] and direct.u_max.tolist() == [1.0, 1.0]
    x, u = np.array([1.0, 0.5]), np.array([2.0, -0.3])
    assert direct(x, u)[0].u.tolist() == made(x, u)[0].u.tolist()
    wider = replace(made, u_max=np.full(2, 3.0))
    same = make_safety_filter(single_integrator(), [disk((3.0, 0.0), 1.0)], 1.0, u_min=-1, u_max=3)
    assert wider._plan is not None and wider(x, u)[0].u.tolist() == same(x, u)[0].u.tolist()
    with pytest.raises(CbfkitError, match="u_min must be <= u_max"):
        replace(made, u_max=np.full(2, -3.0))
    with pytest.raises(CbfkitError, match="method='enumerate' handles"):
        make_safety_filter(single_integrator(), [disk((3.0, 0.0), 1.0)], method="enumerate", u_min=-1)


def test_tracebacks_became_named_errors():
    """attack item 7: each was a plain TypeError / ValueError / OverflowError from numpy or Python."""
    from cbfkit import ControlStep, Trajectory, simulate

    with pytest.raises(CbfkitError, match="A must be a numeric array"):
        cbf_qp(np.zeros(2), [[1, 2], [3]], [0, 0])
    with pytest.raises(CbfkitError, match="A must be a numeric array"):
        cbf_qp_batch(np.zeros((2, 2)), [[1, 2], [3]], [0, 0])
    with pytest.raises(CbfkitError, match=r"b must have shape \(1,\) or \(2, 1\), got \(3,\)"):
        cbf_qp_batch(np.zeros((2, 2)), np.ones((1, 2)), np.zeros(3))
    with pytest.raises(CbfkitError, match="method must be one of .*'enumerate'"):
        cbf_qp_batch(np.zeros((2, 2)), np.ones((1, 2)), np.zeros(1), method="x")
    si = single_integrator()
    ok = lambda t, x: ControlStep(np.zeros(2), np.zeros(2), np.ones(1))      # noqa: E731
    with pytest.raises(CbfkitError, match="on_failure must be 'raise' or 'stop'"):
        simulate(si, ok, [0, 0], 1.0, 0.1, on_failure="x")
    calls = []

    def growing(t, x):
        calls.append(t)
        return ControlStep(np.zeros(2), np.zeros(2), np.ones(1 + (len(calls) > 1)))
    with pytest.raises(CbfkitError, match=r"h \(barrier values\) has 2 entries at t = 0.100 s"):
        simulate(si, growing, [0, 0], 1.0, 0.1)
    assert len(calls) == 2                                       # at once, not after the run
    with pytest.raises(CbfkitError, match="barrier_values"):
        simulate(si, ok, [0, 0], 1.0, 0.1, barrier_values=lambda x: np.ones(3))
    with pytest.raises(CbfkitError, match="stop must return a bool"):
        simulate(si, ok, [0, 0], 1.0, 0.1, stop=lambda t, x: x)
    assert simulate(si, ok, [0, 0], 1.0, 0.1, stop=lambda t, x: np.bool_(t > 0.25)).steps == 3
    t, x, u = np.array([0.0, 1.0]), np.zeros((2, 2)), np.zeros((1, 2))
    for info in (None, {1: 2}, [("a", 1)]):
        with pytest.raises(CbfkitError, match="info must be a mapping with str keys"):
            Trajectory(t, x, u, u, np.zeros((2, 0)), "completed", ("optimal",), info=info)
    tr = Trajectory(t.tolist(), x.tolist(), u.tolist(), u.tolist(), [[1.0], [0.5]], "completed", ("optimal",))
    assert tr.min_h == 0.5 and isinstance(tr.h, np.ndarray)     # list fields: "no attribute ... 'min_h'"
    object.__setattr__(tr, "h", [[1.0]])                         # a property's own AttributeError shows
    with pytest.raises(AttributeError, match="'list' object has no attribute"):
        tr.min_h
    with pytest.raises(AttributeError, match="no attribute or info entry 'nothing'"):
        tr.nothing
    with pytest.raises(CbfkitError, match="rho .* must be below 1e154"):
        disk((0, 0), 1e200)
    with pytest.raises(CbfkitError, match=r"relative_degree must be 1 or 2, got 2.0 \(a float, not an integer\)"):
        disk((0, 0), 1.0, relative_degree=2.0)
    assert type(disk((0, 0), 1.0, relative_degree=np.int64(2)).relative_degree) is int


def test_daqp_solve_checks_its_layout():
    """attack item 8: a wrong-length f / bounds / sense was truncated (or read past its end) and
    solved as 'optimal'; crossed bounds were a 'solver_error'; lists or int arrays a 'solver_error'."""
    from cbfkit.qp import daqp_solve

    pytest.importorskip("daqp")
    I2, up, lo = np.eye(2), np.full(2, 1e30), np.zeros(2)
    cases = [((I2, np.zeros(3), I2, up, lo), r"f must have shape \(2,\) for H of shape \(2, 2\), got \(3,\)"),
             ((np.eye(3), np.zeros(2), I2, up, lo), r"f must have shape \(3,\)"),
             ((np.eye(2, 3), np.zeros(2), I2, up, lo), r"H must have shape \(n, n\), got \(2, 3\)"),
             ((I2, np.zeros(2), np.eye(2, 3), up, lo), r"A must have shape \(k, 2\)"),
             ((I2, np.zeros(2), np.ones(2), up, lo), r"A must have shape \(k, 2\)"),
             ((I2, np.zeros((2, 1)), I2, up, lo), r"f must have shape \(2,\)"),
             ((I2, np.zeros(2), I2, up[:1], lo[:1]), r"bupper must have shape \(ms \+ k,\)"),
             ((I2, np.zeros(2), I2, np.full(5, 1e30), np.zeros(5)), r"bupper must have shape \(ms \+ k,\)"),
             ((I2, np.zeros(2), I2, np.full(3, 1e30), lo), r"blower must have the shape of bupper \(3,\)"),
             ((I2, np.zeros(2), I2, up, lo, np.zeros(3, np.intc)), r"sense must have the shape of bupper"),
             ((I2, np.zeros(2), I2, np.zeros(2), np.ones(2)), r"blower must be <= bupper .*blower\[0\] = 1.0"),
             ((I2, ["a", "b"], I2, up, lo), r"f must be a numeric array")]
    for args, match in cases:
        with pytest.raises(CbfkitError, match="daqp_solve: " + match):
            daqp_solve(*args)
    ref = daqp_solve(I2, np.array([-1.0, 0.5]), np.array([[1.0, 1.0]]), np.array([1e30]), np.array([2.0]))
    assert ref[0] == "optimal"
    for args in (([[1, 0], [0, 1]], [-1, 0.5], [[1, 1]], [1e30], [2]),
                 (np.eye(2, dtype=int), np.array([-1.0, 0.5]), np.array([[1, 1]]), np.array([1e30]), np.array([2]))):
        st, x, lam, _ = daqp_solve(*args)
        assert st == "optimal" and x.tolist() == ref[1].tolist() and lam.tolist() == ref[2].tolist()
    assert daqp_solve(I2, np.zeros(2), np.array([[1.0, 0.0], [-1.0, 0.0]]), up, np.array([1.0, 0.0]))[0] == "infeasible"


def test_run_dcbf_mpc_refuses_contradictory_arguments():
    """solver='rt' (or 'sqp') with fast=False silently ran the slow IPOPT path; fast='no' counted as True."""
    from cbfkit.mpc.dcbf import run_dcbf_mpc
    from cbfkit.papers.lian2024.scenario import CASE1

    for solver in ("rt", "sqp"):
        with pytest.raises(CbfkitError, match=rf"solver='{solver}' needs fast=True .* got fast=False"):
            run_dcbf_mpc(CASE1, fast=False, solver=solver)
    with pytest.raises(CbfkitError, match="fast must be True or False, got 'no'"):
        run_dcbf_mpc(CASE1, fast="no")
    with pytest.raises(CbfkitError, match="warm_start must be True or False, got 1"):
        run_dcbf_mpc(CASE1, warm_start=1)
    with pytest.raises(CbfkitError, match="solver must be one of"):
        run_dcbf_mpc(CASE1, solver="osqp")


def test_messages_name_the_callers_argument():
    """attack item 9: filt(x, u_ref of shape (3,)) said 'A must have shape (any, 3), got (1, 2)'."""
    filt = make_safety_filter(single_integrator(), [disk((3.0, 0.0), 1.0)])
    with pytest.raises(CbfkitError, match=r"u_ref must have shape \(2,\)"):
        filt(np.zeros(2), np.zeros(3))
    with pytest.raises(CbfkitError, match=r"u_ref must have shape \(2,\)"):
        filt._validated_call(np.zeros(2), np.zeros(3))
    from cbfkit.qp import cbf_qp

    with pytest.raises(CbfkitError, match=r"A must have shape \(k, 3\) for u_ref of shape \(3,\)"):
        cbf_qp(np.zeros(3), np.zeros((1, 2)), np.zeros(1))


def test_validated_call_is_the_slow_path_of_call():
    """SafetyFilter._validated_call returns what __call__'s checked path returns (the same bits) for
    finite rows, so __call__ can hand that path to it; an overflow at a huge state is a status."""
    di = double_integrator()
    filters = [make_safety_filter(di, [_speed_barrier(), disk((2.0, 0.0), 0.5, relative_degree=2)], 1.5,
                                  u_min=-2.0, u_max=2.0),
               make_safety_filter(di, [_speed_barrier()], 1.0, method="enumerate")]
    rng = np.random.default_rng(5)
    for filt in filters:
        assert filt._plan is None                         # __call__ takes the checked path
        for _ in range(8):
            x, u = rng.uniform(-1, 1, 4) * [3, 3, 0.9, 0.3], rng.normal(size=2) * 2
            (r1, h1), (r2, h2) = filt(x, u), filt._validated_call(x, u)
            assert r1.status == r2.status and h1.tolist() == h2.tolist()
            assert (r1.u is None and r2.u is None) or r1.u.tolist() == r2.u.tolist()
    si_filt = make_safety_filter(single_integrator(), [disk((3.0, 0.0), 1.0)])
    res, _ = si_filt._validated_call(np.array([1e160, 0.0]), np.zeros(2))
    assert res.status == "solver_error" and res.u is None


def test_call_reports_rows_that_are_not_finite_as_a_status():
    """__call__ hands rows that are not finite at x to _validated_call: an overflow at a huge
    state (the float path) and a barrier that is NaN there (the checked path) come back as
    'solver_error' with u = None. Before, the first raised 'b must be finite' (an argument the
    caller never passed) and the second 'A must be finite'."""
    si_filt = make_safety_filter(single_integrator(), [disk((3.0, 0.0), 1.0)])
    res, h = si_filt(np.array([1e160, 0.0]), np.zeros(2))
    assert res.status == "solver_error" and res.u is None and not res.ok
    from cbfkit.barriers import FunctionBarrier

    nan_far = FunctionBarrier(lambda p: float(p @ p - 1.0) if p[0] < 5 else float("nan"),
                              lambda p: 2.0 * p if p[0] < 5 else np.full(2, np.nan), output="position")
    filt = make_safety_filter(single_integrator(), [nan_far])
    res, _ = filt(np.array([6.0, 0.0]), np.zeros(2))
    assert res.status == "solver_error" and res.u is None
    assert filt(np.array([2.0, 0.0]), np.zeros(2))[0].ok


def test_batch_reports_rows_that_are_not_finite_per_instance():
    """SafetyFilter.batch raised 'the CBF rows overflow to inf at some states' for the whole batch
    when one state's rows were not finite; now that instance is 'solver_error' (u and multipliers
    NaN), as filt(X[i], U_ref[i]) reports it, and every other instance is solved as before."""
    from cbfkit.barriers import FunctionBarrier

    si_filt = make_safety_filter(single_integrator(), [disk((3.0, 0.0), 1.0), disk((0.0, 3.0), 0.5)])
    nan_far = FunctionBarrier(lambda p: float(p @ p - 1.0) if p[0] < 5 else float("nan"),
                              lambda p: 2.0 * p if p[0] < 5 else np.full(2, np.nan), output="position")
    gen_filt = make_safety_filter(single_integrator(), [nan_far])
    rng = np.random.default_rng(3)
    for filt, bad_x in ((si_filt, [1e160, 0.0]), (gen_filt, [6.0, 0.0])):
        X = np.vstack([rng.uniform(1.5, 4, (5, 2)), [bad_x], rng.uniform(1.5, 4, (3, 2))])
        U = rng.normal(size=(9, 2)) * 2
        res, h = filt.batch(X, U)
        assert h.shape == (9, len(filt.barriers))
        for i in range(9):
            r, _ = filt(X[i], U[i])
            assert res.status[i] == r.status and res.method[i] == r.method
            if r.ok:
                assert res.u[i].tolist() == r.u.tolist() and res.active[i].tolist() == r.active.tolist()
        assert res.status[5] == "solver_error" and np.all(np.isnan(res.u[5])) and res.ok.sum() == 8
    res, _ = si_filt.batch(np.array([[1e160, 0.0]]), np.zeros((1, 2)))      # every instance
    assert res.status.tolist() == ["solver_error"]


def test_corrected_run_spec_names_the_allowed_methods():
    """papers.lian2024.corrected.run_spec raised a plain ValueError('unknown method ...')."""
    from cbfkit.papers.lian2024.corrected import run_spec
    from cbfkit.papers.lian2024.scenario import CASE1

    with pytest.raises(CbfkitError, match="method must be 'dcbf_mpc', 'dcbf_mpc_stop' or 'hocbf_qp', got 'mpc'"):
        run_spec(CASE1, "mpc", {})


def test_failed_results_say_why_in_message():
    """FilterResult had no message: a 'solver_error' or 'infeasible' result carried no detail.
    Now message names the test or the back ends' verdicts; optimal results keep ''."""
    from cbfkit.qp import cbf_qp

    ok = cbf_qp(np.array([1.0, 0.0]), np.array([[-1.0, 0.0]]), np.array([0.5]))
    assert ok.ok and ok.message == ""
    zero_row = cbf_qp(np.zeros(2), np.zeros((1, 2)), np.array([1.0]))
    assert zero_row.status == "infeasible" and "certified infeasible" in zero_row.message
    boxed = cbf_qp(np.zeros(2), np.array([[1.0, 0.0]]), np.array([5.0]), -1.0, 1.0, method="cvxpy")
    assert boxed.status == "infeasible" and "cvxpy" in boxed.message and "infeasible" in boxed.message
    si_filt = make_safety_filter(single_integrator(), [disk((3.0, 0.0), 1.0)])
    res, _ = si_filt(np.array([1e160, 0.0]), np.zeros(2))
    assert res.status == "solver_error" and "not finite" in res.message
    enum = cbf_qp(np.zeros(2), np.array([[1.0, 0.0], [-1.0, 0.0]]), np.array([1.0, 1.0]), method="enumerate")
    assert enum.status == "infeasible" and "enumeration" in enum.message
