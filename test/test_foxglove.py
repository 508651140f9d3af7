"""foxglove_node over a real WebSocket client, against real gear_node and diagnostics_node
processes; the plot-friendly streams and the shipped layout."""

from __future__ import annotations

import asyncio
import json
import re
import signal
import socket
import struct
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import websockets
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PolygonStamped
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Float64MultiArray

from gear_sim_ros.analysis.resample import design
from gear_sim_ros.io.bag_writer import STORE, message_definition
from gear_sim_ros.io.layout import SPECTRUM_LABELS, unpack_pairs
from gear_sim_ros.io.stamped import PLOT_SIGNALS
from gear_sim_ros.nodes.foxglove_node import serving_port
from gear_sim_ros.nodes.topics import DEFAULT_TOPICS, known_type

from conftest import ROOT, run_cli
from rosutil import NodeProcess, ParamClient, ros_node, wait_for

SUBPROTOCOL = "foxglove.sdk.v1"
TELEMETRY = ["/gear/p", "/gear/velocity", "/gear/mesh_force", "/gear/backlash", "/gear/dte_um",
             "/gear/mesh_force_n", "/gear/shaft1_angle", "/gear/shaft1_speed",
             "/gear/shaft2_angle", "/gear/shaft2_speed", "/gear/tacho", "/gear/acceleration"]


class Logged(NodeProcess):
    """A node process whose stderr is read as it comes (to find the port it logs)."""

    def __init__(self, name: str, *args: str) -> None:
        super().__init__(name, *args)
        self.lines: list[str] = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        assert self.proc.stderr is not None
        for line in self.proc.stderr:
            self.lines.append(line)

    def stop(self, sig: int | None = signal.SIGINT, timeout: float = 20.0) -> tuple[int, str, str]:
        if sig is not None and self.proc.poll() is None:
            self.proc.send_signal(sig)
        code = self.proc.wait(timeout=timeout)
        self._reader.join(timeout=5)
        return code, "", "".join(self.lines)

    def port(self) -> int:
        # 120 s: three nodes importing at once beside two CPU-bound processes (the browser
        # test's own and the suite's competitor) took over 60 s to get here
        wait_for(lambda: any(serving_port(x) for x in self.lines) or self.proc.poll() is not None,
                 120, "foxglove_node to log its port")
        if not any(serving_port(x) for x in self.lines):
            raise AssertionError("foxglove_node exited before serving:\n" + "".join(self.lines))
        return next(p for p in map(serving_port, self.lines) if p)


class Spinner:
    """The test's probe node spun on a thread while the asyncio client runs."""

    def __init__(self, node: Node) -> None:
        self.node = node
        self.executor = SingleThreadedExecutor(context=node.context)
        self.executor.add_node(node)
        self._stop = threading.Event()
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _spin(self) -> None:
        while not self._stop.is_set():
            self.executor.spin_once(timeout_sec=0.05)

    def close(self) -> None:
        self._stop.set()
        self.thread.join(timeout=5)
        self.executor.remove_node(self.node)


@pytest.fixture(scope="module")
def probe() -> Iterator[Node]:
    yield from ros_node("test_foxglove_probe")


@pytest.fixture(scope="module")
def rig() -> Iterator[dict[str, Any]]:
    with NodeProcess("gear_node") as gear, NodeProcess("diagnostics_node") as diag, \
            Logged("foxglove_node", "--ros-args", "-p", "port:=0",
                   "-p", "topics:=/extra/named") as fox:
        port = fox.port()
        yield {"port": port, "fox": fox, "gear": gear}
        code, _, err = fox.stop(signal.SIGINT)
        assert code == 0 and "Traceback" not in err, err
        assert gear.stop()[0] == 0 and diag.stop()[0] == 0


def url(rig: dict[str, Any]) -> str:
    return f"ws://127.0.0.1:{rig['port']}"


async def connect(rig: dict[str, Any], **kw: Any) -> Any:
    return await websockets.connect(url(rig), subprotocols=[SUBPROTOCOL], max_size=None, **kw)


async def channels(ws: Any, want: set[str]) -> dict[str, dict[str, Any]]:
    """serverInfo first, then the advertised channels until ``want`` are all there."""
    info = json.loads(await asyncio.wait_for(ws.recv(), 10))
    assert info["op"] == "serverInfo"
    found: dict[str, dict[str, Any]] = {}
    while not want <= set(found):
        msg = await asyncio.wait_for(ws.recv(), 10)
        if isinstance(msg, str) and json.loads(msg)["op"] == "advertise":
            found.update({c["topic"]: c for c in json.loads(msg)["channels"]})
    found["__info__"] = info
    return found


async def subscribe(ws: Any, chans: dict[str, dict[str, Any]], topics: list[str],
                    first_id: int = 1) -> dict[int, str]:
    subs = {first_id + i: t for i, t in enumerate(topics)}
    await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
        {"id": sid, "channelId": chans[t]["id"]} for sid, t in subs.items()]}))
    return subs


async def frames(ws: Any, count: int, timeout: float = 20.0) -> list[tuple[int, int, bytes]]:
    """``count`` message-data frames: (subscription id, log time ns, payload)."""
    out: list[tuple[int, int, bytes]] = []
    end = time.monotonic() + timeout
    while len(out) < count:
        msg = await asyncio.wait_for(ws.recv(), max(0.1, end - time.monotonic()))
        if isinstance(msg, bytes) and msg[0] == 1:
            sid, log_ns = struct.unpack_from("<IQ", msg, 1)
            out.append((sid, log_ns, msg[13:]))
    return out


def foxglove_subscribes(node: Node, topic: str) -> bool:
    return any(i.node_name == "foxglove_node" for i in node.get_subscriptions_info_by_topic(topic))


def test_server_advertises_the_package_topics_with_their_ros2msg_schemas(
        rig: dict[str, Any]) -> None:
    async def run() -> None:
        async with await connect(rig) as ws:
            assert ws.subprotocol == SUBPROTOCOL
            want = {t if t.startswith("/") else f"/{t}" for t in DEFAULT_TOPICS}
            chans = await channels(ws, want | {"/gear/plot/signals"})
        info = chans.pop("__info__")
        assert {"time", "parameters"} <= set(info["capabilities"])
        assert info["supportedEncodings"] == ["cdr"]
        for topic in want:
            c = chans[topic]
            msgtype = known_type(topic)
            assert (c["encoding"], c["schemaEncoding"], c["schemaName"]) == (
                "cdr", "ros2msg", msgtype), topic
            assert c["schema"] == message_definition(str(msgtype))[0]
        # A client offering only the older subprotocol is refused; one offering both gets ours.
        with pytest.raises(websockets.InvalidStatus, match="400"):
            async with websockets.connect(url(rig), subprotocols=["foxglove.websocket.v1"]):
                pass
        async with websockets.connect(url(rig), subprotocols=[
                "foxglove.websocket.v1", SUBPROTOCOL]) as ws:
            assert ws.subprotocol == SUBPROTOCOL
    asyncio.run(run())


def test_forwarded_bytes_are_the_published_ones_and_subscribed_only_while_watched(
        rig: dict[str, Any], probe: Node) -> None:
    published: set[bytes] = set()
    status: list[dict[str, str]] = []
    sub = probe.create_subscription(Float64MultiArray, "/gear/p",
                                    lambda data: published.add(bytes(data)),
                                    QoSProfile(depth=200, reliability=ReliabilityPolicy.RELIABLE),
                                    raw=True)
    diag = probe.create_subscription(DiagnosticArray, "/diagnostics", lambda m: status.extend(
        {kv.key: kv.value for kv in s.values} for s in m.status
        if s.name == "/foxglove_node: server"), 50)
    spinner = Spinner(probe)
    try:
        # The probe matched first, so that it has every message the client gets.
        wait_for(lambda: len(published) >= 5, 60, "the probe to receive /gear/p")
        assert not foxglove_subscribes(probe, "/gear/p")

        async def run() -> None:
            async with await connect(rig) as ws, await connect(rig) as ws2:
                chans = await channels(ws, {"/gear/p", "/clock"})
                chans2 = await channels(ws2, {"/gear/p"})
                subs = await subscribe(ws, chans, ["/gear/p", "/clock"])
                await subscribe(ws2, chans2, ["/gear/p"], first_id=40)
                got = await frames(ws, 60)
                got2 = await frames(ws2, 20)
                await asyncio.to_thread(wait_for, lambda: foxglove_subscribes(
                    probe, "/gear/p"), 10, "foxglove_node to subscribe /gear/p")
                p_frames = [f for f in got if subs[f[0]] == "/gear/p"]
                assert len(p_frames) >= 20
                times = [f[1] for f in p_frames]
                assert times[-1] > 0 and times == sorted(times)
                await asyncio.sleep(1.0)   # the probe has the same messages by now
                for _, log_ns, payload in p_frames + got2[5:]:
                    assert payload in published      # byte for byte what gear_node sent
                    msg = STORE.deserialize_cdr(payload, "std_msgs/msg/Float64MultiArray")
                    assert msg.layout.dim[1].label == "time_s,value"
                    # The log time is the simulation time (/clock) at which it arrived
                    # (0 for what came before foxglove_node's first /clock).
                    t_end = float(msg.data[-2])
                    assert log_ns == 0 or abs(log_ns / 1e9 - t_end) < 1.0
                clocks = [STORE.deserialize_cdr(f[2], "rosgraph_msgs/msg/Clock").clock
                          for f in got if subs[f[0]] == "/clock"]
                assert clocks and all(c.sec >= 0 for c in clocks)
                # foxglove_node says on /diagnostics where it serves and what it forwards.
                await asyncio.to_thread(wait_for, lambda: any(
                    v.get("watched_topics", "").split(",").count("/gear/p") for v in status),
                    10, "foxglove_node's status naming /gear/p")
                last = [v for v in status if "/gear/p" in v["watched_topics"]][-1]
                assert last["url"] == url(rig) and last["subscribing_clients"] == "2"
                assert float(last["messages_per_s"]) > 0
                await ws.send(json.dumps({"op": "unsubscribe", "subscriptionIds": [1]}))
                await ws2.send(json.dumps({"op": "unsubscribe", "subscriptionIds": [40]}))
                await asyncio.to_thread(wait_for, lambda: not foxglove_subscribes(
                    probe, "/gear/p"), 10, "foxglove_node to unsubscribe /gear/p")
        asyncio.run(run())
    finally:
        spinner.close()
        probe.destroy_subscription(sub)
        probe.destroy_subscription(diag)


async def _time_frames(ws: Any, count: int) -> list[int]:
    out: list[int] = []
    while len(out) < count:
        msg = await asyncio.wait_for(ws.recv(), 10)
        if isinstance(msg, bytes) and msg[0] == 2:
            out.append(struct.unpack_from("<Q", msg, 1)[0])
    return out


def test_clock_is_the_server_time(rig: dict[str, Any]) -> None:
    async def run() -> list[int]:
        async with await connect(rig) as ws:
            return await _time_frames(ws, 10)
    times = asyncio.run(run())
    assert np.all(np.diff(times) > 0)
    assert np.median(np.diff(times)) == pytest.approx(0.02e9, rel=0.2)   # a /clock per block


async def _params(ws: Any, request: dict[str, Any]) -> tuple[list[dict[str, Any]],
                                                              list[dict[str, Any]]]:
    """Send ``request``; (the parameterValues reply with its id, status messages before it)."""
    await ws.send(json.dumps(request))
    statuses = []
    while True:
        msg = await asyncio.wait_for(ws.recv(), 15)
        if isinstance(msg, bytes):
            continue
        body = json.loads(msg)
        if body["op"] == "status":
            statuses.append(body)
        elif body["op"] == "parameterValues" and body.get("id") == request["id"]:
            return body["parameters"], statuses


def test_parameters_panel_reads_and_sets_gear_node_with_its_validation(
        rig: dict[str, Any], probe: Node) -> None:
    gear = ParamClient(probe, "/gear_node")

    async def run() -> None:
        async with await connect(rig) as ws:
            await channels(ws, {"/gear/p"})
            values, _ = await _params(ws, {"op": "getParameters", "parameterNames": [],
                                           "id": "all"})
            by_name = {p["name"]: p for p in values}
            assert by_name["/gear_node.ra1"]["value"] == pytest.approx(0.8)
            assert by_name["/gear_node.ra1"].get("type") == "float64"
            assert by_name["/gear_node.teeth1"]["value"] == 16
            assert "/gear_node.use_sim_time" in by_name
            values, statuses = await _params(ws, {"op": "setParameters", "id": "s1",
                                                  "parameters": [{"name": "/gear_node.ra1",
                                                                  "value": 2.5}]})
            assert values[0]["value"] == pytest.approx(2.5) and not statuses
            assert gear.get("ra1") == [pytest.approx(2.5)]
            # A whole number for a double parameter is that double, as with ros2 param set.
            values, statuses = await _params(ws, {"op": "setParameters", "id": "s2",
                                                  "parameters": [{"name": "/gear_node.ra1",
                                                                  "value": 3}]})
            assert values[0]["value"] == pytest.approx(3.0) and not statuses
            # Refusals come back with gear_node's own reason; the value stays.
            values, statuses = await _params(ws, {"op": "setParameters", "id": "s3",
                                                  "parameters": [{"name": "/gear_node.ra1",
                                                                  "value": 99.0}]})
            assert values[0]["value"] == pytest.approx(3.0)
            assert statuses and statuses[0]["level"] == 2
            assert "ra1" in statuses[0]["message"] and "range" in statuses[0]["message"]
            _, statuses = await _params(ws, {"op": "setParameters", "id": "s4", "parameters": [
                {"name": "/gear_node.teeth1", "value": 20}]})
            assert statuses and "read-only" in statuses[0]["message"].lower()
            _, statuses = await _params(ws, {"op": "setParameters", "id": "s5", "parameters": [
                {"name": "/gear_node.no_such_thing", "value": 1.0}]})
            assert statuses and "no_such_thing" in statuses[0]["message"]
            _, statuses = await _params(ws, {"op": "setParameters", "id": "s6", "parameters": [
                {"name": "ra1", "value": 1.0}]})
            assert statuses and "/gear_node.<parameter>" in statuses[0]["message"]
            assert gear.get("ra1", "teeth1") == [pytest.approx(3.0), 16]
            # A change made elsewhere reaches a subscribed client.
            await ws.send(json.dumps({"op": "subscribeParameterUpdates",
                                      "parameterNames": ["/gear_node.ra2"]}))
            await asyncio.sleep(0.5)
            assert all(r.successful for r in await asyncio.to_thread(gear.set, ra2=1.7))
            while True:
                body = json.loads(await asyncio.wait_for(_text(ws), 15))
                if body["op"] == "parameterValues" and body.get("id") is None:
                    assert body["parameters"][0]["name"] == "/gear_node.ra2"
                    assert body["parameters"][0]["value"] == pytest.approx(1.7)
                    break
    try:
        asyncio.run(run())
    finally:
        gear.set(ra1=0.8, ra2=0.8)


async def _text(ws: Any) -> str:
    while True:
        msg = await ws.recv()
        if isinstance(msg, str):
            return msg


def test_malformed_oversized_and_huge_parameter_requests_are_refused_with_a_short_status(
        rig: dict[str, Any], probe: Node) -> None:
    gear = ParamClient(probe, "/gear_node")
    fox = rig["fox"]

    async def run() -> None:
        async with await connect(rig) as ws:
            chans = await channels(ws, {"/gear/p"})
            # (a list of mixed types the SDK refuses itself, with a status of its own)
            for i, bad in enumerate(([[1.0, 2.0], [3.0]], {"a": 1})):
                values, statuses = await _params(ws, {"op": "setParameters", "id": f"b{i}",
                                                      "parameters": [{"name": "/gear_node.ra1",
                                                                      "value": bad}]})
                assert values == [] or values[0]["value"] == pytest.approx(0.8)
                assert statuses and "not a ROS parameter value" in statuses[-1]["message"]
            _, statuses = await _params(ws, {"op": "setParameters", "id": "bytes", "parameters": [
                {"name": "/gear_node.ra1", "value": "AAEC", "type": "byte_array"}]})
            assert statuses and "byte_array" in statuses[-1]["message"]
            huge = "x" * 4_000_000
            _, statuses = await _params(ws, {"op": "setParameters", "id": "huge", "parameters": [
                {"name": "/gear_node.scenario_file", "value": huge}]})
            assert statuses and len(statuses[-1]["message"]) < 2000
            assert "characters" in statuses[-1]["message"]
            _, statuses = await _params(ws, {"op": "getParameters", "id": "many",
                                             "parameterNames": [f"/gear_node.p{i}"
                                                                for i in range(20000)]})
            assert statuses and "at most 1000" in statuses[-1]["message"]
            # Still served, still streaming.
            values, _ = await _params(ws, {"op": "getParameters", "id": "ok",
                                           "parameterNames": ["/gear_node.ra1"]})
            assert values[0]["value"] == pytest.approx(0.8)
            await subscribe(ws, chans, ["/gear/p"], first_id=50)
            assert len(await frames(ws, 3)) == 3
    asyncio.run(run())
    assert gear.get("ra1") == [pytest.approx(0.8)]
    log = "".join(fox.lines)
    assert "TypeError" not in log and "Traceback" not in log
    assert max(len(line) for line in fox.lines) < 4000


def test_a_dead_or_stalled_client_stalls_neither_the_server_nor_the_others(
        rig: dict[str, Any]) -> None:
    async def run() -> None:
        dead = await connect(rig)
        chans = await channels(dead, set(TELEMETRY))
        await subscribe(dead, chans, TELEMETRY)
        await frames(dead, 5)
        dead.transport.abort()                        # gone without a close handshake
        # max_queue=1: the library stops reading the socket after one frame.
        stalled = await connect(rig, max_queue=1)
        chans = await channels(stalled, set(TELEMETRY))
        await subscribe(stalled, chans, TELEMETRY)
        async with await connect(rig) as live:
            chans = await channels(live, {"/gear/p"})
            await subscribe(live, chans, ["/gear/p"])
            await frames(live, 10)
            start = time.monotonic()
            got = await frames(live, 150, timeout=20)
            elapsed = time.monotonic() - start
            # 50 blocks a second arrive however the other two behave.
            assert 150 / elapsed > 35, f"{150 / elapsed:.1f} blocks/s"
            sim = [f[1] for f in got]
            assert (sim[-1] - sim[0]) / 1e9 == pytest.approx(elapsed, rel=0.3)
        stalled.transport.abort()
    asyncio.run(run())
    assert rig["fox"].alive() and rig["gear"].alive()


def test_plot_streams_are_stamped_at_the_rate_and_are_the_designed_filter_of_the_blocks(
        probe: Node, rig: dict[str, Any]) -> None:
    blocks: list[Float64MultiArray] = []
    accel: list[Float64MultiArray] = []
    signals: list[JointState] = []
    imu: list[Imu] = []
    spectra: list[Float64MultiArray] = []
    xy: list[bytes] = []
    qos = QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE)
    subs = [probe.create_subscription(Float64MultiArray, "/gear/p", blocks.append, qos),
            probe.create_subscription(Float64MultiArray, "/gear/acceleration", accel.append, qos),
            probe.create_subscription(JointState, "/gear/plot/signals", signals.append, qos),
            probe.create_subscription(Imu, "/gear/plot/acceleration", imu.append, qos),
            probe.create_subscription(Float64MultiArray, "/gear/spectrum", spectra.append, 10),
            probe.create_subscription(PolygonStamped, "/gear/spectrum_xy",
                                      lambda b: xy.append(bytes(b)), 10, raw=True)]
    spinner = Spinner(probe)
    try:
        wait_for(lambda: len(signals) > 3000 and len(imu) > 3000 and len(xy) > 2, 60,
                 "3 s of plot streams")
    finally:
        spinner.close()
        for s in subs:
            probe.destroy_subscription(s)
    for stream in (signals, imu):
        stamps = np.array([m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in stream])
        steps = np.diff(stamps)
        # exactly 1 / plot_rate_hz apart; a sample the probe's queue lost on a loaded machine
        # (the suite runs two workers) leaves a gap of whole steps, never a stamp off the grid
        # (a fresh clone's CI with a CPU burner once saw 98.6 % of the steps single, the
        # suite alone on this machine once 89.9 %: how many arrive is the probe's, not the
        # node's; the node's part is that the stamps sit on the grid, most one step apart)
        assert np.all(steps % 1_000_000 == 0) and np.all(steps > 0)
        assert np.median(steps) == 1_000_000
    assert signals[0].name == list(PLOT_SIGNALS.values())
    assert imu[0].orientation_covariance[0] == -1.0
    # Each value is the design's taps applied to the samples gear_node published.
    for stream, source, fs, value in (
            (signals, blocks, 20000.0, lambda m: m.position[0]),
            (imu, accel, 51200.0, lambda m: m.linear_acceleration.x)):
        x: dict[int, float] = {}
        for msg in source:
            pairs = unpack_pairs(msg)
            for t, v in zip(pairs.first, pairs.second, strict=True):
                x[round(t * fs)] = v
        d = design(fs, 1000.0)
        p, q = d.step.numerator, d.step.denominator
        checked = 0
        for m in stream:
            k = (m.header.stamp.sec * 10**9 + m.header.stamp.nanosec) // 1_000_000
            i0 = k * p // q - d.half
            idx = range(i0, i0 + d.taps.shape[1])
            if all(i in x for i in idx):
                expected = float(d.taps[k * p % q] @ np.array([x[i] for i in idx]))
                assert value(m) == pytest.approx(expected, rel=1e-9, abs=1e-12)
                checked += 1
        assert checked > 1000
    # The XY spectrum is the spectrum, x and y apart.
    last = deserialize_message(xy[-1], PolygonStamped)
    spec = unpack_pairs(spectra[-1], SPECTRUM_LABELS)
    pts = np.array([(pt.x, pt.y) for pt in last.polygon.points])
    assert pts.shape[0] == spec.first.shape[0]
    assert np.allclose(pts[:, 0], spec.first, rtol=1e-6)


def test_shipped_layout_is_generated_and_reads_only_fields_that_exist() -> None:
    shipped = ROOT / "docs" / "foxglove" / "gear_sim.json"
    res = run_cli("layout")
    assert res.returncode == 0, res.stderr
    assert shipped.read_text() == res.stdout        # regenerate: gear_sim layout -o FILE
    layout = json.loads(shipped.read_text())
    paths = re.findall(r'"(/[a-z_/0-9]+\.[^"]+)"', json.dumps(layout))
    topics_used = re.findall(r'"topic(?:ToRender|Path)": "([^"]+)"', json.dumps(layout))
    known = {t if t.startswith("/") else f"/{t}" for t in DEFAULT_TOPICS}
    assert len(paths) >= 6
    for path in paths:
        topic, _, fields = path.partition(".")
        assert topic in known, path
        msgtype = known_type(topic)
        assert msgtype is not None
        _check_fields(msgtype, fields, path)
    assert set(topics_used) <= known
    kinds = re.findall(r'"panelType": "([A-Za-z]+)"', json.dumps(layout))
    assert {"Plot", "Parameters", "DiagnosticsSummary"} <= set(kinds)


LICHTBLICK_PANELS = {"Plot", "DiagnosticSummary", "RawMessages", "Parameters"}


def test_shipped_lichtblick_layout_is_the_same_view_in_the_form_lichtblick_imports() -> None:
    shipped = ROOT / "docs" / "foxglove" / "gear_sim_lichtblick.json"
    res = run_cli("layout", "--format", "lichtblick")
    assert res.returncode == 0, res.stderr
    assert shipped.read_text() == res.stdout   # gear_sim layout --format lichtblick -o FILE
    layout = json.loads(shipped.read_text())
    # What Lichtblick 1.28 checks at import ("missing or invalid fields: ...").
    assert set(layout) == {"configById", "globalVariables", "userNodes", "playbackConfig",
                           "layout"}
    leaves: list[str] = []

    def walk(node: Any) -> None:
        if isinstance(node, str):
            leaves.append(node)
            return
        assert set(node) == {"direction", "first", "second", "splitPercentage"}
        assert node["direction"] in ("row", "column") and 0 < node["splitPercentage"] < 100
        walk(node["first"])
        walk(node["second"])

    walk(layout["layout"])
    assert sorted(leaves) == sorted(layout["configById"])
    kinds = {key.split("!")[0] for key in leaves}
    assert kinds == LICHTBLICK_PANELS, kinds
    foxglove_form = json.loads((ROOT / "docs" / "foxglove" / "gear_sim.json").read_text())
    assert len(leaves) == json.dumps(foxglove_form).count('"panelType"')
    for key, config in layout["configById"].items():
        assert config.get("foxglovePanelTitle"), key
        if key.startswith("Plot!"):
            assert config["paths"] and all(p["enabled"] is True for p in config["paths"])
            assert config["xAxisVal"] in ("timestamp", "currentCustom")
            # the legend in a column beside the plot, never floating over its data; the
            # column as wide as its longest label needs (Lichtblick's default, 240 px, is
            # wider than the side tiles and left their plots nothing to draw in)
            assert config["legendDisplay"] == "left", key
            labels = [p["label"] for p in config["paths"]]
            assert config["showLegend"] is (len(labels) > 1), key
            if len(labels) > 1:
                assert len(set(labels)) == len(labels), labels
                assert 8 * max(map(len, labels)) < config["sidebarDimension"] <= 200, key


def _check_fields(msgtype: str, fields: str, path: str) -> None:
    """Every field of ``fields`` (a.b[0].c, a[:].b) exists in ``msgtype``, and indexing is
    used on sequences and arrays only."""
    current: str | None = msgtype
    for part in fields.split("."):
        name, indexed = re.sub(r"\[.*\]$", "", part), part.endswith("]")
        assert current is not None, f"{path}: {part!r} below a non-message field"
        defs = dict(STORE.fielddefs[current][1])
        assert name in defs, f"{path}: no field {name!r} in {current}"
        nodetype, detail = defs[name]
        if indexed:
            assert nodetype.name in ("SEQUENCE", "ARRAY"), f"{path}: {name} is not an array"
            nodetype, detail = detail[0]
        current = detail if nodetype.name == "NAME" else None


def test_bad_settings_refused_with_the_reason(tmp_path: Path) -> None:
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        with NodeProcess("foxglove_node", "--ros-args", "-p", f"port:={port}") as fox:
            code, _, err = fox.stop(sig=None, timeout=60)
        assert code == 2 and f"127.0.0.1:{port}" in err and "Traceback" not in err, err
    with NodeProcess("foxglove_node", "--ros-args", "-p", "port:=0",
                     "-p", "topic_pattern:=/gear/(") as fox:
        code, _, err = fox.stop(sig=None, timeout=60)
    assert code == 2 and "topic_pattern" in err and "regular expression" in err, err
