"""Randomized safety campaign: does a controller keep its barrier nonnegative on random scenes?

``python -m cbfkit certify CONTROLLER --scenarios N --seed S [--scheduler ADDR] [--json]``
runs the scenarios of seeds ``S .. S+N-1`` (each a pure function of its seed:
``numpy.random.default_rng(seed)``) through joblib worker processes on one machine, or through a
Dask distributed cluster when a scheduler address is given, and counts the outcomes.

Controllers and the ranges the scenarios are drawn from (U = uniform, logU = log-uniform):

``single-integrator``
    :func:`cbfkit.filters.make_safety_filter` built with ``sample_time=dt`` (the sampled-data
    filter: alpha clipped to ``1/dt``) + :func:`cbfkit.sim.filtered_controller` +
    :func:`cbfkit.sim.simulate` (zero-order hold). 1-5 disks (probabilities 0.45, 0.45, 0.05,
    0.03, 0.02; 3 or more use the cvxpy path), radii U(0.2, 1.5) m placed near the start-goal
    segment, start and goal U([-3, 3]^2) at least 2 m apart (the start outside every disk, the
    goal may lie inside one), alpha logU(0.1, 30) 1/s, dt logU(0.02, 0.2) s (so alpha dt
    ranges over 0.002-6), nominal
    ``u = k (goal - x)`` with k logU(0.3, 5) 1/s saturated at v_max U(0.3, 3) m/s; the run
    ends at the goal (2 cm), after 1 s without motion, or at ``min(2 d / v_max + 4, 8)`` s.
    Claim (chapters 1 and 10, the sampled-data theorem): ``h = ||x - c||^2 - r^2 >= 0`` at every
    instant. Between samples the path is a straight line, so the minimum of h over each segment
    is computed exactly (:func:`segment_min_h`). :func:`cost_of_guarantee` runs the same scenes
    with the continuous-time filter too (goal reached, time to goal).
``unicycle``
    :func:`cbfkit.wmr.run` (default ``sampling="hold"``: chapter 7's sampled-data rows, whose
    sampling terms the library computes from dt, the bounds and alpha; nothing is drawn for them).
    1-5 disks, radii U(0.2, 1) m, body radius U(0.1, 0.4) m, look-ahead U(0.05, 0.3) m, v_max
    U(0.3, 1.5) m/s, v_min = 0 or -U(0, 1) v_max (half each), omega_max U(0.5, 3) rad/s, clearance
    margin U(0, 0.1) m, k_goal logU(0.3, 3) 1/s, v_nominal U(0.3, 1.5) m/s, alpha logU(0.2, 10)
    1/s, dt logU(0.02, 0.2) s (wider than before: alpha dt up to 2, which the filter clips to 1),
    start U([-4, 4]^2 x [-pi, pi]) with its look-ahead point outside every inflated disk, goal
    U([-4, 4]^2) at least 2 m from it (it may lie inside an obstacle), 8 s.
    Claim (chapter 7's theorem): ``h >= 0`` for the point and every inflated disc, and the body
    clear of every obstacle, at every instant. Checked exactly between samples: under the held
    input the point and the body centre move on circular arcs (:func:`cbfkit.wmr.arc_min_distance`).
``multi-robot``
    :func:`cbfkit.multi_agent.controller` (centralized CBF-QP, sampled-data rows) + simulate.
    2-4 robots (body radius 0.25 m, look-ahead 0.1 m, v in [0, 1] m/s, omega_max 1.5 rad/s),
    0-3 disk obstacles radii U(0.2, 0.8) m in [-2.5, 2.5]^2, starts on a circle of radius U(3, 4) m
    (equally spaced, jitter U(-0.2, 0.2) rad, heading to the centre), goals the antipodal
    points, alpha and alpha_pair logU(0.5, 5) 1/s, dt logU(0.03, 0.08) s, k_goal logU(0.5, 2),
    v_nominal U(0.4, 1) m/s, clearance margins (obstacle, pair) U(0, 0.1) m each, 10 s, ending
    when every point is within 0.1 m of its goal. Scenes violating the deployment conditions
    (:func:`cbfkit.multi_agent.deployment_violations`) are redrawn (same generator).
    Claim (chapter 8's theorem): no body touches an obstacle or another body, and every point
    barrier is ``>= 0``, at every instant. Checked between samples exactly for body/point and
    disc (arcs), and by a certified bisection with a Lipschitz bound for each pair
    (:func:`pair_min_distance`; a period it cannot decide within 48 halvings counts as a violation).
``dcbf-mpc``
    :func:`cbfkit.mpc.dcbf.run_dcbf_mpc` (fast path, IPOPT, ``terminal="stop"``, which is
    recursively feasible for static obstacles) on paper B's double integrator (dt 0.1 s,
    ``|u_i| <= 2``, paper B's cost) with the goal at rest at (6, 6) m: one static disk centre
    U([2, 4.5]^2) m, radius U(0.3, 1.5) m, start U([0, 2]^2) at rest, start and goal outside the
    disk grown by the robot radius 0.5 m, N in {8, 10}, gamma U(0.1, 1), at most 80 steps, with
    the inter-sample rows (``between_samples=True``). Claim (chapter 3, ch3-thm-between):
    ``h >= 0`` at every instant; between samples the path is the known quadratic
    ``p_j + v_j s + u_j s^2/2``, so the minimum of h over each segment is computed exactly.
    No documented limitation.
``unicycle-physics``, ``unicycle-physics-kinematic``
    :func:`cbfkit.physics.sim.run`: chapter 7's filter driving a differential-drive robot in
    MuJoCo over random terrain (friction, slope, bumps, payload, delay 0-2 periods), with the
    robust margin of chapter 11 or chapter 7's kinematic margin; scenes
    :func:`cbfkit.physics.campaign.draw_scene`. A violation is a MuJoCo contact between robot
    and obstacle or a negative body clearance at any physics step; ``worst_h`` is the smallest
    body clearance (m). Needs the extra ``physics`` (MuJoCo).

Outcomes: ``violations`` (some h below ``-1e-6``), ``raised`` (an exception other than a
solver failure), ``nan`` (non-finite state or barrier), ``solver_failures`` (a QP or NLP that
did not return an optimal point: :class:`cbfkit.errors.SolverError`, or an MPC status
``infeasible``/``solver_error``), ``worst_h`` (the smallest h seen), ``failing_seeds`` (the
first seed of every kind that occurred) and ``bound``. Every one of the four kinds is a
failure; there are no exclusions. With no failure in N independent scenarios, the binomial
zero-failure bound (:func:`zero_failure_bound`) gives ``P(failure) <= ln(1/beta) / N`` with
confidence ``1 - beta`` for a scenario drawn from the ranges above (``(1 - eps)^N <= beta``),
capped at 1 and called vacuous for ``N < ln(1/beta)``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from ._optional import require

__all__ = ["CONTROLLERS", "PHYSICS_CONTROLLERS", "TOL", "BETA", "Outcome", "Campaign", "scenario_outcome", "run_campaign",
           "table_text", "campaign_table", "failing_seeds_table", "segment_min_h", "dcbf_mpc_scene",
           "SingleIntegratorScene", "single_integrator_scene", "single_integrator_run",
           "single_integrator_cost", "cost_rows", "cost_of_guarantee", "zero_failure_bound", "pair_min_distance"]

CONTROLLERS = ("single-integrator", "unicycle", "multi-robot", "dcbf-mpc")
#: chapter 11's MuJoCo robot (cbfkit.physics, the extra "physics"): certified on the command line,
#: kept out of CONTROLLERS so that chapter 10's and test_certify's campaigns do not run it
PHYSICS_CONTROLLERS = ("unicycle-physics", "unicycle-physics-kinematic")
TOL = 1e-6          # a barrier below -TOL is a violation
BETA = 1e-3         # confidence 1 - BETA of the binomial zero-failure bound
DCBF_GOAL = (6.0, 6.0)  # fixed, so the parametric DCBF solver is built once per horizon
KINDS = ("violation", "raised", "nan", "solver_failure")   # each is a failure
SI_ALPHA = (0.1, 30.0)   # single integrator: alpha logU (1/s) and dt logU (s): alpha*dt up to 6
SI_DT = (0.02, 0.2)
GOAL_TOL = 0.02          # m: the single-integrator run ends (and counts as reached) this close to its goal


@dataclass(frozen=True)
class Outcome:
    """One scenario: ``worst_h`` (nan if the run did not finish), the flags, a short message."""

    seed: int
    worst_h: float = math.nan
    violation: bool = False
    raised: bool = False
    nan: bool = False
    solver_failure: bool = False
    message: str = ""


def _loguni(rng, lo: float, hi: float) -> float:
    return float(10 ** rng.uniform(math.log10(lo), math.log10(hi)))


def segment_min_h(P: np.ndarray, c, r: float) -> np.ndarray:
    """Exact minimum of ``||p - c||^2 - r^2`` over each straight segment ``P[k] -> P[k+1]``.

    P : ``(T+1, 2)`` points (m); returns ``(T,)`` (m^2).
    """
    a, b = P[:-1] - np.asarray(c, float), np.diff(P, axis=0)
    bb = np.einsum("ij,ij->i", b, b)
    s = np.clip(-np.einsum("ij,ij->i", a, b) / np.where(bb > 0, bb, 1.0), 0.0, 1.0)
    q = a + s[:, None] * b
    return np.einsum("ij,ij->i", q, q) - r * r


def _disks_near_segment(rng, start, goal, n: int, rmin: float, rmax: float, ok) -> list:
    """``n`` disks ``(cx, cy, r)`` near the segment start-goal; ``ok(c, r)`` must accept each
    (50 draws at most per disk, so fewer disks are possible)."""
    d = goal - start
    nrm = np.array([-d[1], d[0]]) / np.linalg.norm(d)
    obs = []
    for _ in range(n):
        for _try in range(50):
            c = start + rng.uniform(0.15, 0.95) * d + rng.normal(0.0, 0.6) * nrm
            r = float(rng.uniform(rmin, rmax))
            if ok(c, r):
                obs.append((float(c[0]), float(c[1]), r))
                break
    return obs


def _finite(*arrays) -> bool:
    return all(np.all(np.isfinite(np.asarray(a, float))) for a in arrays)


# ----------------------------------------------------------------------------- scenarios
@dataclass(frozen=True)
class SingleIntegratorScene:
    """The ``single-integrator`` scenario of a seed (ranges in the module docstring): start and
    goal (m), disks ``(cx, cy, r)``, gain ``alpha`` (1/s), period ``dt`` (s), nominal gain ``k``
    (1/s), speed limit ``v_max`` (m/s), horizon ``t_final`` (s)."""

    seed: int
    start: tuple
    goal: tuple
    obstacles: tuple
    alpha: float
    dt: float
    k: float
    v_max: float
    t_final: float


def single_integrator_scene(seed: int) -> SingleIntegratorScene:
    """The ``single-integrator`` scene of ``seed``, a pure function of it."""
    rng = np.random.default_rng(seed)
    k = int(rng.choice([1, 2, 3, 4, 5], p=[0.45, 0.45, 0.05, 0.03, 0.02]))
    start = rng.uniform(-3, 3, 2)
    goal = rng.uniform(-3, 3, 2)
    while np.linalg.norm(goal - start) < 2.0:
        goal = rng.uniform(-3, 3, 2)
    obs = _disks_near_segment(rng, start, goal, k, 0.2, 1.5,
                              lambda c, r: np.linalg.norm(start - c) > r + 1e-3)
    alpha, dt = _loguni(rng, *SI_ALPHA), _loguni(rng, *SI_DT)
    kn, vmax = _loguni(rng, 0.3, 5.0), float(rng.uniform(0.3, 3.0))
    t_final = min(2.0 * np.linalg.norm(goal - start) / vmax + 4.0, 8.0)
    return SingleIntegratorScene(int(seed), tuple(map(float, start)), tuple(map(float, goal)), tuple(obs),
                                 alpha, dt, kn, vmax, float(t_final))


def single_integrator_run(sc: SingleIntegratorScene, sampled: bool = True):
    """Run scene ``sc`` with the filter built with ``sample_time=sc.dt`` (``sampled``) or the
    continuous-time filter: ``(trajectory, worst h between samples, reached the goal)``."""
    import warnings

    from .barriers import disk
    from .dynamics import single_integrator
    from .errors import CbfkitWarning
    from .filters import make_safety_filter
    from .sim import filtered_controller, simulate

    start, goal, dt = np.array(sc.start), np.array(sc.goal), sc.dt
    sysm = single_integrator(2)
    with warnings.catch_warnings():                 # the clipping note: expected on this range
        warnings.simplefilter("ignore", CbfkitWarning)
        filt = make_safety_filter(sysm, [disk((cx, cy), r) for cx, cy, r in sc.obstacles], sc.alpha,
                                  sample_time=dt if sampled else None)

    def nominal(t, x):
        u = sc.k * (goal - x)
        n = np.linalg.norm(u)
        return u if n <= sc.v_max else u * (sc.v_max / n)
    prev = {"x": start.copy(), "still": 0}

    def stop(t, x):
        moved = np.linalg.norm(x - prev["x"])
        prev["x"] = x.copy()
        prev["still"] = prev["still"] + 1 if moved < 1e-5 * dt else 0
        return bool(np.linalg.norm(x - goal) < GOAL_TOL or prev["still"] * dt > 1.0)
    res = simulate(sysm, filtered_controller(filt, nominal), start, sc.t_final, dt, stop=stop)
    if not _finite(res.x, res.h):
        return res, math.nan, False
    h = min(float(segment_min_h(res.x, (cx, cy), r).min()) for cx, cy, r in sc.obstacles)
    return res, h, bool(np.linalg.norm(res.x[-1] - goal) < GOAL_TOL)


def _single_integrator(seed: int) -> Outcome:
    sc = single_integrator_scene(seed)
    res, h, _ = single_integrator_run(sc, sampled=True)
    if not math.isfinite(h):
        return Outcome(seed, nan=True, message="non-finite state or barrier")
    viol = h < -TOL
    return Outcome(seed, h, violation=viol, message=f"alpha*dt = {sc.alpha * sc.dt:.3g}" if viol else "")


def single_integrator_cost(seed: int) -> dict:
    """Scene ``seed`` run with the sampled-data filter and with the continuous-time ("unguarded")
    filter: ``alpha_dt``, and per filter (``sampled``, ``plain``) whether it reached the goal
    (within 2 cm), the time it took (s, nan if not reached), its worst h between samples and how the
    run ended (``end``: ``"goal"``, ``"goal inside a disk"``, ``"stalled"`` (1 s without motion)
    or ``"horizon"``)."""
    sc = single_integrator_scene(seed)
    g = np.array(sc.goal)
    inside = any(math.hypot(g[0] - cx, g[1] - cy) < r for cx, cy, r in sc.obstacles)
    out = {"seed": int(seed), "alpha_dt": sc.alpha * sc.dt}
    for key, sampled in (("sampled", True), ("plain", False)):
        res, h, reached = single_integrator_run(sc, sampled)
        end = ("goal" if reached else "goal inside a disk" if inside else
               "stalled" if res.t[-1] < sc.t_final - 0.5 * sc.dt else "horizon")
        out[key] = {"reached": reached, "time": float(res.t[-1]) if reached else math.nan, "worst_h": h,
                    "end": end}
    return out


def cost_rows(n: int, seed: int = 0, *, n_jobs: int = -1) -> list[dict]:
    """:func:`single_integrator_cost` of scenes ``seed .. seed + n - 1`` (joblib processes)."""
    joblib = require("joblib", "certify", "the campaign on local processes (joblib)")

    return joblib.Parallel(n_jobs=n_jobs)(joblib.delayed(single_integrator_cost)(s) for s in range(seed, seed + n))


def cost_of_guarantee(rows: list[dict], alpha_dt=(0.0, math.inf)) -> dict:
    """The cost of the sampled-data guarantee on the :func:`cost_rows` scenes whose ``alpha*dt``
    lies in ``alpha_dt``: how many scenes each filter brings to its goal, how many of the scenes
    the unguarded (continuous-time) filter reaches the sampled-data filter also reaches (``kept``,
    and ``ratio = kept / plain_reached``), the median time to goal on the scenes both reach (s)
    and the median and largest ratio of those times, and the violations between samples of each
    filter (h < -TOL).
    """
    lo, hi = alpha_dt
    rows = [r for r in rows if lo <= r["alpha_dt"] <= hi]
    both = [r for r in rows if r["sampled"]["reached"] and r["plain"]["reached"]]
    plain = sum(r["plain"]["reached"] for r in rows)
    ts, tp = (np.array([r[k]["time"] for r in both]) for k in ("sampled", "plain"))
    nan = math.nan
    return {"scenes": len(rows), "alpha_dt": [lo, hi],
            "sampled_reached": sum(r["sampled"]["reached"] for r in rows), "plain_reached": plain,
            "kept": len(both), "ratio": len(both) / plain if plain else nan,
            "median_time_sampled": float(np.median(ts)) if both else nan,
            "median_time_plain": float(np.median(tp)) if both else nan,
            "median_time_ratio": float(np.median(ts / tp)) if both else nan,
            "max_time_ratio": float(np.max(ts / tp)) if both else nan,
            "sampled_ends": {e: sum(r["sampled"]["end"] == e for r in rows)
                             for e in ("goal", "goal inside a disk", "stalled", "horizon")},
            "violations": sum(not r["sampled"]["worst_h"] >= -TOL for r in rows),
            "plain_violations": sum(not r["plain"]["worst_h"] >= -TOL for r in rows)}


def _unicycle(seed: int) -> Outcome:
    """The ``unicycle`` scenario (module docstring): :func:`cbfkit.wmr.run` with its sampled-data
    rows; the sampling margin is the library's (the curvature term of
    :func:`cbfkit.wmr.sampled_rows`, the gain ``min(alpha, 1/dt)``), nothing is drawn for it.
    ``dt`` is drawn logU(0.02, 0.2) s (wider than the earlier 0.02-0.1, so ``alpha dt`` reaches 2
    and the clip is exercised). The check is exact between samples: the look-ahead point and the
    body centre move on circular arcs under the held input (:func:`cbfkit.wmr.arc_min_distance`),
    so h of each inflated disc and the body clearance are minimised over every arc."""
    from . import wmr
    from .scenes import RobotParams, WmrScene

    rng = np.random.default_rng(seed)
    vmax = float(rng.uniform(0.3, 1.5))
    robot = RobotParams(body_radius=float(rng.uniform(0.1, 0.4)), lookahead=float(rng.uniform(0.05, 0.3)),
                        v_min=0.0 if rng.random() < 0.5 else -float(rng.uniform(0.0, 1.0)) * vmax,
                        v_max=vmax, omega_max=float(rng.uniform(0.5, 3.0)))
    margin = float(rng.uniform(0.0, 0.1))
    start = np.r_[rng.uniform(-4, 4, 2), rng.uniform(-np.pi, np.pi)]
    p0 = start[:2] + robot.lookahead * np.array([np.cos(start[2]), np.sin(start[2])])
    goal = rng.uniform(-4, 4, 2)
    while np.linalg.norm(goal - p0) < 2.0:
        goal = rng.uniform(-4, 4, 2)
    k = int(rng.integers(1, 6))
    k_goal, v_nom = _loguni(rng, 0.3, 3.0), float(rng.uniform(0.3, 1.5))
    alpha, dt = _loguni(rng, 0.2, 10.0), _loguni(rng, 0.02, 0.2)
    base = WmrScene(f"rand{seed}", tuple(map(float, start)), tuple(map(float, goal)), (), robot=robot,
                    k_goal=k_goal, v_nominal=v_nom, alpha=alpha, margin=margin, dt=dt, t_final=8.0)
    infl = base.inflation                            # the start must be outside the inflated discs
    obs = _disks_near_segment(rng, p0, goal, k, 0.2, 1.0, lambda c, r: np.linalg.norm(p0 - c) > r + infl + 1e-3)
    sc = WmrScene(base.name, base.start, base.goal, tuple(obs), robot=robot, k_goal=k_goal, v_nominal=v_nom,
                  alpha=alpha, margin=margin, dt=dt, t_final=8.0)
    res = wmr.run(sc, goal_outside=False)   # goals inside an obstacle are drawn on purpose
    if not _finite(res.x, res.h, res.u):
        return Outcome(seed, nan=True, message="non-finite state or barrier")
    X, U, a, r = res.x[:len(res.u)], res.u, robot.lookahead, robot.body_radius
    h, body = float(res.h.min()), math.inf
    for cx, cy, rad in obs:
        d_pt = wmr.arc_min_distance(X, U, dt, (cx, cy), a)
        h = min(h, float((d_pt ** 2).min() - (rad + infl) ** 2) if len(d_pt) else h)
        if len(U):
            body = min(body, float(wmr.arc_min_distance(X, U, dt, (cx, cy), 0.0).min()) - rad - r)
    viol = bool(h < -TOL or body < -TOL)
    return Outcome(seed, float(h), violation=viol,
                   message=f"min body clearance {body:.3g} m, min h {h:.3g} (exact arcs)" if viol else "")


def _arc_points(x: np.ndarray, u: np.ndarray, s: np.ndarray, offset: float) -> np.ndarray:
    """Exact position of the point ``(X, Y) + offset e(theta)`` of unicycles ``x`` ``(K, 3)``
    after holding ``u`` ``(K, 2)`` for ``s`` ``(K,)`` seconds (circular arcs; ``(K, 2)``)."""
    th0, v, w = x[:, 2], u[:, 0], u[:, 1]
    ph = w * s
    chord = v * s * np.sinc(ph / (2 * np.pi))          # sin(ph/2) / (ph/2), 1 at ph = 0
    th = th0 + ph
    return np.column_stack([x[:, 0] + chord * np.cos(th0 + ph / 2) + offset * np.cos(th),
                            x[:, 1] + chord * np.sin(th0 + ph / 2) + offset * np.sin(th)])


def pair_min_distance(xi, ui, xk, uk, dt: float, offset: float, threshold: float,
                      max_depth: int = 48) -> tuple[np.ndarray, np.ndarray]:
    """Certified minimum over each period of ``||q_i(s) - q_k(s)||`` for two unicycles' points
    ``q = (X, Y) + offset e(theta)`` moving on their exact arcs, decided against ``threshold``.

    Bisection with a Lipschitz bound: on an interval of half-width ``w`` around ``m``,
    ``||q_i - q_k|| >= ||q_i(m) - q_k(m)|| - (|q_i'| + |q_k'|) w`` (the speeds ``|q'| =
    ||(v, offset omega)||`` are constant under the held input), so an interval is certified
    ``>= threshold`` when that bound is, and a midpoint below ``threshold`` is a witnessed
    violation; other intervals are halved (at most ``max_depth`` times).

    Returns ``(lower, decided)`` ``(K,)``: ``lower`` the certified lower bound (or the witnessed
    value below ``threshold``), ``decided`` False where ``max_depth`` was reached undecided.
    """
    K = len(xi)
    L = np.hypot(ui[:, 0], offset * ui[:, 1]) + np.hypot(uk[:, 0], offset * uk[:, 1])
    lower = np.full(K, np.inf)
    decided = np.ones(K, bool)
    idx, lo, hi = np.arange(K), np.zeros(K), np.full(K, float(dt))
    for _depth in range(max_depth + 1):
        if not len(idx):
            break
        m, w = (lo + hi) / 2, (hi - lo) / 2
        dm = np.linalg.norm(_arc_points(xi[idx], ui[idx], m, offset) - _arc_points(xk[idx], uk[idx], m, offset), axis=1)
        d0 = np.linalg.norm(_arc_points(xi[idx], ui[idx], lo, offset) - _arc_points(xk[idx], uk[idx], lo, offset), axis=1)
        d1 = np.linalg.norm(_arc_points(xi[idx], ui[idx], hi, offset) - _arc_points(xk[idx], uk[idx], hi, offset), axis=1)
        seen = np.minimum(np.minimum(dm, d0), d1)
        bound = dm - L[idx] * w
        witness = seen < threshold
        np.minimum.at(lower, idx[witness], seen[witness])
        ok = ~witness & (bound >= threshold)
        np.minimum.at(lower, idx[ok], np.maximum(bound[ok], threshold))
        split = ~witness & ~ok
        if _depth == max_depth:
            decided[idx[split]] = False
            np.minimum.at(lower, idx[split], bound[split])
            break
        idx, lo, hi, m = idx[split], lo[split], hi[split], m[split]
        idx, lo, hi = np.r_[idx, idx], np.r_[lo, m], np.r_[m, hi]
    return lower, decided


def _multi_robot(seed: int) -> Outcome:
    """The ``multi-robot`` scenario (module docstring): :func:`cbfkit.multi_agent.controller` with
    its sampled-data rows (the library computes the sampling terms from ``dt``, the bounds and the
    gains; nothing is drawn for them). Checked at every instant: each body against each disc
    obstacle exactly on its arc (:func:`cbfkit.wmr.arc_min_distance`, also the point barriers),
    each pair of bodies and of points by the certified bisection of :func:`pair_min_distance`."""
    from . import multi_agent, wmr
    from .dynamics import lookahead_point
    from .scenes import EllipseObstacle, MultiRobotScene, RobotParams
    from .sim import simulate

    rng = np.random.default_rng(seed)
    robot = RobotParams(body_radius=0.25, lookahead=0.1)
    for _attempt in range(100):
        n = int(rng.integers(2, 5))
        R = float(rng.uniform(3.0, 4.0))
        ang = 2 * np.pi * np.arange(n) / n + rng.uniform(-0.2, 0.2, n) + rng.uniform(0, 2 * np.pi)
        starts = tuple((float(R * np.cos(a)), float(R * np.sin(a)), float(a + np.pi)) for a in ang)
        goals = tuple((float(-R * np.cos(a)), float(-R * np.sin(a))) for a in ang)
        m = int(rng.integers(0, 4))
        obstacles = tuple(EllipseObstacle(tuple(map(float, rng.uniform(-2.5, 2.5, 2))), (r, r))
                          for r in rng.uniform(0.2, 0.8, m))
        alpha, alpha_pair = _loguni(rng, 0.5, 5.0), _loguni(rng, 0.5, 5.0)
        dt = _loguni(rng, 0.03, 0.08)
        scene = MultiRobotScene(f"rand{seed}", starts, goals, obstacles, robot=robot,
                                k_goal=_loguni(rng, 0.5, 2.0), v_nominal=float(rng.uniform(0.4, 1.0)),
                                alpha=alpha, alpha_pair=alpha_pair,
                                pair_margin=float(rng.uniform(0, 0.1)),
                                obstacle_margin=float(rng.uniform(0, 0.1)), dt=dt, t_final=10.0)
        if not multi_agent.deployment_violations(scene):
            break
    else:
        raise RuntimeError("no admissible multi-robot scene in 100 draws")
    ctrl, qp = multi_agent.controller(scene)
    a, goals_a = robot.lookahead, np.asarray(scene.goals)
    stop = lambda t, x: bool(np.all(np.linalg.norm(lookahead_point(x.reshape(n, 3), a) - goals_a, axis=1)  # noqa: E731
                                    <= scene.goal_tol))
    res = simulate(multi_agent.unicycles(n), ctrl, np.asarray(starts, float).ravel(), scene.t_final, dt,
                   stop=stop)
    if not _finite(res.x, res.u):
        return Outcome(seed, nan=True, message="non-finite state")
    T = len(res.u)
    X = res.x[:T].reshape(T, n, 3)
    U = res.u.reshape(T, n, 2)
    r, D = robot.body_radius, scene.pair_distance
    h, body, undecided = float(res.h.min()), math.inf, 0
    for o in obstacles:
        R_in = o.semi_axes[0] + scene.obstacle_inflation     # the inflated disc (a circle inflates exactly)
        for i in range(n):
            d_pt = wmr.arc_min_distance(X[:, i], U[:, i], dt, o.center, a)
            h = min(h, float((d_pt ** 2).min()) - R_in ** 2)     # h = ||p - c||^2 - R^2 (m^2)
            body = min(body, float(wmr.arc_min_distance(X[:, i], U[:, i], dt, o.center, 0.0).min())
                       - o.semi_axes[0] - r)
    for i in range(n):
        for j in range(i + 1, n):
            lo_p, ok_p = pair_min_distance(X[:, i], U[:, i], X[:, j], U[:, j], dt, a,
                                           math.sqrt(max(D * D - TOL, 0.0)))
            lo_b, ok_b = pair_min_distance(X[:, i], U[:, i], X[:, j], U[:, j], dt, 0.0, 2 * r - TOL)
            h = min(h, float(lo_p.min()) ** 2 - D * D)
            body = min(body, float(lo_b.min()) - 2 * r)
            undecided += int((~ok_p).sum() + (~ok_b).sum())
    viol = bool(h < -TOL or body < -TOL)
    return Outcome(seed, float(h), violation=viol,
                   message=(f"min body clearance {body:.3g} m, min h {h:.3g} (every instant"
                            + (f"; {undecided} periods undecided" if undecided else "") + ")") if viol else "")


def dcbf_mpc_scene(seed: int):
    """The ``dcbf-mpc`` scenario of ``seed``: ``(scenario, N, gamma)`` (ranges in the module
    docstring), so that one scenario can be re-run alone with
    ``run_dcbf_mpc(scn, N, gamma, terminal="stop", between_samples=True, max_steps=80)``."""
    from .scenes import Disk, DiskScene

    rng = np.random.default_rng(seed)
    rr, goal = DiskScene.robot_radius, np.array(DCBF_GOAL)
    for _attempt in range(100):
        c, rad = rng.uniform(2.0, 4.5, 2), float(rng.uniform(0.3, 1.5))
        start = rng.uniform(0.0, 2.0, 2)
        if np.linalg.norm(start - c) > rad + rr + 0.05 and np.linalg.norm(goal - c) > rad + rr + 0.05:
            break
    N = int(rng.choice([8, 10]))
    gamma = float(rng.uniform(0.1, 1.0))
    scn = DiskScene(static=Disk(float(c[0]), float(c[1]), rad), goal=(*DCBF_GOAL, 0.0, 0.0),
                    start=(float(start[0]), float(start[1]), 0.0, 0.0))
    return scn, N, gamma


def _dcbf_mpc(seed: int) -> Outcome:
    """Chapter 3's DCBF MPC with the inter-sample rows (``between_samples=True``, theorem
    ch3-thm-between), checked at every instant: ``worst_h`` is the smallest of ``h`` at the
    samples and its exact minimum over each applied zero-order-hold segment
    (:func:`cbfkit.mpc.dcbf.segment_min_h`: ends and real roots of the quartic's cubic
    derivative), in m^2."""
    from .mpc.dcbf import run_dcbf_mpc, segment_min_h
    from .status import INFEASIBLE, SOLVER_ERROR

    scn, N, gamma = dcbf_mpc_scene(seed)
    run = run_dcbf_mpc(scn, N, gamma, terminal="stop", between_samples=True, max_steps=80)
    if not _finite(run.x, run.u):
        return Outcome(seed, nan=True, message="non-finite state or input")
    between = segment_min_h(run.x, run.u, run.centers[0], float(run.radii[0]), scn.dt)
    h = float(min(run.min_h, between.min(initial=np.inf)))
    if not math.isfinite(h):
        return Outcome(seed, nan=True, message="non-finite barrier")
    viol = h < -TOL
    failed = run.status in (INFEASIBLE, SOLVER_ERROR)
    return Outcome(seed, h, violation=viol, solver_failure=failed,
                   message=run.message if failed or "previous plan's tail" in run.message
                   else (f"min h {h:.3g} (samples and between)" if viol else ""))


def _unicycle_physics(seed: int, filter: str = "robust") -> Outcome:
    from .physics.campaign import certify_outcome     # MuJoCo robot, chapter 11 (cbfkit.physics.campaign)
    return certify_outcome(seed, filter)


_SCENARIOS = {"single-integrator": _single_integrator, "unicycle": _unicycle,
              "multi-robot": _multi_robot, "dcbf-mpc": _dcbf_mpc, "unicycle-physics": _unicycle_physics,
              "unicycle-physics-kinematic": lambda seed: _unicycle_physics(seed, "kinematic")}


def scenario_outcome(controller: str, seed: int) -> Outcome:
    """Run scenario ``seed`` of ``controller`` and classify it (never raises for a run that
    fails: exceptions become ``raised`` or ``solver_failure`` outcomes)."""
    import warnings

    from .errors import SolverError

    if controller not in _SCENARIOS:
        from .errors import CbfkitError
        raise CbfkitError(f"controller must be one of {CONTROLLERS}, got {controller!r}")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return _SCENARIOS[controller](int(seed))
    except SolverError as e:
        return Outcome(int(seed), solver_failure=True, message=" ".join(str(e).split())[:300])
    except Exception as e:                                  # noqa: BLE001 - counted, with its message
        return Outcome(int(seed), raised=True, message=f"{type(e).__name__}: {' '.join(str(e).split())[:300]}")


def _chunk(controller: str, seeds: list[int]) -> list[Outcome]:
    return [scenario_outcome(controller, s) for s in seeds]


@dataclass(frozen=True)
class Campaign:
    """Counts of a campaign (see the module docstring); ``outcomes`` in seed order."""

    controller: str
    outcomes: tuple[Outcome, ...] = field(repr=False)
    beta: float = BETA

    def count(self, kind: str) -> int:
        return sum(getattr(o, kind) for o in self.outcomes)

    def as_dict(self) -> dict:
        """The JSON object of ``python -m cbfkit certify --json``."""
        n = len(self.outcomes)
        hs = [o.worst_h for o in self.outcomes if math.isfinite(o.worst_h)]
        failing = {}
        for kind in KINDS:
            first = next((o for o in self.outcomes if getattr(o, kind)), None)
            if first is not None:
                failing[kind] = {"seed": first.seed, "message": first.message}
        n_fail = sum(self.count(k) for k in KINDS)
        return {
            "controller": self.controller,
            "scenarios": n,
            "violations": self.count("violation"),
            "raised": self.count("raised"),
            "nan": self.count("nan"),
            "solver_failures": self.count("solver_failure"),
            "worst_h": min(hs) if hs else None,
            "failing_seeds": failing,
            "bound": zero_failure_bound(n, n_fail, self.beta),
        }


def zero_failure_bound(n: int, failures: int, beta: float = BETA) -> dict:
    """The binomial zero-failure bound on the probability ``p`` that one scenario drawn from the
    campaign's ranges fails (a violation at some instant, a raised error, a NaN or a solver
    failure): with 0 failures in ``n`` independent scenarios, ``p <= ln(1/beta)/n`` with
    confidence ``1 - beta``, since ``p >= eps`` would make 0 failures have probability
    ``(1 - eps)^n <= exp(-n eps) = beta`` (the "rule of three" for ``beta = e^-3``; a one-sided
    Clopper-Pearson bound, slightly looser). ``epsilon`` is capped at 1 and the bound called
    vacuous when ``ln(1/beta)/n >= 1`` (``n < 7`` for ``beta = 1e-3``); ``None`` with a failure.
    """
    eps = math.log(1.0 / beta) / n
    event = "a scenario drawn from these ranges fails (violation at any instant, error, NaN or solver failure)"
    if failures:
        return {"beta": beta, "epsilon": None, "vacuous": False, "failures": failures,
                "statement": f"{failures} failure(s) in {n} scenarios: no zero-failure bound"}
    if eps >= 1.0:
        return {"beta": beta, "epsilon": 1.0, "vacuous": True, "failures": 0,
                "statement": f"0 failures in {n} scenarios: the zero-failure bound ln(1/beta)/N = {eps:.3g} "
                             f">= 1 is vacuous (N must be at least {math.ceil(math.log(1.0 / beta))})"}
    return {"beta": beta, "epsilon": eps, "vacuous": False, "failures": 0,
            "statement": f"0 failures in {n} scenarios: P({event}) <= ln(1/beta)/N = {eps:.3g} with confidence "
                         f"{1 - beta:g} (binomial zero-failure bound)"}


def run_campaign(controller: str, n: int, seed: int = 0, *, scheduler=None, n_jobs: int = -1,
                 chunk_size: int | None = None, beta: float = BETA) -> Campaign:
    """Run scenarios ``seed .. seed + n - 1`` of ``controller``.

    Parameters
    ----------
    scheduler : ``None`` (joblib worker processes, ``n_jobs`` of them; ``n_jobs = 1`` runs in
        this process), a Dask scheduler address ``"tcp://host:port"``, or a
        ``distributed.Client``
    chunk_size : seeds per task (default: about 4 tasks per worker)

    The counts do not depend on the engine or the chunking: every scenario is a pure
    function of its seed.
    """
    from .errors import CbfkitError, check_int

    if controller not in CONTROLLERS + PHYSICS_CONTROLLERS:
        raise CbfkitError(f"controller must be one of {CONTROLLERS + PHYSICS_CONTROLLERS}, got {controller!r}")
    n = check_int("n (number of scenarios)", n, 1)
    seed = check_int("seed", seed, 0)
    seeds = list(range(seed, seed + n))
    if scheduler is None:
        joblib = require("joblib", "certify", "the campaign on local processes (joblib)")

        workers = joblib.effective_n_jobs(n_jobs)
        size = chunk_size or max(1, math.ceil(n / (4 * workers)))
        chunks = [seeds[i:i + size] for i in range(0, n, size)]
        if workers == 1:
            parts = [_chunk(controller, c) for c in chunks]
        else:
            import warnings

            with warnings.catch_warnings():   # loky's note when it replaces an idle worker
                warnings.filterwarnings("ignore", message="A worker stopped", category=UserWarning)
                parts = joblib.Parallel(n_jobs=workers)(joblib.delayed(_chunk)(controller, c) for c in chunks)
    else:
        Client = require("distributed", "certify", "the campaign on a Dask cluster").Client

        own = isinstance(scheduler, str)
        client = Client(scheduler) if own else scheduler
        try:
            workers = max(1, sum(client.nthreads().values()))
            size = chunk_size or max(1, math.ceil(n / (4 * workers)))
            chunks = [seeds[i:i + size] for i in range(0, n, size)]
            futures = client.map(_chunk, [controller] * len(chunks), chunks, pure=False)
            parts = client.gather(futures)
        finally:
            if own:
                client.close()
    return Campaign(controller, tuple(o for p in parts for o in p), beta)


def _worst_h(v: float | None) -> str:
    """The smallest barrier value: a number when it is a violation, else the bound ``>= -TOL``."""
    if v is None:
        return "-"
    return f"{v:.2e}" if v < -TOL else f"≥ {-TOL:.2e}"


def _eps(v) -> str:
    return v if isinstance(v, str) else ("-" if v is None else f"{v:.3g}")


def campaign_table(results: list[dict], *, caption: str | None = None,
                   name: str | None = None):
    """The counts of :meth:`Campaign.as_dict` results as a :class:`cbfkit.tables.Table`.

    One row per controller: scenarios, violations (at any instant), raised errors, NaNs,
    solver failures, the worst barrier value (``.2e``; a run without violation shows the bound
    ``≥ -1.00e-06``) and the binomial zero-failure bound on P(failure) (``-`` where a failure
    voids it, ``vacuous`` where ``N < ln(1/beta)``); its confidence parameter beta gets a column
    only when the campaigns differ in it (otherwise the caller's caption states it).

    Parameters
    ----------
    results : the ``as_dict()`` of each campaign
    caption, name : as for :func:`cbfkit.tables.table`
    """
    from .tables import Column, table

    rows = [{"controller": r["controller"], "n": r["scenarios"], "viol": r["violations"],
             "raised": r["raised"], "nan": r["nan"],
             "fail": r["solver_failures"], "worst": r["worst_h"],
             "eps": "vacuous" if r["bound"].get("vacuous") else r["bound"]["epsilon"],
             "beta": r["bound"]["beta"]} for r in results]
    cols = [Column("controller", align="left"), Column("n", "scenarios", "d"),
            Column("viol", "violations", "d"),
            Column("raised", "raised", "d"), Column("nan", "NaN", "d"),
            Column("fail", "solver failures", "d"),
            Column("worst", "worst h", _worst_h, align="right"),
            Column("eps", "P(failure) ≤", _eps, align="right")]
    if len({r["beta"] for r in rows}) > 1:      # one confidence for all: the caption states it
        cols.append(Column("beta", "β", ".0e"))
    return table(rows, cols, caption=caption, name=name)


def failing_seeds_table(results: list[dict], *, caption: str | None = None,
                        name: str | None = None):
    """The first failing seed of every kind that occurred, one row each (controller, kind,
    seed, message), as a :class:`cbfkit.tables.Table`; re-run one with
    :func:`scenario_outcome`."""
    from .tables import Column, table

    rows = [{"controller": r["controller"], "kind": k.replace("_", " "), "seed": v["seed"],
             "message": v["message"]}
            for r in results for k, v in r["failing_seeds"].items()]
    cols = [Column("controller", align="left"), Column("kind", align="left"),
            Column("seed", fmt="d"), Column("message", align="left")]
    return table(rows, cols, caption=caption, name=name)


def table_text(results: list[dict]) -> str:
    """Plain-text table of :meth:`Campaign.as_dict` results, one line per controller
    (:func:`campaign_table` as text), then the first failing seed of each kind."""
    out = [campaign_table(results).text()]
    seeds = [f"  {r['controller']}, {k.replace('_', ' ')}: seed {v['seed']}: {v['message'][:110]}"
             for r in results for k, v in r["failing_seeds"].items()]
    return "\n".join(out + (["first failing seed of each kind:"] + seeds if seeds else [])) + "\n"

