"""Types known only from their description (fg_msgs_py.dynamic): hashes, schemas, stamps."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

import fg_msgs_py
from fg_msgs_py import _registry
from fg_msgs_py.description import description_msg, type_description
from fg_msgs_py.dynamic import DynamicType, DynamicTypeError, from_msg_texts, from_response
from fg_msgs_py.geometry_msgs.msg import WrenchStamped
from fg_msgs_py.type_description_interfaces.srv import GetTypeDescription

HASHES = Path(__file__).parents[1] / "fixtures" / "jazzy_type_hashes.json"

READING = "fg_test_msgs/msg/Reading"
TEXTS = {
    READING: (
        "# one reading of a test instrument\n"
        "int32 LIMIT=8  # a constant: not a field\n"
        "std_msgs/Header header\n"
        "float64[] values  # as many as there are channels\n"
        "Pair pair\n"
        'string<=8 label "a#b"\n'
    ),
    "fg_test_msgs/msg/Pair": "int32 a\nfloat32[2] b\n",
}


def test_a_known_type_described_hashes_as_jazzy() -> None:
    jazzy = json.loads(HASHES.read_text())
    index = _registry()
    checked = 0
    for name, expected in sorted(jazzy.items()):
        if name not in index.TEXT or "/srv/" in name:
            continue
        assert DynamicType(type_description(name)).type_hash == expected, name
        checked += 1
    assert checked >= 40


def test_the_schema_reads_back_in_rosbags_and_carries_the_publishers_texts(
    schema_typestore: Callable[[str, str], Any],
) -> None:
    dyn = from_msg_texts(READING, TEXTS)
    text = dyn.msgdef()
    assert text.startswith(TEXTS[READING])  # comments and constants kept, as rosbag2 does
    assert "MSG: fg_test_msgs/Pair\nint32 a\nfloat32[2] b\n" in text
    assert "MSG: std_msgs/Header\n" in text and "MSG: builtin_interfaces/Time\n" in text
    # rosbags parses the schema as a reader of the bag would, and the field layout is ours
    cls = schema_typestore(text, READING).types[READING]
    assert [f.name for f in dataclasses.fields(cls)][:4] == [
        "header",
        "values",
        "pair",
        "label",
    ]
    specs = dyn.message_class()._FG_FIELD_TYPES  # type: ignore[attr-defined]
    assert specs == {
        "header": "std_msgs/msg/Header",
        "values": "sequence<double>",
        "pair": "fg_test_msgs/msg/Pair",
        "label": "string<8>",
    }


def test_the_stamp_is_read_from_the_bytes() -> None:
    msg = WrenchStamped()
    msg.header.stamp.sec, msg.header.stamp.nanosec = 12, 345_000_000
    dyn = DynamicType(type_description("geometry_msgs/msg/WrenchStamped"))
    assert dyn.log_time_ns(fg_msgs_py.serialize(msg)) == 12_345_000_000
    assert dyn.log_time_ns(b"\x00\x01\x00\x00") is None  # too short: no stamp
    pair = from_msg_texts("fg_test_msgs/msg/Pair", TEXTS)
    assert pair.log_time_ns(b"\x00\x01\x00\x00" + bytes(12)) is None  # no header


def test_a_response_round_trips_through_the_wire() -> None:
    dyn = from_msg_texts(READING, TEXTS)
    response = GetTypeDescription.Response(
        successful=True, type_description=description_msg(dyn.description)
    )
    wire = fg_msgs_py.deserialize(fg_msgs_py.serialize(response), GetTypeDescription.Response)
    back = from_response(wire)
    assert back.type_hash == dyn.type_hash and back.name == READING
    # without the sources, the schema is written from the fields and still parses
    assert "MSG: fg_test_msgs/Pair\nint32 a\nfloat32[2] b\n" in back.msgdef()
    failed = GetTypeDescription.Response(successful=False, failure_reason="not in use")
    with pytest.raises(DynamicTypeError, match="not in use"):
        from_response(failed)


def test_descriptions_that_cannot_be_carried_are_refused() -> None:
    desc = from_msg_texts(READING, TEXTS).description
    lacking = {**desc, "referenced_type_descriptions": desc["referenced_type_descriptions"][1:]}
    with pytest.raises(DynamicTypeError, match="lacks"):
        DynamicType(lacking)
    with pytest.raises(DynamicTypeError, match="wide strings"):
        from_msg_texts("fg_test_msgs/msg/Wide", {"fg_test_msgs/msg/Wide": "wstring w\n"})
    with pytest.raises(DynamicTypeError, match="malformed"):
        DynamicType({"type_description": {}})
    with pytest.raises(DynamicTypeError, match="no text"):
        from_msg_texts("fg_test_msgs/msg/Nothing", {})
