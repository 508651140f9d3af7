"""The dimensionless gear-pair model of Eq. 11 with the fractal backlash f'_h (Eq. 10-12).

    p'' + 2 zeta p' + [1 - eps cos(W tau)] f'_h(p, b'_h(tau)) = Fm + Fah W^2 cos(W tau)

The dead zone is written as two unilateral flank springs,
f'_h = max(p - b, 0) + min(p + b, 0), which is Eq. 4 exactly whenever b >= 0.
The other treatments of b < 0 (MODEL.md section 4) are selectable.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gear_sim_ros.model.fractal import Roughness
from gear_sim_ros.model.schema import ParamValue, resolve

# Contact codes: bit 0 drive flank in contact, bit 1 back flank in contact.
NO_CONTACT, DRIVE, BACK, BOTH = 0, 1, 2, 3
BACKLASH_MODELS = {"double_flank": 0, "clamp": 1, "branch_order": 2}


def contact_code(p: ArrayLike, b: ArrayLike, model: int = 0) -> NDArray[np.int8]:
    """Which flanks touch at displacement p and half-backlash b (codes above)."""
    p = np.asarray(p, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    if model == 1:
        b = np.maximum(b, 0.0)
    b = np.asarray(b, dtype=np.float64)
    drive = p > b
    back = p < -b
    if model == 2:
        back &= ~drive
    return (drive.astype(np.int8) | (back.astype(np.int8) << 1)).astype(np.int8)


def dead_zone(p: ArrayLike, b: ArrayLike, model: int = 0) -> NDArray[np.float64]:
    """f'_h(p) for half-backlash b (Eq. 10), elementwise."""
    p = np.asarray(p, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    code = contact_code(p, b, model)
    if model == 1:
        b = np.maximum(b, 0.0)
    return np.asarray(np.where(code & DRIVE, p - b, 0.0) + np.where(code & BACK, p + b, 0.0))


@dataclass(frozen=True)
class GearPair:
    """One parameter set of Eq. 11, ready to evaluate."""

    zeta: float
    epsilon: float
    fm: float
    fah: float
    omega_h: float
    b0: float
    roughness: Roughness
    backlash_model: int

    @classmethod
    def from_params(cls, params: Mapping[str, ParamValue] | None = None) -> GearPair:
        """Build from schema values (validated; missing names take their defaults)."""
        return cls.from_resolved(resolve(params))

    @classmethod
    def from_resolved(cls, v: Mapping[str, ParamValue]) -> GearPair:
        """Build from a complete, already validated set (what ``resolve`` returns):
        a scenario ramp sets a few values a hundred times a second, and checking the
        whole schema again each time cost a third of a data-set unit's run."""
        rough = Roughness.from_params(
            float(v["ra1"]), float(v["d1"]), float(v["ra2"]), float(v["d2"]),
            float(v["lambda_wm"]), int(v["wm_terms"]), float(v["bc_um"]), int(v["wm_first_k"]),
            str(v["wm_scaling"]), str(v["wm_argument"]), (int(v["teeth1"]), int(v["teeth2"])),
            float(v["wm_reference_omega_h"]))
        return cls(float(v["zeta"]), float(v["epsilon"]), float(v["fm"]), float(v["fah"]),
                   float(v["omega_h"]), float(v["b0"]), rough,
                   BACKLASH_MODELS[str(v["backlash_model"])])

    def backlash(self, tau: ArrayLike) -> NDArray[np.float64]:
        """b'_h(tau) of Eq. 9."""
        return self.roughness.backlash(np.asarray(tau, dtype=np.float64), self.b0,
                                       self.omega_h)

    def stiffness(self, mesh_phase: ArrayLike) -> NDArray[np.float64]:
        """Normalised mesh stiffness 1 - eps cos(phase) (phi_h = pi)."""
        return 1.0 - self.epsilon * np.cos(np.asarray(mesh_phase, dtype=np.float64))

    def excitation(self, mesh_phase: ArrayLike) -> NDArray[np.float64]:
        """Right-hand side Fm + Fah W^2 cos(phase)."""
        phase = np.asarray(mesh_phase, dtype=np.float64)
        return self.fm + self.fah * self.omega_h ** 2 * np.cos(phase)

    def acceleration(self, tau: ArrayLike, p: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        """p'' from Eq. 11, with mesh phase W tau."""
        tau = np.asarray(tau, dtype=np.float64)
        phase = self.omega_h * tau
        f = dead_zone(p, self.backlash(tau), self.backlash_model)
        return np.asarray(self.excitation(phase) - 2.0 * self.zeta * np.asarray(v)
                          - self.stiffness(phase) * f)

    def mesh_force(self, mesh_phase: ArrayLike, p: ArrayLike, v: ArrayLike,
                   b: ArrayLike) -> NDArray[np.float64]:
        """Dimensionless mesh force, elastic plus viscous: k(tau) f'_h(p) + 2 zeta p'."""
        f = dead_zone(p, b, self.backlash_model)
        return np.asarray(self.stiffness(mesh_phase) * f + 2.0 * self.zeta * np.asarray(v))

    def dynamic_factor(self, mesh_force: ArrayLike) -> float:
        """Kahraman's dynamic factor: max dynamic mesh force over the static one, Fm."""
        if self.fm == 0.0:
            return float("nan")
        return float(np.max(np.asarray(mesh_force)) / self.fm)
