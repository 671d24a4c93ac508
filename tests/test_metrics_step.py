"""Step-response metrics of Tables 1-2 and the percentage arithmetic (chapter 9)."""
import numpy as np
import pytest

from cbfkit import CbfkitError
from cbfkit.metrics import (percent_change, progress_signal, settling_complement, step_response_metrics,
                            step_times)


def test_first_order_response_has_the_textbook_times():
    tau = 0.5
    t = np.linspace(0, 10, 20001)
    ts, tr = step_times(t, 1 - np.exp(-t / tau))
    assert tr == pytest.approx(tau * np.log(9), abs=1e-3)      # 10 % -> 90 %
    assert ts == pytest.approx(tau * np.log(50), abs=1e-3)     # 2 % band


def test_constant_speed_approach_has_linear_progress_times():
    d0, v = 10.0, 0.8
    t = np.linspace(0, 20, 4001)
    d = np.maximum(d0 - v * t, 0.0)
    y = progress_signal(d)
    ts, tr = step_times(t, y)
    assert tr == pytest.approx(0.8 * d0 / v, abs=0.01)
    assert ts == pytest.approx(0.98 * d0 / v, abs=0.01)


def test_a_response_that_never_arrives_gives_nan_not_an_exception():
    t = np.linspace(0, 5, 501)
    ts, tr = step_times(t, 0.5 * (1 - np.exp(-t)))
    assert np.isnan(ts) and np.isnan(tr)
    # reached 90 % but left the 2 % band at the end: settling undefined, rise defined
    y = np.minimum(t, 1.0) * 0.95
    ts, tr = step_times(t, y)
    assert np.isnan(ts) and tr == pytest.approx(0.8 / 0.95, abs=0.011)


def test_settling_complement_measures_the_decay_after_the_peak():
    t = np.linspace(0, 10, 1001)
    v = np.clip(t, 0, 1) * np.clip(8 - t, 0, 1)                 # ramp up, cruise, stop at t = 8
    y = settling_complement(v)
    assert np.all(y[t < 1.0] == 0.0)                            # accelerating: not settled
    ts, tr = step_times(t, y)
    assert ts == pytest.approx(8 - 0.02, abs=0.011)             # last time above 2 % of peak
    assert tr == pytest.approx(0.8, abs=0.011)                  # 90 % -> 10 % of the peak


def test_step_response_metrics_on_a_straight_run():
    dt = 0.05
    t = np.arange(0, 20 + dt / 2, dt)
    v = np.where(t[:-1] < 10.0, 0.8, 0.0)                       # 8 m at 0.8 m/s, then rest
    x = np.concatenate([[0.0], np.cumsum(v * dt)])
    P = np.column_stack([x, np.zeros_like(x)])
    u = np.column_stack([v, np.zeros_like(v)])
    m = step_response_metrics(t, P, (8.0, 0.0), u, u)
    assert m["position"]["error"] == pytest.approx(0.0, abs=1e-9)
    assert m["position"]["rise_s"] == pytest.approx(8.0, abs=dt)
    assert m["position"]["settling_s"] == pytest.approx(9.8, abs=dt)
    assert m["velocity"]["settling_s"] == pytest.approx(10.0, abs=dt)
    assert m["velocity"]["error"] == 0.0
    # J(t) = 0.64 t until t = 10: rises 10 % -> 90 % in 8 s, within 2 % at 9.8 s
    assert m["control"]["rise_s"] == pytest.approx(8.0, abs=dt)
    assert m["control"]["settling_s"] == pytest.approx(9.8, abs=dt)


def test_metric_inputs_are_checked():
    with pytest.raises(CbfkitError, match="d\\(0\\)"):
        progress_signal([0.0, 0.0])
    with pytest.raises(CbfkitError, match="peak"):
        settling_complement(np.zeros(5))
    with pytest.raises(CbfkitError, match="rise_limits"):
        step_times([0, 1, 2], [0, 1, 1], rise_limits=(0.9, 0.1))


def test_percent_change_reproduces_the_paper_columns_except_one_cell():
    from cbfkit.papers.amertet2025.experiments import paper_arithmetic

    rows = paper_arithmetic()
    assert len(rows) == 18
    bad = [r for r in rows if not r["consistent"]]
    # Table 2, position, steady-state error: (0.4 - 0.005) / 0.4 = 98.75 %, printed 98 %
    assert [(r["baseline"], r["signal"], r["metric"]) for r in bad] == [("AMPC", "position", "error")]
    assert bad[0]["recomputed_pct"] == pytest.approx(98.75)
    assert percent_change(0.98, 1.1) == pytest.approx(10.909, abs=1e-3)


def test_qp2d_cbf_controller_matches_the_shared_cvxpy_controller():
    """The CBF-QP rows solved by the planar enumeration give wmr.cbf_controller's trajectory."""
    from dataclasses import replace

    from cbfkit.papers.amertet2025.experiments import run_cbf_qp
    from cbfkit.papers.amertet2025.scenes import S1

    scn = replace(S1, t_final=6.0)                 # covers the obstacle encounter
    a = run_cbf_qp(scn).sim
    b = run_cbf_qp(scn, solver="CLARABEL").sim
    assert a.completed and b.completed
    np.testing.assert_allclose(a.x, b.x, atol=1e-5)
