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


def wm_orders(lambda_wm: float, terms: int, first_k: int, teeth: int,
              reference_omega_h: float) -> NDArray[np.float64]:
    """Shaft orders m_k of the position reading: lambda^k z / Omega_ref rounded (>= 1).

    Term k runs at m_k cycles per revolution of its gear, so at Omega_h = Omega_ref it
    passes as fast as the time reading's lambda^k (up to the rounding) and the
    surface repeats exactly once per revolution.
    """
    raw = wm_frequencies(lambda_wm, terms, first_k) * teeth / reference_omega_h
    return np.asarray(np.maximum(1.0, np.rint(raw)), dtype=np.float64)


@lru_cache(maxsize=256)
def ra_of_unscaled_orders(d: float, lambda_wm: float, terms: int, first_k: int,
                          orders: tuple[float, ...]) -> float:
    """RaD(D) of the position reading: the series is periodic over one revolution, so its
    mean absolute deviation is taken over exactly one (16 points per fastest cycle)."""
    freqs = np.asarray(orders, dtype=np.float64)
    n = max(4096, int(16 * freqs.max()))
    phi = np.arange(n, dtype=np.float64) * (2.0 * np.pi / n)
    z = wm_series(phi, wm_amplitudes(d, lambda_wm, terms, first_k), freqs)
    return float(np.mean(np.abs(z - z.mean())))


@dataclass(frozen=True)
class Roughness:
    """The combined roughness term of Eq. 9: b'_h = b0 - sum_k c_k sin(phase_k).

    Time reading (the paper's): phase_k = lambda^k tau for both gears, so their terms
    add coefficient by coefficient: c_k = xi1 a1_k + xi2 a2_k, with xi = (Ra/bc_um)/RaD(D)
    (Eq. 7), or xi = Ra/bc_um in the reading that leaves RaD out.

    Position reading: phase_k = m_k phi_g, phi_g the rotation angle of the term's gear
    (theta_h / z_g, theta_h the mesh phase), m_k integer shaft orders (:func:`wm_orders`).
    ``scales`` are then per radian of mesh phase (m_k / z_g) and ``channels`` says which
    gear's angle a term runs on (0 or 1, gear 1's terms first); equal tooth counts merge
    into one set.
    In the time reading ``scales`` are per unit of tau and every channel is 0.
    """

    scales: NDArray[np.float64]
    coefficients: NDArray[np.float64]
    channels: NDArray[np.int64]
    position: bool
    xi1: float
    xi2: float

    @classmethod
    def from_params(cls, ra1: float, d1: float, ra2: float, d2: float,
                    lambda_wm: float, terms: int, bc_um: float, first_k: int = 0,
                    scaling: str = "ra_over_rad", argument: str = "time",
                    teeth: tuple[int, int] = (16, 16),
                    reference_omega_h: float = 0.85) -> Roughness:
        """``scaling`` "ra_over_rad" is Eq. 7 (xi = Ra/RaD(D)); "ra" leaves out RaD(D).
        ``argument`` "time" or "position" (see the class)."""
        amps = (wm_amplitudes(d1, lambda_wm, terms, first_k),
                wm_amplitudes(d2, lambda_wm, terms, first_k))
        if argument == "time":
            freqs = wm_frequencies(lambda_wm, terms, first_k)
            rads = (ra_of_unscaled(d1, lambda_wm, terms, first_k),
                    ra_of_unscaled(d2, lambda_wm, terms, first_k))
            per_gear = [freqs, freqs]
        else:
            orders = [wm_orders(lambda_wm, terms, first_k, z, reference_omega_h) for z in teeth]
            rads = (ra_of_unscaled_orders(d1, lambda_wm, terms, first_k, tuple(orders[0])),
                    ra_of_unscaled_orders(d2, lambda_wm, terms, first_k, tuple(orders[1])))
            per_gear = [o / z for o, z in zip(orders, teeth, strict=True)]
        if scaling == "ra":
            rads = (1.0, 1.0)
        xi1 = (ra1 / bc_um) / rads[0]
        xi2 = (ra2 / bc_um) / rads[1]
        position = argument == "position"
        if not position or teeth[0] == teeth[1]:
            return cls(per_gear[0], xi1 * amps[0] + xi2 * amps[1],
                       np.zeros(terms, dtype=np.int64), position, xi1, xi2)
        return cls(np.concatenate(per_gear), np.concatenate([xi1 * amps[0], xi2 * amps[1]]),
                   np.repeat(np.arange(2, dtype=np.int64), terms), position, xi1, xi2)

    @property
    def n_gear1(self) -> int:
        """Terms on gear 1's angle (all of them in the time reading or when merged)."""
        return int(np.count_nonzero(self.channels == 0))

    def tau_frequencies(self, omega_h: float) -> NDArray[np.float64]:
        """Each term's angular frequency in tau at a constant omega_h from mesh phase 0."""
        return np.asarray(self.scales * omega_h if self.position else self.scales)

    def height(self, tau: NDArray[np.float64], omega_h: float) -> NDArray[np.float64]:
        """z'_1 + z'_2 at each tau (constant speed, mesh phase 0 at tau 0), in units of b_c."""
        return wm_series(tau, self.coefficients, self.tau_frequencies(omega_h))

    def backlash(self, tau: NDArray[np.float64], b0: float,
                 omega_h: float) -> NDArray[np.float64]:
        """b'_h(tau) of Eq. 9, in units of b_c."""
        return b0 - self.height(tau, omega_h)
