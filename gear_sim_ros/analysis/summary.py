"""Steady-state summary of a run: the figures `gear_sim simulate` prints."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gear_sim_ros.errors import GearSimError
from gear_sim_ros.model.gear_pair import BACK, NO_CONTACT, contact_code
from gear_sim_ros.model.gearbox import Scale
from gear_sim_ros.model.integrator import Block


@dataclass(frozen=True)
class SteadyState:
    """Figures of p' after the settle time (p in units of b_c)."""

    samples: int
    p_peak_to_peak: float
    p_mean: float
    p_max: float
    p_min: float
    p_rms: float
    dynamic_factor: float
    contact_loss_fraction: float
    backside_contact_fraction: float

    def as_dict(self) -> dict[str, float | int]:
        return asdict(self)


def steady_state(tau: NDArray[np.float64], p: NDArray[np.float64],
                 mesh_force: NDArray[np.float64], backlash: NDArray[np.float64],
                 fm: float, settle_tau: float, backlash_model: int = 0) -> SteadyState:
    """Summarise the samples with tau >= settle_tau; GearSimError if there are none."""
    keep = np.asarray(tau) >= settle_tau
    if not np.any(keep):
        raise GearSimError(f"no samples after the settle time {settle_tau} tau; "
                           "make the duration longer than the settle time")
    pk, fk = p[keep], mesh_force[keep]
    code = contact_code(pk, backlash[keep], backlash_model)
    dyn = float(fk.max() / fm) if fm > 0 else float("nan")
    return SteadyState(
        samples=int(pk.size),
        p_peak_to_peak=float(pk.max() - pk.min()),
        p_mean=float(pk.mean()),
        p_max=float(pk.max()),
        p_min=float(pk.min()),
        p_rms=float(np.sqrt(np.mean(pk * pk))),
        dynamic_factor=dyn,
        contact_loss_fraction=float(np.mean(code == NO_CONTACT)),
        backside_contact_fraction=float(np.mean((code & BACK) != 0)),
    )


def physical_summary(values: Mapping[str, Any], run: Block, settle_tau: float) -> dict[str, float]:
    """The gearbox's figures in units, after the settle time: what a test engineer reads."""
    scale = Scale.from_values(values)
    omega_h = float(values["omega_h"])
    keep = run.tau >= settle_tau
    out = {
        "natural_frequency_hz": scale.natural_frequency_hz,
        "equivalent_mass_kg": scale.equivalent_mass_kg,
        "mesh_frequency_hz": scale.mesh_frequency_hz(omega_h),
        "shaft1_frequency_hz": scale.shaft_frequency_hz(omega_h, 1),
        "shaft2_frequency_hz": scale.shaft_frequency_hz(omega_h, 2),
        "input_speed_rpm": float(values["input_speed_rpm"]),
        "output_speed_rpm": float(values["input_speed_rpm"]) * scale.teeth1 / scale.teeth2,
        "input_torque_nm": float(values["input_torque_nm"]),
        "static_mesh_force_n": float(values["fm"]) * scale.force_n,
        "dte_peak_to_peak_um": float(np.ptp(run.dte_um[keep])),
        "mesh_force_max_n": float(run.mesh_force_n[keep].max()),
    }
    if int(values.get("stages", 1)) == 0:   # a machine without a mesh: its shaft only
        out = {k: out[k] for k in ("shaft1_frequency_hz", "input_speed_rpm", "input_torque_nm")}
    t_settle = settle_tau / scale.omega_n
    a = run.acceleration[run.accel_time_s >= t_settle]
    if a.size:
        out["acceleration_rms_m_s2"] = float(np.sqrt(np.mean(a * a)))
        out["acceleration_peak_m_s2"] = float(np.max(np.abs(a)))
    return out
