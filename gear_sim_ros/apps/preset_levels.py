"""gear_sim presets: each preset run offline, and the levels it gives (docs/presets.md).

Per stage: natural and mesh frequency, static deflection (F_m b_c) and the regime of its
mesh's Poincaré section; per gearbox: the casing acceleration's RMS and its RMS below
1 kHz, and the casing velocity RMS over 10 Hz .. 1 kHz (the band ISO 10816/20816 judge
machines by), all after a settling second.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from gear_sim_ros.analysis.poincare import poincare_section
from gear_sim_ros.analysis.regime import classify
from gear_sim_ros.analysis.severity import band_rms, velocity_rms_mm_s
from gear_sim_ros.model.integrator import Block, StreamingIntegrator
from gear_sim_ros.model.presets import PRESETS

SETTLE_S = 1.0


def levels(name: str, seconds: float = 3.0) -> dict[str, Any]:
    """Run preset ``name`` for ``seconds`` of simulated time and measure its levels."""
    integ = StreamingIntegrator({"preset": name})
    fs = float(integ.params["sample_rate_hz"])
    block = round(fs / 50)
    run = Block.concatenate([integ.step(block) for _ in range(round(seconds * fs / block))])
    keep = run.time_s >= SETTLE_S
    a = run.acceleration[run.accel_time_s >= SETTLE_S]
    fa = float(integ.params["accel_rate_hz"])
    out: dict[str, Any] = {"preset": name, "stages": []}
    for s, stage in enumerate([integ, *integ.downstream], start=1):
        b = run.stage(s)
        v, sc = stage.params, stage.scale
        omega_h = float(v["omega_h"])
        sec = poincare_section(b.tau[keep], b.p[keep], b.velocity[keep], omega_h)
        p = b.p[keep]
        regime = classify(sec.p, sec.velocity, float(np.ptp(p)) or 1.0,
                          float(np.ptp(b.velocity[keep])) or 1.0)
        meshless = int(integ.params["stages"]) == 0     # a motor on its bearings: no pair
        out["stages"].append({
            "stage": 0 if meshless else s,
            "teeth": "-" if meshless else f"{v['teeth1']}/{v['teeth2']}",
            "input_speed_rpm": float(v["input_speed_rpm"]),
            "natural_frequency_hz": math.nan if meshless else sc.natural_frequency_hz,
            "mesh_frequency_hz": math.nan if meshless else sc.mesh_frequency_hz(omega_h),
            "omega_h": math.nan if meshless else omega_h,
            "static_deflection_um": (math.nan if meshless
                                     else float(v["fm"]) * float(v["bc_um"])),
            "regime": "no mesh" if meshless else regime.label})
    out["acceleration_rms_m_s2"] = float(np.sqrt(np.mean(a * a)))
    out["acceleration_rms_below_1khz_m_s2"] = band_rms(a, fa, (1.0, 1000.0))
    out["velocity_rms_10_1000hz_mm_s"] = velocity_rms_mm_s(a, fa, (10.0, 1000.0))
    return out


def table(seconds: float = 3.0) -> str:
    from gear_sim_ros.analysis.severity import iso_zone

    """The Markdown table of docs/presets.md: every preset's levels."""
    rows = ["| preset | stage | teeth | input rpm | f_n Hz | mesh Hz | Ω_h | static "
            "deflection µm | regime | accel RMS m/s² | accel RMS < 1 kHz m/s² | velocity "
            "RMS 10–1000 Hz mm/s | ISO 20816-3 zone |", "|---" * 13 + "|"]
    for name in PRESETS:
        lv = levels(name, seconds)
        for st in lv["stages"]:
            first = st["stage"] <= 1
            def num(key: str, fmt: str, row: dict[str, Any] = st) -> str:
                return "—" if math.isnan(row[key]) else f"{row[key]:{fmt}}"
            rows.append(
                f"| {name if first else ''} | {st['stage']} | {st['teeth']} | "
                f"{st['input_speed_rpm']:.5g} | {num('natural_frequency_hz', '.4g')} | "
                f"{num('mesh_frequency_hz', '.4g')} | {num('omega_h', '.3g')} | "
                f"{num('static_deflection_um', '.3g')} | {st['regime']} | "
                + (f"{lv['acceleration_rms_m_s2']:.3g} | "
                   f"{lv['acceleration_rms_below_1khz_m_s2']:.3g} | "
                   f"{lv['velocity_rms_10_1000hz_mm_s']:.3g} | "
                   f"{iso_zone(lv['velocity_rms_10_1000hz_mm_s'])} |" if first else
                   " | | | |"))
    return "\n".join(rows) + "\n"
