"""gear_node as a separate process over real DDS: data, timing, parameters, health, signals."""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
import yaml
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rcl_interfaces.msg import ParameterType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray, String

from gear_sim_ros.io.layout import TELEMETRY_TOPICS, unpack_pairs
from gear_sim_ros.model.integrator import StreamingIntegrator
from gear_sim_ros.nodes.gear_node import telemetry_qos

from conftest import ros_env
from rosutil import NodeProcess, ParamClient, ros_node, spin_until

FS, RATE = 20000.0, 50.0
BLOCK = int(FS / RATE)


@pytest.fixture(scope="module")
def listener() -> Iterator[Node]:
    yield from ros_node("test_listener")


class Recorder:
    """Collects every block of the four telemetry topics, /clock and /diagnostics."""

    def __init__(self, node: Node, namespace: str = "") -> None:
        self.blocks: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {k: [] for k in
                                                                       TELEMETRY_TOPICS}
        self.clock: list[float] = []
        self.diags: list[DiagnosticStatus] = []
        self.subs = []
        prefix = f"{namespace}/" if namespace else ""
        for key, topic in TELEMETRY_TOPICS.items():
            self.subs.append(node.create_subscription(
                Float64MultiArray, prefix + topic, self._store(key), telemetry_qos(RATE)))
        self.subs.append(node.create_subscription(
            Clock, "/clock", lambda m: self.clock.append(m.clock.sec + 1e-9 * m.clock.nanosec),
            10))
        self.subs.append(node.create_subscription(
            DiagnosticArray, "/diagnostics", lambda m: self.diags.extend(m.status), 10))
        self.node = node

    def _store(self, key: str):  # type: ignore[no-untyped-def]
        def cb(msg: Float64MultiArray) -> None:
            pairs = unpack_pairs(msg)
            self.blocks[key].append((pairs.first, pairs.second))
        return cb

    def close(self) -> None:
        for s in self.subs:
            self.node.destroy_subscription(s)

    def wait_blocks(self, n: int, timeout: float = 60.0) -> None:
        spin_until(self.node, lambda: all(len(v) >= n for v in self.blocks.values()), timeout,
                   f"{n} blocks on every telemetry topic")

    def series(self, key: str) -> tuple[np.ndarray, np.ndarray]:
        t = np.concatenate([b[0] for b in self.blocks[key]])
        x = np.concatenate([b[1] for b in self.blocks[key]])
        return t, x


@pytest.fixture(scope="module")
def gear_node() -> Iterator[NodeProcess]:
    with NodeProcess("gear_node") as proc:
        yield proc
        code, _, err = proc.stop(signal.SIGINT)
        assert code == 0, err


def expected(n_until: int) -> dict[str, np.ndarray]:
    blk = StreamingIntegrator().step(n_until)
    return {"p": blk.p, "velocity": blk.velocity, "mesh_force": blk.mesh_force,
            "backlash": blk.backlash, "time_s": blk.time_s}


def test_topics_equal_the_core_integrator_and_are_gap_free(listener: Node,
                                                           gear_node: NodeProcess) -> None:
    rec = Recorder(listener)
    try:
        rec.wait_blocks(25)
    finally:
        rec.close()
    for key in TELEMETRY_TOPICS:
        assert all(len(b[0]) == BLOCK for b in rec.blocks[key])
        t, x = rec.series(key)
        idx = np.rint(t * FS).astype(int)
        # Gap-free: every block continues the previous one's grid exactly.
        assert np.all(np.diff(idx) == 1), f"{key}: gap or repeat in the sample grid"
        np.testing.assert_allclose(t, idx / FS, rtol=0, atol=1e-12)
        exp = expected(int(idx[-1]) + 1)
        np.testing.assert_allclose(x, exp[key][idx], rtol=1e-12, atol=1e-14, err_msg=key)
    assert rec.clock and all(b > a for a, b in zip(rec.clock, rec.clock[1:], strict=False))


def test_diagnostics_report_rate_samples_and_overruns(listener: Node,
                                                      gear_node: NodeProcess) -> None:
    rec = Recorder(listener)
    try:
        spin_until(listener, lambda: len([d for d in rec.diags if "simulation" in d.name]) >= 2,
                   10.0, "two /diagnostics reports")
    finally:
        rec.close()
    status = [d for d in rec.diags if "simulation" in d.name][-1]
    values = {kv.key: kv.value for kv in status.values}
    assert status.level == DiagnosticStatus.OK
    assert float(values["real_time_factor_achieved"]) == pytest.approx(1.0, abs=0.15)
    assert int(values["samples_published"]) > 0 and "overruns" in values
    assert 0.0 < float(values["physics_cpu_percent"]) < 100.0   # the integration's own CPU


def test_parameters_are_described_with_units_and_ranges(listener: Node,
                                                        gear_node: NodeProcess) -> None:
    params = ParamClient(listener, "/gear_node")
    ra1, terms, rate = params.describe("ra1", "wm_terms", "sample_rate_hz")
    assert ra1.type == ParameterType.PARAMETER_DOUBLE and "[um]" in ra1.description
    assert (ra1.floating_point_range[0].from_value, ra1.floating_point_range[0].to_value) == (
        0.0, 50.0)
    assert terms.integer_range[0].to_value == 30
    assert rate.read_only and not ra1.read_only


@pytest.mark.parametrize("name, value, words", [
    ("ra1", math.nan, "ra1"), ("ra1", math.inf, "ra1"), ("zeta", 7.5, "zeta"),
    ("d1", 1.0, "d1"), ("wm_terms", 99, "wm_terms"), ("ra1", "rough", "type"),
    ("backlash_model", "soft", "'double_flank', 'clamp', 'branch_order'"),
    ("sample_rate_hz", 1000.0, "read-only"),
])
def test_invalid_change_is_rejected_and_node_keeps_running(
        listener: Node, gear_node: NodeProcess, name: str, value: object, words: str) -> None:
    params = ParamClient(listener, "/gear_node")
    before = params.get(name)[0]
    (result,) = params.set(**{name: value})
    assert not result.successful
    assert words in result.reason
    if isinstance(value, float) and name != "sample_rate_hz":
        assert "range" in result.reason.lower()
    assert params.get(name)[0] == before
    assert gear_node.alive()


def test_live_change_applies_from_next_sample_without_reset(listener: Node) -> None:
    with NodeProcess("gear_node", "--ros-args", "-r", "__ns:=/live") as proc:
        rec = Recorder(listener, "/live")
        try:
            rec.wait_blocks(5)
            results = ParamClient(listener, "/live/gear_node").set(ra1=3.2, zeta=0.05)
            assert all(r.successful for r in results), results
            n_before = len(rec.blocks["p"])
            rec.wait_blocks(n_before + 50)
        finally:
            rec.close()
        code, _, err = proc.stop(signal.SIGTERM)
        assert code == 0, err
    t, p = rec.series("p")
    idx = np.rint(t * FS).astype(int)
    assert np.all(np.diff(idx) == 1)
    old = expected(int(idx[-1]) + 1)["p"]
    differs = np.nonzero(np.abs(p - old[idx]) > 1e-12)[0]
    assert differs.size, "the change never took effect"
    # The first sample to differ is the one after the boundary where the change applied.
    first = int(idx[differs[0]]) - 1
    assert first % BLOCK == 0
    # It took effect at a block boundary, from that sample on, continuing the same state.
    integ = StreamingIntegrator()
    head = integ.step(first)
    integ.set_params({"ra1": 3.2, "zeta": 0.05})
    tail = integ.step(int(idx[-1]) + 1 - first)
    np.testing.assert_allclose(p, np.concatenate([head.p, tail.p])[idx], rtol=1e-12, atol=1e-14)


def test_undeclared_parameter_is_refused_naming_it(listener: Node,
                                                   gear_node: NodeProcess) -> None:
    params = ParamClient(listener, "/gear_node")
    (result,) = params.set(no_such_parameter=1.0)
    assert not result.successful
    assert "no_such_parameter" in result.reason and "ra1" in result.reason
    assert gear_node.alive()
    (result,) = params.set(use_sim_time=False)  # rclpy's own parameters still work
    assert result.successful, result.reason


def test_gearbox_topics_and_a_live_speed_ramp(listener: Node) -> None:
    got: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {}
    subs = [listener.create_subscription(
        Float64MultiArray, f"/gbx/{topic}",
        lambda m, t=topic: got.setdefault(t, []).append(
            (unpack_pairs(m).first, unpack_pairs(m).second)), telemetry_qos(RATE))
        for topic in ("gear/acceleration", "gear/tacho", "gear/shaft1_speed", "gear/dte_um")]
    with NodeProcess("gear_node", "--ros-args", "-r", "__ns:=/gbx") as proc:
        try:
            spin_until(listener, lambda: len(got.get("gear/shaft1_speed", [])) >= 10, 60,
                       "gearbox topics")
            params = ParamClient(listener, "/gbx/gear_node")
            assert all(r.successful for r in params.set(ramp_s=0.2))
            (ok,) = params.set(input_speed_rpm=4000.0)
            assert ok.successful, ok.reason
            omega, rpm = params.get("omega_h", "input_speed_rpm")
            assert omega == pytest.approx(16 * 4000.0 / 60.0 / 1000.0) and rpm == 4000.0
            (bad,) = params.set(input_speed_rpm=1e6)
            assert not bad.successful and "omega_h" in bad.reason and "range" in bad.reason
            assert params.get("input_speed_rpm") == [4000.0]
            n = len(got["gear/shaft1_speed"])
            spin_until(listener, lambda: len(got["gear/shaft1_speed"]) >= n + 30, 60,
                       "blocks through the ramp")
        finally:
            for sub in subs:
                listener.destroy_subscription(sub)
        assert proc.stop(signal.SIGINT)[0] == 0
    speed = np.concatenate([b[1] for b in got["gear/shaft1_speed"]])
    assert speed[0] == pytest.approx(3187.5) and speed[-1] == pytest.approx(4000.0)
    ramp = speed[(speed > 3200.0) & (speed < 3990.0)]
    assert ramp.size > 0.1 * 0.2 * FS and np.all(np.diff(ramp) > 0), "a ramp, not a step"
    ta = np.concatenate([b[0] for b in got["gear/acceleration"]])
    k = np.rint(ta * 51200.0)
    assert np.all(np.diff(k) == 1), "accelerometer samples continue their own grid"
    tacho = np.concatenate([b[1] for b in got["gear/tacho"]])
    assert set(np.unique(tacho)) == {0.0, 5.0}


def test_live_view_streams_show_the_last_revolution_and_the_slow_quantities(
        listener: Node) -> None:
    from geometry_msgs.msg import PolygonStamped
    from sensor_msgs.msg import JointState

    from gear_sim_ros.io.stamped import SUMMARY

    got: dict[str, list[bytes]] = {}
    blocks: list[tuple[np.ndarray, np.ndarray]] = []
    topics = {"gear/scope/dte": PolygonStamped, "gear/scope/acceleration": PolygonStamped,
              "gear/plot/summary": JointState}
    subs = [listener.create_subscription(kind, f"/lv/{t}",
                                         lambda m, t=t: got.setdefault(t, []).append(m), 10)
            for t, kind in topics.items()]
    subs.append(listener.create_subscription(
        Float64MultiArray, "/lv/gear/dte_um",
        lambda m: blocks.append((unpack_pairs(m).first, unpack_pairs(m).second)),
        telemetry_qos(RATE)))
    with NodeProcess("gear_node", "--ros-args", "-r", "__ns:=/lv") as proc:
        try:
            spin_until(listener, lambda: all(len(got.get(t, [])) >= 5 for t in topics), 60,
                       "five updates of each live-view stream")
        finally:
            for sub in subs:
                listener.destroy_subscription(sub)
        assert proc.stop(signal.SIGINT)[0] == 0
    rev_ms = 60e3 / 3187.5       # the input shaft at the default speed

    def stamp_s(m: PolygonStamped | JointState) -> float:
        return float(m.header.stamp.sec + m.header.stamp.nanosec * 1e-9)
    t_all = np.concatenate([b[0] for b in blocks])
    dte_all = np.concatenate([b[1] for b in blocks])
    # The latest scope view whose summary and DTE block this listener took before it
    # stopped listening (the three topics arrive on their own; the last of one may have
    # no partner yet): they are compared sample for sample.
    summaries = {round(stamp_s(m) * 1e9): m for m in got["gear/plot/summary"]}
    scope = next(m for m in reversed(got["gear/scope/dte"])
                 if round(stamp_s(m) * 1e9) in summaries
                 and np.min(np.abs(t_all - stamp_s(m))) < 0.5 / FS)
    x = np.array([pt.x for pt in scope.polygon.points])
    y = np.array([pt.y for pt in scope.polygon.points])
    assert x[0] == 0.0 and x[-1] == pytest.approx(rev_ms, abs=2 * 1e3 / FS)
    assert np.all(np.diff(x) > 0)
    # The values are the DTE's samples of that revolution (float32 in the message).
    end = stamp_s(scope)
    k = int(np.argmin(np.abs(t_all - end)))
    tail = dte_all[k - len(y) + 1:k + 1]
    assert np.allclose(y, tail, rtol=1e-6, atol=1e-6 * np.abs(tail).max())
    summary = summaries[round(end * 1e9)]
    assert list(summary.name) == list(SUMMARY)
    values = dict(zip(summary.name, summary.position, strict=True))
    assert values["shaft1_speed_rpm"] == pytest.approx(3187.5)
    assert values["dte_rms_um"] == pytest.approx(float(np.sqrt(np.mean(tail ** 2))), rel=1e-3)
    stamps = [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in got["gear/plot/summary"]]
    assert np.all(np.diff(stamps) > 0)


def test_int_is_accepted_for_a_double_parameter(listener: Node, gear_node: NodeProcess) -> None:
    params = ParamClient(listener, "/gear_node")
    (result,) = params.set(fah=0)
    assert result.successful, result.reason
    assert params.get("fah") == [0.0]
    (result,) = params.set(fah=0.05)
    assert result.successful


def test_non_finite_state_is_never_published_and_reported_as_error(listener: Node) -> None:
    args = ["--ros-args", "-r", "__ns:=/unstable", "-p", "zeta:=0.0", "-p", "epsilon:=0.9",
            "-p", "omega_h:=2.0", "-p", "real_time_factor:=0.0"]
    with NodeProcess("gear_node", *args) as proc:
        rec = Recorder(listener, "/unstable")
        try:
            spin_until(listener, lambda: any(d.level == DiagnosticStatus.ERROR
                                             for d in rec.diags), 60.0, "an ERROR status")
        finally:
            rec.close()
        code, _, err = proc.stop(signal.SIGINT)
    assert code == 0, err
    assert "non-finite state" in err
    for key in TELEMETRY_TOPICS:
        _, x = rec.series(key)
        assert x.size and np.all(np.isfinite(x))


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_ends_cleanly(listener: Node, sig: int) -> None:
    with NodeProcess("gear_node", "--ros-args", "-r", "__ns:=/sig") as proc:
        rec = Recorder(listener, "/sig")
        try:
            rec.wait_blocks(2)
        finally:
            rec.close()
        code, _, err = proc.stop(sig)
    assert code == 0
    assert "Traceback" not in err


def test_params_file_sets_the_values(listener: Node, tmp_path: Path) -> None:
    good = tmp_path / "good.yaml"
    text = (Path(__file__).resolve().parents[1] / "config" / "gear_sim.yaml").read_text()
    good.write_text(text.replace("    ra1: 0.8 ", "    ra1: 3.2 "))
    got: list[String] = []
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    sub = listener.create_subscription(String, "/pf/gear/parameters", got.append, latched)
    try:
        with NodeProcess("gear_node", "--ros-args", "-r", "__ns:=/pf", "--params-file",
                         str(good)) as proc:
            # the latched gear/parameters: no service-discovery race on a loaded machine
            # (the get_parameters service timed out at 20 s once in a fresh-clone CI run)
            spin_until(listener, lambda: bool(got), 60, "gear_node's parameters")
            values = yaml.safe_load(got[-1].data)
            assert (values["ra1"], values["zeta"]) == (3.2, 0.1)
            assert proc.stop(signal.SIGINT)[0] == 0
    finally:
        listener.destroy_subscription(sub)


def test_a_whole_number_given_for_a_double_parameter_is_that_double(listener: Node) -> None:
    """-p ra1:=3 at start means 3.0, as `ros2 param set /gear_node ra1 3` does (rclpy alone
    refuses the integer with a traceback)."""
    got: list[String] = []
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    sub = listener.create_subscription(String, "/whole/gear/parameters", got.append, latched)
    try:
        with NodeProcess("gear_node", "--ros-args", "-r", "__ns:=/whole", "-p", "ra1:=3",
                         "-p", "plot_rate_hz:=0") as proc:
            # The latched gear/parameters: no service-discovery race on a loaded machine.
            spin_until(listener, lambda: bool(got), 60, "gear_node's parameters")
            values = yaml.safe_load(got[-1].data)
            code, _, err = proc.stop(signal.SIGINT)
    finally:
        listener.destroy_subscription(sub)
    assert values["ra1"] == 3.0 and isinstance(values["ra1"], float)
    assert values["plot_rate_hz"] == 0.0
    assert code == 0 and "Traceback" not in err


def test_best_effort_and_stalled_subscribers(listener: Node) -> None:
    # A subscriber that never takes its messages must not slow the simulation down.
    stalled = subprocess.Popen([sys.executable, "-c", STALLED], env=ros_env())
    try:
        with NodeProcess("gear_node", "--ros-args", "-r", "__ns:=/qos") as proc:
            got: list[int] = []
            best = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
            sub = listener.create_subscription(Float64MultiArray, "/qos/gear/p",
                                               lambda m: got.append(len(m.data)), best)
            rec = Recorder(listener, "/qos")
            try:
                spin_until(listener, lambda: len(got) >= 5, 60, "best-effort blocks")
                spin_until(listener, lambda: len([d for d in rec.diags
                                                  if d.hardware_id == "/qos/gear_node"]) >= 4,
                           30, "gear_node status reports")
            finally:
                listener.destroy_subscription(sub)
                rec.close()
            status = [d for d in rec.diags if d.hardware_id == "/qos/gear_node"][-1]
            values = {kv.key: kv.value for kv in status.values}
            assert float(values["real_time_factor_achieved"]) == pytest.approx(1.0, abs=0.15)
            assert values["overruns"] == "0"
            assert proc.stop(signal.SIGINT)[0] == 0
    finally:
        stalled.kill()
        stalled.wait()


STALLED = """
import time, rclpy
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64MultiArray
rclpy.init()
n = Node("stalled")
n.create_subscription(Float64MultiArray, "/qos/gear/p", lambda m: None,
                      QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE))
time.sleep(120)  # never spins: its queue fills and stays full
"""


def test_bad_params_file_value_exits_with_clear_error(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("gear_node:\n  ros__parameters:\n    zeta: 9.0\n")
    with NodeProcess("gear_node", "--ros-args", "--params-file", str(bad)) as proc:
        _, err = proc.proc.communicate(timeout=60)
        code = proc.proc.returncode
    assert code == 2
    assert "zeta" in err and "Traceback" not in err


def test_ros2_run_contract() -> None:
    from ament_index_python.packages import get_package_prefix, get_package_share_directory

    prefix = Path(get_package_prefix("gear_sim_ros"))
    for exe in ("gear_node", "gear_sim"):
        path = prefix / "lib" / "gear_sim_ros" / exe
        assert path.is_file() and os.access(path, os.X_OK)
    share = Path(get_package_share_directory("gear_sim_ros"))
    assert (share / "config" / "gear_sim.yaml").is_file()
    assert (share / "launch" / "gear_sim.launch.py").is_file()
    # Built as an ament_python package (catkin_pkg accepted package.xml), not plain Python.
    assert (share / "hook" / "ament_prefix_path.dsv").is_file()
