"""scripts/add_colab_cell.py: the Colab install cell, built from _config.yml's repository setting."""
import copy
import importlib.util
import json
import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("add_colab_cell", ROOT / "scripts" / "add_colab_cell.py")
acc = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(acc)


def _nb():
    md = {"cell_type": "markdown", "id": "t", "metadata": {}, "source": ["# Title\n"]}
    code = {"cell_type": "code", "execution_count": 1, "id": "c1", "metadata": {},
            "outputs": [{"name": "stdout", "output_type": "stream", "text": ["1\n"]}], "source": ["print(1)"]}
    return {"cells": [md, code, copy.deepcopy(code) | {"id": "c2"}], "metadata": {}, "nbformat": 4, "nbformat_minor": 5}


def test_repository_setting_is_read_from_the_config_and_a_fork_changes_it_there(tmp_path):
    cfg = tmp_path / "_config.yml"
    cfg.write_text("title: x\nrepository:\n  url: https://github.com/someone/fork-of-book\n  branch: dev\nhtml:\n  a: 1\n")
    url, branch = acc.repository(cfg)
    assert (url, branch) == ("https://github.com/someone/fork-of-book", "dev")
    src = acc.cell_source(url, branch)
    assert "git+https://github.com/someone/fork-of-book@dev" in src
    assert "https://raw.githubusercontent.com/someone/fork-of-book/dev/requirements.txt" in src
    cfg.write_text('repository:\n  url: ""\n  branch: main\n')
    assert acc.repository(cfg) == ("", "main")                          # none named: no cells
    cfg.write_text("repository:\n  url: https://gitlab.com/a/b\n")
    with pytest.raises(SystemExit, match="github.com/OWNER/REPO"):
        acc.repository(cfg)


def test_cell_is_inserted_before_the_first_code_cell_once_and_nothing_else_changes():
    nb, before = _nb(), _nb()
    src = acc.cell_source("https://github.com/o/r", "main")
    assert acc.update(nb, src) is True
    assert [c["id"] for c in nb["cells"]] == ["t", "colab-setup", "c1", "c2"]
    setup = nb["cells"][1]
    assert setup["outputs"] == [] and setup["metadata"]["tags"] == ["colab-setup", "remove-cell"]
    assert nb["cells"][:1] + nb["cells"][2:] == before["cells"]          # other cells untouched
    once = copy.deepcopy(nb)
    assert acc.update(nb, src) is False and nb == once                  # idempotent
    assert acc.update(nb, acc.cell_source("https://github.com/o/fork", "main")) is True
    assert len([c for c in nb["cells"] if "colab-setup" in c["metadata"].get("tags", [])]) == 1
    assert "git+https://github.com/o/fork@main" in "".join(nb["cells"][1]["source"])


def test_with_no_repository_the_cell_is_removed_and_nothing_else_changes():
    nb, before = _nb(), _nb()
    assert acc.update(nb, acc.cell_source("https://github.com/o/r", "main")) is True
    assert acc.update(nb, None) is True and nb == before
    assert acc.update(nb, None) is False and nb == before


def test_the_cell_does_nothing_and_prints_nothing_outside_colab(capsys):
    from IPython.core.inputtransformer2 import TransformerManager
    code = TransformerManager().transform_cell(acc.cell_source("https://github.com/o/r", "main"))
    exec(compile(code, "colab-setup", "exec"), {"get_ipython": lambda: pytest.fail("ran %pip outside Colab")})
    assert capsys.readouterr() == ("", "")


NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_every_notebook_has_the_colab_cell_of_the_configured_repository(path):
    """... and none when _config.yml names no repository (the default)."""
    nb = json.loads(path.read_text())
    url, branch = acc.repository()
    source = acc.cell_source(url, branch) if url else None
    assert acc.update(copy.deepcopy(nb), source) is False, (
        f"{path.name}: Colab cell not as _config.yml's repository ({url or 'none'}) says; run make colab-cells")
    first_code = next(c for c in nb["cells"] if c["cell_type"] == "code")
    if url:
        assert "colab-setup" in first_code["metadata"]["tags"] and not first_code["outputs"]


def test_the_repository_url_is_written_nowhere_else():
    url, _ = acc.repository()
    if not url:
        pytest.skip("_config.yml names no repository (the notebooks' test checks there are no Colab cells)")
    owner_repo = url.removeprefix("https://github.com/")
    hits = []
    for dirpath, dirnames, filenames in os.walk(ROOT):
        dirnames[:] = [d for d in dirnames if d not in {".git", ".venv", "_build", "__pycache__"}]
        for name in filenames:
            p = Path(dirpath) / name
            if name != "_config.yml" and p.suffix in {".py", ".md", ".yml", ".toml", ".txt", ".in", ".cfg", ".ipynb", ""}:
                _scan(p, owner_repo, hits)
    assert not hits, f"{url} is hard-coded in {hits}; read it from _config.yml instead"


def _scan(p, owner_repo, hits):
    text = p.read_text(errors="ignore")
    if p.suffix == ".ipynb":    # only the generated Colab cells may carry it
        cells = json.loads(text)["cells"]
        text = "".join("".join(c["source"]) for c in cells if "colab-setup" not in c["metadata"].get("tags", []))
    if owner_repo in text:
        hits.append(str(p.relative_to(ROOT)))
