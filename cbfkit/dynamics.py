"""Control-affine models  x' = f(x) + g(x) u  used throughout the book.

Shapes: a state ``x`` is ``(n,)``, an input ``u`` is ``(m,)``; ``f(x)`` is ``(n,)`` and
``g(x)`` is ``(n, m)``. Positions are in metres, velocities in m/s, angles in rad.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from typing import TYPE_CHECKING, Callable

import numpy as np

from .errors import as_array, check_int, check_positive

if TYPE_CHECKING:
    from .scenes import RobotParams


@dataclass(frozen=True)
class ControlAffine:
    """A control-affine system ``x' = f(x) + g(x) u``.

    Attributes
    ----------
    name : str
    n, m : int
        State and input dimensions.
    f : callable ``(n,) -> (n,)``
    g : callable ``(n,) -> (n, m)``
    batched : bool
        True if ``f`` and ``g`` also accept a batch ``(N, n) -> (N, n), (N, n, m)``
        (used by :meth:`cbfkit.filters.SafetyFilter.batch`).
    linear : ``(F (n, n), G (n, m))`` or None
        Set when ``f(x) = F x`` and ``g(x) = G`` (a linear time-invariant system): a safety
        filter then evaluates its rows on Python floats without calling ``f`` and ``g``
        (checked against ``f``, ``g`` when the filter is built). None: unknown.

    Examples
    --------
    A planar double integrator, state ``(x, y, vx, vy)``, input ``(ax, ay)``:

    >>> import numpy as np
    >>> from cbfkit import ControlAffine
    >>> B = np.vstack([np.zeros((2, 2)), np.eye(2)])
    >>> cart = ControlAffine("cart", 4, 2, f=lambda x: np.r_[x[2:], 0.0, 0.0], g=lambda x: B)
    >>> cart(np.array([0.0, 0.0, 1.0, 2.0]), np.array([0.5, 0.0])).tolist()
    [1.0, 2.0, 0.5, 0.0]
    """

    name: str
    n: int
    m: int
    f: Callable[[np.ndarray], np.ndarray]
    g: Callable[[np.ndarray], np.ndarray]
    batched: bool = False
    linear: tuple[np.ndarray, np.ndarray] | None = field(default=None, compare=False)   # hashable system

    def __call__(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Vector field ``f(x) + g(x) u``, shape ``(n,)``."""
        return self.f(x) + self.g(x) @ u

    def check_state(self, x, name: str = "x") -> np.ndarray:
        """Validate a state: finite, shape ``(n,)``."""
        return as_array(name, x, (self.n,))


@dataclass(frozen=True)
class ZeroDrift:
    """``f(x) = 0`` in R^n: ``(n,) -> (n,)``, a batch ``(..., n) -> (..., n)`` (a module-level
    callable, so that systems and filters pickle)."""

    n: int

    def __call__(self, x) -> np.ndarray:
        return np.zeros(self.n) if np.ndim(x) == 1 else np.zeros(np.shape(x))


@dataclass(frozen=True)
class IdentityInput:
    """``g(x) = I_n``: ``(n,) -> (n, n)`` (a fresh array), a batch ``(..., n) -> (..., n, n)`` (a
    read-only broadcast view)."""

    n: int
    _eye: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        eye = np.eye(self.n)
        eye.flags.writeable = False
        object.__setattr__(self, "_eye", eye)

    def __call__(self, x) -> np.ndarray:
        return self._eye.copy() if np.ndim(x) == 1 else np.broadcast_to(self._eye, np.shape(x)[:-1] + (self.n, self.n))


@dataclass(frozen=True, eq=False)
class LinearDrift:
    """``f(x) = F x`` for a constant ``F (n, n)``."""

    F: np.ndarray

    def __call__(self, x) -> np.ndarray:
        return self.F @ x


@dataclass(frozen=True, eq=False)
class ConstantInput:
    """``g(x) = G`` (a fresh copy of the constant ``(n, m)`` matrix)."""

    G: np.ndarray

    def __call__(self, x) -> np.ndarray:
        return self.G.copy()


def single_integrator(n: int = 2) -> ControlAffine:
    """Single integrator ``p' = u`` in R^n (paper A eq. 2), ``n >= 1`` an integer."""
    n = check_int("n", n, 1)
    return ControlAffine(f"single_integrator_{n}d", n, n, ZeroDrift(n), IdentityInput(n), batched=True,
                         linear=(np.zeros((n, n)), np.eye(n)))


def double_integrator_matrices() -> tuple[np.ndarray, np.ndarray]:
    """Continuous 2-D double integrator, state ``(x, y, vx, vy)``, input ``(ax, ay)``.

    Returns ``A_c (4, 4)`` and ``B_c (4, 2)`` (paper B eqs. 1-2).
    """
    A = np.zeros((4, 4))
    A[0, 2] = A[1, 3] = 1.0
    B = np.zeros((4, 2))
    B[2, 0] = B[3, 1] = 1.0
    return A, B


def double_integrator() -> ControlAffine:
    """The 2-D double integrator as a :class:`ControlAffine` system."""
    A, B = double_integrator_matrices()
    return ControlAffine("double_integrator_2d", 4, 2, LinearDrift(A), ConstantInput(B), linear=(A.copy(), B.copy()))


def double_integrator_discrete(dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Zero-order-hold discretisation ``x_{k+1} = A_d x_k + B_d u_k``.

    ``[[A_d, B_d], [0, I]] = expm(dt [[A, B], [0, 0]])``: the matrix exponential that
    python-control's ``c2d(..., method="zoh")`` evaluates (through
    ``scipy.signal.cont2discrete``), computed here without importing python-control (3 s),
    with the same bits (``tests/test_core.py`` compares the two with ``==``). Not the closed
    form ``A_d = [[I, dt I], [0, I]]``, ``B_d = [[dt^2/2 I], [dt I]]``: ``expm`` differs from
    it in the last bit for some ``dt``. The exponential is evaluated once per ``dt`` in a
    process (each call returns fresh copies): its LU solve (``dgetrs`` inside
    ``scipy.linalg.expm``) hands work to scipy's OpenBLAS worker thread, which then spins
    for about 0.1 s of CPU, more than a whole real-time DCBF-MPC run.

    Parameters
    ----------
    dt : float
        Sampling time in s, > 0. For ``dt = 0.1`` this is paper B's ``A_d, B_d``.

    Returns
    -------
    A_d : ``(4, 4)``, B_d : ``(4, 2)``
    """
    A, B = _zoh_double_integrator(check_positive("dt", dt))
    return A.copy(), B.copy()


@lru_cache(maxsize=64)
def _zoh_double_integrator(dt: float) -> tuple[np.ndarray, np.ndarray]:
    """:func:`double_integrator_discrete`'s exponential for a checked ``dt`` (s), cached, read-only."""
    from scipy.linalg import expm

    A, B = double_integrator_matrices()
    em = np.zeros((6, 6))
    em[:4, :4], em[:4, 4:] = A, B
    ms = expm(dt * em)[:4, :]
    Ad, Bd = ms[:, :4].copy(), ms[:, 4:].copy()
    Ad.flags.writeable = Bd.flags.writeable = False
    return Ad, Bd


def unicycle() -> ControlAffine:
    """Unicycle (paper A eq. 1): state ``(X, Y, theta)``, input ``(v, omega)``.

    ``X' = v cos(theta)``, ``Y' = v sin(theta)``, ``theta' = omega``.
    """
    return ControlAffine("unicycle", 3, 2, ZeroDrift(3), unicycle_input_matrix)


def unicycle_input_matrix(x: np.ndarray) -> np.ndarray:
    """``g(x)`` of the unicycle, ``[[cos theta, 0], [sin theta, 0], [0, 1]]`` ``(3, 2)``."""
    c, s = np.cos(x[2]), np.sin(x[2])
    return np.array([[c, 0.0], [s, 0.0], [0.0, 1.0]])


def lookahead_point(state: np.ndarray, a: float) -> np.ndarray:
    """Look-ahead point ``p = (X + a cos(theta), Y + a sin(theta))`` (paper A eq. 17, corrected).

    The paper prints ``P_i = (X_i + a cos + Y_i + a sin)``: the middle ``+`` is a comma.

    Parameters
    ----------
    state : array ``(..., 3)``  unicycle states ``(X, Y, theta)``
    a : float  look-ahead distance in m, > 0
    """
    a = check_positive("a (look-ahead distance)", a)
    s = np.asarray(state, dtype=float)
    return np.stack([s[..., 0] + a * np.cos(s[..., 2]), s[..., 1] + a * np.sin(s[..., 2])], axis=-1)


def lookahead_jacobian(theta: float, a: float) -> np.ndarray:
    """``T(theta)`` with ``p' = T(theta) (v, omega)`` (paper A eq. 18), shape ``(2, 2)``."""
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -a * s], [s, a * c]])


def lookahead_inverse(theta: float, a: float) -> np.ndarray:
    """``T(theta)^{-1} = [[cos, sin], [-sin/a, cos/a]]`` (the matrix of paper A eq. 16).

    To apply it use :func:`unicycle_input_from_point_velocity` (the same entries, without a
    matrix product); its rows are the input-bound rows of :func:`input_bound_rows`.
    """
    a = check_positive("a (look-ahead distance)", a)
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, s], [-s / a, c / a]])


def unicycle_input_from_point_velocity(state, u_p, a: float) -> np.ndarray:
    """Map a desired look-ahead-point velocity ``u_p`` to ``(v, omega)`` (eq. 16, corrected).

    Paper A eq. 16 writes ``k(x^1 - X - a cos + x'^1)``, placing the reference velocity
    inside the gain. The exact inversion of eq. 18 is ``(v, omega) = T(theta)^{-1} u_p``
    with any point law ``u_p``, e.g. ``u_p = p_d' + k (p_d - p)``.

    This is THE conversion of the package (every controller that steers a unicycle through
    its look-ahead point calls it). It is evaluated entry by entry with the entries of
    :func:`lookahead_inverse`,

        v = cos(theta) u_x + sin(theta) u_y,   omega = (-sin(theta)/a) u_x + (cos(theta)/a) u_y,

    the rows of :func:`input_bound_rows`, so the applied ``(v, omega)`` is the value of the
    bound rows at ``u_p``; and without a matrix product, whose BLAS kernel may fuse a
    multiply-add and so change the last bit from one machine to another. One state is
    evaluated on Python floats (``math``; the controllers call this every period), a batch
    with numpy: the same operations, and the same bits (``tests/test_core.py`` compares).

    Parameters
    ----------
    state : ``(..., 3)`` unicycle states ``(X, Y, theta)`` (only ``theta``, rad, is used)
    u_p : ``(..., 2)`` look-ahead-point velocities (m/s)
    a : look-ahead distance (m, > 0)

    Returns
    -------
    ``(..., 2)``: ``(v, omega)`` in m/s and rad/s

    Examples
    --------
    >>> import numpy as np
    >>> unicycle_input_from_point_velocity(np.array([0.0, 0.0, np.pi / 2]), [0.0, 1.0], 0.5).round(12).tolist()
    [1.0, 0.0]
    """
    a = check_positive("a (look-ahead distance)", a)
    if np.ndim(state) == 1 and np.ndim(u_p) == 1:
        c, s = math.cos(float(state[2])), math.sin(float(state[2]))
        ux, uy = float(u_p[0]), float(u_p[1])
        return np.array([c * ux + s * uy, (-s / a) * ux + (c / a) * uy])
    th = np.asarray(state, dtype=float)[..., 2]
    u = np.asarray(u_p, dtype=float)
    c, s = np.cos(th), np.sin(th)
    return np.stack([c * u[..., 0] + s * u[..., 1], (-s / a) * u[..., 0] + (c / a) * u[..., 1]], axis=-1)


def point_velocity_from_unicycle_input(state, vw, a: float) -> np.ndarray:
    """The forward map of eq. 18, ``u_p = T(theta) (v, omega)``, entry by entry:
    ``(cos v - a sin omega, sin v + a cos omega)`` (m/s).

    Parameters
    ----------
    state : ``(..., 3)`` unicycle states (only ``theta``, rad, is used)
    vw : ``(..., 2)`` inputs ``(v, omega)`` (m/s, rad/s)
    a : look-ahead distance (m, > 0)

    Returns
    -------
    ``(..., 2)`` point velocities (m/s); :func:`lookahead_jacobian` is the matrix ``T(theta)``
    """
    a = check_positive("a (look-ahead distance)", a)
    th = np.asarray(state, dtype=float)[..., 2]
    u = np.asarray(vw, dtype=float)
    c, s = np.cos(th), np.sin(th)
    v, w = u[..., 0], u[..., 1]
    return np.stack([c * v - a * s * w, s * v + a * c * w], axis=-1)


def input_bound_rows(theta: float, robot: RobotParams) -> tuple[np.ndarray, np.ndarray]:
    """Rows ``A u_p >= b`` (``(4, 2)``, ``(4,)``) equivalent to the bounds on ``(v, omega)``.

    ``(v, omega) = T(theta)^{-1} u_p``; each bound ``v_min <= v <= v_max``,
    ``|omega| <= omega_max`` on a component of ``T^{-1} u_p`` is one linear inequality on
    ``u_p`` (rows: ``v``, ``-v``, ``omega``, ``-omega``).

    Parameters
    ----------
    theta : heading (rad)
    robot : :class:`cbfkit.scenes.RobotParams` (``lookahead``, ``v_min``, ``v_max``, ``omega_max``)
    """
    a = check_positive("a (look-ahead distance)", robot.lookahead)
    c, s = math.cos(float(theta)), math.sin(float(theta))
    ci, si = -s / a, c / a                                 # the rows of lookahead_inverse
    A = np.array([[c, s], [-c, -s], [ci, si], [-ci, -si]])
    b = np.array([robot.v_min, -robot.v_max, -robot.omega_max, -robot.omega_max])
    return A, b
