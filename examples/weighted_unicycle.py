"""A weighted objective: a unicycle whose filter would rather turn than brake.

The unicycle ``(X, Y, theta)`` with input ``(v, omega)`` (m/s, rad/s) is filtered on its
look-ahead point ``p = (X, Y) + a (cos theta, sin theta)``, a = 0.2 m, past a post of radius
0.5 m. The filter minimises ``(u - u_ref)' W (u - u_ref)``: with ``W = diag(1, 0.02)`` a change
of turn rate costs 50 times less than one of speed, so the robot steers round the post and
reaches the goal; with ``W = I`` the filter brakes as much as it turns and the robot stalls in
front of the post (safe, but held there by the filter: ``Trajectory.stalled``). ``tests/test_examples_issue24.py`` runs it.

    python examples/weighted_unicycle.py
"""
import numpy as np

import cbfkit
from cbfkit.dynamics import lookahead_point, unicycle

A, GOAL = 0.2, np.array([4.0, 0.0])


def jacobian(x):                     # d p / d (X, Y, theta)
    return np.array([[1.0, 0.0, -A * np.sin(x[2])], [0.0, 1.0, A * np.cos(x[2])]])


def nominal(t, x):                   # 0.8 m/s, turn towards the goal
    d = GOAL - x[:2]
    turn = np.angle(np.exp(1j * (np.arctan2(d[1], d[0]) - x[2])))
    return np.array([0.8 * min(1.0, float(np.hypot(*d))), 2.0 * turn])


for W in ([1.0, 1.0], [1.0, 0.02]):
    filt = cbfkit.make_safety_filter(unicycle(), [cbfkit.disk((2.0, 0.05), 0.5)], alpha=1.0, weight=W,
                                     position=lambda x: lookahead_point(x, A), position_jacobian=jacobian)
    run = cbfkit.simulate(unicycle(), cbfkit.filtered_controller(filt, nominal), np.zeros(3), 10.0, 0.02)
    print(f"W = diag{tuple(W)}: safe (min h >= 0): {run.min_h >= 0}; stalled: {run.stalled}; "
          f"distance to the goal at t = 10 s: {np.hypot(*(run.x[-1, :2] - GOAL)):.2f} m")
