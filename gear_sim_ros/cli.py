"""`gear_sim`: simulate offline, read and analyse recordings, print the schema.

    gear_sim simulate --set ra1=3.2 --set ra2=3.2 --duration 3000 --settle 1000 -o run.npz
    gear_sim indicators REC.mcap -o indicators.csv
    gear_sim report --trend REC.mcap -o trend.png
    gear_sim params --markdown        # the parameter table of the README
    gear_sim params --yaml            # config/gear_sim.yaml
    gear_sim layout -o docs/foxglove/gear_sim.json   # the Foxglove layout
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

from gear_sim_ros.errors import GearSimError
from gear_sim_ros.model.schema import SCHEMA, ParamValue, parse_assignment, resolve


def _overrides(args: argparse.Namespace) -> dict[str, ParamValue]:
    from gear_sim_ros.io.paramfile import load_params

    values: dict[str, ParamValue] = {}
    if args.params:
        values.update(load_params(args.params))
    for text in args.set or []:
        name, value = parse_assignment(text)
        values[name] = value
    resolve(values)
    return values


def _positive(name: str, value: float, allow_zero: bool = False, unit: str = "tau") -> float:
    ok = math.isfinite(value) and (value >= 0 if allow_zero else value > 0)
    if not ok:
        bound = ">= 0" if allow_zero else "> 0"
        raise GearSimError(f"{name} = {value!r}: expected a finite number {bound} ({unit})")
    return value


def cmd_simulate(args: argparse.Namespace) -> int:
    from gear_sim_ros.analysis.summary import physical_summary, steady_state
    from gear_sim_ros.model.integrator import Block
    from gear_sim_ros.model.runner import GearboxRun
    from gear_sim_ros.model.scenario import Scenario

    overrides = _overrides(args)
    scenario = Scenario.load(args.scenario) if args.scenario else None
    box = GearboxRun(overrides, scenario)
    params = dict(box.params)
    f_n = float(params["natural_frequency_hz"])
    if args.duration_s is not None:
        duration = _positive("--duration-s", args.duration_s, unit="s") * 2 * math.pi * f_n
    elif scenario is not None and args.duration is None:
        duration = max(scenario.duration_s, 1.0) * 2 * math.pi * f_n
    else:
        duration = _positive("--duration", 3000.0 if args.duration is None else args.duration)
    settle = _positive("--settle", args.settle, allow_zero=True)
    if settle >= duration:
        raise GearSimError(f"--settle {settle} tau must be shorter than the run "
                           f"({duration:g} tau)")
    if args.output:
        _check_output(args.output)
    block = max(1, round(float(params["sample_rate_hz"]) / float(params["publish_rate_hz"])))
    total = max(1, math.floor(duration / box.integ.sample_step_tau + 1e-9) + 1)

    def stream() -> Iterator[Block]:  # the node's blocks, so a recording is cut as a live one
        left = total
        while left > 0:
            blk = box.step(min(block, left))
            left -= len(blk)
            if not blk.finite:
                raise GearSimError("the state became non-finite; check the parameters")
            yield blk

    out: dict[str, Any] = {"parameters": params, "duration_tau": duration,
                           "duration_s": duration / (2 * math.pi * f_n)}
    if scenario is not None:
        # A scenario changes the gearbox as it runs: stream it to the recording in
        # constant memory, and report the run instead of one steady state.
        if args.output and Path(args.output).suffix.lower() not in (".npz", ".csv"):
            from gear_sim_ros.io.offline import write_blocks

            count = write_blocks(args.output, stream(), params, conditions=box.pop_conditions)
        else:
            count = sum(len(b) for b in stream())
        out.update({"scenario": scenario.path, "events": len(scenario.events),
                    "messages_or_samples": count, "final_condition":
                    box.condition(duration / (2 * math.pi * f_n))})
    else:
        blocks = list(stream())
        run = Block.concatenate(blocks)
        summary = steady_state(run.tau, run.p, run.mesh_force, run.backlash,
                               float(params["fm"]), settle, _backlash_model(params))
        if args.output:
            _write(run, blocks, args.output, params, box.pop_conditions)
        out.update({"settle_tau": settle, "events": run.events, **summary.as_dict(),
                    "physical": physical_summary(params, run, settle)})
    json.dump(out, sys.stdout, indent=2, default=str)
    sys.stdout.write("\n")
    return 0


def _backlash_model(params: dict[str, ParamValue]) -> int:
    from gear_sim_ros.model.gear_pair import BACKLASH_MODELS

    return BACKLASH_MODELS[str(params["backlash_model"])]


def _check_output(path: str) -> None:
    from pathlib import Path

    p = Path(path)
    if p.suffix.lower() in (".npz", ".csv", ".mcap"):
        if not p.parent.is_dir():
            raise GearSimError(f"{path}: directory {p.parent} does not exist")
        if p.suffix.lower() == ".mcap" and p.exists():
            raise GearSimError(f"{path} exists already, not overwriting")
        return
    if p.suffix:
        raise GearSimError(f"{path}: unknown output format '{p.suffix}'; use .npz, .csv, .mcap "
                           "or a directory name (rosbag2)")
    if p.exists():
        raise GearSimError(f"{path} exists already, not overwriting")
    if not (p.parent if str(p.parent) else Path(".")).is_dir():
        raise GearSimError(f"{path}: directory {p.parent} does not exist")


def _write(run: Any, blocks: list[Any], path: str, params: dict[str, ParamValue],
           conditions: Any = None) -> None:
    from pathlib import Path

    if Path(path).suffix.lower() in (".npz", ".csv"):
        from gear_sim_ros.io.arrays import write_block

        write_block(run, path)
        return
    from gear_sim_ros.io.offline import write_blocks

    write_blocks(path, blocks, params, conditions=conditions)


def cmd_replay(args: argparse.Namespace) -> int:
    from gear_sim_ros.nodes.replay import replay

    stats = replay(args.recording, rate=args.rate, topics=args.topics, loop=args.loop,
                   delay_s=args.delay, wait_for_subscribers=args.wait_for_subscribers)
    for line in stats.problems:
        print(f"gear_sim: replay skipped {line}", file=sys.stderr)
    note = " (the recording is damaged; replayed every intact message)" if stats.problems else ""
    print(f"gear_sim: replayed {stats.messages} messages in {stats.loops} pass(es){note}",
          file=sys.stderr)
    return 0


def cmd_info(args: argparse.Namespace) -> int:
    from gear_sim_ros.io.reader import Recording

    rec = Recording(args.recording)
    counts: dict[str, list[Any]] = {}
    first = last = None
    for m in rec.messages():
        entry = counts.setdefault(m.topic, [m.msgtype, 0])
        entry[1] += 1
        first = m.log_time_ns if first is None else min(first, m.log_time_ns)
        last = m.log_time_ns if last is None else max(last, m.log_time_ns)
    total = sum(c[1] for c in counts.values())
    duration = (last - first) / 1e9 if first is not None and last is not None else 0.0
    print(f"file:      {rec.file}")
    print(f"duration:  {duration:.3f} s")
    print(f"messages:  {total}")
    if not rec.damage:
        print("complete:  yes")
    else:
        kinds = sorted({d.kind for d in rec.damage})
        print(f"complete:  no, {' and '.join(kinds)}; every intact message is listed below; "
              "`gear_sim recover` writes them to a complete recording beside this one")
        for line in rec.problems():
            print(f"  {line}")
    for topic, (msgtype, n) in sorted(counts.items()):
        print(f"  {topic:32s} {msgtype:36s} {n:8d}")
    for topic in sorted(t for t in counts if t.endswith("/gear/condition")):
        ns = topic[: -len("/gear/condition")]
        print(f"condition changes{f' ({ns})' if ns else ''}:")
        for c in rec.conditions(ns):
            faults = "; ".join(f"{f['type']} gear {f['gear']} tooth {f['tooth']} "
                               f"{f['severity']:g}{f.get('unit') or ''} (onset {f['onset_s']:g} s)"
                               for f in c.get("faults", [])) or "healthy"
            w = c.get("wear", {})
            print(f"  {float(c['time_s']):10.3f} s  [{c.get('scenario_step', '')}]  {faults}; "
                  f"Ra {w.get('ra1', 0):g}/{w.get('ra2', 0):g} um, D {w.get('d1', 0):g}/"
                  f"{w.get('d2', 0):g}")
    return 0


def cmd_recover(args: argparse.Namespace) -> int:
    from gear_sim_ros.io.recover import recover

    res = recover(args.recording, args.output)
    if res.output is None:
        print(f"gear_sim: {args.recording} is complete and undamaged; nothing to recover "
              f"({res.messages} messages)", file=sys.stderr)
        return 0
    print(f"gear_sim: wrote {res.messages} messages to {res.output} (complete, with summary, "
          f"index and metadata); {args.recording} is left as it was", file=sys.stderr)
    print("gear_sim: could not keep:", file=sys.stderr)
    for line in res.problems:
        print(f"  {line}", file=sys.stderr)
    return 0


def _analysis_overrides(args: argparse.Namespace) -> dict[str, ParamValue]:
    """--set NAME=VALUE of the indicator (diagnostics) parameters."""
    from gear_sim_ros.model.schema import spec

    values: dict[str, ParamValue] = {}
    for text in args.set or []:
        name, value = parse_assignment(text)
        if spec(name).scope != "diagnostics":
            raise GearSimError(f"--set {name}: not an analysis parameter; the recording fixes "
                               "the gearbox, use the diagnostics parameters (gear_sim params)")
        values[name] = value
    return values


def cmd_indicators(args: argparse.Namespace) -> int:
    from gear_sim_ros.trend import extract, write_csv

    if args.output and not args.output.lower().endswith(".csv"):
        raise GearSimError(f"-o {args.output}: indicators are written as .csv")
    ex = extract(args.recording, args.signal, args.namespace or "", _analysis_overrides(args))
    for problem in ex.problems:
        print(f"gear_sim: indicators: {problem}", file=sys.stderr)
    if args.output:
        write_csv(ex, args.output)
        print(f"gear_sim: wrote {len(ex.rows)} windows to {args.output}", file=sys.stderr)
        _print_first_alarms(ex, args)
    else:
        import csv

        from gear_sim_ros.trend import COLUMNS

        w = csv.DictWriter(sys.stdout, fieldnames=COLUMNS, extrasaction="ignore")
        w.writeheader()
        w.writerows(ex.rows)
    return 0


def _print_first_alarms(ex: Any, args: argparse.Namespace) -> None:
    """Which indicator reached its derived WARN threshold first, and the ground truth then."""
    from gear_sim_ros.model.schema import defaults
    from gear_sim_ros.trend import first_alarms

    sigma = float({**defaults(["diagnostics"]), **_analysis_overrides(args)}[
        "indicator_warn_sigma"])
    alarms = first_alarms(ex, sigma)
    if not alarms:
        print(f"gear_sim: no indicator of shaft 1 reached baseline mean + {sigma:g} sd",
              file=sys.stderr)
    for a in alarms:
        truth = ", ".join(f"{k} {v:g}" for k, v in a["faults"].items()) or "no fault recorded"
        print(f"gear_sim: first WARN of {a['indicator']:<16} at {a['time_s']:9.3f} s "
              f"({a['value']:.4g} >= {a['threshold']:.4g}); {truth}", file=sys.stderr)


def cmd_report(args: argparse.Namespace) -> int:
    from gear_sim_ros.report import write_report

    if args.trend:
        from gear_sim_ros.model.schema import defaults
        from gear_sim_ros.trend import extract, plot_trend

        if args.recordings:
            raise GearSimError("--trend takes one recording: give it after --trend, no others")
        over = _analysis_overrides(args)
        ex = extract(args.trend, args.signal, args.namespace or "", over)
        sigma = float({**defaults(["diagnostics"]), **over}["indicator_warn_sigma"])
        plot_trend(ex, args.output, sigma)
        for problem in ex.problems:
            print(f"gear_sim: report: {problem}", file=sys.stderr)
        print(f"gear_sim: wrote {args.output} ({len(ex.rows)} windows)", file=sys.stderr)
        return 0
    if not args.recordings:
        raise GearSimError("report needs recordings (or --trend REC)")

    if not math.isfinite(args.window) or args.window <= 0:
        raise GearSimError(f"--window {args.window!r}: expected a finite number > 0 (seconds)")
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
    from pathlib import Path

    from tqdm import tqdm

    from gear_sim_ros.report import check_figure_path
    from gear_sim_ros.sweep import SweepSpec, plot, run_sweep, write_csv

    out = check_figure_path(args.output)
    if args.jobs is not None and args.jobs < 1:
        raise GearSimError(f"--jobs {args.jobs}: expected 1 or more")
    sweep = SweepSpec.parse(args.range, _overrides(args), args.duration, args.settle)
    total = len(sweep.values) * (2 if args.mode == "continuation" else 1)
    with tqdm(total=total, unit="pt", desc=f"sweep {sweep.name}", file=sys.stderr,
              disable=args.quiet) as bar:
        result = run_sweep(sweep, args.mode, args.jobs, args.scheduler, bar.update)
    csv_path = Path(args.csv) if args.csv else out.with_suffix(".csv")
    write_csv(result, csv_path)
    plot(result, out)
    print(f"gear_sim: wrote {out} and {csv_path}", file=sys.stderr)
    return 0


def cmd_dataset(args: argparse.Namespace) -> int:
    if args.jobs is not None and args.jobs < 1:
        raise GearSimError(f"--jobs {args.jobs}: expected 1 or more")
    pool = None
    if (args.jobs or 1) > 1 and not args.scheduler and args.unit is None:
        from gear_sim_ros import workers

        pool = workers.start(args.jobs)     # warming up while this process loads
    try:
        return _dataset(args, pool)
    finally:
        if pool is not None:
            pool.shutdown(cancel_futures=True)


def _dataset(args: argparse.Namespace, pool: ProcessPoolExecutor | None) -> int:
    from tqdm import tqdm

    from gear_sim_ros.dataset import generate, unit_name
    from gear_sim_ros.model.population import Population

    pop = Population.load(args.spec)        # every unit checked before any runs
    out = Path(args.output)
    total = 1 if args.unit is not None else pop.units
    with tqdm(total=total, unit="unit", desc=f"dataset {Path(args.spec).name}",
              file=sys.stderr, disable=args.quiet) as bar:
        manifest = generate(pop, out, args.jobs or 1, args.scheduler, args.unit, bar.update,
                            pool)
    failed = manifest["failed"]
    for f in failed:
        print(f"gear_sim: dataset: unit {f['unit']} (seed {f['seed']}) failed: {f['error']}",
              file=sys.stderr)
    if args.unit is not None:
        print(f"gear_sim: unit {args.unit}: {out / 'units' / unit_name(args.unit)}.mcap "
              f"(scenario {out / 'units' / unit_name(args.unit)}.yaml)", file=sys.stderr)
    print(f"gear_sim: {manifest['finished']} of {pop.units} units in {out} "
          f"({len(failed)} failed){'' if manifest['complete'] else '; run again to finish'}",
          file=sys.stderr)
    return 0


def cmd_params(args: argparse.Namespace) -> int:
    if args.yaml:
        from gear_sim_ros.io.paramfile import config_yaml

        sys.stdout.write(config_yaml())
        return 0
    from gear_sim_ros.model.schema import NODE_SCOPES

    rows = ["| name | node | default | unit | allowed | live | derived | description |",
            "|---|---|---|---|---|---|---|---|"]
    for s in SCHEMA:
        live = "no (read-only)" if s.read_only else "yes"
        node = next(n for n, scopes in NODE_SCOPES.items() if s.scope in scopes)
        default = str(s.default).lower() if isinstance(s.default, bool) else (
            f"{s.default:.6g}" if isinstance(s.default, float) else s.default)
        derived = f"when configure_by = {s.derived_in}" if s.derived_in else ""
        rows.append(f"| `{s.name}` | {node} | {default} | {s.unit} | {s.allowed()} | {live} "
                    f"| {derived} | {s.description} |")
    sys.stdout.write("\n".join(rows) + "\n")
    return 0


def cmd_layout(args: argparse.Namespace) -> int:
    from gear_sim_ros.foxglove_layout import to_json, to_lichtblick_json

    text = (to_lichtblick_json if args.format == "lichtblick" else to_json)(args.namespace)
    if args.output in (None, "-"):
        sys.stdout.write(text)
        return 0
    try:
        Path(args.output).write_text(text)
    except OSError as exc:
        raise GearSimError(f"{args.output}: cannot write the layout: {exc.strerror}") from None
    print(f"gear_sim: wrote {args.output}", file=sys.stderr)
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="gear_sim", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    sim = sub.add_parser("simulate", help="integrate offline, print the steady-state summary")
    sim.add_argument("--set", action="append", metavar="NAME=VALUE",
                     help="set a schema parameter (repeatable)")
    sim.add_argument("--params", metavar="FILE.yaml", help="parameter file (plain or ROS form)")
    sim.add_argument("--duration", type=float, help="run length in tau (default 3000, or the "
                     "scenario's length)")
    sim.add_argument("--scenario", metavar="FILE.yaml", help="run a scenario: a timeline of "
                     "steps and ramps of parameters, faults included")
    sim.add_argument("--duration-s", type=float, help="run length in seconds of simulated "
                     "time (instead of --duration)")
    sim.add_argument("--settle", type=float, default=1000.0,
                     help="transient skipped by the summary, in tau")
    sim.add_argument("--output", "-o", metavar="PATH",
                     help="write the samples: .npz, .csv, .mcap, or a rosbag2 directory name")
    sim.set_defaults(func=cmd_simulate)
    rep = sub.add_parser("replay", help="republish a recording with its original timing")
    rep.add_argument("recording", help="rosbag2 directory or .mcap file")
    rep.add_argument("--rate", type=float, default=1.0,
                     help="playback speed factor; 0 plays as fast as possible")
    rep.add_argument("--topics", nargs="+", metavar="TOPIC", help="only these topics")
    rep.add_argument("--loop", action="store_true", help="play again from the start until ^C")
    rep.add_argument("--delay", type=float, default=1.0,
                     help="seconds between opening the publishers and the first message, for "
                          "subscribers to match (default 1)")
    rep.add_argument("--wait-for-subscribers", action="store_true",
                     help="before playing, wait until every topic has a subscriber")
    rep.set_defaults(func=cmd_replay)
    inf = sub.add_parser("info", help="summarise a recording (like ros2 bag info)")
    inf.add_argument("recording")
    inf.set_defaults(func=cmd_info)
    rec = sub.add_parser("recover", help="copy every intact message of a damaged or killed "
                         "recording into a complete one beside it (the original is kept)")
    rec.add_argument("recording")
    rec.add_argument("-o", "--output", help="where to write (default: beside it, "
                     "NAME_recovered or NAME_recovered.mcap)")
    rec.set_defaults(func=cmd_recover)
    ind = sub.add_parser("indicators", help="condition indicators per window of a recording, "
                         "as CSV (FM0, FM4, M6A, M8A, NA4, NB4, ER, SER, ...)")
    ind.add_argument("recording", help="rosbag2 directory or .mcap file")
    ind.add_argument("--signal", choices=("acceleration", "p"), default="acceleration",
                     help="the casing accelerometer (default) or the transmission error p'")
    ind.add_argument("-o", "--output", metavar="OUT.csv", help="CSV file (default: stdout)")
    ind.add_argument("--namespace", help="gearbox namespace, when a recording holds several")
    ind.add_argument("--set", action="append", metavar="NAME=VALUE",
                     help="an analysis parameter, e.g. tsa_revolutions=20 (repeatable)")
    ind.set_defaults(func=cmd_indicators)
    rpt = sub.add_parser("report", help="the paper's four panels from recordings, or "
                         "--trend: the condition indicators against time")
    rpt.add_argument("recordings", nargs="*", help="one column per recording")
    rpt.add_argument("--trend", metavar="REC", help="plot each condition indicator of REC "
                     "against time, the ground truth (fault onset, severity) under them")
    rpt.add_argument("--signal", choices=("acceleration", "p"), default="acceleration",
                     help="with --trend: the signal analysed")
    rpt.add_argument("--set", action="append", metavar="NAME=VALUE",
                     help="with --trend: an analysis parameter (repeatable)")
    rpt.add_argument("-o", "--output", default="report.png", help=".png, .svg or .pdf")
    rpt.add_argument("--window", type=float, default=1.0,
                     help="seconds at the end of each recording to analyse (default 1)")
    rpt.add_argument("--namespace", help="gearbox namespace, when a recording holds several")
    rpt.add_argument("--segments", action="store_true",
                     help="one column per parameter setting of each recording (live changes)")
    rpt.add_argument("--at", type=float, nargs="+", metavar="T",
                     help="one column per window ending at these simulation times (s), with "
                          "the wear and faults recorded on gear/condition (scenarios)")
    rpt.set_defaults(func=cmd_report)
    swp = sub.add_parser("sweep", help="frequency response and bifurcation over a parameter")
    swp.add_argument("range", metavar="NAME=START:STOP:STEP")
    swp.add_argument("--set", action="append", metavar="NAME=VALUE",
                     help="fix a schema parameter (repeatable)")
    swp.add_argument("--params", metavar="FILE.yaml", help="parameter file (plain or ROS form)")
    swp.add_argument("--duration", type=float, default=500.0, help="tau per point")
    swp.add_argument("--settle", type=float, default=300.0, help="tau skipped per point")
    swp.add_argument("--mode", choices=("continuation", "independent"), default="continuation")
    swp.add_argument("--jobs", type=int, help="local worker processes (default: all cores)")
    swp.add_argument("--scheduler", metavar="ADDRESS",
                     help="run the points on this Dask scheduler (tcp://host:port)")
    swp.add_argument("-o", "--output", default="sweep.png", help=".png, .svg or .pdf")
    swp.add_argument("--csv", help="results table (default: beside the figure, same name)")
    swp.add_argument("--quiet", action="store_true", help="no progress bar")
    swp.set_defaults(func=cmd_sweep)
    ds = sub.add_parser("dataset", help="a labelled population of gearboxes: one recording "
                        "per unit, index.parquet, features.parquet, manifest.json")
    ds.add_argument("spec", help="population spec (YAML): units, seed, duration_s, parameters, "
                    "faults, operating, channels")
    ds.add_argument("-o", "--output", required=True, metavar="DIR", help="data set directory "
                    "(a rerun resumes it)")
    ds.add_argument("--jobs", type=int, help="local worker processes (default 1)")
    ds.add_argument("--scheduler", metavar="ADDRESS",
                    help="run the units on this Dask scheduler (tcp://host:port)")
    ds.add_argument("--unit", type=int, metavar="K", help="run unit K alone (the same files as "
                    "in the whole run)")
    ds.add_argument("--quiet", action="store_true", help="no progress bar")
    ds.set_defaults(func=cmd_dataset)
    par = sub.add_parser("params", help="print the parameter schema")
    par.add_argument("--yaml", action="store_true", help="as config/gear_sim.yaml")
    par.add_argument("--markdown", action="store_true", help="as a Markdown table (default)")
    par.set_defaults(func=cmd_params)
    lay = sub.add_parser("layout", help="the Foxglove layout (JSON) of a gearbox's live view")
    lay.add_argument("--namespace", default="/", help="the gearbox's namespace (default /)")
    lay.add_argument("--format", choices=("foxglove", "lichtblick"), default="foxglove",
                     help="foxglove: the Foxglove app's form (Layouts -> Import); "
                     "lichtblick: the Studio form Lichtblick imports (default foxglove)")
    lay.add_argument("-o", "--output", help="file to write (default: standard output)")
    lay.set_defaults(func=cmd_layout)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except GearSimError as exc:
        print(f"gear_sim: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
