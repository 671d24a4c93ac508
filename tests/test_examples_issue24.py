"""The issue-24 examples (examples/jax_barrier.py, moving_pedestrian.py, weighted_unicycle.py): each
runs as a script, prints a safe run, and is under 30 lines of user code (lines that are not
blank, comments or the module docstring)."""
from __future__ import annotations

import ast
import importlib.util
import io
import re
import subprocess
import sys
import tokenize
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "examples"
HAS_JAX = importlib.util.find_spec("jax") is not None


def user_lines(path: Path) -> int:
    """Lines holding code: not blank, not only a comment, not in the module docstring."""
    src = path.read_text()
    doc = ast.get_docstring(ast.parse(src), clean=False)
    skip = set()
    if doc is not None:
        node = ast.parse(src).body[0]
        skip = set(range(node.lineno, node.end_lineno + 1))
    code = set()
    for tok in tokenize.generate_tokens(io.StringIO(src).readline):
        if tok.type not in (tokenize.COMMENT, tokenize.NL, tokenize.NEWLINE, tokenize.INDENT, tokenize.DEDENT,
                            tokenize.ENDMARKER):
            code.update(range(tok.start[0], tok.end[0] + 1))
    return len(code - skip)


def run(name: str) -> list[str]:
    out = subprocess.run([sys.executable, str(ROOT / name)], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    return out.stdout.splitlines()


@pytest.mark.parametrize("name", ["jax_barrier.py", "moving_pedestrian.py", "weighted_unicycle.py"])
def test_under_30_lines_of_user_code(name):
    assert user_lines(ROOT / name) < 30, user_lines(ROOT / name)


@pytest.mark.skipif(not HAS_JAX, reason="needs the extra 'ad' (JAX)")
def test_jax_barrier_example():
    lines = run("jax_barrier.py")
    assert lines[0] == "completed: True; every sample safe (min h >= 0): True"
    assert float(re.fullmatch(r"distance to the goal at t = 10 s: (\S+) m", lines[1]).group(1)) < 0.05


def test_moving_pedestrian_example():
    lines = run("moving_pedestrian.py")
    assert lines[0] == "completed: True; every sample safe (min h >= 0): True"
    gap, left = map(float, re.fullmatch(r"closest approach: (\S+) m beyond the 0.6 m radius; distance to the "
                                        r"goal: (\S+) m", lines[1]).groups())
    assert gap >= 0 and left < 0.05


def test_weighted_unicycle_example():
    """W = I stalls in front of the post; W = diag(1, 0.02) steers round it to the goal; both safe."""
    plain, weighted = run("weighted_unicycle.py")
    pat = r"W = diag\((\S+), (\S+)\): safe \(min h >= 0\): (\w+); stalled: (\w+); distance to the goal at t = 10 s: (\S+) m"
    p, w = re.fullmatch(pat, plain).groups(), re.fullmatch(pat, weighted).groups()
    assert p[2] == w[2] == "True"
    assert p[3] == "True" and float(p[4]) > 1.0
    assert w[3] == "False" and float(w[4]) < 0.05


def test_jax_barrier_example_needs_the_filter():
    """The nominal law alone drives the car into the crate (so the example's safety is the filter's)."""
    pytest.importorskip("jax")
    src = (ROOT / "jax_barrier.py").read_text()
    ns: dict = {}
    exec(compile(src.split("run = cbfkit.simulate")[0], str(ROOT / "jax_barrier.py"), "exec"), ns)   # noqa: S102
    import numpy as np

    import cbfkit
    free = cbfkit.simulate(ns["car"], lambda t, x: cbfkit.ControlStep(ns["nominal"](t, x), ns["nominal"](t, x),
                                                                      np.array([float(ns["crate"](x))])),
                           np.array([0.0, -0.25, 0.0, 1.0]), 10.0, 0.02)
    assert free.min_h < 0
