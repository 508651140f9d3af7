"""gear_sim gears: every gear of every stage read on its own shaft's synchronous average.

From a recording's casing acceleration and tachometer (as a measurement system has them)
and its gear/parameters: each shaft of the train averaged over the whole revolutions of the
last ``window_s`` seconds, each gear's indicators at its own tooth count on its shaft's
average (analysis/gear_train.py; indicators.one_record: the average is its own baseline,
so NA4 and NB4 are the residual's and the envelope's kurtosis). One row per gear.
"""

from __future__ import annotations

import csv
import sys
from typing import Any

from gear_sim_ros.analysis.gear_train import gear_indicators
from gear_sim_ros.apps.measured_speed import tacho_time_scale
from gear_sim_ros.errors import GearSimError, RecordingError
from gear_sim_ros.io.reader import Recording, topic_prefix
from gear_sim_ros.model import stages
from gear_sim_ros.model.schema import defaults

COLUMNS = ("stage", "gear", "shaft", "teeth", "revolutions", "rms", "kurtosis", "crest_factor",
           "peak_to_peak", "fm0", "fm4", "m6a", "m8a", "na4", "nb4", "er", "ser")


def gear_rows(path: str, namespace: str = "", window_s: float = 5.0, notes: list[str] | None = None
              ) -> list[dict[str, Any]]:
    """One row per gear of the recording's gearbox; RecordingError if it cannot give any.
    What a user should know of them is added to ``notes``."""
    with Recording(path) as rec:
        prefix = topic_prefix(rec, namespace, "gear/tacho")
        params = rec.parameters(prefix)
        if not rec.gears_known(namespace):
            raise RecordingError(f"{path}: a measurement whose gears are not known (imported "
                                 "without --preset or --params): no tooth count to read a "
                                 "gear at; import it again with its gearbox")
        got = rec.series_of([prefix + "gear/tacho", prefix + "gear/acceleration",
                             prefix + "gear/shaft1_speed"],
                            optional=[prefix + "gear/shaft1_speed"])
        t_tacho, tacho = got[prefix + "gear/tacho"]
        t_acc, acc = got[prefix + "gear/acceleration"]
        # a measurement's synthesized tacho, set right by its mesh line's speed
        scale, note = tacho_time_scale(rec, prefix, namespace, got)
        t_tacho = t_tacho * scale
    if note and notes is not None:
        notes.append(note)
    start = max(float(t_acc[-1]) - window_s, float(t_acc[0]))
    a = t_acc >= start
    k = t_tacho >= start
    analysis = defaults(["diagnostics"])
    out = gear_indicators(float(t_acc[a][0]), float(params["accel_rate_hz"]), acc[a],
                          t_tacho[k], tacho[k], stages.gears(params),
                          stages.shaft_speed_ratios(params), int(params["tacho_shaft"]),
                          int(params["tacho_ppr"]), int(analysis["tsa_points"]),
                          int(analysis["tsa_shaft_orders"]), int(analysis["tsa_sidebands"]),
                          int(analysis["ser_sidebands"]))
    if not out:
        raise RecordingError(f"{path}: no whole revolution of any shaft in the last "
                             f"{window_s:g} s")
    rows = []
    for g in stages.gears(params):
        values = out.get(f"stage{g['stage']}_gear{g['gear']}")
        if values is not None:
            rows.append({"stage": g["stage"], "gear": g["gear"], "teeth": g["teeth"],
                         **values})
    return rows


def cmd_gears(args: Any) -> int:
    if not args.window > 0:
        raise GearSimError(f"--window {args.window!r}: expected seconds > 0")
    notes: list[str] = []
    rows = gear_rows(args.recording, args.namespace or "", args.window, notes)
    for note in notes:
        print(f"gear_sim: gears: note: {note}", file=sys.stderr)
    try:
        out = open(args.output, "w", newline="") if args.output else sys.stdout
    except OSError as exc:
        raise GearSimError(f"{args.output}: cannot write the table: {exc.strerror}") from None
    try:
        w = csv.DictWriter(out, fieldnames=COLUMNS, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    finally:
        if out is not sys.stdout:
            out.close()
    return 0
