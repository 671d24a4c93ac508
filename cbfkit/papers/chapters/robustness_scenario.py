"""Chapter 10 scenarios: the chapter-1 robot under disturbances, noise, sampling and limits."""
from __future__ import annotations

from dataclasses import dataclass

from ...errors import check_positive, check_positive_fields
from .basics_scenario import BASICS, BasicsScenario


@dataclass(frozen=True)
class RobustnessScenario:
    """What is varied around the chapter-1 scene (SI units: m, m/s, s, 1/s).

    Attributes
    ----------
    base : the chapter-1 scene (single integrator, one disk)
    alpha : linear class-K gain used unless a study varies it
    disturbance_bounds : ``d_bar`` values (m/s) of a worst-case additive velocity disturbance
    noise_sigmas : standard deviations (m) of Gaussian position measurement noise
    noise_seeds : seeds of the noise runs (the worst run is reported)
    dts : control periods (s) of the sampling study; ``sampling_alphas`` its gains
    chase_speed : speed (m/s) of an obstacle driving at the robot; ``u_maxes`` input bounds (m/s)
    """

    base: BasicsScenario = BASICS
    alpha: float = 2.0
    disturbance_bounds: tuple[float, ...] = (0.0, 0.1, 0.2, 0.4)
    noise_sigmas: tuple[float, ...] = (0.0, 0.02, 0.05, 0.1)
    noise_seeds: tuple[int, ...] = (0, 1, 2)
    dts: tuple[float, ...] = (0.01, 0.05, 0.1, 0.2, 0.4)
    sampling_alphas: tuple[float, ...] = (1.0, 4.0, 16.0)
    chase_speed: float = 1.0
    u_maxes: tuple[float, ...] = (0.6, 1.5)
    chase_start: tuple[float, float] = (4.0, 0.0)
    chase_radius: float = 0.5
    chase_t_final: float = 8.0
    chase_dt: float = 0.05

    def __post_init__(self):
        check_positive_fields(self, "alpha", "chase_speed", "chase_radius", "chase_t_final", "chase_dt")
        for name in ("disturbance_bounds", "noise_sigmas"):
            for i, v in enumerate(getattr(self, name)):
                check_positive(f"{name}[{i}]", v, allow_zero=True)
        for name in ("dts", "sampling_alphas", "u_maxes"):
            for i, v in enumerate(getattr(self, name)):
                check_positive(f"{name}[{i}]", v)


ROBUSTNESS = RobustnessScenario()
