"""Recover a damaged or cut-short recording into a new, complete one beside it.

The original is never modified: its bytes are the evidence of what happened, and
a second reader may still get more out of them than this one. Every intact
message is kept, before and after any damaged chunk; what could not be kept is
reported region by region (see gear_sim_ros/io/scan.py).
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass
from pathlib import Path

from gear_sim_ros.errors import RecordingError
from gear_sim_ros.io.bag_writer import BagWriter
from gear_sim_ros.io.reader import Recording


@dataclass(frozen=True)
class Recovered:
    output: Path | None       # None when nothing needed recovering
    messages: int
    problems: list[str]       # one line per region that could not be kept


def default_output(path: Path) -> Path:
    """run1 -> run1_recovered (a rosbag2 directory); x.mcap -> x_recovered.mcap."""
    if path.is_dir():
        return path.with_name(path.name + "_recovered")
    return path.with_name(path.stem + "_recovered.mcap")


def recover(path: str | Path, output: str | Path | None = None) -> Recovered:
    """Write every readable message of ``path`` to ``output`` (default beside it).

    Raises RecordingError if ``output`` exists or nothing is readable. A complete,
    undamaged recording is left alone (``output`` None).
    """
    path = Path(path)
    rec = Recording(path)
    target = Path(output) if output is not None else default_output(path)
    if target.exists():
        raise RecordingError(f"{target} exists already, not overwriting")
    count = 0
    try:
        with BagWriter(target, chunk_seconds=1e9) as bag:
            for m in rec.messages():
                if m.topic not in bag.topics:
                    bag.add_topic(m.topic, m.msgtype, rec.offered_qos(m.topic) or None)
                bag.write(m.topic, m.data, m.log_time_ns, m.publish_time_ns)
                count += 1
    except BaseException:
        _remove(target)  # never leave a half-written result that looks like a recording
        raise
    if not rec.damage:  # one pass decides: a complete recording needs no copy
        _remove(target)
        return Recovered(None, count, [])
    if count == 0:
        _remove(target)
        raise RecordingError(f"{path}: no message could be recovered: "
                             + "; ".join(rec.problems()))
    return Recovered(target, count, rec.problems())


def _remove(target: Path) -> None:
    if target.is_dir():
        shutil.rmtree(target, ignore_errors=True)
    else:
        target.unlink(missing_ok=True)
