"""Chapter 9, coding exercise: rise and settling times from samples."""
import numpy as np


def rise_and_settling(t, y, final=1.0, lo=0.1, hi=0.9, band=0.02):
    """``(rise_s, settling_s)`` of samples ``y(t)`` rising towards ``final``.

    Rise time: from the first sample at or above ``lo * final`` to the first
    at or above ``hi * final``. Settling time: the first sample after which
    ``|y - final|`` stays within ``band * |final|``; ``nan`` if the last
    sample is outside the band.
    """
    t, y = np.asarray(t, float), np.asarray(y, float)
    rise = t[np.argmax(y >= hi * final)] - t[np.argmax(y >= lo * final)]
    outside = np.nonzero(np.abs(y - final) > band * abs(final))[0]
    if outside.size == 0:
        return float(rise), float(t[0])
    if outside[-1] == len(t) - 1:
        return float(rise), float("nan")
    return float(rise), float(t[outside[-1] + 1])
