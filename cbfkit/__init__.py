"""cbfkit: control barrier functions, CBF-QP safety filters and MPC with CBFs.

The package behind *cbfkit-book* (distribution name ``cbfkit-book``; not the CBFKit toolbox
``bardhh/cbfkit``, which is also imported as ``cbfkit``). The names below are the stable
top-level API: importing ``cbfkit`` loads only numpy and these small modules (no casadi,
jax, cvxpy or matplotlib). ``pip install cbfkit-book`` brings numpy, scipy and DAQP only, all
the top-level API needs (the closed form and DAQP); cvxpy, CasADi, JAX, MuJoCo, matplotlib
and the rest are extras (``pip install 'cbfkit-book[cvxpy]'``, ``[mpc]``, ``[ad]``, ``[reach]``,
``[physics]``, ``[plot]``, ...), and a path that needs a missing one raises
:class:`MissingExtraError` naming it.

=========================  ==============================================================
systems                    :class:`ControlAffine`, :func:`single_integrator`,
                           :func:`double_integrator`, :func:`unicycle`
barriers                   :class:`Barrier` (the protocol), :class:`QuadraticBarrier`, :func:`disk`,
                           :func:`ellipse`, :class:`FunctionBarrier`, :func:`moving_disk`
safety filters             :func:`cbf_qp`, :func:`make_safety_filter`, :class:`SafetyFilter`,
                           :class:`FilterResult`, :func:`clf_cbf_qp`
simulation                 :func:`simulate`, :func:`filtered_controller`, :class:`Trajectory`,
                           :class:`ControlStep`
errors                     :class:`CbfkitError`, :class:`CbfkitWarning`,
                           :class:`InfeasibleError`, :class:`SolverError`,
                           :class:`MissingExtraError`
=========================  ==============================================================

A point robot ``p' = u`` heading for a disk of radius 0.5 m centred 1 m ahead: the filter
keeps ``h = ||p - c||^2 - r^2`` non-negative by cutting the nominal speed to 0.375 m/s.

>>> import numpy as np
>>> import cbfkit
>>> robot = cbfkit.single_integrator(2)
>>> filt = cbfkit.make_safety_filter(robot, [cbfkit.disk((1.0, 0.0), 0.5)], alpha=1.0)
>>> res, h = filt(np.zeros(2), np.array([1.0, 0.0]))
>>> res.status, res.u.tolist(), h.tolist()
('optimal', [0.375, 0.0], [0.75])

The same filter in closed loop for 5 s (control period 0.05 s):

>>> run = cbfkit.simulate(robot, cbfkit.filtered_controller(filt, lambda t, x: np.array([1.0, 0.0])),
...                       np.zeros(2), 5.0, 0.05)
>>> run.status, run.steps, bool(run.min_h >= 0)
('completed', 100, True)

Every other concept has its own module or subpackage (import it by name, e.g.
``from cbfkit.mpc import dcbf``):

``errors``        input validation and the package exceptions
``status``        the one status vocabulary of solves and runs
``dynamics``      control-affine models (single/double integrator, unicycle, look-ahead point and
                  the one (v, omega) <-> point-velocity conversion with its input-bound rows)
``barriers``      the Barrier protocol, disk/ellipse and function barriers, Lie derivatives, inflation
``qp``            the CBF-QP (``cbf_qp``: closed form, enumeration, DAQP and cvxpy back ends), row checks
``filters``       safety filters built once and called per state (relative degree 1 and 2), batched
``clf_cbf``       closed-form CLF-CBF QP (paper A eqs. 34-50)
``sim``           closed-loop simulation of sampled controllers (RK4, zero-order hold), ``Trajectory``
``hocbf``         higher-order CBF-QP for the double integrator with moving discs, LQR nominal
``wmr``           unicycle control through the look-ahead point with a CBF-QP filter, sampled-data margin
``multi_agent``   centralized CBF-QP for many unicycles (DAQP / sparse OSQP), deployment checks
``planning``      RRT (own and OMPL) and path following
``mpc``           ``mpc.dcbf``: discrete-time CBF MPC with predicted obstacles (built once, warm-started,
                  a real-time path); ``mpc.adaptive``: adaptive (re-linearised) MPC baseline
``reachability``  ``grid``, ``hj`` (Hamilton-Jacobi value functions, hj_reachability) and ``filters``
``analysis``      ``equilibria`` of CLF-CBF QP closed loops (paper A eqs. 29-51) and
                  ``qp_verification`` (KKT residuals, certificates, a cvxpy reference, sympy cases)
``metrics``       clearance, verdicts, step-response metrics
``scenes``        robots, obstacles and tasks as frozen dataclasses (look-ahead unicycle, disc scenes)
``tables``        result tables (MyST/HTML and plain text)
``plotting``      figures and animations
``certify``       randomized safety campaign (``python -m cbfkit certify``), joblib or Dask

The reproduction layer, :mod:`cbfkit.papers`, builds the papers' and chapters' instances from
these (one subpackage per paper, named after its bib key: ``lian2024``, ``amertet2025``; and
``chapters``), holds the experiments ``python -m cbfkit reproduce NAME`` runs and the claims
ledger of both papers (:mod:`cbfkit.papers.claims`, ``python -m cbfkit claims``). It imports
the library; no library module imports it (``tests/test_layers.py``).
"""
from .barriers import Barrier, FunctionBarrier, QuadraticBarrier, disk, ellipse, moving_disk
from .dynamics import ControlAffine, double_integrator, single_integrator, unicycle
from .errors import CbfkitError, CbfkitWarning, InfeasibleError, MissingExtraError, SolverError
from .clf_cbf import clf_cbf_qp
from .filters import SafetyFilter, make_safety_filter
from .qp import FilterResult, cbf_qp
from .sim import ControlStep, Trajectory, filtered_controller, simulate

__version__ = "0.1.0"
__all__ = [
    # systems
    "ControlAffine", "single_integrator", "double_integrator", "unicycle",
    # barriers
    "Barrier", "QuadraticBarrier", "disk", "ellipse", "FunctionBarrier", "moving_disk",
    # safety filters
    "cbf_qp", "make_safety_filter", "SafetyFilter", "FilterResult", "clf_cbf_qp",
    # simulation
    "simulate", "filtered_controller", "Trajectory", "ControlStep",
    # errors
    "CbfkitError", "CbfkitWarning", "InfeasibleError", "SolverError", "MissingExtraError",
    "__version__",
]
