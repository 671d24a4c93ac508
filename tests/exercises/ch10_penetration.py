"""Chapter 10, coding exercise: the worst-case penetration, simulated."""


def radial_penetration(d_bar, a, r, t_final=None, dt=None):
    """Depth ``r - min s`` (m) reached under the nominal CBF-QP.

    Radial model of the single integrator: ``s = ||p - c||``; the reference
    drives at the centre at 2 m/s; the filter (``h = s^2 - r^2``,
    ``alpha(h) = a h``) limits the radial speed to
    ``u = max(-2, -a (s^2 - r^2) / (2 s))``; the disturbance pushes inward
    with ``d_bar`` (m/s): ``s' = u - d_bar``. RK4 from ``s = 2 r`` for
    ``t_final`` seconds (default ``30 / a``) in steps of ``dt``
    (default ``0.01 / a``).
    """
    t_final = 30.0 / a if t_final is None else t_final
    dt = 0.01 / a if dt is None else dt

    def f(s):
        return max(-2.0, -a * (s * s - r * r) / (2.0 * s)) - d_bar

    s = s_min = 2.0 * r
    for _ in range(int(round(t_final / dt))):
        k1 = f(s)
        k2 = f(s + 0.5 * dt * k1)
        k3 = f(s + 0.5 * dt * k2)
        k4 = f(s + dt * k3)
        s += dt * (k1 + 2 * k2 + 2 * k3 + k4) / 6.0
        s_min = min(s_min, s)
    return r - s_min
