"""gear_node's streams for a live view that a browser keeps up with (Lichtblick, Foxglove).

A plotting app draws one message per panel update: the 1 kHz plot streams are one message
per sample, which Lichtblick flags as "high frequency" and, on a loaded machine, stops
drawing. These streams are one message per view update, at ``live_view_rate_hz`` (default
10, at most 30) of wall time:

- scope views, geometry_msgs/PolygonStamped (x, y): the last revolution of the input shaft
  of the casing accelerometer (gear/scope/acceleration, m/s^2), the dynamic transmission
  error (gear/scope/dte, um) and the mesh force (gear/scope/mesh_force, N), each against
  the time since the revolution began in ms, as the report's casing rows show them;
- gear/plot/summary, sensor_msgs/JointState stamped with simulation time: the slow
  quantities a time plot shows well (SUMMARY: shaft speeds, and the RMS of the
  accelerometer, DTE and mesh force over the last revolution).
"""

from __future__ import annotations

import time
from collections import deque

import numpy as np
from geometry_msgs.msg import PolygonStamped
from numpy.typing import NDArray
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState

from gear_sim_ros.io.stamped import (
    SCOPE_TOPICS,
    SUMMARY,
    SUMMARY_TOPIC,
    joint_state_template,
    polygon_cdr,
)
from gear_sim_ros.model.integrator import Block

MAX_POINTS = 2048          # points of one scope message at most (decimated beyond)
MAX_WINDOW_S = 1.0         # a revolution longer than this (slow shafts) shows its last second


class _Tail:
    """The last ``MAX_WINDOW_S`` of one signal: (time, value) chunks."""

    def __init__(self) -> None:
        self.chunks: deque[tuple[NDArray[np.float64], NDArray[np.float64]]] = deque()

    def push(self, t: NDArray[np.float64], x: NDArray[np.float64]) -> None:
        if t.shape[0]:
            self.chunks.append((t, x))
            while len(self.chunks) > 1 and self.chunks[1][0][0] < t[-1] - MAX_WINDOW_S:
                self.chunks.popleft()

    def window(self, span_s: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        if not self.chunks:
            return np.zeros(0), np.zeros(0)
        t = np.concatenate([c[0] for c in self.chunks])
        x = np.concatenate([c[1] for c in self.chunks])
        keep = t > t[-1] - span_s
        return t[keep], x[keep]


def _decimate(t: NDArray[np.float64], x: NDArray[np.float64]) -> tuple[
        NDArray[np.float64], NDArray[np.float64]]:
    step = max(1, -(-t.shape[0] // MAX_POINTS))
    return t[::step], x[::step]


class LiveView:
    """The scope and summary publishers of one gear_node."""

    def __init__(self, node: Node, rate_hz: float, mesh: bool = True) -> None:
        """``mesh`` False: a machine without a mesh (``stages`` 0) has the accelerometer's
        scope only; its virtual pair's DTE and force reach no sensor, and are not shown."""
        self.period_s = 1.0 / rate_hz
        self.mesh = mesh
        self._last = -float("inf")
        qos = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST,
                         depth=10, durability=DurabilityPolicy.VOLATILE)
        self.scope_pubs = {key: node.create_publisher(PolygonStamped, topic, qos)
                           for key, topic in SCOPE_TOPICS.items()
                           if mesh or key == "acceleration"}
        self.summary_pub = node.create_publisher(JointState, SUMMARY_TOPIC, qos)
        self._summary = joint_state_template(tuple(SUMMARY))
        self.tails = {key: _Tail() for key in SCOPE_TOPICS}
        self._speeds = (0.0, 0.0)

    @property
    def publishers(self) -> list[Publisher]:
        return [*self.scope_pubs.values(), self.summary_pub]

    def push(self, block: Block) -> None:
        """Keep the block's tail; publish when a view update is due (wall clock)."""
        self.tails["acceleration"].push(block.accel_time_s, block.acceleration)
        if self.mesh:
            self.tails["dte"].push(block.time_s, block.dte_um)
            self.tails["mesh_force"].push(block.time_s, block.mesh_force_n)
        if len(block):
            self._speeds = (float(block.shaft1_speed_rpm[-1]), float(block.shaft2_speed_rpm[-1]))
        now = time.monotonic()
        if now - self._last >= self.period_s and len(block):
            self._last = now
            self.publish(float(block.time_s[-1]))

    def publish(self, end_s: float) -> None:
        """The views that have a subscriber (a view nobody watches costs nothing)."""
        summary = self.summary_pub.get_subscription_count() > 0
        scopes = {key: pub for key, pub in self.scope_pubs.items()
                  if summary or pub.get_subscription_count()}
        if not scopes:
            return
        rpm = abs(self._speeds[0])
        span = min(MAX_WINDOW_S, 60.0 / rpm) if rpm > 0 else MAX_WINDOW_S
        stamp = round(end_s * 1e9)
        rms = {}
        for key, pub in scopes.items():
            t, x = self.tails[key].window(span)
            rms[key] = float(np.sqrt(np.mean(x * x))) if x.shape[0] else 0.0
            if pub.get_subscription_count():
                t, x = _decimate(t, x)
                pub.publish(polygon_cdr(stamp, (t - (t[0] if t.shape[0] else 0.0)) * 1e3, x))
        if not summary:
            return
        nan = float("nan")
        values = {"shaft1_speed_rpm": self._speeds[0],
                  "shaft2_speed_rpm": self._speeds[1] if self.mesh else nan,
                  "acceleration_rms": rms["acceleration"], "dte_rms_um": rms.get("dte", nan),
                  "mesh_force_rms_n": rms.get("mesh_force", nan)}
        row = np.array([[values[name] for name in SUMMARY]])
        for msg in self._summary.build(np.array([stamp], dtype=np.int64), row):
            self.summary_pub.publish(msg)
