"""Chapter 8, coding exercise: the redundancy radius of a pair row."""
import numpy as np


def redundancy_radius(u_max, alpha_pair, D):
    """Distance ``R`` (m) beyond which no admissible inputs violate the pair row.

    The row ``2 (p_i - p_k).(u_i - u_k) + alpha_pair (s^2 - D^2) >= 0`` at distance
    ``s = ||p_i - p_k||`` is at worst ``-4 u_max s + alpha_pair (s^2 - D^2)`` (both points at
    full speed ``u_max`` towards each other); ``R`` is the positive root of that quadratic.
    """
    return (2.0 * u_max + np.sqrt(4.0 * u_max**2 + (alpha_pair * D) ** 2)) / alpha_pair


def worst_row(s, u_max, alpha_pair, D):
    """The smallest left side of the pair row at distance ``s`` over admissible inputs (m^2/s)."""
    return -4.0 * u_max * s + alpha_pair * (s**2 - D**2)
