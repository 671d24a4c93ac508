"""The MuJoCo model of one scene: the differential-drive robot of ``diffdrive.xml`` on a terrain
among fixed cylindrical obstacles.

:func:`build_model` reads the package's MJCF file, adds the terrain (friction, slope as tilted
gravity, bumps as a height field), the payload and the obstacles, and compiles it with MuJoCo
(imported here, lazily: ``import cbfkit`` never loads it).
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from importlib import resources

import numpy as np

from ..errors import CbfkitError, check_int, check_interval
from ..scenes import RobotParams
from .._optional import require

__all__ = ["WHEEL_RADIUS", "TRACK", "BODY_RADIUS", "PHYSICS_DT", "Terrain", "ROBOT", "build_model",
           "wheel_speeds", "load_mujoco"]

WHEEL_RADIUS = 0.06      # m (diffdrive.xml)
TRACK = 0.30             # m, distance between the wheels (diffdrive.xml)
BODY_RADIUS = 0.20       # m, the chassis cylinder: every robot geom lies inside it
PHYSICS_DT = 0.002       # s, MuJoCo's time step (diffdrive.xml)
#: the unicycle the filter is designed for: the chassis disc, look-ahead 0.2 m, reverse allowed
#: (the robust filter needs the point to be able to move away from an obstacle in every direction)
ROBOT = RobotParams(body_radius=BODY_RADIUS, lookahead=0.1, v_min=-0.5, v_max=0.8, omega_max=3.0)
_HFIELD_HALF = 8.0       # m, half side of the height field
_HFIELD_N = 161          # samples per side (0.1 m)


def load_mujoco():
    """Import MuJoCo, or raise a one-line :class:`~cbfkit.errors.MissingExtraError` (a
    :class:`CbfkitError`) naming the extra to install."""
    return require("mujoco", "physics", "cbfkit.physics")


@dataclass(frozen=True)
class Terrain:
    """The field under the robot and the robot's actuation (SI units).

    Attributes
    ----------
    friction : sliding friction coefficient of the ground, 0.3 (wet soil) .. 1.0 (dry)
    slope : rad, inclination of the ground (gravity tilted by this angle), 0 .. 0.2
    slope_direction : rad, direction of steepest descent in the plane
    bumps : m, amplitude of the height-field bumps (0: a plane), 0 .. 0.03
    bump_seed : seed of the bumps' random centres
    payload : kg, mass carried on the chassis, 0 .. 5 (the robot is 4.65 kg without it)
    payload_offset : m, ``(x, y)`` of the payload's centre in the body frame, each within 0.05
    delay : control periods (0, 1 or 2) between a command's computation and its application
    control_dt : s, control period (the filter's sample time; a multiple of PHYSICS_DT)
    """

    friction: float = 0.8
    slope: float = 0.0
    slope_direction: float = 0.0
    bumps: float = 0.0
    bump_seed: int = 0
    payload: float = 0.0
    payload_offset: tuple[float, float] = (0.0, 0.0)
    delay: int = 0
    control_dt: float = 0.05

    def __post_init__(self):
        checks = (("friction", self.friction, 0.3, 1.0), ("slope", self.slope, 0.0, 0.2),
                  ("bumps", self.bumps, 0.0, 0.03), ("payload", self.payload, 0.0, 5.0),
                  ("control_dt", self.control_dt, 0.01, 0.2))
        for name, val, lo, hi in checks:
            check_interval(f"Terrain.{name}", val, lo, hi)
        if len(self.payload_offset) != 2 or max(abs(float(o)) for o in self.payload_offset) > 0.05:
            raise CbfkitError(f"Terrain.payload_offset must be (x, y) with |x|, |y| <= 0.05 m, got {self.payload_offset!r}")
        if check_int("Terrain.delay", self.delay, 0) > 2:
            raise CbfkitError(f"Terrain.delay must be 0, 1 or 2 control periods, got {self.delay!r}")
        n = self.control_dt / PHYSICS_DT
        if abs(n - round(n)) > 1e-9:
            raise CbfkitError(f"Terrain.control_dt must be a multiple of {PHYSICS_DT} s, got {self.control_dt!r}")

    @property
    def substeps(self) -> int:
        """Physics steps per control period."""
        return int(round(self.control_dt / PHYSICS_DT))


def _bump_field(seed: int) -> np.ndarray:
    """Height field samples in [0, 1], ``(_HFIELD_N, _HFIELD_N)``: 60 Gaussian bumps (width 0.25 m)."""
    rng = np.random.default_rng(seed)
    g = np.linspace(-_HFIELD_HALF, _HFIELD_HALF, _HFIELD_N)
    X, Y = np.meshgrid(g, g)
    z = np.zeros_like(X)
    for cx, cy in rng.uniform(-6.0, 6.0, (60, 2)):
        z += np.exp(-((X - cx) ** 2 + (Y - cy) ** 2) / (2 * 0.25 ** 2))
    return z / z.max()


def wheel_speeds(v: float, omega: float) -> tuple[float, float]:
    """Wheel angular speeds ``(left, right)`` (rad/s) realising ``(v, omega)`` without slip."""
    return (v - 0.5 * TRACK * omega) / WHEEL_RADIUS, (v + 0.5 * TRACK * omega) / WHEEL_RADIUS


def build_model(terrain: Terrain, obstacles, start):
    """Compile the scene: ``obstacles`` ``(cx, cy, radius)`` as fixed cylinders, the robot at
    ``start = (X, Y, theta)`` on ``terrain``. Returns ``(mujoco.MjModel, obstacle geom ids,
    robot geom ids)``."""
    mujoco = load_mujoco()
    root = ET.fromstring(resources.files(__package__).joinpath("diffdrive.xml").read_text())
    opt = root.find("option")
    s = math.sin(terrain.slope)
    opt.set("gravity", " ".join(f"{g:.12g}" for g in (9.81 * s * math.cos(terrain.slope_direction),
                                                       9.81 * s * math.sin(terrain.slope_direction),
                                                       -9.81 * math.cos(terrain.slope))))
    world = root.find("worldbody")
    floor = world.find("geom[@name='floor']")
    floor.set("friction", f"{terrain.friction:.12g} 0.005 0.0001")
    if terrain.bumps > 0:
        asset = ET.SubElement(root, "asset")
        ET.SubElement(asset, "hfield", name="bumps", nrow=str(_HFIELD_N), ncol=str(_HFIELD_N),
                      size=f"{_HFIELD_HALF} {_HFIELD_HALF} {terrain.bumps:.12g} 0.05")
        floor.attrib.pop("size")
        floor.set("type", "hfield")
        floor.set("hfield", "bumps")
    robot = world.find("body[@name='robot']")
    x0, y0, th0 = (float(v) for v in start)
    robot.set("pos", f"{x0:.12g} {y0:.12g} {WHEEL_RADIUS + 0.002 + terrain.bumps:.12g}")
    robot.set("quat", f"{math.cos(th0 / 2):.12g} 0 0 {math.sin(th0 / 2):.12g}")
    pay = robot.find("body[@name='payload']")
    pay.set("pos", f"{terrain.payload_offset[0]:.12g} {terrain.payload_offset[1]:.12g} 0.11")
    pay.find("geom").set("mass", f"{max(terrain.payload, 0.01):.12g}")
    for j, (cx, cy, r) in enumerate(obstacles):
        ET.SubElement(world, "geom", name=f"obstacle{j}", type="cylinder", size=f"{float(r):.12g} 0.25",
                      pos=f"{float(cx):.12g} {float(cy):.12g} 0.2", rgba="0.7 0.2 0.2 1")
    model = mujoco.MjModel.from_xml_string(ET.tostring(root, encoding="unicode"))
    if terrain.bumps > 0:
        model.hfield_data[:] = _bump_field(terrain.bump_seed).ravel()
    obs_ids = np.array([mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"obstacle{j}")
                        for j in range(len(obstacles))], dtype=int)
    rob_body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "robot")
    sub = {rob_body} | {b for b in range(model.nbody) if model.body_rootid[b] == rob_body}
    rob_ids = np.array([g for g in range(model.ngeom) if model.geom_bodyid[g] in sub], dtype=int)
    return model, obs_ids, rob_ids
