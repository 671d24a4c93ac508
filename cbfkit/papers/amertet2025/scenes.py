"""Paper A (Amertet & Gebresenbet 2025) scenes, fully stated (types: :mod:`cbfkit.scenes`).

The paper gives no geometry, gains or bounds (it was run in MATLAB/Simulink and only says
that the robot starts in the third quadrant and that the obstacles lie in the first and
second quadrants). Everything below is *our* choice, in SI units: positions m, speeds m/s,
angular rates rad/s, gains 1/s, times s.

Single robot (chapter 7): :data:`S1` (one obstacle, paper Figs. 7-8), :data:`S2` (two
obstacles, Figs. 9-10), :data:`S0` (an obstacle centred exactly on the straight start-goal
line, to show the CBF-QP's undesired boundary equilibrium). Many robots (chapter 8):
:data:`FIELD8` and :func:`benchmark_scene`.
"""
from __future__ import annotations

import numpy as np

from ...errors import check_int, check_positive
from ...scenes import EllipseObstacle, MultiRobotScene, WmrScene


_START = (-4.0, -4.0, float(np.pi / 4))  # third quadrant, heading straight at the goal
_GOAL = (4.0, 4.0)

#: One obstacle in the second quadrant, blocking the straight line (paper Figs. 7-8).
S1 = WmrScene("S1", _START, _GOAL, ((-0.5, 0.6, 1.0),))
#: Two obstacles, second and first quadrant, asymmetric (paper Figs. 9-10).
S2 = WmrScene("S2", _START, _GOAL, ((-0.5, 0.6, 1.0), (2.2, 1.5, 0.7)))
#: One obstacle centred exactly on the start-goal line: the symmetric case.
S0 = WmrScene("S0", _START, _GOAL, ((0.5, 0.5, 1.0),), t_final=60.0)

SINGLE_SCENES = {"S1": S1, "S2": S2, "S0": S0}


def _field8() -> MultiRobotScene:
    """Four robots drive left to right along rows, four bottom to top along columns."""
    lanes = (-3.0, -1.0, 1.0, 3.0)
    stagger = (0.0, 0.6, 0.2, 0.9)       # break the symmetry of simultaneous arrivals
    starts, goals = [], []
    for y, s in zip(lanes, stagger):
        starts.append((-6.5 - s, y, 0.0)); goals.append((6.5, y))
    for x, s in zip(lanes, stagger[::-1]):
        starts.append((x, -6.5 - s, float(np.pi / 2))); goals.append((x, 6.5))
    obstacles = tuple(EllipseObstacle((cx, cy), ab, ang)
                      for (cx, cy, ab, ang) in ((-2.0, -2.0, (0.45, 0.25), np.pi / 4),
                                                (2.0, -2.0, (0.45, 0.25), -np.pi / 4),
                                                (-2.0, 2.0, (0.45, 0.25), -np.pi / 4),
                                                (2.0, 2.0, (0.45, 0.25), np.pi / 4),
                                                (0.0, 0.0, (0.3, 0.25), np.pi / 6)))
    return MultiRobotScene("FIELD8", tuple(starts), tuple(goals), obstacles)


#: Eight robots crossing a field with five ellipsoidal obstacles between the lanes.
FIELD8 = _field8()


def benchmark_scene(n: int, seed: int = 0, spacing: float = 1.4) -> MultiRobotScene:
    """``n`` robots on a jittered square grid, each sent to another grid cell (a random
    permutation), with one small ellipse in every fourth interior cell-centre gap.

    Starts and goals keep ``spacing`` (m) apart up to a jitter of 0.1 m, so the deployment
    conditions (eqs. 4-6) hold; the straight lines (eq. 7) generally cross obstacles.
    """
    n = check_int("n", n, 1)
    spacing = check_positive("spacing", spacing)
    rng = np.random.default_rng(seed)
    side = int(np.ceil(np.sqrt(n)))
    cells = np.array([(i, j) for i in range(side) for j in range(side)], float)[:n] * spacing
    starts_xy = cells + rng.uniform(-0.1, 0.1, cells.shape)
    goals_xy = cells[rng.permutation(n)] + rng.uniform(-0.1, 0.1, cells.shape)
    thetas = rng.uniform(-np.pi, np.pi, n)
    obstacles = []
    for i in range(side - 1):
        for j in range(side - 1):
            if (i + 2 * j) % 4 == 0:
                c = ((i + 0.5) * spacing, (j + 0.5) * spacing)
                obstacles.append(EllipseObstacle(c, (0.15, 0.12), float(rng.uniform(0, np.pi))))
    return MultiRobotScene(f"bench{n}", tuple(map(tuple, np.column_stack([starts_xy, thetas]).tolist())),
                           tuple(map(tuple, goals_xy.tolist())), tuple(obstacles),
                           t_final=5.0)
