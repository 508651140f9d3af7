"""Condition indicators of a recording, per window, with the ground truth in force.

    gear_sim indicators REC [--signal acceleration|p] -o out.csv
    gear_sim report --trend REC -o trend.png

One pass over the recording: the gearbox (tooth counts, tachometer) comes from
its gear/parameters, the pulses from gear/tacho, the signal from gear/acceleration
or gear/p, the labels from gear/condition. Memory stays constant in the length
of the recording: blocks are analysed as they are read.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from gear_sim_ros.analysis.condition import (
    GearboxView,
    IndicatorSettings,
    IndicatorStream,
    WindowResult,
)
from gear_sim_ros.apps.measured_speed import tacho_time_scale
from gear_sim_ros.errors import GearSimError, RecordingError
from gear_sim_ros.io.reader import Recording, gears_known, named_bearings, topic_prefix
from gear_sim_ros.model.bearings import FAULT_KINDS
from gear_sim_ros.model.faults import KINDS, SEVERITY
from gear_sim_ros.model.indicator_names import INDICATORS
from gear_sim_ros.model.runner import WEAR
from gear_sim_ros.model.schema import ParamValue, defaults
from gear_sim_ros.model.stages import BEARINGS, MAX_STAGES, stage_key

SIGNAL_TOPICS = {"acceleration": "gear/acceleration", "p": "gear/p"}
# The ground truth in force at each window's time: every fault's severity parameter,
# the wear parameters and the scenario step.
# The ground truth per window: each tooth fault's severity, each bearing fault's impulse
# (bearing<b>_<kind>_ns), the wear, the scenario step.
BEARING_LABELS = tuple(f"bearing{b}_{k}_ns" for b in BEARINGS for k in FAULT_KINDS)
# every stage's: crack1_severity .. spall2_depth_um, then stage2_crack1_severity ...
TOOTH_LABELS = tuple(stage_key(s, f"{k}{g}_{SEVERITY[k]}") for s in range(1, MAX_STAGES + 1)
                     for g in (1, 2) for k in KINDS)
# each shaft fault's size, by its parameter's name (shaft_forces.active_shaft_faults)
SHAFT_LABELS = (*(f"shaft{k}_{x}" for k in range(1, MAX_STAGES + 2)
                  for x in ("unbalance_gmm", "bow_um")),
                *(f"coupling{k}_{x}" for k in range(1, MAX_STAGES + 2)
                  for x in ("offset_mm", "angle_deg")),
                *(f"bearing{b}_looseness" for b in BEARINGS), "motor_broken_bars")
LABELS = (*TOOTH_LABELS, *BEARING_LABELS, *SHAFT_LABELS, *WEAR, "scenario_step")
COLUMNS = ("time_s", "shaft", "start_s", "speed_rpm", *INDICATORS, "iso_zone", "baseline",
           *LABELS)


@dataclass
class Extraction:
    path: str
    signal: str
    rows: list[dict[str, Any]] = field(default_factory=list)
    conditions: list[dict[str, Any]] = field(default_factory=list)
    params: dict[str, Any] = field(default_factory=dict)
    problems: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)     # what a user should know of them

    def column(self, name: str, shaft: int) -> np.ndarray:
        return np.array([r[name] for r in self.rows if r["shaft"] == shaft], dtype=float)


def _measured_labels(condition: Mapping[str, Any]) -> dict[str, Any]:
    """The labels a measurement's gear/condition states: only what its ``--label`` said of
    bearing 1 (healthy: its four kinds 0; a fault: the other three 0, the named one NaN, its
    size unknown); everything else NaN, unknown, never 0 (a real record is no evidence that
    its gears or other bearings are healthy)."""
    out: dict[str, Any] = {"scenario_step": str(condition.get("scenario_step", ""))}
    if condition.get("truth", "unknown") == "unknown":
        return out
    out.update({f"bearing1_{k}_ns": 0.0 for k in FAULT_KINDS})
    for f in condition.get("bearing_faults", []):
        out[f"bearing{f['bearing']}_{f['type']}_ns"] = float(f["severity"])
    return out


def labels_at(time_s: float, conditions: list[dict[str, Any]]) -> dict[str, Any]:
    """The LABELS in force at ``time_s`` (NaN and '' before the first condition)."""
    current = None
    for c in conditions:
        if float(c["time_s"]) <= time_s:
            current = c
    out: dict[str, Any] = {k: math.nan for k in LABELS}
    out["scenario_step"] = ""
    if current is None:
        return out
    if current.get("measured"):
        return {**out, **_measured_labels(current)}
    for k in TOOTH_LABELS:
        out[k] = 0.0
    # the train's bearings are healthy unless named (its bearings are those with a wear;
    # a recording from before wear was reported had bearings 1 and 2)
    wear = current.get("wear", {"bearing1_wear_n": 0.0, "bearing2_wear_n": 0.0})
    for b in BEARINGS:
        if f"bearing{b}_wear_n" in wear:
            out.update({f"bearing{b}_{k}_ns": 0.0 for k in FAULT_KINDS})
    for f in current.get("faults", []):   # recordings from before trains have no stage
        name = stage_key(int(f.get("stage", 1)), f"{f['type']}{f['gear']}_{SEVERITY[f['type']]}")
        out[name] = float(f["severity"])
    for f in current.get("bearing_faults", []):
        out[f"bearing{f['bearing']}_{f['type']}_ns"] = float(f["severity"])
    if "shaft_faults" in current:   # recordings from before shaft faults have none
        out.update(dict.fromkeys(SHAFT_LABELS, 0.0))
    for f in current.get("shaft_faults", []):
        out.update(_shaft_label(f))
    out.update({k: float(v) for k, v in current.get("wear", {}).items() if k in WEAR})
    out["scenario_step"] = str(current.get("scenario_step", ""))
    return out


def _shaft_label(f: dict[str, Any]) -> dict[str, float]:
    """A shaft fault of the ground truth as its label columns."""
    k, kind = int(f["shaft"]), str(f["type"])
    if kind == "unbalance":
        return {f"shaft{k}_unbalance_gmm": float(f["severity"])}
    if kind == "bent_shaft":
        return {f"shaft{k}_bow_um": float(f["severity"])}
    if kind == "misalignment":
        return {f"coupling{k}_offset_mm": float(f["severity"]),
                f"coupling{k}_angle_deg": float(f["angle_deg"])}
    if kind == "looseness":
        return {f"bearing{f['bearing']}_looseness": float(f["severity"])}
    if kind == "broken_rotor_bar":
        return {"motor_broken_bars": float(f["severity"])}
    return {}


def extract(path: str | Path, signal: str = "acceleration", namespace: str = "",
            overrides: Mapping[str, ParamValue] | None = None) -> Extraction:
    """Every indicator window of a recording; RecordingError if it cannot give any."""
    if signal not in SIGNAL_TOPICS:
        raise GearSimError(f"--signal {signal!r}: expected one of {', '.join(SIGNAL_TOPICS)}")
    rec = Recording(path)
    prefix = topic_prefix(rec, namespace, "gear/tacho")
    topics = {prefix + "gear/parameters": "params", prefix + "gear/condition": "condition",
              prefix + "gear/tacho": "tacho", prefix + SIGNAL_TOPICS[signal]: "signal"}
    out = Extraction(str(path), signal)
    analysis = {**defaults(["diagnostics"]), **(overrides or {})}
    settings = IndicatorSettings.from_params(analysis, signal)
    stream: IndicatorStream | None = None
    waiting: list[tuple[str, Any]] = []     # blocks read before the gearbox is known
    gear: dict[str, Any] = dict(defaults())
    first = rec.conditions(namespace)       # the bearings and gears a measurement names
    named, geared = named_bearings(first), gears_known(first)
    # a measurement's synthesized tacho, set right by its mesh line's speed
    tacho_scale, note = tacho_time_scale(rec, prefix, namespace)
    out.notes.extend([note] if note else [])

    def start() -> IndicatorStream:
        s = IndicatorStream(settings, GearboxView.from_params(gear, named, geared))
        for kind, msg in waiting:
            feed(s, kind, msg)
        waiting.clear()
        return s

    def feed(s: IndicatorStream, kind: str, msg: Any) -> None:
        first, second = rec._columns(kind, msg)
        if kind == "tacho":
            s.add_tacho(first * tacho_scale if tacho_scale != 1.0 else first, second)
        else:
            s.add_signal(first, second)

    for raw, msg in rec.decoded(topics):
        kind = topics[raw.topic]
        if kind == "params":
            data = yaml.safe_load(msg.data)
            if isinstance(data, dict) and not out.params:
                gear.update(data)
                out.params = dict(gear)
                stream = start()
        elif kind == "condition":
            data = yaml.safe_load(msg.data)
            if isinstance(data, dict):
                out.conditions.append(data)
        elif stream is None:
            waiting.append((kind, msg))
            if len(waiting) > 2000:     # no gear/parameters ahead of the data: use defaults
                out.problems.append("no gear/parameters before the data; assuming the "
                                    "default gearbox")
                stream = start()
        else:
            feed(stream, kind, msg)
            out.rows.extend(window_rows(stream.windows()))
    if stream is None:
        stream = start()
        out.rows.extend(window_rows(stream.windows()))
    out.problems.extend(rec.problems())
    if stream.restarts or stream.skipped:
        out.problems.append(f"{stream.restarts} break(s) in the tacho or signal, "
                            f"{stream.skipped} window(s) lost to them")
    if not out.rows:
        raise RecordingError(f"{path}: no complete window of {settings.revolutions} "
                             "revolutions (with tacho pulses) in this recording")
    for row in out.rows:
        row.update(labels_at(row["time_s"], out.conditions))
    return out


def window_rows(windows: list[WindowResult]) -> Iterator[dict[str, Any]]:
    """Each window as a row of COLUMNS' indicator part (labels are added later)."""
    for w in windows:
        yield {**w.row(), "baseline": int(w.baseline)}


def write_csv(ex: Extraction, output: str | Path) -> None:
    out = Path(output)
    if not out.parent.is_dir():
        raise GearSimError(f"{out}: directory {out.parent} does not exist")
    tmp = out.with_name(out.name + ".part")
    with open(tmp, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=COLUMNS, extrasaction="ignore")
        w.writeheader()
        for row in ex.rows:
            w.writerow({k: (f"{v:.9g}" if isinstance(v, float) else v) for k, v in row.items()})
    tmp.replace(out)


TREND_PANELS = ("fm0", "fm4", "m6a", "m8a", "na4", "nb4", "er", "ser", "env_shaft1",
                "env_shaft2", "rms", "kurtosis", "crest_factor", "raw_rms", "raw_kurtosis",
                "raw_crest_factor")


def thresholds(ex: Extraction, shaft: int, sigma: float) -> dict[str, float]:
    """Baseline mean + sigma sd of each indicator, from the rows marked baseline."""
    out = {}
    for name in INDICATORS:
        x = np.array([r[name] for r in ex.rows if r["shaft"] == shaft and r["baseline"]])
        x = x[np.isfinite(x)]
        out[name] = float(x.mean() + sigma * x.std(ddof=1)) if x.size > 1 else math.nan
    return out


def plot_trend(ex: Extraction, output: str | Path, warn_sigma: float) -> None:
    """Each indicator against time (both shafts), its derived WARN threshold, and the
    ground truth under them: every fault's severity and the wear, with the onsets."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from gear_sim_ros.apps.report import check_figure_path

    out = check_figure_path(output)
    cols = 4
    rows = math.ceil(len(TREND_PANELS) / cols) + 1
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 2.3 * rows), sharex=True,
                             squeeze=False)
    for i, name in enumerate(TREND_PANELS):
        ax = axes[i // cols][i % cols]
        for shaft, colour in ((1, "C0"), (2, "C1")):
            ax.plot(ex.column("time_s", shaft), ex.column(name, shaft), lw=0.8, color=colour,
                    label=f"shaft {shaft}")
            limit = thresholds(ex, shaft, warn_sigma)[name]
            if math.isfinite(limit):
                ax.axhline(limit, color=colour, lw=0.6, ls="--")
        values = np.concatenate([ex.column(name, 1), ex.column(name, 2)])
        values = values[np.isfinite(values) & (values > 0)]
        if values.size and values.max() > 100 * np.median(values):
            ax.set_yscale("log")        # NB4 grows by orders of magnitude
        ax.set_title(name, fontsize=9)
        ax.tick_params(labelsize=7)
    axes[0][0].legend(fontsize=7, loc="upper left")
    t = np.array([r["time_s"] for r in ex.rows if r["shaft"] == 1])
    def series(k: str) -> np.ndarray:
        return np.array([r[k] for r in ex.rows if r["shaft"] == 1], dtype=float)

    faults = [k for k in LABELS[:2 * len(KINDS)] if np.nanmax(np.abs(series(k)), initial=0) > 0]
    def varies(k: str) -> bool:
        x = series(k)
        x = x[np.isfinite(x)]
        return bool(x.size and np.ptp(x) > 0)

    wear = [k for k in WEAR if varies(k)]
    onsets = sorted({float(f["onset_s"]) for c in ex.conditions for f in c.get("faults", [])})
    for j in range(cols):
        ax = axes[-1][j]
        if j == 0:
            for k in faults:
                ax.plot(t, series(k), label=k, drawstyle="steps-post")
            ax.set_title("ground truth: fault severity" + ("" if faults else ": healthy"),
                         fontsize=9)
        elif j == 1:
            for k in wear:
                ax.plot(t, series(k), label=k, drawstyle="steps-post")
            ax.set_title("ground truth: wear" + ("" if wear else ": constant"), fontsize=9)
        else:
            ax.axis("off")
            continue
        if ax.lines:
            ax.legend(fontsize=7, loc="upper left")
        ax.set_xlabel("simulation time (s)", fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in axes.flat:
        if not ax.axison:
            continue
        for onset in onsets:
            ax.axvline(onset, color="red", lw=0.6, alpha=0.6)
    fig.suptitle(f"{Path(ex.path).name}: condition indicators of {ex.signal} per "
                 f"window (dashed: baseline mean + {warn_sigma:g} sd; red: fault onsets)",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def first_alarms(ex: Extraction, warn_sigma: float) -> list[dict[str, Any]]:
    """For each indicator, the first window of any shaft after the baseline at or above
    that shaft's derived WARN threshold, with the ground truth then (every fault in force,
    of any gear or bearing): earliest first."""
    shafts = sorted({int(r["shaft"]) for r in ex.rows})
    limits = {k: thresholds(ex, k, warn_sigma) for k in shafts}
    out = []
    for name in INDICATORS:
        hit = next((r for r in ex.rows if not r["baseline"]
                    and r[name] >= limits[int(r["shaft"])][name]), None)
        if hit is not None:
            faults = {k: hit[k] for k in (*TOOTH_LABELS, *BEARING_LABELS)
                      if math.isfinite(hit[k]) and hit[k] != 0.0}
            out.append({"indicator": name, "shaft": int(hit["shaft"]), "time_s": hit["time_s"],
                        "value": hit[name], "threshold": limits[int(hit["shaft"])][name],
                        "faults": faults, "scenario_step": hit["scenario_step"]})
    return sorted(out, key=lambda a: a["time_s"])
