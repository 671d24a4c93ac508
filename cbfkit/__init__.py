"""cbfkit: control barrier functions, CBF-QP safety filters and MPC with CBFs.

The package behind *cbfkit-book*. One module per concept:

``errors``        input validation and the package exceptions
``dynamics``      control-affine models (single/double integrator, unicycle, look-ahead point)
``barriers``      disk and ellipse barrier functions, Lie derivatives, inflation
``qp``            CBF-QP safety filter (closed form and cvxpy), robust rows
``kkt``           closed-form CLF-CBF QP (paper A eqs. 34-50), exposed as ``qp.clf_cbf_qp``
``analysis``      equilibria of CLF-CBF QP closed loops (paper A eqs. 29-51), table arithmetic
``sim``           closed-loop simulation of sampled controllers (RK4, zero-order hold)
``mpc``           paper B's MPC-DC / MPC-CBF exactly as published (reproduction mode)
``mpc_dcbf``      discrete-time CBF MPC with predicted obstacles, built once and warm-started
``hocbf``         higher-order CBF-QP for the double integrator, LQR nominal
``reachability``  Hamilton-Jacobi value functions (hj_reachability) and value-function filters
``wmr``           unicycle control through the look-ahead point with a CBF-QP filter, sampled-data margin
``multi_agent``   centralized CBF-QP for many unicycles (sparse OSQP), deployment checks
``planning``      RRT (own and OMPL) and path following
``ampc``          adaptive (re-linearised) MPC baseline
``metrics``       clearance, verdicts, step-response metrics
``scenarios``     frozen dataclasses stating every experiment, and the papers' printed tables
``plotting``      figures and animations
``experiments``   one module per ``python -m cbfkit reproduce NAME``, trajectory files (``output``)
``certify``       randomized safety campaign (``python -m cbfkit certify``), joblib or Dask
``claims``        the claims ledger of both papers (``claims.yaml``): verdicts, evidence, book page
"""
from .errors import CbfkitError, CbfkitWarning, InfeasibleError, SolverError

__version__ = "0.1.0"
__all__ = ["CbfkitError", "CbfkitWarning", "InfeasibleError", "SolverError", "__version__"]
