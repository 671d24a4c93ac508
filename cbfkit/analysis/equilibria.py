"""Equilibria of CLF-CBF QP closed loops (paper A eqs. 29-33, 39-51; Reis et al. 2021).

The controller is the relaxed CLF-CBF QP (paper A eq. 34, corrected)

    u*(x), delta*(x) = argmin 1/2 ||u||^2 + 1/2 p delta^2
        s.t.  L_fV + L_gV u + gamma(V) <= delta,     L_fh + L_gh u + alpha(h) >= 0,

solved in closed form by :func:`cbfkit.clf_cbf_qp`. Here the goal is the origin,
``V(p) = ||p||^2`` (m^2), ``gamma(V) = gamma V`` and ``alpha(h) = alpha h`` (linear class-K,
1/s), and the obstacle is one :class:`cbfkit.barriers.QuadraticBarrier`. Two plants:

* ``"point"``: the single integrator ``p' = u`` (paper A eq. 2), state ``(2,)``;
* ``"unicycle"``: paper A eq. 1 with V and h evaluated at the look-ahead point
  ``p = (X + l cos(theta), Y + l sin(theta))`` (eq. 17), input ``(v, omega)``, state ``(3,)``.

Functions here locate the closed-loop equilibria (root finding on the field and the
semi-analytic boundary condition), compute Jacobians by central differences, classify
them and give the predicted eigenvalues of boundary equilibria (the arithmetic of paper A's
Tables 1-2 is in :mod:`cbfkit.papers.amertet2025.tables`). Shapes: batches of states ``(..., n)``.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..barriers import QuadraticBarrier
from ..dynamics import ControlAffine, lookahead_point, single_integrator, unicycle
from ..errors import CbfkitError, as_array, check_int, check_positive
from ..sim import ControlStep, rk4_step
from .._optional import require

MODELS = ("point", "unicycle")


# ------------------------------------------------------------------ the closed loop

@dataclass(frozen=True)
class ClfCbfGains:
    """Gains of the relaxed CLF-CBF QP.

    p : slack weight in the cost ``1/2 ||u||^2 + 1/2 p delta^2`` (> 0)
    gamma : CLF rate, ``gamma(V) = gamma V`` (1/s, > 0)
    alpha : CBF rate, ``alpha(h) = alpha h`` (1/s, > 0)
    """

    p: float = 10.0
    gamma: float = 1.0
    alpha: float = 1.0

    def __post_init__(self):
        for name in ("p", "gamma", "alpha"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))


def _qp_solver():
    from ..clf_cbf import clf_cbf_qp

    return clf_cbf_qp


def _u_and_case(res) -> tuple[np.ndarray, np.ndarray]:
    """Read ``u`` and the active case (1-4) from a :func:`cbfkit.clf_cbf_qp` result."""
    return np.asarray(res.u, dtype=float), np.asarray(res.case)


@dataclass(frozen=True)
class GoalObstacleProblem:
    """Goal at the origin, one obstacle, CLF-CBF QP feedback (module docstring).

    Attributes
    ----------
    barrier : QuadraticBarrier  obstacle ``{h < 0}``; the origin must be safe (h(0) > 0)
    gains : ClfCbfGains
    model : ``"point"`` or ``"unicycle"``
    ell : float  look-ahead distance l in m (unicycle only), > 0
    """

    barrier: QuadraticBarrier
    gains: ClfCbfGains = field(default_factory=ClfCbfGains)
    model: str = "point"
    ell: float = 0.3

    def __post_init__(self):
        if not isinstance(self.barrier, QuadraticBarrier):
            raise CbfkitError(f"barrier must be a QuadraticBarrier, got {type(self.barrier).__name__}")
        if self.model not in MODELS:
            raise CbfkitError(f"model must be one of {MODELS}, got {self.model!r}")
        object.__setattr__(self, "ell", check_positive("ell (look-ahead distance)", self.ell))
        if float(self.barrier.value(np.zeros(2))) <= 0:
            raise CbfkitError("the goal (origin) must lie outside the obstacle: h(0) > 0, got "
                              f"h(0) = {float(self.barrier.value(np.zeros(2))):.4g}")

    @property
    def n(self) -> int:
        return 2 if self.model == "point" else 3

    @property
    def system(self) -> ControlAffine:
        return single_integrator(2) if self.model == "point" else unicycle()

    def position(self, X) -> np.ndarray:
        """The point on which V and h are evaluated, ``(..., 2)`` (m)."""
        X = np.asarray(X, dtype=float)
        return X if self.model == "point" else lookahead_point(X, self.ell)

    def _input_map(self, X: np.ndarray) -> np.ndarray:
        """``d p / d u``: the identity (point) or ``T(theta)`` of eq. 18 (unicycle), ``(..., 2, 2)``."""
        if self.model == "point":
            return np.broadcast_to(np.eye(2), X.shape[:-1] + (2, 2))
        c, s = np.cos(X[..., 2]), np.sin(X[..., 2])
        return np.stack([np.stack([c, -self.ell * s], -1), np.stack([s, self.ell * c], -1)], -2)

    def qp_terms(self, X) -> tuple[np.ndarray, ...]:
        """``(LfV, LgV, gamma(V), Lfh, Lgh, alpha(h))`` at states ``X (..., n)``; both plants are driftless."""
        X = self._check(X)
        P = self.position(X)
        T = self._input_map(X)
        V = np.sum(P * P, axis=-1)
        LgV = np.einsum("...i,...ij->...j", 2.0 * P, T)
        Lgh = np.einsum("...i,...ij->...j", self.barrier.grad(P), T)
        zero = np.zeros(X.shape[:-1])
        return zero, LgV, self.gains.gamma * V, zero.copy(), Lgh, self.gains.alpha * self.barrier.value(P)

    def solve(self, X):
        """The :func:`cbfkit.clf_cbf_qp` result at states ``X`` (batched)."""
        return _qp_solver()(*self.qp_terms(X), self.gains.p)

    def control(self, X) -> tuple[np.ndarray, np.ndarray]:
        """QP input ``u (..., 2)`` and active case ``(...)`` (1 none, 2 CLF, 3 CBF, 4 both, 0 infeasible)."""
        return _u_and_case(self.solve(X))

    def field(self, X) -> np.ndarray:
        """Closed-loop vector field ``f_cl(x) = g(x) u*(x)``, shape ``(..., n)``.

        The QP is infeasible only where ``L_gh = 0`` and ``alpha(h) < 0`` (the obstacle
        centre, inside the obstacle); there the solver reports case 0 and ``u = 0``, so use
        :meth:`case` to tell such points from equilibria.
        """
        X = self._check(X)
        u, _ = self.control(X)
        if self.model == "point":
            return u
        c, s = np.cos(X[..., 2]), np.sin(X[..., 2])
        return np.stack([u[..., 0] * c, u[..., 0] * s, u[..., 1]], axis=-1)

    def case(self, X) -> np.ndarray:
        """Active KKT case (1-4) at states ``X``."""
        return self.control(X)[1]

    def controller(self) -> Callable[[float, np.ndarray], ControlStep]:
        """``(t, x) -> ControlStep`` for :func:`cbfkit.sim.simulate` (u_ref = 0: the QP has no reference)."""
        def ctrl(t: float, x: np.ndarray) -> ControlStep:
            u, case = self.control(x)
            h = np.atleast_1d(self.barrier.value(self.position(x)))
            ok = bool(np.all(case > 0) and np.all(np.isfinite(u)))
            return ControlStep(u if ok else None, np.zeros(2), h, "optimal" if ok else "infeasible")
        return ctrl

    def barrier_values(self, x) -> np.ndarray:
        return np.atleast_1d(self.barrier.value(self.position(x)))

    def _check(self, X) -> np.ndarray:
        X = as_array("x", X)
        if X.ndim == 0 or X.shape[-1] != self.n:
            raise CbfkitError(f"x must have shape (..., {self.n}) for model {self.model!r}, got {X.shape}")
        return X


# ------------------------------------------------------------------ locating equilibria

def boundary_equilibria(barrier: QuadraticBarrier, n_grid: int = 4000) -> np.ndarray:
    """Predicted boundary equilibria for ``V = ||p||^2`` and ``G = g g^T`` invertible.

    A case-4 equilibrium has ``u = -l1 L_gV^T + l2 L_gh^T = 0`` with ``l1 = p gamma(V) > 0``,
    ``l2 >= 0``, hence (g invertible) ``l1 grad V = l2 grad h`` and ``h = 0``: the critical
    points of V on the boundary at which grad V and grad h point the *same* way (the side of
    the obstacle facing away from the goal). Found by bracketing ``dV/ds = 0`` on the
    parametrised ellipse and refining with Brent's method.

    Returns
    -------
    ``(k, 2)`` points (m), sorted by angle around the obstacle centre.
    """
    from scipy.optimize import brentq

    n_grid = check_int("n_grid", n_grid, 16)
    w, Q = np.linalg.eigh(barrier.Em)
    M = barrier.rho * Q @ np.diag(1.0 / np.sqrt(w))      # x(s) = c + M (cos s, sin s)
    c = barrier.c

    def x_of(s):
        return c + M @ np.array([np.cos(s), np.sin(s)])

    def dV(s):  # d/ds ||x(s)||^2
        return 2.0 * x_of(s) @ (M @ np.array([-np.sin(s), np.cos(s)]))

    s = np.linspace(0.0, 2 * np.pi, n_grid + 1)
    vals = np.array([dV(si) for si in s])
    roots = []
    for k in range(n_grid):
        if vals[k] == 0.0:
            roots.append(s[k])
        elif vals[k] * vals[k + 1] < 0:
            roots.append(brentq(dV, s[k], s[k + 1], xtol=1e-14, rtol=1e-14))
    pts = []
    for r in roots:
        x = x_of(r)
        if 2.0 * x @ barrier.grad(x) > 0 and not any(np.linalg.norm(x - q) < 1e-9 for q in pts):
            pts.append(x)
    return np.array(pts).reshape(-1, 2)


def find_equilibria(field_fn: Callable[[np.ndarray], np.ndarray], guesses, *, tol: float = 1e-9,
                    merge: float = 1e-6, iters: int = 80, max_step: float = 0.25,
                    polish: bool = True, cluster: float = 1e-4) -> np.ndarray:
    """Roots of a vector field from many starting points.

    A batched damped Newton iteration (central-difference Jacobians, steps capped at
    ``max_step``) runs from all guesses at once; the distinct candidates are then polished
    one by one with ``scipy.optimize.root`` (hybr).

    Parameters
    ----------
    field_fn : batched field ``(k, n) -> (k, n)``
    guesses : ``(k, n)`` starting points
    tol : accept a root if ``||f(x*)|| <= tol``
    merge : roots closer than this are the same
    cluster : Newton end points closer than this to one already polished are skipped

    Returns ``(r, n)`` distinct accepted roots.
    """
    from scipy.optimize import root

    tol = check_positive("tol", tol)
    iters = check_int("iters", iters, 1)
    X = as_array("guesses", guesses, (None, None)).copy()
    k, n = X.shape
    eps = 1e-7
    E = np.eye(n) * eps
    for _ in range(iters):
        F = np.asarray(field_fn(X), dtype=float)
        Z = np.concatenate([X[:, None, :] + E, X[:, None, :] - E], axis=1).reshape(-1, n)
        FZ = np.asarray(field_fn(Z), dtype=float).reshape(k, 2 * n, n)
        J = np.transpose((FZ[:, :n] - FZ[:, n:]) / (2 * eps), (0, 2, 1))   # (k, n, n)
        step = -np.einsum("kij,kj->ki", np.linalg.pinv(J), F)
        norm = np.linalg.norm(step, axis=1, keepdims=True)
        X = X + step * np.minimum(1.0, max_step / np.maximum(norm, 1e-300))
        X = np.where(np.isfinite(X), X, 0.0)
    F = np.linalg.norm(np.asarray(field_fn(X), dtype=float), axis=1)
    found: list[np.ndarray] = []
    tried: list[np.ndarray] = []
    for x, fx in zip(X[np.argsort(F)], np.sort(F)):
        if fx > 1e3 * tol or any(np.linalg.norm(x - q) < cluster for q in tried):
            continue
        tried.append(x)
        if polish and fx > tol:
            sol = root(lambda z: np.asarray(field_fn(z[None]), dtype=float)[0], x, method="hybr",
                       options={"xtol": 1e-14})
            x = np.asarray(sol.x, dtype=float)
        fx = float(np.linalg.norm(np.asarray(field_fn(x[None]), dtype=float)[0]))
        if np.all(np.isfinite(x)) and fx <= tol and not any(np.linalg.norm(x - q) < merge for q in found):
            found.append(x)
    return np.array(found).reshape(-1, n)


def locate_equilibria(problem: GoalObstacleProblem, *, grid_n: int = 21, ring_n: int = 96,
                      tol: float = 1e-9) -> np.ndarray:
    """All equilibria of the point model found by root finding on its closed-loop field.

    Uses :func:`find_equilibria` from a ``grid_n x grid_n`` grid over a box containing the goal and the obstacle
    and from ``ring_n`` points on each of three rings just outside the obstacle boundary
    (scaled by 1.001, 1.05, 1.3 about its centre); roots inside the obstacle (``h < 0``,
    where the QP has no meaning for a safe start) are dropped. Returns ``(r, 2)``, the origin
    first, then by angle about the obstacle centre.
    """
    if problem.model != "point":
        raise CbfkitError(f"locate_equilibria handles model 'point'; got {problem.model!r} "
                          "(for the unicycle fix theta and use find_equilibria)")
    grid_n, ring_n = check_int("grid_n", grid_n, 2), check_int("ring_n", ring_n, 4)
    bar = problem.barrier
    w, Q = np.linalg.eigh(bar.Em)
    M = bar.rho * Q @ np.diag(1.0 / np.sqrt(w))
    R = float(np.max(bar.semi_axes))
    lo = np.minimum(bar.c - 2 * R, -R) - 0.5
    hi = np.maximum(bar.c + 2 * R, R) + 0.5
    gx, gy = np.meshgrid(np.linspace(lo[0], hi[0], grid_n), np.linspace(lo[1], hi[1], grid_n))
    s = np.linspace(0, 2 * np.pi, ring_n, endpoint=False)
    circ = np.stack([np.cos(s), np.sin(s)], -1) @ M.T
    rings = [bar.c + k * circ for k in (1.001, 1.05, 1.3)]
    guesses = np.concatenate([np.stack([gx.ravel(), gy.ravel()], -1), *rings])
    roots = find_equilibria(problem.field, guesses, tol=tol)
    roots = roots[bar.value(roots) >= -1e-9] if len(roots) else roots
    key = [(0 if np.linalg.norm(r) < 1e-6 else 1, np.arctan2(*(r - bar.c)[::-1])) for r in roots]
    order = sorted(range(len(roots)), key=lambda i: key[i])
    return roots[order].reshape(-1, 2)


def jacobian(field_fn: Callable[[np.ndarray], np.ndarray], x, eps: float = 1e-6) -> np.ndarray:
    """Central-difference Jacobian ``d f / d x`` at ``x (n,)``, shape ``(n, n)``.

    ``field_fn`` must accept a batch ``(2n, n)`` (all perturbed points are evaluated at once).
    """
    x = as_array("x", x, (None,))
    eps = check_positive("eps", eps)
    n = x.size
    E = np.eye(n) * eps
    F = np.asarray(field_fn(np.concatenate([x + E, x - E])), dtype=float)
    return ((F[:n] - F[n:]) / (2 * eps)).T


def classify(eigvals, tol: float = 1e-6, *, drop_zero: int = 0) -> str:
    """Name an equilibrium from its Jacobian eigenvalues (planar types; zero ones reported).

    Eigenvalues with ``|Re| <= tol`` count as zero. Returns one of ``"stable node"``,
    ``"unstable node"``, ``"saddle"``, ``"stable focus"``, ``"unstable focus"``,
    ``"center"``, or ``"non-hyperbolic (...)"`` naming the signs of the nonzero ones.
    ``drop_zero = k`` first removes the k eigenvalues of smallest modulus (known zeros, e.g.
    along a curve of equilibria) and classifies the transverse ones.
    """
    ev = np.atleast_1d(np.asarray(eigvals, dtype=complex))
    tol = check_positive("tol", tol)
    drop_zero = check_int("drop_zero", drop_zero, 0)
    if drop_zero >= ev.size:
        raise CbfkitError(f"drop_zero must be < number of eigenvalues ({ev.size}), got {drop_zero}")
    if drop_zero:
        ev = ev[np.argsort(np.abs(ev))[drop_zero:]]
    re = ev.real
    zero = np.abs(re) <= tol
    neg, pos = int(np.sum(re < -tol)), int(np.sum(re > tol))
    cplx = bool(np.any(np.abs(ev.imag) > tol))
    if zero.any():
        if np.all(zero) and cplx:
            return "center"
        return f"non-hyperbolic ({int(zero.sum())} zero, {neg} negative, {pos} positive)"
    if neg and pos:
        return "saddle"
    kind = "focus" if cplx else "node"
    return f"stable {kind}" if neg else f"unstable {kind}"


def boundary_tangent_curvature(barrier: QuadraticBarrier, x_star) -> tuple[np.ndarray, float, float]:
    """Unit tangent ``t``, multiplier ratio ``mu = ||grad V|| / ||grad h||`` and the second
    derivative ``V_ss = t^T (Hess V - mu Hess h) t`` of V along the boundary at ``x_star``.

    ``V_ss > 0``: x* is a strict local minimum of V on the boundary; ``< 0``: a local maximum.
    """
    x = as_array("x_star", x_star, (2,))
    gh = barrier.grad(x)
    n_hat = gh / np.linalg.norm(gh)
    t = np.array([-n_hat[1], n_hat[0]])
    mu = np.linalg.norm(2.0 * x) / np.linalg.norm(gh)
    Vss = float(t @ (2.0 * np.eye(2) - mu * barrier.hess()) @ t)
    return t, float(mu), Vss


def predicted_boundary_eigenvalues(problem: GoalObstacleProblem, x_star, theta: float | None = None
                                   ) -> np.ndarray:
    """Eigenvalues of the closed loop at a boundary equilibrium (theorem of chapter 6).

    ``-alpha`` (normal direction: ``h' = -alpha h`` in case 4) and the tangential eigenvalue
    ``-p gamma V(x*) V_ss / (t^T G^{-1} t)``, with ``G = T T^T`` (identity for the point
    model; ``T(theta)`` of eq. 18 for the unicycle, which adds a zero eigenvalue along the
    curve of equilibria ``{p = x*, any theta}``).
    """
    x = as_array("x_star", x_star, (2,))
    t, _, Vss = boundary_tangent_curvature(problem.barrier, x)
    g = problem.gains
    Vstar = float(x @ x)
    if problem.model == "point":
        metric = 1.0
    else:
        if theta is None:
            raise CbfkitError("theta is required for the unicycle model")
        c, s = np.cos(theta), np.sin(theta)
        Tinv = np.array([[c, s], [-s / problem.ell, c / problem.ell]])
        metric = float(np.sum((Tinv @ t) ** 2))
    mu_t = -g.p * g.gamma * Vstar * Vss / metric
    ev = [-g.alpha, mu_t] + ([] if problem.model == "point" else [0.0])
    return np.sort(np.array(ev))


def ellipse_far_tip_stable(a: float, b: float, d: float) -> bool:
    """Axis-aligned ellipse, centre at distance ``d`` from the goal, semi-axis ``a`` along the
    goal-centre line and ``b`` across it: the far tip is a stable node iff ``b^2 > a (a + d)``."""
    a, b, d = (check_positive(n, v) for n, v in (("a", a), ("b", b), ("d", d)))
    return b * b > a * (a + d)


# ------------------------------------------------------------------ symbolic checks (sympy)

def symbolic_far_tip() -> dict:
    """Case-4 closed loop of the point model at the far tip of an axis-aligned ellipse, in sympy.

    ``V = x^2 + y^2``, ``h = (x - d)^2 / a^2 + y^2 / b^2 - 1`` (a disk of radius r is
    ``a = b = r``), multipliers from paper A eq. 49, ``u = -l1 grad V + l2 grad h`` (eq. 48),
    evaluated at ``x* = (d + a, 0)``. Returns sympy objects: ``symbols`` (dict), ``field``
    (2x1, simplified, should be 0), ``jacobian`` (2x2), ``eigenvalues`` (list), ``lambdas``.
    """
    sp = require("sympy", "sympy")

    x, y = sp.symbols("x y", real=True)
    d, a, b, p, g, al = sp.symbols("d a b p gamma alpha", positive=True)
    X = sp.Matrix([x, y])
    V = x**2 + y**2
    h = (x - d) ** 2 / a**2 + y**2 / b**2 - 1
    gV, gh = sp.Matrix([V]).jacobian(X).T, sp.Matrix([h]).jacobian(X).T
    A_, B_, C_ = 1 / p + (gV.T * gV)[0], (gh.T * gh)[0], (gV.T * gh)[0]
    Dl = C_**2 - A_ * B_                                       # eq. 47
    aa, bb = g * V, al * h                                     # L_fV + gamma(V), L_fh + alpha(h)
    l1 = (bb * C_ - aa * B_) / Dl                              # eq. 49
    l2 = (bb * A_ - aa * C_) / Dl
    F = -l1 * gV + l2 * gh                                     # eqs. 48, 51 with f = 0, G = I
    pt = {x: d + a, y: 0}
    J = sp.simplify(F.jacobian(X).subs(pt))
    return {"symbols": dict(x=x, y=y, d=d, a=a, b=b, p=p, gamma=g, alpha=al),
            "field": sp.simplify(F.subs(pt)), "jacobian": J,
            "eigenvalues": [sp.factor(sp.simplify(e)) for e in J.eigenvals()],
            "lambdas": (sp.simplify(l1.subs(pt)), sp.simplify(l2.subs(pt)))}


def symbolic_origin_jacobian():
    """Jacobian at the origin of the case-2 field ``u = -gamma V / (1/p + ||grad V||^2) grad V``
    (eq. 39, ``V = x^2 + y^2``): the zero matrix (the origin is non-hyperbolic)."""
    sp = require("sympy", "sympy")

    x, y = sp.symbols("x y", real=True)
    p, g = sp.symbols("p gamma", positive=True)
    X = sp.Matrix([x, y])
    V = x**2 + y**2
    gV = sp.Matrix([V]).jacobian(X).T
    F = -g * V / (1 / p + (gV.T * gV)[0]) * gV
    return sp.simplify(F.jacobian(X).subs({x: 0, y: 0}))


# ------------------------------------------------------------------ flows and the origin

def flow(field_fn: Callable[[np.ndarray], np.ndarray], X0, t_final: float, dt: float,
         *, keep_every: int = 0) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Integrate ``x' = f(x)`` for a batch of starts with classical RK4 (:func:`cbfkit.sim.rk4_step`; no sampling/ZOH).

    Parameters
    ----------
    X0 : ``(k, n)``; t_final, dt : s (> 0)
    keep_every : if > 0 also return the path sampled every ``keep_every`` steps, ``(T, k, n)``
    """
    X = as_array("X0", X0, (None, None)).copy()
    t_final, dt = check_positive("t_final", t_final), check_positive("dt", dt)
    steps = int(round(t_final / dt))
    path = [X.copy()] if keep_every else None
    for k in range(steps):
        X = rk4_step(field_fn, X, dt)
        if keep_every and (k + 1) % keep_every == 0:
            path.append(X.copy())
    return (X, np.array(path)) if keep_every else X


def free_space_distance(r0: float, t, gains: ClfCbfGains) -> np.ndarray:
    """Exact ``||p(t)||`` (m) of the point model while the CBF is inactive (case 2).

    In case 2 ``V' = -4 p gamma V^2 / (1 + 4 p V)`` (eq. 39 with ``L_gV = 2 p^T``), whose
    solution satisfies ``1/V - 4p ln V = 1/V0 - 4p ln V0 + 4 p gamma t``; solved by Brent.
    For large t, ``||p|| ~ 1 / sqrt(4 p gamma t)``: algebraic, not exponential, convergence.
    """
    from scipy.optimize import brentq

    r0 = check_positive("r0", r0)
    p, g = gains.p, gains.gamma
    V0 = r0 * r0
    ts = np.atleast_1d(np.asarray(t, dtype=float))
    out = []
    for ti in ts:
        rhs = 1.0 / V0 - 4 * p * np.log(V0) + 4 * p * g * ti
        out.append(np.sqrt(brentq(lambda V: 1.0 / V - 4 * p * np.log(V) - rhs, 1e-300, V0 * (1 + 1e-12))
                           ) if ti > 0 else r0)
    return np.array(out) if np.ndim(t) else float(out[0])
