"""Stopping the nodes: any sequence of SIGINT/SIGTERM at any spacing, and use_sim_time.

`ros2 launch` stopped with Ctrl-C delivers SIGINT twice to every node: once from the
terminal to the whole process group, once from launch itself. The test reproduces
that pattern without launch: the three nodes share one process group.
"""

from __future__ import annotations

import os
import signal
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from mcap.reader import make_reader
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from gear_sim_ros.io.reader import Recording

from rosutil import NodeProcess, metadata_count, ros_node, spin_until, wait_for

# Deadlines under load are what these check: run alone, not beside a second worker.
pytestmark = pytest.mark.serial

INT, TERM = signal.SIGINT, signal.SIGTERM


@pytest.fixture(scope="module")
def listener() -> Iterator[Node]:
    yield from ros_node("test_signals_listener")


def _assert_complete(out: Path) -> None:
    """The recording was finalized: summary and statistics present, nothing cut short."""
    mcap = next(out.glob("*.mcap"))
    with open(mcap, "rb") as fh:
        summary = make_reader(fh).get_summary()
    assert summary is not None and summary.statistics is not None, "recording not finalized"
    with Recording(out) as rec:
        n = sum(1 for _ in rec.messages())
        assert not rec.truncated and not rec.damage, rec.error
    assert n == summary.statistics.message_count > 0


@pytest.mark.parametrize("signals, spacing_s", [
    ((INT, INT), 0.0),        # the launch pattern, back to back
    ((INT, INT), 0.05),       # the launch pattern as measured with a real terminal
    ((INT, INT), 0.7),        # a user pressing Ctrl-C twice
    ((TERM, INT, TERM), 0.01),  # launch escalating, mixed signals
])
def test_launch_pattern_ends_every_node_with_status_0_and_a_complete_recording(
        tmp_path: Path, signals: tuple[int, ...], spacing_s: float) -> None:
    out = tmp_path / "rec"
    ns = "/launchsig"
    with NodeProcess("recorder_node", "-o", str(out), f"{ns}/gear/p", f"{ns}/gear/parameters",
                     "/diagnostics", process_group=0) as recorder:
        group = recorder.proc.pid
        with NodeProcess("gear_node", "--ros-args", "-r", f"__ns:={ns}",
                         process_group=group) as gear, \
                NodeProcess("diagnostics_node", "--ros-args", "-r", f"__ns:={ns}",
                            process_group=group) as diag:
            procs = {"recorder_node": recorder, "gear_node": gear, "diagnostics_node": diag}
            wait_for(lambda: metadata_count(out) > 20 or not recorder.alive(), 60,
                  "the recorder to store messages")
            os.killpg(group, signals[0])            # the terminal: the whole group
            for sig in signals[1:]:                 # launch: each node on its own
                time.sleep(spacing_s)
                for p in procs.values():
                    if p.alive():
                        p.proc.send_signal(sig)
            results = {name: p.stop(None) for name, p in procs.items()}
    for name, (code, _, err) in results.items():
        assert code == 0, f"{name} exited {code}:\n{err}"
        assert "Traceback" not in err, f"{name}:\n{err}"
        assert "KeyboardInterrupt" not in err, f"{name}:\n{err}"
    assert "cut short" not in results["recorder_node"][2]
    _assert_complete(out)


@pytest.mark.parametrize("delay_s", [0.3, 1.0])
def test_signal_during_start_up_ends_with_status_0(delay_s: float) -> None:
    with NodeProcess("gear_node", "--ros-args", "-r", "__ns:=/early") as proc:
        time.sleep(delay_s)
        code, _, err = proc.stop(INT)
    assert code == 0, err
    assert "Traceback" not in err


def _statuses(listener: Node, name_part: str) -> list[DiagnosticStatus]:
    got: list[DiagnosticStatus] = []
    listener.create_subscription(
        DiagnosticArray, "/diagnostics",
        lambda m: got.extend(s for s in m.status if name_part in s.name), 10)
    return got


def test_diagnostics_node_with_sim_time_says_it_waits_for_clock_and_resumes(
        listener: Node) -> None:
    got = _statuses(listener, "/simwait/diagnostics_node")
    with NodeProcess("diagnostics_node", "--ros-args", "-r", "__ns:=/simwait",
                     "-p", "use_sim_time:=true") as proc:
        spin_until(listener, lambda: any("waiting for /clock" in s.message for s in got), 30,
                   "a 'waiting for /clock' status")
        assert all(s.level == DiagnosticStatus.WARN for s in got)
        # Once /clock runs, the ROS-time update timer fires: the regular status appears.
        clock = listener.create_publisher(Clock, "/clock", 10)
        t = [100.0]

        def tick() -> None:
            t[0] += 0.05
            msg = Clock()
            msg.clock.sec, msg.clock.nanosec = int(t[0]), int((t[0] % 1) * 1e9)
            clock.publish(msg)

        timer = listener.create_timer(0.05, tick)
        try:
            spin_until(listener, lambda: any("filling window" in s.message for s in got), 30,
                       "the regular status once /clock advances")
            end = time.monotonic() + 1.5  # the watch looks once a second
            spin_until(listener, lambda: time.monotonic() > end, 5, "the watch's next look")
        finally:
            listener.destroy_timer(timer)
            listener.destroy_publisher(clock)
        code, _, err = proc.stop(INT)
    assert code == 0, err
    assert "waiting for /clock" in err and "/clock is advancing again" in err


def test_gear_node_with_sim_time_streams_on_the_wall_clock_and_stops(listener: Node) -> None:
    from std_msgs.msg import Float64MultiArray

    from gear_sim_ros.nodes.gear_node import telemetry_qos

    blocks: list[int] = []
    sub = listener.create_subscription(Float64MultiArray, "/simgear/gear/p",
                                       lambda m: blocks.append(len(m.data)), telemetry_qos(50))
    with NodeProcess("gear_node", "--ros-args", "-r", "__ns:=/simgear",
                     "-p", "use_sim_time:=true", "-p", "publish_clock:=false") as proc:
        try:
            spin_until(listener, lambda: len(blocks) >= 20, 60, "blocks with use_sim_time")
        finally:
            listener.destroy_subscription(sub)
        code, _, err = proc.stop(TERM)
    assert code == 0, err
    assert "use_sim_time is true" in err


@pytest.mark.parametrize("sig", [INT, TERM])
def test_recorder_with_sim_time_and_no_clock_stops_and_finalizes(tmp_path: Path,
                                                                 sig: int) -> None:
    out = tmp_path / "simrec"
    with NodeProcess("recorder_node", "-o", str(out), "/simrec/gear/p", "--ros-args",
                     "-p", "use_sim_time:=true") as rec:
        with NodeProcess("gear_node", "--ros-args", "-r", "__ns:=/simrec",
                         "-p", "publish_clock:=false") as gear:
            wait_for(lambda: metadata_count(out) > 5 or not rec.alive(), 60, "recorded blocks")
            assert gear.stop(INT)[0] == 0
        code, _, err = rec.stop(sig, timeout=10)
    assert code == 0, err
    _assert_complete(out)
