"""nbval hooks for the chapter notebooks.

Cells tagged ``nbval-needs-ompl`` (chapter 9's cross-check against OMPL, an optional
package) are executed everywhere, but their stored output, computed with OMPL, is compared
only where OMPL is installed; without it they print what is skipped instead.

Every notebook that nbval executes with all of its code cells passing is also written, with
the outputs of that execution, to ``_build/executed/notebooks/NAME.ipynb``, its modification
time set to the moment its execution started. ``make book`` builds the book from these files
when they are newer than every input of the notebook (the notebook, ``cbfkit/``, the pins,
the installed environment) and executes the notebook itself otherwise: one execution of each
notebook per CI run, checked and published. A notebook with a failing, skipped or deselected
cell is not written (and a file left by an earlier run is removed when its run starts).
"""
from __future__ import annotations

import copy
import os
import time
from pathlib import Path

import nbformat
import nbval.plugin
import pytest

from cbfkit.planning import ompl_available

NEEDS_OMPL = "nbval-needs-ompl"
# where the executed notebooks go (CBFKIT_EXECUTED_DIR: another folder, for tests/test_ci.py)
EXECUTED = Path(os.environ.get("CBFKIT_EXECUTED_DIR")
                or Path(__file__).resolve().parents[1] / "_build" / "executed" / "notebooks")


def pytest_collection_modifyitems(items):
    if ompl_available():
        return
    for item in items:
        cell = getattr(item, "cell", None)
        if cell is not None and NEEDS_OMPL in cell.get("metadata", {}).get("tags", []):
            item.options["check"] = False


# ------------------------------------------------------------ executed notebooks for the book
# nbval's runtest collects a cell's outputs in ``item.test_outputs`` and then merges all
# streams of one name into the first (``coalesce_streams``), which reorders text and figures.
# The book needs them as the kernel sent them (as nbclient stores them): keep a copy of that
# list just before nbval coalesces it. Any change in nbval that breaks this leaves the
# outputs missing, and the notebook is then not written (make book executes it itself).
_runs: dict[Path, dict] = {}
_running: list = []          # the nbval cell item whose runtest is in progress (0 or 1)
_coalesce = nbval.plugin.coalesce_streams


def _recording_coalesce(outputs):
    if _running and outputs is getattr(_running[0], "test_outputs", None):
        _running[0]._raw_outputs = copy.deepcopy(list(outputs))
    return _coalesce(outputs)


nbval.plugin.coalesce_streams = _recording_coalesce


def _is_cell(item) -> bool:
    return isinstance(item, nbval.plugin.IPyNbCell)


def _path(item) -> Path:
    return Path(str(item.parent.fspath)).resolve()


@pytest.hookimpl(tryfirst=True)
def pytest_runtest_setup(item):
    if _is_cell(item) and _path(item) not in _runs:
        _runs[_path(item)] = {"start": time.time(), "outputs": {}, "ok": True}
        (EXECUTED / _path(item).name).unlink(missing_ok=True)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_call(item):
    _running[:] = [item] if _is_cell(item) else []
    try:
        yield
    finally:
        _running.clear()


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    if not _is_cell(item) or _path(item) not in _runs:
        return
    rep, run = outcome.get_result(), _runs[_path(item)]
    if rep.failed or rep.skipped:
        run["ok"] = False
    elif rep.when == "call":
        run["outputs"][item.cell_num] = getattr(item, "_raw_outputs", None)


def pytest_runtest_teardown(item, nextitem):
    if not _is_cell(item) or (nextitem is not None and getattr(nextitem, "parent", None) is item.parent):
        return
    run = _runs.pop(_path(item), None)
    if run is not None and run["ok"]:
        _write_executed(_path(item), run)


def _write_executed(path: Path, run: dict) -> None:
    """Write ``path`` with the outputs of ``run`` if every code cell ran and passed."""
    nb = nbformat.read(path, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    if any(run["outputs"].get(k) is None for k in range(len(code))):
        return
    for k, cell in enumerate(code):
        cell.execution_count = k + 1
        cell.outputs = [nbformat.from_dict(dict(o)) for o in run["outputs"][k]]
        for o in cell.outputs:
            if o.output_type == "execute_result":
                o.execution_count = k + 1
    nbformat.validate(nb)
    EXECUTED.mkdir(parents=True, exist_ok=True)
    tmp = EXECUTED / f".{path.name}.{os.getpid()}.tmp"
    nbformat.write(nb, tmp)
    os.utime(tmp, (run["start"], run["start"]))
    os.replace(tmp, EXECUTED / path.name)
