"""Diagnostics: analysis throughput on model windows, and CPU of diagnostics_node live.

Run: bash tools/bench.sh diagnostics        (about 40 s)

Throughput: analyse() on 16384-sample windows of the defaults (period-1) and of a
case that needs the 0-1 test, next to a bare numpy rFFT of the same window in the
same run (the floor any spectrum costs). Live: diagnostics_node beside gear_node
at 20 kHz input with 10 Hz updates.
"""

from __future__ import annotations

import argparse
import signal
import statistics
import subprocess
import time
from pathlib import Path

import numpy as np

from gear_sim_ros.analysis.diagnosis import analyse
from gear_sim_ros.model.integrator import simulate

from benchutil import cpu_seconds, private_domain

LIB = Path(__file__).resolve().parents[1] / "install" / "gear_sim_ros" / "lib" / "gear_sim_ros"
N = 16384


def window(params: dict[str, float]) -> dict[str, np.ndarray]:
    run = simulate(params, 12000.0)
    s = slice(-N, None)
    return {"time_s": run.time_s[s], "p": run.p[s], "velocity": run.velocity[s],
            "mesh_force": run.mesh_force[s], "backlash": run.backlash[s]}


def rate(fn, repeats: int) -> float:  # type: ignore[no-untyped-def]
    fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return N / statistics.median(times)


def live_cpu(seconds: float) -> float:
    gear = subprocess.Popen([str(LIB / "gear_node")], stderr=subprocess.DEVNULL)
    diag = subprocess.Popen([str(LIB / "diagnostics_node")], stderr=subprocess.DEVNULL)
    time.sleep(6.0)
    c0, w0 = cpu_seconds(diag.pid), time.monotonic()
    time.sleep(seconds)
    c1, w1 = cpu_seconds(diag.pid), time.monotonic()
    for p in (diag, gear):
        p.send_signal(signal.SIGINT)
        p.wait(timeout=30)
    return (c1 - c0) / (w1 - w0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=30)
    ap.add_argument("--live", type=float, default=20.0)
    args = ap.parse_args()
    private_domain(40)
    cases = {"defaults (period-1)": {},
             "Ra = 12.5 um (0-1 test runs)": {"ra1": 12.5, "ra2": 12.5}}
    print(f"analysis of {N}-sample windows, median of {args.repeats}:")
    for label, params in cases.items():
        w = window(params)
        r = rate(lambda w=w: analyse(w["time_s"], w["p"], w["velocity"], w["mesh_force"],
                                     w["backlash"], sample_rate_hz=20000.0,
                                     natural_frequency_hz=1000.0, omega_h=0.85, fm=0.2),
                 args.repeats)
        fft = rate(lambda w=w: np.fft.rfft(w["p"]), args.repeats)
        regime = analyse(w["time_s"], w["p"], w["velocity"], w["mesh_force"], w["backlash"],
                         sample_rate_hz=20000.0, natural_frequency_hz=1000.0, omega_h=0.85,
                         fm=0.2).diagnosis.regime
        print(f"  {label:30s} {r / 1e6:6.2f} M samples/s ({regime}); bare rFFT "
              f"{fft / 1e6:7.1f} M samples/s   (target >= 2 M)")
    cpu = live_cpu(args.live)
    print(f"diagnostics_node at 20 kHz input, 10 Hz updates: {100 * cpu:.1f} % of one core "
          "(target <= 20 %)")


if __name__ == "__main__":
    main()
