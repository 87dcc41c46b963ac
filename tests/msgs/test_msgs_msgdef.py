"""msgdef text against the schemas `ros2 bag record` wrote into the Jazzy fixture bag."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from mcap.reader import make_reader

from fg_msgs_py import _index, deserialize, msgdef, serialize

BAG = Path(__file__).resolve().parents[1] / "fixtures" / "jazzy_sample" / "jazzy_sample_0.mcap"
DELIM = "=" * 80


def _schemas() -> dict[str, str]:
    with BAG.open("rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None
    return {s.name: s.data.decode() for s in summary.schemas.values()}


def _normalise(text: str) -> list[str]:
    """Drop comments and blank lines, collapse whitespace (the .msg text's free formatting)."""
    out = []
    for line in text.splitlines():
        line = re.sub(r"\s+", " ", line.split("#", 1)[0]).strip()
        if line:
            out.append(line)
    return out


def _sections(text: str) -> list[str]:
    return ["ROOT", *re.findall(r"^MSG: (\S+)$", text, flags=re.M)]


@pytest.mark.parametrize("name", ["sensor_msgs/msg/JointState", "geometry_msgs/msg/WrenchStamped"])
def test_msgdef_matches_the_bag_schema(name: str) -> None:
    recorded = _schemas()[name]
    ours = msgdef(name)
    # same dependency sections in the same order, delimiters placed like rosbag2 places them
    assert _sections(ours) == _sections(recorded)
    assert ours.count("\n\n" + DELIM + "\nMSG: ") == recorded.count("\n\n" + DELIM + "\nMSG: ")
    # same definitions once comments and free whitespace are removed
    assert _normalise(ours) == _normalise(recorded)
    assert "#" not in ours


def test_msgdef_of_types_with_constants_arrays_and_bounds() -> None:
    text = msgdef("rcl_interfaces/ParameterDescriptor")
    assert text.startswith("string name\nuint8 type\n")
    assert "FloatingPointRange[<=1] floating_point_range\n" in text
    assert "\nMSG: rcl_interfaces/FloatingPointRange\n" in text
    assert _sections(text) == [
        "ROOT",
        "rcl_interfaces/FloatingPointRange",
        "rcl_interfaces/IntegerRange",
    ]
    log = msgdef("rcl_interfaces/msg/Log")
    assert "uint8 DEBUG=10\n" in log and "builtin_interfaces/Time stamp\n" in log
    assert "float64[9] orientation_covariance\n" in msgdef("sensor_msgs/msg/Imu")
    assert msgdef("std_msgs/msg/Empty") == ""
    # every dependency appears exactly once
    tf = msgdef("tf2_msgs/msg/TFMessage")
    assert tf.count("MSG: std_msgs/Header\n") == 1
    assert tf.count("MSG: geometry_msgs/Vector3\n") == 1
    with pytest.raises(LookupError, match="service"):
        msgdef("std_srvs/srv/SetBool")
    assert msgdef("std_srvs/srv/SetBool_Response") == "bool success\nstring message\n"


def test_msgdef_parses_back_to_the_same_fields() -> None:
    """rosbags' msg parser reads our text to the field definitions we generated from."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    ts = get_typestore(Stores.ROS2_JAZZY)
    for name in _index.TEXT:
        if "/srv/" in name or name.endswith("Empty") or name == "rcl_interfaces/msg/ParameterType":
            continue
        parsed = get_types_from_msg(_index.TEXT[name], name)
        assert parsed[name][1] == ts.fielddefs[name][1], name


def test_fixture_bag_messages_decode_and_reencode() -> None:
    with BAG.open("rb") as f:
        reader = make_reader(f)
        seen = {"sensor_msgs/msg/JointState": 0, "geometry_msgs/msg/WrenchStamped": 0}
        for schema, _channel, message in reader.iter_messages():
            assert schema is not None
            msg = deserialize(message.data, schema.name)
            assert serialize(msg) == bytes(message.data)
            seen[schema.name] += 1
            if schema.name == "sensor_msgs/msg/JointState":
                assert msg.name == ["j1", "j2", "j4"]
                assert msg.position == [0.1, -0.2, 0.3]
                assert msg.effort == [1.0, 2.0, 3.0]
                assert msg.header.frame_id == "base_link"
            else:
                assert msg.header.frame_id == "jr3"
                assert (msg.wrench.force.x, msg.wrench.force.y) == (1.5, -3.0)
                assert msg.wrench.torque.z == 0.25
    assert seen == {"sensor_msgs/msg/JointState": 100, "geometry_msgs/msg/WrenchStamped": 100}
