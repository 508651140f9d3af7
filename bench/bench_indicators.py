"""Condition indicators: offline extraction throughput, and their CPU cost live.

Run: bash tools/bench.sh indicators        (about 2 minutes)

Offline (target >= 5 M samples/s): IndicatorStream on the default physical gearbox's
accelerometer (51.2 kHz) and tacho, fed in the node's blocks, both shafts' windows of
10 revolutions; beside it, in the same run, the simplest synchronous average there is
(np.interp of the same samples onto the same angles, then a mean), its floor. Then
`gear_sim indicators` on a recording of the same run, end to end, beside reading the
same two topics of that recording alone.

Live (target <= 25 % of one core): diagnostics_node beside gear_node at the physical rig,
accelerometer on, 10 Hz updates, against a bare rclpy subscriber of the same topics
(what receiving them costs anyone) measured in alternation in the same run.
"""

from __future__ import annotations

import argparse
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from gear_sim_ros.analysis.condition import GearboxView, IndicatorSettings, IndicatorStream
from gear_sim_ros.io.reader import Recording
from gear_sim_ros.model.integrator import StreamingIntegrator
from gear_sim_ros.model.schema import resolve

from benchutil import cpu_seconds, private_domain

ROOT = Path(__file__).resolve().parents[1]
LIB = ROOT / "install" / "gear_sim_ros" / "lib" / "gear_sim_ros"
BLOCK = 400          # samples per block at 20 kHz: the node's 50 Hz blocks
BARE_SUBSCRIBER = """
import sys, rclpy
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray
from gear_sim_ros.nodes.gear_node import telemetry_qos
rclpy.init()
n = Node("bare_subscriber")
topics = ["gear/p", "gear/velocity", "gear/mesh_force", "gear/backlash", "gear/tacho",
          "gear/acceleration"]
subs = [n.create_subscription(Float64MultiArray, t, lambda m: None, telemetry_qos(50.0))
        for t in topics]
try:
    rclpy.spin(n)
except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
    pass
"""


def offline(seconds: float, repeats: int) -> None:
    params = resolve({"configure_by": "physical"})
    n = int(seconds * 20000)
    b = StreamingIntegrator(params).step(n)
    settings = IndicatorSettings.from_params(params)
    view = GearboxView.from_params(params)
    ratio = b.acceleration.size / n

    def ours() -> int:
        s = IndicatorStream(settings, view)
        count = 0
        for i in range(0, n, BLOCK):
            s.add_tacho(b.time_s[i:i + BLOCK], b.tacho_v[i:i + BLOCK])
            j0, j1 = round(i * ratio), round(min(i + BLOCK, n) * ratio)
            s.add_signal(b.accel_time_s[j0:j1], b.acceleration[j0:j1])
            count += len(s.windows())
        return count

    edges = np.flatnonzero(np.diff((b.tacho_v > 2.5).astype(int)) == 1) + 1
    pulses = b.time_s[edges]

    def floor() -> int:
        count = 0
        m, pts = settings.revolutions, settings.points
        for shaft in (1, 2):    # the default gearbox: both shafts turn alike
            for w in range(0, pulses.size - m - 1, m):
                angles = w + np.arange(m * pts) / pts
                times = np.interp(angles, np.arange(pulses.size), pulses)
                np.interp(times, b.accel_time_s, b.acceleration).reshape(m, pts).mean(axis=0)
                count += shaft
        return count

    def rate(fn) -> tuple[float, int]:  # type: ignore[no-untyped-def]
        got = fn()
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            fn()
            times.append(time.perf_counter() - t0)
        return b.acceleration.size / statistics.median(times), got

    r, windows = rate(ours)
    f, _ = rate(floor)
    print(f"offline, {seconds:g} s of the physical gearbox ({b.acceleration.size} accelerometer "
          f"samples, {windows} windows of both shafts), median of {repeats}:")
    print(f"  IndicatorStream, every indicator      {r / 1e6:6.2f} M samples/s   (target >= 5 M)")
    print(f"  np.interp average alone (the floor)   {f / 1e6:6.2f} M samples/s   "
          f"ratio {r / f:.2f}")


def end_to_end(seconds: float) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        rec = Path(tmp) / "run.mcap"
        subprocess.run([str(LIB / "gear_sim"), "simulate", "--set", "configure_by=physical",
                        "--duration-s", str(seconds), "-o", str(rec)], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        from gear_sim_ros.apps.trend import extract

        t0 = time.perf_counter()
        ex = extract(rec)
        ours = time.perf_counter() - t0
        t0 = time.perf_counter()
        data = Recording(rec).series_of(["/gear/tacho", "/gear/acceleration"])
        read = time.perf_counter() - t0
        n = data["/gear/acceleration"][0].size
        print(f"gear_sim indicators on a {seconds:g} s recording ({rec.stat().st_size / 1e6:.0f} "
              f"MB, {len(ex.rows)} windows):")
        print(f"  extract() end to end                  {n / ours / 1e6:6.2f} M samples/s")
        print(f"  reading tacho + accelerometer alone   {n / read / 1e6:6.2f} M samples/s   "
              f"ratio {read / ours:.2f}")


def live(seconds: float, rounds: int) -> None:
    private_domain(60)
    gear = subprocess.Popen([str(LIB / "gear_node"), "--ros-args", "-p", "configure_by:=physical"],
                            stderr=subprocess.DEVNULL)
    ours: list[float] = []
    bare: list[float] = []
    try:
        time.sleep(5.0)
        for _ in range(rounds):
            for cmd, out in (([str(LIB / "diagnostics_node")], ours),
                             ([sys.executable, "-c", BARE_SUBSCRIBER], bare)):
                proc = subprocess.Popen(cmd, stderr=subprocess.DEVNULL)
                time.sleep(4.0)    # start-up, discovery and the first windows
                c0, w0 = cpu_seconds(proc.pid), time.monotonic()
                time.sleep(seconds)
                out.append((cpu_seconds(proc.pid) - c0) / (time.monotonic() - w0))
                proc.send_signal(signal.SIGINT)
                proc.wait(timeout=30)
    finally:
        gear.send_signal(signal.SIGINT)
        gear.wait(timeout=30)
    o, b = 100 * statistics.median(ours), 100 * statistics.median(bare)
    print(f"live, gear_node at the physical rig (51.2 kHz accelerometer, 20 kHz telemetry), "
          f"median of {rounds} x {seconds:g} s:")
    print(f"  diagnostics_node (spectrum, Poincare, indicators at 10 Hz)  {o:5.1f} % of one core")
    print(f"  bare subscriber of the same six topics                      {b:5.1f} %")
    print(f"  the analysis beyond receiving                               {o - b:5.1f} %   "
          "(target <= 25 % for the indicators)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=10.0, help="offline run length")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--live", type=float, default=12.0, help="seconds per live round")
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    offline(args.seconds, args.repeats)
    end_to_end(args.seconds)
    live(args.live, args.rounds)


if __name__ == "__main__":
    main()
