"""Figures of chapter 9: the four controllers on one scene, their state responses, RRT vs OMPL."""
from __future__ import annotations

import numpy as np

from ...plotting import draw_obstacles, setup_plane
from ..._optional import require

COLORS = {"CBF-QP": "C3", "RRT": "C0", "AMPC": "C2", "CBF-RRT": "C1"}


def plot_paths(ax, scene, runs, *, show_plans: bool = True, title: str | None = None):
    """Axle-midpoint paths of every run on ``scene`` (RRT seeds thin), obstacles and the
    inflated discs the look-ahead point must avoid (dashed), start and goal."""
    Circle = require("matplotlib.patches", "plot").Circle

    from ...barriers import disk
    from ...wmr import obstacle_barriers

    bars = [disk((cx, cy), r) for (cx, cy, r) in scene.obstacles]
    draw_obstacles(ax, bars, label="obstacle")
    for j, b in enumerate(obstacle_barriers(scene)):
        ax.add_patch(Circle(b.center, b.rho, fill=False, ls="--", color="0.4", lw=0.8,
                            label="inflated for the look-ahead point" if j == 0 else None))
    seen = set()
    for r in runs:
        if r.scene != scene.name:
            continue
        many = r.seed is not None
        lab = r.method if r.method not in seen else None
        seen.add(r.method)
        c = COLORS.get(r.method, "k")
        ax.plot(r.sim.x[:, 0], r.sim.x[:, 1], color=c, lw=0.8 if many else 2.0,
                alpha=0.6 if many else 1.0, label=lab, zorder=4 if r.method == "CBF-QP" else 3,
                ls="-" if r.method != "AMPC" else (0, (4, 1.5)))
        ax.plot(*r.sim.x[-1, :2], "o", color=c, ms=4 if many else 6, zorder=5)
        if show_plans and r.path is not None and r.method == "RRT":
            ax.plot(r.path[:, 0], r.path[:, 1], ":", color=COLORS["RRT"], lw=0.6, alpha=0.6)
    ax.plot(*scene.start[:2], "ks", ms=6, label="start")
    ax.plot(*scene.goal, "k*", ms=11, label="goal")
    setup_plane(ax, title=title or f"{scene.name}: paths of the axle midpoint")
    ax.legend(fontsize=9, loc="upper left")
    return ax


def plot_states(axes, scene, runs):
    """Paper-style "states response": distance of the look-ahead point to the goal (m), speed
    v (m/s) and control energy J(t) (m^2/s) against time, one line per run."""
    from ...dynamics import lookahead_point
    from ...wmr import point_velocity

    seen = set()
    for r in runs:
        if r.scene != scene.name:
            continue
        res = r.sim
        c = COLORS.get(r.method, "k")
        lw, al = (0.7, 0.5) if r.seed is not None else (1.8, 1.0)
        lab = r.method if r.method not in seen else None
        seen.add(r.method)
        d = np.linalg.norm(lookahead_point(res.x, scene.robot.lookahead) - np.asarray(scene.goal), axis=1)
        up = point_velocity(scene, res)
        J = np.concatenate([[0.0], np.cumsum(np.einsum("ij,ij->i", up, up) * np.diff(res.t))])
        axes[0].plot(res.t, d, color=c, lw=lw, alpha=al, label=lab)
        axes[1].step(res.t[:-1], res.u[:, 0], where="post", color=c, lw=lw, alpha=al, label=lab)
        axes[2].plot(res.t, J, color=c, lw=lw, alpha=al, label=lab)
    for ax, yl, ttl in zip(axes, ("distance to goal d(t) [m]", "speed v [m/s]", "control energy J(t) [m$^2$/s]"),
                           ("position", "velocity", "control effort")):
        ax.set_xlabel("t [s]"); ax.set_ylabel(yl); ax.set_title(f"{scene.name}: {ttl}"); ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=9)
    return axes


def plot_ompl_comparison(axes, rows):
    """Path length (m) and minimum clearance (m) per seed, ours against OMPL's RRT."""
    for ax, key, yl in zip(axes, ("path_length", "min_clearance"), ("path length [m]", "min clearance [m]")):
        for k, (planner, c) in enumerate((("cbfkit.rrt", "C0"), ("ompl.RRT", "C4"))):
            sel = [r for r in rows if r["planner"] == planner]
            seeds = np.array([r["seed"] for r in sel])
            ax.plot(seeds + (k - 0.5) * 0.2, [r[key] for r in sel], "o", color=c, label=planner)
            ax.axhline(np.nanmean([r[key] for r in sel]), color=c, lw=0.8, ls="--")
        ax.set_xlabel("seed"); ax.set_ylabel(yl); ax.grid(True, alpha=0.3)
        ax.set_title(yl.split(" [")[0] + " (dashed: mean)")
    axes[0].legend(fontsize=9)
    return axes
