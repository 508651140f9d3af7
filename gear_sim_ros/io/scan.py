"""Read an MCAP file record by record, past damage: every intact chunk, and what was lost.

The mcap library's readers stop at the first bad record. A recording with one
corrupt chunk in the middle still holds every chunk before and after it, and
the message index records written after each chunk say what the lost one held
(how many messages, of which channels, over which time range). This scanner
keeps everything intact and describes the rest as :class:`Damage`:

- ``corrupt chunk``: a chunk whose framing is intact but whose data do not
  decompress or fail their CRC; the scan goes on after it.
- ``unreadable bytes``: framing destroyed (an impossible record header); the scan
  resynchronises on the next chunk that parses and checks.
- ``cut short``: the file ends before its footer (a killed writer, a truncated
  copy); everything after the offset is missing.
"""

from __future__ import annotations

import io
import os
import struct
import zlib
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import BinaryIO

from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.reader import make_reader
from mcap.records import Channel, Message, MessageIndex, Schema

MAGIC = b"\x89MCAP0\r\n"
_HEADER = struct.Struct("<BQ")          # opcode, record length
_CHUNK_FIXED = struct.Struct("<QQQII")  # start, end, uncompressed size, crc, compression length
_VALID_OPCODES = {int(op) for op in Opcode}
_COMPRESSIONS = ("", "zstd", "lz4")
_RESYNC_WINDOW = 1 << 20


@dataclass
class Damage:
    """One damaged region of a file, and what the file's own indexes say was in it."""

    kind: str                 # "corrupt chunk", "unreadable bytes" or "cut short"
    offset: int               # byte offset of the region in the file
    length: int               # bytes skipped (for "cut short": bytes after the cut, if known)
    detail: str
    messages: int | None = None         # messages lost, when the indexes tell
    start_ns: int | None = None
    end_ns: int | None = None
    topics: dict[str, int] = field(default_factory=dict)

    def describe(self, origin_ns: int | None = None) -> str:
        """One line: where, why, and what was lost (times relative to ``origin_ns``)."""
        text = f"{self.kind} at offset {self.offset}"
        if self.length:
            text += f" ({self.length} bytes)"
        text += f": {self.detail}"
        if self.messages is not None:
            text += f"; {self.messages} messages lost"
            if self.topics:
                text += " (" + ", ".join(f"{t} {n}" for t, n in sorted(self.topics.items())) + ")"
        if self.start_ns is not None and self.end_ns is not None:
            base = origin_ns if origin_ns is not None else 0
            text += (f", log times {(self.start_ns - base) / 1e9:.3f} s to "
                     f"{(self.end_ns - base) / 1e9:.3f} s" + (" after the start" if
                                                             origin_ns is not None else ""))
        return text


class McapScan:
    """One pass over ``fh``: :meth:`messages` yields the intact messages in file order.

    After the pass, ``damage`` lists every damaged region and ``complete`` says
    whether the footer was reached with nothing damaged on the way.
    """

    def __init__(self, fh: BinaryIO) -> None:
        self.fh = fh
        self.size = os.fstat(fh.fileno()).st_size
        self.damage: list[Damage] = []
        self.footer_reached = False
        self.first_log_ns: int | None = None
        self.schemas: dict[int, Schema] = {}
        self.channels: dict[int, Channel] = {}
        self._resync_targets: list[int] = []
        self._orphans: dict[int, Damage] = {}
        self._load_summary()

    @property
    def complete(self) -> bool:
        return self.footer_reached and not self.damage

    def _load_summary(self) -> None:
        """Schemas, channels and chunk offsets from an intact summary, if the file has one."""
        try:
            self.fh.seek(0)
            summary = make_reader(self.fh).get_summary()
        except Exception:
            summary = None
        if summary is None:
            return
        self.schemas.update(summary.schemas)
        self.channels.update(summary.channels)
        self._resync_targets = sorted(ci.chunk_start_offset for ci in summary.chunk_indexes)

    def _read(self, offset: int, n: int) -> bytes:
        return os.pread(self.fh.fileno(), n, offset)

    def messages(self) -> Iterator[tuple[Schema | None, Channel, Message]]:
        """Every intact message with its schema and channel, in file order."""
        if self._read(0, len(MAGIC)) != MAGIC:
            self.damage.append(Damage("unreadable bytes", 0, len(MAGIC), "bad magic bytes"))
            return
        pos = len(MAGIC)
        lost: Damage | None = None  # the damaged chunk whose message indexes follow it
        while True:
            if self.size - pos < _HEADER.size:
                self._cut_short(pos, "the file ends without its summary and footer"
                                if pos == self.size else "the file ends inside a record header")
                break
            opcode, length = _HEADER.unpack(self._read(pos, _HEADER.size))
            end = pos + _HEADER.size + length
            if opcode not in _VALID_OPCODES or end > self.size:
                nxt = self._resync(pos + 1)
                if nxt is None:
                    self._cut_short(pos, f"a record of {length} bytes starts here but only "
                                         f"{self.size - pos - _HEADER.size} remain"
                                    if opcode in _VALID_OPCODES else
                                    f"unreadable record header (opcode 0x{opcode:02x}) and no "
                                    "intact chunk after it")
                    break
                self.damage.append(Damage("unreadable bytes", pos, nxt - pos,
                                          f"unreadable record header (opcode 0x{opcode:02x}, "
                                          f"length {length}); resumed at the next intact chunk"))
                pos, lost = nxt, None
                continue
            body = self._read(pos + _HEADER.size, length)
            if opcode == Opcode.CHUNK:
                records, why = _chunk_records(body)
                lost = None
                if why:
                    lost = Damage("corrupt chunk", pos, end - pos, why, messages=0)
                    self.damage.append(lost)
                for rec in records:
                    yield from self._take(rec)
            elif opcode == Opcode.MESSAGE_INDEX and lost is not None:
                self._count_lost(lost, body)
            elif opcode in (Opcode.SCHEMA, Opcode.CHANNEL, Opcode.MESSAGE):
                lost = None
                single = _parse(opcode, body)
                if single is not None:
                    yield from self._take(single)
            elif opcode == Opcode.FOOTER:
                self.footer_reached = True
                break
            elif opcode != Opcode.MESSAGE_INDEX:
                lost = None
            pos = end
        self.damage.extend(self._orphans.values())

    def _take(self, rec: Schema | Channel | Message) -> Iterator[tuple[Schema | None, Channel,
                                                                          Message]]:
        if isinstance(rec, Schema):
            self.schemas[rec.id] = rec
        elif isinstance(rec, Channel):
            self.channels[rec.id] = rec
        else:
            channel = self.channels.get(rec.channel_id)
            if channel is None:
                orphan = self._orphans.setdefault(rec.channel_id, Damage(
                    "unknown channel", 0, 0, f"messages of channel {rec.channel_id}, whose "
                    "definition was in a damaged region", messages=0))
                orphan.messages = (orphan.messages or 0) + 1
                return
            if self.first_log_ns is None:
                self.first_log_ns = rec.log_time
            yield self.schemas.get(channel.schema_id), channel, rec

    def _count_lost(self, lost: Damage, body: bytes) -> None:
        try:
            index = MessageIndex.read(ReadDataStream(io.BytesIO(body)))
        except Exception:
            lost.messages = None
            return
        if not index.records or lost.messages is None:
            return
        lost.messages += len(index.records)
        times = [t for t, _ in index.records]
        lo, hi = min(times), max(times)
        lost.start_ns = lo if lost.start_ns is None else min(lost.start_ns, lo)
        lost.end_ns = hi if lost.end_ns is None else max(lost.end_ns, hi)
        channel = self.channels.get(index.channel_id)
        topic = channel.topic if channel else f"channel {index.channel_id}"
        lost.topics[topic] = lost.topics.get(topic, 0) + len(index.records)

    def _cut_short(self, pos: int, detail: str) -> None:
        self.damage.append(Damage("cut short", pos, self.size - pos, detail))

    def _resync(self, start: int) -> int | None:
        """Offset of the next intact chunk (or summary record) at or after ``start``."""
        for target in self._resync_targets:
            if target >= start and _chunk_records(self._chunk_body(target))[1] == "":
                return target
        pos = start
        while pos < self.size:
            window = self._read(pos, _RESYNC_WINDOW)
            at = window.find(bytes([Opcode.CHUNK]))
            while at != -1:
                cand = pos + at
                body = self._chunk_body(cand)
                if body and _chunk_records(body)[1] == "":
                    return cand
                at = window.find(bytes([Opcode.CHUNK]), at + 1)
            pos += len(window)
        return None

    def _chunk_body(self, pos: int) -> bytes:
        """The body of a plausible chunk record at ``pos``, or b"" if the header is not one."""
        head = self._read(pos, _HEADER.size + _CHUNK_FIXED.size)
        if len(head) < _HEADER.size + _CHUNK_FIXED.size:
            return b""
        opcode, length = _HEADER.unpack_from(head)
        *_, clen = _CHUNK_FIXED.unpack_from(head, _HEADER.size)
        if opcode != Opcode.CHUNK or clen > 8 or pos + _HEADER.size + length > self.size:
            return b""
        body = self._read(pos + _HEADER.size, length)
        fixed = _CHUNK_FIXED.size + clen + 8
        if len(body) < fixed:
            return b""
        (data_len,) = struct.unpack_from("<Q", body, _CHUNK_FIXED.size + clen)
        return body if fixed + data_len == length else b""


def _parse(opcode: int, body: bytes) -> Schema | Channel | Message | None:
    stream = ReadDataStream(io.BytesIO(body))
    try:
        if opcode == Opcode.SCHEMA:
            return Schema.read(stream)
        if opcode == Opcode.CHANNEL:
            return Channel.read(stream)
        return Message.read(stream, len(body))
    except Exception:
        return None


def _chunk_records(body: bytes) -> tuple[list[Schema | Channel | Message], str]:
    """The records of one chunk, or ([], why) when it does not decompress or check."""
    if not body:
        return [], "not a chunk record"
    try:
        _, _, usize, crc, clen = _CHUNK_FIXED.unpack_from(body)
        compression = body[_CHUNK_FIXED.size:_CHUNK_FIXED.size + clen].decode()
        if compression not in _COMPRESSIONS:
            return [], f"unknown compression {compression!r}"
        off = _CHUNK_FIXED.size + clen
        (dlen,) = struct.unpack_from("<Q", body, off)
        data = body[off + 8:off + 8 + dlen]
        if compression == "zstd":
            import zstandard

            raw = zstandard.ZstdDecompressor().decompress(data, max_output_size=usize)
        elif compression == "lz4":
            import lz4.frame

            raw = lz4.frame.decompress(data)
        else:
            raw = data
    except Exception as exc:
        return [], f"does not decompress ({type(exc).__name__}: {exc})"
    if len(raw) != usize:
        return [], f"decompresses to {len(raw)} bytes, its header says {usize}"
    if crc and zlib.crc32(raw) != crc:
        return [], "CRC mismatch"
    records: list[Schema | Channel | Message] = []
    pos = 0
    while pos < len(raw):
        if len(raw) - pos < _HEADER.size:
            return [], "chunk records do not fit its data"
        opcode, length = _HEADER.unpack_from(raw, pos)
        rec_end = pos + _HEADER.size + length
        if rec_end > len(raw):
            return [], "chunk records do not fit its data"
        if opcode in (Opcode.SCHEMA, Opcode.CHANNEL, Opcode.MESSAGE):
            rec = _parse(opcode, raw[pos + _HEADER.size:rec_end])
            if rec is None:
                return [], f"unreadable record at chunk offset {pos}"
            records.append(rec)
        pos = rec_end
    return records, ""
