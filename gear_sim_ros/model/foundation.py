"""The low-frequency path: how the shafts' forces reach the accelerometer.

The gear mesh and the bearing impacts ring the casing's own mode (sensor.py); the forces
at the shafts' rate move the whole machine on its mounting. The machine (mass
``machine_mass_kg``: the casing with what it carries) on its foundation is one rigid-body
mode in the sensor's direction, at ``foundation_frequency_hz`` with damping ratio
``foundation_damping``, so the accelerance of a force F is

    A / F = (1 / M) s^2 / (s^2 + 2 zeta_f w_f s + w_f^2)

(a mass line above the mode, a spring line, acceleration ~ s^2 F / k, below it), followed by
the accelerometer's mounted resonance and anti-alias filter as the casing path is. ISO
20816-1 calls a foundation rigid when that mode lies at least 25 % above the running speed
(the default 40 Hz is rigid for a 4-pole machine), flexible when it lies below.

It is the casing path's chain (sensor.Accelerometer) with the foundation's mode in place
of the casing's and 1/M as its gain, run on the same fine grid, read at the same samples
and added to the casing path's response before the sensor noise: the accelerometer reads
both. A machine without shaft-rate sources does not run it (its samples are unchanged).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from gear_sim_ros.model.sensor import Accelerometer, ChainDesign


class FoundationPath(Accelerometer):
    """The rigid-body path of a stage's shaft forces (N) to the accelerometer (m/s^2)."""

    def __init__(self, params: Mapping[str, Any], fine_rate_hz: float) -> None:
        super().__init__({**params, "casing_frequency_hz": params["foundation_frequency_hz"],
                          "casing_damping": params["foundation_damping"]}, fine_rate_hz)

    def set_params(self, params: Mapping[str, Any]) -> None:
        super().set_params(params)
        self.gain = 1.0 / float(params["machine_mass_kg"])

    def follow(self, other: Accelerometer) -> None:
        """At rest with nothing to carry: stand where ``other`` (the casing path on the same
        grid) stands, so its next samples line up with the other's (a settled chain with no
        input gives 0, exactly)."""
        self.zi = np.zeros_like(self.unit_zi)
        self.ring = np.zeros(4)
        self.last_fine, self.next_index = other.last_fine, other.next_index

    @property
    def ringing(self) -> bool:
        return self.zi is not None and bool(np.any(np.abs(self.zi) > 1e-15))


def design(params: Mapping[str, Any]) -> ChainDesign:
    """The path's continuous design (for sensor.model_response): the foundation's mode, the
    accelerometer's mount and low-pass."""
    return ChainDesign.from_params({**params, "casing_frequency_hz":
                                    params["foundation_frequency_hz"],
                                    "casing_damping": params["foundation_damping"]})
