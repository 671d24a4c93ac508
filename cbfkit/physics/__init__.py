"""The book's unicycle filter on a physics model: a differential-drive robot in MuJoCo (chapter 11).

- :mod:`cbfkit.physics.model`: the robot (``diffdrive.xml``: chassis, two velocity-servo wheels
  with torque limits, a caster), the terrain variants (:class:`Terrain`: friction, slope,
  bumps, payload, control period, actuation delay) and the obstacles as fixed bodies;
- :mod:`cbfkit.physics.sim`: :func:`run` (the filter of :mod:`cbfkit.wmr` at the control rate,
  MuJoCo at its own), the measured gap (:func:`gap`, :func:`deviations`) and the robust margin;
- :mod:`cbfkit.physics.campaign`: random scenes and their outcomes (``python -m cbfkit certify
  unicycle-physics``).

MuJoCo is an optional dependency (``pip install 'cbfkit-book[physics]'``), imported only when a
model is built: ``import cbfkit`` and ``import cbfkit.physics`` do not load it.
"""
from .model import ROBOT, Terrain, build_model, wheel_speeds
from .sim import (DISTURBANCE_BOUND, FILTERS, PhysicsRun, deviations, filter_scene, gap, realised_vw, robust_margin, run,
                  sampling_penetration)

__all__ = ["ROBOT", "Terrain", "build_model", "wheel_speeds", "DISTURBANCE_BOUND", "FILTERS", "PhysicsRun",
           "deviations", "filter_scene", "gap", "realised_vw", "robust_margin", "run", "sampling_penetration"]
