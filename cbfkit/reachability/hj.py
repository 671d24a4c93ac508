"""Hamilton-Jacobi value functions (hj_reachability, JAX): models, solve_avoid, analytic values.

Paper A section 3.2 (eqs. 19-28, corrected in chapter 4). For the disturbed system
``x' = f(x, u, d)`` (eq. 19) and a safe set ``L = {l >= 0}`` (eq. 20), the value

    V(x, t) = min_{xi_d} max_{u(.)} min_{s in [t, 0]} l(x(s))            (eqs. 21-22)

(the disturbance plays a non-anticipative strategy ``xi_d[u]``) is the viscosity solution of
the HJI variational inequality

    0 = min{ l(x) - V(x, t),  D_t V + max_u min_d D_x V . f(x, u, d) },  V(x, 0) = l(x)   (eq. 23)

which :func:`solve_avoid` integrates backwards in time with ``hj_reachability`` (JAX): the
Hamiltonian term is the package's Lax-Friedrichs scheme and the ``min{l - V, .}`` part is the
value post-processor ``V <- min(V, l)`` applied after every time step.

Shapes: a grid of ``n`` dimensions has ``shape = (N_1, ..., N_n)``; grid values have that
shape; states are ``(..., n)``. Units are those of the model (m, m/s, rad, s).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..dynamics import ControlAffine
from ..errors import CbfkitError, check_positive
from .grid import GridSpec, interpolate, grid_gradient
from .._optional import require


ACCURACIES = ("low", "medium", "high", "very_high")


# --------------------------------------------------------------------------- JAX set-up
def configure_jax(x64: bool = True) -> str:
    """Use float64 in JAX (needed for grid-error claims below ~1e-6) on the CPU.

    Must be called before any JAX array is created. Returns the default float dtype name.
    """
    jax = require("jax", "reach")

    jax.config.update("jax_platforms", "cpu")
    jax.config.update("jax_enable_x64", bool(x64))
    jnp = require("jax.numpy", "reach")

    return str(jnp.zeros(()).dtype)


# --------------------------------------------------------------------------- models (HJ side)
def _hj_models():
    """Define the hj_reachability dynamics classes lazily (JAX is imported on first use)."""
    hj = require("hj_reachability", "reach")
    jnp = require("jax.numpy", "reach")

    class DoubleIntegratorHJ(hj.ControlAndDisturbanceAffineDynamics):
        """``x1' = x2, x2' = u + d``, ``|u| <= u_max``, ``|d| <= d_max`` (m, m/s, m/s^2)."""

        def __init__(self, u_max: float, d_max: float = 0.0):
            self.u_max, self.d_max = u_max, d_max
            super().__init__("max", "min", hj.sets.Box(jnp.array([-u_max]), jnp.array([u_max])),
                             hj.sets.Box(jnp.array([-d_max]), jnp.array([d_max])))

        def open_loop_dynamics(self, x, t):
            return jnp.array([x[1], 0.0])

        def control_jacobian(self, x, t):
            return jnp.array([[0.0], [1.0]])

        def disturbance_jacobian(self, x, t):
            return jnp.array([[0.0], [1.0]])

    class DubinsCarHJ(hj.ControlAndDisturbanceAffineDynamics):
        """Constant speed ``v``: ``X' = v cos th + d1, Y' = v sin th + d2, th' = omega``, ``|omega| <= w_max``."""

        def __init__(self, v: float, w_max: float, d_max: float = 0.0):
            self.v, self.w_max, self.d_max = v, w_max, d_max
            super().__init__("max", "min", hj.sets.Box(jnp.array([-w_max]), jnp.array([w_max])),
                             hj.sets.Box(jnp.array([-d_max, -d_max]), jnp.array([d_max, d_max])))

        def open_loop_dynamics(self, x, t):
            return jnp.array([self.v * jnp.cos(x[2]), self.v * jnp.sin(x[2]), 0.0])

        def control_jacobian(self, x, t):
            return jnp.array([[0.0], [0.0], [1.0]])

        def disturbance_jacobian(self, x, t):
            return jnp.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]])

    class UnicycleHJ(hj.ControlAndDisturbanceAffineDynamics):
        """Paper A eq. 1: ``X' = v cos th, Y' = v sin th, th' = omega``, ``v in [v_min, v_max]``, ``|omega| <= w_max``."""

        def __init__(self, v_min: float, v_max: float, w_max: float):
            self.v_min, self.v_max, self.w_max = v_min, v_max, w_max
            super().__init__("max", "min", hj.sets.Box(jnp.array([v_min, -w_max]), jnp.array([v_max, w_max])),
                             hj.sets.Box(jnp.zeros(1), jnp.zeros(1)))

        def open_loop_dynamics(self, x, t):
            return jnp.zeros(3)

        def control_jacobian(self, x, t):
            c, s = jnp.cos(x[2]), jnp.sin(x[2])
            return jnp.array([[c, 0.0], [s, 0.0], [0.0, 1.0]])

        def disturbance_jacobian(self, x, t):
            return jnp.zeros((3, 1))

    return DoubleIntegratorHJ, DubinsCarHJ, UnicycleHJ


@dataclass(frozen=True)
class Model:
    """A control-affine model with box inputs, in both numpy (simulation) and JAX (HJ) form.

    Attributes
    ----------
    name : str
    system : :class:`cbfkit.dynamics.ControlAffine`  disturbance-free numpy model
    u_lo, u_hi : ``(m,)``  input box (eq. 19's compact U)
    d_max : float  disturbance bound (box ``[-d_max, d_max]^q``); 0 = no disturbance
    hj_dynamics : the ``hj_reachability`` dynamics object
    """

    name: str
    system: ControlAffine
    u_lo: np.ndarray
    u_hi: np.ndarray
    d_max: float
    hj_dynamics: object = field(repr=False)

    def optimal_safe_control(self, x: np.ndarray, grad_V: np.ndarray) -> np.ndarray:
        """``argmax_{u in U} D_xV . g(x) u`` over the box (eq. 24; the drift and d do not depend on u)."""
        a = grad_V @ self.system.g(x)
        return np.where(a >= 0, self.u_hi, self.u_lo).astype(float)


def double_integrator_model(u_max: float = 1.0, d_max: float = 0.0) -> Model:
    """1-D double integrator ``x1' = x2, x2' = u (+ d)``, ``|u| <= u_max``, ``|d| <= d_max < u_max``."""
    u_max = check_positive("u_max", u_max)
    d_max = check_positive("d_max", d_max, allow_zero=True)
    if d_max >= u_max:
        raise CbfkitError(f"d_max must be in [0, u_max) = [0, {u_max}), got {d_max}")
    DI, _, _ = _hj_models()
    sys = ControlAffine("double_integrator_1d", 2, 1, lambda x: np.array([x[1], 0.0]),
                        lambda x: np.array([[0.0], [1.0]]))
    return Model("double_integrator_1d", sys, np.array([-u_max]), np.array([u_max]), d_max, DI(u_max, d_max))


def dubins_system(v: float) -> ControlAffine:
    """Constant-speed Dubins car ``(X, Y, theta)``, input ``omega``: ``f = (v cos, v sin, 0)``, ``g = e_3``."""
    v = check_positive("v", v)
    return ControlAffine("dubins_car", 3, 1, lambda x: np.array([v * np.cos(x[2]), v * np.sin(x[2]), 0.0]),
                         lambda x: np.array([[0.0], [0.0], [1.0]]))


def dubins_model(v: float = 1.0, w_max: float = 1.0, d_max: float = 0.0) -> Model:
    """Dubins car at speed ``v`` (m/s) with turn rate ``|omega| <= w_max`` (rad/s); turning radius ``v / w_max``."""
    v = check_positive("v", v)
    w_max = check_positive("w_max", w_max)
    d_max = check_positive("d_max", d_max, allow_zero=True)
    if d_max >= v:
        raise CbfkitError(f"d_max must be in [0, v) = [0, {v}), got {d_max}")
    _, DC, _ = _hj_models()
    return Model("dubins_car", dubins_system(v), np.array([-w_max]), np.array([w_max]), d_max, DC(v, w_max, d_max))


def unicycle_model(v_min: float = 0.0, v_max: float = 1.0, w_max: float = 1.0) -> Model:
    """Paper A's unicycle (eq. 1) with ``v in [v_min, v_max]`` (m/s), ``|omega| <= w_max`` (rad/s)."""
    from ..dynamics import unicycle

    w_max = check_positive("w_max", w_max)
    if not (np.isfinite(v_min) and np.isfinite(v_max)) or v_min > v_max:
        raise CbfkitError(f"need finite v_min <= v_max, got v_min={v_min!r}, v_max={v_max!r}")
    _, _, UN = _hj_models()
    return Model("unicycle", unicycle(), np.array([float(v_min), -w_max]), np.array([float(v_max), w_max]), 0.0,
                 UN(float(v_min), float(v_max), w_max))


# --------------------------------------------------------------------------- solving the HJI-VI
@dataclass(frozen=True)
class ValueFunction:
    """A converged (or finite-horizon) value ``V(x) = V(x, -horizon)`` on a grid.

    Attributes
    ----------
    spec : GridSpec
    values : ``spec.shape``  V at the nodes
    l : ``spec.shape``  the target function l (eq. 20) at the nodes
    grad : ``(*spec.shape, n)``  central-difference D_xV at the nodes
    horizon : float  s, the value is V(., -horizon)
    residual : float  ``max |V(., -horizon) - V(., -horizon + check_dt)|`` (convergence check)
    check_dt : float  s
    solve_time_s : float  wall-clock seconds of the solve (including JIT compilation on the first
        solve of a (grid, dynamics, accuracy, gamma) combination, see :func:`solve_avoid`)
    accuracy : str  hj_reachability scheme name
    dtype : str  float dtype used by JAX
    """

    spec: GridSpec
    values: np.ndarray = field(repr=False)
    l: np.ndarray = field(repr=False)
    grad: np.ndarray = field(repr=False)
    horizon: float
    residual: float
    check_dt: float
    solve_time_s: float
    accuracy: str
    dtype: str

    @property
    def nbytes(self) -> int:
        """Bytes of one value array on the grid (``prod(shape) * itemsize``)."""
        return int(self.values.nbytes)

    def value(self, x) -> np.ndarray:
        """``V(x)`` by multilinear interpolation, ``x (..., n)`` -> ``(...)``."""
        return interpolate(self.spec, self.values, x)

    def gradient(self, x) -> np.ndarray:
        """``D_xV(x)`` by interpolating the node gradients, ``(..., n)``."""
        return interpolate(self.spec, self.grad, x)

    def safe_fraction(self) -> float:
        """Fraction of grid nodes with ``V >= 0`` (the computed viability kernel)."""
        return float(np.mean(self.values >= 0))


def solve_avoid(model: Model, spec: GridSpec, l_values, horizon: float, *, accuracy: str = "medium",
                check_dt: float = 0.5, gamma: float = 0.0) -> ValueFunction:
    """Solve the HJI-VI (eq. 23) backwards from ``V(x, 0) = l(x)`` to ``t = -horizon``.

    Parameters
    ----------
    model : :class:`Model`  (control maximises, disturbance minimises)
    spec : GridSpec
    l_values : ``spec.shape``  l at the nodes (safe where >= 0), finite
    horizon : float  s, > 0 (long enough for the value to converge: check ``residual``)
    accuracy : ``"low"`` (first order upwind + Euler) | ``"medium"`` (ENO2 + RK2) | ``"high"`` | ``"very_high"``
    check_dt : float  s, in (0, horizon); the residual compares V at ``-horizon`` and ``-horizon + check_dt``
    gamma : float >= 0  CBVF discount (Choi et al. 2021): adds ``gamma * V`` to the Hamiltonian,
        i.e. solves ``0 = min{l - B, D_tB + max_u min_d D_xB . f + gamma B}``

    The jitted solver is compiled once per (grid, dynamics parameters, accuracy, gamma) and
    reused: a second call with another ``l_values``, ``horizon`` or ``check_dt`` (or a new
    :class:`Model` with the same parameters) does not recompile (:data:`AVOID_TRACES` counts
    the traces).
    """
    jnp = require("jax.numpy", "reach")

    horizon = check_positive("horizon", horizon)
    check_dt = check_positive("check_dt", check_dt)
    if check_dt >= horizon:
        raise CbfkitError(f"check_dt must be in (0, horizon) = (0, {horizon}), got {check_dt}")
    gamma = check_positive("gamma", gamma, allow_zero=True)
    if accuracy not in ACCURACIES:
        raise CbfkitError(f"accuracy must be one of {ACCURACIES}, got {accuracy!r}")
    l_np = np.asarray(l_values, dtype=float)
    if l_np.shape != spec.shape:
        raise CbfkitError(f"l_values must have the grid shape {spec.shape}, got {l_np.shape}")
    if not np.all(np.isfinite(l_np)):
        raise CbfkitError("l_values must be finite (no NaN or inf)")
    solve = _compiled_avoid(spec, model.hj_dynamics, accuracy, gamma)
    grid = spec.to_hj()
    l = jnp.asarray(l_np)
    times = jnp.array([0.0, -(horizon - check_dt), -horizon])
    t0 = time.perf_counter()
    out = solve(grid, l, times)
    out.block_until_ready()
    elapsed = time.perf_counter() - t0
    vals = np.asarray(out)
    if not np.all(np.isfinite(vals)):
        from ..errors import SolverError
        raise SolverError("hj_reachability returned non-finite values (check the grid and the CFL number)")
    V = vals[-1]
    return ValueFunction(spec, V, l_np, grid_gradient(spec, V), horizon,
                         float(np.max(np.abs(vals[-1] - vals[-2]))), check_dt, elapsed, accuracy, str(V.dtype))


# Traces of the avoid solver (one per compilation): read by the tests to show that a second
# solve on the same grid and dynamics reuses the compiled function.
AVOID_TRACES = [0]
_AVOID_CACHE: dict = {}


def _dynamics_key(dyn) -> tuple:
    """Hashable key of an hj dynamics object: its class name and its scalar parameters.

    The classes of :func:`_hj_models` are defined anew at each call, so objects with the same
    name and parameters (``u_max``, ``v``, ...) are the same dynamics. Any other object is
    keyed on its identity (it is kept alive by the cache, so the id is not reused).
    """
    cls = type(dyn)
    if cls.__module__ == __name__ and cls.__qualname__.startswith("_hj_models."):
        params = tuple(sorted((k, float(v)) for k, v in vars(dyn).items()
                              if isinstance(v, (int, float)) and not isinstance(v, bool)))
        return (cls.__qualname__, params)
    return ("object", id(dyn))


def _compiled_avoid(spec: GridSpec, dyn, accuracy: str, gamma: float):
    """The jitted ``(grid, l, times) -> values at times`` of eq. 23, cached per grid and dynamics.

    ``l`` enters the value post-processor ``V <- min(V, l)`` as a traced argument (not a
    closed-over constant), so one compilation serves every target function on the grid.
    """
    key = (spec.shape, spec.lo, spec.hi, spec.periodic_dims, _dynamics_key(dyn), accuracy, float(gamma))
    hit = _AVOID_CACHE.get(key)
    if hit is not None:
        return hit[0]
    hj = require("hj_reachability", "reach")
    jax = require("jax", "reach")
    jnp = require("jax.numpy", "reach")

    solver_dyn = _discounted(dyn, gamma) if gamma > 0 else dyn

    def avoid(grid, l, times):
        AVOID_TRACES[0] += 1
        settings = hj.SolverSettings.with_accuracy(
            accuracy, value_postprocessor=lambda t, v: jnp.minimum(v, l))   # the "min{l - V, .}" of eq. 23
        return hj.solve(settings, solver_dyn, grid, times, l, progress_bar=False)

    fn = jax.jit(avoid)
    _AVOID_CACHE[key] = (fn, dyn)
    return fn


def _discounted(dyn, gamma: float):
    """Wrap an hj dynamics object so its Hamiltonian gains ``+ gamma * value`` (CBVF)."""
    base_cls = type(dyn)

    class Discounted(base_cls):
        def hamiltonian(self, state, time, value, grad_value):
            return super().hamiltonian(state, time, value, grad_value) + gamma * value

    obj = Discounted.__new__(Discounted)
    obj.__dict__.update(dyn.__dict__)
    return obj


# --------------------------------------------------------------------------- closed forms
def double_integrator_value(x, x_wall: float, u_max: float, d_max: float = 0.0) -> np.ndarray:
    """Exact converged value for ``l = x_wall - x1``: ``V = x_wall - x1 - max(x2, 0)^2 / (2 (u_max - d_max))``.

    ``x`` is ``(..., 2)``; the zero level set is the braking curve.
    """
    x = np.asarray(x, dtype=float)
    a = u_max - d_max
    return x_wall - x[..., 0] - np.maximum(x[..., 1], 0.0) ** 2 / (2 * a)


def dubins_headon_escape_distance(r: float, turn_radius: float) -> float:
    """Distance from the disk centre at which a Dubins car heading straight at it can still escape.

    A full turn at radius ``R`` from distance ``d`` keeps the car on a circle whose closest point to
    the centre is at ``sqrt(d^2 + R^2) - R``; this is ``>= r`` iff ``d >= sqrt(r^2 + 2 r R)``.
    """
    r = check_positive("r", r)
    R = check_positive("turn_radius", turn_radius)
    return float(np.sqrt(r * r + 2 * r * R))
