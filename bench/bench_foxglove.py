"""foxglove_node: CPU and delay forwarding the telemetry to a WebSocket client; the cost of
the 1 kHz plot streams.

Run: bash tools/bench.sh foxglove           (about 4 minutes)

1. Telemetry at 20 kHz (the twelve block topics: 11 x 400 samples and the accelerometer's
   1024, 50 times a second) from a publisher that writes its wall-clock publish time into
   each block; foxglove_node forwards them to one client, which measures the delay from
   publish to receipt. Beside it, in the same run: a bare rclpy raw subscriber of the same
   topics (the floor of any Python forwarder).
2. gear_node with plot_rate_hz 1000 against 0 (the cost of making the plot streams), and
   foxglove_node forwarding the two plot streams (2000 messages a second) to one client
   against a bare raw subscriber of them.
Targets (issue 13): 1. at most 15 % of a core, p99 delay <= 50 ms; 2. at most 10 %.
Figures are medians over rounds; the rounds alternate, so drift hits both sides alike.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import signal
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import websockets
from websockets.typing import Subprotocol

from gear_sim_ros.io.bag_writer import STORE
from gear_sim_ros.nodes.foxglove_node import serving_port

from benchutil import cpu_seconds, private_domain

LIB = Path(__file__).resolve().parents[1] / "install" / "gear_sim_ros" / "lib" / "gear_sim_ros"
TELEMETRY = ["gear/p", "gear/velocity", "gear/mesh_force", "gear/backlash", "gear/dte_um",
             "gear/mesh_force_n", "gear/shaft1_angle", "gear/shaft1_speed", "gear/shaft2_angle",
             "gear/shaft2_speed", "gear/tacho"]
PLOT = ["/gear/plot/signals", "/gear/plot/acceleration"]

PUBLISHER = f"""
import time, array, rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64MultiArray, MultiArrayDimension, MultiArrayLayout
rclpy.init()
n = rclpy.create_node("telemetry_publisher")
qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
pubs = [(n.create_publisher(Float64MultiArray, t, qos), 400) for t in {TELEMETRY!r}]
pubs.append((n.create_publisher(Float64MultiArray, "gear/acceleration", qos), 1024))
def block(size):
    m = Float64MultiArray()
    m.layout = MultiArrayLayout(dim=[MultiArrayDimension(label="sample", size=size,
        stride=2 * size), MultiArrayDimension(label="time_s,value", size=2, stride=2)])
    m.data = array.array("d", [0.0] * (2 * size))
    return m
msgs = [(p, block(s)) for p, s in pubs]
next_t = time.monotonic()
while rclpy.ok():
    for p, m in msgs:
        m.data[0] = time.time()
        p.publish(m)
    next_t += 0.02
    time.sleep(max(0.0, next_t - time.monotonic()))
"""

BARE = """
import importlib, sys, rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
def get_message(t):
    pkg, kind, name = t.split("/")
    return getattr(importlib.import_module(f"{pkg}.{kind}"), name)
rclpy.init()
n = rclpy.create_node("bare_subscriber")
qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
count = [0]
def cb(data):
    count[0] += 1
for spec in sys.argv[1:]:
    topic, msgtype = spec.split("=")
    n.create_subscription(get_message(msgtype), topic, cb, qos, raw=True)
rclpy.spin(n)
"""


def start(cmd: list[str]) -> subprocess.Popen[str]:
    return subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def stop(*procs: subprocess.Popen[str]) -> None:
    for p in procs:
        p.send_signal(signal.SIGINT)
    for p in procs:
        try:
            p.wait(timeout=30)
        except subprocess.TimeoutExpired:
            p.kill()


def fox_port(proc: subprocess.Popen[str]) -> int:
    assert proc.stderr is not None
    for line in proc.stderr:
        port = serving_port(line)
        if port is not None:
            return port
    raise RuntimeError("foxglove_node did not start")


async def client(port: int, topics: list[str], seconds: float, delays: list[float] | None,
                 cpu: dict[str, float], pid: int) -> int:
    """Subscribe to ``topics``, settle, then measure ``pid``'s CPU for ``seconds`` while
    reading; the delay of each block (its data[0] is the publish time) goes to ``delays``."""
    async with websockets.connect(f"ws://127.0.0.1:{port}",
                                  subprotocols=[Subprotocol("foxglove.sdk.v1")],
                                  max_size=None) as ws:
        chans: dict[str, int] = {}
        while not set(topics) <= set(chans):
            msg = await ws.recv()
            if isinstance(msg, str) and json.loads(msg)["op"] == "advertise":
                chans.update({c["topic"]: c["id"] for c in json.loads(msg)["channels"]})
        await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
            {"id": i, "channelId": chans[t]} for i, t in enumerate(topics)]}))
        count, measuring, end = 0, False, time.monotonic() + 3.0
        while True:
            msg = await ws.recv()
            now = time.time()
            if time.monotonic() > end:
                if measuring:
                    cpu["cpu"] = (cpu_seconds(pid) - cpu["c0"]) / (time.monotonic() - cpu["w0"])
                    return count
                measuring, end = True, time.monotonic() + seconds
                cpu["c0"], cpu["w0"] = cpu_seconds(pid), time.monotonic()
            if not (isinstance(msg, bytes) and msg[0] == 1) or not measuring:
                continue
            count += 1
            if delays is not None:
                delays.append(now - _first_value(msg[13:]))


def _first_value(payload: bytes) -> float:
    msg: Any = STORE.deserialize_cdr(payload, "std_msgs/msg/Float64MultiArray")
    return float(msg.data[0])


def idle_cpu(pid: int, seconds: float) -> float:
    time.sleep(3.0)
    c0, w0 = cpu_seconds(pid), time.monotonic()
    time.sleep(seconds)
    return (cpu_seconds(pid) - c0) / (time.monotonic() - w0)


def forwarding(seconds: float, rounds: int) -> None:
    fox_cpu, bare_cpu, delays, rates = [], [], [], []
    topics = [f"/{t}" for t in [*TELEMETRY, "gear/acceleration"]]
    for _ in range(rounds):
        pub = start([sys.executable, "-c", PUBLISHER])
        fox = start([str(LIB / "foxglove_node"), "--ros-args", "-p", "port:=0"])
        port = fox_port(fox)
        cpu: dict[str, float] = {}
        d: list[float] = []
        n = asyncio.run(client(port, topics, seconds, d, cpu, fox.pid))
        fox_cpu.append(cpu["cpu"])
        delays += d
        rates.append(n / seconds)
        stop(fox)
        bare = start([sys.executable, "-c", BARE,
                      *(f"{t}=std_msgs/msg/Float64MultiArray" for t in topics)])
        bare_cpu.append(idle_cpu(bare.pid, seconds))
        stop(bare, pub)
    delays.sort()
    p50, p99 = delays[len(delays) // 2], delays[int(0.99 * (len(delays) - 1))]
    print(f"1. telemetry at 20 kHz (12 topics, 600 blocks/s) to one client, {rounds} rounds of "
          f"{seconds:g} s:")
    print(f"   foxglove_node CPU                 {100 * statistics.median(fox_cpu):5.1f} % of a "
          f"core  (target <= 15 %)")
    print(f"   bare raw subscriber (floor)       {100 * statistics.median(bare_cpu):5.1f} %")
    print(f"   blocks received per second        {statistics.median(rates):6.0f}")
    print(f"   delay publish -> client: p50 {1e3 * p50:.1f} ms, p99 {1e3 * p99:.1f} ms "
          f"(target p99 <= 50 ms), {len(delays)} blocks")


def plot_streams(seconds: float, rounds: int) -> None:
    gear_on: list[float] = []
    gear_off: list[float] = []
    fox_cpu: list[float] = []
    bare_cpu: list[float] = []
    for _ in range(rounds):
        for rate, out in (("1000.0", gear_on), ("0.0", gear_off)):
            gear = start([str(LIB / "gear_node"), "--ros-args", "-p", f"plot_rate_hz:={rate}"])
            out.append(idle_cpu(gear.pid, seconds))
            stop(gear)
        gear = start([str(LIB / "gear_node")])
        fox = start([str(LIB / "foxglove_node"), "--ros-args", "-p", "port:=0"])
        cpu: dict[str, float] = {}
        asyncio.run(client(fox_port(fox), PLOT, seconds, None, cpu, fox.pid))
        fox_cpu.append(cpu["cpu"])
        stop(fox)
        bare = start([sys.executable, "-c", BARE, "/gear/plot/signals=sensor_msgs/msg/JointState",
                      "/gear/plot/acceleration=sensor_msgs/msg/Imu"])
        bare_cpu.append(idle_cpu(bare.pid, seconds))
        stop(bare, gear)
    on, off = 100 * statistics.median(gear_on), 100 * statistics.median(gear_off)
    print(f"2. plot streams at 1 kHz (2000 messages/s), {rounds} rounds of {seconds:g} s:")
    print(f"   gear_node plot_rate_hz 1000       {on:5.1f} % of a core")
    print(f"   gear_node plot_rate_hz 0          {off:5.1f} %   -> the streams cost "
          f"{on - off:4.1f} % (target <= 10 %)")
    print(f"   foxglove_node forwarding them     {100 * statistics.median(fox_cpu):5.1f} %")
    print(f"   bare raw subscriber (floor)       {100 * statistics.median(bare_cpu):5.1f} %")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=15.0)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--part", type=int, choices=(1, 2), help="only part 1 or 2")
    args = ap.parse_args()
    private_domain(60)
    if args.part in (None, 1):
        forwarding(args.seconds, args.rounds)
    if args.part in (None, 2):
        plot_streams(args.seconds, args.rounds)


if __name__ == "__main__":
    main()
