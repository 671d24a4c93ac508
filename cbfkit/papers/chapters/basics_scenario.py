"""Chapter 1 scenario: a single-integrator robot passing a disk obstacle."""
from __future__ import annotations

from dataclasses import dataclass

from ...errors import CbfkitError, as_array, check_positive, check_positive_fields


@dataclass(frozen=True)
class BasicsScenario:
    """Single integrator ``p' = u`` (m, m/s) with a go-to-goal law ``u_ref = k (p_g - p)``,
    saturated at ``v_max``, filtered by a CBF-QP against one disk.

    Attributes are in SI units: positions m, speeds m/s, gains 1/s, times s.
    """

    start: tuple[float, float] = (0.0, 0.0)
    goal: tuple[float, float] = (6.0, 0.25)
    obstacle_center: tuple[float, float] = (3.0, 0.0)
    obstacle_radius: float = 1.0
    robot_radius: float = 0.0
    k_nominal: float = 1.0
    v_max: float = 1.5
    alphas: tuple[float, ...] = (0.25, 1.0, 4.0, 16.0)
    dt: float = 0.02
    t_final: float = 12.0

    def __post_init__(self):
        check_positive_fields(self, "obstacle_radius", "robot_radius", "k_nominal", "v_max", "dt", "t_final",
                              allow_zero=("robot_radius",))
        for name in ("start", "goal", "obstacle_center"):
            as_array(name, getattr(self, name), (2,))
        if not self.alphas:
            raise CbfkitError("alphas must contain at least one class-K gain")
        for i, a in enumerate(self.alphas):
            check_positive(f"alphas[{i}]", a)


BASICS = BasicsScenario()
