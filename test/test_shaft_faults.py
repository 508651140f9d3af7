"""The shaft-rate sources (unbalance, misalignment, bent shaft, looseness, the motor), the
low-frequency path that carries them, and their diagnosis."""

from __future__ import annotations

import json
import math
import subprocess
from pathlib import Path

import numpy as np
import pytest

from gear_sim_ros.analysis.severity import velocity_rms_mm_s
from gear_sim_ros.analysis.shaft_faults import read_shaft, velocity_spectrum
from gear_sim_ros.errors import ParameterError
from gear_sim_ros.model import foundation
from gear_sim_ros.model.integrator import StreamingIntegrator
from gear_sim_ros.model.population import fault_step, severity_of
from gear_sim_ros.model.runner import GearboxRun
from gear_sim_ros.model.schema import resolve
from gear_sim_ros.model.shaft_forces import motor_poles, pole_pass_hz

from conftest import executable, ros_env, run_cli

# the industrial preset with its own shaft-rate content off
QUIET = {"preset": "industrial", "shaft1_balance_grade": 0.0, "shaft2_balance_grade": 0.0,
         "coupling1_offset_mm": 0.0, "coupling2_offset_mm": 0.0, "motor_magnetic_force_n": 0.0}


def _accel(params: dict[str, object], seconds: float, blocks: int = 1) -> np.ndarray:
    integ = StreamingIntegrator(params)
    n = round(seconds * float(integ.params["sample_rate_hz"]))
    parts = [integ.step(n // blocks).acceleration for _ in range(blocks)]
    return np.concatenate(parts)


def test_a_gearbox_without_sources_gives_the_samples_it_gave_before() -> None:
    """Sums of squares of 0.45 s of acceleration, measured with the code before the shaft
    sources existed (commit 5c493de): the presets with their new sources set off, and the
    schema's defaults, one stage and two, bearing faults and all."""
    off = {**{f"shaft{k}_balance_grade": 0.0 for k in (1, 2, 3)},
           **{f"coupling{k}_offset_mm": 0.0 for k in (1, 2, 3)}, "motor_magnetic_force_n": 0.0,
           "accel2_bearing": "none"}     # and phm09's second sensor (issue 33)
    before = {"paper": ({}, 2520384656.085142),
              "paper_bearing": ({"bearing1_fault": "outer", "bearing1_impulse_ns": 0.01},
                                2521157281.796854),
              "two": ({"stages": 2, "bearing3_fault": "inner", "bearing3_impulse_ns": 0.01},
                      10081641741.574167),
              "phm09": ({"preset": "phm09_two_stage", **off}, 36204062.90458524),
              "ind_chip": ({"preset": "industrial", "chip1_fraction": 0.5,
                            "bearing2_wear_n": 5.0, **off}, 123528037.09562162)}
    for name, (params, sum_sq) in before.items():
        integ = StreamingIntegrator(params)
        a = np.concatenate([integ.step(3000).acceleration for _ in range(3)])
        assert float(np.sum(a * a)) == pytest.approx(sum_sq, rel=1e-9), name


def test_a_pure_unbalance_gives_the_velocity_the_path_predicts() -> None:
    """An added unbalance U on the input shaft is a force U w^2 at 1x; the 1x line of the
    sensor's velocity is |H(f)| U w^2 / w, H the foundation path's accelerance."""
    u_gmm = 8000.0
    params = {**QUIET, "shaft1_unbalance_gmm": u_gmm}
    v = resolve(params)
    a = _accel(params, 5.0)[51200:]          # past the start's transient
    fs = float(v["accel_rate_hz"])
    f, vel = velocity_spectrum(a, fs)
    f1 = float(v["input_speed_rpm"]) / 60.0
    j = int(np.argmin(np.abs(f - f1)))
    line = float(np.sqrt(np.sum(vel[j - 1:j + 2] ** 2) / 1.5))     # mm/s RMS
    w = 2 * math.pi * f1
    h = abs(foundation.accelerance(v, np.array([f1]))[0])
    want = 1000.0 * h * u_gmm * 1e-6 * w * w / w / math.sqrt(2.0)
    assert line == pytest.approx(want, rel=0.03)
    # and nothing at 2x beyond the mesh's own background
    j2 = int(np.argmin(np.abs(f - 2 * f1)))
    assert np.max(vel[j2 - 1:j2 + 2]) < 0.02 * line


def test_the_sources_do_not_depend_on_how_the_run_is_cut() -> None:
    params = {"preset": "industrial", "shaft1_unbalance_gmm": 3000.0, "bearing1_looseness": 0.5,
              "shaft2_bow_um": 50.0, "motor_broken_bars": 2}
    one = _accel(params, 0.4, blocks=1)
    many = _accel(params, 0.4, blocks=7)
    n = min(one.shape[0], many.shape[0])
    assert np.array_equal(one[:n], many[:n])


def test_each_source_has_its_signature_in_the_velocity_spectrum() -> None:
    """Unbalance: 1x; parallel misalignment: 2x over 1x; bent shaft: 1x with 2x;
    looseness: harmonics to 10x and half orders; broken bars: pole-pass sidebands."""
    def reading(extra: dict[str, object]) -> dict[str, float]:
        a = _accel({**QUIET, **extra}, 4.0)[51200:]
        vel = velocity_rms_mm_s(a, 51200.0, (10.0, 1000.0))
        r = read_shaft(a, 51200.0, 1480.0 / 60.0, vel, 0.01, line_hz=50.0)
        return {k: (x if r.present[k] else 0.0) for k, x in r.lines.items()}

    unb = reading({"shaft1_unbalance_gmm": 8000.0})
    assert unb["2x"] < 0.05 * unb["1x"] and unb["3x"] < 0.05 * unb["1x"]
    mis = reading({"coupling1_offset_mm": 0.3})
    assert mis["2x"] > mis["1x"] > 0.0 and mis["3x"] > 0.0
    bent = reading({"shaft1_bow_um": 300.0})
    assert 0.2 * bent["1x"] < bent["2x"] < 0.6 * bent["1x"]
    loose = reading({"bearing1_looseness": 0.8})
    assert sum(loose[f"{h}x"] > 0.0 for h in range(3, 11)) >= 6
    assert loose["0.5x"] > 0.0 or loose["1.5x"] > 0.0
    bars = reading({"motor_magnetic_force_n": 20.0, "motor_broken_bars": 4})
    assert bars["1x-fp"] > 0.0 and bars["1x+fp"] > 0.0


def test_a_speed_read_above_the_synchronous_one_gives_no_broken_bar_reading() -> None:
    """A motor at no load turns within a fraction of a per cent of its synchronous speed; a
    1x read just above it (1801 rpm on 60 Hz) suggests 2 poles, whose pole-pass frequency
    (60 Hz) puts the lower sideband below 0 Hz: said so, not an error."""
    fs = 12000.0
    t = np.arange(round(4.0 * fs)) / fs
    a = 0.05 * np.sin(2 * np.pi * (1801.0 / 60.0) * t)
    r = read_shaft(a, fs, 1801.0 / 60.0, 1.0, 0.01, line_hz=60.0)
    assert r.call != "broken_rotor_bar" and "1x-fp" not in r.lines
    assert any("outside the spectrum" in e for e in r.evidence), r.evidence


def test_the_poles_come_from_the_nominal_speed_not_a_1x_read_high() -> None:
    """A 4-pole motor given at 1797 rpm whose largest line in the +-2 % is at 1823 rpm
    (noise in a healthy record): the poles are the nominal speed's, 4, and a 1x above
    their synchronous speed is said to leave no slip; before, 1823 rpm gave 2 poles."""
    fs = 12000.0
    t = np.arange(round(10.0 * fs)) / fs
    a = 0.05 * np.sin(2 * np.pi * (1823.0 / 60.0) * t)
    r = read_shaft(a, fs, 1797.0 / 60.0, 1.0, 0.01, line_hz=60.0)
    assert r.call != "broken_rotor_bar"
    assert any("synchronous speed of 4 poles" in e and "no slip" in e for e in r.evidence), \
        r.evidence


def test_the_speed_is_refined_only_from_a_1x_that_stands_over_the_noise() -> None:
    """The largest line of the +-2 % is the shaft's only where it stands over its
    background: in noise alone the speed stays the nominal, said so, with no broken-bar
    reading (its f_p needs the slip); a 1x 1 % off the nominal over the same noise is read
    where it is. Before, the noise's largest bin gave a speed up to 2 % off."""
    fs, nominal = 12000.0, 1797.0 / 60.0
    noise = 0.02 * np.random.default_rng(3).standard_normal(round(10.0 * fs))
    r = read_shaft(noise, fs, nominal, 1.0, 0.01, line_hz=60.0)
    assert not r.speed_refined and r.speed_hz == nominal
    assert any("read at the nominal speed" in e for e in r.evidence), r.evidence
    assert "1x-fp" not in r.lines and r.summary()["speed_refined"] is False
    t = np.arange(noise.shape[0]) / fs
    shaft = 0.99 * nominal
    a = noise + 0.02 * np.sin(2 * np.pi * shaft * t)
    r = read_shaft(a, fs, nominal, 1.0, 0.01, line_hz=60.0)
    assert r.speed_refined and abs(r.speed_hz / shaft - 1.0) < 1e-3, r.speed_hz


def test_the_motor_has_the_poles_and_pole_pass_frequency_of_its_speed() -> None:
    assert motor_poles(60.0, 1797.0) == 4 and motor_poles(50.0, 1480.0) == 4
    assert motor_poles(50.0, 2950.0) == 2 and motor_poles(50.0, 980.0) == 6
    assert pole_pass_hz(60.0, 1797.0) == pytest.approx(4 * (30.0 - 29.95))


@pytest.mark.parametrize("params, message", [
    ({"coupling2_offset_mm": 0.1, "stages": 2}, "couplings 1 (motor to input shaft) and 3"),
    ({"shaft3_unbalance_gmm": 100.0}, "shafts 1 .. 2"),
    ({"bearing3_looseness": 0.5}, "bearing 3 is on shaft 3"),
    ({"motor_broken_bars": 2}, "motor_magnetic_force_n"),
    ({"bearing1_looseness": 1.5}, "[0, 1]"),
    ({"coupling1_offset_mm": -0.1}, "[0, 10] mm"),
])
def test_sources_off_the_train_or_out_of_range_are_refused(params: dict[str, object],
                                                          message: str) -> None:
    with pytest.raises(ParameterError, match=message.replace("[", r"\[").replace("]", r"\]")
                       .replace("(", r"\(").replace(")", r"\)")):
        resolve(params)


def test_the_ground_truth_names_each_shaft_fault_with_its_onset() -> None:
    run = GearboxRun({"preset": "industrial"})
    run.step(2000)
    healthy = run.condition(0.1)
    assert [f["type"] for f in healthy["shaft_faults"]] == ["misalignment", "misalignment"]
    assert all(f["within_tolerance"] for f in healthy["shaft_faults"])
    run.integ.set_params({"shaft1_unbalance_gmm": 5000.0, "bearing2b_looseness": 0.4,
                          "coupling2_offset_mm": 0.2})
    got = {(f["type"], f["shaft"]): f for f in run.condition(0.2)["shaft_faults"]}
    assert got[("unbalance", 1)]["severity"] == 5000.0 and got[("unbalance", 1)]["onset_s"] == 0.2
    assert got[("looseness", 2)]["bearing"] == "2b"
    assert not got[("misalignment", 2)]["within_tolerance"]


def test_a_data_set_template_sets_a_shaft_fault() -> None:
    assert severity_of("shaft1_unbalance") == "shaft1_unbalance_gmm"
    assert fault_step("coupling2_misalignment", 0, 0.2) == {"coupling2_offset_mm": 0.2}
    assert fault_step("bearing1b_looseness", 0, 0.5) == {"bearing1b_looseness": 0.5}


def test_diagnose_names_each_plant_fault_of_the_industrial_preset(tmp_path: Path) -> None:
    """The industrial preset healthy (zone A, nothing called) and with each fault at the size
    of docs/faults-and-scenarios.md's table: simulated two at a time, then diagnosed."""
    runs = {"none": [], "unbalance": ["shaft1_unbalance_gmm=12000"],
            "misalignment": ["coupling1_offset_mm=0.3"], "looseness": ["bearing1_looseness=0.8"],
            "bent_shaft": ["shaft1_bow_um=3000"], "broken_rotor_bar": ["motor_broken_bars=4"]}
    names = list(runs)
    for pair in (names[i:i + 3] for i in range(0, len(names), 3)):
        procs = {name: subprocess.Popen(
            [executable("gear_sim"), "simulate", "--preset", "industrial", "--duration-s", "3",
             *[x for s in runs[name] for x in ("--set", s)], "-o", str(tmp_path / name)],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=ros_env()) for name in pair}
        for name, proc in procs.items():
            _, err = proc.communicate(timeout=300)
            assert proc.returncode == 0, (name, err)
    from gear_sim_ros.apps.diagnose import diagnose_recording

    for truth in names:
        if truth == "unbalance":    # one through the command, as a user runs it
            p = run_cli("diagnose", str(tmp_path / truth), "--json")
            assert p.returncode == 0, p.stderr
            got = json.loads(p.stdout)
        else:                       # the others by the same code, in this process
            got = json.loads(json.dumps(diagnose_recording(str(tmp_path / truth)).summary()))
        assert got["fault"] == truth, (truth, got["shaft_faults"], got["iso_zone"])
        if truth == "none":
            assert got["iso_zone"] == "A", got
        elif truth != "broken_rotor_bar":
            assert got["iso_zone"] in ("B", "C", "D") and got["evidence"], got


def test_the_motor_slip_law_drops_the_speed_with_the_load() -> None:
    """The CWRU rig's motor: 1797 rpm unloaded-ish to 1730 at 3 hp, 4 poles at 60 Hz."""
    rated = 3 * 745.7 / (1730.0 * math.pi / 30.0)
    motor = {"configure_by": "physical", "motor_line_frequency_hz": 60.0, "motor_poles": 4,
             "motor_rated_slip": 70.0 / 1800.0, "motor_rated_torque_nm": rated}
    v = resolve({**motor, "input_speed_rpm": 1730.0})
    assert v["input_torque_nm"] == pytest.approx(rated)
    assert resolve({"input_torque_nm": 0.0}, base=v)["input_speed_rpm"] == pytest.approx(1800.0)
    half = resolve({"input_torque_nm": rated / 2}, base=v)
    assert half["input_speed_rpm"] == pytest.approx(1765.0)
    with pytest.raises(ParameterError, match="synchronous speed 1800"):
        resolve({"input_speed_rpm": 1850.0}, base=v)
    with pytest.raises(ParameterError, match="stall"):
        resolve({"input_torque_nm": 100 * rated}, base=v)
    with pytest.raises(ParameterError, match="configure_by = physical"):
        resolve({"motor_rated_slip": 0.03})
    # a live change of the load ramps the speed down with it
    integ = StreamingIntegrator({**motor, "input_speed_rpm": 1790.0})
    integ.step(200)
    integ.set_params({"input_torque_nm": rated}, ramp_s=0.0)
    blk = integ.step(200)
    assert blk.shaft1_speed_rpm[-1] == pytest.approx(1730.0, rel=1e-6)


def test_the_1x_phase_is_steady_for_a_rotating_force_and_not_for_noise() -> None:
    from gear_sim_ros.analysis.shaft_faults import one_x_phase_spread

    fs, f1 = 5000.0, 25.0
    t = np.arange(int(8 * fs)) / fs
    pulses = np.arange(0.0, 8.0, 1.0 / f1) + 0.003
    rng = np.random.default_rng(3)
    steady = np.cos(2 * np.pi * f1 * (t - 0.003) + 0.7) + 0.3 * rng.standard_normal(t.size)
    spread, windows = one_x_phase_spread(steady, fs, pulses, 1)
    assert windows >= 40 and spread < 5.0
    # a 1x whose phase jumps every revolution-window: a line the rotor does not carry
    jumps = rng.uniform(0, 2 * np.pi, size=t.size // 800 + 1)[np.arange(t.size) // 800]
    wander = np.cos(2 * np.pi * f1 * t + jumps)
    assert one_x_phase_spread(wander, fs, pulses, 1)[0] > 60.0


def test_an_imported_measurement_of_an_unbalance_is_named_as_the_simulated_one(
        tmp_path: Path) -> None:
    """The industrial preset's accelerometer with an unbalance, saved as a user's .npy and
    imported at its nominal speed: diagnose names it as it does the simulated recording."""
    a = _accel({"preset": "industrial", "shaft1_unbalance_gmm": 12000.0}, 3.0)[51200:]
    src = tmp_path / "unbalance.npy"
    np.save(src, a)
    rec = tmp_path / "imported"
    p = run_cli("import", str(src), "-o", str(rec), "--fs", "51200", "--units", "m/s2",
                "--rpm", "1480", "--preset", "industrial")
    assert p.returncode == 0, p.stderr
    p = run_cli("diagnose", str(rec), "--json")
    assert p.returncode == 0, p.stderr
    got = json.loads(p.stdout)
    assert got["fault"] == "unbalance" and got["iso_zone"] == "C", got
    assert "no tacho to check its phase" in got["evidence"][0], got["evidence"]
