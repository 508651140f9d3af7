"""The faults every plant sees first, from the velocity spectrum: unbalance, misalignment and
mechanical looseness, named by the symptoms of ISO 13373-3's diagnostic tables (and every
vibration route's chart): unbalance, a dominant 1x; misalignment, a 2x as large as half the
1x or more; looseness, a row of harmonics up to 10x and half orders.

Each shaft-order line is read in the velocity spectrum (mm/s RMS) of the record, at the
multiples of the shaft speed refined from the spectrum's own 1x (the largest line within
+-2 % of the nominal). A line counts as present when it stands over its local background at
the 1 % false-alarm level of its window, as the bearing diagnosis' anchors do. The calls are
made only when the overall velocity is out of ISO 20816-3's zone A: a machine in zone A has
nothing to act on, whatever shape its spectrum has. Pure, on arrays.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gear_sim_ros.analysis.bearing_diagnosis import anchor_level, running_background

Array = NDArray[np.float64]
HARMONICS = tuple(range(1, 11))
HALF_ORDERS = (0.5, 1.5, 2.5, 3.5)
UNBALANCE_SHARE = 0.5        # the 1x line holds at least half the band's velocity energy
MISALIGNMENT_2X = 0.5        # 2x at least half the 1x
LOOSENESS_HARMONIC = 0.1     # 3x .. 10x lines present at 10 % of the 1x or more ...
LOOSENESS_COUNT = 3          # ... at least this many, or
HALF_ORDER_SHARE = 0.05      # half orders present at 5 % of the 1x ...
HALF_ORDER_COUNT = 2         # ... at least this many


@dataclass(frozen=True)
class ShaftReading:
    """The shaft-order lines of a record and what they are called."""

    call: str                            # unbalance, misalignment, looseness or none
    speed_hz: float                      # the refined 1x
    lines: dict[str, float]              # "1x", "2x", ... "0.5x": mm/s RMS (0 if absent)
    present: dict[str, bool]
    overall_mm_s: float
    evidence: list[str] = field(default_factory=list)

    def summary(self) -> dict[str, Any]:
        return {"call": self.call, "speed_hz": round(self.speed_hz, 4),
                "lines_mm_s": {k: round(v, 4) for k, v in self.lines.items()},
                "present": self.present, "evidence": self.evidence}


def velocity_spectrum(acceleration_m_s2: Array, fs: float) -> tuple[Array, Array]:
    """(Hz, mm/s RMS per bin) of the velocity of an acceleration, Hann-windowed (amplitude
    corrected), DC left out."""
    x = np.asarray(acceleration_m_s2, dtype=np.float64)
    n = x.shape[0]
    w = np.hanning(n)
    spec = np.fft.rfft((x - np.mean(x)) * w) * (2.0 / np.sum(w))
    f = np.fft.rfftfreq(n, 1.0 / fs)
    v = np.zeros_like(f)
    v[1:] = 1000.0 * np.abs(spec[1:]) / (2.0 * np.pi * f[1:]) / np.sqrt(2.0)
    return np.asarray(f, dtype=np.float64), np.asarray(v, dtype=np.float64)


def read_shaft(acceleration_m_s2: Array, fs: float, nominal_hz: float, overall_mm_s: float,
               zone_ab_mm_s: float, search: float = 0.02) -> ShaftReading:
    """The shaft-order lines and the call (module docstring)."""
    f, v = velocity_spectrum(acceleration_m_s2, fs)
    df = float(f[1])
    power = v * v
    bg = running_background(power, df, 5.0)
    lo = max(1, int(np.floor((1.0 - search) * nominal_hz / df)))
    hi = min(f.shape[0] - 2, int(np.ceil((1.0 + search) * nominal_hz / df)))
    one = lo + int(np.argmax(power[lo:hi + 1]))
    speed = float(f[one])
    lines: dict[str, float] = {}
    present: dict[str, bool] = {}
    for order in (*HARMONICS, *HALF_ORDERS):
        name = f"{order:g}x"
        c = round(order * speed / df)
        w = max(1, int(np.ceil(order)))          # the 1x bin's uncertainty, times the order
        if c + w >= f.shape[0] - 1:
            lines[name], present[name] = 0.0, False
            continue
        seg = slice(max(1, c - w), c + w + 1)
        j = seg.start + int(np.argmax(power[seg]))
        # a line's energy spreads over the Hann window's main lobe: sum its three bins
        amp = float(np.sqrt(np.sum(power[j - 1:j + 2]) / 1.5))
        lines[name] = amp
        present[name] = bool(power[j] / bg[j] >= anchor_level(2 * w + 1))
    one_x = lines["1x"] if present["1x"] else 0.0
    evidence: list[str] = []
    call = "none"
    if overall_mm_s >= zone_ab_mm_s and one_x > 0.0:
        share = one_x ** 2 / max(overall_mm_s ** 2, 1e-30)
        high = [k for k in (f"{h}x" for h in range(3, 11))
                if present[k] and lines[k] >= LOOSENESS_HARMONIC * one_x]
        halves = [k for k in (f"{h:g}x" for h in HALF_ORDERS)
                  if present[k] and lines[k] >= HALF_ORDER_SHARE * one_x]
        two = lines["2x"] if present["2x"] else 0.0
        if len(high) >= LOOSENESS_COUNT or len(halves) >= HALF_ORDER_COUNT:
            call = "looseness"
            evidence.append(f"harmonics {', '.join(high) or 'none'} at >= "
                            f"{LOOSENESS_HARMONIC:.0%} of 1x; half orders "
                            f"{', '.join(halves) or 'none'} at >= {HALF_ORDER_SHARE:.0%}")
        elif two >= MISALIGNMENT_2X * one_x:
            call = "misalignment"
            evidence.append(f"2x {two:.3g} mm/s against 1x {one_x:.3g} mm/s "
                            f"({two / one_x:.2f}; >= {MISALIGNMENT_2X:g})")
        elif share >= UNBALANCE_SHARE:
            call = "unbalance"
            evidence.append(f"1x {one_x:.3g} mm/s holds {share:.0%} of the band's velocity "
                            f"energy ({overall_mm_s:.3g} mm/s; >= {UNBALANCE_SHARE:.0%}), "
                            f"2x {two / one_x:.2f} of it")
    elif overall_mm_s < zone_ab_mm_s:
        evidence.append(f"{overall_mm_s:.3g} mm/s RMS: ISO 20816-3 zone A, no shaft fault "
                        "is called")
    return ShaftReading(call, speed, lines, present, overall_mm_s, evidence)
