"""gear_sim info and recover: what a recording holds, and its intact messages."""

from __future__ import annotations

import argparse
import sys
from typing import Any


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
    meta = rec.custom_data()
    if meta.get("source_file"):        # an import: what it was made from
        units = meta.get("units", "")
        stated = meta.get("source_units", "")
        print(f"source:    {meta['source_file']} (SHA-256 {meta.get('source_sha256', '?')[:16]}"
              f"...), channel {meta.get('source_channel', '?')!r} at "
              f"{meta.get('source_fs_hz', '?')} Hz, read as {units or stated or '?'}"
              + (f" (the file says {stated!r})" if stated and stated != units else ""))
    for topic in sorted(t for t in counts if t.endswith("/gear/condition")):
        ns = topic[: -len("/gear/condition")]
        print(f"condition changes{f' ({ns})' if ns else ''}:")
        for c in rec.conditions(ns):
            if c.get("measured"):
                clipped = len(c.get("clipped_s") or [])
                flat = len(c.get("flat_s") or [])
                named = ", ".join(f"{k}: {v}" for k, v in (c.get("bearings") or {}).items())
                print(f"  {float(c['time_s']):10.3f} s  [measurement]  truth {c.get('truth')}; "
                      f"tacho {c.get('tacho')}; bearings {named or 'not named'}; {clipped} "
                      "clipped sections" + (f"; {flat} flat sections" if flat else ""))
                continue
            faults = "; ".join(f"{_stage(f)}{f['type']} gear {f['gear']} tooth {f['tooth']} "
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


def _stage(fault: dict[str, Any]) -> str:
    """'stage 2 ' for a later stage's fault, '' for stage 1's (or a recording before trains)."""
    stage = int(fault.get("stage", 1))
    return f"stage {stage} " if stage > 1 else ""
