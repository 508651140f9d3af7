"""The topics' message layouts, one place: names, labels, and packing to and from arrays.

A telemetry block is std_msgs/msg/Float64MultiArray with
layout.dim[0] = (label "sample", size n, stride 2n),
layout.dim[1] = (label "time_s,value", size 2, stride 2),
data = t0, x0, t1, x1, ... (t in seconds of simulation time).
"""

from __future__ import annotations

import array
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from std_msgs.msg import Float64MultiArray, MultiArrayDimension, MultiArrayLayout

from gear_sim_ros.errors import GearSimError
from gear_sim_ros.io.bag_writer import STORE
from gear_sim_ros.model.stages import MAX_STAGES

# Relative names, so that a namespace runs several gearboxes side by side.
TELEMETRY_TOPICS = {"p": "gear/p", "velocity": "gear/velocity",
                    "mesh_force": "gear/mesh_force", "backlash": "gear/backlash"}
# The gearbox in physical units, on the same sample grid (keys are Block fields).
GEARBOX_TOPICS = {"dte_um": "gear/dte_um", "mesh_force_n": "gear/mesh_force_n",
                  "shaft1_angle_rad": "gear/shaft1_angle", "shaft1_speed_rpm": "gear/shaft1_speed",
                  "shaft2_angle_rad": "gear/shaft2_angle", "shaft2_speed_rpm": "gear/shaft2_speed",
                  "tacho_v": "gear/tacho"}
ACCEL_TOPIC = "gear/acceleration"     # casing accelerometer, m/s^2, on its own sample grid
ACCEL2_TOPIC = "gear/acceleration2"   # the second one (accel2_bearing), in the first's layout
BLOCK_TOPICS = (*TELEMETRY_TOPICS.values(), *GEARBOX_TOPICS.values(), ACCEL_TOPIC, ACCEL2_TOPIC)


def stage1_topics(stages: int) -> dict[str, str]:
    """Stage 1's block topics (Block field -> topic): the pair's and its shafts'; a machine
    without a mesh (``stages`` 0) has shaft 1's angle and speed and the tacho only."""
    if stages >= 1:
        return {**TELEMETRY_TOPICS, **GEARBOX_TOPICS}
    return {k: GEARBOX_TOPICS[k] for k in ("shaft1_angle_rad", "shaft1_speed_rpm", "tacho_v")}


def train_topics(stages: int) -> dict[str, tuple[int, str]]:
    """A train's topics beyond stage 1's: topic -> (stage, Block field). Stage s > 1 has
    gear/stage<s>/p, velocity, mesh_force, backlash, dte_um and mesh_force_n; the shafts
    beyond the second, gear/shaft<k>_angle and gear/shaft<k>_speed (stage k-1's output)."""
    out: dict[str, tuple[int, str]] = {}
    for s in range(2, stages + 1):
        for key in (*TELEMETRY_TOPICS, "dte_um", "mesh_force_n"):
            out[f"gear/stage{s}/{key}"] = (s, key)
        out[f"gear/shaft{s + 1}_angle"] = (s, "shaft2_angle_rad")
        out[f"gear/shaft{s + 1}_speed"] = (s, "shaft2_speed_rpm")
    return out


TRAIN_TOPICS = tuple(train_topics(MAX_STAGES))   # every one a train of MAX_STAGES has
PARAMETERS_TOPIC = "gear/parameters"  # std_msgs/String, YAML of every parameter, latched
CONDITION_TOPIC = "gear/condition"    # std_msgs/String, YAML of the ground truth, latched
SPECTRUM_TOPIC = "gear/spectrum"
POINCARE_TOPIC = "gear/poincare"
INDICATORS_TOPIC = "gear/indicators"  # one row per shaft of labelled indicator values
# each shaft's synchronous average (shafts 3, 4: a train's, model/stages.py)
TSA_TOPICS = {k: f"gear/shaft{k}_tsa" for k in range(1, MAX_STAGES + 2)}

BLOCK_LABELS = ("sample", "time_s,value")
SPECTRUM_LABELS = ("bin", "frequency_hz,amplitude")
POINCARE_LABELS = ("point", "p,velocity")
TSA_LABELS = ("point", "angle_deg,value")
INDICATOR_ROWS = "shaft"        # dim[0] label of gear/indicators; dim[1]'s is its columns


class LayoutError(GearSimError):
    """A message whose layout is not the one its topic carries."""


def interleave(first: NDArray[np.float64], second: NDArray[np.float64]) -> NDArray[np.float64]:
    """first0, second0, first1, second1, ...: the data of a two-column block."""
    inter = np.empty(2 * int(first.shape[0]), dtype=np.float64)
    inter[0::2] = first
    inter[1::2] = second
    return inter


def split_seconds(seconds: float) -> tuple[int, int]:
    """(sec, nanosec) of a builtin_interfaces/Time for ``seconds`` >= 0."""
    sec = math.floor(seconds)
    return int(sec), int(min(999_999_999, round((seconds - sec) * 1e9)))


def pack_pairs(first: NDArray[np.float64], second: NDArray[np.float64],
               labels: tuple[str, str] = BLOCK_LABELS) -> Float64MultiArray:
    """Interleave two equal-length columns into a two-column Float64MultiArray."""
    n = int(first.shape[0])
    inter = interleave(first, second)
    msg = Float64MultiArray()
    msg.layout = MultiArrayLayout(dim=[
        MultiArrayDimension(label=labels[0], size=n, stride=2 * n),
        MultiArrayDimension(label=labels[1], size=2, stride=2)], data_offset=0)
    data = array.array("d")
    data.frombytes(inter.tobytes())  # the generated class takes array.array without a copy loop
    msg.data = data
    return msg


_PREFIXES: dict[tuple[int, tuple[str, str]], bytes] = {}


def pairs_cdr(first: NDArray[np.float64], second: NDArray[np.float64],
              labels: tuple[str, str] = BLOCK_LABELS) -> bytes:
    """The serialized (CDR) bytes of ``pack_pairs(first, second, labels)``, for publishing
    as bytes and for recordings: 12 blocks a cycle built through rclpy's message classes
    cost about 40 us each, most of gear_node's time when it runs free.

    The data are the message's last field, so the bytes are a prefix fixed by n and the
    labels (encapsulation, layout, the data's length and alignment), serialized once and
    kept, followed by the interleaved values. The prefix comes from rosbags' serializer,
    which zeroes alignment padding (rclpy's leaves whatever was in memory there), so the
    same samples always give the same bytes, live and in recordings."""
    n = int(first.shape[0])
    key = (n, labels)
    prefix = _PREFIXES.get(key)
    if prefix is None:
        if len(_PREFIXES) >= 64:   # block sizes are few; the accelerometer's vary by one
            _PREFIXES.clear()
        prefix = _prefix(n, labels)
        _PREFIXES[key] = prefix
    return prefix + interleave(first, second).astype("<f8", copy=False).tobytes()


def _prefix(n: int, labels: tuple[str, str]) -> bytes:
    t = STORE.types
    dim = t["std_msgs/msg/MultiArrayDimension"]
    msg = t["std_msgs/msg/Float64MultiArray"](
        layout=t["std_msgs/msg/MultiArrayLayout"](
            dim=[dim(label=labels[0], size=n, stride=2 * n),
                 dim(label=labels[1], size=2, stride=2)], data_offset=0),
        data=np.zeros(2 * n))
    raw = bytes(STORE.serialize_cdr(msg, "std_msgs/msg/Float64MultiArray"))
    return raw[:len(raw) - 16 * n]


@dataclass(frozen=True)
class Pairs:
    """An unpacked two-column message."""

    first: NDArray[np.float64]
    second: NDArray[np.float64]


def unpack_pairs(msg: Float64MultiArray, labels: tuple[str, str] = BLOCK_LABELS) -> Pairs:
    """The two columns of ``msg``; LayoutError if its layout is not ``labels``' layout."""
    dims = msg.layout.dim
    if len(dims) != 2:
        raise LayoutError(f"expected 2 layout dimensions {labels}, got {len(dims)}")
    got = (dims[0].label, dims[1].label)
    if got != labels:
        raise LayoutError(f"expected layout labels {labels}, got {got}")
    n = int(dims[0].size)
    if dims[1].size != 2 or dims[0].stride != 2 * n or dims[1].stride != 2:
        raise LayoutError(f"layout sizes/strides ({n}, {dims[0].stride}, {dims[1].size}, "
                          f"{dims[1].stride}) do not describe n x 2 pairs")
    data = np.frombuffer(memoryview(msg.data).cast("B"), dtype=np.float64) if isinstance(
        msg.data, array.array) else np.asarray(msg.data, dtype=np.float64)
    off = int(msg.layout.data_offset)
    if data.shape[0] < off + 2 * n:
        raise LayoutError(f"data has {data.shape[0]} values, layout needs {off + 2 * n}")
    body = data[off:off + 2 * n]
    return Pairs(body[0::2].copy(), body[1::2].copy())


def pack_table(rows: NDArray[np.float64], columns: tuple[str, ...],
               row_label: str = INDICATOR_ROWS) -> Float64MultiArray:
    """A rows x columns table: dim[0] = (row_label, rows, rows * cols), dim[1] =
    (the column names joined by commas, cols, cols), data row by row."""
    rows = np.ascontiguousarray(rows, dtype=np.float64).reshape(-1, len(columns))
    msg = Float64MultiArray()
    msg.layout = MultiArrayLayout(dim=[
        MultiArrayDimension(label=row_label, size=rows.shape[0], stride=rows.size),
        MultiArrayDimension(label=",".join(columns), size=len(columns), stride=len(columns))],
        data_offset=0)
    data = array.array("d")
    data.frombytes(rows.tobytes())
    msg.data = data
    return msg


def unpack_table(msg: Float64MultiArray, row_label: str = INDICATOR_ROWS) -> dict[
        str, NDArray[np.float64]]:
    """Column name -> values (one per row) of a pack_table message; LayoutError if not one."""
    dims = msg.layout.dim
    if len(dims) != 2 or dims[0].label != row_label:
        raise LayoutError(f"expected a table with rows labelled {row_label!r}")
    columns = dims[1].label.split(",")
    n, c = int(dims[0].size), int(dims[1].size)
    if c != len(columns) or dims[0].stride != n * c or dims[1].stride != c:
        raise LayoutError(f"layout sizes/strides do not describe {n} x {len(columns)} values")
    data = np.asarray(msg.data, dtype=np.float64)[int(msg.layout.data_offset):]
    if data.shape[0] < n * c:
        raise LayoutError(f"data has {data.shape[0]} values, layout needs {n * c}")
    table = data[:n * c].reshape(n, c)
    return {name: table[:, i].copy() for i, name in enumerate(columns)}
