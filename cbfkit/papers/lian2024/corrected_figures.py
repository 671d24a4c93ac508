"""Figures for the corrected formulations on paper B's scenarios (DCBF MPC, HOCBF CBF-QP).

Every run passed in is a :class:`~cbfkit.sim.Trajectory` with ``x (T+1, 4)`` and the info
entries ``centers (n_obs, T+1, 2)`` (obstacle centres at the same samples as ``x``, static
first), ``radii (n_obs,)`` (radius sums) and ``clearance (T+1, n_obs)`` (m).
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from ...plotting import animate_paths, setup_plane
from ...plotting import plot_clearance as _plot_clearance
from ..._optional import require


def draw_scene(ax, scn):
    """Paper B's scene (:func:`cbfkit.papers.lian2024.figures.draw_case`) plus the static disk grown by
    the robot radius (dashed), the start and the goal."""
    Circle = require("matplotlib.patches", "plot").Circle

    from .figures import draw_case

    draw_case(ax, scn)
    s = scn.static
    ax.add_patch(Circle((s.cx, s.cy), s.r + scn.robot_radius, fill=False, ls="--", color="0.35", lw=0.8))
    ax.plot(*scn.start[:2], "ko", ms=4, label="start")
    ax.plot(*scn.goal[:2], "k*", ms=9, label="goal")
    return ax


def plot_table(ax, scn, runs: Sequence, labels: Sequence[str], *, title: str):
    """Paths of one table's rows; for case 2, each run's moving disk at its closest approach.

    A run that ended infeasible is drawn dashed and ends with an ``x``.
    """
    Circle = require("matplotlib.patches", "plot").Circle

    draw_scene(ax, scn)
    for run, lab in zip(runs, labels):
        ok = run.completed
        line, = ax.plot(run.x[:, 0], run.x[:, 1], lw=1.4, ls="-" if ok else "--",
                        label=lab + ("" if ok else f" ({run.status})"))
        if not ok:
            ax.plot(*run.x[-1, :2], "x", color=line.get_color(), ms=8)
        if scn.moving is not None and len(run.radii) > 1:
            cl = run.clearance[:, 1]
            k = int(np.argmin(cl))
            ax.add_patch(Circle(tuple(run.centers[1, k]), scn.moving.r, fill=False, color=line.get_color(), lw=1.0))
            ax.plot(*run.x[k, :2], "o", color=line.get_color(), ms=3)
    setup_plane(ax, title=title)
    ax.set_xlim(-1, 11.5)
    ax.set_ylim(-1, 11.5)
    ax.legend(fontsize=9, loc="upper left")
    return ax


def plot_clearance(ax, runs: Sequence, labels: Sequence[str], dt: float, *, title: str, tol: float = 1e-3):
    """Clearance (m) over time of runs with a ``clearance`` ``(T, n_obs)`` info entry
    (:func:`cbfkit.plotting.plot_clearance`): solid to the static disk, dotted to the moving one,
    symlog axis."""
    clear = [run.clearance.T for run in runs]
    return _plot_clearance(ax, [np.arange(c.shape[1]) * dt for c in clear], clear, labels, title=title, tol=tol,
                           ylabel="clearance [m] (solid: static, dotted: moving)", linthresh=1e-2)


def animate_case(scn, runs: Sequence, labels: Sequence[str], *, max_frames: int = 45, title: str = "",
                 dpi: int = 100):
    """Animation of several runs on one scenario; obstacles drawn from the runs' own centres.

    All runs share the obstacle motion (the moving centre is ``m(j)`` at sample ``j`` in every
    controller), so the longest run's ``centers`` is used for every frame.
    """
    from ...barriers import disk

    longest = max(runs, key=lambda r: len(r.x))
    T = len(longest.x)
    every = max(1, int(np.ceil(T / max_frames)))
    phys = [scn.static.r] + ([scn.moving.r] if scn.moving is not None else [])

    def barriers_at(k):
        k = min(k, T - 1)
        return [disk(tuple(longest.centers[j, k]), phys[j]) for j in range(len(phys))]

    anim = animate_paths([r.x[:, :2] for r in runs], barriers_at, dt=scn.dt, labels=list(labels),
                         robot_radius=scn.robot_radius, every=every, xlim=(-1, 11.5), ylim=(-1, 11.5),
                         title=title)
    anim._fig.set_dpi(dpi)
    return anim
