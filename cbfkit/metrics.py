"""Metrics computed from simulated trajectories.

Clearance between discs: ``||p - c|| - (r_robot + r_obstacle)`` (m); negative means overlap.
"""
from __future__ import annotations

import numpy as np

from .errors import CbfkitError, as_array, check_positive
from ._optional import require

COLLISION = "collision"
TOUCHING = "touching"
CLEAR = "clear"


def disk_clearance(path, centers, radius_sum: float) -> np.ndarray:
    """Clearance (m) of a disc robot from a disc obstacle at every sample.

    Parameters
    ----------
    path : ``(T, 2)`` robot centre positions (m)
    centers : ``(2,)`` for a static obstacle or ``(T, 2)`` for one that moves
    radius_sum : robot radius + obstacle radius (m), > 0
    """
    radius_sum = check_positive("radius_sum", radius_sum)
    p = np.asarray(path, dtype=float)
    c = np.asarray(centers, dtype=float)
    return np.linalg.norm(p - c, axis=-1) - radius_sum


def verdict(min_clearance: float, touch_tol: float = 1e-3) -> str:
    """``"collision"`` if clearance < -touch_tol, ``"touching"`` if |clearance| <= touch_tol, else ``"clear"``."""
    if min_clearance < -touch_tol:
        return COLLISION
    if min_clearance <= touch_tol:
        return TOUCHING
    return CLEAR


def pairwise_min_distance(positions) -> float:
    """Smallest centre-to-centre distance (m) among ``(N, 2)`` positions (``inf`` for N < 2)."""
    P = np.asarray(positions, dtype=float)
    if len(P) < 2:
        return float("inf")
    d = np.linalg.norm(P[:, None, :] - P[None, :, :], axis=-1)
    d[np.diag_indices(len(P))] = np.inf
    return float(d.min())


# --------------------------------------------------------------------------- step-response metrics
# Paper A (Tables 1-2) reports a settling time, a rise time and an "error" for the robot's
# position, velocity and "control gain (J)" without defining them. The definitions below are
# ours (chapter 9 states them before use). All three channels are turned into a signal y(t)
# that should rise to the final value 1 and fed to ``control.step_info`` with
# ``final_output=1`` (not the last sample), so a response that never arrives is visible.
SETTLING_THRESHOLD = 0.02      # 2 % band
RISE_LIMITS = (0.1, 0.9)       # 10 % -> 90 %


def progress_signal(distance) -> np.ndarray:
    """Progress ``y(t) = 1 - d(t) / d(0)`` of a distance-to-goal signal ``d`` (``(T,)``, m).

    ``y(0) = 0``; ``y = 1`` at the goal. Requires ``d(0) > 0``.
    """
    d = np.asarray(distance, dtype=float)
    check_positive("d(0) (initial distance to goal)", d[0])
    return 1.0 - d / d[0]


def settling_complement(z) -> np.ndarray:
    """``y(t) = 1 - |z(t)| / max |z|`` from the (first) peak of ``|z|`` on, ``y = 0`` before it.

    For a signal that must come to rest (the speed): ``y = 1`` means "at rest". Its 2 %
    settling time is the last time ``|z|`` exceeds 2 % of its peak (a still-accelerating
    robot, before the peak, counts as not settled); its 10-90 % rise time is the time
    ``|z|`` takes, after its peak, to fall from 90 % to 10 % of the peak (first crossings).
    Requires ``max |z| > 0``.
    """
    z = np.abs(np.asarray(z, dtype=float))
    peak = check_positive("max |z| (peak of the signal)", z.max())
    y = 1.0 - z / peak
    y[: int(np.argmax(z))] = 0.0
    return y


def step_times(t, y, final: float = 1.0, *, threshold: float = SETTLING_THRESHOLD,
               rise_limits: tuple[float, float] = RISE_LIMITS) -> tuple[float, float]:
    """``(settling_s, rise_s)`` of a response ``y(t)`` with final value ``final`` via ``control.step_info``.

    ``step_info`` fails (IndexError) when ``y`` never reaches the upper rise limit; we then
    return ``(nan, nan)``. The settling time is ``nan`` if ``y`` is outside the band at the
    last sample (python-control's own convention).
    """
    control = require("control", "control", "cbfkit.metrics.step_times")

    t = as_array("t", t, (None,))
    y = as_array("y", y, (len(t),))
    final = check_positive("final", final)
    if not 0.0 < rise_limits[0] < rise_limits[1] < 1.0:
        raise CbfkitError(f"rise_limits must satisfy 0 < lo < hi < 1, got {rise_limits!r}")
    if np.max(y) < rise_limits[1] * final:     # never rises: step_info would raise IndexError
        return float("nan"), float("nan")
    info = control.step_info(y, t, final_output=final, SettlingTimeThreshold=threshold,
                             RiseTimeLimits=rise_limits)
    return float(info["SettlingTime"]), float(info["RiseTime"])


def step_response_metrics(t, point, goal, u, point_velocity) -> dict[str, dict[str, float]]:
    """Settling time, rise time and steady-state error of the three channels of Tables 1-2.

    Parameters
    ----------
    t : ``(T+1,)`` sample times (s)
    point : ``(T+1, 2)`` regulated point (the look-ahead point, m)
    goal : ``(2,)`` its goal (m)
    u : ``(T, 2)`` applied inputs ``(v, omega)`` held over ``[t_k, t_{k+1})``
    point_velocity : ``(T, 2)`` applied point velocity ``u_p = T(theta) (v, omega)`` (m/s)

    Returns
    -------
    ``{"position": ..., "velocity": ..., "control": ...}``, each ``{"settling_s", "rise_s", "error"}``:

    * position: ``y = 1 - d/d(0)`` with ``d = ||p - goal||``; error ``d(T)`` (m);
    * velocity: ``y = 1 - |v|/max|v|`` after the speed peak, 0 before (the speed comes to
      rest at the goal, see :func:`settling_complement`); error ``|v|``
      at the last sample (m/s);
    * control: the control energy ``J(t) = int_0^t ||u_p||^2`` (m^2/s) normalised by its
      final value, ``y = J(t)/J(T)``; error ``||u_p||^2`` at the last sample (m^2/s^2,
      the rate ``J'`` still being spent).
    """
    t = as_array("t", t, (None,))
    P = as_array("point", point, (len(t), 2))
    u = as_array("u", u, (len(t) - 1, 2))
    up = as_array("point_velocity", point_velocity, (len(t) - 1, 2))
    d = np.linalg.norm(P - as_array("goal", goal, (2,)), axis=1)
    out = {}
    ts, tr = step_times(t, progress_signal(d))
    out["position"] = {"settling_s": ts, "rise_s": tr, "error": float(d[-1])}
    tu = t[:-1]
    ts, tr = step_times(tu, settling_complement(u[:, 0]))
    out["velocity"] = {"settling_s": ts, "rise_s": tr, "error": float(abs(u[-1, 0]))}
    power = np.einsum("ij,ij->i", up, up)
    J = np.concatenate([[0.0], np.cumsum(power * np.diff(t))])
    ts, tr = step_times(t, J / check_positive("J(T) (control energy)", J[-1]))
    out["control"] = {"settling_s": ts, "rise_s": tr, "error": float(power[-1])}
    return out


def percent_change(ours: float, baseline: float) -> float:
    """Improvement (%) of ``ours`` over ``baseline`` for a smaller-is-better quantity:
    ``100 (baseline - ours) / baseline`` (the formula that reproduces paper A's columns)."""
    baseline = float(baseline)
    if baseline == 0:
        return float("nan")
    return 100.0 * (baseline - float(ours)) / baseline


def input_switching(u, *, tol: float = 1e-9) -> dict[str, float]:
    """How much a sampled scalar input jumps: the measure of "chattering" used in chapter 4.

    Parameters
    ----------
    u : ``(n,)`` or ``(n, 1)``  input samples (one per control period), e.g. omega in rad/s
    tol : float  samples with ``|u| <= tol`` count as zero (they neither start nor end a sign change)

    Returns
    -------
    dict with ``sign_changes`` (number of consecutive nonzero samples of opposite sign),
    ``total_variation`` (``sum |u[k+1] - u[k]|``, units of u) and ``max_jump``
    (``max |u[k+1] - u[k]|``, units of u; 0 for fewer than two samples).
    """
    u = as_array("u", u)
    if u.ndim == 2 and u.shape[1] == 1:
        u = u[:, 0]
    if u.ndim != 1:
        raise CbfkitError(f"u must have shape (n,) or (n, 1), got {u.shape}")
    tol = check_positive("tol", tol, allow_zero=True)
    s = np.sign(np.where(np.abs(u) > tol, u, 0.0))
    nz = s[s != 0]
    du = np.abs(np.diff(u))
    return {"sign_changes": int(np.sum(nz[1:] != nz[:-1])),
            "total_variation": float(du.sum()),
            "max_jump": float(du.max()) if du.size else 0.0}
