"""Sweep throughput: 1000 points of 500 tau each, serial against parallel on this machine.

Run: bash tools/bench.sh sweep          (about a minute; --points to change)

Independent mode (every point from rest), so the parallel run has as many
tasks as it wants; continuation mode is two chains (up and down) and scales to
two workers at most. Same points, same results; the wall-clock ratio is the figure.
"""

from __future__ import annotations

import argparse
import os
import time

from gear_sim_ros.apps.sweep import SweepSpec, run_sweep


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=1000)
    args = ap.parse_args()
    step = (1.3 - 0.2) / (args.points - 1)
    sweep = SweepSpec.parse(f"omega_h=0.2:{1.3 + step / 2}:{step}", {"ra1": 1.6, "ra2": 1.6},
                            500.0, 300.0)
    jobs = os.cpu_count() or 1
    run_sweep(SweepSpec.parse("omega_h=0.5:0.5:0.1", {}, 10.0, 1.0), jobs=1)  # compile/cache
    t0 = time.perf_counter()
    serial = run_sweep(sweep, "independent", jobs=1)
    t_serial = time.perf_counter() - t0
    t0 = time.perf_counter()
    parallel = run_sweep(sweep, "independent", jobs=jobs)
    t_par = time.perf_counter() - t0
    assert serial.points == parallel.points, "results differ between serial and parallel"
    print(f"{len(sweep.values)} points x 500 tau (independent mode):")
    print(f"  serial             {t_serial:7.2f} s")
    print(f"  parallel, {jobs} jobs  {t_par:7.2f} s")
    print(f"  speed-up           {t_serial / t_par:7.2f}x   (target >= 1.8x on 2 cores); "
          "identical results")


if __name__ == "__main__":
    main()
