"""ISO 20816-3 severity: the velocity RMS of an acceleration over the standard's band."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gear_sim_ros.analysis.severity import (
    GROUP2_RIGID_MM_S,
    iso_band_hz,
    iso_zone,
    velocity_rms_mm_s,
)
from gear_sim_ros.errors import GearSimError

FS = 12000.0


def test_a_tone_gives_the_velocity_its_integral_predicts() -> None:
    t = np.arange(int(10 * FS)) / FS
    amp, f = 2.0, 29.95          # m/s^2 at the shaft rate
    a = amp * np.sin(2 * np.pi * f * t)
    expected = 1000.0 * amp / (2 * np.pi * f) / math.sqrt(2.0)
    assert velocity_rms_mm_s(a, FS, (10.0, 1000.0)) == pytest.approx(expected, rel=2e-3)


def test_only_the_band_counts() -> None:
    t = np.arange(int(10 * FS)) / FS
    inside = 1.0 * np.sin(2 * np.pi * 100.0 * t)
    below = 5.0 * np.sin(2 * np.pi * 4.0 * t)       # under 10 Hz: a slow drift
    above = 50.0 * np.sin(2 * np.pi * 3000.0 * t)   # a bearing resonance
    v = velocity_rms_mm_s(inside + below + above, FS, (10.0, 1000.0))
    assert v == pytest.approx(velocity_rms_mm_s(inside, FS, (10.0, 1000.0)), rel=1e-3)
    assert iso_band_hz(300.0) == (2.0, 1000.0) and iso_band_hz(1797.0) == (10.0, 1000.0)


def test_zones_and_refusals() -> None:
    assert [iso_zone(v) for v in (0.5, 1.4, 2.1, 2.8, 4.49, 4.5, 9.0)] == \
        ["A", "B", "B", "C", "C", "D", "D"]
    assert iso_zone(float("nan")) == ""
    assert GROUP2_RIGID_MM_S == (1.4, 2.8, 4.5)
    with pytest.raises(GearSimError, match="boundaries"):
        iso_zone(1.0, (2.8, 1.4, 4.5))
    assert math.isnan(velocity_rms_mm_s(np.ones(100), FS, (10.0, 1000.0)))


def _from_velocity_lines(lines: dict[float, float], f: float = 24.7, seconds: float = 10.0,
                         noise: float = 0.02) -> np.ndarray:
    """An acceleration (m/s^2) whose velocity has these shaft-order lines (mm/s RMS)."""
    t = np.arange(int(seconds * FS)) / FS
    a = np.zeros(t.size)
    for order, v in lines.items():
        w = 2 * np.pi * order * f
        a += v * math.sqrt(2.0) / 1000.0 * w * np.cos(w * t + 0.3 * order)
    return a + noise * np.random.default_rng(1).standard_normal(t.size)


@pytest.mark.parametrize(("lines", "call"), [
    ({1: 3.0, 2: 0.3, 3: 0.1}, "unbalance"),
    ({1: 2.0, 2: 2.5, 3: 0.6}, "misalignment"),
    ({1: 2.0, 2: 0.8, 3: 0.6, 4: 0.5, 5: 0.5, 6: 0.4, 7: 0.3, 0.5: 0.3, 1.5: 0.25},
     "looseness"),
    ({1: 0.9, 2: 0.2}, "none"),                      # zone A: nothing to act on
    ({1: 1.2, 2: 0.2, 3: 0.1, 12.5: 2.5}, "none"),    # zone B, the energy is not the shaft's
])
def test_shaft_faults_are_named_by_their_orders(lines: dict[float, float], call: str) -> None:
    from gear_sim_ros.analysis.shaft_faults import read_shaft

    a = _from_velocity_lines(lines)
    overall = velocity_rms_mm_s(a, FS, (10.0, 1000.0))
    got = read_shaft(a, FS, 24.7 * 1.01, overall, GROUP2_RIGID_MM_S[0])   # nominal 1 % off
    assert got.call == call, (got.call, got.evidence)
    assert got.speed_hz == pytest.approx(24.7, abs=0.1)
    assert got.lines["1x"] == pytest.approx(lines[1], rel=0.02)
    if 2 in lines:
        assert got.lines["2x"] == pytest.approx(lines[2], rel=0.02)


@pytest.mark.parametrize("seconds", [10.0, 1.0])
def test_a_slow_drift_that_does_not_fit_the_record_stays_out_of_the_band(seconds: float
                                                                         ) -> None:
    """One FFT sees the record as periodic: a 4.37 Hz drift that does not fit it a whole
    number of times leaks into the band as 1/f, and the integration's 1/f makes it 1/f^2.
    Unweighted, the 10-1000 Hz velocity of a 100 Hz tone under it read 1.7 times the
    tone's (10 s) and 2.7 times (1 s, a live window); a Tukey window's short tapers read
    1.0 and 4.1. Hann-weighted, the tone's."""
    t = np.arange(int(seconds * FS)) / FS
    inside = 1.0 * np.sin(2 * np.pi * 100.0 * t)
    drift = 5.0 * np.sin(2 * np.pi * 4.37 * t + 0.3)
    expected = 1000.0 / (2 * np.pi * 100.0) / math.sqrt(2.0)
    assert velocity_rms_mm_s(inside + drift, FS, (10.0, 1000.0)) == pytest.approx(
        expected, rel=0.01)
