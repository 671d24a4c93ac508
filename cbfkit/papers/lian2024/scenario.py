"""Paper B (Lian 2024) scenarios: a 2-D double integrator from (0,0) to (10,10).

All facts follow the paper and its public code (lihanlian/simple-mpc-cbf): dt = 0.1 s,
state ``(x, y, vx, vy)``, inputs bounded in [-2, 2] m/s^2, robot radius 0.5 m.
"""
from __future__ import annotations

from dataclasses import dataclass, fields

from ...errors import CbfkitError
from ...scenes import Disk, DiskScene, MovingDisk, validate_disk_scene

ROBOT_RADIUS = 0.5  # m
_DEFAULT = {f.name: f.default for f in fields(DiskScene)}


@dataclass(frozen=True)
class LianScenario:
    """One of paper B's two cases: the fields of a :class:`cbfkit.scenes.DiskScene` (validated
    the same way, accepted wherever one is), the paper's values as defaults, the case first.

    Attributes
    ----------
    case : 1 (one static disk) or 2 (static disk + moving disk)
    static : the static obstacle
    moving : the moving obstacle (case 2) or ``None``
    the others : as :class:`~cbfkit.scenes.DiskScene`
    """

    case: int
    static: Disk
    moving: MovingDisk | None
    # paper B's values, the defaults of the library's DiskScene (one copy of the numbers)
    dt: float = _DEFAULT["dt"]
    start: tuple[float, float, float, float] = _DEFAULT["start"]
    goal: tuple[float, float, float, float] = _DEFAULT["goal"]
    Q: tuple[float, float, float, float] = _DEFAULT["Q"]
    R: tuple[float, float] = _DEFAULT["R"]
    H: float = _DEFAULT["H"]
    u_max: float = _DEFAULT["u_max"]
    robot_radius: float = ROBOT_RADIUS
    goal_tol: float = _DEFAULT["goal_tol"]

    def __post_init__(self):
        if self.case not in (1, 2) or isinstance(self.case, bool):
            raise CbfkitError(f"case must be 1 or 2, got {self.case!r}")
        validate_disk_scene(self)


def check_scenario(scn) -> "LianScenario":
    """``scn`` must be a :class:`LianScenario` (whose fields its ``__post_init__`` validated)."""
    if not isinstance(scn, LianScenario):
        raise CbfkitError(f"scn must be a LianScenario, got {scn!r}")
    return scn


CASE1 = LianScenario(case=1, static=Disk(5.0, 5.0, 2.0), moving=None)
CASE2 = LianScenario(case=2, static=Disk(2.0, 4.0, 2.0), moving=MovingDisk())

# The published table rows: (table, case, method, N, gamma, time_s, total_cost, verdict)
# verdict as printed: "barely" (Table I), "yes" (check mark), "no" (cross).
PAPER_ROWS = (
    ("I", 1, "mpc_dc", 5, None, 10.8, 780260, "barely"),
    ("I", 1, "mpc_dc", 9, None, 8.6, 901565, "barely"),
    ("I", 1, "mpc_dc", 13, None, 7.8, 908592, "barely"),
    ("I", 1, "mpc_dc", 20, None, 7.2, 650552, "barely"),
    ("II", 1, "mpc_cbf", 10, 0.2, 7.2, 962287, "yes"),
    ("II", 1, "mpc_cbf", 10, 0.5, 7.4, 946826, "yes"),
    ("II", 1, "mpc_cbf", 10, 0.7, 8.0, 1104570, "yes"),
    ("II", 1, "mpc_cbf", 10, 0.9, 7.7, 988671, "yes"),
    ("III", 2, "mpc_dc", 5, None, 10.8, 752102, "no"),
    ("III", 2, "mpc_dc", 8, None, 7.0, 599406, "no"),
    ("III", 2, "mpc_dc", 13, None, 7.5, 643789, "no"),
    ("III", 2, "mpc_dc", 20, None, 7.8, 644428, "no"),
    ("IV", 2, "mpc_cbf", 10, 0.2, 11.7, 2405130, "no"),
    ("IV", 2, "mpc_cbf", 10, 0.5, 11.4, 2016030, "no"),
    ("IV", 2, "mpc_cbf", 10, 0.7, 8.7, 1226210, "yes"),
    ("IV", 2, "mpc_cbf", 10, 0.9, 8.8, 1190030, "yes"),
)

# Number of samples (= closed-loop solves) in the trajectory files the author committed to
# the public repository (lihanlian/simple-mpc-cbf, data/*.pkl, lists 'x', 'y', ...; read
# 2026-12-14), keyed like PAPER_ROWS by (case, method, N, gamma). They agree with the printed
# times except Table III N = 13: the paper prints 7.5 s, the author's own file has 72 samples.
PUBLIC_DATA_SAMPLES = {
    (1, "mpc_dc", 5, None): 108, (1, "mpc_dc", 9, None): 86,
    (1, "mpc_dc", 13, None): 78, (1, "mpc_dc", 20, None): 72,
    (1, "mpc_cbf", 10, 0.2): 72, (1, "mpc_cbf", 10, 0.5): 74,
    (1, "mpc_cbf", 10, 0.7): 80, (1, "mpc_cbf", 10, 0.9): 77,
    (2, "mpc_dc", 5, None): 108, (2, "mpc_dc", 8, None): 70,
    (2, "mpc_dc", 13, None): 72, (2, "mpc_dc", 20, None): 78,
    (2, "mpc_cbf", 10, 0.2): 117, (2, "mpc_cbf", 10, 0.5): 114,
    (2, "mpc_cbf", 10, 0.7): 87, (2, "mpc_cbf", 10, 0.9): 88,
}


def animation_center(frame: int) -> tuple[float, float]:
    """Moving-obstacle centre drawn in frame ``frame`` (0-based) of the author's animations.

    The public ``plot.ipynb`` uses a 20-frame cycle, ``q = frame mod 20``, ``x = 7 + 2q/10``
    for ``q < 10`` else ``9 - 2(q-10)/10``, ``y = 6``, and draws the robot at the stored
    sample ``frame`` (our ``x[frame + 1]``) at 10 fps: 0.2 m per frame, i.e. 2 m/s, twice
    the 1 m/s (40-step cycle) the simulation uses (:meth:`MovingDisk.center`).
    """
    q = frame % 20
    x = 7 + (2 * q) / 10 if q < 10 else 9 - (2 * (q - 10)) / 10
    return x, 6.0
