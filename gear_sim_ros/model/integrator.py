"""The streaming integrator: advance the gear pair block by block at a fixed output step.

    integ = StreamingIntegrator({"ra1": 3.2})
    first = integ.step(1000)      # samples 0 .. 999
    integ.set_params({"zeta": 0.05})
    second = integ.step(1000)     # samples 1000 .. 1999, new damping from sample 1000 on
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gear_sim_ros.errors import GearSimError
from gear_sim_ros.model import kernel
from gear_sim_ros.model.gear_pair import GearPair
from gear_sim_ros.model.schema import resolve


@dataclass(frozen=True)
class Block:
    """Consecutive output samples: nominal time, physical time and the four signals."""

    sample0: int
    tau: NDArray[np.float64]
    time_s: NDArray[np.float64]
    p: NDArray[np.float64]
    velocity: NDArray[np.float64]
    mesh_force: NDArray[np.float64]
    backlash: NDArray[np.float64]
    events: int = 0
    finite: bool = True

    def __len__(self) -> int:
        return int(self.p.shape[0])

    @staticmethod
    def concatenate(blocks: list[Block]) -> Block:
        """Join consecutive blocks into one."""
        if not blocks:
            raise GearSimError("no blocks to concatenate")
        cat = np.concatenate
        return Block(blocks[0].sample0, cat([b.tau for b in blocks]),
                     cat([b.time_s for b in blocks]), cat([b.p for b in blocks]),
                     cat([b.velocity for b in blocks]), cat([b.mesh_force for b in blocks]),
                     cat([b.backlash for b in blocks]), sum(b.events for b in blocks),
                     all(b.finite for b in blocks))


def _rest_state(pair: GearPair) -> NDArray[np.float64]:
    """Static equilibrium under the mean load, at rest, mesh phase 0."""
    return np.array([pair.b0 + pair.fm, 0.0, 0.0])


class StreamingIntegrator:
    """Eq. 11 integrated by the compiled RK4 kernel, keeping its state between calls.

    The output step is 2 pi natural_frequency_hz / sample_rate_hz in tau, fixed for
    the integrator's life. Model parameters may change between calls.
    """

    def __init__(self, params: Mapping[str, Any] | None = None,
                 state: NDArray[np.float64] | None = None) -> None:
        self.params = resolve(params)
        self.pair = GearPair.from_params(self.params)
        self.sample_step_tau = (2.0 * math.pi * float(self.params["natural_frequency_hz"])
                                / float(self.params["sample_rate_hz"]))
        self.sample_index = 0
        self.state = _rest_state(self.pair) if state is None else np.array(state, dtype=float)
        self._fix_substeps()

    def _fix_substeps(self) -> None:
        self.substeps = max(1, math.ceil(self.sample_step_tau / float(self.params["max_step_tau"])
                                         - 1e-9))

    @property
    def step_tau(self) -> float:
        """The internal RK4 step in nominal time."""
        return self.sample_step_tau / self.substeps

    @property
    def tau(self) -> float:
        """Nominal time of the next sample to be emitted."""
        return self.sample_index * self.sample_step_tau

    def set_params(self, overrides: Mapping[str, Any]) -> None:
        """Change parameters from the next sample on; the state is kept.

        All of ``overrides`` is validated before any takes effect (ParameterError).
        The output step (natural_frequency_hz, sample_rate_hz) cannot change.
        """
        values = resolve(overrides, base=self.params)
        for name in ("natural_frequency_hz", "sample_rate_hz"):
            if values[name] != self.params[name]:
                raise GearSimError(f"'{name}' fixes the output step and cannot change "
                                   "on a running integrator; start a new one")
        pair = GearPair.from_params(values)
        self.params, self.pair = values, pair
        self._fix_substeps()

    def reset(self) -> None:
        """Back to rest at the static deflection, keeping the time grid."""
        self.state = _rest_state(self.pair)

    def step(self, n: int) -> Block:
        """Emit the next n samples and advance past them."""
        if n < 0:
            raise GearSimError(f"sample count must be >= 0, got {n}")
        out = np.empty((4, n))
        pair = self.pair
        written, events, finite = kernel.advance(
            self.state, self.sample_index, n, 0.0, self.sample_step_tau, self.substeps,
            pair.roughness.frequencies, pair.roughness.coefficients, pair.b0, pair.epsilon,
            pair.zeta, pair.fm, pair.fah, pair.omega_h, pair.backlash_model,
            out[0], out[1], out[2], out[3])
        idx = self.sample_index + np.arange(written)
        tau = np.asarray(idx * self.sample_step_tau, dtype=np.float64)
        time_s = np.asarray(idx / float(self.params["sample_rate_hz"]), dtype=np.float64)
        block = Block(self.sample_index, tau, time_s, out[0, :written], out[1, :written],
                      out[2, :written], out[3, :written], int(events), bool(finite))
        self.sample_index += written
        return block


def simulate(params: Mapping[str, Any] | None, duration_tau: float,
             block_samples: int = 65536) -> Block:
    """One run from rest over ``duration_tau`` (at least one sample)."""
    integ = StreamingIntegrator(params)
    total = max(1, math.floor(duration_tau / integ.sample_step_tau + 1e-9) + 1)
    blocks = []
    while total > 0:
        blk = integ.step(min(block_samples, total))
        blocks.append(blk)
        total -= len(blk)
        if not blk.finite:
            break
    return Block.concatenate(blocks)
