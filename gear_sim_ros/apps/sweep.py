"""`gear_sim sweep`: frequency-response and bifurcation diagrams over any schema parameter.

    gear_sim sweep omega_h=0.2:1.3:0.01 --set ra1=1.6 --set ra2=1.6 -o sweep.png
    gear_sim sweep zeta=0.01:0.1:0.005 --mode independent --jobs 2
    gear_sim sweep omega_h=0.5:1.2:0.01 --scheduler tcp://127.0.0.1:8786   # on a Dask cluster

Continuation (default): the up sweep starts from rest and each point from the
previous point's final state; the down sweep likewise from the top. Jumps and
hysteresis show where the two differ. The two directions run in parallel.
Independent: every point from rest, all points in parallel. A point's result is
a pure function of its inputs, so it does not depend on where it ran.
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gear_sim_ros.analysis.poincare import poincare_section
from gear_sim_ros.analysis.summary import steady_state
from gear_sim_ros.errors import GearSimError, ParameterError
from gear_sim_ros.model.gear_pair import BACKLASH_MODELS
from gear_sim_ros.model.integrator import StreamingIntegrator
from gear_sim_ros.model.schema import ParamValue, resolve, spec

MAX_POINTS = 100_000
CSV_FIELDS = ("direction", "index", "value", "p_rms", "p_peak_to_peak", "p_mean", "p_max",
              "p_min", "dynamic_factor", "contact_loss_fraction", "backside_contact_fraction")


@dataclass(frozen=True)
class SweepSpec:
    """What to sweep: parameter name, the values, the fixed parameters, run lengths."""

    name: str
    values: tuple[float, ...]
    fixed: dict[str, ParamValue]
    duration_tau: float
    settle_tau: float

    @staticmethod
    def parse(text: str, fixed: Mapping[str, ParamValue], duration_tau: float,
              settle_tau: float) -> SweepSpec:
        """From NAME=START:STOP:STEP; ParameterError naming what is wrong."""
        name, sep, rng = text.partition("=")
        parts = rng.split(":")
        if not sep or len(parts) != 3:
            raise ParameterError(f"expected NAME=START:STOP:STEP, got {text!r}")
        s = spec(name.strip())
        if s.kind not in ("float", "int") or s.scope not in ("model", "numerics"):
            raise ParameterError(f"parameter '{s.name}' cannot be swept; sweep a numeric model "
                                 "parameter")
        try:
            start, stop, step = (float(x) for x in parts)
        except ValueError:
            raise ParameterError(f"{text!r}: START, STOP and STEP must be numbers") from None
        if not all(math.isfinite(x) for x in (start, stop, step)) or step == 0:
            raise ParameterError(f"{text!r}: finite START and STOP and a non-zero STEP needed")
        count = math.floor((stop - start) / step + 1e-9) + 1
        if count < 1:
            raise ParameterError(f"{text!r} gives no points: STEP must lead from START to STOP")
        if count > MAX_POINTS:
            raise ParameterError(f"{text!r} gives {count} points; allowed 1 to {MAX_POINTS}")
        values = tuple(float(start + i * step) for i in range(count))
        for v in values:
            s.validate(round(v) if s.kind == "int" else v)
        if not (math.isfinite(duration_tau) and duration_tau > settle_tau >= 0):
            raise ParameterError(f"duration {duration_tau} tau must exceed settle {settle_tau} tau"
                                 " >= 0")
        resolve(fixed)
        return SweepSpec(s.name, values, dict(fixed), duration_tau, settle_tau)


@dataclass(frozen=True)
class Point:
    """One swept value's steady state, and its Poincaré p' values (bifurcation diagram)."""

    direction: str
    index: int
    value: float
    p_rms: float
    p_peak_to_peak: float
    p_mean: float
    p_max: float
    p_min: float
    dynamic_factor: float
    contact_loss_fraction: float
    backside_contact_fraction: float
    poincare_p: tuple[float, ...] = field(repr=False)


def run_point(params: Mapping[str, Any], duration_tau: float, settle_tau: float,
              state: np.ndarray | None, direction: str, index: int,
              value: float) -> tuple[Point, np.ndarray]:
    """Integrate one point; returns its summary and final state (for continuation)."""
    integ = StreamingIntegrator(params, state=state)
    n = math.floor(duration_tau / integ.sample_step_tau + 1e-9) + 1
    blk = integ.step(n)
    if not blk.finite:
        raise GearSimError(f"non-finite state at {direction} point {index} (value {value})")
    v = integ.params
    ss = steady_state(blk.tau, blk.p, blk.mesh_force, blk.backlash, float(v["fm"]), settle_tau,
                      BACKLASH_MODELS[str(v["backlash_model"])])
    keep = blk.tau >= settle_tau
    sec = poincare_section(blk.tau[keep], blk.p[keep], blk.velocity[keep], float(v["omega_h"]))
    point = Point(direction, index, value, ss.p_rms, ss.p_peak_to_peak, ss.p_mean, ss.p_max,
                  ss.p_min, ss.dynamic_factor, ss.contact_loss_fraction,
                  ss.backside_contact_fraction, tuple(float(x) for x in sec.p))
    # Continue from the final state, with the time grid restarted (the state is what carries).
    return point, integ.state.copy()


def _params(sweep: SweepSpec, value: float) -> dict[str, ParamValue]:
    v: ParamValue = round(value) if spec(sweep.name).kind == "int" else value
    return {**sweep.fixed, sweep.name: v}


def run_chain(sweep: SweepSpec, direction: str, indices: Sequence[int]) -> list[Point]:
    """A continuation chain over ``indices`` (in order), from rest."""
    out: list[Point] = []
    state: np.ndarray | None = None
    for i in indices:
        value = sweep.values[i]
        point, state = run_point(_params(sweep, value), sweep.duration_tau, sweep.settle_tau,
                                 state, direction, i, value)
        out.append(point)
    return out


def run_independent(sweep: SweepSpec, indices: Sequence[int]) -> list[Point]:
    return [run_point(_params(sweep, sweep.values[i]), sweep.duration_tau, sweep.settle_tau,
                      None, "independent", i, sweep.values[i])[0] for i in indices]


@dataclass
class SweepResult:
    sweep: SweepSpec
    mode: str
    points: list[Point]

    def direction(self, name: str) -> list[Point]:
        return sorted((p for p in self.points if p.direction == name), key=lambda p: p.index)


def _tasks(sweep: SweepSpec, mode: str, jobs: int) -> list[tuple[Callable[..., list[Point]],
                                                                tuple[Any, ...]]]:
    n = len(sweep.values)
    if mode == "continuation":
        return [(run_chain, (sweep, "up", list(range(n)))),
                (run_chain, (sweep, "down", list(range(n - 1, -1, -1))))]
    if mode == "independent":
        chunks = max(1, min(n, 4 * jobs))
        return [(run_independent, (sweep, list(range(c, n, chunks)))) for c in range(chunks)]
    raise GearSimError(f"mode {mode!r}: expected continuation or independent")


def run_sweep(sweep: SweepSpec, mode: str = "continuation", jobs: int | None = None,
              scheduler: str | None = None,
              progress: Callable[[int], None] | None = None) -> SweepResult:
    """Run every point: serially (jobs=1), on local processes, or on a Dask scheduler."""
    jobs = jobs or os.cpu_count() or 1
    tasks = _tasks(sweep, mode, jobs)
    points: list[Point] = []

    def done(part: Iterable[Point]) -> None:
        part = list(part)
        points.extend(part)
        if progress:
            progress(len(part))

    if scheduler:
        from dask.distributed import Client, as_completed

        with Client(scheduler, timeout="20s") as client:
            futures = [client.submit(fn, *args, pure=False) for fn, args in tasks]
            for fut in as_completed(futures):
                done(fut.result())
    elif jobs == 1:
        for fn, args in tasks:
            done(fn(*args))
    else:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            for fut in [pool.submit(fn, *args) for fn, args in tasks]:
                done(fut.result())
    return SweepResult(sweep, mode, sorted(points, key=lambda p: (p.direction, p.index)))


def write_csv(result: SweepResult, path: str | Path) -> None:
    """The summary rows, and the Poincaré points beside them (<name>_poincare.csv)."""
    path = Path(path)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow([f if f != "value" else result.sweep.name for f in CSV_FIELDS])
        for p in result.points:
            row = asdict(p)
            w.writerow([row[f] if isinstance(row[f], str) else repr(row[f]) for f in CSV_FIELDS])
    with open(path.with_name(path.stem + "_poincare.csv"), "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["direction", "index", result.sweep.name, "poincare_p"])
        for p in result.points:
            for x in p.poincare_p:
                w.writerow([p.direction, p.index, repr(p.value), repr(x)])


def plot(result: SweepResult, path: str | Path) -> Any:
    """Frequency response (RMS, peak-to-peak, dynamic factor) and bifurcation diagram."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    name = result.sweep.name
    unit = spec(name).unit
    xlabel = f"{name}" + (f" [{unit}]" if unit else " [-]")
    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    groups = (["up", "down"] if result.mode == "continuation" else ["independent"])
    styles = {"up": ("-", "sweep up"), "down": ("--", "sweep down"),
              "independent": ("-", "each point from rest")}
    for g in groups:
        pts = result.direction(g)
        x = [p.value for p in pts]
        ls, label = styles[g]
        axes[0, 0].plot(x, [p.p_rms for p in pts], ls, label=label)
        axes[0, 1].plot(x, [p.p_peak_to_peak for p in pts], ls, label=label)
        axes[1, 0].plot(x, [p.dynamic_factor for p in pts], ls, label=label)
        bx = [p.value for p in pts for _ in p.poincare_p]
        by = [y for p in pts for y in p.poincare_p]
        axes[1, 1].plot(bx, by, ".", ms=1.5, alpha=0.6, label=label)
    titles = (("RMS of p'", "p' RMS [b_c]"), ("peak-to-peak of p'", "p' peak-to-peak [b_c]"),
              ("dynamic factor", "max mesh force / Fm [-]"),
              ("bifurcation diagram (Poincare p')", "p' at mesh phase 0 [b_c]"))
    for ax, (title, ylabel) in zip(axes.flat, titles, strict=True):
        ax.set_title(title)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    axes[0, 0].legend()
    fixed = ", ".join(f"{k}={v}" for k, v in result.sweep.fixed.items())
    fig.suptitle(f"sweep of {name}, {result.mode}" + (f"; {fixed}" if fixed else ""),
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return fig
