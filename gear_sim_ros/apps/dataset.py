"""`gear_sim dataset SPEC -o DIR`: a labelled population of gearboxes, unit by unit.

DIR/
  manifest.json          the spec (and its text), package version, seed, channels with
                         their units and sample rates, the gearbox, every failed unit
  index.parquet          one row per unit: unit, status, error, every drawn parameter,
                         each fault template's draws (<fault>_occurs, _tooth, _onset_s, ...)
  features.parquet       one row per indicator window: unit, time_s, shaft, the
                         indicators of the accelerometer, the labels in force
  units/unit_00017.mcap  the unit's recording (the live MCAP layout, ground truth included)
  units/unit_00017.yaml  the unit's concrete scenario (`gear_sim simulate --scenario` reruns it)
  units/unit_00017.json  its draws and outcome; written last, it marks the unit finished
  units/unit_00017.parquet  its feature rows

Each unit's files are written under DIR/.partial and renamed into place when whole,
the .json last: a killed run leaves no file that looks finished, and the same command
resumes it, skipping finished units. Units run serially, on local processes (--jobs)
or on a Dask cluster (--scheduler); a unit depends on (seed, unit) alone, so the
results are the same wherever it ran.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import time
from collections.abc import Callable, Iterator
from concurrent.futures import ProcessPoolExecutor
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

from gear_sim_ros.analysis.condition import (
    GearboxView,
    IndicatorSettings,
    IndicatorStream,
)
from gear_sim_ros.apps.trend import COLUMNS as FEATURE_COLUMNS
from gear_sim_ros.apps.trend import labels_at, window_rows
from gear_sim_ros.errors import GearSimError
from gear_sim_ros.model.integrator import Block
from gear_sim_ros.model.population import Population, as_plain
from gear_sim_ros.model.runner import GearboxRun
from gear_sim_ros.model.schema import defaults

START_NS = 1_767_225_600_000_000_000   # 2026-01-01T00:00:00Z: log times fixed, not "now"
BLOCK_S = 0.02                         # the node's blocks
CHANNEL_DOC = {
    "acceleration": ("m/s^2", "casing accelerometer", "accel_rate_hz"),
    "tacho": ("V", "tachometer pulse train (0 or 5 V)", "sample_rate_hz"),
    "dte_um": ("um", "dynamic transmission error", "sample_rate_hz"),
    "mesh_force_n": ("N", "mesh force", "sample_rate_hz"),
    "shaft1_speed": ("rpm", "input shaft speed", "sample_rate_hz"),
    "shaft2_speed": ("rpm", "output shaft speed", "sample_rate_hz"),
    "shaft1_angle": ("rad", "input shaft angle", "sample_rate_hz"),
    "shaft2_angle": ("rad", "output shaft angle", "sample_rate_hz"),
    "p": ("b_c", "dimensionless dynamic transmission error p'", "sample_rate_hz"),
    "velocity": ("b_c per tau", "dp'/dtau", "sample_rate_hz"),
    "mesh_force": ("m_e b_c w_n^2", "dimensionless mesh force", "sample_rate_hz"),
    "backlash": ("b_c", "W-M backlash b'_h", "sample_rate_hz"),
}
GEARBOX_DOC = ("teeth1", "teeth2", "input_speed_rpm", "input_torque_nm", "natural_frequency_hz",
               "sample_rate_hz", "accel_rate_hz", "tacho_ppr", "tacho_shaft",
               "accel_sensitivity_mv_per_g", "accel_noise_density", "casing_frequency_hz")


def unit_name(unit: int) -> str:
    return f"unit_{unit:05d}"


def package_version() -> str:
    try:
        return metadata.version("gear_sim_ros")
    except metadata.PackageNotFoundError:
        return "unknown"


def check_output(out: Path) -> None:
    """DIR can be created and written to; GearSimError naming it otherwise."""
    try:
        (out / "units").mkdir(parents=True, exist_ok=True)
        (out / ".partial").mkdir(exist_ok=True)
        probe = out / ".partial" / f"probe.{os.getpid()}"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        raise GearSimError(f"{out}: cannot write the data set there: {exc.strerror}") from None


STAMP = "spec_stamp.json"


def spec_stamp(pop: Population) -> str:
    """What a unit's samples depend on besides its number: the seed, the duration, the
    channels and every distribution, fault and operating point (not the unit count, so a
    data set can be extended, nor the spec's file name or layout)."""
    what = repr((pop.seed, pop.duration_s, pop.channels, sorted(pop.parameters.items()),
                 pop.faults, pop.operating))
    return hashlib.sha256(what.encode()).hexdigest()


def check_resume(pop: Population, out: Path) -> None:
    """A data set resumes only with the spec that began it: finished units of another
    spec would be skipped and mixed into the tables as if this one had drawn them.
    GearSimError naming both specs otherwise; DIR gets this spec's stamp."""
    stamp_file = out / STAMP
    stamp = spec_stamp(pop)
    if stamp_file.is_file():
        began = json.loads(stamp_file.read_text())
        theirs, their_path = str(began.get("stamp", "")), str(began.get("spec_path", "?"))
    elif (out / "manifest.json").is_file():   # a data set from before the stamp
        old = json.loads((out / "manifest.json").read_text())
        their_path = str(old.get("spec_path", "?"))
        try:
            theirs = spec_stamp(Population.from_text(their_path, str(old.get("spec", ""))))
        except GearSimError:                  # a spec this version no longer reads
            theirs = ""
    elif any((out / "units").glob("*.json")):
        raise GearSimError(f"{out}: holds finished units but no record of the spec that "
                           "drew them: give a new -o DIR, or delete this one")
    else:
        theirs = stamp
    if theirs != stamp:
        raise GearSimError(f"{out}: holds a data set of another spec ({their_path}): its "
                           f"seed, duration, channels or distributions differ from "
                           f"{pop.path}'s, and its finished units would be mixed with this "
                           "one's; give a new -o DIR, or delete this one")
    tmp = out / ".partial" / STAMP
    tmp.write_text(json.dumps({"stamp": stamp, "spec_path": pop.path}))
    tmp.replace(stamp_file)


def finished(out: Path, unit: int) -> bool:
    return (out / "units" / f"{unit_name(unit)}.json").is_file()


def run_unit(pop: Population, unit: int, out: Path) -> dict[str, Any]:
    """Simulate one unit into its files; returns its record (status ok or failed)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from gear_sim_ros.io.offline import write_blocks

    name = unit_name(unit)
    partial = out / ".partial"
    draws = pop.draw(unit)
    record: dict[str, Any] = {**as_plain({"unit": unit}), "seed": draws["seed"],
                              "parameters": as_plain(draws["parameters"]),
                              "faults": draws["faults"], "operating": draws["operating"]}
    t0 = time.perf_counter()
    for stale in partial.glob(f"{name}.*"):    # left by a killed run: start the unit afresh
        stale.unlink()
    try:
        text = pop.scenario_text(unit)
        (partial / f"{name}.yaml").write_text(text)
        box = GearboxRun(None, pop.scenario(unit, text))
        params = dict(box.params)
        settings = IndicatorSettings.from_params(defaults(["diagnostics"]))
        stream = IndicatorStream(settings, GearboxView.from_params(params))
        rows: list[dict[str, Any]] = []
        conditions: list[dict[str, Any]] = []
        fs = float(params["sample_rate_hz"])
        total = max(1, math.floor(pop.duration_s * fs + 1e-9))
        block = max(1, round(fs * BLOCK_S))

        def blocks() -> Iterator[Block]:
            left = total
            while left > 0:
                blk = box.step(min(block, left))
                left -= len(blk)
                if not blk.finite:
                    raise GearSimError(f"the state became non-finite at {blk.time_s[-1]:.4f} s")
                stream.add_tacho(blk.time_s, blk.tacho_v)
                stream.add_signal(blk.accel_time_s, blk.acceleration)
                rows.extend(window_rows(stream.windows()))
                yield blk

        def pop_conditions() -> list[dict[str, Any]]:
            new = box.pop_conditions()
            conditions.extend(new)
            return new

        rec_part = partial / f"{name}.mcap"
        write_blocks(rec_part, blocks(), params, start_ns=START_NS, conditions=pop_conditions,
                     channels=pop.channels)
        for r in rows:
            r.update(labels_at(r["time_s"], conditions))
        table = pa.Table.from_pylist(
            [{"unit": unit, **{k: r.get(k) for k in FEATURE_COLUMNS}} for r in rows],
            schema=feature_schema())
        pq.write_table(table, partial / f"{name}.parquet")
        for ext in ("mcap", "parquet", "yaml"):
            (partial / f"{name}.{ext}").replace(out / "units" / f"{name}.{ext}")
        record.update(status="ok", error="", windows=len(rows),
                      samples=int(total), seconds=round(time.perf_counter() - t0, 3))
    except (GearSimError, ArithmeticError) as exc:   # a unit that diverges fails alone
        for f in partial.glob(f"{name}.*"):
            f.unlink(missing_ok=True)
        record.update(status="failed", error=str(exc), windows=0, samples=0,
                      seconds=round(time.perf_counter() - t0, 3))
    tmp = partial / f"{name}.json"
    tmp.write_text(json.dumps(record, indent=1, default=_plain))
    tmp.replace(out / "units" / f"{name}.json")
    return record


def _plain(x: Any) -> Any:
    if isinstance(x, np.generic):
        return x.item()
    raise TypeError(f"{type(x).__name__} is not JSON")


def feature_schema() -> Any:
    import pyarrow as pa

    fields = [pa.field("unit", pa.int32())]
    for c in FEATURE_COLUMNS:
        kind = pa.int8() if c in ("shaft", "baseline") else (
            pa.string() if c in ("scenario_step", "iso_zone") else pa.float64())
        fields.append(pa.field(c, kind))
    return pa.schema(fields)


def _run_many(pop: Population, out: Path, units: list[int], jobs: int,
              scheduler: str | None, done: Callable[[dict[str, Any]], None],
              pool: ProcessPoolExecutor | None) -> None:
    if scheduler:
        from dask.distributed import Client, as_completed

        with Client(scheduler, timeout="20s") as client:
            futures = [client.submit(run_unit, pop, k, out, pure=False) for k in units]
            for fut in as_completed(futures):
                done(fut.result())
    elif jobs == 1 and pool is None:
        for k in units:
            done(run_unit(pop, k, out))
    else:
        from gear_sim_ros.apps import workers

        with pool or workers.start(jobs) as running:
            futures = [running.submit(run_unit, pop, k, out) for k in units]
            for fut in futures:
                done(fut.result())


def generate(pop: Population, out: Path, jobs: int = 1, scheduler: str | None = None,
             only: int | None = None, progress: Callable[[int], None] | None = None,
             pool: ProcessPoolExecutor | None = None) -> dict[str, Any]:
    """Run every unfinished unit (or ``only`` that one), then write the index, the
    features and the manifest. Returns the manifest. ``pool``: local workers already
    started (gear_sim_ros.apps.workers.start), used instead of ``jobs`` new ones."""
    check_output(out)
    if only is not None and not 0 <= only < pop.units:
        raise GearSimError(f"--unit {only}: the spec has units 0 .. {pop.units - 1}")
    check_resume(pop, out)
    wanted = [only] if only is not None else list(range(pop.units))
    todo = [k for k in wanted if not finished(out, k)]
    if progress:
        progress(len(wanted) - len(todo))
    _run_many(pop, out, todo, jobs, scheduler, lambda r: progress(1) if progress else None,
              pool)
    return write_tables(pop, out)


def write_tables(pop: Population, out: Path) -> dict[str, Any]:
    """index.parquet, features.parquet and manifest.json from the finished units."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    records = []
    for k in range(pop.units):
        f = out / "units" / f"{unit_name(k)}.json"
        if f.is_file():
            records.append(json.loads(f.read_text()))
    rows = [index_row(r, pop) for r in records]
    partial = out / ".partial"
    pq.write_table(pa.Table.from_pylist(rows), partial / "index.parquet")
    parts = [out / "units" / f"{unit_name(r['unit'])}.parquet" for r in records
             if r["status"] == "ok"]
    tables = [pq.read_table(p) for p in parts]
    features = pa.concat_tables(tables) if tables else feature_schema().empty_table()
    pq.write_table(features, partial / "features.parquet")
    params = GearboxRun(None, pop.scenario(0)).params if pop.units else {}
    manifest = {
        "format": "gear_sim_ros data set 1", "package_version": package_version(),
        "spec_path": pop.path, "spec": pop.text, "seed": pop.seed, "units": pop.units,
        "duration_s": pop.duration_s, "complete": len(records) == pop.units,
        "finished": len(records), "failed": [
            {"unit": r["unit"], "seed": r["seed"], "error": r["error"]}
            for r in records if r["status"] != "ok"],
        "channels": {c: {"topic": f"/gear/{c}", "unit": CHANNEL_DOC[c][0],
                         "meaning": CHANNEL_DOC[c][1],
                         "sample_rate_hz": "per unit: its " + CHANNEL_DOC[c][2]
                         if CHANNEL_DOC[c][2] in pop.parameters else
                         float(params.get(CHANNEL_DOC[c][2], math.nan))}
                     for c in pop.channels},
        "gearbox_of_unit_0": {k: as_plain(params).get(k) for k in GEARBOX_DOC},
        "features": {"signal": "acceleration", "columns": list(FEATURE_COLUMNS),
                     "indicator_settings": {
                         k: v for k, v in defaults(["diagnostics"]).items()
                         if k.startswith(("tsa_", "ser_", "indicator_", "envelope_"))}},
    }
    (partial / "manifest.json").write_text(json.dumps(manifest, indent=1, default=_plain))
    for name in ("index.parquet", "features.parquet", "manifest.json"):
        (partial / name).replace(out / name)
    return manifest


def index_row(record: dict[str, Any], pop: Population) -> dict[str, Any]:
    row: dict[str, Any] = {"unit": record["unit"], "status": record["status"],
                           "error": record["error"], "windows": record["windows"],
                           "recording": f"units/{unit_name(record['unit'])}.mcap"
                           if record["status"] == "ok" else ""}
    for name in pop.parameters:
        row[name] = record["parameters"].get(name)
    row["noise_seed"] = record["parameters"].get("noise_seed")
    for i, f in enumerate(record["faults"]):
        key = f"{f['fault']}" if sum(t.fault == f["fault"] for t in pop.faults) == 1 \
            else f"{f['fault']}_{i}"
        for k in ("occurs", "tooth", "onset_s", "initial", "rate_per_s"):
            row[f"{key}_{k}"] = f[k]
    for i, e in enumerate(record["operating"]):
        row[f"operating{i}_at_s"] = e["at_s"]
        for k, v in e["values"].items():
            row[f"operating{i}_{k}"] = v
    return row
