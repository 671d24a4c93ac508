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

Sampled data (chapter 7's theorem, ``sample_time=dt``; the default of :func:`run` and
:func:`controller`): every row carries, for each robot ``i`` it involves, the curvature term
``(dt / a) beta(grad_i, theta_i) sigma_i n_i . u_i`` of the held arc
(:func:`cbfkit.wmr.curvature_coefficient`, :func:`cbfkit.wmr.sampled_rows`), each robot's turn
direction ``sigma_i`` is fixed for the period by its input row ``sigma_i omega_i >= 0``
(:meth:`CentralizedCbfQp.set_turn_directions`), the gains are ``min(alpha, 1/dt)`` and the
right-hand sides use ``max(h, 0)``. Then ``u = 0`` satisfies every row at every state, and from a
safe start no point enters an inflated obstacle or comes closer than ``D`` to another at any
instant of the zero-order-hold loop: no body touches an obstacle or another body. The user
passes no sampling margin.

Every row is scaled to unit norm (same feasible set). Pair and obstacle rows that no
admissible input can violate are dropped exactly (:meth:`CentralizedCbfQp._select_pairs`),
found with k-d trees (:class:`scipy.spatial.cKDTree`) instead of all pairs, and re-selected
only when a displacement bound no longer proves the kept sets complete.

Back ends over the same rows (``solver=`` of :meth:`CentralizedCbfQp.solve`):

- ``"auto"`` (default of :func:`run` and :func:`controller`): ``"daqp"`` for
  ``N <= DAQP_MAX_N`` (20), ``"split"`` above (the fastest measured,
  ``scripts/bench_multi_agent.py``); ``"osqp"`` when DAQP (extra ``fast``) is missing;
- ``"daqp"``: DAQP's dual active-set method on the whole QP, dense;
- ``"split"``: exact constraint generation and decomposition
  (:meth:`CentralizedCbfQp._split`): the candidate rows (previous active rows plus the
  rows ``u_ref`` violates) split the team into independent groups, each a small dense DAQP
  problem (or a clip when only its input rows are candidates); rows the combined point
  violates join and the touched groups are solved again;
- ``"osqp"``: OSQP directly (scipy.sparse CSC pattern built once per set of kept rows; its
  values, bounds and linear cost updated every step, warm-started, solution polishing);
- any other string: cvxpy through :func:`cbfkit.qp.cbf_qp` (a dense problem rebuilt every step).

Every direct back end first checks whether ``u_ref`` satisfies every row exactly; it is then
the solution and no solver is called.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from itertools import combinations

import numpy as np

from ._optional import require
from .barriers import QuadraticBarrier, ellipse
from .dynamics import ControlAffine, ZeroDrift, lookahead_point, unicycle_input_from_point_velocity
from .errors import CbfkitError, as_array, check_int, check_positive
from .qp import INFEASIBLE, OPTIMAL, SOLVER_ERROR, SOLVER_RTOL, cbf_qp, daqp_solve, satisfies_rows
from .scenes import EllipseObstacle, MultiRobotScene, RobotParams
from .sim import ControlStep, Trajectory, simulate
from .wmr import curvature_coefficient, point_speed_bound

__all__ = ["QpStep", "CentralizedCbfQp", "StackedUnicycleG", "unicycles", "obstacle_barriers", "check_deployment",
           "deployment_violations", "ellipse_clearance", "run", "summary",
           "DIRECT_SOLVERS", "DAQP_MAX_N"]

DIRECT_SOLVERS = ("auto", "daqp", "split", "osqp")
DAQP_MAX_N = 20          # "auto" uses dense DAQP up to this many agents, "split" above


@dataclass(frozen=True)
class QpStep:
    """One centralized QP: ``u_p`` ``(N, 2)`` point velocities (None unless optimal),
    ``vw`` ``(N, 2)`` the matching ``(v, omega)``, ``h`` barrier values (obstacle rows
    ``N*M`` agent-major, then pairs), ``status``, ``solve_s`` wall time of the back end
    (from the exact ``u_ref`` test to the acceptance test, rows and pruning excluded),
    ``retries`` solver attempts after the first (see :meth:`CentralizedCbfQp.solve`),
    ``solver`` the back end that produced ``u_p`` (``"u_ref"`` when ``u_ref`` was feasible),
    ``message`` the back ends' own verdicts of the failed attempts ("daqp exit flag -1",
    "osqp maximum iterations reached", ...; ``status`` is always one of :mod:`cbfkit.status`)."""

    u_p: np.ndarray | None
    vw: np.ndarray | None
    h: np.ndarray
    status: str
    solve_s: float
    retries: int = 0
    solver: str = ""
    message: str = ""


class StackedUnicycleG:
    """``g(x)`` of :func:`unicycles` as a linear operator: the ``(3n, 2n)`` block-diagonal
    matrix with blocks ``[[cos th_i, 0], [sin th_i, 0], [0, 1]]``, applied in ``O(n)``
    (``G @ u``); ``toarray()`` (or ``np.asarray(G)``) gives the dense matrix."""

    def __init__(self, th: np.ndarray):
        self.c, self.s = np.cos(th), np.sin(th)
        self.shape = (3 * len(th), 2 * len(th))

    def __matmul__(self, u: np.ndarray) -> np.ndarray:
        u = np.asarray(u, dtype=float)
        if u.shape != (self.shape[1],):
            raise CbfkitError(f"u must have shape ({self.shape[1]},), got {u.shape}")
        out = np.empty(self.shape[0])
        out[0::3] = self.c * u[0::2]
        out[1::3] = self.s * u[0::2]
        out[2::3] = u[1::2]
        return out

    def toarray(self) -> np.ndarray:
        n = len(self.c)
        G = np.zeros(self.shape)
        i = np.arange(n)
        G[3 * i, 2 * i] = self.c
        G[3 * i + 1, 2 * i] = self.s
        G[3 * i + 2, 2 * i + 1] = 1.0
        return G

    def __array__(self, dtype=None, copy=None):
        G = self.toarray()
        return G if dtype is None else G.astype(dtype)


def unicycles(n: int) -> ControlAffine:
    """``n`` stacked unicycles (eq. 1): state ``(X_1, Y_1, th_1, ..., X_n, Y_n, th_n)``,
    input ``(v_1, w_1, ..., v_n, w_n)``.

    ``g(x)`` is a :class:`StackedUnicycleG`: ``g(x) @ u`` costs ``O(n)`` (a dense ``g``
    costs ``O(n^2)`` to build and to multiply, 16 times per RK4 control period) and gives
    the same numbers (each output is one product, the dense product adds exact zeros)."""
    n = check_int("n", n, 1)
    return ControlAffine(f"unicycles_{n}", 3 * n, 2 * n, ZeroDrift(3 * n), stacked_unicycle_input)


def stacked_unicycle_input(x) -> StackedUnicycleG:
    """``g(x)`` of :func:`unicycles` (a module-level function, so that the system pickles)."""
    return StackedUnicycleG(np.asarray(x, float)[2::3])


def _as_barrier(ob: EllipseObstacle) -> QuadraticBarrier:
    return ellipse(ob.center, ob.semi_axes, ob.angle)


def obstacle_barriers(scene: MultiRobotScene) -> list[QuadraticBarrier]:
    """Ellipse barriers on the points, inflated conservatively by ``r + a + margin``
    (:meth:`cbfkit.barriers.QuadraticBarrier.inflate`)."""
    return [_as_barrier(o).inflate(scene.obstacle_inflation) for o in scene.obstacles]


def _near(tree_a, tree_b, r: float) -> np.ndarray:
    if tree_b is None and tree_a.n <= 64:          # small: all pairs (condensed, i < j)
        from scipy.spatial.distance import pdist

        i, j = np.triu_indices(tree_a.n, 1)
        keep = pdist(tree_a.data) <= r * (1 + 1e-9) + 1e-12
        return np.column_stack([i[keep], j[keep]]).astype(np.int64).reshape(-1, 2)
    return _near_tree(tree_a, tree_b, r)


def _near_tree(tree_a, tree_b, r: float) -> np.ndarray:
    """Index pairs ``(i, j)`` ``(k, 2)`` with ``||a_i - b_j|| <= r`` (slightly more: the
    caller filters with its own distance formula), or, with ``tree_b=None``, the pairs
    ``i < j`` of ``tree_a``."""
    r = r * (1 + 1e-9) + 1e-12
    if tree_b is None:
        return np.asarray(tree_a.query_pairs(r, output_type="ndarray"), dtype=np.int64).reshape(-1, 2)
    m = tree_a.sparse_distance_matrix(tree_b, r, output_type="ndarray")
    return np.column_stack([m["i"], m["j"]]).astype(np.int64).reshape(-1, 2)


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
    sample_time : s, the zero-order-hold period ``dt``, or ``None``. With a period the rows are
        the sampled-data rows of chapter 7 (:func:`cbfkit.wmr.sampled_rows`; module docstring):
        the gains are used as ``min(alpha, 1/dt)``, every obstacle and pair row carries the
        curvature term ``|grad h| (V dt / 2) |omega_i|`` of each robot it involves, each robot's
        turn direction is fixed for the period (the sign of its reference's turn rate) and the
        right-hand sides use ``max(h, 0)``; then ``u = 0`` satisfies every row at every state and
        no body touches another or an obstacle at any instant of the loop. ``None`` (default):
        the continuous-time rows of the paper.

    Every gain, distance and tolerance is checked here (:class:`CbfkitError` naming it):
    ``alpha, alpha_pair, eps, rho > 0``, ``pair_distance, buffer >= 0``.
    """

    def __init__(self, n: int, barriers, robot: RobotParams, alpha: float, alpha_pair: float,
                 pair_distance: float, *, eps: float = 1e-5, prune: bool = True, buffer: float = 1.0,
                 rho: float = 2.0, sample_time: float | None = None):
        from scipy.spatial import cKDTree

        from .wmr import curvature_gain, sampled_alpha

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
        self.sample_time = None if sample_time is None else check_positive("sample_time", sample_time)
        if self.sample_time is None:
            self.kappa, self.alpha_s, self.alpha_pair_s = 0.0, self.alpha, self.alpha_pair
        else:   # chapter 7's sampled-data rows
            self.kappa = curvature_gain(robot, self.sample_time)
            self.alpha_s = sampled_alpha(self.alpha, self.sample_time)
            self.alpha_pair_s = sampled_alpha(self.alpha_pair, self.sample_time)
        self._sigma = np.ones(self.n)    # turn directions of the current step (solve sets them)
        M = len(self.barriers)
        # ||u_p||^2 = v^2 + a^2 omega^2 <= u_max^2 for every admissible input
        self.u_max = point_speed_bound(robot)
        # a row's coefficients grow by at most the factor 1 + kappa with the curvature term
        u = self.u_max * (1.0 + self.kappa)
        ap = self.alpha_pair_s
        self.r_need = (2 * u + np.sqrt(4 * u * u + (ap * self.D) ** 2)) / ap
        # obstacle j: h >= lmin s^2 - rho^2 and ||grad h|| <= 2 lmax s at distance s from the centre
        self.r_need_obs = np.zeros(M)
        for j, bar in enumerate(self.barriers):
            lam = np.linalg.eigvalsh(bar.Em)
            lmin, lmax = float(lam.min()), float(lam.max())
            self.r_need_obs[j] = (lmax * u + np.sqrt((lmax * u) ** 2 + self.alpha_s ** 2 * lmin * bar.rho ** 2)) \
                / (self.alpha_s * lmin)
        self._centers = np.array([bar.c for bar in self.barriers]).reshape(M, 2)
        self._Es = np.array([bar.Em for bar in self.barriers]).reshape(M, 2, 2)
        self._rho2 = np.array([bar.rho ** 2 for bar in self.barriers])
        self._obs_tree = cKDTree(self._centers) if M else None
        self._all_pairs = self._all_obs = None
        self.rebuilds = 0
        self.last_info = None        # OSQP's info of the last OSQP solve
        self.last_rounds = 0         # constraint-generation rounds of the last "split" solve
        self._osqp = None
        self._x_prev = None
        self._active = None          # keys of the previous solution's active rows (warm start)
        self._p_build = None         # look-ahead points at the last selection of rows
        self._eyes = {}
        if not self.prune:
            self._build(self.all_pairs, self.all_obs)

    @property
    def all_pairs(self) -> np.ndarray:
        """Every pair ``(i, k)``, ``i < k``, lexicographic, ``(N(N-1)/2, 2)`` (built on first use)."""
        if self._all_pairs is None:
            i, k = np.triu_indices(self.n, 1)
            self._all_pairs = np.column_stack([i, k]).astype(np.int64).reshape(-1, 2)
        return self._all_pairs

    @property
    def all_obs(self) -> np.ndarray:
        """Every (agent, obstacle) row, agent-major, ``(N M, 2)`` (built on first use)."""
        if self._all_obs is None:
            M = len(self.barriers)
            self._all_obs = np.column_stack([np.repeat(np.arange(self.n), M),
                                             np.tile(np.arange(M), self.n)]).astype(np.int64).reshape(-1, 2)
        return self._all_obs

    def _build(self, pairs: np.ndarray, obs: np.ndarray) -> None:
        """Fix the sparsity pattern: the given (agent, obstacle) rows, pair rows, input rows."""
        import scipy.sparse as sp

        N, M = self.n, len(self.barriers)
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
        self._n_cbf = K + P_
        nnz = self._rows.size
        coo = sp.coo_matrix((np.arange(1, nnz + 1, dtype=float), (self._rows, self._cols)),
                            shape=(self.m_rows, 2 * N))
        csc = coo.tocsc(); csc.sort_indices()
        self._perm = csc.data.astype(int) - 1           # CSC slot -> COO entry
        self._A_pattern = csc
        csr = coo.tocsr(); csr.sort_indices()
        self._perm_csr = csr.data.astype(int) - 1       # CSR slot -> COO entry
        self._A_csr = csr
        # the rows as A_acc u >= b_acc (upper input rows negated) for the acceptance test
        inp = self._rows >= self._n_cbf
        self._inp_entries = np.flatnonzero(inp)
        acc = sp.coo_matrix((np.arange(1, nnz + inp.sum() + 1, dtype=float),
                             (np.concatenate([self._rows, self.m_rows + self._rows[inp] - self._n_cbf]),
                              np.concatenate([self._cols, self._cols[inp]]))),
                            shape=(self.m_rows + 2 * N, 2 * N)).tocsr()
        acc.sort_indices()
        self._perm_acc = acc.data.astype(int) - 1
        self._A_acc = acc
        # row keys (sorted) for carrying the active set across a rebuild
        self._obs_keys = obs[:, 0] * max(M, 1) + obs[:, 1]
        self._pair_keys = pairs[:, 0] * N + pairs[:, 1]
        self._Eo, self._co, self._rho2o = self._Es[obs[:, 1]], self._centers[obs[:, 1]], self._rho2[obs[:, 1]]
        inp_agent = np.repeat(np.arange(N), 2)
        self._row_agent = (np.concatenate([obs[:, 0], pairs[:, 0], inp_agent]).astype(np.int64),
                           np.concatenate([obs[:, 0], pairs[:, 1], inp_agent]).astype(np.int64))
        self._osqp = None

    def _select_pairs(self, states: np.ndarray) -> None:
        """Drop rows that no admissible input can violate, which leaves the QP's solution
        unchanged: pair rows with ``alpha_pair h_ik >= 4 ||d|| u_max`` (implied by
        ``||d|| >= r_need``) and obstacle rows with ``alpha h_j >= ||grad h_j|| u_max``
        (implied by ``||p_i - c_j|| >= r_need_obs[j]``). The kept sets are the rows within
        ``r_need + buffer`` (``r_need_obs[j] + buffer``) of the points ``p_b`` of the last
        selection (k-d tree queries, no all-pairs distances) and are rebuilt only when an
        excluded row comes within its radius.

        Cheap completeness test (a Verlet-list bound): every excluded pair had
        ``||d|| >= r_need + buffer`` at ``p_b``, so with ``delta = max_i ||p_i - p_b,i||`` it
        still has ``||d|| >= r_need + buffer - 2 delta >= r_need`` while ``2 delta <= buffer``
        (``delta <= buffer`` for obstacle rows); only when the bound fails are the rows within
        the radii queried (k-d tree) and compared with the kept sets.

        Rows within a step: a dropped row holds for every admissible input (that is what the radii
        state; with sampled-data rows they use ``(1 + kappa) u_max`` and the clipped gains), so
        the sampled-data theorem (module docstring) covers it like a kept row.
        """
        if not self.prune:
            return
        from scipy.spatial import cKDTree

        N = self.n
        p = lookahead_point(states, self.robot.lookahead)
        tree = None
        if self._p_build is not None:
            dp = p - self._p_build
            delta = float(np.sqrt(np.max(np.einsum("ij,ij->i", dp, dp))))
            check_pairs, check_obs = 2 * delta > self.buffer, delta > self.buffer
            if not (check_pairs or check_obs):
                return
            tree = cKDTree(p)
            trigger = False
            if check_pairs and N > 1:
                c = _near(tree, None, self.r_need)
                c = c[np.linalg.norm(p[c[:, 0]] - p[c[:, 1]], axis=1) < self.r_need]
                trigger = not _all_in(c[:, 0] * N + c[:, 1], self._pair_keys)
            if not trigger and check_obs and len(self.barriers):
                c = _near(tree, self._obs_tree, float(self.r_need_obs.max()))
                c = c[np.linalg.norm(p[c[:, 0]] - self._centers[c[:, 1]], axis=1) < self.r_need_obs[c[:, 1]]]
                trigger = not _all_in(c[:, 0] * len(self.barriers) + c[:, 1], self._obs_keys)
            if not trigger:
                return
        tree = tree or cKDTree(p)
        pairs = np.zeros((0, 2), np.int64)
        if N > 1:
            pairs = _near(tree, None, self.r_need + self.buffer)
            pairs = pairs[np.linalg.norm(p[pairs[:, 0]] - p[pairs[:, 1]], axis=1) < self.r_need + self.buffer]
            pairs = pairs[np.argsort(pairs[:, 0] * N + pairs[:, 1], kind="stable")]
        obs = np.zeros((0, 2), np.int64)
        M = len(self.barriers)
        if M:
            obs = _near(tree, self._obs_tree, float(self.r_need_obs.max()) + self.buffer)
            obs = obs[np.linalg.norm(p[obs[:, 0]] - self._centers[obs[:, 1]], axis=1)
                      < self.r_need_obs[obs[:, 1]] + self.buffer]
            obs = obs[np.argsort(obs[:, 0] * M + obs[:, 1], kind="stable")]
        self._build(pairs, obs)
        self._p_build = p.copy()
        self.rebuilds += 1

    # ----------------------------------------------------------------- rows
    def _kept_rows(self, states: np.ndarray):
        """COO values ``(nnz,)`` and bounds ``l, u`` ``(m_rows,)`` of the kept rows."""
        if self._p_build is None and self.prune:
            self._select_pairs(states)
        N = self.n
        rob = self.robot
        p = lookahead_point(states, rob.lookahead)
        th = states[:, 2]
        c, s = np.cos(th), np.sin(th)
        self._cos, self._sin = c, s
        w = p[self.obs[:, 0]] - self._co
        Ew = np.einsum("kij,kj->ki", self._Eo, w)
        h_obs = np.einsum("ki,ki->k", w, Ew) - self._rho2o
        g_obs = 2.0 * Ew
        d = p[self.pairs[:, 0]] - p[self.pairs[:, 1]]
        h_pair = np.einsum("ij,ij->i", d, d) - self.D ** 2
        # every row is divided by its norm (same feasible set, better conditioned for ADMM)
        so = 1.0 / np.maximum(np.linalg.norm(g_obs, axis=1), 1e-12)
        sp_ = 1.0 / np.maximum(2.0 * np.sqrt(2.0) * np.linalg.norm(d, axis=1), 1e-12)
        aw = rob.lookahead * rob.omega_max        # omega bound as a bound on n . u_p
        if self.sample_time is None:
            vals = np.concatenate([g_obs[:, 0] * so, g_obs[:, 1] * so,
                                   2 * d[:, 0] * sp_, 2 * d[:, 1] * sp_, -2 * d[:, 0] * sp_, -2 * d[:, 1] * sp_,
                                   c, s, -s, c])
            lo_in, hi_in = self._input_bounds(aw)
            lo = np.concatenate([-self.alpha * h_obs * so, -self.alpha_pair * h_pair * sp_, lo_in])
        else:
            # chapter 7's sampled-data rows: grad h . u - |grad h| kappa sigma_i n_i . u_i per robot
            # (cbfkit.wmr.sampled_rows), right-hand side -alpha_s max(h, 0)
            sg, dt, a = self._sigma, self.sample_time, rob.lookahead
            io, i1, i2 = self.obs[:, 0], self.pairs[:, 0], self.pairs[:, 1]
            wo = dt / a * curvature_coefficient(g_obs, th[io], rob, dt) * sg[io]
            w1 = dt / a * curvature_coefficient(2 * d, th[i1], rob, dt) * sg[i1]
            w2 = dt / a * curvature_coefficient(-2 * d, th[i2], rob, dt) * sg[i2]
            vals = np.concatenate([(g_obs[:, 0] + wo * s[io]) * so, (g_obs[:, 1] - wo * c[io]) * so,
                                   (2 * d[:, 0] + w1 * s[i1]) * sp_, (2 * d[:, 1] - w1 * c[i1]) * sp_,
                                   (-2 * d[:, 0] + w2 * s[i2]) * sp_, (-2 * d[:, 1] - w2 * c[i2]) * sp_,
                                   c, s, -s, c])
            lo_in, hi_in = self._input_bounds(aw)
            lo_in, hi_in = lo_in.copy(), hi_in.copy()
            lo_in[1::2] = np.where(sg > 0, 0.0, -aw)        # sigma_i omega_i >= 0
            hi_in[1::2] = np.where(sg > 0, aw, 0.0)
            lo = np.concatenate([-self.alpha_s * np.maximum(h_obs, 0.0) * so,
                                 -self.alpha_pair_s * np.maximum(h_pair, 0.0) * sp_, lo_in])
        hi = np.concatenate([np.full(len(h_obs) + len(d), np.inf), hi_in])
        return vals, lo, hi, p

    def _input_bounds(self, aw: float):
        """The input rows' bounds ``(2N,)`` each, ``(v_min, -aw)`` / ``(v_max, aw)`` per agent (cached)."""
        key = (self.robot.v_min, self.robot.v_max, aw)
        if getattr(self, "_in_bounds_key", None) != key:
            N = self.n
            self._in_bounds = (np.ravel(np.column_stack([np.full(N, self.robot.v_min), np.full(N, -aw)])),
                               np.ravel(np.column_stack([np.full(N, self.robot.v_max), np.full(N, aw)])))
            self._in_bounds_key = key
        return self._in_bounds

    def barrier_values(self, states: np.ndarray) -> np.ndarray:
        """Values of *all* barriers at ``states`` ``(N, 3)``: ``N*M`` obstacle rows
        (agent-major), then all ``N(N-1)/2`` pairs (lexicographic), ``O(N M + N^2)``."""
        from scipy.spatial.distance import pdist

        p = lookahead_point(states, self.robot.lookahead)
        N, M = self.n, len(self.barriers)
        out = np.empty(N * M + N * (N - 1) // 2)
        if M:
            # w0 (E00 w0 + E01 w1) + w1 (E10 w0 + E11 w1) - rho^2 per (agent, obstacle), in place
            # in the same order of operations (the same bits as the expression, fewer (N, M) arrays)
            E = self._Es
            w0 = p[:, 0, None] - self._centers[None, :, 0]         # (N, M)
            w1 = p[:, 1, None] - self._centers[None, :, 1]
            h = out[:N * M].reshape(N, M)
            t = np.multiply(E[:, 0, 1], w1)
            np.multiply(E[:, 0, 0], w0, out=h)
            h += t
            h *= w0
            np.multiply(E[:, 1, 0], w0, out=w0)
            np.multiply(E[:, 1, 1], w1, out=t)
            w0 += t
            w0 *= w1
            h += w0
            h -= self._rho2
        if N > 1:
            np.subtract(pdist(p, "sqeuclidean"), self.D ** 2, out=out[N * M:])
        return out

    def rows(self, states: np.ndarray):
        """COO values ``(nnz,)``, bounds ``l, u`` ``(m_rows,)`` of the kept rows, and the
        values of *all* barriers (:meth:`barrier_values`) at ``states`` ``(N, 3)``."""
        vals, lo, hi, _ = self._kept_rows(states)
        return vals, lo, hi, self.barrier_values(states)

    def dense_rows(self, states: np.ndarray):
        """The same constraints as ``A u >= b`` (two-sided rows split), dense, for cvxpy."""
        vals, lo, hi, h = self.rows(states)
        A = np.zeros((self.m_rows, 2 * self.n))
        A[self._rows, self._cols] = vals
        fin = np.isfinite(hi)
        return np.vstack([A, -A[fin]]), np.concatenate([lo, -hi[fin]]), h

    # ---------------------------------------------------------------- solve
    def _to_vw(self, states, up):
        return unicycle_input_from_point_velocity(states, up, self.robot.lookahead)

    def solve(self, states, up_ref, *, solver: str = "osqp") -> QpStep:
        """Filter the nominal point velocities ``up_ref`` ``(N, 2)`` at ``states`` ``(N, 3)``.

        ``solver``: ``"auto"``, ``"daqp"``, ``"split"``, ``"osqp"`` (module docstring); any
        other string is passed to :func:`cbfkit.qp.cbf_qp` as the cvxpy solver (e.g.
        ``"CLARABEL"``, ``"OSQP"``). The default stays ``"osqp"`` for the single-robot users
        (:mod:`cbfkit.wmr`); :func:`run` and :func:`controller` use ``"auto"``.

        A result is ``"optimal"`` only if it satisfies every kept row to a tolerance relative
        to that row (:func:`cbfkit.qp.satisfies_rows`). Before a failure is reported, a
        direct path retries: the chosen back end (``"daqp"``/``"split"``), then
        warm-started OSQP, then a cold-started OSQP, then cvxpy with CLARABEL (which has its
        own retries, :func:`cbfkit.qp.cbf_qp`); ``QpStep.retries`` counts the attempts after
        the first, and the status of a step that every attempt failed is ``"infeasible"`` if
        one of them certified infeasibility, else the first attempt's status.
        """
        states = as_array("states", states, (self.n, 3))
        up_ref = as_array("up_ref", up_ref, (self.n, 2))
        self._select_pairs(states)
        self.set_turn_directions(states, up_ref)
        if solver == "auto":
            solver = ("daqp" if self.n <= DAQP_MAX_N else "split") if _has_daqp() else "osqp"
        if self.n == 1 and self.sample_time is not None:   # one robot: the better turn direction (exact)
            first = self._solve_once(states, up_ref, solver)
            if first.u_p is not None:
                w = float(np.cos(states[0, 2]) * first.u_p[0, 1] - np.sin(states[0, 2]) * first.u_p[0, 0])
                if np.array_equal(first.u_p, up_ref) or self._sigma[0] * w > 1e-6 * self.robot.lookahead * self.robot.omega_max:
                    return first     # strictly inside the half sigma omega > 0: optimal with |omega|
            self._sigma = -self._sigma
            second = self._solve_once(states, up_ref, solver)
            cost = lambda st: float(np.sum((st.u_p - up_ref) ** 2)) if st.u_p is not None else np.inf  # noqa: E731
            if cost(second) < cost(first):
                return second
            self._sigma = -self._sigma
            return first
        return self._solve_once(states, up_ref, solver)

    def _solve_once(self, states, up_ref, solver: str) -> QpStep:
        if solver in DIRECT_SOLVERS:
            return self._solve_direct(states, up_ref, solver)
        A, b, h = self.dense_rows(states)
        t0 = time.perf_counter()
        res = cbf_qp(up_ref.ravel(), A, b, method="cvxpy", solver=solver)
        dt = time.perf_counter() - t0
        if not res.ok:
            return QpStep(None, None, h, res.status, dt, res.retries, solver)
        up = res.u.reshape(self.n, 2)
        return QpStep(up, self._to_vw(states, up), h, OPTIMAL, dt, res.retries, solver)

    def set_turn_directions(self, states: np.ndarray, up_ref: np.ndarray) -> None:
        """Fix each robot's turn direction ``sigma_i`` for the period (sampled-data rows):
        :func:`cbfkit.wmr.turn_direction` of its reference and its kept obstacle and pair rows
        (a pair row's push shared equally by its two robots); :meth:`solve` calls it after the
        row selection, and :meth:`rows` / :meth:`dense_rows` / :meth:`row_violations` use the
        last directions."""
        from .wmr import turn_direction

        S = np.asarray(states, float)
        u = np.asarray(up_ref, float)
        if self.sample_time is None:
            return
        p = lookahead_point(S, self.robot.lookahead)
        push = np.zeros_like(u)
        if len(self.obs):
            i = self.obs[:, 0]
            w = p[i] - self._co
            g = 2.0 * np.einsum("kij,kj->ki", self._Eo, w)
            h = np.einsum("ki,ki->k", w, g) / 2.0 - self._rho2o
            viol = np.maximum(-self.alpha_s * np.maximum(h, 0.0) - np.einsum("ij,ij->i", g, u[i]), 0.0)
            np.add.at(push, i, (viol / np.maximum(np.einsum("ij,ij->i", g, g), 1e-300))[:, None] * g)
        if len(self.pairs):
            i, k = self.pairs[:, 0], self.pairs[:, 1]
            d = p[i] - p[k]
            h = np.einsum("ij,ij->i", d, d) - self.D ** 2
            viol = np.maximum(-self.alpha_pair_s * np.maximum(h, 0.0)
                              - 2.0 * np.einsum("ij,ij->i", d, u[i] - u[k]), 0.0)
            step = (viol / np.maximum(8.0 * np.einsum("ij,ij->i", d, d), 1e-300))[:, None] * 2.0 * d
            np.add.at(push, i, step)
            np.add.at(push, k, -step)
        self._sigma = np.asarray(turn_direction(S[:, 2], u + push), float).reshape(self.n)

    def _accept(self, x, vals, lo, hi, up_ref, tol: float) -> bool:
        """Does ``x`` satisfy every kept row ``lo <= A x <= hi``, each to the tolerance ``tol``
        relative to that row (:func:`cbfkit.qp.satisfies_rows` with ``atol = u_max``, the largest
        admissible point speed, as the absolute floor)?"""
        A = self._A_acc
        d = np.concatenate([vals, -vals[self._inp_entries]])[self._perm_acc]
        A.data = d
        b = np.concatenate([lo, -hi[self._n_cbf:]])
        if not np.all(np.isfinite(x)):
            return False
        r = A @ x
        neg = np.flatnonzero(r < b)          # only these rows can have a non-zero violation
        if not len(neg):
            return True
        # satisfies_rows on the rows neg, by products with |A| and A∘A over all rows (no row
        # slicing of the sparse matrix): violation / (|b| + |A| w + tol ||a_i||) <= tol
        w = np.abs(x)                        # (u_ref not in the scale: issue 25, finding 2)
        A.data = np.abs(d)
        aw = (A @ w)[neg]
        A.data = d * d
        nrm = np.sqrt((A @ np.ones(len(x)))[neg])
        A.data = d
        viol = b[neg] - r[neg]
        # the absolute floor atol = u_max (m/s, the largest admissible point speed): the input
        # bounds, not the nominal, set how large a row's terms can be; without it a degenerate
        # vertex near u = 0 (robots at rest, many rows with b = 0) has no scale at all and the
        # back ends' points are refused there (7-11 of 100 multi-robot scenes after issue 25)
        scale = np.abs(b[neg]) + aw + self.u_max * nrm
        return bool(np.all((scale > 0) & (viol / np.where(scale > 0, scale, 1.0) <= tol)))

    def _refine(self, x, y, vals, lo, hi, up_ref, max_active: int = 400, rounds: int = 4):
        """OSQP's point, made exact on its active rows where that is possible, or ``None``.

        OSQP stops at its tolerance ``eps`` (and its own polish often fails at the degenerate
        vertices of these QPs), so its point may violate a row by about ``eps`` of the row's
        terms; held against a barrier for many steps, h then creeps below 0 (the held-arc rows'
        right-hand side ``-alpha max(h, 0)`` only forbids a decrease: -1.2e-6 on the audit's seed
        28 when its points were accepted at ``10 eps`` relative with the warm solves failing).

        1. An active-set step: ``S`` the rows with a multiplier (``|y| > 1e-9``, in the ``A u >= b``
           form of :meth:`_accept`); the projection of ``u_ref`` on ``A_S u = b_S`` (least squares),
           rows it violates added to ``S`` (at most ``rounds`` times); accepted when every row holds
           at 1e-9 relative and nonnegative least squares gives multipliers ``lam >= 0`` with
           ``A_S' lam = u - u_ref`` to 1e-9 (stationarity): the answer, exact to round-off.
        2. Else OSQP's point if it holds every row at 1e-9 relative (:meth:`_accept`).
        3. At a degenerate vertex (more active rows than unknowns, nearly dependent) that step can
           fail; then OSQP's point is a *loose* answer if it holds every row at
           :data:`cbfkit.qp.SOLVER_RTOL` relative, the tolerance of every iterative back end of
           :func:`cbfkit.qp.cbf_qp`: the caller tries the next back ends first and returns it
           only if none of them gives an exact answer.
        Returns ``(u, exact)``, or ``(None, False)``."""
        from scipy.optimize import nnls

        m, nc = self.m_rows, self._n_cbf
        if y.shape == (m,) and np.all(np.isfinite(y)):
            A = self._A_acc
            A.data = np.concatenate([vals, -vals[self._inp_entries]])[self._perm_acc]
            b = np.concatenate([lo, -hi[nc:]])
            S = np.flatnonzero(np.concatenate([-y, y[nc:]]) > 1e-9)   # >= 0 on the active side
            for _ in range(rounds):
                if len(S) > max_active:
                    break
                As = A[S].toarray()
                u = up_ref + np.linalg.lstsq(As, b[S] - As @ up_ref, rcond=None)[0] if len(S) else up_ref.copy()
                if self._accept(u, vals, lo, hi, up_ref, 1e-9):
                    lam, res = nnls(As.T, u - up_ref) if len(S) else (None, 0.0)
                    if res <= 1e-9 * max(float(np.linalg.norm(u - up_ref)), 1e-300):
                        return u, True
                    break
                A.data = np.concatenate([vals, -vals[self._inp_entries]])[self._perm_acc]
                new = np.setdiff1d(np.flatnonzero(A @ u < b), S)
                if not len(new):
                    break
                S = np.union1d(S, new)
        if self._accept(x, vals, lo, hi, up_ref, 1e-9):
            return x, True
        return (x, False) if self._accept(x, vals, lo, hi, up_ref, SOLVER_RTOL) else (None, False)

    def row_violations(self, states: np.ndarray, u_p: np.ndarray) -> np.ndarray:
        """Relative violation (:func:`cbfkit.qp.row_violation`) of every kept row (all rows
        when ``prune=False``; upper input rows after the lower ones) at the point
        velocities ``u_p`` ``(N, 2)``, the states ``(N, 3)``."""
        from .qp import row_violation

        states = as_array("states", states, (self.n, 3))
        u = as_array("u_p", u_p, (self.n, 2)).ravel()
        vals, lo, hi, _ = self._kept_rows(states)
        A = self._A_acc
        A.data = np.concatenate([vals, -vals[self._inp_entries]])[self._perm_acc]
        return row_violation(u, A, np.concatenate([lo, -hi[self._n_cbf:]]))

    def _osqp_solver(self, q, Ax, lo, hi, warm_x):
        osqp = require("osqp", "cvxpy")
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

    def _step(self, states, x, h_fn, status, dt, retries, solver):
        self._x_prev = np.asarray(x, float).copy()
        up = self._x_prev.reshape(self.n, 2)
        return QpStep(up, self._to_vw(states, up), h_fn(), status, dt, retries, solver)

    def _solve_direct(self, states, up_ref, solver: str) -> QpStep:
        osqp = require("osqp", "cvxpy")

        vals, lo, hi, _ = self._kept_rows(states)
        h_fn = lambda: self.barrier_values(states)  # noqa: E731
        q = -2.0 * up_ref.ravel()
        Ax = vals[self._perm]
        t0 = time.perf_counter()
        A = self._A_csr
        A.data = vals[self._perm_csr]
        u0 = up_ref.ravel()
        r0 = A @ u0
        if np.all(r0 >= lo) and np.all(r0 <= hi):     # u_ref satisfies every row: it is the solution
            self._active = None
            return self._step(states, u0, h_fn, OPTIMAL, time.perf_counter() - t0, 0, "u_ref")
        statuses, notes, attempt = [], [], 0
        loose = []            # points that hold every row at SOLVER_RTOL only (:meth:`_refine`)
        if solver in ("daqp", "split"):
            x, st, msg = (self._daqp_dense(vals, lo, hi, u0) if solver == "daqp"
                          else self._split(A, lo, hi, u0, vals))
            if x is not None and self._accept(x, vals, lo, hi, up_ref, 1e-9):
                return self._step(states, x, h_fn, OPTIMAL, time.perf_counter() - t0, 0, solver)
            if x is not None:
                st, msg = SOLVER_ERROR, "daqp point violates a row beyond tolerance"
                if self._accept(x, vals, lo, hi, up_ref, SOLVER_RTOL):
                    loose.append((x, solver))
            statuses.append(st); notes.append(f"{solver}: {msg}")
            attempt = 1
        if self._osqp is None:
            self._osqp = self._osqp_solver(q, Ax, lo, hi, self._x_prev)
        else:
            self._osqp.update(q=q, l=lo, u=hi, Ax=Ax)
        res = self._osqp.solve(raise_error=False)
        S = osqp.SolverStatus
        for k in range(2):
            self.last_info = res.info
            st = res.info.status_val
            x, exact = None, False
            if st == S.OSQP_SOLVED:
                # OSQP: y < 0 at an active lower bound, > 0 at an upper one
                y = np.asarray(getattr(res, "y", None) if getattr(res, "y", None) is not None else np.nan, float)
                x, exact = self._refine(np.asarray(res.x, float), y, vals, lo, hi, u0)
                if x is not None and not exact:
                    loose.append((x, "osqp"))
            if exact:
                act = np.flatnonzero(np.abs(y) > 1e-9)
                self._active = self._active_keys(act, np.where(y[act] < 0, 1.0, -1.0))
                return self._step(states, x, h_fn, OPTIMAL, time.perf_counter() - t0, attempt + k, "osqp")
            if st in (S.OSQP_PRIMAL_INFEASIBLE, S.OSQP_PRIMAL_INFEASIBLE_INACCURATE):
                statuses.append(INFEASIBLE)
            else:
                statuses.append(SOLVER_ERROR)
            notes.append(("osqp solution violates a row beyond tolerance" if x is None else
                          "osqp solution holds every row to SOLVER_RTOL only") if st == S.OSQP_SOLVED
                         else f"osqp {res.info.status}")
            if k == 0:   # cold start: a fresh solver, no warm start
                self._osqp = self._osqp_solver(q, Ax, lo, hi, None)
                res = self._osqp.solve(raise_error=False)
        # last resort: the same rows through cvxpy (CLARABEL, then its own retries)
        Ad, b, _ = self.dense_rows(states)
        r = cbf_qp(up_ref.ravel(), Ad, b, method="cvxpy", solver="CLARABEL")
        dt = time.perf_counter() - t0
        retries = attempt + 2 + r.retries
        if r.ok:
            self._osqp = None          # rebuilt, warm-started from this point, at the next step
            return self._step(states, r.u, h_fn, OPTIMAL, dt, retries, "cvxpy CLARABEL")
        if loose:                      # no exact answer: the first that holds every row at SOLVER_RTOL
            self._osqp = None
            return self._step(states, loose[0][0], h_fn, OPTIMAL, dt, retries, loose[0][1])
        status = INFEASIBLE if INFEASIBLE in statuses + [r.status] else statuses[0]
        notes.append(f"cvxpy CLARABEL: {r.status}")
        return QpStep(None, None, h_fn(), status, dt, retries, "", "; ".join(notes))

    # ------------------------------------------------------------- DAQP back ends
    def _active_keys(self, W: np.ndarray, side: np.ndarray):
        """Row indices ``W`` with sides (+1 lower, -1 upper) as pattern-independent keys."""
        K, P_ = len(self.obs), len(self.pairs)
        cls = np.where(W < K, 0, np.where(W < K + P_, 1, 2))
        key = np.where(cls == 0, self._obs_keys[np.minimum(W, max(K - 1, 0))] if K else 0,
                       np.where(cls == 1, self._pair_keys[np.clip(W - K, 0, max(P_ - 1, 0))] if P_ else 0,
                                W - K - P_))
        return cls, key, side

    def _warm_rows(self):
        """The previous solution's active rows mapped into the current pattern."""
        if self._active is None:
            return np.zeros(0, np.int64), np.zeros(0)
        cls, key, side = self._active
        K, P_ = len(self.obs), len(self.pairs)
        out_w, out_s = [], []
        for c, keys, off in ((0, self._obs_keys, 0), (1, self._pair_keys, K)):
            sel = cls == c
            if not sel.any() or not len(keys):
                continue
            pos = np.searchsorted(keys, key[sel])
            ok = (pos < len(keys)) & (keys[np.minimum(pos, len(keys) - 1)] == key[sel])
            out_w.append(off + pos[ok]); out_s.append(side[sel][ok])
        sel = cls == 2
        out_w.append(K + P_ + key[sel]); out_s.append(side[sel])
        return np.concatenate(out_w).astype(np.int64), np.concatenate(out_s).astype(float)

    def _eye2(self, k: int) -> np.ndarray:
        """``2 I_k`` (cached): the Hessian of ``||u - u_ref||^2``."""
        H = self._eyes.get(k)
        if H is None:
            H = self._eyes[k] = 2.0 * np.eye(k)
        return H

    def _daqp_dense(self, vals, lo, hi, u0):
        """The whole QP, dense, by DAQP (cold: its warm start took more iterations here).
        Returns ``(x or None, status, message)``; the caller checks the point (:meth:`_accept`)."""
        Ad = np.zeros((self.m_rows, 2 * self.n))
        Ad[self._rows, self._cols] = vals
        st, x, lam, msg = daqp_solve(self._eye2(2 * self.n), -2.0 * u0, Ad,
                                     np.where(np.isfinite(hi), hi, 1e30), np.where(np.isfinite(lo), lo, -1e30),
                                     np.zeros(self.m_rows, np.intc), check=False)
        if st != OPTIMAL:
            return None, st, msg
        lam = np.asarray(lam, float)
        act = np.flatnonzero(lam != 0)
        self._active = self._active_keys(act, np.where(lam[act] < 0, 1.0, -1.0))
        return np.asarray(x, float), OPTIMAL, ""

    def _split(self, A, lo, hi, u0, vals, max_rounds: int = 50):
        """Exact solution by constraint generation and decomposition, each part by DAQP.

        ``C`` (candidate rows) starts as the previous step's active rows plus the rows that
        ``u0`` or the previous answer violate. The QP restricted to ``C`` splits into
        independent parts: the connected components of the agents linked by a pair row of
        ``C``. An agent with only input rows in ``C`` is the projection of ``u0_i`` on its
        rectangle ``[v_min, v_max] x [-a omega_max, a omega_max]`` in the frame
        ``(e_i, n_i)`` (a clip); every other part is a small dense QP solved by DAQP (cold:
        DAQP's warm start took more iterations on these problems). Rows the combined point
        violates join ``C`` and the parts they touch are solved again. ``C`` only grows, so
        this ends; the last point is optimal for a relaxation of the QP (rows between ``C``
        and all) and satisfies every row, hence is optimal for the full QP. Returns
        ``(x or None, status, message)``; each part's point is checked once, in the whole
        (here, then by :meth:`_accept`)."""
        N = self.n
        nc = self._n_cbf
        r1, r2 = self._row_agent
        C = np.zeros(self.m_rows, bool)
        W, _ = self._warm_rows()
        C[W] = True
        r = A @ u0
        C |= (r < lo) | (r > hi)
        if self._x_prev is not None:         # rows the previous answer violates now: likely active
            r = A @ self._x_prev
            C |= (r < lo) | (r > hi)
        rob = self.robot
        aw = rob.lookahead * rob.omega_max
        lam_all = np.zeros(self.m_rows)
        x = u0.copy()
        dirty = np.ones(N, bool)             # agents whose part must be (re)solved
        ub = np.where(np.isfinite(hi), hi, 1e30); lb = np.where(np.isfinite(lo), lo, -1e30)
        sense0 = np.zeros(self.m_rows, np.intc)   # DAQP cold (sense 0)
        q0 = -2.0 * u0
        for rnd in range(max_rounds):
            self.last_rounds = rnd + 1
            rows = np.flatnonzero(C)
            cbf = rows[rows < nc]
            pr = cbf[cbf >= len(self.obs)]
            coupled = np.zeros(N, bool)
            coupled[r1[cbf]] = True
            coupled[r2[cbf]] = True
            ncomp, lab = _components(N, r1[pr], r2[pr])
            # agents with input rows only: clip in the frame (e_i, n_i)
            clip = np.zeros(N, bool); clip[r1[rows]] = True; clip &= ~coupled
            ci = np.flatnonzero(clip)
            if len(ci):
                e = np.column_stack([self._cos[ci], self._sin[ci]])
                nv = np.column_stack([-e[:, 1], e[:, 0]])
                ue = u0.reshape(N, 2)[ci]
                a_e = np.clip(np.einsum("ij,ij->i", ue, e), rob.v_min, rob.v_max)
                a_n = np.clip(np.einsum("ij,ij->i", ue, nv), lo[nc + 2 * ci + 1], hi[nc + 2 * ci + 1])
                x.reshape(N, 2)[ci] = a_e[:, None] * e + a_n[:, None] * nv
            # coupled parts touched by new rows: DAQP on each (dense blocks from the COO entries)
            dirty_comp = np.zeros(ncomp, bool); dirty_comp[lab[dirty & coupled]] = True
            ag = np.flatnonzero(coupled & dirty_comp[lab])
            if len(ag):
                ag = ag[np.argsort(lab[ag], kind="stable")]
                rows_c = rows[coupled[r1[rows]] & dirty_comp[lab[r1[rows]]]]
                rows_c = rows_c[np.argsort(lab[r1[rows_c]], kind="stable")]
                la, lr = lab[ag], lab[r1[rows_c]]
                sa = np.flatnonzero(np.concatenate([[True], la[1:] != la[:-1]]))
                ea = np.append(sa[1:], len(ag))
                sr = np.searchsorted(lr, la[sa]); er = np.searchsorted(lr, la[sa], side="right")
                ci_of = np.full(N, -1); ci_of[la[sa]] = np.arange(len(sa))       # component -> block
                loc_a = np.empty(N, np.int64); loc_a[ag] = np.arange(len(ag)) - sa[ci_of[la]]
                loc_r = np.full(self.m_rows, -1); loc_r[rows_c] = np.arange(len(rows_c)) - sr[ci_of[lr]]
                ncol = 2 * (ea - sa)
                off = np.concatenate([[0], np.cumsum((er - sr) * ncol)])
                ent = np.flatnonzero(loc_r[self._rows] >= 0)
                er_, ec_ = self._rows[ent], self._cols[ent]
                blk = ci_of[lab[r1[er_]]]
                flat = np.zeros(int(off[-1]))
                flat[off[blk] + loc_r[er_] * ncol[blk] + 2 * loc_a[ec_ // 2] + ec_ % 2] = vals[ent]
                cols_all = np.empty(2 * len(ag), np.int64)          # the columns of agents ag, in order
                cols_all[0::2], cols_all[1::2] = 2 * ag, 2 * ag + 1
                for c0, c1, s0, s1, o0, o1 in zip((2 * sa).tolist(), (2 * ea).tolist(), sr.tolist(),
                                                  er.tolist(), off[:-1].tolist(), off[1:].tolist()):
                    cols = cols_all[c0:c1]
                    rc = rows_c[s0:s1]
                    nk = c1 - c0
                    st, xc, lam_c, msg = daqp_solve(self._eye2(nk), q0[cols], flat[o0:o1].reshape(s1 - s0, nk),
                                                    ub[rc], lb[rc], sense0[:s1 - s0], check=False)
                    if st != OPTIMAL:
                        return None, st, msg
                    x[cols] = xc
                    lam_all[rc] = lam_c
            r = A @ x
            tol = 1e-12 * (1.0 + np.abs(r))
            new = ((r < lo - tol) | (r > hi + tol)) & ~C
            if not new.any():
                if not np.all(np.isfinite(x)):
                    return None, SOLVER_ERROR, "daqp: non-finite point"
                act = np.flatnonzero(lam_all != 0)
                # clipped agents: their input rows at a bound are active
                at_lo, at_hi = np.abs(r[nc:] - lo[nc:]) <= 1e-12, np.abs(r[nc:] - hi[nc:]) <= 1e-12
                ib = np.flatnonzero(clip[r1[nc:]] & (at_lo | at_hi)) + nc
                sides = np.concatenate([np.where(lam_all[act] < 0, 1.0, -1.0), np.where(at_lo[ib - nc], 1.0, -1.0)])
                self._active = self._active_keys(np.concatenate([act, ib]), sides)
                return x, OPTIMAL, ""
            C |= new
            dirty[:] = False
            nr = np.flatnonzero(new)
            dirty[r1[nr]] = True
            dirty[r2[nr]] = True
        return None, SOLVER_ERROR, f"daqp: no convergence in {max_rounds} rounds"


def _components(N: int, e1: np.ndarray, e2: np.ndarray) -> tuple[int, np.ndarray]:
    """Connected components of the graph on ``N`` nodes with edges ``(e1[i], e2[i])``:
    ``(n_labels, lab (N,))`` with ``lab[i] == lab[j]`` iff ``i`` and ``j`` are connected and every
    label ``< n_labels``. Few edges (the usual case): a union-find on Python ints (labels are
    root nodes, ``n_labels = N``); many: scipy's ``connected_components``."""
    if len(e1) > 400:
        import scipy.sparse as sp
        from scipy.sparse.csgraph import connected_components

        return connected_components(sp.csr_matrix((np.ones(len(e1)), (e1, e2)), shape=(N, N)), directed=False)
    parent: dict = {}

    def find(v: int) -> int:
        root = v
        while root in parent:
            root = parent[root]
        while v != root:                       # path compression
            parent[v], v = root, parent[v]
        return root

    for a, b in zip(e1.tolist(), e2.tolist()):
        ra, rb = find(a), find(b)
        if ra != rb:
            parent[ra] = rb
    lab = np.arange(N)
    if parent:
        keys = list(parent)
        lab[keys] = [find(v) for v in keys]
    return N, lab


def _has_daqp() -> bool:
    """Is DAQP (the optional extra ``fast``) installed?"""
    from .qp import _daqp_module

    return _daqp_module() is not None


def _all_in(keys: np.ndarray, sorted_keys: np.ndarray) -> bool:
    """Is every element of ``keys`` in the sorted array ``sorted_keys``?"""
    if not len(keys):
        return True
    if not len(sorted_keys):
        return False
    pos = np.minimum(np.searchsorted(sorted_keys, keys), len(sorted_keys) - 1)
    return bool(np.all(sorted_keys[pos] == keys))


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


def controller(scene: MultiRobotScene, *, solver: str = "auto", qp: CentralizedCbfQp | None = None,
               timings: list | None = None, sampling: str = "hold"):
    """``(t, x) -> ControlStep`` with ``x`` the stacked ``(3N,)`` state and ``u`` the
    stacked ``(v_i, omega_i)``; appends each solver wall time (s) to ``timings``.
    ``solver`` as in :meth:`CentralizedCbfQp.solve` (default ``"auto"``). ``sampling``:
    ``"hold"`` (default) the sampled-data rows for the period ``scene.dt`` (chapter 7's theorem:
    no body touches another or an obstacle at any instant), ``"none"`` the continuous-time rows."""
    from .wmr import SAMPLING_MODES

    if sampling not in SAMPLING_MODES:
        raise CbfkitError(f"sampling must be one of {SAMPLING_MODES}, got {sampling!r}")
    qp = qp or CentralizedCbfQp(scene.n, obstacle_barriers(scene), scene.robot, scene.alpha,
                                scene.alpha_pair, scene.pair_distance,
                                sample_time=scene.dt if sampling == "hold" else None)
    return MultiRobotController(scene, qp, solver, timings), qp


@dataclass(frozen=True, eq=False)
class MultiRobotController:
    """The controller of :func:`controller` (a dataclass, so that it pickles: process pools, Dask)."""

    scene: MultiRobotScene
    qp: CentralizedCbfQp
    solver: str = "auto"
    timings: list | None = None

    def __call__(self, t: float, x: np.ndarray) -> ControlStep:
        scene, a = self.scene, self.scene.robot.lookahead
        S = x.reshape(scene.n, 3)
        up_ref = _nominal(scene, lookahead_point(S, a))
        st = self.qp.solve(S, up_ref, solver=self.solver)
        if self.timings is not None:
            self.timings.append(st.solve_s)
        uref_vw = unicycle_input_from_point_velocity(S, up_ref, a).ravel()
        return ControlStep(None if st.vw is None else st.vw.ravel(), uref_vw, st.h, st.status)


def run(scene: MultiRobotScene, *, solver: str = "auto", t_final: float | None = None,
        straight_lines: bool = True, on_failure: str = "raise", timings: list | None = None,
        sampling: str = "hold") -> Trajectory:
    """Check the deployment conditions, then simulate the N unicycles (RK4, ZOH).
    ``sampling`` as in :func:`controller`.

    ``Trajectory.x`` is ``(T+1, 3N)``; ``h`` ``(T+1, N*M + N(N-1)/2)`` (obstacles, then pairs).
    """
    check_deployment(scene, straight_lines=straight_lines)
    ctrl, qp = controller(scene, solver=solver, timings=timings, sampling=sampling)
    x0 = np.asarray(scene.starts, float).ravel()
    last = lambda x: qp.barrier_values(x.reshape(scene.n, 3))
    return simulate(unicycles(scene.n), ctrl, x0, t_final or scene.t_final, scene.dt,
                    on_failure=on_failure, barrier_values=last)


def summary(scene: MultiRobotScene, res: Trajectory) -> dict:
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
