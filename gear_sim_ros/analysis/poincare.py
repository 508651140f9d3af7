"""Poincaré section: (p', dp'/dtau) once per mesh period at a fixed mesh phase.

The section times fall between samples, so p is interpolated with the cubic
Hermite polynomial through the neighbouring samples and their slopes (the
velocity is dp/dtau, which the sampled data carry), and the velocity with a cubic
spline; both are exact to O(h^4).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import CubicHermiteSpline, CubicSpline


@dataclass(frozen=True)
class Section:
    """Points of the section and the nominal times they were taken at."""

    tau: NDArray[np.float64]
    p: NDArray[np.float64]
    velocity: NDArray[np.float64]

    def __len__(self) -> int:
        return int(self.p.size)


def section_times(tau_start: float, tau_end: float, omega_h: float,
                  mesh_phase: float = 0.0) -> NDArray[np.float64]:
    """Nominal times in [tau_start, tau_end] where omega_h tau = mesh_phase (mod 2 pi)."""
    period = 2.0 * math.pi / omega_h
    k0 = math.ceil((tau_start - mesh_phase / omega_h) / period)
    k1 = math.floor((tau_end - mesh_phase / omega_h) / period)
    k = np.arange(k0, k1 + 1, dtype=np.float64)
    return np.asarray(k * period + mesh_phase / omega_h, dtype=np.float64)


def poincare_section(tau: NDArray[np.float64], p: NDArray[np.float64],
                     velocity: NDArray[np.float64], omega_h: float,
                     mesh_phase: float = 0.0) -> Section:
    """Section of a sampled trajectory (tau increasing, velocity = dp/dtau)."""
    tau = np.asarray(tau, dtype=np.float64)
    if tau.size < 4:
        empty = np.empty(0)
        return Section(empty, empty, empty)
    times = section_times(float(tau[0]), float(tau[-1]), omega_h, mesh_phase)
    p_at = CubicHermiteSpline(tau, p, velocity)(times)
    v_at = CubicSpline(tau, velocity)(times)
    return Section(times, np.asarray(p_at), np.asarray(v_at))
