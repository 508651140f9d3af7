"""Data sets: units per minute and samples per second on 1 and 2 local workers, against
what this machine's two cores give the same work, and a worker's peak memory.

Run: bash tools/bench.sh dataset            (about 3 minutes; --units, --seconds)

A population of the default physical gearbox with build scatter and a crack history
(SPEC below), written by `gear_sim dataset` exactly as a user runs it, --jobs 1 then
--jobs 2, into fresh directories (target: speed-up >= 1.8x).

Baseline, measured in the same run: the machine's own scaling for this work. Unit 0's
scenario stepped by the bare integrator (no files, no indicators), in one process
alone and then in two processes at once; 2 x t_alone / t_pair is the most two
workers can give on these cores (2.0 if they never slow each other). The units' own
times inside the workers give the same ceiling for the run itself (these VMs' noise
moves within minutes). The data set's speed-up over the ceiling is the share the
orchestration keeps.

Memory: one unit of 5 s and one of 20 s, each alone in its own process
(`gear_sim dataset --unit 0`), peak RSS (target: constant in the unit's length).
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
GEAR_SIM = ROOT / "install" / "gear_sim_ros" / "lib" / "gear_sim_ros" / "gear_sim"
SPEC = """units: {units}
seed: 11
duration_s: {seconds}
parameters:
  input_speed_rpm: {{uniform: [2500, 3500]}}
  ra1: {{normal: [0.8, 0.1]}}
  ra2: {{normal: [0.8, 0.1]}}
  zeta: {{uniform: [0.06, 0.12]}}
  mesh_stiffness_n_per_m: {{normal: [3.8e+8, 1.0e+7]}}
faults:
  - {{fault: crack1, probability: 0.5, tooth: {{integer: [0, 15]}},
     onset_s: {{uniform: [0.5, 2.0]}}, initial: {{uniform: [0.02, 0.05]}},
     rate_per_s: {{uniform: [0.0, 0.05]}}}}
"""


BARE = """
import sys, time
from gear_sim_ros.model.population import Population
from gear_sim_ros.model.runner import GearboxRun
pop = Population.load(sys.argv[1])
box = GearboxRun(None, pop.scenario(0))
box.step(100)
n = round(pop.duration_s * box.fs)
t0 = time.perf_counter()
while n > 0:
    n -= len(box.step(min(400, n)))
print(time.perf_counter() - t0)
"""


def bare_seconds(spec: Path, copies: int) -> float:
    """Wall time of the bare integrator on unit 0, ``copies`` processes at once (mean)."""
    procs = [subprocess.Popen([sys.executable, "-c", BARE, str(spec)], stdout=subprocess.PIPE,
                              text=True) for _ in range(copies)]
    return statistics.mean(float(p.communicate()[0].split()[-1]) for p in procs)


def unit_seconds(out: Path) -> float:
    """Median time a unit took inside its worker (from the units' records)."""
    return statistics.median(json.loads(f.read_text())["seconds"]
                             for f in (out / "units").glob("*.json"))


def run(spec: Path, out: Path, *extra: str) -> float:
    t0 = time.perf_counter()
    subprocess.run([str(GEAR_SIM), "dataset", str(spec), "-o", str(out), "--quiet", *extra],
                   check=True)
    return time.perf_counter() - t0


def peak_rss_mb(spec: Path, out: Path) -> float:
    """Peak resident memory of `gear_sim dataset --unit 0` in a process of its own."""
    code = ("import resource, subprocess, sys; subprocess.run(sys.argv[1:], check=True); "
            "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)")
    res = subprocess.run([sys.executable, "-c", code, str(GEAR_SIM), "dataset", str(spec), "-o",
                          str(out), "--unit", "0", "--quiet"], check=True, capture_output=True,
                         text=True)
    return int(res.stdout.split()[-1]) / 1024


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--units", type=int, default=8)
    ap.add_argument("--seconds", type=float, default=30.0, help="length of each unit")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        spec = d / "spec.yaml"
        spec.write_text(SPEC.format(units=args.units, seconds=args.seconds))
        samples = args.units * args.seconds * (20000 + 51200)  # grid and accelerometer
        walls = {}
        for jobs in (1, 2):
            walls[jobs] = run(spec, d / f"out{jobs}", "--jobs", str(jobs))
        alone, pair = bare_seconds(spec, 1), bare_seconds(spec, 2)
        ceiling = 2 * alone / pair
        speedup = walls[1] / walls[2]
        print(f"{args.units} units of {args.seconds:g} s (default physical gearbox, scatter, "
              "crack history), every file written:")
        for jobs, wall in walls.items():
            print(f"  --jobs {jobs}: {wall:6.1f} s, {60 * args.units / wall:6.1f} units/min, "
                  f"{samples / wall / 1e6:5.2f} M samples/s (20 kHz grid + 51.2 kHz "
                  f"accelerometer); a unit takes {unit_seconds(d / f'out{jobs}'):.2f} s "
                  "(median)")
        print(f"  speed-up on 2 workers: {speedup:.2f}x   (target >= 1.8x)")
        print(f"  baseline, bare integrator on unit 0: {alone:.2f} s alone, {pair:.2f} s "
              f"each with two at once: this machine's ceiling for 2 workers {ceiling:.2f}x")
        in_run = 2 * unit_seconds(d / "out1") / unit_seconds(d / "out2")
        print(f"  the same ceiling from the units' own times in these runs (2 x median unit "
              f"time on 1 worker / on 2): {in_run:.2f}x")
        print(f"  data set against the ceiling: {speedup / ceiling:.2f} (bare), "
              f"{speedup / in_run:.2f} (in-run); the rest is start-up (spawning and warming "
              "the workers, about 2 s) and writing the tables at the end")
        same = all((d / "out1" / n).read_bytes() == (d / "out2" / n).read_bytes()
                   for n in ("index.parquet", "features.parquet"))
        print(f"  index and features identical on 1 and 2 workers: {same}")
        for seconds in (5.0, 20.0):
            one = d / f"mem{seconds:g}.yaml"
            one.write_text(SPEC.format(units=1, seconds=seconds))
            mb = peak_rss_mb(one, d / f"mem{seconds:g}")
            print(f"  one unit of {seconds:4g} s: peak memory {mb:6.0f} MB")


if __name__ == "__main__":
    main()
