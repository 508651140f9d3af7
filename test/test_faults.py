"""Tooth faults: each recurs once per revolution of its gear, at its tooth, with the signature
a vibration engineer expects on the accelerometer and the transmission error."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from gear_sim_ros.errors import ParameterError
from gear_sim_ros.model.faults import active, tooth_tables
from gear_sim_ros.model.integrator import Block, StreamingIntegrator
from gear_sim_ros.model.schema import resolve

MESH_HZ, TEETH = 850.0, 16
SHAFT_HZ = MESH_HZ / TEETH


def run(extra: dict[str, object], seconds: float = 2.0, cut: int = 4000) -> Block:
    integ = StreamingIntegrator({"accel_noise_density": 1e-3, **extra})
    return Block.concatenate([integ.step(cut) for _ in range(int(seconds * 20000 / cut))])


def sideband_ratio(b: Block, settle_s: float = 0.5) -> float:
    """Sum of the first six sidebands on each side of the mesh frequency over its level."""
    a = b.acceleration[b.accel_time_s > settle_s]
    w = np.hanning(a.size)
    spec = np.abs(np.fft.rfft(a * w)) * 2 / w.sum()
    f = np.fft.rfftfreq(a.size, 1 / 51200.0)

    def level(x: float) -> float:
        i = int(np.argmin(np.abs(f - x)))
        return float(spec[i - 2:i + 3].max())

    side = sum(level(MESH_HZ + k * SHAFT_HZ) + level(MESH_HZ - k * SHAFT_HZ) for k in range(1, 7))
    return side / level(MESH_HZ)


def test_crack_sidebands_rise_monotonically_with_severity_above_a_healthy_floor() -> None:
    healthy = sideband_ratio(run({}))
    ratios = [sideband_ratio(run({"crack1_tooth": 7, "crack1_severity": s}))
              for s in (0.05, 0.1, 0.2, 0.4)]
    assert healthy < 0.005                      # the surface's own shaft orders are tiny
    assert ratios[0] > 10 * healthy
    assert all(b > a for a, b in itertools.pairwise(ratios))


def test_crack_is_an_event_once_per_revolution_at_its_tooth() -> None:
    b = run({"crack1_tooth": 7, "crack1_severity": 0.4, "accel_noise_density": 0.0}, 1.0)
    h = run({"accel_noise_density": 0.0}, 1.0)
    diff = np.abs(b.mesh_force - h.mesh_force)
    cycles = b.mesh_cycles.astype(int)
    per_tooth = np.array([diff[(cycles % TEETH) == j].max() for j in range(TEETH)])
    assert int(np.argmax(per_tooth)) == 7       # the force changes first where the crack is
    # ... and it comes back every 16 mesh cycles: once per revolution of gear 1.
    hits = np.flatnonzero(np.diff((cycles % TEETH == 7).astype(int)) == 1)
    np.testing.assert_allclose(np.diff(hits) / 20000.0, 1 / SHAFT_HZ, rtol=2e-3)


def test_missing_tooth_is_a_larger_event_than_a_chip_and_both_exceed_healthy() -> None:
    def ptp(extra: dict[str, object]) -> float:
        b = run({"accel_noise_density": 0.0, **extra}, 1.0)
        return float(np.ptp(b.acceleration[b.accel_time_s > 0.3]))

    healthy, chip, missing = ptp({}), ptp({"chip2_tooth": 3, "chip2_fraction": 0.3}), ptp(
        {"chip2_tooth": 3, "chip2_fraction": 1.0})
    assert healthy < chip < missing


def test_spall_enters_as_transmission_error_on_its_tooth() -> None:
    depth = 20.0
    b = run({"spall2_tooth": 5, "spall2_depth_um": depth, "accel_noise_density": 0.0}, 0.5)
    h = run({"accel_noise_density": 0.0}, 0.5)
    assert np.ptp(b.acceleration) > np.ptp(h.acceleration)
    # The published DTE carries the deviation, on gear 2's tooth 5 only.
    on_tooth = (b.mesh_cycles.astype(int) % TEETH) == 5
    extra = b.dte_um - h.dte_um - 1000.0 * (b.p - h.p)
    assert np.max(extra[on_tooth]) == pytest.approx(depth, rel=0.02)
    assert np.max(np.abs(extra[~on_tooth])) < 1e-9


def test_faulty_runs_cut_into_blocks_equal_one_long_run() -> None:
    faults = {"crack1_tooth": 3, "crack1_severity": 0.3, "spall2_tooth": 9,
              "spall2_depth_um": 10.0, "chip1_tooth": 11, "chip1_fraction": 0.5}
    a, b = run(faults, 0.6, 4000), run(faults, 0.6, 1500)
    for name in ("p", "velocity", "mesh_force", "dte_um", "acceleration"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


@pytest.mark.parametrize("values, words", [
    ({"crack1_tooth": 16}, ["crack1_tooth", "16", "0 .. 15"]),
    ({"chip2_tooth": 40, "teeth2": 32, "base_radius2_m": 0.1}, ["chip2_tooth", "0 .. 31"]),
    ({"crack1_severity": 1.5}, ["crack1_severity", "out of range"]),
    ({"spall1_depth_um": -1.0}, ["spall1_depth_um", "out of range"]),
])
def test_faults_on_teeth_that_do_not_exist_or_with_bad_severity_are_refused(
        values: dict[str, object], words: list[str]) -> None:
    with pytest.raises(ParameterError) as err:
        resolve(values)
    for w in words:
        assert w in str(err.value)


def test_active_faults_and_tables() -> None:
    v = resolve({"crack1_tooth": 7, "crack1_severity": 0.2, "spall2_depth_um": 5.0})
    assert active(v) == [
        {"type": "crack", "gear": 1, "tooth": 7, "severity": 0.2, "unit": ""},
        {"type": "spall", "gear": 2, "tooth": 0, "severity": 5.0, "unit": "um"}]
    f1, f2, faulty = tooth_tables(v)
    assert faulty and f1[7, 0] == 0.2 and f2[0, 2] == pytest.approx(5.0 / 1000.0)
    assert not tooth_tables(resolve({}))[2]
