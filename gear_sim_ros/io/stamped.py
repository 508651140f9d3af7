"""The plot-friendly stamped streams: one standard message per sample, built as CDR.

- gear/plot/signals, sensor_msgs/msg/JointState: ``name`` lists the signals
  (PLOT_SIGNALS), ``position[i]`` is signal i at header.stamp (simulation time);
  ``velocity`` and ``effort`` are empty. PlotJuggler names the series
  /gear/plot/signals/<name>/position; Foxglove plots ``.position[i]``.
- gear/plot/acceleration, sensor_msgs/msg/Imu: the casing accelerometer along its axis
  in ``linear_acceleration.x`` (m/s^2); orientation and angular velocity are absent
  (their covariance[0] = -1, as REP 145 says for a sensor that does not give them).

Thousands of messages a second cost 49 us each through rclpy's message classes and
4 us as serialized bytes (bench/bench_foxglove.py), so a message is a serialized template
with its stamp and values written in at fixed offsets. The template comes from rosbags'
serializer, which gives the exact CDR length: rclpy's serialize_message of a JointState
with empty velocity and effort returns 8 bytes beyond the end of the message, which
rosbags' reader refuses ("CDR message size mismatch").
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from gear_sim_ros.io.bag_writer import STORE
from gear_sim_ros.model.indicator_names import INDICATORS
from gear_sim_ros.model.stages import MAX_STAGES

PLOT_SIGNALS_TOPIC = "gear/plot/signals"
PLOT_ACCEL_TOPIC = "gear/plot/acceleration"
# Block field -> the name in JointState.name (in this order: position[0], [1], ...).
PLOT_SIGNALS = {"p": "p", "velocity": "velocity", "mesh_force": "mesh_force",
                "backlash": "backlash", "dte_um": "dte_um", "mesh_force_n": "mesh_force_n",
                "shaft1_speed_rpm": "shaft1_speed_rpm", "shaft2_speed_rpm": "shaft2_speed_rpm"}
PLOT_TYPES = {PLOT_SIGNALS_TOPIC: "sensor_msgs/msg/JointState",
              PLOT_ACCEL_TOPIC: "sensor_msgs/msg/Imu"}

_STAMP = 4   # CDR: 4-byte encapsulation header, then header.stamp.sec (int32), .nanosec (uint32)
_MARK = 1.2345678901234567e-301


class CdrTemplate:
    """Serialized copies of one message differing only in stamp and some float64 fields."""

    def __init__(self, msg: Any, msgtype: str, marked: int) -> None:
        """``msg`` (a rosbags message of ``msgtype``) has its varying float64 values set to
        _MARK * (1, 2, ...) (``marked`` of them, consecutive in its serialization) and its
        stamp zero."""
        raw = np.frombuffer(bytes(STORE.serialize_cdr(msg, msgtype)), dtype=np.uint8)
        first = np.array([_MARK], dtype="<f8").view(np.uint8)
        hits = [i for i in range(raw.shape[0] - 7) if np.array_equal(raw[i:i + 8], first)]
        if len(hits) != 1:
            raise RuntimeError("template: the marked values are not where expected")
        self.offset = hits[0]
        marks = np.frombuffer(raw[self.offset:self.offset + 8 * marked].tobytes(), dtype="<f8")
        if not np.array_equal(marks, _MARK * np.arange(1, marked + 1)):
            raise RuntimeError("template: the marked values are not consecutive")
        self.template = raw.copy()
        self.count = marked

    def build(self, stamps_ns: NDArray[np.int64], values: NDArray[np.float64]) -> list[bytes]:
        """One serialized message per row of ``values`` (m x count) stamped ``stamps_ns``."""
        m = int(stamps_ns.shape[0])
        rows = np.tile(self.template, (m, 1))
        sec, nsec = np.divmod(np.asarray(stamps_ns, dtype=np.int64), 1_000_000_000)
        rows[:, _STAMP:_STAMP + 4] = sec.astype("<i4").view(np.uint8).reshape(m, 4)
        rows[:, _STAMP + 4:_STAMP + 8] = nsec.astype("<u4").view(np.uint8).reshape(m, 4)
        vals = np.ascontiguousarray(values, dtype="<f8").reshape(m, self.count)
        rows[:, self.offset:self.offset + 8 * self.count] = vals.view(np.uint8).reshape(m, -1)
        return [row.tobytes() for row in rows]


def _header(frame_id: str) -> Any:
    t = STORE.types
    return t["std_msgs/msg/Header"](stamp=t["builtin_interfaces/msg/Time"](sec=0, nanosec=0),
                                    frame_id=frame_id)


def joint_state_template(names: tuple[str, ...], frame_id: str = "") -> CdrTemplate:
    """JointState with ``names``, their values in ``position``; velocity and effort empty."""
    empty = np.zeros(0, dtype=np.float64)
    msg = STORE.types["sensor_msgs/msg/JointState"](
        header=_header(frame_id), name=list(names),
        position=_MARK * np.arange(1, len(names) + 1, dtype=np.float64),
        velocity=empty, effort=empty)
    return CdrTemplate(msg, "sensor_msgs/msg/JointState", len(names))


def signals_template(frame_id: str = "") -> CdrTemplate:
    return joint_state_template(tuple(PLOT_SIGNALS.values()), frame_id)


def accel_template(frame_id: str = "accelerometer") -> CdrTemplate:
    t = STORE.types
    absent = np.zeros(9, dtype=np.float64)
    absent[0] = -1.0   # REP 145: covariance[0] = -1 for a quantity the sensor does not give
    msg = t[PLOT_TYPES[PLOT_ACCEL_TOPIC]](
        header=_header(frame_id),
        orientation=t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
        orientation_covariance=absent.copy(),
        angular_velocity=t["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0),
        angular_velocity_covariance=absent.copy(),
        linear_acceleration=t["geometry_msgs/msg/Vector3"](x=_MARK, y=0.0, z=0.0),
        linear_acceleration_covariance=np.zeros(9, dtype=np.float64))
    return CdrTemplate(msg, PLOT_TYPES[PLOT_ACCEL_TOPIC], 1)


def stamps_ns(first: int, count: int, rate_hz: float) -> NDArray[np.int64]:
    """Stamps of samples first .. first + count - 1 at ``rate_hz``, in integer nanoseconds
    (exact for any rate dividing 1e9 ns; otherwise rounded to the nearest ns)."""
    k = np.arange(first, first + count, dtype=np.int64)
    per = 1e9 / rate_hz
    if float(per).is_integer():
        return k * int(per)
    return np.rint(k * per).astype(np.int64)


# The XY forms of the spectrum and the Poincare map: geometry_msgs/msg/PolygonStamped,
# the curve as planar points (x, y, z = 0), which Foxglove's XY plot reads as
# .polygon.points[:].x against .polygon.points[:].y.
SPECTRUM_XY_TOPIC = "gear/spectrum_xy"    # x: frequency (Hz), y: amplitude
POINCARE_XY_TOPIC = "gear/poincare_xy"    # x: p', y: velocity at each section crossing
# The mesh harmonics on the spectrum's bins (x as gear/spectrum_xy; y: the spectrum's peak
# at each harmonic's bin, NaN elsewhere), so that a plot marks them over the spectrum.
SPECTRUM_MARKS_TOPIC = "gear/spectrum_marks"
# The casing accelerometer's spectrum (diagnostics_node, x: Hz up to 5.5 times the highest
# mesh, y: m/s^2) and its marks: every stage's mesh harmonics, and lower, the first three
# sidebands of each stage's shafts (analysis/spectrum.train_marks).
CASING_SPECTRUM_XY_TOPIC = "gear/casing_spectrum_xy"
CASING_SPECTRUM_MARKS_TOPIC = "gear/casing_spectrum_marks"
XY_TYPE = "geometry_msgs/msg/PolygonStamped"
# The live view's streams (nodes/live_view.py): scope views of the last input-shaft
# revolution (x: ms since it began) and the slow quantities, one message per view update.
SCOPE_TOPICS = {"acceleration": "gear/scope/acceleration", "dte": "gear/scope/dte",
                "mesh_force": "gear/scope/mesh_force"}
SUMMARY_TOPIC = "gear/plot/summary"
# Each shaft's indicators with their thresholds as a stamped row (diagnostics_node): for
# trend plots. name: every indicator, then <indicator>_warn and <indicator>_error.
INDICATOR_TREND_TOPICS = {k: f"gear/plot/shaft{k}_indicators" for k in range(1, MAX_STAGES + 2)}
# ... and ISO 20816-3's zone boundaries in force (mm/s), for the velocity trend's lines
ISO_BOUNDARIES = ("iso_zone_ab_mm_s", "iso_zone_bc_mm_s", "iso_zone_cd_mm_s")
TREND_NAMES = (*INDICATORS, *(f"{k}_warn" for k in INDICATORS),
               *(f"{k}_error" for k in INDICATORS), *ISO_BOUNDARIES)
SUMMARY = ("shaft1_speed_rpm", "shaft2_speed_rpm", "acceleration_rms", "dte_rms_um",
           "mesh_force_rms_n")


def polygon_cdr(stamp_ns: int, x: NDArray[np.float64], y: NDArray[np.float64],
                frame_id: str = "") -> bytes:
    """A serialized PolygonStamped of the points (x, y, 0), float32 as the type has them.

    Written directly because building thousands of Point32 objects takes milliseconds
    per message; test/test_foxglove.py checks it against rclpy's deserialization."""
    sec, nsec = divmod(int(stamp_ns), 1_000_000_000)
    name = frame_id.encode() + b"\0"
    head = (b"\x00\x01\x00\x00" + np.array([sec], "<i4").tobytes()
            + np.array([nsec, len(name)], "<u4").tobytes() + name)
    head += b"\0" * (-(len(head) - 4) % 4)   # CDR alignment counts from after the 4-byte header
    n = int(x.shape[0])
    points = np.zeros((n, 3), dtype="<f4")
    points[:, 0], points[:, 1] = x, y
    return head + np.array([n], "<u4").tobytes() + points.tobytes()
