"""The cvxpy path at degenerate vertices (issue 25): many rows active with ``b = 0`` at ``u* = 0``.

A multi-robot scene at rest puts more active rows through a vertex than it has free directions
(robots stopped between obstacles and each other: ``a_i . u >= 0`` for every such row). There the
least-squares multipliers of the active set are one of many and may be negative although a
nonnegative set exists, and a point whose components cancelled to ~1e-66 breaks the rows
``a . u >= 0`` through it by all of their own terms (which are that 1e-66). ``cbfkit.qp._polish``
now takes the nonnegative least-squares multipliers (and their support) before it drops a row,
and sets to zero a component below the rounding error of the terms that formed it; the
acceptance rule (every row to its own relative tolerance, KKT) is unchanged. Each test fails on
main 102a30e (``optimal_inaccurate``, a controller failure, or a polish that returns None).
"""
from __future__ import annotations

import warnings

import numpy as np
import pytest

from cbfkit import qp
from cbfkit.qp import cbf_qp, satisfies_rows

# a synthetic degenerate vertex in R^3: five rows a . u >= 0 through u = (0, 0, z); the third is
# nearly parallel to the first, so the minimum-norm multipliers of the five are not all >= 0
A5 = np.array([[1.0, 0, 0], [0, 1.0, 0], [-1.0, 0.1, 0], [1.0, 1.0, 0], [-1.0, 0.3, 0.0]])
B5 = np.zeros(5)
UREFS = ([-1.0, -1.0, 0.5], [-1.0, -0.2, 0.0], [-0.3, -2.0, 1e-3])


@pytest.mark.parametrize("u_ref", UREFS)
@pytest.mark.parametrize("off", [1e-10, 1e-12, 0.0])
def test_polish_accepts_a_degenerate_vertex(u_ref, off):
    """A back end's point next to (or at) the vertex is polished to it, with multipliers >= 0
    that satisfy stationarity (main: None, the point rejected)."""
    u_ref = np.array(u_ref)
    pol = qp._polish(u_ref, A5, B5, None, None, np.array([off, off, u_ref[2]]))
    assert pol is not None
    x, mult, active = pol
    # the vertex, to round-off (its last bits depend on the BLAS kernel: numeric-variants)
    assert np.abs(x[:2]).max() <= 1e-15 and abs(x[2] - u_ref[2]) <= 1e-15
    assert np.all(mult >= 0) and active[:2].all()
    np.testing.assert_allclose(mult @ A5, x - u_ref, atol=1e-12)
    assert satisfies_rows(x, A5, B5, rtol=qp.EXACT_RTOL)


def test_cvxpy_path_accepts_a_degenerate_vertex(monkeypatch):
    """Through cbf_qp(method="cvxpy"): a solver point 1e-10 off the vertex is certified
    "optimal" after polishing, on the first attempt (main: "optimal_inaccurate" after three)."""
    real = qp._cvxpy_attempt

    def near_vertex(u_ref, A, b, u_min, u_max, solver, opts, scaled):
        status, u, mult, msg = real(u_ref, A, b, u_min, u_max, solver, opts, scaled)
        return status, np.array([1e-10, -1e-10, u_ref[2]]), mult, msg
    monkeypatch.setattr(qp, "_cvxpy_attempt", near_vertex)
    for u_ref in UREFS:
        r = cbf_qp(np.array(u_ref), A5, B5, method="cvxpy")
        assert r.ok and r.method == "cvxpy" and r.retries == 0, r.message
        assert np.abs(r.u[:2]).max() <= 1e-15 and abs(r.u[2] - u_ref[2]) <= 1e-15
        assert np.all(r.multipliers >= 0) and satisfies_rows(r.u, A5, B5, rtol=qp.EXACT_RTOL)


def test_multi_robot_scene_at_rest_with_cvxpy():
    """Four robots of chapter 8 under cvxpy/CLARABEL: at step 3 robot 0 is at rest (u = 0) with
    four rows a . u >= 0 through it (two unknowns; six active rows of 26 in all, eight unknowns),
    and CLARABEL's point has u_0 ~ 1e-9, where those rows have no scale. Every step is now
    certified "optimal" (main: the controller fails there with "optimal_inaccurate": every
    attempt's point "not certified after polishing")."""
    from cbfkit import multi_agent as ma
    from cbfkit.papers.amertet2025.scenes import benchmark_scene

    seen = []
    real = ma.cbf_qp

    def spy(u_ref, A, b, **kw):
        r = real(u_ref, A, b, **kw)
        seen.append((r, A, b))
        return r
    scn = benchmark_scene(4)
    with warnings.catch_warnings(), pytest.MonkeyPatch.context() as mp:
        warnings.simplefilter("ignore")
        mp.setattr(ma, "cbf_qp", spy)
        res = ma.run(scn, solver="CLARABEL", t_final=5 * scn.dt, straight_lines=False)
    assert all(st == "optimal" for st in res.step_status)
    assert seen and all(r.ok and r.method == "cvxpy" for r, _, _ in seen)
    # the degenerate step: more rows hold with equality at the point than it has unknowns
    # moving, and the point satisfies every row to the exact paths' tolerance
    worst = max(seen, key=lambda t: int(np.sum(np.abs(t[1] @ t[0].u - t[2]) <= 1e-9)))
    r, A, b = worst
    assert int(np.sum(np.abs(A @ r.u - b) <= 1e-9)) >= 6
    assert satisfies_rows(r.u, A, b, rtol=qp.DAQP_RTOL)
