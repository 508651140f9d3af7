"""The faults every plant sees first, from the velocity spectrum: unbalance, misalignment, a
bent shaft, mechanical looseness and broken rotor bars, named by the symptoms of ISO
13373-3's diagnostic tables (and every vibration route's chart): unbalance, a dominant 1x
with little 2x and, where a tacho reads it, a steady phase; a bent shaft, a dominant 1x with
a 2x of a quarter to a half of it (the field tells it from unbalance by the axial phase,
which one radial sensor does not have: this call is the weakest); misalignment, a 2x as
large as half the 1x or more; looseness, a row of harmonics up to 10x and half orders;
broken rotor bars, sidebands of the 1x at the pole-pass frequency P (f_sync - f_r) (Thomson
& Fenger 2001), P the fewest poles whose synchronous speed at the line frequency is above
the speed.

Each shaft-order line is read in the velocity spectrum (mm/s RMS) of the record, at the
multiples of the shaft speed refined from the spectrum's own 1x (the largest line within
+-2 % of the nominal, where it stands over its background at the 1 % level of that search;
else the nominal speed, said in the evidence). A line counts as present when it stands
over its local background at the 1 % false-alarm level of its window, as the bearing
diagnosis' anchors do. The calls but the broken bars are made only when the overall
velocity is out of ISO 20816-3's zone A: a machine in zone A has nothing to act on,
whatever shape its spectrum has. Broken bars are called at any level (their sidebands are
small by nature), when the record resolves them (f_p at least three bins) and both stand
at the 1 % level and at BAR_SIDEBAND of the 1x. Pure, on arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gear_sim_ros.analysis.bearing_diagnosis import anchor_level, running_background
from gear_sim_ros.model.shaft_forces import motor_poles

Array = NDArray[np.float64]
HARMONICS = tuple(range(1, 11))
HALF_ORDERS = (0.5, 1.5, 2.5, 3.5)
UNBALANCE_SHARE = 0.5        # the 1x line holds at least half the band's velocity energy
MISALIGNMENT_2X = 0.5        # 2x at least half the 1x
BENT_2X = 0.25               # a dominant 1x with a 2x of this .. MISALIGNMENT_2X of it
BAR_SIDEBAND = 0.02          # each pole-pass sideband at 2 % of the 1x or more
PHASE_WINDOW_REVS = 4        # revolutions per 1x phase reading
STEADY_PHASE_DEG = 20.0      # unbalance: the 1x phase's circular spread under this
LOOSENESS_HARMONIC = 0.1     # 3x .. 10x lines present at 10 % of the 1x or more ...
LOOSENESS_COUNT = 3          # ... at least this many, or
HALF_ORDER_SHARE = 0.05      # half orders present at 5 % of the 1x ...
HALF_ORDER_COUNT = 2         # ... at least this many


@dataclass(frozen=True)
class ShaftReading:
    """The shaft-order lines of a record and what they are called."""

    call: str            # unbalance, misalignment, bent_shaft, looseness, broken_rotor_bar, none
    speed_hz: float                      # the refined 1x, or the nominal (speed_refined)
    lines: dict[str, float]              # "1x", "2x", ... "0.5x": mm/s RMS (0 if absent)
    present: dict[str, bool]
    overall_mm_s: float
    evidence: list[str] = field(default_factory=list)
    speed_refined: bool = True           # False: no 1x over its background, the nominal

    def summary(self) -> dict[str, Any]:
        return {"call": self.call, "speed_hz": round(self.speed_hz, 4),
                "speed_refined": self.speed_refined,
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
               zone_ab_mm_s: float, search: float = 0.02, line_hz: float = 0.0,
               phase_spread_deg: float = float("nan")) -> ShaftReading:
    """The shaft-order lines and the call (module docstring); ``line_hz`` the driving
    motor's line frequency (0: no motor, no broken-bar reading); ``phase_spread_deg`` the
    1x phase's spread against a tacho (one_x_phase_spread; NaN: none to read it by)."""
    f, v = velocity_spectrum(acceleration_m_s2, fs)
    df = float(f[1])
    power = v * v
    bg = running_background(power, df, 5.0)
    lo = max(1, int(np.floor((1.0 - search) * nominal_hz / df)))
    hi = min(f.shape[0] - 2, int(np.ceil((1.0 + search) * nominal_hz / df)))
    one = lo + int(np.argmax(power[lo:hi + 1]))
    # the largest line of the +-2 % is the 1x only where it stands over its background
    # (a healthy machine's 1x is often below the noise): else the speed stays the nominal
    refined = bool(power[one] / bg[one] >= anchor_level(hi - lo + 1))
    speed = float(f[one]) + df * _peak_offset(power, one) if refined else nominal_hz
    lines: dict[str, float] = {}
    present: dict[str, bool] = {}
    for order in (*HARMONICS, *HALF_ORDERS):
        name = f"{order:g}x"
        c = round(order * speed / df)
        # the speed's uncertainty in bins, times the order: a bin refined, +-2 % nominal
        w = max(1, int(np.ceil(order * (1.0 if refined else search * nominal_hz / df))))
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
    evidence: list[str] = [] if refined else [
        f"no line within +-{search:.0%} of the nominal {nominal_hz:.4g} Hz stands over its "
        "background: the shaft orders are read at the nominal speed"]
    call = "none"
    if overall_mm_s >= zone_ab_mm_s and one_x > 0.0:
        share = one_x ** 2 / max(overall_mm_s ** 2, 1e-30)
        high = [k for k in (f"{h}x" for h in range(3, 11))
                if present[k] and lines[k] >= LOOSENESS_HARMONIC * one_x]
        halves = [k for k in (f"{h:g}x" for h in HALF_ORDERS)
                  if present[k] and lines[k] >= HALF_ORDER_SHARE * one_x]
        two = lines["2x"] if present["2x"] else 0.0
        ratio = two / one_x
        if len(high) >= LOOSENESS_COUNT or len(halves) >= HALF_ORDER_COUNT:
            call = "looseness"
            evidence.append(f"harmonics {', '.join(high) or 'none'} at >= "
                            f"{LOOSENESS_HARMONIC:.0%} of 1x; half orders "
                            f"{', '.join(halves) or 'none'} at >= {HALF_ORDER_SHARE:.0%}")
        elif two >= MISALIGNMENT_2X * one_x:
            call = "misalignment"
            evidence.append(f"2x {two:.3g} mm/s against 1x {one_x:.3g} mm/s "
                            f"({two / one_x:.2f}; >= {MISALIGNMENT_2X:g})")
        elif share >= UNBALANCE_SHARE and ratio >= BENT_2X:
            call = "bent_shaft"
            evidence.append(f"1x {one_x:.3g} mm/s holds {share:.0%} of the band's velocity "
                            f"energy, with 2x at {ratio:.2f} of it ({BENT_2X:g} .. "
                            f"{MISALIGNMENT_2X:g}); no axial phase to confirm")
        elif share >= UNBALANCE_SHARE and not phase_spread_deg >= STEADY_PHASE_DEG:
            call = "unbalance"
            phase = (f"; 1x phase steady against the tacho: spread {phase_spread_deg:.1f} deg "
                     f"(< {STEADY_PHASE_DEG:g})" if math.isfinite(phase_spread_deg)
                     else "; no tacho to check its phase")
            evidence.append(f"1x {one_x:.3g} mm/s holds {share:.0%} of the band's velocity "
                            f"energy ({overall_mm_s:.3g} mm/s; >= {UNBALANCE_SHARE:.0%}), "
                            f"2x {two / one_x:.2f} of it{phase}")
        elif share >= UNBALANCE_SHARE:
            evidence.append(f"1x dominant but its phase wanders ({phase_spread_deg:.0f} deg "
                            f">= {STEADY_PHASE_DEG:g}): not a rotor's unbalance")
    elif overall_mm_s < zone_ab_mm_s:
        evidence.append(f"{overall_mm_s:.3g} mm/s RMS: ISO 20816-3 zone A, no shaft fault "
                        "is called")
    if line_hz > 0.0 and refined:           # f_p needs the slip the refined 1x gives
        bars = _pole_pass(power, bg, df, speed, line_hz, lines["1x"], nominal_hz)
        lines.update(bars[0])
        present.update(bars[1])
        if bars[2] and call == "none":
            call = "broken_rotor_bar"
        evidence.extend(bars[3])
    return ShaftReading(call, speed, lines, present, overall_mm_s, evidence, refined)


def one_x_phase_spread(acceleration: Array, fs: float, pulse_s: Array, ppr: int,
                       revolutions: int = PHASE_WINDOW_REVS) -> tuple[float, int]:
    """(circular spread in degrees, windows) of the 1x's phase against the tacho: over
    each ``revolutions`` turns of the shaft, the acceleration's first order,
    sum a exp(-i theta), theta the shaft angle from the tacho's pulses (``ppr`` a turn,
    linearly between them). A steady phase (a few degrees) is unbalance's mark: a
    rotating force fixed on the rotor; NaN with fewer than three windows."""
    once = pulse_s[::ppr]
    t = np.arange(acceleration.shape[0]) / fs
    inside = (t >= once[0]) & (t < once[-1]) if once.size >= 2 else np.zeros(t.shape, bool)
    if once.size < 3 * revolutions + 1:
        return float("nan"), 0
    turns = np.interp(t[inside], once, np.arange(once.size, dtype=np.float64))
    x = acceleration[inside] - np.mean(acceleration[inside])
    z = x * np.exp(-2j * np.pi * turns)
    window = (turns // revolutions).astype(np.int64)
    sums = np.bincount(window, weights=z.real) + 1j * np.bincount(window, weights=z.imag)
    sums = sums[:int((once.size - 1) // revolutions)]      # whole windows only
    unit = sums / np.maximum(np.abs(sums), 1e-300)
    r = float(np.abs(np.mean(unit)))
    spread = math.degrees(math.sqrt(max(-2.0 * math.log(max(r, 1e-12)), 0.0)))
    return spread, int(sums.size)


def _peak_offset(power: Array, j: int) -> float:
    """Where a line's peak lies between bins, from the log-power parabola through bin j and
    its neighbours (Hann: a few hundredths of a bin)."""
    if not 0 < j < power.shape[0] - 1:
        return 0.0
    a, b, c = np.log(np.maximum(power[j - 1:j + 2], 1e-300))
    d = a - 2.0 * b + c
    return float(0.5 * (a - c) / d) if d < 0.0 else 0.0


def _pole_pass(power: Array, bg: Array, df: float, speed_hz: float, line_hz: float,
               one_x: float, nominal_hz: float
               ) -> tuple[dict[str, float], dict[str, bool], bool, list[str]]:
    """The 1x's pole-pass sidebands: their levels, presence, the call and its evidence.
    The poles from the nominal speed: a 1x read a little high (the largest line of a
    healthy record's +-2 % is noise as often as not) would pass a 4-pole motor's
    synchronous speed at no load, 1797 rpm read 1823, and give 2 poles."""
    poles = motor_poles(line_hz, 60.0 * nominal_hz)
    fp = poles * (2.0 * line_hz / poles - speed_hz)
    if fp <= 0.0:
        return {}, {}, False, [f"the 1x read, {speed_hz:.4g} Hz, is at or above the "
                               f"synchronous speed of {poles} poles at {line_hz:g} Hz "
                               f"({2.0 * line_hz / poles:.4g} Hz): no slip, no broken-bar "
                               "reading"]
    if fp < 3.0 * df:
        return {}, {}, False, [f"pole-pass frequency {fp:.3g} Hz: the record ({df:.3g} Hz "
                               "bins) does not resolve broken-bar sidebands"]
    # f_p's uncertainty: P times the 1x's (a tenth of a bin), and a bin
    w = 1 + int(np.ceil(poles * 0.1))
    if round((speed_hz - fp) / df) - w < 1 or round((speed_hz + fp) / df) + w + 2 > power.shape[0]:
        # a speed at or above the synchronous speed of the poles it suggests (a motor at no
        # load, its speed read a little high): f_p would be the 1x itself or more
        return {}, {}, False, [f"pole-pass frequency {fp:.3g} Hz ({poles} poles, line "
                               f"{line_hz:g} Hz, 1x {speed_hz:.4g} Hz): its sidebands fall "
                               "outside the spectrum; no broken-bar reading"]
    levels, here = {}, {}
    for sign, name in ((-1, "1x-fp"), (1, "1x+fp")):
        c = round((speed_hz + sign * fp) / df)
        seg = slice(max(1, c - w), min(power.shape[0] - 1, c + w + 1))
        j = seg.start + int(np.argmax(power[seg]))
        levels[name] = float(np.sqrt(np.sum(power[j - 1:j + 2]) / 1.5))
        here[name] = bool(power[j] / bg[j] >= anchor_level(2 * w + 1)
                          and levels[name] >= BAR_SIDEBAND * one_x)
    called = all(here.values())
    evidence = [f"pole-pass sidebands at 1x -+ {fp:.3g} Hz ({poles} poles, line "
                f"{line_hz:g} Hz): {levels['1x-fp']:.3g} and {levels['1x+fp']:.3g} mm/s "
                f"against 1x {one_x:.3g}" + (" (present)" if called else " (not both present)")]
    return levels, here, called, evidence
