"""Envelope analysis of a resonance band: the squared envelope spectrum (SES).

Randall & Antoni, "Rolling element bearing diagnostics - a tutorial" (MSSP 2011): a
localized bearing fault's impacts excite a structural resonance; band-passing around it
and demodulating gives the impacts' rate and its harmonics, which slip smears in the raw
spectrum and not in the envelope's. Here in one FFT pair: the band's one-sided spectrum,
doubled, is the analytic signal of the band-passed signal, whose squared magnitude is the
squared envelope. The band: given, or where the spectral kurtosis is largest (the STFT
kurtogram, or the fast kurtogram's 1/3-binary bands).
The deterministic gear part is removed first: live, by the synchronous average
(indicators.bearing_indicators); on a whole record, by cepstral pre-whitening
(``prewhiten``). Pure, on arrays.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import signal

from gear_sim_ros.errors import GearSimError

# each taper of a whole record's ends lasts this many response times of the narrowest band
TAPER_RESPONSES = 10
# the fast kurtogram's deepest level by default: bands down to fs / 128
MAX_LEVEL = 6


def taper_ends(x: NDArray[np.float64], samples: int) -> NDArray[np.float64]:
    """x less its mean, its first and last ``samples`` samples faded in and out (a Tukey
    window's cosine tapers, no more than a tenth of x in all). One FFT of a whole record
    treats it as one period of a periodic signal: the step from its last sample back to
    its first is then an impulse, broadband and once a record, the most impulsive thing in
    any band where the machine's signal is weak (the fast kurtogram picked the band at
    Nyquist of the real CWRU records by it, its kurtosis in the thousands), and in every
    SES a flat floor whose height is set by where the record happens to end."""
    return tapered(x, samples)[0]


def tapered(x: NDArray[np.float64], samples: int
            ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(taper_ends(x, samples), the window it applied): what envelope_spectrum needs to
    take the squared envelope's mean out in proportion."""
    x = np.asarray(x, dtype=np.float64)
    window = taper_window(x.shape[0], samples)
    return np.asarray((x - np.mean(x)) * window, dtype=np.float64), window


def taper_window(n: int, samples: int) -> NDArray[np.float64]:
    """The window taper_ends multiplies an ``n``-sample record by."""
    alpha = min(0.1, 2.0 * max(samples, 0) / max(n, 1))
    return np.asarray(signal.windows.tukey(n, alpha), dtype=np.float64)


def envelope_spectrum(se: NDArray[np.float64], window: NDArray[np.float64]
                      ) -> NDArray[np.complex128]:
    """The rfft of the squared envelope ``se`` of a record tapered by ``window``, its mean
    taken out in proportion to window^2: the squared envelope of a tapered record is about
    window^2 times the record's, and less a flat mean its faded ends would be a dip of the
    mean's depth, whose spectrum reaches fs / (2 x taper): in SES segments of 4096 samples
    it read white noise 7 % over the theory at 20-200 Hz (test_envelope.py), and in the
    10 s CWRU normal baseline 97 the cage's FTF series stood on it, tied with its top
    decoy (docs/validation.md)."""
    w2 = window * window
    mean = float(np.sum(se)) / max(float(np.sum(w2)), np.finfo(float).tiny)
    return np.asarray(np.fft.rfft(se - mean * w2), dtype=np.complex128)


def band_taper(max_level: int) -> int:
    """The samples of each taper for the fast kurtogram's bands down to ``max_level``, the
    narrowest fs / 2^(max_level + 1) wide: TAPER_RESPONSES of that band's response time
    (1 / its width), so the fade is slow to every band."""
    return int(np.ceil(TAPER_RESPONSES * 2.0 ** (max_level + 1)))


def ses_taper(fs: float, band_hz: tuple[float, float]) -> int:
    """The samples of each taper of a record whose SES reads ``band_hz``: TAPER_RESPONSES
    response times of that band (1 / its width), as band_taper for the kurtogram's."""
    return int(np.ceil(TAPER_RESPONSES * fs / max(band_hz[1] - band_hz[0], 1e-9 * fs)))


def squared_envelope(x: NDArray[np.float64], fs: float, band_hz: tuple[float, float]
                     ) -> NDArray[np.float64]:
    """|analytic signal of x band-passed to ``band_hz``|^2, sample by sample."""
    lo, hi = band_hz
    if not 0.0 <= lo < hi <= 0.5 * fs:
        raise GearSimError(f"band {lo:g}-{hi:g} Hz: expected 0 <= low < high <= fs/2 "
                           f"({0.5 * fs:g} Hz)")
    n = x.shape[0]
    spec = np.fft.fft(np.asarray(x, dtype=np.float64) - np.mean(x))
    f = np.fft.fftfreq(n, 1.0 / fs)
    keep = (f >= lo) & (f <= hi)          # positive frequencies of the band only
    analytic = np.fft.ifft(np.where(keep, 2.0 * spec, 0.0))
    return np.asarray(analytic.real ** 2 + analytic.imag ** 2)


def squared_envelope_spectrum(x: NDArray[np.float64], fs: float, band_hz: tuple[float, float],
                              window: NDArray[np.float64] | None = None
                              ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(frequencies in Hz, SES amplitudes): the spectrum of the squared envelope with its
    mean removed, scaled so that a squared envelope A cos(2 pi f t) gives A at f. The
    record's ends are tapered first (taper_ends, ses_taper): else the step from its last
    sample to its first floors the SES by where the record ends. ``window``: x was tapered
    upstream by it (before pre-whitening, say), and is not tapered again."""
    n = x.shape[0]
    if window is None:
        x, window = tapered(x, ses_taper(fs, band_hz))
    se = squared_envelope(x, fs, band_hz)
    amp = np.abs(envelope_spectrum(se, window)) * (2.0 / n)
    freqs = np.asarray(np.fft.rfftfreq(n, 1.0 / fs), dtype=np.float64)
    return freqs, np.asarray(amp, dtype=np.float64)


def prewhiten(x: NDArray[np.float64]) -> NDArray[np.float64]:
    """Cepstral pre-whitening (Randall & Sawalhi, MSSP 2011): the spectrum divided by its
    magnitude, X / |X|, back to time. It removes the real cepstrum but for quefrency zero,
    and with it every discrete tone (the gear meshes and their sidebands) and the structural
    response, leaving impulses flat-spectrum and equally weighted. The result has unit
    spectral magnitude, so only its shape and its SES, not its level, mean something."""
    spec = np.fft.rfft(np.asarray(x, dtype=np.float64) - np.mean(x))
    mag = np.abs(spec)
    white = np.where(mag > 0.0, spec / np.where(mag > 0.0, mag, 1.0), 0.0)
    return np.asarray(np.fft.irfft(white, x.shape[0]), dtype=np.float64)


def peak_near(freqs: NDArray[np.float64], amp: NDArray[np.float64], f_hz: float,
              tolerance: float = 0.02) -> tuple[float, float]:
    """(frequency, amplitude) of the largest line within ``tolerance`` (relative) of f_hz:
    slip moves a defect's line by about its jitter."""
    near = np.abs(freqs - f_hz) <= tolerance * f_hz
    if not np.any(near):
        raise GearSimError(f"no spectral line within {100 * tolerance:g} % of {f_hz:g} Hz")
    i = np.flatnonzero(near)[int(np.argmax(amp[near]))]
    return float(freqs[i]), float(amp[i])


@dataclass(frozen=True)
class Kurtogram:
    """Spectral kurtosis over (window length, frequency), and the band it picks."""

    windows: tuple[int, ...]                 # STFT window lengths, samples
    frequencies: list[NDArray[np.float64]]   # per window length, Hz
    kurtosis: list[NDArray[np.float64]]      # per window length, SK(f)
    band_hz: tuple[float, float]             # the most impulsive band
    peak: float                              # its SK


def spectral_kurtosis(x: NDArray[np.float64], fs: float, window: int
                      ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """SK(f) = <|X|^4> / <|X|^2>^2 - 2 over the frames of a Hann STFT of ``window`` samples
    (3/4 overlap): 0 for stationary Gaussian noise, -1 for a steady tone, large where
    impacts ring (Antoni & Randall, MSSP 2006)."""
    f, _, z = signal.stft(np.asarray(x, dtype=np.float64), fs=fs, window="hann",
                          nperseg=window, noverlap=3 * window // 4, boundary=None,
                          padded=False)
    p = np.abs(z) ** 2
    m2 = np.mean(p, axis=1)
    sk = np.mean(p * p, axis=1) / np.where(m2 > 0.0, m2 * m2, np.inf) - 2.0
    return np.asarray(f, dtype=np.float64), np.asarray(sk, dtype=np.float64)


def kurtogram(x: NDArray[np.float64], fs: float, levels: int = 6,
              shortest: int = 16) -> Kurtogram:
    """The STFT kurtogram (Antoni & Randall 2006): spectral kurtosis for window lengths
    shortest x 2^0 .. 2^(levels-1); the band is the bin of largest SK, as wide as that
    window's resolution (fs / window). Antoni's fast kurtogram (2007) computes the same
    map on a 1/3-binary filter tree, faster; this form is the one it approximates."""
    if levels < 1 or shortest < 4:
        raise GearSimError(f"kurtogram: levels {levels} and shortest window {shortest}: "
                           "expected at least 1 level and a window of 4 samples or more")
    windows = tuple(shortest * 2 ** k for k in range(levels))
    if windows[-1] * 4 > x.shape[0]:
        raise GearSimError(f"kurtogram: {x.shape[0]} samples are too few for a window of "
                           f"{windows[-1]} (at least 4 windows' worth)")
    freqs, sks = [], []
    best = (-np.inf, 0.0, 0.0)
    for w in windows:
        f, sk = spectral_kurtosis(x, fs, w)
        sk[0] = sk[-1] = -np.inf   # DC and Nyquist: real bins, SK 1 for noise, no ringing
        freqs.append(f)
        sks.append(sk)
        i = int(np.argmax(sk))
        if sk[i] > best[0]:
            half = 0.5 * fs / w
            best = (float(sk[i]), max(0.0, float(f[i]) - half), min(0.5 * fs, float(f[i]) + half))
    return Kurtogram(windows, freqs, sks, (best[1], best[2]), best[0])


@dataclass(frozen=True)
class FastKurtogram:
    """Kurtosis of each band of Antoni's 1/3-binary tree, and the band it picks."""

    levels: tuple[float, ...]                # 0, 1, 1.6, 2, 2.6, ...: bands of fs / 2^(l+1)
    kurtosis: list[NDArray[np.float64]]      # per level, one value per band, low to high
    band_hz: tuple[float, float]             # the most impulsive band
    level: float                             # its level
    peak: float                              # its kurtosis


def fast_kurtogram(x: NDArray[np.float64], fs: float, max_level: int = MAX_LEVEL
                   ) -> FastKurtogram:
    """The band layout of Antoni's fast kurtogram (MSSP 21, 2007): level k splits [0, fs/2]
    into 2^k equal bands, level k + 0.6 into 3 x 2^(k-1); each band's kurtosis is that of
    its complex envelope, K = <|c|^4> / <|c|^2>^2 - 2 (0 for Gaussian noise, -1 for a
    tone). The band signals come from one FFT of x (ideal band-pass filters, each band
    decimated to its own width) instead of Antoni's quasi-analytic FIR tree: the same map
    up to the filters' shape, in O(N log N) a level. One FFT sees the record as periodic, so
    its ends are tapered first (taper_ends)."""
    n = x.shape[0]
    if max_level < 1 or n < 2 ** (max_level + 4):
        raise GearSimError(f"fast kurtogram: {n} samples are too few for level {max_level} "
                           f"(at least {2 ** (max_level + 4)})")
    # the ends tapered (taper_ends) over the narrowest band's response: else the record's
    # wrap-around step is the most impulsive thing in its weakest band
    spec = np.fft.rfft(taper_ends(x, band_taper(max_level)))
    half = spec.shape[0] - 1                      # bins 0 .. half span [0, fs/2]
    levels: list[float] = []
    kurt: list[NDArray[np.float64]] = []
    best = (-np.inf, 0.0, 0.0, 0.0)
    for k in range(max_level + 1):
        for level, bands in ((float(k), 2 ** k), (k + 0.6, 3 * 2 ** (k - 1))):
            if level != float(k) and k == 0:
                continue
            if level > max_level:
                continue
            edges = np.rint(np.linspace(0, half, bands + 1)).astype(int)
            values = np.empty(bands)
            for i in range(bands):
                lo, hi = max(edges[i], 1), edges[i + 1]
                c = np.fft.ifft(spec[lo:hi + 1]) if hi > lo else np.zeros(1, complex)
                p = np.abs(c) ** 2
                m2 = float(np.mean(p))
                values[i] = float(np.mean(p * p)) / (m2 * m2) - 2.0 if m2 > 0 else -np.inf
                if values[i] > best[0]:
                    best = (values[i], edges[i] * 0.5 * fs / half,
                            edges[i + 1] * 0.5 * fs / half, level)
            levels.append(level)
            kurt.append(values)
    return FastKurtogram(tuple(levels), kurt, (best[1], best[2]), best[3], best[0])
