"""cbfkit.sim.Trajectory, the one run result: every library run function returns it with a
status from cbfkit.status, and its derived properties mean what their docstrings say."""
import importlib
import inspect
import pkgutil
import pickle
import typing

import numpy as np
import pytest

import cbfkit

from cbfkit import Trajectory, disk, filtered_controller, make_safety_filter, simulate, single_integrator
from cbfkit.errors import CbfkitError
from cbfkit.sim import ControlStep
from cbfkit.status import RUN_STATUSES, SOLVE_STATUSES


# --------------------------------------------------------------------------- the entry points
def _simulate():
    robot = single_integrator(2)
    filt = make_safety_filter(robot, [disk((1.0, 0.0), 0.5)], alpha=1.0)
    return simulate(robot, filtered_controller(filt, lambda t, x: np.array([1.0, 0.0])), np.zeros(2), 1.0, 0.05)


def _wmr():
    from cbfkit import wmr
    from cbfkit.papers.amertet2025.scenes import S1

    return wmr.run(S1, t_final=1.0)


def _multi_agent():
    from cbfkit import multi_agent
    from cbfkit.papers.amertet2025.scenes import FIELD8

    return multi_agent.run(FIELD8, t_final=0.5)


def _dcbf():
    from cbfkit.mpc.dcbf import run_dcbf_mpc
    from cbfkit.papers.lian2024.scenario import CASE2

    return run_dcbf_mpc(CASE2, 5, 0.5, max_steps=6)


def _dcbf_infeasible():
    from cbfkit.mpc.dcbf import run_dcbf_mpc
    from cbfkit.papers.lian2024.scenario import CASE1

    return run_dcbf_mpc(CASE1, 5, 0.5)


def _hocbf():
    from cbfkit.hocbf import run_hocbf_qp
    from cbfkit.papers.lian2024.scenario import CASE2

    return run_hocbf_qp(CASE2, 1.0, 1.0, t_max=1.0)


ENTRY_POINTS = {"cbfkit.sim.simulate": _simulate, "cbfkit.wmr.run": _wmr, "cbfkit.multi_agent.run": _multi_agent,
                "cbfkit.mpc.dcbf.run_dcbf_mpc": _dcbf, "cbfkit.hocbf.run_hocbf_qp": _hocbf}
#: every library module (cbfkit.papers is the reproduction layer; cli and __main__ are front ends)
LIBRARY = sorted(m.name[len("cbfkit."):] for m in pkgutil.walk_packages(cbfkit.__path__, "cbfkit.")
                 if not m.name.startswith("cbfkit.papers") and m.name not in ("cbfkit.__main__", "cbfkit.cli"))


def test_every_run_function_is_tested():
    """Every library function annotated ``-> Trajectory`` is in ENTRY_POINTS (and vice versa)."""
    assert {"mpc.dcbf", "hocbf", "sim", "wmr", "multi_agent", "filters"} <= set(LIBRARY)
    found = set()
    for name in LIBRARY:
        mod = importlib.import_module(f"cbfkit.{name}")
        for fname, fn in inspect.getmembers(mod, inspect.isfunction):
            if fn.__module__ == mod.__name__ and "Trajectory" in str(inspect.signature(fn).return_annotation):
                found.add(f"{mod.__name__}.{fname}")
    assert found == set(ENTRY_POINTS)


@pytest.mark.parametrize("name", list(ENTRY_POINTS) + ["infeasible dcbf"])
def test_run_functions_return_a_trajectory(name):
    run = (ENTRY_POINTS.get(name) or _dcbf_infeasible)()
    assert type(run) is Trajectory
    assert run.status in RUN_STATUSES and set(run.step_status) <= set(SOLVE_STATUSES)
    T = len(run.u)
    assert run.t.shape == (T + 1,) and len(run.x) == T + 1 and run.u_ref.shape == run.u.shape
    assert run.h.ndim == 2 and len(run.h) == T + 1
    assert run.steps == T + (0 if run.step_status[-1:] in ((), ("optimal",)) else 1)
    assert run.completed == (run.status == "completed")
    assert isinstance(run.message, str) and (run.completed or run.status == "max_steps" or run.message)
    assert np.all(np.diff(run.t) > 0) and run.t[0] == 0.0
    if name == "infeasible dcbf":
        assert run.status == "infeasible" and run.step_status[-1] == "infeasible"
        assert "Infeasible" in run.message


def test_mpc_and_hocbf_info_entries():
    d, q = _dcbf(), _hocbf()
    for run in (d, q):
        assert run.clearance.shape == run.h.shape and run.centers.shape == (2, len(run.x), 2)
        assert run.time_s == pytest.approx(run.steps * 0.1)
    assert np.array_equal(d.u_ref, d.u)                    # an MPC has no separate nominal law
    assert {"total_cost", "gamma", "N", "solve_ms", "iterations"} <= set(d.info)
    assert len(d.solve_ms) == d.steps and d.gamma == 0.5 and d.N == 5
    assert q.psi1.shape == q.h.shape and q.a1 == 1.0


# --------------------------------------------------------------------------- derived properties
def _traj(h, u, u_ref, status="completed", **kw):
    u, u_ref, h = np.asarray(u, float), np.asarray(u_ref, float), np.asarray(h, float)
    T = len(u)
    return Trajectory(np.arange(T + 1) * 0.1, np.zeros((T + 1, 2)), u, u_ref, h, status,
                      ("optimal",) * T, **kw)


def test_derived_properties():
    r = _traj([[1.0], [0.5], [-0.25]], [[1, 0], [0, 0]], [[1, 0], [1, 0]])
    assert r.completed and r.steps == 2 and r.min_h == -0.25 and r.start_safe
    assert r.stalled                                       # the last input removed all of u_ref
    assert not _traj([[1.0], [0.5], [0.2]], [[1, 0], [0.5, 0]], [[1, 0], [1, 0]]).stalled
    assert not _traj([[-1.0], [0.5], [0.2]], [[1, 0], [1, 0]], [[1, 0], [1, 0]]).start_safe
    assert not _traj([[1.0], [1.0], [1.0]], [[0, 0], [0, 0]], [[0, 0], [0, 0]]).stalled    # u_ref = 0
    m = _traj([[1.0], [1.0], [1.0]], [[0, 0], [0, 0]], [[0, 0], [0, 0]], "max_steps")
    assert not m.completed
    empty = Trajectory(np.zeros(1), np.zeros((1, 2)), np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((1, 0)),
                       "completed")
    assert np.isnan(empty.min_h) and not empty.start_safe and not empty.stalled and empty.steps == 0


def test_info_is_read_only_and_reads_as_attributes():
    r = _traj([[1.0], [1.0]], [[1, 0]], [[1, 0]], info={"total_cost": 3.5, "gamma": 0.2})
    assert r.total_cost == r.info["total_cost"] == 3.5
    with pytest.raises(TypeError):
        r.info["gamma"] = 1.0
    with pytest.raises(AttributeError, match="no attribute or info entry 'N'"):
        r.N
    with pytest.raises(AttributeError):
        r.status = "max_steps"
    r2 = pickle.loads(pickle.dumps(r))                     # process pools, joblib
    assert r2.status == r.status and dict(r2.info) == dict(r.info) and np.array_equal(r2.h, r.h)
    assert "status='completed'" in repr(r) and "info=[total_cost, gamma]" in repr(r)


def test_status_outside_the_vocabulary_is_rejected():
    with pytest.raises(CbfkitError, match="status must be one of"):
        _traj([[1.0], [1.0]], [[1, 0]], [[1, 0]], status="ok")
    with pytest.raises(CbfkitError, match="info keys .'steps'. are names"):
        _traj([[1.0], [1.0]], [[1, 0]], [[1, 0]], info={"steps": 3})


def test_failed_controller_gives_the_solve_status_and_a_message():
    robot = single_integrator(1)
    calls = []

    def ctrl(t, x):
        calls.append(t)
        bad = len(calls) > 2
        return ControlStep(None if bad else np.ones(1), np.ones(1), np.ones(1),
                           "solver_error" if bad else "optimal")
    r = simulate(robot, ctrl, np.zeros(1), 1.0, 0.1, on_failure="stop")
    assert r.status == "solver_error" and r.step_status == ("optimal", "optimal", "solver_error")
    assert r.steps == 3 and len(r.u) == 2 and "t = 0.200 s" in r.message


def test_paper_run_status_is_in_the_vocabulary():
    """Paper B's reproduction run: "completed"/"max_steps"; failed solves go to the message."""
    from cbfkit.papers.lian2024.published_mpc import run_outcome

    assert run_outcome(("Solve_Succeeded",) * 2, True) == ("completed", ("optimal", "optimal"), "")
    status, steps, msg = run_outcome(("Solved_To_Acceptable_Level", "Infeasible_Problem_Detected",
                                      "Maximum_Iterations_Exceeded"), False)
    assert status == "max_steps" and steps == ("optimal_inaccurate", "infeasible", "solver_error")
    assert msg == ("solver_failures:2 (Infeasible_Problem_Detected, Maximum_Iterations_Exceeded); "
                   "goal not reached in 3 solves")


def test_paper_run_is_a_trajectory():
    pytest.importorskip("casadi")
    from cbfkit.papers.lian2024.audit import clearances
    from cbfkit.papers.lian2024.published_mpc import run_paper_mpc
    from cbfkit.papers.lian2024.scenario import CASE2

    r = run_paper_mpc(CASE2, "mpc_cbf", 5, 0.5, max_steps=4)
    assert type(r) is Trajectory and r.status == "max_steps" and r.steps == len(r.u) == 4
    cs, cm = clearances(r, CASE2)
    assert np.array_equal(r.clearance, np.column_stack([cs, cm])) and r.h.shape == (5, 2)
    assert np.all((r.h > 0) == (r.clearance > 0)) and r.moving_centers.shape == (5, 2)


def test_trajectory_is_the_top_level_run_type():
    import cbfkit

    assert "Trajectory" in cbfkit.__all__ and "SimResult" not in cbfkit.__all__
    assert not hasattr(cbfkit.sim, "SimResult")
    assert typing.get_type_hints(simulate)["return"] is Trajectory
