"""`gear_sim`: simulate offline, read and analyse recordings, print the schema.

    gear_sim simulate --set ra1=3.2 --set ra2=3.2 --duration 3000 --settle 1000 -o run.npz
    gear_sim indicators REC.mcap -o indicators.csv
    gear_sim report --trend REC.mcap -o trend.png
    gear_sim params --markdown        # the parameter table of docs/parameters.md
    gear_sim params --yaml            # config/gear_sim.yaml
    gear_sim layout -o docs/foxglove/gear_sim.json   # the Foxglove layout
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from gear_sim_ros.apps.cli.analysis import cmd_indicators, cmd_report, cmd_sweep
from gear_sim_ros.apps.cli.fleet import cmd_dataset
from gear_sim_ros.apps.cli.measurements import add_diagnose, add_import
from gear_sim_ros.apps.cli.recordings import cmd_info, cmd_recover
from gear_sim_ros.apps.cli.schema import cmd_layout, cmd_params, cmd_presets
from gear_sim_ros.apps.cli.simulate import cmd_replay, cmd_simulate
from gear_sim_ros.errors import GearSimError


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="gear_sim", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    sim = sub.add_parser("simulate", help="integrate offline, print the steady-state summary")
    sim.add_argument("--set", action="append", metavar="NAME=VALUE",
                     help="set a schema parameter (repeatable)")
    sim.add_argument("--preset", metavar="NAME", help="start from a named gearbox (docs/"
                     "presets.md); --params and --set apply over it")
    sim.add_argument("--params", metavar="FILE.yaml", help="parameter file (plain or ROS form)")
    sim.add_argument("--duration", type=float, help="run length in tau (default 3000, or the "
                     "scenario's length)")
    sim.add_argument("--scenario", metavar="FILE.yaml", help="run a scenario: a timeline of "
                     "steps and ramps of parameters, faults included")
    sim.add_argument("--duration-s", type=float, help="run length in seconds of simulated "
                     "time (instead of --duration)")
    sim.add_argument("--settle", type=float, default=None,
                     help="transient skipped by the summary, in tau (default 1000, or half "
                          "of a shorter run)")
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
    par.add_argument("--preset", metavar="NAME", help="with --yaml: a params file of that "
                     "preset's values (config/preset_NAME.yaml)")
    par.set_defaults(func=cmd_params)
    grs = sub.add_parser("gears", help="every gear of every stage on its own shaft's "
                         "synchronous average: one CSV row of indicators per gear")
    _recording_window(grs, ".csv (default: standard output)", 5.0, "averaged ")
    grs.set_defaults(func=_gears)
    env = sub.add_parser("envelope", help="kurtogram and squared envelope spectrum of a "
                         "recording's acceleration, each bearing's defect frequencies marked")
    _recording_window(env, ".png, .svg or .pdf", 2.0, "", required=True)
    env.add_argument("--band", metavar="LOW,HIGH", help="the band in Hz, or 'kurtogram' for "
                     "the fast kurtogram's most impulsive band (default: the recording's "
                     "envelope_band_low_hz, envelope_band_high_hz, as the live indicators)")
    env.set_defaults(func=_envelope)
    pre = sub.add_parser("presets", help="run every preset and print the levels it gives "
                         "(the table of docs/presets.md)")
    pre.add_argument("--seconds", type=float, default=3.0, help="simulated seconds per preset")
    pre.set_defaults(func=cmd_presets)
    add_import(sub)
    add_diagnose(sub)
    lay = sub.add_parser("layout", help="the Foxglove layout (JSON) of a gearbox's live view")
    lay.add_argument("--namespace", default="/", help="the gearbox's namespace (default /)")
    lay.add_argument("--format", choices=("foxglove", "lichtblick"), default="foxglove",
                     help="foxglove: the Foxglove app's form (Layouts -> Import); "
                     "lichtblick: the Studio form Lichtblick imports (default foxglove)")
    lay.add_argument("-o", "--output", help="file to write (default: standard output)")
    lay.set_defaults(func=cmd_layout)
    return parser


def _recording_window(p: argparse.ArgumentParser, output: str, window_s: float, what: str,
                      required: bool = False) -> None:
    """The arguments of a command that analyses the end of one recording."""
    p.add_argument("recording", help="rosbag2 directory or .mcap file")
    p.add_argument("-o", "--output", required=required, help=output)
    p.add_argument("--window", type=float, default=window_s, help="seconds at the end of the "
                   f"recording {what}(default {window_s:g})")
    p.add_argument("--namespace", help="the gearbox's namespace, if the recording has several")


def _gears(args: argparse.Namespace) -> int:
    from gear_sim_ros.apps.gear_table import cmd_gears

    return cmd_gears(args)


def _envelope(args: argparse.Namespace) -> int:
    from gear_sim_ros.apps.envelope_report import cmd_envelope

    return cmd_envelope(args)


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        code = int(args.func(args))
        sys.stdout.flush()
        return code
    except GearSimError as exc:
        print(f"gear_sim: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:
        # the reader (head, less) went away: stop quietly, as a Unix filter does; point
        # stdout at /dev/null so that the interpreter's own flush at exit does not fail again
        import os

        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141

