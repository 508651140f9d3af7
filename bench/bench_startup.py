"""Start-up: seconds from `gear_node` start to its first published block on gear/p.

    bash tools/bench.sh startup [--runs 3]

Four cases, each the median of --runs starts: the set-up's warm numba cache and an empty
one (cold: every kernel compiles), on a quiet machine and with one competing CPU-bound
process. The baseline, measured in the same run: a bare rclpy node that publishes one
message, started the same way (the floor of any Python ROS node here: interpreter, the
ROS wheels' re-exec, DDS discovery). Target, warm and quiet: 3 s or less.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

from benchutil import private_domain

BARE = """
import rclpy
from std_msgs.msg import Float64MultiArray
rclpy.init()
n = rclpy.create_node("bare")
p = n.create_publisher(Float64MultiArray, "gear/p", 10)
import time
while True:
    p.publish(Float64MultiArray()); rclpy.spin_once(n, timeout_sec=0.05)
"""


def first_block_s(cmd: list[str], env: dict[str, str]) -> float:
    """Wall seconds from starting ``cmd`` to the first gear/p message seen here."""
    import rclpy
    from std_msgs.msg import Float64MultiArray

    got: list[float] = []
    node = rclpy.create_node(f"startup_probe_{len(cmd)}_{time.monotonic_ns()}")
    node.create_subscription(Float64MultiArray, "gear/p", lambda _m: got.append(1.0), 10)
    start = time.monotonic()
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        while not got:
            rclpy.spin_once(node, timeout_sec=0.01)
            if time.monotonic() - start > 300:
                raise SystemExit("no first block within 300 s")
        return time.monotonic() - start
    finally:
        proc.terminate()
        proc.wait()
        node.destroy_node()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    private_domain(60)
    import rclpy

    rclpy.init()
    gear = ["gear_node"]   # on PATH after tools/env.sh
    warm_env = dict(os.environ)
    rows = []
    for loaded in (False, True):
        burner = (subprocess.Popen([sys.executable, "-c", "while True: pass"])
                  if loaded else None)
        try:
            bare = [first_block_s([sys.executable, "-c", BARE], warm_env)
                    for _ in range(args.runs)]
            warm = [first_block_s(gear, warm_env) for _ in range(args.runs)]
            cold = []
            for _ in range(args.runs):
                with tempfile.TemporaryDirectory() as cache:
                    cold.append(first_block_s(gear, {**warm_env, "NUMBA_CACHE_DIR": cache}))
        finally:
            if burner is not None:
                burner.kill()
        rows.append(("loaded" if loaded else "quiet", bare, warm, cold))
    rclpy.try_shutdown()
    print(f"{'machine':8} {'bare rclpy node':>16} {'gear_node warm':>15} {'gear_node cold':>15}"
          f"   (seconds to the first gear/p message, median of {args.runs})")
    for name, bare, warm, cold in rows:
        b, w, c = (statistics.median(x) for x in (bare, warm, cold))
        print(f"{name:8} {b:16.2f} {w:15.2f} {c:15.2f}   warm / bare {w / b:.2f}")
    print("target: gear_node warm, quiet <= 3 s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
