"""Structural checks of the committed notebooks (nbval passes silently on stripped ones)."""
import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
CHAPTERS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))   # not the appendix own_robot


def _toc_files():
    text = (ROOT / "_toc.yml").read_text()
    return re.findall(r"file:\s*(\S+)", text) + re.findall(r"root:\s*(\S+)", text)


def test_there_are_notebooks():
    assert NOTEBOOKS, "no notebooks found"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_every_code_cell_has_stored_output(path):
    nb = json.loads(path.read_text())
    missing, errors = [], []
    for i, cell in enumerate(nb["cells"]):
        if cell["cell_type"] != "code" or not "".join(cell["source"]).strip():
            continue
        colab_setup = "colab-setup" in cell.get("metadata", {}).get("tags", [])
        # executed: outputs, or an execution count for a silent cell (imports, asserts);
        # a stripped notebook has neither
        silent = cell.get("execution_count") is not None
        if not cell.get("outputs") and not silent and not colab_setup:   # the Colab install cell prints nothing elsewhere
            missing.append(i)
        if any(o.get("output_type") == "error" for o in cell.get("outputs", [])):
            errors.append(i)
    assert not missing, f"{path.name}: code cells without stored output: {missing}"
    assert not errors, f"{path.name}: cells with stored errors: {errors}"


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.name)
def test_plumbing_is_out_of_the_readers_view(path):
    """nbval's ignore marker is a cell tag, not a comment; version and run-time prints are in
    removed cells; the box is at the top, under its own heading."""
    nb = json.loads(path.read_text())
    md = [i for i, c in enumerate(nb["cells"]) if c["cell_type"] == "markdown"]
    box = [i for i in md if "## Reproduced / differs, and why" in "".join(nb["cells"][i]["source"])]
    assert box == [md[1]], f"{path.name}: the box is not the cell after the objectives block"
    for i, c in enumerate(nb["cells"]):
        src = "".join(c["source"])
        tags = c.get("metadata", {}).get("tags", [])
        assert "NBVAL_IGNORE_OUTPUT" not in src, f"{path.name} cell {i}: use the nbval-ignore-output tag"
        if re.search(r"__version__|run time", src) and c["cell_type"] == "code":
            assert "remove-cell" in tags, f"{path.name} cell {i}: version/run-time print in view"


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.name)
def test_chapter_has_summary_box_and_assert(path):
    nb = json.loads(path.read_text())
    md = "\n".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "markdown")
    src = "\n".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code")
    assert "Reproduced / differs, and why" in md, f"{path.name}: no 'Reproduced / differs, and why' box"
    assert re.search(r"^\s*assert\b", src, re.M), f"{path.name}: no assert on the chapter's claim"


def test_toc_and_notebooks_agree():
    toc = _toc_files()
    for f in toc:
        stem = ROOT / f
        assert stem.with_suffix(".md").exists() or stem.with_suffix(".ipynb").exists(), f"toc entry {f} missing"
    listed = {f for f in toc if f.startswith("notebooks/")}
    for nb in NOTEBOOKS:
        assert f"notebooks/{nb.stem}" in listed, f"{nb.name} is not in _toc.yml"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_no_test_plumbing_in_the_readers_view(path):
    """Issue 11: a cell shown with its code has no assert and no timing code, and no shown
    output confirms that checks passed ("all assertions hold"); asserts run in removed-input
    cells."""
    nb = json.loads(path.read_text())
    hidden_code = {"remove-input", "remove-cell", "hide-input", "hide-cell"}
    for i, c in enumerate(nb["cells"]):
        if c["cell_type"] != "code":
            continue
        tags = set(c.get("metadata", {}).get("tags", []))
        src = "".join(c["source"])
        if not tags & hidden_code:
            assert not re.search(r"^\s*assert\b", src, re.M), f"{path.name} cell {i}: assert in view"
            assert "perf_counter" not in src, f"{path.name} cell {i}: timing code in view"
        if tags & {"remove-cell", "remove-output"}:
            continue
        for o in c.get("outputs", []):
            text = "".join(o.get("text", "")) + "".join(o.get("data", {}).get("text/plain", ""))
            assert "assertions hold" not in text.lower(), f"{path.name} cell {i}: check print in view"
