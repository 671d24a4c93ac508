"""The centralized CBF-QP at scale (issue 12): k-d tree pruning and its bounds, the DAQP back
ends against OSQP and cvxpy, the O(N) stacked-unicycle g, no stdout redirection."""
import json
import os
import sys
from pathlib import Path

import numpy as np
import pytest

from cbfkit import multi_agent as ma
from cbfkit.dynamics import lookahead_point
from cbfkit.papers.amertet2025.scenes import FIELD8, benchmark_scene
from cbfkit.sim import _rk4

ROOT = Path(__file__).resolve().parents[1]


def _qp(scene, **kw):
    return ma.CentralizedCbfQp(scene.n, ma.obstacle_barriers(scene), scene.robot, scene.alpha,
                               scene.alpha_pair, scene.pair_distance, **kw)


def _closed_loop(scene, steps, solver, qp=None):
    """States, nominal inputs and QpSteps of a closed loop (RK4, 4 substeps)."""
    qp = qp or _qp(scene)
    n, a = scene.n, scene.robot.lookahead
    x = np.asarray(scene.starts, float).ravel()
    uni = ma.unicycles(n)
    out = []
    for _ in range(steps):
        S = x.reshape(n, 3)
        up = ma._nominal(scene, lookahead_point(S, a))
        st = qp.solve(S, up, solver=solver)
        assert st.status == "optimal"
        out.append((S.copy(), up, st))
        for _ in range(4):
            x = _rk4(uni, x, st.vw.ravel(), scene.dt / 4)
    return out, qp


def test_back_ends_agree_and_satisfy_every_unpruned_row():
    scene = benchmark_scene(30, seed=2)
    full = _qp(scene, prune=False)
    runs, _ = _closed_loop(scene, 8, "split")
    qps = {s: _qp(scene) for s in ("daqp", "split", "osqp", "auto")}
    for S, up, st in runs:
        ref = qps["daqp"].solve(S, up, solver="daqp")
        assert np.max(full.row_violations(S, ref.u_p)) <= 1e-9
        for s, q in qps.items():
            r = q.solve(S, up, solver=s)
            assert r.status == "optimal"
            tol = 1e-4 if s == "osqp" else 1e-9
            np.testing.assert_allclose(r.u_p, ref.u_p, atol=tol)
            assert np.max(full.row_violations(S, r.u_p)) <= (1e-4 if s == "osqp" else 1e-9)
    cv = _qp(scene).solve(*runs[3][:2], solver="CLARABEL")
    np.testing.assert_allclose(cv.u_p, qps["daqp"].solve(*runs[3][:2], solver="daqp").u_p, atol=1e-4)


def test_split_uses_several_groups_and_matches_dense_daqp_to_round_off():
    scene = benchmark_scene(64, seed=5)
    runs, qp = _closed_loop(scene, 6, "split")
    dense = _qp(scene)
    for S, up, st in runs:
        assert st.solver in ("split", "u_ref")
        np.testing.assert_allclose(st.u_p, dense.solve(S, up, solver="daqp").u_p, atol=1e-9)


def test_kept_rows_are_complete_and_rebuilt_by_the_exact_rule():
    """At every step every pair within r_need (obstacle row within r_need_obs) is kept; at a
    rebuild the kept sets are exactly the brute-force rows within radius + buffer."""
    scene = benchmark_scene(40, seed=7)
    qp = _qp(scene, buffer=0.3)            # small buffer: several rebuilds in 40 steps
    rebuilds = [0]
    orig = qp._build

    def spy(pairs, obs):
        orig(pairs, obs)
        rebuilds[0] += 1
    qp._build = spy
    runs, _ = _closed_loop(scene, 40, "auto", qp)
    assert rebuilds[0] >= 2
    for S, up, st in runs[-1:]:
        P = lookahead_point(S, scene.robot.lookahead)
        kept = {tuple(p) for p in qp.pairs.tolist()}
        for i, k in qp.all_pairs.tolist():
            if np.linalg.norm(P[i] - P[k]) < qp.r_need:
                assert (i, k) in kept
        kept_o = {tuple(o) for o in qp.obs.tolist()}
        for i, j in qp.all_obs.tolist():
            if np.linalg.norm(P[i] - qp._centers[j]) < qp.r_need_obs[j]:
                assert (i, j) in kept_o
    # a fresh selection equals the brute-force rule of the previous implementation
    S = runs[-1][0]
    q2 = _qp(scene)
    q2._select_pairs(S)
    P = lookahead_point(S, scene.robot.lookahead)
    d = np.linalg.norm(P[q2.all_pairs[:, 0]] - P[q2.all_pairs[:, 1]], axis=1)
    np.testing.assert_array_equal(q2.pairs, q2.all_pairs[d < q2.r_need + q2.buffer])
    do = np.linalg.norm(P[q2.all_obs[:, 0]] - q2._centers[q2.all_obs[:, 1]], axis=1)
    np.testing.assert_array_equal(q2.obs, q2.all_obs[do < q2.r_need_obs[q2.all_obs[:, 1]] + q2.buffer])


@pytest.mark.parametrize("alpha", [1.0, 5.0, 19.0])
def test_an_excluded_pair_cannot_become_unsafe_within_a_step(alpha):
    """The docstring's bound: over one period, ||d|| >= r_need - 2 u_max dt
    >= D + 2 u_max (1/alpha_pair - dt) > D, here under the worst admissible inputs
    (full speed, full turn rate, towards each other), integrated finely."""
    rob = FIELD8.robot
    dt = 0.05
    D = FIELD8.pair_distance
    q = ma.CentralizedCbfQp(2, [], rob, 1.0, alpha, D)
    u = q.u_max
    assert alpha * dt <= 1
    bound = q.r_need - 2 * u * dt
    assert bound >= D + 2 * u * (1 / alpha - dt) - 1e-12 and bound > D
    uni = ma.unicycles(2)
    rng = np.random.default_rng(alpha.__hash__() % 2**32)
    worst = np.inf
    for _ in range(200):
        ang = rng.uniform(-np.pi, np.pi)
        th = rng.uniform(-np.pi, np.pi, 2)
        x = np.array([0.0, 0.0, th[0], 0.0, 0.0, th[1]])
        x[3:5] = lookahead_point(x[:3], rob.lookahead) + q.r_need * np.array([np.cos(ang), np.sin(ang)]) \
            - rob.lookahead * np.array([np.cos(th[1]), np.sin(th[1])])
        P = lookahead_point(x.reshape(2, 3), rob.lookahead)
        assert np.isclose(np.linalg.norm(P[0] - P[1]), q.r_need)
        w = rng.choice([-1.0, 1.0], 2) * rob.omega_max
        v = np.array([rob.v_max, rob.v_max]) * rng.uniform(0.5, 1.0, 2)
        for _ in range(100):
            x = _rk4(uni, x, np.array([v[0], w[0], v[1], w[1]]), dt / 100)
            P = lookahead_point(x.reshape(2, 3), rob.lookahead)
            worst = min(worst, float(np.linalg.norm(P[0] - P[1])))
    assert worst >= bound - 1e-9


def test_an_excluded_obstacle_row_stays_safe_within_a_step():
    scene = benchmark_scene(9, seed=1)
    q = _qp(scene)
    dt = scene.dt
    assert q.alpha * dt <= 1
    for j, b in enumerate(q.barriers):
        lam = np.linalg.eigvalsh(b.Em)
        s_min = q.r_need_obs[j] - q.u_max * dt               # a point moves <= u_max dt
        assert lam.min() * s_min ** 2 - b.rho ** 2 > 0          # h_j >= lmin s^2 - rho^2 > 0
        t = np.linspace(0, 2 * np.pi, 721)
        ring = b.c + s_min * np.column_stack([np.cos(t), np.sin(t)])
        assert b.value(ring).min() > 0


def test_stacked_g_is_linear_and_equals_the_dense_matrix_bitwise():
    n = 7
    rng = np.random.default_rng(3)
    x = rng.normal(size=3 * n)
    u = rng.normal(size=2 * n)
    G = ma.unicycles(n).g(x)
    assert not isinstance(G, np.ndarray)              # the old g built a dense (3n, 2n) array
    dense = np.zeros((3 * n, 2 * n))
    i = np.arange(n)
    dense[3 * i, 2 * i] = np.cos(x[2::3]); dense[3 * i + 1, 2 * i] = np.sin(x[2::3]); dense[3 * i + 2, 2 * i + 1] = 1.0
    np.testing.assert_array_equal(np.asarray(G), dense)
    np.testing.assert_array_equal(G @ u, dense @ u)
    from cbfkit.errors import CbfkitError
    with pytest.raises(CbfkitError, match="shape"):
        G @ u[:-1]


def test_no_stdout_redirection(monkeypatch, capsys):
    """The old solve swapped sys.stdout and file descriptor 1 around every OSQP call."""
    calls = []
    stdout = sys.stdout
    real_dup2 = os.dup2
    for solver in ("osqp", "auto"):
        with monkeypatch.context() as m:
            m.setattr(os, "dup2", lambda *a: calls.append(a) or real_dup2(*a))
            res = ma.run(FIELD8, solver=solver, t_final=3.0)
            assert sys.stdout is stdout
        assert res.completed
    assert calls == []
    assert capsys.readouterr().out == ""


def test_feasible_nominal_is_returned_exactly():
    scene = benchmark_scene(4, seed=0)
    qp = _qp(scene)
    S = np.asarray(scene.starts, float)
    up = np.zeros((scene.n, 2)) + 1e-3 * np.column_stack([np.cos(S[:, 2]), np.sin(S[:, 2])])
    for solver in ("osqp", "daqp", "split"):
        st = qp.solve(S, up, solver=solver)
        assert st.solver == "u_ref" and np.array_equal(st.u_p, up)   # old: OSQP's unpolished iterate


def test_large_team_never_builds_all_pairs():
    scene = benchmark_scene(1500, seed=0)
    qp = _qp(scene)
    S = np.asarray(scene.starts, float)
    st = qp.solve(S, ma._nominal(scene, lookahead_point(S, scene.robot.lookahead)), solver="auto")
    assert st.status == "optimal" and st.solver == "split"
    assert qp._all_pairs is None and qp._all_obs is None     # old: all C(N,2) pairs every step
    assert st.h.shape == (1500 * len(scene.obstacles) + 1500 * 1499 // 2,)


def test_auto_without_daqp_uses_osqp(monkeypatch):
    monkeypatch.setattr(ma, "_has_daqp", lambda: False)
    runs, _ = _closed_loop(benchmark_scene(6), 3, "auto")
    assert {st.solver for _, _, st in runs} <= {"osqp", "u_ref"}


def test_bench_script_writes_records(tmp_path):
    sys.path.insert(0, str(ROOT / "scripts"))
    try:
        import bench_multi_agent as bench
    finally:
        sys.path.pop(0)
    out = tmp_path / "m.json"
    bench.main(["--n", "10", "100", "--steps", "3", "--no-robotarium", "--out", str(out)])
    recs = json.loads(out.read_text())
    assert [r["details"]["n"] for r in recs] == [10, 100]
    for r in recs:
        assert {"name", "ours", "baseline", "unit", "ratio", "target", "met"} <= set(r)
        assert r["violations"] == 0 and r["baseline"] is None and r["ratio"] is None
    assert recs[1]["target"] == 3.0 and recs[0]["target"] is None and recs[0]["met"] is None
    with pytest.raises(SystemExit):
        bench.main(["--n", "10", "--steps", "1", "--no-robotarium", "--out", str(out)])
