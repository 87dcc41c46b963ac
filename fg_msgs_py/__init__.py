"""Wire types for fg_nodes: ROS 2 Jazzy common_interfaces messages and typed domain views.

Message and service classes live in one subpackage per ROS package, e.g.
``from fg_msgs_py.sensor_msgs import JointState`` (or ``fg_msgs_py.sensor_msgs.msg``) and
``from fg_msgs_py.rcl_interfaces.srv import SetParameters``. Under ROS 2 (see
:func:`rosidl_enabled`) those names are the real rosidl classes; otherwise they are the
generated pure-Python classes (``tools/gen_msgs.py``) whose CDR encoding is byte-identical to
ROS 2 Jazzy (XCDR1, little endian, with the 4-byte encapsulation header ``00 01 00 00``).

Module-level API:

- :func:`serialize` / :func:`deserialize` — CDR bytes of a message and back.
- :func:`get_type` — class of a ROS type name (``pkg/msg/Name`` or the short ``pkg/Name``).
- :func:`msgdef` — the ``ros2msg`` definition text (with dependencies) as ``ros2 bag record``
  stores it in MCAP schemas, without the comments of the original ``.msg`` files.
- :func:`ros_type_name` — ``pkg/msg/Name`` of a message (class or instance, either backend).
- :func:`serialize_service_payload` / :func:`deserialize_service_payload` — the DDS service
  request/reply payload of rmw_cyclonedds: ``{uint64 client_guid; int64 sequence}`` between the
  encapsulation header and the request/response body.
- :func:`type_hash` — the RIHS01 type hash Jazzy computes; :func:`dds_type_name` — the DDS name.
- :mod:`fg_msgs_py.views` — frozen dataclasses carried as ``std_msgs/Float64MultiArray``.
"""

from __future__ import annotations

import importlib
import struct
from collections.abc import Callable, Iterable
from typing import Any

from fg_msgs_py._backend import rosidl_enabled
from fg_msgs_py._runtime import (
    CDR_LE_HEADER,
    DeserializationError,
    MessageTypeError,
    MessageValueError,
    SerializationError,
    UnknownTypeError,
)

__all__ = [
    "DeserializationError",
    "MessageTypeError",
    "MessageValueError",
    "SerializationError",
    "UnknownTypeError",
    "canonical_cdr",
    "dds_type_name",
    "deserialize",
    "deserialize_service_payload",
    "find_type",
    "get_type",
    "msgdef",
    "ros_type_name",
    "rosidl_enabled",
    "serialize",
    "serialize_service_payload",
    "type_hash",
]

_SER_ERRORS = (struct.error, TypeError, ValueError, OverflowError, AttributeError)
_DES_ERRORS = (struct.error, TypeError, ValueError, IndexError, OverflowError)
_MSGDEF_DELIMITER = "=" * 80 + "\n"


def _registry() -> Any:
    from fg_msgs_py import _index as index

    return index


def normalize_type_name(ros_type: str) -> str:
    """Return the full ``pkg/msg/Name`` (or ``pkg/srv/Name``) form of a ROS type name.

    Accepts ``pkg/msg/Name``, ``pkg/srv/Name`` and the short ``pkg/Name`` form. Raises
    :class:`UnknownTypeError` for names fg_msgs_py does not provide.
    """
    if not isinstance(ros_type, str):
        raise TypeError(f"ROS type name must be a str, got {type(ros_type).__name__}")
    index = _registry()
    parts = ros_type.strip().split("/")
    if len(parts) == 3 and ros_type in index.TYPES:
        return ros_type
    if len(parts) == 2:
        for iface in ("msg", "srv"):
            full = f"{parts[0]}/{iface}/{parts[1]}"
            if full in index.TYPES:
                return full
    raise UnknownTypeError(
        f"unknown ROS type {ros_type!r}: fg_msgs_py provides {len(index.TYPES)} Jazzy types "
        "(pkg/msg/Name or pkg/Name)"
    )


def get_type(ros_type: str) -> type:
    """Return the class for a ROS type name (``sensor_msgs/msg/JointState`` or short form).

    Under rosidl (see :func:`rosidl_enabled`) this is the real rosidl class.
    """
    full = normalize_type_name(ros_type)
    pkg, iface, name = full.split("/")
    if rosidl_enabled():
        base, sep, part = name.rpartition("_")
        if sep and part in ("Request", "Response", "Event") and iface == "srv":
            srv = getattr(importlib.import_module(f"{pkg}.{iface}"), base)
            return getattr(srv, part)
        return getattr(importlib.import_module(f"{pkg}.{iface}"), name)
    module, cls = _registry().TYPES[full]
    return getattr(importlib.import_module(module), cls)


def find_type(ros_type: str) -> type | None:
    """:func:`get_type`, or None where the active backend lacks the type's interface package.

    Under rosidl a ROS installation may not carry every package fg_msgs_py knows
    (the rclpy wheels of the package index have no ``tf2_msgs``); the pure-Python
    classes always exist. An unknown type name still raises UnknownTypeError.
    """
    try:
        return get_type(ros_type)
    except ImportError:
        return None


def serialize(msg: Any) -> bytes:
    """Return the CDR bytes (encapsulation header ``00 01 00 00`` + XCDR1 LE body) of ``msg``.

    The bytes are canonical on every backend: alignment padding is zero. A rosidl
    message is serialized by rclpy (whose CDR leaves padding bytes as it finds them
    in its buffer) and then re-encoded here, so a bag records the same bytes under
    rclpy as under the pure-Python backends.

    Raises :class:`MessageTypeError`/:class:`MessageValueError` naming the type and field when a
    field holds an invalid value, :class:`SerializationError` otherwise.
    """
    cls = type(msg)
    ser = getattr(cls, "_fg_ser", None)
    if ser is None:
        if hasattr(cls, "get_fields_and_field_types") and rosidl_enabled():
            from rclpy.serialization import serialize_message

            return canonical_cdr(bytes(serialize_message(msg)), msg)
        raise SerializationError(f"{cls.__name__} is not a ROS message class")
    b = bytearray(CDR_LE_HEADER)
    try:
        ser(b, msg)
    except _SER_ERRORS as exc:
        msg._fg_validate()
        raise SerializationError(f"cannot serialize {cls.__ros_type__}: {exc}") from exc
    return bytes(b)


def canonical_cdr(data: bytes, msg_or_type: Any) -> bytes:
    """``data`` (CDR of a message of ``msg_or_type``) with zero alignment padding.

    Decoded and re-encoded by the generated pure-Python code of the type; ``data``
    comes back unchanged if fg_msgs_py does not know the type or cannot decode it.
    """
    try:
        name = msg_or_type if isinstance(msg_or_type, str) else ros_type_name(msg_or_type)
        module, cls_name = _registry().TYPES[normalize_type_name(name)]
        pure = getattr(importlib.import_module(module), cls_name)
        return serialize(deserialize(data, pure))
    except Exception:
        return data


def deserialize(data: bytes | bytearray | memoryview, cls_or_type_name: type | str) -> Any:
    """Decode CDR ``data`` (with its 4-byte encapsulation header) into a message.

    ``cls_or_type_name`` is a message class or a ROS type name. Raises
    :class:`DeserializationError` for truncated or malformed data or a non-little-endian
    encapsulation.
    """
    cls: Any = get_type(cls_or_type_name) if isinstance(cls_or_type_name, str) else cls_or_type_name
    des = getattr(cls, "_fg_des", None)
    if des is None:
        if hasattr(cls, "get_fields_and_field_types") and rosidl_enabled():
            from rclpy.serialization import deserialize_message

            return deserialize_message(bytes(data), cls)
        raise DeserializationError(f"{cls!r} is not a ROS message class")
    try:
        d = memoryview(data)
        if d.format != "B" or d.ndim != 1:
            d = d.cast("B")
    except TypeError as exc:
        raise DeserializationError(
            f"CDR data must be bytes-like, got {type(data).__name__}"
        ) from exc
    if len(d) < 4 or d[0] != 0 or d[1] != 1:
        _bad_header(cls, d)
    try:
        msg, end = des(d, 4)
    except _DES_ERRORS as exc:
        raise DeserializationError(f"{cls.__ros_type__}: malformed CDR data: {exc}") from exc
    if end > len(d):
        raise DeserializationError(
            f"{cls.__ros_type__}: CDR data truncated ({len(d)} bytes, need {end})"
        )
    return msg


def _bad_header(cls: Any, d: memoryview) -> None:
    tname = cls.__ros_type__
    if len(d) < 4:
        raise DeserializationError(f"{tname}: {len(d)} bytes is too short for CDR")
    if d[0] == 0 and d[1] == 0:
        raise DeserializationError(f"{tname}: big-endian CDR (encapsulation 0000) is not supported")
    raise DeserializationError(
        f"{tname}: unknown CDR encapsulation {bytes(d[:2]).hex()} "
        "(expected 0001, plain CDR little endian)"
    )


def msgdef(ros_type: str) -> str:
    """Return the ``ros2msg`` schema text of ``ros_type`` as ``ros2 bag record`` writes it.

    The type's own definition comes first; each dependency follows once, after a line of 80
    ``=`` and a ``MSG: pkg/Name`` line, in the order rosbag2 uses (depth first, the
    dependencies of each definition in sorted order). Comments of the original ``.msg`` files
    are not reproduced.
    """
    full = normalize_type_name(ros_type)
    index = _registry()
    if full in index.SERVICES:
        raise UnknownTypeError(f"{full} is a service; ask for {full}_Request or {full}_Response")
    return _render_msgdef(full, index.TEXT.__getitem__, index.DEPS.__getitem__)


def _render_msgdef(
    root: str, text: Callable[[str], str], deps: Callable[[str], Iterable[str]]
) -> str:
    """The ``ros2msg`` text of ``root`` (``pkg/msg/Name``) from ``text(name)``, a type's own
    definition, and ``deps(name)``, the full names of the types it refers to: depth first,
    each dependency once, those of one definition sorted by ``pkg/Name``."""
    seen: set[str] = set()

    def render(name: str) -> str:
        out = text(name)
        by_short = {f"{d.split('/')[0]}/{d.split('/')[2]}": d for d in deps(name)}
        for short in sorted(by_short):
            dep = by_short[short]
            if dep in seen:
                continue
            seen.add(dep)
            out += "\n" + _MSGDEF_DELIMITER + f"MSG: {short}\n" + render(dep)
        return out

    return render(root)


def type_hash(ros_type: str) -> str:
    """Return the RIHS01 type hash (``RIHS01_<64 hex>``) Jazzy's rosidl computes for the type."""
    from fg_msgs_py._runtime import type_hash as _type_hash

    return _type_hash(normalize_type_name(ros_type))


def dds_type_name(ros_type: str) -> str:
    """Return the DDS type name, e.g. ``sensor_msgs::msg::dds_::JointState_``.

    Services have no DDS type of their own; their ``_Request``/``_Response`` types do.
    """
    full = normalize_type_name(ros_type)
    if full in _registry().SERVICES:
        raise UnknownTypeError(
            f"{full} is a service; its DDS types are those of {full}_Request and {full}_Response"
        )
    return _dds_name(full)


def _dds_name(full: str) -> str:
    """The DDS type name of the full ROS type name ``pkg/iface/Name``."""
    pkg, iface, name = full.split("/")
    return f"{pkg}::{iface}::dds_::{name}_"


_SERVICE_PREFIX = struct.Struct("<Qq")


def ros_type_name(msg_or_cls: Any) -> str:
    """Return ``pkg/msg/Name`` (or ``pkg/srv/Name_Request`` …) for a message class or instance.

    Works for fg_msgs_py classes (``__ros_type__``) and for rosidl classes, whose module is
    ``pkg.msg._snake_name`` (services: ``pkg.srv._snake_name``, class ``Name_Request``).
    """
    cls = msg_or_cls if isinstance(msg_or_cls, type) else type(msg_or_cls)
    name = getattr(cls, "__ros_type__", None)
    if isinstance(name, str) and name:
        return name
    parts = getattr(cls, "__module__", "").split(".")
    if (
        len(parts) >= 2
        and parts[1] in ("msg", "srv")
        and hasattr(cls, "get_fields_and_field_types")
    ):
        return f"{parts[0]}/{parts[1]}/{cls.__name__}"
    raise UnknownTypeError(f"{cls!r} is not a ROS message class")


def serialize_service_payload(msg: Any, client_guid: int, sequence: int) -> bytes:
    """CDR of a service request/response as sent on ``rq/…Request`` / ``rr/…Reply`` topics.

    ``client_guid`` (uint64) identifies the client, ``sequence`` (int64) the request; the server
    echoes both in its reply.
    """
    try:
        prefix = _SERVICE_PREFIX.pack(client_guid, sequence)
    except struct.error as exc:
        raise SerializationError(
            f"service payload: client_guid must fit uint64 and sequence int64 ({exc})"
        ) from exc
    body = serialize(msg)
    return body[:4] + prefix + body[4:]


def deserialize_service_payload(
    data: bytes | bytearray | memoryview, cls_or_type_name: type | str
) -> tuple[Any, int, int]:
    """Inverse of :func:`serialize_service_payload`: ``(message, client_guid, sequence)``."""
    raw = bytes(data)
    if len(raw) < 20:
        raise DeserializationError(
            f"service payload of {len(raw)} bytes is shorter than header + guid + sequence (20)"
        )
    guid, seq = _SERVICE_PREFIX.unpack_from(raw, 4)
    # the 16-byte prefix keeps the body 8-aligned, so the body bytes equal a plain message's
    return deserialize(raw[:4] + raw[20:], cls_or_type_name), guid, seq
