"""BagWriter: Jazzy-compatible output, read back by rosbags and mcap, misuse refused."""

from __future__ import annotations

from pathlib import Path
from types import ModuleType
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from mcap.reader import make_reader
from mcap.stream_reader import StreamReader
from rosbags.rosbag2 import Reader as RosbagsReader
from rosbags.typesys import Stores, get_typestore

from fg_nodes.bag import (
    BagClosedError,
    BagError,
    BagExistsError,
    BagReader,
    BagTimeError,
    BagTopicError,
    BagWriter,
    default_qos,
    qos_profile,
)
from fg_nodes.bag.metadata import BagMetadata, load_metadata, parse_metadata


def _write(path: Path, payloads: ModuleType, n_steps: int = 200, **kwargs: Any) -> list[Any]:
    msgs = payloads.stream(n_steps)
    with BagWriter(path, **kwargs) as w:
        payloads.add_topics(w)
        for topic, data, ns in msgs:
            w.write(topic, data, ns)
    return msgs


def _shape(node: Any) -> Any:
    """Keys and nesting of a YAML document, with lists reduced to the shape of their items."""
    if isinstance(node, dict):
        return {k: _shape(v) for k, v in node.items()}
    if isinstance(node, list):
        return [_shape(node[0])] if node else []
    return type(node).__name__


def test_rosbags_reads_back_byte_for_byte(tmp_path: Path, payloads: ModuleType) -> None:
    msgs = _write(tmp_path / "bag", payloads)
    with RosbagsReader(tmp_path / "bag") as r:
        got = [(c.topic, ts, bytes(d)) for c, ts, d in r.messages()]
        assert r.message_count == len(msgs)
        assert r.ros_distro == "jazzy"
        conns = {c.topic: c for c in r.connections}
    assert got == [(t, ns, d) for t, d, ns in msgs]
    defs, hashes = payloads.fixture_defs()
    js = conns["/fg/joint_states"]
    assert js.msgtype == payloads.JS
    assert js.digest == hashes[payloads.JS]
    assert js.msgdef.data == defs[payloads.JS]
    qos = js.ext.offered_qos_profiles[0]
    assert qos.depth == 10 and qos.reliability.name == "RELIABLE"
    # the payload decodes to what was serialized
    ts = get_typestore(Stores.ROS2_JAZZY)
    msg = ts.deserialize_cdr(got[2][2], payloads.JS)
    assert list(msg.name) == ["j1", "j2", "j4"]
    assert msg.effort[2] == 1.0


def test_mcap_reader_reads_back_with_crcs(tmp_path: Path, payloads: ModuleType) -> None:
    msgs = _write(tmp_path / "bag", payloads, chunk_size=4096)
    with open(tmp_path / "bag" / "bag_0.mcap", "rb") as fh:
        reader = make_reader(fh, validate_crcs=True)
        got = [(ch.topic, m.log_time, m.data) for _s, ch, m in reader.iter_messages()]
        summary = reader.get_summary()
        header = reader.get_header()
    assert got == [(t, ns, d) for t, d, ns in msgs]
    assert summary is not None and summary.statistics is not None
    assert summary.statistics.message_count == len(msgs)
    assert summary.statistics.chunk_count > 10  # 4 KiB chunks
    assert header.profile == "ros2"
    # a linear scan validating every chunk and the data-section CRC also passes
    with open(tmp_path / "bag" / "bag_0.mcap", "rb") as fh:
        n = sum(1 for _ in StreamReader(fh, validate_crcs=True).records)
    assert n > len(msgs)


def test_metadata_yaml_has_the_fixture_structure(
    tmp_path: Path, payloads: ModuleType, fixture_bag: Path
) -> None:
    _write(tmp_path / "bag", payloads)
    ours = (tmp_path / "bag" / "metadata.yaml").read_text()
    theirs = (fixture_bag / "metadata.yaml").read_text().replace("jazzy_sample_0", "bag_0")
    assert _shape(yaml.safe_load(ours)) == _shape(yaml.safe_load(theirs))
    # same key order and layout, line by line, apart from the values
    key_lines = [line.split(":")[0] for line in ours.splitlines()]
    fixture_keys = [line.split(":")[0] for line in theirs.splitlines()]
    assert key_lines == fixture_keys
    assert not ours.endswith("\n")  # yaml-cpp writes no final newline
    info = yaml.safe_load(ours)["rosbag2_bagfile_information"]
    assert info["version"] == 9
    assert info["message_count"] == 400
    assert {
        t["topic_metadata"]["name"]: t["message_count"] for t in info["topics_with_message_count"]
    } == {
        "/fg/joint_states": 200,
        "/fg/wrench": 200,
    }
    assert info["duration"]["nanoseconds"] == 199 * payloads.PERIOD_NS + 1000
    assert info["files"][0]["path"] == "bag_0.mcap" == info["relative_file_paths"][0]
    assert isinstance(
        info["topics_with_message_count"][0]["topic_metadata"]["offered_qos_profiles"], list
    )


def test_qos_text_equals_fixture_text(
    tmp_path: Path, payloads: ModuleType, fixture_bag: Path
) -> None:
    _write(tmp_path / "bag", payloads, n_steps=3)
    ours = (tmp_path / "bag" / "metadata.yaml").read_text()
    theirs = (fixture_bag / "metadata.yaml").read_text()
    block = theirs[
        theirs.index("        offered_qos_profiles:") : theirs.index(
            "        type_description_hash"
        )
    ]
    assert block in ours
    with (
        open(tmp_path / "bag" / "bag_0.mcap", "rb") as a,
        open(fixture_bag / "jazzy_sample_0.mcap", "rb") as b,
    ):
        sa, sb = make_reader(a).get_summary(), make_reader(b).get_summary()
    assert sa is not None and sb is not None
    ca = {c.topic: c for c in sa.channels.values()}
    cb = {c.topic: c for c in sb.channels.values()}
    for topic in ("/fg/joint_states", "/fg/wrench"):
        assert ca[topic].metadata == cb[topic].metadata
        assert ca[topic].message_encoding == cb[topic].message_encoding == "cdr"
    assert {(s.name, s.encoding, s.data) for s in sa.schemas.values()} == {
        (s.name, s.encoding, s.data) for s in sb.schemas.values()
    }


def _record_kinds(path: Path) -> list[str]:
    kinds: list[str] = []
    with open(path, "rb") as fh:
        for r in StreamReader(fh, emit_chunks=True).records:
            name = type(r).__name__
            if not kinds or kinds[-1] != name:
                kinds.append(name)
    return kinds


def test_mcap_layout_matches_fixture(
    tmp_path: Path, payloads: ModuleType, fixture_bag: Path
) -> None:
    _write(tmp_path / "bag", payloads, n_steps=100)
    ours = _record_kinds(tmp_path / "bag" / "bag_0.mcap")
    theirs = _record_kinds(fixture_bag / "jazzy_sample_0.mcap")
    assert ours == theirs
    with open(tmp_path / "bag" / "bag_0.mcap", "rb") as fh:
        meta = list(make_reader(fh).iter_metadata())
    assert [m.name for m in meta] == ["rosbag2", "rosbag2"]
    first = yaml.safe_load(meta[0].metadata["serialized_metadata"])
    last = yaml.safe_load(meta[1].metadata["serialized_metadata"])
    assert first["message_count"] == 0 and first["topics_with_message_count"] == []
    assert first["starting_time"]["nanoseconds_since_epoch"] == 2**63 - 1
    file_md = yaml.safe_load((tmp_path / "bag" / "metadata.yaml").read_text())
    assert last == file_md["rosbag2_bagfile_information"]


def test_same_writes_give_identical_files(tmp_path: Path, payloads: ModuleType) -> None:
    bags = [tmp_path / run / "bag" for run in ("run1", "run2")]
    for bag in bags:
        bag.parent.mkdir()
        _write(bag, payloads, n_steps=300, chunk_size=8192, compression="zstd")
    for name in ("bag_0.mcap", "metadata.yaml"):
        assert (bags[0] / name).read_bytes() == (bags[1] / name).read_bytes()


@pytest.mark.parametrize("compression", ["zstd", "lz4"])
def test_compressed_chunks_read_everywhere(
    tmp_path: Path, payloads: ModuleType, compression: str
) -> None:
    msgs = _write(tmp_path / "bag", payloads, compression=compression, chunk_size=16384)
    plain = tmp_path / "plain"
    _write(plain, payloads, chunk_size=16384)
    assert (tmp_path / "bag" / "bag_0.mcap").stat().st_size < (
        plain / "plain_0.mcap"
    ).stat().st_size
    with RosbagsReader(tmp_path / "bag") as r:
        assert [bytes(d) for _c, _t, d in r.messages()] == [d for _t, d, _n in msgs]
    assert [m.data for m in BagReader(tmp_path / "bag")] == [d for _t, d, _n in msgs]
    md = load_metadata(tmp_path / "bag")
    assert md.compression_format == "" and md.compression_mode == ""


def test_metadata_rewritten_while_recording(tmp_path: Path, payloads: ModuleType) -> None:
    path = tmp_path / "bag"
    w = BagWriter(path, flush_period_s=0.05)
    assert load_metadata(path).message_count == 0  # written at open
    payloads.add_topics(w)
    assert [t.name for t, _ in load_metadata(path).topics] == ["/fg/joint_states", "/fg/wrench"]
    seen, last_text = [], ""
    for topic, data, ns in payloads.stream(200):
        w.write(topic, data, ns)
        text = (path / "metadata.yaml").read_text()
        if text != last_text:
            seen.append(load_metadata(path).message_count)
            last_text = text
    # 2 ms steps, 50 ms flush period: a rewrite every 25 steps (50 messages)
    assert sorted(set(seen)) == [0, 51, 101, 151, 201, 251, 301, 351]
    assert not (path / "metadata.yaml.tmp").exists()
    w.close()
    assert load_metadata(path).message_count == 400


def test_flush_by_message_count(tmp_path: Path, payloads: ModuleType) -> None:
    path = tmp_path / "bag"
    with BagWriter(path, flush_period_s=1e6, flush_messages=7) as w:
        payloads.add_topics(w)
        for topic, data, ns in payloads.stream(20):
            w.write(topic, data, ns)
        assert load_metadata(path).message_count == 35
    with open(path / "bag_0.mcap", "rb") as fh:
        summary = make_reader(fh).get_summary()
    assert summary is not None and summary.statistics is not None
    assert summary.statistics.chunk_count == 6  # 5 flushes of 7, then the last 5


def test_refuses_to_overwrite(tmp_path: Path, payloads: ModuleType) -> None:
    _write(tmp_path / "bag", payloads, n_steps=2)
    before = (tmp_path / "bag" / "bag_0.mcap").read_bytes()
    with pytest.raises(BagExistsError, match="already exists"):
        BagWriter(tmp_path / "bag")
    assert (tmp_path / "bag" / "bag_0.mcap").read_bytes() == before
    (tmp_path / "file").write_text("x")
    with pytest.raises(BagExistsError):
        BagWriter(tmp_path / "file")
    with pytest.raises(BagError, match="parent directory"):
        BagWriter(tmp_path / "no" / "such" / "bag")


def test_refuses_misuse(tmp_path: Path, payloads: ModuleType) -> None:
    w = BagWriter(tmp_path / "bag")
    payloads.add_topics(w)
    data = payloads.joint_state(0)
    with pytest.raises(BagTopicError, match="'/nope' was not added"):
        w.write("/nope", data, 10)
    w.write("/fg/joint_states", data, 100)
    with pytest.raises(BagTimeError, match="goes back"):
        w.write("/fg/wrench", data, 99)
    w.write("/fg/wrench", data, 100)  # equal times are fine
    with pytest.raises(BagTimeError, match="integer"):
        w.write("/fg/wrench", data, 1.5e9)  # type: ignore[arg-type]
    with pytest.raises(BagTimeError, match="outside"):
        w.write("/fg/wrench", data, 2**63)
    with pytest.raises(BagError, match="must be bytes"):
        w.write("/fg/wrench", "text", 200)  # type: ignore[arg-type]
    with pytest.raises(BagTopicError, match="package/msg/Type"):
        w.add_topic("/x", "JointState", "")
    with pytest.raises(BagTopicError, match="not a valid ROS topic"):
        w.add_topic("bad topic", "std_msgs/msg/String", "string data\n")
    with pytest.raises(BagTopicError, match="RIHS01"):
        w.add_topic("/x", "std_msgs/msg/String", "string data\n", type_hash="md5:abc")
    with pytest.raises(BagTopicError, match="other type"):
        w.add_topic("/fg/wrench", "std_msgs/msg/String", "string data\n")
    with pytest.raises(BagTopicError, match="another definition"):
        w.add_topic("/y", payloads.JS, "float64 x\n")
    with pytest.raises(BagTopicError, match="reliability"):
        w.add_topic(
            "/z",
            "std_msgs/msg/String",
            "string data\n",
            qos=[{**default_qos(), "reliability": "sure"}],
        )  # type: ignore[list-item]
    w.close()
    w.close()
    with pytest.raises(BagClosedError):
        w.write("/fg/wrench", data, 300)
    assert BagReader(tmp_path / "bag").info().message_count == 2


def test_same_type_on_two_topics_shares_a_schema(tmp_path: Path) -> None:
    qos = [qos_profile(reliability="best_effort", depth=5, deadline_s=0.5)]
    with BagWriter(tmp_path / "bag") as w:
        w.add_topic("/a", "std_msgs/msg/String", "string data\n", qos=qos)
        w.add_topic("/b", "std_msgs/msg/String", "string data\n")
        w.add_topic("/a", "std_msgs/msg/String", "string data\n", qos=qos)  # same again: no-op
        w.write("/a", b"\x00\x01\x00\x00\x01\x00\x00\x00\x00", 5)
    with open(tmp_path / "bag" / "bag_0.mcap", "rb") as fh:
        summary = make_reader(fh).get_summary()
    assert summary is not None
    assert len(summary.schemas) == 1 and len(summary.channels) == 2
    md = load_metadata(tmp_path / "bag")
    a = md.topics[0][0].offered_qos_profiles[0]
    assert a["reliability"] == "best_effort" and a["depth"] == 5
    assert a["deadline"] == {"sec": 0, "nsec": 500_000_000}
    with RosbagsReader(tmp_path / "bag") as r:
        assert r.topics["/b"].msgcount == 0


def test_empty_bag_is_valid(tmp_path: Path) -> None:
    with BagWriter(tmp_path / "bag", ros_distro="jazzy", custom_data={"experiment": "e1"}):
        pass
    md = load_metadata(tmp_path / "bag")
    assert md.message_count == 0 and md.starting_time_ns == 2**63 - 1
    assert md.custom_data == {"experiment": "e1"}
    with RosbagsReader(tmp_path / "bag") as r:
        assert r.message_count == 0
    assert list(BagReader(tmp_path / "bag")) == []


def test_qos_helper_validates() -> None:
    q = qos_profile(durability="transient_local", depth=1, lifespan_s=2.25)
    assert q["lifespan"] == {"sec": 2, "nsec": 250_000_000}
    assert q["deadline"] == {"sec": 9223372036, "nsec": 854775807}
    with pytest.raises(BagTopicError, match="durability"):
        qos_profile(durability="forever")
    with pytest.raises(BagTopicError, match=">= 0"):
        qos_profile(deadline_s=-1.0)
    with pytest.raises(BagTopicError, match="depth"):
        qos_profile(depth=-3)


_text = st.text(min_size=0, max_size=12)


@settings(
    max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(custom=st.dictionaries(_text, _text, max_size=4), distro=_text)
def test_metadata_strings_round_trip(tmp_path: Path, custom: dict[str, str], distro: str) -> None:
    """Any custom_data / ros_distro text survives the yaml-cpp-style emitter."""
    md = BagMetadata(
        topics=(),
        relative_file_paths=("x_0.mcap",),
        files=(),
        custom_data=custom or None,
        ros_distro=distro,
    )
    doc = yaml.safe_load(md.to_yaml())
    back = parse_metadata(doc, "test")
    assert back.custom_data == (custom or None)
    assert back.ros_distro == distro
    assert yaml.safe_load(md.serialized()) == doc["rosbag2_bagfile_information"]


@settings(
    max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    steps=st.lists(
        st.tuples(
            st.sampled_from(["/a", "/b/c", "/d"]), st.binary(max_size=300), st.integers(0, 10**9)
        ),
        max_size=80,
    ),
    chunk_size=st.integers(64, 4096),
    compression=st.sampled_from([None, "zstd", "lz4"]),
)
def test_any_write_sequence_reads_back(
    tmp_path_factory: pytest.TempPathFactory,
    steps: list[tuple[str, bytes, int]],
    chunk_size: int,
    compression: str | None,
) -> None:
    """Random topics, payloads and time steps read back identically with all three readers."""
    path = tmp_path_factory.mktemp("prop") / "bag"
    t, expected = 10**12, []
    with BagWriter(path, chunk_size=chunk_size, compression=compression, flush_period_s=0.5) as w:
        for name in ("/a", "/b/c", "/d"):
            w.add_topic(name, "std_msgs/msg/String", "string data\n")
        for topic, data, dt in steps:
            t += dt
            w.write(topic, data, t)
            expected.append((topic, data, t))
    assert [(m.topic, m.data, m.log_time_ns) for m in BagReader(path)] == expected
    with RosbagsReader(path) as r:
        assert [(c.topic, bytes(d), ts) for c, ts, d in r.messages()] == expected
    with open(path / "bag_0.mcap", "rb") as fh:
        got = [
            (c.topic, m.data, m.log_time)
            for _s, c, m in make_reader(fh, validate_crcs=True).iter_messages()
        ]
    assert got == expected
    md = load_metadata(path)
    assert md.message_count == len(expected)
    assert md.topic_counts() == {
        n: sum(1 for e in expected if e[0] == n) for n in ("/a", "/b/c", "/d")
    }


def test_fixture_metadata_is_reproduced_byte_for_byte(fixture_bag: Path) -> None:
    """Parsing the Jazzy metadata.yaml and emitting it again gives the same bytes."""
    md = load_metadata(fixture_bag)
    assert md.to_yaml() == (fixture_bag / "metadata.yaml").read_text()
    with open(fixture_bag / "jazzy_sample_0.mcap", "rb") as fh:
        records = list(make_reader(fh).iter_metadata())
    assert records[-1].metadata["serialized_metadata"] == md.serialized()


def test_failed_start_leaves_no_half_bag(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import fg_nodes.bag.writer as writer_mod

    def broken_start(self: object, profile: str = "", library: str = "") -> None:
        raise OSError("disk full")

    monkeypatch.setattr(writer_mod.McapWriter, "start", broken_start)
    with pytest.raises(BagError, match="cannot start the bag: disk full"):
        BagWriter(tmp_path / "bag")
    assert not (tmp_path / "bag").exists()
