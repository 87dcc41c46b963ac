"""The class contract the runtime, bag recorder and boards rely on."""

from __future__ import annotations

import copy
import json
import math
import pickle
from pathlib import Path

import numpy as np
import pytest

import fg_msgs_py
from fg_msgs_py import (
    DeserializationError,
    MessageTypeError,
    MessageValueError,
    _index,
    dds_type_name,
    deserialize,
    get_type,
    serialize,
    type_hash,
)

FIXTURES = Path(__file__).resolve().parents[1] / "fixtures"


def test_both_import_paths_give_the_same_class() -> None:
    from fg_msgs_py.rcl_interfaces import SetParameters as SetParametersA
    from fg_msgs_py.rcl_interfaces.srv import SetParameters as SetParametersB
    from fg_msgs_py.sensor_msgs import JointState as JointStateA
    from fg_msgs_py.sensor_msgs.msg import JointState as JointStateB

    assert JointStateA is JointStateB
    assert SetParametersA is SetParametersB
    assert SetParametersA.Request.__ros_type__ == "rcl_interfaces/srv/SetParameters_Request"
    assert SetParametersA.Response.__ros_type__ == "rcl_interfaces/srv/SetParameters_Response"
    assert SetParametersA.Event.__ros_type__ == "rcl_interfaces/srv/SetParameters_Event"
    with pytest.raises(AttributeError, match="NoSuchType"):
        _ = fg_msgs_py.sensor_msgs.NoSuchType  # type: ignore[attr-defined]


def test_keyword_constructor_defaults_and_sequences() -> None:
    from fg_msgs_py.geometry_msgs import PoseStamped
    from fg_msgs_py.sensor_msgs import Imu, JointState

    js = JointState(name=["j1"], position=np.array([0.1]), velocity=(0.5,))
    assert js.name == ["j1"]
    assert js.position == [0.1] and type(js.position) is list and type(js.position[0]) is float
    assert js.velocity == [0.5] and js.effort == []
    assert js.header.frame_id == "" and js.header.stamp.sec == 0
    imu = Imu()
    assert imu.orientation_covariance == [0.0] * 9
    assert imu.orientation.w == 0.0
    # nested messages default-construct independently
    a, b = PoseStamped(), PoseStamped()
    a.pose.position.x = 1.0
    assert b.pose.position.x == 0.0
    with pytest.raises(TypeError, match="unexpected keyword"):
        JointState(nmae=["x"])  # type: ignore[call-arg]


def test_eq_repr_slots_copy_pickle() -> None:
    from fg_msgs_py.sensor_msgs import JointState

    a = JointState(name=["j1", "j2"], position=[1.0, 2.0])
    b = JointState(name=["j1", "j2"], position=[1.0, 2.0])
    assert a == b
    b.position = [1.0, 2.5]
    assert a != b
    assert a != "not a message"
    r = repr(a)
    assert r.startswith("sensor_msgs.msg.JointState(header=std_msgs.msg.Header(")
    assert "name=['j1', 'j2']" in r
    with pytest.raises(AttributeError):
        a.not_a_field = 1  # type: ignore[attr-defined]
    assert copy.deepcopy(a) == a
    assert pickle.loads(pickle.dumps(a)) == a


def test_constants_and_introspection() -> None:
    from fg_msgs_py.diagnostic_msgs import DiagnosticStatus
    from fg_msgs_py.rcl_interfaces import Log, ParameterType
    from fg_msgs_py.rcl_interfaces.srv import ListParameters
    from fg_msgs_py.sensor_msgs import Imu, JointState

    assert ParameterType.PARAMETER_DOUBLE == 3
    assert ParameterType.PARAMETER_STRING_ARRAY == 9
    assert Log.WARN == 30
    assert DiagnosticStatus.STALE == 3
    assert ListParameters.Request.DEPTH_RECURSIVE == 0
    assert JointState.get_fields_and_field_types() == {
        "header": "std_msgs/Header",
        "name": "sequence<string>",
        "position": "sequence<double>",
        "velocity": "sequence<double>",
        "effort": "sequence<double>",
    }
    assert Imu.get_fields_and_field_types()["orientation_covariance"] == "double[9]"
    desc = get_type("rcl_interfaces/msg/ParameterDescriptor").get_fields_and_field_types()
    assert desc["floating_point_range"] == "sequence<rcl_interfaces/FloatingPointRange, 1>"
    assert (
        get_type("rcl_interfaces/msg/ParameterValue").get_fields_and_field_types()[
            "byte_array_value"
        ]
        == "sequence<octet>"
    )


@pytest.mark.parametrize(
    ("field", "value", "exc", "pattern"),
    [
        ("x", "1.0", MessageTypeError, r"geometry_msgs/msg/Vector3\.x: expected float64"),
        ("x", True, MessageTypeError, r"Vector3\.x"),
        ("y", None, MessageTypeError, r"Vector3\.y"),
    ],
)
def test_float_field_validation(field: str, value: object, exc: type, pattern: str) -> None:
    from fg_msgs_py.geometry_msgs import Vector3

    v = Vector3()
    with pytest.raises(exc, match=pattern):
        setattr(v, field, value)
    if value is not None:
        with pytest.raises(exc, match=pattern):
            Vector3(**{field: value})


def test_integer_string_array_and_message_validation() -> None:
    from fg_msgs_py.builtin_interfaces import Time
    from fg_msgs_py.rcl_interfaces import ParameterValue
    from fg_msgs_py.sensor_msgs import Imu, JointState
    from fg_msgs_py.std_msgs import Header

    with pytest.raises(MessageValueError, match=r"ParameterValue\.type: 256 is out of the uint8"):
        ParameterValue(type=256)
    with pytest.raises(MessageValueError, match=r"Time\.nanosec: -1 is out of the uint32"):
        Time(nanosec=-1)
    with pytest.raises(MessageTypeError, match=r"Time\.sec: expected int32"):
        Time(sec=1.5)  # type: ignore[arg-type]
    assert Time(sec=np.int32(7)).sec == 7
    with pytest.raises(MessageValueError, match=r"orientation_covariance: fixed-size array needs"):
        Imu(orientation_covariance=[0.0] * 8)
    with pytest.raises(MessageTypeError, match=r"JointState\.position\[1\]: expected float64"):
        JointState(position=[0.0, "x"])  # type: ignore[list-item]
    with pytest.raises(MessageTypeError, match=r"JointState\.position: expected a sequence"):
        JointState(position="abc")  # type: ignore[arg-type]
    with pytest.raises(MessageTypeError, match=r"JointState\.name\[0\]: expected str"):
        JointState(name=[1])  # type: ignore[list-item]
    with pytest.raises(MessageTypeError, match=r"JointState\.header: expected std_msgs/msg/Header"):
        JointState(header=Time())  # type: ignore[arg-type]
    with pytest.raises(MessageTypeError, match=r"Header\.frame_id: expected str"):
        Header(frame_id=b"x")  # type: ignore[arg-type]
    with pytest.raises(MessageValueError, match=r"integer_array_value\[0\]: 9223372036854775808"):
        ParameterValue(integer_array_value=[2**63])
    assert ParameterValue(byte_array_value=b"\x01\xff").byte_array_value == [1, 255]
    desc = get_type("rcl_interfaces/msg/ParameterDescriptor")
    rng = get_type("rcl_interfaces/msg/FloatingPointRange")
    with pytest.raises(MessageValueError, match=r"floating_point_range: bounded sequence allows"):
        desc(floating_point_range=[rng(), rng()])


def test_validation_on_serialization_names_the_field() -> None:
    from fg_msgs_py.geometry_msgs import Vector3
    from fg_msgs_py.sensor_msgs import JointState

    js = JointState(position=[1.0])
    js._position = [1.0, "bad"]  # bypass the setter, as a careless in-place edit would
    with pytest.raises(MessageTypeError, match=r"JointState\.position\[1\]"):
        serialize(js)
    js = JointState()
    js.position.append("bad")  # type: ignore[arg-type]
    with pytest.raises(MessageTypeError, match=r"JointState\.position\[0\]"):
        serialize(js)
    js = JointState()
    js.header.stamp._nanosec = 2**32
    with pytest.raises(MessageValueError, match=r"Time\.nanosec"):
        serialize(js)
    v = Vector3()
    v._x = "s"  # type: ignore[assignment]
    with pytest.raises(MessageTypeError, match=r"Vector3\.x"):
        serialize(v)


def test_nan_and_inf_are_valid_float64() -> None:
    from fg_msgs_py.geometry_msgs import Vector3

    v = Vector3(x=float("nan"), y=float("inf"), z=-float("inf"))
    back = deserialize(serialize(v), Vector3)
    assert math.isnan(back.x) and back.y == math.inf and back.z == -math.inf


def test_cdr_header_and_deserialization_errors() -> None:
    from fg_msgs_py.sensor_msgs import JointState

    data = serialize(JointState(name=["j1"], position=[0.1]))
    assert data[:4] == b"\x00\x01\x00\x00"
    for cut in (3, 10, 20, len(data) - 1):
        with pytest.raises(DeserializationError, match="JointState"):
            deserialize(data[:cut], JointState)
    with pytest.raises(DeserializationError, match="big-endian"):
        deserialize(b"\x00\x00\x00\x00" + data[4:], JointState)
    with pytest.raises(DeserializationError, match="encapsulation"):
        deserialize(b"\x00\x07\x00\x00" + data[4:], JointState)
    bad_utf8 = b"\x00\x01\x00\x00" + bytes(8) + b"\x03\x00\x00\x00\xff\xfe\x00"
    with pytest.raises(DeserializationError, match="Header"):
        deserialize(bad_utf8, "std_msgs/Header")
    assert deserialize(bytearray(data), "sensor_msgs/JointState") == deserialize(data, JointState)


def test_get_type_names_and_errors() -> None:
    from fg_msgs_py.rcl_interfaces import SetParameters
    from fg_msgs_py.sensor_msgs import JointState

    assert get_type("sensor_msgs/msg/JointState") is JointState
    assert get_type("sensor_msgs/JointState") is JointState
    assert get_type("rcl_interfaces/srv/SetParameters") is SetParameters
    assert get_type("rcl_interfaces/srv/SetParameters_Request") is SetParameters.Request
    with pytest.raises(fg_msgs_py.UnknownTypeError, match="nav_msgs/msg/Odometry"):
        get_type("nav_msgs/msg/Odometry")
    with pytest.raises(LookupError):
        get_type("JointState")


def test_dds_type_names() -> None:
    from fg_msgs_py.rcl_interfaces import SetParameters
    from fg_msgs_py.sensor_msgs import JointState

    assert JointState.__dds_type__ == "sensor_msgs::msg::dds_::JointState_"
    assert dds_type_name("sensor_msgs/msg/JointState") == "sensor_msgs::msg::dds_::JointState_"
    assert dds_type_name("std_msgs/Header") == "std_msgs::msg::dds_::Header_"
    assert SetParameters.Request.__dds_type__ == "rcl_interfaces::srv::dds_::SetParameters_Request_"
    assert (
        dds_type_name("rcl_interfaces/srv/SetParameters_Response")
        == "rcl_interfaces::srv::dds_::SetParameters_Response_"
    )
    with pytest.raises(fg_msgs_py.UnknownTypeError, match="service"):
        dds_type_name("rcl_interfaces/srv/SetParameters")
    for name in _index.TYPES:
        if name not in _index.SERVICES:
            cls = get_type(name)
            assert cls.__dds_type__ == dds_type_name(name)


def test_type_hashes_match_the_jazzy_table() -> None:
    table = json.loads((FIXTURES / "jazzy_type_hashes.json").read_text())
    packaged = json.loads(
        (Path(fg_msgs_py.__file__).parent / "data" / "jazzy_type_hashes.json").read_text()
    )
    assert packaged == table
    checked = 0
    for name in _index.TYPES:
        cls = get_type(name)
        if name in _index.SERVICES:
            assert cls.__type_hash__ == table[name]
        assert cls.__type_hash__ == type_hash(name)
        assert cls.__type_hash__.startswith("RIHS01_") and len(cls.__type_hash__) == 71
        if name in table:
            assert cls.__type_hash__ == table[name]
            checked += 1
    assert checked >= 60
    # the fixture bag records the same hashes for its topics
    assert type_hash("sensor_msgs/msg/JointState") == (
        "RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e"
    )


def _has_char(defs: dict, name: str) -> bool:
    seen = [name]
    while seen:
        td = defs[seen.pop()]
        for f in td.fields:
            kind = f.kind
            while kind[0] in ("a", "q"):
                kind = kind[1]
            if kind == ("p", "char"):
                return True
            if kind[0] == "m":
                seen.append(kind[1])
    return False


def test_rosbags_hash_agrees_except_for_char_types(defs: dict, wire: object) -> None:
    """rosbags' hash_rihs01 reproduces the table, also for our service Request/Response lists."""
    table = json.loads((FIXTURES / "jazzy_type_hashes.json").read_text())
    ts = wire.ts  # type: ignore[attr-defined]
    differs = []
    for name in defs:
        if name not in table:
            continue
        ours = ts.hash_rihs01(name)
        if ours != table[name]:
            differs.append(name)
    char_types = sorted(n for n in defs if n in table and _has_char(defs, n))
    assert sorted(differs) == char_types
    assert "rmw_dds_common/msg/Gid" in char_types
    # Request/Response hashes verify the hand-written .srv field lists (the Event types and the
    # service hashes contain service_msgs/ServiceEventInfo, which has a char array)
    for srv in _index.SERVICES:
        for part in ("Request", "Response"):
            assert ts.hash_rihs01(f"{srv}_{part}") == table[f"{srv}_{part}"], (srv, part)


def test_trailing_padding_and_options_are_tolerated() -> None:
    """DDS writers may pad to 4 bytes and note the pad count in the options bytes."""
    from fg_msgs_py.std_msgs import String

    data = serialize(String(data="ab"))
    assert data == b"\x00\x01\x00\x00" + b"\x03\x00\x00\x00ab\x00"
    padded = b"\x00\x01\x00\x01" + data[4:] + b"\x00"
    assert deserialize(padded, String) == String(data="ab")


def test_type_hashes_recorded_in_the_fixture_bag() -> None:
    from mcap.reader import make_reader

    with (FIXTURES / "jazzy_sample" / "jazzy_sample_0.mcap").open("rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None
    for channel in summary.channels.values():
        schema = summary.schemas[channel.schema_id]
        assert type_hash(schema.name) == channel.metadata["topic_type_hash"]
