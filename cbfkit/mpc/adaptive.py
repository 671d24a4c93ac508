"""Adaptive MPC for the unicycle (the baseline of paper A, Table 2).

"Adaptive MPC" in MATLAB's sense: a linear MPC whose prediction model is re-linearised
about the current operating point at every sample. Here, at state ``x0 = (X0, Y0, theta0)``
and previous input ``u0 = (v0, omega0)``, the unicycle (paper A eq. 1)
``x' = B(theta) u`` is linearised as

    e' = A0 e + B0 u,     e = x - x0,
    A0 = [[0, 0, -v0 sin theta0], [0, 0, v0 cos theta0], [0, 0, 0]],   B0 = B(theta0),

(exact, since ``f(x0, u) = B0 u``), and discretised exactly with zero-order hold: ``A0`` is
nilpotent (``A0^2 = 0``), so ``A_d = I + dt A0`` and ``B_d = dt B0 + dt^2/2 A0 B0``. With
``v0 = 0`` the heading would not affect the predicted position, so the linearisation speed
is ``max(v0, v_lin_min)``.

The QP over the horizon ``k = 0 .. N-1`` (decision variables ``e_1..e_N``, ``u_0..u_{N-1}``,
slacks ``s >= 0``):

    min  sum_k q ||z_k - z_g||^2 + q_N ||z_N - z_g||^2 + sum_k u_k^T R u_k
         + sum_k (u_k - u_{k-1})^T R_d (u_k - u_{k-1}) + w_s sum s
    s.t. e_{k+1} = A_d e_k + B_d u_k,  e_0 = 0,   u_min <= u_k <= u_max,
         n_jk . (p_k - c_j) >= rho_j - s_jk        (obstacle j, k = 1..N)

where ``p_k`` is the predicted axle midpoint and ``z_k`` the regulated point: the look-ahead
point ``p + a (cos theta, sin theta)`` (paper A eq. 17) linearised about ``theta0``,
``z ~ z(x0) + e_xy + a (-sin theta0, cos theta0) e_theta`` (``a = 0``: the axle midpoint), so
that the MPC drives the same point to the goal as the look-ahead controllers.

The obstacle row is the tangent half-plane of the (inflated) ellipse ``g_j(p) =
sqrt((p - c_j)^T E_j (p - c_j)) - rho_j >= 0`` linearised at the predicted position
``pbar_k`` of the previous solution (shifted by one sample): ``n_jk = grad g_j(pbar_k)``.
Because ``g_j`` is convex, the half-plane lies inside the safe set ``{g_j >= 0}``, so any
predicted point satisfying it is safe (for a disk it is the supporting line at the radial
projection of ``pbar_k``). The slack makes the QP always feasible; its size is logged.
Solved with Clarabel (interior point) on the assembled sparse QP, or through cvxpy.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from ..errors import CbfkitError, as_array, check_int, check_positive
from ..sim import ControlStep
from ..status import INACCURATE, INFEASIBLE, OPTIMAL, SOLVER_ERROR
from .._optional import require


@dataclass(frozen=True)
class AMPCParams:
    """Adaptive MPC settings (SI units).

    horizon : N samples; dt : prediction step in s (= the control period)
    a : look-ahead distance (m, >= 0) of the regulated point
    q, q_terminal : weights on squared position error (1/m^2) per stage and at the end
    r_v, r_omega : input weights; rd_v, rd_omega : input-rate weights
    v_max, omega_max : bounds ``|v| <= v_max`` m/s (``v >= v_min``), ``|omega| <= omega_max`` rad/s
    v_min : lower speed bound (default ``-v_max``)
    v_lin_min : smallest linearisation speed (m/s), see module docstring
    slack_weight : L1 penalty on obstacle-constraint slack
    backend : "direct" (default): the QP assembled as sparse matrices and handed to Clarabel's
        own API each step (no modelling layer); "cvxpy": the same QP written in cvxpy with
        parameters (used to cross-check the assembly; an order of magnitude slower)
    solver : cvxpy solver name for the cvxpy backend ("CLARABEL", interior point, the default: robust here; or "OSQP",
        which can stop at its iteration limit on this problem and is then reported as failed)
    """

    horizon: int = 20
    dt: float = 0.1
    a: float = 0.0
    q: float = 1.0
    q_terminal: float = 10.0
    r_v: float = 0.05
    r_omega: float = 0.02
    rd_v: float = 0.5
    rd_omega: float = 0.1
    v_max: float = 1.0
    omega_max: float = 2.0
    v_min: float | None = None
    v_lin_min: float = 0.2
    slack_weight: float = 1e3
    solver: str = "CLARABEL"
    backend: str = "direct"

    def __post_init__(self):
        check_int("horizon", self.horizon, 1)
        for n in ("dt", "v_max", "omega_max", "v_lin_min", "slack_weight"):
            check_positive(n, getattr(self, n))
        for n in ("a", "q", "q_terminal", "r_v", "r_omega", "rd_v", "rd_omega"):
            check_positive(n, getattr(self, n), allow_zero=True)
        if self.v_min is not None and not (-np.inf < self.v_min <= self.v_max):
            raise CbfkitError(f"v_min must be in (-inf, v_max={self.v_max}], got {self.v_min}")
        if self.backend not in ("direct", "cvxpy"):
            raise CbfkitError(f"backend must be 'direct' or 'cvxpy', got {self.backend!r}")
        if self.solver not in ("OSQP", "CLARABEL"):
            raise CbfkitError(f"solver must be 'OSQP' or 'CLARABEL', got {self.solver!r}")


def linearise(x0, u0, dt: float, v_lin_min: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Exact ZOH discretisation ``(A_d (3, 3), B_d (3, 2))`` of the unicycle linearised at ``(x0, u0)``."""
    th = float(x0[2])
    v0 = float(u0[0])
    if abs(v0) < v_lin_min:
        v0 = v_lin_min if v0 >= 0 else -v_lin_min
    c, s = np.cos(th), np.sin(th)
    A0 = np.array([[0.0, 0.0, -v0 * s], [0.0, 0.0, v0 * c], [0.0, 0.0, 0.0]])
    B0 = np.array([[c, 0.0], [s, 0.0], [0.0, 1.0]])
    return np.eye(3) + dt * A0, dt * B0 + 0.5 * dt**2 * A0 @ B0


def tangent_halfplane(barrier, pbar) -> tuple[np.ndarray, float]:
    """``(n, r)`` with ``n . p >= r`` the linearisation of ``g = sqrt((p-c)^T E (p-c)) - rho >= 0`` at ``pbar``.

    ``g`` is convex and 1-homogeneous in ``p - c``, so ``g(p) >= n . (p - c) - rho`` with
    ``n = E (pbar - c) / sqrt((pbar - c)^T E (pbar - c))``; hence ``r = rho + n . c``.
    """
    c, E = barrier.c, barrier.Em
    d = np.asarray(pbar, dtype=float) - c
    q = float(np.sqrt(max(d @ E @ d, 1e-18)))
    n = E @ d / q
    return n, float(barrier.rho + n @ c)


def assemble_qp(Ad, Bd, C, grel, u_prev, normals, rhs, params: AMPCParams):
    """Sparse data of the MPC QP in Clarabel's form ``min 1/2 z'Pz + q'z, A z + s = b, s in K``.

    ``z = (e_1..e_N, u_0..u_{N-1}, slack)`` with ``e_k (3,)``, ``u_k (2,)``, ``slack (J*N,)``;
    ``normals (J, N, 2)`` and ``rhs (J, N)`` give the rows ``n . e_xy,k + slack >= rhs``.
    Returns ``(P, q, A, b, cones)`` (``P`` upper triangular, CSC).
    """
    clarabel = require("clarabel", "cvxpy")
    import scipy.sparse as sp

    N = params.horizon
    J = normals.shape[0]
    ne, nu, ns = 3 * N, 2 * N, J * N
    nz = ne + nu + ns
    iu, isl = ne, ne + nu                           # offsets of u_0 and of the slacks
    # ---- cost (dense: the QP has a few hundred variables at most)
    Pd = np.zeros((nz, nz)); q = np.zeros(nz)
    CtC = C.T @ C
    for k in range(N):
        w = params.q_terminal if k == N - 1 else params.q
        Pd[3 * k:3 * k + 3, 3 * k:3 * k + 3] = 2.0 * w * CtC
        q[3 * k:3 * k + 3] = -2.0 * w * C.T @ grel
    R = np.array([params.r_v, params.r_omega]); Rd = np.array([params.rd_v, params.rd_omega])
    D = np.eye(N) - np.eye(N, k=-1)                 # (u_k - u_{k-1}), u_{-1} = u_prev
    DtD = D.T @ D
    for i in range(2):                              # inputs interleaved: u_k = z[iu + 2k + i]
        idx = iu + i + 2 * np.arange(N)
        Pd[np.ix_(idx, idx)] = 2.0 * R[i] * np.eye(N) + 2.0 * Rd[i] * DtD
    q[iu:iu + 2] = -2.0 * Rd * np.asarray(u_prev, float)
    q[isl:] = params.slack_weight
    # ---- dynamics: e_{k+1} - Ad e_k - Bd u_k = 0, e_0 = 0
    Aeq = np.zeros((ne, nz))
    for k in range(N):
        Aeq[3 * k:3 * k + 3, 3 * k:3 * k + 3] = np.eye(3)
        if k > 0:
            Aeq[3 * k:3 * k + 3, 3 * (k - 1):3 * k] = -Ad
        Aeq[3 * k:3 * k + 3, iu + 2 * k:iu + 2 * k + 2] = -Bd
    # ---- inequalities G z <= h: input bounds, obstacle rows, slack >= 0
    v_min = -params.v_max if params.v_min is None else params.v_min
    Gu = np.zeros((2 * nu, nz))
    Gu[:nu, iu:iu + nu] = np.eye(nu); Gu[nu:, iu:iu + nu] = -np.eye(nu)
    hu = np.concatenate([np.tile([params.v_max, params.omega_max], N),
                         np.tile([-v_min, params.omega_max], N)])
    Go = np.zeros((2 * ns, nz)); ho = np.zeros(2 * ns)
    for j in range(J):
        for k in range(N):
            r = j * N + k
            Go[r, 3 * k:3 * k + 2] = -normals[j, k]     # -(n . e_xy) - slack <= -rhs
            Go[r, isl + r] = -1.0
            ho[r] = -rhs[j, k]
    Go[ns:, isl:] = -np.eye(ns)
    A = sp.csc_matrix(np.vstack([Aeq, Gu, Go]))
    b = np.concatenate([np.zeros(ne), hu, ho])
    cones = [clarabel.ZeroConeT(ne), clarabel.NonnegativeConeT(A.shape[0] - ne)]
    return sp.csc_matrix(np.triu(Pd)), q, A, b, cones


class AdaptiveMPC:
    """The adaptive MPC as a controller ``(t, x) -> ControlStep`` for :func:`cbfkit.sim.simulate`.

    Stateful (previous input, previous prediction, warm start): build one per closed loop.
    After a run, ``self.solve_ms`` holds the wall time of every call (ms) and
    ``self.max_slack`` the largest obstacle slack of every solve (m), ``self.messages`` the
    back end's own verdict of every failed or inaccurate solve (``"clarabel MaxIterations"``,
    ``"clarabel AlmostSolved"``, ``"cvxpy OSQP: solver_error"``; the step's status is one of
    :mod:`cbfkit.status`). A solve the back end calls only almost solved (Clarabel's
    ``AlmostSolved``, cvxpy's ``optimal_inaccurate``) is reported ``"optimal_inaccurate"``, not
    ``"optimal"``: its input is returned, and :func:`cbfkit.sim.simulate` ends the run there.
    """

    def __init__(self, goal, barriers: Sequence, params: AMPCParams = AMPCParams()):
        self.goal = as_array("goal", goal, (2,))
        self.barriers = tuple(barriers)
        self.params = P = params
        self._u_last = np.zeros(2)
        self._pred: np.ndarray | None = None   # (N, 2) predicted positions p_1..p_N
        self.solve_ms: list[float] = []
        self.max_slack: list[float] = []
        self.messages: list[str] = []
        if P.backend == "cvxpy":
            self._build_cvxpy()

    def _build_cvxpy(self):
        cp = require("cvxpy", "cvxpy")

        P = self.params
        N, J = P.horizon, len(self.barriers)
        self.Ad = cp.Parameter((3, 3)); self.Bd = cp.Parameter((3, 2))
        self.grel = cp.Parameter(2)            # goal - z(x0)
        self.C = cp.Parameter((2, 3))          # z - z(x0) ~ C e
        self.u_prev = cp.Parameter(2)
        e = cp.Variable((3, N + 1)); u = cp.Variable((2, N))
        v_min = -P.v_max if P.v_min is None else P.v_min
        cons = [e[:, 0] == 0, u[0] <= P.v_max, u[0] >= v_min,
                cp.abs(u[1]) <= P.omega_max]
        cons += [e[:, k + 1] == self.Ad @ e[:, k] + self.Bd @ u[:, k] for k in range(N)]
        cost = 0
        for k in range(1, N + 1):
            w = P.q_terminal if k == N else P.q
            cost += w * cp.sum_squares(self.C @ e[:, k] - self.grel)
        cost += P.r_v * cp.sum_squares(u[0]) + P.r_omega * cp.sum_squares(u[1])
        du = cp.hstack([cp.reshape(u[:, 0] - self.u_prev, (2, 1), order="F"), u[:, 1:] - u[:, :-1]]) \
            if N > 1 else cp.reshape(u[:, 0] - self.u_prev, (2, 1), order="F")
        cost += P.rd_v * cp.sum_squares(du[0]) + P.rd_omega * cp.sum_squares(du[1])
        self.nx, self.ny, self.rhs = [], [], []
        if J:
            self.slack = cp.Variable((J, N), nonneg=True)
            for j in range(J):
                nx, ny, r = cp.Parameter(N), cp.Parameter(N), cp.Parameter(N)
                cons.append(cp.multiply(nx, e[0, 1:]) + cp.multiply(ny, e[1, 1:]) >= r - self.slack[j])
                self.nx.append(nx); self.ny.append(ny); self.rhs.append(r)
            cost += P.slack_weight * cp.sum(self.slack)
        else:
            self.slack = None
        self.e, self.u = e, u
        self.prob = cp.Problem(cp.Minimize(cost), cons)

    def _h(self, p) -> np.ndarray:
        return np.array([float(b.value(p)) for b in self.barriers])

    def __call__(self, t: float, x) -> ControlStep:
        P = self.params
        t0 = time.perf_counter()
        x = np.asarray(x, dtype=float)
        N, J = P.horizon, len(self.barriers)
        Ad, Bd = linearise(x, self._u_last, P.dt, P.v_lin_min)
        c, s = np.cos(x[2]), np.sin(x[2])
        grel = self.goal - (x[:2] + P.a * np.array([c, s]))
        C = np.array([[1.0, 0.0, -P.a * s], [0.0, 1.0, P.a * c]])
        if self._pred is None:   # first call: straight line towards the goal at v_max
            L = np.linalg.norm(grel)
            steps = np.minimum(P.v_max * P.dt * np.arange(1, N + 1), L)
            pbar = x[:2] + (grel / max(L, 1e-12))[None, :] * steps[:, None]
        else:
            pbar = np.vstack([self._pred[1:], self._pred[-1:]])
        normals = np.zeros((J, N, 2)); rhs = np.zeros((J, N))
        for j, b in enumerate(self.barriers):
            for k, pk in enumerate(pbar):
                n, r = tangent_halfplane(b, pk)
                normals[j, k] = n
                rhs[j, k] = r - n @ x[:2]              # n . (x0 + e) >= r
        if P.backend == "direct":
            status, msg, u0, e_xy, slack = self._solve_direct(Ad, Bd, C, grel, normals, rhs)
        else:
            status, msg, u0, e_xy, slack = self._solve_cvxpy(Ad, Bd, C, grel, normals, rhs)
        h = self._h(x[:2])
        if status != OPTIMAL and status != INACCURATE:
            self.messages.append(msg)
            self.solve_ms.append(1e3 * (time.perf_counter() - t0))
            return ControlStep(None, np.zeros(2), h, status)
        v_min = -P.v_max if P.v_min is None else P.v_min
        u0 = np.clip(u0, (v_min, -P.omega_max), (P.v_max, P.omega_max))   # solver tolerance
        self._u_last = u0
        self._pred = x[:2] + e_xy
        self.max_slack.append(slack)
        self.solve_ms.append(1e3 * (time.perf_counter() - t0))
        if status == INACCURATE:
            self.messages.append(msg)
        # an inaccurate solve is reported as such (cbfkit.sim.simulate then ends the run)
        return ControlStep(u0, u0.copy(), h, status)

    def _solve_direct(self, Ad, Bd, C, grel, normals, rhs):
        """Clarabel on :func:`assemble_qp`'s matrices: ``(status, message, u0, e_xy, slack)``
        (``status`` from :mod:`cbfkit.status`, Clarabel's own in ``message``; Nones on failure).
        :meth:`_solve_cvxpy` returns the same through :func:`cbfkit.qp.cvxpy_solve`."""
        clarabel = require("clarabel", "cvxpy")

        P = self.params
        N, J = P.horizon, len(self.barriers)
        Pm, q, A, b, cones = assemble_qp(Ad, Bd, C, grel, self._u_last, normals, rhs, P)
        settings = clarabel.DefaultSettings()
        settings.verbose = False
        sol = clarabel.DefaultSolver(Pm, q, A, b, cones, settings).solve()
        st = str(sol.status)
        if st not in ("Solved", "AlmostSolved"):
            return INFEASIBLE if "PrimalInfeasible" in st else SOLVER_ERROR, f"clarabel {st}", None, None, None
        status, msg = (OPTIMAL, "") if st == "Solved" else (INACCURATE, f"clarabel {st}")
        z = np.asarray(sol.x)
        e = z[:3 * N].reshape(N, 3)
        u0 = z[3 * N:3 * N + 2]
        slack = float(z[5 * N:].max()) if J else 0.0
        return status, msg, u0, e[:, :2], max(slack, 0.0)

    def _solve_cvxpy(self, Ad, Bd, C, grel, normals, rhs):
        from ..qp import cvxpy_solve

        P = self.params
        self.Ad.value, self.Bd.value, self.C.value, self.grel.value = Ad, Bd, C, grel
        self.u_prev.value = self._u_last
        for j in range(len(self.barriers)):
            self.nx[j].value, self.ny[j].value = normals[j, :, 0], normals[j, :, 1]
            self.rhs[j].value = rhs[j]
        status, msg = cvxpy_solve(self.prob, P.solver, **({"warm_start": True} if P.solver == "OSQP" else {}))
        if status in (INFEASIBLE, SOLVER_ERROR) or self.u.value is None:
            return status if status == INFEASIBLE else SOLVER_ERROR, msg, None, None, None
        slack = float(self.slack.value.max()) if self.slack is not None else 0.0
        return (status, msg, np.asarray(self.u.value[:, 0], float),
                np.asarray(self.e.value[:2, 1:], float).T, slack)
