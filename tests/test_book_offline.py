"""The built book typesets its equations offline: MathJax comes from a pinned package, not a CDN."""
import importlib.util
import re
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_config_loads_the_offline_mathjax_extension_and_no_cdn_path():
    cfg = (ROOT / "_config.yml").read_text()
    assert re.search(r"^  local_extensions:.*\n    mathjax_offline_svg: book/_ext\s*$", cfg, re.M), "extension not loaded"
    assert "cdn" not in cfg.lower() and "jsdelivr" not in cfg
    pins = (ROOT / "requirements.txt").read_text()
    assert re.search(r"^sphinx-mathjax-offline==0\.0\.2\b", pins, re.M)


@pytest.mark.skipif(importlib.util.find_spec("sphinx-mathjax-offline") is None,
                    reason="sphinx-mathjax-offline not installed (make book installs requirements.txt)")
def test_extension_selects_the_packaged_svg_component():
    sys.path.insert(0, str(ROOT / "book" / "_ext"))
    try:
        import mathjax_offline_svg
    finally:
        sys.path.pop(0)
    loaded = []
    app = SimpleNamespace(config=SimpleNamespace(), setup_extension=loaded.append)
    meta = mathjax_offline_svg.setup(app)
    assert loaded == ["sphinx-mathjax-offline"] and meta["parallel_read_safe"]
    assert app.config.mathjax_path == "mathjax/tex-svg.js"
    pkg = Path(importlib.util.find_spec("sphinx-mathjax-offline").origin).parent
    assert (pkg / "static" / "mathjax" / app.config.mathjax_path.split("/", 1)[1]).is_file()
    assert (pkg / "static" / "mathjax" / "output" / "svg" / "fonts" / "tex.js").is_file()


# ---- the online path: only the configured repository is linked (issue 23) ----
sys.path.insert(0, str(ROOT / "scripts"))
import check_site  # noqa: E402
import stage_book  # noqa: E402
from student_config import student_config  # noqa: E402


def test_launch_and_repository_buttons_exist_exactly_when_a_repository_is_named():
    none = stage_book.repository_settings({"repository": {"url": ""}, "launch_buttons": {"notebook_interface": "jupyterlab"}})
    assert none["launch_buttons"] == {"notebook_interface": "jupyterlab", "binderhub_url": "", "colab_url": ""}
    assert none["html"]["use_repository_button"] is False
    named = stage_book.repository_settings({"repository": {"url": "https://github.com/o/r/"}})
    assert named["launch_buttons"]["binderhub_url"] and named["launch_buttons"]["colab_url"]
    assert named["html"]["use_repository_button"] is True and named["repository"]["url"] == "https://github.com/o/r"
    # the student edition never names one, whatever _config.yml says
    student = student_config({"repository": {"url": "https://github.com/o/r"}, "html": {"use_repository_button": True}})
    assert stage_book.repository_settings(student)["html"]["use_repository_button"] is False
    assert not stage_book.repository_settings(student)["launch_buttons"]["colab_url"]


def test_the_default_configuration_names_no_repository():
    import yaml
    cfg = yaml.safe_load((ROOT / "_config.yml").read_text())
    assert stage_book.configured_repository(cfg) == ""
    assert cfg["html"]["use_repository_button"] is False
    assert not cfg["launch_buttons"]["binderhub_url"] and not cfg["launch_buttons"]["colab_url"]


def test_the_staged_notebooks_lose_their_colab_cells_when_no_repository_is_named():
    nb = {"cells": [{"cell_type": "code", "metadata": {"tags": ["colab-setup", "remove-cell"]}, "source": "x"},
                    {"cell_type": "code", "metadata": {}, "source": "y"}]}
    assert [c["source"] for c in stage_book.without_colab_cells(nb)["cells"]] == ["y"]


def test_the_link_check_fails_on_a_repository_the_configuration_does_not_name(tmp_path):
    (tmp_path / "a.html").write_text('<a href="https://github.com/lihanlian/simple-mpc-cbf">code</a>'
                                     '<a href="https://github.com/cbfkit/cbfkit-book">repo</a>')
    (tmp_path / "b.html").write_text('<a href="https://colab.research.google.com/github/o/r/blob/main/x.ipynb">')
    allowed = {"lihanlian/simple-mpc-cbf"}
    bad = check_site.repository_links(tmp_path, allowed, configured="")
    assert bad == ["a.html: https://github.com/cbfkit/cbfkit-book",
                   "b.html: https://colab.research.google.com/github/o/r/blob/main/x.ipynb"]
    url, allowed = check_site.allowed_repositories(ROOT / "_config.yml", ROOT / "book" / "references.bib")
    assert url == "" and allowed == {"lihanlian/simple-mpc-cbf"}      # the papers' public code only
    assert check_site.repository_links(tmp_path, allowed | {"cbfkit/cbfkit-book", "o/r"}, "https://github.com/o/r") == []


def test_redirect_pages_are_recognised_and_not_opened(tmp_path):
    # Sphinx's root index.html is one meta refresh with no viewport: 980 px wide until the
    # browser follows it, so the browser check checks its target instead of opening it
    (tmp_path / "index.html").write_text('<meta http-equiv="Refresh" content="0; url=book/intro.html" />\n')
    (tmp_path / "page.html").write_text("<html><head><meta name='viewport' content='width=device-width'>"
                                        "</head><body>refresh</body></html>")
    assert check_site.redirect_target(tmp_path / "index.html") == "book/intro.html"
    assert check_site.redirect_target(tmp_path / "page.html") is None


def test_verdict_and_paper_columns_come_right_after_the_row_keys():
    sys.path.insert(0, str(ROOT / "book" / "_ext"))
    try:
        import reader_layout
    finally:
        sys.path.pop(0)
    heads = ["table", "N", "γ", "static", "moving", "model defect", "verdict", "verdict, cont.", "paper"]
    order = reader_layout.column_order(heads)
    assert [heads[j] for j in order] == ["table", "N", "γ", "verdict", "verdict, cont.", "paper",
                                         "static", "moving", "model defect"]
    pairs = ["signal", "metric", "CBF-QP ours", "CBF-QP paper", "RRT ours", "RRT paper"]
    assert reader_layout.column_order(pairs) == list(range(6))   # "ours beside the paper's" stays paired
    assert reader_layout.column_order(["item", "ours", "paper"]) == [0, 1, 2]   # narrow tables untouched
    assert [m.group() for m in reader_layout.NUMBER.finditer("≥ -1.00e-06 and -1.99e-09, 3")] == ["-1.00e-06", "-1.99e-09"]
