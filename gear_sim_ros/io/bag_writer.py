"""rosbag2-compatible recordings: a directory with metadata.yaml (Jazzy, version 9) and MCAP.

The MCAP file has profile ``ros2``, ``cdr`` messages, ``ros2msg`` schemas with
their full dependency text, ``offered_qos_profiles`` and ``topic_type_hash``
channel metadata, and zstd (or lz4) chunks. A chunk is closed at least every
``chunk_seconds``, and metadata.yaml is rewritten (atomically) with it, so a
killed writer loses at most the chunk in progress.

A failed write (a full disk) leaves a file every reader opens: the writer keeps the
end of the last chunk that reached the file whole, and on a failure cuts the file
back to it, forgets what came after (messages, counts), and writes the summary and
footer of what is there. The room for that is kept from the start: a reserve file
beside the recording, grown with the summary it will have to hold (its chunk index
grows with every chunk), and deleted just before the summary is written.
"""

from __future__ import annotations

import copy
import os
import re
import shutil
import struct
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import IO, Any, cast

import mcap.writer
import yaml
import zstandard
from mcap.opcode import Opcode
from mcap.records import MessageIndex
from mcap.writer import CompressionType, Writer
from rosbags.typesys import Stores, get_typestore

from gear_sim_ros.errors import RecordingError

STORE = get_typestore(Stores.ROS2_JAZZY)
METADATA_VERSION = 9
_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
_NEVER = {"sec": 9223372036, "nsec": 854775807}
RESERVE_BASE = 64 * 1024      # summary, footer, metadata record and metadata.yaml
RESERVE_PER_CHUNK = 96        # a chunk index record, and per channel:
RESERVE_PER_CHANNEL = 16      # its message-index offset in that chunk index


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


ZSTD_LEVEL = 1


class _ChunkZstd:
    """What mcap 1.6's Writer calls to compress a chunk (zstandard.compress), at ZSTD_LEVEL.

    Its own call takes libzstd's default, level 3. Level 1 is what `ros2 bag record -s mcap`
    writes on Jazzy (mcap C++'s CompressionLevel::Default); on this project's recordings it
    compresses 2.3x faster (404 against 176 MB/s) to 7 % more bytes (a ratio of 2.53 against
    2.72), and compression was a fifth of a live recorder's CPU (docs/performance.md)."""

    def __init__(self, level: int) -> None:
        self.level = level

    def compress(self, data: bytes) -> bytes:
        return zstandard.ZstdCompressor(level=self.level).compress(data)


mcap.writer.zstandard = _ChunkZstd(ZSTD_LEVEL)   # type: ignore[assignment]

# Placeholders for the numbers in metadata.yaml's template (_metadata_text): no count or
# time is negative, and each is written after "key: ".
_SLOT = -9_000_000_000_000_000_000
_SLOT_RE = re.compile(r"(?<=: )-9000000000000000(\d{3})$", re.MULTILINE)

# An MCAP Message record: opcode, record length, channel id, sequence, log and publish time.
_MESSAGE = struct.Struct("<BQHIQQ")

_PRIVATE = "_Writer__"   # mcap 1.6's Writer keeps its summary state in private fields


def _private(writer: Writer, name: str) -> Any:
    return getattr(writer, _PRIVATE + name)


class _File:
    """The MCAP writer's stream: unbuffered, so that what a failed write leaves behind is
    on disk (and cut off), never in a buffer that a later flush would still append."""

    def __init__(self, path: Path) -> None:
        self.raw = open(path, "wb", buffering=0)
        self.position = 0

    def write(self, data: bytes) -> int:
        view = memoryview(data)
        while view:
            n = self.raw.write(view)
            if not n:
                raise OSError(28, os.strerror(28))
            self.position += n
            view = view[n:]
        return len(data)

    def tell(self) -> int:
        return self.position

    def flush(self) -> None:
        pass

    def cut(self, position: int) -> None:
        os.ftruncate(self.raw.fileno(), position)
        self.raw.seek(position)
        self.position = position

    @property
    def closed(self) -> bool:
        return self.raw.closed

    def close(self) -> None:
        self.raw.close()


@dataclass
class _Committed:
    """What the file holds whole: its length, and the writer's and our counts then."""

    position: int
    chunks: int
    metadata: int
    statistics: Any
    counts: dict[str, int]
    times: _Times


class BagWriter:
    """Write one recording. ``path`` is a directory (rosbag2) or, ending in .mcap, one file.

    Use as a context manager; close() finalizes the summary, index and metadata.yaml.
    Raises RecordingError naming the path on any failure to create or write.
    """

    def __init__(self, path: str | Path, compression: str = "zstd",
                 chunk_seconds: float = 1.0, chunk_bytes: int = 4 * 1024 * 1024,
                 custom_data: dict[str, str] | None = None) -> None:
        self.path = Path(path)
        # metadata.yaml's custom_data (rosbag2's user metadata, strings), and an MCAP
        # metadata record of the same name: where an imported recording came from
        self.custom_data = dict(custom_data) if custom_data else None
        if compression not in ("zstd", "lz4", "none"):
            raise RecordingError(f"compression {compression!r}: expected zstd, lz4 or none")
        self.compression = compression
        self.chunk_seconds = chunk_seconds
        self.chunk_bytes = chunk_bytes
        self.single_file = self.path.suffix == ".mcap"
        self.topics: dict[str, _Topic] = {}
        self._times = _Times()
        self._writer: Writer | None = None
        self._statistics: Any = None   # the writer's Statistics record (chunk_count)
        self._yaml: tuple[int, list[str], list[int]] | None = None   # see _metadata_text
        self._stream: _File | None = None
        self._schemas: dict[str, int] = {}
        self._committed: _Committed | None = None
        self._reserved = 0
        self.free_space_warn_bytes = 0   # > 0: free_space_low() says when less is left
        self.failure: str | None = None  # the first write failure, once the file was cut

    @property
    def mcap_path(self) -> Path:
        if self.single_file:
            return self.path
        return self.path / f"{self.path.name}_0.mcap"

    @property
    def reserve_path(self) -> Path:
        """Room kept for finalizing: deleted before the summary is written."""
        if self.single_file:
            return self.path.with_name(f".{self.path.name}.reserve")
        return self.path / ".finalize.reserve"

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
            self._stream = _File(self.mcap_path)
            comp = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4,
                    "none": CompressionType.NONE}[self.compression]
            self._writer = Writer(cast(IO[Any], self._stream), chunk_size=self.chunk_bytes,
                                  compression=comp)
            self._writer.start(profile="ros2", library="gear_sim_ros")
            self._statistics = self._stats()
            self._reserved = 0
            self._keep_reserve()
            self._commit()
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
        meta = {"offered_qos_profiles": yaml.dump(profiles, Dumper=_DUMPER,
                                                  sort_keys=False).strip(),
                "topic_type_hash": type_hash}
        cid = writer.register_channel(name, "cdr", self._schemas[msgtype], meta)
        self.topics[name] = _Topic(name, msgtype, profiles, type_hash, cid)

    def write(self, topic: str, data: bytes, log_time_ns: int,
              publish_time_ns: int | None = None) -> None:
        """Append one serialized message of a registered topic."""
        self._append(self._topic(topic), data, log_time_ns,
                     log_time_ns if publish_time_ns is None else publish_time_ns)
        self.tick()

    def write_taken(self, topic: str, taken: list[tuple[bytes, dict[str, int]]]) -> None:
        """Append messages as rclpy's raw take gives them, (data, info), in that order:
        logged at their reception time, published at their source time."""
        t = self._topic(topic)
        for data, info in taken:
            self._append(t, data, info["received_timestamp"], info["source_timestamp"])
        self.tick()

    def _topic(self, topic: str) -> _Topic:
        self._require()
        t = self.topics.get(topic)
        if t is None:
            raise RecordingError(f"topic {topic!r} was not added to {self.path}")
        return t

    def _append(self, t: _Topic, data: bytes, log_time_ns: int, publish_time_ns: int) -> None:
        """One message: the per-message path of a live recording (2000 and more a second),
        so its bookkeeping is a few comparisons; a chunk the writer closed by size is
        checkpointed, one open for chunk_seconds of recorded time is closed."""
        writer, stats, times = self._writer, self._statistics, self._times
        assert writer is not None
        chunks = stats.chunk_count
        try:
            self._add_message(t.channel_id, t.count, log_time_ns, publish_time_ns, data)
        except OSError as exc:
            raise self._failed(exc) from None
        t.count += 1
        times.count += 1
        if times.start is None or log_time_ns < times.start:
            times.start = log_time_ns
        if log_time_ns > times.end:
            times.end = log_time_ns
        times.dirty = True
        if times.chunk_start_ns is None:
            times.chunk_start_ns = log_time_ns
        if stats.chunk_count != chunks:
            self._checkpoint()   # the writer closed a full chunk by itself, this message in it
        if log_time_ns - times.chunk_start_ns >= self.chunk_seconds * 1e9:
            self.flush()  # by recorded time: offline runs get the same chunking as live ones

    def _add_message(self, channel_id: int, sequence: int, log_time: int, publish_time: int,
                     data: bytes) -> None:
        """What mcap 1.6's Writer.add_message does to a chunked file, in one pack: its
        Message object and eight struct calls per message were half of a live recorder's
        Python time. The same bytes (test_recording.py compares the files)."""
        stats, builder = self._statistics, _private(self._require(), "chunk_builder")
        if stats.message_count == 0 or log_time < stats.message_start_time:
            stats.message_start_time = log_time
        if log_time > stats.message_end_time:
            stats.message_end_time = log_time
        stats.channel_message_counts[channel_id] += 1
        stats.message_count += 1
        if builder.num_messages == 0 or log_time < builder.message_start_time:
            builder.message_start_time = log_time
        if log_time > builder.message_end_time:
            builder.message_end_time = log_time
        index = builder.message_indices.get(channel_id)
        if index is None:
            index = builder.message_indices[channel_id] = MessageIndex(channel_id=channel_id,
                                                                       records=[])
        buf = builder.record_writer._buffer
        index.records.append((log_time, buf.tell()))
        builder.num_messages += 1
        buf.write(_MESSAGE.pack(Opcode.MESSAGE, 22 + len(data), channel_id, sequence, log_time,
                                publish_time))
        buf.write(data)
        if buf.tell() > self.chunk_bytes:
            _private(self._require(), "finalize_chunk")()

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
        except OSError as exc:
            raise self._failed(exc) from None
        self._checkpoint()
        try:
            self._write_metadata_yaml()
        except OSError as exc:
            raise self._failed(exc) from None
        self._times.last_flush = time.monotonic()
        self._times.chunk_start_ns = None
        self._times.dirty = False

    def close(self) -> None:
        """Finalize: summary, index, metadata record and metadata.yaml. Safe to call twice."""
        if self._writer is None:
            return
        writer = self._writer
        stream = self._stream
        assert stream is not None
        try:
            self._release_reserve()
            try:
                writer.add_metadata("rosbag2", {"serialized_metadata": yaml.dump(
                    self.metadata()["rosbag2_bagfile_information"], Dumper=_DUMPER,
                    sort_keys=False)})
                if self.custom_data:
                    writer.add_metadata("custom_data", self.custom_data)
                writer.finish()
            except OSError as exc:
                # No room for the last chunk: finish with what the file holds whole.
                self._rescue(exc)
                writer.finish()
            self._writer = None
            stream.close()
            self._write_metadata_yaml()
        except OSError as exc:
            raise RecordingError(f"{self.mcap_path}: finalizing failed: {exc.strerror}") from None
        finally:
            self._writer = None
            if not stream.closed:
                stream.close()

    def free_space_low(self) -> int | None:
        """The bytes left on the recording's filesystem when fewer than
        free_space_warn_bytes; None otherwise (or when the check is off)."""
        if self.free_space_warn_bytes <= 0:
            return None
        try:
            free = shutil.disk_usage(self.mcap_path.parent).free
        except OSError:
            return None
        return free if free < self.free_space_warn_bytes else None

    # The last whole chunk, and the cut back to it.
    def _chunk_count(self) -> int:
        return int(self._stats().chunk_count)

    def _stats(self) -> Any:
        return _private(self._require(), "statistics")

    def _keep_reserve(self) -> None:
        """Grow the reserve file to what finalizing the file as it is now would need."""
        need = (RESERVE_BASE + self._chunk_count() * (
            RESERVE_PER_CHUNK + RESERVE_PER_CHANNEL * max(1, len(self.topics))))
        if need <= self._reserved:
            return
        need = max(need, 2 * self._reserved)   # grown in doublings: few syscalls
        with open(self.reserve_path, "ab") as fh:
            os.posix_fallocate(fh.fileno(), 0, need)
        self._reserved = need

    def _release_reserve(self) -> None:
        self.reserve_path.unlink(missing_ok=True)
        self._reserved = 0

    def _commit(self) -> None:
        assert self._stream is not None
        writer = self._require()
        self._committed = _Committed(
            self._stream.tell(), len(_private(writer, "chunk_indices")),
            len(_private(writer, "metadata_indexes")), copy.deepcopy(self._stats()),
            {n: t.count for n, t in self.topics.items()}, replace(self._times))

    def _checkpoint(self) -> None:
        """The file is whole up to here; keep room to finalize it as it is now."""
        self._commit()
        try:
            self._keep_reserve()
        except OSError as exc:   # no room to keep: stop here, while the summary still fits
            raise self._failed(exc) from None

    def _rescue(self, exc: OSError) -> None:
        """Cut the file back to the last whole chunk and make the writer and the counts
        say what it holds (mcap 1.6's Writer keeps its summary in private fields)."""
        writer, mark, stream = self._require(), self._committed, self._stream
        assert mark is not None and stream is not None
        if self.failure is None:
            self.failure = f"{self.mcap_path}: write failed: {exc.strerror}"
        self._release_reserve()
        stream.cut(mark.position)
        del _private(writer, "chunk_indices")[mark.chunks:]
        del _private(writer, "metadata_indexes")[mark.metadata:]
        del _private(writer, "summary_offsets")[:]   # a finish() cut short
        setattr(writer, _PRIVATE + "statistics", copy.deepcopy(mark.statistics))
        self._statistics = self._stats()
        builder = _private(writer, "chunk_builder")
        if builder is not None:
            builder.reset()
        _private(writer, "record_builder").end()   # drop what was not written
        for name, topic in self.topics.items():
            topic.count = mark.counts.get(name, 0)
        self._times = replace(mark.times)

    def _failed(self, exc: OSError) -> RecordingError:
        """A write failed: cut back to the last whole chunk; the error to raise."""
        self._rescue(exc)
        return RecordingError(self.failure or f"{self.mcap_path}: write failed")

    def _require(self) -> Writer:
        if self._writer is None:
            raise RecordingError(f"{self.path} is not open for writing")
        return self._writer

    def metadata(self) -> dict[str, Any]:
        """metadata.yaml content, as rosbag2 on Jazzy writes it."""
        times = self._times
        start = times.start or 0
        return self._metadata(start, max(0, times.end - start), times.count,
                              *(t.count for t in self.topics.values()))

    def _metadata(self, start: int, duration: int, count: int, *counts: int) -> dict[str, Any]:
        name = self.mcap_path.name
        return {"rosbag2_bagfile_information": {
            "version": METADATA_VERSION,
            "storage_identifier": "mcap",
            "duration": {"nanoseconds": duration},
            "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": count,
            "topics_with_message_count": [
                {"topic_metadata": {"name": t.name, "type": t.msgtype,
                                    "serialization_format": "cdr",
                                    "offered_qos_profiles": t.qos,
                                    "type_description_hash": t.type_hash},
                 "message_count": c} for t, c in zip(self.topics.values(), counts, strict=True)],
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [name],
            "files": [{"path": name, "starting_time": {"nanoseconds_since_epoch": start},
                       "duration": {"nanoseconds": duration}, "message_count": count}],
            "custom_data": self.custom_data,
            "ros_distro": "jazzy",
        }}

    def _write_metadata_yaml(self) -> None:
        if self.single_file:
            return
        target = self.path / "metadata.yaml"
        tmp = self.path / ".metadata.yaml.tmp"
        with open(tmp, "w") as fh:
            fh.write(self._metadata_text())
        os.replace(tmp, target)

    def _metadata_text(self) -> str:
        """metadata.yaml's text: metadata() dumped once per set of topics with placeholders
        for its numbers, which each chunk fills in. Dumping it whole took 8 ms a chunk with
        55 topics (PyYAML's representer is Python, even with libyaml's emitter)."""
        n = 3 + len(self.topics)
        if n > 1000:   # more than the placeholders tell apart
            return str(yaml.dump(self.metadata(), Dumper=_DUMPER, sort_keys=False))
        if self._yaml is None or self._yaml[0] != len(self.topics):
            text = yaml.dump(self._metadata(*(_SLOT - i for i in range(n))), Dumper=_DUMPER,
                             sort_keys=False)
            parts = _SLOT_RE.split(text)    # literal, slot, literal, slot, ..., literal
            self._yaml = (len(self.topics), parts[::2], [int(k) for k in parts[1::2]])
        times = self._times
        start = times.start or 0
        values = [start, max(0, times.end - start), times.count,
                  *(t.count for t in self.topics.values())]
        _, literals, slots = self._yaml
        out = [literals[0]]
        for slot, literal in zip(slots, literals[1:], strict=True):
            out += [str(values[slot]), literal]
        return "".join(out)
