"""Centralized CBF-QP for N unicycles through their look-ahead points (paper A section 3.1).

Decision variable: the stacked point velocities ``u = (u_1, ..., u_N)``, ``u_i in R^2``
(each point is a single integrator, eq. 2, because ``p_i' = T(theta_i)(v_i, omega_i)``,
eq. 18). One QP per control period::

    min  sum_i ||u_i - u_i_ref||^2
    s.t. grad h_j(p_i) . u_i >= -alpha h_j(p_i)                  obstacles (eq. 3, inflated)
         2 (p_i - p_k) . (u_i - u_k) >= -alpha_pair h_ik          pairs i < k
         v_min <= e_i . u_i <= v_max,  |n_i . u_i| / a <= omega_max   input bounds

with ``h_ik = ||p_i - p_k||^2 - D^2``, ``D = r_i + r_k + a_i + a_k + margin`` (so the body
discs, centred ``a`` behind the points, stay ``margin`` apart), ``e_i = (cos, sin)``,
``n_i = (-sin, cos)``. ``u = 0`` is feasible whenever every ``h >= 0``.

Every row is scaled to unit norm (same feasible set). Pair and obstacle rows that no
admissible input can violate are dropped exactly (:meth:`CentralizedCbfQp._select_pairs`). Two solver paths over
the same rows: OSQP directly (scipy.sparse CSC pattern built once per set of kept pairs and
rebuilt only when a dropped pair may become active; otherwise its values, bounds and linear
cost are updated every step, warm-started from the previous solution, with solution
polishing) and cvxpy through :func:`cbfkit.qp.cbf_qp` (a dense problem rebuilt every step).
"""
from __future__ import annotations

import os
import time
from contextlib import contextmanager
from dataclasses import dataclass
from itertools import combinations

import numpy as np

from .barriers import QuadraticBarrier, ellipse
from .dynamics import ControlAffine, lookahead_point
from .errors import CbfkitError, as_array, check_int, check_positive
from .qp import INFEASIBLE, OPTIMAL, SOLVER_ERROR, cbf_qp, satisfies_rows
from .scenarios.amertet import EllipseObstacle, MultiRobotScene, RobotParams
from .sim import ControlStep, SimResult, simulate

__all__ = ["QpStep", "CentralizedCbfQp", "unicycles", "obstacle_barriers", "check_deployment",
           "deployment_violations", "ellipse_clearance", "run", "summary", "time_solvers"]


@dataclass(frozen=True)
class QpStep:
    """One centralized QP: ``u_p`` ``(N, 2)`` point velocities (None unless optimal),
    ``vw`` ``(N, 2)`` the matching ``(v, omega)``, ``h`` barrier values (obstacle rows
    ``N*M`` agent-major, then pairs), ``status``, ``solve_s`` wall time of the solver call,
    ``retries`` solver attempts after the first (see :meth:`CentralizedCbfQp.solve`)."""

    u_p: np.ndarray | None
    vw: np.ndarray | None
    h: np.ndarray
    status: str
    solve_s: float
    retries: int = 0


def unicycles(n: int) -> ControlAffine:
    """``n`` stacked unicycles (eq. 1): state ``(X_1, Y_1, th_1, ..., X_n, Y_n, th_n)``,
    input ``(v_1, w_1, ..., v_n, w_n)``."""
    n = check_int("n", n, 1)

    def g(x: np.ndarray) -> np.ndarray:
        G = np.zeros((3 * n, 2 * n))
        th = x[2::3]
        i = np.arange(n)
        G[3 * i, 2 * i] = np.cos(th)
        G[3 * i + 1, 2 * i] = np.sin(th)
        G[3 * i + 2, 2 * i + 1] = 1.0
        return G
    return ControlAffine(f"unicycles_{n}", 3 * n, 2 * n, lambda x: np.zeros(3 * n), g)


def _as_barrier(ob: EllipseObstacle) -> QuadraticBarrier:
    return ellipse(ob.center, ob.semi_axes, ob.angle)


def obstacle_barriers(scene: MultiRobotScene) -> list[QuadraticBarrier]:
    """Ellipse barriers on the points, inflated conservatively by ``r + a + margin``
    (:meth:`cbfkit.barriers.QuadraticBarrier.inflate`)."""
    return [_as_barrier(o).inflate(scene.obstacle_inflation) for o in scene.obstacles]


class CentralizedCbfQp:
    """The centralized CBF-QP of the module docstring, built once for ``n`` agents.

    Parameters
    ----------
    n : number of agents
    barriers : inflated obstacle barriers (on the points)
    robot : :class:`RobotParams` shared by all agents
    alpha, alpha_pair : 1/s; pair_distance : m (``D``)
    eps : OSQP absolute/relative tolerance (solution polishing is on)
    prune : drop pair and obstacle rows no admissible input can violate (:meth:`_select_pairs`)
    buffer : m, extra distance kept beyond the redundancy radius ``r_need``
    rho : initial ADMM step size of OSQP (adapted by OSQP; rows are unit-norm, so O(1) fits)

    Every gain, distance and tolerance is checked here (:class:`CbfkitError` naming it):
    ``alpha, alpha_pair, eps, rho > 0``, ``pair_distance, buffer >= 0``.
    """

    def __init__(self, n: int, barriers, robot: RobotParams, alpha: float, alpha_pair: float,
                 pair_distance: float, *, eps: float = 1e-5, prune: bool = True, buffer: float = 1.0,
                 rho: float = 2.0):
        self.n = check_int("n", n, 1)
        self.barriers = list(barriers)
        for j, bar in enumerate(self.barriers):
            if not isinstance(bar, QuadraticBarrier):
                raise CbfkitError(f"barriers[{j}] must be a QuadraticBarrier, got {bar!r}")
        if not isinstance(robot, RobotParams):
            raise CbfkitError(f"robot must be a RobotParams, got {robot!r}")
        self.robot = robot
        self.alpha = check_positive("alpha", alpha)
        self.alpha_pair = check_positive("alpha_pair", alpha_pair)
        self.D = check_positive("pair_distance", pair_distance, allow_zero=True)
        self.eps = check_positive("eps", eps)
        self.buffer = check_positive("buffer", buffer, allow_zero=True)
        self.rho = check_positive("rho", rho)
        self.prune = bool(prune)
        self.all_pairs = np.array(list(combinations(range(self.n), 2)), dtype=int).reshape(-1, 2)
        M = len(self.barriers)
        self.all_obs = np.array([(i, j) for i in range(self.n) for j in range(M)], dtype=int).reshape(-1, 2)
        # ||u_p||^2 = v^2 + a^2 omega^2 <= u_max^2 for every admissible input
        self.u_max = float(np.hypot(max(robot.v_max, -robot.v_min), robot.lookahead * robot.omega_max))
        u = self.u_max
        self.r_need = (2 * u + np.sqrt(4 * u * u + (self.alpha_pair * self.D) ** 2)) / self.alpha_pair
        # obstacle j: h >= lmin s^2 - rho^2 and ||grad h|| <= 2 lmax s at distance s from the centre
        self.r_need_obs = np.zeros(M)
        for j, bar in enumerate(self.barriers):
            lam = np.linalg.eigvalsh(bar.Em)
            lmin, lmax = float(lam.min()), float(lam.max())
            self.r_need_obs[j] = (lmax * u + np.sqrt((lmax * u) ** 2 + self.alpha ** 2 * lmin * bar.rho ** 2)) \
                / (self.alpha * lmin)
        self._centers = np.array([bar.c for bar in self.barriers]).reshape(M, 2)
        self.rebuilds = 0
        self._osqp = None
        self._x_prev = None
        self._build(self.all_pairs, self.all_obs)

    def _build(self, pairs: np.ndarray, obs: np.ndarray) -> None:
        """Fix the sparsity pattern: the given (agent, obstacle) rows, pair rows, input rows."""
        import scipy.sparse as sp

        N = self.n
        self.pairs, self.obs = pairs, obs
        K, P_ = len(obs), len(pairs)
        rows, cols = [], []
        r_obs = np.arange(K)
        rows += [r_obs, r_obs]; cols += [2 * obs[:, 0], 2 * obs[:, 0] + 1]
        r_pair = K + np.arange(P_)
        i, k = pairs[:, 0], pairs[:, 1]
        rows += [r_pair] * 4; cols += [2 * i, 2 * i + 1, 2 * k, 2 * k + 1]
        r_v = K + P_ + 2 * np.arange(N)
        rows += [r_v, r_v, r_v + 1, r_v + 1]
        a = np.arange(N)
        cols += [2 * a, 2 * a + 1, 2 * a, 2 * a + 1]
        self._rows = np.concatenate(rows)
        self._cols = np.concatenate(cols)
        self.m_rows = K + P_ + 2 * N
        nnz = self._rows.size
        coo = sp.coo_matrix((np.arange(1, nnz + 1, dtype=float), (self._rows, self._cols)),
                            shape=(self.m_rows, 2 * N))
        csc = coo.tocsc(); csc.sort_indices()
        self._perm = csc.data.astype(int) - 1           # CSC slot -> COO entry
        self._A_pattern = csc
        self._osqp = None

    def _select_pairs(self, states: np.ndarray) -> None:
        """Drop rows that no admissible input can violate, which leaves the QP's solution
        unchanged: pair rows with ``alpha_pair h_ik >= 4 ||d|| u_max`` (implied by
        ``||d|| >= r_need``) and obstacle rows with ``alpha h_j >= ||grad h_j|| u_max``
        (implied by ``||p_i - c_j|| >= r_need_obs[j]``). The kept sets include a ``buffer``
        (m) and are rebuilt only when an excluded row comes within its radius."""
        if not self.prune or (len(self.all_pairs) == 0 and len(self.all_obs) == 0):
            return
        p = lookahead_point(states, self.robot.lookahead)
        dist = np.linalg.norm(p[self.all_pairs[:, 0]] - p[self.all_pairs[:, 1]], axis=1)
        dobs = np.linalg.norm(p[self.all_obs[:, 0]] - self._centers[self.all_obs[:, 1]], axis=1)
        robs = self.r_need_obs[self.all_obs[:, 1]]
        if self.rebuilds:
            kp = np.zeros(len(self.all_pairs), bool)
            kp[np.isin(self.all_pairs[:, 0] * self.n + self.all_pairs[:, 1],
                       self.pairs[:, 0] * self.n + self.pairs[:, 1])] = True
            M = max(len(self.barriers), 1)
            ko = np.zeros(len(self.all_obs), bool)
            ko[np.isin(self.all_obs[:, 0] * M + self.all_obs[:, 1], self.obs[:, 0] * M + self.obs[:, 1])] = True
            if not (np.any(~kp & (dist < self.r_need)) or np.any(~ko & (dobs < robs))):
                return
        self._build(self.all_pairs[dist < self.r_need + self.buffer], self.all_obs[dobs < robs + self.buffer])
        self.rebuilds += 1

    # ----------------------------------------------------------------- rows
    def rows(self, states: np.ndarray):
        """COO values ``(nnz,)``, bounds ``l, u`` ``(m_rows,)`` of the kept rows, and the
        values of *all* barriers (``N*M`` obstacle, then all ``N(N-1)/2`` pairs) at
        ``states`` ``(N, 3)``."""
        N, M = self.n, len(self.barriers)
        rob = self.robot
        p = lookahead_point(states, rob.lookahead)
        th = states[:, 2]
        c, s = np.cos(th), np.sin(th)
        if M:
            h_all_obs = np.array([b.value(p) for b in self.barriers]).T.reshape(-1)   # (N*M,) agent-major
            g_all_obs = np.stack([b.grad(p) for b in self.barriers], axis=1).reshape(-1, 2)
            kept = self.obs[:, 0] * M + self.obs[:, 1]
            h_obs, g_obs = h_all_obs[kept], g_all_obs[kept]
        else:
            h_all_obs, h_obs, g_obs = np.zeros(0), np.zeros(0), np.zeros((0, 2))
        d = p[self.pairs[:, 0]] - p[self.pairs[:, 1]]
        h_pair = np.einsum("ij,ij->i", d, d) - self.D ** 2
        dall = p[self.all_pairs[:, 0]] - p[self.all_pairs[:, 1]]
        h_all = np.einsum("ij,ij->i", dall, dall) - self.D ** 2
        # every row is divided by its norm (same feasible set, better conditioned for ADMM)
        so = 1.0 / np.maximum(np.linalg.norm(g_obs, axis=1), 1e-12)
        sp_ = 1.0 / np.maximum(2.0 * np.sqrt(2.0) * np.linalg.norm(d, axis=1), 1e-12)
        vals = np.concatenate([g_obs[:, 0] * so, g_obs[:, 1] * so,
                               2 * d[:, 0] * sp_, 2 * d[:, 1] * sp_, -2 * d[:, 0] * sp_, -2 * d[:, 1] * sp_,
                               c, s, -s, c])
        aw = rob.lookahead * rob.omega_max        # omega bound as a bound on n . u_p
        lo = np.concatenate([-self.alpha * h_obs * so, -self.alpha_pair * h_pair * sp_,
                             np.ravel(np.column_stack([np.full(N, rob.v_min), np.full(N, -aw)]))])
        hi = np.concatenate([np.full(len(h_obs) + len(d), np.inf),
                             np.ravel(np.column_stack([np.full(N, rob.v_max), np.full(N, aw)]))])
        return vals, lo, hi, np.concatenate([h_all_obs, h_all])

    def dense_rows(self, states: np.ndarray):
        """The same constraints as ``A u >= b`` (two-sided rows split), dense, for cvxpy."""
        vals, lo, hi, h = self.rows(states)
        A = np.zeros((self.m_rows, 2 * self.n))
        A[self._rows, self._cols] = vals
        fin = np.isfinite(hi)
        return np.vstack([A, -A[fin]]), np.concatenate([lo, -hi[fin]]), h

    # ---------------------------------------------------------------- solve
    def _to_vw(self, states, up):
        th = states[:, 2]
        c, s = np.cos(th), np.sin(th)
        a = self.robot.lookahead
        return np.column_stack([c * up[:, 0] + s * up[:, 1], (-s * up[:, 0] + c * up[:, 1]) / a])

    def solve(self, states, up_ref, *, solver: str = "osqp") -> QpStep:
        """Filter the nominal point velocities ``up_ref`` ``(N, 2)`` at ``states`` ``(N, 3)``.

        ``solver="osqp"``: direct sparse OSQP, warm-started; any other string is passed to
        :func:`cbfkit.qp.cbf_qp` as the cvxpy solver (e.g. ``"CLARABEL"``, ``"OSQP"``).

        A result is ``"optimal"`` only if it satisfies every kept row to a tolerance relative
        to that row (:func:`cbfkit.qp.satisfies_rows`). Before a failure is reported, the
        OSQP path retries: warm-started OSQP, then a cold-started OSQP, then cvxpy with
        CLARABEL (which has its own retries, :func:`cbfkit.qp.cbf_qp`); ``QpStep.retries``
        counts the attempts after the first, and the status of a step that every attempt
        failed is ``"infeasible"`` if one of them certified infeasibility, else the first
        attempt's status.
        """
        states = as_array("states", states, (self.n, 3))
        up_ref = as_array("up_ref", up_ref, (self.n, 2))
        self._select_pairs(states)
        if solver == "osqp":
            return self._solve_osqp(states, up_ref)
        A, b, h = self.dense_rows(states)
        t0 = time.perf_counter()
        res = cbf_qp(up_ref.ravel(), A, b, method="cvxpy", solver=solver)
        dt = time.perf_counter() - t0
        if not res.ok:
            return QpStep(None, None, h, res.status, dt, res.retries)
        up = res.u.reshape(self.n, 2)
        return QpStep(up, self._to_vw(states, up), h, OPTIMAL, dt, res.retries)

    def _accept(self, x, Ax, lo, hi, up_ref) -> bool:
        """Does the OSQP point ``x`` satisfy every kept row ``lo <= A x <= hi``, each to a
        tolerance relative to that row (OSQP's ``eps`` as the absolute floor)?"""
        import scipy.sparse as sp

        A = self._A_pattern.copy(); A.data = Ax
        fin = np.isfinite(hi)
        return satisfies_rows(x, sp.vstack([A, -A[fin]], format="csr"), np.concatenate([lo, -hi[fin]]),
                              u_ref=up_ref.ravel(), rtol=10 * self.eps, atol=10 * self.eps)

    def _osqp_solver(self, q, Ax, lo, hi, warm_x):
        import osqp
        import scipy.sparse as sp

        A = self._A_pattern.copy(); A.data = Ax.copy()
        P = sp.identity(2 * self.n, format="csc") * 2.0
        s = osqp.OSQP()
        s.setup(P=sp.triu(P, format="csc"), q=q, A=A, l=lo, u=hi, verbose=False,
                eps_abs=self.eps, eps_rel=self.eps, polishing=True, warm_starting=True,
                max_iter=20000, rho=self.rho)
        if warm_x is not None:
            s.warm_start(x=warm_x)
        return s

    def _solve_osqp(self, states, up_ref) -> QpStep:
        import osqp

        vals, lo, hi, h = self.rows(states)
        q = -2.0 * up_ref.ravel()
        Ax = vals[self._perm]
        t0 = time.perf_counter()
        if self._osqp is None:
            self._osqp = self._osqp_solver(q, Ax, lo, hi, self._x_prev)
        else:
            self._osqp.update(q=q, l=lo, u=hi, Ax=Ax)
        with _quiet_stdout():
            res = self._osqp.solve(raise_error=False)
        dt = time.perf_counter() - t0
        self.last_info = res.info
        S = osqp.SolverStatus
        statuses = []
        for attempt in range(2):
            st = res.info.status_val
            if st == S.OSQP_SOLVED and self._accept(np.asarray(res.x, float), Ax, lo, hi, up_ref):
                self._x_prev = np.asarray(res.x, float).copy()
                up = self._x_prev.reshape(self.n, 2)
                return QpStep(up, self._to_vw(states, up), h, OPTIMAL, dt, attempt)
            if st in (S.OSQP_PRIMAL_INFEASIBLE, S.OSQP_PRIMAL_INFEASIBLE_INACCURATE):
                statuses.append(INFEASIBLE)
            elif st == S.OSQP_SOLVED:
                statuses.append(f"{SOLVER_ERROR}: osqp solution violates a row beyond tolerance")
            else:
                statuses.append(f"{SOLVER_ERROR}: osqp {res.info.status}")
            if attempt == 0:   # cold start: a fresh solver, no warm start
                t1 = time.perf_counter()
                self._osqp = self._osqp_solver(q, Ax, lo, hi, None)
                with _quiet_stdout():
                    res = self._osqp.solve(raise_error=False)
                dt += time.perf_counter() - t1
                self.last_info = res.info
        # last resort: the same rows through cvxpy (CLARABEL, then its own retries)
        A, b, _ = self.dense_rows(states)
        t1 = time.perf_counter()
        r = cbf_qp(up_ref.ravel(), A, b, method="cvxpy", solver="CLARABEL")
        dt += time.perf_counter() - t1
        if r.ok:
            self._x_prev = r.u.copy()
            self._osqp = None          # rebuilt, warm-started from this point, at the next step
            up = r.u.reshape(self.n, 2)
            return QpStep(up, self._to_vw(states, up), h, OPTIMAL, dt, 2 + r.retries)
        status = INFEASIBLE if INFEASIBLE in statuses + [r.status] else statuses[0]
        return QpStep(None, None, h, status, dt, 2 + r.retries)


class _Sink:
    def write(self, s):
        return len(s)

    def flush(self):
        pass


@contextmanager
def _quiet_stdout():
    """Silence OSQP's "Polishing not needed" message, printed even with ``verbose=False``
    (through Python's ``sys.stdout`` or, depending on the build, file descriptor 1)."""
    import sys
    old = sys.stdout
    try:
        old.flush()
    except (AttributeError, ValueError, OSError):
        pass
    sys.stdout = _Sink()
    try:
        saved = os.dup(1)
    except OSError:
        saved = None
    devnull = os.open(os.devnull, os.O_WRONLY) if saved is not None else None
    try:
        if saved is not None:
            os.dup2(devnull, 1)
        yield
    finally:
        if saved is not None:
            os.dup2(saved, 1)
            os.close(saved)
            os.close(devnull)
        sys.stdout = old


# ------------------------------------------------------------- deployment checks
def _segment_min_h(b: QuadraticBarrier, p0: np.ndarray, p1: np.ndarray) -> float:
    """``min_{s in [0,1]} h(p0 + s (p1 - p0))`` (h is quadratic along the segment)."""
    d = p1 - p0
    E = b.Em
    w = p0 - b.c
    qa, qb = float(d @ E @ d), float(2 * w @ E @ d)
    s = 0.0 if qa <= 0 else float(np.clip(-qb / (2 * qa), 0.0, 1.0))
    return float(min(b.value(p0), b.value(p1), b.value(p0 + s * d)))


def deployment_violations(scene: MultiRobotScene, *, straight_lines: bool = True) -> list[str]:
    """Every violated deployment condition (paper A eqs. 4-7, corrected), as messages.

    Conditions are checked for the look-ahead points against the *controller's* sets
    (inflated obstacles, pair distance ``D``); they imply the body conditions.

    - start/obstacles (the paper's labels promise it, no formula is printed):
      ``h_j(p_i(0)) > 0``
    - eq. 4 (start/start): ``||p_i(0) - p_k(0)|| > D``
    - eq. 5 (target/obstacles): ``h_j(x_i*) > 0``
    - eq. 6 (target/target): ``||x_i* - x_k*|| > D``
    - eq. 7 (straight lines, optional): the segment ``l_i = [p_i(0), x_i*]`` meets no
      obstacle, ``min_{l_i} h_j > 0``.
    """
    bars = obstacle_barriers(scene)
    P0 = lookahead_point(np.asarray(scene.starts, float), scene.robot.lookahead)
    G = np.asarray(scene.goals, float)
    D = scene.pair_distance
    out = []
    for i in range(scene.n):
        for j, b in enumerate(bars):
            if b.value(P0[i]) <= 0:
                out.append(f"start/obstacle: robot {i}'s look-ahead point ({P0[i, 0]:.3f}, {P0[i, 1]:.3f}) is inside "
                           f"inflated obstacle {j} (h = {float(b.value(P0[i])):.4g} <= 0)")
            if b.value(G[i]) <= 0:
                out.append(f"eq. 5 target/obstacle: robot {i}'s target ({G[i, 0]:.3f}, {G[i, 1]:.3f}) is inside "
                           f"inflated obstacle {j} (h = {float(b.value(G[i])):.4g} <= 0)")
            if straight_lines and _segment_min_h(b, P0[i], G[i]) <= 0:
                out.append(f"eq. 7 straight line: robot {i}'s segment start->target crosses inflated obstacle {j}")
    for i, k in combinations(range(scene.n), 2):
        d0 = float(np.linalg.norm(P0[i] - P0[k]))
        if d0 <= D:
            out.append(f"eq. 4 start/start: robots {i} and {k} start {d0:.4g} m apart, need > D = {D:.4g} m")
        dg = float(np.linalg.norm(G[i] - G[k]))
        if dg <= D:
            out.append(f"eq. 6 target/target: targets of robots {i} and {k} are {dg:.4g} m apart, need > D = {D:.4g} m")
    return out


def check_deployment(scene: MultiRobotScene, *, straight_lines: bool = True) -> None:
    """Raise :class:`CbfkitError` listing every violated deployment condition."""
    v = deployment_violations(scene, straight_lines=straight_lines)
    if v:
        raise CbfkitError(f"scene {scene.name!r} violates {len(v)} deployment condition(s):\n  - "
                          + "\n  - ".join(v))


# -------------------------------------------------------------------- metrics
def ellipse_clearance(ob: EllipseObstacle, points, n_samples: int = 4096) -> np.ndarray:
    """Euclidean distance (m) from ``points`` ``(..., 2)`` to the ellipse ``ob`` (negative
    inside), by dense sampling of the boundary followed by three Newton steps on the
    foot-point parameter (accurate to ~1e-9 m for the sizes used here)."""
    P = np.asarray(points, float)
    shp = P.shape[:-1]
    P = P.reshape(-1, 2)
    A, B = map(float, ob.semi_axes)
    ca, sa = np.cos(ob.angle), np.sin(ob.angle)
    R = np.array([[ca, -sa], [sa, ca]])
    q = (P - np.asarray(ob.center)) @ R                   # local coordinates
    t = np.linspace(0, 2 * np.pi, n_samples, endpoint=False)
    E = np.column_stack([A * np.cos(t), B * np.sin(t)])   # (S, 2)
    d2 = ((q[:, None, :] - E[None]) ** 2).sum(-1)
    tt = t[np.argmin(d2, axis=1)]
    for _ in range(3):   # Newton on f(t) = d/dt ||e(t) - q||^2 / 2
        ex, ey = A * np.cos(tt), B * np.sin(tt)
        dx, dy = -A * np.sin(tt), B * np.cos(tt)
        f = (ex - q[:, 0]) * dx + (ey - q[:, 1]) * dy
        fp = dx * dx + dy * dy + (ex - q[:, 0]) * (-ex) + (ey - q[:, 1]) * (-ey)
        step = np.where(np.abs(fp) > 1e-12, f / np.where(fp == 0, 1, fp), 0.0)
        tt = tt - np.clip(step, -0.01, 0.01)
    dist = np.hypot(A * np.cos(tt) - q[:, 0], B * np.sin(tt) - q[:, 1])
    dist = np.minimum(dist, np.sqrt(d2.min(axis=1)))
    inside = (q[:, 0] / A) ** 2 + (q[:, 1] / B) ** 2 < 1
    return np.where(inside, -dist, dist).reshape(shp)


# ------------------------------------------------------------------ simulation
def _nominal(scene: MultiRobotScene, P: np.ndarray) -> np.ndarray:
    u = scene.k_goal * (np.asarray(scene.goals, float) - P)
    nrm = np.linalg.norm(u, axis=1, keepdims=True)
    return np.where(nrm > scene.v_nominal, u * (scene.v_nominal / np.maximum(nrm, 1e-300)), u)


def controller(scene: MultiRobotScene, *, solver: str = "osqp", qp: CentralizedCbfQp | None = None,
               timings: list | None = None):
    """``(t, x) -> ControlStep`` with ``x`` the stacked ``(3N,)`` state and ``u`` the
    stacked ``(v_i, omega_i)``; appends each solver wall time (s) to ``timings``."""
    qp = qp or CentralizedCbfQp(scene.n, obstacle_barriers(scene), scene.robot, scene.alpha,
                                scene.alpha_pair, scene.pair_distance)
    a = scene.robot.lookahead

    def ctrl(t: float, x: np.ndarray) -> ControlStep:
        S = x.reshape(scene.n, 3)
        up_ref = _nominal(scene, lookahead_point(S, a))
        st = qp.solve(S, up_ref, solver=solver)
        if timings is not None:
            timings.append(st.solve_s)
        uref_vw = qp._to_vw(S, up_ref).ravel()
        return ControlStep(None if st.vw is None else st.vw.ravel(), uref_vw, st.h, st.status)
    return ctrl, qp


def run(scene: MultiRobotScene, *, solver: str = "osqp", t_final: float | None = None,
        straight_lines: bool = True, on_failure: str = "raise", timings: list | None = None) -> SimResult:
    """Check the deployment conditions, then simulate the N unicycles (RK4, ZOH).

    ``SimResult.x`` is ``(T+1, 3N)``; ``h`` ``(T+1, N*M + N(N-1)/2)`` (obstacles, then pairs).
    """
    check_deployment(scene, straight_lines=straight_lines)
    ctrl, qp = controller(scene, solver=solver, timings=timings)
    x0 = np.asarray(scene.starts, float).ravel()
    last = lambda x: qp.rows(x.reshape(scene.n, 3))[3]
    return simulate(unicycles(scene.n), ctrl, x0, t_final or scene.t_final, scene.dt,
                    on_failure=on_failure, barrier_values=last)


def summary(scene: MultiRobotScene, res: SimResult) -> dict:
    """Minimum body-to-body distance minus ``2r`` (m), minimum body-to-obstacle clearance
    (m, exact ellipse distance minus ``r``), number of violations, goals reached."""
    N, r = scene.n, scene.robot.body_radius
    X = res.x.reshape(len(res.x), N, 3)
    C = X[:, :, :2]
    d = np.linalg.norm(C[:, :, None] - C[:, None], axis=-1)
    d[:, np.arange(N), np.arange(N)] = np.inf
    pair_clear = d.min(axis=(1, 2)) - 2 * r
    obs_clear = (np.min([ellipse_clearance(o, C) for o in scene.obstacles], axis=0) - r
                 if scene.obstacles else np.full((len(C), N), np.inf))
    P = lookahead_point(X, scene.robot.lookahead)
    gd = np.linalg.norm(P[-1] - np.asarray(scene.goals), axis=1)
    return {
        "scene": scene.name, "n": N, "completed": bool(res.completed),
        "min_pair_clearance_m": float(pair_clear.min()),
        "min_obstacle_clearance_m": float(obs_clear.min()),
        "violations": int(np.sum(pair_clear < 0) + np.sum(obs_clear.min(axis=1) < 0)),
        "min_h": float(res.h.min()),
        "goals_reached": int(np.sum(gd <= scene.goal_tol)),
        "max_final_goal_distance_m": float(gd.max()),
    }


def time_solvers(scene: MultiRobotScene, steps: int = 20, cvxpy_steps: int = 3,
                 cvxpy_solver: str = "CLARABEL") -> dict:
    """Closed loop with direct OSQP for ``steps`` periods; at the first ``cvxpy_steps``
    states cvxpy solves the same QP too (its answer is not applied). Returns ms per solve
    of each, the QP size (rows kept, rows before pruning, pattern rebuilds), the safety of the
    closed loop (minimum clearances, violations) and the largest difference between the two
    solutions (m/s)."""
    steps = check_int("steps", steps, 1)
    cvxpy_steps = check_int("cvxpy_steps", cvxpy_steps, 0)
    qp = CentralizedCbfQp(scene.n, obstacle_barriers(scene), scene.robot, scene.alpha,
                          scene.alpha_pair, scene.pair_distance)
    a = scene.robot.lookahead
    t_osqp, t_cvx, diff = [], [], [0.0]
    if cvxpy_steps:   # untimed warm-up: cvxpy's first call pays for imports and caches
        S0 = np.asarray(scene.starts, float)
        qp.solve(S0, _nominal(scene, lookahead_point(S0, a)), solver=cvxpy_solver)

    def ctrl(t: float, x: np.ndarray) -> ControlStep:
        S = x.reshape(scene.n, 3)
        up_ref = _nominal(scene, lookahead_point(S, a))
        st = qp.solve(S, up_ref)
        t_osqp.append(st.solve_s)
        if st.status == OPTIMAL and len(t_cvx) < cvxpy_steps:
            sc = qp.solve(S, up_ref, solver=cvxpy_solver)
            if sc.status != OPTIMAL:
                raise CbfkitError(f"cvxpy ({cvxpy_solver}) failed at t = {t:.3f} s: {sc.status}")
            t_cvx.append(sc.solve_s)
            diff[0] = max(diff[0], float(np.abs(sc.u_p - st.u_p).max()))
        return ControlStep(None if st.vw is None else st.vw.ravel(), up_ref.ravel(), st.h, st.status)

    res = simulate(unicycles(scene.n), ctrl, np.asarray(scene.starts, float).ravel(),
                   steps * scene.dt, scene.dt)
    s = summary(scene, res)
    # the first OSQP call includes setup and factorisation: reported apart
    return {"n": scene.n, "rows": qp.m_rows, "rows_unpruned": scene.n * len(scene.obstacles)
            + len(qp.all_pairs) + 2 * scene.n, "pattern_rebuilds": qp.rebuilds,
            "min_pair_clearance_m": s["min_pair_clearance_m"],
            "min_obstacle_clearance_m": s["min_obstacle_clearance_m"], "violations": s["violations"],
            "osqp_setup_ms": 1e3 * t_osqp[0],
            "osqp_ms": 1e3 * float(np.mean(t_osqp[1:])) if len(t_osqp) > 1 else float("nan"),
            "cvxpy_ms": 1e3 * float(np.mean(t_cvx)) if t_cvx else float("nan"),
            "max_solution_diff": diff[0]}
