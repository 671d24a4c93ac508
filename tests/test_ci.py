"""The CI's one execution per notebook: notebooks/conftest.py writes what nbval executed, and
scripts/stage_book.py lays the book out with it (README, "How CI checks the book")."""
import importlib.util
import os
import shutil
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("stage_book", ROOT / "scripts" / "stage_book.py")
stage_book = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(stage_book)

SOURCE = 'from IPython.display import display\nprint("a")\ndisplay({"x": 1})\nprint("b")'
STREAM = lambda text: nbformat.v4.new_output("stream", name="stdout", text=text)
DISPLAY = nbformat.v4.new_output("display_data", data={"text/plain": "{'x': 1}"})


def _notebook(path, second_output):
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    c1 = nbformat.v4.new_code_cell(SOURCE, execution_count=1, outputs=[STREAM("a\n"), DISPLAY, STREAM("b\n")])
    c2 = nbformat.v4.new_code_cell("print(2 + 2)", execution_count=2, outputs=[STREAM(second_output)])
    nb.cells = [nbformat.v4.new_markdown_cell("# t"), c1, c2]
    nbformat.write(nb, path)


def _nbval(tmp_path, second_output):
    """Run nbval (as make test does) on a two-cell notebook; return (exit code, executed copy or None)."""
    d = tmp_path / "nb"
    d.mkdir()
    shutil.copy(ROOT / "notebooks" / "conftest.py", d / "conftest.py")
    _notebook(d / "t.ipynb", second_output)
    out = tmp_path / "executed"
    env = {**os.environ, "CBFKIT_EXECUTED_DIR": str(out),
           "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    r = subprocess.run([sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "-q", "--nbval",
                        "--nbval-current-env", "--rootdir", str(d), str(d / "t.ipynb")],
                       cwd=d, env=env, capture_output=True, text=True, timeout=300)
    written = out / "t.ipynb"
    return r.returncode, (nbformat.read(written, as_version=4) if written.exists() else None)


def test_nbval_writes_the_executed_notebook_with_its_outputs_in_order(tmp_path):
    rc, nb = _nbval(tmp_path, "4\n")
    assert rc == 0 and nb is not None
    c1, c2 = [c for c in nb.cells if c.cell_type == "code"]
    # as the kernel sent them (nbval itself compares the streams merged)
    assert [(o.output_type, o.get("text"), o.get("data", {}).get("text/plain")) for o in c1.outputs] \
        == [("stream", "a\n", None), ("display_data", None, "{'x': 1}"), ("stream", "b\n", None)]
    assert c2.outputs[0].text == "4\n" and nb.cells[0].source == "# t"


def test_a_notebook_whose_stored_output_differs_is_not_written(tmp_path):
    rc, nb = _nbval(tmp_path, "5\n")
    assert rc != 0 and nb is None


def test_stage_puts_the_executed_notebooks_in_a_copy_with_execution_off(tmp_path):
    executed = tmp_path / "executed"
    executed.mkdir()
    names = sorted(p.name for p in (ROOT / "notebooks").glob("*.ipynb"))
    for n in names[:-1]:
        (executed / n).write_text("{}")
    with pytest.raises(FileNotFoundError, match=names[-1]):
        stage_book.stage(tmp_path / "src", ROOT / "_config.yml", executed)
    (executed / names[-1]).write_text("{}")
    out = tmp_path / "src"
    assert stage_book.stage(out, ROOT / "_config.yml", executed) == names
    assert all((out / "notebooks" / n).read_text() == "{}" for n in names)
    cfg = yaml.safe_load((out / "_config.yml").read_text())
    assert cfg["execute"]["execute_notebooks"] == "off"
    assert (out / "_toc.yml").read_text() == (ROOT / "_toc.yml").read_text()
    assert (out / "book" / "references.bib").exists() and not (out / "_build").exists()
