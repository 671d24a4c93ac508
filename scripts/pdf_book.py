"""Build the whole book as two PDFs, ``_build/pdf/book.pdf`` and ``_build/pdf/book-student.pdf``.

The student edition is the same book without the solutions to the exercises (the student
HTML build's configuration, ``scripts/student_config.py``: ``hide_solutions``, no repository),
typeset from the sources as ``scripts/stage_book.py --student`` lays them out (the
instructors' page, with the midterm, replaced by a note).

The notebooks are committed with their outputs (CI checks them with nbval), so the PDF is
typeset from those outputs and no notebook is re-executed: the configuration is
``_config.yml`` with ``execute.execute_notebooks: off`` and the XeLaTeX engine (Unicode in
code outputs and prose), written to ``_build/pdf_config.yml`` so the PDF build cannot drift
from the main configuration. LaTeX comes from the distribution's packages; when a program
is missing the script prints one line naming the Debian packages and exits with status 2.

    .venv/bin/python scripts/pdf_book.py            # what `make pdf` runs: both editions
    .venv/bin/python scripts/pdf_book.py --edition student   # one of them
    python3 scripts/pdf_book.py --check-latex       # only the LaTeX check (any Python 3)
    .venv/bin/python scripts/pdf_book.py --config-only OUT
"""
from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from student_config import relocated, student_config  # noqa: E402  (scripts/ is not a package)

ROOT = Path(__file__).resolve().parents[1]
OUT_DIR = ROOT / "_build" / "pdf"
ENGINE = "xelatex"
LATEX_FILES = Path(__file__).resolve().parent / "pdf_latex"
# Debian 12 packages (with their dependencies about 125 MB to download, 380 MB installed): XeLaTeX and latexmk, the LaTeX
# packages of Sphinx's writer and of sphinx-jupyterbook-latex (texlive-latex-extra brings
# texlive-latex-recommended), the text fonts (GNU FreeFont, Sphinx's XeLaTeX default) and
# the math font of unicode-math (Latin Modern Math, from lmodern's fonts-lmodern).
DEBIAN_PACKAGES = ("texlive-xetex", "texlive-latex-extra", "texlive-fonts-recommended",
                   "fonts-freefont-otf", "lmodern", "latexmk")
PROGRAMS = (ENGINE, "latexmk", "makeindex", "kpsewhich")
FONTS = ("FreeSerif", "FreeSans", "FreeMono")      # found by fontconfig
TEX_FILES = ("latinmodern-math.otf",)              # found by kpathsea

def part_preamble(toc: dict) -> str:
    """LaTeX that numbers the chapters as the HTML book does, lets inline code wrap and
    keeps the set-minus sign.

    The parts of ``_toc.yml`` become unnumbered dividers (their captions already say
    "Part I." ...); chapters are numbered only in the parts marked ``numbered: true``, so the
    front and back matter are unnumbered and the first numbered chapter is chapter 1.
    """
    cases = "".join(r"\or\setcounter{secnumdepth}{%d}" % (2 if p.get("numbered") else -1)
                    for p in toc.get("parts", []))
    return "\n".join([
        r"\makeatletter",
        r"\newcounter{cbfkitpart}",
        r"\renewcommand{\partname}{}\renewcommand{\thepart}{}",
        r"\let\cbfkit@part\part",
        r"\renewcommand{\part}{\stepcounter{cbfkitpart}%",
        r"  \ifcase\value{cbfkitpart}" + cases + r"\fi\cbfkit@part}",
        r"\makeatother",
        # inline code (test names, identifiers) may also break after an underscore
        r"\def\cbfkitus{\discretionary{\textunderscore}{}{\textunderscore}}",
        r"\let\cbfkitupquote\sphinxupquote",
        r"\protected\def\sphinxupquote#1{\cbfkitupquote{\let\_\cbfkitus#1}}",
        # unicode-math maps \setminus to U+29F5, which Latin Modern Math lacks (the sign
        # would vanish): use U+2216, set after unicode-math's own begin-document set-up
        r"\AddToHook{begindocument/end}{\let\setminus\smallsetminus}", ""])


def pdf_config(config: dict, toc: dict, root: Path = ROOT) -> dict:
    """``config`` and ``toc`` (the parsed ``_config.yml``, ``_toc.yml`` of the book in ``root``)
    made into the PDF build's configuration: stored outputs, XeLaTeX, chapter numbers as in
    the HTML book, wrapping wide tables."""
    out = relocated(config, root)                # the config lives in _build/: absolute paths
    out["execute"] = {**(out.get("execute") or {}), "execute_notebooks": "off"}
    out["latex"] = {**(out.get("latex") or {}), "latex_engine": ENGINE}
    sphinx = dict(out.get("sphinx") or {})
    sphinx["local_extensions"] = {**(sphinx.get("local_extensions") or {}),
                                  "pdf_extension": str(LATEX_FILES)}  # numbering, wide tables
    config_ = dict(sphinx.get("config") or {})
    latex_elements = dict(config_.get("latex_elements") or {})
    latex_elements["preamble"] = latex_elements.get("preamble", "") + part_preamble(toc)
    # sphinx-jupyterbook-latex's document class requires bbm.sty, which Debian ships only in
    # the 1.4 GB texlive-fonts-extra: a three-line stand-in is copied next to the .tex file.
    # The general index ({index} entries): Sphinx asks XeLaTeX builds for xindy, which Debian
    # ships in a separate package; makeindex (texlive-binaries, always there) does the job.
    sphinx["config"] = {**config_, "latex_elements": latex_elements, "latex_use_xindy": False,
                        "latex_additional_files": [str(LATEX_FILES / "bbm.sty")]}
    out["sphinx"] = sphinx
    return out


def missing_latex(which=shutil.which, fonts_found=None, tex_file_found=None) -> list[str]:
    """The LaTeX programs, fonts and files the build needs but this machine lacks (empty: all there)."""
    missing = [p for p in PROGRAMS if which(p) is None]
    fonts_found = fonts_found or _fonts_found
    missing += [f for f in FONTS if not fonts_found(f)]
    if "kpsewhich" not in missing:
        tex_file_found = tex_file_found or _tex_file_found
        missing += [f for f in TEX_FILES if not tex_file_found(f)]
    return missing


def _fonts_found(family: str) -> bool:
    if shutil.which("fc-list") is None:
        return False
    out = subprocess.run(["fc-list", family], capture_output=True, text=True).stdout
    return bool(out.strip())


def _tex_file_found(name: str) -> bool:
    return subprocess.run(["kpsewhich", name], capture_output=True, text=True).returncode == 0


EDITIONS = {"full": "book.pdf", "student": "book-student.pdf"}


def write_config(path: Path, edition: str = "full") -> Path:
    import yaml     # here, so that --check-latex runs with any Python (make pdf, before .venv)

    config = yaml.safe_load((ROOT / "_config.yml").read_text())
    if edition == "student":
        config = student_config(config)
    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(pdf_config(config, toc), sort_keys=False))
    return path


def pdf_target() -> str:
    """The file name of the .tex (and .pdf) Sphinx writes: ``latex.latex_documents.targetname``."""
    import yaml

    return yaml.safe_load((ROOT / "_config.yml").read_text())["latex"]["latex_documents"]["targetname"]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config-only", metavar="OUT", help="only write the configuration to OUT")
    ap.add_argument("--check-latex", action="store_true", help="only check that LaTeX is installed")
    ap.add_argument("--edition", action="append", choices=list(EDITIONS),
                    help="build only this edition (repeatable; default: both)")
    ap.add_argument("--jupyter-book", default=str(Path(sys.executable).with_name("jupyter-book")),
                    help="the jupyter-book program (default: next to this Python)")
    args = ap.parse_args(argv)
    if args.config_only:
        print(write_config(Path(args.config_only), (args.edition or ["full"])[0]))
        return 0
    missing = missing_latex()
    if missing:
        print(f"make pdf: LaTeX is missing ({', '.join(missing)}); install it with: "
              f"apt-get install {' '.join(DEBIAN_PACKAGES)}", file=sys.stderr)
        return 2
    if args.check_latex:
        return 0
    OUT_DIR.mkdir(parents=True, exist_ok=True)
    # the editions are independent builds (own output folders): run them side by side, one
    # XeLaTeX each on the two cores, each logging to _build/pdf/<edition>.log
    running = [start(edition, args.jupyter_book) for edition in args.edition or list(EDITIONS)]
    return max(finish(*job) for job in running)


def start(edition: str, jupyter_book: str) -> tuple:
    """Start typesetting one edition into ``_build/pdf/<edition>/``."""
    config = write_config(ROOT / "_build" / f"pdf_config_{edition}.yml", edition)
    work = OUT_DIR / edition
    shutil.rmtree(work, ignore_errors=True)
    source = ROOT
    if edition == "student":      # the sources as the student HTML has them: no instructors' kit
        from stage_book import stage
        source = ROOT / "_build" / "pdf_student_src"
        stage(source, config, ROOT / "notebooks", student=True)     # the stored outputs
        config = source / "_config.yml"
    cmd = [jupyter_book, "build", str(source), "--config", str(config),
           "--path-output", str(work), "--builder", "pdflatex"]
    log = (OUT_DIR / f"{edition}.log").open("w")
    return edition, subprocess.Popen(cmd, cwd=ROOT, stdout=log, stderr=subprocess.STDOUT), log, time.perf_counter()


def finish(edition: str, proc: subprocess.Popen, log, started: float) -> int:
    """Wait for one edition; copy its PDF to ``_build/pdf/<EDITIONS[edition]>``; the exit status."""
    status = proc.wait()
    log.close()
    pdf = OUT_DIR / edition / "_build" / "latex" / Path(pdf_target()).with_suffix(".pdf")
    if status != 0 or not pdf.is_file():
        tail = (OUT_DIR / f"{edition}.log").read_text(errors="replace").splitlines()[-15:]
        print("\n".join(tail), file=sys.stderr)
        print(f"make pdf: the LaTeX build of the {edition} edition failed (status {status}); "
              f"see {(OUT_DIR / f'{edition}.log').relative_to(ROOT)} and {pdf.with_suffix('.log')}",
              file=sys.stderr)
        return 1
    book = OUT_DIR / EDITIONS[edition]
    shutil.copyfile(pdf, book)
    print(f"wrote {book.relative_to(ROOT)} ({book.stat().st_size / 1e6:.1f} MB, "
          f"{_pages(pdf.with_suffix('.log'))} pages) in {time.perf_counter() - started:.0f} s")
    return 0


def _pages(log: Path) -> str:
    """The page count XeLaTeX wrote to ``log`` ("Output written on X.pdf (224 pages, ...)"), or '?'."""
    import re
    found = re.findall(r"Output written on .*?\((\d+) pages?", log.read_text(errors="replace")) if log.is_file() else []
    return found[-1] if found else "?"


if __name__ == "__main__":
    sys.exit(main())
