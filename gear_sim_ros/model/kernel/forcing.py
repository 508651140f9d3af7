"""The excitation: the W-M backlash sum, the mesh phase, load and stiffness at tau."""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

from gear_sim_ros.model.kernel.lanes import lane_sums, rotate_lane_sums
from gear_sim_ros.model.kernel.tooth_faults import _tooth_terms


@numba.njit(cache=True, inline="always")
def _advance_of(t: float, position: bool, om: float, alpha: float) -> float:
    """How far the W-M argument moves in t after the sample: tau, or mesh phase."""
    if not position:
        return t
    return om * t + 0.5 * alpha * t * t


@numba.njit(cache=True, inline="always")
def _weighted_sum(coef: NDArray[np.float64], x: NDArray[np.float64]) -> float:
    """sum(coef * x) in four interleaved partial sums, combined pairwise.

    A fixed order, written out: one running sum is a chain of dependent additions
    (its latency was half of an RK4 step's time), and letting the compiler reorder
    it (fastmath) would make the rounding depend on the CPU's vector width, so a
    unit would no longer give the same bits on every worker of a cluster.
    """
    a0, a1, a2, a3 = lane_sums(x, coef)
    n = x.shape[0]
    for k in range(n - n % 4, n):
        a0 += coef[k] * x[k]
    return (a0 + a1) + (a2 + a3)


@numba.njit(cache=True, inline="always")
def _rotated_sum(s: NDArray[np.float64], c: NDArray[np.float64], rs: NDArray[np.float64],
                 rc: NDArray[np.float64], coef: NDArray[np.float64]) -> float:
    """Rotate each term's (sin, cos) by its (rs, rc) in place; _weighted_sum(coef, s) after."""
    a0, a1, a2, a3 = rotate_lane_sums(s, c, rs, rc, coef)
    n = s.shape[0]
    for k in range(n - n % 4, n):
        sk = s[k] * rc[k] + c[k] * rs[k]
        c[k] = c[k] * rc[k] - s[k] * rs[k]
        s[k] = sk
        a0 += coef[k] * sk
    return (a0 + a1) + (a2 + a3)


@numba.njit(cache=True)
def _b_at(t: float, arg: NDArray[np.float64], scale: NDArray[np.float64],
          coef: NDArray[np.float64], position: bool, om: float, alpha: float,
          b0: float) -> float:
    """b'_h at offset t after the sample, every term evaluated directly."""
    x = _advance_of(t, position, om, alpha)
    s = 0.0
    for k in range(scale.shape[0]):
        s += coef[k] * math.sin(arg[k] + scale[k] * x)
    return b0 - s


@numba.njit(cache=True)
def _forcing_at(t: float, ph: float, om: float, alpha: float, fm: float, fm_rate: float,
                fah: float, eps: float, faulty: bool, m1: int, m2: int, z1: int, z2: int,
                f1: NDArray[np.float64], f2: NDArray[np.float64]) -> tuple[float, float]:
    """(mesh stiffness factor, right-hand side F_m - e'') at offset t after the sample."""
    th = ph + om * t + 0.5 * alpha * t * t
    c = math.cos(th)
    w = om + alpha * t
    exc = fm + fm_rate * t + fah * (w * w * c + alpha * math.sin(th))
    stiff = 1.0 - eps * c
    if faulty:
        kap, force, _ = _tooth_terms(th, c, m1, m2, z1, z2, f1, f2, w, alpha)
        stiff *= kap
        exc += force
    return stiff, exc
