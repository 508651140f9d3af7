"""Stop requests from SIGINT and SIGTERM, as flags that the spin loop polls.

The handlers never raise. Raising KeyboardInterrupt from a handler (what Python
and rclpy do by default) lands wherever the main thread happens to be: inside a
publish, inside the exit path that finalizes a recording, inside a second
handler's cleanup. Here the first signal asks the node to stop; every later
one only asks it to hurry (shorten the wait for acknowledgements), so no
sequence of signals, at any spacing, can cut the finalisation short.

This module imports nothing heavy, so the console entry points install the
handlers before numba, numpy or rclpy are loaded (gear_sim_ros/nodes/entry.py).

The signals are taken by a thread of their own (sigwait, with them blocked in every
other thread), not by a Python handler: a handler only runs when the main thread
next executes bytecode, and a kernel being loaded or compiled in C keeps it from
doing so for seconds (32 s on a loaded machine). Until the process declares that
it has something to finalise (``serving()``: an open recording, a spinning node), a
signal ends it at once with status 0, from that thread, whatever the main thread is
doing.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time
from types import FrameType

_SIGNALS = {signal.SIGINT, signal.SIGTERM}
_waiter: threading.Thread | None = None
_serving = False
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


def _wait_for_signals() -> None:
    while True:
        signum = signal.sigwait(_SIGNALS)
        if not _serving:  # imports, kernel loading or compiling, discovery: nothing to lose
            name = os.path.basename(sys.argv[0]) if sys.argv and sys.argv[0] else "node"
            sys.stderr.write(f"{name}: stopped during start-up ({signal.Signals(signum).name})\n")
            sys.stderr.flush()
            os._exit(0)
        _on_signal(signum, None)


def install(thread: bool = False) -> None:
    """Route SIGINT and SIGTERM to the stop flags (idempotent; keeps earlier requests).

    ``thread``: take them in a thread of their own (see above). Only for a process that
    has started no other thread yet (the console entry points, first thing), so that
    every thread started later (DDS, OpenBLAS, numba) inherits the blocked mask; a
    process that has (``gear_sim replay``) gets Python handlers instead."""
    global _waiter
    if _waiter is not None:
        return
    if not thread:
        signal.signal(signal.SIGINT, _on_signal)
        signal.signal(signal.SIGTERM, _on_signal)
        return
    signal.pthread_sigmask(signal.SIG_BLOCK, _SIGNALS)
    _waiter = threading.Thread(target=_wait_for_signals, name="stop-signals", daemon=True)
    _waiter.start()


def serving() -> None:
    """From now on a signal asks the loop to stop (and finalise) instead of ending the
    process at once."""
    global _serving
    _serving = True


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
