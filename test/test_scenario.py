"""Scenarios: a YAML timeline, checked before anything runs, the same samples live and
offline, and the ground truth recorded beside the signals."""

from __future__ import annotations

import signal
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray

from gear_sim_ros.io.layout import unpack_pairs
from gear_sim_ros.io.reader import Recording
from gear_sim_ros.model.runner import GearboxRun
from gear_sim_ros.model.scenario import Scenario, ScenarioError
from gear_sim_ros.nodes.gear_node import telemetry_qos

from conftest import run_cli
from rosutil import NodeProcess, ros_node, spin_until, wait_for

GOOD = """seed: 1
initial: {input_speed_rpm: 3000}
events:
  - {at_s: 0.2, set: {crack1_tooth: 7, crack1_severity: 0.05}}
  - {at_s: 0.2, over_s: 0.8, ramp: {crack1_severity: 0.4}}   # linear from the value in force
  - {at_s: 0.5, over_s: 0.4, ramp: {ra2: 6.4}}
  - {at_s: 1.1, over_s: 0.3, ramp: {input_speed_rpm: 4000}}
"""


def write(tmp_path: Path, text: str, name: str = "s.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize("text, words", [
    ("events: [\n  {at_s: 1, set: {ra1: 2}\n", ["s.yaml:3", "not valid YAML"]),
    ("events:\n  - {at_s: 1, set: {no_such: 2}}\n", ["s.yaml:2", "unknown parameter 'no_such'"]),
    ("events:\n  - {at_s: 1, set: {crack1_tooth: 16}}\n", ["s.yaml:2", "crack1_tooth",
                                                          "0 .. 15"]),
    ("events:\n  - {at_s: 0, set: {}}\n  - {at_s: 1, over_s: 2, ramp: {crack1_severity: 1.4}}\n",
     ["s.yaml:3", "crack1_severity", "out of range"]),
    ("events:\n  - {at_s: 1, over_s: 5, ramp: {ra1: 2}}\n  - {at_s: 3, over_s: 5, "
     "ramp: {ra1: 4}}\n", ["s.yaml:3", "overlapping ramps", "ra1"]),
    ("events:\n  - {at_s: 1, set: {zeta: 0.05}}\n  - {at_s: 1, set: {zeta: 0.08}}\n",
     ["s.yaml:3", "contradictory", "zeta"]),
    ("events:\n  - {at_s: 1, when: 3, set: {zeta: 0.05}}\n", ["s.yaml:2", "unknown field 'when'"]),
    ("events:\n  - {at_s: 1, ramp: {zeta: 0.05}}\n", ["s.yaml:2", "over_s > 0"]),
    ("fault: crack\n", ["s.yaml:1", "unknown field 'fault'"]),
])
def test_bad_scenarios_are_refused_naming_file_line_and_field_and_nothing_is_written(
        tmp_path: Path, text: str, words: list[str]) -> None:
    path = write(tmp_path, text)
    with pytest.raises(ScenarioError) as err:
        Scenario.load(path)
    for w in words:
        assert w in str(err.value), str(err.value)
    out = tmp_path / "run.mcap"
    res = run_cli("simulate", "--scenario", str(path), "--duration-s", "1", "-o", str(out))
    assert res.returncode == 2 and words[0] in res.stderr and "Traceback" not in res.stderr
    assert not out.exists()


def test_the_same_scenario_gives_the_same_samples_however_it_is_cut(tmp_path: Path) -> None:
    sc = Scenario.load(write(tmp_path, GOOD))
    a, b = GearboxRun({}, sc), GearboxRun({}, sc)
    one = [a.step(400) for _ in range(75)]
    two = [b.step(n) for n in [123, 4000, 777, 9000, 16100]]
    for name in ("p", "acceleration", "shaft1_speed_rpm"):
        np.testing.assert_array_equal(np.concatenate([getattr(x, name) for x in one]),
                                      np.concatenate([getattr(x, name) for x in two]))
    assert a.params["crack1_severity"] == 0.4 and a.params["ra2"] == 6.4
    assert a.params["input_speed_rpm"] == 4000.0 and a.params["noise_seed"] == 1


def test_recorded_labels_are_the_condition_in_force_at_each_sample(tmp_path: Path) -> None:
    out = tmp_path / "run.mcap"
    res = run_cli("simulate", "--scenario", str(write(tmp_path, GOOD)), "--duration-s", "1.5",
                  "-o", str(out))
    assert res.returncode == 0, res.stderr
    with Recording(out) as rec:
        t, _ = rec.series("/gear/acceleration")
        sev = rec.severity_at(t, "crack", 1)
        conds = rec.conditions()
    assert np.all(sev[t < 0.2] == 0.0) and np.all(sev[t >= 1.0] == pytest.approx(0.4))
    ramp = sev[(t >= 0.2) & (t < 1.0)]
    assert ramp.min() >= 0.05 and np.all(np.diff(ramp) >= 0)   # growing, never decreasing
    assert conds[0]["faults"] == [] and conds[0]["time_s"] == 0.0
    onset = next(c for c in conds if c["faults"])
    assert onset["time_s"] == pytest.approx(0.2) and onset["faults"][0]["onset_s"] == 0.2
    assert onset["faults"][0] | {"severity": 0} == {"stage": 1, "type": "crack", "gear": 1,
                                                     "tooth": 7, "severity": 0, "unit": "",
                                                     "onset_s": 0.2}
    info = run_cli("info", str(out))
    assert "condition changes:" in info.stdout and "crack gear 1 tooth 7" in info.stdout
    rep = run_cli("report", str(out), "--at", "0.15", "1.45", "--window", "0.1", "-o",
                  str(tmp_path / "at.png"))
    assert rep.returncode == 0, rep.stderr
    lines = [ln for ln in rep.stdout.splitlines() if ln.startswith("run.mcap")]
    assert len(lines) == 2 and "[0.1-0.1 s]" in lines[0] and "[1.4-1.4 s]" in lines[1]
    bad = run_cli("report", str(out), "--at", "99", "-o", str(tmp_path / "x.png"))
    assert bad.returncode == 2 and "outside the recording" in bad.stderr


# GOOD 3 s later: a recorder matches gear_node's publishers only after DDS discovery, which
# took 1.4 s of a live run on a loaded CI machine; the events must come after that.
LATE = """seed: 1
initial: {input_speed_rpm: 3000}
events:
  - {at_s: 3.2, set: {crack1_tooth: 7, crack1_severity: 0.05}}
  - {at_s: 3.2, over_s: 0.8, ramp: {crack1_severity: 0.4}}
  - {at_s: 3.5, over_s: 0.4, ramp: {ra2: 6.4}}
  - {at_s: 4.1, over_s: 0.3, ramp: {input_speed_rpm: 4000}}
"""


@pytest.fixture(scope="module")
def probe() -> Iterator[Node]:
    yield from ros_node("test_scenario_probe")


def test_gear_node_runs_the_scenario_live_with_the_offline_samples(tmp_path: Path,
                                                                   probe: Node) -> None:
    scenario = write(tmp_path, LATE)
    live = tmp_path / "live"
    topics = ["/scn/gear/p", "/scn/gear/acceleration", "/scn/gear/condition"]
    reached: list[float] = [0.0]

    def block(msg: Float64MultiArray) -> None:
        reached[0] = float(unpack_pairs(msg).first[-1])

    with NodeProcess("recorder_node", "-o", str(live), *topics) as rec:
        wait_for(lambda: all(probe.count_subscribers(t) > 0 for t in topics) or not rec.alive(),
                 30, "the recorder's subscriptions")
        time.sleep(1.5)              # discovery goes both ways: let the recorder's side settle
        sub = probe.create_subscription(Float64MultiArray, "/scn/gear/p", block,
                                        telemetry_qos(50.0))
        with NodeProcess("gear_node", "--ros-args", "-r", "__ns:=/scn", "-p",
                         f"scenario_file:={scenario}") as node:
            # past the last event (4.1 + 0.3 s of scenario time), however long a loaded
            # machine takes to start gear_node: a fixed 10 s once stopped it at 3.6 s
            spin_until(probe, lambda: reached[0] > 4.6 or not node.alive(), 120,
                       "gear_node past the scenario's last event")
            assert node.stop(signal.SIGINT)[0] == 0
        probe.destroy_subscription(sub)
        time.sleep(1.0)
        assert rec.stop(signal.SIGINT)[0] == 0
    offline = tmp_path / "offline.mcap"
    res = run_cli("simulate", "--scenario", str(scenario), "--duration-s", "6", "-o", str(offline))
    assert res.returncode == 0, res.stderr
    with Recording(live) as a, Recording(offline) as b:
        ta, pa = a.series("/scn/gear/p")
        tb, pb = b.series("/gear/p")
        sa = a.severity_at(ta, "crack", 1, "scn")
    k = np.rint(ta * 20000).astype(int)
    k = k[k < tb.size]
    assert k.size > 20000 and k[0] < 3.2 * 20000  # every event is in what was recorded
    np.testing.assert_array_equal(pa[: k.size], pb[k])
    assert sa.max() == pytest.approx(0.4)


def test_bad_scenario_file_stops_gear_node_with_a_clear_error(tmp_path: Path) -> None:
    bad = write(tmp_path, "events:\n  - {at_s: 1, set: {crack1_tooth: 99}}\n")
    with NodeProcess("gear_node", "--ros-args", "-p", f"scenario_file:={bad}") as proc:
        _, err = proc.proc.communicate(timeout=60)
    assert proc.proc.returncode == 2 and "s.yaml:2" in err and "crack1_tooth" in err
