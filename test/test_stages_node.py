"""A two-stage preset live: gear_node over real DDS streams every stage's topics and every
shaft, equal to the offline integrator, in real time."""

from __future__ import annotations

import signal
from collections.abc import Iterator

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray

from gear_sim_ros.io.layout import TSA_LABELS, train_topics, unpack_pairs
from gear_sim_ros.model.integrator import StreamingIntegrator
from gear_sim_ros.nodes.gear_node import telemetry_qos

from rosutil import NodeProcess, ParamClient, ros_node, spin_until

RATE = 50.0


@pytest.fixture(scope="module")
def listener() -> Iterator[Node]:
    yield from ros_node("test_stages_listener")


def test_a_two_stage_preset_streams_every_stage_and_shaft_live(listener: Node) -> None:
    topics = ["gear/p", "gear/shaft1_speed", "gear/shaft2_speed", "gear/acceleration",
              *train_topics(2)]
    got: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {t: [] for t in topics}
    status: list[dict[str, str]] = []
    subs = [listener.create_subscription(
        Float64MultiArray, f"/two/{topic}",
        lambda m, t=topic: got[t].append((unpack_pairs(m).first, unpack_pairs(m).second)),
        telemetry_qos(RATE)) for topic in topics]
    subs.append(listener.create_subscription(
        DiagnosticArray, "/diagnostics",
        lambda m: status.extend({kv.key: kv.value for kv in s.values}
                                for s in m.status if "simulation" in s.name), 10))
    from geometry_msgs.msg import PolygonStamped

    casing: dict[str, list[PolygonStamped]] = {"xy": [], "marks": []}
    for key in casing:
        subs.append(listener.create_subscription(
            PolygonStamped, f"/two/gear/casing_spectrum_{key}",
            lambda m, k=key: casing[k].append(m), 10))
    tsa3: list[np.ndarray] = []
    subs.append(listener.create_subscription(
        Float64MultiArray, "/two/gear/shaft3_tsa",
        lambda m: tsa3.append(unpack_pairs(m, TSA_LABELS).second), 10))
    with NodeProcess("gear_node", "--ros-args", "-r", "__ns:=/two",
                     "-p", "preset:=phm09_two_stage") as proc, \
            NodeProcess("diagnostics_node", "--ros-args", "-r", "__ns:=/two") as diag:
        try:
            spin_until(listener, lambda: all(len(v) >= 60 for v in got.values()), 90,
                       "every stage's topics")
            params = ParamClient(listener, "/two/gear_node")
            assert params.get("stages", "stage2_teeth2") == [2, 80]
            (ok,) = params.set(stage2_crack2_severity=0.3)
            assert ok.successful, ok.reason
            (bad,) = params.set(stage2_crack2_tooth=80)
            assert not bad.successful and "stage 2" in bad.reason
            spin_until(listener, lambda: len(status) >= 3, 30, "diagnostics")
            # diagnostics_node averages the output shaft too (from the tacho on shaft 1)
            spin_until(listener, lambda: bool(tsa3), 60, "gear/shaft3_tsa")
            spin_until(listener, lambda: bool(casing["marks"]), 30, "the casing spectrum")
        finally:
            for sub in subs:
                listener.destroy_subscription(sub)
        code, _, err = proc.stop(signal.SIGINT)
        assert code == 0, err
        code, _, err = diag.stop(signal.SIGINT)
        assert code == 0, err
    assert tsa3[-1].size == 1024 and np.all(np.isfinite(tsa3[-1]))
    # The casing spectrum marks both stages' meshes (960 and 480 Hz at 1800 rpm) and
    # reaches 5.5 times the highest.
    marks = casing["marks"][-1].polygon.points
    f = np.array([pt.x for pt in marks])
    level = np.array([pt.y for pt in marks])
    top = np.nanmax(level)
    mesh = f[level == top]
    for hz in (480.0, 960.0, 1440.0):
        assert np.min(np.abs(mesh - hz)) < 3.2, hz
    assert f[-1] == pytest.approx(5.5 * 960.0, abs=3.2)
    assert np.any((level > 0) & (level < top))        # and the shafts' sidebands, lower

    def series(topic: str) -> tuple[np.ndarray, np.ndarray]:
        blocks = got[topic]
        return (np.concatenate([b[0] for b in blocks]), np.concatenate([b[1] for b in blocks]))

    fs = 20000.0
    t, p2 = series("gear/stage2/p")
    idx = np.rint(t * fs).astype(int)
    assert np.all(np.diff(idx) == 1), "stage 2's samples are gap-free"
    n = min(int(idx[-1]) + 1, int(idx[0]) + 40 * 400)
    offline = StreamingIntegrator({"preset": "phm09_two_stage"}).step(n)
    # Before the live fault change, stage 2 is the offline train's stage 2.
    k = idx[idx < n][:20 * 400]
    np.testing.assert_allclose(p2[:k.size], offline.stage(2).p[k], rtol=1e-12, atol=1e-14)
    _, rpm1 = series("gear/shaft1_speed")
    _, rpm3 = series("gear/shaft3_speed")
    assert rpm1[0] == pytest.approx(1800.0) and rpm3[0] == pytest.approx(1800.0 / 5.0)
    ta, _ = series("gear/acceleration")
    assert np.all(np.diff(np.rint(ta * 200000.0 / 3.0)) == 1)
    # paced to the wall clock, not run free: the median of its one-second reports never far
    # above 1 (one second after a stall reads high, the pacer catching up: 1.16 once under
    # a burner). Below 1 is a machine too loaded to keep up (0.80 once in a fresh clone's
    # CI, a CPU burner beside the suite's two workers): how far it keeps up is
    # bench_node's figure, not a test's
    achieved = float(np.median([float(s["real_time_factor_achieved"]) for s in status]))
    assert 0.5 < achieved < 1.25, status
