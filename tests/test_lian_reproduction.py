"""Paper B reproduction mode: bit-exact published rows (the quickest ones), conventions, errors."""
from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from cbfkit.errors import CbfkitError
from cbfkit.papers.lian2024 import audit as exp
from cbfkit.papers.lian2024.published_mpc import SUCCESS_STATUSES, build_paper_nlp, run_paper_mpc
from cbfkit.papers.lian2024.scenario import CASE1, CASE2, PAPER_ROWS
from cbfkit.scenes import MovingDisk

# Quickest rows that still cover each code path: case I MPC-DC (with infeasible solves),
# case I MPC-CBF, and case II MPC-DC N = 8, which only matches with the public code's
# expression graph (one MX node per coordinate in h).
QUICK = (0, 5, 9)


@pytest.fixture(scope="module")
def runs():
    return {j: run_paper_mpc(exp.scenario(PAPER_ROWS[j][1]), *PAPER_ROWS[j][2:5]) for j in QUICK}


@pytest.mark.parametrize("j", QUICK)
def test_published_row_bit_exact(runs, j):
    _, _, _, _, _, t_pub, c_pub, _ = PAPER_ROWS[j]
    r = runs[j]
    assert r.steps == round(t_pub / 0.1)
    assert round(r.time_s, 1) == t_pub
    assert float(f"{r.total_cost:.6g}") == c_pub


def test_stop_test_on_solution_x0(runs):
    """Stop when ||X_0 - x_g|| <= 0.1 for the solve's X_0 = x[T-1]: one solve after the goal region."""
    r = runs[0]
    goal = np.array(CASE1.goal)
    T = r.steps
    assert r.x.shape == (T + 1, 4) and r.u.shape == (T, 2)
    np.testing.assert_array_equal(r.x[0], CASE1.start)
    assert np.linalg.norm(r.x[T - 1] - goal) <= 0.1
    assert np.linalg.norm(r.x[T - 2] - goal) > 0.1
    assert r.time_s == pytest.approx(T * 0.1)
    assert len(r.statuses) == T == len(r.solve_time_s) == len(r.step_status)
    assert r.completed


def test_infeasible_solves_break_the_model(runs):
    """After an infeasible solve the applied X_1 is not A x + B u: the audit must flag it."""
    r = runs[0]
    d = exp.model_defect(r)
    failed = np.array([s not in SUCCESS_STATUSES for s in r.statuses])
    assert d[failed].max() > 0.1 and d[~failed].max() < 1e-6
    t, cs, _ = exp.intersample_clearance(r, CASE1, n_sub=5)
    assert np.isnan(cs).sum() == 5 * failed.sum()


def test_solver_failures_are_explicit(runs):
    """Row I/N=5 has infeasible solves; the loop goes on (as published) but the status says so."""
    r = runs[0]
    assert r.n_failed > 0
    assert r.status == "completed"           # the loop goes on: failures are in the message
    assert "solver_failures" in r.message and "Infeasible_Problem_Detected" in r.message
    assert r.step_status.count("infeasible") == r.n_failed     # per solve, in the vocabulary
    assert runs[5].status == "completed" and runs[5].message == "" and all(s in SUCCESS_STATUSES for s in runs[5].statuses)


def test_applied_state_is_solution_x1(runs):
    """x[i] is the X_1 of solve i, which obeys the model x[i] = A x[i-1] + B u[i-1] (to IPOPT tol)."""
    r = runs[5]
    A = np.array([[1, 0, .1, 0], [0, 1, 0, .1], [0, 0, 1, 0], [0, 0, 0, 1]])
    B = np.array([[.005, 0], [0, .005], [.1, 0], [0, .1]])
    pred = r.x[:-1] @ A.T + r.u @ B.T
    assert np.abs(pred - r.x[1:]).max() < 1e-6
    assert np.abs(r.u).max() <= 2 + 1e-6


def test_moving_obstacle_formula():
    m = MovingDisk()
    for i in range(0, 200):
        q = i % 40
        x = 7 + 2 * q / 20 if q <= 20 else 9 - 2 * (q - 20) / 20
        assert m.center(i) == (x, 6.0)
    assert m.center(0) == (7.0, 6.0) and m.center(20) == (9.0, 6.0) and m.center(40) == (7.0, 6.0)
    # 1 m/s: 0.1 m per 0.1 s step
    steps = np.diff([m.center(i)[0] for i in range(41)])
    np.testing.assert_allclose(np.abs(steps), 0.1)


def test_moving_centres_convention(runs):
    r = runs[9]
    assert r.moving_centers.shape == (r.steps + 1, 2)
    for i in (0, 1, 17, r.steps):
        assert tuple(r.moving_centers[i]) == CASE2.moving.center(i)


def test_constraint_rows_order_and_bounds():
    nlp, lbg, ubg = build_paper_nlp(CASE2, "mpc_cbf", 3, 0.5, np.zeros(4), 1)
    assert nlp["g"].shape[0] == 4 + 3 * (4 + 2) + 2 * 3 == len(lbg) == len(ubg)
    assert nlp["x"].shape[0] == 4 * 4 + 2 * 3
    assert lbg[4:10] == [0, 0, 0, 0, 0, 0] and ubg[8] == ubg[9] == float("inf")
    assert lbg[-6:] == [-2] * 6 and ubg[-6:] == [2] * 6
    # h uses one MX node per coordinate (shared by both factors), as the public code does
    g = str(build_paper_nlp(CASE1, "mpc_dc", 2, None, np.zeros(4), 1)[0]["g"])
    assert "@1=X[0]" in g and "((@1-5)*(@1-5))" in g


@pytest.mark.parametrize("kw, name", [
    (dict(method="mpc_dc", N=0, gamma=None), "N"),
    (dict(method="mpc_dc", N=2.5, gamma=None), "N"),
    (dict(method="mpc_cbf", N=10, gamma=0.0), "gamma"),
    (dict(method="mpc_cbf", N=10, gamma=1.5), "gamma"),
    (dict(method="mpc_cbf", N=10, gamma=None), "gamma"),
    (dict(method="mpc_dc", N=5, gamma=0.5), "gamma"),
    (dict(method="qp", N=5, gamma=None), "method"),
])
def test_bad_input(kw, name):
    with pytest.raises(CbfkitError, match=name):
        run_paper_mpc(CASE1, **kw)


def test_start_inside_obstacle():
    with pytest.raises(CbfkitError, match="scn.start"):
        run_paper_mpc(dataclasses.replace(CASE1, start=(5.0, 4.0, 0.0, 0.0)), "mpc_dc", 5)
    with pytest.raises(CbfkitError, match="moving"):
        run_paper_mpc(dataclasses.replace(CASE2, start=(7.2, 6.5, 0.0, 0.0)), "mpc_dc", 5)


def test_json_rows_and_csv(runs, tmp_path):
    sel = [(PAPER_ROWS[j], runs[j]) for j in (0, 9)]
    out = exp.rows_from_runs(sel, save_trajectories=str(tmp_path))
    keys = {"table", "case", "method", "N", "gamma", "steps", "time_s", "total_cost",
            "min_clearance_static", "min_clearance_moving", "verdict", "paper"}
    for r in out:
        assert keys <= set(r) and {"time_s", "total_cost", "verdict"} == set(r["paper"])
        json.dumps(r)
        assert r["matches_paper"]
    assert out[0]["min_clearance_moving"] is None and out[1]["min_clearance_moving"] is not None
    assert out[0]["gamma"] is None
    f = tmp_path / "case2_mpc_dc_N8.csv"
    lines = f.read_text().splitlines()
    assert lines[0] == "t,x,y,vx,vy,ux,uy,static_cx,static_cy,moving_cx,moving_cy"
    first = [float(v) for v in lines[1].split(",")]
    assert first[:5] == [0.0, 0.0, 0.0, 0.0, 0.0] and first[-2:] == [7.0, 6.0]
    assert len(lines) == 1 + runs[9].steps + 1
    assert (tmp_path / "case1_mpc_dc_N5.csv").exists()
    assert exp.trajectory_name(2, "mpc_cbf", 10, 0.7) == "case2_mpc_cbf_N10_gamma0.7.csv"


def test_code_cbf_row_is_not_translation_invariant():
    """Published row = linearised DCBF row + 2(p-c).p; moving the scene by d adds 2(p-c).d."""
    rng = np.random.default_rng(0)
    for _ in range(50):
        p, pn, c, d = (rng.normal(size=2) * 5 for _ in range(4))
        g = rng.uniform(0.1, 1.0)
        base = exp.code_cbf_row(p, pn, c, 2.5, g)
        moved = exp.code_cbf_row(p + d, pn + d, c + d, 2.5, g)
        assert moved - base == pytest.approx(2 * (p - c) @ d, abs=1e-9 * (1 + abs(base)))
        assert exp.dcbf_row(p + d, pn + d, c + d, 2.5, g) == pytest.approx(exp.dcbf_row(p, pn, c, 2.5, g), abs=1e-8)
        lin = 2 * (p - c) @ (pn - p) + g * ((p - c) @ (p - c) - 2.5 ** 2)
        assert base == pytest.approx(lin + 2 * (p - c) @ p, abs=1e-8)


def test_translated_scene_and_animation_centre():
    s = exp.translated(CASE2, (-5.0, 2.0))
    assert s.start[:2] == (-5.0, 2.0) and s.goal[:2] == (5.0, 12.0)
    assert (s.static.cx, s.static.cy) == (-3.0, 6.0)
    assert s.moving.center(7) == (CASE2.moving.center(7)[0] - 5.0, 8.0)
    from cbfkit.papers.lian2024.scenario import animation_center
    xs = [animation_center(f)[0] for f in range(21)]
    assert xs[0] == 7 and xs[10] == 9 and xs[20] == 7
    np.testing.assert_allclose(np.abs(np.diff(xs)), 0.2)   # 2 m/s at 10 fps: twice the simulation


def test_intersample_path_hits_samples(runs):
    r = runs[5]
    t, P = exp.intersample_path(r, 0.1, 10)
    np.testing.assert_allclose(P[::10], r.x[:, :2], atol=1e-6)   # X_1 = A X_0 + B U_0 to IPOPT tol
    assert t[-1] == pytest.approx(r.steps * 0.1)


def test_case1_mpc_cbf_clears_more_the_smaller_gamma():
    """Paper B, case I: "the smaller the value of gamma, the further it will be from the obstacle".

    Table II's four rows (N = 10, gamma = 0.2, 0.5, 0.7, 0.9): every run stays clear of the
    static disc, and the minimum clearance decreases strictly as gamma grows.
    """
    rows = [j for j, r in enumerate(PAPER_ROWS) if r[0] == "II"]
    clear = []
    for j in rows:
        run = run_paper_mpc(CASE1, *PAPER_ROWS[j][2:5])
        clear.append(float(exp.clearances(run, CASE1)[0].min()))
    assert [PAPER_ROWS[j][4] for j in rows] == [0.2, 0.5, 0.7, 0.9]
    assert min(clear) > 0.5, clear
    assert all(np.diff(clear) < 0), clear


def test_case1_mpc_dc_touches_the_obstacle(runs):
    """Paper B, case I, Table I "Barely" (N = 5): the sampled states ride the inflated boundary
    (touching, |clearance| <= 1e-3 m) and the path between samples dips inside it."""
    r = runs[0]
    assert PAPER_ROWS[0][:4] == ("I", 1, "mpc_dc", 5)
    assert abs(exp.clearances(r, CASE1)[0].min()) <= 1e-3
    _, cont, _ = exp.intersample_clearance(r, CASE1)
    assert np.nanmin(cont) < 0


def test_sensitivity_table_is_package_data_found_from_any_directory(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)          # chapter 2 on Colab runs far from the repository
    path = exp.sensitivity_csv()
    assert path.is_file() and path.parent.name == "data" and path.parent.parent.name == "cbfkit"
    assert path.read_text().startswith("# produced by `make sensitivity`")
