"""The virtual CWRU rig beside the real one: every record of ../shared/cwru and the
``cwru_rig`` preset's simulation of the same fault, size, position and load, read with
the same code (gear_sim_ros/analysis/signal_figures.py) and diagnosed by the same
``gear_sim diagnose`` (apps/diagnose.diagnose_recording, on the recording an import and a
simulation write).

    bash tools/bench.sh realism [--cwru DIR] [--jobs 2] [--duration 4] [--records 97,105]
                                [--set NAME=VALUE ...]
    bash tools/bench.sh realism --table bench/cwru_heldout.csv --cwru DIR     (held out)

Per record: RMS (g), kurtosis, crest factor, the band centre of the energy above 1 kHz,
the SES line over its background at the defect frequency, and the diagnosis, real | sim.
The target (issue 33): for the healthy rig and the 7 and 21 mil faults, each simulated
figure within a factor of 1.5 of the real record's (the band centre within 15 %), and the
simulated faults of 14 mil and more named. Calibrated on: record 97 (the healthy level,
its shaft, motor and cage-rate content, the mounted resonance), the 7-mil records at 0 hp (105,
118, 130: the housing's vertical resonance and its damping; 144, @3: its horizontal
resonance), as the cwru_rig preset says; the 14 and 28 mil records were in no
calibration. The baseline beside the project's: the real records' figures themselves
(what a simulation has to reach), measured in the same run.

``--table`` reads another records table (bench_cwru's layout: ``channel``, ``bearing`` and
the file's own speed field): bench/cwru_heldout.csv's fan-end faults are simulated on the
preset's fan-end bearing (1b, the 6203) and read on its fan-end accelerometer
(gear/acceleration2), whose path the preset assumes and nothing calibrated; their
simulated diagnosis reads that sensor as an import of it, as the real channel's does.
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
from scipy import signal

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gear_sim_ros.analysis.signal_figures import figures  # noqa: E402
from gear_sim_ros.apps.diagnose import diagnose_recording  # noqa: E402
from gear_sim_ros.apps.importer import ImportOptions, import_file  # noqa: E402
from gear_sim_ros.errors import GearSimError  # noqa: E402
from gear_sim_ros.io.measurement import read_channel  # noqa: E402
from gear_sim_ros.io.offline import write_blocks  # noqa: E402
from gear_sim_ros.model.bearing_catalogue import bearing  # noqa: E402
from gear_sim_ros.model.bearings import G0  # noqa: E402
from gear_sim_ros.model.runner import GearboxRun  # noqa: E402
from gear_sim_ros.model.schema import parse_assignment, resolve  # noqa: E402

KIND = {"IR": "inner", "OR": "outer", "B": "ball", "normal": "none"}
ANGLE = {"6": 0.0, "3": 90.0, "12": 180.0, "": 0.0}
MM_PER_MIL = 0.0254
FS = 12000.0
SETTLE_S = 0.25
FAN_END = "6203-2RS"     # a table row of this bearing is a fan-end fault: bearing 1b


def designation(row: dict[str, str]) -> str:
    """The row's bearing as the catalogue names it (the drive end's 6205 by default)."""
    return bearing(row.get("bearing") or "6205-2RS")[0]


def defect_orders(name: str) -> dict[str, float]:
    o = bearing(name)[1].orders()
    return {"inner": o["bpfi"], "outer": o["bpfo"], "ball": 2 * o["bsf"]}


def speed_rpm(row: dict[str, str], cwru: str) -> float:
    """The row's speed: a number, or the name of the file's field holding it."""
    try:
        return float(row["rpm"])
    except ValueError:
        field = read_channel(Path(cwru) / row["file"], row["rpm"])
        return float(np.asarray(field.samples).ravel()[0])


def default_cwru() -> Path:
    return Path(os.environ.get("GEAR_SIM_CWRU", ROOT.parent / "shared" / "cwru"))


def sim_params(row: dict[str, str], overrides: dict[str, Any] | None = None,
               rpm: float | None = None) -> dict[str, Any]:
    """The cwru_rig preset at the record's operating point, with its fault (on the fan-end
    bearing 1b for a 6203 row; and ``overrides``, --set's values over the preset's)."""
    kind = KIND[row["fault"]]
    seed = int("".join(c for c in row["record"] if c.isdigit()))
    p: dict[str, Any] = {"preset": "cwru_rig",
                         "input_speed_rpm": float(row["rpm"]) if rpm is None else rpm,
                         "noise_seed": seed}
    b = "1b" if designation(row) == FAN_END else "1"
    if kind != "none":
        p.update({f"bearing{b}_fault": kind,
                  f"bearing{b}_defect_mm": float(row["size_mil"]) * MM_PER_MIL,
                  f"bearing{b}_defect_angle_deg": ANGLE[row["position"]]})
    p.update(overrides or {})
    return p


def one(args: tuple[dict[str, str], str, float, dict[str, Any]]) -> dict[str, Any]:
    row, cwru, duration, overrides = args
    kind = KIND[row["fault"]]
    rpm = speed_rpm(row, cwru)
    name = designation(row)
    fan_end = name == FAN_END
    channel = row.get("channel") or f"X{int(row['record']):03d}_DE_time"
    defect_hz = defect_orders(name)[kind] * rpm / 60.0 if kind != "none" else None
    with tempfile.TemporaryDirectory() as tmp:
        # the real record: its figures at 12 kHz, its diagnosis through the import
        ch = read_channel(Path(cwru) / row["file"], channel)
        x = np.asarray(ch.samples, dtype=np.float64)
        fs_real = float(row["fs_hz"])
        x12 = signal.resample_poly(x, 1, round(fs_real / FS)) if fs_real > FS else x
        real = figures(x12, FS, defect_hz)
        rec = Path(tmp) / "real.mcap"
        import_file(ImportOptions(file=str(Path(cwru) / row["file"]), output=str(rec),
                                  channel=channel, fs=row["fs_hz"], units="g", rpm=str(rpm),
                                  bearing=[name]))
        real_call = diagnose_recording(str(rec)).summary()
        # the simulation of the same record
        box = GearboxRun(sim_params(row, overrides, rpm))
        settle = box.step(round(SETTLE_S * box.fs))
        box.pop_conditions()
        n = round(duration * box.fs)
        blocks = [box.step(min(8192, n - k)) for k in range(0, n, 8192)]
        fs_sim = float(box.params["accel_rate_hz"])
        del settle
        a = np.concatenate([b.acceleration2 if fan_end else b.acceleration for b in blocks])
        sim = figures(a / G0, fs_sim, defect_hz)
        path = Path(tmp) / "sim.mcap"
        if fan_end:
            # the fan-end sensor, read as the real channel is: an import of its samples
            npy = Path(tmp) / "sim2.npy"
            np.save(npy, a / G0)
            import_file(ImportOptions(file=str(npy), output=str(path), fs=str(fs_sim),
                                      units="g", rpm=str(rpm), bearing=[name]))
        else:
            write_blocks(path, iter(blocks), box.params, start_ns=0,
                         conditions=box.pop_conditions)
        sim_call = diagnose_recording(str(path)).summary()
    return {"row": row, "real": real, "sim": sim, "real_call": real_call["fault"],
            "sim_call": sim_call["fault"]}


def within(sim: float, real: float, factor: float = 1.5) -> bool:
    return (math.isfinite(sim) and math.isfinite(real) and real > 0 and sim > 0
            and 1.0 / factor <= sim / real <= factor)


def judged(r: dict[str, Any]) -> dict[str, bool]:
    """Each figure's hit or miss against the target (band centre: 15 %)."""
    s, x = r["sim"], r["real"]
    out = {"rms": within(s.rms_g, x.rms_g), "kurtosis": within(s.kurtosis, x.kurtosis),
           "crest": within(s.crest, x.crest),
           "band": abs(s.band_centre_hz / x.band_centre_hz - 1.0) <= 0.15}
    if r["row"]["fault"] != "normal":
        out["ses"] = within(s.ses_ratio, x.ses_ratio)
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cwru", type=Path, default=default_cwru())
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--duration", type=float, default=4.0, help="simulated seconds per record")
    ap.add_argument("--records", default="", help="only these records (comma separated)")
    ap.add_argument("--table", type=Path, help="the records table (default: CWRU/records.csv; "
                    "bench/cwru_heldout.csv: held out, fan-end faults on bearing 1b)")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="a parameter over the cwru_rig preset's (repeatable), to try one")
    args = ap.parse_args()
    overrides: dict[str, Any] = {}
    try:    # as gear_sim's own --set: each NAME=VALUE by the schema, then the whole
        overrides.update(parse_assignment(item) for item in args.set)
        resolve({"preset": "cwru_rig", **overrides})
    except GearSimError as exc:
        print(f"--set: {exc}", file=sys.stderr)
        return 2
    if overrides:
        print("over the preset: " + ", ".join(f"{k} = {v}" for k, v in overrides.items()))
    table = args.table or args.cwru / "records.csv"
    if not table.exists():
        print(f"no records table {table}: give --cwru DIR (or --table CSV)", file=sys.stderr)
        return 2
    rows = list(csv.DictReader(open(table, newline="")))
    if args.records:
        wanted = set(args.records.split(","))
        rows = [r for r in rows if r["record"] in wanted]
    with ProcessPoolExecutor(max(1, args.jobs)) as pool:
        results = list(pool.map(one, [(r, str(args.cwru), args.duration, overrides)
                                      for r in rows]))
    header = ("| record | class | mil | @ | hp | RMS g real / sim | kurtosis | crest | "
              "band centre Hz | SES line / bg | diagnose real / sim |")
    print(header)
    print("|" + "---|" * 11)
    targeted: dict[str, list[bool]] = {}
    named: list[bool] = []
    for r in results:
        row, s, x = r["row"], r["sim"], r["real"]
        size = int(row["size_mil"])
        marks = judged(r)
        in_target = row["fault"] == "normal" or size in (7, 21)
        if in_target:
            for k, ok in marks.items():
                targeted.setdefault(k, []).append(ok)
        if row["fault"] != "normal" and size >= 14:
            named.append(r["sim_call"] == KIND[row["fault"]])

        def cell(key: str, a: float, b: float, fmt: str, shown: bool = in_target,
                 hits: dict[str, bool] = marks) -> str:
            flag = "" if not shown or key not in hits else (" ✓" if hits[key] else " ✗")
            return f"{a:{fmt}} / {b:{fmt}}{flag}"
        print(f"| {row['record']} | {row['fault']} | {size} | {row['position'] or '-'} | "
              f"{row['load_hp']} | {cell('rms', x.rms_g, s.rms_g, '.3f')} | "
              f"{cell('kurtosis', x.kurtosis, s.kurtosis, '.1f')} | "
              f"{cell('crest', x.crest, s.crest, '.1f')} | "
              f"{cell('band', x.band_centre_hz, s.band_centre_hz, '.0f')} | "
              f"{cell('ses', x.ses_ratio, s.ses_ratio, '.0f')} | "
              f"{r['real_call']} / {r['sim_call']} |")
    print()
    print("target figures within (healthy, 7 and 21 mil records):")
    for k, oks in targeted.items():
        print(f"  {k:9s} {sum(oks)}/{len(oks)}")
    total = sum(sum(v) for v in targeted.values())
    count = sum(len(v) for v in targeted.values())
    print(f"  all       {total}/{count}")
    print(f"simulated faults of 14 mil and more named by gear_sim diagnose: "
          f"{sum(named)}/{len(named)}")
    real_named = sum(r["real_call"] == KIND[r["row"]["fault"]] for r in results)
    print(f"baseline, the real records named by the same diagnose: {real_named}/{len(results)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
