"""`gear_sim simulate --output run.mcap|DIR`: a run written as the live node would publish it.

Same topics, same message layout and the same QoS as gear_node, serialized to
CDR with the rosbags type store (no ROS middleware needed).
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from gear_sim_ros.io.bag_writer import STORE, BagWriter, qos_profile
from gear_sim_ros.io.layout import (
    BLOCK_LABELS,
    PARAMETERS_TOPIC,
    TELEMETRY_TOPICS,
    interleave,
    split_seconds,
)
from gear_sim_ros.model.integrator import Block
from gear_sim_ros.model.schema import ParamValue, resolve

_T = STORE.types
FLOAT64_MULTI_ARRAY = "std_msgs/msg/Float64MultiArray"
CLOCK = "rosgraph_msgs/msg/Clock"
STRING = "std_msgs/msg/String"


def block_cdr(time_s: np.ndarray, values: np.ndarray) -> bytes:
    """CDR bytes of one telemetry block, identical in layout to gear_node's."""
    n = int(time_s.shape[0])
    dim = _T["std_msgs/msg/MultiArrayDimension"]
    msg = _T[FLOAT64_MULTI_ARRAY](
        layout=_T["std_msgs/msg/MultiArrayLayout"](
            dim=[dim(label=BLOCK_LABELS[0], size=n, stride=2 * n),
                 dim(label=BLOCK_LABELS[1], size=2, stride=2)], data_offset=0),
        data=interleave(time_s, values))
    return bytes(STORE.serialize_cdr(msg, FLOAT64_MULTI_ARRAY))


def clock_cdr(seconds: float) -> bytes:
    sec, nsec = split_seconds(seconds)
    msg = _T[CLOCK](clock=_T["builtin_interfaces/msg/Time"](sec=sec, nanosec=nsec))
    return bytes(STORE.serialize_cdr(msg, CLOCK))


def parameters_cdr(values: Mapping[str, ParamValue]) -> bytes:
    text = yaml.safe_dump(dict(values), sort_keys=False)
    return bytes(STORE.serialize_cdr(_T[STRING](data=text), STRING))


def write_run(path: str | Path, run: Block, params: Mapping[str, Any], namespace: str = "",
              start_ns: int | None = None) -> int:
    """Write a run as gear_node would have published it: blocks, /clock, gear/parameters.

    Log times are ``start_ns`` (default: now) plus the simulation time, so a replay
    plays at the live pace. Returns the number of messages written.
    """
    values = resolve(params)
    rate = float(values["publish_rate_hz"])
    block = max(1, round(float(values["sample_rate_hz"]) / rate))
    start = time.time_ns() if start_ns is None else start_ns
    prefix = f"/{namespace.strip('/')}/" if namespace.strip("/") else "/"
    depth = max(10, math.ceil(2 * rate))
    topics = {key: prefix + name for key, name in TELEMETRY_TOPICS.items()}
    with BagWriter(path) as bag:
        for name in topics.values():
            bag.add_topic(name, FLOAT64_MULTI_ARRAY, [qos_profile(depth=depth)])
        bag.add_topic("/clock", CLOCK, [qos_profile(depth=10)])
        params_topic = prefix + PARAMETERS_TOPIC
        bag.add_topic(params_topic, STRING, [qos_profile(depth=1, transient_local=True)])
        bag.write(params_topic, parameters_cdr(values), start)
        for lo in range(0, len(run), block):
            hi = min(lo + block, len(run))
            t_end = float(run.time_s[hi - 1])
            t_ns = start + round(t_end * 1e9)
            for key, name in topics.items():
                bag.write(name, block_cdr(run.time_s[lo:hi], getattr(run, key)[lo:hi]), t_ns)
            bag.write("/clock", clock_cdr(t_end), t_ns)
        return sum(t.count for t in bag.topics.values())
