"""foxglove_node: a Foxglove WebSocket server for the package's topics, bytes as received.

    ros2 run gear_sim_ros foxglove_node                     # ws://127.0.0.1:8765
    ros2 run gear_sim_ros foxglove_node --ros-args -p port:=0 -p topic_pattern:='/box[0-9]+/.*'

Built on the Foxglove SDK (foxglove-sdk). It advertises the package's topics of its
namespace, the ``topics`` named and every topic matching ``topic_pattern``, each with its
ros2msg schema, and forwards their CDR bytes untouched. A ROS topic is subscribed only
while at least one client subscribes to its channel (the server's listener reports
subscriptions on its own thread; the node takes them up on its executor, woken by a
guard condition). /clock is the server's time, and the log time of every forwarded
message (0 before the first /clock arrives; the wall clock if nothing publishes /clock).
The parameter capability serves gear_node's parameters (nodes/foxglove_params.py); a
refused set comes back as an error status with the node's reason.

The server speaks the foxglove.sdk.v1 WebSocket subprotocol (current Foxglove and
Lichtblick); a client offering only foxglove.websocket.v1 is refused (HTTP 400).
"""

from __future__ import annotations

import queue
import re
import sys
import time
from dataclasses import dataclass, field
from typing import Any

import foxglove
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from foxglove import Channel, Schema
from foxglove.websocket import Capability, ChannelView, Client, ServerListener, StatusLevel
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from gear_sim_ros.errors import GearSimError, RecordingError
from gear_sim_ros.io.bag_writer import message_definition
from gear_sim_ros.model.schema import NODE_SCOPES, SCHEMA, ParamValue, Scope
from gear_sim_ros.nodes import lifecycle
from gear_sim_ros.nodes.foxglove_params import ParameterProxy, ProxyError
from gear_sim_ros.nodes.ros_params import declare_schema, validate_update
from gear_sim_ros.nodes.topics import (
    DEFAULT_TOPICS,
    is_latched,
    known_type,
    matching_qos,
    message_class,
    queued,
    raw_subscription,
)

NODE_NAME = "foxglove_node"
SCOPES: set[Scope] = set(NODE_SCOPES[NODE_NAME])
SUBPROTOCOL = "foxglove.sdk.v1"
SERVING = "Foxglove WebSocket server on"   # starts the log line that gives the port
DISCOVERY_S = 1.0


@dataclass
class Forwarded:
    """One ROS topic, its Foxglove channel, and who is watching it."""

    topic: str
    msgtype: str
    channel: Channel
    clients: set[int] = field(default_factory=set)
    subscription: Any = None
    count: int = 0


class _Listener(ServerListener):
    """The server's callbacks, on the server's thread: queue for the node, or ask the proxy."""

    def __init__(self, node: FoxgloveNode) -> None:
        self.node = node

    def on_subscribe(self, client: Client, channel: ChannelView) -> None:
        self.node.request(("subscribe", client.id, channel.id))

    def on_unsubscribe(self, client: Client, channel: ChannelView) -> None:
        self.node.request(("unsubscribe", client.id, channel.id))

    def on_get_parameters(self, client: Client, param_names: list[str],
                          request_id: str | None = None) -> list[foxglove.Parameter]:
        try:
            return self.node.params.get(param_names)
        except ProxyError as exc:
            self.node.status(f"client {client.id}: {exc}")
            return []
        except Exception as exc:  # a malformed request must not escape into the server
            self.node.status(f"client {client.id}: getParameters not served: {exc!r}"[:300])
            return []

    def on_set_parameters(self, client: Client, parameters: list[foxglove.Parameter],
                          request_id: str | None = None) -> list[foxglove.Parameter]:
        try:
            values, refusals = self.node.params.set(parameters)
        except ProxyError as exc:
            self.node.status(f"client {client.id}: {exc}")
            return []
        except Exception as exc:  # a malformed request must not escape into the server
            self.node.status(f"client {client.id}: setParameters not served: {exc!r}"[:300])
            return []
        for text in refusals:
            self.node.status(f"client {client.id}: {text}")
        return values

    def on_parameters_subscribe(self, param_names: list[str]) -> None:
        self.node.params.subscribed.update(param_names)

    def on_parameters_unsubscribe(self, param_names: list[str]) -> None:
        self.node.params.subscribed.difference_update(param_names)


class FoxgloveNode(Node):
    """Advertises topics as they appear; subscribes to each while a client watches it."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME, allow_undeclared_parameters=True)
        self.values: dict[str, ParamValue] = declare_schema(
            self, [s for s in SCHEMA if s.scope in SCOPES])
        self.add_on_set_parameters_callback(lambda ps: validate_update(self, ps, SCOPES)[0])
        names = [*DEFAULT_TOPICS, *(t.strip() for t in str(self.values["topics"]).split(",")
                                    if t.strip())]
        self.wanted = {self.resolve_topic_name(t) for t in names}
        try:
            pattern = str(self.values["topic_pattern"])
            self.pattern = re.compile(pattern) if pattern else None
        except re.error as exc:
            raise GearSimError(f"parameter 'topic_pattern' = {pattern!r}: not a regular "
                               f"expression ({exc})") from None
        self.forwarded: dict[str, Forwarded] = {}
        self.by_channel: dict[int, Forwarded] = {}
        self._requests: queue.SimpleQueue[tuple[str, int, int]] = queue.SimpleQueue()
        self._wake = self.create_guard_condition(self._take_requests)
        self.sim_ns: int | None = None
        remote = self.resolve_topic_name(str(self.values["parameter_node"]))
        self.params = ParameterProxy(self, remote, self._publish_parameters)
        address, port = str(self.values["address"]), int(self.values["port"])
        try:
            self.server = foxglove.start_server(
                name="gear_sim_ros", host=address, port=port,
                capabilities=[Capability.Time, Capability.Parameters],
                server_listener=_Listener(self), supported_encodings=["cdr"])
        except RuntimeError as exc:
            raise GearSimError(f"cannot start the Foxglove server on {address}:{port}: "
                               f"{exc}") from None
        self.create_subscription(Clock, "/clock", self._on_clock,
                                 QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT))
        for topic in sorted(self.wanted):
            msgtype = known_type(topic)
            if msgtype is not None:
                self._advertise(topic, msgtype)
        lifecycle.wall_timer(self, DISCOVERY_S, self._discover)
        self._discover()
        self.url = f"ws://{address}:{self.server.port}"
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self._diag_last = (time.monotonic(), 0)
        lifecycle.wall_timer(self, 1.0, self._publish_diagnostics)
        self.get_logger().info(
            f"{SERVING} ws://{address}:{self.server.port} (subprotocol "
            f"{SUBPROTOCOL}), {len(self.forwarded)} topics advertised; parameters of {remote}")

    # Channels.
    def _wants(self, topic: str) -> bool:
        return topic in self.wanted or bool(self.pattern and self.pattern.fullmatch(topic))

    def _discover(self) -> None:
        for topic, types in self.get_topic_names_and_types():
            if topic not in self.forwarded and self._wants(topic) and len(types) == 1:
                self._advertise(topic, types[0])

    def _advertise(self, topic: str, msgtype: str) -> None:
        try:
            text, _ = message_definition(msgtype)
            message_class(msgtype)
        except (RecordingError, ImportError, AttributeError, ValueError) as exc:
            self.get_logger().warning(f"not forwarding {topic} ({msgtype}): {exc}")
            return
        channel = Channel(topic, message_encoding="cdr",
                          schema=Schema(name=msgtype, encoding="ros2msg", data=text.encode()))
        fwd = Forwarded(topic, msgtype, channel)
        self.forwarded[topic] = fwd
        self.by_channel[channel.id()] = fwd

    # Subscriptions, taken up on the executor's thread.
    def request(self, item: tuple[str, int, int]) -> None:
        self._requests.put(item)
        self._wake.trigger()

    def _take_requests(self) -> None:
        while True:
            try:
                action, client, channel_id = self._requests.get_nowait()
            except queue.Empty:
                return
            fwd = self.by_channel.get(channel_id)
            if fwd is None:
                continue
            if action == "subscribe":
                fwd.clients.add(client)
            else:
                fwd.clients.discard(client)
            if fwd.clients and fwd.subscription is None:
                self._subscribe(fwd)
            elif not fwd.clients and fwd.subscription is not None:
                self.destroy_subscription(fwd.subscription)
                fwd.subscription = None
                self.get_logger().info(f"no client watches {fwd.topic}: unsubscribed")

    def _subscribe(self, fwd: Forwarded) -> None:
        assumed = None
        if not self.get_publishers_info_by_topic(fwd.topic):
            assumed = (True, is_latched(fwd.topic))
        qos, _ = matching_qos(self, fwd.topic, assumed)
        fwd.subscription = raw_subscription(self, fwd.msgtype, fwd.topic, self._forward(fwd),
                                            qos)
        self.get_logger().info(f"a client watches {fwd.topic}: subscribed [{fwd.msgtype}]")

    def _forward(self, fwd: Forwarded) -> Any:
        log = fwd.channel.log

        def cb(data: bytes) -> None:
            log(data, log_time=self._log_time())
            fwd.count += 1
            self._drain()
        return cb

    def _drain(self) -> None:
        """Forward every message already queued on any watched topic (topics.queued)."""
        log_time = self._log_time()
        for fwd in self.forwarded.values():
            if fwd.subscription is not None:
                taken = queued(fwd.subscription)
                for data, _ in taken:
                    fwd.channel.log(data, log_time=log_time)
                fwd.count += len(taken)

    def _log_time(self) -> int:
        """Simulation time (the last /clock); 0 until the first /clock of an existing
        publisher arrives, so a client never sees wall-clock times followed by simulation
        times; wall-clock time when nothing publishes /clock."""
        if self.sim_ns is not None:
            return self.sim_ns
        return 0 if self.count_publishers("/clock") > 0 else time.time_ns()

    # Time and parameters.
    def _on_clock(self, msg: Clock) -> None:
        self.sim_ns = msg.clock.sec * 1_000_000_000 + msg.clock.nanosec
        self.server.broadcast_time(self.sim_ns)

    def _publish_parameters(self, params: list[foxglove.Parameter]) -> None:
        self.server.publish_parameter_values(params)

    def status(self, text: str) -> None:
        """An error status (Foxglove shows it in its problems list). foxglove-sdk 0.30 has
        no status for one client, so it goes to every client, naming the one that asked;
        the callers keep it short (a refused value is quoted by a prefix)."""
        self.get_logger().warning(text)
        self.server.publish_status(text, StatusLevel.Error)

    def _publish_diagnostics(self) -> None:
        """`foxglove_node: server` on /diagnostics: where it listens, who watches what."""
        now, total = time.monotonic(), sum(f.count for f in self.forwarded.values())
        rate = (total - self._diag_last[1]) / max(now - self._diag_last[0], 1e-9)
        self._diag_last = (now, total)
        watched = sorted(f.topic for f in self.forwarded.values() if f.subscription is not None)
        clients = {c for f in self.forwarded.values() for c in f.clients}
        status = DiagnosticStatus(name=f"{self.get_fully_qualified_name()}: server",
                                  hardware_id=self.get_fully_qualified_name(),
                                  level=DiagnosticStatus.OK, message=f"serving {self.url}")
        lifecycle.publish_status(self, self.diag_pub, status, {
            "url": self.url, "subprotocol": SUBPROTOCOL,
            "channels_advertised": str(len(self.forwarded)),
            "subscribing_clients": str(len(clients)),
            "watched_topics": ",".join(watched),
            "messages_forwarded": str(total), "messages_per_s": f"{rate:.1f}"})

    def stop(self) -> None:
        self.server.stop()


def serving_port(line: str) -> int | None:
    """The port in foxglove_node's start-up log line, None for any other line (for the demo,
    the tests and the bench, which start it with port:=0)."""
    found = re.search(rf"{SERVING} ws://[^:]+:(\d+)", line)
    return int(found.group(1)) if found else None


def _on_exit(node: FoxgloveNode) -> None:
    node.stop()
    total = sum(f.count for f in node.forwarded.values())
    print(f"foxglove_node: forwarded {total} messages", file=sys.stderr)


def main(args: list[str] | None = None) -> int:
    return lifecycle.run(FoxgloveNode, NODE_NAME, args, _on_exit)


if __name__ == "__main__":
    sys.exit(main())
