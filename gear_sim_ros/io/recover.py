"""Recover a recording whose writer was killed: rewrite what is readable as a complete file."""

from __future__ import annotations

import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

from gear_sim_ros.errors import RecordingError
from gear_sim_ros.io.bag_writer import BagWriter
from gear_sim_ros.io.reader import Recording, mcap_file


@dataclass(frozen=True)
class Recovered:
    messages: int
    was_truncated: bool
    error: str


def recover(path: str | Path) -> Recovered:
    """Rewrite ``path`` in place with every readable message, its summary, index and metadata.

    The original MCAP is kept as ``<file>.orig`` until the new one is complete.
    """
    path = Path(path)
    src = mcap_file(path)
    rec = Recording(path)
    tmpdir = Path(tempfile.mkdtemp(prefix=".recover-", dir=src.parent))
    try:
        target = tmpdir / (path.name if path.is_dir() else src.name)
        if not path.is_dir():
            target = target.with_suffix(".mcap")
        count = 0
        with BagWriter(target, chunk_seconds=1e9) as bag:
            for m in rec.messages():
                if m.topic not in bag.topics:
                    bag.add_topic(m.topic, m.msgtype, rec.offered_qos(m.topic) or None)
                bag.write(m.topic, m.data, m.log_time_ns, m.publish_time_ns)
                count += 1
        backup = src.with_name(src.name + ".orig")
        os.replace(src, backup)
        if path.is_dir():
            os.replace(bag.mcap_path, src.with_name(bag.mcap_path.name))
            os.replace(target / "metadata.yaml", path / "metadata.yaml")
        else:
            os.replace(target, src)
        backup.unlink()
    except OSError as exc:
        raise RecordingError(f"{path}: recovery failed: {exc.strerror}") from None
    finally:
        shutil.rmtree(tmpdir, ignore_errors=True)
    return Recovered(count, rec.truncated, rec.error)
