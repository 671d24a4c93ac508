"""Chapter 11, coding exercise: the sampled recursion behind the robust margin."""
import math


def worst_distance(rho, d_bar, alpha, dt, periods=2000):
    """Smallest sampled distance ``D_k`` (m) of the worst case of the proposition.

    The point starts on the inflated circle, ``D_0 = rho``; in every period the commanded
    point velocity meets the CBF row with equality, ``D(p_k + dt u_k)^2 = rho^2 + (1 - alpha dt)
    (D_k^2 - rho^2)``, and the error of mean ``d_bar`` (m/s) pushes straight in:
    ``D_{k+1} = sqrt(rho^2 + (1 - alpha dt) (D_k^2 - rho^2)) - dt d_bar``.
    """
    d = d_min = rho
    for _ in range(periods):
        d = math.sqrt(rho * rho + (1.0 - alpha * dt) * (d * d - rho * rho)) - dt * d_bar
        d_min = min(d_min, d)
    return d_min
