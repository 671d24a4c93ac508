"""Sampling-based planning in the plane and a path follower for the unicycle.

* :func:`rrt` -- the rapidly exploring random tree of LaValle (1998): sample a point
  (the goal with probability ``goal_bias``), find the nearest tree node, step towards the
  sample by at most ``step`` m, keep the new node if the segment is collision free; stop
  when a node can be joined to the goal by a free segment. Seeded (``numpy`` ``PCG64``).
* :func:`shortcut` -- seeded random shortcutting of a polyline (optional post-processing).
* :func:`ompl_rrt` -- the same problem solved by OMPL's ``geometric.RRT`` (Sucan et al. 2012)
  for a cross-check of path quality. OMPL is optional (extra ``cbfkit-book[ompl]``; wheels for
  Linux and macOS >= 15 only): :func:`ompl_available` tells whether it can be imported.
* :class:`PathFollower` -- a look-ahead-point tracker: the point ``p = (X + a cos, Y + a sin)``
  is driven towards a carrot that slides along the path ``carrot`` m ahead of the closest
  point, ``u_p = k (carrot - p)`` saturated, projected onto the input bounds
  ``v_min <= v <= v_max``, ``|omega| <= omega_max`` written on ``u_p``, and mapped to
  ``(v, omega) = T(theta)^{-1} u_p`` (paper A eqs. 16-18, corrected).

Obstacles are :class:`cbfkit.barriers.QuadraticBarrier` objects *already inflated* for the
robot body, so a path point ``p`` is free iff every barrier value ``h_j(p)`` is positive.
Positions in m.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .dynamics import input_bound_rows, unicycle_input_from_point_velocity
from .errors import CbfkitError, as_array, check_int, check_interval, check_positive
from .qp import cbf_qp


# --------------------------------------------------------------------------- geometry
def points_free(barriers: Sequence, pts) -> np.ndarray:
    """``(K,)`` bool: ``True`` where every barrier value ``h_j(p) > 0`` (outside all obstacles)."""
    P = np.atleast_2d(np.asarray(pts, dtype=float))
    ok = np.ones(len(P), dtype=bool)
    for b in barriers:
        ok &= b.value(P) > 0.0
    return ok


def segment_free(barriers: Sequence, a, b, resolution: float) -> bool:
    """``True`` if the segment ``a -> b`` is free, checked every ``resolution`` m (and at both ends)."""
    a = np.asarray(a, dtype=float); b = np.asarray(b, dtype=float)
    n = max(2, int(np.ceil(np.linalg.norm(b - a) / resolution)) + 1)
    s = np.linspace(0.0, 1.0, n)[:, None]
    return bool(points_free(barriers, a + s * (b - a)).all())


def path_length(path) -> float:
    """Length (m) of a polyline ``(K, 2)``."""
    P = np.asarray(path, dtype=float)
    return float(np.linalg.norm(np.diff(P, axis=0), axis=1).sum()) if len(P) > 1 else 0.0


def resample(path, spacing: float) -> np.ndarray:
    """The polyline resampled at (at most) ``spacing`` m, keeping every vertex; ``(K', 2)``."""
    P = np.asarray(path, dtype=float)
    out = [P[0]]
    for a, b in zip(P[:-1], P[1:]):
        n = max(1, int(np.ceil(np.linalg.norm(b - a) / spacing)))
        s = np.linspace(0.0, 1.0, n + 1)[1:, None]
        out.extend(a + s * (b - a))
    return np.array(out)


def path_clearance(path, barriers: Sequence, spacing: float = 0.01) -> float:
    """Minimum clearance (m) of a polyline from the (inflated) obstacles.

    Uses :meth:`QuadraticBarrier.distance_lower_bound` on the path resampled every
    ``spacing`` m: exact Euclidean distance for disks, a lower bound for ellipses.
    """
    P = resample(path, spacing)
    return float(min(np.min(b.distance_lower_bound(P)) for b in barriers))


# --------------------------------------------------------------------------- RRT
@dataclass(frozen=True)
class RRTResult:
    """Outcome of one RRT query.

    path : ``(K, 2)`` start ... goal (empty ``(0, 2)`` if not found); success : bool;
    iterations : samples drawn; nodes : ``(M, 2)`` tree vertices; parents : ``(M,)`` (-1 for the root)
    """

    path: np.ndarray
    success: bool
    iterations: int
    nodes: np.ndarray
    parents: np.ndarray

    @property
    def length(self) -> float:
        return path_length(self.path) if self.success else float("nan")


def _check_query(start, goal, barriers, bounds):
    start = as_array("start", start, (2,))
    goal = as_array("goal", goal, (2,))
    bounds = as_array("bounds", bounds, (2, 2))
    if np.any(bounds[:, 0] >= bounds[:, 1]):
        raise CbfkitError(f"bounds must be ((xmin, xmax), (ymin, ymax)) with min < max, got {bounds.tolist()}")
    for name, p in (("start", start), ("goal", goal)):
        if np.any(p < bounds[:, 0]) or np.any(p > bounds[:, 1]):
            raise CbfkitError(f"{name} {p.tolist()} lies outside bounds {bounds.tolist()}")
        if not points_free(barriers, p)[0]:
            raise CbfkitError(f"{name} {p.tolist()} lies inside an (inflated) obstacle")
    return start, goal, bounds


def rrt(start, goal, barriers: Sequence, bounds, *, seed: int = 0, step: float = 0.5,
        goal_bias: float = 0.05, max_iter: int = 5000, resolution: float = 0.02) -> RRTResult:
    """Plan a collision-free polyline from ``start`` to ``goal`` with a basic RRT.

    Parameters
    ----------
    start, goal : ``(2,)`` m, outside every obstacle
    barriers : inflated obstacles (the robot is a point against them)
    bounds : ``((xmin, xmax), (ymin, ymax))`` sampling box in m
    seed : int  seed of the ``numpy`` generator (same seed, same tree)
    step : float  maximum extension per iteration in m (OMPL's "range"), > 0
    goal_bias : float in [0, 1)  probability of sampling the goal
    max_iter : int  number of samples before giving up (``success=False``)
    resolution : float  segment collision-check spacing in m, > 0
    """
    start, goal, bounds = _check_query(start, goal, barriers, bounds)
    step = check_positive("step", step)
    goal_bias = check_interval("goal_bias", goal_bias, 0.0, 1.0, hi_open=True)
    max_iter = check_int("max_iter", max_iter, 1)
    resolution = check_positive("resolution", resolution)
    rng = np.random.default_rng(seed)
    nodes = np.empty((max_iter + 2, 2)); parents = np.empty(max_iter + 2, dtype=int)
    nodes[0] = start; parents[0] = -1; m = 1
    lo, span = bounds[:, 0], bounds[:, 1] - bounds[:, 0]
    it = 0
    found = -1
    if segment_free(barriers, start, goal, resolution) and np.linalg.norm(goal - start) <= step:
        found = 0
    while found < 0 and it < max_iter:
        it += 1
        q = goal if rng.random() < goal_bias else lo + span * rng.random(2)
        d2 = np.einsum("ij,ij->i", nodes[:m] - q, nodes[:m] - q)
        i = int(np.argmin(d2))
        dist = np.sqrt(d2[i])
        if dist < 1e-12:
            continue
        new = q if dist <= step else nodes[i] + (q - nodes[i]) * (step / dist)
        if not segment_free(barriers, nodes[i], new, resolution):
            continue
        nodes[m] = new; parents[m] = i; m += 1
        if np.linalg.norm(goal - new) <= step and segment_free(barriers, new, goal, resolution):
            found = m - 1
    if found < 0:
        return RRTResult(np.zeros((0, 2)), False, it, nodes[:m].copy(), parents[:m].copy())
    chain = [goal] if np.linalg.norm(nodes[found] - goal) > 0 else []
    j = found
    while j >= 0:
        chain.append(nodes[j]); j = parents[j]
    return RRTResult(np.array(chain[::-1]), True, it, nodes[:m].copy(), parents[:m].copy())


def shortcut(path, barriers: Sequence, *, seed: int = 0, iterations: int = 200,
             resolution: float = 0.02) -> np.ndarray:
    """Random shortcutting: join two random points of the path by a straight segment if free.

    Keeps start and goal, never lengthens the path, and every segment it adds is checked
    every ``resolution`` m. Seeded, so deterministic.
    """
    P = as_array("path", path, (None, 2)).copy()
    iterations = check_int("iterations", iterations, 0)
    rng = np.random.default_rng(seed)
    for _ in range(iterations):
        if len(P) < 3:
            break
        seg = np.linalg.norm(np.diff(P, axis=0), axis=1)
        s = np.concatenate([[0.0], np.cumsum(seg)])
        a, b = np.sort(rng.random(2) * s[-1])
        ia, ib = int(np.searchsorted(s, a, "right") - 1), int(np.searchsorted(s, b, "right") - 1)
        ia, ib = min(ia, len(P) - 2), min(ib, len(P) - 2)
        if ib <= ia:
            continue
        pa = P[ia] + (a - s[ia]) / max(seg[ia], 1e-12) * (P[ia + 1] - P[ia])
        pb = P[ib] + (b - s[ib]) / max(seg[ib], 1e-12) * (P[ib + 1] - P[ib])
        if segment_free(barriers, pa, pb, resolution):
            P = np.vstack([P[: ia + 1], pa, pb, P[ib + 1:]])
            # drop duplicate consecutive vertices
            keep = np.r_[True, np.linalg.norm(np.diff(P, axis=0), axis=1) > 1e-9]
            P = P[keep]
    return P


# --------------------------------------------------------------------------- OMPL
OMPL_INSTALL = ('install it with pip install "cbfkit-book[ompl]" (OMPL ships wheels for Linux and '
                'macOS >= 15; requirements.txt installs it on Linux)')


def ompl_available() -> bool:
    """True if OMPL's Python bindings (pip ``ompl``) can be imported here."""
    try:
        import ompl  # noqa: F401
    except ImportError:
        return False
    return True

@dataclass(frozen=True)
class OmplResult:
    """OMPL's answer: path ``(K, 2)``, success (exact solution), status string, OMPL's own length."""

    path: np.ndarray
    success: bool
    status: str
    ompl_length: float


def ompl_rrt(start, goal, barriers: Sequence, bounds, *, seed: int = 0, step: float = 0.5,
             goal_bias: float = 0.05, goal_tol: float = 1e-6, resolution: float = 0.02,
             time_limit: float = 2.0) -> OmplResult:
    """Solve the same query with OMPL's ``geometric.RRT`` (pip ``ompl`` 2.x bindings).

    Same state space (the box ``bounds``), validity = outside every inflated obstacle, same
    range ``step`` and ``goal_bias``. The motion-validator resolution is a fraction of the
    space extent in OMPL; it is set so that segments are checked about every ``resolution`` m.

    Seeding: ``ompl.util.RNG.setSeed`` fixes the seed generator of all RNGs created after the
    call. OMPL logs an error if sampling has already started in the process ("changing seed
    now will not lead to deterministic sampling"), but the generator is still reseeded, so
    a fresh planner built after the call repeats its samples; logging is silenced here.
    """
    if not ompl_available():
        raise ImportError(f"ompl_rrt needs OMPL's Python bindings, which are not installed: {OMPL_INSTALL}")
    from ompl import base as ob, geometric as og, util as ou

    start, goal, bounds = _check_query(start, goal, barriers, bounds)
    ou.setLogLevel(ou.LogLevel.LOG_NONE)
    ou.RNG.setSeed(int(seed) + 1)  # OMPL ignores seed 0 ("seed cannot be 0"), hence + 1
    space = ob.RealVectorStateSpace(2)
    rb = ob.RealVectorBounds(2)
    for k in range(2):
        rb.setLow(k, float(bounds[k, 0])); rb.setHigh(k, float(bounds[k, 1]))
    space.setBounds(rb)
    ss = og.SimpleSetup(space)
    bars = tuple(barriers)
    ss.setStateValidityChecker(lambda s: bool(points_free(bars, (s[0], s[1]))[0]))
    si = ss.getSpaceInformation()
    si.setStateValidityCheckingResolution(resolution / si.getMaximumExtent()
                                          if si.getMaximumExtent() > 0 else 0.01)
    st = space.allocState(); st[0], st[1] = float(start[0]), float(start[1])
    gl = space.allocState(); gl[0], gl[1] = float(goal[0]), float(goal[1])
    ss.setStartAndGoalStates(st, gl, goal_tol)
    planner = og.RRT(si)
    planner.setRange(step)
    planner.setGoalBias(goal_bias)
    ss.setPlanner(planner)
    status = ss.solve(time_limit)
    exact = bool(ss.haveExactSolutionPath())
    if not exact:
        return OmplResult(np.zeros((0, 2)), False, status.asString(), float("nan"))
    p = ss.getSolutionPath()
    P = np.array([[p.getState(i)[0], p.getState(i)[1]] for i in range(p.getStateCount())])
    return OmplResult(P, True, status.asString(), float(p.length()))


# --------------------------------------------------------------------------- path following


@dataclass(frozen=True)
class FollowerParams:
    """Look-ahead-point path tracker (positions m, gains 1/s, speeds m/s).

    carrot : distance of the carrot ahead of the closest path point (m, > 0)
    k : proportional gain on the point error (1/s, > 0)
    v_sat : saturation ``||u_p|| <= v_sat`` of the nominal point velocity (m/s, > 0)
    """

    carrot: float = 0.5
    k: float = 1.0
    v_sat: float = 0.8

    def __post_init__(self):
        for n in ("carrot", "k", "v_sat"):
            check_positive(n, getattr(self, n))


class PathFollower:
    """Controller tracking a polyline with the look-ahead point ``p = (X + a cos, Y + a sin)``.

    * :meth:`point_velocity` is the nominal point velocity ``u_p = k (carrot - p)``
      (saturated at ``v_sat``), the carrot being the path point ``carrot`` m beyond the
      closest point (the goal at the end);
    * calling the follower returns ``(v, omega) = T(theta)^{-1} u_p*`` with ``u_p*`` the
      admissible point velocity closest to ``u_p`` (the input bounds of ``robot`` written on
      ``u_p``, solved exactly by :func:`cbfkit.qp.cbf_qp` with ``method="enumerate"``): the
      same bounds and the same projection as the CBF-QP, without obstacle rows.

    The closest point is the projection of ``p`` on the path segments near the last progress
    (from 0.05 m behind it to ``2 carrot`` m ahead), and the progress never decreases, so
    the follower is stateful: build a new one for every closed loop.

    Parameters
    ----------
    path : ``(K, 2)`` polyline for the look-ahead point (m)
    robot : :class:`cbfkit.scenes.RobotParams` (lookahead a, bounds)
    params : :class:`FollowerParams`
    """

    def __init__(self, path, robot, params: FollowerParams = FollowerParams()):
        P = as_array("path", path, (None, 2))
        if len(P) < 2:
            raise CbfkitError(f"path must have at least 2 vertices, got {len(P)}")
        self.P = resample(P, 0.05)
        self.s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(self.P, axis=0), axis=1))])
        self.robot = robot
        self.params = params
        self.progress = 0.0

    def point_at(self, s: float) -> np.ndarray:
        """Path point at arc length ``s`` (clipped to ``[0, length]``)."""
        s = float(np.clip(s, 0.0, self.s[-1]))
        return np.array([np.interp(s, self.s, self.P[:, 0]), np.interp(s, self.s, self.P[:, 1])])

    def point_velocity(self, t: float, x) -> np.ndarray:
        """Nominal ``u_p (2,)`` in m/s at state ``x = (X, Y, theta)``; advances the progress."""
        pr = self.params
        x = np.asarray(x, dtype=float)
        a = self.robot.lookahead
        pa = x[:2] + a * np.array([np.cos(x[2]), np.sin(x[2])])
        # closest point on the segments that start within [progress - 0.05, progress + 2 carrot]
        i = np.nonzero((self.s[:-1] >= self.progress - 0.05 - 1e-9)
                       & (self.s[:-1] <= self.progress + 2 * pr.carrot))[0]
        a0, d = self.P[i], self.P[i + 1] - self.P[i]
        L2 = np.maximum(np.einsum("ij,ij->i", d, d), 1e-18)
        tau = np.clip(np.einsum("ij,ij->i", pa - a0, d) / L2, 0.0, 1.0)
        dist = np.linalg.norm(a0 + tau[:, None] * d - pa, axis=1)
        j = int(np.argmin(dist))
        self.progress = max(self.progress, float(self.s[i[j]] + tau[j] * np.sqrt(L2[j])))
        up = pr.k * (self.point_at(self.progress + pr.carrot) - pa)
        n = float(np.linalg.norm(up))
        return up if n <= pr.v_sat else up * (pr.v_sat / n)

    def __call__(self, t: float, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        up = self.point_velocity(t, x)
        A, b = input_bound_rows(float(x[2]), self.robot)
        up_star = cbf_qp(up, A, b, method="enumerate").u   # (v, omega) = 0 is admissible: never None
        return unicycle_input_from_point_velocity(x, up_star, self.robot.lookahead)
