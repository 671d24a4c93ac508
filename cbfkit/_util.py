"""Small helpers shared by the library and the reproduction layer."""
from __future__ import annotations

import contextlib
import io
import os
import sys
from contextlib import contextmanager


def _c_flush() -> None:
    try:
        import ctypes
        ctypes.CDLL(None).fflush(None)   # C stdio buffers go to the redirected descriptor
    except (OSError, AttributeError):   # pragma: no cover - non-POSIX
        pass


@contextmanager
def quiet_stdout():
    """Silence writes to stdout, both C-level (file descriptor 1) and Python-level.

    Solver libraries print banners (IPOPT through CasADi, qpOASES) either from C to file
    descriptor 1 (in a script) or to ``sys.stdout`` (CasADi's stream in Jupyter); both are
    discarded inside the ``with`` block and restored after it. Used around solver creation so
    that notebook outputs and the JSON lines of ``python -m cbfkit reproduce`` stay clean.
    """
    sys.stdout.flush()
    _c_flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as devnull, contextlib.redirect_stdout(io.StringIO()):
            os.dup2(devnull.fileno(), 1)         # C-level writes (scripts) ...
            try:                                 # ... and CasADi's Python-level stream (Jupyter)
                yield
            finally:
                _c_flush()
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def fields_equal(a, b):
    """``a == b`` for dataclasses holding arrays (``FilterResult``, ``FilterBatch``): the same type
    and, field by field, equal values, arrays compared by shape and value with NaN equal to NaN
    (so a result equals its pickled copy); ``NotImplemented`` for another type. The dataclass
    ``==`` compares tuples of fields and raises on arrays ("truth value ... is ambiguous")."""
    import dataclasses

    import numpy as np

    if type(a) is not type(b):
        return NotImplemented
    for f in dataclasses.fields(a):
        if not f.compare:
            continue
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, np.ndarray) or isinstance(y, np.ndarray):
            if x is None or y is None:
                return False
            x, y = np.asarray(x), np.asarray(y)
            nan_ok = x.dtype.kind in "fc" and y.dtype.kind in "fc"
            if x.shape != y.shape or not np.array_equal(x, y, equal_nan=nan_ok):
                return False
        elif x != y:
            return False
    return True


class Rebuilt:
    """A callable built by ``factory(*args, **kwargs)`` that pickles as that call.

    Unpickling calls the factory again (in the worker), so a controller that is a closure
    over frozen scenes and parameters goes to process pools and Dask workers; the copy starts
    with fresh scratch arrays and warm starts, as the original did when it was built. Made by
    :func:`pickled_as_call`; calling it calls the closure."""

    __slots__ = ("factory", "args", "kwargs", "built")

    def __init__(self, factory, args: tuple, kwargs: dict, built):
        self.factory, self.args, self.kwargs, self.built = factory, args, kwargs, built

    def __call__(self, *args, **kwargs):
        return self.built(*args, **kwargs)

    def __reduce__(self):
        import functools

        return (functools.partial(self.factory, **self.kwargs) if self.kwargs else self.factory), self.args

    def __repr__(self) -> str:
        return f"<{self.factory.__module__}.{self.factory.__qualname__}(...) (pickles as its call)>"


def pickled_as_call(factory):
    """Decorator of a module-level factory of closures: its results are :class:`Rebuilt`, which
    pickle as the call that made them (the arguments must pickle)."""
    import functools

    @functools.wraps(factory)
    def build(*args, **kwargs):
        return Rebuilt(build, args, kwargs, factory(*args, **kwargs))
    return build
