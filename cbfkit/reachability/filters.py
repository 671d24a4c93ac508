"""Safety filters built on value functions and on hand-made CBFs (chapter 4's controllers).
"""
from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from ..errors import as_array, check_positive
from ..sim import ControlStep
from ..status import OPTIMAL
from .hj import Model, ValueFunction


# --------------------------------------------------------------------------- safety filters on V
def least_restrictive_controller(vf: ValueFunction, model: Model, nominal: Callable, threshold: float = 0.05):
    """Least-restrictive switch: ``u = pi*(x)`` (eq. 24) when ``V(x) <= threshold``, else ``u_ref``.

    ``nominal(t, x) -> (m,)``. The ``ControlStep.h`` field carries ``[V(x)]``.
    """
    threshold = float(threshold)

    def ctrl(t, x):
        u_ref = np.clip(np.asarray(nominal(t, x), float), model.u_lo, model.u_hi)
        V = float(vf.value(x))
        u = model.optimal_safe_control(x, vf.gradient(x)) if V <= threshold else u_ref
        return ControlStep(u, u_ref, np.array([V]), OPTIMAL)
    return ctrl


def value_cbf_controller(vf: ValueFunction, model: Model, nominal: Callable, alpha: float = 1.0):
    """Value-function CBF-QP: ``min ||u - u_ref||^2`` s.t. ``D_xV . f(x, u) >= -alpha V(x)``, ``u in U``.

    The gradient comes from the grid by interpolation. A worst-case disturbance term
    ``-d_max ||D_xV G_d||_1`` is included when the model has one (it is zero here for ``d_max = 0``).
    Status ``"infeasible"`` when no input in the box satisfies the constraint.
    """
    alpha = check_positive("alpha", alpha)
    from ..qp import cbf_qp

    def ctrl(t, x):
        u_ref = np.clip(np.asarray(nominal(t, x), float), model.u_lo, model.u_hi)
        V = float(vf.value(x))
        p = vf.gradient(x)
        Lf = float(p @ model.system.f(x)) - model.d_max * _disturbance_gain(model, p)
        Lg = p @ model.system.g(x)
        b = -(Lf + alpha * V)
        if model.system.m == 1:
            res = cbf_qp(u_ref[:1], Lg[None, :1], np.array([b]), model.u_lo[:1], model.u_hi[:1],
                         method="enumerate")
            u, status = res.u, res.status
        else:
            res = cbf_qp(u_ref, Lg[None, :], np.array([b]), model.u_lo, model.u_hi)
            u, status = res.u, res.status
        return ControlStep(u, u_ref, np.array([V]), status)
    return ctrl


def _disturbance_gain(model: Model, p: np.ndarray) -> float:
    if model.d_max == 0:
        return 0.0
    if model.name == "double_integrator_1d":
        return abs(float(p[1]))
    if model.name == "dubins_car":
        return abs(float(p[0])) + abs(float(p[1]))
    return 0.0


def handmade_cbf_controller(model: Model, center, radius: float, nominal: Callable, alpha: float = 1.0):
    """Hand-made CBF-QP with ``h = ||p - c||^2 - r^2`` on the position ``p = (X, Y)``.

    Returns a controller whose status is ``"infeasible"`` when no input satisfies
    ``L_f h + L_g h u >= -alpha h`` (for the Dubins car ``L_g h = 0``, so this happens as soon as
    the drift alone violates it).
    """
    alpha = check_positive("alpha", alpha)
    radius = check_positive("radius", radius)
    c = as_array("center", center, (2,))
    from ..qp import cbf_qp

    def ctrl(t, x):
        u_ref = np.clip(np.asarray(nominal(t, x), float), model.u_lo, model.u_hi)
        d = x[:2] - c
        h = float(d @ d - radius ** 2)
        grad = np.zeros(model.system.n); grad[:2] = 2 * d
        Lf = float(grad @ model.system.f(x))
        Lg = grad @ model.system.g(x)
        if model.system.m == 1:
            res = cbf_qp(u_ref[:1], Lg[None, :1], np.array([-(Lf + alpha * h)]), model.u_lo[:1],
                         model.u_hi[:1], method="enumerate")
            u, status = res.u, res.status
        else:
            res = cbf_qp(u_ref, Lg[None, :], np.array([-(Lf + alpha * h)]), model.u_lo, model.u_hi)
            u, status = res.u, res.status
        return ControlStep(u, u_ref, np.array([h]), status)
    return ctrl


def heading_controller(goal, k: float = 2.0, w_max: float = 1.0) -> Callable:
    """Nominal law for a Dubins car: ``omega = clip(k * wrap(atan2(goal - p) - theta), +-w_max)``."""
    goal = as_array("goal", goal, (2,))
    k = check_positive("k", k)

    def nominal(t, x):
        bearing = np.arctan2(goal[1] - x[1], goal[0] - x[0])
        err = (bearing - x[2] + np.pi) % (2 * np.pi) - np.pi
        return np.array([np.clip(k * err, -w_max, w_max)])
    return nominal


def disk_signed_distance(states: np.ndarray, center: Sequence[float], radius: float) -> np.ndarray:
    """``l(x) = ||p - c|| - r`` for states ``(..., >=2)`` (m): the target function of eq. 20 for a disk."""
    p = np.asarray(states, dtype=float)[..., :2]
    return np.linalg.norm(p - np.asarray(center, float), axis=-1) - check_positive("radius", radius)
