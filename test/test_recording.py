"""Recordings: format compatibility, live recording, kills, bad input, replay."""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import time
from collections.abc import Iterator, Sequence
from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from rclpy.node import Node
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore
from std_msgs.msg import Float64MultiArray

from gear_sim_ros.errors import RecordingError
from gear_sim_ros.io.bag_writer import BagWriter
from gear_sim_ros.io.layout import BLOCK_TOPICS
from gear_sim_ros.io.reader import Recording
from gear_sim_ros.model.integrator import simulate
from gear_sim_ros.nodes.gear_node import telemetry_qos

from conftest import run_cli
from rosutil import NodeProcess, metadata_count, ros_node, spin_until, wait_for

JAZZY = get_typestore(Stores.ROS2_JAZZY)
TOPICS = ("/gear/p", "/gear/velocity", "/gear/mesh_force", "/gear/backlash")
METADATA_KEYS = {"version", "storage_identifier", "duration", "starting_time", "message_count",
                 "topics_with_message_count", "compression_format", "compression_mode",
                 "relative_file_paths", "files", "custom_data", "ros_distro"}
QOS_KEYS = {"history", "depth", "reliability", "durability", "deadline", "lifespan",
            "liveliness", "liveliness_lease_duration", "avoid_ros_namespace_conventions"}


@pytest.fixture(scope="module")
def offline(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("offline") / "run1"
    res = run_cli("simulate", "--set", "ra1=3.2", "--duration", "20000", "--settle", "100",
                  "-o", str(out))
    assert res.returncode == 0, res.stderr
    return out


def check_mcap(path: Path) -> int:
    """Open with the mcap seeking reader: profile, encodings, schemas, channel metadata."""
    with open(path, "rb") as fh:
        reader = make_reader(fh)
        header = reader.get_header()
        summary = reader.get_summary()
        assert summary is not None, "no summary: the file was not finalized"
        assert header.profile == "ros2"
        for schema in summary.schemas.values():
            assert schema.encoding == "ros2msg"
            if schema.name == "std_msgs/msg/Float64MultiArray":
                assert "MSG: std_msgs/MultiArrayLayout" in schema.data.decode()
                assert "MSG: std_msgs/MultiArrayDimension" in schema.data.decode()
        for channel in summary.channels.values():
            assert channel.message_encoding == "cdr"
            qos = yaml.safe_load(channel.metadata["offered_qos_profiles"])
            assert isinstance(qos, list) and set(qos[0]) == QOS_KEYS
            assert channel.metadata["topic_type_hash"].startswith("RIHS01_")
        assert all(ci.compression in ("zstd", "lz4") for ci in summary.chunk_indexes)
        assert summary.statistics is not None
        count = sum(1 for _ in reader.iter_messages())
        assert count == summary.statistics.message_count
    return count


def check_rosbags(path: Path) -> dict[str, int]:
    counts: dict[str, int] = {}
    with AnyReader([path], default_typestore=JAZZY) as reader:
        for conn, _, raw in reader.messages():
            reader.deserialize(raw, conn.msgtype)
            counts[conn.topic] = counts.get(conn.topic, 0) + 1
    return counts


def check_every_reader_decodes_every_message(path: Path) -> dict[str, int]:
    """rosbags decodes every message of every topic, and re-serializes each to exactly its
    recorded bytes (up to the payload's zero padding); mcap's ROS 2 decoder decodes every one
    too. The counts per topic."""
    from mcap_ros2.decoder import DecoderFactory

    counts = {}
    with AnyReader([path], default_typestore=JAZZY) as reader:
        for conn, _, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            again = JAZZY.serialize_cdr(msg, conn.msgtype)
            # The same bytes, but for the zeros that pad a DDS payload to a multiple of four
            # (FastCDR adds them, rosbags does not: a String of 199 characters records 208).
            pad = len(raw) - len(again)
            assert bytes(raw[:len(again)]) == bytes(again) and (
                pad == 0 or (0 < pad < 4 and len(raw) % 4 == 0
                             and not any(bytes(raw[len(again):])))), (
                conn.topic, len(raw), len(again))
            counts[conn.topic] = counts.get(conn.topic, 0) + 1
    decoded: dict[str, int] = {}
    with open(next(path.glob("*.mcap")), "rb") as fh:
        for _, channel, _, _ in make_reader(
                fh, decoder_factories=[DecoderFactory()]).iter_decoded_messages():
            decoded[channel.topic] = decoded.get(channel.topic, 0) + 1
    assert decoded == counts
    return counts


def check_metadata(path: Path, counts: dict[str, int]) -> None:
    meta = yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert set(meta) == METADATA_KEYS
    assert meta["version"] == 9 and meta["storage_identifier"] == "mcap"
    assert meta["message_count"] == sum(counts.values())
    assert meta["relative_file_paths"] == [f"{path.name}_0.mcap"]
    recorded = {t["topic_metadata"]["name"]: t["message_count"]
                for t in meta["topics_with_message_count"]}
    assert {k: v for k, v in recorded.items() if v} == counts
    for t in meta["topics_with_message_count"]:
        md = t["topic_metadata"]
        assert md["serialization_format"] == "cdr"
        assert set(md["offered_qos_profiles"][0]) == QOS_KEYS
        assert md["type_description_hash"].startswith("RIHS01_")


def test_offline_recording_opens_everywhere_and_holds_the_run(offline: Path) -> None:
    n = check_mcap(next(offline.glob("*.mcap")))
    counts = check_rosbags(offline)
    assert sum(counts.values()) == n
    check_metadata(offline, counts)
    run = simulate({"ra1": 3.2}, 20000)
    with Recording(offline) as rec:
        for topic, key in zip(TOPICS, ("p", "velocity", "mesh_force", "backlash"), strict=True):
            t, x = rec.series(topic)
            np.testing.assert_array_equal(x, getattr(run, key))
            np.testing.assert_array_equal(t, run.time_s)
        params = next(iter(rec.decoded("/gear/parameters")))[1].data
        assert yaml.safe_load(params)["ra1"] == 3.2
        assert not rec.truncated


def test_single_file_mcap_output(tmp_path: Path) -> None:
    out = tmp_path / "run.mcap"
    res = run_cli("simulate", "--duration", "200", "--settle", "10", "-o", str(out))
    assert res.returncode == 0, res.stderr
    check_mcap(out)
    check_rosbags(out)


@pytest.fixture(scope="module")
def graph() -> Iterator[Node]:
    yield from ros_node("test_recording_graph")


def recorder_ready(proc: NodeProcess, graph: Node, topics: Sequence[str]) -> None:
    """Wait until the recorder's subscriptions are seen from another process, then settle."""
    wait_for(lambda: all(graph.count_subscribers(t) > 0 for t in topics) or not proc.alive(),
             30, f"the recorder's subscriptions to {list(topics)}")
    assert proc.alive(), proc.stop()[2]
    time.sleep(1.5)  # discovery goes both ways: let the recorder's side settle too


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_live_recording_is_finalized_by_signal_and_loses_nothing(tmp_path: Path, graph: Node,
                                                                 sig: int) -> None:
    out = tmp_path / "live"
    ns = f"/rec{int(sig)}"
    rec_args = ["-o", str(out), f"{ns}/gear/p", f"{ns}/gear/velocity", f"{ns}/gear/mesh_force",
                f"{ns}/gear/backlash", f"{ns}/gear/parameters", "/diagnostics"]
    with NodeProcess("recorder_node", *rec_args) as recorder:
        recorder_ready(recorder, graph, rec_args[2:6])
        seen: list[object] = []
        sub = graph.create_subscription(Float64MultiArray, f"{ns}/gear/p", seen.append,
                                        telemetry_qos(50.0))
        with NodeProcess("gear_node", "--ros-args", "-r", f"__ns:={ns}") as node:
            # streaming first (a loaded machine can take seconds to start gear_node), then 4 s
            spin_until(graph, lambda: bool(seen) or not node.alive(), 60, "gear_node streaming")
            time.sleep(4.0)
            code, _, node_err = node.stop(signal.SIGINT)
            assert code == 0, node_err
        graph.destroy_subscription(sub)
        time.sleep(1.0)
        code, _, rec_err = recorder.stop(sig)
    assert code == 0, rec_err
    published = int(re.search(r"published \d+ samples in (\d+) blocks", node_err).group(1))
    n = check_mcap(next(out.glob("*.mcap")))
    counts = check_rosbags(out)
    check_metadata(out, counts)
    assert n == sum(counts.values())
    # The exit summary counts what `gear_sim info` shows and, apart, what was subscribed.
    summary = re.search(r"(\d+) messages on (\d+) topics \((\d+) subscribed\)", rec_err)
    assert summary, rec_err
    assert (int(summary[1]), int(summary[2]), int(summary[3])) == (n, len(counts),
                                                                  len(rec_args) - 2)
    with Recording(out) as rec:
        for topic in TOPICS:
            t, _ = rec.series(f"{ns}{topic}")
            idx = np.rint(t * 20000).astype(int)
            # From the first block delivered to the last one published, nothing is missing.
            # (Blocks published before DDS matched the recorder's reader are not delivered
            # to it at all, as with ros2 bag record.)
            assert np.all(np.diff(idx) == 1), f"{topic}: a gap in the recording"
            assert idx[-1] == published * 400 - 1, f"{topic}: the last blocks are missing"
            assert counts[f"{ns}{topic}"] == published - idx[0] // 400
            assert idx[0] < 8 * 20000, "recording started late"


def test_sigkill_loses_at_most_the_last_chunk_and_recover_completes(tmp_path: Path) -> None:
    out = tmp_path / "killed"
    with NodeProcess("gear_node", "--ros-args", "-r", "__ns:=/kill") as node:
        with NodeProcess("recorder_node", "-o", str(out), "/kill/gear/p") as recorder:
            wait_for(lambda: metadata_count(out) > 0, 30, "recorded messages")
            time.sleep(3.0)
            recorder.proc.kill()
            recorder.proc.wait()
            killed_at = time.time_ns()
        node.stop(signal.SIGINT)
    with Recording(out) as rec:
        t, p = rec.series("/kill/gear/p")
        assert rec.truncated, "a killed recording has no summary: the reader must say so"
        last_ns = max(m.log_time_ns for m in rec.messages())
    assert t.size > 0 and np.all(np.isfinite(p))
    # All but at most the last chunk (one second by default) is readable; the margin is
    # the recorder's 0.25 s flush timer and scheduling on a loaded machine.
    assert (killed_at - last_ns) / 1e9 < 1.0 + 1.0
    info = run_cli("info", str(out))
    assert info.returncode == 0 and "cut short" in info.stdout
    before = _digest(out)
    res = run_cli("recover", str(out))
    assert res.returncode == 0, res.stderr
    assert _digest(out) == before, "recover must leave the original as it was"
    fixed = out.with_name(out.name + "_recovered")
    n = check_mcap(next(fixed.glob("*.mcap")))
    assert n == sum(check_rosbags(fixed).values()) == t.size // 400
    with Recording(fixed) as rec:
        t2, _ = rec.series("/kill/gear/p")
    np.testing.assert_array_equal(t2, t)


def test_truncated_file_reads_up_to_the_cut(offline: Path, tmp_path: Path) -> None:
    src = next(offline.glob("*.mcap"))
    cut = tmp_path / "cut.mcap"
    data = src.read_bytes()
    cut.write_bytes(data[: len(data) // 2])
    with Recording(cut) as rec:
        msgs = list(rec.messages())
        assert rec.truncated and rec.error
    assert 0 < len(msgs) < sum(1 for _ in Recording(src).messages())
    info = run_cli("info", str(cut))
    assert info.returncode == 0 and "cut short" in info.stdout


@pytest.mark.parametrize("content", [b"", b"garbage, not a recording\n" * 10,
                                     b"\x89MCAP0\r\n" + os.urandom(5000)])
def test_garbage_input_gives_a_clear_error(tmp_path: Path, content: bytes) -> None:
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(content)
    for args in (["info", str(bad)], ["replay", str(bad), "--rate", "0"]):
        res = run_cli(*args, timeout=60)
        assert "Traceback" not in res.stderr, res.stderr
        if content.startswith(b"\x89MCAP0"):
            assert res.returncode in (0, 2), res.stderr
        else:
            assert res.returncode == 2 and "not an MCAP file" in res.stderr
    res = run_cli("info", str(tmp_path / "missing"))
    assert res.returncode == 2 and "no such recording" in res.stderr


def test_unwritable_or_existing_output_is_a_clear_error(tmp_path: Path) -> None:
    for target, words in ((Path("/proc/gear_sim_test/out"), "cannot create recording"),
                          (tmp_path, "exists already")):
        proc = subprocess.run([*_exe("recorder_node"), "-o", str(target)], capture_output=True,
                              text=True, timeout=60, check=False)
        assert proc.returncode == 1 and words in proc.stderr, proc.stderr
        assert "Traceback" not in proc.stderr


def _exe(name: str) -> list[str]:
    from conftest import executable

    return [executable(name)]


def _small_fs(path: Path, size: str) -> None:
    path.mkdir()
    if subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path)],
                      capture_output=True, check=False).returncode != 0:
        pytest.skip("cannot mount a small tmpfs here (needs root)")


def assert_every_reader_opens(mcap_file: Path, counts: dict[str, int]) -> None:
    """mcap's own reader (summary and all) and rosbags' decode every message; the
    summary's counts are the messages the file holds, and equal ``counts``."""
    from mcap_ros2.decoder import DecoderFactory

    with open(mcap_file, "rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        seen: dict[str, int] = {}
        for _, channel, _, _ in reader.iter_decoded_messages():
            seen[channel.topic] = seen.get(channel.topic, 0) + 1
        by_id = {c.id: c.topic for c in summary.channels.values()}
        stated = {by_id[i]: n for i, n in summary.statistics.channel_message_counts.items()
                  if n}
    assert seen == stated == {k: v for k, v in counts.items() if v}


def test_full_disk_leaves_a_file_every_reader_opens_counting_what_it_holds(
        tmp_path: Path) -> None:
    mnt = tmp_path / "small"
    _small_fs(mnt, "256k")
    try:
        bag = BagWriter(mnt / "full", chunk_seconds=0.0)
        bag.open()
        bag.add_topic("/x", "std_msgs/msg/String")
        from gear_sim_ros.io.offline import parameters_cdr

        payload = parameters_cdr({"pad": "x" * 2000})
        with pytest.raises(RecordingError, match="No space left on device"):
            for i in range(100000):
                bag.write("/x", payload, i)
        bag.close()   # the summary and footer of what the file holds
        held = bag.topics["/x"].count
        assert held > 0
        assert_every_reader_opens(bag.mcap_path, {"/x": held})
        meta = yaml.safe_load((mnt / "full" / "metadata.yaml").read_text())
        assert meta["rosbag2_bagfile_information"]["message_count"] == held
        with Recording(mnt / "full") as rec:
            assert sum(1 for _ in rec.messages()) == held
    finally:
        subprocess.run(["umount", str(mnt)], check=False)


def test_recorder_on_a_full_disk_warns_stops_and_leaves_a_file_every_reader_opens(
        tmp_path: Path, graph: Node) -> None:
    mnt = tmp_path / "small"
    _small_fs(mnt, "6m")
    try:
        out = mnt / "full"
        with NodeProcess("gear_node", "--ros-args", "-r", "__ns:=/full") as node, \
                NodeProcess("recorder_node", "-o", str(out), "--warn-free-mb", "4",
                            "-e", "/full/gear/.*") as recorder:
            wait_for(lambda: not recorder.alive(), 240, "the recorder to stop on the full disk")
            code, _, err = recorder.stop(None)
            node.stop()
        assert code == 1, err
        assert "Traceback" not in err, err
        errors = [ln for ln in err.splitlines() if "[ERROR]" in ln or "error:" in ln]
        assert len(errors) == 1 and "No space left on device" in errors[0], err
        assert re.search(r"MiB left on the disk of .*warning below 4 MiB", err), err
        counts = check_every_reader_decodes_every_message(out)
        assert "/full/gear/plot/signals" in counts and "/full/gear/p" in counts
        said = re.search(r"recorder_node: (\d+) messages", err)
        assert said is not None and int(said.group(1)) == sum(counts.values()), err
        check_metadata(out, counts)
        assert not (out / ".finalize.reserve").exists()
    finally:
        subprocess.run(["umount", str(mnt)], check=False)


def test_replay_republishes_every_message_with_its_bytes(offline: Path, tmp_path: Path,
                                                        graph: Node) -> None:
    out = tmp_path / "again"
    every = [f"/{t}" for t in BLOCK_TOPICS]
    with NodeProcess("recorder_node", "-o", str(out), *every, "/clock",
                     "/gear/parameters", "/gear/condition") as recorder:
        recorder_ready(recorder, graph, every)
        res = run_cli("replay", str(offline), "--rate", "0", "--wait-for-subscribers",
                      timeout=120)
        assert res.returncode == 0, res.stderr
        time.sleep(1.0)
        code, _, err = recorder.stop(signal.SIGINT)
    assert code == 0, err
    original = {}
    for m in Recording(offline).messages():
        original.setdefault(m.topic, []).append(m.data)
    again = {}
    for m in Recording(out).messages():
        again.setdefault(m.topic, []).append(m.data)
    assert again.keys() == original.keys()
    for topic, sent in original.items():
        got = again[topic]
        assert len(got) == len(sent), f"{topic}: {len(got)} of {len(sent)} messages arrived"
        for a, b in zip(got, sent, strict=True):
            # The same bytes; DDS may pad a payload to a multiple of 4 on the way.
            assert a[:len(b)] == b and len(a) - len(b) < 4 and not a[len(b):].strip(b"\0")


def test_replay_keeps_the_original_timing(offline: Path, tmp_path: Path, graph: Node) -> None:
    out = tmp_path / "timed"
    with NodeProcess("recorder_node", "-o", str(out), "/clock") as recorder:
        recorder_ready(recorder, graph, ["/clock"])
        res = run_cli("replay", str(offline), "--topics", "/clock", "--rate", "2",
                      "--wait-for-subscribers", timeout=120)
        assert res.returncode == 0, res.stderr
        time.sleep(0.5)
        recorder.stop(signal.SIGINT)
    src = [m.log_time_ns for m in Recording(offline).messages(["/clock"])]
    dst = [m.log_time_ns for m in Recording(out).messages(["/clock"])]
    assert len(dst) == len(src)
    ratio = (dst[-1] - dst[0]) / (src[-1] - src[0])
    assert 0.35 < ratio < 0.75, f"played at rate 2: span ratio {ratio:.2f}, expected ~0.5"


def _digest(path: Path) -> dict[str, str]:
    import hashlib

    files = sorted(path.iterdir()) if path.is_dir() else [path]
    return {f.name: hashlib.sha256(f.read_bytes()).hexdigest() for f in files}


def _chunks(path: Path) -> list[tuple[int, int, int]]:
    """(offset, length, messages) of every chunk of a complete MCAP file."""
    from mcap.stream_reader import breakup_chunk

    with open(path, "rb") as fh:
        reader = make_reader(fh)
        summary = reader.get_summary()
        assert summary is not None
        out = []
        for ci in sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset):
            from mcap.data_stream import ReadDataStream
            from mcap.records import Chunk

            fh.seek(ci.chunk_start_offset + 9)
            chunk = Chunk.read(ReadDataStream(fh))
            n = sum(1 for r in breakup_chunk(chunk) if type(r).__name__ == "Message")
            out.append((ci.chunk_start_offset, ci.chunk_length, n))
    return out


@pytest.fixture()
def damaged(offline: Path, tmp_path: Path) -> tuple[Path, int, int, int]:
    """A copy of the offline run with bytes flipped inside one chunk in the middle.

    Returns (recording, offset of the damaged chunk, messages in it, messages in all).
    """
    copy = tmp_path / "damaged"
    shutil.copytree(offline, copy)
    mcap = next(copy.glob("*.mcap"))
    chunks = _chunks(mcap)
    assert len(chunks) >= 3, "the fixture needs a chunk with others on both sides"
    offset, length, lost = chunks[len(chunks) // 2]
    data = bytearray(mcap.read_bytes())
    mid = offset + length // 2
    data[mid:mid + 64] = bytes(b ^ 0xFF for b in data[mid:mid + 64])
    mcap.write_bytes(bytes(data))
    return copy, offset, lost, sum(c[2] for c in chunks)


def test_corrupt_chunk_costs_only_its_own_messages_and_info_names_it(
        damaged: tuple[Path, int, int, int]) -> None:
    path, offset, lost, total = damaged
    with Recording(path) as rec:
        assert sum(1 for _ in rec.messages()) == total - lost
        assert [d.kind for d in rec.damage] == ["corrupt chunk"]
        assert rec.damage[0].offset == offset and rec.damage[0].messages == lost
        assert not rec.truncated
    info = run_cli("info", str(path))
    assert info.returncode == 0, info.stderr
    assert f"corrupt chunk at offset {offset}" in info.stdout
    assert f"{lost} messages lost" in info.stdout and "cut short" not in info.stdout


def test_recover_keeps_every_intact_chunk_and_the_original(
        damaged: tuple[Path, int, int, int]) -> None:
    path, offset, lost, total = damaged
    before = _digest(path)
    res = run_cli("recover", str(path))
    assert res.returncode == 0, res.stderr
    assert _digest(path) == before, "recover must never modify the original"
    assert f"corrupt chunk at offset {offset}" in res.stderr
    assert f"{lost} messages lost" in res.stderr
    fixed = path.with_name(path.name + "_recovered")
    assert check_mcap(next(fixed.glob("*.mcap"))) == total - lost
    # Messages after the damaged chunk are there, unchanged.
    with Recording(path) as a, Recording(fixed) as b:
        assert [m.data for m in a.messages()] == [m.data for m in b.messages()]
        assert not b.damage
    again = run_cli("recover", str(path))
    assert again.returncode == 2 and "exists already" in again.stderr


def test_unreadable_chunk_header_resumes_at_the_next_chunk(offline: Path,
                                                          tmp_path: Path) -> None:
    copy = tmp_path / "framing"
    shutil.copytree(offline, copy)
    mcap = next(copy.glob("*.mcap"))
    chunks = _chunks(mcap)
    offset, _, lost = chunks[2]
    data = bytearray(mcap.read_bytes())
    data[offset:offset + 9] = b"\xee" * 9        # opcode and length destroyed
    mcap.write_bytes(bytes(data))
    with Recording(copy) as rec:
        n = sum(1 for _ in rec.messages())
        kinds = [d.kind for d in rec.damage]
    assert kinds == ["unreadable bytes"]
    assert n == sum(c[2] for c in chunks) - lost
    info = run_cli("info", str(copy))
    assert f"unreadable bytes at offset {offset}" in info.stdout


def test_recover_of_an_unreadable_file_keeps_it_and_writes_nothing(offline: Path,
                                                                   tmp_path: Path) -> None:
    short = tmp_path / "short.mcap"
    res = run_cli("simulate", "--duration", "50", "--settle", "10", "-o", str(short))
    assert res.returncode == 0, res.stderr
    assert len(_chunks(short)) == 1
    data = short.read_bytes()
    short.write_bytes(data[: len(data) // 2])
    before = _digest(short)
    res = run_cli("recover", str(short))
    assert res.returncode == 2 and "no message could be recovered" in res.stderr
    assert "cut short at offset" in res.stderr
    assert _digest(short) == before
    assert not (tmp_path / "short_recovered.mcap").exists()


def test_report_and_replay_say_what_they_skipped(damaged: tuple[Path, int, int, int],
                                                 tmp_path: Path) -> None:
    path, offset, _, _ = damaged
    rep = run_cli("report", str(path), "-o", str(tmp_path / "r.png"))
    assert rep.returncode == 0, rep.stderr
    assert f"report skipped corrupt chunk at offset {offset}" in rep.stderr
    play = run_cli("replay", str(path), "--rate", "0", "--delay", "0", "--topics", "/clock",
                   timeout=120)
    assert play.returncode == 0, play.stderr
    assert f"replay skipped corrupt chunk at offset {offset}" in play.stderr


def test_a_default_live_recording_of_a_single_pair_reports(tmp_path: Path, graph: Node) -> None:
    """recorder_node's default topics include a train's (so a two-stage box is recorded
    whole); for a single pair they are channels with no message, and the offline commands
    read the recording all the same (the newcomer's demo)."""
    out = tmp_path / "default"
    ns = "/dflt"
    seen: list[object] = []
    sub = graph.create_subscription(Float64MultiArray, f"{ns}/gear/p", seen.append,
                                    telemetry_qos(50.0))
    with NodeProcess("recorder_node", "-o", str(out), "--ros-args", "-r", f"__ns:={ns}") as rec:
        recorder_ready(rec, graph, [f"{ns}/gear/p", f"{ns}/gear/stage2/p"])
        with NodeProcess("gear_node", "--ros-args", "-r", f"__ns:={ns}") as node:
            spin_until(graph, lambda: bool(seen) or not node.alive(), 60, "gear_node streaming")
            time.sleep(3.0)
            assert node.stop(signal.SIGINT)[0] == 0
        time.sleep(1.0)
        assert rec.stop(signal.SIGINT)[0] == 0
    graph.destroy_subscription(sub)
    with Recording(out) as r:
        assert f"{ns}/gear/shaft3_angle" in r.topics()          # subscribed, never published
    for args in (["report", str(out), "-o", str(tmp_path / "r.png")],
                 ["envelope", str(out), "-o", str(tmp_path / "e.png"), "--window", "1"],
                 ["gears", str(out), "--window", "2"]):
        res = run_cli(*args)
        assert res.returncode == 0, (args, res.stderr)


def test_taken_messages_keep_their_order_and_times_in_level_1_zstd_chunks(
        tmp_path: Path) -> None:
    """The recorder's path (BagWriter.write_taken): rclpy's (data, info) pairs, logged at
    reception and published at source time, in chunks at the level ros2 bag record's MCAP
    writer uses on Jazzy (python-mcap's own call would use level 3)."""
    import zstandard
    from mcap.records import Chunk
    from mcap.stream_reader import StreamReader

    from gear_sim_ros.io.bag_writer import ZSTD_LEVEL

    out = tmp_path / "taken.mcap"
    payload = [bytes(range(k % 7, k % 7 + 64)) * 40 for k in range(300)]
    with BagWriter(out, chunk_bytes=64 * 1024) as bag:
        bag.add_topic("/gear/p", "std_msgs/msg/Float64MultiArray")
        for k in range(0, 300, 50):
            bag.write_taken("/gear/p", [(payload[i], {"received_timestamp": 1000 + 10 * i,
                                                      "source_timestamp": 995 + 10 * i})
                                        for i in range(k, k + 50)])
    with open(out, "rb") as fh:
        got = [(m.data, m.log_time, m.publish_time, m.sequence)
               for _, _, m in make_reader(fh).iter_messages(log_time_order=False)]
    assert got == [(payload[i], 1000 + 10 * i, 995 + 10 * i, i) for i in range(300)]
    with open(out, "rb") as fh:
        chunks = [r for r in StreamReader(fh, emit_chunks=True).records if isinstance(r, Chunk)]
    assert ZSTD_LEVEL == 1 and len(chunks) > 2
    for chunk in chunks:
        raw = zstandard.ZstdDecompressor().decompress(chunk.data,
                                                      max_output_size=chunk.uncompressed_size)
        assert chunk.data == zstandard.ZstdCompressor(level=1).compress(raw)


def test_metadata_yaml_from_its_template_is_the_full_dump(tmp_path: Path) -> None:
    """metadata.yaml is rewritten at every chunk from a template (BagWriter._metadata_text):
    it must say what dumping the whole metadata says, as topics and counts come and go."""
    from gear_sim_ros.io.bag_writer import _DUMPER

    with BagWriter(tmp_path / "bag") as bag:
        for k, name in enumerate(["/gear/p", "/gear/v", "/clock"]):
            bag.add_topic(name, "rosgraph_msgs/msg/Clock" if name == "/clock"
                          else "std_msgs/msg/Float64MultiArray")
            for i in range(3 + 5 * k):
                bag.write(name, b"\x00\x01\x00\x00" + bytes(8), 10**18 + 10**7 * (i + 7 * k))
            bag.flush()   # closes the chunk, rewrites metadata.yaml
            text = (tmp_path / "bag" / "metadata.yaml").read_text()
            assert text == yaml.dump(bag.metadata(), Dumper=_DUMPER, sort_keys=False)
    meta = yaml.safe_load((tmp_path / "bag" / "metadata.yaml").read_text())
    info = meta["rosbag2_bagfile_information"]
    assert info["message_count"] == 3 + 8 + 13
    assert [t["message_count"] for t in info["topics_with_message_count"]] == [3, 8, 13]
    assert info["starting_time"]["nanoseconds_since_epoch"] == 10**18


def test_messages_are_written_as_the_mcap_library_writes_them(tmp_path: Path,
                                                              monkeypatch: pytest.MonkeyPatch
                                                              ) -> None:
    """BagWriter packs each message record itself (the live recorder's hot path); the file
    must be byte for byte the one mcap's Writer.add_message makes of the same messages."""
    def library(self: BagWriter, channel_id: int, sequence: int, log_time: int,
                publish_time: int, data: bytes) -> None:
        self._writer.add_message(channel_id, log_time=log_time, data=data,  # type: ignore
                                 publish_time=publish_time, sequence=sequence)

    rng = np.random.default_rng(3)
    messages = [(f"/gear/{'pv'[k % 2]}", rng.bytes(int(rng.integers(4, 5000))),
                 10**18 + int(rng.integers(0, 10**10))) for k in range(2000)]  # out of order too

    def record(path: Path) -> bytes:   # the same file name: metadata.yaml names it
        path.parent.mkdir()
        with BagWriter(path, chunk_bytes=256 * 1024, chunk_seconds=3.0) as bag:
            for name in ("/gear/p", "/gear/v"):
                bag.add_topic(name, "std_msgs/msg/Float64MultiArray")
            for name, data, t in messages:
                bag.write(name, data, t, t - 5)
        return path.read_bytes()

    ours = record(tmp_path / "ours" / "run.mcap")
    monkeypatch.setattr(BagWriter, "_add_message", library)
    theirs = record(tmp_path / "theirs" / "run.mcap")
    assert len(ours) > 1_000_000 and ours == theirs
