"""Clean start and stop for the package's nodes: SIGINT and SIGTERM end them with status 0.

rclpy's own SIGINT handler shuts the context down at once, so a callback that is
publishing at that moment fails with a traceback. The handlers here instead raise
KeyboardInterrupt in the main thread, spin returns, and the node is destroyed
before the context is shut down. Inside ``atomic()`` (a block published on all
topics, a message appended to a recording) the interrupt waits for the end.
"""

from __future__ import annotations

import signal
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType

import rclpy
from rclpy.signals import SignalHandlerOptions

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
