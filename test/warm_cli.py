"""Run `gear_sim` command lines in children forked from a warm process (cli_zygote.py).

One zygote serves one command at a time; concurrent callers (a thread pool) get a zygote
each. GEAR_SIM_TEST_FORK=0 runs every command as a plain subprocess instead.
"""

from __future__ import annotations

import atexit
import io
import json
import os
import select
import shutil
import signal
import subprocess
import tempfile
import threading
import time
import warnings
from pathlib import Path

HERE = Path(__file__).resolve().parent
# Set by pytest for each test phase: a child gets it, but it does not make a new zygote.
_PER_TEST = ("PYTEST_CURRENT_TEST",)


def _python_of(script: str) -> str:
    """The interpreter a console script's shebang names."""
    with open(script, encoding="utf-8") as fh:
        first = fh.readline()
    return first[2:].strip() if first.startswith("#!") else "python3"


def _settled(env: dict[str, str]) -> dict[str, str]:
    return {k: v for k, v in env.items() if k not in _PER_TEST}


class Zygote:
    """One warm process; call() runs a command line in a fork of it."""

    def __init__(self, script: str, env: dict[str, str]) -> None:
        self.script, self.env = script, _settled(env)
        self.tmp = Path(tempfile.mkdtemp(prefix="gear_sim_zygote_"))
        self.log = open(self.tmp / "zygote.err", "wb")
        self.proc = subprocess.Popen([_python_of(script), str(HERE / "cli_zygote.py"),
                                      Path(script).name],
                                     env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=self.log,
                                     text=True, bufsize=1)
        try:
            self.usable = self._line(None) == "ready"
        except RuntimeError as exc:
            warnings.warn(str(exc), stacklevel=2)
            self.usable = False

    def _line(self, deadline: float | None) -> str:
        assert self.proc.stdout is not None
        if deadline is not None:
            ready, _, _ = select.select([self.proc.stdout], [], [],
                                        max(0.0, deadline - time.monotonic()))
            if not ready:
                raise TimeoutError
        line = self.proc.stdout.readline().strip()
        if not line:
            raise RuntimeError("the warm gear_sim exited: "
                               + (self.tmp / "zygote.err").read_text(errors="replace"))
        return line

    def call(self, argv: list[str], cwd: Path | None, env: dict[str, str],
             timeout: float) -> subprocess.CompletedProcess[str]:
        assert self.proc.stdin is not None
        out, err = self.tmp / "stdout", self.tmp / "stderr"
        request = {"argv": argv, "cwd": str(cwd or Path.cwd()), "env": env,
                   "stdout": str(out), "stderr": str(err)}
        self.proc.stdin.write(json.dumps(request) + "\n")
        self.proc.stdin.flush()
        pid = int(self._line(None).split()[1])
        try:
            code = int(self._line(time.monotonic() + timeout).split()[1])
        except TimeoutError:
            os.kill(pid, signal.SIGKILL)
            self._line(None)
            raise subprocess.TimeoutExpired(argv, timeout, _text(out), _text(err)) from None
        return subprocess.CompletedProcess(argv, code, _text(out), _text(err))

    def close(self) -> None:
        if self.proc.stdin is not None:
            self.proc.stdin.close()
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        self.log.close()
        shutil.rmtree(self.tmp, ignore_errors=True)


def _text(path: Path) -> str:
    """A file read as subprocess.run(text=True) reads a pipe: universal newlines."""
    return io.TextIOWrapper(io.BytesIO(path.read_bytes()), encoding="utf-8").read()


_idle: list[Zygote] = []
_lock = threading.Lock()
_broken = False


def run(script: str, args: tuple[str, ...], cwd: Path | None, env: dict[str, str],
        timeout: float) -> subprocess.CompletedProcess[str]:
    """``script args`` as subprocess.run(capture_output=True, text=True) would run it."""
    global _broken
    argv = [script, *args]
    if os.environ.get("GEAR_SIM_TEST_FORK", "1") == "0" or _broken:
        return subprocess.run(argv, capture_output=True, text=True, cwd=cwd, timeout=timeout,
                              env=env, check=False)
    settled = _settled(env)
    with _lock:
        zygote = next((z for z in _idle if z.script == script and z.env == settled), None)
        if zygote is not None:
            _idle.remove(zygote)
    if zygote is None:
        zygote = Zygote(script, env)
        if not zygote.usable:
            zygote.close()
            _broken = True
            return run(script, args, cwd, env, timeout)
    try:
        result = zygote.call(argv, cwd, env, timeout)
    except BaseException:
        zygote.close()
        raise
    with _lock:
        _idle.append(zygote)
    return result


@atexit.register
def _close_all() -> None:
    with _lock:
        for zygote in _idle:
            zygote.close()
        _idle.clear()
