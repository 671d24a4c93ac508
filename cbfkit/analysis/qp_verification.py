"""Verifying a CLF-CBF QP solver: KKT residuals, duality certificates, random instance families, a
parametrised cvxpy reference, a brute-force active-set enumeration and the sympy derivation of the
four KKT cases (paper A eqs. 34-50).

The solver under test is :func:`cbfkit.clf_cbf.clf_cbf_qp`; everything here is vectorised over the
batch of instances in a :class:`cbfkit.clf_cbf.QPData`.
"""
from __future__ import annotations

import numpy as np

from ..errors import CbfkitError, check_positive
from ..status import INFEASIBLE, OPTIMAL
from ..clf_cbf import CLFCBFSolution, QPData
from .._optional import require


# --------------------------------------------------------------------------- verification

def kkt_residual(sol: CLFCBFSolution, data: QPData) -> np.ndarray:
    """Scaled KKT residual of each solution, shape ``(...)`` (0 for infeasible entries).

    The maximum over: stationarity in u and delta, primal feasibility of both constraints,
    dual feasibility and complementary slackness, each divided by the sum of the absolute
    values of the terms it adds up (so round-off gives ~1e-16, independent of scaling).
    """
    a = data.LfV + data.gamma_V
    c = data.Lfh + data.alpha_h
    b, d, p = data.LgV, data.Lgh, data.p
    u, dl, l1, l2 = sol.u, sol.delta, sol.lambda1, sol.lambda2
    tiny = np.finfo(float).tiny
    bu = np.einsum("...i,...i->...", b, u)
    du = np.einsum("...i,...i->...", d, u)
    su = np.abs(u + l1[..., None] * b - l2[..., None] * d).max(-1)
    su_s = (np.abs(u) + np.abs(l1[..., None] * b) + np.abs(l2[..., None] * d)).max(-1)
    g1 = a + bu - dl                                           # <= 0
    g1_s = np.abs(a) + np.abs(b * u).sum(-1) + np.abs(dl)
    g2 = c + du                                                # >= 0
    g2_s = np.abs(c) + np.abs(d * u).sum(-1)
    r = np.stack([
        su / np.maximum(su_s, tiny),
        np.abs(p * dl - l1) / np.maximum(np.abs(p * dl) + np.abs(l1), tiny),
        np.maximum(g1, 0) / np.maximum(g1_s, tiny),
        np.maximum(-g2, 0) / np.maximum(g2_s, tiny),
        np.maximum(-l1, 0) / np.maximum(np.abs(l1) + np.abs(l2), tiny),
        np.maximum(-l2, 0) / np.maximum(np.abs(l1) + np.abs(l2), tiny),
        np.abs(g1) * (l1 > 0) / np.maximum(g1_s, tiny),
        np.abs(g2) * (l2 > 0) / np.maximum(g2_s, tiny),
    ])
    return np.where(sol.case > 0, r.max(0), 0.0)


def objective(u, delta, p) -> np.ndarray:
    """QP cost ``1/2||u||^2 + 1/2 p delta^2``, shape ``(...)``."""
    return 0.5 * np.einsum("...i,...i->...", u, u) + 0.5 * p * delta**2


def dual_value(lambda1, lambda2, data: QPData) -> np.ndarray:
    """Lagrange dual function ``min_{u,delta} L(u, delta, lambda)`` (a lower bound on the cost).

    ``g(lambda) = -1/2||lambda1 L_gV - lambda2 L_gh||^2 - lambda1^2/(2p) + lambda1 a - lambda2 c``.
    """
    a = data.LfV + data.gamma_V
    c = data.Lfh + data.alpha_h
    w = lambda1[..., None] * data.LgV - lambda2[..., None] * data.Lgh
    return -0.5 * np.einsum("...i,...i->...", w, w) - lambda1**2 / (2 * data.p) + lambda1 * a - lambda2 * c


def certificate(u, delta, lambda1, lambda2, data: QPData) -> dict:
    """Solver-independent optimality certificate of a primal-dual pair, per instance.

    Returns relative ``gap`` ``(J - g)/(|J| + |g|)`` (weak duality: ``J >= g`` for feasible
    ``(u, delta)`` and ``lambda >= 0``; 0 certifies optimality), relative primal
    ``infeasibility`` of the two constraints, and the most negative multiplier relative to
    their size (``dual_infeasibility``).
    """
    a = data.LfV + data.gamma_V
    c = data.Lfh + data.alpha_h
    tiny = np.finfo(float).tiny
    J = objective(u, delta, data.p)
    g = dual_value(lambda1, lambda2, data)
    bu = np.einsum("...i,...i->...", data.LgV, u)
    du = np.einsum("...i,...i->...", data.Lgh, u)
    v1 = np.maximum(a + bu - delta, 0) / np.maximum(np.abs(a) + np.abs(data.LgV * u).sum(-1) + np.abs(delta), tiny)
    v2 = np.maximum(-(c + du), 0) / np.maximum(np.abs(c) + np.abs(data.Lgh * u).sum(-1), tiny)
    lam_s = np.maximum(np.abs(lambda1) + np.abs(lambda2), tiny)
    return dict(gap=np.abs(J - g) / np.maximum(np.abs(J) + np.abs(g), tiny),
                infeasibility=np.maximum(v1, v2),
                dual_infeasibility=np.maximum(np.maximum(-lambda1, 0), np.maximum(-lambda2, 0)) / lam_s,
                J=J, g=g)


FAMILIES = ("generic", "badly_scaled", "parallel", "antiparallel", "near_parallel", "degenerate")


def random_instances(n: int, m: int, family: str = "generic", seed: int = 0) -> QPData:
    """``n`` random CLF-CBF QP instances with ``m`` inputs (deterministic in ``seed``).

    Families: ``generic`` (standard normal data, p log-uniform in [1e-2, 1e2]),
    ``badly_scaled`` (each datum times 10^U(-4, 4), p in [1e-4, 1e4]), ``parallel`` /
    ``antiparallel`` (``L_gh = +-s L_gV``), ``near_parallel`` (angle ~1e-7 rad), and
    ``degenerate`` (``L_gV = 0`` or ``L_gh = 0``, half of the latter with ``c < 0``:
    infeasible).
    """
    if family not in FAMILIES:
        raise CbfkitError(f"family must be one of {FAMILIES}, got {family!r}")
    rng = np.random.default_rng([seed, m, FAMILIES.index(family)])
    LfV, Lfh = rng.standard_normal(n), rng.standard_normal(n)
    gV, ah = np.abs(rng.standard_normal(n)), rng.standard_normal(n)
    b, d = rng.standard_normal((n, m)), rng.standard_normal((n, m))
    p = 10.0 ** rng.uniform(-2, 2, n)
    if family == "badly_scaled":
        s = 10.0 ** rng.uniform(-4, 4, (6, n))
        LfV, gV, Lfh, ah = LfV * s[0], gV * s[0], Lfh * s[1], ah * s[1]
        b, d = b * s[2][:, None], d * s[3][:, None]
        p = 10.0 ** rng.uniform(-4, 4, n)
    elif family in ("parallel", "antiparallel"):
        sgn = 1.0 if family == "parallel" else -1.0
        d = sgn * 10.0 ** rng.uniform(-1, 1, n)[:, None] * b
    elif family == "near_parallel":
        e = rng.standard_normal((n, m)) * 1e-7
        d = 10.0 ** rng.uniform(-1, 1, n)[:, None] * (b + e * np.linalg.norm(b, axis=1, keepdims=True))
        d *= rng.choice([-1.0, 1.0], n)[:, None]
    elif family == "degenerate":
        k = rng.integers(0, 3, n)
        b[k == 0] = 0.0
        d[k >= 1] = 0.0
        # for L_gh = 0, k == 2 makes c = Lfh + alpha(h) < 0 (infeasible), k == 1 makes it >= 0
        cc = Lfh + ah
        flip = ((k == 2) & (cc >= 0)) | ((k == 1) & (cc < 0))
        Lfh, ah = np.where(flip, -Lfh, Lfh), np.where(flip, -ah, ah)
    return QPData(LfV, b, gV, Lfh, d, ah, p)


#: CLARABEL settings for the reference solves: tolerances 1e-12 (defaults 1e-8), tighter
#: iterative refinement and regularisation (measured: the median disagreement with the
#: closed form drops from ~4e-9 at the defaults to ~4e-13).
REF_TOL = 1e-12    # the gap and feasibility tolerances of CLARABEL_TIGHT (relative)
CLARABEL_TIGHT = dict(tol_gap_abs=1e-12, tol_gap_rel=1e-12, tol_feas=1e-12, tol_ktratio=1e-10,
                      iterative_refinement_reltol=1e-15, iterative_refinement_abstol=1e-15,
                      iterative_refinement_max_iter=30, static_regularization_constant=1e-10,
                      max_iter=500)


class CvxpyReference:
    """A parametrised cvxpy problem (DPP) for the CLF-CBF QP with ``m`` inputs, solved repeatedly.

    ``solve(a, b, c, d, p)`` returns ``(u, delta, lambda1, lambda2, status)`` (``status`` from
    :mod:`cbfkit.status`, through :func:`cbfkit.qp.cvxpy_solve`); the
    objective is ``1/2||u||^2 + 1/2 p delta^2`` so the duals are the paper's multipliers.
    """

    def __init__(self, m: int, solver: str = "CLARABEL", **opts):
        cp = require("cvxpy", "cvxpy")

        self.cp, self.m, self.solver = cp, m, solver
        self.opts = dict(CLARABEL_TIGHT) if (solver == "CLARABEL" and not opts) else opts
        self.u, self.dl = cp.Variable(m), cp.Variable()
        self.a, self.c = cp.Parameter(), cp.Parameter()
        self.b, self.d = cp.Parameter(m), cp.Parameter(m)
        self.sp = cp.Parameter(nonneg=True)                     # sqrt(p)
        self.cons = [self.a + self.b @ self.u <= self.dl, self.c + self.d @ self.u >= 0]
        obj = 0.5 * cp.sum_squares(self.u) + 0.5 * cp.square(self.sp * self.dl)
        self.prob = cp.Problem(cp.Minimize(obj), self.cons)

    def solve(self, a, b, c, d, p):
        from ..qp import cvxpy_solve

        self.a.value, self.c.value = float(a), float(c)
        self.b.value, self.d.value = np.asarray(b, float), np.asarray(d, float)
        self.sp.value = float(np.sqrt(p))
        st, _ = cvxpy_solve(self.prob, self.solver, **self.opts)
        if self.u.value is None:
            return None, np.nan, np.nan, np.nan, st
        return (np.array(self.u.value, float), float(self.dl.value),
                float(self.cons[0].dual_value), float(self.cons[1].dual_value), st)


def solve_reference(data: QPData, solver: str = "CLARABEL", **opts) -> dict:
    """Solve every instance of ``data`` with cvxpy (one parametrised problem, solved per instance).

    The problem is handed to the solver exactly as written in :class:`CvxpyReference` (no
    rescaling: rescaling the rows by their norms was tried and made CLARABEL less accurate on
    the badly scaled family). ``opts`` are solver options (default :data:`CLARABEL_TIGHT`).
    Returns arrays u ``(N, m)``, delta, lambda1, lambda2 ``(N,)`` (NaN where the solver
    returned no point) and status ``(N,)`` (:mod:`cbfkit.status`'s per-solve statuses).
    """
    n, m = data.LgV.shape
    ref = CvxpyReference(m, solver, **opts)
    a = data.LfV + data.gamma_V
    c = data.Lfh + data.alpha_h
    b, d, p = data.LgV, data.Lgh, np.broadcast_to(data.p, (n,))
    U, D, L1, L2 = np.full((n, m), np.nan), np.full(n, np.nan), np.full(n, np.nan), np.full(n, np.nan)
    status = []
    for i in range(n):
        u, dl, l1, l2, st = ref.solve(a[i], b[i], c[i], d[i], p[i])
        status.append(st)
        if u is not None:
            U[i], D[i], L1[i], L2[i] = u, dl, l1, l2
    return dict(u=U, delta=D, lambda1=L1, lambda2=L2, status=np.array(status))


def compare(sol: CLFCBFSolution, data: QPData, ref: dict, ref_tol: float = REF_TOL) -> dict:
    """Per-instance comparison of the closed form with a reference (from :func:`solve_reference`).

    Returns arrays: ``converged`` (reference status optimal), ``rel_err`` (``||z - z_ref||/||z||``
    with ``z = (u, delta)``, for cases 2-4; NaN elsewhere), ``case1_err`` (``||z_ref||`` over
    the input scale ``|a|/sqrt(|L_gV|^2 + 1/p) + |c|/|L_gh|`` in case 1), ``lam_rel_err``
    (relative multiplier error where our multiplier is > 0), ``infeasible_confirmed`` (False
    where we report infeasible and the reference does not), ``ref_false_infeasible`` (the
    reference claims infeasibility of a QP we solved with a certified optimum), and the
    attribution of a disagreement by magnitudes, relative to the tolerance ``ref_tol`` the
    reference was solved to (default :data:`REF_TOL`, that of :data:`CLARABEL_TIGHT`):

    * ``ref_beyond_tol``: the reference's own certificate fails at its tolerance (relative
      duality gap or primal infeasibility ``> ref_tol``) although it reported optimal;
    * ``tol_allowed``: the relative distance from the optimum that a feasible point with a
      relative gap of ``ref_tol`` can have. The cost is strongly convex with Hessian
      ``H = diag(1, ..., 1, p)``, so ``J(z) - J* >= 1/2 ||z - z*||_H^2`` and
      ``||z - z*|| <= sqrt(2 ref_tol (|J| + |g|) / min(1, p)) / ||z||`` (relative to ours);
    * ``ref_within_tol``: certificate within ``ref_tol`` and ``rel_err <= tol_allowed``:
      the disagreement is what the reference's tolerance permits, not an error of either.

    Our point's own certificate is checked separately (:func:`certificate`).
    """
    conv = ref["status"] == OPTIMAL
    z = np.concatenate([sol.u, sol.delta[..., None]], -1)
    zr = np.concatenate([np.nan_to_num(ref["u"]), np.nan_to_num(ref["delta"])[..., None]], -1)
    nz = np.linalg.norm(z, axis=-1)
    dz = np.linalg.norm(z - zr, axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.where(conv & (sol.case > 1) & (nz > 0), dz / nz, np.nan)
        a = data.LfV + data.gamma_V
        c = data.Lfh + data.alpha_h
        nb, nd = np.linalg.norm(data.LgV, axis=-1), np.linalg.norm(data.Lgh, axis=-1)
        scale = np.abs(a) / np.sqrt(nb**2 + 1 / data.p) + np.where(nd > 0, np.abs(c) / nd, 0.0)
        c1 = np.where(conv & (sol.case == 1), np.linalg.norm(zr, axis=-1) / np.maximum(scale, 1e-300), np.nan)
        lr = []
        for ours, theirs in ((sol.lambda1, ref["lambda1"]), (sol.lambda2, ref["lambda2"])):
            lr.append(np.where(conv & (ours > 0), np.abs(ours - theirs) / np.abs(ours), np.nan))
    lam_rel = np.fmax(lr[0], lr[1])
    cr = certificate(np.nan_to_num(ref["u"]), np.nan_to_num(ref["delta"]),
                     np.nan_to_num(ref["lambda1"]), np.nan_to_num(ref["lambda2"]), data)
    ref_tol = check_positive("ref_tol", ref_tol)
    ours = certificate(sol.u, sol.delta, sol.lambda1, sol.lambda2, data)
    beyond = conv & ((cr["gap"] > ref_tol) | (cr["infeasibility"] > ref_tol))
    with np.errstate(divide="ignore", invalid="ignore"):
        allowed = np.sqrt(2 * ref_tol * (np.abs(ours["J"]) + np.abs(ours["g"]))
                          / np.minimum(1.0, data.p)) / nz
    within = conv & ~beyond & (np.nan_to_num(rel) <= allowed)
    ref_infeasible = np.char.startswith(ref["status"].astype(str), INFEASIBLE)
    return dict(converged=conv, rel_err=rel, case1_err=c1, lam_rel_err=lam_rel,
                infeasible_confirmed=~(sol.case == 0) | ref_infeasible,
                ref_false_infeasible=ref_infeasible & (sol.case > 0),
                ref_beyond_tol=beyond, ref_within_tol=within, tol_allowed=allowed,
                ref_gap=cr["gap"], ref_infeasibility=cr["infeasibility"])


def enumerate_active_sets(data: QPData) -> tuple[np.ndarray, np.ndarray]:
    """Brute-force reference: solve the KKT equations of all four active sets, keep the KKT point.

    Independent of the case formulas: for each active set the linear system
    ``[I 0 A^T; 0 p -e; A -e 0] [u; delta; mu] = [0; 0; -r]`` is solved with
    ``numpy.linalg.lstsq`` per instance (slow, for tests on small batches). Every test is
    relative to the magnitudes involved (a backward-error test: row norm times the largest
    unknown), so it does not depend on the last bits of the solve (the multipliers can be
    large): a candidate is kept if its multipliers are >= 0, it is primal feasible and it
    solves its system, each up to ``1e-9`` of the size of the terms;
    among the kept candidates (ties at the boundary between two cases keep both) the one with
    the smallest objective ``|u|^2/2 + p delta^2/2`` is returned. Returns ``(z, case)`` with
    ``z = (u, delta)`` of shape ``(N, m+1)`` and the case (0 if none fits).
    """
    a = data.LfV + data.gamma_V
    c = data.Lfh + data.alpha_h
    n, m = data.LgV.shape
    z_out, case_out = np.zeros((n, m + 1)), np.zeros(n, int)
    rtol = 1e-9
    for i in range(n):
        b, d, p = data.LgV[i], data.Lgh[i], data.p[i]
        # constraints as G z <= hvec with z = (u, delta): [b, -1] z <= -a ; [-d, 0] z <= c
        G = np.array([np.r_[b, -1.0], np.r_[-d, 0.0]])
        hv = np.array([-a[i], c[i]])
        H = np.diag(np.r_[np.ones(m), p])
        best = None
        for case, act in ((1, []), (2, [0]), (3, [1]), (4, [0, 1])):
            k = len(act)
            K = np.zeros((m + 1 + k, m + 1 + k))
            K[:m + 1, :m + 1] = H
            K[:m + 1, m + 1:] = G[act].T
            K[m + 1:, :m + 1] = G[act]
            rhs = np.r_[np.zeros(m + 1), hv[act]]
            sol, *_ = np.linalg.lstsq(K, rhs, rcond=None)
            z, mu = sol[:m + 1], sol[m + 1:]
            solved = np.all(np.abs(K @ sol - rhs) <= rtol * (np.abs(K).sum(1) * np.abs(sol).max() + np.abs(rhs)) + 1e-300)
            dual_ok = np.all(mu >= -rtol * (1 + np.abs(mu).max(initial=0)))
            primal_ok = np.all(G @ z - hv <= rtol * (np.abs(hv) + np.abs(G).sum(1) * np.abs(z).max()) + 1e-300)
            if solved and dual_ok and primal_ok:
                J = 0.5 * z[:m] @ z[:m] + 0.5 * p * z[m] ** 2
                if best is None or J < best[0]:
                    best = (J, z, case)
        if best is not None:
            z_out[i], case_out[i] = best[1], best[2]
    return z_out, case_out


# --------------------------------------------------------------------------- sympy derivation

def kkt_symbolic(m: int = 2) -> dict:
    """The Lagrangian and KKT conditions of the CLF-CBF QP with sympy (``m`` inputs).

    Returns a dict with the symbols (``u``, ``delta``, ``lam1``, ``lam2``, ``LfV``, ``LgV``,
    ``gamma``, ``Lfh``, ``Lgh``, ``alpha``, ``p``), the Lagrangian ``L``, the stationarity
    equations ``stationarity`` (list, = 0), the constraint functions ``g1`` (CLF, <= 0) and
    ``g2`` (CBF, >= 0), and ``cases``: for each active set {1, 2, 3, 4} sympy's solution of
    the stationarity equations plus the active constraints, as a dict symbol -> expression.
    """
    sp = require("sympy", "sympy")

    u = sp.Matrix(sp.symbols(f"u1:{m + 1}", real=True))
    LgV = sp.Matrix([sp.symbols(f"L_gV{i}", real=True) for i in range(1, m + 1)]).T
    Lgh = sp.Matrix([sp.symbols(f"L_gh{i}", real=True) for i in range(1, m + 1)]).T
    delta, lam1, lam2 = sp.symbols("delta lambda1 lambda2", real=True)
    LfV, Lfh, gamma, alpha = sp.symbols("L_fV L_fh gamma(V) alpha(h)", real=True)
    p = sp.symbols("p", positive=True)
    g1 = LfV + (LgV * u)[0] + gamma - delta                  # CLF constraint, <= 0
    g2 = Lfh + (Lgh * u)[0] + alpha                          # CBF constraint, >= 0
    L = sp.Rational(1, 2) * (u.T * u)[0] + sp.Rational(1, 2) * p * delta**2 + lam1 * g1 - lam2 * g2
    stat = [sp.diff(L, ui) for ui in u] + [sp.diff(L, delta)]
    unknowns = list(u) + [delta, lam1, lam2]
    cases = {}
    for case, extra in ((1, [lam1, lam2]), (2, [g1, lam2]), (3, [lam1, g2]), (4, [g1, g2])):
        sol = sp.solve(stat + extra, unknowns, dict=True)
        cases[case] = {k: sp.simplify(v) for k, v in sol[0].items()}
    return dict(u=u, delta=delta, lam1=lam1, lam2=lam2, LfV=LfV, LgV=LgV, gamma=gamma, Lfh=Lfh,
                Lgh=Lgh, alpha=alpha, p=p, L=L, stationarity=stat, g1=g1, g2=g2, cases=cases,
                complementary=[sp.Eq(lam1 * g1, 0), sp.Eq(lam2 * g2, 0)])


def evaluate_symbolic_case(sym: dict, case: int, data: QPData, i: int = 0) -> dict:
    """Numerical value of sympy's case-``case`` solution at instance ``i`` of ``data``."""
    sp = require("sympy", "sympy")

    m = len(sym["u"])
    subs = {sym["LfV"]: data.LfV[i], sym["gamma"]: data.gamma_V[i], sym["Lfh"]: data.Lfh[i],
            sym["alpha"]: data.alpha_h[i], sym["p"]: data.p[i]}
    for j in range(m):
        subs[sym["LgV"][j]] = data.LgV[i, j]
        subs[sym["Lgh"][j]] = data.Lgh[i, j]
    sol = sym["cases"][case]
    out = {}
    for name, s in (("delta", sym["delta"]), ("lambda1", sym["lam1"]), ("lambda2", sym["lam2"])):
        out[name] = float(sp.N(sol.get(s, s).subs(subs), 30))
    out["u"] = np.array([float(sp.N(sol.get(ui, ui).subs(subs), 30)) for ui in sym["u"]])
    return out


# --------------------------------------------------------------------------- the CBF-QP, m <= 2
# An exact reference for cbfkit.qp.cbf_qp with one or two inputs (issue 25): every candidate of
# the finite candidate set, in rational arithmetic, and the judgement of a solver's answer.
# Written independently of cbfkit.qp's exact path (which stops at the first KKT point): here
# every candidate is formed and the feasible one of least exact cost wins.

#: a reported ``"optimal"`` point may violate a row or bound by this much of its own terms
HARNESS_VIOL = 1e-9
#: ... and cost at most this much more (relative) than the exact optimum; the exact paths
#: (closed form, enumeration) must also lie within this relative distance of it
HARNESS_OPT = 1e-9


def _fr_rows(u_ref, A, b, u_min, u_max, loosen: float = 0.0):
    from fractions import Fraction as Fr
    m = len(u_ref)
    rows = []
    for a, bi in zip(np.asarray(A, float).reshape(-1, m).tolist(), np.asarray(b, float).reshape(-1).tolist()):
        fb = Fr(bi)
        rows.append(([Fr(x) for x in a], fb - Fr(loosen) * abs(fb)))
    for lim, sg in ((u_min, 1), (u_max, -1)):
        if lim is None:
            continue
        for j, v in enumerate(np.broadcast_to(np.asarray(lim, float), (m,)).tolist()):
            if np.isfinite(v):
                fv = Fr(v)
                e = [Fr(0)] * m
                e[j] = Fr(sg)
                rows.append((e, sg * fv - Fr(loosen) * abs(fv)))
    return rows


def exact_cbf_qp(u_ref, A, b, u_min=None, u_max=None, loosen: float = 0.0):
    """The exact minimiser of ``||u - u_ref||^2`` s.t. ``A u >= b``, ``u_min <= u <= u_max``
    (``m = 1`` or ``2``), over the floats' exact rational values.

    ``loosen``: every row's ``b_i`` lowered by ``loosen |b_i|`` and every bound widened by
    ``loosen |bound|`` (the problem an infeasibility certificate must survive).

    Returns ``(u, J)`` as ``fractions.Fraction`` (``u`` a list), or ``(None, None)`` if the
    problem is infeasible.
    """
    from fractions import Fraction as Fr
    m = len(u_ref)
    if m not in (1, 2):
        raise CbfkitError(f"exact_cbf_qp handles m = 1 or 2 inputs, got m = {m}")
    C = _fr_rows(u_ref, A, b, u_min, u_max, loosen)
    ur = [Fr(x) for x in np.asarray(u_ref, float).tolist()]
    cands = [ur]
    for a, bi in C:
        n2 = sum(x * x for x in a)
        if n2:
            t = (bi - sum(x * y for x, y in zip(a, ur))) / n2
            cands.append([x + t * y for x, y in zip(ur, a)])
    if m == 2:
        for i, ((p0, p1), bp) in enumerate(C):
            for (q0, q1), bq in C[i + 1:]:
                det = p0 * q1 - p1 * q0
                if det:
                    cands.append([(bp * q1 - p1 * bq) / det, (p0 * bq - q0 * bp) / det])
    best = None
    for u in cands:
        J = sum((x - y) ** 2 for x, y in zip(u, ur))
        if best is not None and J >= best[1]:
            continue
        if all(sum(x * y for x, y in zip(a, u)) >= bi for a, bi in C):
            best = (u, J)
    return best if best is not None else (None, None)


def exact_violation(u, A, b, u_min=None, u_max=None) -> float:
    """Largest violation of a row or bound at the float point ``u``, exactly, relative to that
    constraint's own terms at ``u`` (``|b_i| + sum_j |a_ij| |u_j|``; a bound: ``|lim| + |u_j|``)."""
    from fractions import Fraction as Fr
    uf = [Fr(x) for x in np.asarray(u, float).tolist()]
    worst = Fr(0)
    for a, bi in _fr_rows(uf, A, b, u_min, u_max):
        s = sum(x * y for x, y in zip(a, uf)) - bi
        if s < 0:
            sc = abs(bi) + sum(abs(x * y) for x, y in zip(a, uf))
            worst = max(worst, -s / sc if sc else Fr(1))
    return float(worst)


def judge(status: str, u, u_ref, A, b, u_min=None, u_max=None, *, exact_method: bool = False,
          ref=None) -> str:
    """Classify one answer of a CBF-QP solver (``m <= 2``) against :func:`exact_cbf_qp`.

    Returns ``"ok"`` or one of ``"optimal_violating"`` (a row or bound broken by more than
    :data:`HARNESS_VIOL` of its own terms), ``"optimal_suboptimal"`` (exact cost above
    ``J* (1 + HARNESS_OPT)`` plus ``(HARNESS_OPT s)^2``, ``s = max(|u_ref|, |u*|)``; for an
    ``exact_method`` also a distance to ``u*`` above ``HARNESS_OPT s``), ``"infeasible_but_feasible"``
    (``"infeasible"`` although the rows loosened by :data:`cbfkit.qp.CERT_RTOL` admit a point),
    ``"missed"`` (``"solver_error"`` / ``"optimal_inaccurate"`` on an exactly feasible QP: counted,
    not a wrong answer). ``ref``: the precomputed ``(exact, loosened)`` pair of
    :func:`exact_cbf_qp` results.
    """
    from fractions import Fraction as Fr
    from ..qp import CERT_RTOL
    if ref is None:
        ref = (exact_cbf_qp(u_ref, A, b, u_min, u_max), exact_cbf_qp(u_ref, A, b, u_min, u_max, CERT_RTOL))
    (us, Js), (ul, _) = ref
    if status == "optimal":
        if exact_violation(u, A, b, u_min, u_max) > HARNESS_VIOL:
            return "optimal_violating"
        if us is None:
            return "ok"                              # infeasible by less than the tolerance
        ur = [Fr(x) for x in np.asarray(u_ref, float).tolist()]
        uf = [Fr(x) for x in np.asarray(u, float).tolist()]
        J = sum((x - y) ** 2 for x, y in zip(uf, ur))
        s2 = max(sum(x * x for x in ur), sum(x * x for x in us))
        if J > Js * (1 + Fr(HARNESS_OPT)) + Fr(HARNESS_OPT) ** 2 * s2:
            return "optimal_suboptimal"
        if exact_method and sum((x - y) ** 2 for x, y in zip(uf, us)) > Fr(HARNESS_OPT) ** 2 * s2:
            return "optimal_suboptimal"
        return "ok"
    if status == "infeasible":
        return "infeasible_but_feasible" if ul is not None else "ok"
    return "missed" if us is not None else "ok"


#: instance families of the differential harness (:func:`cbf_qp_instance`)
CBF_QP_FAMILIES = ("plain", "scale", "big_nominal", "parallel", "antiparallel", "tip", "duplicate",
                   "tight_box", "m1")


def cbf_qp_instance(family: str, rng: np.random.Generator):
    """One random CBF-QP ``(u_ref, A, b, u_min, u_max)`` of a harness family (``m <= 2``).

    ``plain``: 1-4 Gaussian rows, bounds in 40 %; ``scale``: rows and offsets scaled by
    independent factors over 16 decades; ``big_nominal``: a nominal input of 1e3..1e10 (a
    high-gain or saturating law), bounds in 70 %; ``parallel``: 2-4 rows that are multiples of
    one direction up to a perturbation of 1e-16..1e-5; ``antiparallel``: a slab or wedge of two
    rows at an angle 1e-16..1e-2 from anti-parallel and width +-1e-15..1 (a gap between two
    obstacles), with a third row in half the cases; ``tip``: two lines meeting at a small angle
    with ``u_ref`` beyond the wedge's tip (the tip is the minimiser); ``duplicate``: a row
    repeated, scaled by a power of two or not; ``tight_box``: a box of width 1e-14..1e-2 with a
    row through (or just past) a corner; ``m1``: one input, 0-2 rows, a bound interval of width
    1e-14..10.
    """
    m = 1 if family == "m1" else 2
    k = int(rng.integers(1, 5))
    u_ref = rng.normal(size=m) * 2.0
    A = rng.normal(size=(k, m))
    b = rng.normal(size=k)
    lo = hi = None
    bounds = rng.random() < 0.4
    if family == "scale":
        A = A * 10.0 ** rng.uniform(-8, 8, size=(k, 1))
        b = b * 10.0 ** rng.uniform(-8, 8, size=k)
    elif family == "big_nominal":
        u_ref = rng.normal(size=m) * 10.0 ** rng.uniform(3, 10)
        bounds = rng.random() < 0.7
    elif family == "parallel":
        k = int(rng.integers(2, 5))
        d = rng.normal(size=m)
        A = np.array([d * rng.choice([-1, 1]) * 10.0 ** rng.uniform(-2, 2)
                      + 10.0 ** rng.uniform(-16, -5) * rng.normal(size=m) for _ in range(k)])
        b = rng.normal(size=k) * np.abs(A).sum(axis=1)
    elif family in ("antiparallel", "tip"):
        d = rng.normal(size=2)
        d /= np.linalg.norm(d)
        ang = 10.0 ** rng.uniform(-16, -2)
        rot = np.array([[np.cos(ang), -np.sin(ang)], [np.sin(ang), np.cos(ang)]])
        a2 = -(rot @ d)
        p = rng.normal(size=2) * 3.0                    # a point on the first line
        if family == "tip":                              # both lines through p: the tip
            A = np.array([d, a2])
            b = A @ p
            u_ref = p - (d + a2) / np.linalg.norm(d + a2) * 10.0 ** rng.uniform(-1, 2) if np.any(d + a2) else p
        else:
            w = 10.0 ** rng.uniform(-15, 0) * rng.choice([1.0, 1.0, -1.0])
            A = np.array([d, a2])
            b = np.array([d @ p, a2 @ p - w])
            u_ref = rng.normal(size=2) * 10.0 ** rng.uniform(-1, 3)
        A = A * 10.0 ** rng.uniform(-3, 3, size=(2, 1))
        b = b * np.linalg.norm(A, axis=1)
        if rng.random() < 0.5:
            A = np.vstack([A, rng.normal(size=(1, 2))])
            b = np.append(b, rng.normal() - 3.0)
        bounds = rng.random() < 0.3
        if bounds:
            c = rng.normal(size=2) * 3
            lo, hi = c - 50.0, c + 50.0
    elif family == "duplicate":
        f = rng.choice([1.0, 2.0, 0.5, 3.0, 1e-7, 1e7])
        A = np.vstack([A, A[:1] * f])
        b = np.append(b, b[0] * f)
    elif family == "tight_box":
        c = rng.normal(size=m)
        wd = 10.0 ** rng.uniform(-14, -2)
        lo, hi = c - wd, c + wd
        a = rng.normal(size=m)
        corner = c + wd * np.sign(a)
        gap = 10.0 ** rng.uniform(-16, -1) * wd * np.abs(a).sum() * rng.choice([1.0, 1.0, -1.0])
        A = np.vstack([A[:k - 1] * 1e-3, a])
        b = np.append(-np.abs(b[:k - 1]) - 10.0, a @ corner - gap)
        bounds = False
    elif family == "m1":
        k = int(rng.integers(0, 3))
        A = rng.normal(size=(k, 1)) * 10.0 ** rng.uniform(-6, 6)
        b = rng.normal(size=k) * 10.0 ** rng.uniform(-6, 6)
        u_ref = rng.normal(size=1) * 10.0 ** rng.uniform(-3, 6)
        if rng.random() < 0.7:
            c, wd = rng.normal(), 10.0 ** rng.uniform(-14, 1)
            lo, hi = np.array([c - wd]), np.array([c + wd])
        bounds = False
    if bounds and lo is None:
        c = rng.normal(size=m)
        wd = np.abs(rng.normal(size=m)) + 10.0 ** rng.uniform(-12, 0)
        lo, hi = c - wd, c + wd
    return (np.asarray(u_ref, float), np.ascontiguousarray(A, float).reshape(-1, m), np.asarray(b, float),
            lo, hi)


def cbf_qp_methods(u_ref, A, lo, hi) -> list:
    """The methods of :func:`cbfkit.qp.cbf_qp` that accept this instance (besides cvxpy)."""
    m, k = u_ref.size, A.shape[0]
    bounded = lo is not None or hi is not None
    out = ["auto", "daqp"]
    if not bounded and k <= 2:
        out.append("closed_form")
    if (m == 2 and not bounded) or (m == 1 and k <= 1):
        out.append("enumerate")
    return out


def run_cbf_qp_differential(n_per_family: int, seed: int = 0, cvxpy_every: int = 5,
                            families=CBF_QP_FAMILIES) -> dict:
    """The differential harness: ``n_per_family`` instances of each family through every
    method of :func:`cbfkit.qp.cbf_qp` (cvxpy on every ``cvxpy_every``-th instance) and
    :func:`cbfkit.qp.cbf_qp_batch` (the instances without bounds, grouped by shape), each
    answer judged by :func:`judge` against :func:`exact_cbf_qp`.

    Returns ``{"instances", "answers", "counts": {verdict: n}, "by": {"family/method": {verdict: n}},
    "examples": [first few wrong answers]}``.
    """
    from ..qp import CERT_RTOL, cbf_qp, cbf_qp_batch
    counts, by, examples = {}, {}, []
    n_inst = n_ans = 0

    def note(fam, meth, verdict, inst, status, u):
        nonlocal n_ans
        n_ans += 1
        counts[verdict] = counts.get(verdict, 0) + 1
        d = by.setdefault(f"{fam}/{meth}", {})
        d[verdict] = d.get(verdict, 0) + 1
        if verdict not in ("ok", "missed") and len(examples) < 20:
            examples.append(dict(family=fam, method=meth, verdict=verdict, status=status,
                                 u=None if u is None else np.asarray(u).tolist(),
                                 instance=[None if v is None else np.asarray(v).tolist() for v in inst]))

    for fi, fam in enumerate(families):
        rng = np.random.default_rng([seed, fi])
        groups = {}
        for i in range(n_per_family):
            inst = cbf_qp_instance(fam, rng)
            u_ref, A, b, lo, hi = inst
            n_inst += 1
            ref = (exact_cbf_qp(*inst), exact_cbf_qp(*inst, loosen=CERT_RTOL))
            meths = cbf_qp_methods(u_ref, A, lo, hi) + (["cvxpy"] if i % cvxpy_every == 0 else [])
            for meth in meths:
                r = cbf_qp(u_ref, A, b, lo, hi, method=meth)
                exact_method = meth in ("closed_form", "enumerate") or r.method in ("closed_form", "enumerate")
                note(fam, meth, judge(r.status, r.u, *inst, exact_method=exact_method, ref=ref), inst, r.status, r.u)
            if lo is None and hi is None:
                groups.setdefault(A.shape, []).append((inst, ref))
        for shape, items in groups.items():
            U = np.array([it[0][0] for it in items])
            out = cbf_qp_batch(U, np.array([it[0][1] for it in items]), np.array([it[0][2] for it in items]))
            for j, (inst, ref) in enumerate(items):
                st = str(out.status[j])
                exact_method = str(out.method[j]) in ("closed_form", "enumerate")
                note(fam, "batch", judge(st, out.u[j], *inst, exact_method=exact_method, ref=ref), inst, st, out.u[j])
    return dict(instances=n_inst, answers=n_ans, counts=counts, by=by, examples=examples)
