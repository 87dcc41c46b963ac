"""Typed domain views: layout, exact round trip over CDR, and rejection of mismatches."""

from __future__ import annotations

from dataclasses import FrozenInstanceError, dataclass
from typing import Annotated

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fg_msgs_py import deserialize, serialize
from fg_msgs_py.std_msgs import Float64MultiArray, MultiArrayDimension
from fg_msgs_py.views import (
    MAX_EXACT_INT,
    FixelForces,
    Jr3Raw,
    MotorTorques,
    ServoCommand,
    ServoMode,
    Size,
    View,
    ViewError,
    decode_view,
    view_types,
)

finite = st.floats(allow_nan=False, allow_infinity=False)
stamps = st.integers(-MAX_EXACT_INT, MAX_EXACT_INT)


def _cmd(**kw: object) -> ServoCommand:
    base: dict[str, object] = {
        "stamp_ns": 1_000_000,
        "mode": (ServoMode.PD, ServoMode.PD, ServoMode.TORQUE),
        "q_des": (0.1, -0.2, 0.3),
        "qd_des": (0.0, 0.0, 0.0),
        "tau_ff": (1.0, 2.0, 3.0),
        "kv": (126.0, 126.0, 6.0),
    }
    base.update(kw)
    return ServoCommand(**base)  # type: ignore[arg-type]


def test_servo_command_layout() -> None:
    msg = _cmd().to_msg()
    assert isinstance(msg, Float64MultiArray)
    dims = [(d.label, d.size, d.stride) for d in msg.layout.dim]
    assert dims == [
        ("fg/ServoCommand/2:stamp_ns", 1, 1),
        ("mode", 3, 3),
        ("q_des", 3, 3),
        ("qd_des", 3, 3),
        ("tau_ff", 3, 3),
        ("kv", 3, 3),
    ]
    assert msg.layout.data_offset == 0
    assert msg.data == [
        1e6, 2.0, 2.0, 1.0, 0.1, -0.2, 0.3, 0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 126.0, 126.0, 6.0,
    ]  # fmt: skip
    assert ServoCommand.field_sizes() == {
        "stamp_ns": 1, "mode": 3, "q_des": 3, "qd_des": 3, "tau_ff": 3, "kv": 3,
    }  # fmt: skip


@settings(max_examples=60, deadline=None, derandomize=True)
@given(
    stamp=stamps,
    modes=st.lists(st.sampled_from(list(ServoMode)), min_size=3, max_size=3),
    vals=st.lists(finite, min_size=12, max_size=12),
)
def test_servo_command_roundtrips_exactly_over_cdr(
    stamp: int, modes: list[ServoMode], vals: list[float]
) -> None:
    cmd = ServoCommand(
        stamp, tuple(modes), tuple(vals[:3]), tuple(vals[3:6]), tuple(vals[6:9]), tuple(vals[9:])
    )
    back = ServoCommand.from_msg(deserialize(serialize(cmd.to_msg()), Float64MultiArray))
    assert back == cmd
    assert back.stamp_ns == stamp and type(back.stamp_ns) is int
    assert all(type(m) is ServoMode for m in back.mode)


def test_other_views_roundtrip_and_registry() -> None:
    views = [
        Jr3Raw(stamp_ns=5, channels=np.arange(6) - 3),
        MotorTorques(stamp_ns=2**53, tau=[1.5, -2.5, 0.0]),
        FixelForces(stamp_ns=-7, forces=(0.0, 1.0, float("inf"))),
    ]
    for v in views:
        msg = deserialize(serialize(v.to_msg()), "std_msgs/msg/Float64MultiArray")
        assert type(v).from_msg(msg) == v
        assert decode_view(msg) == v
    assert Jr3Raw(stamp_ns=0, channels=[1, 2, 3, 4, 5, 6]).channels == (
        1.0,
        2.0,
        3.0,
        4.0,
        5.0,
        6.0,
    )
    assert set(view_types()) >= {
        "fg/ServoCommand/2", "fg/Jr3Raw/1", "fg/MotorTorques/1", "fg/FixelForces/1",
    }  # fmt: skip
    with pytest.raises(FrozenInstanceError):
        views[1].tau = (0.0, 0.0, 0.0)  # type: ignore[misc]


def test_construction_rejects_bad_values() -> None:
    with pytest.raises(ViewError, match=r"q_des: expected 3 values, got 2"):
        _cmd(q_des=(0.0, 0.0))
    with pytest.raises(ViewError, match=r"stamp_ns: .* exceeds 2\*\*53"):
        _cmd(stamp_ns=2**53 + 1)
    with pytest.raises(ViewError, match=r"stamp_ns: 1.5 is not an integer"):
        _cmd(stamp_ns=1.5)
    with pytest.raises(ViewError, match=r"unknown ServoMode"):
        _cmd(mode=(0, 1, 9))
    with pytest.raises(ViewError, match=r"tau_ff: expected float, got str"):
        _cmd(tau_ff=(0.0, "1", 0.0))


def _mutated(mutate: str) -> Float64MultiArray:
    msg = _cmd().to_msg()
    dims = msg.layout.dim
    if mutate == "label":
        dims[2].label = "q_dez"
    elif mutate == "size":
        dims[3].size = 4
    elif mutate == "stride":
        dims[4].stride = 1
    elif mutate == "schema":
        dims[0].label = "fg/ServoCommand/1:stamp_ns"
    elif mutate == "ndims":
        dims.append(MultiArrayDimension(label="extra", size=1, stride=1))
    elif mutate == "offset":
        msg.layout.data_offset = 1
    elif mutate == "data":
        msg.data = msg.data[:-1]
    elif mutate == "int":
        msg.data = [0.5, *msg.data[1:]]
    elif mutate == "mode":
        msg.data = [msg.data[0], 7.0, *msg.data[2:]]
    return msg


@pytest.mark.parametrize(
    ("mutate", "pattern"),
    [
        ("label", r"dim 2 label 'q_dez', expected 'q_des'"),
        ("size", r"dim 3 \(qd_des\) size/stride 4/3"),
        ("stride", r"dim 4 \(tau_ff\) size/stride 3/1"),
        ("schema", r"schema 'fg/ServoCommand/1'.*expected 'fg/ServoCommand/2'"),
        ("ndims", r"layout has 7 dims, schema has 6"),
        ("offset", r"data_offset is 1"),
        ("data", r"data has 15 values, schema has 16"),
        ("int", r"stamp_ns: 0.5 is not an integer"),
        ("mode", r"unknown ServoMode"),
    ],
)
def test_from_msg_rejects_mismatches(mutate: str, pattern: str) -> None:
    with pytest.raises(ViewError, match=pattern):
        ServoCommand.from_msg(_mutated(mutate))


def test_wrong_view_and_unknown_schema() -> None:
    msg = MotorTorques(stamp_ns=1, tau=(0.0, 0.0, 0.0)).to_msg()
    with pytest.raises(ViewError, match="FixelForces: schema 'fg/MotorTorques/1'"):
        FixelForces.from_msg(msg)
    msg.layout.dim[0].label = "fg/Nope/1:stamp_ns"
    with pytest.raises(ViewError, match="unknown view schema 'fg/Nope/1'"):
        decode_view(msg)
    with pytest.raises(ViewError, match="no labelled first dim"):
        decode_view(Float64MultiArray())
    with pytest.raises(ViewError, match="expected a std_msgs/Float64MultiArray"):
        MotorTorques.from_msg("not a message")


def test_view_definition_errors() -> None:
    with pytest.raises(ViewError, match="stamp_ns"):

        @dataclass(frozen=True)
        class NoStamp(View, schema="TestNoStamp", version=1):
            x: float

        NoStamp(x=1.0)
    with pytest.raises(ViewError, match="Size"):

        @dataclass(frozen=True)
        class NoSize(View, schema="TestNoSize", version=1):
            stamp_ns: int
            v: tuple[float, ...]

        NoSize(stamp_ns=0, v=(1.0,))
    with pytest.raises(ViewError, match="frozen"):

        @dataclass
        class Mutable(View, schema="TestMutable", version=1):
            stamp_ns: int

        Mutable(stamp_ns=0)
    with pytest.raises(ViewError, match="version"):

        class BadVersion(View, schema="TestBadVersion", version=0):
            pass

    @dataclass(frozen=True)
    class Custom(View, schema="TestCustom", version=3):
        stamp_ns: int
        gain: float
        ids: Annotated[tuple[int, ...], Size(2)]

    c = Custom(stamp_ns=1, gain=0.5, ids=(3, 4))
    assert Custom.labels() == ["fg/TestCustom/3:stamp_ns", "gain", "ids"]
    assert Custom.from_msg(c.to_msg()) == c
