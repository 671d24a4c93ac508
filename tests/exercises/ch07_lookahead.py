"""Chapter 7, coding exercise: from a point velocity to the wheel commands."""
import numpy as np


def unicycle_inputs(theta, a, u_p):
    """``(v, omega)`` with ``T(theta) (v, omega) = u_p`` (paper A eq. 18).

    ``T(theta) = [[cos, -a sin], [sin, a cos]]`` for the point ``a`` (m)
    ahead of the axle, ``det T = a``: the speed ``v`` (m/s) is the component
    of ``u_p`` (m/s) along the heading, the turn rate ``omega`` (rad/s) its
    normal component divided by ``a``.
    """
    c, s = np.cos(theta), np.sin(theta)
    return np.array([c * u_p[0] + s * u_p[1], (-s * u_p[0] + c * u_p[1]) / a])


def largest_point_speed(v_min, v_max, omega_max, a):
    """Largest ``||u_p||`` (m/s) of an admissible input.

    ``||u_p||^2 = v^2 + a^2 omega^2`` is convex, so on the rectangle
    ``[v_min, v_max] x [-omega_max, omega_max]`` it is largest at a corner.
    """
    return float(np.hypot(max(abs(v_min), abs(v_max)), a * omega_max))
