"""The recorder keeps topics of types fg_msgs_py does not provide, as ``ros2 bag record``
does: it asks the publisher's ``~/get_type_description`` and writes the CDR bytes as they
came, with the publisher's ``.msg`` texts as the schema."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from mcap.reader import make_reader
from rosbags.rosbag2 import Reader as RosbagsReader

from fg_msgs_py.dynamic import from_msg_texts
from fg_nodes.bag import BagReader
from fg_nodes.boards.recorder import Recorder
from fg_nodes.runtime import SingleThreadedExecutor
from fg_nodes.runtime.context import create_context
from fg_nodes.runtime.node import Node

pytestmark = pytest.mark.dds

READING = "fg_test_msgs/msg/Reading"
TEXTS = {
    READING: (
        "# one reading of a test instrument\n"
        "std_msgs/Header header\n"
        "float64[] values\n"
        "Pair pair\n"
        "string label\n"
    ),
    "fg_test_msgs/msg/Pair": "int32 a\nfloat32[2] b\n",
}
TOPIC, FORGED = "/instrument/reading", "/instrument/forged"


def reading(store: Any, i: int) -> bytes:
    s = store.types
    msg = s[READING](
        header=s["std_msgs/msg/Header"](
            stamp=s["builtin_interfaces/msg/Time"](sec=i, nanosec=500), frame_id="lab"
        ),
        values=np.array([0.5 * i, -1.0, 2.0 + i]),
        pair=s["fg_test_msgs/msg/Pair"](a=i, b=np.array([1.5, -2.5], "f4")),
        label=f"r{i}",
    )
    return bytes(store.serialize_cdr(msg, READING))


@pytest.fixture
def dds_domain(monkeypatch: pytest.MonkeyPatch) -> int:
    pytest.importorskip("cyclonedds")
    domain = 1 + (os.getpid() * 11 + 57) % 200
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    monkeypatch.delenv("ROS_AUTOMATIC_DISCOVERY_RANGE", raising=False)
    return domain


def test_a_described_type_is_recorded_byte_for_byte(
    tmp_path: Path, dds_domain: int, schema_typestore: Callable[[str, str], Any]
) -> None:
    dyn = from_msg_texts(READING, TEXTS)
    store = schema_typestore(dyn.msgdef(), READING)
    ctx = create_context([], backend="dds")
    try:
        instrument = Node("instrument", context=ctx)
        cls = dyn.message_class()
        pub = instrument.create_publisher(cls, TOPIC, 10)
        # a publisher whose announced hash is not its type's: its topic is refused
        forged_cls = type("Reading", (cls,), {"__type_hash__": "RIHS01_" + "0" * 64})
        forged = instrument.create_publisher(forged_cls, FORGED, 10)
        bag = tmp_path / "bag"
        rec = Recorder(
            context=ctx,
            cli_args=["--ros-args", "-p", f"bag_path:={bag}", "-p", "reorder_window:=0.0"],
        )
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(instrument)
        ex.add_node(rec)
        sent: list[bytes] = []

        def recorded_and_refused() -> bool:
            data = reading(store, len(sent) + 1)
            pub.publish(data)
            forged.publish(data)
            sent.append(data)
            state = rec.topics.get(TOPIC)
            return state is not None and state.received >= 5 and FORGED in rec.stats.skipped_topics

        assert ex.spin_until(recorded_and_refused, 60.0), (rec.topics, rec.stats)
        assert "hashes to" in rec.stats.skipped_topics[FORGED]
        ex.spin_until_idle()
        rec.destroy_node()
    finally:
        ctx.shutdown()

    got = [(m.log_time_ns, m.data) for m in BagReader(bag) if m.topic == TOPIC]
    assert len(got) >= 5
    # each one as it was published, logged at its header stamp
    by_data = {d: i + 1 for i, d in enumerate(sent)}
    for t, data in got:
        assert data in by_data and t == by_data[data] * 1_000_000_000 + 500
    # the bag is what ros2 bag record writes: schema, hash, and readable by rosbags
    with (bag / f"{bag.name}_0.mcap").open("rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None
    (channel,) = [c for c in summary.channels.values() if c.topic == TOPIC]
    assert channel.metadata["topic_type_hash"] == dyn.type_hash
    schema = summary.schemas[channel.schema_id]
    assert (schema.name, schema.encoding) == (READING, "ros2msg")
    assert schema.data.decode().startswith(TEXTS[READING])
    assert FORGED not in {c.topic for c in summary.channels.values()}
    with RosbagsReader(bag) as reader:
        conns = [c for c in reader.connections if c.topic == TOPIC]
        reader_store = schema_typestore(schema.data.decode(), READING)
        first = next(iter(reader.messages(connections=conns)))
        msg = reader_store.deserialize_cdr(first[2], READING)
        i = msg.pair.a
        assert msg.label == f"r{i}" and list(msg.values) == [0.5 * i, -1.0, 2.0 + i]
        assert list(msg.pair.b) == [1.5, -2.5] and msg.header.frame_id == "lab"


def test_a_backend_without_described_types_says_so(tmp_path: Path) -> None:
    dyn = from_msg_texts(READING, TEXTS)
    ctx = create_context([], backend="inproc")
    try:
        node = Node("listener", context=ctx)
        with pytest.raises(TypeError, match=r"inproc.*fg_msgs_py does not provide"):
            node.create_subscription(dyn.message_class(), TOPIC, lambda _m: None, 10, raw=True)
        with pytest.raises(TypeError, match="must be raw"):
            node.create_subscription(dyn.message_class(), TOPIC, lambda _m: None, 10)
    finally:
        ctx.shutdown()
