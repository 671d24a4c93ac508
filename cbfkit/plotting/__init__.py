"""Figures and animations shared by all chapters (labelled axes, metres and seconds).

Topic figures live in submodules (``cbfkit.plotting.reachability``); the papers' figures in
the reproduction layer (``cbfkit.papers.<key>.figures``).
"""
from __future__ import annotations

from typing import Sequence

import numpy as np
from .._optional import require

#: Resolution of the book's figures: twice the 100 dpi at which a figure's inches are laid out,
#: so lines and legends stay sharp on HiDPI screens.
BOOK_DPI = 200

#: The widest the book theme's text column gets, in CSS pixels (756 at a 1400 px window, 774 at
#: 1920 px and wider). A figure wider than the column is shown at the column's width, so its PNG
#: needs no more than twice this many pixels across to be sharp at 2x.
COLUMN_PX = 780


def book_style(*, dpi: float = BOOK_DPI) -> None:
    """Matplotlib settings of the book's figures: PNGs at ``dpi`` (2x), legends and ticks
    at 9 pt or more.  Called once, in a chapter's hidden setup cell.

    In a notebook it also makes :func:`figure_png` the inline backend's PNG writer, so every
    figure a cell shows is at most ``2 * COLUMN_PX`` pixels wide, palette-quantised, and
    displayed at half its pixel size (2x on every screen)."""
    matplotlib = require("matplotlib", "plot")

    matplotlib.rcParams.update({
        "figure.dpi": 100, "savefig.dpi": dpi, "legend.fontsize": 9, "xtick.labelsize": 9,
        "ytick.labelsize": 9, "axes.labelsize": 10, "axes.titlesize": 10.5,
        "animation.ffmpeg_path": _ffmpeg(),
    })
    try:                                    # the inline backend writes PNGs at savefig.dpi
        from matplotlib_inline.backend_inline import set_matplotlib_formats
        set_matplotlib_formats("png", dpi=dpi)
        from IPython import get_ipython
    except ImportError:                     # not in a notebook
        return
    shell = get_ipython()
    if shell is None:
        return
    from functools import partial

    Figure = require("matplotlib.figure", "plot").Figure

    shell.display_formatter.formatters["image/png"].for_type(
        Figure, partial(_inline_png, dpi=dpi))


def _inline_png(fig, *, dpi: float) -> tuple[str, dict] | None:
    """The inline backend's PNG of ``fig``: base64 text and its display size (IPython formatter)."""
    import base64

    if not fig.axes and not fig.lines:
        return None                         # an empty figure shows nothing, as in matplotlib_inline
    png, meta = figure_png(fig, dpi=dpi)
    return base64.b64encode(png).decode("ascii"), meta


def figure_png(fig, *, dpi: float = BOOK_DPI, max_px: int = 2 * COLUMN_PX, colors: int = 256,
               tight: bool = True) -> tuple[bytes, dict]:
    """The book's PNG of a matplotlib figure, and its display size.

    Parameters
    ----------
    fig : ``matplotlib.figure.Figure``
    dpi : resolution (pixels per inch of the figure's size); lowered for a figure so wide that
        it would be more than ``max_px`` pixels across (tight bounding box)
    max_px : most pixels across: twice the widest text column (:data:`COLUMN_PX`), where a
        wider figure is scaled down anyway
    colors : size of the palette the image is quantised to (median cut, no dithering: line
        art has a few hundred colours, all but the antialiasing shades kept exactly); 0 keeps
        the full-colour PNG
    tight : crop to the drawn content (``bbox_inches="tight"``, as the inline backend does);
        ``False`` keeps the figure's own size (a video's poster frame)

    Returns
    -------
    png : bytes
        Opaque (white background) PNG, palette mode when ``colors`` > 0.
    meta : dict
        ``{"width": w}``: the width in CSS pixels the page shows it at, half the PNG's pixels
        (rounded down), so it is 2x; the column's ``max-width`` narrows it on small screens
        and the height follows (no fixed height that would distort it).
    """
    import io

    Image = require("PIL.Image", "plot")

    def render(d: float) -> Image.Image:
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=d, bbox_inches="tight" if tight else None,
                    facecolor="white")
        buf.seek(0)
        return Image.open(buf)

    img = render(dpi)
    for _ in range(2):                      # the tight box scales with dpi up to a pixel or two
        if img.width <= max_px:
            break
        dpi *= max_px / img.width
        img = render(dpi)
    if img.width > max_px:
        dpi *= max_px / img.width
        img = img.resize((max_px, round(img.height * max_px / img.width)), Image.LANCZOS)
    png = quantize_png(img, colors=colors, dpi=dpi, font_pt=smallest_font_pt(fig))
    return png, {"width": img.width // 2}


#: Width (CSS px) of the book theme's text column at a 1400 px wide window, where a figure wider
#: than the column is scaled down to it (issue 11: its smallest text must stay readable there).
READING_COLUMN_PX = 756

#: PNG text key under which :func:`figure_png` records the figure's smallest font size (pt).
FONT_KEY = "cbfkit:smallest-font-pt"


def smallest_font_pt(fig) -> float | None:
    """Size (pt) of the smallest visible, non-empty text of ``fig`` (ticks, legends, labels,
    titles, annotations), or ``None`` if it has no text."""
    Text = require("matplotlib.text", "plot").Text

    sizes = [t.get_fontsize() for t in fig.findobj(Text)
             if t.get_visible() and t.get_text().strip()]
    return min(sizes) if sizes else None


def page_font_px(png: bytes, *, column_px: int = READING_COLUMN_PX) -> float | None:
    """Height (CSS px) of the smallest text of a :func:`figure_png` PNG as the page shows it:
    at half its pixel width (2x), narrowed to ``column_px`` if wider.

    ``font pt / 72 * dpi`` image pixels, times the display scale ``shown / png width``.
    ``None`` if the PNG does not record its font size and resolution."""
    import io

    Image = require("PIL.Image", "plot")

    img = Image.open(io.BytesIO(png))
    pt, dpi = img.info.get(FONT_KEY), img.info.get("dpi")
    if pt is None or dpi is None:
        return None
    shown = min(img.width / 2, column_px)
    return float(pt) / 72 * float(dpi[0]) * shown / img.width


def quantize_png(img, *, colors: int = 256, dpi: float | None = None,
                 font_pt: float | None = None) -> bytes:
    """``img`` (a PIL image, or PNG bytes) as an opaque PNG, quantised to ``colors`` colours.

    Transparent parts become white (the page's background). Median-cut quantisation without
    dithering: a figure's flat fills and lines keep their exact colours, antialiased edges
    snap to the nearest of 256 shades, and the file is 2-3 times smaller than the RGBA one.
    ``colors=0`` writes the full-colour RGB PNG. ``dpi`` (pixels per inch of the figure) and
    ``font_pt`` (its smallest text, pt) are recorded in the PNG (pHYs chunk, text chunk
    :data:`FONT_KEY`) for :func:`page_font_px`."""
    import io

    Image = require("PIL.Image", "plot")

    if isinstance(img, (bytes, bytearray)):
        img = Image.open(io.BytesIO(img))
    if img.mode in ("RGBA", "LA", "P"):
        img = img.convert("RGBA")
        img = Image.alpha_composite(Image.new("RGBA", img.size, (255, 255, 255, 255)), img)
    img = img.convert("RGB")
    if colors:
        img = img.quantize(colors, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    PngInfo = require("PIL.PngImagePlugin", "plot").PngInfo

    info = PngInfo()
    if font_pt is not None:
        info.add_text(FONT_KEY, f"{font_pt:g}")
    out = io.BytesIO()
    extra = {"dpi": (round(dpi, 2), round(dpi, 2))} if dpi else {}
    img.save(out, format="PNG", optimize=True, pnginfo=info, **extra)
    return out.getvalue()


def _ffmpeg() -> str:
    """Path of the ffmpeg executable the ``imageio-ffmpeg`` wheel ships."""
    imageio_ffmpeg = require("imageio_ffmpeg", "plot")

    return imageio_ffmpeg.get_ffmpeg_exe()


#: Shortest playing time of a book animation (s): long enough to follow the robots.
MIN_SECONDS = 6.0


class Video:
    """An embedded MP4 with a poster frame, as a notebook output.

    HTML (the book's pages, Jupyter): ``<video>`` with the poster, an ``aria-label`` and the
    alt text as fallback content. PNG (the PDF, viewers without video): the poster. Plain
    text: the alt text. Build it with :func:`video`.
    """

    def __init__(self, mp4: bytes, poster: bytes, *, width: int, alt: str, seconds: float):
        self.mp4, self.poster, self.width, self.alt, self.seconds = mp4, poster, width, alt, seconds

    def _repr_html_(self) -> str:
        import base64
        import html

        alt = html.escape(self.alt, quote=True)
        mp4 = base64.b64encode(self.mp4).decode("ascii")
        poster = base64.b64encode(self.poster).decode("ascii")
        return (f'<video controls width="{self.width}" preload="metadata" aria-label="{alt}" '
                f'poster="data:image/png;base64,{poster}">'
                f'<source type="video/mp4" src="data:video/mp4;base64,{mp4}">'
                f"<p>{alt} (Your browser does not play MP4 video.)</p></video>")

    def _repr_png_(self):
        import io

        Image = require("PIL.Image", "plot")

        w = Image.open(io.BytesIO(self.poster)).width
        return self.poster, {"width": w // 2}

    def __repr__(self) -> str:
        return f"Video ({self.seconds:.0f} s): {self.alt}"


def video(anim, *, alt: str, width: int = 640, seconds: float = MIN_SECONDS,
          fps: float | None = None, dpi: float | None = None, hold: float = 1.5) -> Video:
    """An animation as an embedded MP4 (H.264) with its last frame as poster.

    Parameters
    ----------
    anim : ``matplotlib.animation.FuncAnimation``
    alt : what the animation shows, in a sentence (the video's label, its fallback text and
        the plain-text output)
    width : displayed width in CSS pixels
    seconds : playing time (s) of the frames at the default frame rate: ``fps`` defaults to
        the animation's own rate, lowered so the frames last at least ``seconds``
        (fewer frames per second rather than more frames: the file stays small)
    fps : frames per second, overriding ``seconds``
    dpi : resolution of the frames; default: twice the displayed width across (2x, as the
        poster frame)
    hold : seconds the last frame stays on screen before the video ends

    Returns a :class:`Video`: a few hundred kB in the page, not the megabytes of a JavaScript
    frame player.
    """
    import os
    import tempfile

    matplotlib = require("matplotlib", "plot")
    animation = require("matplotlib.animation", "plot")

    from cbfkit.errors import CbfkitError

    if not alt or not alt.strip():
        raise CbfkitError("video: alt must describe the animation, got an empty string")
    n = sum(1 for _ in anim.new_saved_frame_seq())
    if fps is None:
        fps = min(1000.0 / anim._interval, n / seconds)
    if not fps > 0:
        raise CbfkitError(f"video: fps must be > 0, got {fps}")
    matplotlib.rcParams["animation.ffmpeg_path"] = _ffmpeg()
    writer = animation.FFMpegWriter(
        fps=fps, codec="h264",
        extra_args=["-vf", f"tpad=stop_mode=clone:stop_duration={hold:g},"
                    "pad=ceil(iw/2)*2:ceil(ih/2)*2",   # H.264 4:2:0 needs even sizes
                    "-pix_fmt", "yuv420p",
                    "-preset", "medium", "-crf", "26", "-threads", "1"])
    fig = anim._fig
    dpi = dpi if dpi is not None else 2 * width / fig.get_figwidth()
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "anim.mp4")
        anim.save(path, writer=writer, dpi=dpi)
        with open(path, "rb") as f:
            mp4 = f.read()
    # the last frame drawn (the run's end state), at 2x the displayed width
    poster, _ = figure_png(fig, dpi=2 * width / fig.get_figwidth(), max_px=2 * width, tight=False)
    return Video(mp4, poster, width=width, alt=alt.strip(), seconds=n / fps + hold)


def draw_obstacles(ax, barriers: Sequence, *, color="0.35", alpha=0.35, label="obstacle", **kw):
    """Fill each barrier's unsafe set ``{h < 0}`` (disks and ellipses) on ``ax``."""
    Ellipse = require("matplotlib.patches", "plot").Ellipse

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
    plt = require("matplotlib.pyplot", "plot")
    animation = require("matplotlib.animation", "plot")
    Circle = require("matplotlib.patches", "plot").Circle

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
        Ellipse = require("matplotlib.patches", "plot").Ellipse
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
