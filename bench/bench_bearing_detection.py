"""Detection figures of the bearing indicators at the realistic preset: per fault type and
impulse, the revolutions until its indicator flags it, and the false alarms of a healthy run.

Run: bash tools/bench.sh bearing_detection                 (about 5 minutes)
     bash tools/bench.sh bearing_detection --minutes 30    (a longer healthy run)

The industrial preset (docs/presets.md: 23/67 teeth at 1480 rpm, the casing accelerometer
at 51.2 kHz with its noise), the indicators at their defaults (10-revolution windows of the
input shaft, a 20 s baseline, the envelope band 2-10 kHz, WARN at baseline mean + 5 sd). A
healthy run learns the baseline; at 25 s it is copied once per fault type and impulse, and
the fault appears on bearing 1 (the input shaft's) in the copy. Its indicator (outer: bpfo,
inner: bpfi, ball: bsf, cage: ftf) flags it when one of shaft 1's windows ending within 100
revolutions of the onset reaches its WARN threshold; the table gives the revolutions from
the onset to that window's end. The healthy run then continues to --minutes, and every
window of it at or above a threshold after the baseline is a false alarm. Not a timed test:
figures (docs/indicators.md).
"""

from __future__ import annotations

import argparse
import copy
import csv
import time
from pathlib import Path

from bench_detection import ONSET_S, baseline, feed  # the same healthy run and branches

from gear_sim_ros.model.schema import defaults, resolve

KINDS = {"outer": "bpfo", "inner": "bpfi", "ball": "bsf", "cage": "ftf"}
IMPULSES = (1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.3)   # N s per impact


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=5.0, help="length of the healthy run")
    ap.add_argument("--csv", type=Path, help="also write the table here")
    ap.add_argument("--revolutions", type=int, help="tsa_revolutions: revolutions per window "
                    "(default the schema's; the SES resolves 1/revolutions shaft orders)")
    ap.add_argument("--faults", default=",".join(KINDS), help="comma-separated fault types")
    args = ap.parse_args()
    params = resolve({"preset": "industrial"})
    analysis = defaults(["diagnostics"])
    if args.revolutions:
        analysis["tsa_revolutions"] = args.revolutions
    warn_k, error_k = (float(analysis[f"indicator_{k}_sigma"]) for k in ("warn", "error"))
    t0 = time.perf_counter()
    integ, stream, limits = baseline(params, analysis)
    settings = stream.settings
    rev_s = 60.0 / float(params["input_speed_rpm"])
    horizon = ONSET_S + max(100, 3 * settings.revolutions) * rev_s
    table = []
    kinds = {k: KINDS[k] for k in args.faults.split(",")}
    for kind, name in kinds.items():
        for impulse in IMPULSES:
            branch_i, branch_s = copy.deepcopy(integ), copy.deepcopy(stream)
            branch_i.set_params({"bearing1_fault": kind, "bearing1_impulse_ns": impulse})
            rows = [w for w in feed(branch_i, branch_s, horizon - ONSET_S + 1.0)
                    if w.shaft == 1 and ONSET_S < w.time_s <= horizon]
            hit = next((w for w in rows if w.values[name] >= limits[name][0]), None)
            peak = max((w.values[name] for w in rows), default=float("nan"))
            table.append((kind, name, f"{impulse:g}",
                          "" if hit is None else f"{(hit.time_s - ONSET_S) / rev_s:.0f}",
                          f"{peak:.3g}", f"{limits[name][0]:.3g}"))
    print(f"fault branches done in {time.perf_counter() - t0:.0f} s; healthy run to "
          f"{args.minutes:g} min ...", flush=True)
    false = {n: [0, 0] for n in kinds.values()}
    windows = 0
    t = ONSET_S
    while t < args.minutes * 60.0:
        step = min(30.0, args.minutes * 60.0 - t)
        for w in feed(integ, stream, step):
            if w.shaft != 1 or w.baseline:
                continue
            windows += 1
            for n in kinds.values():
                false[n][0] += w.values[n] >= limits[n][0]
                false[n][1] += w.values[n] >= limits[n][1]
        t += step
    print(f"\nindustrial preset, accelerometer noise on; WARN = baseline mean + {warn_k:g} sd, "
          f"ERROR = + {error_k:g} sd (baseline: the first {settings.baseline_s:g} s); fault on "
          f"bearing 1 at {ONSET_S:g} s; healthy run {args.minutes:g} min = {windows} windows "
          f"of shaft 1 after the baseline ({time.perf_counter() - t0:.0f} s)\n")
    header = ("fault", "indicator", "impulse N s", "revolutions to WARN (within 100)",
              "largest value in 100 rev", "WARN threshold")
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for row in table:
        print("| " + " | ".join(row) + " |")
    print(f"\nfalse alarms in {args.minutes:g} min of healthy running ({windows} windows): "
          + ", ".join(f"{n} {w} WARN / {e} ERROR" for n, (w, e) in false.items()))
    if args.csv:
        with open(args.csv, "w", newline="") as fh:
            csv.writer(fh).writerows([header, *table])


if __name__ == "__main__":
    main()
