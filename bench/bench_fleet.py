"""How many gearboxes fit live on this machine: gear_fleet processes against gear_node ones.

Run: bash tools/bench.sh fleet [--counts 10,20,25] [--seconds 60] [--single 8] [--shaft-sources]

At the default model with the accelerometer on, every topic published, N gearboxes in
/box1 .. /boxN started as `ros2 launch gear_sim_ros gear_sim.launch.py count:=N
diagnostics:=false` starts them (nodes/fleet.py split: one gear_fleet process per CPU
core). A probe in a third process takes every box's gear/p and /diagnostics. Per N: the
fleet's CPU (all its processes, % of one core), each box's real-time factor (the trend
of its blocks' lateness, Probe.pace_of), its overruns (from /diagnostics), the samples
missing or out of order on gear/p, and the worst box's p99 lateness of a block behind
its schedule. N fits
when every box shows 1.0000 (within 5e-5), no overrun, no gap and a p99 lateness within
one block period (20 ms).
For comparison in the same run, ``--single`` gearboxes each in a gear_node process of its
own (what count:=N cost before gear_fleet).
"""

from __future__ import annotations

import argparse
import os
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
from rclpy.qos import QoSProfile
from rclpy.serialization import deserialize_message
from scipy.stats import theilslopes

from gear_sim_ros.nodes.fleet import plan, split
from gear_sim_ros.nodes.gear_node import telemetry_qos
from gear_sim_ros.nodes.topics import queued, raw_subscription

from benchutil import cpu_seconds, private_domain

ROOT = Path(__file__).resolve().parents[1]
BIN = ROOT / "install" / "gear_sim_ros" / "lib" / "gear_sim_ros"
PARAMS = ROOT / "config" / "gear_sim.yaml"
FS = 20000.0
WARM_S = float(os.environ.get("WARM_S", "8"))
ENVELOPE_WINDOWS = 10   # the lateness envelope is taken in each tenth of the run
TAKE_PERIOD_S = 0.02   # the queues hold two seconds of blocks; one take a block period


def block_times(raw: bytes) -> np.ndarray:
    """The time column of a serialized block (io/layout.py's pairs layout), read in place:
    a probe of twenty gearboxes that built every message as a Python object would take
    more CPU than half of them (and then measure itself). Little-endian CDR: the first
    dimension's label "sample" at byte 12, its size at byte 20; the data, n (time, value)
    pairs, last."""
    if raw[12:19] != b"sample\0":
        raise ValueError("not a block of the pairs layout")
    n = int.from_bytes(raw[20:24], "little")
    return np.frombuffer(raw, "<f8", count=2 * n, offset=len(raw) - 16 * n)[::2]


class Probe:
    """Every box's gear/p sample indices and its real-time factors from /diagnostics.

    Its subscriptions belong to a node no executor spins: take() empties their queues
    (reliable, two seconds deep) every TAKE_PERIOD_S, as recorder_node does. Dispatched one
    callback at a time by rclpy's executor, which rebuilds its wait set of 21 subscriptions
    at every wake-up, the probe took 76 % of a core at 20 boxes (1000 blocks a second):
    CPU the gearboxes then lacked, so the bench measured its own load as their lateness.
    A block's lateness is read from its DDS source timestamp, so when it is taken does not
    matter."""

    def __init__(self, node: Node, namespaces: list[str]) -> None:
        self.first: dict[str, list[np.ndarray]] = {ns: [] for ns in namespaces}
        self.overruns: dict[str, int] = dict.fromkeys(namespaces, 0)
        self.pace: dict[str, list[tuple[float, float]]] = {ns: [] for ns in namespaces}
        self.overruns_at_start: dict[str, int] = {}
        self.blocks = {ns: raw_subscription(node, "std_msgs/msg/Float64MultiArray",
                                            f"{ns}/gear/p", _never_called, telemetry_qos(50.0))
                       for ns in namespaces}
        self.diagnostics = raw_subscription(node, "diagnostic_msgs/msg/DiagnosticArray",
                                            "/diagnostics", _never_called,
                                            QoSProfile(depth=1000))
        self.subs = [*self.blocks.values(), self.diagnostics]
        self.recording = False

    def take(self) -> None:
        """Everything queued since the last take, in each topic's order of arrival."""
        for ns, sub in self.blocks.items():
            for raw, info in queued(sub):
                if self.recording:
                    t = block_times(raw)
                    self.first[ns].append(np.rint(t * FS).astype(np.int64))
                    self.pace[ns].append((info["source_timestamp"] / 1e9, float(t[-1])))
        for raw, _info in queued(self.diagnostics):
            self._diag(deserialize_message(raw, DiagnosticArray))

    def pace_of(self, ns: str) -> tuple[float, float]:
        """(real-time factor, p99 lateness in ms) of a box's blocks over the run.

        A block's lateness is the time it was published (DDS source timestamp) minus its
        simulation time. Kept pace means a constant lower envelope: the blocks whose tick
        fired at once are on the schedule, the others late by the executor's queue (ten
        boxes of one process tick together). So the factor is the trend of the envelope,
        the 10th percentile of the lateness in each tenth of the run, by Theil and Sen's
        median of pairwise slopes. The envelope also steps by a millisecond or two when the
        order in which one process serves its boxes changes, and does not drift after it:
        taken from its first and last thirds alone, such a step read as a factor of 0.9999
        or 1.0002 at 10 boxes using a quarter of the machine. The jitter is reported on its
        own: the p99 of the lateness above the envelope.
        """
        if len(self.pace[ns]) < 30:
            return float("nan"), float("nan")
        wall, sim = np.array(self.pace[ns]).T
        late = wall - sim
        parts = np.array_split(np.arange(len(late)), ENVELOPE_WINDOWS)
        envelope = [np.percentile(late[i], 10) for i in parts]
        slope = theilslopes(envelope, [np.mean(sim[i]) for i in parts]).slope
        rtf = 1.0 / (1.0 + slope)
        return rtf, 1e3 * float(np.percentile(late - np.percentile(late, 10), 99))

    def _diag(self, msg: DiagnosticArray) -> None:
        if not self.recording:
            return
        for s in msg.status:
            ns = s.hardware_id.rsplit("/gear_node", 1)[0]
            if s.name.endswith("gear_node: simulation") and ns in self.overruns:
                values = {kv.key: kv.value for kv in s.values}
                seen = int(values["overruns"])   # since the node started
                self.overruns_at_start.setdefault(ns, seen)
                self.overruns[ns] = seen - self.overruns_at_start[ns]

    def gaps(self, ns: str) -> int:
        """Samples missing or out of order on gear/p while recording."""
        if not self.first[ns]:
            return -1
        k = np.concatenate(self.first[ns])
        return int(np.sum(np.diff(k) != 1))


def _never_called(_msg: Any) -> None:
    """The probe's subscriptions' callback: their node is never spun, Probe.take takes."""


def spin_for(probe: Probe, seconds: float) -> None:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        probe.take()
        time.sleep(TAKE_PERIOD_S)
    probe.take()


def with_sources(path: Path, values: dict[str, Any]) -> Path:
    """config/gear_sim.yaml with ``values`` set for every gear_node: a params file."""
    import yaml

    doc = yaml.safe_load(PARAMS.read_text())
    doc["/**/gear_node"]["ros__parameters"].update(values)
    path.write_text(yaml.safe_dump(doc))
    return path


def start(count: int, single: bool) -> list[subprocess.Popen[bytes]]:
    boxes = plan(count=str(count))
    if single:
        return [subprocess.Popen(
            [str(BIN / "gear_node"), "--ros-args", "--params-file", str(PARAMS), "-r",
             f"__ns:={b.namespace}", "-p", f"publish_clock:={str(b.publish_clock).lower()}"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL) for b in boxes]
    procs = []
    for group in split(boxes, "", os.cpu_count() or 1):
        clock = next((b.namespace.strip("/") for b in group if b.publish_clock), "none")
        procs.append(subprocess.Popen(
            [str(BIN / "gear_fleet"), "--gearboxes",
             ",".join(b.namespace.strip("/") for b in group), "--clock", clock,
             "--ros-args", "--params-file", str(PARAMS)],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
    return procs


def measure(count: int, seconds: float, single: bool) -> dict[str, float]:
    namespaces = [b.namespace for b in plan(count=str(count))]
    node = Node(f"bench_fleet_probe_{count}_{int(single)}")
    probe = Probe(node, namespaces)
    procs = start(count, single)
    spin_for(probe, WARM_S + 0.25 * count)   # start-up: discovery, kernels, catching up
    probe.recording = True
    c0 = sum(cpu_seconds(p.pid) for p in procs)
    own0 = time.process_time()
    w0 = time.monotonic()
    spin_for(probe, seconds)
    c1 = sum(cpu_seconds(p.pid) for p in procs)
    w1 = time.monotonic()
    probe_cpu = 100.0 * (time.process_time() - own0) / (w1 - w0)
    probe.recording = False
    for p in procs:
        p.send_signal(signal.SIGINT)
    for p in procs:
        p.wait(timeout=60)
    for s in probe.subs:
        node.destroy_subscription(s)
    node.destroy_node()
    paces = [probe.pace_of(ns) for ns in namespaces]
    med = [p[0] for p in paces]
    jitter = max(p[1] for p in paces)
    gaps = [probe.gaps(ns) for ns in namespaces]
    fits = (all(abs(m - 1.0) <= 5e-5 for m in med) and all(g == 0 for g in gaps)
            and not any(probe.overruns.values()) and jitter <= 1e3 / 50.0)
    return {"cpu": 100.0 * (c1 - c0) / (w1 - w0), "rtf_min": min(med), "rtf_max": max(med),
            "jitter": jitter, "probe_cpu": probe_cpu,
            "gaps": float(sum(max(g, 0) for g in gaps)),
            "silent": float(sum(1 for g in gaps if g < 0)),
            "overruns": float(sum(probe.overruns.values())), "fits": float(fits),
            "processes": float(len(procs))}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--counts", default="10,20,25", help="fleet sizes to try")
    # 60 s: a box's lateness envelope steps by 1-2 ms when its process serves its boxes
    # in a new order, without drifting after; over 30 s such a step alone moved the factor
    # by 1e-4, twice the tolerance, at 10 boxes on a quarter of the machine.
    ap.add_argument("--seconds", type=float, default=60.0, help="measured seconds per size")
    ap.add_argument("--single", type=int, default=8,
                    help="gearboxes in gear_node processes of their own, for comparison "
                         "(0: skip)")
    ap.add_argument("--shaft-sources", action="store_true",
                    help="every box with every shaft-rate source on (bench_node's "
                         "SHAFT_SOURCES: unbalance, misalignment, bow, looseness, the motor)")
    args = ap.parse_args()
    global PARAMS
    if args.shaft_sources:
        import tempfile

        from bench_node import SHAFT_SOURCES
        PARAMS = with_sources(Path(tempfile.mkdtemp()) / "gear_sim_sources.yaml", SHAFT_SOURCES)
    private_domain(140)
    rclpy.init()
    print(f"default model{' with every shaft-rate source' if args.shaft_sources else ''}, "
          f"accelerometer on, every topic; {os.cpu_count()} CPU cores; "
          f"{args.seconds:g} s measured per row")
    print(f"{'':36}{'CPU %':>8}{'% / box':>9}{'real-time factor':>20}{'gaps':>6}{'overruns':>9}"
          f"{'p99 late ms':>12}  fits")
    fit = 0
    rows = [(n, False) for n in map(int, args.counts.split(","))]
    if args.single:
        rows.append((args.single, True))
    for n, single in rows:
        r = measure(n, args.seconds, single)
        label = (f"{n} gearboxes, {n} gear_node processes" if single else
                 f"{n} gearboxes, {r['processes']:.0f} gear_fleet processes")
        print(f"{label:36}{r['cpu']:8.1f}{r['cpu'] / n:9.2f}"
              f"{r['rtf_min']:10.4f}..{r['rtf_max']:.4f}{r['gaps']:6.0f}{r['overruns']:9.0f}"
              f"{r['jitter']:12.1f}"
              f"  {'yes' if r['fits'] else 'no'}"
              + (f" ({r['silent']:.0f} boxes sent nothing)" if r["silent"] else "")
              + f"   [probe {r['probe_cpu']:.0f} %]")
        sys.stdout.flush()
        if r["fits"] and not single:
            fit = max(fit, n)
    rclpy.try_shutdown()
    print(f"fit on this machine: {fit} gearboxes live at real-time factor 1.0000 "
          "(target: 20)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
