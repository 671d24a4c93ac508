"""The dependency direction: the library (every ``cbfkit`` module outside ``cbfkit.papers``)
never imports the reproduction layer ``cbfkit.papers``; the reproduction layer imports fine.

The one exception is the command line (``cbfkit.cli``), the application that runs the
experiments of ``cbfkit.papers.registry``: it imports the registry inside its functions, so
``import cbfkit.cli`` still loads no paper module.
"""
from __future__ import annotations

import ast
import json
import pkgutil
import subprocess
import sys
from pathlib import Path

import pytest

import cbfkit

PAPERS = "cbfkit.papers"
#: The reproduced papers' bib keys (book/references.bib), one subpackage of cbfkit.papers each;
#: no library module may be named after their authors either (as cbfkit.scenarios.lian was).
PAPER_KEYS = ("lian2024", "amertet2025")
AUTHORS = tuple(k.rstrip("0123456789") for k in PAPER_KEYS)
FRONT_ENDS = {"cbfkit.cli"}            # may import cbfkit.papers inside a function
SKIP = {"cbfkit.__main__"}             # running it is not importing it


def _modules() -> list[str]:
    return sorted(m.name for m in pkgutil.walk_packages(cbfkit.__path__, "cbfkit.") if m.name not in SKIP)


def library_modules() -> list[str]:
    return ["cbfkit"] + [m for m in _modules() if m != PAPERS and not m.startswith(PAPERS + ".")]


def paper_modules() -> list[str]:
    return [m for m in _modules() if m == PAPERS or m.startswith(PAPERS + ".")]


# Runs in a fresh interpreter: import every library module, then list what of cbfkit.papers is
# loaded. A module whose optional third-party dependency is missing (an install without an
# extra) is reported and left out; a missing cbfkit module is a failure.
_PROBE = r"""
import importlib, json, sys
missing = {}
for name in json.loads(sys.argv[1]):
    try:
        importlib.import_module(name)
    except ModuleNotFoundError as e:
        if (e.name or "").split(".")[0] == "cbfkit":
            raise
        missing[name] = e.name
authors = json.loads(sys.argv[2])
def paperish(m):
    return m == "cbfkit.papers" or m.startswith("cbfkit.papers.") or (
        m.startswith("cbfkit.") and any(a in part for part in m.split(".")[1:] for a in authors))
print(json.dumps({"papers": sorted(m for m in sys.modules if paperish(m)), "missing": missing}))
"""


def test_library_modules_load_no_paper_module():
    mods = library_modules()
    assert len(mods) >= 20 and "cbfkit.mpc.dcbf" in mods and "cbfkit.cli" in mods
    assert not [m for m in mods if any(a in m for a in AUTHORS)], "library modules named after a paper"
    out = subprocess.run([sys.executable, "-c", _PROBE, json.dumps(mods), json.dumps(AUTHORS)],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-2000:]
    res = json.loads(out.stdout.strip().splitlines()[-1])
    assert res["papers"] == [], f"importing the library loaded {res['papers']}"
    assert len(res["missing"]) <= len(mods) // 2, res["missing"]


def _imported_names(path: Path, module: str) -> set[str]:
    """Absolute names of every module ``import``-ed anywhere in ``path`` (also inside functions)."""
    pkg = module if path.name == "__init__.py" else module.rpartition(".")[0]
    names = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = pkg.split(".")
                base = ".".join(parts[:len(parts) - node.level + 1] + ([base] if base else []))
            names.add(base)
            names.update(f"{base}.{a.name}" for a in node.names)
    return names


def test_no_library_source_imports_the_papers():
    """Also the imports inside functions, which the run-time test cannot see."""
    root = Path(cbfkit.__file__).parent
    bad = {}
    for mod in library_modules():
        if mod in FRONT_ENDS:
            continue
        rel = Path(*mod.split(".")[1:])
        path = root / rel / "__init__.py" if (root / rel).is_dir() else (root / rel).with_suffix(".py")
        hits = sorted(n for n in _imported_names(path, mod) if n == PAPERS or n.startswith(PAPERS + "."))
        if hits:
            bad[mod] = hits
    assert bad == {}, f"library modules importing the reproduction layer: {bad}"


def test_relative_import_resolution():
    """The helper above resolves relative imports as Python does (so the test can fail)."""
    root = Path(cbfkit.__file__).parent
    names = _imported_names(root / "papers" / "lian2024" / "published_mpc.py", "cbfkit.papers.lian2024.published_mpc")
    assert {"cbfkit.errors", "cbfkit.papers.lian2024.scenario"} <= names
    assert "cbfkit.papers.registry" in _imported_names(root / "cli.py", "cbfkit.cli")


def test_one_subpackage_per_paper():
    assert {f"{PAPERS}.{k}" for k in PAPER_KEYS} <= set(paper_modules())


@pytest.mark.parametrize("name", paper_modules())
def test_paper_modules_import(name):
    __import__(name)
    assert name in sys.modules


#: chapter material and benchmarks that moved out of the library into cbfkit.papers (issue 10)
MOVED = {"time_solvers": "cbfkit.papers.chapters.benchmarks",
         "compare_with_ompl": "cbfkit.papers.chapters.benchmarks",
         "speed_rows": "cbfkit.papers.lian2024.speed",
         "PlanarExample": "cbfkit.papers.chapters.kkt"}


def test_chapter_material_lives_in_the_reproduction_layer():
    """No library module defines (or re-exports) a benchmark or a chapter's example; each is
    where MOVED says."""
    import importlib

    found = {}
    for mod in library_modules():
        if mod in SKIP:
            continue
        m = importlib.import_module(mod) if mod != "cbfkit" else cbfkit
        found.update({f"{mod}.{name}": mod for name in MOVED if hasattr(m, name)})
    assert found == {}, f"chapter material in the library: {sorted(found)}"
    for name, home in MOVED.items():
        assert hasattr(importlib.import_module(home), name), (name, home)


def test_claims_ledger_is_in_the_reproduction_layer():
    """The claims ledger judges the papers: it is ``cbfkit.papers.claims`` (with its YAML), and
    the command line imports it only inside a function (the first test sees the run time)."""
    root = Path(cbfkit.__file__).parent
    assert "cbfkit.claims" not in library_modules() and "cbfkit.papers.claims" in paper_modules()
    assert (root / "papers" / "claims.yaml").is_file() and not (root / "claims.yaml").exists()
    assert "cbfkit.papers.claims" in _imported_names(root / "cli.py", "cbfkit.cli")
