"""Stop requests from SIGINT and SIGTERM, as flags that the spin loop polls.

The handlers never raise. Raising KeyboardInterrupt from a handler (what Python
and rclpy do by default) lands wherever the main thread happens to be: inside a
publish, inside the exit path that finalizes a recording, inside a second
handler's cleanup. Here the first signal asks the node to stop; every later
one only asks it to hurry (shorten the wait for acknowledgements), so no
sequence of signals, at any spacing, can cut the finalisation short.

This module imports nothing heavy, so the console entry points install the
handlers before numba, numpy or rclpy are loaded (gear_sim_ros/nodes/entry.py).
"""

from __future__ import annotations

import signal
import time
from types import FrameType

_requested = False
_hurry = False
_count = 0
_first_at = 0.0


def _on_signal(signum: int, frame: FrameType | None) -> None:
    global _requested, _hurry, _count, _first_at
    _count += 1
    if _requested:
        _hurry = True
        return
    _requested = True
    _first_at = time.monotonic()


def install() -> None:
    """Route SIGINT and SIGTERM to the stop flags (idempotent; keeps earlier requests)."""
    signal.signal(signal.SIGINT, _on_signal)
    signal.signal(signal.SIGTERM, _on_signal)


def ignore_from_now() -> None:
    """For the last steps of a process whose work is done: Python resets its own handlers
    to the default while it finalizes, and a signal then would end the process with
    status 130. SIG_IGN is left alone by the interpreter's finalization."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)


def requested() -> bool:
    """True once SIGINT or SIGTERM has arrived."""
    return _requested


def hurry() -> bool:
    """True once a second signal has arrived: shorten waits, never skip finalisation."""
    return _hurry


def signals_received() -> int:
    return _count


def request() -> None:
    """Ask the loop to stop from inside the program (a fatal error in a callback)."""
    global _requested
    _requested = True


def reset() -> None:
    """Forget earlier requests (for a process that runs several loops, e.g. tests)."""
    global _requested, _hurry, _count
    _requested = _hurry = False
    _count = 0
