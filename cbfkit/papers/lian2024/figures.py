"""Figures for paper B's reproduction chapter: trajectories (paper Figs 1-4) and clearance."""
from __future__ import annotations

from typing import Sequence

import numpy as np

from ...plotting import setup_plane
from ..._optional import require


def draw_case(ax, scn, moving_centers=None, *, moving_every: int = 0):
    """Static disk (filled, radius r) and, in case II, the moving disk's sweep.

    ``moving_centers`` ``(T, 2)``: the centres the simulation used; drawn as the segment
    they sweep plus, if ``moving_every > 0``, a faint disk every ``moving_every`` samples.
    """
    Circle = require("matplotlib.patches", "plot").Circle

    s = scn.static
    ax.add_patch(Circle((s.cx, s.cy), s.r, color="0.35", alpha=0.45, label=f"static obstacle (r = {s.r:g} m)"))
    if scn.moving is not None:
        m = scn.moving
        ax.plot([m.x_lo, m.x_hi], [m.y, m.y], color="tab:red", lw=6, alpha=0.25,
                label=f"moving obstacle centre sweep (r = {m.r:g} m)")
        for x_end in (m.x_lo, m.x_hi):
            ax.add_patch(Circle((x_end, m.y), m.r, fill=False, ls=":", color="tab:red", alpha=0.6))
        if moving_centers is not None and moving_every > 0:
            for c in moving_centers[::moving_every]:
                ax.add_patch(Circle(tuple(c), m.r, color="tab:red", alpha=0.05))
    return ax


def plot_trajectories(ax, scn, runs: Sequence, labels: Sequence[str], *, title: str,
                      robot_radius: float | None = None):
    """Paths of several runs over the obstacles, start and goal marked (paper Figs 1-4)."""
    draw_case(ax, scn)
    for run, lab in zip(runs, labels):
        ax.plot(run.x[:, 0], run.x[:, 1], lw=1.4, label=lab)
    ax.plot(*scn.start[:2], "ko", ms=4, label="start")
    ax.plot(*scn.goal[:2], "k*", ms=9, label="goal")
    setup_plane(ax, title=title)
    ax.set_xlim(-1, 11.5)
    ax.set_ylim(-1, 11.5)
    ax.legend(fontsize=9, loc="upper left")
    return ax


def zoom_closest(ax, run, scn, centre, radius_sum: float, *, half_width: float = 0.6,
                 title: str = "", moving_centers=None, i_star: int | None = None):
    """Zoom on the closest approach: samples of the path and the inflated obstacle boundary.

    ``centre`` is the static centre, or ``None`` to use ``moving_centers[i_star]``.
    """
    Circle = require("matplotlib.patches", "plot").Circle

    p = run.x[:, :2]
    c = np.asarray(moving_centers[i_star] if centre is None else centre, dtype=float)
    if i_star is None:
        i_star = int(np.argmin(np.linalg.norm(p - c, axis=1)))
    ax.add_patch(Circle(tuple(c), radius_sum, fill=False, color="k", lw=1.0,
                        label=f"obstacle + robot radius ({radius_sum:g} m)"))
    ax.plot(p[:, 0], p[:, 1], "-o", ms=3, lw=0.8, label="closed-loop samples")
    ax.plot(*p[i_star], "rs", ms=6, label=f"closest sample (i = {i_star})")
    setup_plane(ax, title=title)
    ax.set_xlim(p[i_star, 0] - half_width, p[i_star, 0] + half_width)
    ax.set_ylim(p[i_star, 1] - half_width, p[i_star, 1] + half_width)
    ax.legend(fontsize=9, loc="best")
    return ax
