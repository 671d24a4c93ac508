"""The pinned environment resolves where readers are (scripts/check_platforms.py, make check-platforms).

Each case runs ``uv pip compile`` for one target platform and Python version: it reads the
package index and installs nothing. Skipped when uv is not installed.
"""
import importlib.util
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("check_platforms", ROOT / "scripts" / "check_platforms.py")
cp = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(cp)

UV = cp.find_uv()
needs_uv = pytest.mark.skipif(UV is None, reason="uv not found (make test installs it into .venv; or set $UV)")
TARGETS = [(p, v) for p in cp.PLATFORMS.values() for v in cp.PYTHONS]


@needs_uv
@pytest.mark.parametrize("platform,python", TARGETS, ids=[f"{p}-py{v}" for p, v in TARGETS])
def test_pins_resolve_with_wheels_and_are_complete(platform, python):
    problems = cp.check(UV, platform, python)
    assert not problems, f"{platform}, Python {python}: " + "; ".join(problems)


def test_the_four_platforms_and_two_pythons_are_checked():
    assert set(cp.PLATFORMS) == {"Linux x86-64", "Linux aarch64", "macOS arm64 (13+)", "Windows x86-64"}
    assert cp.PYTHONS == ("3.11", "3.12")


def test_casadi_stays_pinned_for_every_platform_and_ompl_is_linux_only():
    lines = (ROOT / "requirements.txt").read_text().splitlines()
    casadi = [ln for ln in lines if ln.startswith("casadi")]
    assert len(casadi) == 1 and re.match(r"casadi==3\.6\.5\s*(#.*)?$", casadi[0]), casadi
    ompl = [ln for ln in lines if ln.startswith("ompl")]
    assert len(ompl) == 1 and "sys_platform == 'linux'" in ompl[0], ompl


def test_binder_environment_installs_exactly_the_pins():
    text = (ROOT / "environment.yml").read_text()
    pip = re.search(r"^\s*- pip:\n((?:\s+- .*\n?)+)", text, re.M)
    assert pip, "environment.yml has no pip section"
    entries = [e.strip()[2:].strip() for e in pip.group(1).splitlines() if e.strip()]
    assert entries == ["-r requirements.txt", "-e ."], entries
    deps = text.split("dependencies:", 1)[1]
    conda = [e for e in re.findall(r"^  - (.+?)\s*$", deps, re.M) if e != "pip:"]
    assert conda == ["python=3.11", "pip"], conda   # nothing from conda besides the interpreter
