"""Gear condition indicators, as Lebold et al. (2000) define them, on arrays.

With x a shaft's synchronous average (N points, one revolution), y its regular,
d its difference and r its residual signal (gear_sim_ros/analysis/tsa.py), and
every deviation taken from the signal's own mean:

  rms, kurtosis, crest_factor, peak_to_peak   of x (raw_*: of the raw window)
  fm0  = (max x - min x) / sum_n P_n,  P_n the amplitude of the n-th mesh harmonic
  fm4  = N sum d^4 / (sum d^2)^2       m6a = N^2 sum d^6 / (sum d^2)^3
  m8a  = N^3 sum d^8 / (sum d^2)^4
  na4  = N sum r^4 / (mean over the baseline records of sum r^2)^2
  nb4  = as na4, on the envelope of x band-passed to the first mesh harmonic +- its
         ser_sidebands sidebands
  er   = rms(d) / rms(y)
  ser  = sum of the amplitudes of the ser_sidebands sidebands on each side of the
         first mesh harmonic / that harmonic's amplitude
  env_shaft1, env_shaft2: amplitude, at each shaft's rotation order, of the envelope
         spectrum of the resampled revolutions band-passed to the first mesh harmonic
         +- ser_sidebands sidebands (order tracked, so a ramp does not smear it)
  bpfo, bpfi, bsf, ftf: the squared envelope spectrum of the revolutions less their
         synchronous average (the gear part of this shaft removed), band-passed to the
         envelope band, at the shaft's bearing's defect orders, over the spectrum's median
         (order tracked too: a defect's line is at its order whatever the speed)

na4's and nb4's denominators are supplied by the caller: the mean variance of the
records of the baseline period (gear_sim_ros/analysis/condition.py).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import NDArray
from scipy import fft as sfft

from gear_sim_ros.analysis.envelope import ses_taper, squared_envelope, tapered
from gear_sim_ros.analysis.tsa import Decomposition, band_envelope

Array = NDArray[np.float64]

@dataclass(frozen=True)
class Stats:
    """Central moments and extremes of one signal, from one pass over it."""

    mean: float
    m2: float          # mean (x - mean)^2: the variance
    m4: float
    m6: float
    m8: float
    low: float
    high: float
    peak: float        # max |x - mean|

    @classmethod
    def of(cls, x: Array) -> Stats:
        return cls(*_stats(np.ascontiguousarray(x, dtype=np.float64)))

    def moment(self, order: int, variance: float | None = None) -> float:
        """mean((x - mean)^order) / variance^(order/2) (own variance unless given):
        N^(k/2-1) sum dev^k / (sum dev^2)^(k/2)."""
        var = self.m2 if variance is None else variance
        if not var > 0.0:
            return float("nan")
        with np.errstate(over="ignore", invalid="ignore"):   # a diverging run: inf, not a raise
            return float(np.float64({4: self.m4, 6: self.m6, 8: self.m8}[order])
                         / np.float64(var) ** (order / 2))

    @property
    def rms(self) -> float:
        return math.sqrt(self.m2)

    @property
    def crest_factor(self) -> float:
        return self.peak / self.rms if self.m2 > 0 else float("nan")

    @property
    def peak_to_peak(self) -> float:
        return self.high - self.low


@numba.njit(cache=True)
def _stats(x: Array) -> tuple[float, ...]:  # pragma: no cover - compiled
    n = x.size
    mean = 0.0
    low, high = math.inf, -math.inf
    for v in x:
        mean += v
        low, high = min(low, v), max(high, v)
    mean /= n
    s2 = s4 = s6 = s8 = peak = 0.0
    for v in x:
        d = v - mean
        d2 = d * d
        d4 = d2 * d2
        s2 += d2
        s4 += d4
        s6 += d4 * d2
        s8 += d4 * d4
        peak = max(peak, abs(d))
    return mean, s2 / n, s4 / n, s6 / n, s8 / n, low, high, peak


def normalised_moment(x: Array, order: int, variance: float | None = None) -> float:
    """mean((x - mean x)^order) / variance^(order/2), order 4, 6 or 8 (see Stats)."""
    return Stats.of(x).moment(order, variance)


def fm0(dec: Decomposition, mesh_order: int) -> float:
    harmonics = dec.amplitude[mesh_order::mesh_order]
    total = float(harmonics.sum())
    return float(np.ptp(dec.average) / total) if total > 0 else float("nan")


def sideband_ratio(dec: Decomposition, mesh_order: int, sidebands: int) -> float:
    centre = dec.order_amplitude(mesh_order)
    if centre <= 0:
        return float("nan")
    side = sum(dec.order_amplitude(mesh_order - j) + dec.order_amplitude(mesh_order + j)
               for j in range(1, sidebands + 1) if mesh_order - j >= 1)
    return float(side / centre)


def mesh_envelope(dec: Decomposition, mesh_order: int, sidebands: int) -> Array:
    """The envelope NB4 uses: x band-passed to mesh_order +- sidebands."""
    return band_envelope(dec.spectrum, dec.average.size, mesh_order, sidebands)


def envelope_order_levels(revolutions: Array, mesh_order: int, sidebands: int,
                          orders: tuple[float, float]) -> tuple[float, float]:
    """Envelope spectrum amplitude at two shaft orders, over M resampled revolutions.

    The M revolutions, end to end, are band-passed to the first mesh harmonic +-
    ``sidebands`` sidebands and enveloped; the envelope is Hann-windowed and
    transformed, so order o of the analysed shaft falls on bin M o (the nearest bin
    for a non-integer order). The band is shifted to zero before the inverse
    transform: the envelope is the same, on a coarser grid that still holds all of
    it (a band 2 s + 1 orders wide has no envelope content above 2 s orders).
    """
    m, n = revolutions.shape
    spec = sfft.rfft(revolutions.reshape(-1))
    lo = max(1, m * (mesh_order - sidebands))
    hi = min(spec.size - 1, m * (mesh_order + sidebands))
    size = 1 << int(np.ceil(np.log2(4 * (hi - lo + 1))))
    base = np.zeros(size, dtype=np.complex128)
    base[:hi - lo + 1] = spec[lo:hi + 1]
    env = np.abs(sfft.ifft(base)) * (2.0 * size / (m * n))
    win = np.hanning(size + 1)[:-1]       # periodic Hann: the record is one period
    amp = np.abs(sfft.rfft((env - env.mean()) * win)) * (2.0 / win.sum())
    out = []
    for o in orders:
        k = round(m * o)
        out.append(float(amp[k]) if 0 < k < amp.size else 0.0)
    return out[0], out[1]


def raw_indicators(x: Array) -> dict[str, float]:
    st = Stats.of(x)
    return {"raw_rms": st.rms, "raw_kurtosis": st.moment(4),
            "raw_crest_factor": st.crest_factor, "raw_peak_to_peak": st.peak_to_peak}


def average_indicators(dec: Decomposition, mesh_order: int, ser_sidebands: int,
                       residual: Stats, envelope: Stats, residual_var: float,
                       envelope_var: float) -> dict[str, float]:
    """Every indicator of one average but the envelope-spectrum and raw ones.

    ``residual`` and ``envelope`` are the Stats of dec.residual and of its
    mesh_envelope; the variances are NA4's and NB4's baseline denominators."""
    x, d = Stats.of(dec.average), Stats.of(dec.difference)
    reg = Stats.of(dec.regular).rms
    return {
        "rms": x.rms, "kurtosis": x.moment(4), "crest_factor": x.crest_factor,
        "peak_to_peak": x.peak_to_peak, "fm0": fm0(dec, mesh_order),
        "fm4": d.moment(4), "m6a": d.moment(6), "m8a": d.moment(8),
        "na4": residual.moment(4, residual_var),
        "nb4": envelope.moment(4, envelope_var),
        "er": d.rms / reg if reg > 0 else float("nan"),
        "ser": sideband_ratio(dec, mesh_order, ser_sidebands),
    }


def one_record(dec: Decomposition, mesh_order: int, ser_sidebands: int = 6) -> dict[str, float]:
    """average_indicators of an average that is its own baseline (NA4 is then the
    residual's kurtosis, NB4 the envelope's)."""
    res = Stats.of(dec.residual)
    env = Stats.of(mesh_envelope(dec, mesh_order, ser_sidebands))
    return average_indicators(dec, mesh_order, ser_sidebands, res, env, res.m2, env.m2)


def bearing_indicators(raw: Array, raw_t0: float, fs: float, times: Array, average: Array,
                       band_hz: tuple[float, float], bearings: Mapping[str, Mapping[str, float]]
                       ) -> tuple[dict[str, float], dict[str, str]]:
    """bpfo, bpfi, bsf, ftf of one window of a shaft, and the bearing each is of.

    ``raw``: the window's signal at ``fs`` from ``raw_t0``; ``times``: when the shaft
    reaches each of the window's M x N + 1 angles (N per revolution); ``average``: their
    synchronous average; ``bearings``: each of the shaft's bearings' bpfo, bpfi, bsf and
    ftf per revolution (model/bearings.Geometry). As envelope analysis is done in the field
    (Randall & Antoni 2011): the average taken out of the signal at its own rate, the
    resonance band (fixed in Hz, as a housing mode is) demodulated in time, and only the
    squared envelope, low-passed, order-tracked to the shaft's angle; so no content above
    the average's N/2 orders folds into the band, however slowly the shaft turns. Each
    line is over the squared envelope's mean; each indicator is the largest of its
    bearings' lines; bearings of one geometry share theirs ("1/1b")."""
    n = average.shape[0]
    m = (times.shape[0] - 1) // n
    names = {k: "/".join(bearings) for k in ("bpfo", "bpfi", "bsf", "ftf")}
    nan = {k: float("nan") for k in names}
    lo, hi = band_hz[0], min(band_hz[1], 0.5 * fs)
    if m < 2 or not bearings or raw.shape[0] < 64 or not times[-1] > times[0] or not lo < hi:
        return nan, names
    speed_hz = m / float(times[-1] - times[0])
    t = raw_t0 + np.arange(raw.shape[0]) / fs
    angles = np.arange(times.shape[0]) / n                 # revolutions at ``times``
    turns = np.interp(t, times, angles)
    # the average at each sample, from its Fourier series on an 8x finer grid
    fine = sfft.irfft(sfft.rfft(average), 8 * n) * 8.0
    x = raw - np.interp((turns % 1.0) * 8 * n, np.arange(8 * n + 1), np.append(fine, fine[0]))
    top = max(o for orders in bearings.values() for o in orders.values())
    points = 1 << max(4, math.ceil(math.log2(2.5 * (4.0 * top + 2.0))))   # per revolution
    # the window's ends tapered (envelope.taper_ends): one FFT sees the window as periodic,
    # and the step from its last sample to its first would ring the band at both ends;
    # the squared envelope is then about window^2 times the window's, and its mean is
    # taken out in that proportion (envelope.envelope_spectrum)
    x, window = tapered(x, ses_taper(fs, (lo, hi)))
    se = squared_envelope(x, fs, (lo, hi))
    spec = sfft.rfft(se)
    spec[np.fft.rfftfreq(se.shape[0], 1.0 / fs) > 0.4 * points * speed_hz] = 0.0
    smooth = sfft.irfft(spec, se.shape[0])
    at = np.interp(np.arange(m * points) / points, angles, times)
    env, w2 = np.interp(at, t, smooth), np.interp(at, t, window * window)
    mean = float(np.sum(env)) / max(float(np.sum(w2)), np.finfo(float).tiny)
    ses = np.abs(sfft.rfft(env - mean * w2)) * (2.0 / env.shape[0])
    f = np.arange(ses.shape[0]) / m                       # in orders of the shaft
    # Each line over the squared envelope's mean (the SES at 0): the degree of
    # cyclostationarity (Raad, Antoni & Sidahmed, MSSP 2008). Over the SES's median, a
    # fault's own slip-smeared harmonics raised the background faster than its line.
    if not mean > 0.0:
        return nan, names

    def line(order: float) -> float:   # the largest bin within a resolution bin of order
        near = np.abs(f - order) <= 1.0 / m
        return float(np.max(ses[near])) if np.any(near) else 0.0

    def lines(orders: Mapping[str, float]) -> dict[str, float]:
        bpfi = orders["bpfi"]
        return {"bpfo": line(orders["bpfo"]) / mean,
                "bpfi": (line(bpfi) + line(bpfi - 1.0) + line(bpfi + 1.0)) / mean,
                "bsf": max(line(orders["bsf"]), line(2.0 * orders["bsf"])) / mean,
                "ftf": line(orders["ftf"]) / mean}

    each = {b: lines(orders) for b, orders in bearings.items()}
    values = {k: max(v[k] for v in each.values()) for k in names}
    names = {k: "/".join(b for b, v in each.items() if v[k] == values[k]) for k in names}
    return values, names
