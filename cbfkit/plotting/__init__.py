"""Figures and animations shared by all chapters (labelled axes, metres and seconds).

Topic figures live in submodules (``cbfkit.plotting.reachability``); the papers' figures in
the reproduction layer (``cbfkit.papers.<key>.figures``).
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

#: Resolution of the book's figures: twice the 100 dpi at which a figure's inches are laid out,
#: so lines and legends stay sharp on HiDPI screens.
BOOK_DPI = 200


def book_style(*, dpi: float = BOOK_DPI) -> None:
    """Matplotlib settings of the book's figures: PNGs at ``dpi`` (2x), legends and ticks
    at 9 pt or more.  Called once, in a chapter's hidden setup cell."""
    import matplotlib

    matplotlib.rcParams.update({
        "figure.dpi": 100, "savefig.dpi": dpi, "legend.fontsize": 9, "xtick.labelsize": 9,
        "ytick.labelsize": 9, "axes.labelsize": 10, "axes.titlesize": 10.5,
        "animation.ffmpeg_path": _ffmpeg(),
    })
    try:                                    # the inline backend writes PNGs at savefig.dpi
        from matplotlib_inline.backend_inline import set_matplotlib_formats
        set_matplotlib_formats("png", dpi=dpi)
    except ImportError:                     # not in a notebook
        pass


def _ffmpeg() -> str:
    """Path of the ffmpeg executable the ``imageio-ffmpeg`` wheel ships."""
    import imageio_ffmpeg

    return imageio_ffmpeg.get_ffmpeg_exe()


def video(anim, *, width: int = 640, fps: float | None = None, dpi: float = 120):
    """An animation as an MP4 ``<video>`` (H.264, embedded) with its last frame as poster.

    Parameters
    ----------
    anim : ``matplotlib.animation.FuncAnimation``
    width : displayed width in CSS pixels
    fps : frames per second (default: from the animation's interval)
    dpi : resolution of the frames

    Returns ``IPython.display.HTML``; the page carries a few hundred kB, not the megabytes of
    a JavaScript frame player.
    """
    import base64
    import io
    import os
    import tempfile

    import matplotlib
    from IPython.display import HTML
    from matplotlib import animation

    matplotlib.rcParams["animation.ffmpeg_path"] = _ffmpeg()
    fps = fps if fps is not None else 1000.0 / anim._interval
    writer = animation.FFMpegWriter(fps=fps, codec="h264",
                                    extra_args=["-pix_fmt", "yuv420p", "-preset", "medium",
                                                "-crf", "26", "-threads", "1"])
    fig = anim._fig
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "anim.mp4")
        anim.save(path, writer=writer, dpi=dpi)
        with open(path, "rb") as f:
            mp4 = base64.b64encode(f.read()).decode("ascii")
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)      # the last frame drawn: the run's end state
    poster = base64.b64encode(buf.getvalue()).decode("ascii")
    return HTML(f'<video controls width="{width}" preload="metadata" '
                f'poster="data:image/png;base64,{poster}">'
                f'<source type="video/mp4" src="data:video/mp4;base64,{mp4}">'
                "Your browser does not play MP4 video.</video>")


def draw_obstacles(ax, barriers: Sequence, *, color="0.35", alpha=0.35, label="obstacle", **kw):
    """Fill each barrier's unsafe set ``{h < 0}`` (disks and ellipses) on ``ax``."""
    from matplotlib.patches import Ellipse

    for j, b in enumerate(barriers):
        w, V = np.linalg.eigh(b.Em)
        axes = b.rho / np.sqrt(w)
        ang = np.degrees(np.arctan2(V[1, 0], V[0, 0]))
        ax.add_patch(Ellipse(b.center, 2 * axes[0], 2 * axes[1], angle=ang, color=color, alpha=alpha,
                             label=label if j == 0 else None, **kw))
    return ax


def plot_clearance(ax, t_list: Sequence, clear_list: Sequence, labels: Sequence[str], *, title: str,
                   tol: float = 1e-3, ylabel: str = "clearance [m]", linthresh: float | None = None):
    """Clearance (m) over time (s) for several runs, with the touching band ``|c| <= tol``.

    Parameters
    ----------
    t_list : one array of times ``(T,)`` per run (s)
    clear_list : one clearance array per run: ``(T,)``, or ``(k, T)`` for ``k`` obstacles (the
        first drawn solid with the run's label, the others dotted in the same colour)
    labels : one legend label per run
    title, ylabel : axis texts; tol : m, half-width of the touching band
    linthresh : if given, a symlog y axis linear within ``±linthresh`` (m)
    """
    for t, c, lab in zip(t_list, clear_list, labels):
        c = np.asarray(c)
        rows = c[None] if c.ndim == 1 else c
        line, = ax.plot(t, rows[0], lw=1.2, label=lab)
        for r in rows[1:]:
            ax.plot(t, r, ":", lw=1.2, color=line.get_color())
    ax.axhline(0.0, color="k", lw=0.8)
    ax.axhspan(-tol, tol, color="tab:orange", alpha=0.3, label=f"touching band ±{tol:g} m")
    ax.set_xlabel("t [s]")
    ax.set_ylabel(ylabel)
    if linthresh is not None:
        ax.set_yscale("symlog", linthresh=linthresh)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=9)
    return ax


def setup_plane(ax, *, title: str | None = None):
    """Equal-aspect x-y axes labelled in metres."""
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.3)
    if title:
        ax.set_title(title)
    return ax


def animate_paths(paths: Sequence[np.ndarray], barriers_at, *, dt: float, labels=None,
                  robot_radius: float = 0.0, every: int = 1, xlim=None, ylim=None,
                  title: str = "", interval_ms: int = 50, dpi: float | None = None):
    """Matplotlib animation of planar paths.

    Parameters
    ----------
    paths : list of ``(T, 2)`` arrays (m), all sampled every ``dt`` s
    barriers_at : ``k -> list of barriers`` at sample ``k`` (moving obstacles allowed)
    every : draw every ``every``-th sample
    dpi : figure resolution (keep it low, e.g. 60, for embedded animations)
    Returns ``matplotlib.animation.FuncAnimation`` (embed with :func:`video`).
    """
    import matplotlib.pyplot as plt
    from matplotlib import animation
    from matplotlib.patches import Circle

    T = max(len(p) for p in paths)
    frames = list(range(0, T, every)) + ([T - 1] if (T - 1) % every else [])
    fig, ax = plt.subplots(figsize=(5.5, 5), dpi=dpi)
    setup_plane(ax, title=title)
    if xlim is not None:
        ax.set_xlim(*xlim)
    if ylim is not None:
        ax.set_ylim(*ylim)
    lines = [ax.plot([], [], lw=1.5, label=None if labels is None else labels[i])[0] for i, _ in enumerate(paths)]
    bodies = [ax.add_patch(Circle((np.nan, np.nan), max(robot_radius, 0.05), color=l.get_color(), alpha=0.8))
              for l in lines]
    obst_patches: list = []
    txt = ax.text(0.02, 0.97, "", transform=ax.transAxes, va="top")
    if labels is not None:
        ax.legend(loc="lower right", fontsize=9)

    def update(k):
        for p in obst_patches:
            p.remove()
        obst_patches.clear()
        from matplotlib.patches import Ellipse
        for b in barriers_at(k):
            w, V = np.linalg.eigh(b.Em)
            axes = b.rho / np.sqrt(w)
            ang = np.degrees(np.arctan2(V[1, 0], V[0, 0]))
            obst_patches.append(ax.add_patch(Ellipse(b.center, 2 * axes[0], 2 * axes[1], angle=ang,
                                                     color="0.35", alpha=0.4)))
        for line, body, p in zip(lines, bodies, paths):
            kk = min(k, len(p) - 1)
            line.set_data(p[: kk + 1, 0], p[: kk + 1, 1])
            body.center = (p[kk, 0], p[kk, 1])
        txt.set_text(f"t = {k * dt:.1f} s")
        return [*lines, *bodies, txt]

    anim = animation.FuncAnimation(fig, update, frames=frames, interval=interval_ms, blit=False)
    plt.close(fig)
    return anim
