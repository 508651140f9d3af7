"""Read recordings (rosbag2 directories or .mcap files), complete or cut short by a kill.

    from gear_sim_ros.io.reader import Recording
    with Recording("rosbag2_2026_12_14-10_00_00") as rec:
        t, p = rec.series("/gear/p")          # numpy arrays, gap-checked by the caller

Reading is sequential (the MCAP summary is not needed) and goes past damage
(gear_sim_ros/io/scan.py): a file whose writer was killed reads up to its last
complete chunk (``truncated``), and a corrupt chunk in the middle costs only its
own messages (``damage`` lists what was skipped).
"""

from __future__ import annotations

import struct
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from mcap.exceptions import McapError
from mcap.reader import make_reader
from numpy.typing import NDArray

from gear_sim_ros.errors import RecordingError
from gear_sim_ros.io.bag_writer import STORE
from gear_sim_ros.io.scan import Damage, McapScan

_READ_ERRORS = (McapError, EOFError, struct.error, ValueError, KeyError, IndexError,
                MemoryError, OSError)


@dataclass(frozen=True)
class RawMessage:
    """One message as stored: topic, type, times in ns, CDR bytes."""

    topic: str
    msgtype: str
    log_time_ns: int
    publish_time_ns: int
    data: bytes


def mcap_file(path: str | Path) -> Path:
    """The MCAP file of a recording: ``path`` itself, or the one in a rosbag2 directory."""
    path = Path(path)
    if not path.exists():
        raise RecordingError(f"{path}: no such recording")
    if path.is_dir():
        files = sorted(path.glob("*.mcap"))
        if not files:
            raise RecordingError(f"{path}: no .mcap file in this directory")
        if len(files) > 1:
            raise RecordingError(f"{path}: {len(files)} .mcap files; split recordings are not "
                                 "supported")
        return files[0]
    return path


class Recording:
    """A recording opened for reading; iterate :meth:`messages` or ask for :meth:`series`."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.file = mcap_file(self.path)
        self.truncated = False
        self.error = ""
        self.damage: list[Damage] = []
        self.first_log_ns: int | None = None
        self.channel_metadata: dict[str, dict[str, str]] = {}
        with open(self.file, "rb") as fh:
            if fh.read(8) != b"\x89MCAP0\r\n":
                raise RecordingError(f"{self.file}: not an MCAP file (bad magic bytes)")

    def __enter__(self) -> Recording:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Nothing stays open between reads (each pass opens the file); kept for ``with``."""

    def messages(self, topics: Iterable[str] | None = None) -> Iterator[RawMessage]:
        """Every intact message in file order (optionally of ``topics`` only).

        Damaged regions are skipped, never guessed at: after the pass, ``damage``
        lists them, ``truncated`` says whether the file was cut short and
        ``error`` describes everything skipped in one line per region.
        """
        wanted = set(topics) if topics is not None else None
        self.truncated, self.error, self.damage = False, "", []
        with open(self.file, "rb") as fh:
            scan = McapScan(fh)
            try:
                for schema, channel, message in scan.messages():
                    self.channel_metadata.setdefault(channel.topic, dict(channel.metadata))
                    if wanted is not None and channel.topic not in wanted:
                        continue
                    yield RawMessage(channel.topic, schema.name if schema else "",
                                     message.log_time, message.publish_time, bytes(message.data))
            finally:
                self.damage = list(scan.damage)
                self.first_log_ns = scan.first_log_ns
                self.truncated = any(d.kind == "cut short" for d in self.damage)
                self.error = "; ".join(d.describe(scan.first_log_ns) for d in self.damage)

    def custom_data(self) -> dict[str, str]:
        """The recording's user metadata (the MCAP metadata record ``custom_data``, as
        metadata.yaml's): an import's source file, channel and options; {} where there is
        none or the file's summary cannot be read."""
        try:
            with open(self.file, "rb") as fh:
                for m in make_reader(fh).iter_metadata():
                    if m.name == "custom_data":
                        return dict(m.metadata)
        except Exception:   # a damaged file: its messages are read by messages(), not this
            return {}
        return {}

    def problems(self) -> list[str]:
        """What the last pass skipped, one line per damaged region (empty when intact)."""
        return [d.describe(self.first_log_ns) for d in self.damage]

    def offered_qos(self, topic: str) -> list[dict[str, Any]]:
        """The recorded offered QoS profiles of ``topic`` (after it has been read)."""
        text = self.channel_metadata.get(topic, {}).get("offered_qos_profiles", "")
        try:
            loaded = yaml.safe_load(text) if text else None
        except yaml.YAMLError:
            loaded = None
        return loaded if isinstance(loaded, list) else []

    def topics(self) -> dict[str, str]:
        """Topic name to message type: from the summary when the file has one, else a scan."""
        try:
            with open(self.file, "rb") as fh:
                summary = make_reader(fh).get_summary()
        except _READ_ERRORS:
            summary = None
        if summary is not None:
            out = {}
            for ch in summary.channels.values():
                schema = summary.schemas.get(ch.schema_id)
                out[ch.topic] = schema.name if schema else ""
                self.channel_metadata.setdefault(ch.topic, dict(ch.metadata))
            return out
        found: dict[str, str] = {}
        for m in self.messages():
            found.setdefault(m.topic, m.msgtype)
        return found

    def decoded(self, topic: str | Iterable[str]) -> Iterator[tuple[RawMessage, Any]]:
        """(raw, message object) pairs of ``topic`` (or topics, in one pass), decoded."""
        for m in self.messages([topic] if isinstance(topic, str) else topic):
            try:
                yield m, STORE.deserialize_cdr(m.data, m.msgtype)
            except Exception as exc:  # corrupt payload: name it, never a traceback
                raise RecordingError(f"{self.file}: message on {m.topic} at {m.log_time_ns} ns "
                                     f"cannot be decoded as {m.msgtype}: {exc}") from None

    def _columns(self, topic: str, msg: Any) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        dims = msg.layout.dim
        if len(dims) != 2 or dims[1].size != 2:
            raise RecordingError(f"{self.file}: {topic} is not a two-column block layout")
        n = int(dims[0].size)
        off = int(msg.layout.data_offset)
        body = np.asarray(msg.data, dtype=np.float64)[off:off + 2 * n]
        return body[0::2].copy(), body[1::2].copy()

    def pairs(self, topic: str) -> Iterator[tuple[NDArray[np.float64], NDArray[np.float64]]]:
        """Blocks of a two-column Float64MultiArray topic as (first, second) arrays."""
        for m, msg in self.decoded(topic):
            yield self._columns(m.topic, msg)

    def series_of(self, topics: Iterable[str], optional: Iterable[str] = ()) -> dict[
            str, tuple[NDArray[np.float64], NDArray[np.float64]]]:
        """All blocks of each topic joined, (time_s, value), read in one pass over the file.

        RecordingError if a topic has no messages, unless it is ``optional``: then it is
        left out (a recorder subscribes to a train's topics that a single pair never
        publishes, and they are in the file with no message).
        """
        skip = set(optional)
        wanted = list(topics)
        blocks: dict[str, list[tuple[NDArray[np.float64], NDArray[np.float64]]]] = {
            t: [] for t in wanted}
        for m, msg in self.decoded(wanted):
            blocks[m.topic].append(self._columns(m.topic, msg))
        out = {}
        for topic, parts in blocks.items():
            if not parts and topic in skip:
                continue
            if not parts:
                raise RecordingError(f"{self.file}: no messages on {topic}")
            out[topic] = (np.concatenate([b[0] for b in parts]),
                          np.concatenate([b[1] for b in parts]))
        return out

    def parameters(self, prefix: str = "/") -> dict[str, Any]:
        """The gearbox's first gear/parameters under ``prefix`` over the schema's defaults
        (a recording from before a parameter existed gets its default); RecordingError if
        the recording has none."""
        from gear_sim_ros.model.schema import defaults

        topic = prefix + "gear/parameters"
        known = defaults()
        for _, msg in self.decoded(topic):
            data = yaml.safe_load(msg.data)
            if isinstance(data, dict):
                return {**known, **{k: v for k, v in data.items() if k in known}}
        raise RecordingError(f"{self.file}: no {topic}: the gearbox is unknown")

    def conditions(self, namespace: str = "") -> list[dict[str, Any]]:
        """The gear/condition messages (the ground truth: faults, wear, scenario step), in
        order; each has ``time_s``, the simulation time from which it is in force."""
        prefix = f"/{namespace.strip('/')}/" if namespace.strip("/") else "/"
        out = []
        for _, msg in self.decoded(prefix + "gear/condition"):
            data = yaml.safe_load(msg.data)
            if isinstance(data, dict):
                out.append(data)
        return out

    def measured_bearings(self, namespace: str = "") -> set[str] | None:
        """named_bearings of this recording's gear/condition."""
        return named_bearings(self.conditions(namespace))

    def gears_known(self, namespace: str = "") -> bool:
        """gears_known of this recording's gear/condition."""
        return gears_known(self.conditions(namespace))

    def condition_at(self, time_s: NDArray[np.float64], namespace: str = "") -> tuple[
            NDArray[np.int64], list[dict[str, Any]]]:
        """The condition in force at each sample: (index into the list, the list).

        Index -1 marks samples before the first condition (none recorded yet).
        """
        conds = self.conditions(namespace)
        starts = np.array([float(c["time_s"]) for c in conds])
        idx = np.searchsorted(starts, np.asarray(time_s), side="right") - 1
        return idx.astype(np.int64), conds

    def severity_at(self, time_s: NDArray[np.float64], fault: str, gear: int,
                    namespace: str = "", stage: int = 1) -> NDArray[np.float64]:
        """Severity of ``fault`` ("crack", "chip", "spall") on ``gear`` of ``stage`` at each
        sample (0: none)."""
        idx, conds = self.condition_at(time_s, namespace)
        per = np.array([max((f["severity"] for f in c["faults"] if f["type"] == fault
                             and f["gear"] == gear and int(f.get("stage", 1)) == stage),
                            default=0.0) for c in conds] + [0.0])
        return np.asarray(per[idx])

    def series(self, topic: str) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """All blocks of ``topic`` joined: (time_s, value). RecordingError if there are none."""
        return self.series_of([topic])[topic]


def topic_prefix(rec: Recording, namespace: str, topic: str = "gear/p") -> str:
    """The namespace prefix of the one gearbox in ``rec`` that has ``topic`` (or the one
    named); RecordingError naming the choices when there are several."""
    if namespace:
        return "/" + namespace.strip("/") + "/"
    topics = [t for t in rec.topics() if t.endswith("/" + topic)]
    if not topics:
        raise RecordingError(f"{rec.path}: no {topic} topic in this recording")
    if len(topics) > 1:
        raise RecordingError(f"{rec.path}: several gearboxes ({', '.join(sorted(topics))}); "
                             "choose one with --namespace")
    return topics[0][: -len(topic)]


def named_bearings(conditions: Sequence[Mapping[str, Any]]) -> set[str] | None:
    """The bearings a measurement's import named (``--bearing``), from its gear/condition;
    None for a simulation. The schema's defaults for the others are not the machine's, so a
    tool reads only these; a measurement that named none reads bearing 1 (as the default
    geometry)."""
    if not conditions or not conditions[0].get("measured"):
        return None
    return set(conditions[0].get("bearings") or {}) or {"1"}


def tacho_synthesized(conditions: Sequence[Mapping[str, Any]]) -> bool:
    """True for a measurement whose gear/tacho was made from the speed given (imported
    without --tacho): it says nothing the speed given does not."""
    return bool(conditions and conditions[0].get("measured")
                and conditions[0].get("tacho") != "measured")


def mesh_places_speed(conditions: Sequence[Mapping[str, Any]], params: Mapping[str, Any]
                      ) -> bool:
    """Whether the synchronous averages take the shaft speed from the mesh line
    (analysis.mesh_speed) instead of the tacho: a synthesized tacho on the input shaft of a
    gearbox whose gears are known."""
    return (tacho_synthesized(conditions) and gears_known(conditions)
            and int(params.get("stages", 1)) >= 1 and int(params.get("tacho_shaft", 1)) == 1)


def gears_known(conditions: Sequence[Mapping[str, Any]]) -> bool:
    """False for a measurement imported without its gearbox (no --preset or --params): its
    gear/parameters hold the schema's default pair, which is not the machine's."""
    return not (conditions and conditions[0].get("measured")
                and not conditions[0].get("gears_known"))

