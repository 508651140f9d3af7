"""Bearings' model: defect frequencies against the published figures and the formulas, the
impacts' arrival statistics, cut independence, and arrivals that follow the shaft angle."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gear_sim_ros.errors import GearSimError
from gear_sim_ros.model.bearings import Geometry, ImpactTrain, impact_times, load_zone
from gear_sim_ros.model.integrator import Block, StreamingIntegrator


def test_the_default_bearing_has_the_published_defect_frequencies() -> None:
    # Case Western Reserve's drive-end bearing (SKF 6205-2RS JEM), in multiples of shaft
    # speed as the data set lists them; its "rolling element" figure is 2 x BSF.
    g = Geometry.skf_6205()
    o = g.orders()
    assert o["bpfi"] == pytest.approx(5.4152, rel=1e-4)
    assert o["bpfo"] == pytest.approx(3.5848, rel=1e-4)
    assert o["ftf"] == pytest.approx(0.39828, rel=1e-4)
    assert g.impact_order("ball") == pytest.approx(4.7135, rel=1e-4)


def test_a_second_geometry_against_the_formulas() -> None:
    # An angular-contact bearing: 12 balls of 7.5 mm on 36 mm, 25 degrees.
    n, d, pd, a = 12, 7.5, 36.0, math.radians(25.0)
    o = Geometry(n, d, pd, 25.0).orders()
    r = d / pd * math.cos(a)
    assert o["bpfo"] == pytest.approx(n / 2 * (1 - r))
    assert o["bpfi"] == pytest.approx(n / 2 * (1 + r))
    assert o["bsf"] == pytest.approx(pd / (2 * d) * (1 - r * r))
    assert o["ftf"] == pytest.approx(0.5 * (1 - r))
    assert o["bpfo"] + o["bpfi"] == pytest.approx(n)   # every element passes one race or the other


@pytest.mark.parametrize(("elements", "d", "pd", "angle", "words"), [
    (2, 8.0, 39.0, 0.0, "at least 3"), (9, 40.0, 39.0, 0.0, "pitch diameter"),
    (9, 8.0, 39.0, 90.0, "contact angle")])
def test_impossible_geometries_are_refused_naming_the_value(elements: int, d: float,
                                                            pd: float, angle: float,
                                                            words: str) -> None:
    with pytest.raises(GearSimError, match=words):
        Geometry(elements, d, pd, angle)


def test_impacts_come_at_the_asked_period_with_the_asked_jitter() -> None:
    order, jitter = Geometry.skf_6205().impact_order("outer"), 0.015
    _, u = ImpactTrain(order, jitter, seed=7).until(20000.0)
    gaps = np.diff(u) * order          # inter-arrival times in periods
    n = gaps.size
    assert n > 70000
    assert np.mean(gaps) == pytest.approx(1.0, abs=4 * jitter / math.sqrt(n))
    assert np.std(gaps) == pytest.approx(jitter, rel=0.02)
    assert np.std(ImpactTrain(order, 0.0, seed=7).until(100.0)[1][1:] - np.arange(1, 359)
                  / order) < 1e-9, "without jitter, exactly periodic"


def test_a_train_asked_in_pieces_is_the_long_run_train() -> None:
    whole = ImpactTrain(5.4152, 0.02, seed=3).until(500.0)
    train = ImpactTrain(5.4152, 0.02, seed=3)
    rng = np.random.default_rng(1)
    edges = np.sort(rng.uniform(0.0, 500.0, 60))
    parts = [train.until(e) for e in [*edges, 500.0]]
    idx = np.concatenate([p[0] for p in parts])
    u = np.concatenate([p[1] for p in parts])
    assert np.array_equal(idx, whole[0]) and np.array_equal(u, whole[1])
    assert np.array_equal(idx, np.arange(idx.size))
    other = ImpactTrain(5.4152, 0.02, seed=4).until(500.0)[1]
    assert not np.array_equal(other[:10], u[:10]), "the seed chooses the slip"


def test_arrivals_follow_the_shaft_angle_through_a_run_up() -> None:
    # The shaft from 10 to 30 rev/s in 2 s: turns(t) = 10 t + 5 t^2.
    t = np.arange(0.0, 2.0, 1.0 / 51200.0)
    turns = 10.0 * t + 5.0 * t * t
    _, u = ImpactTrain(3.5848, 0.0, seed=0).until(float(turns[-1]))
    when = impact_times(turns, t, u)
    exact = (-10.0 + np.sqrt(100.0 + 20.0 * u)) / 10.0
    assert np.max(np.abs(when - exact)) < 1e-8
    rate = 1.0 / np.diff(when)
    assert rate[0] == pytest.approx(3.5848 * 10.0, rel=0.02)
    assert rate[-1] == pytest.approx(3.5848 * 30.0, rel=0.02)


def test_the_load_zone_is_the_lower_half_with_a_cosine_profile() -> None:
    angle = np.radians([0.0, 60.0, 89.9, 90.0, 135.0, 180.0, -60.0])
    q = load_zone(angle)
    assert q[0] == 1.0 and q[1] == pytest.approx(0.5 ** 1.5) and q[6] == q[1]
    assert np.all(q[3:6] < 1e-12) and 0.0 < q[2] < 0.01


def _run(params: dict[str, object], sizes: list[int]) -> Block:
    integ = StreamingIntegrator(params)
    return Block.concatenate([integ.step(n) for n in sizes])


@pytest.mark.parametrize("kind", ["outer", "inner", "ball"])
def test_a_bearing_fault_shows_in_the_casing_ses_where_the_raw_spectrum_shows_nothing(
        kind: str) -> None:
    from gear_sim_ros.analysis.envelope import peak_near, squared_envelope_spectrum

    rig = {"configure_by": "physical"}
    healthy = _run(rig, [400] * 200).acceleration
    blk = _run({**rig, "bearing1_fault": kind, "bearing1_impulse_ns": 0.02}, [400] * 200)
    a = blk.acceleration
    f_defect = Geometry.skf_6205().impact_order(kind) * float(blk.shaft1_speed_rpm[-1]) / 60.0
    freqs, ses = squared_envelope_spectrum(a, 51200.0, (3000.0, 6000.0))
    f_peak, peak = peak_near(freqs, ses, f_defect)
    background = np.median(ses[(freqs > 5.0) & (freqs < 1000.0)])
    assert abs(f_peak - f_defect) < 0.01 * f_defect and peak > 4 * background
    raw = np.abs(np.fft.rfft(a))
    rf = np.fft.rfftfreq(a.size, 1.0 / 51200.0)
    assert peak_near(rf, raw, f_defect)[1] < np.percentile(raw[(rf > 20) & (rf < 1000)], 99)
    assert np.std(a) < 1.1 * np.std(healthy), "masked by the gear mesh"


def test_bearing_impacts_are_cut_independent_and_a_zero_impulse_is_healthy() -> None:
    faulty = {"configure_by": "physical", "bearing2_fault": "inner", "bearing2_impulse_ns": 0.05,
              "bearing1_wear_n": 50.0}
    one = _run(faulty, [8000]).acceleration
    cut = _run(faulty, [333, 1000, 2667, 4000]).acceleration
    assert np.array_equal(one, cut)
    # through a run-up too: the fine grid's motion is the kernel's own, not interpolated
    def ramped(sizes: list[int]) -> np.ndarray:
        integ = StreamingIntegrator(faulty)
        integ.set_params({"input_speed_rpm": 4500.0}, ramp_s=0.3)
        return Block.concatenate([integ.step(n) for n in sizes]).acceleration
    assert np.array_equal(ramped([8000]), ramped([777, 1500, 2223, 3500]))
    zero = _run({**faulty, "bearing2_impulse_ns": 0.0, "bearing1_wear_n": 0.0},
                [2000]).acceleration
    assert np.array_equal(zero, _run({"configure_by": "physical"}, [2000]).acceleration)


def test_the_ground_truth_carries_the_bearing_fault_with_its_onset() -> None:
    from gear_sim_ros.model.runner import GearboxRun

    box = GearboxRun()
    box.step(2000)
    box.pop_conditions()
    box.set_params({"bearing2_fault": "ball", "bearing2_impulse_ns": 0.03})
    box.step(400)
    (fault,) = box.condition(0.12)["bearing_faults"]
    assert fault["type"] == "ball" and fault["severity"] == 0.03
    assert (fault["bearing"], fault["shaft"], fault["support"]) == ("2", 2, 1)
    assert fault["impact_order"] == pytest.approx(4.7135, rel=1e-4)
    box.set_params({"bearing2_impulse_ns": 0.0})
    assert box.condition(0.2)["bearing_faults"] == []


def test_a_fault_kind_it_does_not_know_is_refused_naming_the_allowed_ones() -> None:
    from gear_sim_ros.errors import ParameterError
    from gear_sim_ros.model.schema import resolve

    with pytest.raises(ParameterError, match="outer"):
        resolve({"bearing1_fault": "spall"})
    with pytest.raises(GearSimError, match="pitch diameter"):
        _run({"bearing1_element_diameter_mm": 50.0}, [10])


def test_the_bearing_indicators_flag_an_outer_race_fault_and_stay_low_while_healthy() -> None:
    from gear_sim_ros.analysis.condition import (
        GearboxView,
        IndicatorSettings,
        IndicatorStream,
        exceeded,
    )
    from gear_sim_ros.model.runner import GearboxRun
    from gear_sim_ros.model.schema import resolve

    v = resolve({"configure_by": "physical"})
    box = GearboxRun(dict(v))
    stream = IndicatorStream(IndicatorSettings.from_params(v), GearboxView.from_params(v))
    healthy, faulty = [], []
    for k in range(50 * 28):
        if k == 50 * 22:
            box.set_params({"bearing1_fault": "outer", "bearing1_impulse_ns": 0.02})
        blk = box.step(400)
        stream.add_tacho(blk.time_s, blk.tacho_v)
        stream.add_signal(blk.accel_time_s, blk.acceleration)
        for w in stream.windows():
            if w.shaft == 1 and not w.baseline:
                (healthy if w.time_s < 22.0 else faulty if w.start_s > 22.0 else []).append(w)
    limits = stream.thresholds(1, 5.0, 10.0, {})
    assert healthy and faulty
    assert all(exceeded({"bpfo": w.values["bpfo"]}, limits)[0] == 0 for w in healthy)
    flagged = [exceeded({n: w.values[n] for n in ("bpfo", "bpfi", "bsf", "ftf")}, limits)
               for w in faulty]
    assert all(level >= 1 and names[0] == "bpfo" for level, names in flagged)


def test_distributed_wear_adds_broadband_vibration_growing_with_speed() -> None:
    def band_rms(params: dict[str, object]) -> float:
        a = _run({"configure_by": "physical", **params}, [400] * 50).acceleration
        spec = np.abs(np.fft.rfft(a)) ** 2
        f = np.fft.rfftfreq(a.size, 1.0 / 51200.0)
        return float(np.sqrt(np.sum(spec[(f > 3000.0) & (f < 5000.0)])))

    slow, fast = {"input_speed_rpm": 2000.0}, {"input_speed_rpm": 4000.0}
    worn_slow = band_rms({**slow, "bearing1_wear_n": 200.0}) - band_rms(slow)
    worn_fast = band_rms({**fast, "bearing1_wear_n": 200.0}) - band_rms(fast)
    assert worn_slow > 0.0 and worn_fast > 1.5 * worn_slow
    from gear_sim_ros.model.runner import GearboxRun

    box = GearboxRun({"bearing2_wear_n": 30.0})
    box.step(400)
    assert box.condition(0.02)["wear"]["bearing2_wear_n"] == 30.0


def test_every_shaft_of_a_train_rests_on_two_bearings_each_at_its_own_frequencies() -> None:
    from gear_sim_ros.analysis.envelope import peak_near, squared_envelope_spectrum
    from gear_sim_ros.model.runner import GearboxRun

    # the PHM 2009 spur train on the default pair: shaft 3 turns at 1/3 x 48/80 of shaft 1
    train = {"stages": 2, "teeth1": 32, "teeth2": 96, "base_radius2_m": 0.15,
             "stage2_teeth1": 48, "stage2_teeth2": 80,
             "stage2_base_radius2_m": 0.05 * 80 / 48, "configure_by": "physical"}
    other = Geometry(12, 10.0, 52.0, 15.0)      # shaft 3's other support: another bearing
    geometry = {"bearing3b_elements": other.elements,
                "bearing3b_element_diameter_mm": other.element_diameter_mm,
                "bearing3b_pitch_diameter_mm": other.pitch_diameter_mm,
                "bearing3b_contact_angle_deg": other.contact_angle_deg}
    for name, kind, g in (("3", "outer", Geometry.skf_6205()), ("3b", "inner", other)):
        box = GearboxRun({**train, **geometry, f"bearing{name}_fault": kind,
                          f"bearing{name}_impulse_ns": 0.1})
        blk = box.step(100000)
        (truth,) = box.condition(float(blk.time_s[-1]))["bearing_faults"]
        assert (truth["bearing"], truth["shaft"], truth["type"]) == (name, 3, kind)
        shaft3_hz = float(np.mean(blk.shaft_speed(3)[-50000:])) / 60.0
        f_defect = g.impact_order(kind) * shaft3_hz
        a = blk.acceleration[blk.accel_time_s > 0.5]
        freqs, ses = squared_envelope_spectrum(a, 51200.0, (3000.0, 6000.0))
        f_peak, peak = peak_near(freqs, ses, f_defect)
        background = np.median(ses[(freqs > 5.0) & (freqs < 1000.0)])
        assert abs(f_peak - f_defect) < 0.01 * f_defect and peak > 4 * background, name
    # a shaft's two alike bearings: the same lines, but each fault its own slips
    one, other_support = (_run({"configure_by": "physical", f"bearing{b}_fault": "outer",
                                f"bearing{b}_impulse_ns": 0.02}, [4000]).acceleration
                          for b in ("1", "1b"))
    assert not np.array_equal(one, other_support)
    assert np.std(one) == pytest.approx(np.std(other_support), rel=0.1)


def test_a_bearing_on_a_shaft_the_train_does_not_have_is_refused() -> None:
    from gear_sim_ros.errors import ParameterError
    from gear_sim_ros.model.schema import resolve

    with pytest.raises(ParameterError, match=r"bearing 3 is on shaft 3.*shafts 1 \.\. 2"):
        resolve({"bearing3_fault": "outer"})
    with pytest.raises(ParameterError, match="bearing4b_wear_n"):
        resolve({"preset": "phm09_two_stage", "bearing4b_wear_n": 5.0})
    box = StreamingIntegrator({"bearing2_fault": "outer", "bearing2_impulse_ns": 0.01})
    with pytest.raises(ParameterError, match="bearing 3"):
        box.set_params({"bearing3_fault": "inner"})
    assert box.params["bearing2_fault"] == "outer", "a refused change leaves the others"


def test_a_scenario_on_a_preset_train_faults_a_bearing_of_its_third_shaft(tmp_path: object
                                                                          ) -> None:
    from pathlib import Path

    from gear_sim_ros.model.runner import GearboxRun
    from gear_sim_ros.model.scenario import Scenario

    path = Path(str(tmp_path)) / "shaft3.yaml"
    path.write_text("seed: 1\ninitial: {preset: phm09_two_stage}\nevents:\n"
                    "  - {at_s: 0.05, set: {bearing3b_fault: outer, bearing3b_impulse_ns: 0.05}}\n")
    box = GearboxRun(None, Scenario.load(str(path)))
    assert box.integ.params["stages"] == 2, "the scenario's preset is its gearbox"
    box.step(round(0.1 * float(box.integ.params["sample_rate_hz"])))
    faults = [f for c in box.pop_conditions() for f in c["bearing_faults"]]
    assert faults and faults[-1]["bearing"] == "3b" and faults[-1]["onset_s"] == pytest.approx(
        0.05, abs=1e-3)
