"""A robot crossing the path of a moving pedestrian: a time-varying barrier.

A point robot ``p' = u`` (m, m/s) drives from (-3, 0) to (4, 0) at up to 1 m/s while a
pedestrian walks up through its path at 0.63 m/s. The pedestrian is ``cbfkit.moving_disk``:
its centre a function of time, radius 0.6 m (pedestrian and robot together); the filter's
row carries ``dh/dt`` and ``filtered_controller`` passes the time on.
``tests/test_examples_issue24.py`` runs it.

    python examples/moving_pedestrian.py
"""
import numpy as np

import cbfkit

GOAL = np.array([4.0, 0.0])
walker = cbfkit.moving_disk(center=lambda t: np.array([0.5 + 0.2 * t, -3.0 + 0.6 * t]), radius=0.6,
                            velocity=lambda t: np.array([0.2, 0.6]))
filt = cbfkit.make_safety_filter(cbfkit.single_integrator(2), [walker], alpha=2.0)


def nominal(t, x):                   # straight for the goal, speed capped at 1 m/s
    d = GOAL - x
    return d / max(1.0, float(np.linalg.norm(d)))


run = cbfkit.simulate(cbfkit.single_integrator(2), cbfkit.filtered_controller(filt, nominal),
                      np.array([-3.0, 0.0]), 12.0, 0.02)
gap = min(np.linalg.norm(x - walker.center(t)) for t, x in zip(run.t, run.x)) - walker.radius
print(f"completed: {run.completed}; every sample safe (min h >= 0): {run.min_h >= 0}")
print(f"closest approach: {gap:.2f} m beyond the 0.6 m radius; distance to the goal: "
      f"{np.linalg.norm(run.x[-1] - GOAL):.2f} m")
