"""A long scenario offline: wall time, ratio to real time, and peak memory against length.

Run: bash tools/bench.sh scenario              (2 hours of simulated time: about 20 min)
     bash tools/bench.sh scenario --hours 0.1

The faults issue's scenario at the default physical gearbox (configure_by physical):
3000 rpm, a crack on tooth 7 of gear 1 appearing at 20 min and growing to 40 % by the
end, Ra of gear 2 ramping from 0.8 to 6.4 um, a run-up over the last 10 % of the run.
Each length runs in a process of its own, writing the full recording (every topic)
to a temporary directory; peak memory is that process's maximum resident set size.
Run at two lengths, it shows whether memory depends on the scenario's length.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
GEAR_SIM = ROOT / "install" / "gear_sim_ros" / "lib" / "gear_sim_ros" / "gear_sim"


def scenario(seconds: float) -> str:
    onset = min(1200.0, seconds / 6)
    return (f"seed: 1\ninitial: {{configure_by: physical, input_speed_rpm: 3000}}\n"
            f"events:\n"
            f"  - {{at_s: {onset:g}, set: {{crack1_tooth: 7, crack1_severity: 0.01}}}}\n"
            f"  - {{at_s: {onset:g}, over_s: {seconds * 0.9 - onset:g}, "
            f"ramp: {{crack1_severity: 0.4}}}}\n"
            f"  - {{at_s: 0, over_s: {seconds * 0.9:g}, ramp: {{ra2: 6.4}}}}\n"
            f"  - {{at_s: {seconds * 0.9:g}, over_s: {seconds * 0.1:g}, "
            f"ramp: {{input_speed_rpm: 4500}}}}\n")


def one(seconds: float) -> dict[str, float]:
    with tempfile.TemporaryDirectory() as tmp:
        spec = Path(tmp) / "scenario.yaml"
        # configure_by is read at start, so it goes on the command line, not in 'initial'.
        spec.write_text(scenario(seconds).replace("configure_by: physical, ", ""))
        out = Path(tmp) / "run"
        t0 = time.monotonic()
        proc = subprocess.run([str(GEAR_SIM), "simulate", "--set", "configure_by=physical",
                               "--scenario", str(spec), "--duration-s", f"{seconds:g}", "-o",
                               str(out)], capture_output=True, text=True, check=False)
        wall = time.monotonic() - t0
        if proc.returncode != 0:
            raise SystemExit(proc.stderr)
        size = sum(f.stat().st_size for f in out.iterdir())
    peak_kb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return {"seconds": seconds, "wall": wall, "peak_mb": peak_kb / 1024, "size_mb": size / 1e6}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hours", type=float, default=2.0)
    args = ap.parse_args()
    full = args.hours * 3600
    if len(sys.argv) > 1 and sys.argv[1] == "--child":
        return
    short = subprocess.run([sys.executable, __file__, "--one", str(full / 8)],
                           capture_output=True, text=True, check=True)
    long = subprocess.run([sys.executable, __file__, "--one", str(full)],
                          capture_output=True, text=True, check=True)
    a, b = json.loads(short.stdout), json.loads(long.stdout)
    for r in (a, b):
        print(f"{r['seconds'] / 3600:6.3f} h simulated: wall {r['wall']:8.1f} s = "
              f"{r['seconds'] / r['wall']:5.2f}x real time, peak memory {r['peak_mb']:6.1f} MB, "
              f"recording {r['size_mb']:8.1f} MB")
    print(f"peak memory, {b['seconds'] / a['seconds']:.0f}x longer run: {b['peak_mb']:.1f} MB "
          f"against {a['peak_mb']:.1f} MB (constant if the ratio {b['peak_mb'] / a['peak_mb']:.2f}"
          " is about 1)")


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--one":
        print(json.dumps(one(float(sys.argv[2]))))
    else:
        main()
