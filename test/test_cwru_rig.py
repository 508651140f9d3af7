"""A machine without a mesh (``stages: 0``), bearing defects sized in millimetres and placed
in the load zone, and the cwru_rig preset that uses them (model/bearings.py, issue 33)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy import signal

from gear_sim_ros.analysis.envelope import squared_envelope, squared_envelope_spectrum
from gear_sim_ros.errors import ParameterError
from gear_sim_ros.io.reader import Recording
from gear_sim_ros.model.bearings import (
    Geometry,
    defect_impulse,
    largest_element_load,
    load_zone,
)
from gear_sim_ros.model.runner import GearboxRun
from gear_sim_ros.model.schema import resolve

from conftest import run_cli

G0 = 9.80665


def _accel(params: dict[str, object], seconds: float = 2.0) -> tuple[np.ndarray, float, dict]:
    box = GearboxRun(params)
    a = box.step(round(seconds * box.fs)).acceleration
    fa = float(box.params["accel_rate_hz"])
    return a[round(0.2 * fa):], fa, box.params


def _line(x: np.ndarray, fs: float, f: float) -> float:
    """The amplitude spectrum's largest bin within 1 % of f over its median around."""
    spec = np.abs(np.fft.rfft(x * np.hanning(x.size)))
    freqs = np.fft.rfftfreq(x.size, 1.0 / fs)
    near = np.abs(freqs - f) <= 0.01 * f
    around = (np.abs(freqs - f) <= 0.2 * f) & ~near
    return float(spec[near].max() / np.median(spec[around]))


def test_without_a_mesh_no_mesh_line_reaches_the_sensor_but_bearing_and_shaft_content_do(
        ) -> None:
    common = {"configure_by": "physical", "input_speed_rpm": 1800.0,
              "bearing1_fault": "inner", "bearing1_impulse_ns": 0.005,
              "shaft1_balance_grade": 16.0}
    geared, fs, p = _accel({**common, "stages": 1})
    bare, _, _ = _accel({**common, "stages": 0})
    mesh_hz = int(p["teeth1"]) * 30.0
    assert _line(geared, fs, mesh_hz) > 100.0        # the pair's mesh, geared
    assert _line(bare, fs, mesh_hz) < 5.0            # none without the mesh
    assert _line(bare, fs, 30.0) > 20.0              # the unbalance's 1x still arrives
    f, ses = squared_envelope_spectrum(bare, fs, (2000.0, 8000.0))
    bpfi = Geometry.skf_6205().orders()["bpfi"] * 30.0
    near = np.abs(f - bpfi) <= 0.02 * bpfi
    around = (np.abs(f - bpfi) <= 0.3 * bpfi) & ~near
    assert ses[near].max() > 20.0 * np.median(ses[around])   # and the bearing's impacts


def test_a_machine_without_a_mesh_records_no_mesh_topic_and_refuses_tooth_faults(
        tmp_path) -> None:
    out = tmp_path / "rig.mcap"
    done = run_cli("simulate", "--preset", "cwru_rig", "--duration-s", "0.5", "-o", str(out))
    assert done.returncode == 0, done.stderr
    with Recording(out) as rec:
        topics = set(rec.topics())
    assert {"/gear/acceleration", "/gear/tacho", "/gear/shaft1_speed"} <= topics
    assert not {"/gear/dte_um", "/gear/p", "/gear/mesh_force_n", "/gear/shaft2_speed"} & topics
    with pytest.raises(ParameterError, match="without a mesh"):
        resolve({"stages": 0, "crack1_severity": 0.3})
    with pytest.raises(ParameterError, match="bearing 2"):
        resolve({"stages": 0, "bearing2_fault": "outer", "bearing2_defect_mm": 0.2})


def test_the_defect_size_law_is_the_entry_exit_pulse_spectrum() -> None:
    """defect_impulse against the closed forms and a numerical Fourier transform of the
    pulse it states: the load falling linearly over dt = w / v, then back as a step."""
    q, v, fr = 20.0, 1.8, 3300.0
    w = 2 * math.pi * fr
    # short defect: half the rectangle's impulse, Q dt / 2
    tiny = 1e-4
    assert defect_impulse(tiny, q, v, fr) == pytest.approx(q * tiny * 1e-3 / v / 2, rel=1e-3)
    # long defect: the exit step alone, Q / w (within the entry ramp's share, 1 / theta)
    long_mm = 50.0
    theta = w * long_mm * 1e-3 / v
    assert defect_impulse(long_mm, q, v, fr) == pytest.approx(q / w, rel=1.5 / theta)
    for mm in (0.178, 0.356, 0.533, 0.711):
        dt = mm * 1e-3 / v
        t = np.linspace(0.0, dt, 200001)
        # the load lost: Q (t / dt) over the passage; its transform at w, numerically
        lost = q * t / dt
        spectrum = np.trapezoid(lost * np.exp(-1j * w * t), t)
        assert defect_impulse(mm, q, v, fr) == pytest.approx(abs(spectrum) * w / w, rel=1e-3)
    assert defect_impulse(0.0, q, v, fr) == 0.0


def test_stribeck_load_and_the_speeds_over_the_defect() -> None:
    g = Geometry.skf_6205()
    assert largest_element_load(90.0, g) == pytest.approx(5 * 90.0 / 9)
    o = g.orders()
    shaft = 30.0
    # the outer race sees the cage, the inner race the shaft less the cage
    assert g.contact_speed_m_s("outer", shaft) == pytest.approx(
        2 * math.pi * shaft * o["ftf"] * (39.0398 + 7.94004) / 2 * 1e-3, rel=1e-4)
    assert g.contact_speed_m_s("inner", shaft) == pytest.approx(
        2 * math.pi * shaft * (1 - o["ftf"]) * (39.0398 - 7.94004) / 2 * 1e-3, rel=1e-4)


def test_the_position_in_the_load_zone_sets_an_outer_race_defects_impacts() -> None:
    # Harris: [1 - (1 - cos psi) / (2 eps)]^1.5; 0.5 is the zero-clearance half zone
    psi = np.radians([0.0, 90.0, 180.0])
    assert np.allclose(load_zone(psi), [1.0, 0.0, 0.0])
    assert np.allclose(load_zone(psi, 2.0), [1.0, 0.75 ** 1.5, 0.5 ** 1.5])
    # one housing mode whatever the impact's direction: the load share alone sets the level
    base = {"preset": "cwru_rig", "accel_noise_density": 0.0, "bearing1_wear_n": 0.0,
            "bearing1b_wear_n": 0.0, "bearing1_fault": "outer", "bearing1_defect_mm": 0.178,
            "bearing_housing_horizontal_gain": 0.0}
    rms = {}
    for angle in (0.0, 90.0, 180.0):
        a, fs, _ = _accel({**base, "bearing1_defect_angle_deg": angle}, 1.5)
        hp = signal.sosfilt(signal.butter(4, 1500.0, "highpass", fs=fs, output="sos"), a)
        rms[angle] = float(np.std(hp[2000:]))
    share = load_zone(psi, 2.0)
    assert rms[90.0] / rms[0.0] == pytest.approx(share[1], rel=0.05)
    assert rms[180.0] / rms[0.0] == pytest.approx(share[2], rel=0.05)


def test_an_impact_splits_along_its_direction_between_the_housings_two_modes() -> None:
    """With the horizontal mode on, an outer-race defect's impact force acts along the
    defect's angle: @6 and @12 ring the vertical mode only (opposite in sign), @3 the
    horizontal one, and a defect at 45 degrees is, sample for sample, cos 45 of the first
    and sin 45 of the second at its own load share (the paths are linear, and the impacts
    fall on the same samples whatever the angle)."""
    base = {**QUIET_RIG, "bearing1_fault": "outer", "bearing1_defect_mm": 0.3,
            "accel2_bearing": "none", "bearing_housing_horizontal_gain": 1.5}
    a = {ang: _accel({**base, "bearing1_defect_angle_deg": ang}, 1.0)[0]
         for ang in (0.0, 45.0, 90.0, 180.0)}
    fs = float(resolve(base)["accel_rate_hz"])
    share = dict(zip((0.0, 45.0, 90.0, 180.0),
                     load_zone(np.radians([0.0, 45.0, 90.0, 180.0]), 2.0), strict=True))
    tol = 1e-7 * float(np.max(np.abs(a[0.0])))
    vertical, across = a[0.0] / share[0.0], a[90.0] / share[90.0]
    c = math.cos(math.radians(45.0))
    np.testing.assert_allclose(a[45.0], share[45.0] * c * (vertical + across), atol=tol)
    np.testing.assert_allclose(a[180.0], -share[180.0] * vertical, atol=tol)

    def peak_hz(x: np.ndarray) -> float:
        f, p = signal.welch(x, fs=fs, nperseg=2048)
        band = f > 1500.0
        return float(f[band][np.argmax(p[band])])

    p = resolve(base)
    assert peak_hz(a[0.0]) == pytest.approx(float(p["bearing_housing_frequency_hz"]), rel=0.03)
    assert peak_hz(a[90.0]) == pytest.approx(
        float(p["bearing_housing_horizontal_frequency_hz"]), rel=0.03)
    # the horizontal mode's own gain, against the same impacts without it
    off = _accel({**base, "bearing1_defect_angle_deg": 90.0,
                  "bearing_housing_horizontal_gain": 0.75}, 1.0)[0]
    np.testing.assert_allclose(off, 0.5 * a[90.0], atol=tol)


def test_unequal_balls_modulate_the_rolling_noise_at_the_cage_rate() -> None:
    """bearing_cage_modulation m: the rolling noise times 1 + m cos(2 pi FTF t), so its
    squared envelope carries a line at FTF of 2m / (1 + m^2 / 2) of its mean; its RMS
    stays (the same seed with m = 0); and nothing at FTF without it."""
    base = {**QUIET_RIG, "accel2_bearing": "none", "bearing1_wear_n": 0.1}
    fr = 1797.0 / 60.0
    ftf = Geometry.skf_6205().orders()["ftf"] * fr

    def reading(m: float) -> tuple[float, float]:
        a, fs, _ = _accel({**base, "bearing_cage_modulation": m}, 6.0)
        se = squared_envelope(a, fs, (1500.0, 5000.0))
        f, amp = squared_envelope_spectrum(a, fs, (1500.0, 5000.0))
        near = np.abs(f - ftf) <= 0.02 * ftf
        return float(np.max(amp[near]) / np.mean(se)), float(np.std(a))

    line, rms = reading(0.2)
    assert line == pytest.approx(0.4 / 1.02, rel=0.25)
    line0, rms0 = reading(0.0)
    assert line0 < 0.25 * line
    assert rms == pytest.approx(rms0, rel=0.03)


def test_each_impact_strikes_with_its_own_log_normal_strength() -> None:
    """bearing_impact_scatter s: each impact's strength is the mean one times a log-normal
    factor of log-sd s and mean 1. An outer race at 6 o'clock, nothing else ringing: the
    peaks of the rings, one per BPFO period, are those without it each times its factor
    (the impacts land on the same samples either way, the paths are linear)."""
    base = {**QUIET_RIG, "bearing1_fault": "outer", "bearing1_defect_mm": 0.3,
            "accel2_bearing": "none", "bearing_housing_horizontal_gain": 0.0,
            "bearing_cage_modulation": 0.0}
    bpfo = Geometry.skf_6205().orders()["bpfo"] * 1797.0 / 60.0

    def peaks(s: float) -> np.ndarray:
        a, fs, _ = _accel({**base, "bearing_impact_scatter": s}, 8.0)
        at, _ = signal.find_peaks(np.abs(a), distance=round(0.8 * fs / bpfo))
        return np.asarray(np.abs(a)[at])

    alike, spread = peaks(0.0), peaks(0.4)
    assert alike.size == spread.size > 600
    # the same impacts, each scaled: ring for ring, the factors drawn
    factor = spread / alike
    assert np.std(np.log(factor)) == pytest.approx(0.4, rel=0.1)
    assert np.mean(factor) == pytest.approx(1.0, abs=0.05)
    assert np.array_equal(peaks(0.0), alike)


def test_the_rig_preset_follows_its_slip_line_and_its_faults_are_diagnosed(tmp_path) -> None:
    p = resolve({"preset": "cwru_rig", "input_speed_rpm": 1730.0})
    assert float(p["input_torque_nm"]) == pytest.approx(3 * 745.7 / (2 * math.pi * 1730 / 60),
                                                        rel=1e-6)          # 3 hp
    assert int(p["stages"]) == 0 and float(p["accel_rate_hz"]) == 12000.0
    out = tmp_path / "ir14.mcap"
    done = run_cli("simulate", "--preset", "cwru_rig", "--set", "bearing1_fault=inner",
                   "--set", "bearing1_defect_mm=0.356", "--set", "input_speed_rpm=1772",
                   "--duration-s", "3", "-o", str(out))
    assert done.returncode == 0, done.stderr
    diag = run_cli("diagnose", str(out), "--json")
    assert diag.returncode == 0, diag.stderr
    result = json.loads(diag.stdout)
    assert result["fault"] == "inner", result
    # no mesh, so no mesh modulation in the raw envelope: all three methods read it
    assert {"drs", "cpw", "drs_kurtogram"} <= set(result["scores"]["inner"]), result["scores"]


QUIET_RIG = {"preset": "cwru_rig", "accel_noise_density": 0.0, "bearing1_wear_n": 0.0,
             "bearing1b_wear_n": 0.0, "shaft1_balance_grade": 0.0, "coupling1_offset_mm": 0.0,
             "motor_magnetic_force_n": 0.0, "accel2_housing_frequency_hz": 3300.0,
             "accel2_housing_damping": 0.02, "accel_cross_delay_ms": 0.25}


def _two(params: dict[str, object], blocks: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
    box = GearboxRun(params)
    got = [box.step(n) for n in blocks]
    return (np.concatenate([b.acceleration for b in got]),
            np.concatenate([b.acceleration2 for b in got]))


@pytest.mark.parametrize("bearing", ["1", "1b"])
def test_each_bearing_reaches_each_sensor_through_its_own_path(bearing: str) -> None:
    """With the two housings' resonances alike and nothing else sounding, the sensor on the
    other housing reads the faulty bearing's signal times accel_cross_gain, 0.25 ms (3
    samples at 12 kHz) later; the sensor on its own housing reads it whole."""
    params = {**QUIET_RIG, f"bearing{bearing}_fault": "outer", f"bearing{bearing}_defect_mm": 0.3}
    a1, a2 = _two(params, (20000,))
    own, other = (a1, a2) if bearing == "1" else (a2, a1)
    assert np.std(own) > 0.1
    np.testing.assert_allclose(other[3 + 2000:], 0.3 * own[2000:-3], rtol=1e-6,
                               atol=1e-9 * np.max(np.abs(own)))


def test_the_second_sensor_is_cut_independent_and_recorded_as_the_first(tmp_path) -> None:
    params = {"preset": "cwru_rig", "bearing1_fault": "inner", "bearing1_defect_mm": 0.2}
    a1, a2 = _two(params, (7000,))
    b1, b2 = _two(params, (1234, 3000, 2766))
    np.testing.assert_array_equal(a1, b1)
    np.testing.assert_array_equal(a2, b2)
    assert a2.shape == a1.shape and not np.array_equal(a1, a2)
    for name in ("rig.mcap", "rig.npz"):
        done = run_cli("simulate", "--preset", "cwru_rig", "--duration-s", "0.3", "-o",
                       str(tmp_path / name))
        assert done.returncode == 0, done.stderr
    with Recording(tmp_path / "rig.mcap") as rec:
        got = rec.series_of(["/gear/acceleration", "/gear/acceleration2"])
    t1, x1 = got["/gear/acceleration"]
    t2, x2 = got["/gear/acceleration2"]
    np.testing.assert_array_equal(t1, t2)
    assert x2.shape == x1.shape and np.std(x2) > 0
    npz = np.load(tmp_path / "rig.npz")
    np.testing.assert_array_equal(npz["acceleration2"], x2)
    np.testing.assert_array_equal(npz["accel2_time_s"], t2)


def test_a_second_sensor_where_the_machine_has_no_bearing_is_refused() -> None:
    with pytest.raises(ParameterError, match="accel2_bearing"):
        resolve({"preset": "cwru_rig", "accel2_bearing": "2"})
    with pytest.raises(ParameterError, match="first accelerometer"):
        resolve({"accel2_bearing": "1"})
    one = resolve({"preset": "phm09_two_stage"})
    assert one["accel2_bearing"] == "3"


def test_the_plot_stream_of_a_machine_without_a_mesh_has_no_virtual_pair_in_it() -> None:
    from gear_sim_ros.analysis.resample import StreamResampler
    from gear_sim_ros.io.stamped import PLOT_SIGNALS
    from gear_sim_ros.model.runner import GearboxRun
    from gear_sim_ros.nodes.plot_streams import MESH_SIGNALS, signal_rows

    box = GearboxRun({"preset": "cwru_rig"})
    block = box.step(round(0.2 * box.fs))
    rows = signal_rows(block, mesh=False)
    _, out = StreamResampler(box.fs, 1000.0, len(PLOT_SIGNALS)).push(rows)
    assert out.shape[1] > 100
    names = list(PLOT_SIGNALS)
    for i, name in enumerate(names):
        if name in MESH_SIGNALS:
            assert np.all(np.isnan(out[i])), name
        else:   # the shaft's speed, read through the same filter, untouched by the NaN
            assert np.all(np.isfinite(out[i])), name
    assert np.median(out[names.index("shaft1_speed_rpm")]) == pytest.approx(1797.0, rel=0.01)
    # a gearbox keeps every channel as the block has it
    assert np.array_equal(signal_rows(block), np.vstack([getattr(block, f) for f in names]))
