"""Localized tooth faults: which tooth is in mesh, and its crack, chip or spall terms."""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

from gear_sim_ros.model.kernel.constants import TWO_PI


@numba.njit(cache=True, inline="always")
def _window(phi: float, frac: float) -> tuple[float, float, float]:
    """cos^4 window over the middle ``frac`` of a cycle: (w, dw/dphi, d2w/dphi2)."""
    u = (phi - math.pi) / frac
    if not -math.pi < u < math.pi:
        return 0.0, 0.0, 0.0
    q = 0.5 * (1.0 + math.cos(u))
    qp = -0.5 * math.sin(u) / frac
    qpp = (q - 0.5) * -1.0 / (frac * frac)      # -0.5 cos(u) / frac^2
    return q * q, 2.0 * q * qp, 2.0 * (qp * qp + q * qpp)


@numba.njit(cache=True, inline="always")
def _tooth_of_gear(phi: float, fr: float, d: float, wd: float, w: float, alpha: float,
                   kap: float, force: float, disp: float) -> tuple[float, float, float]:
    """One gear's tooth in mesh laid over (kap, force, disp): its chip (fraction ``fr``
    of the cycle unloaded) and its spall (depth ``d`` in b_c over width ``wd``)."""
    if fr > 0.0:
        q, _, _ = _window(phi, fr)
        kap *= 1.0 - q
    if d > 0.0:
        q, qp, qpp = _window(phi, wd)
        disp += d * q
        force -= d * (qpp * w * w + qp * alpha)
    return kap, force, disp


@numba.njit(cache=True, inline="always")
def _fault_terms(phi: float, c: float, crack: float, fr1: float, fr2: float, d1: float,
                 w1: float, d2: float, w2: float, w: float, alpha: float
                 ) -> tuple[float, float, float]:
    """(stiffness factor, spall forcing, spall deviation) at phase ``phi`` of a mesh cycle,
    cos(phi) = ``c``, for the pair of teeth in mesh: their summed crack severity, each
    gear's chip fraction, each gear's spall depth (b_c) and width."""
    kap, force, disp = _tooth_of_gear(phi, fr1, d1, w1, w, alpha,
                                      1.0 - crack * 0.5 * (1.0 - c), 0.0, 0.0)
    kap, force, disp = _tooth_of_gear(phi, fr2, d2, w2, w, alpha, kap, force, disp)
    if kap < 0.0:
        kap = 0.0
    return kap, force, disp


@numba.njit(cache=True, inline="always")
def _pair_faults(plan: NDArray[np.float64], row: int, j1: int, j2: int,
                 f1: NDArray[np.float64], f2: NDArray[np.float64]) -> None:
    """Row ``row`` of ``plan``: what _fault_terms takes for teeth j1 and j2 in mesh."""
    plan[row, 0] = f1[j1, 0] + f2[j2, 0]
    plan[row, 1] = f1[j1, 1]
    plan[row, 2] = f2[j2, 1]
    plan[row, 3] = f1[j1, 2]
    plan[row, 4] = f1[j1, 3]
    plan[row, 5] = f2[j2, 2]
    plan[row, 6] = f2[j2, 3]


@numba.njit(cache=True, inline="always")
def _planned_terms(plan: NDArray[np.float64], th: float, c: float, w: float,
                   alpha: float) -> tuple[float, float, float]:
    """_fault_terms at mesh phase ``th`` after a sample's start (in [0, 4 pi): this cycle
    or the next), from the sample's plan."""
    row = 0
    phi = th
    if th >= TWO_PI:
        row = 1
        phi = th - TWO_PI
    return _fault_terms(phi, c, plan[row, 0], plan[row, 1], plan[row, 2], plan[row, 3],
                        plan[row, 4], plan[row, 5], plan[row, 6], w, alpha)


@numba.njit(cache=True)
def _tooth_terms(th: float, c: float, m1: int, m2: int, z1: int, z2: int,
                 f1: NDArray[np.float64], f2: NDArray[np.float64], w: float,
                 alpha: float) -> tuple[float, float, float]:
    """(stiffness factor, spall forcing, spall deviation) of the teeth in mesh at mesh
    phase ``th`` after the sample, cos(th) = ``c`` (gear_sim_ros/model/faults.py)."""
    cyc = math.floor(th / TWO_PI)
    phi = th - cyc * TWO_PI
    j1 = m1 + cyc
    while j1 >= z1:
        j1 -= z1
    j2 = m2 + cyc
    while j2 >= z2:
        j2 -= z2
    return _fault_terms(phi, c, f1[j1, 0] + f2[j2, 0], f1[j1, 1], f2[j2, 1], f1[j1, 2],
                        f1[j1, 3], f2[j2, 2], f2[j2, 3], w, alpha)
