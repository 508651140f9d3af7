"""Regime of a response from its Poincaré section: period-n, quasi-periodic or chaotic.

Period-n: the section repeats after n points to within PERIOD_TOL of the
signal's peak-to-peak (both coordinates). Otherwise the 0-1 test for chaos
(Gottwald & Melbourne, SIAM J. Appl. Dyn. Syst. 8 (2009), correlation method,
median over random c) separates chaos (K near 1) from quasi-periodicity (K near 0).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

PERIOD_TOL = 0.05      # of the signal peak-to-peak: roughness jitter stays below it
MAX_PERIOD = 16
PERIOD_DROP = 0.25     # period-n: the return error at n is below this part of all shorter lags
K_CHAOTIC = 0.5        # 0-1 test: above is chaotic, below quasi-periodic
MIN_POINTS_01 = 64


@dataclass(frozen=True)
class Regime:
    """``kind`` is 'period-n', 'quasi-periodic', 'chaotic' or 'unknown' (too few points)."""

    kind: str
    period: int
    k_01: float

    @property
    def label(self) -> str:
        return f"period-{self.period}" if self.kind == "period-n" else self.kind


def period_of(p: NDArray[np.float64], v: NDArray[np.float64], p_scale: float,
              v_scale: float, tol: float = PERIOD_TOL, max_period: int = MAX_PERIOD) -> int:
    """Smallest n whose return error max |x[k+n] - x[k]| is below tol * scale; 0 if none.

    For n > 1 the error must also be a sharp drop, below a quarter of every shorter
    lag's: a quasi-periodic section comes back near itself gradually (at the
    continued-fraction lags of its rotation number), a period-n one at once.
    """
    errors: list[float] = []
    for n in range(1, max_period + 1):
        if p.size < 3 * n:
            break
        dp = np.abs(p[n:] - p[:-n]) / max(p_scale, 1e-300)
        dv = np.abs(v[n:] - v[:-n]) / max(v_scale, 1e-300)
        err = float(np.max(np.maximum(dp, dv)))
        if err < tol and (not errors or err < PERIOD_DROP * min(errors)):
            return n
        errors.append(err)
    return 0


def zero_one_test(phi: NDArray[np.float64], n_c: int = 50, seed: int = 1) -> float:
    """K of the 0-1 test for chaos on the sequence ``phi`` (median over n_c values of c)."""
    phi = np.asarray(phi, dtype=np.float64)
    phi = phi - phi.mean()
    n = phi.size
    if n < MIN_POINTS_01 or not np.any(phi):
        return 0.0
    rng = np.random.default_rng(seed)
    cs = rng.uniform(np.pi / 5, 4 * np.pi / 5, n_c)[:, None]
    j = np.arange(1, n + 1)[None, :]
    # Translation variables p_c + i q_c for every c at once (rows).
    z = np.cumsum(phi[None, :] * np.exp(1j * j * cs), axis=1)
    n_cut = max(2, n // 10)
    lags = np.arange(1, n_cut + 1)
    # Mean square displacement M(k) = mean_j |z[j+k] - z[j]|^2 over all lags at once:
    # |a|^2 + |b|^2 - 2 Re(a conj b), the cross term an FFT autocorrelation.
    sq = np.abs(z) ** 2
    csq = np.concatenate([np.zeros((n_c, 1)), np.cumsum(sq, axis=1)], axis=1)
    nfft = 1 << int(np.ceil(np.log2(2 * n)))
    f = np.fft.fft(z, nfft, axis=1)
    cross = np.fft.ifft(f * np.conj(f), axis=1)[:, lags].real
    count = n - lags
    head = csq[:, n][:, None] - csq[:, lags]          # sum of |z[j+k]|^2, j = 0..n-k-1
    tail = csq[:, count]                              # sum of |z[j]|^2
    m = (head + tail - 2.0 * cross) / count[None, :]
    mean_sq = float(np.mean(phi)) ** 2
    d = m - mean_sq * (1 - np.cos(lags[None, :] * cs)) / (1 - np.cos(cs))
    dc = d - d.mean(axis=1, keepdims=True)
    lc = lags - lags.mean()
    denom = np.sqrt((dc ** 2).sum(axis=1) * (lc ** 2).sum())
    ks = np.where(denom > 0, (dc @ lc) / np.where(denom > 0, denom, 1.0), 0.0)
    return float(np.median(ks))


def classify(p: NDArray[np.float64], v: NDArray[np.float64], p_scale: float,
             v_scale: float) -> Regime:
    """Regime of a section (p, v) of a signal with peak-to-peak p_scale and v_scale."""
    if p.size < 8:
        return Regime("unknown", 0, float("nan"))
    n = period_of(p, v, p_scale, v_scale)
    if n:
        return Regime("period-n", n, 0.0)
    k = zero_one_test(p)
    if p.size < MIN_POINTS_01:
        return Regime("unknown", 0, float("nan"))
    return Regime("chaotic" if k > K_CHAOTIC else "quasi-periodic", 0, k)
