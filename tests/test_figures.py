"""The book's figures and animations (issue 11): 2x PNGs no wider than twice the text column,
palette-quantised; every figure and video numbered, captioned, described and referenced; videos
long enough to follow; every chapter's images and videos within the page budget.

The notebook checks read the committed outputs (fast, no build); ``scripts/page_sizes.py``
measures the built pages themselves."""
from __future__ import annotations

import base64
import io
import json
import re
import struct
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))   # the chapters and the appendix
#: Bytes of images and videos one chapter page may load. A page's own HTML (text, tables,
#: code, MathJax markup) is at most about 0.3 MB, so the page stays under issue 11's 1 MB.
MEDIA_BUDGET = 650_000

pytest.importorskip("matplotlib")
from PIL import Image  # noqa: E402  (matplotlib depends on Pillow)

from cbfkit import plotting  # noqa: E402


def _outputs(path):
    nb = json.loads(path.read_text())
    for i, cell in enumerate(nb["cells"]):
        if cell["cell_type"] == "code":
            for out in cell.get("outputs", []):
                yield i, cell, out


def _html(out) -> str:
    return "".join(out.get("data", {}).get("text/html", ""))


def _mp4_seconds(mp4: bytes) -> float:
    """Duration of an MP4 from its movie header (mvhd) box."""
    k = mp4.index(b"mvhd")
    version = mp4[k + 4]
    if version == 1:
        timescale, duration = struct.unpack(">IQ", mp4[k + 24:k + 36])
    else:
        timescale, duration = struct.unpack(">II", mp4[k + 16:k + 24])
    return duration / timescale


def media_bytes(path: Path) -> int:
    """What the chapter's page loads for its figures and videos: the PNG files myst-nb writes
    for image outputs (decoded) and the base64 text of the videos embedded in the HTML."""
    total = 0
    for _, _, out in _outputs(path):
        data = out.get("data", {})
        html = _html(out)
        if "<video" in html:
            total += len(html)
        elif "image/png" in data:
            total += len(base64.b64decode("".join(data["image/png"])))
    return total


# --- the library: figure_png, the inline formatter, video --------------------------------------
def _figure(width_in):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(width_in, 3))
    ax.plot([0, 1, 2], [0, 1, 0], label="a line")
    ax.fill_between([0, 1, 2], 0, [0, 1, 0], alpha=0.3)
    ax.legend()
    return fig


def test_wide_figure_is_capped_at_twice_the_column_and_quantised():
    fig = _figure(13.0)                   # 2600 px at 200 dpi, shown at the column's width
    png, meta = plotting.figure_png(fig)
    img = Image.open(io.BytesIO(png))
    assert img.width <= 2 * plotting.COLUMN_PX and img.width >= 2 * plotting.COLUMN_PX - 4
    assert img.mode == "P"                # palette
    assert meta == {"width": img.width // 2}     # no fixed height: it would distort a narrowed image
    full, _ = plotting.figure_png(fig, colors=0)
    assert Image.open(io.BytesIO(full)).mode == "RGB" and len(png) < len(full)


def test_narrow_figure_keeps_its_2x_resolution():
    fig = _figure(4.0)                    # about 800 px at 200 dpi: shown at 400 CSS px
    png, meta = plotting.figure_png(fig)
    img = Image.open(io.BytesIO(png))
    assert 700 < img.width <= 800
    assert meta["width"] == img.width // 2


def test_book_style_makes_figure_png_the_inline_writer():
    """In an IPython shell, book_style() makes a figure's image/png output the capped, quantised
    PNG with its display size (half its pixels) in the output metadata."""
    code = (
        "from IPython.core.interactiveshell import InteractiveShell\n"
        "import matplotlib; matplotlib.use('Agg')\n"
        "import matplotlib.pyplot as plt, base64, io, json\n"
        "from PIL import Image\n"
        "sh = InteractiveShell.instance()\n"
        "from cbfkit.plotting import book_style\n"
        "book_style()\n"
        "fig, ax = plt.subplots(figsize=(13, 4)); ax.plot([0, 1])\n"
        "data, md = sh.display_formatter.format(fig)\n"
        "img = Image.open(io.BytesIO(base64.b64decode(data['image/png'])))\n"
        "print(json.dumps([img.width, img.mode, md['image/png']]))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    width, mode, meta = json.loads(out.stdout.splitlines()[-1])
    assert width <= 2 * plotting.COLUMN_PX and mode == "P"
    assert meta["width"] == width // 2


def test_video_lasts_long_enough_and_carries_poster_and_alt():
    import numpy as np

    import cbfkit

    t = np.linspace(0.0, 1.0, 30)
    anim = plotting.animate_paths([np.c_[4 * t, np.sin(6 * t)]], lambda k: [cbfkit.disk((2, 0), 0.5)],
                                  dt=0.1, xlim=(-1, 5), ylim=(-2, 2))   # 30 frames at 20 fps: 1.5 s
    v = plotting.video(anim, alt="A dot passing a disk.", width=320, dpi=60)
    assert _mp4_seconds(v.mp4) >= plotting.MIN_SECONDS
    html = v._repr_html_()
    assert 'aria-label="A dot passing a disk."' in html and 'poster="data:image/png;base64,' in html
    assert "<p>A dot passing a disk." in html          # the fallback text
    poster, meta = v._repr_png_()
    assert Image.open(io.BytesIO(poster)).width == 2 * 320 and meta["width"] == 320
    assert "A dot passing a disk." in repr(v)
    with pytest.raises(cbfkit.CbfkitError, match="alt"):
        plotting.video(anim, alt=" ")


#: Smallest text (CSS px) a figure may show at the 1400 px window's column (issue 11: readable
#: legends); 9 pt text at 2x is 12.5 px, so a figure wider than about 10.5 in breaks it.
MIN_FONT_PX = 9.0


def test_page_font_px_is_the_smallest_text_as_the_page_shows_it():
    import matplotlib.pyplot as plt

    plotting.book_style()
    narrow, _ = plotting.figure_png(_figure(4.0))     # 2x, not narrowed: 9 pt = 12.5 CSS px
    assert plotting.page_font_px(narrow) == pytest.approx(9 / 72 * 100, rel=0.01)
    for cols, ok in ((4, False), (2, True)):          # chapter 3's old 2x4 (17 in) and a 2x2
        fig, axs = plt.subplots(2, cols, figsize=(4.25 * cols, 7.5))
        for ax in axs.flat:
            ax.plot([0, 1], label="N = 5")
            ax.legend()
        fig.tight_layout()
        png, _ = plotting.figure_png(fig)
        px = plotting.page_font_px(png)
        width_in = Image.open(io.BytesIO(png)).width / Image.open(io.BytesIO(png)).info["dpi"][0]
        assert px == pytest.approx(9 / 72 * plotting.READING_COLUMN_PX / width_in, rel=0.02)
        assert (px >= MIN_FONT_PX) is ok, (cols, px)
    fig, ax = plt.subplots(figsize=(4, 3))
    ax.text(0.5, 0.5, "small", fontsize=6)            # an annotation below the legend size counts
    assert plotting.page_font_px(plotting.figure_png(fig)[0]) == pytest.approx(6 / 72 * 100, rel=0.01)
    assert plotting.page_font_px(plotting.quantize_png(Image.new("RGB", (10, 10)))) is None


#: Every chapter's figures are laid out for MIN_FONT_PX (issue 11): every PNG records its smallest
#: font (written by figure_png) and shows it at MIN_FONT_PX or more at the column width.
@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_every_figure_text_is_readable_at_the_column_width(path):
    for i, _, out in _outputs(path):
        data = out.get("data", {})
        if "image/png" not in data or "<video" in _html(out):
            continue
        px = plotting.page_font_px(base64.b64decode("".join(data["image/png"])))
        assert px is not None, f"cell {i}: the PNG does not record its font size (re-execute)"
        assert px >= MIN_FONT_PX, f"cell {i}: smallest text {px:.1f} px on the page"


# --- the committed notebooks --------------------------------------------------------------------
@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_chapter_media_within_budget(path):
    assert media_bytes(path) <= MEDIA_BUDGET, f"{path.name}: {media_bytes(path):,} bytes of media"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_every_png_is_2x_and_at_most_twice_the_column(path):
    for i, _, out in _outputs(path):
        data = out.get("data", {})
        if "image/png" not in data or "<video" in _html(out):
            continue
        img = Image.open(io.BytesIO(base64.b64decode("".join(data["image/png"]))))
        meta = out.get("metadata", {}).get("image/png", {})
        assert img.width <= 2 * plotting.COLUMN_PX, f"cell {i}: {img.width} px wide"
        assert meta.get("width") == img.width // 2, f"cell {i}: shown at {meta.get('width')}, not 2x"
        assert "height" not in meta, f"cell {i}: a fixed height distorts the image on narrow screens"
        assert img.mode == "P", f"cell {i}: not palette-quantised ({img.mode})"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_every_figure_and_video_is_numbered_captioned_described_and_referenced(path):
    nb = json.loads(path.read_text())
    prose = "".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "markdown")
    for i, cell, out in _outputs(path):
        html = _html(out)
        is_video = "<video" in html
        if not is_video and "image/png" not in out.get("data", {}):
            continue
        fig = cell["metadata"].get("mystnb", {}).get("figure", {})
        assert fig.get("caption") and fig.get("name"), f"cell {i}: no numbered caption"
        assert f"{{numref}}`{fig['name']}`" in prose, f"cell {i}: {fig['name']} not referenced"
        if is_video:
            alt = re.search(r'aria-label="([^"]+)"', html)
            assert alt and len(alt.group(1)) > 20, f"cell {i}: video without a description"
            assert 'poster="data:image/png' in html, f"cell {i}: video without a poster"
            mp4 = base64.b64decode(re.search(r'src="data:video/mp4;base64,([^"]+)"', html).group(1))
            assert _mp4_seconds(mp4) >= plotting.MIN_SECONDS, f"cell {i}: video too short"
        else:
            alt = cell["metadata"].get("mystnb", {}).get("image", {}).get("alt", "")
            assert len(alt) > 20, f"cell {i}: figure without alt text"


# --- scripts/page_sizes.py ----------------------------------------------------------------------
def test_page_sizes_counts_html_and_the_local_media_it_loads(tmp_path):
    import importlib.util

    spec = importlib.util.spec_from_file_location("page_sizes", ROOT / "scripts" / "page_sizes.py")
    ps = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ps)
    (tmp_path / "_images").mkdir()
    (tmp_path / "_static").mkdir()
    (tmp_path / "notebooks").mkdir()
    (tmp_path / "_images" / "a.png").write_bytes(b"x" * 1000)
    (tmp_path / "_images" / "v.mp4").write_bytes(b"y" * 500)
    (tmp_path / "_static" / "logo.png").write_bytes(b"z" * 300)
    page = ('<img src="../_images/a.png"><img src="../_images/a.png">'      # counted once
            '<img src="../_static/logo.png"><img src="https://example.org/b.png">'
            '<video poster="../_images/a.png"><source src="../_images/v.mp4"></video>'
            '<img src="data:image/png;base64,AAAA">')
    (tmp_path / "notebooks" / "ch.html").write_text(page)
    (tmp_path / "index.html").write_text("<html></html>")
    rows = {r["page"]: r for r in ps.measure(tmp_path)}
    ch = rows["notebooks/ch.html"]
    assert ch["media"] == 1500 and ch["html"] == len(page) and ch["total"] == 1500 + len(page)
    assert ps.main([str(tmp_path), "--budget", "100000"]) == 0
    assert ps.main([str(tmp_path), "--budget", "1000"]) == 1         # over the budget: exit 1
    assert ps.main([str(tmp_path / "missing")]) == 2
