"""Messages as YAML text, the way ``ros2 topic echo`` prints them.

:func:`message_to_ordered` turns a message of either backend (the generated classes or the
rosidl ones) into nested dicts and lists in field order, :func:`message_to_yaml` into block
style YAML: nested messages indented by two spaces, one ``- item`` line per array element,
strings quoted only where YAML needs it. As in ``ros2 topic echo``, strings and arrays longer
than ``truncate_length`` are cut, with ``'...'`` marking the cut (None keeps them whole).
"""

from __future__ import annotations

from typing import Any

import yaml

__all__ = ["message_fields", "message_to_ordered", "message_to_yaml"]

_ELLIPSIS = "..."


def message_fields(msg: Any) -> list[str]:
    """The field names of a message in definition order (either backend)."""
    types = getattr(type(msg), "_FG_FIELD_TYPES", None)
    if types is not None:
        return list(types)
    fields = getattr(msg, "get_fields_and_field_types", None)
    if fields is not None:
        return list(fields())
    raise TypeError(f"{type(msg).__name__} is not a ROS message")


def _is_message(value: Any) -> bool:
    t = type(value)
    return hasattr(t, "_FG_FIELD_TYPES") or hasattr(value, "get_fields_and_field_types")


def _convert(value: Any, truncate: int | None) -> Any:
    if _is_message(value):
        return message_to_ordered(value, truncate)
    if isinstance(value, (bytes, bytearray)):
        value = list(value)
    if isinstance(value, str):
        if truncate is not None and len(value) > truncate:
            return value[:truncate] + _ELLIPSIS
        return value
    if hasattr(value, "tolist") and not isinstance(value, (int, float, bool)):
        value = value.tolist()  # numpy arrays and scalars, array.array
    if isinstance(value, (list, tuple)):
        items = list(value)
        cut = truncate is not None and len(items) > truncate
        out = [_convert(v, truncate) for v in (items[:truncate] if cut else items)]
        return [*out, _ELLIPSIS] if cut else out
    return value


def message_to_ordered(msg: Any, truncate_length: int | None = None) -> dict[str, Any]:
    """The message's fields in definition order as plain data (nested dicts, lists)."""
    return {name: _convert(getattr(msg, name), truncate_length) for name in message_fields(msg)}


class _Dumper(yaml.SafeDumper):
    """Keeps dict order (field order) and indents list items as ros2 does."""


_Dumper.add_representer(
    dict, lambda d, data: d.represent_mapping("tag:yaml.org,2002:map", data.items())
)


def message_to_yaml(msg: Any, truncate_length: int | None = 128) -> str:
    """The message as block-style YAML text (ends with a newline)."""
    data = message_to_ordered(msg, truncate_length)
    if not data:
        return "{}\n"
    text: str = yaml.dump(
        data, Dumper=_Dumper, default_flow_style=False, allow_unicode=True, width=10**9
    )
    return text
