"""The low-frequency path: how the shafts' forces reach the accelerometer.

The gear mesh and the bearing impacts ring the casing's own mode (sensor.py); the forces
at the shafts' rate move the whole machine on its mounting. The machine (mass
``machine_mass_kg``: the casing with what it carries) on its foundation is one rigid-body
mode in the sensor's direction, at ``foundation_frequency_hz`` with damping ratio
``foundation_damping``, so the accelerance of a force F is

    A / F = (1 / M) s^2 / (s^2 + 2 zeta_f w_f s + w_f^2)

(a mass line above the mode, a spring line, acceleration ~ s^2 F / k, below it). ISO
20816-1 calls a foundation rigid when that mode lies at least 25 % above the running speed
(the default 40 Hz is rigid for a 4-pole machine), flexible when it lies below.

The path runs at the accelerometer's own samples, not on the casing path's fine grid: the
shaft-rate forces hold nothing above a few kHz (ten shaft orders, the motor's lines), where
the accelerometer's mounted resonance and anti-alias filter are flat to a fraction of a
per cent, so they are left out of this path. The forces are evaluated at each sample's
shaft angles (shaft_forces.py), the mode is one biquad (bilinear, pre-warped at its
frequency), and the result adds to the casing path's response before the sensor noise:
the accelerometer reads both. A machine without shaft-rate sources does not run it (its
samples are unchanged).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import signal

from gear_sim_ros.model.bearings import _ring as ring  # the same biquad cascade


def accelerance(params: Mapping[str, Any], f_hz: NDArray[np.float64]) -> NDArray[np.complex128]:
    """A / F (m/s^2 per N) of the continuous path at ``f_hz``."""
    s = 2j * np.pi * np.asarray(f_hz, dtype=np.float64)
    w = 2.0 * math.pi * float(params["foundation_frequency_hz"])
    z = float(params["foundation_damping"])
    return np.asarray(s * s / (s * s + 2.0 * z * w * s + w * w)
                      / float(params["machine_mass_kg"]))


class FoundationPath:
    """The rigid-body mode, streamed at the accelerometer's rate: force (N) in, m/s^2 out."""

    def __init__(self, params: Mapping[str, Any]) -> None:
        fa = float(params["accel_rate_hz"])
        f0 = float(params["foundation_frequency_hz"])
        if f0 >= 0.5 * fa:
            raise ValueError(f"foundation_frequency_hz {f0:g} is above half accel_rate_hz")
        w = 2.0 * fa * math.tan(math.pi * f0 / fa)
        b, a = signal.bilinear([1.0, 0.0, 0.0], [1.0, 2.0 * float(params["foundation_damping"])
                                                 * w, w * w], fs=fa)
        self.sos = np.asarray(signal.tf2sos(b, a), dtype=np.float64)
        self.zi = np.zeros((self.sos.shape[0], 2))
        self.set_params(params)

    def set_params(self, params: Mapping[str, Any]) -> None:
        self.gain = 1.0 / float(params["machine_mass_kg"])

    @property
    def ringing(self) -> bool:
        return bool(np.any(np.abs(self.zi) > 1e-15))

    def respond(self, force: NDArray[np.float64]) -> NDArray[np.float64]:
        """The acceleration at the samples of ``force`` (consecutive, after the last call's)."""
        out = np.array(force, dtype=np.float64)
        ring(out, self.sos, self.zi)
        return np.asarray(self.gain * out)

