"""Condition-monitoring figures of a window of the four signals, the same offline and live.

Levels (docs/topics.md, "diagnostics_node outputs and thresholds"): ERROR on double-sided
impacts (back-side contact); WARN on single-sided impacts (tooth separation) or a chaotic
response; else OK.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import NDArray

from gear_sim_ros.analysis.poincare import Section, poincare_section
from gear_sim_ros.analysis.regime import Regime, classify
from gear_sim_ros.analysis.spectrum import Spectrum, amplitude_spectrum
from gear_sim_ros.model.gear_pair import BACK, NO_CONTACT, contact_code

OK, WARN, ERROR = 0, 1, 2
LEVEL_NAMES = {OK: "OK", WARN: "WARN", ERROR: "ERROR"}


@dataclass(frozen=True)
class Diagnosis:
    regime: str
    k_01: float
    contact_state: str
    separation_fraction: float
    backside_fraction: float
    dominant_frequency_hz: float
    dominant_mesh_order: float
    dominant_shaft_order: float      # in orders of the input shaft (gear 1)
    rms: float
    peak_to_peak: float
    crest_factor: float
    kurtosis: float
    dynamic_factor: float
    level: int
    message: str

    def as_dict(self) -> dict[str, float | int | str]:
        return asdict(self)


@dataclass(frozen=True)
class Analysis:
    diagnosis: Diagnosis
    spectrum: Spectrum
    section: Section


def contact_state(separation: float, backside: float) -> str:
    if backside > 0.0:
        return "double-sided impacts"
    if separation > 0.0:
        return "single-sided impacts"
    return "no impact"


def analyse(time_s: NDArray[np.float64], p: NDArray[np.float64],
            velocity: NDArray[np.float64], mesh_force: NDArray[np.float64],
            backlash: NDArray[np.float64], *, sample_rate_hz: float,
            natural_frequency_hz: float, omega_h: float, fm: float,
            backlash_model: int = 0, mesh_phase: float = 0.0, teeth1: int = 16) -> Analysis:
    """Everything diagnostics_node publishes, from one window of samples."""
    tau = 2.0 * math.pi * natural_frequency_hz * np.asarray(time_s)
    spec = amplitude_spectrum(p, sample_rate_hz)
    f_dom, _ = spec.dominant()
    mesh_hz = omega_h * natural_frequency_hz
    section = poincare_section(tau, p, velocity, omega_h, mesh_phase)
    p_ptp = float(np.ptp(p))
    regime: Regime = classify(section.p, section.velocity, p_ptp, float(np.ptp(velocity)))
    code = contact_code(p, backlash, backlash_model)
    sep = float(np.mean(code == NO_CONTACT))
    back = float(np.mean((code & BACK) != 0))
    state = contact_state(sep, back)
    ac = p - p.mean()
    std = float(np.std(p))
    rms = float(np.sqrt(np.mean(p * p)))
    crest = float(np.max(np.abs(ac)) / std) if std > 0 else 0.0
    kurt = float(np.mean(ac ** 4) / std ** 4) if std > 0 else 0.0
    dyn = float(np.max(mesh_force) / fm) if fm > 0 else float("nan")
    if back > 0.0:
        level, msg = ERROR, f"double-sided impacts: back-side contact {100 * back:.1f}% of time"
    elif sep > 0.0:
        level, msg = WARN, f"single-sided impacts: tooth separation {100 * sep:.1f}% of time"
    elif regime.kind == "chaotic":
        level, msg = WARN, "chaotic response"
    else:
        level, msg = OK, f"{regime.label}, no impact"
    diag = Diagnosis(regime.label, regime.k_01, state, sep, back, f_dom,
                     f_dom / mesh_hz if mesh_hz > 0 else float("nan"),
                     teeth1 * f_dom / mesh_hz if mesh_hz > 0 else float("nan"), rms, p_ptp, crest,
                     kurt,
                     dyn, level, msg)
    return Analysis(diag, spec, section)
