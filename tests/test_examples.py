"""examples/own_robot.py (book appendix "Using cbfkit on your own robot"): it runs, and it is safe."""
from __future__ import annotations

import importlib.util
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import cbfkit

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "examples" / "own_robot.py"


@pytest.fixture(scope="module")
def own_robot():
    spec = importlib.util.spec_from_file_location("own_robot", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    sys.modules["own_robot"] = mod           # dataclasses look their module up there
    spec.loader.exec_module(mod)
    return mod


def test_script_prints_a_safe_run(tmp_path):
    """The lines the appendix describes: completed, safe at every sample, not stalled, a positive
    clearance to both obstacles, the goal reached; and the plot file written."""
    args = [sys.executable, str(SCRIPT)]
    png = tmp_path / "own_robot.png"
    has_mpl = importlib.util.find_spec("matplotlib") is not None
    if has_mpl:
        args += ["--plot", str(png)]
    out = subprocess.run(args, capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert lines[0] == "completed: True; every sample safe (min h >= 0): True; stalled: False"
    crate, post = map(float, re.fullmatch(r"smallest clearance: crate (\S+) m, post (\S+) m", lines[1]).groups())
    assert crate > 0.05 and post > 0.02
    assert lines[2] == "distance to the goal at t = 12 s: < 1e-3 m"
    if has_mpl:
        assert lines[3] == f"wrote {png}" and png.stat().st_size > 10_000


def test_run_is_safe_and_the_filter_is_what_makes_it_so(own_robot):
    res = own_robot.run()
    assert res.completed and res.start_safe and not res.stalled
    assert res.min_h >= 0 and all(s == "optimal" for s in res.step_status)
    assert np.all(np.abs(res.u) <= 1.0 + 1e-9)                       # the input bounds hold
    assert min(own_robot.clearance(res)) > 0
    # the nominal law alone drives through the crate
    free = cbfkit.simulate(own_robot.mecanum,
                           lambda t, x: cbfkit.ControlStep(own_robot.nominal(t, x), own_robot.nominal(t, x),
                                                           np.array([b.value(x[:2]) for b in own_robot.obstacles()])),
                           np.zeros(3), 12.0, 0.02)
    assert free.min_h < 0


def test_crate_barrier_gradient(own_robot):
    crate = own_robot.Crate((2.0, 0.0), 0.7, 0.4)
    rng = np.random.default_rng(0)
    for p in rng.uniform(-1, 4, size=(20, 2)):
        eps = 1e-6
        fd = [(crate.value(p + e) - crate.value(p - e)) / (2 * eps) for e in np.eye(2) * eps]
        np.testing.assert_allclose(crate.grad(p), fd, rtol=1e-6, atol=1e-6)
    assert crate.value((2.7, 0.0)) == pytest.approx(0.0) and crate.value((2.0, 0.0)) == -1.0


def test_plot_without_matplotlib_is_one_line(tmp_path):
    """--plot without matplotlib: one line on stderr and exit 2, no traceback."""
    code = ("import sys; sys.modules['matplotlib'] = None; sys.argv = ['own_robot.py', '--plot', 'x.png']; "
            f"import runpy; runpy.run_path({str(SCRIPT)!r}, run_name='__main__')")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path)
    assert out.returncode == 2 and out.stderr.count("\n") == 1 and "matplotlib" in out.stderr
    assert not (tmp_path / "x.png").exists()
