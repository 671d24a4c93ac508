"""Grids for value functions: specification, interpolation, gradients, zero level.

Shapes: a grid of ``n`` dimensions has ``shape = (N_1, ..., N_n)``; grid values have that
shape; states are ``(..., n)``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import CbfkitError, as_array, check_int
from .._optional import require


MIN_POINTS = 5   # the ENO2 / WENO stencils need at least 5 nodes per dimension


# --------------------------------------------------------------------------- grids
@dataclass(frozen=True)
class GridSpec:
    """A uniform Cartesian grid on the box ``[lo, hi]``.

    Attributes
    ----------
    lo, hi : tuple of n floats, ``lo < hi``  box corners (a periodic dimension has period ``hi - lo``)
    shape : tuple of n ints >= 5  nodes per dimension
    periodic_dims : tuple of ints  dimensions that wrap around (e.g. a heading angle)

    A periodic dimension has nodes ``lo + k (hi - lo) / N`` (``hi`` itself is ``lo``);
    the others include both ends.
    """

    lo: tuple
    hi: tuple
    shape: tuple
    periodic_dims: tuple = ()

    def __post_init__(self):
        lo = as_array("lo", self.lo, (None,))
        hi = as_array("hi", self.hi, (lo.size,)) if np.size(self.hi) == lo.size else None
        if hi is None:
            raise CbfkitError(f"hi must have {lo.size} entries like lo, got {self.hi!r}")
        if lo.size == 0:
            raise CbfkitError("lo must have at least one entry (grid dimension >= 1)")
        if np.any(hi <= lo):
            raise CbfkitError(f"need lo < hi in every dimension, got lo={lo.tolist()}, hi={hi.tolist()}")
        if len(tuple(self.shape)) != lo.size:
            raise CbfkitError(f"shape must have {lo.size} entries, got {self.shape!r}")
        shape = tuple(check_int(f"shape[{i}]", s, MIN_POINTS) for i, s in enumerate(self.shape))
        per = tuple(sorted(set(int(d) for d in self.periodic_dims)))
        if any(d < 0 or d >= lo.size for d in per):
            raise CbfkitError(f"periodic_dims must lie in [0, {lo.size - 1}], got {self.periodic_dims!r}")
        object.__setattr__(self, "lo", tuple(map(float, lo)))
        object.__setattr__(self, "hi", tuple(map(float, hi)))
        object.__setattr__(self, "shape", shape)
        object.__setattr__(self, "periodic_dims", per)

    @property
    def ndim(self) -> int:
        return len(self.shape)

    @property
    def spacings(self) -> np.ndarray:
        """Node spacing per dimension, shape ``(n,)``."""
        return np.array([(h - l) / (n if i in self.periodic_dims else n - 1)
                         for i, (l, h, n) in enumerate(zip(self.lo, self.hi, self.shape))])

    @property
    def coordinate_vectors(self) -> tuple[np.ndarray, ...]:
        """Node coordinates per dimension (the same nodes as ``hj_reachability.Grid``)."""
        return tuple(l + dx * np.arange(n) for l, dx, n in zip(self.lo, self.spacings, self.shape))

    def states(self) -> np.ndarray:
        """All nodes, shape ``(*shape, n)``."""
        return np.stack(np.meshgrid(*self.coordinate_vectors, indexing="ij"), axis=-1)

    def to_hj(self):
        """The equivalent ``hj_reachability.Grid``."""
        hj = require("hj_reachability", "reach")
        jnp = require("jax.numpy", "reach")

        bcs = tuple(hj.boundary_conditions.periodic if i in self.periodic_dims
                    else hj.boundary_conditions.extrapolate_away_from_zero for i in range(self.ndim))
        return hj.Grid.from_lattice_parameters_and_boundary_conditions(
            hj.sets.Box(jnp.array(self.lo), jnp.array(self.hi)), self.shape, boundary_conditions=bcs)


# --------------------------------------------------------------------------- interpolation
def interpolate(spec: GridSpec, values: np.ndarray, x) -> np.ndarray:
    """Multilinear interpolation of grid ``values`` at states ``x``.

    Parameters
    ----------
    values : ``(*spec.shape, ...)``  (trailing dimensions, e.g. a gradient, are carried along)
    x : ``(..., n)`` states; periodic coordinates are wrapped, the others must lie in ``[lo, hi]``

    Returns ``(..., *values.shape[n:])``. Raises :class:`CbfkitError` for a state outside the grid.
    """
    x = np.asarray(x, dtype=float)
    n = spec.ndim
    if x.shape[-1:] != (n,):
        raise CbfkitError(f"x must have shape (..., {n}), got {x.shape}")
    if not np.all(np.isfinite(x)):
        raise CbfkitError("x must be finite")
    values = np.asarray(values)
    pos = (x - np.array(spec.lo)) / spec.spacings
    idx_lo, w_hi = [], []
    for i in range(n):
        p = pos[..., i]
        N = spec.shape[i]
        if i in spec.periodic_dims:
            p = np.mod(p, N)
            k = np.floor(p).astype(int)
            idx_lo.append((k % N, (k + 1) % N))
        else:
            eps = 1e-9 * (N - 1)
            if np.any(p < -eps) or np.any(p > N - 1 + eps):
                raise CbfkitError(f"state coordinate {i} outside the grid [{spec.lo[i]}, {spec.hi[i]}]: "
                                  f"got {np.asarray(x[..., i]).ravel()[:3].tolist()}")
            p = np.clip(p, 0.0, N - 1)
            k = np.minimum(np.floor(p).astype(int), N - 2)
            idx_lo.append((k, k + 1))
        w_hi.append(p - np.floor(p) if i in spec.periodic_dims else p - idx_lo[-1][0])
    out = 0.0
    for corner in range(2 ** n):
        bits = [(corner >> i) & 1 for i in range(n)]
        w = 1.0
        for i, b in enumerate(bits):
            w = w * (w_hi[i] if b else 1.0 - w_hi[i])
        val = values[tuple(idx_lo[i][b] for i, b in enumerate(bits))]
        out = out + w[(...,) + (None,) * (values.ndim - n)] * val
    return np.asarray(out)


def grid_gradient(spec: GridSpec, values: np.ndarray) -> np.ndarray:
    """Central-difference gradient of grid values (one-sided at non-periodic edges).

    Returns ``(*spec.shape, n)``.
    """
    values = np.asarray(values, dtype=float)
    grads = []
    for i, dx in enumerate(spec.spacings):
        if i in spec.periodic_dims:
            grads.append((np.roll(values, -1, axis=i) - np.roll(values, 1, axis=i)) / (2 * dx))
        else:
            grads.append(np.gradient(values, dx, axis=i, edge_order=1))
    return np.stack(grads, axis=-1)


def zero_level_x1(spec: GridSpec, values: np.ndarray) -> np.ndarray:
    """For each x2 node, the x1 where ``V(., x2)`` crosses zero (linear interpolation between nodes).

    Assumes V decreases in x1 (true for the wall problem). Returns ``(N_2,)``; NaN where the row
    has no sign change.
    """
    x1 = spec.coordinate_vectors[0]
    out = np.full(spec.shape[1], np.nan)
    for j in range(spec.shape[1]):
        row = values[:, j]
        k = np.nonzero((row[:-1] >= 0) & (row[1:] < 0))[0]
        if k.size:
            i = k[-1]
            out[j] = x1[i] + (x1[i + 1] - x1[i]) * row[i] / (row[i] - row[i + 1])
    return out
