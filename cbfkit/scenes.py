"""Scene descriptions: the robots, obstacles and tasks the controllers of cbfkit take.

Frozen dataclasses in SI units (positions m, speeds m/s, angular rates rad/s, gains 1/s,
times s), validated on construction:

- :class:`RobotParams`: a unicycle steered through its look-ahead point;
- :class:`WmrScene`: one such robot, disc obstacles, a goal (:mod:`cbfkit.wmr`);
- :class:`EllipseObstacle`, :class:`MultiRobotScene`: N such robots among ellipses
  (:mod:`cbfkit.multi_agent`);
- :class:`Disk`, :class:`MovingDisk`, :class:`DiskScene`: a planar double integrator past a
  static and an optional moving disc (:mod:`cbfkit.mpc.dcbf`, :mod:`cbfkit.hocbf`).

The instances of the book (the papers' scenes) are built from these in :mod:`cbfkit.papers`.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import CbfkitError, as_array, check_int, check_positive, check_positive_fields


# ------------------------------------------------------------------ unicycles, look-ahead point

@dataclass(frozen=True)
class RobotParams:
    """A unicycle robot (paper A eq. 1) steered through its look-ahead point (eq. 17).

    Attributes
    ----------
    body_radius : m, radius ``r`` of the disc that contains the robot body, centred at the
        axle midpoint ``(X, Y)``
    lookahead : m, distance ``a`` from the axle midpoint to the controlled point
    v_min, v_max : m/s, bounds on the longitudinal speed ``v`` (forward-only when v_min = 0)
    omega_max : rad/s, bound ``|omega| <= omega_max``
    """

    body_radius: float = 0.3
    lookahead: float = 0.15
    v_min: float = 0.0
    v_max: float = 1.0
    omega_max: float = 1.5

    def __post_init__(self):
        check_positive_fields(self, "body_radius", "lookahead", "v_max", "omega_max")
        if not (-self.v_max <= self.v_min <= 0.0):
            raise CbfkitError(f"v_min must be in [-v_max, 0] = [{-self.v_max}, 0] so that "
                             f"(v, omega) = 0 is admissible, got {self.v_min!r}")


@dataclass(frozen=True)
class WmrScene:
    """One robot, disc obstacles, a goal for the look-ahead point.

    Attributes
    ----------
    name : str
    start : ``(X, Y, theta)`` initial unicycle state (m, m, rad)
    goal : ``(x, y)`` target of the look-ahead point (m)
    obstacles : tuple of ``(cx, cy, radius)`` discs (m)
    robot : :class:`RobotParams`
    k_goal : 1/s, gain of the go-to-goal law ``u_p = k (goal - p)`` on the point
    v_nominal : m/s, saturation ``||u_p|| <= v_nominal`` of the nominal law
    alpha : 1/s, linear class-K gain of the CBF condition ``h' >= -alpha h``
    margin : m, extra clearance added to ``r + a`` when inflating the obstacles
    dt : s, control period (zero-order hold); t_final : s, horizon
    goal_tol : m, the goal counts as reached when ``||p - goal|| <= goal_tol``
    """

    name: str
    start: tuple[float, float, float]
    goal: tuple[float, float]
    obstacles: tuple[tuple[float, float, float], ...]
    robot: RobotParams = field(default_factory=RobotParams)
    k_goal: float = 1.0
    v_nominal: float = 0.8
    alpha: float = 1.0
    margin: float = 0.05
    dt: float = 0.05
    t_final: float = 25.0
    goal_tol: float = 0.05

    def __post_init__(self):
        check_positive_fields(self, "k_goal", "v_nominal", "alpha", "dt", "t_final", "goal_tol", "margin",
                              allow_zero=("margin",))
        for j, ob in enumerate(self.obstacles):
            if len(ob) != 3:
                raise CbfkitError(f"obstacles[{j}] must be (cx, cy, radius), got {ob!r}")
            check_positive(f"obstacles[{j}] radius", ob[2])

    @property
    def inflation(self) -> float:
        """``r + a + margin`` (m): the look-ahead point must keep this far from each disc."""
        return self.robot.body_radius + self.robot.lookahead + self.margin


@dataclass(frozen=True)
class EllipseObstacle:
    """``(p - c)^T E (p - c) <= 1`` with semi-axes ``(a, b)`` (m) rotated by ``angle`` (rad)."""

    center: tuple[float, float]
    semi_axes: tuple[float, float]
    angle: float = 0.0


@dataclass(frozen=True)
class MultiRobotScene:
    """N unicycles, ellipsoidal static obstacles (paper A eq. 3), centralized CBF-QP.

    Attributes
    ----------
    starts : N tuples ``(X, Y, theta)``; goals : N tuples ``(x, y)`` for the look-ahead points
    obstacles : tuple of :class:`EllipseObstacle`
    robot : :class:`RobotParams` shared by all robots
    pair_margin : m, extra margin in ``h_ij = ||p_i - p_j||^2 - (r_i + r_j + a_i + a_j + margin)^2``
    obstacle_margin : m, extra margin in the obstacle inflation ``r + a + margin``
    alpha, alpha_pair : 1/s, class-K gains for obstacle and inter-robot barriers
    """

    name: str
    starts: tuple[tuple[float, float, float], ...]
    goals: tuple[tuple[float, float], ...]
    obstacles: tuple[EllipseObstacle, ...]
    robot: RobotParams = field(default_factory=lambda: RobotParams(body_radius=0.25, lookahead=0.1))
    k_goal: float = 1.0
    v_nominal: float = 0.8
    alpha: float = 1.0
    alpha_pair: float = 1.0
    pair_margin: float = 0.05
    obstacle_margin: float = 0.05
    dt: float = 0.05
    t_final: float = 30.0
    goal_tol: float = 0.1

    def __post_init__(self):
        if len(self.starts) != len(self.goals):
            raise CbfkitError(f"starts and goals must have the same length, got "
                             f"{len(self.starts)} and {len(self.goals)}")
        check_int("number of robots", len(self.starts), 1)
        for nm in ("k_goal", "v_nominal", "alpha", "alpha_pair", "dt", "t_final", "goal_tol"):
            check_positive(nm, getattr(self, nm))
        check_positive("pair_margin", self.pair_margin, allow_zero=True)
        check_positive("obstacle_margin", self.obstacle_margin, allow_zero=True)

    @property
    def n(self) -> int:
        return len(self.starts)

    @property
    def pair_distance(self) -> float:
        """``2 (r + a) + pair_margin`` (m): required distance between look-ahead points."""
        return 2.0 * (self.robot.body_radius + self.robot.lookahead) + self.pair_margin

    @property
    def obstacle_inflation(self) -> float:
        """``r + a + obstacle_margin`` (m)."""
        return self.robot.body_radius + self.robot.lookahead + self.obstacle_margin


# ------------------------------------------------------------------ double integrator, discs

@dataclass(frozen=True)
class Disk:
    """A disk obstacle: centre (m) and radius (m, without the robot's)."""

    cx: float
    cy: float
    r: float

    def __post_init__(self):
        _finite_fields(self, "cx", "cy")
        check_positive_fields(self, "r")


@dataclass(frozen=True)
class MovingDisk:
    """A disc of radius ``r`` (m) at height ``y`` (m) that moves in x back and forth between
    ``x_lo`` and ``x_hi`` (a triangle wave of ``period_steps`` control steps).

    Its centre at the 1-based closed-loop step ``i`` is ``(m(i), y)`` with
    ``q = i mod P``, ``m = x_lo + (x_hi - x_lo) q/(P/2)`` if ``q <= P/2`` else
    ``x_hi - (x_hi - x_lo)(q - P/2)/(P/2)``, ``P = period_steps``. The defaults
    (7 to 9 m at y = 6 m, 40 steps: 1 m/s at dt = 0.1 s) are those of paper B.
    """

    y: float = 6.0
    r: float = 1.0
    x_lo: float = 7.0
    x_hi: float = 9.0
    period_steps: int = 40

    def __post_init__(self):
        _finite_fields(self, "y", "x_lo", "x_hi")
        check_positive_fields(self, "r")
        if self.x_lo > self.x_hi:
            raise CbfkitError(f"x_lo must be <= x_hi, got {self.x_lo!r} and {self.x_hi!r}")
        check_int("period_steps", self.period_steps, 2)

    def center(self, i: int) -> tuple[float, float]:
        """Centre (m) at closed-loop step ``i`` (1-based)."""
        half = self.period_steps // 2
        q = i % self.period_steps
        span = self.x_hi - self.x_lo
        if q <= half:
            x = self.x_lo + (span * q) / half
        else:
            x = self.x_hi - (span * (q - half)) / half
        return x, self.y


#: The fields a disc scene has (those of :class:`DiskScene`), in order.
DISK_SCENE_FIELDS = ("static", "moving", "dt", "start", "goal", "Q", "R", "H", "u_max",
                     "robot_radius", "goal_tol")


@dataclass(frozen=True)
class DiskScene:
    """A planar double integrator, state ``(x, y, vx, vy)`` (m, m/s), input accelerations
    bounded by ``|u_i| <= u_max`` (m/s^2), from ``start`` to ``goal`` past a static disc and
    an optional moving disc, with the quadratic weights of a tracking MPC.

    The defaults (dt = 0.1 s, (0, 0) to (10, 10), Q = diag(10, 10, 2, 2), R = I, terminal
    weight 100 I, u_max = 2 m/s^2, robot radius 0.5 m, stop when ``||x - goal|| <= 0.1``) are
    those of paper B's public code. Any object with these fields (:data:`DISK_SCENE_FIELDS`)
    whose ``static`` is a :class:`Disk` and ``moving`` a :class:`MovingDisk` or ``None`` is
    accepted where a ``DiskScene`` is (:func:`check_disk_scene`).

    Attributes
    ----------
    static : the static obstacle; moving : the moving obstacle or ``None``
    dt : s, control period; start, goal : 4-tuples ``(x, y, vx, vy)``
    Q : diagonal state weights (4,), >= 0; R : diagonal input weights (2,), > 0
    H : terminal weight (``H I``), >= 0; u_max : m/s^2; robot_radius : m, >= 0
    goal_tol : m, the run stops when ``||x - goal||_2 <= goal_tol``
    """

    static: Disk
    moving: MovingDisk | None = None
    dt: float = 0.1
    start: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    goal: tuple[float, float, float, float] = (10.0, 10.0, 0.0, 0.0)
    Q: tuple[float, float, float, float] = (10.0, 10.0, 2.0, 2.0)   # diag
    R: tuple[float, float] = (1.0, 1.0)                              # diag
    H: float = 100.0                                                 # terminal weight * I
    u_max: float = 2.0                                               # |u_i| <= u_max, m/s^2
    robot_radius: float = 0.5
    goal_tol: float = 0.1                                            # ||x - x_g||_2 stop test

    def __post_init__(self):
        validate_disk_scene(self)


def validate_disk_scene(scn) -> None:
    """Check the :data:`DISK_SCENE_FIELDS` of the frozen dataclass ``scn`` (its
    ``__post_init__``); number fields given as strings or arrays are stored as floats."""
    if not isinstance(scn.static, Disk):
        raise CbfkitError(f"static must be a Disk, got {scn.static!r}")
    if scn.moving is not None and not isinstance(scn.moving, MovingDisk):
        raise CbfkitError(f"moving must be a MovingDisk or None, got {scn.moving!r}")
    check_positive_fields(scn, "dt", "u_max", "goal_tol", "H", "robot_radius",
                          allow_zero=("H", "robot_radius"))
    for name, n in (("start", 4), ("goal", 4), ("Q", 4), ("R", 2)):
        a = _tuple_field(scn, name, n)
        if name in ("Q", "R") and np.any(a < 0) or name == "R" and np.any(a == 0):
            rng = "[0, inf)" if name == "Q" else "(0, inf)"
            raise CbfkitError(f"{name} (diagonal weights) must be finite and in {rng}, got {getattr(scn, name)!r}")


def check_disk_scene(scn):
    """``scn`` must be a :class:`DiskScene` or have its fields (a static :class:`Disk`, a
    :class:`MovingDisk` or ``None``); returns it."""
    if isinstance(scn, DiskScene):
        return scn
    if (any(not hasattr(scn, f) for f in DISK_SCENE_FIELDS) or not isinstance(scn.static, Disk)
            or not (scn.moving is None or isinstance(scn.moving, MovingDisk))):
        raise CbfkitError(f"scn must be a DiskScene (fields {', '.join(DISK_SCENE_FIELDS)}), got {scn!r}")
    return scn


def _is_number(v) -> bool:
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool)


def _finite_fields(obj, *names: str) -> None:
    """Each named field must be a finite real number (a numeric string is stored as float)."""
    for name in names:
        raw = getattr(obj, name)
        v = float(as_array(name, raw, ()))
        if not _is_number(raw):
            object.__setattr__(obj, name, v)


def _tuple_field(obj, name: str, n: int) -> np.ndarray:
    """Field ``name`` must be ``n`` finite numbers; stored as a tuple of floats only if it was
    not already a tuple of numbers (so the paper's values keep their exact types)."""
    raw = getattr(obj, name)
    a = as_array(name, raw, (n,))
    if not (isinstance(raw, tuple) and all(_is_number(v) for v in raw)):
        object.__setattr__(obj, name, tuple(float(v) for v in a))
    return a
