"""Derivatives of barriers and Lie derivatives by automatic differentiation (JAX, the optional
extra ``ad``: ``pip install 'cbfkit-book[ad]'``).

A barrier given by its value alone, ``FunctionBarrier(value=h)`` with ``h`` written with
``jax.numpy``, gets its gradient (and for relative degree 2 its Hessian) from
:class:`AutoDerivative`; a barrier of relative degree 2 on a nonlinear system gets its Lie
derivatives from :class:`AutoLie2` (``jax.jvp`` of ``h`` along ``f``, then ``jax.grad`` of
``L_f h``), which traces the system's ``f`` and ``g`` too (they must then be written with
``jax.numpy``). JAX is imported only when such a derivative is built; without JAX that is a
:class:`~cbfkit.errors.CbfkitError` saying how to install it.

Precision and global state: every function here is traced, compiled (``jax.jit``, once per
object, on its first call) and called inside ``jax.enable_x64(True)``, a context manager that
switches JAX to float64 for the calls made within it (in the calling thread) and restores the
previous setting on exit; ``jax.config``'s global ``jax_enable_x64`` is never written, so a
user's own JAX code keeps its float32 default. Inputs are converted to float64 numpy arrays and
results returned as numpy floats / arrays.

Pickling: the objects keep the user's functions and drop the compiled ones (rebuilt on the
first call after unpickling), so they pickle when the user's functions do (module-level).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .errors import CbfkitError

#: how to get JAX (the extra of pyproject.toml)
INSTALL_HINT = "pip install 'cbfkit-book[ad]'"

#: the derivative kinds of :class:`AutoDerivative`
KINDS = ("value", "grad", "hess", "dt", "ddt")


def jax_module():
    """``jax`` (imported on first use), or a :class:`~cbfkit.errors.MissingExtraError` (a
    :class:`CbfkitError`) naming the extra to install (:func:`cbfkit._optional.require`)."""
    from ._optional import require

    return require("jax", "ad", "a barrier without hand-written derivatives (grad, hess or lie2)")


class _Compiled:
    """A compiled function cached on its (frozen) owner, dropped when the owner is pickled."""

    def __getstate__(self):
        return {k: v for k, v in self.__dict__.items() if k != "_fn"}

    def _call(self, *args):
        jax = jax_module()
        with jax.enable_x64(True):
            fn = self.__dict__.get("_fn")
            if fn is None:
                fn = self._build(jax)
                object.__setattr__(self, "_fn", fn)
            return fn(*(np.asarray(a, dtype=float) for a in args))


@dataclass(frozen=True)
class AutoDerivative(_Compiled):
    """``h`` or one of its derivatives, by JAX: a callable of ``y`` (``time_varying = False``) or of
    ``(t, y)`` (``time_varying = True``).

    Attributes
    ----------
    fn : ``y -> h(y)`` or ``(t, y) -> h(t, y)``, written with ``jax.numpy`` (``y (d,)``; ``t`` in s)
    kind : ``"value"`` (``h`` itself, run in float64), ``"grad"`` (``dh/dy (d,)``), ``"hess"``
        (``d^2h/dy^2 (d, d)``), ``"dt"`` (``dh/dt``, a float, time-varying only) or ``"ddt"``
        (the derivative of a function of ``t`` alone, e.g. a moving obstacle's velocity from its
        centre ``t -> (2,)``: ``jax.jacfwd``)
    time_varying : bool
    """

    fn: Callable
    kind: str
    time_varying: bool = False

    def __post_init__(self):
        if self.kind not in KINDS:
            raise CbfkitError(f"kind must be one of {KINDS}, got {self.kind!r}")
        if self.kind == "dt" and not self.time_varying:
            raise CbfkitError("kind 'dt' (dh/dt) needs a time-varying h(t, y)")

    def _build(self, jax):
        arg = 1 if self.time_varying else 0
        if self.kind == "value":
            return jax.jit(self.fn)
        if self.kind == "ddt":
            return jax.jit(jax.jacfwd(self.fn))
        if self.kind == "dt":
            return jax.jit(jax.grad(self.fn, argnums=0))
        return jax.jit((jax.grad if self.kind == "grad" else jax.hessian)(self.fn, argnums=arg))

    def __call__(self, *args):
        out = np.asarray(self._call(*args), dtype=float)
        return float(out) if out.ndim == 0 else out


@dataclass(frozen=True)
class AutoLie2(_Compiled):
    """``x -> (L_f h, L_f^2 h, L_g L_f h (m,))`` by JAX for a barrier of relative degree 2 on the
    system ``x' = f(x) + g(x) u``: ``L_f h = dh/dx . f`` (``jax.jvp``), then
    ``d(L_f h)/dx`` (``jax.grad``), ``L_f^2 h = d(L_f h)/dx . f``, ``L_g L_f h = d(L_f h)/dx g``.

    Attributes
    ----------
    value : ``y -> h(y)`` in ``jax.numpy``
    f, g : the system's ``(n,) -> (n,)``, ``(n,) -> (n, m)``, traceable by JAX
    position : ``x -> y`` (the output ``h`` acts on; the identity for a barrier on the state)
    """

    value: Callable
    f: Callable
    g: Callable
    position: Callable | None = None

    def _build(self, jax):
        from .barriers import user_function

        jnp = jax.numpy
        out = self.position
        fx, gx = user_function(self.f), user_function(self.g)

        def h(x):
            return self.value(x if out is None else out(x))

        def lfh(x):
            return jax.jvp(h, (x,), (jnp.asarray(fx(x)),))[1]

        def lie2(x):
            lf, d = jax.value_and_grad(lfh)(x)
            return lf, d @ jnp.asarray(fx(x)), d @ jnp.asarray(gx(x))

        return jax.jit(lie2)

    def __call__(self, x):
        lf, lf2, lglf = self._call(x)
        return float(lf), float(lf2), np.asarray(lglf, dtype=float)


def jax_system(name: str, n: int, m: int, f: Callable, g: Callable):
    """A :class:`cbfkit.dynamics.ControlAffine` whose ``f`` and ``g`` are written with
    ``jax.numpy``: each wrapped as an :class:`AutoDerivative` of kind ``"value"`` (compiled once,
    run in float64, returning numpy arrays), so the filter's rows keep float64 precision and
    :class:`AutoLie2` traces the user's own ``f`` and ``g``.

    Parameters
    ----------
    name : str;  n, m : state and input dimensions
    f : ``(n,) -> (n,)``, g : ``(n,) -> (n, m)``, in ``jax.numpy``
    """
    from .dynamics import ControlAffine

    jax_module()
    return ControlAffine(name, n, m, AutoDerivative(f, "value"), AutoDerivative(g, "value"))


def traceable(fn: Callable, *args) -> str:
    """``""`` if JAX traces ``fn(*args)`` (float64 ``args``), else why not (one line): the
    error a numpy-only function raises on a tracer."""
    jax = jax_module()
    try:
        with jax.enable_x64(True):
            jax.eval_shape(fn, *(np.asarray(a, dtype=float) for a in args))
    except Exception as e:           # noqa: BLE001  (reported with the function's own error)
        return f"{type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}"[:300]
    return ""


def grad_by_autodiff(fn: Callable, y) -> np.ndarray:
    """``dh/dy`` at ``y`` by JAX, not compiled (one evaluation, for the build-time check of a
    hand-written gradient)."""
    jax = jax_module()
    with jax.enable_x64(True):
        return np.asarray(jax.grad(fn)(np.asarray(y, dtype=float)), dtype=float)
