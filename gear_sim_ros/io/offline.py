"""`gear_sim simulate --output run.mcap|DIR`: a run written as the live node would publish it.

Same topics, same message layout and the same QoS as gear_node, serialized to
CDR with the rosbags type store (no ROS middleware needed).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Collection, Iterable, Mapping
from dataclasses import fields
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from gear_sim_ros.io.bag_writer import STORE, BagWriter, qos_profile
from gear_sim_ros.io.layout import (
    ACCEL2_TOPIC,
    ACCEL_TOPIC,
    CONDITION_TOPIC,
    PARAMETERS_TOPIC,
    pairs_cdr,
    split_seconds,
    stage1_topics,
    train_topics,
)
from gear_sim_ros.model.integrator import Block
from gear_sim_ros.model.schema import ParamValue, resolve

_T = STORE.types
FLOAT64_MULTI_ARRAY = "std_msgs/msg/Float64MultiArray"
CLOCK = "rosgraph_msgs/msg/Clock"
STRING = "std_msgs/msg/String"


def yaml_text(data: Any) -> str:
    """yaml.safe_dump's text (sort_keys off), by libyaml's emitter where PyYAML has it: the
    same text seven times faster (a unit's parameters took a sixth of its time)."""
    dumper = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
    return str(yaml.dump(data, Dumper=dumper, sort_keys=False))


def block_cdr(time_s: np.ndarray, values: np.ndarray) -> bytes:
    """CDR bytes of one telemetry block, the very bytes gear_node publishes."""
    return pairs_cdr(time_s, values)


def clock_cdr(seconds: float) -> bytes:
    sec, nsec = split_seconds(seconds)
    msg = _T[CLOCK](clock=_T["builtin_interfaces/msg/Time"](sec=sec, nanosec=nsec))
    return bytes(STORE.serialize_cdr(msg, CLOCK))


def parameters_cdr(values: Mapping[str, ParamValue]) -> bytes:
    text = yaml_text(dict(values))
    return bytes(STORE.serialize_cdr(_T[STRING](data=text), STRING))


def write_run(path: str | Path, run: Block, params: Mapping[str, Any], namespace: str = "",
              start_ns: int | None = None) -> int:
    """Write a run held in memory, cut into the node's blocks (see :func:`write_blocks`)."""
    values = resolve(params)
    block = max(1, round(float(values["sample_rate_hz"]) / float(values["publish_rate_hz"])))
    return write_blocks(path, (_slice(run, lo, min(lo + block, len(run)))
                               for lo in range(0, len(run), block)), values, namespace, start_ns)


def _slice(run: Block, lo: int, hi: int) -> Block:
    t0, t1 = run.time_s[lo], run.time_s[hi - 1]
    a = (run.accel_time_s > t0 if lo else run.accel_time_s >= t0) & (run.accel_time_s <= t1)
    a2 = (run.accel2_time_s > t0 if lo else run.accel2_time_s >= t0) & (
        run.accel2_time_s <= t1)
    grid = {f.name: getattr(run, f.name)[lo:hi] for f in fields(Block)
            if f.name not in ("sample0", "events", "finite", "accel_time_s", "acceleration",
                              "accel2_time_s", "acceleration2", "stages")}
    return Block(sample0=run.sample0 + lo, accel_time_s=run.accel_time_s[a],
                 acceleration=run.acceleration[a], accel2_time_s=run.accel2_time_s[a2],
                 acceleration2=run.acceleration2[a2],
                 stages=tuple(_slice(s, lo, hi) for s in run.stages), **grid)


def write_blocks(path: str | Path, blocks: Iterable[Block], params: Mapping[str, Any],
                 namespace: str = "", start_ns: int | None = None,
                 conditions: Callable[[], list[dict[str, Any]]] | None = None,
                 channels: Collection[str] | None = None) -> int:
    """Write blocks as gear_node publishes them: every block topic, /clock, gear/parameters.

    One message per topic per block, in the node's layout and QoS; the stream is
    consumed as it comes (constant memory). Log times are ``start_ns`` (default:
    now) plus the simulation time, so a replay plays at the live pace. Returns the
    number of messages written. ``conditions`` (a GearboxRun's pop_conditions) is asked
    after each block for the gear/condition messages to write, at their own times.
    ``channels`` (topic names without gear/: "acceleration", "tacho", "p", ...) keeps
    those block topics only; /clock, gear/parameters and gear/condition always go in.
    """
    values = resolve(params)
    rate = float(values["publish_rate_hz"])
    start = time.time_ns() if start_ns is None else start_ns
    prefix = f"/{namespace.strip('/')}/" if namespace.strip("/") else "/"
    depth = max(10, math.ceil(2 * rate))
    grid = {(1, key): prefix + name
            for key, name in stage1_topics(int(values["stages"])).items()
            if channels is None or name.split("/", 1)[1] in channels}
    grid.update({where: prefix + name
                 for name, where in train_topics(int(values["stages"])).items()
                 if channels is None or name.split("/", 1)[1] in channels})
    accel_topic = prefix + ACCEL_TOPIC
    keep_accel = channels is None or "acceleration" in channels
    accel2_topic = prefix + ACCEL2_TOPIC
    keep_accel2 = values["accel2_bearing"] != "none" and (
        channels is None or "acceleration2" in channels)
    with BagWriter(path) as bag:
        for name in (*grid.values(), *([accel_topic] if keep_accel else []),
                     *([accel2_topic] if keep_accel2 else [])):
            bag.add_topic(name, FLOAT64_MULTI_ARRAY, [qos_profile(depth=depth)])
        bag.add_topic("/clock", CLOCK, [qos_profile(depth=10)])
        params_topic = prefix + PARAMETERS_TOPIC
        bag.add_topic(params_topic, STRING, [qos_profile(depth=1, transient_local=True)])
        bag.write(params_topic, parameters_cdr(values), start)
        condition_topic = prefix + CONDITION_TOPIC
        if conditions is not None:
            bag.add_topic(condition_topic, STRING, [qos_profile(depth=1, transient_local=True)])

        def write_conditions() -> None:
            for c in conditions() if conditions is not None else []:
                text = yaml_text(c)
                bag.write(condition_topic, bytes(STORE.serialize_cdr(_T[STRING](data=text),
                                                                     STRING)),
                          start + round(float(c["time_s"]) * 1e9))

        write_conditions()
        for blk in blocks:
            if not len(blk):
                continue
            t_end = float(blk.time_s[-1])
            t_ns = start + round(t_end * 1e9)
            for (stage, key), name in grid.items():
                bag.write(name, block_cdr(blk.time_s, getattr(blk.stage(stage), key)), t_ns)
            if keep_accel:
                bag.write(accel_topic, block_cdr(blk.accel_time_s, blk.acceleration), t_ns)
            if keep_accel2:
                bag.write(accel2_topic, block_cdr(blk.accel2_time_s, blk.acceleration2), t_ns)
            bag.write("/clock", clock_cdr(t_end), t_ns)
            write_conditions()
        return sum(t.count for t in bag.topics.values())
