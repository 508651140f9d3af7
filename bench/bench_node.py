"""gear_node in real time and free-running, measured from a subscriber in another process.

Run: bash tools/bench.sh node          (about 80 s; --duration to change the real-time run)

Real time at the default physical gearbox (configure_by physical: the Kahraman-Singh
rig, f_n = 6.47 kHz), 20 kHz output, every topic on and the accelerometer at
51.2 kHz: achieved real-time factor, samples received against expected on every
topic (the accelerometer's on its own grid), CPU of the node process and, from its
diagnostics, of its physics (the rest is its messages, pacing and views), beside the same
integrator in this process paced at the node's block rate and in a busy loop, and the
publish-to-receive latency (DDS source timestamp to receive time, same clock).
Free-running (real_time_factor 0) at f_n = 1 kHz: simulated seconds per wall
second, next to the bare kernel's in this same run (the ceiling the node can reach).
"""

from __future__ import annotations

import argparse
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray

from gear_sim_ros.io.layout import ACCEL_TOPIC, GEARBOX_TOPICS, TELEMETRY_TOPICS, unpack_pairs
from gear_sim_ros.model.integrator import StreamingIntegrator
from gear_sim_ros.nodes.gear_node import telemetry_qos

from benchutil import cpu_seconds, private_domain

ROOT = Path(__file__).resolve().parents[1]
EXE = ROOT / "install" / "gear_sim_ros" / "lib" / "gear_sim_ros" / "gear_node"


EXTRA: list[str] = []   # parameters every run gets (--no-plot)


def start(*params: str) -> subprocess.Popen[bytes]:
    args = [str(EXE), "--ros-args"]
    for p in (*params, *EXTRA):
        args += ["-p", p]
    return subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


class Probe:
    def __init__(self, node: Node, rate_hz: float) -> None:
        topics = {**TELEMETRY_TOPICS, **GEARBOX_TOPICS, "acceleration": ACCEL_TOPIC}
        self.samples: dict[str, list[np.ndarray]] = {k: [] for k in topics}
        self.latency_ms: list[float] = []
        self.pace: list[tuple[float, float]] = []
        self.diag: list[dict[str, str]] = []
        for key, topic in topics.items():
            node.create_subscription(Float64MultiArray, topic, self._cb(key),
                                     telemetry_qos(rate_hz))
        node.create_subscription(DiagnosticArray, "/diagnostics", self._diag, 10)

    def _cb(self, key: str) -> Any:
        def cb(msg: Float64MultiArray, info: Any) -> None:
            self.samples[key].append(unpack_pairs(msg).first)
            if key == "p":
                self.latency_ms.append((info["received_timestamp"] - info["source_timestamp"])
                                       / 1e6)
                # DDS receive time against simulation time: the node's pace, whatever the
                # delay with which this process gets round to its callbacks.
                self.pace.append((info["received_timestamp"] / 1e9,
                                  float(self.samples[key][-1][-1])))
        return cb

    def _diag(self, msg: DiagnosticArray) -> None:
        for s in msg.status:
            if "simulation" in s.name:
                self.diag.append({kv.key: kv.value for kv in s.values})


def spin_for(node: Node, seconds: float) -> None:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.01)


def real_time_run(duration: float, fs: float, rate: float) -> dict[str, float]:
    proc = start("configure_by:=physical", f"sample_rate_hz:={fs}", f"publish_rate_hz:={rate}")
    node = Node("bench_probe")
    probe = Probe(node, rate)
    spin_for(node, 5.0)  # discovery and the numba cache load
    for v in probe.samples.values():
        v.clear()
    probe.latency_ms.clear()
    probe.pace.clear()
    c0, w0, d0 = cpu_seconds(proc.pid), time.monotonic(), len(probe.diag)
    spin_for(node, duration)
    c1, w1, d1 = cpu_seconds(proc.pid), time.monotonic(), len(probe.diag)
    # the node's own account of its integration's CPU, over the reports of the same window
    physics = [float(d["physics_cpu_percent"]) / 100 for d in probe.diag[d0 + 1:d1]]
    proc.send_signal(signal.SIGINT)
    code = proc.wait(timeout=20)
    spin_for(node, 3.0)  # take every message DDS delivered before the node stopped
    node.destroy_node()
    t = np.concatenate(probe.samples["p"])
    idx = np.rint(t * fs).astype(np.int64)
    expected = int(idx[-1] - idx[0] + 1)
    grid = {k: v for k, v in probe.samples.items() if k != "acceleration"}
    lost = {k: expected - sum(len(a) for a in v if len(a) and a[0] <= t[-1] + 1e-12)
            for k, v in grid.items()}
    gaps = int(np.sum(np.diff(idx) != 1))
    ta = np.concatenate(probe.samples["acceleration"])
    ia = np.rint(ta * 51200.0).astype(np.int64)
    lat = np.array(probe.latency_ms)
    wall, sim = np.array(probe.pace).T
    rtf = float(np.polyfit(wall - wall[0], sim - sim[0], 1)[0])
    return {"rtf": rtf, "cpu": (c1 - c0) / (w1 - w0),
            "physics": float(np.mean(physics)) if physics else float("nan"),
            "received": float(t.size), "expected": float(expected), "gaps": float(gaps),
            "accel_received": float(ta.size), "accel_expected": float(ia[-1] - ia[0] + 1),
            "accel_gaps": float(np.sum(np.diff(ia) != 1)),
            "lost_max": float(max(lost.values())), "p50": float(np.percentile(lat, 50)),
            "p99": float(np.percentile(lat, 99)), "exit": float(code)}


def free_run(seconds: float, fn: float, fs: float) -> float:
    proc = start(f"natural_frequency_hz:={fn}", f"sample_rate_hz:={fs}",
                 "real_time_factor:=0.0")
    node = Node("bench_free")
    probe = Probe(node, 50.0)
    spin_for(node, seconds)
    proc.send_signal(signal.SIGINT)
    proc.wait(timeout=20)
    node.destroy_node()
    rtfs = [float(d["real_time_factor_achieved"]) for d in probe.diag[1:]]
    return float(np.median(rtfs)) if rtfs else float("nan")


def kernel_rtf(params: dict[str, object], seconds: float = 3.0) -> float:
    integ = StreamingIntegrator(params)
    fs = float(integ.params["sample_rate_hz"])
    integ.step(400)
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        integ.step(400)
        n += 400
    return n / fs / (time.perf_counter() - t0)


def paced_cpu(params: dict[str, object], rate: float, seconds: float = 8.0) -> float:
    """The integrator's own CPU (this thread's) in fractions of a core, stepped one block
    per 1/rate s of wall time with sleeps between, as gear_node's timer paces it: on these
    VMs a block that follows a sleep runs at about half the speed of one in a busy loop."""
    integ = StreamingIntegrator(params)
    block = round(float(integ.params["sample_rate_hz"]) / rate)
    integ.step(block)
    cpu, n, nxt = 0.0, 0, time.monotonic()
    end = nxt + seconds
    while time.monotonic() < end:
        t0 = time.thread_time()
        integ.step(block)
        cpu += time.thread_time() - t0
        n += 1
        nxt += 1.0 / rate
        time.sleep(max(0.0, nxt - time.monotonic()))
    return cpu * rate / n


# every shaft-rate source on (model/shaft_forces.py), as --shaft-sources sets them
SHAFT_SOURCES = {"shaft1_balance_grade": 6.3, "shaft2_balance_grade": 6.3,
                 "coupling1_offset_mm": 0.03, "coupling2_offset_mm": 0.03,
                 "shaft1_bow_um": 20.0, "bearing1_looseness": 0.2,
                 "motor_magnetic_force_n": 20.0, "motor_broken_bars": 1}


def bearing_cost(kind: str, fs: float, rounds: int = 15) -> float:
    """The integrator's CPU seconds per simulated second that a 0.02 N s ``kind`` fault on
    bearing 1 adds at the node's gearbox: a healthy and a faulty integrator stepped in
    turns (a second of each per round, 400-sample blocks as the node does), the median
    difference. Interleaved in one process, it is not lost in the machine's drift between
    two node runs, as the node's own CPU difference is."""
    return added_cost({"bearing1_fault": kind, "bearing1_impulse_ns": 0.02}, fs, rounds)


def added_cost(extra: dict[str, Any], fs: float, rounds: int = 15) -> float:
    """What ``extra`` adds to the integrator at the node's gearbox, as bearing_cost."""
    rig = {"configure_by": "physical", "sample_rate_hz": fs}
    healthy = StreamingIntegrator(rig)
    faulty = StreamingIntegrator({**rig, **extra})
    blocks = round(fs / 400)
    diffs = []
    for r in range(rounds + 1):
        cost = []
        for integ in (healthy, faulty):
            t0 = time.process_time()
            for _ in range(blocks):
                integ.step(400)
            cost.append(time.process_time() - t0)
        if r:                       # the first round loads the caches
            diffs.append((cost[1] - cost[0]) * fs / (blocks * 400))
    return float(np.median(diffs))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--free-seconds", type=float, default=12.0)
    ap.add_argument("--no-plot", action="store_true",
                    help="plot_rate_hz:=0 (no gear/plot/* streams), to see what they cost")
    ap.add_argument("--free-only", action="store_true", help="only the free-running run")
    ap.add_argument("--bearing-fault", choices=("outer", "inner", "ball", "cage"),
                    help="also what this fault on shaft 1's bearing (0.02 N s) costs: three "
                         "pairs of healthy and faulty node runs, and the two integrators "
                         "interleaved in one process")
    ap.add_argument("--shaft-sources", action="store_true",
                    help="also what every shaft-rate source costs (unbalance, misalignment, "
                         "bow, looseness, the motor with a broken bar; SHAFT_SOURCES): three "
                         "pairs of node runs without and with them, and the two integrators "
                         "interleaved in one process")
    args = ap.parse_args()
    if args.bearing_fault and args.shaft_sources:
        ap.error("--bearing-fault and --shaft-sources: measure one at a time")
    if args.no_plot:
        EXTRA.append("plot_rate_hz:=0.0")
    private_domain(60)
    rclpy.init()
    fs, rate = 20000.0, 50.0
    free = free_run(args.free_seconds, 1000.0, fs)
    if args.free_only:
        bare = kernel_rtf({"natural_frequency_hz": 1000.0, "sample_rate_hz": fs})
        print(f"free-running, f_n = 1 kHz: node {free:.1f}x real time; bare kernel {bare:.1f}x"
              f" in this run   (target >= 20x){' (no plot streams)' if args.no_plot else ''}")
        rclpy.try_shutdown()
        return
    rt = real_time_run(args.duration, fs, rate)
    faulty = None
    pairs: list[float] = []
    what = (f"a {args.bearing_fault} fault on bearing 1 (0.02 N s)" if args.bearing_fault
            else "every shaft-rate source" if args.shaft_sources else "")
    if what:
        # healthy and faulty node runs in turns, in alternating order (H F, F H, H F): the
        # machine's drift between runs is as large as what is measured
        fault = ([f"bearing1_fault:={args.bearing_fault}", "bearing1_impulse_ns:=0.02"]
                 if args.bearing_fault else [f"{k}:={v}" for k, v in SHAFT_SOURCES.items()])
        for k in range(3):
            cpu = {}
            for with_fault in ((False, True) if k % 2 == 0 else (True, False)):
                EXTRA.extend(fault if with_fault else [])
                run = real_time_run(args.duration / 2, fs, rate)
                del EXTRA[len(EXTRA) - (len(fault) if with_fault else 0):]
                cpu[with_fault] = run["cpu"]
                faulty = run if with_fault else faulty
            pairs.append(cpu[True] / cpu[False])
    bare = kernel_rtf({"natural_frequency_hz": 1000.0, "sample_rate_hz": fs})
    bare_rig = kernel_rtf({"configure_by": "physical", "sample_rate_hz": fs})
    paced = paced_cpu({"configure_by": "physical", "sample_rate_hz": fs}, rate)
    extra = (bearing_cost(args.bearing_fault, fs) if args.bearing_fault
             else added_cost(SHAFT_SOURCES, fs) if args.shaft_sources else 0.0)
    rclpy.try_shutdown()
    block_ms = 1000.0 / rate
    print(f"real time, default physical gearbox (f_n = 6.47 kHz), {fs:g} Hz output, 11 "
          f"sample-grid topics + accelerometer at 51.2 kHz, {rate:g} blocks/s, "
          f"{args.duration:g} s:")
    print(f"  achieved real-time factor   {rt['rtf']:.4f}   (target 1.000 +- 0.002)")
    print(f"  node CPU                    {100 * rt['cpu']:.1f} % of one core   (target <= 35 %;"
          f" its integrator with sensors alone needs {100 / bare_rig:.1f} %)")
    print(f"  its physics, in the node    {100 * rt['physics']:.1f} % (its thread's CPU in "
          "box.step, as its diagnostics report it)")
    print(f"  beyond its physics          {100 * (rt['cpu'] - rt['physics']):.1f} % (messages, "
          f"pacing, views, DDS's threads; target <= its physics' {100 * rt['physics']:.1f} %)")
    print(f"  the integrator alone        {100 * paced:.1f} % paced at {rate:g} blocks/s in this "
          f"process (no ROS), {100 / bare_rig:.1f} % in a busy loop")
    print(f"  beyond the busy loop's      {100 * rt['cpu'] - 100 / bare_rig:.1f} % (the node "
          "against the integrator at its fastest: an upper bound of the node's own cost)")
    print(f"  samples received/expected   {rt['received']:.0f} / {rt['expected']:.0f}, gaps "
          f"{rt['gaps']:.0f}, worst topic lost {rt['lost_max']:.0f}   (target 0 lost)")
    print(f"  accelerometer samples       {rt['accel_received']:.0f} / "
          f"{rt['accel_expected']:.0f}, gaps {rt['accel_gaps']:.0f}")
    print(f"  latency p50 / p99           {rt['p50']:.2f} / {rt['p99']:.2f} ms   (target p99 <= "
          f"{block_ms + 5:.0f} ms = one block period + 5 ms)")
    print(f"  exit status on SIGINT       {rt['exit']:.0f}")
    if faulty is not None:
        print(f"  with {what}: node CPU "
              f"{', '.join(f'{r:.3f}' for r in pairs)} of the healthy run's in three "
              f"alternating pairs of {args.duration / 2:g} s, median {np.median(pairs):.3f}; "
              f"RTF {faulty['rtf']:.4f}, lost {faulty['lost_max']:.0f}")
        print(f"  {'the bearings' if args.bearing_fault else 'the sources'}' own cost "
              "(integrators interleaved in one process): "
              f"+{100 * extra:.2f} % of one core, {(rt['cpu'] + extra) / rt['cpu']:.3f} of the "
              f"healthy node's CPU   (target <= 1.10)")
    print(f"free-running, f_n = 1 kHz: node {free:.1f}x real time; bare kernel {bare:.1f}x in "
          f"this run   (target >= 20x)")
    sys.stdout.flush()


if __name__ == "__main__":
    main()
