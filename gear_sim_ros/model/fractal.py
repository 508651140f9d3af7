"""The Weierstrass-Mandelbrot roughness and the time-varying backlash of Eq. 5-9.

z(t) = sum_k lambda^((D-2)k) sin(lambda^k t), k = k0 .. k0+N-1, with the argument t
taken as the nominal time tau. RaD(D) is the arithmetic mean deviation of the
unscaled series, computed once per (D, lambda, N, k0) by :func:`ra_of_unscaled`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

# RaD procedure (MODEL.md section 4): the series with the simulation's own
# truncation, sampled at 8 points per period of its highest term over
# 2000 periods of its lowest (sin(t), period 2 pi), mean removed, then mean |z|.
# Over that window the estimate has converged to 4 digits (docs/reproduction.md).
RAD_PERIODS = 2000
RAD_POINTS_PER_FASTEST_PERIOD = 8


def wm_frequencies(lambda_wm: float, terms: int, first_k: int = 0) -> NDArray[np.float64]:
    """Angular frequencies lambda^k of the series, k = first_k .. first_k+terms-1."""
    return np.asarray(lambda_wm ** np.arange(first_k, first_k + terms), dtype=np.float64)


def wm_amplitudes(d: float, lambda_wm: float, terms: int, first_k: int = 0) -> NDArray[np.float64]:
    """Amplitudes lambda^((D-2)k) of the unscaled series."""
    k = np.arange(first_k, first_k + terms)
    return np.asarray(lambda_wm ** ((d - 2.0) * k), dtype=np.float64)


def wm_series(t: NDArray[np.float64], amplitudes: NDArray[np.float64],
              frequencies: NDArray[np.float64]) -> NDArray[np.float64]:
    """sum_k a_k sin(w_k t) at every t, summed in blocks to bound memory."""
    t = np.asarray(t, dtype=np.float64)
    out = np.zeros_like(t)
    flat = out.reshape(-1)
    tf = t.reshape(-1)
    step = 1 << 16
    for start in range(0, tf.size, step):
        chunk = tf[start:start + step]
        flat[start:start + step] = np.sin(np.outer(chunk, frequencies)) @ amplitudes
    return out


@lru_cache(maxsize=256)
def ra_of_unscaled(d: float, lambda_wm: float, terms: int, first_k: int = 0) -> float:
    """RaD(D): arithmetic mean deviation of the unscaled W-M series (cached)."""
    freqs = wm_frequencies(lambda_wm, terms, first_k)
    span = RAD_PERIODS * 2.0 * np.pi / freqs[0]
    dt = 2.0 * np.pi / freqs[-1] / RAD_POINTS_PER_FASTEST_PERIOD
    n = min(int(span / dt) + 1, 4_000_000)
    t = np.linspace(0.0, span, n)
    z = wm_series(t, wm_amplitudes(d, lambda_wm, terms, first_k), freqs)
    return float(np.mean(np.abs(z - z.mean())))


@dataclass(frozen=True)
class Roughness:
    """The combined roughness term of Eq. 9: b'_h(tau) = b0 - sum_k c_k sin(w_k tau).

    Both tooth series share the argument tau, so their terms add coefficient by
    coefficient: c_k = xi1 a1_k + xi2 a2_k, with xi = (Ra/bc_um)/RaD(D) (Eq. 7), or
    xi = Ra/bc_um in the reading that leaves RaD out.
    """

    frequencies: NDArray[np.float64]
    coefficients: NDArray[np.float64]
    xi1: float
    xi2: float

    @classmethod
    def from_params(cls, ra1: float, d1: float, ra2: float, d2: float,
                    lambda_wm: float, terms: int, bc_um: float, first_k: int = 0,
                    scaling: str = "ra_over_rad") -> Roughness:
        """``scaling`` "ra_over_rad" is Eq. 7 (xi = Ra/RaD(D)); "ra" leaves out RaD(D)."""
        freqs = wm_frequencies(lambda_wm, terms, first_k)
        if scaling == "ra":
            rad1 = rad2 = 1.0
        else:
            rad1 = ra_of_unscaled(d1, lambda_wm, terms, first_k)
            rad2 = ra_of_unscaled(d2, lambda_wm, terms, first_k)
        xi1 = (ra1 / bc_um) / rad1
        xi2 = (ra2 / bc_um) / rad2
        coef = (xi1 * wm_amplitudes(d1, lambda_wm, terms, first_k)
                + xi2 * wm_amplitudes(d2, lambda_wm, terms, first_k))
        return cls(freqs, coef, xi1, xi2)

    def height(self, tau: NDArray[np.float64]) -> NDArray[np.float64]:
        """z'_1 + z'_2 at each tau, in units of b_c."""
        return wm_series(tau, self.coefficients, self.frequencies)

    def backlash(self, tau: NDArray[np.float64], b0: float) -> NDArray[np.float64]:
        """b'_h(tau) of Eq. 9, in units of b_c."""
        return b0 - self.height(tau)
