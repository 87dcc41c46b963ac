"""Message types fg_msgs_py does not provide, known only from their type description.

A ROS 2 Jazzy publisher describes the types it uses on its node's ``~/get_type_description``
service (REP 2011). :class:`DynamicType` holds such a description (and the ``.msg`` texts the
publisher sent with it) and gives what is needed to carry the type's messages as raw CDR
bytes without a generated class:

- :attr:`DynamicType.type_hash` — the RIHS01 hash computed from the description, to compare
  with the hash the publisher announces;
- :meth:`DynamicType.msgdef` — the ``ros2msg`` schema text for a bag (the publisher's own
  ``.msg`` texts where it sent them, else texts written from the fields);
- :meth:`DynamicType.log_time_ns` — the ``header.stamp`` of a serialized message whose first
  field is a ``std_msgs/Header``;
- :meth:`DynamicType.message_class` — a field-only class with the type's name, hash and
  field types, which a middleware backend can create raw-bytes endpoints from.

Build one from a ``GetTypeDescription`` response (:func:`from_response`) or from ``.msg``
texts (:func:`from_msg_texts`).
"""

from __future__ import annotations

import functools
import re
import struct
from dataclasses import dataclass, field
from typing import Any

from fg_msgs_py import _dds_name, _render_msgdef
from fg_msgs_py.description import (
    description_from_msg,
    parse_fields,
    rihs01_of,
    type_description,
)

__all__ = ["DynamicType", "DynamicTypeError", "from_msg_texts", "from_response"]

_TYPE_NAME = re.compile(r"^[A-Za-z][\w]*/msg/[A-Za-z][\w]*$")
_HEADER = "std_msgs/msg/Header"
_STAMP = struct.Struct("<iI")

#: FieldType id (modulo the array/sequence offsets) -> (IDL name for the DDS type, .msg name)
_PRIMITIVES: dict[int, tuple[str, str]] = {
    2: ("int8", "int8"),
    3: ("uint8", "uint8"),
    4: ("int16", "int16"),
    5: ("uint16", "uint16"),
    6: ("int32", "int32"),
    7: ("uint32", "uint32"),
    8: ("int64", "int64"),
    9: ("uint64", "uint64"),
    10: ("float", "float32"),
    11: ("double", "float64"),
    13: ("char", "char"),
    15: ("boolean", "bool"),
    16: ("octet", "byte"),
    17: ("string", "string"),
}
_NESTED, _BOUNDED_STRING = 1, 21
_ARRAY, _BOUNDED_SEQUENCE, _SEQUENCE = 48, 96, 144
#: how a field of each container kind is written, in fg_msgs_py's IDL-style field types
#: and in a ``.msg`` file
_CONTAINERS: dict[str, dict[int, str]] = {
    "idl": {
        0: "{inner}",
        _ARRAY: "{inner}[{n}]",
        _BOUNDED_SEQUENCE: "sequence<{inner}, {n}>",
        _SEQUENCE: "sequence<{inner}>",
    },
    "msg": {
        0: "{inner}",
        _ARRAY: "{inner}[{n}]",
        _BOUNDED_SEQUENCE: "{inner}[<={n}]",
        _SEQUENCE: "{inner}[]",
    },
}


class DynamicTypeError(ValueError):
    """A type description that cannot be carried (malformed, or a type with no mapping)."""


def _split(type_id: int) -> tuple[int, int]:
    """(base id, container offset) of a FieldType id."""
    for offset in (_SEQUENCE, _BOUNDED_SEQUENCE, _ARRAY):
        if type_id > offset:
            return type_id - offset, offset
    return type_id, 0


@dataclass(frozen=True)
class DynamicType:
    """A message type described at run time (see the module docstring)."""

    #: the type description, :func:`fg_msgs_py.description.type_description`'s form
    description: dict[str, Any]
    #: type name -> ``.msg`` text, as the publisher sent them (may be empty)
    sources: dict[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        try:
            main = self.description["type_description"]
            refs = self.description["referenced_type_descriptions"]
            individuals = [main, *refs]
            names = {d["type_name"] for d in individuals}
            for d in individuals:
                if not _TYPE_NAME.match(str(d["type_name"])):
                    raise DynamicTypeError(f"{d['type_name']!r} is not a message type name")
                if not d["fields"]:
                    raise DynamicTypeError(f"{d['type_name']} has no fields")
                for f in d["fields"]:
                    self._field_spec(d["type_name"], f, names)
        except (KeyError, TypeError) as exc:
            raise DynamicTypeError(f"malformed type description: {exc!r}") from exc

    # -- what the description says ------------------------------------------------------
    @property
    def name(self) -> str:
        """``pkg/msg/Name`` of the type."""
        return str(self.description["type_description"]["type_name"])

    @functools.cached_property
    def type_hash(self) -> str:
        """The RIHS01 hash of the description (``RIHS01_<64 hex>``)."""
        return rihs01_of(self.description)

    def individual(self, name: str) -> dict[str, Any]:
        """The description of ``name`` (the type or one it refers to)."""
        for d in (
            self.description["type_description"],
            *self.description["referenced_type_descriptions"],
        ):
            if d["type_name"] == name:
                return dict(d)
        raise KeyError(name)

    def _field_spec(self, owner: str, f: dict[str, Any], names: set[str]) -> str:
        """The IDL-style field type fg_msgs_py classes use (``_FG_FIELD_TYPES``)."""
        t = f["type"]
        base, container = _split(int(t["type_id"]))
        if base == _NESTED:
            inner = str(t["nested_type_name"])
            if inner not in names:
                raise DynamicTypeError(
                    f"{owner}.{f['name']} refers to {inner!r}, which the description lacks"
                )
        elif base == _BOUNDED_STRING:
            inner = f"string<{int(t['string_capacity'])}>"
        elif base in _PRIMITIVES:
            inner = _PRIMITIVES[base][0]
        else:
            raise DynamicTypeError(
                f"{owner}.{f['name']}: FieldType {t['type_id']} (wide strings, long double)"
                " cannot be carried"
            )
        return _CONTAINERS["idl"][container].format(inner=inner, n=int(t["capacity"]))

    def _msg_field_type(self, f: dict[str, Any]) -> str:
        """The field's type as a ``.msg`` file writes it."""
        t = f["type"]
        base, container = _split(int(t["type_id"]))
        if base == _NESTED:
            pkg, _, short = str(t["nested_type_name"]).split("/")
            inner = f"{pkg}/{short}"
        elif base == _BOUNDED_STRING:
            inner = f"string<={int(t['string_capacity'])}"
        else:
            inner = _PRIMITIVES[base][1]
        return _CONTAINERS["msg"][container].format(inner=inner, n=int(t["capacity"]))

    def msg_text(self, name: str) -> str:
        """The ``.msg`` text of ``name``: the publisher's, else fg_msgs_py's for a type it
        provides, else written from the fields."""
        text = self.sources.get(name)
        if text is None:
            from fg_msgs_py import _registry

            text = _registry().TEXT.get(name)
        if text is not None:
            return text if text.endswith("\n") else text + "\n"
        lines = []
        for f in self.individual(name)["fields"]:
            default = f" {f['default_value']}" if f.get("default_value") else ""
            lines.append(f"{self._msg_field_type(f)} {f['name']}{default}")
        return "\n".join(lines) + "\n"

    def msgdef(self) -> str:
        """The ``ros2msg`` schema text: the type's definition, then each type it refers to
        once, after a line of 80 ``=`` and ``MSG: pkg/Name``, depth first (as
        :func:`fg_msgs_py.msgdef` writes a known type's)."""
        return _render_msgdef(self.name, self.msg_text, self._nested_types)

    def _nested_types(self, name: str) -> list[str]:
        """The full names of the types the fields of ``name`` refer to."""
        return [
            str(f["type"]["nested_type_name"])
            for f in self.individual(name)["fields"]
            if _split(int(f["type"]["type_id"]))[0] == _NESTED
        ]

    def type_sources(self) -> list[Any]:
        """The ``.msg`` text of the type and of each type it refers to, as
        ``type_description_interfaces/TypeSource``\\ s (encoding ``msg``)."""
        from fg_msgs_py.type_description_interfaces.msg import TypeSource

        names = [self.name] + [
            r["type_name"] for r in self.description["referenced_type_descriptions"]
        ]
        return [
            TypeSource(type_name=n, encoding="msg", raw_file_contents=self.msg_text(n))
            for n in names
        ]

    def log_time_ns(self, data: bytes | bytearray | memoryview) -> int | None:
        """``header.stamp`` (ns) of the serialized message ``data`` when the type's first
        field is a ``std_msgs/Header``; None otherwise or when ``data`` is too short."""
        first = self.description["type_description"]["fields"][0]
        if first["type"]["type_id"] != _NESTED or first["type"]["nested_type_name"] != _HEADER:
            return None
        if len(data) < 4 + _STAMP.size:
            return None
        sec, nsec = _STAMP.unpack_from(data, 4)  # right after the encapsulation header
        return int(sec) * 1_000_000_000 + int(nsec)

    def message_class(self) -> type:
        """A field-only class of the type for raw-bytes endpoints (one per instance)."""
        return self._message_class

    @functools.cached_property
    def _message_class(self) -> type:
        names = {
            d["type_name"]
            for d in (
                self.description["type_description"],
                *self.description["referenced_type_descriptions"],
            )
        }
        built: dict[str, type] = {}

        def build(name: str) -> type:
            if name in built:
                return built[name]
            d = self.individual(name)
            specs = {f["name"]: self._field_spec(name, f, names) for f in d["fields"]}
            cls = type(
                name.split("/")[2],
                (),
                {
                    "__ros_type__": name,
                    "__dds_type__": _dds_name(name),
                    "__type_hash__": self.type_hash if name == self.name else "",
                    "_FG_FIELD_TYPES": specs,
                    "_FG_NESTED": {},
                    "_FG_DYNAMIC": self,
                },
            )
            built[name] = cls
            nested: dict[str, type] = cls._FG_NESTED  # type: ignore[attr-defined]
            for f in d["fields"]:
                if _split(int(f["type"]["type_id"]))[0] == _NESTED:
                    inner = str(f["type"]["nested_type_name"])
                    nested[inner] = build(inner)
            return cls

        return build(self.name)


def from_response(response: Any) -> DynamicType:
    """The type a successful ``GetTypeDescription`` response describes (either backend)."""
    if not getattr(response, "successful", False):
        reason = getattr(response, "failure_reason", "") or "no reason given"
        raise DynamicTypeError(f"the type description request failed: {reason}")
    sources = {
        str(s.type_name): str(s.raw_file_contents)
        for s in getattr(response, "type_sources", [])
        if str(s.encoding) == "msg"
    }
    return DynamicType(description_from_msg(response.type_description), sources)


def from_msg_texts(name: str, texts: dict[str, str]) -> DynamicType:
    """The type ``name`` defined by ``.msg`` texts (type name -> text), as a publisher that
    has them would describe it. A field type without a package is of ``name``'s package;
    types fg_msgs_py provides need no text."""
    from fg_msgs_py import UnknownTypeError

    individuals: dict[str, dict[str, Any]] = {}
    todo = [name]
    while todo:
        current = todo.pop()
        if current in individuals:
            continue
        if current not in texts:
            try:
                known = type_description(current)
            except UnknownTypeError as exc:
                raise DynamicTypeError(f"{current} has no text and is not a known type") from exc
            for d in [known["type_description"], *known["referenced_type_descriptions"]]:
                individuals.setdefault(d["type_name"], d)
            continue
        pkg = current.split("/")[0]

        def nested(base: str, pkg: str = pkg) -> str:
            if "/" in base:
                p, _, short = base.rpartition("/")
                return f"{p.split('/')[0]}/msg/{short}"
            return f"{pkg}/msg/{base}"

        fields = parse_fields(current, texts[current], nested)
        individuals[current] = {"type_name": current, "fields": fields}
        todo.extend(f["type"]["nested_type_name"] for f in fields if f["type"]["nested_type_name"])
    refs = [individuals[n] for n in sorted(individuals) if n != name]
    return DynamicType(
        {"type_description": individuals[name], "referenced_type_descriptions": refs},
        dict(texts),
    )
