"""Figures for chapter 4 (Hamilton-Jacobi reachability): value functions, level sets, filter runs."""
from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

from . import setup_plane
from .._optional import require


def plot_wall_problem(spec, values, exact, *, x_wall: float, title: str = ""):
    """Double integrator and a wall: computed zero level set vs the braking curve, and |V - V_exact|.

    Parameters
    ----------
    spec : :class:`cbfkit.reachability.GridSpec` (2-D, axes x1 [m], x2 [m/s])
    values, exact : ``spec.shape`` computed and exact values (m)
    """
    plt = require("matplotlib.pyplot", "plot")

    x1, x2 = spec.coordinate_vectors
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    ax = axes[0]
    cs = ax.contourf(x1, x2, values.T, levels=21, cmap="RdBu")
    fig.colorbar(cs, ax=ax, label="V(x) [m]")
    ax.contour(x1, x2, values.T, levels=[0.0], colors="k", linewidths=2)
    ax.contour(x1, x2, exact.T, levels=[0.0], colors="y", linestyles="--", linewidths=2)
    ax.axvline(x_wall, color="0.3", lw=1, ls=":")
    ax.plot([], [], "k", lw=2, label="V = 0 (grid)")
    ax.plot([], [], "y--", lw=2, label="braking curve (exact)")
    ax.plot([], [], color="0.3", ls=":", label="wall x1 = x_wall")
    ax.set_xlabel("x1 [m]"); ax.set_ylabel("x2 [m/s]"); ax.legend(loc="lower left", fontsize=9)
    ax.set_title(title or "value function and viability kernel")
    ax = axes[1]
    cs = ax.pcolormesh(x1, x2, np.abs(values - exact).T, shading="auto", cmap="viridis")
    fig.colorbar(cs, ax=ax, label="|V - V_exact| [m]")
    ax.set_xlabel("x1 [m]"); ax.set_ylabel("x2 [m/s]"); ax.set_title("grid error")
    fig.tight_layout()
    return fig


def plot_theta_slices(vf, thetas: Sequence[float], *, center, radius: float, lookahead: float | None = None,
                      title: str = ""):
    """Zero level set of V on heading slices against the hand-made safe sets.

    Draws ``{V >= 0}`` (shaded), ``V = 0`` (black), the position CBF's boundary ``h = 0`` (the
    obstacle circle, red) and, if ``lookahead`` is given, the look-ahead-point barrier's
    boundary ``||p + a e(theta) - c|| = r`` (orange). Headings in rad.
    """
    plt = require("matplotlib.pyplot", "plot")
    Circle = require("matplotlib.patches", "plot").Circle

    X, Y = vf.spec.coordinate_vectors[:2]
    PX, PY = np.meshgrid(X, Y, indexing="ij")
    fig, axes = plt.subplots(1, len(thetas), figsize=(min(10.0, 3.3 * len(thetas)), 3.6))
    axes = np.atleast_1d(axes)
    c = np.asarray(center, float)
    for ax, th in zip(axes, thetas):
        V = vf.value(np.stack([PX, PY, np.full_like(PX, th)], -1))
        ax.contourf(PX, PY, V, levels=[0, np.inf], colors=["#cfe8cf"])
        ax.contour(PX, PY, V, levels=[0.0], colors="k", linewidths=1.8)
        ax.add_patch(Circle(c, radius, fill=False, color="r", lw=1.5))
        if lookahead is not None:
            qx, qy = PX + lookahead * np.cos(th), PY + lookahead * np.sin(th)
            ax.contour(PX, PY, np.hypot(qx - c[0], qy - c[1]) - radius, levels=[0.0], colors="orange",
                       linestyles="--", linewidths=1.5)
        ax.annotate("", xy=(-2.4 + 0.5 * np.cos(th), 2.4 + 0.5 * np.sin(th)), xytext=(-2.4, 2.4),
                    arrowprops=dict(arrowstyle="->", lw=1.5))
        setup_plane(ax, title=f"theta = {np.degrees(th):.0f} deg")
    axes[0].plot([], [], "k", label="V = 0 (viability kernel)")
    axes[0].plot([], [], "r", label="h = 0 (position CBF)")
    if lookahead is not None:
        axes[0].plot([], [], color="orange", ls="--", label="look-ahead h = 0")
    axes[0].legend(loc="lower left", fontsize=9)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def plot_filter_runs(runs: Mapping[str, object], values_along: Mapping[str, np.ndarray], *, center, radius: float,
                     goal=None, title: str = ""):
    """Trajectories (x-y), V along them and |omega| for several safety filters.

    Parameters
    ----------
    runs : name -> :class:`cbfkit.sim.Trajectory`
    values_along : name -> ``(len(run.t),)`` V at the samples (m)
    """
    plt = require("matplotlib.pyplot", "plot")
    Circle = require("matplotlib.patches", "plot").Circle

    fig, axes = plt.subplots(1, 3, figsize=(10, 3.9), gridspec_kw=dict(width_ratios=[1.4, 1, 1]))
    ax = axes[0]
    ax.add_patch(Circle(np.asarray(center, float), radius, color="0.4", alpha=0.4, label="obstacle"))
    for name, r in runs.items():
        ax.plot(r.x[:, 0], r.x[:, 1], lw=1.6, label=name)
        if not r.completed:
            ax.plot(r.x[-1, 0], r.x[-1, 1], "kx", ms=8)
    if goal is not None:
        ax.plot(*goal, "g*", ms=12, label="goal")
    setup_plane(ax, title="trajectories (x = QP infeasible, run stopped)")
    allx = np.concatenate([r.x[:, :2] for r in runs.values()])
    lo, hi = allx.min(0) - 0.4, allx.max(0) + 0.4
    ax.set_xlim(min(lo[0], -radius + center[0] - 0.3), max(hi[0], radius + center[0] + 0.3))
    ax.set_ylim(min(lo[1], center[1] - radius - 0.5), max(hi[1], center[1] + radius + 0.5))
    ax.legend(fontsize=9, loc="upper center", bbox_to_anchor=(0.5, -0.28), ncol=2)
    ax = axes[1]
    for name, r in runs.items():
        ax.plot(r.t, values_along[name], lw=1.6, label=name)
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xlabel("t [s]"); ax.set_ylabel("V(x(t)) [m]"); ax.set_title("value along the run"); ax.grid(alpha=0.3)
    ax = axes[2]
    for name, r in runs.items():
        if len(r.u):
            ax.step(r.t[:-1] if len(r.t) > len(r.u) else r.t[: len(r.u)], r.u[:, 0], where="post", lw=1.2, label=name)
    ax.set_xlabel("t [s]"); ax.set_ylabel("omega [rad/s]"); ax.set_title("control (turn rate)"); ax.grid(alpha=0.3)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig
