"""What the live benchmarks share: a private DDS domain, and the CPU time of a node process."""

from __future__ import annotations

import os

import psutil


def private_domain(base: int) -> None:
    """Localhost-only discovery on a domain of this run's own (unless one is set)."""
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    os.environ.setdefault("ROS_DOMAIN_ID", str(base + os.getpid() % 40))


def cpu_seconds(pid: int) -> float:
    """User + system CPU seconds of a process and its children (the venv's re-exec included)."""
    proc = psutil.Process(pid)
    total = 0.0
    for p in [proc, *proc.children(recursive=True)]:
        try:
            t = p.cpu_times()
            total += t.user + t.system
        except psutil.NoSuchProcess:
            pass
    return total
