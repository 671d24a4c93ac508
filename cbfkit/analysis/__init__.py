"""Analysis of CBF-QP closed loops: equilibria, QP verification and symbolic derivations.

:mod:`cbfkit.analysis.equilibria`
    equilibria of CLF-CBF QP closed loops, their Jacobians and classification (paper A eqs. 29-51)
:mod:`cbfkit.analysis.qp_verification`
    checks of the closed-form CLF-CBF QP (:mod:`cbfkit.clf_cbf`): KKT residuals, duality
    certificates, random instance families, a cvxpy reference, active-set enumeration, sympy cases

The names of :mod:`cbfkit.analysis.equilibria` are also importable from ``cbfkit.analysis``;
import ``qp_verification`` by name (it loads cvxpy and sympy only when used).
"""
from .equilibria import (ClfCbfGains, GoalObstacleProblem, boundary_equilibria, boundary_tangent_curvature,
                         classify, ellipse_far_tip_stable, find_equilibria, flow, free_space_distance, jacobian,
                         locate_equilibria, predicted_boundary_eigenvalues, symbolic_far_tip,
                         symbolic_origin_jacobian)

__all__ = ["ClfCbfGains", "GoalObstacleProblem", "boundary_equilibria", "boundary_tangent_curvature", "classify",
           "ellipse_far_tip_stable", "find_equilibria", "flow", "free_space_distance", "jacobian",
           "locate_equilibria", "predicted_boundary_eigenvalues", "symbolic_far_tip", "symbolic_origin_jacobian"]
