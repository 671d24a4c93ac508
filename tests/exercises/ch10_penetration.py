"""Chapter 10, coding exercise: how deep does a worst-case disturbance push the nominal filter?"""
import numpy as np


def radial_penetration(d_bar, a, r, t_final=None, dt=None):
    """Depth ``r - min s`` (m) reached by the single integrator under the nominal CBF-QP.

    Radial model: ``s = ||p - c||``, the reference drives straight at the centre at 2 m/s,
    the filter (``h = s^2 - r^2``, ``alpha(h) = a h``) limits the radial speed to
    ``u = max(-2, -a (s^2 - r^2) / (2 s))`` and the disturbance pushes inward with ``d_bar``
    (m/s): ``s' = u - d_bar``. Integrated with RK4 from ``s = 2 r`` for ``t_final`` s.
    """
    t_final = 30.0 / a if t_final is None else t_final
    dt = 0.01 / a if dt is None else dt

    def f(s):
        return max(-2.0, -a * (s * s - r * r) / (2.0 * s)) - d_bar

    s, s_min = 2.0 * r, 2.0 * r
    for _ in range(int(round(t_final / dt))):
        k1 = f(s); k2 = f(s + 0.5 * dt * k1); k3 = f(s + 0.5 * dt * k2); k4 = f(s + dt * k3)
        s += dt * (k1 + 2 * k2 + 2 * k3 + k4) / 6.0
        s_min = min(s_min, s)
    return r - s_min
