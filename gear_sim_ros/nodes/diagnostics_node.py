"""diagnostics_node: rolling spectrum, Poincaré map and regime of a gearbox's telemetry.

    ros2 run gear_sim_ros diagnostics_node
    ros2 run gear_sim_ros diagnostics_node --ros-args -r __ns:=/box1 -p window_samples:=32768

Subscribes to gear/p, gear/velocity, gear/mesh_force, gear/backlash and the latched
gear/parameters of its namespace (so it follows Omega_h and f_n live), and at
update_rate_hz publishes gear/spectrum, gear/poincare and a status on /diagnostics,
and the spectrum and map with x and y apart for XY plots: gear/spectrum_xy and
gear/poincare_xy (geometry_msgs/PolygonStamped, gear_sim_ros/io/stamped.py).
From gear/tacho and gear/acceleration (or gear/p: indicator_signal) it publishes the
condition indicators (gear/indicators, gear/shaft1_tsa, gear/shaft2_tsa and a status
per shaft on /diagnostics: gear_sim_ros/nodes/condition_monitor.py), and from
gear/acceleration the casing spectrum with every stage's meshes marked
(gear/casing_spectrum_xy, gear/casing_spectrum_marks: nodes/casing_spectrum.py).
"""

from __future__ import annotations

import sys
from typing import Any

import numpy as np
import yaml
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PolygonStamped
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64MultiArray, String

from gear_sim_ros.analysis.diagnosis import LEVEL_NAMES, WARN, Analysis, analyse
from gear_sim_ros.analysis.spectrum import harmonic_marks
from gear_sim_ros.analysis.window import RollingWindow
from gear_sim_ros.errors import GearSimError
from gear_sim_ros.io.layout import (
    CONDITION_TOPIC,
    PARAMETERS_TOPIC,
    POINCARE_LABELS,
    POINCARE_TOPIC,
    SPECTRUM_LABELS,
    SPECTRUM_TOPIC,
    TELEMETRY_TOPICS,
    LayoutError,
    pack_pairs,
    unpack_pairs,
)
from gear_sim_ros.io.reader import gears_known, named_bearings
from gear_sim_ros.io.stamped import (
    POINCARE_XY_TOPIC,
    SPECTRUM_MARKS_TOPIC,
    SPECTRUM_XY_TOPIC,
    polygon_cdr,
)
from gear_sim_ros.model.gear_pair import BACKLASH_MODELS
from gear_sim_ros.model.schema import NODE_SCOPES, SCHEMA, ParamValue, Scope, defaults
from gear_sim_ros.nodes import lifecycle
from gear_sim_ros.nodes.casing_spectrum import CasingSpectrum
from gear_sim_ros.nodes.condition_monitor import ConditionMonitor
from gear_sim_ros.nodes.gear_node import telemetry_qos
from gear_sim_ros.nodes.ros_params import coerce_integers, declare_schema, validate_update

NODE_NAME = "diagnostics_node"
SCOPES: set[Scope] = set(NODE_SCOPES[NODE_NAME])
# What the analysis needs to know of the gearbox, and what changes its regime.
GEAR_KEYS = ("natural_frequency_hz", "sample_rate_hz", "omega_h", "fm", "backlash_model",
             "teeth1")


class DiagnosticsNode(Node):
    """Analyses the latest window of a namespace's telemetry at a fixed rate."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME, allow_undeclared_parameters=True)  # refused by _validate
        self.values: dict[str, ParamValue] = declare_schema(
            self, [s for s in SCHEMA if s.scope in SCOPES])
        self.add_pre_set_parameters_callback(coerce_integers)
        self.add_on_set_parameters_callback(self._validate)
        self.add_post_set_parameters_callback(self._apply)
        self.gear: dict[str, Any] = dict(defaults(NODE_SCOPES["gear_node"]))
        self.gear_known = False
        self.window = self._new_window()
        self.last: Analysis | None = None
        qos = telemetry_qos(50.0)
        self.subs = [self.create_subscription(Float64MultiArray, topic, self._on_block(key), qos)
                     for key, topic in TELEMETRY_TOPICS.items()]
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.subs.append(self.create_subscription(String, PARAMETERS_TOPIC, self._on_params,
                                                  latched))
        self.subs.append(self.create_subscription(String, CONDITION_TOPIC, self._on_condition,
                                                  latched))
        self.spectrum_pub = self.create_publisher(Float64MultiArray, SPECTRUM_TOPIC, 10)
        self.poincare_pub = self.create_publisher(Float64MultiArray, POINCARE_TOPIC, 10)
        self.spectrum_xy_pub = self.create_publisher(PolygonStamped, SPECTRUM_XY_TOPIC, 10)
        self.marks_pub = self.create_publisher(PolygonStamped, SPECTRUM_MARKS_TOPIC, 10)
        self.poincare_xy_pub = self.create_publisher(PolygonStamped, POINCARE_XY_TOPIC, 10)
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.monitor = ConditionMonitor(self, self.values, qos, self.diag_pub)
        # The accelerometer's blocks once: the monitor's subscription feeds both.
        shared = self.values["indicator_signal"] == "acceleration"
        self.casing = CasingSpectrum(self, qos, subscribe=not shared)
        if shared:
            self.monitor.signal_listeners.append(self.casing.add)
        self.monitor.set_gearbox(self.gear)
        # Updates follow ROS time: with use_sim_time they pace with /clock (a replay at
        # --rate 2 is analysed twice as often) and pause when /clock stops.
        self.create_timer(1.0 / float(self.values["update_rate_hz"]), self._update)
        self.points = np.empty((0, 2))
        self.clock_watch = lifecycle.SimClockWatch(
            self, "spectrum, Poincare map and status updates pause until it does")
        lifecycle.wall_timer(self, 1.0, self._report_clock_wait)

    def _new_window(self) -> RollingWindow:
        return RollingWindow(tuple(TELEMETRY_TOPICS), int(self.values["window_samples"]),
                             float(self.gear["sample_rate_hz"]))

    def _validate(self, params: list[Parameter]) -> SetParametersResult:
        return validate_update(self, params, SCOPES)[0]

    def _apply(self, params: list[Parameter]) -> None:
        _, values = validate_update(self, params, SCOPES)
        self.values.update(values)
        if "window_samples" in values:
            self.window.capacity = int(values["window_samples"])
        if "mesh_phase" in values:
            self.points = np.empty((0, 2))

    def _on_params(self, msg: String) -> None:
        try:
            data = yaml.safe_load(msg.data)
        except yaml.YAMLError:
            data = None
        if not isinstance(data, dict):
            self.window.stats.last_problem = "unreadable gear/parameters message"
            return
        changed = any(data.get(k) != self.gear.get(k) for k in data if k in self.gear)
        self.gear.update({k: v for k, v in data.items() if k in self.gear})
        if changed or not self.gear_known:
            stats = self.window.stats
            self.window = self._new_window()
            self.window.stats = stats
            self.points = np.empty((0, 2))
            self.get_logger().info("gearbox parameters: " + ", ".join(
                f"{k}={self.gear[k]}" for k in GEAR_KEYS))
        self.gear_known = True
        self.monitor.set_gearbox(self.gear)

    def _on_condition(self, msg: String) -> None:
        """A replayed measurement's gear/condition names its bearings, and whether its gears
        are known: only those bearings are read, and one shaft without gears where they are
        not (io.reader's named_bearings and gears_known, as gear_sim indicators offline);
        and whether its tacho was made from a speed given, which the mesh line then places
        (condition_monitor's hold)."""
        try:
            data = yaml.safe_load(msg.data)
        except yaml.YAMLError:
            return
        if not isinstance(data, dict):
            return
        named, geared = named_bearings([data]), gears_known([data])
        measured = data if data.get("measured") else None   # a simulation's changes: none
        m = self.monitor
        if (named, geared, measured) != (m.named, m.gears_known, m.condition):
            m.named, m.gears_known, m.condition = named, geared, measured
            m.set_gearbox(self.gear)

    def _on_block(self, key: str) -> Any:
        def cb(msg: Float64MultiArray) -> None:
            try:
                pairs = unpack_pairs(msg)
            except LayoutError as exc:
                self.window.stats.bad_layout_blocks += 1
                self.window.stats.last_problem = f"{key}: {exc}"
                return
            self.window.add(key, pairs.first, pairs.second)
        return cb

    def _update(self) -> None:
        try:
            self.monitor.update(self.get_fully_qualified_name(), self.get_namespace())
        except Exception as exc:  # a bug in the indicators must not stop the spectrum
            self.get_logger().error(f"condition indicators failed: {exc!r}",
                                    throttle_duration_sec=10.0)
        try:
            self.casing.publish(self.gear)
        except Exception as exc:  # nor a bug in the casing spectrum
            self.get_logger().error(f"casing spectrum failed: {exc!r}",
                                    throttle_duration_sec=10.0)
        n = int(self.values["window_samples"])
        resets = self.window.stats.resets
        if self.window.available() < n:
            self._publish_status(None, resets)
            return
        time_s, sig = self.window.arrays(n)
        g = self.gear
        try:
            result = analyse(time_s, sig["p"], sig["velocity"], sig["mesh_force"],
                             sig["backlash"], sample_rate_hz=float(g["sample_rate_hz"]),
                             natural_frequency_hz=float(g["natural_frequency_hz"]),
                             omega_h=float(g["omega_h"]), fm=float(g["fm"]),
                             backlash_model=BACKLASH_MODELS[str(g["backlash_model"])],
                             mesh_phase=float(self.values["mesh_phase"]),
                             teeth1=int(g["teeth1"]))
        except GearSimError as exc:
            self.window.stats.last_problem = str(exc)
            self._publish_status(None, resets)
            return
        self.last = result
        spec = result.spectrum
        self.spectrum_pub.publish(pack_pairs(spec.frequency_hz, spec.amplitude, SPECTRUM_LABELS))
        m = int(self.values["poincare_points"])
        sec = result.section
        self.poincare_pub.publish(pack_pairs(sec.p[-m:], sec.velocity[-m:], POINCARE_LABELS))
        # The same, x and y apart, stamped with the window's last sample (simulation time).
        stamp = round(float(time_s[-1]) * 1e9)
        self.spectrum_xy_pub.publish(polygon_cdr(stamp, spec.frequency_hz, spec.amplitude))
        mesh_hz = float(g["omega_h"]) * float(g["natural_frequency_hz"])
        self.marks_pub.publish(polygon_cdr(stamp, spec.frequency_hz,
                                           harmonic_marks(spec, mesh_hz)))
        self.poincare_xy_pub.publish(polygon_cdr(stamp, sec.p[-m:], sec.velocity[-m:]))
        self._publish_status(result, resets)

    def _status(self) -> DiagnosticStatus:
        return DiagnosticStatus(name=f"{self.get_fully_qualified_name()}: gearbox",
                                hardware_id=self.get_namespace())

    def _report_clock_wait(self) -> None:
        """While /clock stands still the update timer is paused: say why on /diagnostics."""
        if not self.clock_watch.waiting:
            return
        status = self._status()
        status.level, status.message = DiagnosticStatus.WARN, self.clock_watch.message
        lifecycle.publish_status(self, self.diag_pub, status, {
            "waiting_for_clock": "true", "level_name": LEVEL_NAMES[WARN]})

    def _publish_status(self, result: Analysis | None, resets: int) -> None:
        stats = self.window.stats
        status = self._status()
        pairs: dict[str, str] = {}
        if result is None:
            status.level = DiagnosticStatus.WARN
            status.message = (f"filling window: {self.window.available()} of "
                              f"{self.values['window_samples']} samples")
        else:
            d = result.diagnosis
            status.level = bytes([d.level])
            status.message = d.message
            pairs = {k: (f"{v:.6g}" if isinstance(v, float) else str(v))
                     for k, v in d.as_dict().items() if k not in ("level", "message")}
            pairs["mesh_frequency_hz"] = (
                f"{float(self.gear['omega_h']) * float(self.gear['natural_frequency_hz']):.6g}")
        if not self.gear_known:
            status.level = max(status.level, bytes([WARN]))
            status.message += "; gear/parameters not received, assuming defaults"
        if stats.last_problem and result is not None and status.level == bytes([0]):
            status.level = bytes([WARN])
            status.message = f"input problem: {stats.last_problem}"
        pairs.update({"window_resets": str(stats.resets), "nan_blocks": str(stats.nan_blocks),
                      "bad_layout_blocks": str(stats.bad_layout_blocks),
                      "empty_blocks": str(stats.empty_blocks),
                      "last_input_problem": stats.last_problem or "none",
                      "level_name": LEVEL_NAMES[status.level[0]]})
        stats.last_problem = ""
        lifecycle.publish_status(self, self.diag_pub, status, pairs)


def main(args: list[str] | None = None) -> int:
    return lifecycle.run(DiagnosticsNode, NODE_NAME, args, events=True)


if __name__ == "__main__":
    sys.exit(main())
