"""Gear trains of 1 to 3 parallel-axis stages in series (``stages``).

Each stage is the paper's pair on rigid shafts: its own teeth, roughness, damping,
stiffness variation, backlash, faults and casing path, with the single degree of freedom
of Eq. 11. Stages are coupled by kinematics and by load only:

    shaft 1 = stage 1's gear 1 (input), shaft s+1 = stage s's gear 2 = stage s+1's gear 1
    n_{s+1} = n_s z1_s / z2_s        speed of stage s+1's input shaft      [rpm]
    T_{s+1} = T_s z2_s / z1_s        torque it carries (no losses)          [N m]

so a speed or load ramp of stage 1 is the same ramp, scaled, in every stage. Stage 1's
parameters are today's names (``teeth1``, ``ra1``, ``crack2_severity`` ...); stage s > 1
has the ones that make a stage (STAGE_KEYS) as ``stage<s>_<name>``, with stage 1's
range and default. What a stage cannot have on its own (the time grid, the sensor
itself, the numerics) is the train's. Bearings are modelled on shafts 1 and 2.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from gear_sim_ros.errors import ParameterError
from gear_sim_ros.model import bearings, shaft_forces
from gear_sim_ros.model.faults import KINDS, active, check_teeth, fault_names
from gear_sim_ros.model.gearbox import derive

MAX_STAGES = 3
# What each stage has of its own; speed and torque follow from the stage before.
STAGE_KEYS = ("teeth1", "teeth2", "ra1", "ra2", "d1", "d2", "b0", "epsilon", "zeta",
              "base_radius1_m", "base_radius2_m", "inertia1_kgm2", "inertia2_kgm2",
              "mesh_stiffness_n_per_m", "ste_amplitude_um", "bc_um", "natural_frequency_hz",
              *fault_names(1), *fault_names(2),
              "casing_frequency_hz", "casing_damping", "casing_gain_m_s2_per_n")
# Fixed for a stage's life (the time grid, the gearbox): refused on a running integrator.
FIXED_KEYS = ("teeth1", "teeth2", "natural_frequency_hz", "base_radius1_m", "base_radius2_m",
              "inertia1_kgm2", "inertia2_kgm2", "mesh_stiffness_n_per_m",
              "casing_frequency_hz", "casing_damping")
# Every bearing of the largest train: shaft k's two supports, k and kb.
BEARINGS = bearings.on_shafts(MAX_STAGES + 1)


def stage_key(stage: int, name: str) -> str:
    """The parameter that holds ``name`` for ``stage`` (stage 1: the name itself)."""
    return name if stage == 1 else f"stage{stage}_{name}"


def count(values: Mapping[str, Any]) -> int:
    return int(values.get("stages", 1))


def teeth(values: Mapping[str, Any]) -> list[tuple[int, int]]:
    """(z1, z2) of every stage."""
    return [(int(values[stage_key(s, "teeth1")]), int(values[stage_key(s, "teeth2")]))
            for s in range(1, count(values) + 1)]


def shaft_speed_ratios(values: Mapping[str, Any]) -> list[float]:
    """Each shaft's speed over the input shaft's: 1, z1_1/z2_1, ... (stages + 1 shafts)."""
    ratios = [1.0]
    for z1, z2 in teeth(values):
        ratios.append(ratios[-1] * z1 / z2)
    return ratios


def meshes_hz(values: Mapping[str, Any]) -> list[tuple[float, tuple[float, float]]]:
    """Each stage's (mesh frequency, (its driving shaft's, its driven shaft's turning
    frequency)) in Hz, at the input speed in ``values``."""
    ratios = shaft_speed_ratios(values)
    input_hz = float(values["input_speed_rpm"]) / 60.0
    return [(z1 * input_hz * ratios[s], (input_hz * ratios[s], input_hz * ratios[s + 1]))
            for s, (z1, _) in enumerate(teeth(values))]


def gears(values: Mapping[str, Any]) -> list[dict[str, int]]:
    """Every gear: its stage, its place in the stage (1 driving, 2 driven), its shaft and
    tooth count."""
    out = []
    for s, (z1, z2) in enumerate(teeth(values), start=1):
        out.append({"stage": s, "gear": 1, "shaft": s, "teeth": z1})
        out.append({"stage": s, "gear": 2, "shaft": s + 1, "teeth": z2})
    return out


def stage_values(values: Mapping[str, Any], stage: int,
                 ranges: Mapping[str, tuple[float, float]]) -> dict[str, Any]:
    """The resolved parameters of one stage as a single-stage gearbox (``stages`` = 1).

    Stage 1 is ``values`` itself. Stage s > 1 takes its STAGE_KEYS from ``stage<s>_*``,
    its speed and torque from stage s-1's output shaft, and everything else from the
    train. ParameterError (naming the stage) if that stage does not work out."""
    if stage == 1:
        return dict(values)
    prev = stage_values(values, stage - 1, ranges)
    out = {k: v for k, v in values.items() if not k.startswith("stage")}
    # its bearings: the train's on its output shaft, as a single pair's shaft 2's
    for b in BEARINGS:
        out.update({f"bearing{b}_{k}": v for k, v in bearings.HEALTHY.items()})
    for local, own in zip(bearings.on_shaft(2), bearings.on_shaft(stage + 1), strict=True):
        out.update({f"bearing{local}_{k}": values[f"bearing{own}_{k}"] for k in bearings.KEYS})
    # its shaft-rate sources: the train's output shaft s+1's, as a single pair's shaft 2's
    # (its input shaft s is the stage before's)
    for lk, src in ((1, 0), (2, stage + 1)):
        for key in shaft_forces.SHAFT_SOURCE_KEYS:
            out[f"shaft{lk}_{key}"] = (values[f"shaft{src}_{key}"] if src
                                          else shaft_forces.HEALTHY_SHAFT[key])
        for key in shaft_forces.COUPLING_KEYS:
            out[f"coupling{lk}_{key}"] = (values[f"coupling{src}_{key}"] if src
                                             else 0.0)
        for lb, ob in zip(bearings.on_shaft(lk), bearings.on_shaft(src or 1), strict=True):
            out[f"bearing{lb}_looseness"] = values[f"bearing{ob}_looseness"] if src else 0.0
    for k in range(3, MAX_STAGES + 2):
        out.update({f"shaft{k}_{key}": shaft_forces.HEALTHY_SHAFT[key]
                    for key in shaft_forces.SHAFT_SOURCE_KEYS})
        out.update({f"coupling{k}_{key}": 0.0 for key in shaft_forces.COUPLING_KEYS})
        out.update({f"bearing{b}_looseness": 0.0 for b in bearings.on_shaft(k)})
    out["motor_broken_bars"] = 0       # the motor drives stage 1
    second = str(values["accel2_bearing"])
    if second != "none":   # by this stage's own names; on another shaft: all across the casing
        own_names = dict(zip(bearings.on_shaft(stage + 1), bearings.on_shaft(2), strict=True))
        out["accel2_bearing"] = own_names.get(second, "1b")
    out["stages"] = 1
    for name in STAGE_KEYS:
        out[name] = values[stage_key(stage, name)]
    ratio = int(prev["teeth1"]) / int(prev["teeth2"])
    out["input_speed_rpm"] = float(prev["input_speed_rpm"]) * ratio
    out["input_torque_nm"] = float(prev["input_torque_nm"]) / ratio
    # The tacho is computed on this stage when it reads this stage's output shaft.
    out["tacho_shaft"] = 2 if int(values["tacho_shaft"]) == stage + 1 else 1
    try:
        derive(out, {"input_speed_rpm", "input_torque_nm", "ste_amplitude_um"}, ranges)
        check_teeth(out)
    except ParameterError as err:
        raise ParameterError(
            f"stage {stage} (its parameters are stage{stage}_<name>; its speed and torque "
            f"follow from stage {stage - 1}'s through the tooth ratio): {err}") from None
    return out


def check(values: Mapping[str, Any], ranges: Mapping[str, tuple[float, float]]) -> None:
    """Every stage works out, and the tachometer and the bearing faults are on shafts the
    train has."""
    n = count(values)
    shafts = n + 1
    if n == 0 and active(values):
        f = active(values)[0]
        raise ParameterError(
            f"a machine without a mesh ('stages' = 0) has no teeth, but a {f['type']} is set "
            f"on gear {f['gear']}; set 'stages' to 1 or more, or clear the tooth faults")
    if int(values["tacho_shaft"]) > shafts:
        raise ParameterError(
            f"'tacho_shaft' = {values['tacho_shaft']!r} but a train of {n} stage(s) has "
            f"shafts 1 .. {shafts}")
    for b in BEARINGS[2 * shafts:]:
        if values[f"bearing{b}_fault"] != "none" or float(values[f"bearing{b}_wear_n"]) > 0:
            raise ParameterError(
                f"bearing {b} is on shaft {bearings.shaft_of(b)}, but a train of {n} stage(s) "
                f"has shafts 1 .. {shafts}: 'bearing{b}_fault' must be none and "
                f"'bearing{b}_wear_n' 0")
    second = str(values["accel2_bearing"])
    if second != "none" and bearings.shaft_of(second) > shafts:
        raise ParameterError(
            f"'accel2_bearing' = {second!r} is on shaft {bearings.shaft_of(second)}, but a "
            f"train of {n} stage(s) has shafts 1 .. {shafts}: put the second sensor on one "
            f"of bearings {', '.join(BEARINGS[:2 * shafts])}")
    if second == "1":
        raise ParameterError("'accel2_bearing' = '1': the first accelerometer sits on "
                             "bearing 1's housing; put the second on another bearing")
    check_shaft_sources(values, shafts)
    for s in range(2, n + 1):
        stage_values(values, s, ranges)


def check_shaft_sources(values: Mapping[str, Any], shafts: int) -> None:
    """The shaft-rate sources are on shafts the train has, couplings only at its ends, and
    broken rotor bars on a modelled motor."""
    for k in range(1, MAX_STAGES + 2):
        where = "" if k <= shafts else f"shaft {k}"
        if k > shafts:
            for name in (f"shaft{k}_balance_grade", f"shaft{k}_unbalance_gmm",
                         f"shaft{k}_bow_um"):
                if float(values[name]) > 0.0:
                    raise ParameterError(
                        f"'{name}' = {values[name]!r}, but a train of {shafts - 1} stage(s) "
                        f"has shafts 1 .. {shafts}: {where} has no rotor; leave it at 0")
        if k not in (1, shafts):
            for name in (f"coupling{k}_offset_mm", f"coupling{k}_angle_deg"):
                if float(values[name]) > 0.0:
                    raise ParameterError(
                        f"'{name}' = {values[name]!r}: a train of {shafts - 1} stage(s) has "
                        f"couplings 1 (motor to input shaft) and {shafts} (output shaft to "
                        "load) only; leave it at 0")
    for b in BEARINGS[2 * shafts:]:
        if float(values[f"bearing{b}_looseness"]) > 0.0:
            raise ParameterError(
                f"'bearing{b}_looseness' = {values[f'bearing{b}_looseness']!r}, but bearing "
                f"{b} is on shaft {bearings.shaft_of(b)} and the train has shafts 1 .. {shafts}")
    if int(values["motor_broken_bars"]) > 0 and float(values["motor_magnetic_force_n"]) <= 0.0:
        raise ParameterError(
            f"'motor_broken_bars' = {values['motor_broken_bars']!r} needs a modelled motor: "
            "set 'motor_magnetic_force_n' (its 2x line-frequency force, N) above 0")


def gear_faults(values: Mapping[str, Any], ranges: Mapping[str, tuple[float, float]]
                ) -> list[dict[str, Any]]:
    """The tooth faults in force on every stage's gears (faults.active, with its stage)."""
    return [{"stage": s, **f} for s in range(1, count(values) + 1)
            for f in active(stage_values(values, s, ranges))]


def fault_template(name: str) -> tuple[int, str, int] | None:
    """(stage, kind, gear) of a gear fault's name: crack1 -> (1, 'crack', 1),
    stage2_chip2 -> (2, 'chip', 2); None if it is not one."""
    stage = 1
    if name.startswith("stage") and "_" in name:
        head, name = name.split("_", 1)
        if not head[5:].isdigit() or not 2 <= int(head[5:]) <= MAX_STAGES:
            return None
        stage = int(head[5:])
    kind, gear = name[:-1], name[-1:]
    if kind not in KINDS or gear not in ("1", "2"):
        return None
    return stage, kind, int(gear)


FAULT_TEMPLATES = tuple(stage_key(s, f"{k}{g}") for s in range(1, MAX_STAGES + 1)
                        for g in (1, 2) for k in KINDS)
