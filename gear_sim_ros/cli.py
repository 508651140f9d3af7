"""`gear_sim`: simulate offline and print the schema.

    gear_sim simulate --set ra1=3.2 --set ra2=3.2 --duration 3000 --settle 1000 -o run.npz
    gear_sim params --markdown        # the parameter table of the README
    gear_sim params --yaml            # config/gear_sim.yaml
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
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


def _positive(name: str, value: float, allow_zero: bool = False) -> float:
    ok = math.isfinite(value) and (value >= 0 if allow_zero else value > 0)
    if not ok:
        bound = ">= 0" if allow_zero else "> 0"
        raise GearSimError(f"{name} = {value!r}: expected a finite number {bound} (tau)")
    return value


def cmd_simulate(args: argparse.Namespace) -> int:
    from gear_sim_ros.analysis.summary import steady_state
    from gear_sim_ros.model.integrator import simulate

    overrides = _overrides(args)
    duration = _positive("--duration", args.duration)
    settle = _positive("--settle", args.settle, allow_zero=True)
    if settle >= duration:
        raise GearSimError(f"--settle {settle} must be shorter than --duration {duration}")
    if args.output:
        _check_output(args.output)
    run = simulate(overrides, duration)
    if not run.finite:
        raise GearSimError("the state became non-finite; check the parameters")
    params = resolve(overrides)
    summary = steady_state(run.tau, run.p, run.mesh_force, run.backlash, float(params["fm"]),
                           settle, _backlash_model(params))
    if args.output:
        _write(run, args.output, params)
    out: dict[str, Any] = {"parameters": params, "duration_tau": duration, "settle_tau": settle,
                           "events": run.events, **summary.as_dict()}
    json.dump(out, sys.stdout, indent=2)
    sys.stdout.write("\n")
    return 0


def _backlash_model(params: dict[str, ParamValue]) -> int:
    from gear_sim_ros.model.gear_pair import BACKLASH_MODELS

    return BACKLASH_MODELS[str(params["backlash_model"])]


def _check_output(path: str) -> None:
    suffix = path.lower().rsplit(".", 1)[-1] if "." in path else ""
    if suffix not in ("npz", "csv"):
        raise GearSimError(f"{path}: unknown output format; use .npz or .csv")


def _write(run: Any, path: str, params: dict[str, ParamValue]) -> None:
    from gear_sim_ros.io.arrays import write_block

    write_block(run, path)


def cmd_params(args: argparse.Namespace) -> int:
    if args.yaml:
        from gear_sim_ros.io.paramfile import config_yaml

        sys.stdout.write(config_yaml())
        return 0
    rows = ["| name | default | unit | allowed | live | description |",
            "|---|---|---|---|---|---|"]
    for s in SCHEMA:
        live = "no" if s.read_only else "yes"
        rows.append(f"| `{s.name}` | {s.default} | {s.unit} | {s.allowed()} | {live} "
                    f"| {s.description} |")
    sys.stdout.write("\n".join(rows) + "\n")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="gear_sim", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    sim = sub.add_parser("simulate", help="integrate offline, print the steady-state summary")
    sim.add_argument("--set", action="append", metavar="NAME=VALUE",
                     help="set a schema parameter (repeatable)")
    sim.add_argument("--params", metavar="FILE.yaml", help="parameter file (plain or ROS form)")
    sim.add_argument("--duration", type=float, default=3000.0, help="run length in tau")
    sim.add_argument("--settle", type=float, default=1000.0,
                     help="transient skipped by the summary, in tau")
    sim.add_argument("--output", "-o", metavar="FILE", help="write the samples (.npz, .csv)")
    sim.set_defaults(func=cmd_simulate)
    par = sub.add_parser("params", help="print the parameter schema")
    par.add_argument("--yaml", action="store_true", help="as config/gear_sim.yaml")
    par.add_argument("--markdown", action="store_true", help="as a Markdown table (default)")
    par.set_defaults(func=cmd_params)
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
