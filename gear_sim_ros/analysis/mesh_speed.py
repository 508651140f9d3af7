"""The shaft speed a gearbox's own mesh line gives: for a measurement without a tachometer.

A synchronous average needs the shaft's angle. A measurement imported without a tacho gets
one synthesized from the speed given, and a nameplate or nominal speed is off by 1-2 %
(slip): over a 10-revolution window that drifts a 20-tooth gear's mesh by 2-4 teeth, and
the average smears the mesh it should keep (a chipped pinion's FM4 read 28.8 at the true
speed and 12.2 at 1 % above it: docs/measurements.md). The mesh line is the strongest
discrete line of a gearbox's spectrum and turns at teeth x the shaft speed: located in the
+-2 % window of the speed given (standing at the 1 % false-alarm level of that window
under an exponential background), and refined on its highest harmonic below half the
sample rate (the error shrinks with the harmonic number), it places the speed within a
small fraction of a bin. Pure, on arrays.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from gear_sim_ros.analysis.bearing_diagnosis import anchor_level, peak_bin, running_background

Array = NDArray[np.float64]


def mesh_speed(x: Array, fs: float, shaft_hz: float, teeth: int, search: float = 0.02,
               harmonics: int = 3, background_hz: float = 10.0) -> float | None:
    """The speed (Hz) of the shaft carrying a gear of ``teeth`` teeth, from the record's
    mesh line within +-``search`` of ``teeth`` x ``shaft_hz``; None where no line stands."""
    n = int(x.shape[0])
    mesh = teeth * shaft_hz
    if n < 16 or not mesh * (1.0 + search) < 0.5 * fs:
        return None
    power = np.abs(np.fft.rfft((x - np.mean(x)) * np.hanning(n))) ** 2
    df = fs / n
    ratio = power / running_background(power, df, background_hz)
    top = ratio.shape[0] - 2
    lo = max(1, int(np.floor((1.0 - search) * mesh / df)))
    hi = min(top, int(np.ceil((1.0 + search) * mesh / df)))
    if hi - lo < 2:
        return None
    j = lo + int(np.argmax(ratio[lo:hi + 1]))
    if ratio[j] < anchor_level(hi - lo + 1):
        return None
    f1 = peak_bin(ratio, j) * df
    best = f1
    for h in range(2, harmonics + 1):
        c = h * f1 / df
        w = h + 2                       # the first line's placing, h times, and the peak's own
        lo_h, hi_h = int(np.floor(c - w)), int(np.ceil(c + w))
        if lo_h < 1 or hi_h > top:
            break
        k = lo_h + int(np.argmax(ratio[lo_h:hi_h + 1]))
        if ratio[k] < anchor_level(hi_h - lo_h + 1):
            break
        best = peak_bin(ratio, k) * df / h
    return float(best / teeth)
