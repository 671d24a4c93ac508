"""Chapter 6, coding exercise: when does an ellipse's far tip turn stable?"""
import numpy as np

from cbfkit.analysis import ClfCbfGains, GoalObstacleProblem, classify, jacobian
from cbfkit.barriers import ellipse


def far_tip_kind(a, b, d, gains=ClfCbfGains()):
    """Type of the far-tip equilibrium ``(d + a, 0)``, numerically.

    Goal at the origin; axis-aligned ellipse centred at ``(d, 0)``, semi-axis
    ``a`` along the goal-centre line and ``b`` across it (m). Returns
    :func:`cbfkit.analysis.classify` of the eigenvalues of the
    finite-difference Jacobian of the closed-loop field at the tip.
    """
    problem = GoalObstacleProblem(ellipse((d, 0.0), (a, b)), gains)
    J = jacobian(problem.field, np.array([d + a, 0.0]), eps=1e-7 * d)
    return classify(np.linalg.eigvals(J))


def critical_aspect_ratio(a, d, gains=ClfCbfGains(), lo=0.2, hi=20.0,
                          rtol=1e-6):
    """The ``b / a`` at which the far tip turns from saddle to stable node.

    Bisection on :func:`far_tip_kind` between ``lo`` (a saddle) and ``hi``
    (a stable node).
    """
    assert far_tip_kind(a, lo * a, d, gains) == "saddle"
    assert far_tip_kind(a, hi * a, d, gains) == "stable node"
    while hi - lo > rtol * hi:
        mid = 0.5 * (lo + hi)
        if far_tip_kind(a, mid * a, d, gains) == "stable node":
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)
