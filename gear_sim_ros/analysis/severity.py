"""Vibration severity by ISO 20816-3: the velocity RMS of a casing accelerometer over the
standard's band, and the zone it falls in.

ISO 20816-3 (industrial machines above 15 kW, 120-30 000 rpm, measured on the bearing
housings) judges the broadband RMS of the vibration velocity over 10-1000 Hz, or 2-1000 Hz
for machines running below 600 rpm. Its zones: A (newly commissioned), B (unrestricted
long-term operation), C (restricted operation), D (damage likely). The default boundaries
are the standard's table for group 2 (15-300 kW) on a rigid foundation: 1.4, 2.8 and
4.5 mm/s (on a flexible one: 2.3, 4.5, 7.1 mm/s).

The velocity is the acceleration integrated in the frequency domain, V(f) = A(f) / (2 pi i
f), over the band's bins only (an integral of the whole record would be ruled by its
lowest frequencies and any offset). Pure, on arrays.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy import signal

from gear_sim_ros.errors import GearSimError
from gear_sim_ros.model.indicator_names import ISO_GROUP2_FLEXIBLE_MM_S, ISO_GROUP2_RIGID_MM_S

ZONES = ("A", "B", "C", "D")
GROUP2_RIGID_MM_S = ISO_GROUP2_RIGID_MM_S
GROUP2_FLEXIBLE_MM_S = ISO_GROUP2_FLEXIBLE_MM_S
LOW_SPEED_RPM = 600.0      # below it the band starts at 2 Hz


def iso_band_hz(speed_rpm: float) -> tuple[float, float]:
    """ISO 20816-3's band for a machine running at ``speed_rpm``."""
    return (2.0, 1000.0) if speed_rpm < LOW_SPEED_RPM else (10.0, 1000.0)


def band_rms(x: NDArray[np.float64], fs: float, band_hz: tuple[float, float], *,
             integrate: bool = False) -> float:
    """The RMS of ``x`` (sampled at ``fs``) over ``band_hz``, or with ``integrate`` that of
    the signal whose derivative it is (in x's unit times seconds): Parseval over the band's
    bins of the one-sided spectrum, each divided by 2 pi f when integrating, of the record
    weighted by a Hann window (its mean square normalised out, as an FFT analyser's overall
    level). One FFT sees the record as periodic: unweighted, the step from its last sample
    to its first, and a slow drift that does not fit the record a whole number of times,
    leak into the band as 1/f, which the integration's 1/f turns into 1/f^2 (a 4.4 Hz
    drift read the 10-1000 Hz velocity of 10 s 1.7 times too high, of 1 s 2.7 times; CWRU
    130's 2-1000 Hz velocity 0.47 mm/s for 0.19). A Tukey window's short tapers do not
    serve here: on a 1 s window they leak the drift themselves. NaN when the record is
    shorter than one period of the band's low edge (its spectrum would have no bin at or
    below it)."""
    x = np.asarray(x, dtype=np.float64)
    lo, hi = band_hz
    if not 0.0 < lo < hi:
        raise GearSimError(f"band {lo:g}-{hi:g} Hz: expected 0 < low < high")
    n = x.shape[0]
    if n < 2 or n / fs < 1.0 / lo:
        return float("nan")
    window = signal.windows.hann(n, sym=False)
    spec = np.fft.rfft((x - np.mean(x)) * window)
    f = np.fft.rfftfreq(n, 1.0 / fs)
    keep = (f >= lo) & (f <= min(hi, 0.5 * fs))
    v = spec[keep] / (2.0 * np.pi * f[keep]) if integrate else spec[keep]
    # one-sided: each bin but DC and Nyquist stands for two
    weight = np.where((f[keep] == 0.0) | (f[keep] == 0.5 * fs), 1.0, 2.0)
    ms = float(np.sum(weight * np.abs(v) ** 2)) / (n * float(np.sum(window * window)))
    return float(np.sqrt(ms))


def velocity_rms_mm_s(acceleration_m_s2: NDArray[np.float64], fs: float,
                      band_hz: tuple[float, float]) -> float:
    """The RMS (mm/s) of the velocity whose derivative is ``acceleration_m_s2`` (m/s^2,
    sampled at ``fs``), over ``band_hz``, by band_rms."""
    return 1000.0 * band_rms(acceleration_m_s2, fs, band_hz, integrate=True)


def iso_zone(velocity_mm_s: float, boundaries: tuple[float, float, float] = GROUP2_RIGID_MM_S
             ) -> str:
    """A, B, C or D for a velocity RMS (mm/s) and the zone boundaries A/B, B/C, C/D."""
    ab, bc, cd = boundaries
    if not 0.0 < ab < bc < cd:
        raise GearSimError(f"ISO zone boundaries {boundaries}: expected 0 < A/B < B/C < C/D")
    if not np.isfinite(velocity_mm_s):
        return ""
    if velocity_mm_s < ab:
        return "A"
    if velocity_mm_s < bc:
        return "B"
    return "C" if velocity_mm_s < cd else "D"
