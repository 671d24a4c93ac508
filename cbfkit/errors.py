"""Exceptions and input validation used at the package boundary.

Every check raises :class:`CbfkitError` (a ``ValueError``) whose message names the
parameter, the value received and the allowed range, so a reader knows what to fix.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np


_F64 = np.dtype(float)


class CbfkitError(ValueError):
    """Bad input to a cbfkit function (names the parameter and the allowed range)."""


class MissingExtraError(CbfkitError, ImportError):
    """An optional dependency is not installed; the message names the extra of ``cbfkit-book``
    that brings it (``pip install 'cbfkit-book[cvxpy]'``). Raised by :func:`cbfkit._optional.require`
    at the first use of a path that needs it; an ``ImportError`` as well as a :class:`CbfkitError`."""


class CbfkitWarning(UserWarning):
    """A legal but suspicious input (e.g. a simulation that starts outside the safe set)."""


class InfeasibleError(RuntimeError):
    """A safety QP (or MPC) has no feasible point; carries the state where it happened."""


class SolverError(RuntimeError):
    """A numerical solver did not return an optimal solution (status in the message)."""


def check_positive(name: str, value: float, *, allow_zero: bool = False) -> float:
    """Return ``value`` as float if it is finite and > 0 (>= 0 with ``allow_zero``)."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise CbfkitError(f"{name} must be a real number, got {value!r}") from None
    if not np.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        rng = "[0, inf)" if allow_zero else "(0, inf)"
        raise CbfkitError(f"{name} must be finite and in {rng}, got {value!r}")
    return v


def check_positive_fields(obj, *names: str, allow_zero: tuple[str, ...] = ()) -> None:
    """:func:`check_positive` on each named attribute of ``obj`` (for dataclass ``__post_init__``).

    A value that is not already a Python or numpy number (e.g. the string ``"1"``) is
    stored back as the float it converts to (``object.__setattr__``, so frozen dataclasses
    work too); one that does not convert raises :class:`CbfkitError` naming the field.
    """
    for name in names:
        raw = getattr(obj, name)
        v = check_positive(name, raw, allow_zero=name in allow_zero)
        if isinstance(raw, bool) or not isinstance(raw, (int, float, np.integer, np.floating)):
            object.__setattr__(obj, name, v)


def check_interval(name: str, value: float, lo: float, hi: float, *,
                   lo_open: bool = False, hi_open: bool = False) -> float:
    """Return ``value`` as float if it lies in the stated interval."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise CbfkitError(f"{name} must be a real number, got {value!r}") from None
    ok = np.isfinite(v) and (v > lo if lo_open else v >= lo) and (v < hi if hi_open else v <= hi)
    if not ok:
        rng = f"{'(' if lo_open else '['}{lo}, {hi}{')' if hi_open else ']'}"
        raise CbfkitError(f"{name} must be in {rng}, got {value!r}")
    return v


def check_int(name: str, value: int, lo: int = 1) -> int:
    """Return ``value`` if it is an integer >= ``lo``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < lo:
        raise CbfkitError(f"{name} must be an integer >= {lo}, got {value!r}")
    return int(value)


def as_array(name: str, value, shape: Sequence[int | None] | None = None) -> np.ndarray:
    """Convert to a finite float array and check its shape (``None`` = any length).

    Raises
    ------
    CbfkitError
        If the value is complex (never silently made real) or not numeric, the array contains
        NaN/inf or its shape does not match.
    """
    try:
        a = np.asarray(value)
        if a.dtype.kind == "c":
            raise CbfkitError(f"{name} must be real, got a complex array {a!r}"[:300])
        if a.dtype is not _F64:
            a = a.astype(float)
    except (TypeError, ValueError) as e:
        if isinstance(e, CbfkitError):
            raise
        raise CbfkitError(f"{name} must be a numeric array, got {value!r}") from None
    if shape is not None:
        ok = a.ndim == len(shape) and all(s is None or s == d for s, d in zip(shape, a.shape))
        if not ok:
            want = "(" + ", ".join("any" if s is None else str(s) for s in shape) + (",)" if len(shape) == 1 else ")")
            raise CbfkitError(f"{name} must have shape {want}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise CbfkitError(f"{name} must be finite (no NaN or inf), got {a!r}")
    return a


def is_complex(value) -> bool:
    """True if ``value`` is (or converts to) a complex array; False for anything else, including
    values that do not convert at all (those get their own error where they are converted)."""
    dt = getattr(value, "dtype", None)
    if not isinstance(dt, np.dtype):
        try:
            dt = np.asarray(value).dtype
        except (TypeError, ValueError, OverflowError):
            return False
    return dt.kind == "c"
