"""The light install (issue 24): ``pip install cbfkit-book`` brings numpy, scipy and DAQP only.

Two halves, both without network:

* the wheel's metadata: a wheel built from a copy of the sources (setuptools' PEP 517 hook,
  no isolation, no download) requires exactly numpy, scipy and daqp; cvxpy, casadi, jax,
  mujoco and matplotlib only under their extras, which the book's extras still pull in; and
  it ships ``cbfkit/py.typed`` and the package data;
* the base install's behaviour, simulated: the library runs in a subprocess whose
  ``sitecustomize`` (tests/base_install/) makes every module outside the standard library,
  numpy, scipy, daqp and cbfkit unimportable. There every library module imports, the
  top-level API gives the bits it gives in the full environment, the examples run (or stop
  with the one-line error naming their extra), the command line works where it needs no extra
  and fails in one line naming the extra where it does.

The footprint of each install (README, "Using cbfkit outside the book") was measured by hand
in empty venvs; it is not re-measured here (it downloads).
"""
from __future__ import annotations

import email.parser
import json
import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BLOCKER = ROOT / "tests" / "base_install"
BASE = {"numpy", "scipy", "daqp"}
#: extra -> distributions it must bring (the heavy dependencies issue 24 moves out of the base)
HEAVY = {"cvxpy": {"cvxpy"}, "mpc": {"casadi"}, "ad": {"jax"}, "reach": {"hj-reachability", "jax"},
         "physics": {"mujoco"}, "plot": {"matplotlib"}}
EXTRA_LINE = re.compile(r"pip install 'cbfkit-book\[(\w+)\]'")


def _name(req: str) -> str:
    return re.split(r"[\s\[<>=!~;(]", req.strip(), maxsplit=1)[0].lower().replace("_", "-")


@pytest.fixture(scope="module")
def metadata(tmp_path_factory):
    """The METADATA of a wheel built from a copy of the sources, and the wheel's file names."""
    src = tmp_path_factory.mktemp("src")
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, src / name)
    shutil.copytree(ROOT / "cbfkit", src / "cbfkit", ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    out = src / "dist"
    code = "import sys, setuptools.build_meta as b; print(b.build_wheel(sys.argv[1]))"
    res = subprocess.run([sys.executable, "-c", code, str(out)], cwd=src, capture_output=True, text=True,
                         timeout=300)
    assert res.returncode == 0, res.stderr[-2000:]
    wheel = out / res.stdout.strip().splitlines()[-1]
    with zipfile.ZipFile(wheel) as z:
        names = z.namelist()
        meta = next(n for n in names if n.endswith(".dist-info/METADATA"))
        msg = email.parser.Parser().parsestr(z.read(meta).decode())
    return msg, names


def _requires(msg) -> tuple[set[str], dict[str, set[str]]]:
    """(base requirement names, extra -> requirement names), self-references kept as 'cbfkit-book'."""
    base, extras = set(), {}
    for req in msg.get_all("Requires-Dist") or []:
        m = re.search(r"""extra\s*==\s*["']([^"']+)["']""", req)
        if m:
            extras.setdefault(m.group(1), set()).add(req.split(";")[0].strip())
        else:
            base.add(_name(req))
    return base, extras


def _closure(extras: dict[str, set[str]], extra: str) -> set[str]:
    """Every distribution name an extra brings, following cbfkit-book[...] self-references."""
    out, todo, seen = set(), [extra], set()
    while todo:
        e = todo.pop()
        if e in seen:
            continue
        seen.add(e)
        for req in extras.get(e, ()):
            if _name(req) == "cbfkit-book":
                todo += re.search(r"\[([^\]]*)\]", req).group(1).replace(" ", "").split(",")
            else:
                out.add(_name(req))
    return out


def test_base_requires_exactly_numpy_scipy_daqp(metadata):
    msg, _ = metadata
    base, extras = _requires(msg)
    assert base == BASE, f"base Requires-Dist: {sorted(base)}"
    assert msg["Name"] == "cbfkit-book"
    assert set(msg.get_all("Provides-Extra")) == set(extras)


@pytest.mark.parametrize("extra", sorted(HEAVY))
def test_each_heavy_dependency_is_an_extra(metadata, extra):
    _, extras = _requires(metadata[0])
    assert HEAVY[extra] <= _closure(extras, extra), (extra, extras.get(extra))


def test_the_books_extras_still_bring_everything(metadata):
    """notebooks: every heavy extra plus python-control, sympy, PyYAML; test: the notebooks, the
    certify extra (joblib, Dask) and pytest's plugins; book: jupyter-book."""
    _, extras = _requires(metadata[0])
    notebooks = _closure(extras, "notebooks")
    assert set().union(*HEAVY.values()) | {"control", "sympy", "pyyaml", "imageio-ffmpeg", "osqp", "clarabel"} \
        <= notebooks, sorted(notebooks)
    assert notebooks | {"joblib", "dask", "pytest", "nbval", "hypothesis", "pytest-xdist"} <= _closure(extras, "test")
    assert notebooks | {"jupyter-book", "sphinx-proof"} <= _closure(extras, "book")


def test_every_extra_the_code_names_exists(metadata):
    """The extras cbfkit._optional names in its errors are the wheel's extras."""
    from cbfkit._optional import EXTRAS

    provided = set(metadata[0].get_all("Provides-Extra"))
    assert set(EXTRAS) <= provided, sorted(set(EXTRAS) - provided)
    named = set()
    for path in (ROOT / "cbfkit").rglob("*.py"):
        named |= set(re.findall(r"""require\(\s*["'][\w.]+["']\s*,\s*["'](\w+)["']""", path.read_text()))
    assert named and named <= set(EXTRAS), sorted(named - set(EXTRAS))


def test_wheel_ships_py_typed_and_the_package_data(metadata):
    names = set(metadata[1])
    for f in ("cbfkit/py.typed", "cbfkit/papers/claims.yaml", "cbfkit/physics/diffdrive.xml",
              "cbfkit/_optional.py"):
        assert f in names, f
    assert any(n.startswith("cbfkit/data/") and n.endswith(".csv") for n in names)


# --------------------------------------------------------------------------- the base install, simulated
def _run(args, *, base: bool = True, timeout: float = 120, cwd=None):
    env = dict(os.environ)
    env.pop("CBFKIT_BLOCKED_LOG", None)
    if base:
        env["PYTHONPATH"] = os.pathsep.join([str(BLOCKER)] + [p for p in [env.get("PYTHONPATH")] if p])
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, env=env,
                          timeout=timeout, cwd=cwd or ROOT)


def test_the_blocker_blocks():
    """The simulation can fail: cvxpy, casadi, jax, mujoco and matplotlib are installed here (the
    book's environment) and unimportable under the blocker, numpy/scipy/daqp import."""
    code = ("import importlib\nfor m in ('cvxpy', 'casadi', 'jax', 'mujoco', 'matplotlib', 'yaml'):\n"
            "    try:\n        importlib.import_module(m); print(m, 'imported')\n"
            "    except ModuleNotFoundError: print(m, 'blocked')\n"
            "import numpy, scipy.linalg, daqp; print('base ok')")
    out = _run(["-c", code])
    assert out.returncode == 0, out.stderr
    assert out.stdout.split("\n")[:-1] == [f"{m} blocked" for m in ("cvxpy", "casadi", "jax", "mujoco",
                                                                    "matplotlib", "yaml")] + ["base ok"]


def test_every_library_module_imports_without_the_extras():
    """Imports of optional dependencies are lazy (inside the functions that use them)."""
    code = ("import importlib, json, pkgutil, cbfkit\nbad = {}\n"
            "for m in pkgutil.walk_packages(cbfkit.__path__, 'cbfkit.'):\n"
            "    if m.name != 'cbfkit.__main__':\n"
            "        try:\n            importlib.import_module(m.name)\n"
            "        except Exception as e:\n            bad[m.name] = repr(e)\n"
            "print(json.dumps(bad))")
    out = _run(["-c", code])
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout) == {}


def test_top_level_api_gives_the_same_bits_without_the_extras():
    """tests/base_install/base_api.py: closed form, DAQP, the batch, relative degree 2, a closed
    loop, the CLF-CBF QP; the same float bits with and without the extras. method='cvxpy' and a
    cvxpy solver: one MissingExtraError (also a CbfkitError) naming the extra."""
    script = str(BLOCKER / "base_api.py")
    base, full = _run([script, "--errors"]), _run([script], base=False)
    assert base.returncode == 0, base.stderr
    assert full.returncode == 0, full.stderr
    b, f = json.loads(base.stdout), json.loads(full.stdout)
    errors, loaded = b.pop("errors"), b.pop("heavy_loaded")
    f.pop("errors"), f.pop("heavy_loaded")
    assert b == f
    assert b["closed_form"][:2] == ["optimal", "closed_form"] and b["daqp"][:2] == ["optimal", "daqp"]
    assert loaded == []
    for name, err in errors.items():
        assert err is not None, f"{name} did not raise"
        kind, is_cbfkit_error, text = err
        assert kind == "MissingExtraError" and is_cbfkit_error and "\n" not in text, err
        assert EXTRA_LINE.search(text).group(1) == "cvxpy", text


@pytest.mark.parametrize("script", sorted((ROOT / "examples").glob("*.py")), ids=lambda p: p.name)
def test_examples_run_or_name_their_extra(script, tmp_path):
    """own_robot.py runs on the base install. An example that needs an extra (e.g. one written
    with jax.numpy) either stops with the library's one-line MissingExtraError naming it, or,
    when its own import fails, says in its text which extra it needs (``cbfkit-book[ad]``)."""
    out = _run([str(script)], cwd=tmp_path, timeout=300)
    if script.name == "own_robot.py" or out.returncode == 0:
        assert out.returncode == 0, out.stderr[-2000:]
        return
    last = out.stderr.strip().splitlines()[-1]
    if last.startswith("ModuleNotFoundError: ") and "(blocked: not in the base install)" in last:
        assert re.search(r"cbfkit-book\[\w+\]", script.read_text()), \
            f"{script.name} needs an extra and does not name it (e.g. pip install 'cbfkit-book[ad]'): {last}"
        return
    assert last.startswith("cbfkit.errors.MissingExtraError: ") and EXTRA_LINE.search(last), last


def test_own_robot_prints_the_same_lines_without_the_extras(tmp_path):
    script = str(ROOT / "examples" / "own_robot.py")
    base, full = _run([script], cwd=tmp_path), _run([script], base=False, cwd=tmp_path)
    assert base.returncode == 0 and full.returncode == 0, base.stderr + full.stderr
    assert base.stdout == full.stdout and base.stdout.startswith("completed: True;")


#: commands that need no extra: exit 0 on the base install
CLI_OK = [["--help"], ["--version"], ["list"], ["reproduce", "--help"], ["certify", "--help"], ["claims", "--help"],
          ["grade", "--help"], ["grade", "--list"], ["reproduce", "basics"], ["reproduce", "basics", "--json"]]
#: commands that need one: exit 1 and one line naming it
CLI_EXTRA = [(["claims"], "claims"), (["reproduce", "kkt"], "cvxpy"), (["reproduce", "lian"], "mpc"),
             (["reproduce", "lian-corrected"], "mpc"), (["reproduce", "amertet"], "cvxpy"),
             (["certify", "unicycle", "--scenarios", "2", "--seed", "0"], "certify")]


@pytest.mark.parametrize("args", CLI_OK, ids=" ".join)
def test_cli_without_the_extras(args):
    out = _run(["-m", "cbfkit", *args])
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() and not out.stderr.strip(), out.stderr


def test_cli_reproduce_basics_same_rows_without_the_extras():
    base, full = _run(["-m", "cbfkit", "reproduce", "basics", "--json"]), \
        _run(["-m", "cbfkit", "reproduce", "basics", "--json"], base=False)
    assert base.returncode == full.returncode == 0 and base.stdout == full.stdout


@pytest.mark.parametrize("args,extra", CLI_EXTRA, ids=lambda v: " ".join(v) if isinstance(v, list) else v)
def test_cli_names_the_missing_extra_in_one_line(args, extra):
    out = _run(["-m", "cbfkit", *args])
    assert out.returncode == 1, (out.returncode, out.stderr)
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("cbfkit: error: "), out.stderr
    assert EXTRA_LINE.search(lines[0]).group(1) == extra, lines[0]
