"""The condition indicators live, inside diagnostics_node.

Subscribes to gear/tacho and the analysed signal (gear/acceleration or gear/p),
and on each of the node's updates in which a shaft has completed a new revolution
(so at most update_rate_hz, and once per revolution when the shafts turn slower)
publishes
  gear/indicators    std_msgs/Float64MultiArray, one row per shaft: dim[0] =
                     ("shaft", 2, 2 c), dim[1] = (INDICATOR_COLUMNS joined by commas, c, c)
  gear/shaft1_tsa, gear/shaft2_tsa   each shaft's synchronous average, pairs
                     (angle_deg, value) over one revolution
  /diagnostics       a status per shaft: OK while learning the baseline, then WARN or
                     ERROR when an indicator reaches its threshold (the user's
                     <name>_warn / <name>_error, else baseline mean + k sd)
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from numpy.typing import NDArray
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from gear_sim_ros.analysis.condition import (
    GearboxView,
    IndicatorSettings,
    IndicatorStream,
    WindowResult,
    exceeded,
    warm_up,
)
from gear_sim_ros.analysis.mesh_speed import HeldUntilPlaced, placed_note, unplaced_note
from gear_sim_ros.analysis.severity import iso_band_hz
from gear_sim_ros.errors import GearSimError
from gear_sim_ros.io.layout import (
    ACCEL_TOPIC,
    GEARBOX_TOPICS,
    INDICATORS_TOPIC,
    TELEMETRY_TOPICS,
    TSA_LABELS,
    TSA_TOPICS,
    LayoutError,
    pack_pairs,
    pack_table,
    unpack_pairs,
)
from gear_sim_ros.io.reader import mesh_places_speed
from gear_sim_ros.io.stamped import (
    INDICATOR_TREND_TOPICS,
    ISO_BOUNDARIES,
    TREND_NAMES,
    joint_state_template,
)
from gear_sim_ros.model import stages
from gear_sim_ros.model.indicator_names import BEARING_FAULTS, INDICATORS
from gear_sim_ros.model.schema import ParamValue

INDICATOR_COLUMNS = ("time_s", "shaft", "speed_rpm", *INDICATORS, "level")
SIGNAL_TOPICS = {"acceleration": ACCEL_TOPIC, "p": TELEMETRY_TOPICS["p"]}
GEARBOX_KEYS = ("teeth1", "teeth2", "tacho_shaft", "tacho_ppr")
LEVEL_NAMES = ("OK", "WARN", "ERROR")


def user_thresholds(values: dict[str, ParamValue]) -> dict[str, tuple[float, float]]:
    return {n: (float(values[f"{n}_warn"]), float(values[f"{n}_error"])) for n in INDICATORS}


class ConditionMonitor:
    """Feeds an IndicatorStream from the topics and publishes what it gives."""

    def __init__(self, node: Node, values: dict[str, ParamValue], qos: Any,
                 diag_pub: Any) -> None:
        self.node, self.values, self.diag_pub = node, values, diag_pub
        self.settings = IndicatorSettings.from_params(values)
        self.gearbox: GearboxView | None = None
        # a measurement's named bearings (gear/condition), None for a simulation: the
        # schema's default geometry for the others is not the machine's
        self.named: set[str] | None = None
        self.gears_known = True     # False: a measurement imported without its gearbox
        # a measurement's gear/condition (None for a simulation): where its tacho was made
        # from the speed given, its gears' averages wait for the mesh line to place the
        # speed (analysis.mesh_speed), as the offline tools' do
        self.condition: dict[str, Any] | None = None
        self.hold: HeldUntilPlaced | None = None
        self.stream: IndicatorStream | None = None
        self.revs_done: dict[int, float] = {}    # per shaft
        self.problem = ""
        self.table_pub = node.create_publisher(Float64MultiArray, INDICATORS_TOPIC, 10)
        self.tsa_pubs = {s: node.create_publisher(Float64MultiArray, t, 10)
                         for s, t in TSA_TOPICS.items()}
        self.trend_pubs = {s: node.create_publisher(JointState, t, 10)
                           for s, t in INDICATOR_TREND_TOPICS.items()}
        self._trend = joint_state_template(TREND_NAMES)
        # Others in the node that want the signal's blocks too take them from this one
        # subscription (diagnostics_node's casing spectrum: the accelerometer's).
        self.signal_listeners: list[Callable[[NDArray[np.float64], NDArray[np.float64]],
                                             None]] = []
        warm_up()   # now, not in the first update (which would miss baseline windows)
        signal = SIGNAL_TOPICS[str(values["indicator_signal"])]
        node.create_subscription(Float64MultiArray, GEARBOX_TOPICS["tacho_v"],
                                 self._on(True), qos)
        node.create_subscription(Float64MultiArray, signal, self._on(False), qos)

    def set_gearbox(self, gear: dict[str, Any]) -> None:
        """(Re)start on the gearbox gear/parameters describes, when it changes."""
        view = GearboxView.from_params(gear, self.named, self.gears_known)
        placing = mesh_places_speed([self.condition] if self.condition else [], gear)
        if view == self.gearbox and placing == (self.hold is not None):
            return
        self.gearbox = view
        self.hold = HeldUntilPlaced(float(gear["input_speed_rpm"]) / 60.0,
                                    stages.teeth(gear)[0][0]) if placing else None
        try:
            self.stream = IndicatorStream(self.settings, view)
            self.problem = ""
        except GearSimError as exc:
            self.stream, self.problem = None, str(exc)
        self.revs_done = {}

    def _on(self, tacho: bool) -> Any:
        def cb(msg: Float64MultiArray) -> None:
            if self.stream is None and (tacho or not self.signal_listeners):
                return
            try:
                pairs = unpack_pairs(msg)
            except LayoutError as exc:
                self.problem = f"{'tacho' if tacho else 'signal'}: {exc}"
                return
            if not tacho:
                for listener in self.signal_listeners:
                    listener(pairs.first, pairs.second)
            if self.stream is None:
                return
            ready = [(tacho, pairs.first, pairs.second)]
            if self.hold is not None:
                holding = self.hold.scale is None
                ready = self.hold.add(tacho, pairs.first, pairs.second)
                if holding and self.hold.scale is not None:
                    self._say_placed(self.hold)
            for is_tacho, t, v in ready:
                (self.stream.add_tacho if is_tacho else self.stream.add_signal)(t, v)
        return cb

    def _say_placed(self, hold: HeldUntilPlaced) -> None:
        if hold.found_hz is None:
            self.node.get_logger().warning(unplaced_note(hold.shaft_hz, hold.teeth))
        elif hold.scale != 1.0:
            self.node.get_logger().info(placed_note(hold.found_hz, hold.shaft_hz))

    def update(self, name: str, namespace: str) -> None:
        """Publish each shaft whose latest window is newer by a revolution or more."""
        s = self.stream
        if s is None:
            return
        fresh = [w for w in s.latest() if w.time_s > self.revs_done.get(w.shaft, -math.inf)]
        if not fresh:
            return
        rows, statuses = [], []
        warn_k = float(self.values["indicator_warn_sigma"])
        error_k = float(self.values["indicator_error_sigma"])
        user = user_thresholds(self.values)
        for w in fresh:
            # a revolution later, or more, before this shaft is published again
            self.revs_done[w.shaft] = w.time_s + 0.9 * 60.0 / max(w.speed_rpm, 1e-9)
            limits = s.thresholds(w.shaft, warn_k, error_k, user)
            level, names = exceeded(w.values, limits) if not w.baseline else (0, list[str]())
            rows.append([w.time_s, w.shaft, w.speed_rpm, *(w.values[k] for k in INDICATORS),
                         level])
            statuses.append(self._status(w, level, names, limits, name, namespace))
            angle = np.arange(w.average.size, dtype=np.float64) * (360.0 / w.average.size)
            self.tsa_pubs[w.shaft].publish(pack_pairs(angle, w.average, TSA_LABELS))
            trend = [*(w.values[k] for k in INDICATORS), *(limits[k][0] for k in INDICATORS),
                     *(limits[k][1] for k in INDICATORS),
                     *(float(self.values[k]) for k in ISO_BOUNDARIES)]
            for raw in self._trend.build(np.array([round(w.time_s * 1e9)], dtype=np.int64),
                                         np.array([trend], dtype=np.float64)):
                self.trend_pubs[w.shaft].publish(raw)
        self.table_pub.publish(pack_table(np.array(rows), INDICATOR_COLUMNS))
        msg = DiagnosticArray(status=statuses)
        msg.header.stamp = self.node.get_clock().now().to_msg()
        self.diag_pub.publish(msg)

    def _status(self, w: WindowResult, level: int, names: list[str],
                limits: dict[str, tuple[float, float]], name: str,
                namespace: str) -> DiagnosticStatus:
        st = DiagnosticStatus(name=f"{name}: shaft {w.shaft} condition", hardware_id=namespace)
        st.level = bytes([level])
        signal = self.values["indicator_signal"]
        if w.baseline:
            st.message = (f"learning the healthy baseline of {signal}: "
                          f"{self.settings.baseline_s:g} s from the first window")
        elif names:
            st.message = ", ".join(
                f"{_label(n, w)} {w.values[n]:.4g} >= "
                f"{limits[n][1 if w.values[n] >= limits[n][1] else 0]:.4g}"
                for n in names[:4]) + (f" (+{len(names) - 4} more)" if len(names) > 4 else "")
        else:
            st.message = f"{signal}: every indicator below its threshold"
        if w.iso_zone:   # ISO 20816-3's judgement, after the indicators beyond threshold
            lo, hi = iso_band_hz(w.speed_rpm)
            st.message += (f"; zone {w.iso_zone}: {w.values['velocity_rms_mm_s']:.2f} mm/s RMS, "
                           f"{lo:g}-{hi:g} Hz")
        kv = {"time_s": f"{w.time_s:.6f}", "speed_rpm": f"{w.speed_rpm:.6g}",
              "signal": str(signal), "level_name": LEVEL_NAMES[level],
              "baseline": str(w.baseline).lower(), "iso_zone": w.iso_zone}
        for n in INDICATORS:
            kv[n] = f"{w.values[n]:.6g}"
            kv[f"{n}_warn"], kv[f"{n}_error"] = (f"{x:.6g}" for x in limits[n])
        kv.update({f"{n}_bearing": b for n, b in w.bearing.items()})
        st.values = [KeyValue(key=k, value=v) for k, v in kv.items()]
        return st


def _label(name: str, w: WindowResult) -> str:
    """An indicator as a status names it: a bearing's names the bearing (or the shaft's
    bearings that share its line) and the fault."""
    if name in BEARING_FAULTS:
        return f"bearing {w.bearing.get(name, w.shaft)} {BEARING_FAULTS[name]} ({name})"
    return name
