"""RRT, shortcutting, the OMPL cross-check, the planar QP and the path follower (chapter 9)."""
import sys

import numpy as np
import pytest

from cbfkit import CbfkitError
from cbfkit.barriers import disk, ellipse
from cbfkit.papers.chapters.benchmarks import compare_with_ompl
from cbfkit.planning import (FollowerParams, PathFollower, ompl_available, ompl_rrt, path_clearance,
                             path_length, points_free, resample, rrt, shortcut)
from cbfkit.qp import cbf_qp

BARS = [disk((1.0, 1.5), 1.0).inflate(0.3), disk((-1.5, 2.0), 0.8).inflate(0.3),
        ellipse((-2.0, -1.0), (0.8, 0.4), 0.5).inflate(0.3)]
BOUNDS = ((-6.0, 4.0), (-6.0, 5.0))
START, GOAL = (-4.0, -4.0), (2.5, 3.5)


def _dense_free(path, bars):
    return points_free(bars, resample(path, 0.005)).all()


@pytest.mark.parametrize("seed", range(5))
def test_rrt_path_is_collision_free_and_joins_start_to_goal(seed):
    r = rrt(START, GOAL, BARS, BOUNDS, seed=seed)
    assert r.success
    np.testing.assert_allclose(r.path[0], START)
    np.testing.assert_allclose(r.path[-1], GOAL)
    assert _dense_free(r.path, BARS)
    # steps never exceed the range, and the length is at least the straight-line distance
    assert np.linalg.norm(np.diff(r.path, axis=0), axis=1).max() <= 0.5 + 1e-12
    assert r.length >= np.linalg.norm(np.subtract(GOAL, START))
    # the tree is a tree: every parent index is smaller than its child
    assert np.all(r.parents[1:] < np.arange(1, len(r.parents)))


def test_rrt_is_deterministic_per_seed_and_varies_with_seed():
    a, b, c = (rrt(START, GOAL, BARS, BOUNDS, seed=s) for s in (3, 3, 4))
    np.testing.assert_array_equal(a.path, b.path)
    assert a.path.shape != c.path.shape or not np.allclose(a.path, c.path)


def test_rrt_reports_failure_instead_of_a_bad_path():
    wall = [disk((0.0, y), 0.6) for y in np.arange(-6.0, 5.5, 0.5)]   # a closed wall at x = 0
    r = rrt(START, GOAL, wall, BOUNDS, seed=0, max_iter=300)
    assert not r.success and r.path.shape == (0, 2) and np.isnan(r.length)


def test_rrt_rejects_bad_input():
    with pytest.raises(CbfkitError, match="start"):
        rrt((1.0, 1.5), GOAL, BARS, BOUNDS)            # inside an obstacle
    with pytest.raises(CbfkitError, match="goal"):
        rrt(START, (9.0, 0.0), BARS, BOUNDS)           # outside the box
    with pytest.raises(CbfkitError, match="step"):
        rrt(START, GOAL, BARS, BOUNDS, step=0.0)
    with pytest.raises(CbfkitError, match="goal_bias"):
        rrt(START, GOAL, BARS, BOUNDS, goal_bias=1.0)
    with pytest.raises(CbfkitError, match="bounds"):
        rrt(START, GOAL, BARS, ((4.0, -6.0), (-6.0, 5.0)))


def test_shortcut_never_lengthens_and_stays_free():
    for seed in range(4):
        raw = rrt(START, GOAL, BARS, BOUNDS, seed=seed).path
        sc = shortcut(raw, BARS, seed=seed, iterations=150)
        assert path_length(sc) <= path_length(raw) + 1e-9
        assert path_length(sc) < path_length(raw)          # RRT paths are never straight here
        np.testing.assert_allclose(sc[[0, -1]], raw[[0, -1]])
        assert _dense_free(sc, BARS)


def test_path_clearance_of_a_segment_past_a_disk():
    bar = disk((0.0, 1.0), 0.5)
    assert path_clearance([(-2.0, 0.0), (2.0, 0.0)], [bar]) == pytest.approx(0.5, abs=1e-9)


def test_without_ompl_the_cross_check_says_how_to_install_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "ompl", None)          # import ompl now raises ImportError
    assert not ompl_available()
    with pytest.raises(ImportError, match=r"cbfkit-book\[ompl\]"):
        ompl_rrt(START, GOAL, BARS, BOUNDS, seed=2)


@pytest.mark.skipif(not ompl_available(), reason="OMPL is optional and not installed (pip install 'cbfkit-book[ompl]')")
def test_ompl_rrt_paths_are_valid_deterministic_and_agree_with_ours_in_quality():
    a = ompl_rrt(START, GOAL, BARS, BOUNDS, seed=2)
    b = ompl_rrt(START, GOAL, BARS, BOUNDS, seed=2)
    assert a.success and a.status == "Exact solution"
    np.testing.assert_array_equal(a.path, b.path)
    assert path_length(a.path) == pytest.approx(a.ompl_length, rel=1e-9)   # same length formula
    assert _dense_free(a.path, BARS)
    rows = compare_with_ompl(START, GOAL, BARS, BOUNDS, seeds=range(6))
    ours = [r["path_length"] for r in rows if r["planner"] == "cbfkit.rrt"]
    theirs = [r["path_length"] for r in rows if r["planner"] == "ompl.RRT"]
    assert all(r["success"] for r in rows)
    assert all(r["min_clearance"] >= 0 for r in rows)
    # same algorithm, same range and goal bias: mean lengths within 15 %
    assert abs(np.mean(ours) / np.mean(theirs) - 1.0) < 0.15


def qp2d(u_ref, A, b):
    """The planar enumeration back end of the one CBF-QP entry point."""
    return cbf_qp(np.asarray(u_ref, float), A, b, method="enumerate").u


def test_enumerate_matches_cvxpy_on_a_random_batch():
    rng = np.random.default_rng(0)
    for _ in range(60):
        k = int(rng.integers(1, 7))
        A = rng.normal(size=(k, 2))
        x_feas = rng.normal(size=2)
        b = A @ x_feas - rng.uniform(0, 1, k)          # feasible by construction
        u_ref = rng.normal(size=2) * 3
        ours = qp2d(u_ref, A, b)
        ref = cbf_qp(u_ref, A, b, method="cvxpy")
        assert ref.ok and ours is not None
        np.testing.assert_allclose(ours, ref.u, atol=1e-6)
        got = cbf_qp(u_ref, A, b, method="enumerate")
        assert got.method == "enumerate" and got.ok
        np.testing.assert_allclose(got.multipliers, ref.multipliers, atol=1e-5)


def test_enumerate_detects_infeasibility():
    A = np.array([[1.0, 0.0], [-1.0, 0.0]])
    r = cbf_qp(np.zeros(2), A, np.array([1.0, 0.0]), method="enumerate")   # u >= 1 and u <= 0
    assert r.u is None and r.status == "infeasible"


def test_enumerate_rejects_what_it_cannot_solve():
    with pytest.raises(CbfkitError, match="enumerate"):
        cbf_qp(np.zeros(3), np.ones((1, 3)), np.zeros(1), method="enumerate")
    with pytest.raises(CbfkitError, match="enumerate"):
        cbf_qp(np.zeros(2), np.ones((1, 2)), np.zeros(1), -1.0, 1.0, method="enumerate")


def test_follower_tracks_a_path_within_the_bounds():
    from cbfkit.dynamics import unicycle
    from cbfkit.scenes import RobotParams
    from cbfkit.sim import ControlStep, simulate

    rob = RobotParams()
    path = np.array([(0.0, 0.0), (3.0, 0.0), (3.0, 3.0)])
    fol = PathFollower(path, rob, FollowerParams(carrot=0.8, k=1.0, v_sat=0.8))
    res = simulate(unicycle(), lambda t, x: ControlStep(fol(t, x), np.zeros(2), np.zeros(1)),
                   np.array([-rob.lookahead, 0.0, 0.0]), 20.0, 0.05)
    p = res.x[:, :2] + rob.lookahead * np.column_stack([np.cos(res.x[:, 2]), np.sin(res.x[:, 2])])
    assert np.linalg.norm(p[-1] - path[-1]) < 0.02
    assert res.u[:, 0].min() >= rob.v_min - 1e-9 and res.u[:, 0].max() <= rob.v_max + 1e-9
    assert np.abs(res.u[:, 1]).max() <= rob.omega_max + 1e-9
    # the point stays near the polyline (it cuts the corner by less than the carrot distance)
    dist = np.min(np.linalg.norm(p[:, None, :] - resample(path, 0.01)[None], axis=2), axis=1)
    assert dist.max() < 0.8


def test_follower_rejects_degenerate_paths():
    from cbfkit.scenes import RobotParams
    with pytest.raises(CbfkitError, match="path"):
        PathFollower(np.zeros((1, 2)), RobotParams())
    with pytest.raises(CbfkitError, match="carrot"):
        FollowerParams(carrot=0.0)
