"""cbfkit._util.quiet_stdout: the one stdout silencer (Python- and C-level writes)."""
from __future__ import annotations

import subprocess
import sys

CODE = r"""
import os, sys
from cbfkit._util import quiet_stdout
print("before", flush=True)
with quiet_stdout():
    print("python-level")
    os.write(1, b"fd-level\n")
print("after", flush=True)
from cbfkit.papers.lian2024 import audit
audit._quiet()                      # the worker initialiser: silenced for good
print("worker python-level", flush=True)
os.write(1, b"worker fd-level\n")
"""


def test_quiet_stdout_silences_both_levels_and_restores():
    out = subprocess.run([sys.executable, "-c", CODE], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["before", "after"]
