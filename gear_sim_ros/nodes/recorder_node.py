"""recorder_node: record topics to a rosbag2-compatible MCAP recording, bytes as received.

    ros2 run gear_sim_ros recorder_node                      # the default topics, ./rosbag2_<time>
    ros2 run gear_sim_ros recorder_node -o run1 /gear/p /clock
    ros2 run gear_sim_ros recorder_node -e '/box[0-9]+/gear/.*'
    ros2 run gear_sim_ros recorder_node --all

Subscriptions are raw (serialized CDR passes through untouched) and follow the
publishers' QoS, as `ros2 bag record` does. SIGINT/SIGTERM finalize the file.

They belong to a hidden second node that no executor spins: DDS queues what arrives
(KEEP_ALL for reliable topics, so nothing is dropped while it waits) and a timer takes
the queues of the topics that have publishers empty TAKE_PERIOD_S apart, every queue at
each discovery. rclpy's executor rebuilt its wait set of some 30 subscriptions about 400
times a second to hand the recorder the default topics' 2300 messages a second, most of
its CPU (bench/bench_recorder.py); a message's log time is its DDS reception time either
way.
"""

from __future__ import annotations

import argparse
import re
import sys
from datetime import datetime
from pathlib import Path
from typing import Any

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.utilities import remove_ros_args

from gear_sim_ros.errors import RecordingError
from gear_sim_ros.io.bag_writer import BagWriter
from gear_sim_ros.nodes import lifecycle, stop
from gear_sim_ros.nodes.topics import (
    DEFAULT_TOPICS,
    DRAIN_MAX,
    is_latched,
    known_type,
    matching_qos,
    message_class,
    queued,
    raw_subscription,
)

DISCOVER_PERIOD_S = 0.5
TAKE_PERIOD_S = 0.05   # a recording is not latency-bound: take the queues 20 times a second


def _never_called(_: bytes) -> None:
    """The subscriptions' callback: their node is never spun, RecorderNode.take_all takes."""


def default_output() -> Path:
    return Path.cwd() / datetime.now().strftime("rosbag2_%Y_%m_%d-%H_%M_%S")


class RecorderNode(Node):
    """Subscribes to the wanted topics as they appear and writes every message."""

    def __init__(self, bag: BagWriter, topics: list[str], pattern: str | None,
                 record_all: bool) -> None:
        super().__init__("recorder_node")
        self.bag = bag
        self.wanted = {self.resolve_topic_name(t) for t in topics}
        self.pattern = re.compile(pattern) if pattern else None
        self.record_all = record_all
        self.subs: dict[str, Any] = {}
        self.active: list[tuple[str, Any]] = []   # the subscriptions that have publishers
        # A hidden node ("_" prefix) for the subscriptions, never spun (see the module doc).
        self.taker = Node("_recorder_node_takes", namespace=self.get_namespace(),
                          context=self.context, start_parameter_services=False)
        self.failed: RecordingError | None = None
        self._warned_free: int | None = None
        # Housekeeping on the wall clock: discovery and chunk closing never wait for /clock.
        lifecycle.wall_timer(self, DISCOVER_PERIOD_S, self._discover)
        lifecycle.wall_timer(self, 0.25, self._tick)
        lifecycle.wall_timer(self, TAKE_PERIOD_S, self.take_all)
        lifecycle.wall_timer(self, 2.0, self._check_free_space)
        if self.get_parameter("use_sim_time").value:
            self.get_logger().info("use_sim_time is true: recording does not wait for /clock; "
                                   "log times are receive times, as with ros2 bag record")
        for topic in sorted(self.wanted):
            msgtype = known_type(topic)
            if msgtype is not None:
                self._subscribe(topic, msgtype, assumed=(True, is_latched(topic)))
        self._discover()
        self.get_logger().info(f"recording to {bag.path}")

    def _wants(self, topic: str) -> bool:
        if self.record_all or topic in self.wanted:
            return True
        return bool(self.pattern and self.pattern.fullmatch(topic))

    def _discover(self) -> None:
        for topic, types in self.get_topic_names_and_types():
            if topic in self.subs or not self._wants(topic) or len(types) != 1:
                continue
            self._subscribe(topic, types[0])
        # The timer takes from the subscriptions that have publishers; this sweep takes from
        # all, so what a publisher sent before it left is written within DISCOVER_PERIOD_S.
        self.take_all(every=True)
        self.active = [(name, sub) for name, sub in self.subs.items()
                       if sub is not None and sub.get_publisher_count() > 0]

    def _subscribe(self, topic: str, msgtype: str,
                   assumed: tuple[bool, bool] | None = None) -> None:
        """Subscribe raw, matching the publishers' QoS (or ``assumed`` (reliable, latched))."""
        qos, offered = matching_qos(self, topic, assumed, keep_all=True)
        try:
            message_class(msgtype)             # its Python type must import, or it is skipped
            self.bag.add_topic(topic, msgtype, offered)
        except (ImportError, AttributeError, ValueError, RecordingError) as exc:
            self.get_logger().warning(f"not recording {topic} ({msgtype}): {exc}")
            self.subs[topic] = None
            return
        self.subs[topic] = raw_subscription(self.taker, msgtype, topic, _never_called, qos)
        self.get_logger().info(f"subscribed to {topic} [{msgtype}]")

    def take_all(self, every: bool = False) -> None:
        """Write every message queued on the topics that have publishers (``every``: on any
        topic), in each topic's order of arrival. Most of the default topics have none on a
        single pair; taking from each 20 times a second was a tenth of the recorder's CPU."""
        if self.failed is not None:
            return
        try:
            for name, sub in (self.subs.items() if every else self.active):
                if sub is None:
                    continue
                while True:
                    batch = queued(sub)
                    if batch:
                        self.bag.write_taken(name, batch)
                    if len(batch) < DRAIN_MAX:
                        break
        except RecordingError as exc:
            self._fail(exc)

    def _tick(self) -> None:
        if self.failed is None:
            try:
                self.bag.tick()
            except RecordingError as exc:
                self._fail(exc)

    def _check_free_space(self) -> None:
        """Warn when the disk is filling: once below the threshold, again at each halving."""
        free = self.bag.free_space_low()
        if free is None or (self._warned_free is not None and free > self._warned_free / 2):
            return
        self._warned_free = free
        self.get_logger().warning(
            f"{free / 2**20:.1f} MiB left on the disk of {self.bag.path} (warning below "
            f"{self.bag.free_space_warn_bytes / 2**20:g} MiB): when it is full the recording "
            "stops, finalized with what it holds")

    def _fail(self, exc: RecordingError) -> None:
        self.failed = exc
        self.get_logger().error(f"{exc}; the recording stops here, finalized with every "
                                "message written so far")
        stop.request()  # leaves the spin loop; main() finalizes and exits non-zero


def parse_args(argv: list[str]) -> argparse.Namespace:
    ap = argparse.ArgumentParser(prog="recorder_node", description=__doc__.splitlines()[0])
    ap.add_argument("topics", nargs="*", help="topics to record (default: the gear_sim set)")
    ap.add_argument("-o", "--output", help="recording directory, or FILE.mcap (default: "
                    "./rosbag2_YYYY_MM_DD-HH_MM_SS)")
    ap.add_argument("-a", "--all", action="store_true", help="record every topic")
    ap.add_argument("-e", "--regex", help="also record topics whose full name matches")
    ap.add_argument("--compression", choices=("zstd", "lz4", "none"), default="zstd")
    ap.add_argument("--chunk-seconds", type=float, default=1.0,
                    help="close a chunk at least this often (bounds the loss on a kill)")
    ap.add_argument("--warn-free-mb", type=float, default=512.0, metavar="MB",
                    help="warn when less than this is free on the recording's disk "
                    "(0: never); a full disk stops the recording, finalized (default 512)")
    return ap.parse_args(argv)



def main(args: list[str] | None = None) -> int:
    argv = remove_ros_args(args if args is not None else sys.argv)[1:]
    opts = parse_args(argv)
    topics = opts.topics or ([] if (opts.all or opts.regex) else list(DEFAULT_TOPICS))
    bag = BagWriter(opts.output or default_output(), compression=opts.compression,
                    chunk_seconds=opts.chunk_seconds)
    if not opts.warn_free_mb >= 0:
        print(f"recorder_node: error: --warn-free-mb {opts.warn_free_mb:g}: expected a "
              "number of MiB >= 0", file=sys.stderr)
        return 2
    bag.free_space_warn_bytes = int(opts.warn_free_mb * 2**20)
    stop.serving()   # from here on a signal finalizes the recording
    try:
        bag.open()
    except RecordingError as exc:
        print(f"recorder_node: error: {exc}", file=sys.stderr)
        return 1
    lifecycle.init(args)
    node: RecorderNode | None = None
    code = 0
    try:
        node = RecorderNode(bag, topics, opts.regex, opts.all)
        lifecycle.spin_until_stopped(node, events=True)   # timers only: raw takes are ours
    except ExternalShutdownException:
        pass
    finally:
        if node is not None:
            node.take_all(every=True)   # what arrived before the stop
        if node is not None and node.failed is not None:
            code = 1
        try:
            bag.close()
        except RecordingError as exc:
            print(f"recorder_node: error: {exc}", file=sys.stderr)
            code = 1
        count = sum(t.count for t in bag.topics.values())
        received = sum(1 for t in bag.topics.values() if t.count)
        print(f"recorder_node: {count} messages on {received} topics ({len(bag.topics)} "
              f"subscribed) in {bag.path}" + (" (stopped: write failed)" if bag.failure
                                              else ""), file=sys.stderr)
        if node is not None:
            node.taker.destroy_node()
            node.destroy_node()
        rclpy.try_shutdown()
    return code


if __name__ == "__main__":
    sys.exit(main())
