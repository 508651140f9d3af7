"""rosbag2-compatible recordings: a directory with metadata.yaml (Jazzy, version 9) and MCAP.

The MCAP file has profile ``ros2``, ``cdr`` messages, ``ros2msg`` schemas with
their full dependency text, ``offered_qos_profiles`` and ``topic_type_hash``
channel metadata, and zstd (or lz4) chunks. A chunk is closed at least every
``chunk_seconds``, and metadata.yaml is rewritten (atomically) with it, so a
killed writer loses at most the chunk in progress.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from mcap.writer import CompressionType, Writer
from rosbags.typesys import Stores, get_typestore

from gear_sim_ros.errors import RecordingError

STORE = get_typestore(Stores.ROS2_JAZZY)
METADATA_VERSION = 9
_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
_NEVER = {"sec": 9223372036, "nsec": 854775807}


def qos_profile(reliable: bool = True, transient_local: bool = False, depth: int = 0,
                history: str = "keep_last") -> dict[str, Any]:
    """One offered QoS profile in the rosbag2 v9 form."""
    return {"history": history, "depth": depth,
            "reliability": "reliable" if reliable else "best_effort",
            "durability": "transient_local" if transient_local else "volatile",
            "deadline": dict(_NEVER), "lifespan": dict(_NEVER), "liveliness": "automatic",
            "liveliness_lease_duration": dict(_NEVER), "avoid_ros_namespace_conventions": False}


def message_definition(msgtype: str) -> tuple[str, str]:
    """(ros2msg text with dependencies, RIHS01 hash) of ``msgtype``; RecordingError if unknown."""
    try:
        text, _ = STORE.generate_msgdef(msgtype, ros_version=2)
        return text, STORE.hash_rihs01(msgtype)
    except Exception as exc:  # rosbags raises its own TypesysError family
        raise RecordingError(f"unknown message type {msgtype!r}: {exc}") from None


@dataclass
class _Topic:
    name: str
    msgtype: str
    qos: list[dict[str, Any]]
    type_hash: str
    channel_id: int
    count: int = 0


@dataclass
class _Times:
    start: int | None = None
    end: int = 0
    count: int = 0
    last_flush: float = field(default_factory=time.monotonic)
    chunk_start_ns: int | None = None
    dirty: bool = False


class BagWriter:
    """Write one recording. ``path`` is a directory (rosbag2) or, ending in .mcap, one file.

    Use as a context manager; close() finalizes the summary, index and metadata.yaml.
    Raises RecordingError naming the path on any failure to create or write.
    """

    def __init__(self, path: str | Path, compression: str = "zstd",
                 chunk_seconds: float = 1.0, chunk_bytes: int = 4 * 1024 * 1024) -> None:
        self.path = Path(path)
        if compression not in ("zstd", "lz4", "none"):
            raise RecordingError(f"compression {compression!r}: expected zstd, lz4 or none")
        self.compression = compression
        self.chunk_seconds = chunk_seconds
        self.chunk_bytes = chunk_bytes
        self.single_file = self.path.suffix == ".mcap"
        self.topics: dict[str, _Topic] = {}
        self._times = _Times()
        self._writer: Writer | None = None
        self._stream: Any = None
        self._schemas: dict[str, int] = {}

    @property
    def mcap_path(self) -> Path:
        if self.single_file:
            return self.path
        return self.path / f"{self.path.name}_0.mcap"

    def __enter__(self) -> BagWriter:
        self.open()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def open(self) -> None:
        if self.path.exists():
            raise RecordingError(f"{self.path} exists already, not overwriting")
        try:
            if self.single_file:
                if not self.path.parent.is_dir():
                    raise RecordingError(f"{self.path}: directory {self.path.parent} "
                                         "does not exist")
            else:
                self.path.mkdir(parents=False)
            self._stream = open(self.mcap_path, "wb")
            comp = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4,
                    "none": CompressionType.NONE}[self.compression]
            self._writer = Writer(self._stream, chunk_size=self.chunk_bytes, compression=comp)
            self._writer.start(profile="ros2", library="gear_sim_ros")
            self._write_metadata_yaml()
        except OSError as exc:
            raise RecordingError(f"{self.path}: cannot create recording: {exc.strerror}") from None

    def add_topic(self, name: str, msgtype: str, qos: list[dict[str, Any]] | None = None) -> None:
        """Register a topic before writing to it (once per name)."""
        if name in self.topics:
            return
        writer = self._require()
        text, type_hash = message_definition(msgtype)
        if msgtype not in self._schemas:
            self._schemas[msgtype] = writer.register_schema(msgtype, "ros2msg", text.encode())
        profiles = qos if qos is not None else [qos_profile()]
        meta = {"offered_qos_profiles": yaml.safe_dump(profiles, sort_keys=False).strip(),
                "topic_type_hash": type_hash}
        cid = writer.register_channel(name, "cdr", self._schemas[msgtype], meta)
        self.topics[name] = _Topic(name, msgtype, profiles, type_hash, cid)

    def write(self, topic: str, data: bytes, log_time_ns: int,
              publish_time_ns: int | None = None) -> None:
        """Append one serialized message of a registered topic."""
        writer = self._require()
        t = self.topics.get(topic)
        if t is None:
            raise RecordingError(f"topic {topic!r} was not added to {self.path}")
        try:
            writer.add_message(t.channel_id, log_time=log_time_ns, data=data,
                               publish_time=publish_time_ns if publish_time_ns is not None
                               else log_time_ns, sequence=t.count)
        except OSError as exc:
            raise RecordingError(f"{self.mcap_path}: write failed: {exc.strerror}") from None
        t.count += 1
        times = self._times
        times.count += 1
        times.start = log_time_ns if times.start is None else min(times.start, log_time_ns)
        times.end = max(times.end, log_time_ns)
        times.dirty = True
        if times.chunk_start_ns is None:
            times.chunk_start_ns = log_time_ns
        if log_time_ns - times.chunk_start_ns >= self.chunk_seconds * 1e9:
            self.flush()  # by recorded time: offline runs get the same chunking as live ones
        else:
            self.tick()

    def tick(self) -> None:
        """Close the chunk in progress if it was opened chunk_seconds ago (wall clock)."""
        if self._writer is None or not self._times.dirty:
            return
        if time.monotonic() - self._times.last_flush >= self.chunk_seconds:
            self.flush()

    def flush(self) -> None:
        writer = self._require()
        try:
            writer.flush()
            self._write_metadata_yaml()
        except OSError as exc:
            raise RecordingError(f"{self.mcap_path}: write failed: {exc.strerror}") from None
        self._times.last_flush = time.monotonic()
        self._times.chunk_start_ns = None
        self._times.dirty = False

    def close(self) -> None:
        """Finalize: summary, index, metadata record and metadata.yaml. Safe to call twice."""
        if self._writer is None:
            return
        writer, self._writer = self._writer, None
        try:
            writer.add_metadata("rosbag2", {"serialized_metadata": yaml.safe_dump(
                self.metadata()["rosbag2_bagfile_information"], sort_keys=False)})
            writer.finish()
            self._stream.close()
            self._write_metadata_yaml()
        except OSError as exc:
            raise RecordingError(f"{self.mcap_path}: finalizing failed: {exc.strerror}") from None
        finally:
            if not self._stream.closed:
                self._stream.close()

    def _require(self) -> Writer:
        if self._writer is None:
            raise RecordingError(f"{self.path} is not open for writing")
        return self._writer

    def metadata(self) -> dict[str, Any]:
        """metadata.yaml content, as rosbag2 on Jazzy writes it."""
        times = self._times
        start = times.start or 0
        duration = max(0, times.end - start)
        name = self.mcap_path.name
        return {"rosbag2_bagfile_information": {
            "version": METADATA_VERSION,
            "storage_identifier": "mcap",
            "duration": {"nanoseconds": duration},
            "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": times.count,
            "topics_with_message_count": [
                {"topic_metadata": {"name": t.name, "type": t.msgtype,
                                    "serialization_format": "cdr",
                                    "offered_qos_profiles": t.qos,
                                    "type_description_hash": t.type_hash},
                 "message_count": t.count} for t in self.topics.values()],
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [name],
            "files": [{"path": name, "starting_time": {"nanoseconds_since_epoch": start},
                       "duration": {"nanoseconds": duration}, "message_count": times.count}],
            "custom_data": None,
            "ros_distro": "jazzy",
        }}

    def _write_metadata_yaml(self) -> None:
        if self.single_file:
            return
        target = self.path / "metadata.yaml"
        tmp = self.path / ".metadata.yaml.tmp"
        with open(tmp, "w") as fh:  # libyaml's emitter: this runs once a chunk, live
            yaml.dump(self.metadata(), fh, Dumper=_DUMPER, sort_keys=False)
        os.replace(tmp, target)
