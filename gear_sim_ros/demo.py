"""The main job: start the nodes, stream, change a parameter live, record, and report.

    python -m gear_sim_ros.demo [--seconds 16] [--out demo_output]

Runs gear_node, diagnostics_node and recorder_node as separate processes on a
private DDS domain (localhost only), prints what /diagnostics says once a second,
raises the roughness half-way through (as `ros2 param set` would), stops them
with SIGINT, then summarises the recording and writes its report figure.
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import subprocess
import sys
import time
from datetime import datetime
from pathlib import Path


def exe(name: str) -> str:
    """An installed executable: on PATH after `. tools/env.sh` (or `. install/setup.bash`)."""
    found = shutil.which(name)
    if found is None:
        raise SystemExit(f"demo: {name} is not on PATH; run tools/demo.sh, which sets it up")
    return found


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=16.0)
    ap.add_argument("--out", default="demo_output")
    args = ap.parse_args(argv)
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    os.environ.setdefault("ROS_DOMAIN_ID", str(1 + os.getpid() % 100))
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    bag = out / datetime.now().strftime("rosbag2_%Y_%m_%d-%H_%M_%S")

    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.node import Node

    procs = {
        "recorder_node": subprocess.Popen([exe("recorder_node"), "-o", str(bag)],
                                          stderr=subprocess.PIPE, text=True),
    }
    time.sleep(2.0)
    procs["gear_node"] = subprocess.Popen([exe("gear_node")], stderr=subprocess.PIPE, text=True)
    procs["diagnostics_node"] = subprocess.Popen([exe("diagnostics_node")],
                                                 stderr=subprocess.PIPE, text=True)
    rclpy.init()
    node = Node("gear_sim_demo")
    latest: dict[str, dict[str, str]] = {}
    levels: dict[str, str] = {}

    def on_diag(msg: DiagnosticArray) -> None:
        for s in msg.status:
            latest[s.name] = {kv.key: kv.value for kv in s.values}
            levels[s.name] = ["OK", "WARN", "ERROR", "STALE"][s.level[0]] + ": " + s.message

    node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, 10)
    from rcl_interfaces.msg import Parameter as ParameterMsg
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter

    client = node.create_client(SetParameters, "/gear_node/set_parameters")
    print(f"[demo] domain {os.environ['ROS_DOMAIN_ID']}, recording to {bag}", flush=True)
    start = time.monotonic()
    changed = False
    next_print = start + 1.0
    try:
        while time.monotonic() - start < args.seconds:
            rclpy.spin_once(node, timeout_sec=0.05)
            now = time.monotonic()
            if not changed and now - start > args.seconds / 2 and client.service_is_ready():
                req = SetParameters.Request(parameters=[
                    ParameterMsg(name=n, value=Parameter(n, value=v).get_parameter_value())
                    for n, v in (("ra1", 12.5), ("ra2", 12.5))])
                client.call_async(req)
                print("[demo] live change: ros2 param set /gear_node ra1 12.5 (and ra2)",
                      flush=True)
                changed = True
            if now >= next_print:
                next_print += 1.0
                sim = latest.get("/gear_node: simulation", {})
                gb = latest.get("/diagnostics_node: gearbox", {})
                print(f"[demo] t={now - start:4.1f}s sim={sim.get('sim_time_s', '-'):>10}s "
                      f"rtf={sim.get('real_time_factor_achieved', '-'):>6} "
                      f"p_pp={gb.get('peak_to_peak', '-'):>8} regime={gb.get('regime', '-')}"
                      f" contact={gb.get('contact_state', '-')} "
                      f"f_dom={gb.get('dominant_frequency_hz', '-')} Hz | "
                      f"{levels.get('/diagnostics_node: gearbox', 'waiting')}", flush=True)
                cond = latest.get("/diagnostics_node: shaft 1 condition")
                if cond:
                    print(f"[demo]   shaft 1 condition ({cond['signal']}): fm4={cond['fm4']} "
                          f"ser={cond['ser']} nb4={cond['nb4']} er={cond['er']} | "
                          f"{levels['/diagnostics_node: shaft 1 condition']}", flush=True)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
        for name in ("diagnostics_node", "gear_node", "recorder_node"):
            p = procs[name]
            p.send_signal(signal.SIGINT)
            _, err = p.communicate(timeout=30)
            tail = [ln for ln in err.splitlines() if not ln.startswith("[INFO]")]
            print(f"[demo] {name} exited {p.returncode}" + (f": {tail[-1]}" if tail else ""),
                  flush=True)
            time.sleep(0.5)
    subprocess.run([exe("gear_sim"), "info", str(bag)], check=True)
    report = out / "report.png"
    res = subprocess.run([exe("gear_sim"), "report", str(bag), "--segments", "-o", str(report)],
                         check=False)
    if res.returncode == 0:
        print(f"[demo] report figure: {report}")
    indicators = out / "indicators.csv"
    res = subprocess.run([exe("gear_sim"), "indicators", str(bag), "-o", str(indicators)],
                         check=False)
    if res.returncode == 0:
        print(f"[demo] condition indicators per window: {indicators}")
    print(f"[demo] recording: {bag}  (open it in Foxglove, or `ros2 bag info` on ROS 2)")
    return 0 if all(p.returncode == 0 for p in procs.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
