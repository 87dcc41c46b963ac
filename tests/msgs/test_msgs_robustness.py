"""Malformed CDR input fails with DeserializationError only, never another exception."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fg_msgs_py import DeserializationError, deserialize, get_type, serialize

TYPES = [
    "sensor_msgs/msg/JointState",
    "rcl_interfaces/msg/ParameterEvent",
    "diagnostic_msgs/msg/DiagnosticArray",
    "tf2_msgs/msg/TFMessage",
    "sensor_msgs/msg/Imu",
    "rcl_interfaces/srv/SetParameters_Event",
    "std_msgs/msg/Empty",
]


@pytest.mark.parametrize("name", TYPES)
@settings(max_examples=150, deadline=None, derandomize=True)
@given(body=st.binary(max_size=200))
def test_random_bodies_decode_or_fail_cleanly(name: str, body: bytes) -> None:
    try:
        msg = deserialize(b"\x00\x01\x00\x00" + body, name)
    except DeserializationError:
        return
    assert type(msg) is get_type(name)
    serialize(msg)  # whatever decoded is a valid message


@pytest.mark.parametrize("name", TYPES[:5])
def test_every_truncation_of_a_valid_message_fails(name: str) -> None:
    from fg_msgs_py.geometry_msgs import TransformStamped
    from fg_msgs_py.rcl_interfaces import Parameter, ParameterEvent, ParameterValue
    from fg_msgs_py.sensor_msgs import Imu, JointState
    from fg_msgs_py.tf2_msgs import TFMessage

    samples = {
        "sensor_msgs/msg/JointState": JointState(name=["a", "bb"], position=[1.0], effort=[2.0]),
        "rcl_interfaces/msg/ParameterEvent": ParameterEvent(
            node="/n",
            changed_parameters=[
                Parameter(name="k", value=ParameterValue(type=8, double_array_value=[1.0, 2.0]))
            ],
        ),
        "diagnostic_msgs/msg/DiagnosticArray": get_type("diagnostic_msgs/DiagnosticArray")(
            status=[get_type("diagnostic_msgs/DiagnosticStatus")(name="x", message="ok")]
        ),
        "tf2_msgs/msg/TFMessage": TFMessage(transforms=[TransformStamped(child_frame_id="c")]),
        "sensor_msgs/msg/Imu": Imu(),
    }
    data = serialize(samples[name])
    assert deserialize(data, name) == samples[name]
    for cut in range(len(data)):
        with pytest.raises(DeserializationError):
            deserialize(data[:cut], name)
