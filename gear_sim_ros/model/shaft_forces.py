"""The shaft-rate sources every plant sees first: unbalance, misalignment, a bent shaft,
mechanical looseness, and the driving induction motor's electromagnetic forces.

Each is a force (N) in the accelerometer's direction at the accelerometer's samples, a
function of its shaft's angle theta and rate omega at each sample (as the kernel advances
them) and of the sample's time: exact and cut-independent, like the bearing impacts. They
reach the sensor through the low-frequency path (foundation.py), not the casing mode.

- **Unbalance** (ISO 21940-11): a rotor of mass m balanced to grade G (mm/s) keeps the
  specific unbalance e = G / omega_b, omega_b the shaft's speed at the operating point it
  was balanced for (the input speed in force when the integrator starts); its residual
  unbalance m e (kg m) has a phase drawn from noise_seed. An added unbalance
  ``shaft<k>_unbalance_gmm`` (g mm) at ``shaft<k>_unbalance_angle_deg`` is a fault. The two
  add as vectors; the force is U omega^2 cos(theta + phase), at 1x.
- **Misalignment** of coupling k (at shaft k's outer end: coupling 1 joins the motor to the
  input shaft, coupling ``stages + 1`` the output shaft to the load): the coupling's lateral
  stiffness times the misalignment, at 1x, 2x and 3x. A parallel offset puts most into 2x,
  an angular one into 1x with 2x and 3x (Sekhar & Prabhu, JSV 185 (1995) 655-671, the
  misaligned coupling's 2x excitation; Piotrowski, Shaft Alignment Handbook, 3rd ed.
  2007, ch. 2, and ISO 13373-3's symptom table: parallel -> 2x, angular -> 1x with 2x, 3x).
  The weights are MISALIGNMENT_PARALLEL and MISALIGNMENT_ANGULAR. An angle acts over
  ``coupling_span_mm``, the distance between the coupling's flex planes.
- **A bent shaft** of bow b: a mass eccentricity of 2/pi of the bow (the mean of a
  half-sine bow), so m (2 b / pi) omega^2 at 1x, and BOW_2X of it at 2x (the bow's runout
  forced through the coupling and the bearings: a bent shaft's 1x with a 2x).
- **Mechanical looseness** of bearing b (``bearing<b>_looseness``, 0 .. 1): a loose
  housing or foot lets the bearing's load lift its seat once a revolution and drop it back.
  What it transmits is the clipped part of the rotating load, max(0, cos(theta) -
  LOOSE_CLIP) / (1 - LOOSE_CLIP), a pulse a tenth of a revolution wide (harmonics up to
  about 10x), peaking at l x LOOSE_IMPACT x (the bearing's share of the rotor weight + the
  shaft's 1x force): a seat dropping back across its clearance strikes with many times its
  static load (LOOSE_IMPACT = 10 is a modelling choice, not a measured figure); and the
  seat settles differently on alternate revolutions (every other pulse is 1 - l/2 as
  strong), which gives the half orders the field sees (Muszynska, Rotordynamics, 2005,
  ch. 6; ISO 13373-3).
- **The motor** (an induction motor on shaft 1, line frequency ``motor_line_frequency_hz``):
  its pole count is the smallest that puts the synchronous speed above the input speed
  (1797 rpm at 60 Hz: 4 poles, 1800 rpm); the slip follows from the speed. Its
  electromagnetic force at twice the line frequency is ``motor_magnetic_force_n``. Each of
  ``motor_broken_bars`` broken rotor bars adds a rotating magnetic asymmetry at 1x of
  BAR_SHARE of that force, modulated fully at the pole-pass frequency P (f_sync - f_r), so
  the 1x carries sidebands at +-f_p (Thomson & Fenger, IEEE Ind. Appl. Mag. 7 (2001) 26-34).
  Its phase is 2 pi 2 f_line t - P theta: exact through a speed ramp.

Every source is 0 by default, and a gearbox without any gives the samples it gave before.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, MutableMapping
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

from gear_sim_ros.errors import ParameterError
from gear_sim_ros.model.bearings import on_shaft
from gear_sim_ros.model.sensor import G0

MISALIGNMENT_PARALLEL = (0.4, 1.0, 0.3)   # 1x, 2x, 3x per unit of offset force
MISALIGNMENT_ANGULAR = (1.0, 0.5, 0.2)
BOW_2X = 0.15
BOW_ECCENTRICITY = 2.0 / math.pi
LOOSE_CLIP = math.cos(math.radians(18.0))   # the pulse spans +-18 degrees: a tenth of a turn
# A coupling aligned this well is a healthy machine's, not a fault (ground truth's
# within_tolerance): the "excellent" offset of the alignment tables for short flexible
# couplings between 1200 and 1800 rpm (0.06 .. 0.04 mm; Piotrowski 2007, ch. 19), and an
# angle of 0.05 mm per 100 mm.
ALIGNMENT_TOLERANCE_MM = 0.05
ALIGNMENT_TOLERANCE_DEG = math.degrees(math.atan(0.05 / 100.0))
LOOSE_IMPACT = 10.0
BAR_SHARE = 0.25
RPM_PER_RAD_S = 60.0 / (2.0 * math.pi)

# the parameters of shaft k, coupling k, bearing b and the motor (schema.py states them)
SHAFT_KEYS = ("balance_grade", "rotor_mass_kg", "unbalance_gmm", "unbalance_angle_deg",
              "bow_um")
COUPLING_KEYS = ("offset_mm", "angle_deg")
MOTOR_KEYS = ("motor_line_frequency_hz", "motor_magnetic_force_n", "motor_broken_bars")
SHAFT_SOURCE_KEYS = SHAFT_KEYS
HEALTHY_SHAFT = {"balance_grade": 0.0, "rotor_mass_kg": 10.0, "unbalance_gmm": 0.0,
                 "unbalance_angle_deg": 0.0, "bow_um": 0.0}


def motor_poles(line_hz: float, speed_rpm: float, given: int = 0) -> int:
    """``given`` poles, or (0) the fewest whose synchronous speed 120 f / P is above
    ``speed_rpm``."""
    if given > 0:
        return given
    if speed_rpm <= 0.0:
        return 2
    return max(2, 2 * math.floor(60.0 * line_hz / speed_rpm - 1e-12))


def pole_pass_hz(line_hz: float, speed_rpm: float, poles: int = 0) -> float:
    """P (f_sync - f_r): the broken-bar sidebands' spacing around 1x."""
    p = motor_poles(line_hz, speed_rpm, poles)
    return p * (2.0 * line_hz / p - speed_rpm / 60.0)


def _residual_phase(seed: int, shaft: int) -> float:
    """The residual unbalance's angle on shaft k, drawn from noise_seed."""
    rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence([seed, 7919, shaft])))
    return float(rng.uniform(0.0, 2.0 * math.pi))


@dataclass(frozen=True)
class ShaftSource:
    """Shaft k's rotating sources in force: its unbalance vector (kg m, rad), its bow's
    eccentricity (m) and phase, its couplings' misalignment force per harmonic (N), its
    bearings' looseness and weight share (N)."""

    unbalance_kgm: float
    unbalance_phase: float
    bow_m: float
    bow_phase: float
    mass_kg: float
    misalignment_n: tuple[float, float, float]
    looseness: tuple[float, ...]

    @property
    def active(self) -> bool:
        return (self.unbalance_kgm > 0.0 or self.bow_m > 0.0 or any(self.misalignment_n)
                or any(self.looseness))


def shaft_source(v: Mapping[str, Any], shaft: int, balance_omega: float,
                 train_shaft: int | None = None) -> ShaftSource:
    """Shaft ``shaft``'s sources from resolved values (its name in them; ``train_shaft``
    its place in the train, which seeds its phases); ``balance_omega`` (rad/s) is the
    speed its grade was stated at."""
    k = shaft
    place = train_shaft if train_shaft is not None else shaft
    mass = float(v[f"shaft{k}_rotor_mass_kg"])
    grade = float(v[f"shaft{k}_balance_grade"]) * 1e-3
    residual = mass * grade / balance_omega if balance_omega > 0.0 else 0.0
    seed = int(v["noise_seed"])
    phi0 = _residual_phase(seed, place)
    added = float(v[f"shaft{k}_unbalance_gmm"]) * 1e-6
    phi1 = math.radians(float(v[f"shaft{k}_unbalance_angle_deg"]))
    total = residual * complex(math.cos(phi0), math.sin(phi0)) + added * complex(
        math.cos(phi1), math.sin(phi1))
    offset = float(v[f"coupling{k}_offset_mm"]) * 1e-3
    angle = math.radians(float(v[f"coupling{k}_angle_deg"]))
    stiffness = float(v["coupling_stiffness_n_per_mm"]) * 1e3
    angular = math.tan(angle) * float(v["coupling_span_mm"]) * 1e-3
    mis = tuple(stiffness * (offset * p + angular * a)
                for p, a in zip(MISALIGNMENT_PARALLEL, MISALIGNMENT_ANGULAR, strict=True))
    loose = tuple(float(v[f"bearing{b}_looseness"]) for b in on_shaft(k))
    return ShaftSource(abs(total), math.atan2(total.imag, total.real),
                       float(v[f"shaft{k}_bow_um"]) * 1e-6 * BOW_ECCENTRICITY,
                       _residual_phase(seed + 1, place), mass,
                       (mis[0], mis[1], mis[2]), loose)


class ShaftForces:
    """The shaft-rate sources of a stage's shafts as a force at the accelerometer's samples
    (foundation.py says why there). Stage 1 carries shafts 1 and 2 (and the motor, on shaft
    1); a later ``stage`` s its output shaft s + 1 only (its input shaft is the stage
    before's), named shaft 2 in its params as stages.stage_values gives them."""

    def __init__(self, params: Mapping[str, Any], stage: int = 1) -> None:
        self.stage = stage
        # the stage's shaft (its name in the stage's params) -> the stage's gear that turns
        # with it; a later stage carries its output shaft only
        self.gear = {1: 1, 2: 2} if stage == 1 else {2: 2}
        self.train_shaft = {k: k if stage == 1 else stage + 1 for k in self.gear}
        self.teeth = (int(params["teeth1"]), int(params["teeth2"]))
        self.balance_omega = {k: 0.0 for k in self.gear}
        self.prev = np.zeros(4)     # (phase, cycles, Omega_h, its rate) of the last sample
        self.set_params(params, start=True)

    def set_params(self, params: Mapping[str, Any], start: bool = False) -> None:
        if start:   # the operating point the rotors were balanced at
            input_omega = float(params["input_speed_rpm"]) / RPM_PER_RAD_S
            ratio = int(params["teeth1"]) / int(params["teeth2"])
            for k, g in self.gear.items():
                self.balance_omega[k] = input_omega * (ratio if g == 2 else 1.0)
        self.sources = {k: shaft_source(params, k, self.balance_omega[k], self.train_shaft[k])
                        for k in self.gear}
        line_hz = float(params["motor_line_frequency_hz"])
        motor = self.stage == 1
        magnetic = float(params["motor_magnetic_force_n"]) if motor else 0.0
        bars = int(params["motor_broken_bars"]) if motor else 0
        self.motor = np.array([line_hz, magnetic, bars,
                               motor_poles(line_hz, float(params["input_speed_rpm"]),
                                           int(params["motor_poles"])),
                               self.teeth[0]], dtype=np.float64)
        rows = [_row(s, self.teeth[self.gear[k] - 1]) for k, s in self.sources.items()
                if s.active]
        self.table = np.array(rows, dtype=np.float64).reshape(len(rows), len(_COLUMNS))

    @property
    def active(self) -> bool:
        return self.motor[1] > 0.0 or self.table.shape[0] > 0

    def force_at(self, first: int, count: int, rows: tuple[NDArray[np.float64], ...], k0: int,
                 dts: float, samples_per_accel: float, omega_n: float, accel_rate_hz: float
                 ) -> NDArray[np.float64]:
        """The force (N) at accelerometer samples first .. first+count-1, from the block's
        output rows (phase, cycles, Omega_h, its rate; sample k0 first): each sample's
        shaft angles as the kernel advances them (quadratic in tau between samples), the
        sample before the block's from the last call."""
        out = np.empty(count)
        _forces(first, count, samples_per_accel, dts, k0, rows[0], rows[1], rows[2], rows[3],
                self.prev, omega_n, accel_rate_hz, self.table, self.motor, out)
        return out

    def remember(self, rows: tuple[NDArray[np.float64], ...]) -> None:
        """The block's last sample, for the next block's first accelerometer samples."""
        if rows[0].shape[0]:
            self.prev = np.array([r[-1] for r in rows], dtype=np.float64)


# one row per active shaft of ShaftForces.table
_COLUMNS = ("teeth", "unbalance_kgm", "cos_u", "sin_u", "bow_kgm", "cos_b", "sin_b", "cos_2b",
            "sin_2b", "mis1", "mis2", "mis3", "loose1", "loose2", "weight_n")


def _row(s: ShaftSource, teeth: int) -> list[float]:
    return [float(teeth), s.unbalance_kgm, math.cos(s.unbalance_phase),
            math.sin(s.unbalance_phase), s.mass_kg * s.bow_m, math.cos(s.bow_phase),
            math.sin(s.bow_phase), math.cos(2 * s.bow_phase), math.sin(2 * s.bow_phase),
            *s.misalignment_n, s.looseness[0], s.looseness[1], 0.5 * s.mass_kg * G0]


@numba.njit(cache=True, fastmath=True)
def _forces(first: int, count: int, per: float, dts: float, k0: int, ph: NDArray[np.float64],
            cyc: NDArray[np.float64], om: NDArray[np.float64], alpha: NDArray[np.float64],
            prev: NDArray[np.float64], omega_n: float, fa: float, table: NDArray[np.float64],
            motor: NDArray[np.float64], out: NDArray[np.float64]) -> None:
    """The module docstring's forces at accelerometer samples first .. (sample k at output
    position k * per), in one pass: per shaft one cosine and one sine, its harmonics by
    the multiple-angle formulas."""
    two_pi = 2.0 * math.pi
    for j in range(count):
        k = first + j
        x = k * per
        i = math.floor(x)
        s = (x - i) * dts
        r = i - k0
        if r >= 0:
            p, c, o, a = ph[r], cyc[r], om[r], alpha[r]
        else:
            p, c, o, a = prev[0], prev[1], prev[2], prev[3]
        revs = c + (p + o * s + 0.5 * a * s * s) / two_pi     # mesh cycles
        rate = (o + a * s) * omega_n                           # mesh rad/s
        f = 0.0
        for q in range(table.shape[0]):
            z = table[q, 0]
            u = revs / z
            turn = math.floor(u)
            th = two_pi * (u - turn)
            w = rate / z
            w2 = w * w
            c1, s1 = math.cos(th), math.sin(th)
            c2, s2 = 2.0 * c1 * c1 - 1.0, 2.0 * s1 * c1
            unb, bow = table[q, 1], table[q, 4]
            f += unb * w2 * (c1 * table[q, 2] - s1 * table[q, 3])
            f += bow * w2 * ((c1 * table[q, 5] - s1 * table[q, 6])
                             + BOW_2X * (c2 * table[q, 7] - s2 * table[q, 8]))
            f += table[q, 9] * c1 + table[q, 10] * c2 + table[q, 11] * (4.0 * c1 * c1 - 3.0) * c1
            if table[q, 12] > 0.0 or table[q, 13] > 0.0:
                pulse = max(c1 - LOOSE_CLIP, 0.0) / (1.0 - LOOSE_CLIP)
                odd = turn % 2.0
                load = LOOSE_IMPACT * (table[q, 14] + (unb + bow) * w2)
                for share in (table[q, 12], table[q, 13]):
                    f += share * load * pulse * (1.0 - 0.5 * share * odd)
        if motor[1] > 0.0:
            ang = 2.0 * two_pi * motor[0] * (k / fa)        # 2 x line frequency
            f += motor[1] * math.cos(ang)
            if motor[2] > 0.0:
                u1 = revs / motor[4]
                th1 = two_pi * (u1 - math.floor(u1))
                f += (BAR_SHARE * motor[2] * motor[1] * math.cos(th1) * 0.5
                      * (1.0 + math.cos(ang - motor[3] * th1)))
        out[j] = f


def active_shaft_faults(v: Mapping[str, Any], shafts: int) -> list[dict[str, Any]]:
    """The shaft faults in force, for the ground truth: the added unbalance, the
    misalignment (flagged within_tolerance when a healthy machine would have it), the bow,
    the looseness and the broken rotor bars (a balance grade and the motor's own forces are
    the healthy machine's, not faults)."""
    out: list[dict[str, Any]] = []
    for k in range(1, shafts + 1):
        if float(v[f"shaft{k}_unbalance_gmm"]) > 0.0:
            out.append({"type": "unbalance", "shaft": k,
                        "severity": float(v[f"shaft{k}_unbalance_gmm"]), "unit": "g mm",
                        "angle_deg": float(v[f"shaft{k}_unbalance_angle_deg"])})
        offset, angle = float(v[f"coupling{k}_offset_mm"]), float(v[f"coupling{k}_angle_deg"])
        if offset > 0.0 or angle > 0.0:
            out.append({"type": "misalignment", "shaft": k, "coupling": k,
                        "severity": offset, "unit": "mm", "angle_deg": angle,
                        "within_tolerance": offset <= ALIGNMENT_TOLERANCE_MM
                        and angle <= ALIGNMENT_TOLERANCE_DEG})
        if float(v[f"shaft{k}_bow_um"]) > 0.0:
            out.append({"type": "bent_shaft", "shaft": k,
                        "severity": float(v[f"shaft{k}_bow_um"]), "unit": "um"})
        for b in on_shaft(k):
            if float(v[f"bearing{b}_looseness"]) > 0.0:
                out.append({"type": "looseness", "shaft": k, "bearing": b,
                            "severity": float(v[f"bearing{b}_looseness"]), "unit": ""})
    if int(v["motor_broken_bars"]) > 0:
        out.append({"type": "broken_rotor_bar", "shaft": 1,
                    "severity": int(v["motor_broken_bars"]), "unit": "bars",
                    "pole_pass_hz": round(pole_pass_hz(float(v["motor_line_frequency_hz"]),
                                                       float(v["input_speed_rpm"]),
                                                       int(v["motor_poles"])), 6)})
    return out


def apply_slip(values: MutableMapping[str, Any], changed: set[str]) -> set[str]:
    """The induction motor's speed and torque kept on its slip line, in place; returns the
    names now given (for gearbox.derive).

    With ``motor_rated_slip`` s_r > 0 the motor holds T = T_r s / s_r, s = 1 - n / n_sync
    (the torque-slip curve's near-linear part, well below breakdown; T_r =
    ``motor_rated_torque_nm``): the speed falls with the load, as the CWRU rig's 1797 ->
    1730 rpm from 0 to 3 hp. A given torque sets the speed; otherwise the speed sets the
    torque. Only in configure_by physical, where speed and torque are what is given."""
    rated_slip = float(values["motor_rated_slip"])
    if rated_slip <= 0.0:
        return changed
    if values["configure_by"] != "physical":
        raise ParameterError("'motor_rated_slip' > 0 ties the input speed to the torque, which "
                             "needs configure_by = physical (speed and torque given in units)")
    dimensionless = changed & {"omega_h", "fm"}
    if dimensionless and not changed & {"input_speed_rpm", "input_torque_nm"}:
        raise ParameterError(
            f"'{sorted(dimensionless)[0]}': with motor_rated_slip > 0 the motor's slip ties "
            "the speed to the load; set input_speed_rpm or input_torque_nm")
    line = float(values["motor_line_frequency_hz"])
    rated = float(values["motor_rated_torque_nm"])
    n = float(values["input_speed_rpm"])
    poles = motor_poles(line, n, int(values["motor_poles"]))
    n_sync = 120.0 * line / poles
    if "input_torque_nm" in changed and "input_speed_rpm" not in changed:
        slip = rated_slip * float(values["input_torque_nm"]) / rated
        if not slip < 1.0:
            raise ParameterError(
                f"'input_torque_nm' = {values['input_torque_nm']!r} is past what the motor's "
                f"slip line holds (slip {slip:.3g} at rated {rated:g} N m and slip "
                f"{rated_slip:g}); the motor would stall")
        values["input_speed_rpm"] = n_sync * (1.0 - slip)
    else:
        slip = 1.0 - n / n_sync
        if slip < 0.0:
            raise ParameterError(
                f"'input_speed_rpm' = {n:g} is above the motor's synchronous speed "
                f"{n_sync:g} rpm ({poles} poles at {line:g} Hz): it would generate, not drive")
        values["input_torque_nm"] = rated * slip / rated_slip
    return changed | {"input_speed_rpm", "input_torque_nm"}
