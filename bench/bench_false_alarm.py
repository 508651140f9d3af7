"""False alarms of `gear_sim diagnose` on records with no fault: how often noise alone, or a
healthy machine, is called faulty, by the rule of main beside the former one, in the same run.

    bash tools/bench.sh false_alarm [--noise 100] [--rig 40] [--seconds 10] [--dataset DIR]
    bash tools/bench.sh false_alarm --calibrate 0.04,0.045,0.05,0.07 [--cwru DIR]

1. White Gaussian noise, ``--noise`` records of ``--seconds`` at 12 kHz, read for the SKF
   6205 at 29.95 Hz (1797 rpm) by the three methods (analysis/bearing_diagnosis.py).
2. The healthy `cwru_rig` preset, ``--rig`` records of ``--seconds`` at its four operating
   points (1797, 1772, 1750 and 1730 rpm) with a noise seed each, written as gear_node's
   recordings and diagnosed as `gear_sim diagnose` reads them.
3. With ``--dataset DIR`` (a `gear_sim dataset` output: the sim2real bench's build/sim2real),
   its first 200 healthy units too: the rig over its nuisances (resonances, gains, noise).

Each is read with the rule of main (each characteristic line at the record's 1 % shared
among every anchor read: Settings.family_false_alarm) and with the former rule (each
anchor at 1 % alone: a family rate of 15 %). A record is a false alarm when its call is
not ``none``. Not a timed test: counts (docs/validation.md).

``--calibrate M,M,...``: the calibration of the preset's ``bearing_cage_modulation`` on
the CWRU normal baseline 97 (docs/presets.md): 97's cage margin (raw SES, through
`gear_sim import` at the preset's 12 kHz and `diagnose`; as recorded, 48 kHz, beside it)
beside, for each depth M, the median cage margin of 20
healthy records of 10 s (97's length) at its 1797 rpm, and how many of them are called
faulty.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gear_sim_ros.analysis.bearing_diagnosis import (  # noqa: E402
    Settings,
    anchor_false_alarm,
    diagnose_bearings,
)
from gear_sim_ros.apps.diagnose import diagnose_recording  # noqa: E402
from gear_sim_ros.model.bearings import Geometry  # noqa: E402
from gear_sim_ros.model.schema import resolve  # noqa: E402

FS = 12000.0
SHAFT_HZ = 1797.0 / 60.0
SPEEDS = (1797.0, 1772.0, 1750.0, 1730.0)
# the former rule: each of the 15 anchors (one bearing, three methods) at 1 %
RULES = {"main": Settings.family_false_alarm, "former": 0.01 * 15}
T = TypeVar("T")


def noise(args: tuple[int, float]) -> dict[str, str]:
    seed, seconds = args
    x = np.random.default_rng(1000 + seed).standard_normal(int(seconds * FS))
    orders = {"1": Geometry.skf_6205().orders()}
    return {rule: diagnose_bearings(x, FS, SHAFT_HZ, orders,
                                    Settings(family_false_alarm=level)).fault
            for rule, level in RULES.items()}


def _simulated(params: dict[str, Any], seconds: float, read_as: Callable[[Path], T]) -> T:
    """A healthy rig of ``params`` settled 0.5 s (as the realism bench's records), then
    ``seconds`` of it written as gear_node's recording and read by ``read_as``."""
    from gear_sim_ros.io.offline import write_blocks
    from gear_sim_ros.model.runner import GearboxRun

    box = GearboxRun({"preset": "cwru_rig", **params})
    box.step(round(0.5 * box.fs))
    box.pop_conditions()
    n = round(seconds * box.fs)
    blocks = [box.step(min(8192, n - k)) for k in range(0, n, 8192)]
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "rig.mcap"
        write_blocks(path, iter(blocks), box.params, start_ns=0, conditions=box.pop_conditions)
        return read_as(path)


def rig(args: tuple[int, float]) -> dict[str, str]:
    seed, seconds = args
    return _simulated({"input_speed_rpm": SPEEDS[seed % len(SPEEDS)], "noise_seed": 1 + seed},
                      seconds, read)


def cage_margin(args: tuple[float, int]) -> tuple[float, str]:
    """The raw SES's cage margin and the call of a healthy rig at 1797 rpm, 10 s."""
    depth, seed = args
    return _simulated({"input_speed_rpm": 1797.0, "noise_seed": 100 + seed,
                       "bearing_cage_modulation": depth}, 10.0, _cage)


def _cage(path: Path) -> tuple[float, str]:
    # the cage content is calibrated on the record as it is: the raw SES, read as it was
    # when the depth was set (beside the two other methods of then, which set each
    # anchor's Bonferroni share, docs/presets.md); the call is the diagnosis's
    raw = diagnose_recording(str(path), methods=("raw", "cpw", "drs_kurtogram"))
    return (max(h.margin for h in raw.diagnosis.hypotheses
                if h.fault == "cage" and h.method == "raw"),
            diagnose_recording(str(path)).summary()["fault"])


def calibrate(depths: list[float], cwru: Path, jobs: int) -> None:
    from gear_sim_ros.apps.importer import ImportOptions, import_file

    # 97 is read at the preset's own sample rate, as the simulation is: its raw SES at
    # 48 kHz holds the band above 6 kHz too, which the 12 kHz rig has not (and reads
    # 0.79 where the same record at 12 kHz reads 0.18); printed beside it
    rate = float(resolve({"preset": "cwru_rig"})["accel_rate_hz"])
    readings = {}
    for resample in (rate, None):
        with tempfile.TemporaryDirectory() as tmp:
            rec = Path(tmp) / "rec97"
            import_file(ImportOptions(file=str(cwru / "97.mat"), output=str(rec),
                                      channel="X097_DE_time", fs="48000", units="g",
                                      rpm="X097RPM", bearing=["6205"], resample_hz=resample))
            readings[resample] = _cage(rec)
    real, call = readings[rate]
    print(f"record 97 (normal, 0 hp) at the preset's {rate:g} Hz: cage margin {real:.2f} "
          f"(raw SES), called {call}; as recorded (48 kHz): {readings[None][0]:.2f}, "
          f"{readings[None][1]}")
    with ProcessPoolExecutor(jobs) as pool:
        got = list(pool.map(cage_margin, [(m, s) for m in depths for s in range(20)]))
    for i, m in enumerate(depths):
        margins = got[20 * i:20 * (i + 1)]
        faulty = sum(c != "none" for _, c in margins)
        print(f"  bearing_cage_modulation {m:g}: median cage margin "
              f"{float(np.median([g for g, _ in margins])):.2f} over 20 seeds of 10 s at "
              f"1797 rpm; {faulty} of 20 called faulty")


def read(path: Path) -> dict[str, str]:
    return {rule: diagnose_recording(str(path), family_false_alarm=level).summary()["fault"]
            for rule, level in RULES.items()}


def show(title: str, calls: list[dict[str, str]]) -> None:
    print(title)
    for rule, level in RULES.items():
        called = [c[rule] for c in calls]
        wrong = {k: called.count(k) for k in sorted(set(called)) if k != "none"}
        per = anchor_false_alarm(Settings(family_false_alarm=level), 1)
        print(f"  {rule:7s} (each anchor at {per:.2%}): {len(called) - called.count('none'):3d} "
              f"of {len(called)} called faulty {wrong or ''}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--noise", type=int, default=100, help="white-noise records")
    ap.add_argument("--rig", type=int, default=40, help="healthy cwru_rig records")
    ap.add_argument("--seconds", type=float, default=10.0, help="each record's length")
    ap.add_argument("--dataset", type=Path, help="also a data set's healthy units")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--calibrate", help="depths M,M,... of bearing_cage_modulation: the "
                    "preset's calibration on record 97 instead")
    ap.add_argument("--cwru", type=Path, default=ROOT.parent / "shared" / "cwru")
    args = ap.parse_args()
    if args.calibrate:
        calibrate([float(v) for v in args.calibrate.split(",")], args.cwru, args.jobs)
        return 0
    with ProcessPoolExecutor(args.jobs) as pool:
        show(f"white Gaussian noise, {args.noise} records of {args.seconds:g} s at 12 kHz, "
             "the 6205 at 1797 rpm:",
             list(pool.map(noise, [(i, args.seconds) for i in range(args.noise)])))
        show(f"the healthy cwru_rig preset, {args.rig} records of {args.seconds:g} s at "
             "1797-1730 rpm:",
             list(pool.map(rig, [(i, args.seconds) for i in range(args.rig)])))
        if args.dataset:
            import pyarrow.parquet as pq

            index = pq.read_table(args.dataset / "index.parquet").to_pylist()
            units = [args.dataset / "units" / f"unit_{int(u['unit']):05d}.mcap" for u in index
                     if u["status"] == "ok" and u["bearing1_fault"] == "none"][:200]
            show(f"the healthy units of {args.dataset} ({len(units)}):",
                 list(pool.map(read, units, chunksize=10)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
