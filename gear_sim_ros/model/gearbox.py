"""The gearbox around the gear pair: its physical description and the mapping onto Eq. 11.

Kahraman & Singh's single-degree-of-freedom model (MODEL.md section 1) in units:

    m_e = I1 I2 / (I1 rb2^2 + I2 rb1^2)       equivalent mass of the pair      [kg]
    w_n = sqrt(k_hm / m_e),  f_n = w_n / 2 pi  natural frequency              [rad/s, Hz]
    w_h = z1 (2 pi n1 / 60),  Omega_h = w_h / w_n                              mesh frequency ratio
    f_m = T1 / rb1,  F_m = f_m / (k_hm b_c)    static mesh force, dimensionless load
    F_ah = e_r / b_c                           static transmission error amplitude

and back: DTE [m] = b_c (p + F_ah cos theta_h), mesh force [N] = k_hm b_c x dimensionless
force, shaft g turns once per z_g mesh cycles.

Both ways of configuring stay (``configure_by``). Three pairs are coupled, one member of
each dimensionless, one physical: omega_h <-> input_speed_rpm, fm <-> input_torque_nm,
fah <-> ste_amplitude_um. Setting either member sets the other. ``configure_by`` says
which member holds when something else changes (b_c, say): the dimensionless one
("dimensionless", the paper's way) or the physical one ("physical"). It also says where
f_n comes from: ``natural_frequency_hz`` as given (the equivalent mass then follows from
k_hm and f_n, and the inertias are not used), or k_hm with the inertias and base radii.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, MutableMapping
from dataclasses import dataclass
from typing import Any

from gear_sim_ros.errors import ParameterError

# (dimensionless, physical) pairs: setting either member sets the other.
PAIRS = (("omega_h", "input_speed_rpm"), ("fm", "input_torque_nm"),
         ("fah", "ste_amplitude_um"))
GEOMETRY = ("teeth1", "teeth2", "base_radius1_m", "base_radius2_m", "inertia1_kgm2",
            "inertia2_kgm2", "mesh_stiffness_n_per_m")
GEOMETRY_TOLERANCE = 0.01   # base radii must be in the tooth ratio to within 1 %


def equivalent_mass_kg(i1: float, i2: float, rb1: float, rb2: float) -> float:
    """m_e = I1 I2 / (I1 rb2^2 + I2 rb1^2)."""
    return i1 * i2 / (i1 * rb2 ** 2 + i2 * rb1 ** 2)


@dataclass(frozen=True)
class Scale:
    """The physical scales of one gearbox: what turns Eq. 11's numbers into units."""

    natural_frequency_hz: float
    equivalent_mass_kg: float
    mesh_stiffness_n_per_m: float
    bc_m: float
    teeth1: int
    teeth2: int
    base_radius1_m: float
    base_radius2_m: float

    @property
    def omega_n(self) -> float:
        return 2.0 * math.pi * self.natural_frequency_hz

    @property
    def force_n(self) -> float:
        """Newtons per unit of dimensionless mesh force: k_hm b_c."""
        return self.mesh_stiffness_n_per_m * self.bc_m

    def speed_rpm(self, omega_h: float) -> float:
        """Input (gear 1) shaft speed for a mesh frequency ratio."""
        return omega_h * self.omega_n / self.teeth1 * 60.0 / (2.0 * math.pi)

    def omega_h(self, speed_rpm: float) -> float:
        return self.teeth1 * speed_rpm * 2.0 * math.pi / 60.0 / self.omega_n

    def torque_nm(self, fm: float) -> float:
        return fm * self.force_n * self.base_radius1_m

    def fm(self, torque_nm: float) -> float:
        return torque_nm / self.base_radius1_m / self.force_n

    def ste_um(self, fah: float) -> float:
        return fah * self.bc_m * 1e6

    def fah(self, ste_um: float) -> float:
        return ste_um * 1e-6 / self.bc_m

    def mesh_frequency_hz(self, omega_h: float) -> float:
        return omega_h * self.natural_frequency_hz

    def shaft_frequency_hz(self, omega_h: float, gear: int) -> float:
        return self.mesh_frequency_hz(omega_h) / (self.teeth1 if gear == 1 else self.teeth2)

    def to_physical(self, dimensionless: float, name: str) -> float:
        return {"omega_h": self.speed_rpm, "fm": self.torque_nm,
                "fah": self.ste_um}[name](dimensionless)

    def to_dimensionless(self, physical: float, name: str) -> float:
        return {"input_speed_rpm": self.omega_h, "input_torque_nm": self.fm,
                "ste_amplitude_um": self.fah}[name](physical)

    @classmethod
    def from_values(cls, v: Mapping[str, Any]) -> Scale:
        """The scales of resolved schema values (``natural_frequency_hz`` as they hold it)."""
        return cls(float(v["natural_frequency_hz"]),
                   float(v["mesh_stiffness_n_per_m"])
                   / (2.0 * math.pi * float(v["natural_frequency_hz"])) ** 2,
                   float(v["mesh_stiffness_n_per_m"]), float(v["bc_um"]) * 1e-6,
                   int(v["teeth1"]), int(v["teeth2"]), float(v["base_radius1_m"]),
                   float(v["base_radius2_m"]))


def physical_natural_frequency_hz(v: Mapping[str, Any]) -> float:
    """f_n of the physical description: sqrt(k_hm / m_e) / 2 pi."""
    m_e = equivalent_mass_kg(float(v["inertia1_kgm2"]), float(v["inertia2_kgm2"]),
                             float(v["base_radius1_m"]), float(v["base_radius2_m"]))
    return math.sqrt(float(v["mesh_stiffness_n_per_m"]) / m_e) / (2.0 * math.pi)


def check_geometry(v: Mapping[str, Any]) -> None:
    """Base radii must be in the ratio of the tooth counts (one base pitch for both gears)."""
    ratio_r = float(v["base_radius1_m"]) / float(v["base_radius2_m"])
    ratio_z = int(v["teeth1"]) / int(v["teeth2"])
    if abs(ratio_r / ratio_z - 1.0) > GEOMETRY_TOLERANCE:
        raise ParameterError(
            f"inconsistent geometry: base_radius1_m/base_radius2_m = {ratio_r:.4g} but "
            f"teeth1/teeth2 = {ratio_z:.4g}; meshing gears share one base pitch, so the base "
            f"radii must be in the tooth ratio (to within {100 * GEOMETRY_TOLERANCE:g} %)")


def derive(values: MutableMapping[str, Any], changed: set[str],
           ranges: Mapping[str, tuple[float, float]]) -> None:
    """Fill in the derived member of each pair (and f_n in physical mode), in place.

    ``changed`` names what the caller set explicitly. ``ranges`` holds the allowed
    range of each dimensionless member; a physical value that maps outside it is
    refused with a ParameterError naming both parameters and the derived value.
    """
    check_geometry(values)
    physical = values["configure_by"] == "physical"
    if physical:
        f_n = physical_natural_frequency_hz(values)
        if "natural_frequency_hz" in changed and not math.isclose(
                float(values["natural_frequency_hz"]), f_n, rel_tol=1e-9):
            raise ParameterError(
                f"natural_frequency_hz = {values['natural_frequency_hz']!r} is derived in "
                f"configure_by = physical (sqrt(k_hm/m_e)/2 pi = {f_n:.6g} Hz from "
                "mesh_stiffness_n_per_m, the inertias and base radii); leave it out or use "
                "configure_by = dimensionless")
        values["natural_frequency_hz"] = f_n
    scale = Scale.from_values(values)
    for dim, phys in PAIRS:
        if dim in changed and phys in changed:
            want = scale.to_physical(float(values[dim]), dim)
            if not math.isclose(want, float(values[phys]), rel_tol=1e-9, abs_tol=1e-12):
                raise ParameterError(
                    f"'{dim}' = {values[dim]!r} and '{phys}' = {values[phys]!r} disagree "
                    f"({dim} {values[dim]!r} is {phys} {want:.6g} for this gearbox); set one")
            source = dim
        elif phys in changed:
            source = phys
        elif dim in changed:
            source = dim
        else:
            source = phys if physical else dim
        if source == phys:
            derived = scale.to_dimensionless(float(values[phys]), phys)
            lo, hi = ranges[dim]
            if not (math.isfinite(derived) and lo <= derived <= hi):
                raise ParameterError(
                    f"'{phys}' = {values[phys]!r} gives {dim} = {derived:.6g}, outside its "
                    f"allowed range [{lo:g}, {hi:g}] for this gearbox (f_n = "
                    f"{scale.natural_frequency_hz:.6g} Hz, teeth1 = {scale.teeth1}, b_c = "
                    f"{scale.bc_m * 1e6:g} um)")
            values[dim] = derived
        else:
            values[phys] = scale.to_physical(float(values[dim]), dim)
