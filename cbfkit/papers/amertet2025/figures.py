"""Figures for paper A's chapters: unicycle trajectories, "states response", many robots."""
from __future__ import annotations

from typing import Sequence

import numpy as np

from ...plotting import draw_obstacles, setup_plane
from ...barriers import disk
from ...dynamics import lookahead_point
from ..._optional import require


def plot_trajectory(ax, scene, results: Sequence, labels: Sequence[str], *, bodies_every: float = 2.0,
                    title: str | None = None):
    """Obstacles (solid), their inflation for the look-ahead point (dashed), the axle-centre
    path of each run, body discs every ``bodies_every`` s, start and goal."""
    Circle = require("matplotlib.patches", "plot").Circle

    obs = [disk((cx, cy), rad) for (cx, cy, rad) in scene.obstacles]
    draw_obstacles(ax, obs, color="k", alpha=0.45)
    for j, (cx, cy, rad) in enumerate(scene.obstacles):
        ax.add_patch(Circle((cx, cy), rad + scene.inflation, fill=False, ls="--", color="k", lw=0.8,
                            label="inflated by r + a + margin" if j == 0 else None))
    colors = ["tab:red", "tab:blue", "tab:green", "tab:purple"]
    for k, (res, lab) in enumerate(zip(results, labels)):
        col = colors[k % len(colors)]
        ax.plot(res.x[:, 0], res.x[:, 1], color=col, lw=1.8, label=lab)
        step = max(1, int(round(bodies_every / scene.dt)))
        for i in range(0, len(res.x), step):
            ax.add_patch(Circle(res.x[i, :2], scene.robot.body_radius, fill=False, color=col, lw=0.6, alpha=0.6))
    ax.plot(*scene.start[:2], "ko", ms=5, label="start")
    ax.plot(*scene.goal, "k*", ms=11, label="goal")
    ax.axhline(0, color="0.6", lw=0.6); ax.axvline(0, color="0.6", lw=0.6)
    setup_plane(ax, title=title)
    ax.legend(loc="upper left", fontsize=9)
    return ax


def plot_states_response(scene, res, *, title: str = ""):
    """Paper A Figs. 8 and 10: position, velocity, control effort and barrier values over time.

    position ``X, Y`` (m); velocity ``X', Y'`` (m/s) of the axle centre; control effort
    ``v`` (m/s) and ``omega`` (rad/s) with their bounds; barrier values ``h_j(p)`` (m^2) of
    the inflated obstacles at the look-ahead point.
    """
    plt = require("matplotlib.pyplot", "plot")

    fig, axs = plt.subplots(2, 2, figsize=(9, 5.5), sharex=True)
    t, x, u = res.t, res.x, res.u
    tu = t[: len(u)]
    axs[0, 0].plot(t, x[:, 0], label="X"); axs[0, 0].plot(t, x[:, 1], label="Y")
    axs[0, 0].axhline(scene.goal[0], ls=":", color="0.4", label="goal")
    axs[0, 0].set_ylabel("position [m]"); axs[0, 0].set_title("position")
    th = x[: len(u), 2]
    axs[0, 1].plot(tu, u[:, 0] * np.cos(th), label="X'"); axs[0, 1].plot(tu, u[:, 0] * np.sin(th), label="Y'")
    axs[0, 1].set_ylabel("velocity [m/s]"); axs[0, 1].set_title("velocity")
    rob = scene.robot
    axs[1, 0].plot(tu, u[:, 0], label="v [m/s]"); axs[1, 0].plot(tu, u[:, 1], label="omega [rad/s]")
    for lim, ls in ((rob.v_max, "--"), (rob.omega_max, ":"), (-rob.omega_max, ":")):
        axs[1, 0].axhline(lim, ls=ls, color="0.5", lw=0.8)
    axs[1, 0].set_ylabel("control effort"); axs[1, 0].set_title("control effort (v, omega), bounds dashed")
    for j in range(res.h.shape[1]):
        axs[1, 1].plot(t, res.h[:, j], label=f"h_{j + 1}")
    axs[1, 1].axhline(0, color="k", lw=0.8)
    axs[1, 1].set_ylabel("barrier value [m^2]"); axs[1, 1].set_title("barrier values at the point")
    for ax in axs.ravel():
        ax.grid(True, alpha=0.3); ax.legend(fontsize=9, loc="best")
    for ax in axs[1]:
        ax.set_xlabel("time [s]")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def plot_multi(ax, scene, res, *, title: str | None = None):
    """Paths of N robots (axle centres), ellipses and their inflation, starts and goals."""
    from ...multi_agent import _as_barrier, obstacle_barriers

    draw_obstacles(ax, [_as_barrier(o) for o in scene.obstacles], color="k", alpha=0.45)
    draw_obstacles(ax, obstacle_barriers(scene), color="k", alpha=0.08, label="inflated")
    N = scene.n
    X = res.x.reshape(len(res.x), N, 3)
    for i in range(N):
        line, = ax.plot(X[:, i, 0], X[:, i, 1], lw=1.3)
        ax.plot(X[0, i, 0], X[0, i, 1], "o", color=line.get_color(), ms=4)
        ax.plot(*scene.goals[i], "*", color=line.get_color(), ms=9)
    setup_plane(ax, title=title)
    ax.legend(loc="upper left", fontsize=9)
    return ax


def animate_multi(scene, res, *, frames: int = 60):
    """Animation of the N robots (axle centres, body radius), at most ``frames`` frames."""
    from ...plotting import animate_paths
    from ...multi_agent import _as_barrier

    N = scene.n
    X = res.x.reshape(len(res.x), N, 3)
    every = max(1, int(np.ceil(len(X) / frames)))
    bars = [_as_barrier(o) for o in scene.obstacles]
    pts = np.concatenate([X[:, :, :2].reshape(-1, 2), np.asarray(scene.goals)])
    lo, hi = pts.min(axis=0) - 1, pts.max(axis=0) + 1
    return animate_paths([X[:, i, :2] for i in range(N)], lambda k: bars, dt=scene.dt,
                         robot_radius=scene.robot.body_radius, every=every,
                         xlim=(lo[0], hi[0]), ylim=(lo[1], hi[1]),
                         title=f"{N} robots, centralized CBF-QP")


def point_path(scene, res) -> np.ndarray:
    """Look-ahead point path ``(T+1, 2)`` of a single-robot run."""
    return lookahead_point(res.x, scene.robot.lookahead)


def animate_single(scene, runs: dict, *, frames: int = 60, dpi: float = 100):
    """Animation of single-robot runs on one scene: axle-centre paths and body discs
    (radius r) against the true obstacles (not the inflated ones), at most ``frames`` frames.

    runs : label -> Trajectory of :func:`cbfkit.wmr.run` (states ``(T+1, 3)``)
    """
    from ...plotting import animate_paths
    from ...barriers import disk

    bars = [disk((cx, cy), rad) for (cx, cy, rad) in scene.obstacles]
    paths = [r.x[:, :2] for r in runs.values()]
    T = max(len(p) for p in paths)
    pts = np.concatenate(paths + [np.atleast_2d(scene.goal)])
    lo, hi = pts.min(axis=0) - 1, pts.max(axis=0) + 1
    return animate_paths(paths, lambda k: bars, dt=scene.dt, labels=list(runs),
                         robot_radius=scene.robot.body_radius, every=max(1, int(np.ceil(T / frames))),
                         xlim=(lo[0], hi[0]), ylim=(lo[1], hi[1]), dpi=dpi,
                         title=f"{scene.name}: CBF-QP through the look-ahead point")
