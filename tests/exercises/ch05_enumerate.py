"""Chapter 5, coding exercise: the relaxed CLF-CBF QP by brute force."""
from itertools import combinations

import numpy as np


def clf_cbf_by_enumeration(LfV, LgV, gamma_V, Lfh, Lgh, alpha_h, p,
                           tol=1e-10):
    """The QP of eq. ch5-eq-qp by its KKT systems.

    ``min 1/2 ||u||^2 + 1/2 p delta^2`` subject to
    ``LfV + LgV u + gamma_V <= delta`` and ``Lfh + Lgh u + alpha_h >= 0``,
    written in ``z = (u, delta)`` as ``min 1/2 z^T H z`` s.t. ``G z <= g``.
    Solves the equality-constrained KKT system of every active set and
    returns the candidate that is primal feasible with non-negative
    multipliers (the KKT point, unique: the QP is strictly convex).

    Returns
    -------
    u : ``(m,)``; delta : float; active : tuple of active rows (0 CLF, 1 CBF);
    or ``None`` if no active set gives a KKT point (infeasible QP)
    """
    LgV, Lgh = np.asarray(LgV, float), np.asarray(Lgh, float)
    m = LgV.size
    H = np.diag(np.r_[np.ones(m), p])
    G = np.vstack([np.r_[LgV, -1.0], np.r_[-Lgh, 0.0]])
    g = np.array([-LfV - gamma_V, Lfh + alpha_h])
    scale = 1.0 + np.abs(g) + np.linalg.norm(G, axis=1)
    for k in range(3):
        for S in map(list, combinations(range(2), k)):
            K = np.block([[H, G[S].T], [G[S], np.zeros((k, k))]])
            rhs = np.r_[np.zeros(m + 1), g[S]]
            try:
                sol = np.linalg.solve(K, rhs)
            except np.linalg.LinAlgError:
                continue
            z, mu = sol[:m + 1], sol[m + 1:]
            if np.all(G @ z - g <= tol * scale) and np.all(mu >= -tol):
                return z[:m], float(z[m]), tuple(S)
    return None
