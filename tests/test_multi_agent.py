"""Centralized CBF-QP for N unicycles (cbfkit.multi_agent, paper A section 3.1)."""
from dataclasses import replace

import numpy as np
import pytest

from cbfkit import multi_agent as ma
from cbfkit.dynamics import lookahead_point, unicycle
from cbfkit.errors import CbfkitError
from cbfkit.papers.amertet2025.scenes import FIELD8, benchmark_scene
from cbfkit.papers.chapters.benchmarks import time_solvers
from cbfkit.scenes import EllipseObstacle


def _qp(scene, **kw):
    return ma.CentralizedCbfQp(scene.n, ma.obstacle_barriers(scene), scene.robot, scene.alpha,
                               scene.alpha_pair, scene.pair_distance, **kw)


def _random_safe_states(scene, rng, k):
    out = []
    bars = ma.obstacle_barriers(scene)
    while len(out) < k:
        S = np.asarray(scene.starts, float).copy()
        S[:, :2] += rng.normal(scale=0.5, size=(scene.n, 2))
        S[:, 2] = rng.uniform(-np.pi, np.pi, scene.n)
        P = lookahead_point(S, scene.robot.lookahead)
        d = np.linalg.norm(P[:, None] - P[None], axis=-1) + np.eye(scene.n) * 1e9
        if d.min() > scene.pair_distance and all(b.value(P).min() > 0 for b in bars):
            out.append(S)
    return out


def test_stacked_unicycles_match_single():
    sysN = ma.unicycles(3)
    x = np.array([0.1, 0.2, 0.3, -1.0, 2.0, -2.5, 4.0, 0.0, 1.0])
    u = np.array([0.5, 0.1, -0.2, 0.3, 1.0, -1.0])
    one = unicycle()
    ref = np.concatenate([one(x[3 * i:3 * i + 3], u[2 * i:2 * i + 2]) for i in range(3)])
    assert np.allclose(sysN(x, u), ref)


def test_osqp_matches_cvxpy_and_satisfies_all_rows():
    rng = np.random.default_rng(0)
    scene = benchmark_scene(6, seed=1)
    qp_full = _qp(scene, prune=False)
    qp = _qp(scene)
    for S in _random_safe_states(scene, rng, 6):
        up_ref = rng.uniform(-1, 1, (scene.n, 2))
        a = qp.solve(S, up_ref)
        b = qp.solve(S, up_ref, solver="CLARABEL")
        c = qp_full.solve(S, up_ref)               # unpruned: same solution
        assert a.status == b.status == c.status == "optimal"
        assert np.allclose(a.u_p, b.u_p, atol=1e-4)
        assert np.allclose(a.u_p, c.u_p, atol=1e-4)
        A, bb, _ = qp_full.dense_rows(S)            # all rows, all pairs
        assert np.all(A @ a.u_p.ravel() >= bb - 1e-4)


def test_pruned_rows_are_redundant():
    """A dropped pair row holds for every admissible input: alpha h >= 4 ||d|| u_max."""
    scene = benchmark_scene(30, seed=3)
    qp = _qp(scene)
    S = np.asarray(scene.starts, float)
    qp._select_pairs(S)
    assert 0 < len(qp.pairs) < len(qp.all_pairs)
    P = lookahead_point(S, scene.robot.lookahead)
    kept = {tuple(p) for p in qp.pairs.tolist()}
    for i, k in qp.all_pairs.tolist():
        if (i, k) not in kept:
            d = np.linalg.norm(P[i] - P[k])
            assert qp.alpha_pair * (d * d - qp.D ** 2) >= 4 * d * qp.u_max
    # obstacle rows: dropped ones satisfy alpha h >= ||grad h|| u_max
    assert 0 < len(qp.obs) < len(qp.all_obs)
    kept_o = {tuple(o) for o in qp.obs.tolist()}
    for i, j in qp.all_obs.tolist():
        if (i, j) not in kept_o:
            b = qp.barriers[j]
            assert qp.alpha * b.value(P[i]) >= np.linalg.norm(b.grad(P[i])) * qp.u_max


def test_field8_zero_violations_all_goals():
    res = ma.run(FIELD8)
    s = ma.summary(FIELD8, res)
    assert res.completed and s["violations"] == 0
    assert s["min_pair_clearance_m"] > 0 and s["min_obstacle_clearance_m"] > 0
    assert s["min_h"] >= -1e-6
    assert s["goals_reached"] == FIELD8.n
    rob = FIELD8.robot
    v, w = res.u[:, 0::2], res.u[:, 1::2]
    assert v.min() >= rob.v_min - 1e-4 and v.max() <= rob.v_max + 1e-4
    assert np.abs(w).max() <= rob.omega_max + 1e-3


@pytest.mark.parametrize("edit, eq", [
    (lambda s: replace(s, starts=((-2.0, -2.3, 0.0),) + s.starts[1:]), "start/obstacle"),
    (lambda s: replace(s, starts=((-7.1, -1.5, 0.0),) + s.starts[1:]), "eq. 4"),
    (lambda s: replace(s, goals=((2.0, 2.0),) + s.goals[1:]), "eq. 5"),
    (lambda s: replace(s, goals=((6.5, -1.3),) + s.goals[1:]), "eq. 6"),
    (lambda s: replace(s, obstacles=s.obstacles + (EllipseObstacle((5.0, 3.0), (0.3, 0.2)),)), "eq. 7"),
])
def test_deployment_violations_raise(edit, eq):
    ma.check_deployment(FIELD8)                     # the scene itself is fine
    bad = edit(FIELD8)
    with pytest.raises(CbfkitError, match=eq):
        ma.check_deployment(bad)
    msgs = ma.deployment_violations(bad, straight_lines=(eq == "eq. 7"))
    assert msgs and all(m.startswith(eq) for m in msgs)


def test_eq7_optional():
    bad = replace(FIELD8, obstacles=FIELD8.obstacles + (EllipseObstacle((5.0, 3.0), (0.3, 0.2)),))
    ma.check_deployment(bad, straight_lines=False)
    ma.check_deployment(benchmark_scene(20), straight_lines=False)


def test_segment_min_h_matches_sampling():
    rng = np.random.default_rng(4)
    bars = ma.obstacle_barriers(FIELD8)
    s = np.linspace(0, 1, 2001)[:, None]
    for _ in range(30):
        b = bars[rng.integers(len(bars))]
        p0, p1 = rng.uniform(-4, 4, 2), rng.uniform(-4, 4, 2)
        dense = b.value(p0 + s * (p1 - p0)).min()
        assert ma._segment_min_h(b, p0, p1) <= dense + 1e-12
        assert ma._segment_min_h(b, p0, p1) >= dense - 1e-4


def test_ellipse_clearance_exact_cases():
    ob = EllipseObstacle((1.0, -2.0), (2.0, 0.5), 0.3)
    R = np.array([[np.cos(0.3), -np.sin(0.3)], [np.sin(0.3), np.cos(0.3)]])
    c = np.array(ob.center)
    assert np.isclose(ma.ellipse_clearance(ob, c + R @ [3.0, 0.0]), 1.0, atol=1e-9)   # beyond a tip
    assert np.isclose(ma.ellipse_clearance(ob, c + R @ [0.0, 1.25]), 0.75, atol=1e-9)
    assert ma.ellipse_clearance(ob, c) < 0
    disc = EllipseObstacle((0.0, 0.0), (1.0, 1.0))
    pts = np.random.default_rng(5).uniform(-3, 3, (200, 2))
    assert np.allclose(ma.ellipse_clearance(disc, pts), np.linalg.norm(pts, axis=1) - 1, atol=1e-9)
    # never more than the distance to any boundary sample
    t = np.linspace(0, 2 * np.pi, 50000)
    bd = c + (R @ np.vstack([2.0 * np.cos(t), 0.5 * np.sin(t)])).T
    for p in pts[:20] + c:
        dmin = np.linalg.norm(bd - p, axis=1).min()
        val = ma.ellipse_clearance(ob, p)
        if val > 0:
            assert val <= dmin + 1e-9 and val >= dmin - 1e-6


def test_time_solvers_runs_and_agrees():
    out = time_solvers(benchmark_scene(10), steps=4, cvxpy_steps=2)
    assert out["max_solution_diff"] < 1e-3
    assert np.isfinite(out["direct_ms"]) and np.isfinite(out["cvxpy_ms"])


def test_bad_scene_input():
    with pytest.raises(CbfkitError, match="same length"):
        replace(FIELD8, goals=FIELD8.goals[:-1])
    with pytest.raises(CbfkitError):
        replace(FIELD8, alpha_pair=0.0)
