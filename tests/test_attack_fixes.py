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
