"""Chapter 4, coding exercise: the disturbed cart's braking curve."""
import numpy as np


def braking_value(x1, x2, x_wall, u_max, d_max):
    """``V_inf = x_wall - x1 - max(x2, 0)^2 / (2 (u_max - d_max))`` (m).

    ``x1`` (m), ``x2`` (m/s) broadcast; ``0 <= d_max < u_max`` (m/s^2).
    """
    x1, x2 = np.asarray(x1, float), np.asarray(x2, float)
    return x_wall - x1 - np.maximum(x2, 0.0) ** 2 / (2.0 * (u_max - d_max))


def stopping_point(x1, x2, u_max, d_max, dt=1e-4):
    """Where the cart stops, braking fully against a forward disturbance (m).

    Integrates ``x1' = x2``, ``x2' = -u_max + d_max`` in steps of ``dt``
    seconds, exactly (the acceleration is constant), until the speed is 0.
    """
    acc = -(u_max - d_max)
    while x2 > 0.0:
        step = min(dt, x2 / -acc)           # do not overshoot the stop
        x1, x2 = x1 + x2 * step + 0.5 * acc * step**2, x2 + acc * step
    return x1
