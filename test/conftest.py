"""Shared fixtures: the installed package's environment and a private DDS domain per run."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest
import warm_cli

ROOT = Path(__file__).resolve().parents[1]
# The nodes and commands run the installed copy, with the kernels the set-up compiled
# into NUMBA_CACHE_DIR (build/numba_cache). This process imports the source tree's copy:
# its kernels go to a cache of their own, so that the nodes' cache holds only what the
# set-up and the installed copy wrote (test_warm_cache.py reads it). Set before numba
# is imported by any test module.
# (Kept in GEAR_SIM_NODE_NUMBA_CACHE_DIR too: pytest-xdist's workers inherit the controller's
# environment, NUMBA_CACHE_DIR already pointed at the pytest cache.)
NODE_NUMBA_CACHE_DIR = os.environ.get("GEAR_SIM_NODE_NUMBA_CACHE_DIR") or os.environ.get(
    "NUMBA_CACHE_DIR", str(ROOT / "build" / "numba_cache"))
os.environ["GEAR_SIM_NODE_NUMBA_CACHE_DIR"] = NODE_NUMBA_CACHE_DIR
os.environ["NUMBA_CACHE_DIR"] = str(ROOT / "build" / "numba_cache_pytest")


def ros_env(domain: int | None = None) -> dict[str, str]:
    """Environment for a node subprocess: localhost-only discovery on this run's domain."""
    env = dict(os.environ)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["ROS_DOMAIN_ID"] = str(domain if domain is not None else domain_id())
    env["PYTHONUNBUFFERED"] = "1"
    env["NUMBA_CACHE_DIR"] = NODE_NUMBA_CACHE_DIR
    return env


def domain_id() -> int:
    """A domain id of this test run's own (0-101), stable within the run."""
    fixed = os.environ.get("GEAR_SIM_TEST_DOMAIN_ID")
    if fixed:
        return int(fixed)
    return _own_domain()


def _own_domain() -> int:
    """This process's domain: under pytest-xdist, the run's block of four and this worker's
    place in it (gw0 → +0, gw1 → +1, ...), so that two workers' nodes never meet."""
    worker = os.environ.get("PYTEST_XDIST_WORKER", "")
    if worker.startswith("gw"):
        return 1 + ((os.getppid() % 25) * 4 + int(worker[2:]) % 4) % 100
    return 1 + os.getpid() % 100


def executable(name: str) -> str:
    """Path of an installed console script (install/gear_sim_ros/lib/gear_sim_ros/NAME)."""
    found = ROOT / "install" / "gear_sim_ros" / "lib" / "gear_sim_ros" / name
    if found.exists():
        return str(found)
    which = shutil.which(name)
    if which is None:
        pytest.fail(f"{name} is not installed; run tools/setup.sh")
    return which


def run_cli(*args: str, cwd: Path | None = None,
            timeout: float = 300) -> subprocess.CompletedProcess[str]:
    """Run the installed `gear_sim` with ``args``, as its own process (forked from a warm
    one that has done the imports: warm_cli.py)."""
    return warm_cli.run(executable("gear_sim"), args, cwd, ros_env(), timeout)


@pytest.fixture(scope="session", autouse=True)
def _domain_env() -> None:
    os.environ.setdefault("GEAR_SIM_TEST_DOMAIN_ID", str(_own_domain()))
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    os.environ["ROS_DOMAIN_ID"] = os.environ["GEAR_SIM_TEST_DOMAIN_ID"]


__all__ = ["NODE_NUMBA_CACHE_DIR", "ROOT", "domain_id", "executable", "ros_env", "run_cli"]
