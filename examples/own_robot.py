"""Using cbfkit on your own robot: a mecanum-wheeled base passing a crate.

The robot is new to the package: a holonomic base with state ``(x, y, theta)`` (m, m, rad)
driven by body-frame velocities ``(v_forward, v_left, omega)`` (m/s, m/s, rad/s). The
obstacle is new too: a square crate, written as the superellipse barrier
``h(p) = ((x - cx)/a)^4 + ((y - cy)/b)^4 - 1`` (negative inside). The library's CBF-QP
filter keeps ``h >= 0`` for the crate and for a round post (``cbfkit.disk``) while a
proportional law drives the robot to the goal; ``cbfkit.simulate`` runs the closed loop.

    python examples/own_robot.py [--plot FILE.png]

Prints the smallest barrier value over the run, the smallest clearance to each obstacle
and the distance left to the goal; ``tests/test_examples.py`` runs this script and checks
those lines. ``--plot`` saves the path and ``h(t)`` (needs matplotlib). The book's appendix
(``notebooks/own_robot.ipynb``) imports this file and shows :func:`report` and :func:`figure`.
"""
from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass

import numpy as np

import cbfkit

GOAL = np.array([4.2, 0.6])      # m
ROBOT_RADIUS = 0.2               # m


# --- 1. the system: x' = f(x) + g(x) u with u = (v_forward, v_left, omega) -------------
def _g(x):
    c, s = np.cos(x[2]), np.sin(x[2])
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


mecanum = cbfkit.ControlAffine("mecanum", n=3, m=3, f=lambda x: np.zeros(3), g=_g)


# --- 2. the barrier: any object with value(p) and grad(p) on the planar position p ------
@dataclass(frozen=True)
class Crate:
    """Square-ish obstacle ``h(p) = ((px - cx)/a)^4 + ((py - cy)/b)^4 - 1``
    (a, b in m)."""

    center: tuple[float, float]
    a: float
    b: float

    def value(self, p):
        d = (np.asarray(p, float) - self.center) / (self.a, self.b)
        return (d ** 4).sum(axis=-1) - 1.0

    def grad(self, p):
        d = (np.asarray(p, float) - self.center) / (self.a, self.b)
        return 4.0 * d ** 3 / (self.a, self.b)


# --- 3. the filter, a nominal law, the closed loop ---------------------------------------
def obstacles():
    """The crate (0.5 m half-side) and a post (radius 0.25 m), grown by the robot's radius.

    Growing the crate's half-sides from 0.5 to 0.5 + r is conservative: the crate contains the
    disk of radius 0.5 about its centre, the argument of ``QuadraticBarrier.inflate``."""
    half = 0.5 + ROBOT_RADIUS
    post = cbfkit.disk((3.3, 0.9), 0.25)
    return [Crate((2.0, 0.0), half, half), post.inflate(ROBOT_RADIUS)]


def nominal(t, x):
    """Go to GOAL at gain 1/s (world-frame velocity turned into the body frame),
    turn to face +y."""
    c, s = np.cos(x[2]), np.sin(x[2])
    v_world = 1.0 * (GOAL - x[:2])
    return np.array([c * v_world[0] + s * v_world[1], -s * v_world[0] + c * v_world[1],
                     1.0 * (np.pi / 2 - x[2])])


def run(t_final: float = 12.0, dt: float = 0.02) -> cbfkit.Trajectory:
    """The filtered closed loop from ``(0, 0, 0)``, inputs bounded by 1 (m/s, rad/s)."""
    filt = cbfkit.make_safety_filter(mecanum, obstacles(), alpha=2.0,
                                     u_min=-1.0, u_max=1.0)
    return cbfkit.simulate(mecanum, cbfkit.filtered_controller(filt, nominal),
                           np.array([0.0, 0.0, 0.0]), t_final, dt)


def clearance(res: cbfkit.Trajectory, samples: int = 3600) -> list[float]:
    """Smallest distance (m) from the robot's disk to each obstacle itself (not grown), over the
    samples of the run. The crate's rim is sampled at ``samples`` directions from its centre
    (spacing about 1 mm, so the printed millimetres are exact); the post's is exact."""
    crate, post = Crate((2.0, 0.0), 0.5, 0.5), cbfkit.disk((3.3, 0.9), 0.25)
    phi = np.linspace(0.0, 2 * np.pi, samples, endpoint=False)
    ray = np.c_[np.cos(phi), np.sin(phi)]
    scale = ((ray / (crate.a, crate.b)) ** 4).sum(axis=1, keepdims=True) ** 0.25
    rim = crate.center + ray / scale
    d_crate = np.linalg.norm(res.x[:, None, :2] - rim[None], axis=-1).min()
    d_post = (np.linalg.norm(res.x[:, :2] - post.c, axis=1) - post.rho).min()
    return [float(d_crate) - ROBOT_RADIUS, float(d_post) - ROBOT_RADIUS]


def figure(res: cbfkit.Trajectory):
    """The path among the obstacles and ``h(t)`` of both barriers: a matplotlib figure."""
    import matplotlib.pyplot as plt

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 3.6))
    X, Y = np.meshgrid(np.linspace(-0.5, 4.5, 300), np.linspace(-1.5, 2.0, 250))
    P = np.stack([X, Y], axis=-1)
    for ob in (Crate((2.0, 0.0), 0.5, 0.5), cbfkit.disk((3.3, 0.9), 0.25)):
        ax.contourf(X, Y, ob.value(P), levels=[-1e9, 0.0], colors=["0.6"])
    for ob in obstacles():
        ax.contour(X, Y, ob.value(P), levels=[0.0], colors=["0.3"], linestyles="dashed")
    ax.plot(res.x[:, 0], res.x[:, 1], label="robot centre")
    ax.plot(*GOAL, "k*", label="goal")
    ax.set(xlabel="x (m)", ylabel="y (m)", aspect="equal", title="path (dashed: grown by robot radius)")
    ax.legend(loc="lower left")
    bx.plot(res.t, res.h, label=["crate", "post"])
    bx.axhline(0.0, color="k", lw=0.8)
    bx.set_yscale("symlog", linthresh=0.1)
    bx.set(xlabel="t (s)", ylabel="h", title="barrier values (symlog)")
    bx.legend()
    fig.tight_layout()
    return fig


def plot(res: cbfkit.Trajectory, path: str) -> None:
    """Save :func:`figure` to ``path`` (no display needed)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = figure(res)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def report(res: cbfkit.Trajectory) -> list[str]:
    """The three result lines the script prints (and ``tests/test_examples.py`` checks)."""
    goal_left = float(np.linalg.norm(res.x[-1, :2] - GOAL))
    crate, post = clearance(res)
    return [f"completed: {res.completed}; every sample safe (min h >= 0): {res.min_h >= 0}; stalled: {res.stalled}",
            f"smallest clearance: crate {crate:.3f} m, post {post:.3f} m",
            f"distance to the goal at t = {res.t[-1]:.0f} s: "
            f"{'< 1e-3' if goal_left < 1e-3 else f'{goal_left:.3f}'} m"]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="cbfkit on a robot of your own (mecanum base, crate).")
    ap.add_argument("--plot", metavar="FILE", help="save the path and h(t) to FILE (needs matplotlib)")
    args = ap.parse_args(argv)
    if args.plot:
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            print("own_robot.py: --plot needs matplotlib (pip install 'cbfkit-book[plot]')", file=sys.stderr)
            return 2
    res = run()
    print("\n".join(report(res)))
    if args.plot:
        plot(res, args.plot)
        print(f"wrote {args.plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
