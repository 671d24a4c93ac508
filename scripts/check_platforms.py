"""Check that the pins of requirements.txt resolve on every platform the book supports.

For each (platform, Python) pair below, ``uv pip compile requirements.txt --python-platform P
--python-version V`` resolves the pins for that target without installing anything (it only
reads the package index). A pair passes when

* the resolution succeeds with wheels only, except for the source builds listed in
  ``SOURCE_BUILDS`` (a pinned version that ships no wheel for that target), and
* every package of the resolution is pinned in requirements.txt at exactly that version
  (no platform-specific dependency is left to the resolver of the day).

Usage: ``python scripts/check_platforms.py [--uv PATH]`` (``make check-platforms``); exit
status 0 if every pair passes, 1 if one fails, 2 if uv is not found. Standard library only.
"""
from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
REQUIREMENTS = ROOT / "requirements.txt"

#: uv's target triples: glibc >= 2.28 Linux, macOS >= 13 on Apple silicon, 64-bit Windows.
PLATFORMS = {
    "Linux x86-64": "x86_64-manylinux_2_28",
    "Linux aarch64": "aarch64-manylinux_2_28",
    "macOS arm64 (13+)": "aarch64-apple-darwin",
    "Windows x86-64": "x86_64-pc-windows-msvc",
}
#: macOS version the wheels must support (uv reads it from MACOSX_DEPLOYMENT_TARGET).
MACOS_MIN = "13.0"
#: "3.11" means 3.11.0, the oldest patch level (soupsieve's version split is exercised).
PYTHONS = ("3.11", "3.12")
#: pins that have no wheel for a target and are built from their sdist there.
#: casadi 3.6.5 (kept exactly: paper B's tables are bit-exact only with it) has no cp312
#: wheel for Linux aarch64; pip builds it from source (C++ toolchain and CMake needed).
SOURCE_BUILDS = {("aarch64-manylinux_2_28", "3.12"): frozenset({"casadi"})}

_PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([^\s;#]+)")


def normalize(name: str) -> str:
    """PEP 503 normalized project name."""
    return re.sub(r"[-_.]+", "-", name).lower()


def pins(text: str) -> set[tuple[str, str]]:
    """``(name, version)`` of every ``name==version`` line (markers ignored)."""
    out = set()
    for line in text.splitlines():
        m = _PIN.match(line.strip())
        if m:
            out.add((normalize(m.group(1)), m.group(2)))
    return out


def find_uv(explicit: str | None = None) -> str | None:
    """uv from ``--uv``, ``$UV``, the project's ``.venv``, next to this Python, or ``PATH``."""
    for cand in (explicit, os.environ.get("UV"), ROOT / ".venv" / "bin" / "uv",
                 Path(sys.executable).with_name("uv")):
        if cand and Path(cand).is_file() and os.access(cand, os.X_OK):
            return str(cand)
    return shutil.which("uv")


def check(uv: str, platform: str, python: str, requirements: Path = REQUIREMENTS) -> list[str]:
    """Problems found for one target (empty list: it resolves, wheels only, fully pinned)."""
    pinned = pins(requirements.read_text())
    allowed = SOURCE_BUILDS.get((platform, python), frozenset())
    binary_only = [a for name, _ in sorted(pinned) if name not in allowed
                for a in ("--only-binary", name)]
    cmd = [uv, "pip", "compile", "-q", str(requirements), "--python-platform", platform,
           "--python-version", python, "--no-header", "--no-annotate", *binary_only]
    env = dict(os.environ, MACOSX_DEPLOYMENT_TARGET=MACOS_MIN)   # oldest macOS checked
    res = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if res.returncode != 0:
        msg = " ".join(res.stderr.split())
        return [f"does not resolve: {msg[:600]}"]
    resolved = pins(res.stdout)
    names = {n for n, _ in pinned}
    return [f"{n}=={v} is resolved but not pinned" + (" (pinned at another version)" if n in names else "")
            for n, v in sorted(resolved - pinned)]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--uv", help="path of the uv executable")
    args = ap.parse_args(argv)
    uv = find_uv(args.uv)
    if uv is None:
        print("uv not found: run `make test` once (it installs uv into .venv) or pass --uv PATH",
              file=sys.stderr)
        return 2
    failed = 0
    for label, platform in PLATFORMS.items():
        for python in PYTHONS:
            problems = check(uv, platform, python)
            extra = SOURCE_BUILDS.get((platform, python))
            note = f" (source build: {', '.join(sorted(extra))})" if extra else ""
            print(f"{label:18s} Python {python}: " + ("ok" + note if not problems else "FAIL"))
            for p in problems:
                print(f"    {p}")
            failed += bool(problems)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
