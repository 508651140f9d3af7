"""Clean start and stop for the package's nodes: SIGINT and SIGTERM end them with status 0.

rclpy's own SIGINT handler shuts the context down at once, so a callback that is
publishing at that moment fails with a traceback. The handlers here instead raise
KeyboardInterrupt in the main thread, spin returns, and the node is destroyed
before the context is shut down. Inside ``atomic()`` (a block published on all
topics, a message appended to a recording) the interrupt waits for the end.
"""

from __future__ import annotations

import signal
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from types import FrameType
from typing import TypeVar

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.exceptions import InvalidParameterValueException
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.signals import SignalHandlerOptions

from gear_sim_ros.errors import GearSimError

N = TypeVar("N", bound=Node)

_depth = 0
_pending = False


def _interrupt(signum: int, frame: FrameType | None) -> None:
    global _pending
    if _depth > 0:
        _pending = True
        return
    raise KeyboardInterrupt


@contextmanager
def atomic() -> Iterator[None]:
    """Defer SIGINT/SIGTERM until the block is done, then raise KeyboardInterrupt."""
    global _depth, _pending
    _depth += 1
    try:
        yield
    finally:
        _depth -= 1
        if _depth == 0 and _pending:
            _pending = False
            raise KeyboardInterrupt


def init(args: list[str] | None = None) -> None:
    """rclpy.init without rclpy's signal handlers, and ours for SIGINT and SIGTERM."""
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    signal.signal(signal.SIGINT, _interrupt)
    signal.signal(signal.SIGTERM, _interrupt)


def run(make_node: Callable[[], N], name: str, args: list[str] | None = None,
        on_exit: Callable[[N], None] | None = None) -> int:
    """Init, spin until SIGINT/SIGTERM, clean up; 0 on a signal, 2 on a configuration error."""
    init(args)
    node: N | None = None
    try:
        node = make_node()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (GearSimError, InvalidParameterValueException) as exc:
        print(f"{name}: error: {exc}", file=sys.stderr)
        return 2
    finally:
        if node is not None:
            if on_exit is not None:
                on_exit(node)
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


def publish_status(node: Node, pub: Publisher, status: DiagnosticStatus,
                   values: dict[str, str]) -> None:
    """One status with its key/values on /diagnostics, stamped now."""
    status.values = [KeyValue(key=k, value=v) for k, v in values.items()]
    msg = DiagnosticArray(status=[status])
    msg.header.stamp = node.get_clock().now().to_msg()
    pub.publish(msg)
