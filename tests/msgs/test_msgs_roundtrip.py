"""Every generated type against rosbags' Jazzy CDR, in both directions, on random values."""

from __future__ import annotations

from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import fg_msgs_py
from fg_msgs_py import _index, deserialize, get_type, serialize

TYPE_NAMES = sorted(set(_index.TYPES) - _index.SERVICES)


def test_type_list_covers_the_brief() -> None:
    """The generated set holds the requested types and the service Request/Response/Event."""
    for name in (
        "sensor_msgs/msg/JointState",
        "geometry_msgs/msg/WrenchStamped",
        "tf2_msgs/msg/TFMessage",
        "rcl_interfaces/msg/ParameterEvent",
        "rmw_dds_common/msg/ParticipantEntitiesInfo",
        "rcl_interfaces/srv/ListParameters_Request",
        "std_srvs/srv/Trigger_Response",
        "std_srvs/srv/Empty_Event",
    ):
        assert name in TYPE_NAMES
    assert len(TYPE_NAMES) > 60


@pytest.mark.parametrize("name", TYPE_NAMES)
@settings(
    max_examples=25, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
@given(data=st.data())
def test_roundtrip_against_rosbags(
    name: str, data: st.DataObject, wire: Any, trees_eq: Any
) -> None:
    """Our bytes equal rosbags' bytes; each side decodes the other's bytes to the same values."""
    tree = data.draw(wire.message_strategy(name))
    ours = wire.ours(name, tree)
    theirs = wire.rosbags(name, tree)
    ours_bytes = serialize(ours)
    theirs_bytes = bytes(wire.ts.serialize_cdr(theirs, name))
    assert ours_bytes == theirs_bytes
    # our bytes -> rosbags -> same values
    decoded_by_rosbags = wire.ts.deserialize_cdr(ours_bytes, name)
    assert trees_eq(wire.tree_of_rosbags(name, decoded_by_rosbags), tree)
    # rosbags bytes -> ours -> same values and same bytes again
    decoded_by_us = deserialize(theirs_bytes, name)
    assert type(decoded_by_us) is get_type(name)
    assert trees_eq(wire.tree_of_ours(name, decoded_by_us), tree)
    assert serialize(decoded_by_us) == theirs_bytes


@pytest.mark.parametrize("name", TYPE_NAMES)
def test_default_message_matches_rosbags(name: str, wire: Any) -> None:
    """A default-constructed message encodes like rosbags' zero/empty message."""
    cls = get_type(name)
    msg = cls()
    tree = wire.tree_of_ours(name, msg)
    assert serialize(msg) == bytes(wire.ts.serialize_cdr(wire.rosbags(name, tree), name))
    assert deserialize(serialize(msg), cls) == msg


def test_long_sequences_and_extremes(wire: Any) -> None:
    """Sequences of 10 000 doubles/strings and extreme integers survive both ways."""
    from fg_msgs_py.rcl_interfaces import ParameterValue

    n = 10_000
    tree = {
        "type": 255,
        "bool_value": True,
        "integer_value": -(2**63),
        "double_value": float("-inf"),
        "string_value": "ü" * 1000,
        "byte_array_value": [i % 256 for i in range(n)],
        "bool_array_value": [i % 3 == 0 for i in range(n)],
        "integer_array_value": [2**63 - 1 - i for i in range(n)],
        "double_array_value": [float(i) / 7.0 for i in range(n)],
        "string_array_value": [str(i) for i in range(n)],
    }
    name = "rcl_interfaces/msg/ParameterValue"
    ours = wire.ours(name, tree)
    data = serialize(ours)
    assert data == bytes(wire.ts.serialize_cdr(wire.rosbags(name, tree), name))
    back = deserialize(data, ParameterValue)
    assert back == ours
    assert fg_msgs_py.deserialize(memoryview(data), name) == ours
