"""Chapter 1, coding exercise: the two-row CBF-QP by enumerating active sets."""
import numpy as np


def two_row_filter(u_ref, A, b, tol=1e-12):
    """``argmin ||u - u_ref||^2`` s.t. ``A u >= b``, two rows (ch1-eq-cbf-qp).

    Tries the active sets {}, {0}, {1}, {0, 1} and keeps the feasible candidate
    of least cost: the minimizer is one of them and every feasible point costs
    at least as much (a both-active candidate with a negative multiplier is
    feasible but never the cheapest).

    Parameters
    ----------
    u_ref : ``(m,)`` reference input
    A : ``(2, m)`` rows ``L_g h_i``; b : ``(2,)`` right sides
    tol : feasibility tolerance relative to ``1 + |b_i|``

    Returns
    -------
    u : ``(m,)`` the filtered input, or ``None`` if the rows cannot both hold
    """
    u_ref, A, b = (np.asarray(v, dtype=float) for v in (u_ref, A, b))

    def feasible(u):
        return bool(np.all(A @ u - b >= -tol * (1.0 + np.abs(b))))

    candidates = [u_ref]
    for i in range(2):                       # one row active: project onto it
        a = A[i]
        candidates.append(u_ref + max(0.0, b[i] - a @ u_ref) / (a @ a) * a)
    G = A @ A.T                              # both rows active, if not parallel
    if abs(np.linalg.det(G)) > 1e-12 * np.trace(G) ** 2:
        lam = np.linalg.solve(G, b - A @ u_ref)
        candidates.append(u_ref + A.T @ lam)
    ok = [u for u in candidates if feasible(u)]
    if not ok:
        return None
    return min(ok, key=lambda u: float((u - u_ref) @ (u - u_ref)))
