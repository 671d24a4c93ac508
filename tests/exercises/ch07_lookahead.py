"""Chapter 7, coding exercise: from a look-ahead-point velocity to the unicycle's inputs."""
import numpy as np


def unicycle_inputs(theta, a, u_p):
    """``(v, omega)`` with ``T(theta) (v, omega) = u_p`` for the point ``a`` ahead of the axle.

    ``T(theta) = [[cos, -a sin], [sin, a cos]]`` (paper A eq. 18), ``det T = a``: the
    longitudinal speed is the component of ``u_p`` along the heading, the turn rate its
    normal component divided by ``a`` (m, rad, m/s -> m/s, rad/s).
    """
    c, s = np.cos(theta), np.sin(theta)
    return np.array([c * u_p[0] + s * u_p[1], (-s * u_p[0] + c * u_p[1]) / a])


def largest_point_speed(v_min, v_max, omega_max, a):
    """Largest ``||u_p||`` of an admissible input (m/s): ``||u_p||^2 = v^2 + a^2 omega^2``
    on the rectangle ``[v_min, v_max] x [-omega_max, omega_max]``, largest at a corner."""
    return float(np.hypot(max(abs(v_min), abs(v_max)), a * omega_max))
