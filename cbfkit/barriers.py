"""Barrier functions: the :class:`Barrier` protocol, quadratic (disk, ellipse) barriers in the
plane and barriers given by any function ``h`` with its derivatives.

An obstacle is the set ``{p : h(p) < 0}`` with (paper A eq. 3, corrected)

    h(p) = (p - c)^T E (p - c) - rho^2,      E = E^T > 0,  rho > 0,

so the safe set is ``C = {h >= 0}`` and the boundary ``dP = {h = 0}``. A disk of radius r
is ``E = I, rho = r``. Paper A prints ``||x - p_j||^2 E_j - p_j^2``: the quadratic form is
``(x - p_j)^T E_j (x - p_j)`` and the level ``rho_j^2`` is not the centre ``p_j``.

Positions ``p`` have shape ``(..., 2)`` (batches allowed); values ``(...)``, gradients
``(..., 2)``; the Hessian ``2E`` is constant.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, ClassVar, Protocol, runtime_checkable

import numpy as np

from .errors import CbfkitError, as_array, check_positive


#: the outputs a barrier can act on (:attr:`Barrier.output`)
OUTPUTS = ("position", "state")


@runtime_checkable
class Barrier(Protocol):
    """What a safety filter needs of a barrier function ``h``: the safe set is ``{h >= 0}``.

    A barrier acts on an output ``y`` of the state ``x``, named by its attribute ``output``:

    * ``"position"``: ``y = position(x)``, the filter's position output (by default the first
      two state coordinates, ``(2,)``, in m); :class:`QuadraticBarrier`, :func:`disk` and
      :func:`ellipse` act on it;
    * ``"state"``: ``y = x``, the full state ``(n,)`` (:class:`FunctionBarrier`'s default).

    Its members:

    value(y) -> float
        ``h(y)``; negative in the unsafe set.
    grad(y) -> ``(d,)``
        ``dh/dy`` (``d`` the output's dimension).
    relative_degree : 1 or 2
        How many times ``h`` is differentiated along ``x' = f(x) + g(x) u`` before ``u``
        appears. 1: the filter's row is ``L_f h + L_g h u >= -alpha(h)``. 2 (``L_g h = 0``, e.g.
        a position barrier on a double integrator): the row of the high-order / exponential
        CBF, ``psi_1 = L_f h + alpha_1 h`` and ``L_f psi_1 + L_g psi_1 u >= -alpha(psi_1)``
        (Xiao & Belta 2019; Nguyen & Sreenath 2016).
    output : ``"position"`` or ``"state"``
        The output ``y`` that ``value``, ``grad`` and ``hess`` take (see above).
    hess(y) -> ``(d, d)``  (relative degree 2)
        ``d^2h/dy^2``; the filter then needs ``f(x) = F x`` linear (``system.linear``), for
        ``L_f^2 h = f^T H f + dh/dx F f`` and ``L_g L_f h = f^T H g + dh/dx F g``.
    lie2(x) -> ``(L_f h, L_f^2 h, L_g L_f h (m,))``  (relative degree 2, instead of ``hess``)
        The Lie derivatives at the state ``x`` on the filter's system, for a nonlinear ``f``.

    ``relative_degree`` and ``output`` are optional: an object with only ``value`` and
    ``grad`` is read as a relative-degree-1 barrier on the position (so any such object
    written before the protocol keeps working). :func:`cbfkit.filters.make_safety_filter` checks
    a barrier against its system when the filter is built (a declared relative degree that
    the system does not have is a :class:`~cbfkit.errors.CbfkitError` naming ``barriers[j]``).

    Examples
    --------
    >>> import cbfkit
    >>> isinstance(cbfkit.disk((0.0, 0.0), 1.0), cbfkit.Barrier)
    True
    >>> cbfkit.disk((0.0, 0.0), 1.0, relative_degree=2).relative_degree
    2
    """

    def value(self, y) -> float: ...

    def grad(self, y) -> np.ndarray: ...


@dataclass(frozen=True)
class QuadraticBarrier:
    """``h(p) = (p - c)^T E (p - c) - rho^2`` (an ellipse; a disk when ``E = I``) on the position
    output: a :class:`Barrier` of the declared ``relative_degree`` (1, or 2 for a position on a
    double integrator)."""

    center: tuple[float, float]
    E: tuple[tuple[float, float], tuple[float, float]]
    rho: float
    relative_degree: int = 1
    output: ClassVar[str] = "position"

    def __post_init__(self):
        c = as_array("center", self.center, (2,))
        E = as_array("E", self.E, (2, 2))
        if not np.allclose(E, E.T, rtol=0, atol=1e-12):
            raise CbfkitError(f"E must be symmetric, got {E.tolist()}")
        if np.linalg.eigvalsh(E).min() <= 0:
            raise CbfkitError(f"E must be positive definite (eigenvalues > 0), got {E.tolist()}")
        rho = check_positive("rho", self.rho)
        if not np.isfinite(rho * rho):
            raise CbfkitError(f"rho (a disk's radius) must be below 1e154 (h uses rho^2, which must be finite), "
                              f"got {self.rho!r}")
        object.__setattr__(self, "relative_degree", check_relative_degree(self.relative_degree))
        object.__setattr__(self, "center", tuple(map(float, c)))
        object.__setattr__(self, "E", tuple(map(tuple, E.tolist())))
        object.__setattr__(self, "rho", rho)

    @property
    def c(self) -> np.ndarray:
        return np.array(self.center)

    @property
    def Em(self) -> np.ndarray:
        return np.array(self.E)

    @property
    def semi_axes(self) -> np.ndarray:
        """Semi-axis lengths in m, ``rho / sqrt(eig(E))``, ascending eigenvalue order."""
        return self.rho / np.sqrt(np.linalg.eigvalsh(self.Em))

    def value(self, p) -> np.ndarray:
        """``h(p)`` in m^2 (for a disk); shape ``p.shape[:-1]``."""
        d = _points(p) - self.c
        return np.einsum("...i,ij,...j->...", d, self.Em, d) - self.rho**2

    def grad(self, p) -> np.ndarray:
        """``dh/dp = 2 E (p - c)``, shape ``(..., 2)``."""
        d = _points(p) - self.c
        return 2.0 * d @ self.Em.T

    def hess(self, p=None) -> np.ndarray:
        """``d^2h/dp^2 = 2E``, shape ``(2, 2)``."""
        return 2.0 * self.Em

    def inflate(self, r: float) -> "QuadraticBarrier":
        """A barrier whose unsafe set contains this one grown by a robot of radius ``r`` (m).

        For a disk this is exact (radius ``rho + r``). For an ellipse the obvious choice,
        semi-axes ``a + r, b + r``, is *not* conservative (its support function is smaller
        than ``h_E(u) + r`` in oblique directions); scaling both semi-axes by
        ``1 + r / a_min`` is, because every support value is at least ``a_min``.
        """
        r = check_positive("r (robot radius)", r, allow_zero=True)
        if self.is_disk:
            return QuadraticBarrier(self.center, self.E, self.rho + r * np.sqrt(self.E[0][0]), self.relative_degree)
        scale = 1.0 + r / float(self.semi_axes.min())
        return QuadraticBarrier(self.center, self.E, self.rho * scale, self.relative_degree)

    @property
    def is_disk(self) -> bool:
        """True for a circle, ``E = e I`` up to round-off (relative 1e-12): the disk formulas
        of :meth:`inflate` and :meth:`distance_lower_bound` are exact only then (a looser
        test made a slightly elliptic obstacle's inflation non-conservative)."""
        E = self.Em
        tol = 1e-12 * abs(E[0, 0])
        return bool(abs(E[0, 1]) <= tol and abs(E[0, 0] - E[1, 1]) <= tol)

    def distance_lower_bound(self, p) -> np.ndarray:
        """Euclidean clearance (m) for a disk; for an ellipse, a lower bound from ``h``.

        For a disk ``||p - c|| - rho``. For an ellipse ``sqrt((p-c)^T E (p-c))/sqrt(lambda_max) - a_min``
        is a lower bound on the true distance outside and negative inside.
        """
        d = np.asarray(p, dtype=float) - self.c
        q = np.sqrt(np.maximum(np.einsum("...i,ij,...j->...", d, self.Em, d), 0.0))
        if self.is_disk:
            return q / np.sqrt(self.E[0][0]) - self.rho / np.sqrt(self.E[0][0])
        lam_max = np.linalg.eigvalsh(self.Em).max()
        return (q - self.rho) / np.sqrt(lam_max)


def check_relative_degree(value, name: str = "relative_degree") -> int:
    """``value`` as an int if it is the integer 1 or 2 (the relative degrees a filter builds rows
    for); a float such as ``2.0`` is refused like a bool."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value not in (1, 2):
        integer = isinstance(value, (int, np.integer)) and not isinstance(value, bool)
        raise CbfkitError(f"{name} must be 1 or 2, got {value!r}"
                          + ("" if integer else f" (a {type(value).__name__}, not an integer)"))
    return int(value)


@dataclass(frozen=True)
class FunctionBarrier:
    """A :class:`Barrier` given by functions: ``h`` on the full state (or on the position output),
    and optionally its gradient, and for relative degree 2 its Hessian or its Lie derivatives;
    what is not given is derived by automatic differentiation (JAX, :mod:`cbfkit.autodiff`).

    The fields are the protocol's methods: ``b.value(y)`` calls the function given as
    ``value``, and so on.

    Pickling: a barrier (and a filter holding it) pickles when its functions do: module-level
    functions or instances of module-level classes. One built from lambdas or nested functions
    does not pickle with :mod:`pickle` (``multiprocessing``, ``concurrent.futures``); Dask and
    joblib send it with cloudpickle, which does (``tests/test_pickle.py``).

    Parameters
    ----------
    value : ``y -> float``  ``h(y)``
    grad : ``y -> (d,)``, optional  ``dh/dy``
    relative_degree : 1 or 2
    output : ``"state"`` (default, ``y = x``) or ``"position"``
    hess : ``y -> (d, d)``, optional  ``d^2h/dy^2`` (relative degree 2, linear ``f``)
    lie2 : ``x -> (L_f h, L_f^2 h, L_g L_f h)``, optional  (relative degree 2, any ``f``;
        used instead of ``hess`` when both are given)
    time_varying : bool
        True for a barrier ``h(t, y)`` (``t`` in s): ``value``, ``grad`` and ``dt`` then take
        ``(t, y)``, and the filter's row is ``dh/dt + L_f h + L_g h u >= -alpha(h)`` (relative
        degree 1); the filter is called as ``filt(x, u_ref, t=t)``.
    dt : ``(t, y) -> float``, optional  ``dh/dt`` (time-varying only; derived by JAX if omitted)

    Notes
    -----
    Derivatives by automatic differentiation: with ``grad`` omitted, ``h`` must be written with
    ``jax.numpy``; ``value`` and ``grad`` (and, for relative degree 2 without ``lie2``, ``hess``)
    become :class:`cbfkit.autodiff.AutoDerivative` objects (``h`` and its derivatives compiled
    once per barrier, run in float64; the user's ``h`` is their ``fn``). A barrier of relative
    degree 2 on a nonlinear system gets its Lie derivatives by JAX when the filter is built
    (:class:`cbfkit.autodiff.AutoLie2`; the system's ``f``, ``g`` then in ``jax.numpy`` too).
    Hand-written derivatives are used as given (the fast path); given both, a filter built
    while JAX is imported states in :attr:`cbfkit.filters.SafetyFilter.derivative_check`
    whether ``grad`` agrees with JAX's gradient of ``h`` at its probe states. Without JAX, a
    missing ``grad`` is a :class:`~cbfkit.errors.CbfkitError` saying
    ``pip install 'cbfkit-book[ad]'``.

    Examples
    --------
    A speed limit ``|v| <= 1`` m/s on the double integrator ``(x, y, vx, vy)``:
    ``h = 1 - vx^2 - vy^2`` has relative degree 1 (the input is the acceleration).

    >>> import numpy as np
    >>> import cbfkit
    >>> slow = cbfkit.FunctionBarrier(value=lambda x: 1.0 - x[2] ** 2 - x[3] ** 2,
    ...                               grad=lambda x: np.array([0.0, 0.0, -2 * x[2], -2 * x[3]]))
    >>> filt = cbfkit.make_safety_filter(cbfkit.double_integrator(), [slow], alpha=1.0)
    >>> res, h = filt(np.array([0.0, 0.0, 0.9, 0.0]), np.array([1.0, 0.0]))
    >>> res.status, round(float(res.u[0]), 6), h.tolist()
    ('optimal', 0.105556, [0.18999999999999995])
    """

    value: Callable
    grad: Callable | None = None
    relative_degree: int = 1
    output: str = "state"
    hess: Callable | None = None
    lie2: Callable | None = None
    time_varying: bool = False
    dt: Callable | None = None

    def __post_init__(self):
        if not callable(self.value):
            raise CbfkitError(f"value must be a callable y -> h(y), got {self.value!r}")
        for name in ("grad", "hess", "lie2", "dt"):
            v = getattr(self, name)
            if v is not None and not callable(v):
                raise CbfkitError(f"{name} must be a callable or None, got {v!r}")
        object.__setattr__(self, "relative_degree", check_relative_degree(self.relative_degree))
        if self.output not in OUTPUTS:
            raise CbfkitError(f"output must be one of {OUTPUTS}, got {self.output!r}")
        if not isinstance(self.time_varying, bool):
            raise CbfkitError(f"time_varying must be True or False, got {self.time_varying!r}")
        tv = self.time_varying
        if tv and self.relative_degree != 1:
            raise CbfkitError(f"a time-varying barrier must have relative_degree 1, got {self.relative_degree}")
        if self.dt is not None and not tv:
            raise CbfkitError("dt (dh/dt) is for a time-varying barrier: give time_varying=True")
        missing = [name for name, need in (("grad", True), ("hess", self.relative_degree == 2 and self.lie2 is None),
                                           ("dt", tv)) if need and getattr(self, name) is None]
        if missing:
            from .autodiff import AutoDerivative, jax_module

            jax_module()                                  # a CbfkitError naming the extra if JAX is absent
            h = user_function(self.value)
            for name in missing:
                object.__setattr__(self, name, AutoDerivative(h, name, tv))
            if not isinstance(self.value, AutoDerivative):
                object.__setattr__(self, "value", AutoDerivative(h, "value", tv))     # h in float64


def user_function(fn: Callable) -> Callable:
    """The user's function behind ``fn``: ``fn.fn`` for a :class:`cbfkit.autodiff.AutoDerivative`
    (the value of a barrier derived by JAX), else ``fn`` itself."""
    from .autodiff import AutoDerivative

    return fn.fn if isinstance(fn, AutoDerivative) else fn


def _points(p) -> np.ndarray:
    """``p`` as a float array of planar points, shape ``(..., 2)``."""
    try:
        p = np.asarray(p, dtype=float)
    except (TypeError, ValueError):
        raise CbfkitError(f"p must be a numeric array of planar points, got {p!r}") from None
    if p.ndim == 0 or p.shape[-1] != 2:
        raise CbfkitError(f"p must be a point or an array of points of shape (..., 2), got shape {p.shape}")
    return p


@dataclass(frozen=True)
class MovingDiskBarrier:
    """A disk of ``radius`` (m) whose centre moves, ``c(t)`` (m; ``t`` in s): the time-varying
    barrier ``h(t, p) = |p - c(t)|^2 - r^2`` on the position output, with
    ``dh/dt = -2 (p - c(t)) . c'(t)`` (a :class:`Barrier` with ``time_varying = True``; its
    methods take ``(t, p)``). Built by :func:`moving_disk`.

    Attributes
    ----------
    center : ``t -> (2,)`` (m)
    radius : float > 0 (m)
    velocity : ``t -> (2,)`` (m/s), ``c'(t)``; None: derived from ``center`` by JAX (``center``
        then written with ``jax.numpy``), compiled once, float64
    """

    center: Callable
    radius: float
    velocity: Callable | None = None
    relative_degree: ClassVar[int] = 1
    output: ClassVar[str] = "position"
    time_varying: ClassVar[bool] = True

    def __post_init__(self):
        if not callable(self.center):
            raise CbfkitError(f"center must be a callable t -> (2,) (the centre in m at time t in s), got {self.center!r}")
        if self.velocity is not None and not callable(self.velocity):
            raise CbfkitError(f"velocity must be a callable t -> (2,) (m/s) or None, got {self.velocity!r}")
        object.__setattr__(self, "radius", check_positive("radius", self.radius))
        if self.velocity is None:
            from .autodiff import AutoDerivative, jax_module

            jax_module()
            c = user_function(self.center)
            object.__setattr__(self, "center", AutoDerivative(c, "value"))
            object.__setattr__(self, "velocity", AutoDerivative(c, "ddt"))

    def value(self, t, p) -> float:
        """``h(t, p)`` (m^2)."""
        d = np.asarray(p, dtype=float) - np.asarray(self.center(t), dtype=float)
        return float(d @ d) - self.radius ** 2

    def grad(self, t, p) -> np.ndarray:
        """``dh/dp = 2 (p - c(t))``, shape ``(2,)``."""
        return 2.0 * (np.asarray(p, dtype=float) - np.asarray(self.center(t), dtype=float))

    def dt(self, t, p) -> float:
        """``dh/dt = -2 (p - c(t)) . c'(t)`` (m^2/s)."""
        d = np.asarray(p, dtype=float) - np.asarray(self.center(t), dtype=float)
        return -2.0 * float(d @ np.asarray(self.velocity(t), dtype=float))


def moving_disk(center: Callable, radius: float, velocity: Callable | None = None) -> MovingDiskBarrier:
    """A moving disk obstacle (a pedestrian, another robot): centre ``center(t)`` (m, ``t`` in s),
    ``radius`` (m), velocity ``velocity(t)`` (m/s; derived by JAX from ``center`` when omitted).
    See :class:`MovingDiskBarrier`.

    Examples
    --------
    >>> import numpy as np
    >>> from cbfkit import moving_disk
    >>> walker = moving_disk(lambda t: np.array([1.0, -1.0 + 0.5 * t]), 0.3,
    ...                      velocity=lambda t: np.array([0.0, 0.5]))
    >>> walker.value(2.0, (1.0, -1.0)), walker.dt(2.0, (1.0, -1.0))   # walking away: dh/dt > 0
    (0.91, 1.0)
    """
    return MovingDiskBarrier(center, radius, velocity)


def disk(center, radius: float, *, relative_degree: int = 1) -> QuadraticBarrier:
    """Disk obstacle of ``radius`` (m) at ``center`` (m): ``h = ||p - c||^2 - r^2``
    (``relative_degree``: see :class:`Barrier`).

    Examples
    --------
    >>> from cbfkit import disk
    >>> obstacle = disk((1.0, 0.0), 0.5)
    >>> float(obstacle.value((0.0, 0.0))), obstacle.grad((0.0, 0.0)).tolist()
    (0.75, [-2.0, 0.0])
    """
    radius = check_positive("radius", radius)
    return QuadraticBarrier(tuple(center), ((1.0, 0.0), (0.0, 1.0)), radius, relative_degree)


def ellipse(center, semi_axes, angle: float = 0.0, *, relative_degree: int = 1) -> QuadraticBarrier:
    """Ellipse with semi-axes ``(a, b)`` (m) rotated by ``angle`` (rad), written with ``rho = 1``
    (``relative_degree``: see :class:`Barrier`).

    Examples
    --------
    >>> from cbfkit import ellipse
    >>> wall = ellipse((0.0, 0.0), (2.0, 0.5))
    >>> float(wall.value((2.0, 0.0))), float(wall.value((0.0, 1.0))), wall.semi_axes.tolist()
    (0.0, 3.0, [2.0, 0.5])
    """
    ab = as_array("semi_axes", semi_axes, (2,))
    for i, s in enumerate(ab):
        check_positive(f"semi_axes[{i}]", s)
    angle = as_array("angle", angle, ())
    R = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    E = R @ np.diag(1.0 / ab**2) @ R.T
    E = 0.5 * (E + E.T)
    return QuadraticBarrier(tuple(center), tuple(map(tuple, E.tolist())), 1.0, relative_degree)


def lie_derivatives(grad_h: np.ndarray, f: np.ndarray, g: np.ndarray) -> tuple[float, np.ndarray]:
    """``L_f h = dh/dx . f`` and ``L_g h = dh/dx . g``.

    Parameters
    ----------
    grad_h : ``(n,)``  gradient of h with respect to the full state
    f : ``(n,)``, g : ``(n, m)``

    Returns
    -------
    (float, ``(m,)``)
    """
    grad_h = np.asarray(grad_h, dtype=float)
    return float(grad_h @ f), grad_h @ np.asarray(g, dtype=float)


def check_start_safe(barriers, p, *, name: str = "start", role: str = "start") -> None:
    """Raise :class:`CbfkitError` if position ``p`` lies inside (or on) any obstacle
    (``role`` names what ``p`` is in the message: ``"start"`` or ``"goal"``)."""
    for j, b in enumerate(barriers):
        hv = float(b.value(p))
        if hv <= 0:
            raise CbfkitError(
                f"{name} ({', '.join(f'{v:.4g}' for v in np.asarray(p, float))}) is inside obstacle {j} "
                f"(h = {hv:.4g} <= 0); the {role} must satisfy h > 0 for every obstacle")
