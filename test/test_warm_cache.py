"""The first start after the set-up compiles nothing, and any start stops at once.

The set-up (tools/setup.sh) compiles every kernel the nodes and `gear_sim` commands run
into the nodes' numba cache and lists that cache's files (build/numba_warm.manifest).
This file runs last (by name): by then every node and command of the suite has run on
that cache, so a file beyond the list means that something compiled after the set-up.
"""

from __future__ import annotations

import shutil
import signal
import time
from pathlib import Path

import pytest
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray

from gear_sim_ros.nodes.gear_node import telemetry_qos

from conftest import NODE_NUMBA_CACHE_DIR, ROOT
from rosutil import NodeProcess, ros_node, spin_until

MANIFEST = ROOT / "build" / "numba_warm.manifest"


def cache_files(root: Path) -> set[str]:
    return {f"{p.relative_to(root)} {p.stat().st_size} {p.stat().st_mtime_ns}"
            for p in root.rglob("*") if p.is_file()}


def setup_cache(into: Path) -> set[str]:
    """A copy of what the set-up compiled (the manifest's files, times kept) at ``into``:
    the nodes run on it, so that what other tests' commands compile into the nodes' cache
    meanwhile (the suite runs on two workers) is not taken for this test's; returns its
    listing."""
    root = Path(NODE_NUMBA_CACHE_DIR)
    for line in set(MANIFEST.read_text().split("\n")) - {""}:
        rel = line.rsplit(" ", 2)[0]
        (into / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(root / rel, into / rel)
    return cache_files(into)


def test_first_sample_of_every_node_after_setup_compiles_nothing(tmp_path: Path) -> None:
    if not MANIFEST.exists():
        pytest.fail(f"{MANIFEST} is missing: run bash tools/setup.sh")
    graph = ros_node("test_warm_cache")
    node: Node = next(graph)
    got: dict[str, int] = {}
    for topic in ("/warm/gear/p", "/warm/gear/spectrum", "/warm/gear/indicators"):
        node.create_subscription(Float64MultiArray, topic,
                                 lambda _m, t=topic: got.__setitem__(t, got.get(t, 0) + 1),
                                 telemetry_qos(50.0))
    ns = ["--ros-args", "-r", "__ns:=/warm"]
    cache = tmp_path / "numba_cache"
    listed = setup_cache(cache)
    env = {"NUMBA_CACHE_DIR": str(cache)}
    try:
        with NodeProcess("gear_node", *ns, env=env) as gear, \
                NodeProcess("diagnostics_node", *ns, env=env) as dg, \
                NodeProcess("foxglove_node", *ns, "-p", "port:=0", env=env) as fox, \
                NodeProcess("recorder_node", "-o", str(tmp_path / "rec"), "-e", "/warm/.*",
                            "--warn-free-mb", "0", env=env) as rec:
            spin_until(node, lambda: len(got) == 3, 180,
                       "the first block, spectrum and indicators")
            for proc in (rec, fox, dg, gear):
                code, _, err = proc.stop()
                assert code == 0, err
    finally:
        next(graph, None)
    new = sorted(cache_files(cache) - listed)
    assert not new, ("kernels compiled after the set-up (so a first start compiles them; "
                     "apps/warmup.py must run them; after compiling by hand, "
                     "rm -rf build/numba_cache build/numba_warm.manifest and rerun "
                     f"tools/setup.sh): {new}")


@pytest.mark.parametrize("name", ["gear_node", "diagnostics_node"])
def test_sigint_while_kernels_compile_stops_the_node_at_once(name: str,
                                                             tmp_path: Path) -> None:
    env_cache = tmp_path / "cold_cache"   # nothing compiled: the start compiles for seconds
    with NodeProcess(name, "--ros-args", "-r", "__ns:=/cold", env={
            "NUMBA_CACHE_DIR": str(env_cache)}) as proc:
        time.sleep(2.5)   # imports done (about 1.5 s), compiling
        assert proc.alive()
        sent = time.monotonic()
        proc.proc.send_signal(signal.SIGINT)
        code, _, err = proc.stop(None, timeout=20)
        took = time.monotonic() - sent
    assert code == 0 and "Traceback" not in err, err
    # A bound on responsiveness, not a speed figure: before, the stop waited for the
    # compile to end (10 s quiet, 30 s loaded).
    assert took < 5.0, f"{name} took {took:.1f} s to stop after SIGINT during its start"
