"""rosidl backend selection, exercised with fake rclpy / sensor_msgs modules."""

from __future__ import annotations

import sys
import types
from collections.abc import Iterator
from typing import Any

import pytest

import fg_msgs_py
from fg_msgs_py import _backend


@pytest.fixture
def clean_backend(monkeypatch: pytest.MonkeyPatch) -> Iterator[pytest.MonkeyPatch]:
    """No FG_BACKEND, a sourced ROS 2 environment, no rclpy probe result cached; restored."""
    monkeypatch.delenv("FG_BACKEND", raising=False)
    monkeypatch.setenv("AMENT_PREFIX_PATH", "/opt/ros/jazzy")
    _backend.reset_cache()
    yield monkeypatch
    _backend.reset_cache()


class _FakeJointState:
    """Stand-in for the rosidl sensor_msgs.msg.JointState."""

    @classmethod
    def get_fields_and_field_types(cls) -> dict[str, str]:
        return {"name": "sequence<string>"}

    def __init__(self, name: list[str] | None = None) -> None:
        self.name = name or []


def _install_fake_ros(monkeypatch: pytest.MonkeyPatch) -> dict[str, list[Any]]:
    calls: dict[str, list[Any]] = {"ser": [], "des": []}
    rclpy = types.ModuleType("rclpy")
    serialization = types.ModuleType("rclpy.serialization")

    def serialize_message(msg: Any) -> bytes:
        calls["ser"].append(msg)
        return b"\x00\x01\x00\x00fake"

    def deserialize_message(data: bytes, cls: type) -> Any:
        calls["des"].append((data, cls))
        return cls(name=["from-rclpy"])

    serialization.serialize_message = serialize_message  # type: ignore[attr-defined]
    serialization.deserialize_message = deserialize_message  # type: ignore[attr-defined]
    rclpy.serialization = serialization  # type: ignore[attr-defined]
    sensor_msgs = types.ModuleType("sensor_msgs")
    sensor_msgs_msg = types.ModuleType("sensor_msgs.msg")
    sensor_msgs_msg.JointState = _FakeJointState  # type: ignore[attr-defined]
    sensor_msgs.msg = sensor_msgs_msg  # type: ignore[attr-defined]
    for name, mod in {
        "rclpy": rclpy,
        "rclpy.serialization": serialization,
        "sensor_msgs": sensor_msgs,
        "sensor_msgs.msg": sensor_msgs_msg,
    }.items():
        monkeypatch.setitem(sys.modules, name, mod)
    return calls


def test_pure_backend_without_rclpy(clean_backend: pytest.MonkeyPatch) -> None:
    clean_backend.setitem(sys.modules, "rclpy", None)  # import rclpy fails
    assert fg_msgs_py.rosidl_enabled() is False
    from fg_msgs_py.sensor_msgs._msg import JointState as Pure

    assert fg_msgs_py.sensor_msgs.JointState is Pure
    assert fg_msgs_py.get_type("sensor_msgs/msg/JointState") is Pure


@pytest.mark.parametrize(
    ("env", "ament", "expected"),
    [
        (None, "/opt/ros/jazzy", True),
        ("auto", "/opt/ros/jazzy", True),
        ("", "/opt/ros/jazzy", True),
        (None, None, False),
        ("auto", "", False),
        ("rclpy", None, True),
        ("dds", "/opt/ros/jazzy", False),
        ("inproc", "/opt/ros/jazzy", False),
    ],
)
def test_selection_rule_with_rclpy_importable(
    clean_backend: pytest.MonkeyPatch, env: str | None, ament: str | None, expected: bool
) -> None:
    """auto means rosidl only in a sourced ROS 2 environment; an explicit backend decides."""
    _install_fake_ros(clean_backend)
    if env is not None:
        clean_backend.setenv("FG_BACKEND", env)
    if ament is None:
        clean_backend.delenv("AMENT_PREFIX_PATH", raising=False)
    else:
        clean_backend.setenv("AMENT_PREFIX_PATH", ament)
    assert fg_msgs_py.rosidl_enabled() is expected


def test_rclpy_forced_but_missing_fails_clearly(clean_backend: pytest.MonkeyPatch) -> None:
    clean_backend.setitem(sys.modules, "rclpy", None)
    clean_backend.setitem(sys.modules, "sensor_msgs", None)
    clean_backend.setenv("FG_BACKEND", "rclpy")
    assert fg_msgs_py.rosidl_enabled() is True
    with pytest.raises(ImportError, match=r"sensor_msgs\.msg cannot be imported"):
        _ = fg_msgs_py.sensor_msgs.JointState


def test_rosidl_classes_and_rclpy_serialization(clean_backend: pytest.MonkeyPatch) -> None:
    calls = _install_fake_ros(clean_backend)
    from fg_msgs_py.sensor_msgs.msg import JointState

    assert JointState is _FakeJointState
    assert fg_msgs_py.sensor_msgs.JointState is _FakeJointState
    assert fg_msgs_py.get_type("sensor_msgs/JointState") is _FakeJointState
    msg = JointState(name=["j1"])
    assert fg_msgs_py.serialize(msg) == b"\x00\x01\x00\x00fake"
    assert calls["ser"] == [msg]
    back = fg_msgs_py.deserialize(b"\x00\x01\x00\x00fake", "sensor_msgs/msg/JointState")
    assert back.name == ["from-rclpy"]
    assert calls["des"][0][1] is _FakeJointState
    # pure messages still serialize with the generated code under the rosidl backend
    from fg_msgs_py.sensor_msgs._msg import JointState as Pure

    assert fg_msgs_py.serialize(Pure(name=["a"]))[:4] == b"\x00\x01\x00\x00"
    assert calls["ser"] == [msg]


def test_the_rclpy_probe_is_cached(clean_backend: pytest.MonkeyPatch) -> None:
    clean_backend.delitem(sys.modules, "rclpy", raising=False)
    attempts = []

    class Finder:
        """rclpy is absent (whether or not this environment has it)."""

        def find_spec(self, name: str, *args: Any) -> None:
            if name == "rclpy":
                attempts.append(name)
                raise ModuleNotFoundError("No module named 'rclpy'", name="rclpy")
            return None

    clean_backend.setattr(sys, "meta_path", [Finder(), *sys.meta_path])
    assert fg_msgs_py.rosidl_enabled() is False
    assert fg_msgs_py.rosidl_enabled() is False
    assert attempts == ["rclpy"]
