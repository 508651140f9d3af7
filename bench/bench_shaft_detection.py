"""Detection table of the plant faults (unbalance, misalignment, bent shaft, looseness, broken
rotor bars) at the industrial preset: per fault and size, the ISO 20816-3 velocity, its zone
and what `gear_sim diagnose` calls, over several noise seeds; and the healthy machine's calls.

Run: bash tools/bench.sh shaft_detection                  (about 2 minutes)
     bash tools/bench.sh shaft_detection --seeds 5 --markdown

The industrial preset (docs/presets.md: G 6.3 rotors, couplings aligned to 0.03 mm, 250 kg
on a 40 Hz foundation, a 50 Hz motor) run for --seconds, written as gear_node records it and
diagnosed by the same code as `gear_sim diagnose` (apps/diagnose.py). Each seed also draws
the residual unbalance's phase. Not a timed test: figures (docs/faults-and-scenarios.md).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from collections import Counter
from pathlib import Path

from gear_sim_ros.apps.diagnose import diagnose_recording
from gear_sim_ros.io.offline import write_blocks
from gear_sim_ros.model.runner import GearboxRun

CASES = (  # (truth, parameter, sizes)
    ("none", "", (0.0,)),
    ("unbalance", "shaft1_unbalance_gmm", (4000.0, 8000.0, 12000.0, 20000.0)),
    ("misalignment", "coupling1_offset_mm", (0.1, 0.2, 0.3, 0.5)),
    ("misalignment", "coupling1_angle_deg", (0.05, 0.1, 0.2)),
    ("bent_shaft", "shaft1_bow_um", (500.0, 1000.0, 1500.0, 3000.0)),
    ("looseness", "bearing1_looseness", (0.2, 0.4, 0.6, 0.8)),
    ("broken_rotor_bar", "motor_broken_bars", (1, 2, 4)),
)


def record(params: dict[str, object], seconds: float, out: Path) -> None:
    box = GearboxRun(params)
    block = round(float(box.params["sample_rate_hz"]) / float(box.params["publish_rate_hz"]))
    total = round(seconds * float(box.params["sample_rate_hz"]))

    def blocks():  # type: ignore[no-untyped-def]
        left = total
        while left > 0:
            b = box.step(min(block, left))
            left -= len(b)
            yield b
    write_blocks(out, blocks(), box.params, conditions=box.pop_conditions)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--seconds", type=float, default=4.0)
    ap.add_argument("--markdown", action="store_true", help="print the table as markdown")
    args = ap.parse_args()
    t0 = time.perf_counter()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for truth, name, sizes in CASES:
            for size in sizes:
                calls: Counter[str] = Counter()
                vel: list[float] = []
                zones: Counter[str] = Counter()
                for seed in range(1, args.seeds + 1):
                    params: dict[str, object] = {"preset": "industrial", "noise_seed": seed}
                    if name:
                        params[name] = size
                    rec = Path(tmp) / f"{truth}_{name}_{size}_{seed}"
                    record(params, args.seconds, rec)
                    got = diagnose_recording(str(rec)).summary()
                    calls[str(got["fault"])] += 1
                    vel.append(float(got["velocity_rms_mm_s"]))
                    zones[str(got["iso_zone"])] += 1
                rows.append((truth, name or "(healthy)", size, sorted(vel)[len(vel) // 2],
                             "/".join(sorted(zones)), calls[truth], args.seeds,
                             ", ".join(f"{k} {n}" for k, n in calls.most_common()
                                       if k != truth)))
    head = ("truth", "parameter", "size", "velocity mm/s (median)", "ISO zone", "named right",
            "of", "other calls")
    if args.markdown:
        print("| " + " | ".join(head) + " |")
        print("|" + "---|" * len(head))
        for r in rows:
            print(f"| {r[0]} | `{r[1]}` | {r[2]:g} | {r[3]:.2f} | {r[4]} | {r[5]} | {r[6]} | "
                  f"{r[7] or '-'} |")
    else:
        print(f"{head[0]:17s} {head[1]:22s} {'size':>7s} {'mm/s':>6s} zone right  other")
        for r in rows:
            print(f"{r[0]:17s} {r[1]:22s} {r[2]:7g} {r[3]:6.2f} {r[4]:4s} {r[5]}/{r[6]}  "
                  f"{r[7]}")
    right = sum(r[5] for r in rows if r[0] != "none")
    total = sum(r[6] for r in rows if r[0] != "none")
    print(f"\nfaulty records named right: {right} of {total}; healthy named none: "
          f"{rows[0][5]} of {rows[0][6]}; {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
