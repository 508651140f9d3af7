"""The kernel against a plain C loop of the same model and step (issue 24's reference).

Run: bash tools/bench.sh kernel_c [--seconds 30] [--repeats 7]

bench/c/rk4_reference.c, compiled here with gcc -O3 -march=native -ffp-contract=off (no
fast-math and no FMA contraction: the kernel keeps each IEEE operation, so that its bits are
the same on every CPU, and so does the reference; with contraction gcc fuses multiply-adds
and the trajectories part at 1e-16), integrates the default setting (set 4.1, 12 W-M
terms on each gear's angle, 20 kHz output, faults and sensors off) exactly as the
kernel's common path does:
the same RK4 steps, recurrences and summation order, but no kink location. Printed, from
the same run, medians of alternated repeats:
- StreamingIntegrator.step (bare: what gear_node calls, Python around the compiled loop, in
  gear_node's blocks of sample_rate_hz / publish_rate_hz samples),
- kernel.advance alone (the compiled loop, outputs preallocated),
- the C loop in its two structures of the same arithmetic (rotate all W-M terms, then sum
  them; or rotate and sum in one pass, as the kernel does), the faster being the baseline,
each in RK4 steps/s, the kernel's ratios to that C, and the largest difference in p between the
kernel and C over the run (the same model gives the same samples up to rounding).
Skips, saying so, without a C compiler.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from gear_sim_ros.model import kernel
from gear_sim_ros.model.integrator import StreamingIntegrator
from gear_sim_ros.model.kernel import layout

SOURCE = Path(__file__).resolve().parent / "c" / "rk4_reference.c"


def c_input(integ: StreamingIntegrator, n: int) -> str:
    pair, rough = integ.pair, integ.pair.roughness
    head = [len(rough.scales), rough.n_gear1, int(rough.position), integ.scale.teeth1,
            integ.scale.teeth2, n, repr(integ.sample_step_tau), integ.substeps, repr(pair.b0),
            repr(pair.epsilon), repr(pair.zeta), repr(pair.fah), repr(pair.omega_h),
            repr(pair.fm), pair.backlash_model]
    return " ".join(map(str, head)) + "\n" + " ".join(repr(float(x)) for x in rough.scales) + \
        "\n" + " ".join(repr(float(x)) for x in rough.coefficients) + "\n"


def run_c(exe: Path, text: str) -> tuple[float, int, float]:
    out = subprocess.run([str(exe)], input=text, capture_output=True, text=True, check=True)
    secs, steps, p, _, _ = out.stdout.split()
    return float(secs), int(steps), float(p)


def run_step(n: int, block: int) -> tuple[float, int, float]:
    """StreamingIntegrator.step as gear_node calls it: blocks of ``block`` samples."""
    integ = StreamingIntegrator(None, sensors=False)
    t0 = time.perf_counter()
    left = n
    while left > 0:
        blk = integ.step(min(block, left))
        left -= len(blk)
    return time.perf_counter() - t0, n * integ.substeps, float(blk.p[-1])


def run_advance(n: int) -> tuple[float, int]:
    integ = StreamingIntegrator(None, sensors=False)
    out = np.empty((layout.N_ROWS, n))
    fine = np.empty(0)
    state = integ.state.copy()
    fpar, ipar = integ.kernel_scalars()
    t0 = time.perf_counter()
    kernel.advance(state, 0, n, fpar, ipar, integ.pair.roughness.scales,
                   integ.pair.roughness.coefficients, out, 0, fine, integ.teeth_faults[0],
                   integ.teeth_faults[1])
    return time.perf_counter() - t0, n * integ.substeps


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=30.0, help="simulated seconds per run")
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    cc = shutil.which("gcc") or shutil.which("cc")
    if cc is None:
        print("no C compiler here: the reference is not measured")
        return 0
    integ = StreamingIntegrator(None, sensors=False)
    n = int(args.seconds * integ.fs)
    with tempfile.TemporaryDirectory() as tmp:
        exes = {}
        for variant, flags in (("c", []), ("c_fused", ["-DFUSED"])):
            exes[variant] = Path(tmp) / f"rk4_{variant}"
            subprocess.run([cc, "-O3", "-march=native", "-ffp-contract=off", *flags, "-o",
                            str(exes[variant]), str(SOURCE), "-lm"], check=True)
        text = c_input(integ, n)
        block = round(integ.fs / float(integ.params["publish_rate_hz"]))
        run_step(1000, block)
        run_advance(1000)                                     # compiled before the timing
        rates: dict[str, list[float]] = {"step": [], "advance": [], "c": [], "c_fused": []}
        p_c: dict[str, float] = {}
        for _ in range(args.repeats):                          # alternated: same machine state
            s, k, _ = run_step(n, block)
            rates["step"].append(k / s)
            s, k = run_advance(n)
            rates["advance"].append(k / s)
            for variant, exe in exes.items():
                s, k, p_c[variant] = run_c(exe, text)
                rates[variant].append(k / s)
        # The trajectories: C's last p against the kernel's (same start, same steps).
        integ2 = StreamingIntegrator(None, sensors=False)
        integ2.step(n)
        p_last = float(integ2.state[0])          # after the last sample, as C prints it
    med = {k: statistics.median(v) for k, v in rates.items()}
    base = max(med["c"], med["c_fused"])
    print(f"{'':36}{'RK4 steps/s':>14}{'/ plain C':>11}   (median of {args.repeats}, "
          f"{args.seconds:g} s simulated at 20 kHz)")
    rows = [(f"StreamingIntegrator.step ({block})", med["step"]),
            ("kernel.advance (compiled loop)", med["advance"]),
            ("plain C: rotate, then sum", med["c"]),
            ("plain C: rotate and sum in one pass", med["c_fused"])]
    for label, rate in rows:
        print(f"{label:36}{rate:14.3e}{rate / base:11.3f}")
    print("(gcc -O3 -march=native, no contraction; the faster C is 1.000)")
    for variant, p_c_last in p_c.items():
        print(f"p after the run: kernel {p_last:.15g}, {variant} {p_c_last:.15g}, "
              f"|difference| {abs(p_last - p_c_last):.2e}")
    print("target: the kernel >= 0.9 of plain C")
    return 0


if __name__ == "__main__":
    sys.exit(main())
