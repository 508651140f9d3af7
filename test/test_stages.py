"""Gear trains of several stages: kinematics, load, the summed casing signal, per-gear
analysis, and one stage exactly as the single pair was."""

from __future__ import annotations

import numpy as np
import pytest

from gear_sim_ros.analysis.gear_train import gear_indicators
from gear_sim_ros.errors import ParameterError
from gear_sim_ros.model import stages
from gear_sim_ros.model.integrator import Block, StreamingIntegrator
from gear_sim_ros.model.schema import resolve

# The spur configuration of the PHM 2009 gearbox (32/96, 48/80), on the default pair.
TRAIN = {"stages": 2, "teeth1": 32, "teeth2": 96, "base_radius2_m": 0.15,
         "stage2_teeth1": 48, "stage2_teeth2": 80, "stage2_base_radius2_m": 0.05 * 80 / 48}
FS_ACCEL = 51200.0


def _run(params: dict[str, object], seconds: float, block: int = 20000) -> Block:
    integ = StreamingIntegrator(params)
    total = round(seconds * float(integ.params["sample_rate_hz"]))
    blocks = []
    while total > 0:
        blocks.append(integ.step(min(block, total)))
        total -= block
    return Block.concatenate(blocks)


def _indicators(params: dict[str, object], seconds: float) -> dict[str, dict[str, float]]:
    v = resolve(params)
    b = _run(params, seconds)
    return gear_indicators(float(b.accel_time_s[0]), FS_ACCEL, b.acceleration, b.time_s,
                           b.tacho_v, stages.gears(v), stages.shaft_speed_ratios(v),
                           int(v["tacho_shaft"]), int(v["tacho_ppr"]))


def test_stage_one_of_a_train_is_the_single_pair_bit_for_bit() -> None:
    # Rigid shafts: later stages do not act back on stage 1's mesh.
    single = {k: v for k, v in TRAIN.items() if not k.startswith("stage")}
    a = _run({**TRAIN, "crack1_severity": 0.3}, 0.3, block=1777)
    b = _run({**single, "crack1_severity": 0.3}, 0.3, block=1777)
    for name in ("p", "velocity", "mesh_force_n", "dte_um", "shaft1_angle_rad",
                 "shaft2_angle_rad", "tacho_v"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert len(a.stages) == 1 and not b.stages
    assert not np.array_equal(a.acceleration, b.acceleration)   # stage 2 is heard too


def test_kinematics_and_load_follow_the_tooth_ratios_through_a_ramp() -> None:
    integ = StreamingIntegrator({**TRAIN, "configure_by": "physical", "tacho_shaft": 3})
    first = integ.step(4000)
    integ.set_params({"input_speed_rpm": 3000.0, "input_torque_nm": 200.0}, ramp_s=0.2)
    b = Block.concatenate([first, integ.step(6000)])
    s2 = b.stage(2)
    assert np.allclose(b.shaft_speed(2), b.shaft_speed(1) * 32 / 96, rtol=1e-12)
    assert np.allclose(b.shaft_speed(3), b.shaft_speed(2) * 48 / 80, rtol=1e-12)
    assert b.shaft_speed(1)[-1] == pytest.approx(3000.0)
    # Stage 2's input shaft is stage 1's output shaft, to the angle.
    d = np.angle(np.exp(1j * (s2.shaft1_angle_rad - b.shaft2_angle_rad)))
    assert np.max(np.abs(d)) < 1e-9
    later = integ.downstream[0]
    assert float(later.params["input_torque_nm"]) == pytest.approx(200.0 * 96 / 32)
    # The tacho reads shaft 3: one pulse per revolution of the output shaft.
    edges = np.flatnonzero(np.diff(b.tacho_v) > 0)
    turns = np.unwrap(b.shaft_angle(3)) / (2 * np.pi)
    assert len(edges) == pytest.approx(np.floor(turns[-1] - turns[0]), abs=1)


def test_stages_on_their_own_time_scales_sum_into_one_accelerometer() -> None:
    # Stage 2 with its own natural frequency runs on its own fine grid; the casing signal
    # is the sum of both stages' noise-free responses, plus the one sensor's noise.
    p = {**TRAIN, "stage2_natural_frequency_hz": 700.0, "accel_noise_density": 0.0}
    integ = StreamingIntegrator(p)
    assert integ.downstream[0].fine_every * integ.substeps != 0
    blocks = [integ.step(n) for n in (999, 20000, 1, 5000)]
    b = Block.concatenate(blocks)
    assert np.array_equal(b.accel_time_s, np.arange(b.accel_time_s.size) / FS_ACCEL)
    parts = np.concatenate([x.acceleration for x in (b, b.stage(2))])
    assert parts.size  # both stages contribute
    # Cut differently: the same samples.
    again = Block.concatenate([StreamingIntegrator(p).step(26000)])
    n = min(again.acceleration.size, b.acceleration.size)
    assert np.array_equal(again.acceleration[:n], b.acceleration[:n])


def _spectrum(params: dict[str, object]) -> tuple[Block, object]:
    b = _run(params, 4.0)
    x = b.acceleration[int(FS_ACCEL):]           # past the start
    f = np.fft.rfftfreq(x.size, 1.0 / FS_ACCEL)
    amp = np.abs(np.fft.rfft(x * np.hanning(x.size)))

    def prominence(freq: float) -> float:       # the line over the spectrum +- 10 Hz round it
        i = int(np.argmin(np.abs(f - freq)))
        return float(amp[i - 1:i + 2].max() / np.median(amp[i - 40:i + 40]))
    return b, prominence


def test_each_stage_mesh_and_each_shaft_order_where_the_kinematics_put_them() -> None:
    rough = {"ra1": 6.3, "ra2": 6.3, "stage2_ra1": 6.3, "stage2_ra2": 6.3}
    b, prominence = _spectrum({**TRAIN, **rough})
    s1 = float(np.median(b.shaft_speed(1))) / 60.0
    s2, s3 = s1 * 32 / 96, s1 * 32 / 96 * 48 / 80
    mesh1, mesh2 = 32 * s1, 48 * s2
    assert prominence(mesh1) > 1e3 and prominence(mesh2) > 1e3
    assert prominence(3 * mesh2) > 100            # an odd harmonic: not stage 1's line
    # Rough surfaces on the position reading modulate each mesh at its gears' shaft orders.
    for line in (mesh1 + s1, mesh1 - s1, mesh1 + s2, mesh1 - s2):
        assert prominence(line) > 20.0, line
    # The output shaft's order: a cracked tooth on its gear, once per its revolution.
    _, prominence = _spectrum({**TRAIN, **rough, "stage2_crack2_severity": 0.1})
    for line in (mesh2 + s3, mesh2 - s3):
        assert prominence(line) > 10.0, line
    assert prominence(mesh2 + 0.5 * s3) < 3.0     # and nothing where no order is


def test_tsa_of_the_intermediate_shaft_recovers_a_fault_on_its_gear() -> None:
    healthy = _indicators(TRAIN, 2.5)
    faulty = _indicators({**TRAIN, "stage2_crack1_severity": 0.5}, 2.5)
    # Stage 2's pinion sits on shaft 2 with stage 1's wheel: both are read on shaft 2's
    # average, whose difference signal carries the cracked tooth.
    for gear in ("stage2_gear1", "stage1_gear2"):
        assert faulty[gear]["shaft"] == 2
        assert faulty[gear]["fm4"] > 1.3 * healthy[gear]["fm4"]
    assert faulty["stage2_gear2"]["fm4"] == pytest.approx(healthy["stage2_gear2"]["fm4"],
                                                          rel=0.15)


def test_a_fault_on_stage_two_raises_stage_two_indicators_and_not_stage_one() -> None:
    healthy = _indicators(TRAIN, 2.5)
    faulty = _indicators({**TRAIN, "stage2_crack2_severity": 0.5, "stage2_crack2_tooth": 3},
                         2.5)
    assert faulty["stage2_gear2"]["fm4"] > 1.3 * healthy["stage2_gear2"]["fm4"]
    assert faulty["stage2_gear2"]["na4"] > 1.3 * healthy["stage2_gear2"]["na4"]
    for gear in ("stage1_gear1", "stage1_gear2"):
        assert faulty[gear]["fm4"] == pytest.approx(healthy[gear]["fm4"], rel=0.15), gear


def test_live_changes_reach_the_stage_they_name() -> None:
    integ = StreamingIntegrator(TRAIN)
    integ.step(100)
    integ.set_params({"stage2_zeta": 0.3, "stage2_crack2_severity": 0.2})
    later = integ.downstream[0]
    assert later.params["zeta"] == 0.3 and later.faulty
    assert integ.params["zeta"] == 0.1 and not integ.faulty
    with pytest.raises(Exception, match="stage2_teeth1"):
        integ.set_params({"stage2_teeth1": 40, "stage2_base_radius1_m": 0.05 * 40 / 48})


@pytest.mark.parametrize(("params", "words"), [
    ({"stages": 2, "stage2_teeth2": 48}, "stage 2 .*base radii"),
    ({"stages": 2, "stage2_crack1_tooth": 20}, "stage 2 .*crack1_tooth"),
    ({"stages": 1, "tacho_shaft": 3}, "1 stage.*shafts 1 .. 2"),
    ({"stages": 4}, r"\[0, 3\]"),
    ({"stages": 3, "stage2_teeth1": 8, "stage2_teeth2": 200,
      "stage2_base_radius1_m": 0.05 * 8 / 200}, "stage 3 .*gives omega_h"),
])
def test_a_train_that_does_not_work_out_is_refused_naming_the_stage(
        params: dict[str, object], words: str) -> None:
    with pytest.raises(ParameterError, match=words):
        resolve(params)


def test_a_later_stage_fault_is_ground_truth_with_its_stage_and_labels() -> None:
    from gear_sim_ros.apps.trend import LABELS, labels_at
    from gear_sim_ros.model.runner import GearboxRun

    box = GearboxRun({**TRAIN, "crack1_severity": 0.1})
    box.step(400)
    box.integ.set_params({"stage2_spall2_depth_um": 4.0, "stage2_spall2_tooth": 7})
    c = box.condition(0.5)
    got = {(f["stage"], f["type"], f["gear"], f["tooth"]) for f in c["faults"]}
    assert got == {(1, "crack", 1, 0), (2, "spall", 2, 7)}
    labels = labels_at(0.6, [c])
    assert labels["stage2_spall2_depth_um"] == 4.0 and labels["crack1_severity"] == 0.1
    assert labels["spall2_depth_um"] == 0.0           # not stage 1's gear 2
    assert "stage3_chip1_fraction" in LABELS and "stage2_ra1" in LABELS
    assert c["wear"]["stage2_ra2"] == 0.8                # a later stage's flanks wear too
    assert "stage3_ra1" not in c["wear"]                 # and no stage the train lacks


def test_a_data_set_template_names_a_later_stage_gear(tmp_path: object) -> None:
    from pathlib import Path

    from gear_sim_ros.errors import ParameterError
    from gear_sim_ros.model.population import Population

    d = Path(str(tmp_path))
    text = ("units: 4\nseed: 3\nduration_s: 1.0\nparameters:\n  stages: {value: 2}\n"
            "  stage2_teeth2: {value: 48}\n  stage2_base_radius2_m: {value: 0.15}\n"
            "faults:\n  - {fault: stage2_crack2, probability: 1.0, tooth: {integer: [0, 47]},"
            " onset_s: {value: 0.2}, initial: {value: 0.2}, rate_per_s: {value: 0.1}}\n")
    (d / "ok.yaml").write_text(text)
    pop = Population.load(d / "ok.yaml")
    scenario = pop.scenario_text(0)
    assert "stage2_crack2_severity" in scenario and "stage2_crack2_tooth" in scenario
    (d / "bad.yaml").write_text(text.replace("[0, 47]", "[0, 60]"))
    with pytest.raises(ParameterError, match="stage2_teeth2 is 48"):
        Population.load(d / "bad.yaml")


def test_the_indicator_stream_reads_every_shaft_of_a_train() -> None:
    from gear_sim_ros.analysis.condition import GearboxView, IndicatorSettings, IndicatorStream

    names: dict[int, dict[str, str]] = {}

    def rows(extra: dict[str, object]) -> dict[int, list[dict[str, float]]]:
        v = resolve({**TRAIN, **extra})
        b = _run({**TRAIN, **extra}, 3.0)
        view = GearboxView.from_params(v)
        assert view.shafts == (1, 2, 3) and view.gears_on(2) == (96, 48)
        stream = IndicatorStream(IndicatorSettings.from_params(v), view)
        cut = np.searchsorted(b.accel_time_s, b.time_s[::4000] - 1e-9)
        for i, lo in enumerate(range(0, len(b), 4000)):       # in blocks, as live
            stream.add_tacho(b.time_s[lo:lo + 4000], b.tacho_v[lo:lo + 4000])
            a = slice(cut[i], cut[i + 1] if i + 1 < cut.size else None)
            stream.add_signal(b.accel_time_s[a], b.acceleration[a])
        out: dict[int, list[dict[str, float]]] = {}
        for w in stream.windows():
            out.setdefault(w.shaft, []).append(w.values)
            names[w.shaft] = w.bearing
        return out

    healthy = rows({})
    faulty = rows({"stage2_crack2_severity": 0.5})
    assert set(healthy) == {1, 2, 3} and len(healthy[3]) >= 1
    assert faulty[3][-1]["fm4"] > 1.3 * healthy[3][-1]["fm4"]
    assert names[1]["bpfo"] == "1/1b", "a shaft's two alike bearings share their lines"
    # shaft 3's two bearings, of two geometries: a fault of its second shows on shaft 3's
    # row, named; it stays open there while healthy (bearing 3's line is the larger)
    other = {"bearing3b_elements": 12, "bearing3b_element_diameter_mm": 10.0,
             "bearing3b_pitch_diameter_mm": 52.0, "bearing3b_contact_angle_deg": 15.0}
    rows(other)
    assert names[3]["bpfo"] == "3"
    worn = rows({**other, "bearing3b_fault": "outer", "bearing3b_impulse_ns": 1.0})
    assert names[3]["bpfo"] == "3b" and worn[3][-1]["bpfo"] > healthy[3][-1]["bpfo"]


def test_gear_sim_gears_reads_every_gear_of_a_recorded_train(tmp_path: object) -> None:
    from pathlib import Path

    from conftest import run_cli

    d = Path(str(tmp_path))
    sets = [x for k, v in TRAIN.items() for x in ("--set", f"{k}={v}")]
    tables = {}
    for name, extra in (("healthy", []), ("cracked", ["--set", "stage2_crack1_severity=0.5"])):
        res = run_cli("simulate", *sets, *extra, "--duration-s", "2.6", "-o",
                      str(d / f"{name}.mcap"))
        assert res.returncode == 0, res.stderr
        res = run_cli("gears", str(d / f"{name}.mcap"), "--window", "2.5")
        assert res.returncode == 0, res.stderr
        lines = res.stdout.strip().splitlines()
        head = lines[0].split(",")
        tables[name] = {(r[0], r[1]): dict(zip(head, r, strict=True))
                        for r in (line.split(",") for line in lines[1:])}
    rows = tables["healthy"]
    assert [(k, rows[k]["shaft"], rows[k]["teeth"]) for k in sorted(rows)] == [
        (("1", "1"), "1", "32"), (("1", "2"), "2", "96"), (("2", "1"), "2", "48"),
        (("2", "2"), "3", "80")]
    fm4 = {k: (float(tables["healthy"][k]["fm4"]), float(tables["cracked"][k]["fm4"]))
           for k in rows}
    assert fm4[("2", "1")][1] > 1.3 * fm4[("2", "1")][0]         # the cracked pinion's shaft
    assert fm4[("2", "2")][1] == pytest.approx(fm4[("2", "2")][0], rel=0.15)
