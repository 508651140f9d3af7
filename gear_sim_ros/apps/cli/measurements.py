"""gear_sim import and diagnose: users' measurement files in, the fault named."""

from __future__ import annotations

import argparse
import csv
import json
import sys
from dataclasses import fields
from pathlib import Path
from typing import Any

from gear_sim_ros.errors import GearSimError
from gear_sim_ros.io.measurement import FORMATS


def add_import(sub: Any) -> None:
    imp = sub.add_parser("import", help="a measurement file (CSV, WAV, FLAC, MATLAB, NumPy, "
                         "TDMS, UFF 58) made a recording every gear_sim tool reads")
    imp.add_argument("files", nargs="*", metavar="FILE", help="measurement files (several: "
                     "-o is a directory, one recording per file)")
    imp.add_argument("-o", "--output", help="the recording (a rosbag2 directory, or .mcap); "
                     "with several files or a name ending in /, the directory to write into")
    imp.add_argument("--manifest", metavar="FILE.csv", help="a CSV with a row per file: a "
                     "column 'file' and columns named as these options (channel, fs, units, "
                     "rpm, bearing, label, ...); a row's values override the command's")
    imp.add_argument("--format", help="the file's format when its extension does not say: "
                     + "|".join(FORMATS))
    imp.add_argument("--channel", help="the channel: a column name or 0-based index, a "
                     "MATLAB variable or dotted field (rec.accel), a TDMS 'Group/Channel', an "
                     "HDF5 dataset's path (group/accel); "
                     "or a pattern matching one ('*_DE_time', for a batch of files)")
    imp.add_argument("--fs", help="sample rate in Hz, or the field holding it (rec.fs), or "
                     "a column of times (time_s: the rate of its uniform grid); "
                     "read from WAV, FLAC, TDMS and UFF files")
    imp.add_argument("--units", help="the samples' units: g, m/s2, "
                     "mm/s2 or V (default: the unit the file declares for the channel, "
                     "where it does, else g)")
    imp.add_argument("--sensitivity-mv-per-g", type=float, help="with --units V: the "
                     "accelerometer's sensitivity")
    imp.add_argument("--scale", type=float, default=1.0, help="multiply the file's samples "
                     "by this first: a WAV's or an ADC's full scale in --units (default 1)")
    imp.add_argument("--start-s", type=float, help="keep the file from this time (s)")
    imp.add_argument("--end-s", type=float, help="keep the file up to this time (s): with "
                     "--start-s, a stretch without a dropout, a run-up or a clipped burst")
    speed = imp.add_mutually_exclusive_group()
    speed.add_argument("--rpm", help="shaft speed in rpm: a number, the field holding it, "
                       "or a channel of speeds beside the samples (one a sample)")
    speed.add_argument("--shaft-hz", type=float, help="constant shaft speed in Hz")
    speed.add_argument("--tacho", metavar="NAME", help="a tachometer channel of the same "
                       "file: the speed from its pulses")
    imp.add_argument("--ppr", type=int, default=1, help="tachometer pulses per revolution")
    imp.add_argument("--preset", help="the machine's gearbox (docs/presets.md)")
    imp.add_argument("--params", metavar="FILE.yaml", help="the machine's parameters")
    imp.add_argument("--bearing", action="append", default=[], metavar="[B=]NAME",
                     help="bearing 1's designation from the catalogue (6205-2RS, 6203-2RS, "
                     "ER-10K, ER-16K, ZA-2115, UER204; with or without suffix), or another "
                     "bearing's as 1b=6203 (repeatable)")
    imp.add_argument("--bearing-geometry", metavar="n,d_mm,D_mm,alpha_deg",
                     help="bearing 1's geometry when it is not in the catalogue")
    imp.add_argument("--label", help="the truth, if known: none, outer, inner, ball, cage "
                     "(default: unknown)")
    imp.add_argument("--resample-hz", type=float, metavar="N", help="write the recording "
                     "at N Hz (polyphase, anti-aliased below N/2; N over the file's rate a "
                     "ratio of integers up to 1000): to read a file as a model trained at "
                     "another rate does, or to shrink a fast one")
    imp.add_argument("--quiet", action="store_true", help="no progress bar")
    imp.set_defaults(func=cmd_import)


def add_diagnose(sub: Any) -> None:
    dg = sub.add_parser("diagnose", help="name the fault of a recording from its signal, "
                        "with the evidence (bearings by envelope analysis)")
    dg.add_argument("recording", help="rosbag2 directory or .mcap file")
    dg.add_argument("--json", action="store_true", help="print one JSON object")
    dg.add_argument("-o", "--output", help="figure of the spectrum that decided (.png, .svg, "
                    ".pdf)")
    dg.add_argument("--window", type=float, default=0.0, help="seconds at the end of the "
                    "recording to diagnose (default: all of it)")
    dg.add_argument("--namespace", help="the gearbox's namespace, if the recording has several")
    dg.add_argument("--line-hz", type=float, default=None, help="the driving induction "
                    "motor's line frequency (50, 60), for the broken-rotor-bar reading "
                    "(default: the recording's motor if it was simulated with one; none for "
                    "a measurement)")
    dg.add_argument("--methods", help="the envelope methods read, comma separated, from "
                    "raw (the record as it is: Smith & Randall's method 1), drs (its random "
                    "part), cpw, drs_kurtogram (default: drs,cpw,drs_kurtogram; cpw,"
                    "drs_kurtogram where the gears are known)")
    dg.set_defaults(func=cmd_diagnose)


def _options(args: argparse.Namespace, file: str, output: str, row: dict[str, str] | None
             ) -> Any:
    from gear_sim_ros.apps.import_options import OPTIONS, ImportOptions

    given: dict[str, Any] = {f.name: getattr(args, f.name) for f in fields(ImportOptions)
                             if f.name not in ("file", "output") and hasattr(args, f.name)}
    if args.tacho:
        given["rpm"] = None
    for key, value in (row or {}).items():
        key = key.strip().replace("-", "_")
        value = (value or "").strip()
        if key in ("file", "output") or not value:
            continue
        if key not in OPTIONS:
            continue
        if key == "bearing":
            given[key] = [v for v in value.split(";") if v]
        elif key in ("sensitivity_mv_per_g", "scale", "shaft_hz", "resample_hz", "ppr",
                     "start_s", "end_s"):
            try:
                given[key] = int(value) if key == "ppr" else float(value)
            except ValueError:
                raise GearSimError(f"--manifest: {file}: column {key!r} = {value!r}: expected "
                                   f"{'an integer' if key == 'ppr' else 'a number'}") from None
        else:
            given[key] = value
    return ImportOptions(file=file, output=output, **given)


def _jobs(args: argparse.Namespace) -> list[Any]:
    """One ImportOptions per file: the command line's, or the manifest's rows over them."""
    rows: list[tuple[str, dict[str, str] | None]] = [(f, None) for f in args.files]
    unknown: set[str] = set()
    if args.manifest:
        from gear_sim_ros.apps.import_options import OPTIONS

        path = Path(args.manifest)
        try:
            with open(path, newline="") as fh:
                reader = csv.DictReader(fh)
                if not reader.fieldnames or "file" not in reader.fieldnames:
                    raise GearSimError(f"--manifest {path}: needs a column 'file' (and "
                                       f"columns named as the options: {', '.join(OPTIONS)})")
                unknown = {c for c in reader.fieldnames
                           if c.strip().replace("-", "_") not in OPTIONS}
                for row in reader:
                    name = (row.get("file") or "").strip()
                    if not name:
                        continue
                    where = Path(name) if Path(name).is_absolute() else path.parent / name
                    rows.append((str(where), row))
        except OSError as exc:
            raise GearSimError(f"--manifest {path}: {exc.strerror}") from None
    if unknown:
        print(f"gear_sim: import: manifest columns that are no option, not used: "
              f"{', '.join(sorted(unknown))}", file=sys.stderr)
    if not rows:
        raise GearSimError("import: no file given (FILE ... or --manifest FILE)")
    if not args.output:
        raise GearSimError("import: -o OUTPUT is required (a recording, or a directory)")
    out_dir = Path(args.output)
    if (out_dir / "metadata.yaml").is_file():
        # a recording is a directory too: writing into it would bury a second recording
        # inside the first, where no tool looks for it
        raise GearSimError(f"-o {out_dir}: a recording already (it holds metadata.yaml), "
                           "not overwriting; give a new name, or a directory to import into")
    into_dir = len(rows) > 1 or args.output.endswith("/") or out_dir.is_dir()
    if into_dir and out_dir.exists() and not out_dir.is_dir():
        raise GearSimError(f"-o {out_dir}: not a directory")
    jobs = []
    by_target: dict[Path, str] = {}
    for name, given in rows:
        output = (given or {}).get("output", "").strip()
        target = (out_dir / (output or Path(name).stem)) if into_dir else Path(args.output)
        if target in by_target:
            raise GearSimError(f"import: {by_target[target]} and {name} would both be written "
                               f"to {target}; give each its own output (a manifest's "
                               "'output' column), nothing was imported")
        by_target[target] = name
        jobs.append(_options(args, name, str(target), given))
    if into_dir:
        out_dir.mkdir(parents=True, exist_ok=True)
    return jobs


def cmd_import(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from gear_sim_ros.apps.cli.common import no_progress_bar
    from gear_sim_ros.apps.importer import import_file

    jobs = _jobs(args)
    failed = 0
    single = len(jobs) == 1
    with tqdm(total=len(jobs), unit="file", desc="import", file=sys.stderr,
              disable=no_progress_bar(args.quiet) or single) as bar:
        for job in jobs:
            try:
                got = import_file(job)
            except GearSimError as exc:
                if single:
                    raise
                failed += 1
                where = "" if str(exc).startswith(job.file) else f"{job.file}: "
                tqdm.write(f"gear_sim: import: {where}{exc}", file=sys.stderr)
            else:
                clip = "".join(
                    f"; {len(runs)} {what} sections (the first at {runs[0][0]:.3f} s), "
                    "marked in gear/condition"
                    for what, runs in (("clipped", got.clipped), ("flat (stuck)", got.flat))
                    if runs)
                tqdm.write(f"gear_sim: imported {job.file} -> {got.output}: {got.samples} "
                           f"samples at {got.fs_hz:g} Hz, {got.speed_rpm:.1f} rpm "
                           f"({got.tacho} tacho){clip}", file=sys.stderr)
                for note in got.notes:
                    tqdm.write(f"gear_sim: import: {job.file}: note: {note}", file=sys.stderr)
            bar.update()
    if failed:
        print(f"gear_sim: import: {failed} of {len(jobs)} files not imported (nothing "
              "written for them)", file=sys.stderr)
        return 2
    return 0


def cmd_diagnose(args: argparse.Namespace) -> int:
    from gear_sim_ros.apps.diagnose import diagnose_recording, plot_diagnosis

    if not args.window >= 0:
        raise GearSimError(f"--window {args.window!r}: expected seconds >= 0 (0: all)")
    if args.line_hz is not None and not 1.0 <= args.line_hz <= 400.0:
        raise GearSimError(f"--line-hz {args.line_hz!r}: expected a line frequency in "
                           "[1, 400] Hz (50 or 60 on the mains)")
    methods = (None if args.methods is None else
               tuple(m.strip() for m in args.methods.split(",") if m.strip()))
    result = diagnose_recording(args.recording, args.namespace or "", args.window,
                                args.line_hz, methods=methods)
    if args.output:
        plot_diagnosis(result, args.output)
    if args.json:
        print(json.dumps(result.summary(), indent=None))
    else:
        for line in result.report():
            print(line)
    for note in result.notes:
        print(f"gear_sim: diagnose: {note}", file=sys.stderr)
    if args.output:
        print(f"gear_sim: wrote {args.output}", file=sys.stderr)
    return 0
