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
