"""Service Request/Response CDR against byte layouts written out by hand."""

from __future__ import annotations

from fg_msgs_py import deserialize, serialize
from fg_msgs_py.rcl_interfaces.srv import GetParameters, ListParameters
from fg_msgs_py.std_srvs import Empty, SetBool, Trigger

HDR = bytes.fromhex("00010000")


def test_get_parameters_request_layout() -> None:
    req = GetParameters.Request(names=["a", "bc"])
    expected = HDR + bytes.fromhex(
        "02000000"  # sequence length 2
        "02000000" "6100"  # "a": length incl. NUL, bytes
        "0000"  # pad to 4
        "03000000" "626300"  # "bc"
    )  # fmt: skip
    assert serialize(req) == expected
    assert deserialize(expected, GetParameters.Request) == req
    assert deserialize(expected, "rcl_interfaces/srv/GetParameters_Request") == req


def test_set_bool_layouts() -> None:
    resp = SetBool.Response(success=True, message="ok")
    expected = HDR + bytes.fromhex("01" "000000" "03000000" "6f6b00")  # fmt: skip
    assert serialize(resp) == expected
    assert deserialize(expected, SetBool.Response) == resp
    assert serialize(SetBool.Request(data=True)) == HDR + b"\x01"


def test_get_parameters_response_with_a_double() -> None:
    from fg_msgs_py.rcl_interfaces import ParameterType, ParameterValue

    resp = GetParameters.Response(
        values=[ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=1.5)]
    )
    body = bytes.fromhex(
        "01000000"  # one value
        "03"  # type
        "00"  # bool_value
        "0000"  # pad to 8 (offset 6 -> 8)
        "0000000000000000"  # integer_value
        "000000000000f83f"  # double_value 1.5
        "01000000" "00"  # string_value ""
        "000000" "00000000"  # pad, byte_array_value (empty)
        "00000000"  # bool_array_value
        "00000000"  # integer_array_value
        "00000000"  # double_array_value
        "00000000"  # string_array_value
    )  # fmt: skip
    assert serialize(resp) == HDR + body
    assert deserialize(HDR + body, GetParameters.Response) == resp


def test_empty_services_and_list_parameters() -> None:
    assert serialize(Empty.Request()) == HDR + b"\x00"
    assert serialize(Empty.Response()) == HDR + b"\x00"
    assert serialize(Trigger.Request()) == HDR + b"\x00"
    assert deserialize(HDR + b"\x00", Trigger.Request) == Trigger.Request()
    req = ListParameters.Request(prefixes=["fg"], depth=ListParameters.Request.DEPTH_RECURSIVE)
    # count, "fg" (length 3), pad 11 -> 16 for the uint64 depth
    expected = HDR + bytes.fromhex(
        "01000000" "03000000" "666700" "0000000000" "0000000000000000"
    )  # fmt: skip
    assert serialize(req) == expected
    assert ListParameters.Response().result.names == []


def test_service_payload_prefix_layout() -> None:
    from fg_msgs_py import deserialize_service_payload, serialize_service_payload

    req = SetBool.Request(data=True)
    data = serialize_service_payload(req, client_guid=0x0102030405060708, sequence=3)
    assert data == HDR + bytes.fromhex("0807060504030201" "0300000000000000" "01")  # fmt: skip
    msg, guid, seq = deserialize_service_payload(data, "std_srvs/srv/SetBool_Request")
    assert (msg, guid, seq) == (req, 0x0102030405060708, 3)
    # an 8-byte field in the body stays where a plain message has it
    lp = ListParameters.Request(prefixes=["fg"], depth=2)
    assert serialize_service_payload(lp, 1, 1)[20:] == serialize(lp)[4:]
    import pytest

    from fg_msgs_py import DeserializationError, SerializationError

    with pytest.raises(SerializationError, match="uint64"):
        serialize_service_payload(req, -1, 0)
    with pytest.raises(DeserializationError, match="shorter"):
        deserialize_service_payload(data[:12], SetBool.Request)


def test_ros_type_name_for_both_kinds_of_class() -> None:
    import types

    import pytest

    from fg_msgs_py import UnknownTypeError, ros_type_name
    from fg_msgs_py.sensor_msgs import JointState

    assert ros_type_name(JointState) == "sensor_msgs/msg/JointState"
    assert ros_type_name(JointState()) == "sensor_msgs/msg/JointState"
    assert ros_type_name(SetBool.Request()) == "std_srvs/srv/SetBool_Request"
    fake = types.new_class("Imu", exec_body=lambda ns: ns.update(
        {"get_fields_and_field_types": classmethod(lambda cls: {}),
         "__module__": "sensor_msgs.msg._imu"}))  # fmt: skip
    assert ros_type_name(fake) == "sensor_msgs/msg/Imu"
    with pytest.raises(UnknownTypeError):
        ros_type_name(3)
