"""gear_sim simulate and replay: runs offline, and recordings republished."""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from gear_sim_ros.apps.cli.common import _overrides, _positive
from gear_sim_ros.errors import GearSimError
from gear_sim_ros.model.schema import ParamValue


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
    settle = (min(1000.0, 0.5 * duration) if args.settle is None
              else _positive("--settle", args.settle, allow_zero=True))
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
