"""Type descriptions (REP 2011): the hashes computed from them are Jazzy's, every type."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import fg_msgs_py
from fg_msgs_py import UnknownTypeError, _index, description, deserialize, serialize
from fg_msgs_py.type_description_interfaces.msg import TypeDescription

FIXTURES = Path(__file__).resolve().parents[1] / "fixtures"


def test_hashes_from_the_descriptions_are_jazzys() -> None:
    """The description is what rosidl hashes: sha256 of it equals Jazzy's hash for every
    type the table lists (char fields, service and event types included)."""
    table = json.loads((FIXTURES / "jazzy_type_hashes.json").read_text())
    names = sorted(set(_index.TEXT) | set(_index.SERVICES))
    checked = [n for n in names if n in table]
    assert len(checked) >= 80
    wrong = [n for n in checked if description.rihs01(n) != table[n]]
    assert wrong == []
    # the rest (tf2_msgs, trajectory_msgs) against the hashes the package carries
    for n in names:
        assert description.rihs01(n) == fg_msgs_py.type_hash(n), n


def test_description_of_a_nested_type() -> None:
    desc = description.type_description("sensor_msgs/msg/JointState")
    top = desc["type_description"]
    assert top["type_name"] == "sensor_msgs/msg/JointState"
    kinds = {f["name"]: f["type"] for f in top["fields"]}
    assert kinds["header"]["type_id"] == 1
    assert kinds["header"]["nested_type_name"] == "std_msgs/msg/Header"
    assert kinds["position"]["type_id"] == 11 + 144  # float64, unbounded sequence
    refs = [r["type_name"] for r in desc["referenced_type_descriptions"]]
    assert refs == ["builtin_interfaces/msg/Time", "std_msgs/msg/Header"]


def test_arrays_bounded_sequences_and_bounded_strings() -> None:
    imu = description.type_description("sensor_msgs/msg/Imu")["type_description"]
    cov = next(f for f in imu["fields"] if f["name"] == "orientation_covariance")["type"]
    assert (cov["type_id"], cov["capacity"]) == (11 + 48, 9)
    event = description.type_description("rcl_interfaces/srv/GetParameters_Event")
    req = next(f for f in event["type_description"]["fields"] if f["name"] == "request")
    assert (req["type"]["type_id"], req["type"]["capacity"]) == (1 + 96, 1)
    # constants are not fields; a type with none gets rosidl's placeholder member
    ptype = description.type_description("rcl_interfaces/msg/ParameterType")["type_description"]
    assert [f["name"] for f in ptype["fields"]] == ["structure_needs_at_least_one_member"]


def test_service_type_and_sources() -> None:
    srv = description.type_description("type_description_interfaces/srv/GetTypeDescription")
    fields = [f["name"] for f in srv["type_description"]["fields"]]
    assert fields == ["request_message", "response_message", "event_message"]
    sources = description.type_sources("std_srvs/srv/SetBool")
    assert sources[0].encoding == "srv"
    assert sources[0].raw_file_contents == "bool data\n---\nbool success\nstring message\n"
    assert {s.type_name for s in sources} >= {"std_srvs/srv/SetBool_Request"}
    assert all(s.encoding == "msg" for s in sources[1:])


def test_description_message_round_trips() -> None:
    msg = description.type_description_msg("geometry_msgs/msg/WrenchStamped")
    back = deserialize(serialize(msg), TypeDescription)
    assert back == msg
    assert [r.type_name for r in back.referenced_type_descriptions] == [
        "builtin_interfaces/msg/Time",
        "geometry_msgs/msg/Vector3",
        "geometry_msgs/msg/Wrench",
        "std_msgs/msg/Header",
    ]


def test_unknown_type_is_refused_by_name() -> None:
    with pytest.raises(UnknownTypeError, match="no_pkg/msg/Nothing"):
        description.type_description("no_pkg/msg/Nothing")
