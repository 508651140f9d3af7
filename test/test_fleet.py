"""Several gearboxes side by side: distinct diagnostic names, one /clock, the launch plan."""

from __future__ import annotations

import itertools
import runpy
import signal
import sys
import time
import types
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from gear_sim_ros.errors import GearSimError
from gear_sim_ros.nodes.fleet import Gearbox, plan

from rosutil import NodeProcess, ros_node, spin_until

LAUNCH = Path(__file__).resolve().parents[1] / "launch" / "gear_sim.launch.py"


@pytest.fixture(scope="module")
def listener() -> Iterator[Node]:
    yield from ros_node("test_fleet_listener")


def test_two_boxes_have_their_own_status_names_and_one_monotonic_clock(listener: Node) -> None:
    names: set[str] = set()
    clock: list[float] = []
    subs = [listener.create_subscription(
                DiagnosticArray, "/diagnostics", lambda m: names.update(s.name for s in m.status),
                10),
            listener.create_subscription(
                Clock, "/clock", lambda m: clock.append(m.clock.sec + 1e-9 * m.clock.nanosec),
                100)]
    boxes = plan(gearboxes="box1,box2")
    args = [["--ros-args", "-r", f"__ns:={b.namespace}", "-p",
             f"publish_clock:={str(b.publish_clock).lower()}"] for b in boxes]
    with NodeProcess("gear_node", *args[0]) as one:
        time.sleep(2.0)  # box2 starts later, so its time would run behind box1's
        with NodeProcess("gear_node", *args[1]) as two, \
                NodeProcess("diagnostics_node", "--ros-args", "-r", "__ns:=/box1") as diag1, \
                NodeProcess("diagnostics_node", "--ros-args", "-r", "__ns:=/box2") as diag2:
            want = {"/box1/gear_node: simulation", "/box2/gear_node: simulation",
                    "/box1/diagnostics_node: gearbox", "/box2/diagnostics_node: gearbox"}
            try:
                spin_until(listener, lambda: want <= names and len(clock) > 200, 60,
                           "both boxes' statuses and /clock")
            finally:
                for s in subs:
                    listener.destroy_subscription(s)
            for p in (two, diag1, diag2, one):
                assert p.stop(signal.SIGINT)[0] == 0
    assert all(b > a for a, b in itertools.pairwise(clock)), "/clock jumped back"


def test_plan_gives_one_clock_publisher_and_checks_names() -> None:
    assert plan() == [Gearbox("", True)]
    assert plan(namespace="box7") == [Gearbox("/box7", True)]
    assert plan(count="3") == [Gearbox("/box1", True), Gearbox("/box2", False),
                               Gearbox("/box3", False)]
    assert [b.publish_clock for b in plan(gearboxes="a, /b ,c")] == [True, False, False]
    for bad, words in [({"count": "0"}, "from 1 to 100"), ({"count": "two"}, "whole number"),
                       ({"gearboxes": "a,a"}, "twice"), ({"gearboxes": "a,,b"}, "namespace"),
                       ({"gearboxes": "1box"}, "not a valid ROS namespace"),
                       ({"gearboxes": "a", "count": "2"}, "not both")]:
        with pytest.raises(GearSimError, match=words):
            plan(**bad)


class _Recorded:
    """Stand-in for a launch action: keeps the keyword arguments it was given."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        self.args, self.kwargs = args, kwargs


def _run_launch_file(arguments: dict[str, str]) -> list[dict[str, Any]]:
    """Evaluate launch/gear_sim.launch.py with stand-ins for `launch` (not installable here)
    and return the keyword arguments of every Node it asks launch to start."""
    class Config:
        def __init__(self, name: str) -> None:
            self.name = name

        def perform(self, context: Any) -> str:
            return arguments.get(self.name, "")

    fake = {
        "launch": types.SimpleNamespace(LaunchDescription=_Recorded, LaunchContext=object),
        "launch.actions": types.SimpleNamespace(DeclareLaunchArgument=_Recorded,
                                                OpaqueFunction=_Recorded),
        "launch.substitutions": types.SimpleNamespace(LaunchConfiguration=Config),
        "launch_ros.actions": types.SimpleNamespace(Node=_Recorded),
        "launch_ros": types.SimpleNamespace(),
    }
    saved = {k: sys.modules.get(k) for k in fake}
    sys.modules.update(fake)  # type: ignore[arg-type]
    try:
        desc = runpy.run_path(str(LAUNCH))["generate_launch_description"]()
    finally:
        for k, v in saved.items():
            if v is None:
                sys.modules.pop(k, None)
            else:
                sys.modules[k] = v
    declared = {a.args[0] for a in desc.args[0] if not a.kwargs.get("function")}
    assert {"namespace", "gearboxes", "count"} <= declared
    opaque = next(a for a in desc.args[0] if a.kwargs.get("function"))
    return [n.kwargs for n in opaque.kwargs["function"](None)]


def test_launch_file_starts_each_box_and_lets_only_the_first_publish_clock() -> None:
    nodes = _run_launch_file({"gearboxes": "box1,box2"})
    gear = [n for n in nodes if n["executable"] == "gear_node"]
    diag = [n for n in nodes if n["executable"] == "diagnostics_node"]
    assert [n["namespace"] for n in gear] == ["/box1", "/box2"] == [n["namespace"] for n in diag]
    assert [n["parameters"][1]["publish_clock"] for n in gear] == [True, False]
    assert all(n["parameters"][0].endswith("config/gear_sim.yaml") for n in nodes)
    single = _run_launch_file({})
    assert [n["namespace"] for n in single] == ["", ""]
