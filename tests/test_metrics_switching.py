"""Input switching measures (chapter 4's chattering table)."""
import numpy as np
import pytest

from cbfkit import CbfkitError
from cbfkit.metrics import input_switching


def test_bang_bang_and_smooth_inputs_are_told_apart():
    bang = np.array([1.0, 1.0, -1.0, -1.0, 1.0, 0.0, 1.0])
    m = input_switching(bang[:, None])
    assert m["sign_changes"] == 2                       # +1 -> -1 -> +1; the zero starts no change
    assert m["total_variation"] == pytest.approx(2 + 2 + 1 + 1)
    assert m["max_jump"] == pytest.approx(2.0)
    smooth = np.sin(np.linspace(0, 2 * np.pi, 201))     # one sign change inside, TV = 4
    s = input_switching(smooth, tol=1e-12)
    assert s["sign_changes"] == 1 and s["total_variation"] == pytest.approx(4.0, rel=1e-3)
    assert s["max_jump"] < 0.05


def test_bad_inputs_are_rejected():
    with pytest.raises(CbfkitError, match="shape"):
        input_switching(np.zeros((3, 2)))
    with pytest.raises(CbfkitError, match="tol"):
        input_switching(np.zeros(3), tol=-1.0)
    assert input_switching(np.array([0.5]))["max_jump"] == 0.0
