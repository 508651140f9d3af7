"""The streaming integrator: advance the gearbox block by block at a fixed output step.

    integ = StreamingIntegrator({"ra1": 3.2})
    first = integ.step(1000)      # samples 0 .. 999
    integ.set_params({"zeta": 0.05})
    second = integ.step(1000)     # samples 1000 .. 1999, new damping from sample 1000 on
    integ.set_params({"input_speed_rpm": 6000}, ramp_s=2.0)   # a run-up over 2 s

Speed and load are ramped, never jumped, when ``ramp_s`` > 0: Omega_h and F_m
go linearly from the value in force at the next sample to the new one, and the
mesh phase, the shaft angles and the tachometer stay continuous through it.

A train of several stages (``stages``, model/stages.py) is stage 1's integrator with
one integrator per later stage beside it, stepped over the same samples: each stage has
its own nominal time (its own f_n) on the common output grid, its speed and load ramps
are stage 1's scaled by the tooth ratios, and the casing accelerometer reads the sum of
every stage's response through its own casing path.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gear_sim_ros.errors import GearSimError
from gear_sim_ros.model import kernel
from gear_sim_ros.model.bearings import BearingPath, FineMotion
from gear_sim_ros.model.faults import tooth_tables
from gear_sim_ros.model.foundation import FoundationPath
from gear_sim_ros.model.gear_pair import GearPair
from gear_sim_ros.model.gearbox import Scale
from gear_sim_ros.model.kernel import layout
from gear_sim_ros.model.schema import RANGES, resolve
from gear_sim_ros.model.sensor import SECOND_SENSOR_SEED, Accelerometer, gearbox_rows
from gear_sim_ros.model.shaft_forces import ShaftForces
from gear_sim_ros.model.stages import FIXED_KEYS, stage_key, stage_values
from gear_sim_ros.model.stages import count as stage_count

FINE_OVERSAMPLING = 3   # the sensor chain's grid is at least this many times accel_rate_hz

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Block:
    """Consecutive output samples: time, the dimensionless state, and the gearbox's signals.

    Every array but ``accel_*`` has one value per sample of the output grid.
    ``accel_time_s``/``acceleration`` are the casing accelerometer's own samples
    that became available with this block (empty when sensors are off).
    ``stages`` holds stage 2, 3 ...'s own blocks in a train (their ``acceleration``:
    each stage's noise-free share of the casing signal); the fields above are stage 1's,
    the tacho and the acceleration the train's.
    """

    sample0: int
    tau: Array
    time_s: Array
    p: Array
    velocity: Array
    mesh_force: Array
    backlash: Array
    mesh_phase: Array          # theta_h mod 2 pi
    mesh_cycles: Array         # completed mesh cycles
    omega_h: Array             # instantaneous mesh frequency ratio
    dte_um: Array
    mesh_force_n: Array
    shaft1_angle_rad: Array
    shaft2_angle_rad: Array
    shaft1_speed_rpm: Array
    shaft2_speed_rpm: Array
    tacho_v: Array
    accel_time_s: Array
    acceleration: Array
    events: int = 0
    finite: bool = True
    stages: tuple[Block, ...] = ()
    # the second accelerometer's (accel2_bearing; empty without one), on the first's grid
    accel2_time_s: Array = field(default_factory=lambda: np.empty(0))
    acceleration2: Array = field(default_factory=lambda: np.empty(0))

    def __len__(self) -> int:
        return int(self.p.shape[0])

    def stage(self, s: int) -> Block:
        """Stage s's own block (1: this one)."""
        return self if s == 1 else self.stages[s - 2]

    def shaft_angle(self, shaft: int) -> Array:
        """Shaft ``shaft``'s angle in [0, 2 pi): 1 the input, stages + 1 the output."""
        return self.shaft1_angle_rad if shaft == 1 else self.stage(shaft - 1).shaft2_angle_rad

    def shaft_speed(self, shaft: int) -> Array:
        """Shaft ``shaft``'s speed in rpm."""
        return self.shaft1_speed_rpm if shaft == 1 else self.stage(shaft - 1).shaft2_speed_rpm

    @staticmethod
    def concatenate(blocks: list[Block]) -> Block:
        """Join consecutive blocks into one."""
        if not blocks:
            raise GearSimError("no blocks to concatenate")
        arrays = {f.name: np.concatenate([getattr(b, f.name) for b in blocks])
                  for f in fields(Block)
                  if f.name not in ("sample0", "events", "finite", "stages")}
        stages = tuple(Block.concatenate([b.stages[i] for b in blocks])
                       for i in range(len(blocks[0].stages)))
        return Block(sample0=blocks[0].sample0, events=sum(b.events for b in blocks),
                     finite=all(b.finite for b in blocks), stages=stages, **arrays)


@dataclass
class _Ramp:
    """A quantity linear in tau: value0 at sample k0, rate per tau, until sample k_end."""

    value0: float
    rate: float = 0.0
    k0: int = 0
    k_end: int | None = None
    target: float = 0.0

    def at(self, k: int, dts: float) -> float:
        if self.k_end is not None and k >= self.k_end:
            return self.target
        return self.value0 + self.rate * (k - self.k0) * dts

    def to(self, target: float, k: int, samples: int, dts: float) -> None:
        """Go from the value at sample k to ``target`` over ``samples`` samples (0: a step)."""
        now = self.at(k, dts)
        if samples <= 0 or target == now:
            self.value0, self.rate, self.k0, self.k_end, self.target = target, 0.0, k, None, target
            return
        self.value0, self.k0, self.k_end, self.target = now, k, k + samples, target
        self.rate = (target - now) / (samples * dts)

    def settle(self, k: int) -> None:
        """Past the end of the ramp: hold the target."""
        if self.k_end is not None and k >= self.k_end:
            self.value0, self.rate, self.k0, self.k_end = self.target, 0.0, self.k_end, None


def _rest_state(pair: GearPair) -> NDArray[np.float64]:
    """Static equilibrium under the mean load, at rest, mesh phase 0."""
    return np.array([pair.b0 + pair.fm, 0.0, 0.0, 0.0])


def _fine_every(n_sub: int, fs: float, fa: float) -> int:
    """The largest divisor of n_sub that keeps the fine grid >= FINE_OVERSAMPLING x fa."""
    best = 1
    for d in range(1, n_sub + 1):
        if n_sub % d == 0 and fs * n_sub / d >= FINE_OVERSAMPLING * fa:
            best = d
    return best


class _AccelSum:
    """Each stage's accelerometer samples summed as they become available: a stage's chain
    runs on its own fine grid, so at a block's end one stage may hold a sample more."""

    def __init__(self, stages: int) -> None:
        self.pending = [np.empty(0) for _ in range(stages)]
        self.emitted = 0

    def add(self, parts: list[Array]) -> tuple[int, Array]:
        """Append each stage's new samples; (first index, the sums now complete)."""
        self.pending = [np.concatenate([p, a]) if p.shape[0] else a
                        for p, a in zip(self.pending, parts, strict=True)]
        ready = min(p.shape[0] for p in self.pending)
        total = np.sum([p[:ready] for p in self.pending], axis=0)
        self.pending = [p[ready:] for p in self.pending]
        first, self.emitted = self.emitted, self.emitted + ready
        return first, total


class StreamingIntegrator:
    """Eq. 11 integrated by the compiled RK4 kernel, with the gearbox's signals around it.

    The output step is 2 pi natural_frequency_hz / sample_rate_hz in tau, fixed for
    the integrator's life. Model parameters may change between calls. With
    ``sensors`` the casing accelerometer runs too (it needs the fine mesh force).
    ``stage`` > 1: this is that later stage of a train, with ``params`` its own as a single
    pair (stages.stage_values); its acceleration is its noise-free share (the train adds the
    sensor's noise and ADC to the sum) and it carries its output shaft's bearings.
    """

    def __init__(self, params: Mapping[str, Any] | None = None,
                 state: NDArray[np.float64] | None = None, sensors: bool = True,
                 stage: int = 1) -> None:
        self.params = resolve(params)
        self.part_of_train = stage > 1
        self.no_mesh = stage_count(self.params) == 0
        self.pair = GearPair.from_resolved(self.params)
        self.scale = Scale.from_values(self.params)
        self.fs = float(self.params["sample_rate_hz"])
        self.sample_step_tau = 2.0 * math.pi * float(self.params["natural_frequency_hz"]) / self.fs
        self.sample_index = 0
        self.state = _rest_state(self.pair) if state is None else np.array(state, dtype=float)
        if self.state.shape[0] == 3:  # a state from before the cycle count was kept
            self.state = np.append(self.state, 0.0)
        f1, f2, self.faulty = tooth_tables(self.params)
        self.teeth_faults = (f1, f2)
        self.omega = _Ramp(self.pair.omega_h, target=self.pair.omega_h)
        self.load = _Ramp(self.pair.fm, target=self.pair.fm)
        fa = float(self.params["accel_rate_hz"])
        self.substeps = max(1, math.ceil(self.sample_step_tau / float(self.params["max_step_tau"])
                                         - 1e-9), math.ceil(FINE_OVERSAMPLING * fa / self.fs))
        self.fine_every = _fine_every(self.substeps, self.fs, fa)
        fine_rate = self.fs * self.substeps / self.fine_every
        self.accel = Accelerometer(self.params, fine_rate) if sensors else None
        self.two_sensors = str(self.params["accel2_bearing"]) != "none"
        self.accel2 = (Accelerometer(self.params, fine_rate, SECOND_SENSOR_SEED)
                       if sensors and self.two_sensors else None)
        self.bearings = BearingPath(self.params, fine_rate, stage) if sensors else None
        self.shafts = ShaftForces(self.params, stage) if sensors else None
        self.foundation = FoundationPath(self.params) if sensors else None
        self.downstream = [StreamingIntegrator(stage_values(self.params, s, RANGES),
                                               sensors=sensors, stage=s)
                           for s in range(2, stage_count(self.params) + 1)]
        self._sum = _AccelSum(1 + len(self.downstream)) if self.downstream and sensors else None
        self._sum2 = (_AccelSum(1 + len(self.downstream))
                      if self.downstream and self.accel2 is not None else None)
        self._pack()

    @property
    def step_tau(self) -> float:
        """The internal RK4 step in nominal time."""
        return self.sample_step_tau / self.substeps

    @property
    def tau(self) -> float:
        """Nominal time of the next sample to be emitted."""
        return self.sample_index * self.sample_step_tau

    def set_params(self, overrides: Mapping[str, Any], ramp_s: float | None = None) -> None:
        """Change parameters from the next sample on; the state is kept.

        All of ``overrides`` is validated before any takes effect (ParameterError).
        A change of speed or load ramps over ``ramp_s`` simulated seconds (default:
        the ``ramp_s`` parameter). What fixes the output step, the substeps or the
        sensor chain's design (read-only parameters) cannot change.
        """
        values = resolve(overrides, base=self.params)
        fixed = ["natural_frequency_hz", "sample_rate_hz", "accel_rate_hz", "max_step_tau",
                 "teeth1", "teeth2", "stages"]
        fixed += [stage_key(s, k) for s in range(2, len(self.downstream) + 2) for k in FIXED_KEYS]
        for name in fixed:
            if values[name] != self.params[name]:
                raise GearSimError(f"'{name}' fixes the time grid or the gearbox and cannot "
                                   "change on a running integrator; start a new one")
        pair = GearPair.from_resolved(values)
        ramp = float(values["ramp_s"]) if ramp_s is None else ramp_s
        samples = round(ramp * self.fs)
        k, dts = self.sample_index, self.sample_step_tau
        self.omega.to(pair.omega_h, k, samples, dts)
        self.load.to(pair.fm, k, samples, dts)
        self.params, self.pair = values, pair
        f1, f2, self.faulty = tooth_tables(values)
        self.teeth_faults = (f1, f2)
        if self.accel is not None:
            self.accel.set_params(values)
        if self.accel2 is not None:
            self.accel2.set_params(values)
        if self.bearings is not None:
            self.bearings.set_params(values)
        if self.shafts is not None and self.foundation is not None:
            self.shafts.set_params(values)
            self.foundation.set_params(values)
        self._pack()
        for s, later in enumerate(self.downstream, start=2):
            new = stage_values(values, s, RANGES)
            later.set_params({k: v for k, v in new.items() if later.params.get(k) != v},
                             ramp_s=ramp)

    def reset(self) -> None:
        """Back to rest at the static deflection, keeping the time grid and mesh phase."""
        phase = self.state[2:4].copy()
        self.state = _rest_state(self.pair)
        self.state[2:4] = phase
        for later in self.downstream:
            later.reset()

    def step(self, n: int) -> Block:
        """Emit the next n samples and advance past them."""
        if n < 0:
            raise GearSimError(f"sample count must be >= 0, got {n}")
        out = np.empty((layout.N_ROWS, n))
        fine = np.empty(n * self.substeps // self.fine_every)
        alpha = np.empty(n)            # dOmega_h/dtau of each sample (the bearings' motion)
        written, events, finite = 0, 0, True
        while written < n and finite:
            k = self.sample_index + written
            self.omega.settle(k)
            self.load.settle(k)
            ends = [e for e in (self.omega.k_end, self.load.k_end) if e is not None]
            count = min([n - written] + [e - k for e in ends])
            alpha[written:written + count] = self.omega.rate
            w, ev, finite = self._call(k, count, out, written,
                                       fine[written * self.substeps // self.fine_every:])
            written += w
            events += ev
        later = tuple(s.step(written) for s in self.downstream)
        return self._block(out, written, fine[:written * self.substeps // self.fine_every],
                           int(events), bool(finite) and all(b.finite for b in later), alpha,
                           later)

    def kernel_scalars(self) -> tuple[Array, NDArray[np.int64]]:
        """advance()'s packed scalars (kernel/layout.py) for its next call."""
        fpar, ipar = self._fpar, self._ipar
        fpar[layout.F_OM0], fpar[layout.F_ALPHA] = self.omega.value0, self.omega.rate
        fpar[layout.F_FM0], fpar[layout.F_FM_RATE] = self.load.value0, self.load.rate
        ipar[layout.I_K_OM], ipar[layout.I_K_FM] = self.omega.k0, self.load.k0
        return fpar, ipar

    def _call(self, k: int, count: int, out: Array, col0: int, fine: Array
              ) -> tuple[int, int, bool]:
        fpar, ipar = self.kernel_scalars()
        return kernel.advance(self.state, k, count, fpar, ipar, self._scales, self._coefs, out,
                              col0, fine, self.teeth_faults[0], self.teeth_faults[1])

    def _pack(self) -> None:
        """The kernel's scalars for the parameters in force (speed and load: per call)."""
        pair, rough = self.pair, self.pair.roughness
        fpar = np.zeros(layout.N_FPAR)
        fpar[layout.F_DTS] = self.sample_step_tau
        fpar[layout.F_B0], fpar[layout.F_EPS], fpar[layout.F_ZETA] = pair.b0, pair.epsilon, \
            pair.zeta
        fpar[layout.F_FAH] = pair.fah
        ipar = np.zeros(layout.N_IPAR, dtype=np.int64)
        ipar[layout.I_NSUB], ipar[layout.I_NGEAR1] = self.substeps, rough.n_gear1
        ipar[layout.I_POSITION] = int(rough.position)
        ipar[layout.I_Z1], ipar[layout.I_Z2] = self.scale.teeth1, self.scale.teeth2
        ipar[layout.I_MODEL] = pair.backlash_model
        ipar[layout.I_FINE_EVERY] = self.fine_every if self.accel is not None else 0
        ipar[layout.I_FAULTY] = int(self.faulty)
        self._fpar, self._ipar = fpar, ipar
        # C-contiguous: the W-M sums load them as vectors (kernel/lanes.py)
        self._scales = np.ascontiguousarray(rough.scales, dtype=np.float64)
        self._coefs = np.ascontiguousarray(rough.coefficients, dtype=np.float64)

    def _block(self, out: Array, n: int, fine: Array, events: int, finite: bool,
               alpha: Array, later: tuple[Block, ...] = ()) -> Block:
        k0 = self.sample_index
        sc = self.scale
        rpm_per_omega = sc.omega_n * 60.0 / (2 * math.pi)
        gearbox_rows(out, n, k0, self.sample_step_tau, self.fs, float(self.params["bc_um"]),
                     sc.force_n, rpm_per_omega / sc.teeth1, rpm_per_omega / sc.teeth2,
                     sc.teeth1, sc.teeth2, int(self.params["tacho_ppr"]),
                     int(self.params["tacho_shaft"]))
        accel_t, accel = np.empty(0), np.empty(0)
        accel2_t, accel2 = np.empty(0), np.empty(0)
        if self.accel is not None and fine.shape[0]:
            first_fine = k0 * self.substeps // self.fine_every + 1
            if self.no_mesh:
                # a machine without a mesh: the pair only turns the shaft; no tooth force
                # reaches the housing
                fine = np.zeros_like(fine)
            if self.bearings is not None and self.bearings.active and n:
                motion = FineMotion.of(out[layout.R_PH, :n], out[layout.R_CYC, :n],
                                       out[layout.R_OM, :n], alpha[:n], self.sample_step_tau,
                                       self.substeps // self.fine_every, sc.omega_n,
                                       (sc.teeth1, sc.teeth2))
                paths = self.bearings.forces(first_fine, motion)
                fine2 = fine + paths[-1] / sc.force_n
                fine = fine + paths[0] / sc.force_n
            else:
                fine2 = fine
            first, accel = self.accel.respond(fine, first_fine, sc.force_n)
            if self.accel2 is not None:
                _, accel2 = self.accel2.respond(fine2, first_fine, sc.force_n)
            assert self.shafts is not None and self.foundation is not None
            motion_rows = (out[layout.R_PH, :n], out[layout.R_CYC, :n], out[layout.R_OM, :n],
                           alpha[:n])
            if (self.shafts.active or self.foundation.ringing) and accel.shape[0]:
                # the shafts' forces move the machine on its foundation: the second path
                # the accelerometer reads, at its own samples
                force = self.shafts.force_at(first, accel.shape[0], motion_rows, k0,
                                             self.sample_step_tau, self.fs / self.accel.rate_hz,
                                             sc.omega_n, self.accel.rate_hz)
                moved = self.foundation.respond(force)
                accel = accel + moved
                if self.accel2 is not None:   # the machine moves under both sensors alike
                    accel2 = accel2 + moved
            self.shafts.remember(motion_rows)
            first2 = first
            if self._sum is not None:
                first, accel = self._sum.add([accel, *(b.acceleration for b in later)])
            if self._sum2 is not None:
                first2, accel2 = self._sum2.add([accel2, *(b.acceleration2 for b in later)])
            if not self.part_of_train:
                accel = self.accel.finish(first, accel)
                if self.accel2 is not None:
                    accel2 = self.accel2.finish(first2, accel2)
            accel_t = (first + np.arange(accel.shape[0])) / self.accel.rate_hz
            if self.accel2 is not None:
                accel2_t = (first2 + np.arange(accel2.shape[0])) / self.accel.rate_hz
        tacho = int(self.params["tacho_shaft"])
        if tacho > 2:   # read on a later stage's output shaft
            out[layout.R_TACHO, :n] = later[tacho - 3].tacho_v
        rows = out[:, :n]   # this block's own: the fields are views, no copies
        block = Block(k0, rows[layout.R_TAU], rows[layout.R_TIME], rows[layout.R_P],
                      rows[layout.R_V], rows[layout.R_FORCE], rows[layout.R_B],
                      rows[layout.R_PH], rows[layout.R_CYC], rows[layout.R_OM],
                      rows[layout.R_DTE_UM], rows[layout.R_FORCE_N], rows[layout.R_ANGLE1],
                      rows[layout.R_ANGLE2], rows[layout.R_RPM1], rows[layout.R_RPM2],
                      rows[layout.R_TACHO], accel_t, accel, events, finite, later,
                      accel2_t, accel2)
        self.sample_index += n
        return block


def simulate(params: Mapping[str, Any] | None, duration_tau: float,
             block_samples: int = 65536, sensors: bool = False) -> Block:
    """One run from rest over ``duration_tau`` (at least one sample)."""
    integ = StreamingIntegrator(params, sensors=sensors)
    total = max(1, math.floor(duration_tau / integ.sample_step_tau + 1e-9) + 1)
    blocks = []
    while total > 0:
        blk = integ.step(min(block_samples, total))
        blocks.append(blk)
        total -= len(blk)
        if not blk.finite:
            break
    return Block.concatenate(blocks)
