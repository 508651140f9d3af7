"""The figures a vibration engineer first reads off a bearing record, the same for a
measured and a simulated one (bench/bench_realism.py sets them side by side).

    figures(x_g, fs, defect_hz)   # rms_g, kurtosis, crest, band above 1 kHz, SES line ratio

- ``rms_g``, ``kurtosis`` (Pearson's, 3 for a Gaussian) and ``crest`` (peak over RMS) of
  the record, mean removed.
- ``band_hz``: where the energy above 1 kHz lies (the resonance the impacts ring): the
  frequencies below which 25 %, 50 % (``band_centre_hz``) and 75 % of the Welch power
  spectrum above 1 kHz sit.
- ``ses_ratio``: the squared-envelope spectrum's line at the defect frequency over its
  background: the SES power (band 500 Hz .. 0.45 fs, segments of SES_SEGMENT_S
  overlapping by half averaged, about 3 Hz resolution) at its largest within 2 % of
  ``defect_hz``, over the median within 20 % of it, the line's own bins left out. NaN
  without a defect frequency.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import signal, stats

from gear_sim_ros.analysis.envelope import squared_envelope_spectrum
from gear_sim_ros.errors import GearSimError

BAND_FROM_HZ = 1000.0
SES_SEGMENT_S = 0.34     # 4096 samples at 12 kHz
SES_LOW_HZ = 500.0


@dataclass(frozen=True)
class Figures:
    rms_g: float
    kurtosis: float
    crest: float
    band_hz: tuple[float, float]
    band_centre_hz: float
    ses_ratio: float

    def row(self) -> dict[str, float | list[float]]:
        out = asdict(self)
        out["band_hz"] = list(self.band_hz)
        return out


def figures(x_g: NDArray[np.float64], fs: float, defect_hz: float | None = None) -> Figures:
    """The figures of a record ``x_g`` (in g) sampled at ``fs``."""
    x = np.asarray(x_g, dtype=np.float64)
    if x.ndim != 1 or x.shape[0] < 4096:
        raise GearSimError(f"a record of {x.shape[0] if x.ndim == 1 else x.shape} samples: "
                           "the figures need a 1-D record of at least 4096 samples")
    if not np.all(np.isfinite(x)):
        raise GearSimError("the record has NaN or infinite samples")
    if fs <= 2.0 * BAND_FROM_HZ:
        raise GearSimError(f"fs = {fs:g} Hz: the band above {BAND_FROM_HZ:g} Hz needs more "
                           f"than {2 * BAND_FROM_HZ:g} Hz")
    x = x - np.mean(x)
    rms = float(np.sqrt(np.mean(x * x)))
    kurt = float(stats.kurtosis(x, fisher=False))
    crest = float(np.max(np.abs(x)) / rms) if rms > 0 else math.nan
    f, p = signal.welch(x, fs=fs, nperseg=2048)
    above = f > BAND_FROM_HZ
    cum = np.cumsum(p[above])
    cum /= cum[-1]
    fa = f[above]
    q25, q50, q75 = (float(fa[min(int(np.searchsorted(cum, q)), fa.shape[0] - 1)])
                     for q in (0.25, 0.5, 0.75))
    return Figures(rms, kurt, crest, (q25, q75), q50,
                   ses_ratio(x, fs, defect_hz) if defect_hz else math.nan)


def ses_ratio(x: NDArray[np.float64], fs: float, defect_hz: float) -> float:
    """The SES line at ``defect_hz`` over its background (module docstring)."""
    seg = round(SES_SEGMENT_S * fs)
    if x.shape[0] < seg or not 0.0 < defect_hz < 0.2 * fs:
        return math.nan
    power = np.zeros(seg // 2 + 1)
    freqs = np.zeros(0)
    # segments overlapping by half: each one's ends are tapered (squared_envelope_spectrum),
    # and an impact there, faded, is read whole by its neighbour
    for start in range(0, x.shape[0] - seg + 1, seg // 2):
        freqs, amp = squared_envelope_spectrum(x[start:start + seg], fs,
                                               (SES_LOW_HZ, 0.45 * fs))
        power += amp * amp
    line = np.abs(freqs - defect_hz) <= 0.02 * defect_hz
    around = (np.abs(freqs - defect_hz) <= 0.2 * defect_hz) & ~line
    if not line.any() or not around.any():
        return math.nan
    return float(np.max(power[line]) / np.median(power[around]))
