"""gear_sim indicators, report and sweep: recordings and runs analysed."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

from gear_sim_ros.apps.cli.common import _analysis_overrides, _overrides, no_progress_bar
from gear_sim_ros.errors import GearSimError


def cmd_indicators(args: argparse.Namespace) -> int:
    from gear_sim_ros.apps.trend import extract, write_csv

    if args.output and not args.output.lower().endswith(".csv"):
        raise GearSimError(f"-o {args.output}: indicators are written as .csv")
    ex = extract(args.recording, args.signal, args.namespace or "", _analysis_overrides(args))
    for problem in ex.problems:
        print(f"gear_sim: indicators: {problem}", file=sys.stderr)
    for note in ex.notes:
        print(f"gear_sim: indicators: note: {note}", file=sys.stderr)
    if args.output:
        write_csv(ex, args.output)
        print(f"gear_sim: wrote {len(ex.rows)} windows to {args.output}", file=sys.stderr)
        _print_first_alarms(ex, args)
    else:
        import csv

        from gear_sim_ros.apps.trend import COLUMNS

        w = csv.DictWriter(sys.stdout, fieldnames=COLUMNS, extrasaction="ignore")
        w.writeheader()
        w.writerows(ex.rows)
    return 0


def _print_first_alarms(ex: Any, args: argparse.Namespace) -> None:
    """Which indicator reached its derived WARN threshold first, and the ground truth then."""
    from gear_sim_ros.apps.trend import first_alarms
    from gear_sim_ros.model.schema import defaults

    sigma = float({**defaults(["diagnostics"]), **_analysis_overrides(args)}[
        "indicator_warn_sigma"])
    alarms = first_alarms(ex, sigma)
    if not alarms:
        print(f"gear_sim: no indicator of any shaft reached baseline mean + {sigma:g} sd",
              file=sys.stderr)
    for a in alarms:
        truth = ", ".join(f"{k} {v:g}" for k, v in a["faults"].items()) or (
            "a measurement: its truth is what the import's --label said (gear_sim info)"
            if a["scenario_step"] == "measurement" else "no fault recorded")
        print(f"gear_sim: first WARN of {a['indicator']:<16} on shaft {a['shaft']} at "
              f"{a['time_s']:9.3f} s ({a['value']:.4g} >= {a['threshold']:.4g}); {truth}",
              file=sys.stderr)


def cmd_report(args: argparse.Namespace) -> int:
    from gear_sim_ros.apps.report import write_report

    if args.trend:
        from gear_sim_ros.apps.trend import extract, plot_trend
        from gear_sim_ros.model.schema import defaults

        if args.recordings:
            raise GearSimError("--trend takes one recording: give it after --trend, no others")
        over = _analysis_overrides(args)
        ex = extract(args.trend, args.signal, args.namespace or "", over)
        sigma = float({**defaults(["diagnostics"]), **over}["indicator_warn_sigma"])
        plot_trend(ex, args.output, sigma)
        for problem in ex.problems:
            print(f"gear_sim: report: {problem}", file=sys.stderr)
        for note in ex.notes:
            print(f"gear_sim: report: note: {note}", file=sys.stderr)
        print(f"gear_sim: wrote {args.output} ({len(ex.rows)} windows)", file=sys.stderr)
        return 0
    if not args.recordings:
        raise GearSimError("report needs recordings (or --trend REC)")

    if not math.isfinite(args.window) or args.window <= 0:
        raise GearSimError(f"--window {args.window!r}: expected a finite number > 0 (seconds)")
    from gear_sim_ros.apps.report import check_figure_path
    from gear_sim_ros.apps.report_measurement import is_measurement, measurement_report

    out = check_figure_path(args.output)     # before any recording is read
    kinds = [is_measurement(p, args.namespace or "") for p in args.recordings]
    if any(kinds):
        if not all(kinds) or args.segments or args.at:
            raise GearSimError("a measurement (no gear/p) is reported alone or with other "
                               "measurements, without --segments or --at")
        for m in measurement_report(args.recordings, out, args.window, args.namespace or ""):
            print(f"{m.name}: measurement, {m.fs_hz:g} Hz, {m.speed_rpm:.1f} rpm, RMS "
                  f"{m.rms:.4g} m/s^2, peak {m.peak:.4g} m/s^2 (last {args.window:g} s)")
        print(f"gear_sim: wrote {out}", file=sys.stderr)
        return 0
    runs = write_report(args.recordings, args.output, args.window, args.namespace or "",
                        args.segments, args.at)
    for problem in dict.fromkeys(p for run in runs for p in run.skipped):
        print(f"gear_sim: report skipped {problem}", file=sys.stderr)
    for run in runs:
        d = run.analysis.diagnosis
        print(f"{run.name}: {d.regime}, {d.contact_state}, dynamic factor "
              f"{d.dynamic_factor:.3f}, p peak-to-peak {d.peak_to_peak:.4f}")
    print(f"gear_sim: wrote {args.output}", file=sys.stderr)
    return 0


def cmd_sweep(args: argparse.Namespace) -> int:

    from tqdm import tqdm

    from gear_sim_ros.apps.report import check_figure_path
    from gear_sim_ros.apps.sweep import SweepSpec, plot, run_sweep, write_csv

    out = check_figure_path(args.output)
    if args.jobs is not None and args.jobs < 1:
        raise GearSimError(f"--jobs {args.jobs}: expected 1 or more")
    sweep = SweepSpec.parse(args.range, _overrides(args), args.duration, args.settle)
    total = len(sweep.values) * (2 if args.mode == "continuation" else 1)
    with tqdm(total=total, unit="pt", desc=f"sweep {sweep.name}", file=sys.stderr,
              disable=no_progress_bar(args.quiet)) as bar:
        result = run_sweep(sweep, args.mode, args.jobs, args.scheduler, bar.update)
    csv_path = Path(args.csv) if args.csv else out.with_suffix(".csv")
    write_csv(result, csv_path)
    plot(result, out)
    print(f"gear_sim: wrote {out} and {csv_path}", file=sys.stderr)
    return 0
