"""One QP entry point and one status vocabulary (issue 10).

Only :mod:`cbfkit.qp` talks to DAQP and to cvxpy's ``Problem.solve`` (through
:func:`cbfkit.qp.daqp_solve` and :func:`cbfkit.qp.cvxpy_solve`), so every QP path shares one
acceptance rule (:func:`cbfkit.qp.satisfies_rows`) and one status vocabulary
(:mod:`cbfkit.status`); back-end codes go into a message, never into a status.
"""
from __future__ import annotations

import ast
import re
from pathlib import Path

import numpy as np
import pytest

import cbfkit
from cbfkit import qp
from cbfkit.status import INFEASIBLE, OPTIMAL, SOLVE_STATUSES, SOLVER_ERROR

LIB = Path(cbfkit.__file__).parent
SOURCES = sorted(p for p in LIB.rglob("*.py") if p.name != "qp.py" or p.parent != LIB)


def _calls(tree):
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr == "solve":
            yield node


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(LIB)))
def test_no_module_but_qp_calls_daqp_or_cvxpy_solve(path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            names = [a.name for a in node.names] + ([node.module] if isinstance(node, ast.ImportFrom) else [])
            assert "daqp" not in names, f"{path.name}:{node.lineno} imports daqp (use qp.daqp_solve)"
    for call in _calls(tree):
        owner = call.func.value
        assert not (isinstance(owner, ast.Name) and owner.id == "daqp"), \
            f"{path.name}:{call.lineno} calls daqp.solve (use qp.daqp_solve)"
        # a cvxpy problem: cp.Problem(...).solve, or a name/attribute holding one (prob, self.prob)
        name = (owner.id if isinstance(owner, ast.Name) else owner.attr if isinstance(owner, ast.Attribute)
                else owner.func.attr if isinstance(owner, ast.Call) and isinstance(owner.func, ast.Attribute)
                else "")
        assert "prob" not in name.lower(), \
            f"{path.name}:{call.lineno} calls a cvxpy Problem.solve (use qp.cvxpy_solve)"


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(LIB)))
def test_no_backend_code_in_a_status(path):
    """No status built from a back end's code ("clarabel_<status>", "solver_error: osqp ...")."""
    src = path.read_text()
    assert not re.search(r"""["']clarabel_|\{SOLVER_ERROR\}:|["']solver_error: """, src), path.name


def test_daqp_solve_statuses_and_acceptance():
    H, f = np.eye(2), -np.array([1.0, 1.0])
    A = np.array([[-1.0, 0.0]]); inf = np.array([1e30])
    st, x, lam, msg = qp.daqp_solve(H, f, A, inf, np.array([-0.5]))       # u_0 <= 0.5
    assert st == OPTIMAL and msg == "" and np.allclose(x, [0.5, 1.0]) and lam[0] < 0
    A2 = np.array([[1.0, 0.0], [-1.0, 0.0]])
    st, x, lam, msg = qp.daqp_solve(H, f, A2, np.full(2, 1e30), np.array([1.0, 0.0]))   # u0 >= 1, u0 <= 0
    assert st == INFEASIBLE and x is None and "exit flag -1" in msg
    # simple bounds first (DAQP's layout): 0 <= u_0 <= 0.25
    st, x, _, _ = qp.daqp_solve(H, f, np.zeros((0, 2)), np.array([0.25]), np.array([0.0]))
    assert st == OPTIMAL and np.allclose(x, [0.25, 1.0])


def test_daqp_solve_rejects_a_point_that_violates_a_row(monkeypatch):
    """The acceptance rule: a point beyond satisfies_rows' tolerance is a solver_error."""
    daqp = pytest.importorskip("daqp")
    monkeypatch.setattr(daqp, "solve", lambda *a, **k: (np.array([0.4, 1.0]), 0.0, 1, {"lam": np.zeros(1)}))
    st, x, _, msg = qp.daqp_solve(np.eye(2), -np.ones(2), np.array([[1.0, 0.0]]), np.array([1e30]),
                                  np.array([0.5]), u_ref=np.ones(2))
    assert st == SOLVER_ERROR and x is None and "violates" in msg
    st, x, _, _ = qp.daqp_solve(np.eye(2), -np.ones(2), np.array([[1.0, 0.0]]), np.array([1e30]),
                                np.array([0.5]), check=False)
    assert st == OPTIMAL                       # the caller checks its final point itself


def test_cvxpy_solve_maps_cvxpy_statuses():
    cp = pytest.importorskip("cvxpy")
    u = cp.Variable(1)
    st, msg = qp.cvxpy_solve(cp.Problem(cp.Minimize(cp.sum_squares(u)), [u >= 1, u <= 0]), "CLARABEL")
    assert st == INFEASIBLE and "infeasible" in msg
    st, msg = qp.cvxpy_solve(cp.Problem(cp.Minimize(cp.sum_squares(u - 2)), [u <= 1]), "CLARABEL")
    assert st == OPTIMAL and abs(u.value[0] - 1) < 1e-6


def _four_robots():
    from cbfkit import multi_agent as ma
    from cbfkit.papers.amertet2025.scenes import benchmark_scene

    scn = benchmark_scene(4)
    q = ma.CentralizedCbfQp(scn.n, ma.obstacle_barriers(scn), scn.robot, scn.alpha, scn.alpha_pair,
                            scn.pair_distance)
    return ma, q, np.array(scn.starts, float), np.full((scn.n, 2), 5.0)   # u_ref breaks the bounds


@pytest.mark.parametrize("solver", ["daqp", "split", "osqp"])
def test_multi_robot_failure_status_is_vocabulary(solver, monkeypatch):
    """Every attempt refused: the step's status is "solver_error" (was "optimal" for a DAQP point
    that _accept refused, and f"solver_error: osqp ..." strings), the verdicts are in the message."""
    ma, q, S, up_ref = _four_robots()
    assert q.solve(S, up_ref, solver=solver).status == OPTIMAL
    monkeypatch.setattr(ma.CentralizedCbfQp, "_accept", lambda self, *a: False)
    monkeypatch.setattr(ma, "cbf_qp", lambda *a, **k: qp.FilterResult(None, SOLVER_ERROR))
    st = q.solve(S, up_ref, solver=solver)
    assert st.status == SOLVER_ERROR and st.u_p is None
    assert "osqp solution violates a row" in st.message and "cvxpy CLARABEL: solver_error" in st.message
    if solver != "osqp":
        assert st.message.startswith(f"{solver}: daqp point violates a row")


def test_multi_robot_daqp_verdict_in_message(monkeypatch):
    """DAQP's exit flag goes to the message; a certified infeasibility stays "infeasible"."""
    ma, q, S, up_ref = _four_robots()
    monkeypatch.setattr(ma, "daqp_solve", lambda *a, **k: (INFEASIBLE, None, None, "daqp exit flag -1"))
    monkeypatch.setattr(ma.CentralizedCbfQp, "_accept", lambda self, *a: False)
    monkeypatch.setattr(ma, "cbf_qp", lambda *a, **k: qp.FilterResult(None, SOLVER_ERROR))
    st = q.solve(S, up_ref, solver="daqp")
    assert st.status == INFEASIBLE and st.message.startswith("daqp: daqp exit flag -1")


@pytest.mark.parametrize("code, status", [("MaxIterations", SOLVER_ERROR), ("PrimalInfeasible", INFEASIBLE)])
def test_ampc_failure_status_is_vocabulary(code, status, monkeypatch):
    """Clarabel's own code goes to AdaptiveMPC.messages (was the status "clarabel_<code>")."""
    clarabel = pytest.importorskip("clarabel")
    from cbfkit.mpc.adaptive import AdaptiveMPC, AMPCParams
    from cbfkit.barriers import disk

    class Failed:
        def __init__(self, *a):
            pass

        def solve(self):
            return type("Sol", (), {"status": code, "x": None})()

    mpc = AdaptiveMPC([3.0, 0.0], [disk([1.5, 0.0], 0.3)], AMPCParams())
    assert mpc(0.0, np.zeros(3)).status == OPTIMAL
    monkeypatch.setattr(clarabel, "DefaultSolver", Failed)
    step = mpc(0.1, np.zeros(3))
    assert step.status == status and step.u is None and mpc.messages == [f"clarabel {code}"]


def test_multi_robot_acceptance_is_satisfies_rows():
    """CentralizedCbfQp._accept (sparse products) is qp.satisfies_rows (rtol = tol, atol = u_max) on
    the kept rows: one acceptance rule for the DAQP, split and OSQP back ends."""
    ma, q, S, up_ref = _four_robots()
    st = q.solve(S, up_ref, solver="daqp")
    vals, lo, hi, _ = q._kept_rows(S)
    A = q._A_acc.copy()
    A.data = np.concatenate([vals, -vals[q._inp_entries]])[q._perm_acc]
    b = np.concatenate([lo, -hi[q._n_cbf:]])
    rng = np.random.default_rng(3)
    seen = set()
    for scale in (0.0, 1e-12, 1e-10, 1e-8, 1e-6, 1e-3, 1e-1):
        for _ in range(20):
            x = st.u_p.ravel() + scale * rng.normal(size=st.u_p.size)
            for tol in (1e-9, 1e-4):
                got = q._accept(x, vals, lo, hi, up_ref, tol)
                assert got == qp.satisfies_rows(x, A, b, u_ref=up_ref.ravel(), rtol=tol, atol=q.u_max)
                seen.add(got)
    assert seen == {True, False}
