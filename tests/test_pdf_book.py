"""`make pdf` (scripts/pdf_book.py): the configuration of the PDF build and its LaTeX check.

The LaTeX run itself is not part of the tests (it takes minutes; README, "The PDF").
"""
import subprocess
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))
sys.path.insert(0, str(ROOT / "scripts" / "pdf_latex"))
import pdf_book  # noqa: E402
from pdf_extension import LINE, column_weights  # noqa: E402

CONFIG = yaml.safe_load((ROOT / "_config.yml").read_text())
TOC = yaml.safe_load((ROOT / "_toc.yml").read_text())


def test_pdf_config_uses_stored_outputs_and_changes_nothing_else_of_the_book():
    out = pdf_book.pdf_config(CONFIG, TOC)
    assert out["execute"]["execute_notebooks"] == "off"
    assert CONFIG["execute"]["execute_notebooks"] != "off"         # the main build executes
    assert out["latex"]["latex_engine"] == "xelatex"
    assert out["latex"]["latex_documents"] == CONFIG["latex"]["latex_documents"]
    same = lambda c: {k: v for k, v in c.items() if k not in ("execute", "latex", "sphinx")}
    assert same(out) == same(CONFIG)
    sphinx = out["sphinx"]
    assert sphinx["extra_extensions"] == CONFIG["sphinx"]["extra_extensions"]
    for key, value in CONFIG["sphinx"]["config"].items():
        assert sphinx["config"][key] == value
    # the configuration is written to _build/: every local extension path must be absolute
    for name, path in sphinx["local_extensions"].items():
        assert Path(path).is_absolute() and (Path(path) / f"{name}.py").is_file(), name
    for f in sphinx["config"]["latex_additional_files"]:
        assert Path(f).is_file(), f
    # the chapters carry {index} entries: the index is made by makeindex, not xindy (which
    # Debian ships separately; its absence failed the build after the entries were added)
    assert sphinx["config"]["latex_use_xindy"] is False


def test_part_preamble_numbers_only_the_numbered_parts():
    pre = pdf_book.part_preamble(TOC)
    cases = pre.split(r"\ifcase\value{cbfkitpart}", 1)[1].split(r"\fi", 1)[0]
    depths = [int(c.split("{")[-1].rstrip("}")) for c in cases.split(r"\or")[1:]]
    assert depths == [2 if p.get("numbered") else -1 for p in TOC["parts"]]
    assert depths[0] == -1 and depths[-1] == -1 and 2 in depths      # front/back matter unnumbered


def test_missing_latex_names_what_is_missing():
    everything = dict(which=lambda p: f"/usr/bin/{p}", fonts_found=lambda f: True,
                      tex_file_found=lambda f: True)
    assert pdf_book.missing_latex(**everything) == []
    missing = pdf_book.missing_latex(lambda p: None if p == "latexmk" else "/x",
                                     lambda f: f != "FreeMono", lambda f: False)
    assert missing == ["latexmk", "FreeMono", "latinmodern-math.otf"]


def test_without_latex_make_pdf_prints_one_line_with_the_debian_packages_and_fails(tmp_path):
    # a PATH with python only: no xelatex, latexmk or fc-list
    (tmp_path / "python").symlink_to(sys.executable)
    done = subprocess.run([str(tmp_path / "python"), str(ROOT / "scripts" / "pdf_book.py")],
                          capture_output=True, text=True, env={"PATH": str(tmp_path)}, cwd=ROOT)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in done.stderr, done.stderr
    assert "apt-get install " + " ".join(pdf_book.DEBIAN_PACKAGES) in lines[0]
    assert done.stdout == ""                            # stopped before building anything


def test_column_weights_keep_words_whole_and_fill_a_line():
    rows = [["A01", "Abstract", "CBF-QP improves the steady-state error over RRT by 93 %.",
             "refuted", "The 93 % is Table 1's control-gain error cell " * 3, "chapter 9"]]
    w = column_weights(rows, 6)
    assert abs(sum(w) - LINE) <= len(w)                 # rounding
    for j, text in enumerate(rows[0]):
        assert w[j] >= min(25, max(map(len, text.split())) + 2), (j, w)
    assert w[4] > w[2] > w[0]                           # longer cells get more room
    assert column_weights([["x" * 30] * 5], 5) == [25] * 5   # words too long: each its cap


def test_pdf_numbers_exercises_like_the_html_book():
    from pdf_extension import HTML_SECNUM_DEPTH
    assert CONFIG["sphinx"]["config"].get("numfig_secnum_depth", 1) == HTML_SECNUM_DEPTH


def test_the_student_pdf_is_built_without_solutions_and_the_full_one_with_them(tmp_path):
    full = yaml.safe_load(pdf_book.write_config(tmp_path / "full.yml", "full").read_text())
    student = yaml.safe_load(pdf_book.write_config(tmp_path / "student.yml", "student").read_text())
    assert "hide_solutions" not in full["sphinx"]["config"]
    assert student["sphinx"]["config"]["hide_solutions"] is True
    assert student["execute"]["execute_notebooks"] == "off" and student["latex"]["latex_engine"] == "xelatex"
    assert set(pdf_book.EDITIONS.values()) == {"book.pdf", "book-student.pdf"}


def test_page_count_is_read_from_the_latex_log(tmp_path):
    log = tmp_path / "x.log"
    log.write_text("...\nOutput written on cbfkit-book.pdf (224 pages).\n")
    assert pdf_book._pages(log) == "224"
    assert pdf_book._pages(tmp_path / "missing.log") == "?"
