"""BagReader: reads the Jazzy fixture and our bags; broken bags give clear errors."""

from __future__ import annotations

import random
import shutil
import struct
from pathlib import Path
from types import ModuleType

import pytest
from mcap.writer import CompressionType
from mcap.writer import Writer as McapWriter
from rosbags.rosbag2 import Reader as RosbagsReader
from rosbags.typesys import Stores, get_typestore

from fg_nodes.bag import (
    BagCorruptError,
    BagMetadataError,
    BagMismatchError,
    BagMissingFileError,
    BagReader,
    BagTopicError,
    BagTruncatedError,
    BagWriter,
)
from fg_nodes.bag.metadata import (
    BagMetadata,
    FileInformation,
    TopicMetadata,
    load_metadata,
    write_metadata,
)


def _bag(tmp_path: Path, payloads: ModuleType, n_steps: int = 100, **kw: object) -> Path:
    path = tmp_path / "bag"
    with BagWriter(path, **kw) as w:  # type: ignore[arg-type]
        payloads.add_topics(w)
        for topic, data, ns in payloads.stream(n_steps):
            w.write(topic, data, ns)
    return path


def test_reads_the_jazzy_fixture(fixture_bag: Path) -> None:
    reader = BagReader(fixture_bag)
    info = reader.info()
    assert info.message_count == 200
    assert info.storage_identifier == "mcap" and info.ros_distro == "jazzy"
    assert info.start_ns == 1797290499475830260
    assert info.duration_ns == 1980683638 == info.end_ns - info.start_ns
    assert info.size_bytes == (fixture_bag / "jazzy_sample_0.mcap").stat().st_size
    topics = reader.topics()
    assert {n: t.message_count for n, t in topics.items()} == {
        "/fg/wrench": 100,
        "/fg/joint_states": 100,
    }
    assert topics["/fg/wrench"].type == "geometry_msgs/msg/WrenchStamped"
    assert topics["/fg/joint_states"].type_description_hash.startswith("RIHS01_a13ee3a3")
    assert topics["/fg/joint_states"].offered_qos_profiles[0]["history"] == "keep_last"
    assert topics["/fg/joint_states"].msgdef.startswith("# This is a message that holds")
    msgs = list(reader)
    assert len(msgs) == 200
    times = [m.log_time_ns for m in msgs]
    assert times == sorted(times)
    ts = get_typestore(Stores.ROS2_JAZZY)
    js = next(m for m in msgs if m.topic == "/fg/joint_states")
    decoded = ts.deserialize_cdr(js.data, js.type_name)
    assert list(decoded.name) == ["j1", "j2", "j4"]
    assert list(decoded.position) == [0.1, -0.2, 0.3]
    ws = next(m for m in msgs if m.topic == "/fg/wrench")
    w = ts.deserialize_cdr(ws.data, ws.type_name).wrench
    assert (w.force.x, w.force.y, w.torque.z) == (1.5, -3.0, 0.25)


def test_topic_filter(fixture_bag: Path) -> None:
    reader = BagReader(fixture_bag)
    only = list(reader.messages("/fg/wrench"))
    assert len(only) == 100 and {m.topic for m in only} == {"/fg/wrench"}
    assert len(list(reader.messages(["/fg/wrench", "/fg/joint_states"]))) == 200
    with pytest.raises(BagTopicError, match="/nope"):
        list(reader.messages(["/nope"]))


def test_our_bag_reads_in_order_with_publish_times_kept(
    tmp_path: Path, payloads: ModuleType
) -> None:
    path = _bag(tmp_path, payloads, chunk_size=2048)
    expected = payloads.stream(100)
    with BagReader(path) as reader:
        got = [(m.topic, m.data, m.log_time_ns) for m in reader]
        info = reader.info()
    assert got == expected
    assert info.message_count == 200 and info.start_ns == payloads.T0_NS
    assert info.end_ns == expected[-1][2]
    # the .mcap file alone also opens (its bag directory is used)
    assert len(list(BagReader(path / "bag_0.mcap"))) == 200


def test_missing_metadata(tmp_path: Path, payloads: ModuleType) -> None:
    path = _bag(tmp_path, payloads, n_steps=3)
    (path / "metadata.yaml").unlink()
    with pytest.raises(BagMissingFileError, match=r"metadata\.yaml is missing"):
        BagReader(path)
    with pytest.raises(BagMissingFileError, match="does not exist"):
        BagReader(tmp_path / "elsewhere")


def test_missing_storage_file(tmp_path: Path, payloads: ModuleType) -> None:
    path = _bag(tmp_path, payloads, n_steps=3)
    (path / "bag_0.mcap").unlink()
    with pytest.raises(BagMissingFileError, match=r"bag_0\.mcap: storage file"):
        BagReader(path)


@pytest.mark.parametrize(
    ("edit", "error", "match"),
    [
        (lambda t: t.replace("version: 9", "version: 12"), BagMetadataError, "version 12"),
        (
            lambda t: t.replace("storage_identifier: mcap", "storage_identifier: sqlite3"),
            BagMetadataError,
            "sqlite3",
        ),
        (
            lambda t: t.replace("  message_count: 200", "  message_count: many"),
            BagMetadataError,
            "expected an integer",
        ),
        (lambda t: t + "\n  : [", BagMetadataError, "not valid YAML"),
        (
            lambda t: t.replace("rosbag2_bagfile_information", "other"),
            BagMetadataError,
            "rosbag2_bagfile_information",
        ),
        (lambda t: t.replace("depth: 10", "depth: ten", 1), BagMetadataError, "depth"),
        (
            lambda t: t.replace("      message_count: 100", "      message_count: 99", 1),
            BagMismatchError,
            "counts 99",
        ),
        (
            lambda t: t.replace("type: sensor_msgs/msg/JointState", "type: std_msgs/msg/String"),
            BagMismatchError,
            "MCAP schema says sensor_msgs/msg/JointState",
        ),
        (
            lambda t: t.replace("name: /fg/wrench", "name: /fg/other"),
            BagMismatchError,
            "/fg/wrench is in the MCAP file but not in metadata.yaml",
        ),
    ],
)
def test_bad_metadata(
    tmp_path: Path, payloads: ModuleType, edit: object, error: type[Exception], match: str
) -> None:
    path = _bag(tmp_path, payloads)
    text = (path / "metadata.yaml").read_text()
    new = edit(text)  # type: ignore[operator]
    assert new != text
    (path / "metadata.yaml").write_text(new)
    with pytest.raises(error, match=match) as exc_info:
        BagReader(path)
    assert str(path) in str(exc_info.value)


def test_not_an_mcap_file(tmp_path: Path, payloads: ModuleType) -> None:
    path = _bag(tmp_path, payloads, n_steps=3)
    (path / "bag_0.mcap").write_bytes(b"SQLite format 3\x00" + bytes(200))
    with pytest.raises(BagCorruptError, match=r"bag_0\.mcap: not an MCAP file"):
        BagReader(path)
    with pytest.raises(BagCorruptError, match="not an MCAP file"):
        BagReader(path, recover=True)


def test_flipped_byte_in_a_chunk_is_a_crc_error(tmp_path: Path, payloads: ModuleType) -> None:
    path = _bag(tmp_path, payloads, chunk_size=1 << 20)
    raw = bytearray((path / "bag_0.mcap").read_bytes())
    pos = raw.index(b"base_link", 1000)  # inside a JointState payload in the chunk
    raw[pos] ^= 0xFF
    (path / "bag_0.mcap").write_bytes(bytes(raw))
    reader = BagReader(path)  # the summary is intact
    with pytest.raises(BagCorruptError, match=r"bag_0\.mcap: cannot read messages.*CRC"):
        list(reader)


def test_broken_footer_is_corrupt_not_truncated(tmp_path: Path, payloads: ModuleType) -> None:
    path = _bag(tmp_path, payloads, n_steps=3)
    raw = bytearray((path / "bag_0.mcap").read_bytes())
    # Footer: opcode, length, summary_start(8), summary_offset_start(8), crc(4), then magic
    footer = len(raw) - 8 - 29
    assert raw[footer] == 0x02
    raw[footer + 9 : footer + 17] = struct.pack("<Q", len(raw) * 7)
    (path / "bag_0.mcap").write_bytes(bytes(raw))
    with pytest.raises(BagCorruptError, match="summary") as exc_info:
        BagReader(path)
    assert not isinstance(exc_info.value, BagTruncatedError)


def test_truncated_file_error_and_recovery(tmp_path: Path, payloads: ModuleType) -> None:
    path = _bag(tmp_path, payloads, chunk_size=4096)
    full = (path / "bag_0.mcap").read_bytes()
    expected = payloads.stream(100)
    cut = len(full) // 2
    (path / "bag_0.mcap").write_bytes(full[:cut])
    with pytest.raises(BagTruncatedError, match=r"bag_0\.mcap: MCAP file is truncated.*recover"):
        BagReader(path)
    reader = BagReader(path, recover=True)
    got = [(m.topic, m.data, m.log_time_ns) for m in reader]
    assert 0 < len(got) < len(expected)
    assert got == expected[: len(got)]
    info = reader.info()
    assert info.recovered and info.message_count == len(got)
    assert "cut short" in info.problems[0]
    assert reader.topics()["/fg/joint_states"].message_count == sum(
        1 for m in got if m[0] == "/fg/joint_states"
    )


def test_multi_file_bag_merges_in_log_time_order(tmp_path: Path, payloads: ModuleType) -> None:
    """Two storage files (as a split recording makes) are merged by log time."""
    msgs = payloads.stream(40)
    steps = [msgs[k : k + 2] for k in range(0, len(msgs), 2)]
    halves = [[m for s in steps[0::2] for m in s], [m for s in steps[1::2] for m in s]]
    bag = tmp_path / "bag"
    bag.mkdir()
    metas = []
    for k, sel in enumerate(halves):
        part = tmp_path / f"part{k}"
        with BagWriter(part) as w:
            payloads.add_topics(w)
            for topic, data, ns in sel:
                w.write(topic, data, ns)
        shutil.copy(part / f"part{k}_0.mcap", bag / f"bag_{k}.mcap")
        metas.append(load_metadata(part))
    files = tuple(
        FileInformation(f"bag_{k}.mcap", m.starting_time_ns, m.duration_ns, m.message_count)
        for k, m in enumerate(metas)
    )
    merged = BagMetadata(
        topics=tuple((t, 40) for t, _ in metas[0].topics),
        relative_file_paths=tuple(f.path for f in files),
        files=files,
        starting_time_ns=msgs[0][2],
        duration_ns=msgs[-1][2] - msgs[0][2],
        message_count=80,
    )
    write_metadata(bag, merged)
    reader = BagReader(bag)
    assert [(m.topic, m.data, m.log_time_ns) for m in reader] == msgs
    info = reader.info()
    assert info.message_count == 80 and len(info.files) == 2
    assert info.duration_ns == msgs[-1][2] - msgs[0][2]
    with RosbagsReader(bag) as r:
        got = sorted((t, bytes(d)) for _c, t, d in r.messages())
    assert got == sorted((n, d) for _t, d, n in msgs)


def test_overlapping_chunks_still_come_in_log_time_order(tmp_path: Path) -> None:
    """An MCAP from another writer, with chunks overlapping in time, is merged by log time."""
    bag = tmp_path / "bag"
    bag.mkdir()
    rng = random.Random(7)
    times = [rng.randrange(0, 10**9) for _ in range(300)]
    with open(bag / "bag_0.mcap", "wb") as fh:
        w = McapWriter(fh, chunk_size=500, compression=CompressionType.NONE)
        w.start(profile="ros2", library="test")
        sid = w.register_schema("std_msgs/msg/String", "ros2msg", b"string data\n")
        cids = [w.register_channel(t, "cdr", sid, {}) for t in ("/a", "/b")]
        for i, t in enumerate(times):
            w.add_message(cids[i % 2], t, i.to_bytes(4, "little"), t)
        w.finish()
    topics = tuple((TopicMetadata(name, "std_msgs/msg/String"), 150) for name in ("/a", "/b"))
    files = (FileInformation("bag_0.mcap", min(times), max(times) - min(times), 300),)
    write_metadata(
        bag,
        BagMetadata(
            topics=topics,
            relative_file_paths=("bag_0.mcap",),
            files=files,
            starting_time_ns=min(times),
            duration_ns=max(times) - min(times),
            message_count=300,
        ),
    )
    got = list(BagReader(bag))
    assert [m.log_time_ns for m in got] == sorted(times)
    assert sorted(int.from_bytes(m.data, "little") for m in got) == list(range(300))
    only_b = list(BagReader(bag).messages("/b"))
    assert [m.log_time_ns for m in only_b] == sorted(times[1::2])


def test_topic_filter_skips_chunks_of_other_topics(tmp_path: Path, payloads: ModuleType) -> None:
    path = tmp_path / "bag"
    msgs = payloads.stream(60)
    with BagWriter(path, chunk_size=1500) as w:
        payloads.add_topics(w)
        for topic, data, ns in msgs[:60]:  # joint states and wrenches interleaved
            w.write(topic, data, ns)
        for k in range(30):  # then a stretch of wrenches only
            w.write("/fg/wrench", payloads.wrench(100 + k), msgs[59][2] + k + 1)
    reader = BagReader(path)
    js = [(m.topic, m.data, m.log_time_ns) for m in reader.messages("/fg/joint_states")]
    assert js == [m for m in msgs[:60] if m[0] == "/fg/joint_states"]
    assert len(list(reader.messages("/fg/wrench"))) == 60
