"""A warm `gear_sim` for the tests: imports the installed command once, then forks a child
per command line it is sent.

The suite runs `gear_sim` some 140 times; each run spent about 2 s of CPU importing numpy,
scipy, numba and matplotlib before doing anything, half the suite's CPU. A forked child is
still its own process, of the installed copy, with its own cwd, environment, stdin
(/dev/null), stdout and stderr (files), exit code and interpreter shutdown (sys.exit: atexit
handlers run, as at the end of the console script); only the imports are shared.

Protocol, a line each way: the tests write a JSON request {"argv", "cwd", "env", "stdout",
"stderr"}; this answers "pid N", then "exit CODE" (negative: killed by that signal). It
answers "ready" once the imports are done, or "unsafe" if they left a thread running (a
fork copies only the forking thread) and exits: conftest then runs plain subprocesses.
"""

from __future__ import annotations

import json
import os
import re
import sys
import threading
from collections.abc import Callable
from importlib.metadata import distribution
from typing import Any

# What the commands would import anyway (gear_sim's own imports, and the Agg backend that
# every figure command selects before pyplot).
PRELOAD = ("gear_sim_ros.apps.report", "gear_sim_ros.apps.diagnose",
           "gear_sim_ros.apps.envelope_report", "gear_sim_ros.apps.importer")


def entry_point(name: str) -> Callable[[], Any]:
    """The function of the console script ``name`` (gear_sim), found as the installed
    script finds it."""
    return next(ep for ep in distribution("gear-sim-ros").entry_points
                if ep.group == "console_scripts" and ep.name == name).load()


def child(main: Callable[[], Any], request: dict[str, Any]) -> None:
    os.chdir(request["cwd"])
    os.environ.clear()
    os.environ.update(request["env"])
    null = os.open(os.devnull, os.O_RDONLY)
    os.dup2(null, 0)
    os.close(null)
    for fd, path in ((1, request["stdout"]), (2, request["stderr"])):
        out = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        os.dup2(out, fd)
        os.close(out)
    sys.argv = [re.sub(r"(-script\.pyw?|\.exe)?$", "", request["argv"][0]), *request["argv"][1:]]
    sys.exit(main())       # propagates out of serve(): the interpreter's own exit


def serve(name: str) -> None:
    main = entry_point(name)
    import importlib

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot

    for name in PRELOAD:
        importlib.import_module(name)
    if threading.active_count() != 1:
        print("unsafe", flush=True)
        return
    print("ready", flush=True)
    while line := sys.stdin.readline():
        request = json.loads(line)
        sys.stdout.flush()
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:
            child(main, request)
        print(f"pid {pid}", flush=True)
        _, status = os.waitpid(pid, 0)
        print(f"exit {os.waitstatus_to_exitcode(status)}", flush=True)


if __name__ == "__main__":
    serve(sys.argv[1])
