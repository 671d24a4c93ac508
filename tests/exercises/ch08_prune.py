"""Chapter 8, coding exercise: the redundancy radius of a pair row."""
import numpy as np


def redundancy_radius(u_max, alpha_pair, D):
    """Distance ``R`` (m) beyond which no admissible input violates a pair row.

    The row ``2 (p_i - p_k).(u_i - u_k) + alpha_pair (s^2 - D^2) >= 0`` at
    distance ``s = ||p_i - p_k||`` is at worst (both points at full speed
    ``u_max`` towards each other) ``-4 u_max s + alpha_pair (s^2 - D^2)``;
    ``R`` is the positive root of that quadratic.
    """
    root = np.sqrt(4.0 * u_max**2 + (alpha_pair * D) ** 2)
    return (2.0 * u_max + root) / alpha_pair


def worst_row(s, u_max, alpha_pair, D):
    """Smallest left side of the pair row at distance ``s`` (m^2/s)."""
    return -4.0 * u_max * s + alpha_pair * (s**2 - D**2)
