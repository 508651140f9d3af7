"""`gear_sim replay`: republish a recording with its original timing, /clock included.

    gear_sim replay rosbag2_2026_12_14-10_00_00            # real time
    gear_sim replay run.mcap --rate 0                      # as fast as possible
    gear_sim replay run1 --topics /gear/p /clock --loop

Messages go out as the recorded bytes (no deserialising), on publishers with the
recorded QoS. A recording of gear_node carries its /clock (simulation time), so
nodes run with use_sim_time see the same time as live.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from gear_sim_ros.errors import RecordingError
from gear_sim_ros.io.reader import Recording
from gear_sim_ros.nodes import lifecycle, stop
from gear_sim_ros.nodes.topics import message_class


@dataclass
class ReplayStats:
    messages: int = 0
    loops: int = 0
    truncated: bool = False
    problems: list[str] = field(default_factory=list)   # damaged regions skipped


def _qos(profiles: list[dict[str, Any]]) -> QoSProfile:
    reliable = not profiles or all(p.get("reliability") == "reliable" for p in profiles)
    latched = bool(profiles) and all(p.get("durability") == "transient_local" for p in profiles)
    depth = max([int(p.get("depth") or 0) for p in profiles] + [100])
    # Reliable topics keep all: at --rate 0 a slow reader then slows the replay instead of
    # losing messages from a full KEEP_LAST history.
    return QoSProfile(
        history=HistoryPolicy.KEEP_ALL if reliable else HistoryPolicy.KEEP_LAST, depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


class Player(Node):
    """Publishes one recording's messages at their recorded pace (scaled by ``rate``)."""

    def __init__(self, path: str | Path, rate: float, topics: Sequence[str] | None) -> None:
        super().__init__("gear_sim_replay")
        self.recording = Recording(path)
        self.rate = rate
        self.topics = list(topics) if topics else None
        self.pubs: dict[str, Any] = {}
        self.stats = ReplayStats()

    def _publisher(self, topic: str, msgtype: str) -> Any:
        pub = self.pubs.get(topic)
        if pub is None:
            try:
                cls = message_class(msgtype)
            except (ImportError, AttributeError, ValueError) as exc:
                raise RecordingError(f"cannot replay {topic}: type {msgtype!r} is not "
                                     f"available here ({exc})") from None
            pub = self.create_publisher(cls, topic, _qos(self.recording.offered_qos(topic)))
            self.pubs[topic] = pub
        return pub

    def open_publishers(self, delay_s: float, wait_for_subscribers: bool = False,
                        timeout_s: float = 60.0) -> None:
        """A publisher for every topic to play, then ``delay_s`` for subscribers to match.

        With ``wait_for_subscribers``, first wait (up to ``timeout_s``) until every
        publisher has matched a subscriber: DDS discovery can take seconds.
        """
        for topic, msgtype in self.recording.topics().items():
            if self.topics is None or topic in self.topics:
                self._publisher(topic, msgtype)
        if wait_for_subscribers:
            end = time.monotonic() + timeout_s
            while any(p.get_subscription_count() == 0 for p in self.pubs.values()):
                if stop.requested():
                    return
                if time.monotonic() > end:
                    missing = [t for t, p in self.pubs.items() if p.get_subscription_count() == 0]
                    raise RecordingError(f"no subscriber matched {missing} within {timeout_s} s")
                rclpy.spin_once(self, timeout_sec=0.05)
        self._settle(delay_s)

    def play_once(self) -> None:
        """One pass over the recording; returns when every message was published."""
        start_wall = None
        first_log = 0
        for m in self.recording.messages(self.topics):
            if stop.requested():
                break
            pub = self._publisher(m.topic, m.msgtype)
            if start_wall is None:
                start_wall, first_log = time.monotonic(), m.log_time_ns
            if self.rate > 0:
                due = start_wall + (m.log_time_ns - first_log) / 1e9 / self.rate
                while (delay := due - time.monotonic()) > 0 and not stop.requested():
                    rclpy.spin_once(self, timeout_sec=min(delay, 0.05))
            pub.publish(m.data)
            self.stats.messages += 1
        self.stats.truncated = self.stats.truncated or self.recording.truncated
        self.stats.problems = self.recording.problems()
        self.stats.loops += 1

    def drain(self, linger_s: float, timeout_s: float = 10.0) -> None:
        """Before leaving: wait until reliable subscribers acknowledged every message.

        DDS repairs a lost sample only at its next heartbeat, so an exit right after
        the last publish can lose what is still being repaired.
        """
        lifecycle.wait_for_acks(self.pubs.values(), timeout_s)
        self._settle(linger_s, leaving=True)

    def _settle(self, seconds: float = 1.0, leaving: bool = False) -> None:
        """Spin for ``seconds``: for discovery before the first message, or (``leaving``)
        for repairs after the last. A signal ends the first; only a second ends the other."""
        end = time.monotonic() + seconds
        while time.monotonic() < end and not (stop.hurry() if leaving else stop.requested()):
            rclpy.spin_once(self, timeout_sec=0.05)



def replay(path: str | Path, rate: float = 1.0, topics: Sequence[str] | None = None,
           loop: bool = False, linger_s: float = 1.0, delay_s: float = 1.0,
           wait_for_subscribers: bool = False) -> ReplayStats:
    """Run a replay to its end (or until interrupted, with --loop). Raises RecordingError."""
    if not (rate >= 0.0 and rate < float("inf")):
        raise RecordingError(f"--rate {rate!r}: expected a finite number >= 0 (0: as fast as "
                             "possible)")
    Recording(path)  # fail early, before ROS starts, on a missing or foreign file
    lifecycle.init()
    stop.serving()
    player: Player | None = None
    try:
        player = Player(path, rate, topics)
        player.open_publishers(delay_s, wait_for_subscribers)
        while not stop.requested():
            player.play_once()
            if player.stats.messages == 0 and not stop.requested():
                raise RecordingError(f"{path}: no messages to replay"
                                     + (f" on {list(topics)}" if topics else ""))
            if not loop:
                break
        player.drain(linger_s)
    except ExternalShutdownException:
        pass
    finally:
        stats = player.stats if player is not None else ReplayStats()
        if player is not None:
            player.destroy_node()
        rclpy.try_shutdown()
    return stats
