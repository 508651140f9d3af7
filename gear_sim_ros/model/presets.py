"""Named gearbox configurations (``preset``): one word for a documented set of parameters.

A preset is a set of parameter values applied under whatever else is given: ``-p
preset:=industrial -p input_speed_rpm:=1000`` is the industrial gearbox at 1000 rpm. Each
value's source or reasoning is in docs/presets.md, with the levels each preset gives
(measured by ``gear_sim presets``). Shipped as params files too: config/preset_<name>.yaml
(``gear_sim params --yaml --preset NAME``).
"""

from __future__ import annotations

import math

from gear_sim_ros.errors import ParameterError
from gear_sim_ros.model.bearings import on_shafts

STEEL_KG_M3 = 7850.0
PRESSURE_ANGLE = math.radians(20.0)


def _base_radius(module_mm: float, teeth: int) -> float:
    """Base circle radius (m) of a standard 20-degree spur gear."""
    return 0.5e-3 * module_mm * teeth * math.cos(PRESSURE_ANGLE)


def _disc_inertia(module_mm: float, teeth: int, face_mm: float) -> float:
    """Polar inertia (kg m^2) of a solid steel disc of the gear's pitch radius and face."""
    r = 0.5e-3 * module_mm * teeth
    return 0.5 * STEEL_KG_M3 * math.pi * face_mm * 1e-3 * r ** 4


def _stage(prefix: str, module_mm: float, z1: int, z2: int, face_mm: float,
           stiffness_n_per_mm_um: float) -> dict[str, float | int]:
    """A spur stage's geometry: teeth, base radii, disc inertias and the mesh stiffness
    c_gamma * b (ISO 6336-1's mean mesh stiffness per unit face width times the face)."""
    return {f"{prefix}teeth1": z1, f"{prefix}teeth2": z2,
            f"{prefix}base_radius1_m": _base_radius(module_mm, z1),
            f"{prefix}base_radius2_m": _base_radius(module_mm, z2),
            f"{prefix}inertia1_kgm2": _disc_inertia(module_mm, z1, face_mm),
            f"{prefix}inertia2_kgm2": _disc_inertia(module_mm, z2, face_mm),
            f"{prefix}mesh_stiffness_n_per_m": stiffness_n_per_mm_um * face_mm * 1e6}


def _rotor_mass(module_mm: float, teeth: int, face_mm: float, shaft_kg: float) -> float:
    """Mass (kg) of a shaft with its gear: a solid steel disc of the pitch radius and face,
    and the shaft's own ``shaft_kg``."""
    r = 0.5e-3 * module_mm * teeth
    return STEEL_KG_M3 * math.pi * r * r * face_mm * 1e-3 + shaft_kg


def _plant(shafts: dict[int, float], grade: float, offset_mm: float, machine_kg: float,
           foundation_hz: float, line_hz: float, magnetic_n: float) -> dict[str, float]:
    """A healthy machine's shaft-rate content: each shaft's rotor mass balanced to ISO
    21940-11 ``grade``, both couplings aligned to ``offset_mm``, the machine's mass and
    rigid-body mode on its foundation, and the motor's 2x line force."""
    out: dict[str, float] = {"machine_mass_kg": machine_kg,
                             "foundation_frequency_hz": foundation_hz,
                             "motor_line_frequency_hz": line_hz,
                             "motor_magnetic_force_n": magnetic_n}
    for k, mass in shafts.items():
        out[f"shaft{k}_rotor_mass_kg"] = mass
        out[f"shaft{k}_balance_grade"] = grade
    for k in (min(shafts), max(shafts)):
        out[f"coupling{k}_offset_mm"] = offset_mm
    return out


def _cwru_rig() -> dict[str, float | int | str]:
    hp_w = 745.7
    # the slip line through the data set's 3 hp point, 1730 rpm (slip 70/1800)
    rated_torque = 3.0 * hp_w / (2.0 * math.pi * 1730.0 / 60.0)
    return {
        "stages": 0, "configure_by": "physical", "input_speed_rpm": 1797.0,
        # the virtual pair only turns the shaft (no mesh reaches a sensor): a soft one, f_n
        # some 200 Hz, integrates in 4 RK4 steps a sample instead of 100
        "mesh_stiffness_n_per_m": 3.8e5,
        "motor_line_frequency_hz": 60.0, "motor_poles": 4, "motor_rated_slip": 70.0 / 1800.0,
        "motor_rated_torque_nm": rated_torque,
        # the accelerometers: 12 kHz, the DAQ's anti-alias below 6 kHz
        "accel_rate_hz": 12000.0, "accel_lowpass_hz": 5000.0,
        # a motor end-shield of some 2 kg modal mass; its mode below the band the impacts
        # ring (physics, not fitted)
        "casing_gain_m_s2_per_n": 0.5, "casing_frequency_hz": 1500.0, "casing_damping": 0.1,
        # the magnetic base's mounted resonance (some 4-7 kHz for a magnet on a flat, the
        # makers' tables): the normal record's energy sits at 4.1-4.3 kHz (calibrated, 97)
        "accel_mount_frequency_hz": 4200.0, "accel_mount_damping": 0.15,
        # the band the 7-mil faults ring at 0 hp (3.3 kHz; calibrated, 105/118/130)
        "bearing_housing_frequency_hz": 3300.0, "bearing_housing_damping": 0.02,
        # the housing's horizontal mode: an impact at 3 o'clock pushes the housing across
        # its load line, and the rig's @3 records ring 2.7 kHz where @6 and @12 ring 3.3
        # (calibrated on 144, 7 mil at 0 hp); as compliant across as along (gain 1) and as
        # damped (assumed: the @3 records' level, louder than @6's, is not fitted)
        "bearing_housing_horizontal_gain": 1.0,
        "bearing_housing_horizontal_frequency_hz": 2700.0,
        "bearing_housing_horizontal_damping": 0.02,
        # a motor bearing's wave-spring preload loads every rolling element (Harris's
        # load distribution factor above 1: some load at the top of the bearing too)
        "bearing_load_zone_factor": 2.0,
        # a ball rolls on a band of its surface the contact ellipse's width: 2a = 0.6 mm by
        # Hertz for the 6205's inner-race contact at Q_max ~ 16 N (a* = 3.5, sum rho =
        # 0.33 /mm; Harris), so its defect strikes on 3-5 % of its passes
        "bearing_ball_track_mm": 0.6,
        # unequal balls: the rolling noise and an outer race's impacts modulated at the
        # cage's rate by 4.5 % (calibrated on 97, read at this preset's 12 kHz: its
        # cage-rate lines read 0.18 of the diagnosis's threshold, raw SES; 20 seeds of
        # 10 s at 1797 rpm give a median 0.12 at 4 %, 0.15 at 4.5 %, 0.18 at 5 %, 1.25 at
        # 7 %, each +-0.03 over the seeds: docs/presets.md; 7 %, the depth calibrated
        # before the anchors shared the record's 1 % false-alarm rate, had 16 of the 20
        # seeds called `ball` by their FTF lines alone)
        "bearing_cage_modulation": 0.045,
        # the rotor (6 kg assumed for a 2 hp frame) balanced to G 0.4, aligned to 0.0015 mm,
        # 0.9 N of the motor's 2x line force: record 97's 1x, 2x and 120 Hz velocity lines
        # (0.017, 0.005, 0.029 mm/s; calibrated on 97), on a bench with its mode at 60 Hz
        # (the motor and base, 40 kg assumed)
        **_plant({1: 6.0}, 0.4, 0.0015, 40.0, 60.0, 60.0, 0.9),
        # the flexible coupling to the torque transducer (tens of N/mm laterally, assumed)
        "coupling_stiffness_n_per_mm": 20.0,
        **{f"bearing1b_{k}": v for k, v in (
            ("elements", 8), ("element_diameter_mm", 0.2656 * 25.4),
            ("pitch_diameter_mm", 1.122 * 25.4), ("contact_angle_deg", 0.0))},
        # the healthy machine: rolling noise of both bearings and the sensor's floor
        # (calibrated on 97: 0.070 g)
        "bearing1_wear_n": 0.1, "bearing1b_wear_n": 0.1, "accel_noise_density": 0.004,
        # the fan-end accelerometer on bearing 1b's housing: the drive end's impacts reach
        # it through the motor frame at 0.3 of their force, 0.2 ms later (0.3 m at some
        # 1500 m/s), ringing the fan end's own resonance (assumed 4 kHz)
        "accel2_bearing": "1b", "accel_cross_gain": 0.3, "accel_cross_delay_ms": 0.2,
        "accel2_housing_frequency_hz": 4000.0, "accel2_housing_damping": 0.03,
    }


def _flanks(prefix: str) -> dict[str, float]:
    """Ground industrial flanks and mesh: Ra 0.4 um, 2 um of transmission error, a
    half-backlash of b_c / 2, damping ratio 0.07 (the 0.03 .. 0.1 usually taken)."""
    return {f"{prefix}ra1": 0.4, f"{prefix}ra2": 0.4, f"{prefix}b0": 0.5,
            f"{prefix}zeta": 0.07, f"{prefix}ste_amplitude_um": 2.0}


PRESETS: dict[str, dict[str, float | int | str]] = {
    # The paper's set 4.1 (Ra = 0.8 um, D = 1.1): the schema's defaults.
    "paper": {},
    # Kahraman & Singh's rig in units: the physical defaults (docs/gearbox.md).
    # Its shafts balanced to G 2.5 (a laboratory rig's precision balance; their masses
    # are not published: 2 kg assumed), the couplings aligned to 0.02 mm.
    "kahraman_singh": {"configure_by": "physical",
                       **_plant({1: 2.0, 2: 2.0}, 2.5, 0.02, 100.0, 40.0, 50.0, 0.0)},
    # A single-stage industrial reducer: 30 kW at 1480 rpm (4-pole motor), module 4,
    # 23/67 teeth (hunting), 50 mm face, c_gamma = 20 N/(mm um).
    "industrial": {"configure_by": "physical", **_stage("", 4.0, 23, 67, 50.0, 20.0),
                   **_flanks(""), "bc_um": 100.0, "input_speed_rpm": 1480.0,
                   # a casing of some 50 kg modal mass (of a 200-300 kg housing)
                   "casing_gain_m_s2_per_n": 1.0 / 50.0,
                   "input_torque_nm": 30000.0 / (2 * math.pi * 1480.0 / 60.0),
                   # gears balanced to G 6.3 (ISO 21940-11's grade for gears), the couplings
                   # aligned to 0.03 mm, 250 kg on a rigid foundation (mode 40 Hz, above
                   # 1.25 x 24.7 Hz), a 50 Hz motor with 20 N at 100 Hz (assumed)
                   **_plant({1: _rotor_mass(4.0, 23, 50.0, 9.0),
                             2: _rotor_mass(4.0, 67, 50.0, 9.0)},
                            6.3, 0.03, 250.0, 40.0, 50.0, 20.0)},
    # The PHM 2009 Data Challenge gearbox, spur configuration (phmsociety.org): 32/96 and
    # 48/80 teeth, 30 Hz input, tacho 10 pulses/rev, 66.67 kHz accelerometer, ER-10K
    # bearings. Module, face and load are not published: module 2, 20 mm, 20 N m assumed.
    "phm09_two_stage": {
        "configure_by": "physical", "stages": 2,
        **_stage("", 2.0, 32, 96, 20.0, 20.0), **_stage("stage2_", 2.0, 48, 80, 20.0, 20.0),
        **_flanks(""), **_flanks("stage2_"), "bc_um": 50.0, "stage2_bc_um": 50.0,
        "input_speed_rpm": 1800.0, "input_torque_nm": 20.0,
        "tacho_ppr": 10, "accel_rate_hz": 200000.0 / 3.0,
        # its two accelerometers: the input side's (on bearing 1) and the output side's (on
        # bearing 3, the output shaft's input-side support); cross path and the second
        # housing's resonance assumed as the schema's defaults
        "accel2_bearing": "3",
        # G 6.3 (gears) on its three shafts, 0.03 mm alignment, a 60 Hz motor (the challenge
        # rig ran in the US); 100 kg on a rigid bench, its mode at 45 Hz (1.5 x 30 Hz);
        # masses assumed
        **_plant({1: _rotor_mass(2.0, 32, 20.0, 2.0), 2: _rotor_mass(2.0, 96, 20.0, 2.0)
                  + _rotor_mass(2.0, 48, 20.0, 0.0), 3: _rotor_mass(2.0, 80, 20.0, 2.0)},
                 6.3, 0.03, 100.0, 45.0, 60.0, 5.0),
        **{f"bearing{b}_{k}": v for b in on_shafts(3) for k, v in (
            ("elements", 8), ("element_diameter_mm", 0.3125 * 25.4),
            ("pitch_diameter_mm", 1.319 * 25.4), ("contact_angle_deg", 0.0))}},
    # The Case Western Reserve bearing test stand (../shared/cwru/README.md, docs/presets.md):
    # a 2 hp, 4-pole, 60 Hz Reliance induction motor with no gear mesh, its drive-end
    # bearing SKF 6205-2RS (bearing 1, the default geometry) and fan-end 6203-2RS (1b),
    # loads 0-3 hp at 1797-1730 rpm, 12 kHz accelerometers in g. Calibrated on record 97
    # (the normal baseline) and on the 7-mil records at 0 hp, as docs/validation.md says.
    "cwru_rig": _cwru_rig(),
}


def preset(name: str) -> dict[str, float | int | str]:
    """The parameter values of preset ``name``; ParameterError naming the presets if none."""
    try:
        return dict(PRESETS[name])
    except KeyError:
        raise ParameterError(f"unknown preset {name!r}; presets: "
                             + ", ".join(PRESETS)) from None
