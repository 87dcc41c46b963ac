"""Type descriptions as ROS 2 Jazzy's rosidl builds them (REP 2011), and their RIHS01 hashes.

A type description lists a type's fields with their ``type_description_interfaces/FieldType``
ids and the descriptions of every type it refers to, sorted by name. It is what a Jazzy
node serves on ``~/get_type_description`` and what the RIHS01 type hash is computed from:
sha256 of the description's JSON without default values.

- :func:`type_description` — the description of one message, service request/response/event or
  service type as plain data (``{"type_description": ..., "referenced_type_descriptions": ...}``);
- :func:`rihs01` — the hash computed from it (``RIHS01_<64 hex>``);
- :func:`type_description_msg` — the same as a ``type_description_interfaces/msg/TypeDescription``;
- :func:`type_sources` — the ``.msg`` texts of the type and its references as ``TypeSource``\\ s.
"""

from __future__ import annotations

import hashlib
import json
import re
from collections.abc import Callable
from typing import Any

from fg_msgs_py import normalize_type_name

__all__ = [
    "FIELD_TYPE_IDS",
    "description_from_msg",
    "description_msg",
    "parse_fields",
    "rihs01",
    "rihs01_of",
    "type_description",
    "type_description_msg",
    "type_sources",
]

#: ``type_description_interfaces/msg/FieldType`` ids of the primitive types; an array adds 48,
#: a bounded sequence 96 and an unbounded sequence 144.
FIELD_TYPE_IDS: dict[str, int] = {
    "nested": 1,
    "int8": 2,
    "uint8": 3,
    "int16": 4,
    "uint16": 5,
    "int32": 6,
    "uint32": 7,
    "int64": 8,
    "uint64": 9,
    "float32": 10,
    "float64": 11,
    "long double": 12,
    "char": 3,  # a .msg char is an IDL uint8 (rosidl_adapter); FieldType's CHAR (13) is IDL's char
    "wchar": 14,
    "bool": 15,
    "byte": 16,
    "string": 17,
    "wstring": 18,
    "fixed_string": 19,
    "fixed_wstring": 20,
    "bounded_string": 21,
    "bounded_wstring": 22,
}
_ARRAY, _BOUNDED_SEQUENCE, _SEQUENCE = 48, 96, 144

_FIELD = re.compile(
    r"^(?P<base>[A-Za-z_][\w/]*)(?:<=(?P<sbound>\d+))?"
    r"(?:\[(?P<bounded><=)?(?P<size>\d*)\])?\s+(?P<name>\w+)(?:\s+(?P<default>.*))?$"
)

_CONSTANT = re.compile(r"^\S+\s+[A-Z][A-Z0-9_]*\s*=")


def _index() -> Any:
    from fg_msgs_py import _registry

    return _registry()


def _fields(name: str) -> list[dict[str, Any]]:
    """The fields of one type (``default_value`` included) with their FieldType."""
    index = _index()
    if name in index.SERVICES:
        return [
            _field(f"{role}_message", "nested", name=f"{name}_{suffix}")
            for role, suffix in (
                ("request", "Request"),
                ("response", "Response"),
                ("event", "Event"),
            )
        ]
    by_short = {f"{d.split('/')[0]}/{d.split('/')[2]}": d for d in index.DEPS[name]}
    by_short.update({d.split("/")[2]: d for d in index.DEPS[name]})
    return parse_fields(name, index.TEXT[name], by_short.get)


def _strip_comment(line: str) -> str:
    """``line`` without its ``#`` comment (a ``#`` inside quotes is kept), stripped."""
    if "#" not in line:
        return line.strip()
    quote = ""
    for i, ch in enumerate(line):
        if quote:
            quote = "" if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif ch == "#":
            return line[:i].strip()
    return line.strip()


def parse_fields(
    name: str, text: str, nested: Callable[[str], str | None]
) -> list[dict[str, Any]]:
    """The fields of the ``.msg`` text ``text`` of type ``name`` (``default_value`` included)
    with their FieldType; ``nested(base)`` names the full type a field type ``base`` (as
    written in the text) refers to, or None if it is not a type."""
    out = []
    for raw_line in text.splitlines():
        line = _strip_comment(raw_line)
        if not line or _CONSTANT.match(line):
            continue
        m = _FIELD.match(line)
        if m is None:
            raise ValueError(f"{name}: cannot read the field definition {line!r}")
        base = m["base"]
        full_nested = None if base in FIELD_TYPE_IDS else nested(base)
        if base in FIELD_TYPE_IDS and base != "nested":
            kind = "bounded_string" if base == "string" and m["sbound"] else base
            full_nested = ""
        elif full_nested:
            kind = "nested"
        else:
            raise ValueError(f"{name}: field {m['name']!r} refers to unknown type {base!r}")
        out.append(
            _field(
                m["name"],
                kind,
                name=full_nested,
                string_capacity=int(m["sbound"] or 0),
                size=m["size"],
                bounded=bool(m["bounded"]),
                array=m.group(0).find("[") >= 0,
                default=m["default"] or "",
            )
        )
    if not out:  # rosidl gives an empty structure one placeholder member
        out.append(_field("structure_needs_at_least_one_member", "uint8"))
    return out


def _field(
    field_name: str,
    kind: str,
    *,
    name: str = "",
    string_capacity: int = 0,
    size: str | None = None,
    bounded: bool = False,
    array: bool = False,
    default: str = "",
) -> dict[str, Any]:
    type_id = FIELD_TYPE_IDS[kind]
    capacity = 0
    if array:
        if size and not bounded:
            type_id, capacity = type_id + _ARRAY, int(size)
        elif size:
            type_id, capacity = type_id + _BOUNDED_SEQUENCE, int(size)
        else:
            type_id += _SEQUENCE
    return {
        "name": field_name,
        "type": {
            "type_id": type_id,
            "capacity": capacity,
            "string_capacity": string_capacity,
            "nested_type_name": name,
        },
        "default_value": default,
    }


def _references(name: str) -> list[str]:
    """Every type ``name`` refers to, directly or not, sorted by name."""
    seen: set[str] = set()
    todo = [name]
    while todo:
        current = todo.pop()
        for f in _fields(current):
            nested = f["type"]["nested_type_name"]
            if nested and nested not in seen:
                seen.add(nested)
                todo.append(nested)
    seen.discard(name)
    return sorted(seen)


def _check(ros_type: str) -> str:
    from fg_msgs_py import UnknownTypeError

    full = normalize_type_name(ros_type)
    index = _index()
    if full not in index.TEXT and full not in index.SERVICES:
        raise UnknownTypeError(f"no type description for {full}: not a known type")
    return full


def type_description(ros_type: str) -> dict[str, Any]:
    """The type description of ``ros_type`` (message, service, or a service's parts)."""
    full = _check(ros_type)
    return {
        "type_description": {"type_name": full, "fields": _fields(full)},
        "referenced_type_descriptions": [
            {"type_name": r, "fields": _fields(r)} for r in _references(full)
        ],
    }


def rihs01(ros_type: str) -> str:
    """The RIHS01 hash of ``ros_type`` computed from its description, as rosidl does."""
    return rihs01_of(type_description(ros_type))


def rihs01_of(desc: dict[str, Any]) -> str:
    """The RIHS01 hash of a type description (:func:`type_description`'s form)."""

    def hashable(individual: dict[str, Any]) -> dict[str, Any]:
        return {
            "type_name": individual["type_name"],
            "fields": [{"name": f["name"], "type": f["type"]} for f in individual["fields"]],
        }

    data = {
        "type_description": hashable(desc["type_description"]),
        "referenced_type_descriptions": [hashable(r) for r in desc["referenced_type_descriptions"]],
    }
    return "RIHS01_" + hashlib.sha256(json.dumps(data).encode()).hexdigest()


def type_description_msg(ros_type: str) -> Any:
    """:func:`type_description` as a ``type_description_interfaces/msg/TypeDescription``."""
    return description_msg(type_description(ros_type))


def description_msg(desc: dict[str, Any]) -> Any:
    """A type description (:func:`type_description`'s form) as a
    ``type_description_interfaces/msg/TypeDescription``."""
    from fg_msgs_py.type_description_interfaces.msg import (
        Field,
        FieldType,
        IndividualTypeDescription,
        TypeDescription,
    )

    def individual(d: dict[str, Any]) -> Any:
        return IndividualTypeDescription(
            type_name=d["type_name"],
            fields=[
                Field(name=f["name"], type=FieldType(**f["type"]), default_value=f["default_value"])
                for f in d["fields"]
            ],
        )

    return TypeDescription(
        type_description=individual(desc["type_description"]),
        referenced_type_descriptions=[individual(r) for r in desc["referenced_type_descriptions"]],
    )


def description_from_msg(msg: Any) -> dict[str, Any]:
    """A ``type_description_interfaces/msg/TypeDescription`` (either backend) as plain data,
    :func:`type_description`'s form."""

    def individual(d: Any) -> dict[str, Any]:
        return {
            "type_name": str(d.type_name),
            "fields": [
                {
                    "name": str(f.name),
                    "type": {
                        "type_id": int(f.type.type_id),
                        "capacity": int(f.type.capacity),
                        "string_capacity": int(f.type.string_capacity),
                        "nested_type_name": str(f.type.nested_type_name),
                    },
                    "default_value": str(f.default_value),
                }
                for f in d.fields
            ],
        }

    return {
        "type_description": individual(msg.type_description),
        "referenced_type_descriptions": [individual(r) for r in msg.referenced_type_descriptions],
    }


def type_sources(ros_type: str) -> list[Any]:
    """The ``.msg`` text of ``ros_type`` and of each type it refers to (encoding ``msg``).

    Comments of the original files are not kept; a service's own entry is its ``.srv``
    text (request, ``---``, response).
    """
    from fg_msgs_py.type_description_interfaces.msg import TypeSource

    full = _check(ros_type)
    index = _index()

    def text(name: str) -> tuple[str, str]:
        if name in index.SERVICES:
            req, resp = index.TEXT[f"{name}_Request"], index.TEXT[f"{name}_Response"]
            return "srv", f"{req}---\n{resp}"
        return "msg", index.TEXT[name]

    out = []
    for name in [full, *_references(full)]:
        encoding, raw = text(name)
        out.append(TypeSource(type_name=name, encoding=encoding, raw_file_contents=raw))
    return out
