"""Paper B's MPC-DC and MPC-CBF (Lian 2024), in *reproduction mode*.

``run_paper_mpc`` implements the published formulation exactly as its public code does
(lihanlian/simple-mpc-cbf), because these small nonconvex NLPs amplify round-off: the
order of the symbolic operations, not only the mathematics, decides a few of the
published rows. The facts it fixes (issue 3, section 1):

* double integrator, ``dt = 0.1``; decision vector ``[X_0..X_N, U_0..U_{N-1}]`` (CasADi
  ``MX`` symbols), IPOPT through ``nlpsol`` (``print_level 0``, ``print_time 0``, other
  options default), initial guess all zeros, a new solver built at every closed-loop step;
* constraint rows: ``X_0 - x_current = 0``; then for ``k = 0..N-1`` the four dynamics rows
  ``X_{k+1} - (A X_k + B U_k) = 0`` followed by the obstacle rows of step ``k`` (static, then
  moving); finally ``U`` itself as ``2N`` general rows with bounds ``[-u_max, u_max]``;
* cost (paper's eq. for ``J_k^*``, as coded): stage ``(X_k-x_g)'Q(X_k-x_g) + U_k'RU_k`` for
  ``k = 0..N-2`` and ``(X_{N-1}-x_g)'H(X_{N-1}-x_g)`` for ``k = N-1`` (``U_{N-1}``, ``X_N``
  carry no cost);
* obstacle (robot radius included) ``h(X) = (x-cx)^2 + (y-cy)^2 - (r + r_robot)^2``;
  MPC-DC row ``h(X_k) >= 0``; MPC-CBF row (what the code calls ``dh/dt``)
  ``2(x_k-cx) x_{k+1} + 2(y_k-cy) y_{k+1} + gamma h(X_k) >= 0`` with
  ``(x_{k+1}, y_{k+1})`` the first two entries of ``A X_k + B U_k``;
* the moving obstacle is frozen over the horizon at the centre ``m(i)`` of the 1-based
  closed-loop step ``i``;
* closed loop: apply the solution's ``X_1``; stop when ``||X_0 - x_g||_2 <= tol`` for the
  solution's ``X_0`` (one solve happens after the goal region is reached).

Conventions of the run (a :class:`~cbfkit.sim.Trajectory`): ``x[0]`` is the start (t = 0) and ``x[i]`` the ``X_1``
of solve ``i`` (t = i dt). ``moving_centers[i] = m(i)``: for ``i >= 1`` the centre solve
``i`` used (for every ``k`` of its horizon, hence for ``X_0 = x[i-1]`` and ``X_1 = x[i]``),
for ``i = 0`` the formula's value ``m(0) = (7, 6)`` (no solve uses it). The obstacle moves
at 1 m/s, so ``m(i)`` is its centre at time ``i dt``, the time of ``x[i]``.
"""
from __future__ import annotations

import time
import numpy as np

from ...errors import CbfkitError, check_int, check_interval
from ...metrics import disk_clearance
from ...mpc.dcbf import ipopt_solve_status
from ...sim import Trajectory
from ...status import COMPLETED, MAX_STEPS
from .scenario import LianScenario, check_scenario
from ..._optional import require

METHODS = ("mpc_dc", "mpc_cbf")
SUCCESS_STATUSES = ("Solve_Succeeded", "Solved_To_Acceptable_Level")


def run_outcome(statuses, reached_goal: bool) -> tuple[str, tuple[str, ...], str]:
    """``(status, step_status, message)`` of a reproduction run from IPOPT's ``return_status``
    of every solve and whether the stop test fired.

    ``status`` is ``"completed"`` or ``"max_steps"``: failed solves do not end this loop (like
    the public code it applies the returned ``X_1`` anyway), so they are counted in
    ``message`` (``"solver_failures:<n> (<IPOPT statuses>)"``, plus a ``max_steps`` note) and
    marked in ``step_status`` (:func:`cbfkit.mpc.dcbf.ipopt_solve_status`).
    """
    statuses = tuple(statuses)
    parts = []
    bad = [s for s in statuses if s not in SUCCESS_STATUSES]
    if bad:
        parts.append(f"solver_failures:{len(bad)} ({', '.join(sorted(set(bad)))})")
    if not reached_goal:
        parts.append(f"goal not reached in {len(statuses)} solves")
    return (COMPLETED if reached_goal else MAX_STEPS, tuple(ipopt_solve_status(s) for s in statuses),
            "; ".join(parts))


def paper_matrices(dt: float = 0.1) -> tuple[np.ndarray, np.ndarray]:
    """``A_d, B_d`` of paper B eq. (2) for the 2-D double integrator, as the code writes them.

    ``A_d`` has the literal entries 0.1 (not ``dt``) and ``B_d = [[.005, 0], [0, .005],
    [dt, 0], [0, dt]]``; with ``dt = 0.1`` this is the exact ZOH discretisation.
    """
    A = np.array([[1, 0, 0.1, 0],
                  [0, 1, 0, 0.1],
                  [0, 0, 1, 0],
                  [0, 0, 0, 1]])
    B = np.array([[0.005, 0],
                  [0, 0.005],
                  [dt, 0],
                  [0, dt]])
    return A, B


def _h_sym(p, cx, cy, rr):
    """``h = (x-cx)(x-cx) + (y-cy)(y-cy) - rr`` in the code's operation order (m^2).

    ``x = p[0]`` and ``y = p[1]`` are extracted once per call (one MX node each, used
    twice), as the public code does: extracting them once per *use* gives the same values
    but a different derivative graph, whose round-off changes infeasible IPOPT solves
    (case II MPC-DC N = 5, 8, 13 then differ from the paper).
    """
    x = p[0]
    y = p[1]
    return (x - cx) * (x - cx) + (y - cy) * (y - cy) - rr


def _cbf_row(ca, xk, Axk, Buk, h, two_cx, two_cy, gamma):
    """MPC-CBF row ``(2x-2cx)(Ax)_0 + (2y-2cy)(Ax)_1 + (2x-2cx)(Bu)_0 + (2y-2cy)(Bu)_1 + gamma h``.

    The four products are summed in this order (the code's "dh/dt"), then ``gamma h`` added.
    """
    d = (ca.mtimes(2 * xk[0] - two_cx, Axk[0]) + ca.mtimes(2 * xk[1] - two_cy, Axk[1])
         + ca.mtimes(2 * xk[0] - two_cx, Buk[0]) + ca.mtimes(2 * xk[1] - two_cy, Buk[1]))
    return d + gamma * h


def _static_consts(scn: LianScenario, method: str):
    """Obstacle constants with the Python types the public code uses (ints where it writes ints)."""
    s = scn.static
    as_num = lambda v: int(v) if float(v).is_integer() else float(v)  # noqa: E731
    cx, cy = as_num(s.cx), as_num(s.cy)
    rr = (as_num(s.r) + scn.robot_radius) ** 2
    return cx, cy, rr, as_num(2 * s.cx), as_num(2 * s.cy)


def _check_start(scn: LianScenario) -> None:
    x0, y0 = scn.start[0], scn.start[1]
    s = scn.static
    if (x0 - s.cx) ** 2 + (y0 - s.cy) ** 2 - (s.r + scn.robot_radius) ** 2 < 0:
        raise CbfkitError(f"scn.start {scn.start} lies inside the static obstacle "
                          f"(centre ({s.cx}, {s.cy}), radius {s.r} + robot {scn.robot_radius})")
    if scn.moving is not None:
        mx, my = scn.moving.center(1)
        if (x0 - mx) ** 2 + (y0 - my) ** 2 - (scn.moving.r + scn.robot_radius) ** 2 < 0:
            raise CbfkitError(f"scn.start {scn.start} lies inside the moving obstacle at step 1 "
                              f"(centre ({mx}, {my}), radius {scn.moving.r} + robot {scn.robot_radius})")


def _check_goal(scn: LianScenario) -> None:
    """The goal must lie outside the static obstacle (plus the robot's radius): else the
    run can only end at ``max_steps`` (the moving obstacle passes, so it is not checked)."""
    gx, gy = scn.goal[0], scn.goal[1]
    s = scn.static
    if (gx - s.cx) ** 2 + (gy - s.cy) ** 2 - (s.r + scn.robot_radius) ** 2 <= 0:
        raise CbfkitError(f"scn.goal {scn.goal} lies inside the static obstacle "
                          f"(centre ({s.cx}, {s.cy}), radius {s.r} + robot {scn.robot_radius}); "
                          "the goal must be outside it")


def build_paper_nlp(scn: LianScenario, method: str, N: int, gamma: float | None,
                    x_current, step: int):
    """The NLP of closed-loop step ``step`` (1-based) as ``(nlp dict, lbg, ubg)``.

    Expression structure and row order mirror the public code (see module docstring).
    """
    ca = require("casadi", "mpc")

    A, B = paper_matrices(scn.dt)
    n_x, n_u = 4, 2
    U = ca.MX.sym("U", n_u * N)
    X = ca.MX.sym("X", n_x * (N + 1))
    Q = np.diag(np.array(scn.Q)).astype(int) if all(float(q).is_integer() for q in scn.Q) else np.diag(scn.Q)
    R = np.diag(np.array(scn.R, dtype=float))
    H = scn.H * np.eye(4)
    x_ref = np.array(scn.goal)
    cx, cy, rr, tcx, tcy = _static_consts(scn, method)
    if scn.moving is not None:
        mx, my = scn.moving.center(step)
        mrr = (scn.moving.r + scn.robot_radius) ** 2
    obj = 0
    g = [X[:n_x] - x_current]                                  # X_0 = x_current
    for k in range(N):
        xk = X[k * n_x:(k + 1) * n_x]
        uk = U[k * n_u:(k + 1) * n_u]
        xk_next = X[(k + 1) * n_x:(k + 2) * n_x]
        g.append(xk_next - (ca.mtimes(A, xk) + ca.mtimes(B, uk)))   # eq. (2), 4 rows
        if method == "mpc_dc":
            g.append(_h_sym(xk, cx, cy, rr))                          # h_static(X_k) >= 0
            if scn.moving is not None:
                g.append(_h_sym(xk, mx, my, mrr))                     # h_moving(X_k; m(i)) >= 0
        else:
            hs = _h_sym(xk, cx, cy, rr)
            if scn.moving is not None:
                hm = _h_sym(xk, mx, my, mrr)
            Axk = ca.mtimes(A, xk)
            Buk = ca.mtimes(B, uk)
            g.append(_cbf_row(ca, xk, Axk, Buk, hs, tcx, tcy, gamma))
            if scn.moving is not None:
                g.append(_cbf_row(ca, xk, Axk, Buk, hm, 2 * mx, 2 * my, gamma))
        if k != N - 1:                                              # stage cost
            cost = (ca.mtimes((xk - x_ref).T, ca.mtimes(Q, (xk - x_ref)))
                    + ca.mtimes(uk.T, ca.mtimes(R, uk)))
        else:                                                       # "terminal" cost on X_{N-1}
            cost = ca.mtimes((xk - x_ref).T, ca.mtimes(H, (xk - x_ref)))
        obj += cost
    g.append(U)                                                     # |U| <= u_max as rows
    n_obs = 1 if scn.moving is None else 2
    umax = scn.u_max
    umax = int(umax) if float(umax).is_integer() else umax
    lbg = [0, 0, 0, 0] + ([0, 0, 0, 0] + [0] * n_obs) * N + [-umax] * N * n_u
    ubg = [0, 0, 0, 0] + ([0, 0, 0, 0] + [ca.inf] * n_obs) * N + [umax] * N * n_u
    nlp = {"f": obj, "x": ca.vertcat(X, U), "g": ca.vertcat(*g)}
    return nlp, lbg, ubg


def run_paper_mpc(scn: LianScenario, method: str, N: int, gamma: float | None = None, *,
                  max_steps: int = 400) -> Trajectory:
    """Closed loop of paper B's MPC-DC or MPC-CBF in reproduction mode.

    Parameters
    ----------
    scn : ``CASE1`` or ``CASE2`` (or a variant, e.g. translated)
    method : ``"mpc_dc"`` or ``"mpc_cbf"``
    N : horizon, integer >= 1
    gamma : CBF gain in (0, 1] for ``"mpc_cbf"``; must be ``None`` for ``"mpc_dc"``
    max_steps : at most this many solves (then ``status`` is ``"max_steps"``)

    Returns
    -------
    Trajectory
        ``x (T+1, 4)`` states ``(x, y, vx, vy)`` (m, m/s), ``x[0]`` the start at t = 0; ``u
        (T, 2)`` the applied ``U_0`` of each solve (m/s^2; ``u_ref`` is ``u``); ``h (T+1,
        n_obs)`` paper B's ``h = ||p - c||^2 - (r + r_robot)^2`` (m^2), static obstacle
        first, the moving one at ``m(i)``; ``status`` ``"completed"`` (the stop test fired)
        or ``"max_steps"``; ``step_status`` per solve; ``message`` the failed solves
        (:func:`run_outcome`). ``info``:

        * ``moving_centers (T+1, 2)`` moving-obstacle centre ``m(i)`` paired with ``x[i]``
          (see the module docstring), or ``None`` without a moving obstacle;
        * ``clearance (T+1, n_obs)`` centre distance minus both radii (m), same pairing;
        * ``time_s`` = ``steps * dt`` (s), the paper's "Time"; ``total_cost``, the sum of the
          optimal objective values, the paper's "Total Cost";
        * ``statuses`` IPOPT's ``return_status`` of every solve, ``n_failed`` how many are
          not a success, ``solve_time_s`` wall-clock time of every solve, solver
          construction included (s).

    Like the public code the loop applies the returned ``X_1`` even after a failed solve, so
    a failed row is flagged (``message``, ``step_status``, ``n_failed``), never silent.
    """
    check_scenario(scn)          # validation only, before any CasADi code
    ca = require("casadi", "mpc")

    if method not in METHODS:
        raise CbfkitError(f"method must be one of {METHODS}, got {method!r}")
    N = check_int("N", N, 1)
    max_steps = check_int("max_steps", max_steps, 1)
    if method == "mpc_cbf":
        if gamma is None:
            raise CbfkitError("gamma must be given for method 'mpc_cbf' (in (0, 1])")
        check_interval("gamma", gamma, 0.0, 1.0, lo_open=True)
    elif gamma is not None:
        raise CbfkitError(f"gamma must be None for method 'mpc_dc', got {gamma!r}")
    _check_start(scn)
    _check_goal(scn)

    goal = np.array(scn.goal)
    x_current = np.array([int(v) if float(v).is_integer() else v for v in scn.start])
    current_state = np.array(scn.start)          # what the stop test looks at (X_0 of last solve)
    xs = [np.array(scn.start, dtype=float)]
    us, statuses, times = [], [], []
    total_cost = 0
    i = 0
    opts = {"ipopt.print_level": 0, "print_time": 0}
    while np.linalg.norm(goal - current_state) > scn.goal_tol:
        if i >= max_steps:
            break
        i += 1
        t0 = time.perf_counter()
        nlp, lbg, ubg = build_paper_nlp(scn, method, N, gamma, x_current, i)
        solver = ca.nlpsol("S", "ipopt", nlp, opts)
        sol = solver(lbg=lbg, ubg=ubg)               # initial guess: zeros (default)
        times.append(time.perf_counter() - t0)
        statuses.append(str(solver.stats()["return_status"]))
        z = sol["x"].full().flatten()
        total_cost += sol["f"]                       # DM accumulation, as the code does
        current_state = z[0:4].copy()                # solution's X_0 (stop test)
        x_current = z[4:8].copy()                    # apply X_1
        xs.append(x_current.copy())
        us.append(z[4 * (N + 1):4 * (N + 1) + 2].copy())
    reached = bool(np.linalg.norm(goal - current_state) <= scn.goal_tol)
    centers = None
    if scn.moving is not None:
        centers = np.array([scn.moving.center(j) for j in range(i + 1)], dtype=float)
    X, U = np.array(xs), np.array(us).reshape(-1, 2)
    status, step_status, message = run_outcome(statuses, reached)
    obstacles = [(np.array([scn.static.cx, scn.static.cy], float), scn.static.r + scn.robot_radius)]
    if centers is not None:
        obstacles.append((centers, scn.moving.r + scn.robot_radius))
    h = np.column_stack([np.sum((X[:, :2] - c) ** 2, axis=1) - rs**2 for c, rs in obstacles])
    clearance = np.column_stack([disk_clearance(X[:, :2], c, rs) for c, rs in obstacles])
    info = {"moving_centers": centers, "clearance": clearance, "time_s": round(i * scn.dt, 10),
            "total_cost": float(total_cost), "statuses": tuple(statuses),
            "n_failed": sum(s not in SUCCESS_STATUSES for s in statuses), "solve_time_s": tuple(times)}
    return Trajectory(np.arange(len(X)) * scn.dt, X, U, U.copy(), h, status, step_status, message, info)
