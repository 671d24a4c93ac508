"""The top-level API: its docstring examples run as doctests, and ``import cbfkit`` stays light."""
from __future__ import annotations

import doctest
import importlib
import subprocess
import sys

import pytest

import cbfkit

# the modules whose docstrings hold the examples of the top-level API (book/api.md)
DOCTEST_MODULES = ["cbfkit", "cbfkit.dynamics", "cbfkit.barriers", "cbfkit.filters"]
HEAVY = ("casadi", "jax", "cvxpy", "matplotlib")


@pytest.mark.parametrize("name", DOCTEST_MODULES)
def test_docstring_examples(name):
    res = doctest.testmod(importlib.import_module(name), optionflags=doctest.NORMALIZE_WHITESPACE)
    assert res.attempted > 0, f"{name} has no docstring examples"
    assert res.failed == 0, f"{res.failed} of {res.attempted} docstring examples of {name} failed"


def test_import_is_light():
    code = ("import sys, cbfkit; cbfkit.make_safety_filter(cbfkit.single_integrator(2), "
            "[cbfkit.disk((1, 0), 0.5)])((0.0, 0.0), (1.0, 0.0)); "
            f"print([m for m in {HEAVY!r} if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", f"import cbfkit loaded {out.stdout.strip()}"


def test_curated_names():
    assert 15 <= len(cbfkit.__all__) <= 25
    for name in cbfkit.__all__:
        obj = getattr(cbfkit, name)
        if name != "__version__":
            assert (obj.__doc__ or "").strip(), f"cbfkit.{name} has no docstring"
    # a top-level name is the library object itself, not a copy
    assert cbfkit.make_safety_filter is importlib.import_module("cbfkit.filters").make_safety_filter
    assert cbfkit.simulate is importlib.import_module("cbfkit.sim").simulate
