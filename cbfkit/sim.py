"""Closed-loop simulation of a continuous control-affine system under a sampled controller.

The controller is evaluated every ``dt`` seconds and its input held constant (zero-order
hold) while the dynamics are integrated with ``substeps`` classical RK4 steps.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Callable, Mapping, NamedTuple

import numpy as np

from .errors import CbfkitError, CbfkitWarning, SolverError, as_array, check_int, check_positive, is_complex
from .status import COMPLETED, INFEASIBLE, OPTIMAL, RUN_STATUSES, SOLVE_STATUSES, SOLVER_ERROR

#: default cap on the number of control periods of one :func:`simulate` call
MAX_STEPS = 1_000_000


class ControlStep(NamedTuple):
    """What a controller returns at one sample.

    u : ``(m,)`` applied input (``None`` if the controller failed)
    u_ref : ``(m,)`` nominal input before filtering
    h : ``(k,)`` barrier values at the sample
    status : solve status from :data:`cbfkit.status.SOLVE_STATUSES` ("optimal" when fine)
    """

    u: np.ndarray | None
    u_ref: np.ndarray
    h: np.ndarray
    status: str = OPTIMAL


@dataclass(frozen=True, eq=False, repr=False)
class Trajectory:
    """A closed-loop run: the one run result of cbfkit.

    :func:`simulate` returns it, and so do the library's other run functions
    (:func:`cbfkit.mpc.dcbf.run_dcbf_mpc`, :func:`cbfkit.hocbf.run_hocbf_qp`,
    :func:`cbfkit.wmr.run`, :func:`cbfkit.multi_agent.run`). ``T`` is the number of inputs
    applied.

    Attributes
    ----------
    t : ``(T+1,)``
        Sample times (s), ``t[0] = 0``.
    x : ``(T+1, n)``
        States at the sample times.
    u : ``(T, m)``
        Input applied from ``t[i]`` to ``t[i+1]`` (zero-order hold).
    u_ref : ``(T, m)``
        Nominal input before filtering (an MPC, which has no separate nominal law, stores
        ``u`` itself).
    h : ``(T+1, k)``
        Barrier values at the sample times (one column per barrier), finite; only in a run
        that a failed solve ended may the last row (the state where it stopped) hold NaN or
        inf, a barrier that could not be evaluated there (:attr:`min_h` skips those).
    status : str
        How the run ended, one of :data:`cbfkit.status.RUN_STATUSES`: ``"completed"`` (reached
        its end condition: the horizon, or the goal of a goal-seeking run), ``"max_steps"``
        (a goal-seeking run used its step limit), ``"infeasible"`` or ``"solver_error"`` (a
        solve failed and ended the run; the trajectory up to it is kept).
    step_status : tuple of str, length :attr:`steps`
        Status of every solve, from :data:`cbfkit.status.SOLVE_STATUSES`: one per applied
        input, plus the failed solve that ended the run, if one did.
    message : str
        Details: where and why a run stopped, retries, fallbacks, solver codes ("" if none).
    info : mapping (read-only)
        Run-specific scalars and arrays (e.g. ``total_cost``, ``solve_ms``, ``gamma``,
        ``N``, ``centers``, ``clearance``); each entry also reads as an attribute,
        ``run.total_cost is run.info["total_cost"]``.

    Derived: :attr:`completed`, :attr:`steps`, :attr:`min_h`, :attr:`start_safe`,
    :attr:`stalled`.
    """

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    u_ref: np.ndarray
    h: np.ndarray
    status: str
    step_status: tuple = ()
    message: str = ""
    info: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self):
        if self.status not in RUN_STATUSES:
            raise CbfkitError(f"status must be one of {RUN_STATUSES}, got {self.status!r}")
        if not isinstance(self.info, Mapping) or not all(isinstance(k, str) for k in self.info):
            raise CbfkitError(f"info must be a mapping with str keys (run-specific entries), got {self.info!r}"[:300])
        for name in ("t", "x", "u", "u_ref", "h"):
            v = getattr(self, name)
            if is_complex(v):
                raise CbfkitError(f"{name} must be real, got a complex array")
            if not isinstance(v, np.ndarray) or v.dtype.kind != "f":
                try:
                    object.__setattr__(self, name, np.asarray(v, dtype=float))
                except (TypeError, ValueError):
                    raise CbfkitError(f"{name} must be a numeric array, got {type(v).__name__}") from None
        shadowed = sorted(k for k in self.info if hasattr(type(self), k) or k in self.__dataclass_fields__)
        if shadowed:
            raise CbfkitError(f"info keys {shadowed} are names of Trajectory attributes; rename them")
        if isinstance(self.step_status, str):
            raise CbfkitError(f"step_status must be a sequence of statuses, got the string {self.step_status!r}")
        object.__setattr__(self, "step_status", tuple(self.step_status))
        bad = sorted({repr(s) for s in self.step_status if s not in SOLVE_STATUSES})
        if bad:
            raise CbfkitError(f"step_status entries must be in {SOLVE_STATUSES} (cbfkit.status), got {', '.join(bad)}")
        object.__setattr__(self, "info", MappingProxyType(dict(self.info)))
        _check_run_arrays(self)

    def __getattr__(self, name: str):
        # only called when normal lookup fails: the info entries read as attributes
        prop = getattr(type(self), name, None)
        if isinstance(prop, property):
            return prop.fget(self)      # the property raised an AttributeError: raise that one again
        if not name.startswith("__") and name != "info":
            info = self.__dict__.get("info", {})
            if name in info:
                return info[name]
        raise AttributeError(f"{type(self).__name__!s} has no attribute or info entry {name!r}")

    def __reduce__(self):
        # a mappingproxy does not pickle: rebuild from a plain dict (process pools, joblib)
        return (type(self), (self.t, self.x, self.u, self.u_ref, self.h, self.status,
                             self.step_status, self.message, dict(self.info)))

    def __repr__(self) -> str:
        shapes = ", ".join(f"{k}={np.shape(getattr(self, k))}" for k in ("x", "u", "h"))
        t_end = f"{float(self.t[-1]):.6g}" if len(self.t) else "nan"
        return (f"Trajectory(status={self.status!r}, steps={self.steps}, t_end={t_end} s, {shapes}, "
                f"min_h={self.min_h:.6g}, message={self.message!r}, info=[{', '.join(self.info)}])")

    @property
    def completed(self) -> bool:
        """True if the run reached its end condition (``status == "completed"``)."""
        return self.status == COMPLETED

    @property
    def steps(self) -> int:
        """Number of solves (control samples evaluated), the failed one included."""
        return len(self.step_status)

    @property
    def min_h(self) -> float:
        """Smallest barrier value over the run (``nan`` without barriers)."""
        h = self.h
        if h.size:
            h = h[np.isfinite(h)]            # a failed run's last row may hold NaN (see h)
        return float(np.min(h)) if h.size else float("nan")

    @property
    def start_safe(self) -> bool:
        """True if every barrier is >= 0 at t = 0 (else the safety claim starts only once h >= 0)."""
        return bool(np.all(self.h[0] >= 0)) if self.h.size else False

    @property
    def stalled(self) -> bool:
        """True if the run ended held by the filter: at the last sample the filter removed at least
        :data:`STALL_FRACTION` of a nonzero nominal input (``||u - u_ref|| >= 0.99 ||u_ref||``).

        That is an equilibrium of the closed loop that the nominal law did not ask for, typically
        on the boundary of the safe set: the nominal law's goal lies in the unsafe set, or a
        deadlock (chapter 6). ``completed`` alone does not show it."""
        if not len(self.u):
            return False
        u, ur = self.u[-1], self.u_ref[-1]
        n_ref = float(np.linalg.norm(ur))
        scale = float(np.max(np.linalg.norm(self.u_ref, axis=1)))
        return n_ref > 1e-9 * (1.0 + scale) and float(np.linalg.norm(u - ur)) >= STALL_FRACTION * n_ref


def _check_run_arrays(run: Trajectory) -> None:
    """The shapes and values of a :class:`Trajectory`'s arrays, ``T = len(u)`` (audit 3, finding
    6): ``t (T+1,)`` finite and increasing, ``x (T+1, n)``, ``u`` and ``u_ref (T, m)``,
    ``h (T+1, k)`` finite (but for its last row when a failed solve ended the run: the barrier
    may not be evaluable where the run stopped), and ``T`` statuses (``T+1`` when a failed solve
    ended the run: status ``"infeasible"`` or ``"solver_error"``). A :class:`CbfkitError` names
    the array."""
    t, x, u, u_ref, h = run.t, run.x, run.u, run.u_ref, run.h
    if u.ndim != 2:
        raise CbfkitError(f"u must have shape (T, m) (T inputs applied), got {u.shape}")
    T = u.shape[0]
    want = {"t": (t, (T + 1,)), "x": (x, (T + 1, None)), "u_ref": (u_ref, u.shape), "h": (h, (T + 1, None))}
    for name, (a, shape) in want.items():
        if a.ndim != len(shape) or any(s is not None and s != d for s, d in zip(shape, a.shape)):
            txt = "(" + ", ".join("any" if s is None else str(s) for s in shape) + (",)" if len(shape) == 1 else ")")
            raise CbfkitError(f"{name} must have shape {txt} for T = {T} inputs (u {u.shape}), got {a.shape}")
    failed_last = run.status in (INFEASIBLE, SOLVER_ERROR) and len(run.step_status) == T + 1
    for name, a in (("t", t), ("x", x), ("u", u), ("u_ref", u_ref), ("h", h[:-1] if failed_last else h)):
        if not np.all(np.isfinite(a)):
            raise CbfkitError(f"{name} must be finite (no NaN or inf), got {np.count_nonzero(~np.isfinite(a))} "
                              f"non-finite entries")
    if T and not np.all(np.diff(t) > 0):
        raise CbfkitError("t (sample times) must be increasing")
    allowed = (T, T + 1) if run.status in (INFEASIBLE, SOLVER_ERROR) else (T,)
    if len(run.step_status) not in allowed:
        raise CbfkitError(f"step_status must have {' or '.join(map(str, allowed))} entries for T = {T} inputs and "
                          f"status {run.status!r} (one per input, plus the failed solve that ended the run), got "
                          f"{len(run.step_status)}")


STALL_FRACTION = 0.99
"""Share of the nominal input the filter must remove at the last sample for :attr:`Trajectory.stalled`."""


def simulate(system, controller: Callable[[float, np.ndarray], ControlStep], x0, t_final: float,
             dt: float, *, substeps: int = 4, on_failure: str = "raise",
             barrier_values: Callable[[np.ndarray], np.ndarray] | None = None,
             stop: Callable[[float, np.ndarray], bool] | None = None,
             disturbance: Callable[[float, np.ndarray], np.ndarray] | None = None,
             max_steps: int = MAX_STEPS,
             integrator: Callable[..., np.ndarray] | None = None) -> Trajectory:
    """Simulate ``x' = f(x) + g(x) u`` with ``u = controller(t, x).u`` held over each ``dt``.

    Parameters
    ----------
    system : ControlAffine
    controller : ``(t, x) -> ControlStep``
    x0 : ``(n,)`` initial state
    t_final : float  horizon in s (> 0), rounded to ``round(t_final / dt)`` periods; at least one
    dt : float  control period in s (> 0)
    substeps : int  RK4 steps per control period (>= 1)
    on_failure : ``"raise"`` (SolverError naming the time) or ``"stop"`` (truncate; the run's
        ``status`` is then ``"infeasible"`` if the controller said so, else ``"solver_error"``)
    barrier_values : ``x -> (k,)`` used for the final state's ``h`` (default: last ``h`` repeated)
    stop : optional ``(t, x) -> bool``; the run ends early when it returns True
    disturbance : optional ``(t, x) -> (n,)`` additive term ``d`` in ``x' = f + g u + d``,
        evaluated at each sample and held over the period (like the input)
    max_steps : int  cap on ``round(t_final / dt)``; a longer run raises :class:`CbfkitError`
        instead of running (and growing its lists) for ever
    integrator : optional ``(x, u, h, d) -> x`` replacing one generic RK4 substep over
        ``system.f`` / ``system.g`` by the same step specialised to ``system`` (e.g.
        :func:`rk4_unicycle` for :func:`cbfkit.dynamics.unicycle`); ``d`` is the held
        disturbance or ``None``

    Returns
    -------
    Trajectory
        ``status`` ``"completed"`` if the run reached ``t_final`` or ``stop`` ended it; ``info``
        is empty.

    Raises
    ------
    CbfkitError
        For bad arguments, a horizon shorter than one period or longer than ``max_steps``
        periods, and non-finite ``h`` (or a wrongly shaped input) returned by the controller.
    SolverError
        When the controller fails and ``on_failure="raise"``, or the state becomes non-finite.
    """
    x = system.check_state(x0, "x0")
    t_final = check_positive("t_final", t_final)
    dt = check_positive("dt", dt)
    substeps = check_int("substeps", substeps, 1)
    if on_failure not in ("raise", "stop"):
        raise CbfkitError(f"on_failure must be 'raise' or 'stop', got {on_failure!r}")
    max_steps = check_int("max_steps", max_steps, 1)
    n_steps = round(t_final / dt)
    if n_steps < 1:
        raise CbfkitError(f"t_final = {t_final!r} s is shorter than half a control period dt = {dt!r} s: "
                          "t_final / dt must round to at least 1 step")
    if n_steps > max_steps:
        raise CbfkitError(f"t_final / dt = {t_final!r} / {dt!r} = {n_steps} steps exceeds max_steps = "
                          f"{max_steps}; shorten t_final, enlarge dt or raise max_steps")
    ts, xs, us, urefs, hs, stats = [0.0], [x.copy()], [], [], [], []
    status, message = COMPLETED, ""
    h_sub = dt / substeps
    step_rk4 = (lambda z, u, h, d: _rk4(system, z, u, h, d)) if integrator is None else integrator
    for k in range(n_steps):
        t = k * dt
        step = controller(t, x)
        # a failed solve may come with barrier values that are not finite (the filter reports
        # "solver_error" for rows that are not finite): the failure is handled below
        hs.append(_barrier_row(step.h, t, finite=step.status == OPTIMAL))
        if len(hs[-1]) != len(hs[0]):
            raise CbfkitError(f"the controller's h (barrier values) has {len(hs[-1])} entries at t = {t:.3f} s "
                              f"(step {k}) and {len(hs[0])} at t = 0: a run's barriers must not change")
        if k == 0 and np.any(hs[0] < 0):
            warnings.warn(f"x0 = {np.round(x, 6).tolist()} starts outside the safe set: h(x0) = "
                          f"{np.round(hs[0], 6).tolist()} (barriers with h < 0: "
                          f"{np.flatnonzero(hs[0] < 0).tolist()}); a CBF filter steers back towards "
                          "h >= 0, but no safety is claimed before h >= 0 (Trajectory.start_safe)",
                          CbfkitWarning, stacklevel=2)
        if step.status not in SOLVE_STATUSES:
            raise CbfkitError(f"the controller returned status {step.status!r} at t = {t:.3f} s (step {k}); "
                              f"a ControlStep's status must be one of {SOLVE_STATUSES} (cbfkit.status)")
        if step.u is None or step.status != OPTIMAL:
            if on_failure == "raise":
                raise SolverError(f"controller failed at t = {t:.3f} s (step {k}) with status "
                                  f"{step.status!r} at state {np.round(x, 6).tolist()}")
            status = INFEASIBLE if step.status == INFEASIBLE else SOLVER_ERROR
            message = (f"controller returned status {step.status!r} at t = {t:.3f} s (step {k}); "
                       "the run stops there")
            stats.append(step.status)
            break
        u = as_array("u", step.u, (system.m,))
        d = None if disturbance is None else as_array("disturbance", disturbance(t, x), (system.n,))
        for _ in range(substeps):
            x = step_rk4(x, u, h_sub, d)
        ts.append(t + dt); xs.append(x.copy()); us.append(u); urefs.append(as_array("u_ref", step.u_ref, (system.m,)))
        stats.append(step.status)
        if not np.all(np.isfinite(x)):
            raise SolverError(f"state became non-finite at t = {t + dt:.3f} s")
        if stop is not None:
            done = stop(t + dt, x)
            if not isinstance(done, (bool, np.bool_)):
                raise CbfkitError(f"stop must return a bool (True ends the run), got {type(done).__name__} "
                                  f"{done!r} at t = {t + dt:.3f} s"[:300])
            if done:
                break
    if status == COMPLETED:
        if barrier_values is not None:
            hs.append(_barrier_row(barrier_values(x), t_final))
            if len(hs[-1]) != len(hs[0]):
                raise CbfkitError(f"barrier_values(x) returned {len(hs[-1])} values and the controller's h "
                                  f"{len(hs[0])}: they must have the same length")
        else:
            hs.append(hs[-1])
    m = system.m
    return Trajectory(np.array(ts), np.array(xs), np.array(us).reshape(-1, m),
                      np.array(urefs).reshape(-1, m), np.array(hs), status, tuple(stats), message)


def _barrier_row(h, t: float, finite: bool = True) -> np.ndarray:
    """Barrier values of one sample as a real ``(k,)`` array, finite unless ``finite`` is False
    (named error otherwise)."""
    if is_complex(h):
        raise CbfkitError(f"h (barrier values) at t = {t:.3f} s must be real, got {h!r}"[:300])
    h = np.atleast_1d(np.asarray(h, dtype=float))
    if finite and not np.all(np.isfinite(h)):
        raise CbfkitError(f"h (barrier values) at t = {t:.3f} s must be finite (no NaN or inf), got {h!r}")
    return h


def rk4_step(f: Callable[[np.ndarray], np.ndarray], x: np.ndarray, h: float) -> np.ndarray:
    """One classical Runge-Kutta 4 step of ``x' = f(x)`` over ``h`` (s): the one integrator
    of the package (closed loops, flows, batches: ``x`` may be ``(n,)`` or ``(..., n)``)."""
    k1 = f(x); k2 = f(x + 0.5 * h * k1); k3 = f(x + 0.5 * h * k2); k4 = f(x + h * k3)
    return x + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)


def _rk4(system, x, u, h, d=None):
    if d is None:
        f = lambda z: system.f(z) + system.g(z) @ u
    else:
        f = lambda z: system.f(z) + system.g(z) @ u + d
    return rk4_step(f, x, h)


def rk4_unicycle(x: np.ndarray, u: np.ndarray, h: float, d: np.ndarray | None = None) -> np.ndarray:
    """One classical RK4 step of the unicycle ``(X', Y', theta') = (v cos theta, v sin theta, omega)``
    (paper A eq. 1, :func:`cbfkit.dynamics.unicycle`) with ``u = (v, omega)`` and the optional
    disturbance ``d`` ``(3,)`` held.

    The arithmetic of :func:`_rk4` on that system, operation for operation, on Python floats
    (the generic step builds ``f``, ``g`` and ``g @ u`` arrays 4 times per step): the same
    result to the last bit. ``x`` ``(3,)``, ``h`` in s; returns the new state ``(3,)``.
    """
    X, Y, th = float(x[0]), float(x[1]), float(x[2])
    v, w = float(u[0]), float(u[1])
    d0, d1, d2 = (0.0, 0.0, 0.0) if d is None else (float(d[0]), float(d[1]), float(d[2]))
    cos, sin = math.cos, math.sin
    hh = 0.5 * h
    k1x, k1y, k1t = v * cos(th) + d0, v * sin(th) + d1, w + d2
    t2 = th + hh * k1t
    k2x, k2y, k2t = v * cos(t2) + d0, v * sin(t2) + d1, w + d2
    t3 = th + hh * k2t
    k3x, k3y, k3t = v * cos(t3) + d0, v * sin(t3) + d1, w + d2
    t4 = th + h * k3t
    k4x, k4y, k4t = v * cos(t4) + d0, v * sin(t4) + d1, w + d2
    h6 = h / 6.0
    return np.array([X + h6 * (k1x + 2 * k2x + 2 * k3x + k4x), Y + h6 * (k1y + 2 * k2y + 2 * k3y + k4y),
                     th + h6 * (k1t + 2 * k2t + 2 * k3t + k4t)])


def filtered_controller(safety_filter, nominal: Callable[[float, np.ndarray], np.ndarray]):
    """Compose a nominal law ``u_ref = nominal(t, x)`` with a :class:`cbfkit.filters.SafetyFilter`
    (a filter with a time-varying barrier is called with the sample time, ``filt(x, u_ref, t=t)``)."""
    timed = getattr(safety_filter, "time_varying", False) is True
    def ctrl(t: float, x: np.ndarray) -> ControlStep:
        u_ref = nominal(t, x)
        if is_complex(u_ref):
            raise CbfkitError(f"the nominal law returned a complex input {u_ref!r} at t = {t:.3f} s; "
                              "it must return a real (m,) array"[:300])
        u_ref = np.asarray(u_ref, dtype=float)
        res, h = safety_filter(x, u_ref, t=t) if timed else safety_filter(x, u_ref)
        return ControlStep(res.u, u_ref, h, res.status)
    return ctrl
