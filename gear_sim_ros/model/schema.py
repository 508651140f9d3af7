"""The one parameter schema: names, units, defaults, ranges and descriptions.

Everything that names a parameter reads it from here: the integrator, the
command line (``--set``), the ROS parameter descriptors, config/gear_sim.yaml
and the parameter table of docs/parameters.md (``gear_sim params --markdown``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any, Literal

from gear_sim_ros.errors import ParameterError
from gear_sim_ros.model.bearings import FAULT_KINDS
from gear_sim_ros.model.bearings import shaft_of as bearing_shaft
from gear_sim_ros.model.faults import check_teeth
from gear_sim_ros.model.gearbox import PAIRS, derive
from gear_sim_ros.model.indicator_names import ISO_GROUP2_RIGID_MM_S, MEANING
from gear_sim_ros.model.presets import PRESETS, preset
from gear_sim_ros.model.shaft_forces import apply_slip
from gear_sim_ros.model.stages import BEARINGS, MAX_STAGES, STAGE_KEYS, stage_key
from gear_sim_ros.model.stages import check as check_stages

Kind = Literal["float", "int", "str", "bool"]
Scope = Literal["model", "gearbox", "faults", "sensor", "numerics", "pacing", "node",
                "diagnostics", "foxglove"]

ParamValue = float | int | str | bool


@dataclass(frozen=True)
class ParamSpec:
    """One parameter: what it is, its unit, default and what values it allows."""

    name: str
    kind: Kind
    default: ParamValue
    description: str
    unit: str = ""
    minimum: float | None = None
    maximum: float | None = None
    choices: tuple[str, ...] = ()
    scope: Scope = "model"
    read_only: bool = False
    derived_in: str = ""    # the configure_by mode in which this value is derived, not set
    text: str = ""          # what a free-text string holds (a str without choices)

    def allowed(self) -> str:
        """Human-readable statement of the allowed values."""
        if self.kind in ("float", "int"):
            unit = f" {self.unit}" if self.unit else ""
            kind = "a number" if self.kind == "float" else "an integer"
            fmt = _fmt if self.kind == "float" else _fmt_int
            return f"{kind} in [{fmt(self.minimum)}, {fmt(self.maximum)}]{unit}"
        if self.kind == "str":
            if not self.choices:
                return self.text or "a file path ('' for none)"
            return "one of " + ", ".join(repr(c) for c in self.choices)
        return "true or false"

    def validate(self, value: Any) -> ParamValue:
        """Return ``value`` converted to this parameter's kind, or raise ParameterError."""
        where = f"parameter '{self.name}' = {value!r}"
        if self.kind == "bool":
            if isinstance(value, bool):
                return value
            if isinstance(value, str) and value.lower() in ("true", "false"):
                return value.lower() == "true"
            raise ParameterError(f"{where}: wrong type, expected {self.allowed()}")
        if self.kind == "str":
            if isinstance(value, str) and not self.choices:
                return value
            if not isinstance(value, str) or value not in self.choices:
                raise ParameterError(f"{where}: expected {self.allowed()}")
            return value
        number = _to_number(value, self.kind, where, self.allowed())
        if not math.isfinite(number):
            raise ParameterError(f"{where}: not a finite number, expected {self.allowed()}")
        assert self.minimum is not None and self.maximum is not None
        if not self.minimum <= number <= self.maximum:
            raise ParameterError(f"{where}: out of range, expected {self.allowed()}")
        return number


def _fmt(x: float | None) -> str:
    return "-inf" if x is None else f"{x:g}"


def _fmt_int(x: float | None) -> str:
    return "-inf" if x is None else str(int(x))


def _to_number(value: Any, kind: Kind, where: str, allowed: str) -> float | int:
    if isinstance(value, bool):
        raise ParameterError(f"{where}: wrong type, expected {allowed}")
    if isinstance(value, str):
        try:
            value = float(value) if kind == "float" else int(value)
        except ValueError:
            raise ParameterError(f"{where}: not a number, expected {allowed}") from None
    if kind == "int":
        if isinstance(value, float) and value.is_integer():
            return int(value)
        if not isinstance(value, int):
            raise ParameterError(f"{where}: wrong type, expected {allowed}")
        return value
    if not isinstance(value, int | float):
        raise ParameterError(f"{where}: wrong type, expected {allowed}")
    return float(value)


def _f(name: str, default: float, lo: float, hi: float, unit: str, text: str,
       scope: Scope = "model", read_only: bool = False, derived_in: str = "") -> ParamSpec:
    return ParamSpec(name, "float", default, text, unit, lo, hi, scope=scope,
                     read_only=read_only, derived_in=derived_in)


def _i(name: str, default: int, lo: int, hi: int, unit: str, text: str,
       scope: Scope = "model", read_only: bool = False) -> ParamSpec:
    return ParamSpec(name, "int", default, text, unit, lo, hi, scope=scope, read_only=read_only)


def _bearing_specs(b: str) -> tuple[ParamSpec, ...]:
    """Bearing b's parameters (b: "1", "1b" ..., stages.BEARINGS): every bearing has the
    same ranges and defaults; a train's bearings past its shafts must stay healthy."""
    shaft = bearing_shaft(b)
    which = (f"shaft {shaft}'s second bearing (its other support)" if b.endswith("b")
             else f"shaft {shaft}'s bearing (its input-side support)")
    return (
        ParamSpec(f"bearing{b}_fault", "str", "none", f"localized fault of {which}: none, "
                  "outer (race), inner (race), ball (a rolling element) or cage",
                  choices=("none", *FAULT_KINDS), scope="faults"),
        _f(f"bearing{b}_impulse_ns", 0.0, 0.0, 100.0, "N s", f"impulse of each impact of "
           f"bearing {b}'s fault (at the centre of the load zone); 0: healthy", "faults"),
        _f(f"bearing{b}_defect_mm", 0.0, 0.0, 20.0, "mm", f"width of bearing {b}'s localized "
           "defect along the rolling direction; each impact then follows from it, the load and "
           "the speed (model/bearings.py defect_impulse) instead of impulse_ns; 0: impulse_ns "
           "sizes it", "faults"),
        _f(f"bearing{b}_defect_angle_deg", 0.0, 0.0, 360.0, "deg", f"where bearing {b}'s "
           "defect sits from the centre of the load zone: an outer-race defect stays there "
           "(0 as CWRU's @6, 90 as @3, 180 as @12), an inner race's or a ball's starts there",
           "faults"),
        _f(f"bearing{b}_wear_n", 0.0, 0.0, 1.0e5, "N", f"distributed wear of {which}: RMS of "
           "the broadband force it adds, at 1000 rpm of its shaft (in proportion to the "
           "speed); 0: unworn", "faults"),
        _i(f"bearing{b}_elements", 9, 3, 100, "", f"rolling elements of {which}", "gearbox",
           read_only=True),
        _f(f"bearing{b}_element_diameter_mm", 7.94004, 0.1, 500.0, "mm", f"bearing {b}'s "
           "rolling element diameter d", "gearbox", read_only=True),
        _f(f"bearing{b}_pitch_diameter_mm", 39.0398, 1.0, 5000.0, "mm", f"bearing {b}'s pitch "
           "diameter D (more than d)", "gearbox", read_only=True),
        _f(f"bearing{b}_contact_angle_deg", 0.0, 0.0, 89.0, "deg", f"bearing {b}'s contact "
           "angle alpha", "gearbox", read_only=True))


def _shaft_specs(k: int) -> tuple[ParamSpec, ...]:
    """Shaft k's rotating sources and its coupling (coupling k sits at shaft k's outer end:
    1 joins the motor to the input shaft, stages + 1 the output shaft to the load)."""
    return (
        _f(f"shaft{k}_balance_grade", 0.0, 0.0, 4000.0, "mm/s", f"ISO 21940-11 balance "
           f"quality grade G of shaft {k}'s rotor (e omega at the speed it was balanced at: "
           "the start's); 0: perfectly balanced", "gearbox"),
        _f(f"shaft{k}_rotor_mass_kg", 10.0, 0.01, 1.0e5, "kg", f"mass of shaft {k} with what "
           "it carries (the grade's unbalance and the bearings' load)", "gearbox"),
        _f(f"shaft{k}_unbalance_gmm", 0.0, 0.0, 1.0e8, "g mm", f"an added unbalance on shaft "
           f"{k} (mass times radius); 0: none", "faults"),
        _f(f"shaft{k}_unbalance_angle_deg", 0.0, 0.0, 360.0, "deg", "its angle on the shaft",
           "faults"),
        _f(f"shaft{k}_bow_um", 0.0, 0.0, 1.0e4, "um", f"bow of shaft {k} (a bent shaft: 1x "
           "with 2x); 0: straight", "faults"),
        _f(f"coupling{k}_offset_mm", 0.0, 0.0, 10.0, "mm", f"parallel misalignment of "
           f"coupling {k} (at shaft {k}'s outer end; only shaft 1's and the output shaft's "
           "have one)", "faults"),
        _f(f"coupling{k}_angle_deg", 0.0, 0.0, 10.0, "deg", f"angular misalignment of "
           f"coupling {k}", "faults"),
    )


_DERIVED = 0.0  # placeholder: the default of a physical member is derived below


SCHEMA: tuple[ParamSpec, ...] = (
    # The model of Eq. 11; defaults are the paper's set 4.1 with Ra = 0.8 um, D = 1.1.
    _f("ra1", 0.8, 0.0, 50.0, "um", "arithmetic mean roughness Ra of gear 1's tooth surface"),
    _f("ra2", 0.8, 0.0, 50.0, "um", "arithmetic mean roughness Ra of gear 2's tooth surface"),
    _f("d1", 1.1, 1.01, 1.99, "", "fractal dimension D of gear 1's tooth surface (1 < D < 2)"),
    _f("d2", 1.1, 1.01, 1.99, "", "fractal dimension D of gear 2's tooth surface (1 < D < 2)"),
    _f("b0", 0.0, 0.0, 5.0, "b_c", "initial half-backlash b0, in units of"
       " the characteristic length b_c"),
    _f("epsilon", 0.1, 0.0, 0.9, "", "mesh stiffness variation k_har/k_hm"),
    _f("zeta", 0.1, 0.0, 2.0, "", "damping ratio c_h/(2 m_e w_n)"),
    _f("fm", 0.2, 0.0, 5.0, "", "mean dimensionless load f_m/(m_e b_c w_n^2); sets "
       "input_torque_nm", derived_in="physical"),
    _f("fah", 0.05, 0.0, 2.0, "", "dimensionless static transmission error amplitude e_r/b_c;"
       " sets ste_amplitude_um", derived_in="physical"),
    _f("omega_h", 0.85, 0.05, 5.0, "", "mesh frequency over natural frequency w_h/w_n; sets "
       "input_speed_rpm", derived_in="physical"),
    _f("ramp_s", 0.0, 0.0, 36000.0, "s", "a live change of speed (omega_h, input_speed_rpm) or "
       "load (fm, input_torque_nm) ramps linearly over this much simulated time; 0 steps it"),
    # The gearbox around the pair (gear_sim_ros/model/gearbox.py). Defaults: the test rig of
    # Kahraman & Singh 1991 as open implementations use it (docs/gearbox.md).
    ParamSpec("preset", "str", "paper", "a named gearbox (gear_sim_ros/model/presets.py, "
              "docs/presets.md) whose values apply under every other parameter given at start",
              choices=tuple(PRESETS), scope="gearbox", read_only=True),
    _i("stages", 1, 0, MAX_STAGES, "", "parallel-axis stages in series (gear_sim_ros/model/"
       "stages.py): stage 1 is teeth1/teeth2 ..., stage s > 1 has stage<s>_<name>; each "
       "stage's speed and torque follow from the stage before through its tooth ratio; 0: a "
       "machine without a mesh (shaft 1 on its two bearings, as a motor is)",
       "gearbox", read_only=True),
    ParamSpec("configure_by", "str", "dimensionless",
              "which member of each coupled pair holds when the gearbox changes, and where f_n "
              "comes from: dimensionless (omega_h, fm, fah and natural_frequency_hz as given) "
              "or physical (input_speed_rpm, input_torque_nm, ste_amplitude_um; f_n from "
              "mesh_stiffness_n_per_m and the inertias)",
              choices=("dimensionless", "physical"), scope="gearbox", read_only=True),
    _i("teeth1", 16, 6, 1000, "", "tooth count z1 of gear 1 (input, driving)", "gearbox",
       read_only=True),
    _i("teeth2", 16, 6, 1000, "", "tooth count z2 of gear 2 (output)", "gearbox",
       read_only=True),
    _f("base_radius1_m", 0.05, 1e-3, 2.0, "m", "base circle radius r_b1 of gear 1", "gearbox",
       read_only=True),
    _f("base_radius2_m", 0.05, 1e-3, 2.0, "m", "base circle radius r_b2 of gear 2 (r_b1/r_b2 "
       "= z1/z2)", "gearbox", read_only=True),
    _f("inertia1_kgm2", 0.00115, 1e-8, 1e4, "kg m^2", "polar moment of inertia I1 of gear 1 "
       "(configure_by physical)", "gearbox", read_only=True),
    _f("inertia2_kgm2", 0.00115, 1e-8, 1e4, "kg m^2", "polar moment of inertia I2 of gear 2 "
       "(configure_by physical)", "gearbox", read_only=True),
    _f("mesh_stiffness_n_per_m", 3.8e8, 1e5, 1e11, "N/m", "mean mesh stiffness k_hm (its "
       "variation is epsilon)", "gearbox", read_only=True),
    _f("input_speed_rpm", _DERIVED, 0.0, 1e7, "rpm", "speed n1 of the input shaft (gear 1); "
       "sets omega_h = z1 (2 pi n1/60)/w_n", "gearbox", derived_in="dimensionless"),
    _f("input_torque_nm", _DERIVED, 0.0, 1e13, "N m", "input torque T1; sets fm = (T1/r_b1)/"
       "(k_hm b_c)", "gearbox", derived_in="dimensionless"),
    _f("ste_amplitude_um", _DERIVED, 0.0, 1e7, "um", "static transmission error amplitude e_r;"
       " sets fah = e_r/b_c", "gearbox", derived_in="dimensionless"),
    # How the W-M roughness and the dead zone are realised (MODEL.md section 4).
    _f("lambda_wm", 1.5, 1.05, 3.0, "", "W-M characteristic scale coefficient lambda",
       scope="numerics"),
    ParamSpec("wm_terms", "int", 12, "number of W-M terms, k = wm_first_k .. wm_first_k+wm_terms-1",
              "", 1, 30, scope="numerics"),
    ParamSpec("wm_first_k", "int", 1, "first index k of the W-M sum: 1 is the reading the "
              "paper's published values support (docs/reproduction.md), 0 is Eq. 5 as printed",
              "", 0, 10, scope="numerics"),
    ParamSpec("wm_scaling", "str", "ra_over_rad",
              "height of each W-M series: ra_over_rad (Eq. 7, xi = Ra/RaD(D): Ra fixes the "
              "mean deviation) or ra (xi = Ra, not divided by RaD(D): the height grows with D)",
              choices=("ra_over_rad", "ra"), scope="numerics"),
    _f("bc_um", 1000.0, 0.1, 1.0e6, "um",
       "characteristic length b_c in micrometres: Ra enters Eq. 9 as Ra/bc_um", scope="numerics"),
    ParamSpec("backlash_model", "str", "double_flank",
              "how f'_h treats b'_h < 0: double_flank (each flank a unilateral spring), "
              "clamp (b'_h floored at 0) or branch_order (the if/else order of Eq. 4)",
              choices=("double_flank", "clamp", "branch_order"), scope="numerics"),
    ParamSpec("wm_argument", "str", "position",
              "what the W-M series runs along: position (each gear's rotation angle, so the "
              "surface passes faster at higher speed and repeats once per revolution) or time "
              "(the paper's reading: nominal time tau, whatever the speed)",
              choices=("position", "time"), scope="numerics"),
    _f("wm_reference_omega_h", 0.85, 0.05, 5.0, "", "omega_h at which the position reading "
       "passes the surface as fast as the time reading (the paper's sets run at 0.85)",
       scope="numerics"),
    _f("max_step_tau", 0.02, 1e-4, 0.2, "tau", "largest internal RK4 step in nominal time",
       scope="numerics"),
    # Localized tooth faults, live (gear_sim_ros/model/faults.py); severity 0 is healthy.
    *(spec_ for g in (1, 2) for spec_ in (
        _i(f"crack{g}_tooth", 0, 0, 999, "", f"tooth of gear {g} with a root crack "
           f"(0 .. teeth{g}-1; tooth 0 meshes in the first cycle)", "faults"),
        _f(f"crack{g}_severity", 0.0, 0.0, 1.0, "", "fraction of that tooth's mesh stiffness "
           "lost at mid-cycle by the crack; 0: healthy", "faults"),
        _i(f"chip{g}_tooth", 0, 0, 999, "", f"tooth of gear {g} that is chipped or missing",
           "faults"),
        _f(f"chip{g}_fraction", 0.0, 0.0, 1.0, "", "fraction of that tooth's mesh cycle over "
           "which it carries no load (1: a missing tooth); 0: healthy", "faults"),
        _i(f"spall{g}_tooth", 0, 0, 999, "", f"tooth of gear {g} with a spall (pitting)",
           "faults"),
        _f(f"spall{g}_depth_um", 0.0, 0.0, 1000.0, "um", "depth of the spall: a profile "
           "deviation on that tooth's flank; 0: healthy", "faults"),
        _f(f"spall{g}_width", 0.3, 0.05, 1.0, "", "fraction of the tooth's mesh cycle the "
           "spall spans", "faults"))),
    # Rolling-element bearings, two per shaft (gear_sim_ros/model/bearings.py): geometry at
    # start (default SKF 6205-2RS, the CWRU data set's drive-end bearing), a localized fault live.
    *(spec_ for b in BEARINGS for spec_ in _bearing_specs(b)),
    _f("bearing_slip", 0.015, 0.0, 0.1, "", "random slip: standard deviation of each "
       "impact's interval, as a fraction of its period (1-2 % in real bearings)", "sensor",
       read_only=True),
    _f("bearing_impact_scatter", 0.0, 0.0, 1.5, "", "pass-to-pass spread of each "
       "impact's strength: the standard deviation of its logarithm (log-normal, mean kept), "
       "as the element's load, speed and entry into the defect vary from pass to pass; "
       "0: every impact alike", "sensor", read_only=True),
    _f("bearing_cage_modulation", 0.0, 0.0, 1.0, "", "depth of the modulation at each "
       "bearing's cage rate (FTF) of its rolling noise and of its outer-race impacts: unequal "
       "rolling elements, the larger carrying more of the load each time the cage brings it "
       "round; the rolling noise keeps its RMS; 0: equal elements", "sensor", read_only=True),
    _f("bearing_housing_frequency_hz", 4000.0, 100.0, 1.0e5, "Hz", "resonance of the bearing "
       "housing that the impacts ring, before the casing path", "sensor", read_only=True),
    _f("bearing_housing_damping", 0.03, 1e-3, 1.0, "", "damping ratio of that resonance",
       "sensor", read_only=True),
    _f("bearing_housing_horizontal_gain", 0.0, 0.0, 20.0, "", "the housing's horizontal "
       "mode as the first sensor sees it, per newton of horizontal impact, relative to the "
       "vertical mode's: an impact's force splits along its direction (the defect's angle "
       "from the load zone's centre), the vertical part ringing bearing_housing_frequency_hz, "
       "the horizontal part this mode; 0: every impact rings the one vertical mode whatever "
       "its direction", "sensor", read_only=True),
    _f("bearing_housing_horizontal_frequency_hz", 4000.0, 100.0, 1.0e5, "Hz", "resonance of "
       "the housing's horizontal mode", "sensor", read_only=True),
    _f("bearing_housing_horizontal_damping", 0.03, 1e-3, 1.0, "", "damping ratio of that "
       "resonance", "sensor", read_only=True),
    _f("bearing_ball_track_mm", 0.0, 0.0, 50.0, "mm", "width of the band of a ball's "
       "surface that rolls on the races: a ball defect strikes on a share (w + band) / "
       "(pi d) of its passes, its spin axis wandering; 0: on every pass", "gearbox",
       read_only=True),
    _f("bearing_load_zone_factor", 0.5, 0.5, 10.0, "", "load distribution factor epsilon "
       "(Harris): 0.5 half of each bearing loaded (zero clearance), more with a preload",
       "gearbox", read_only=True),
    # The shaft-rate sources (gear_sim_ros/model/shaft_forces.py) and the low-frequency path
    # that carries them (gear_sim_ros/model/foundation.py); all off by default.
    *(spec_ for k in range(1, MAX_STAGES + 2) for spec_ in _shaft_specs(k)),
    *(_f(f"bearing{b}_looseness", 0.0, 0.0, 1.0, "", f"mechanical looseness of bearing {b}'s "
         "housing or foot: 0 none .. 1 severe (a clipped, rattling load: harmonics to 10x and "
         "half orders)", "faults") for b in BEARINGS),
    _f("coupling_stiffness_n_per_mm", 1000.0, 1.0, 1.0e7, "N/mm", "lateral stiffness of the "
       "couplings: the force per mm of misalignment they pass to the shafts", "gearbox"),
    _f("coupling_span_mm", 100.0, 1.0, 1.0e4, "mm", "distance between a coupling's flex "
       "planes, over which an angular misalignment acts as an offset", "gearbox"),
    _f("motor_line_frequency_hz", 50.0, 1.0, 400.0, "Hz", "supply frequency of the driving "
       "induction motor (50 or 60 on the mains; its poles follow from the speed)", "gearbox"),
    _f("motor_magnetic_force_n", 0.0, 0.0, 1.0e6, "N", "the motor's electromagnetic force at "
       "twice the line frequency, reaching the input shaft; 0: the motor is not modelled",
       "gearbox"),
    _i("motor_poles", 0, 0, 64, "", "poles of the induction motor (even); 0: the fewest "
       "whose synchronous speed is above the input speed", "gearbox", read_only=True),
    _f("motor_rated_slip", 0.0, 0.0, 0.5, "", "the motor's slip at its rated torque (0.02 .. "
       "0.05 for induction motors): the input speed then falls with the load, T = T_rated s / "
       "s_rated (configure_by physical); 0: the speed as set, whatever the load", "gearbox"),
    _f("motor_rated_torque_nm", 100.0, 1e-3, 1e9, "N m", "the motor's rated torque, at "
       "motor_rated_slip", "gearbox"),
    _i("motor_broken_bars", 0, 0, 100, "", "broken rotor bars of the motor: each adds a 1x "
       "magnetic asymmetry with sidebands at the pole-pass frequency (needs "
       "motor_magnetic_force_n); 0: healthy", "faults"),
    _f("machine_mass_kg", 250.0, 0.1, 1.0e7, "kg", "mass of the machine on its foundation: "
       "the rigid-body mode's mass, 1/accelerance of the shaft forces above it", "sensor"),
    _f("foundation_frequency_hz", 40.0, 0.5, 2000.0, "Hz", "the machine's rigid-body mode on "
       "its foundation in the sensor's direction (ISO 20816: rigid when 25 % above the "
       "running speed, flexible below)", "sensor", read_only=True),
    _f("foundation_damping", 0.1, 1e-3, 1.0, "", "damping ratio of that mode", "sensor",
       read_only=True),
    # The casing accelerometer and the tachometer (gear_sim_ros/model/sensor.py).
    _f("accel_rate_hz", 51200.0, 1000.0, 1.0e6, "Hz", "sample rate of the casing accelerometer"
       " (gear/acceleration)", "sensor", read_only=True),
    _f("casing_frequency_hz", 2500.0, 10.0, 1.0e5, "Hz", "natural frequency of the casing mode "
       "between the mesh and the accelerometer", "sensor", read_only=True),
    _f("casing_damping", 0.05, 1e-3, 1.0, "", "damping ratio of the casing mode", "sensor",
       read_only=True),
    _f("casing_gain_m_s2_per_n", 0.05, 0.0, 1.0e3, "m/s^2/N", "casing accelerance above its "
       "mode, 1/(modal mass): acceleration per newton of mesh force", "sensor"),
    _f("accel_mount_frequency_hz", 30000.0, 100.0, 1.0e6, "Hz", "mounted resonance of the "
       "accelerometer", "sensor", read_only=True),
    _f("accel_mount_damping", 0.03, 1e-3, 1.0, "", "damping ratio of the mounted resonance",
       "sensor", read_only=True),
    _f("accel_lowpass_hz", 20000.0, 10.0, 5.0e5, "Hz", "anti-alias low-pass cut-off (4th-order "
       "Butterworth), below accel_rate_hz/2", "sensor", read_only=True),
    _f("accel_noise_density", 1e-3, 0.0, 100.0, "m/s^2/sqrt(Hz)", "white noise density of the "
       "sensor and its electronics (1e-3 is about 100 ug/sqrt(Hz))", "sensor"),
    _f("accel_sensitivity_mv_per_g", 100.0, 0.01, 1.0e5, "mV/g", "accelerometer sensitivity "
       "(sets the ADC's view of the signal)", "sensor"),
    _i("accel_adc_bits", 0, 0, 32, "bits", "ADC resolution over +-accel_adc_range_v; 0: no "
       "quantisation or clipping", "sensor"),
    _f("accel_adc_range_v", 5.0, 0.01, 100.0, "V", "ADC full scale, +- this many volts",
       "sensor"),
    # A second accelerometer, gear/acceleration2 (model/bearings.py BearingPath): the first
    # then sits on bearing 1's housing, the second on accel2_bearing's.
    ParamSpec("accel2_bearing", "str", "none", "the bearing whose housing carries a second "
              "accelerometer (gear/acceleration2; the first then sits on bearing 1's): its "
              "impacts reach it whole, the other bearings' by accel_cross_gain; none: one "
              "sensor", choices=("none", *BEARINGS), scope="sensor", read_only=True),
    _f("accel_cross_gain", 0.3, 0.0, 1.0, "", "share of a bearing's force that reaches a "
       "sensor on another bearing's housing (with two sensors)", "sensor", read_only=True),
    _f("accel_cross_delay_ms", 0.2, 0.0, 50.0, "ms", "how much later it arrives there (the "
       "path through the casing)", "sensor", read_only=True),
    _f("accel2_housing_frequency_hz", 4000.0, 100.0, 1.0e5, "Hz", "resonance of the housing "
       "the second sensor sits on, that the impacts ring on their way to it", "sensor",
       read_only=True),
    _f("accel2_housing_damping", 0.03, 1e-3, 1.0, "", "damping ratio of that resonance",
       "sensor", read_only=True),
    _i("noise_seed", 1, 0, 2 ** 31 - 1, "", "seed of the sensor noise (the same seed gives the "
       "same noise, live and offline, however the run is cut into blocks)", "sensor",
       read_only=True),
    _i("tacho_ppr", 1, 1, 10000, "pulses/rev", "tachometer pulses per revolution", "sensor",
       read_only=True),
    _i("tacho_shaft", 1, 1, MAX_STAGES + 1, "", "shaft the tachometer reads: 1 (input), 2 "
       "(stage 1's output) .. stages + 1 (the train's output)",
       "sensor", read_only=True),
    # Physical time scale and output sampling.
    _f("natural_frequency_hz", 1000.0, 1.0, 1.0e5, "Hz",
       "natural frequency f_n = w_n/(2 pi); tau = 2 pi f_n t", scope="pacing", read_only=True,
       derived_in="physical"),
    _f("sample_rate_hz", 20000.0, 10.0, 1.0e6, "Hz", "output sample rate",
       scope="pacing", read_only=True),
    # Node-only settings.
    _f("publish_rate_hz", 50.0, 1.0, 1000.0, "Hz", "blocks published per second",
       scope="node", read_only=True),
    _f("plot_rate_hz", 1000.0, 0.0, 100000.0, "Hz", "rate of the stamped, anti-aliased "
       "streams gear/plot/signals and gear/plot/acceleration (one message per sample, for "
       "plotting tools); at most half sample_rate_hz and accel_rate_hz; 0: off",
       scope="node", read_only=True),
    _f("live_view_rate_hz", 10.0, 0.0, 30.0, "Hz", "messages per wall-clock second of the "
       "live view's streams: scope views of the last input-shaft revolution "
       "(gear/scope/acceleration, gear/scope/dte, gear/scope/mesh_force) and the slow "
       "quantities (gear/plot/summary); 0: off", scope="node", read_only=True),
    _f("real_time_factor", 1.0, 0.0, 1000.0, "",
       "simulated seconds per wall-clock second; 0 runs as fast as possible", scope="node"),
    ParamSpec("scenario_file", "str", "", "a scenario (YAML timeline of steps and ramps, "
              "gear_sim_ros/model/scenario.py) that gear_node runs from its start",
              scope="node", read_only=True),
    ParamSpec("scenario_running", "bool", True, "false pauses the scenario's clock (the "
              "gearbox runs on at the values in force); true resumes it", scope="node"),
    ParamSpec("publish_clock", "bool", True, "publish the simulation time on /clock once per block",
              scope="node", read_only=True),
    # diagnostics_node.
    ParamSpec("window_samples", "int", 16384, "samples in the rolling analysis window (FFT length)",
              "samples", 256, 1 << 20, scope="diagnostics"),
    _f("update_rate_hz", 10.0, 0.1, 100.0, "Hz", "spectrum, Poincare map and status updates",
       scope="diagnostics", read_only=True),
    ParamSpec("poincare_points", "int", 256, "latest Poincare points published on gear/poincare",
              "points", 8, 100000, scope="diagnostics"),
    _f("mesh_phase", 0.0, 0.0, 6.283185307179586, "rad",
       "mesh phase W tau (mod 2 pi) at which the Poincare section is taken", scope="diagnostics"),
    # Condition indicators (gear_sim_ros/analysis/condition.py), diagnostics_node and
    # `gear_sim indicators`.
    ParamSpec("indicator_signal", "str", "acceleration", "signal the condition indicators "
              "analyse: acceleration (gear/acceleration, the casing accelerometer) or p "
              "(gear/p, the dynamic transmission error)", choices=("acceleration", "p"),
              scope="diagnostics", read_only=True),
    _i("tsa_points", 1024, 64, 65536, "points/rev", "points per revolution of each shaft's "
       "synchronous average (more than twice the gear's tooth count)", "diagnostics",
       read_only=True),
    _i("tsa_revolutions", 10, 1, 100000, "rev", "revolutions averaged into each synchronous "
       "average: one indicator window", "diagnostics", read_only=True),
    _i("tsa_shaft_orders", 3, 0, 1000, "", "the shaft's own orders 1..this in the regular and "
       "harmonic signals", "diagnostics", read_only=True),
    _i("tsa_sidebands", 1, 0, 100, "", "sidebands of each mesh harmonic in the regular signal "
       "(removed from the difference signal, kept in the residual)", "diagnostics",
       read_only=True),
    _i("ser_sidebands", 6, 1, 100, "", "sidebands on each side of the first mesh harmonic in "
       "SER, and the half-width (in orders) of NB4's and the envelope spectrum's band",
       "diagnostics", read_only=True),
    _f("envelope_band_low_hz", 2000.0, 0.0, 1.0e6, "Hz", "low edge of the band whose squared "
       "envelope spectrum gives the bearing indicators (bpfo, bpfi, bsf, ftf)",
       scope="diagnostics", read_only=True),
    _f("envelope_band_high_hz", 10000.0, 1.0, 1.0e6, "Hz", "high edge of that band (at most "
       "half the signal's sample rate)", scope="diagnostics", read_only=True),
    # ISO 20816-3's zones of the velocity RMS (velocity_rms_mm_s): the defaults are its table
    # for group 2 machines (15-300 kW) on a rigid foundation (ISO_GROUP2_FLEXIBLE_MM_S: on
    # a flexible one)
    _f("iso_zone_ab_mm_s", ISO_GROUP2_RIGID_MM_S[0], 0.01, 1000.0, "mm/s", "ISO 20816-3 "
       "boundary of zones A (newly commissioned) and B (unrestricted long-term operation)",
       scope="diagnostics"),
    _f("iso_zone_bc_mm_s", ISO_GROUP2_RIGID_MM_S[1], 0.01, 1000.0, "mm/s", "boundary of zones "
       "B and C (restricted operation)", scope="diagnostics"),
    _f("iso_zone_cd_mm_s", ISO_GROUP2_RIGID_MM_S[2], 0.01, 1000.0, "mm/s", "boundary of zones "
       "C and D (damage likely)", scope="diagnostics"),
    _f("indicator_baseline_s", 20.0, 0.0, 1.0e7, "s", "the first this many seconds of windows "
       "are the healthy baseline: NA4's and NB4's ensemble and the derived thresholds' statistics",
       scope="diagnostics", read_only=True),
    _f("indicator_warn_sigma", 5.0, 0.1, 1000.0, "sd", "derived WARN threshold of each "
       "indicator: baseline mean + this many baseline standard deviations", scope="diagnostics"),
    _f("indicator_error_sigma", 10.0, 0.1, 1000.0, "sd", "derived ERROR threshold: baseline "
       "mean + this many standard deviations", scope="diagnostics"),
    *(_f(f"{name}_{level}", 0.0, 0.0, 1.0e300, "", f"{level.upper()} when {name} ({meaning}) "
         f"reaches this; 0: derived from the baseline", scope="diagnostics")
      for name, meaning in MEANING.items() for level in ("warn", "error")),
)

FOXGLOVE = (
    ParamSpec("address", "str", "127.0.0.1", "address the Foxglove WebSocket server binds to: "
              "127.0.0.1 serves this machine only; 0.0.0.0 or a LAN address lets anyone who can "
              "reach it read every forwarded topic and set gear_node's parameters (no "
              "authentication)", scope="foxglove", read_only=True,
              text="an IP address or host name"),
    _i("port", 8765, 0, 65535, "", "TCP port of the Foxglove WebSocket server; 0 picks a free "
       "port and logs it", "foxglove", read_only=True),
    ParamSpec("topics", "str", "", "topics to forward besides the package's own, comma-separated "
              "(relative names resolve in the node's namespace)", scope="foxglove",
              read_only=True, text="comma-separated topic names ('' for none)"),
    ParamSpec("topic_pattern", "str", "", "also forward every topic whose full name matches this "
              "regular expression (e.g. /box[0-9]+/gear/.*)", scope="foxglove", read_only=True,
              text="a Python regular expression ('' for none)"),
    ParamSpec("parameter_node", "str", "gear_node", "the node whose parameters Foxglove's "
              "Parameters panel reads and sets, named '<node>.<parameter>' there (relative names "
              "resolve in the node's namespace)", scope="foxglove", read_only=True,
              text="a node name"),
)
SCHEMA = (*SCHEMA, *FOXGLOVE)

NODE_SCOPES: dict[str, tuple[Scope, ...]] = {
    "gear_node": ("model", "gearbox", "faults", "sensor", "numerics", "pacing", "node"),
    "diagnostics_node": ("diagnostics",),
    "foxglove_node": ("foxglove",),
}

SPECS: dict[str, ParamSpec] = {spec.name: spec for spec in SCHEMA}


def _derived_defaults(schema: tuple[ParamSpec, ...]) -> tuple[ParamSpec, ...]:
    """The physical members of the coupled pairs default to what the other defaults give."""
    from dataclasses import replace

    values = {s.name: s.default for s in schema}
    derive(values, set(), {d: _range(schema, d) for d, _ in PAIRS})
    return tuple(replace(s, default=float(values[s.name])) if s.default is _DERIVED else s
                 for s in schema)


def _range(schema: tuple[ParamSpec, ...], name: str) -> tuple[float, float]:
    s = next(x for x in schema if x.name == name)
    assert s.minimum is not None and s.maximum is not None
    return float(s.minimum), float(s.maximum)


def _stage_specs(schema: tuple[ParamSpec, ...]) -> tuple[ParamSpec, ...]:
    """Stage 2 .. MAX_STAGES's own parameters: stage 1's specs under stage<s>_<name>.

    A later stage's static transmission error is given in micrometres in both modes (its
    speed and torque come from the stage before, so no dimensionless member holds)."""
    from dataclasses import replace

    by_name = {s.name: s for s in schema}
    out = []
    for st in range(2, MAX_STAGES + 1):
        for name in STAGE_KEYS:
            base = by_name[name]
            out.append(replace(base, name=stage_key(st, name),
                               description=f"stage {st}: {base.description}",
                               derived_in="" if name == "ste_amplitude_um" else base.derived_in))
    return tuple(out)


SCHEMA = _derived_defaults(SCHEMA)
_CORE = SCHEMA[:len(SCHEMA) - len(FOXGLOVE)]
SCHEMA = (*_CORE, *_stage_specs(_CORE), *SCHEMA[len(_CORE):])
SPECS = {spec.name: spec for spec in SCHEMA}
RANGES = {d: _range(SCHEMA, d) for d, _ in PAIRS}


def spec(name: str) -> ParamSpec:
    """The spec of ``name``; ParameterError naming the known parameters nearest it (all
    of them in one line would bury those) if there is none."""
    try:
        return SPECS[name]
    except KeyError:
        near = similar_names(name)
        hint = f"did you mean {', '.join(near)}?" if near else "no parameter is named like it;"
        raise ParameterError(f"unknown parameter '{name}'; {hint} `gear_sim params` lists "
                             f"all {len(SPECS)} with their ranges") from None


def similar_names(name: str, limit: int = 6) -> list[str]:
    """The known parameters nearest ``name``: those that spell it closely (difflib), then
    those that hold it whole ('seed' -> noise_seed)."""
    import difflib

    close = difflib.get_close_matches(name, SPECS, n=limit, cutoff=0.7)
    key = name.lower()
    holding = [n for n in SPECS if len(key) >= 3 and key in n and n not in close]
    return (close + holding)[:limit]


def defaults(scopes: Iterable[Scope] | None = None) -> dict[str, ParamValue]:
    """The default value of every parameter (of the given scopes, if named)."""
    wanted: set[str] | None = set(scopes) if scopes is not None else None
    return {s.name: s.default for s in SCHEMA if wanted is None or s.scope in wanted}


def with_preset(overrides: Mapping[str, Any]) -> dict[str, Any]:
    """``overrides`` with the values of the preset they name (if any) under them, as if
    given with them: what a preset means at start."""
    if "preset" not in overrides:
        return dict(overrides)
    named = spec("preset").validate(overrides["preset"])
    return {**preset(str(named)), **overrides}


def resolve(overrides: Mapping[str, Any] | None = None,
            base: Mapping[str, ParamValue] | None = None) -> dict[str, ParamValue]:
    """Defaults (or ``base``) updated with validated ``overrides``; raises ParameterError.

    The coupled pairs of the gearbox (gear_sim_ros/model/gearbox.py) are kept
    consistent: the member not given follows the one given.
    """
    values = dict(base) if base is not None else defaults()
    if base is None and overrides:
        overrides = with_preset(overrides)
    for name, value in (overrides or {}).items():
        values[name] = spec(name).validate(value)
    derive(values, apply_slip(values, set(overrides or {})), RANGES)
    check_teeth(values)
    check_stages(values, RANGES)
    return values


def parse_assignment(text: str) -> tuple[str, ParamValue]:
    """Parse ``NAME=VALUE`` from the command line into a validated pair."""
    name, sep, raw = text.partition("=")
    name = name.strip()
    if not sep or not name:
        raise ParameterError(f"expected NAME=VALUE, got {text!r}")
    return name, spec(name).validate(raw.strip())
