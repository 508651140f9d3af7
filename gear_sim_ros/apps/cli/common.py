"""Helpers that the gear_sim commands share: parameter overrides, checks, the progress bar."""

from __future__ import annotations

import argparse
import math
import sys

from gear_sim_ros.errors import GearSimError
from gear_sim_ros.model.schema import ParamValue, parse_assignment, resolve


def _overrides(args: argparse.Namespace) -> dict[str, ParamValue]:
    from gear_sim_ros.io.paramfile import load_params

    values: dict[str, ParamValue] = {}
    if getattr(args, "preset", None):
        values["preset"] = args.preset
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


def no_progress_bar(quiet: bool) -> bool:
    """Whether a command's progress bar stays off: with --quiet, and where standard error
    is no terminal (a log file, a pipe, CI), as pip's and tqdm's own default do: there a
    bar is a run of carriage returns that interleaves with each item's line."""
    return quiet or not sys.stderr.isatty()
