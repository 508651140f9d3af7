"""Rolling-element bearings: geometry, defect frequencies, and the impacts of a localized fault.

The phenomenological model of a localized bearing fault (McFadden & Smith 1984; as Randall
& Antoni, "Rolling element bearing diagnostics - a tutorial", MSSP 2011, state it): each
time a rolling element passes the defect, an impact; the impacts come at the defect
frequency of the fault's kind, as multiples of the shaft's rotation (so they follow the
shaft angle through a speed ramp), each inter-arrival interval jittered by a random slip
of 1-2 % of its period; their strength follows the load zone the defect is in.

Every shaft of the train rests on two bearings, named by the shaft: bearing k is shaft
k's input-side support, bearing kb its other one (on_shaft; the largest train's are
stages.BEARINGS). BearingPath turns the faults of the bearings on a stage's two shafts
into a force on the accelerometer path's fine grid (the integrator adds it to that
stage's mesh force before the casing path).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray
from scipy import signal
from scipy.special import erf as _erf

from gear_sim_ros.errors import GearSimError
from gear_sim_ros.model.sensor import NoisePages

MM_PER_INCH = 25.4
FAULT_KINDS = ("outer", "inner", "ball", "cage")
LOAD_EXPONENT = 1.5   # ball bearings: contact load against deflection (Harris); 10/9 rollers
# A bearing's parameters, bearing<b>_<key>: the fault (live) and the geometry (at start).
KEYS = ("fault", "impulse_ns", "defect_mm", "defect_angle_deg", "wear_n", "elements",
        "element_diameter_mm", "pitch_diameter_mm", "contact_angle_deg")
HEALTHY = {"fault": "none", "impulse_ns": 0.0, "defect_mm": 0.0, "defect_angle_deg": 0.0,
           "wear_n": 0.0}
STRIBECK = 5.0        # the largest element load over F_r / (Z cos alpha), with clearance
G0 = 9.80665          # m/s^2


@dataclass(frozen=True)
class Geometry:
    """A bearing's rolling elements: n of diameter d on pitch diameter D, contact angle."""

    elements: int
    element_diameter_mm: float
    pitch_diameter_mm: float
    contact_angle_deg: float = 0.0

    def __post_init__(self) -> None:
        if self.elements < 3:
            raise GearSimError(f"a bearing has at least 3 rolling elements, got {self.elements}")
        if not 0.0 < self.element_diameter_mm < self.pitch_diameter_mm:
            raise GearSimError(
                f"element diameter {self.element_diameter_mm:g} mm: expected more than 0 and "
                f"less than the pitch diameter ({self.pitch_diameter_mm:g} mm)")
        if not 0.0 <= self.contact_angle_deg < 90.0:
            raise GearSimError(f"contact angle {self.contact_angle_deg:g} deg: expected a value "
                               "in [0, 90)")

    @classmethod
    def from_params(cls, v: Mapping[str, Any], b: int | str) -> Geometry:
        """Bearing b ("1", "1b" ...), from the schema's bearing<b>_* values."""
        return cls(int(v[f"bearing{b}_elements"]), float(v[f"bearing{b}_element_diameter_mm"]),
                   float(v[f"bearing{b}_pitch_diameter_mm"]),
                   float(v[f"bearing{b}_contact_angle_deg"]))

    @classmethod
    def skf_6205(cls) -> Geometry:
        """SKF 6205-2RS JEM, the drive-end bearing of the Case Western Reserve data set."""
        return cls(9, 0.3126 * MM_PER_INCH, 1.537 * MM_PER_INCH, 0.0)

    @property
    def _ratio(self) -> float:
        """(d / D) cos(alpha)."""
        return (self.element_diameter_mm / self.pitch_diameter_mm
                * math.cos(math.radians(self.contact_angle_deg)))

    def orders(self) -> dict[str, float]:
        """The defect frequencies in multiples of the shaft speed f_r (inner race turning,
        outer race still): BPFO, BPFI, BSF and FTF."""
        n, r = self.elements, self._ratio
        return {"bpfo": 0.5 * n * (1.0 - r), "bpfi": 0.5 * n * (1.0 + r),
                "bsf": self.pitch_diameter_mm / (2.0 * self.element_diameter_mm) * (1.0 - r * r),
                "ftf": 0.5 * (1.0 - r)}

    def contact_speed_m_s(self, kind: str, shaft_hz: float) -> float:
        """How fast a rolling element's contact runs over a defect of ``kind`` (m/s), the
        inner race turning at ``shaft_hz``: over the outer race at the cage's speed, over
        the inner race at the shaft's less the cage's, over a ball at its spin."""
        o, r = self.orders(), self._ratio
        pitch_m = self.pitch_diameter_mm * 1e-3
        w = 2.0 * math.pi * abs(shaft_hz)
        if kind == "outer":
            return w * o["ftf"] * pitch_m * (1.0 + r) / 2.0
        if kind == "inner":
            return w * (1.0 - o["ftf"]) * pitch_m * (1.0 - r) / 2.0
        if kind == "ball":
            return w * o["bsf"] * self.element_diameter_mm * 1e-3 / 2.0
        return w * o["ftf"] * pitch_m / 2.0      # a cage defect: the cage's own speed

    def impact_order(self, kind: str) -> float:
        """Impacts per shaft revolution of a fault of ``kind``: a rolling-element defect
        strikes both races once per turn of the element (2 BSF)."""
        o = self.orders()
        rates = {"outer": o["bpfo"], "inner": o["bpfi"], "ball": 2.0 * o["bsf"], "cage": o["ftf"]}
        if kind not in rates:
            raise GearSimError(f"bearing fault kind {kind!r}: expected one of "
                               f"{', '.join(FAULT_KINDS)}")
        return rates[kind]


def shaft_of(name: str) -> int:
    """The shaft bearing ``name`` supports: 2b -> 2."""
    return int(name.rstrip("b"))


def on_shafts(shafts: int) -> tuple[str, ...]:
    """The bearings of a train with ``shafts`` shafts (stages + 1), in shaft order."""
    return tuple(b for k in range(1, shafts + 1) for b in on_shaft(k))


def on_shaft(shaft: int) -> tuple[str, str]:
    """Shaft ``shaft``'s two bearings: its input-side support, then its other one."""
    return f"{shaft}", f"{shaft}b"


def active_bearings(v: Mapping[str, Any]) -> list[dict[str, Any]]:
    """The bearing faults in force, for the ground truth: type, bearing (its name: "1",
    "1b" ...), its shaft and support (1 input side, 2 the other), impulse, and the defect
    frequency as a multiple of the shaft speed."""
    out = []
    for b in on_shafts(int(v.get("stages", 1)) + 1):
        kind, impulse = str(v[f"bearing{b}_fault"]), float(v[f"bearing{b}_impulse_ns"])
        size = float(v[f"bearing{b}_defect_mm"])
        if kind != "none" and (impulse > 0.0 or size > 0.0):
            g = Geometry.from_params(v, b)
            out.append({"type": kind, "bearing": b, "shaft": shaft_of(b),
                        "support": 2 if b.endswith("b") else 1,
                        "severity": size if size > 0.0 else impulse,
                        "unit": "mm" if size > 0.0 else "N s",
                        "impact_order": round(g.impact_order(kind), 6),
                        "defect_angle_deg": float(v[f"bearing{b}_defect_angle_deg"])})
    return out


def _seeds(seed: int, b: str) -> tuple[int, int]:
    """The streams of bearing b's slip and of its wear: bearings 1 and 2 keep the ones they
    had before a shaft had two (their samples are unchanged), the others their own."""
    if b in ("1", "2"):
        return 2 ** 31 + 4 * seed + int(b), 2 ** 31 + 4 * seed + 2 + int(b)
    i = 2 * (shaft_of(b) - 1) + b.endswith("b")   # its place in the train's list
    return 2 ** 33 + 64 * seed + 2 * i, 2 ** 33 + 64 * seed + 2 * i + 1


def load_zone(angle: NDArray[np.float64], factor: float = 0.5) -> NDArray[np.float64]:
    """The share of the largest rolling-element load at ``angle`` (rad) from the load's
    direction, by the load distribution factor epsilon (Harris, Rolling Bearing Analysis,
    ch. 7): [1 - (1 - cos angle) / (2 epsilon)]^1.5 for balls where positive. 0.5: zero
    clearance, half the bearing loaded (cos(angle)^1.5 inside +-90 degrees); more: a
    preload (a motor's wave spring) loads more of it, 1 the whole but its top."""
    c = np.cos(angle)
    if factor == 0.5:
        return np.where(c > 0.0, np.abs(c) ** LOAD_EXPONENT, 0.0)
    x = 1.0 - (1.0 - c) / (2.0 * factor)
    return np.where(x > 0.0, np.abs(x) ** LOAD_EXPONENT, 0.0)


def defect_impulse(defect_mm: float, element_load_n: float, speed_m_s: float,
                   resonance_hz: float) -> float:
    """The impulse (N s) a rolling element's passage over a localized defect of width
    ``defect_mm`` gives the resonance at ``resonance_hz``.

    The element unloads gradually as it rolls into the defect and is re-stressed abruptly
    as it strikes the far edge (the entry and exit events of Sawalhi & Randall, MSSP 22
    (2008) 1924-1951): its load Q falls linearly over the passage time dt = w / v
    (Tandon & Choudhury's pulse width, Tribology International 32 (1999) 469-480) and
    comes back as a step. The EDM defects of the CWRU rig (0.18-0.71 mm) are deeper than
    the element drops into them (w^2 / 4d), so the whole load is lost. That pulse's
    spectrum at w_r, |Q e^{-i theta} - Q (1 - e^{-i theta}) / (i theta)| / w_r with
    theta = w_r dt, is what the resonance rings: Q dt / 2 for a short defect, the exit
    step's Q / w_r once dt outlasts the resonance's period."""
    if defect_mm <= 0.0 or speed_m_s <= 0.0:
        return 0.0
    w = 2.0 * math.pi * resonance_hz
    theta = w * defect_mm * 1e-3 / speed_m_s
    e = complex(math.cos(theta), -math.sin(theta))
    return element_load_n * abs(e - (1.0 - e) / complex(0.0, theta)) / w


def largest_element_load(radial_n: float, geometry: Geometry) -> float:
    """Q_max = 5 F_r / (Z cos alpha): Stribeck's share of the radial load on the most
    loaded rolling element, for a bearing with its operating clearance (Harris)."""
    return STRIBECK * radial_n / (geometry.elements
                                  * math.cos(math.radians(geometry.contact_angle_deg)))


def radial_load_n(params: Mapping[str, Any], shaft: int) -> float:
    """The radial load on each of ``shaft``'s two bearings (a stage's shaft 1 or 2): half
    its rotor's weight, and half the tooth force of the mesh it carries (none on a machine
    without one)."""
    weight = float(params[f"shaft{shaft}_rotor_mass_kg"]) * G0
    mesh = 0.0
    if int(params["stages"]) >= 1:
        mesh = abs(float(params["input_torque_nm"])) / float(params["base_radius1_m"])
    return 0.5 * (weight + mesh)


class ImpactTrain:
    """The impacts of one localized fault, in shaft revolutions, streamed.

    Impact k + 1 comes (1 + jitter x_k) / order revolutions after impact k, x_k standard
    normal and seeded by k alone (sensor.noise), so the train does not depend on how its
    arrivals are asked for: blocks laid end to end give one long run's train. Impact 0 is
    at ``first_turn``.
    """

    def __init__(self, order: float, jitter: float, seed: int, first_turn: float = 0.0) -> None:
        if not order > 0.0:
            raise GearSimError(f"impacts per revolution {order:g}: expected more than 0")
        if not 0.0 <= jitter < 0.2:
            raise GearSimError(f"slip jitter {jitter:g}: expected a fraction of the period in "
                               "[0, 0.2)")
        self.order, self.jitter, self.seed = order, jitter, seed
        self.next_index = 0
        self.next_turn = first_turn
        self._slips = NoisePages(seed).take   # sensor.noise(seed, first, m), paged

    def until(self, turns: float) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
        """(indices, shaft revolutions) of the impacts before revolution ``turns`` not yet
        given."""
        idx: list[NDArray[np.int64]] = []
        at: list[NDArray[np.float64]] = []
        while self.next_turn < turns:
            m = max(16, math.ceil((turns - self.next_turn) * self.order * 1.1) + 4)
            steps = (1.0 + self.jitter * self._slips(self.next_index, m)) / self.order
            # One addition per impact, always in the same order (accumulate is sequential),
            # so a train asked for in pieces has the long run's bits.
            u = np.add.accumulate(np.concatenate(([self.next_turn], steps[:-1])))
            keep = int(np.searchsorted(u, turns))
            idx.append(self.next_index + np.arange(keep, dtype=np.int64))
            at.append(u[:keep])
            if keep < m:   # the first impact at or past ``turns``: the next call starts there
                self.next_turn = float(u[keep])
                self.next_index += keep
            else:
                self.next_turn = float(u[-1] + steps[-1])
                self.next_index += m
        if not idx:
            return np.zeros(0, dtype=np.int64), np.zeros(0)
        return np.concatenate(idx), np.concatenate(at)


def impact_times(sample_turns: NDArray[np.float64], sample_times: NDArray[np.float64],
                 turns: NDArray[np.float64]) -> NDArray[np.float64]:
    """When the shaft reaches each of ``turns`` revolutions, from its revolutions at the
    samples (increasing: a turning shaft), linearly between samples."""
    return np.interp(turns, sample_turns, sample_times)


def _resonance_sos(frequency_hz: float, damping: float, fs: float) -> NDArray[np.float64]:
    """A second-order resonance of unit static gain, w^2 / (s^2 + 2 zeta w s + w^2), by the
    bilinear transform pre-warped at its frequency."""
    w = 2.0 * math.pi * frequency_hz
    warped = 2.0 * fs * math.tan(w / (2.0 * fs))
    b, a = signal.bilinear([warped * warped], [1.0, 2.0 * damping * warped, warped * warped], fs)
    return np.asarray(signal.tf2sos(b, a), dtype=np.float64)


@dataclass(frozen=True)
class FineMotion:
    """The gears' motion at a block's fine samples (the ends of every fine_every-th RK4
    step), from each sample's mesh phase, cycles, Omega_h and its rate, as the kernel
    advances the phase (quadratic in tau within a sample): exact and cut-independent."""

    mesh_revs: NDArray[np.float64]      # mesh cycles completed, fractional
    mesh_rate_rpm: NDArray[np.float64]  # mesh cycles per minute
    teeth: tuple[int, int]

    @classmethod
    def of(cls, ph: NDArray[np.float64], cyc: NDArray[np.float64], om: NDArray[np.float64],
           alpha: NDArray[np.float64], dts: float, per: int, omega_n: float,
           teeth: tuple[int, int]) -> FineMotion:
        """``per`` fine samples per output sample, at tau offsets dts/per .. dts after it;
        ``omega_n`` rad/s per unit of tau."""
        s = (np.arange(per) + 1.0) * (dts / per)
        theta = ph[:, None] + om[:, None] * s + 0.5 * alpha[:, None] * s * s
        revs = (cyc[:, None] + theta / (2.0 * math.pi)).reshape(-1)
        rate = (om[:, None] + alpha[:, None] * s).reshape(-1) * (omega_n * 60.0 / (2.0 * math.pi))
        return cls(revs, rate, teeth)


class BearingPath:
    """The faults of the bearings on a stage's two shafts as a force on the accelerometer
    path's fine grid: each fault's impacts (ImpactTrain, following its shaft's
    revolutions), each an impulse of ``bearing<b>_impulse_ns`` shared out by the load zone,
    rung through the bearing housing's resonance. Added to the stage's mesh force before
    the casing path, so the casing mode, the mount and the anti-alias filter act on it too.
    Seeded by noise_seed and the bearing, cut-independent like the sensor noise; a fault's
    train starts at the first fine sample after it is set.

    ``params`` are the stage's own, as a single pair (stages.stage_values): stage 1 carries
    the bearings of both its shafts; a later ``stage`` s those of its output shaft only,
    the train's bearings s+1 and (s+1)b as its own 2 and 2b (its input shaft is the stage
    before's), and seeds them by their names in the train.
    """

    def __init__(self, params: Mapping[str, Any], fine_rate_hz: float, stage: int = 1) -> None:
        self.fine_rate_hz = fine_rate_hz
        self.slip = float(params["bearing_slip"])
        self.resonance_hz = float(params["bearing_housing_frequency_hz"])
        self.zone_factor = float(params["bearing_load_zone_factor"])
        self.track_mm = float(params["bearing_ball_track_mm"])
        self.cage_modulation = float(params["bearing_cage_modulation"])
        self.scatter = float(params["bearing_impact_scatter"])
        self.seed = int(params["noise_seed"])
        self.sos = _resonance_sos(float(params["bearing_housing_frequency_hz"]),
                                  float(params["bearing_housing_damping"]), fine_rate_hz)
        self.zi = np.zeros((self.sos.shape[0], 2))
        # The housing's horizontal mode (bearing_housing_horizontal_gain > 0): an impact's
        # force acts along its direction, so its horizontal part rings that mode on its way
        # to the first sensor, its vertical part the vertical mode above. A foot-mounted
        # housing is less stiff across than along the load line; the sensor on top sees
        # its horizontal mode through the end shield's rocking, by that gain.
        self.h_gain = float(params["bearing_housing_horizontal_gain"])
        self.sos_h = _resonance_sos(float(params["bearing_housing_horizontal_frequency_hz"]),
                                    float(params["bearing_housing_horizontal_damping"]),
                                    fine_rate_hz)
        self.zi_h = np.zeros((self.sos_h.shape[0], 2))
        # A second accelerometer (accel2_bearing): each sensor sits on one bearing's
        # housing; that bearing reaches it whole, every other one by accel_cross_gain and
        # accel_cross_delay_ms later. Sensor 2 rings its own housing resonance.
        second = str(params["accel2_bearing"])
        self.sensors = ("1", second) if second != "none" else (None,)
        self.cross_gain = float(params["accel_cross_gain"])
        self.cross_delay = round(float(params["accel_cross_delay_ms"]) * 1e-3
                                 * fine_rate_hz)
        self.sos2 = _resonance_sos(float(params["accel2_housing_frequency_hz"]),
                                   float(params["accel2_housing_damping"]),
                                   fine_rate_hz)
        self.zi2 = np.zeros((self.sos2.shape[0], 2))
        self.carry = [np.zeros(self.cross_delay) for _ in self.sensors]
        self.carry_h = np.zeros(self.cross_delay)
        # each bearing carried here (its name in the stage's params), with the gear its shaft
        # turns with, and its name in the train
        self.gear = {b: g for g in ((1, 2) if stage == 1 else (2,)) for b in on_shaft(g)}
        self.train_name = {b: b if stage == 1 else f"{stage + 1}{b[1:]}" for b in self.gear}
        self.geometry = {b: Geometry.from_params(params, b) for b in self.gear}
        self.kind = dict.fromkeys(self.gear, "none")
        self.impulse = dict.fromkeys(self.gear, 0.0)
        self.defect_mm = dict.fromkeys(self.gear, 0.0)
        self.defect_angle = dict.fromkeys(self.gear, 0.0)
        self.element_load = dict.fromkeys(self.gear, 0.0)
        self.wear = dict.fromkeys(self.gear, 0.0)
        self.trains: dict[str, ImpactTrain | None] = dict.fromkeys(self.gear)
        self.wear_noise: dict[str, NoisePages] = {}
        self.pass_noise: dict[int, NoisePages] = {}   # each pass's strike and strength
        self.set_params(params)

    def set_params(self, params: Mapping[str, Any]) -> None:
        for b in self.gear:
            kind = str(params[f"bearing{b}_fault"])
            if kind != self.kind[b]:
                self.kind[b], self.trains[b] = kind, None   # a new train from the next block
            self.impulse[b] = float(params[f"bearing{b}_impulse_ns"])
            self.defect_mm[b] = float(params[f"bearing{b}_defect_mm"])
            self.defect_angle[b] = math.radians(float(params[f"bearing{b}_defect_angle_deg"]))
            self.element_load[b] = largest_element_load(
                radial_load_n(params, self.gear[b]), self.geometry[b])
            self.wear[b] = float(params[f"bearing{b}_wear_n"])

    def _faulty(self, b: str) -> bool:
        return self.kind[b] != "none" and (self.impulse[b] > 0.0 or self.defect_mm[b] > 0.0)

    @property
    def active(self) -> bool:
        """A fault or wear acts, or the housing still rings from one."""
        return (any(self._faulty(b) or self.wear[b] > 0.0 for b in self.gear)
                or bool(np.any(np.abs(self.zi) > 1e-15))
                or bool(np.any(np.abs(self.zi2) > 1e-15))
                or bool(np.any(np.abs(self.zi_h) > 1e-15))
                or any(bool(np.any(c != 0.0)) for c in self.carry)
                or bool(np.any(self.carry_h != 0.0)))

    def forces(self, first_fine: int, motion: FineMotion) -> list[NDArray[np.float64]]:
        """The force (N) each sensor's path carries on the block's fine samples."""
        n_fine = motion.mesh_revs.shape[0]
        pad = self.cross_delay if len(self.sensors) > 1 else 0
        paths = [np.zeros(n_fine + pad) for _ in self.sensors]
        across = np.zeros(n_fine + pad) if self.h_gain > 0.0 else None

        def add(b: str, wear: NDArray[np.float64] | None, where: NDArray[np.int64] | None,
                strength: NDArray[np.float64] | None,
                angle: NDArray[np.float64] | None = None) -> None:
            for i, (sensor, out) in enumerate(zip(self.sensors, paths, strict=True)):
                own = sensor is None or sensor == b     # by the stage's own bearing names
                w, d = (1.0, 0) if own else (self.cross_gain, self.cross_delay)
                if wear is not None:
                    if own:
                        out[:n_fine] += wear
                    else:
                        out[d:d + n_fine] += w * wear
                if where is not None and strength is not None:
                    s = strength if own else w * strength
                    if i == 0 and across is not None and angle is not None:
                        np.add.at(across, where + d, self.h_gain * s * np.sin(angle))
                        s = s * np.cos(angle)
                    np.add.at(out, where + d, s)

        for b, g in self.gear.items():
            if not (self._faulty(b) or self.wear[b] > 0.0):
                continue
            u_fine = motion.mesh_revs / motion.teeth[g - 1]
            slip_seed, wear_seed = _seeds(self.seed, self.train_name[b])
            if self.wear[b] > 0.0:
                # Distributed wear: white force of RMS wear x (speed / 1000 rpm), seeded by the
                # fine sample's index (cut-independent), rung like the impacts.
                rpm = np.abs(motion.mesh_rate_rpm) / motion.teeth[g - 1]
                pages = self.wear_noise.setdefault(b, NoisePages(wear_seed))
                rolling = self.wear[b] * rpm / 1000.0 * pages.take(first_fine, n_fine)
                if self.cage_modulation > 0.0:
                    rolling = rolling * self._cage(b, u_fine) / math.sqrt(
                        1.0 + 0.5 * self.cage_modulation ** 2)
                add(b, rolling, None, None)
            if not self._faulty(b):
                continue
            train = self.trains[b]
            if train is None:
                train = ImpactTrain(self.geometry[b].impact_order(self.kind[b]), self.slip,
                                    slip_seed, first_turn=float(u_fine[0]))
                self.trains[b] = train
            idx, u = train.until(float(u_fine[-1]))
            # Each impact at the first fine sample the shaft reaches it by: the same sample
            # however the run is cut into blocks.
            where = np.searchsorted(u_fine, u, side="left")
            where = np.minimum(where, n_fine - 1)
            angle = self._angle(b, u)
            strength = (self._impulse(b, motion.mesh_rate_rpm[where] / motion.teeth[g - 1])
                        * self.fine_rate_hz * self._share(b, u, angle))
            if self.kind[b] == "outer" and self.cage_modulation > 0.0:
                strength = strength * self._cage(b, u)
            if self.kind[b] == "ball" and self.track_mm > 0.0 and idx.shape[0]:
                strength = strength * self._on_track(b, idx, slip_seed)
            if self.scatter > 0.0 and idx.shape[0]:
                strength = strength * self._scatter(idx, slip_seed)
            add(b, None, where, strength, angle)
        out = []
        for i, (path, sos, zi) in enumerate(zip(paths, (self.sos, self.sos2),
                                                (self.zi, self.zi2), strict=False)):
            if pad:
                path, self.carry[i] = _with_carry(path, self.carry[i], n_fine)
            _ring(path, sos, zi)
            if i == 0 and across is not None:
                if pad:
                    across, self.carry_h = _with_carry(across, self.carry_h, n_fine)
                _ring(across, self.sos_h, self.zi_h)
                path += across
            out.append(path)
        return out

    def _angle(self, b: str, turns: NDArray[np.float64]) -> NDArray[np.float64] | None:
        """The direction of each impact's force, from the load zone's centre (rad): where
        the defect meets its mate; None for a cage fault (no one direction)."""
        kind, at = self.kind[b], self.defect_angle[b]
        if kind == "inner":
            return np.asarray(2.0 * math.pi * turns + at)
        if kind == "ball":
            return np.asarray(2.0 * math.pi * self.geometry[b].orders()["ftf"] * turns + at)
        if kind == "outer":
            return np.full_like(turns, at)
        return None

    def _on_track(self, b: str, idx: NDArray[np.int64], seed: int) -> NDArray[np.float64]:
        """1 for the passes of a ball defect that strike, 0 for the others.

        A ball's spin axis is not fixed: it wanders, and the defect is struck only while it
        lies on the band of the ball's surface that rolls on the races (Smith & Randall,
        MSSP 64-65 (2015): why the CWRU ball faults are the hardest to see). The band is
        ``bearing_ball_track_mm`` wide (the contact ellipse's major axis); a defect of
        width w is on it for a share (w + track) / (pi d) of the axis' positions, drawn
        for each pass from its index (sensor.noise, so cut-independent)."""
        d = self.geometry[b].element_diameter_mm
        width = self.defect_mm[b] if self.defect_mm[b] > 0.0 else 0.0
        share = min(1.0, (width + self.track_mm) / (math.pi * d))
        z = self._pass_draws(seed + 2 ** 40, idx)
        return np.asarray(0.5 * (1.0 + _erf(z / math.sqrt(2.0))) < share, dtype=np.float64)

    def _scatter(self, idx: NDArray[np.int64], seed: int) -> NDArray[np.float64]:
        """Each impact's strength relative to the mean, log-normal with
        ``bearing_impact_scatter`` the standard deviation of its log and mean 1: no two
        passes strike alike (the element's load and speed, its entry angle into the defect
        vary; Randall & Antoni 2011's model of a localized fault, section 3.1, has random
        amplitudes). The defect-size law gives the mean impact. Drawn for each pass from
        its index (sensor.noise, so cut-independent)."""
        z = self._pass_draws(seed + 2 ** 41, idx)
        return np.asarray(np.exp(self.scatter * z - 0.5 * self.scatter ** 2))

    def _pass_draws(self, key: int, idx: NDArray[np.int64]) -> NDArray[np.float64]:
        """noise(key, idx[0], len(idx)), paged: a block holds a few passes, and drawing a
        page of them for each block took a sixth of a data set's unit."""
        pages = self.pass_noise.get(key)
        if pages is None:
            pages = self.pass_noise[key] = NoisePages(key)
        return pages.take(int(idx[0]), int(idx.shape[0]))

    def _impulse(self, b: str, rpm: NDArray[np.float64]) -> NDArray[np.float64] | float:
        """Each impact's impulse at the centre of the load zone (N s): the one set, or a
        sized defect's (defect_impulse) at the shaft's speed at that impact."""
        if self.defect_mm[b] <= 0.0:
            return self.impulse[b]
        g, kind = self.geometry[b], self.kind[b]
        return np.array([defect_impulse(self.defect_mm[b], self.element_load[b],
                                        g.contact_speed_m_s(kind, r / 60.0), self.resonance_hz)
                         for r in rpm])

    def _cage(self, b: str, turns: NDArray[np.float64]) -> NDArray[np.float64]:
        """1 + m cos(2 pi FTF u): the load the elements carry past a fixed point as the cage
        turns, with one element larger than the rest (bearing_cage_modulation m), at shaft
        turns u (absolute, so cut-independent)."""
        ftf = self.geometry[b].orders()["ftf"]
        return np.asarray(1.0 + self.cage_modulation * np.cos(2.0 * math.pi * ftf * turns))

    def _share(self, b: str, turns: NDArray[np.float64],
               angle: NDArray[np.float64] | None) -> NDArray[np.float64]:
        """Each impact's share of the largest load, at its ``angle`` (_angle): an inner-race
        defect turns with the shaft through the load zone (centred at angle 0), a rolling
        element's with the cage; an outer-race defect sits where
        ``bearing<b>_defect_angle_deg`` puts it (0: the zone's centre); a cage fault is not
        load-bound."""
        kind, at = self.kind[b], self.defect_angle[b]
        if kind in ("inner", "ball") and angle is not None:
            return load_zone(angle, self.zone_factor)
        if kind == "outer":
            if at == 0.0 and self.zone_factor == 0.5:
                return np.ones_like(turns)
            return np.full_like(turns, float(load_zone(np.array(at), self.zone_factor)))
        return np.ones_like(turns)


def _with_carry(path: NDArray[np.float64], carry: NDArray[np.float64], n: int
                ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """A delayed path's block: the share that spilled past the last block's end added at
    its start; (its first ``n`` samples, what spills past this block's end)."""
    path[:carry.shape[0]] += carry
    return path[:n], path[n:].copy()


@numba.njit(cache=True)
def _ring(x: NDArray[np.float64], sos: NDArray[np.float64], zi: NDArray[np.float64]) -> None:
    """x through the second-order sections ``sos`` in place (direct form II transposed,
    state ``zi``), as scipy's sosfilt computes it, without its per-call overhead (a third of
    a block's physics)."""
    for j in range(x.shape[0]):
        y = x[j]
        for q in range(sos.shape[0]):
            o = sos[q, 0] * y + zi[q, 0]
            zi[q, 0] = sos[q, 1] * y - sos[q, 4] * o + zi[q, 1]
            zi[q, 1] = sos[q, 2] * y - sos[q, 5] * o
            y = o
        x[j] = y
