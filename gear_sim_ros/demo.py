"""The main job: start the nodes, stream, change a parameter live, record, and report.

    python -m gear_sim_ros.demo [--seconds 16] [--out demo_output]

Runs gear_node, diagnostics_node, recorder_node and foxglove_node as separate
processes on a private DDS domain (localhost only), prints what /diagnostics says
once a second, watches the stamped plot stream through foxglove_node as a Foxglove
client would, raises the roughness half-way through from that client (as Foxglove's
Parameters panel would), stops them with SIGINT, then summarises the recording and
writes its report figure.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from datetime import datetime
from pathlib import Path
from typing import Any


def exe(name: str) -> str:
    """An installed executable: on PATH after `. tools/env.sh` (or `. install/setup.bash`)."""
    found = shutil.which(name)
    if found is None:
        raise SystemExit(f"demo: {name} is not on PATH; run tools/demo.sh, which sets it up")
    return found


class Foxglove:
    """foxglove_node on a free port, and a WebSocket client of it watching one topic."""

    def __init__(self, topic: str) -> None:
        self.proc = subprocess.Popen([exe("foxglove_node"), "--ros-args", "-p", "port:=0"],
                                     stderr=subprocess.PIPE, text=True)
        self.lines: list[str] = []
        self._port: int | None = None
        self.topic, self.received, self.sub_id = topic, 0, 1
        self.ws: Any = None
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        from gear_sim_ros.nodes.foxglove_node import serving_port

        assert self.proc.stderr is not None
        for line in self.proc.stderr:
            self.lines.append(line)
            self._port = self._port or serving_port(line)

    def poll(self) -> None:
        """Connect once the port is known, subscribe, and count what arrives."""
        from websockets.sync.client import connect
        from websockets.typing import Subprotocol

        if self.ws is None and self._port is not None:
            self.ws = connect(f"ws://127.0.0.1:{self._port}",
                              subprotocols=[Subprotocol("foxglove.sdk.v1")], max_size=None)
            print(f"[demo] Foxglove client connected to ws://127.0.0.1:{self._port}",
                  flush=True)
        while self.ws is not None:
            try:
                msg = self.ws.recv(timeout=0)
            except TimeoutError:
                return
            if isinstance(msg, bytes):
                self.received += msg[0] == 1
                continue
            body = json.loads(msg)
            if body["op"] == "advertise" and self.sub_id:
                ids = [c["id"] for c in body["channels"] if c["topic"] == self.topic]
                if ids:
                    self.ws.send(json.dumps({"op": "subscribe", "subscriptions": [
                        {"id": self.sub_id, "channelId": ids[0]}]}))
                    self.sub_id = 0
            elif body["op"] in ("status", "parameterValues"):
                print(f"[demo] Foxglove {body['op']}: " + (body.get("message") or ", ".join(
                    f"{p['name']} = {p['value']}" for p in body["parameters"])), flush=True)

    def set_parameters(self, values: dict[str, Any]) -> bool:
        if self.ws is None:
            return False
        self.ws.send(json.dumps({"op": "setParameters", "id": "demo", "parameters": [
            {"name": f"/gear_node.{k}", "value": v} for k, v in values.items()]}))
        return True

    def close(self) -> None:
        if self.ws is not None:
            self.ws.close()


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
    fox = Foxglove("/gear/plot/signals")
    rclpy.init()
    node = Node("gear_sim_demo")
    latest: dict[str, dict[str, str]] = {}
    levels: dict[str, str] = {}

    def on_diag(msg: DiagnosticArray) -> None:
        for s in msg.status:
            latest[s.name] = {kv.key: kv.value for kv in s.values}
            levels[s.name] = ["OK", "WARN", "ERROR", "STALE"][s.level[0]] + ": " + s.message

    node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, 10)
    print(f"[demo] domain {os.environ['ROS_DOMAIN_ID']}, recording to {bag}", flush=True)
    start = time.monotonic()
    changed = False
    next_print = start + 1.0
    try:
        while time.monotonic() - start < args.seconds:
            rclpy.spin_once(node, timeout_sec=0.05)
            fox.poll()
            now = time.monotonic()
            if not changed and now - start > args.seconds / 2 and fox.set_parameters(
                    {"ra1": 12.5, "ra2": 12.5}):
                print("[demo] live change from the Foxglove client (as its Parameters panel "
                      "does): /gear_node.ra1 = 12.5, /gear_node.ra2 = 12.5", flush=True)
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
                print(f"[demo]   Foxglove client: {fox.received} stamped samples of "
                      f"{fox.topic} so far", flush=True)
                cond = latest.get("/diagnostics_node: shaft 1 condition")
                if cond:
                    print(f"[demo]   shaft 1 condition ({cond['signal']}): fm4={cond['fm4']} "
                          f"ser={cond['ser']} nb4={cond['nb4']} er={cond['er']} | "
                          f"{levels['/diagnostics_node: shaft 1 condition']}", flush=True)
    finally:
        fox.close()
        procs["foxglove_node"] = fox.proc
        node.destroy_node()
        rclpy.try_shutdown()
        for name in ("foxglove_node", "diagnostics_node", "gear_node", "recorder_node"):
            p = procs[name]
            p.send_signal(signal.SIGINT)
            _, err = p.communicate(timeout=30)
            err = "".join(fox.lines) if name == "foxglove_node" else err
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
