"""Support code shared by the generated message modules: base classes, validators, errors.

The generated modules (``fg_msgs_py/<package>/_msg.py`` and ``_srv.py``) hold one class per ROS 2
Jazzy type and specialised XCDR1 (little-endian CDR) code per type. This module holds what they
share: the :class:`Message` base class (value equality, ``repr``, rosidl-style introspection), the
field validators used by the property setters (they raise :class:`MessageTypeError` or
:class:`MessageValueError` naming the ROS type and field), the error classes and the lookup of the
RIHS01 type hashes stored in ``fg_msgs_py/data/jazzy_type_hashes.json``.

Field value conventions (pure-Python backend):

- ``bool`` fields hold ``bool``; integer fields (``int8`` … ``uint64``, ``byte``, ``char``) hold
  ``int`` within the type's range; ``float32``/``float64`` fields hold ``float`` (NaN and ±inf
  are valid values).
- ``string`` fields hold ``str`` (UTF-8 on the wire).
- Numeric sequences and fixed-size arrays hold ``list``; any iterable (list, tuple, numpy array)
  is accepted and copied. ``byte`` sequences also accept ``bytes``.
- Nested message fields hold instances of the nested class (default-constructed by default).
"""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Callable, Iterable
from functools import lru_cache
from importlib import resources
from typing import Any, ClassVar

if sys.byteorder != "little":  # pragma: no cover - every supported host is little-endian
    raise ImportError(
        "fg_msgs_py's generated CDR code packs numeric arrays in native byte order and therefore "
        "requires a little-endian host"
    )

__all__ = [
    "DeserializationError",
    "Message",
    "MessageTypeError",
    "MessageValueError",
    "SerializationError",
    "Service",
    "UnknownTypeError",
    "type_hash",
]

CDR_LE_HEADER = b"\x00\x01\x00\x00"
"""The 4-byte encapsulation header of a little-endian XCDR1 (``CDR_LE``) payload."""

ZEROS: tuple[bytes, ...] = tuple(bytes(n) for n in range(8))
"""Padding byte strings indexed by length (0..7)."""


class MessageTypeError(TypeError):
    """A message field was given a value of the wrong Python type."""


class MessageValueError(ValueError):
    """A message field was given a value of the right type but out of range or of wrong length."""


class SerializationError(ValueError):
    """A message could not be serialized to CDR."""


class DeserializationError(ValueError):
    """A byte string is not a valid CDR encoding of the requested type."""


class UnknownTypeError(LookupError):
    """A ROS type name is not one of the types fg_msgs_py provides."""


INT_RANGES: dict[str, tuple[int, int]] = {
    "int8": (-(2**7), 2**7 - 1),
    "uint8": (0, 2**8 - 1),
    "byte": (0, 2**8 - 1),
    "char": (0, 2**8 - 1),
    "int16": (-(2**15), 2**15 - 1),
    "uint16": (0, 2**16 - 1),
    "int32": (-(2**31), 2**31 - 1),
    "uint32": (0, 2**32 - 1),
    "int64": (-(2**63), 2**63 - 1),
    "uint64": (0, 2**64 - 1),
}
FLOAT32_MAX = 3.4028234663852886e38


def _where(owner: str, field: str, index: int | None = None) -> str:
    return f"{owner}.{field}" if index is None else f"{owner}.{field}[{index}]"


def _tname(value: object) -> str:
    return type(value).__name__


def v_bool(value: object, owner: str, field: str, index: int | None = None) -> bool:
    """Validate a ``bool`` field value (Python or numpy bool) and return it as ``bool``."""
    if value is True or value is False:
        return value
    dtype = getattr(value, "dtype", None)
    if dtype is not None and getattr(dtype, "kind", "") == "b":
        return bool(value)
    raise MessageTypeError(
        f"{_where(owner, field, index)}: expected bool, got {_tname(value)} {value!r}"
    )


def v_int(value: object, kind: str, owner: str, field: str, index: int | None = None) -> int:
    """Validate an integer field of ROS type ``kind`` (e.g. ``uint8``) and return it as ``int``."""
    if type(value) is int:
        ivalue = value
    else:
        if isinstance(value, float | str | bytes | complex):
            raise MessageTypeError(
                f"{_where(owner, field, index)}: expected {kind} (int), got {_tname(value)} "
                f"{value!r}"
            )
        try:
            ivalue = int(value.__index__())  # type: ignore[attr-defined]
        except (AttributeError, TypeError) as exc:
            raise MessageTypeError(
                f"{_where(owner, field, index)}: expected {kind} (int), got {_tname(value)} "
                f"{value!r}"
            ) from exc
    lo, hi = INT_RANGES[kind]
    if not lo <= ivalue <= hi:
        raise MessageValueError(
            f"{_where(owner, field, index)}: {ivalue} is out of the {kind} range [{lo}, {hi}]"
        )
    return ivalue


def v_float(value: object, kind: str, owner: str, field: str, index: int | None = None) -> float:
    """Validate a ``float32``/``float64`` field value and return it as ``float``.

    ``int`` and numpy floating/integer scalars are accepted; ``bool``, ``str`` and other types are
    rejected. NaN and ±inf are valid; finite ``float32`` values beyond ±3.4028235e38 are rejected.
    """
    if type(value) is float:
        fvalue = value
    else:
        if isinstance(value, bool | str | bytes | complex) or not hasattr(value, "__float__"):
            raise MessageTypeError(
                f"{_where(owner, field, index)}: expected {kind} (float), got {_tname(value)} "
                f"{value!r}"
            )
        fvalue = float(value)
    if kind == "float32" and abs(fvalue) > FLOAT32_MAX and not math.isinf(fvalue):
        raise MessageValueError(
            f"{_where(owner, field, index)}: {fvalue!r} is out of the float32 range"
        )
    return fvalue


def v_str(value: object, bound: int, owner: str, field: str, index: int | None = None) -> str:
    """Validate a ``string`` field value (``bound`` > 0: maximum length in characters)."""
    if type(value) is not str:
        if not isinstance(value, str):
            raise MessageTypeError(
                f"{_where(owner, field, index)}: expected str, got {_tname(value)} {value!r}"
            )
        value = str(value)
    if bound and len(value) > bound:
        raise MessageValueError(
            f"{_where(owner, field, index)}: string of length {len(value)} exceeds the bound "
            f"{bound}"
        )
    return value


def _check_len(n: int, fixed: int, bound: int, owner: str, field: str) -> None:
    if fixed and n != fixed:
        raise MessageValueError(
            f"{owner}.{field}: fixed-size array needs exactly {fixed} elements, got {n}"
        )
    if bound and n > bound:
        raise MessageValueError(
            f"{owner}.{field}: bounded sequence allows at most {bound} elements, got {n}"
        )


def _as_list(value: object, what: str, owner: str, field: str) -> list[Any]:
    if isinstance(value, str | dict) or not isinstance(value, Iterable):
        raise MessageTypeError(
            f"{owner}.{field}: expected a sequence of {what}, got {_tname(value)} {value!r}"
        )
    tolist = getattr(value, "tolist", None)
    if tolist is not None and hasattr(value, "dtype"):
        out = tolist()
        if not isinstance(out, list):
            raise MessageTypeError(
                f"{owner}.{field}: expected a 1-D sequence of {what}, got a 0-d array"
            )
        return out
    return list(value)


def v_prim_seq(
    value: object, kind: str, fixed: int, bound: int, owner: str, field: str
) -> list[Any]:
    """Validate a sequence/array of primitives of ROS type ``kind``; return a new ``list``.

    ``fixed`` > 0: the exact length of a fixed-size array; ``bound`` > 0: the maximum length of a
    bounded sequence.
    """
    if kind == "byte" and isinstance(value, bytes | bytearray | memoryview):
        out: list[Any] = list(bytes(value))
        _check_len(len(out), fixed, bound, owner, field)
        return out
    out = _as_list(value, kind, owner, field)
    _check_len(len(out), fixed, bound, owner, field)
    if kind in ("float64", "float32"):
        if kind == "float32" or not all(type(x) is float for x in out):
            out = [v_float(x, kind, owner, field, i) for i, x in enumerate(out)]
    elif kind == "bool":
        if not all(x is True or x is False for x in out):
            out = [v_bool(x, owner, field, i) for i, x in enumerate(out)]
    else:
        if kind == "byte":
            out = [x[0] if isinstance(x, bytes) and len(x) == 1 else x for x in out]
        lo, hi = INT_RANGES[kind]
        if not all(type(x) is int and lo <= x <= hi for x in out):
            out = [v_int(x, kind, owner, field, i) for i, x in enumerate(out)]
    return out


def v_str_seq(
    value: object, fixed: int, bound: int, sbound: int, owner: str, field: str
) -> list[str]:
    """Validate a sequence/array of strings (``sbound`` > 0: per-string bound); return a list."""
    out = _as_list(value, "str", owner, field)
    _check_len(len(out), fixed, bound, owner, field)
    if sbound or not all(type(x) is str for x in out):
        out = [v_str(x, sbound, owner, field, i) for i, x in enumerate(out)]
    return out


def v_msg(value: object, cls: type, owner: str, field: str, index: int | None = None) -> Any:
    """Validate a nested message field value: it must be an instance of ``cls``."""
    if not isinstance(value, cls):
        expected = getattr(cls, "__ros_type__", cls.__name__)
        raise MessageTypeError(
            f"{_where(owner, field, index)}: expected {expected}, got {_tname(value)} {value!r}"
        )
    return value


def v_msg_seq(
    value: object, cls: type, fixed: int, bound: int, owner: str, field: str
) -> list[Any]:
    """Validate a sequence/array of nested messages of class ``cls``; return a new ``list``."""
    expected = getattr(cls, "__ros_type__", cls.__name__)
    out = _as_list(value, expected, owner, field)
    _check_len(len(out), fixed, bound, owner, field)
    for i, x in enumerate(out):
        v_msg(x, cls, owner, field, i)
    return out


@lru_cache(maxsize=1)
def _hashes() -> dict[str, str]:
    text = resources.files("fg_msgs_py").joinpath("data/jazzy_type_hashes.json").read_text()
    data = json.loads(text)
    if not isinstance(data, dict):
        raise ValueError("fg_msgs_py/data/jazzy_type_hashes.json must hold a JSON object")
    return {str(k): str(v) for k, v in data.items()}


def type_hash(ros_type: str) -> str:
    """Return the RIHS01 type hash Jazzy's rosidl generates for ``ros_type`` (``pkg/msg/Name``).

    The table in ``data/jazzy_type_hashes.json`` comes from a Jazzy install; types outside it
    (tf2_msgs, trajectory_msgs) use hashes computed by the generator (``_index.COMPUTED_HASHES``).
    """
    try:
        return _hashes()[ros_type]
    except KeyError:
        pass
    from fg_msgs_py._index import COMPUTED_HASHES

    try:
        return COMPUTED_HASHES[ros_type]
    except KeyError as exc:
        raise UnknownTypeError(f"no Jazzy RIHS01 type hash is known for {ros_type!r}") from exc


class Message:
    """Base class of the generated pure-Python message classes (rosidl-compatible surface).

    Subclasses are generated; they define ``__slots__`` (one ``_<field>`` slot per field), a
    property per field whose setter validates, message constants as class attributes and the
    class attributes below.
    """

    __slots__ = ()
    __ros_type__: ClassVar[str] = ""
    __dds_type__: ClassVar[str] = ""
    __type_hash__: ClassVar[str] = ""
    _FG_FIELDS: ClassVar[tuple[str, ...]] = ()
    _FG_FIELD_TYPES: ClassVar[dict[str, str]] = {}
    _fg_ser: ClassVar[Callable[[bytearray, Any], None]]
    _fg_des: ClassVar[Callable[[memoryview, int], tuple[Any, int]]]

    @classmethod
    def get_fields_and_field_types(cls) -> dict[str, str]:
        """Return ``{field: rosidl type string}``, e.g. ``{'position': 'sequence<double>'}``."""
        return dict(cls._FG_FIELD_TYPES)

    def __eq__(self, other: object) -> bool:
        """Compare by type and field values."""
        if type(other) is not type(self):
            return NotImplemented
        slots: tuple[str, ...] = self.__slots__
        return all(getattr(self, s) == getattr(other, s) for s in slots)

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        """Return ``pkg.msg.Name(field=value, ...)`` like rosidl's generated classes."""
        pkg, kind, _ = self.__ros_type__.split("/")
        args = ", ".join(f"{f}={getattr(self, f)!r}" for f in self._FG_FIELDS)
        return f"{pkg}.{kind}.{type(self).__name__}({args})"

    def _fg_validate(self) -> None:
        """Re-validate every field (recursively); raises MessageTypeError/MessageValueError."""
        for name in self._FG_FIELDS:
            value = getattr(self, name)
            setattr(self, name, value)
            if isinstance(value, Message):
                value._fg_validate()
            elif isinstance(value, list):
                for item in value:
                    if isinstance(item, Message):
                        item._fg_validate()


class Service:
    """Base class of the generated service classes: ``Request``/``Response``/``Event`` holders."""

    __slots__ = ()
    __ros_type__: ClassVar[str] = ""
    __type_hash__: ClassVar[str] = ""
