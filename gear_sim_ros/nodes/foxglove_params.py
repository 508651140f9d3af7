"""Foxglove's parameter capability, served by another node's ROS parameters.

Names on the Foxglove side are '<node>.<parameter>' (/gear_node.ra1), as foxglove_bridge
names them. Gets and sets go through the node's own parameter services, so its
validation applies and a refusal comes back with the node's reason, as with
`ros2 param set`; changes made by anyone reach subscribed clients from /parameter_events.

The server calls ``get`` and ``set`` on its own thread; they wait (at most TIMEOUT_S) for
the service replies, which the node's executor delivers on the main thread.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

import foxglove
from rcl_interfaces.msg import ParameterEvent, ParameterType, ParameterValue
from rclpy.node import Node
from rclpy.parameter import Parameter, parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient
from rclpy.task import Future

TIMEOUT_S = 3.0
DISCOVERY_S = 2.0   # how long a request waits for the remote's parameter services
MAX_NAMES = 1000    # parameters one request may name (the node has about 150)
QUOTE_CHARS = 80    # how much of a refused value a refusal quotes
ALLOWED = ("a bool, an integer, a float, a string, or a flat list of one of them "
           "(byte_array values are not taken)")


def quote(value: Any) -> str:
    """A short, safe rendering of a client's value for a refusal or a log line."""
    text = repr(value)
    if len(text) <= QUOTE_CHARS:
        return text
    return f"{text[:QUOTE_CHARS]}... ({len(text)} characters)"


def _check_value(name: str, value: Any) -> None:
    """ProxyError naming the parameter unless ``value`` is one ROS can hold."""
    scalar = (bool, int, float, str)
    if isinstance(value, scalar):
        return
    if isinstance(value, list) and value and all(isinstance(v, scalar) for v in value):
        kinds = {bool if isinstance(v, bool) else (float if isinstance(v, (int, float)) and
                 not isinstance(v, bool) else type(v)) for v in value}
        if len(kinds) == 1:
            return
    raise ProxyError(f"{name} = {quote(value)}: not a ROS parameter value; allowed: {ALLOWED}")


class ProxyError(Exception):
    """A request the proxy could not serve; the text says why."""


def to_foxglove(name: str, value: ParameterValue) -> foxglove.Parameter | None:
    """A ROS parameter value as Foxglove's; None for a parameter that is not set."""
    if value.type == ParameterType.PARAMETER_NOT_SET:
        return None
    native = parameter_value_to_python(value)
    if value.type == ParameterType.PARAMETER_DOUBLE:
        return foxglove.Parameter(name, value=float(native), type=foxglove.ParameterType.Float64)
    if value.type == ParameterType.PARAMETER_DOUBLE_ARRAY:
        return foxglove.Parameter(name, value=[float(v) for v in native],
                                  type=foxglove.ParameterType.Float64Array)
    if value.type == ParameterType.PARAMETER_BYTE_ARRAY:
        return foxglove.Parameter(name, value=bytes(native), type=foxglove.ParameterType.ByteArray)
    if isinstance(native, (list, tuple)) or hasattr(native, "tolist"):
        native = list(native)
    return foxglove.Parameter(name, value=native)


def to_ros(name: str, value: Any, current: int | None) -> Parameter:
    """Foxglove's value as a ROS parameter of the type the node has (``current``): a whole
    number typed into a double parameter is that double, as `ros2 param set` takes it."""
    if current == ParameterType.PARAMETER_DOUBLE and isinstance(value, int) and not isinstance(
            value, bool):
        value = float(value)
    if current == ParameterType.PARAMETER_DOUBLE_ARRAY and isinstance(value, list):
        value = [float(v) for v in value]
    return Parameter(name, value=value)


def _wait(future: Future, what: str) -> Any:
    done = threading.Event()
    future.add_done_callback(lambda _: done.set())
    if not done.wait(TIMEOUT_S) or future.result() is None:
        raise ProxyError(f"{what}: no reply within {TIMEOUT_S:g} s")
    return future.result()


class ParameterProxy:
    """One remote node's parameters under the names '<fqn>.<name>'."""

    def __init__(self, node: Node, remote: str,
                 publish: Callable[[list[foxglove.Parameter]], None]) -> None:
        self.node = node
        self.remote = remote                      # fully qualified, e.g. /gear_node
        self.client = AsyncParameterClient(node, remote)
        self.types: dict[str, int] = {}
        self.subscribed: set[str] = set()
        self._publish = publish
        node.create_subscription(ParameterEvent, "/parameter_events", self._on_event, 100)

    def foxglove_name(self, name: str) -> str:
        return f"{self.remote}.{name}"

    def ros_name(self, name: str) -> str:
        prefix = f"{self.remote}."
        if not name.startswith(prefix):
            raise ProxyError(f"parameter '{name}': this server has the parameters of "
                             f"{self.remote} only, named '{prefix}<parameter>'")
        return name[len(prefix):]

    def _available(self) -> None:
        # A node's parameter services are discovered after its topics: a Parameters panel
        # that asks the moment the node's data arrives found them missing (seen in the
        # suite right after a fresh install). So a moment's wait before "not running".
        if not self.client.wait_for_services(timeout_sec=DISCOVERY_S):
            raise ProxyError(f"{self.remote} is not running (its parameter services are not "
                             "available)")

    def get(self, names: list[str]) -> list[foxglove.Parameter]:
        """The values of ``names`` (Foxglove names; all parameters if empty)."""
        if len(names) > MAX_NAMES:
            raise ProxyError(f"a request for {len(names)} parameters: at most {MAX_NAMES} "
                             "in one request (an empty list asks for all of them)")
        self._available()
        if names:
            ros_names = [self.ros_name(n) for n in names]
        else:
            listed = _wait(self.client.list_parameters(), f"listing {self.remote}'s parameters")
            ros_names = sorted(listed.result.names)
        reply = _wait(self.client.get_parameters(ros_names),
                      f"getting {self.remote}'s parameters")
        out = []
        for name, value in zip(ros_names, reply.values, strict=True):
            self.types[name] = int(value.type)
            param = to_foxglove(self.foxglove_name(name), value)
            if param is not None:
                out.append(param)
        return out

    def set(self, params: list[foxglove.Parameter]) -> tuple[list[foxglove.Parameter],
                                                              list[str]]:
        """Set ``params`` on the node in one request (each is accepted or refused on its own,
        as `ros2 param set` does); (their values after it, the refusals)."""
        if len(params) > MAX_NAMES:
            raise ProxyError(f"a request setting {len(params)} parameters: at most "
                             f"{MAX_NAMES} in one request")
        self._available()
        refusals: list[str] = []
        named: list[tuple[foxglove.Parameter, str]] = []
        for param in params:
            try:
                name = self.ros_name(param.name)
                if param.type == foxglove.ParameterType.ByteArray:
                    raise ProxyError(f"{param.name}: a byte_array value; allowed: {ALLOWED}")
                _check_value(param.name, param.get_value())
                named.append((param, name))
            except ProxyError as exc:
                refusals.append(str(exc))
        if not named:
            return [], refusals
        if any(name not in self.types for _, name in named):
            self.get([p.name for p, _ in named])
        ros = [to_ros(name, p.get_value(), self.types.get(name)) for p, name in named]
        reply = _wait(self.client.set_parameters(ros), "setting " + ", ".join(
            p.name for p, _ in named))
        for (param, _), result in zip(named, reply.results, strict=True):
            if not result.successful:
                reason = result.reason if len(result.reason) <= 400 else (
                    result.reason[:400] + "...")
                refusals.append(f"{param.name} = {quote(param.get_value())} refused by "
                                f"{self.remote}: {reason}")
        return self.get([p.name for p, _ in named]), refusals

    def _on_event(self, event: ParameterEvent) -> None:
        """Changes made by anyone (ros2 param set, a scenario) reach subscribed clients."""
        if event.node != self.remote:
            return
        changed = []
        for p in [*event.new_parameters, *event.changed_parameters]:
            self.types[p.name] = int(p.value.type)
            name = self.foxglove_name(p.name)
            param = to_foxglove(name, p.value)
            if param is not None and name in self.subscribed:
                changed.append(param)
        if changed:
            self._publish(changed)
