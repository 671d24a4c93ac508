"""Chapter 3, coding exercise: the HOCBF row for a static disc obstacle."""
import numpy as np


def hocbf_row_static(x, c, r, a1, a2):
    """Row ``a . u >= b`` of ``psi_1' + a2 psi_1 >= 0`` (eq. ch3-eq-hocbf).

    ``psi_1 = h' + a1 h`` with ``h = ||p - c||^2 - r^2``.

    Parameters
    ----------
    x : ``(4,)`` state ``(p, w)`` (m, m/s); c : ``(2,)`` obstacle centre (m)
    r : radius sum (m); a1, a2 : class-K gains (1/s)

    Returns
    -------
    a : ``(2,)`` (m); b : float (m^2/s^2)
    """
    d = np.asarray(x[:2], dtype=float) - np.asarray(c, dtype=float)
    w = np.asarray(x[2:], dtype=float)
    h = d @ d - r**2                      # m^2
    h_dot = 2.0 * d @ w                   # eq. ch3-eq-hdot
    # psi_1' + a2 psi_1 = 2 d.u + 2||w||^2 + (a1 + a2) h' + a1 a2 h >= 0
    return 2.0 * d, -(2.0 * w @ w + (a1 + a2) * h_dot + a1 * a2 * h)
