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


# below this the speed given is kept: a drift of 1e-4 moves a 40-tooth mesh by 0.04 of a
# tooth over a 10-revolution window
KEEP = 1e-4


def tacho_scale(found_hz: float | None, given_hz: float) -> float:
    """What a tacho synthesized at ``given_hz`` has its times multiplied by for the speed
    the mesh line found: for a steady speed k times the one given, its pulses fall at 1/k
    times the times; 1 where none was found or it is within KEEP of the one given."""
    if found_hz is None or abs(found_hz / given_hz - 1.0) <= KEEP:
        return 1.0
    return given_hz / found_hz


def placed_note(found_hz: float, given_hz: float) -> str:
    """What a user is told when the averages use the mesh line's speed."""
    return (f"the synchronous averages use the shaft speed the mesh line gives, "
            f"{60 * found_hz:.1f} rpm ({100 * (found_hz / given_hz - 1):+.2f} % from the "
            f"{60 * given_hz:.1f} rpm given): the tacho was made from the speed given")


def unplaced_note(given_hz: float, teeth: int) -> str:
    """What a user is told when no mesh line stands to place the speed."""
    return (f"the tacho was made from the speed given ({60 * given_hz:.1f} rpm) and no mesh "
            f"line ({teeth} x the shaft) stands within 2 % of it to check it: the synchronous "
            "averages smear if it is off")


class HeldUntilPlaced:
    """A live stream's synthesized tacho and its signal, held until ``seconds`` of signal
    place the speed by the mesh line, then released, the tacho's times scaled (tacho_scale),
    as the offline tools scale a recording's: diagnostics_node fed a measurement's replay."""

    def __init__(self, shaft_hz: float, teeth: int, seconds: float = 2.0) -> None:
        self.shaft_hz, self.teeth, self.seconds = shaft_hz, teeth, seconds
        self.scale: float | None = None          # None: still holding
        self.found_hz: float | None = None
        self._held: list[tuple[bool, Array, Array]] = []

    def add(self, tacho: bool, t: Array, v: Array) -> list[tuple[bool, Array, Array]]:
        """The blocks ready to analyse, in the order they came: none while holding."""
        if self.scale is not None:
            return [(tacho, t * self.scale if tacho else t, v)]
        self._held.append((tacho, t, v))
        signal = [(ts, vs) for k, ts, vs in self._held if not k and ts.size]
        if not signal or signal[-1][0][-1] - signal[0][0][0] < self.seconds:
            return []
        times = np.concatenate([ts for ts, _ in signal])
        values = np.concatenate([vs for _, vs in signal])
        step = float(np.median(np.diff(times))) if times.size > 1 else 0.0
        self.found_hz = mesh_speed(values, 1.0 / step, self.shaft_hz, self.teeth) if (
            step > 0.0) else None
        self.scale = tacho_scale(self.found_hz, self.shaft_hz)
        out = [(k, ts * self.scale if k else ts, vs) for k, ts, vs in self._held]
        self._held = []
        return out
