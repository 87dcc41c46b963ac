"""A YAML emitter that writes block YAML the way yaml-cpp (and so rosbag2) does.

rosbag2 writes ``metadata.yaml`` and the MCAP ``offered_qos_profiles`` channel
metadata with yaml-cpp: two-space indentation, sequences indented under their
key, an empty sequence as ``[]`` on its own line, null as ``~``, the empty
string as ``""`` and no newline at the end of the document.  This module emits
exactly that for the plain data (dict, list, str, int, bool, None) the bag
metadata is made of, so files written here are byte-comparable with Jazzy's.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from typing import Any

import yaml

_INDICATORS = "-?:,[]{}#&*!|>'\"%@`"


@functools.lru_cache(maxsize=4096)
def _plain_ok(text: str) -> bool:
    """True when ``text`` reads back as the same string unquoted (a bag's metadata repeats
    the same few keys and values in every rewrite, so the YAML parse is cached)."""
    if not text or text != text.strip() or any(_needs_escape(ord(c)) for c in text):
        return False
    if text[0] in _INDICATORS or ": " in text or " #" in text or text.endswith(":"):
        return False
    try:
        return bool(yaml.safe_load(text) == text)
    except yaml.YAMLError:
        return False


_ESCAPES = {"\\": "\\\\", '"': '\\"', "\n": "\\n", "\t": "\\t", "\r": "\\r", "\0": "\\0"}


def _needs_escape(code: int) -> bool:
    return (
        code < 0x20
        or 0x7F <= code <= 0x9F
        or code in (0x2028, 0x2029, 0xFEFF)
        or 0xD800 <= code <= 0xDFFF
        or code in (0xFFFE, 0xFFFF)
    )


def quoted(text: str) -> str:
    """Return ``text`` as a YAML double-quoted scalar (UTF-8 kept, controls escaped)."""
    out = ['"']
    for ch in text:
        code = ord(ch)
        if ch in _ESCAPES:
            out.append(_ESCAPES[ch])
        elif _needs_escape(code):
            out.append(f"\\x{code:02x}" if code <= 0xFF else f"\\u{code:04x}")
        else:
            out.append(ch)
    out.append('"')
    return "".join(out)


def scalar(value: Any) -> str:
    """Return the yaml-cpp text of one scalar (bool, int, float, str or None)."""
    if value is None:
        return "~"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, str):
        return value if _plain_ok(value) else quoted(value)
    raise TypeError(f"cannot emit {type(value).__name__} as a YAML scalar")


def _is_node(value: Any) -> bool:
    return isinstance(value, Mapping) or (
        isinstance(value, Sequence) and not isinstance(value, str | bytes)
    )


def _emit_map(node: Mapping[str, Any], indent: int, out: list[str]) -> None:
    pad = " " * indent
    for key, value in node.items():
        if _is_node(value):
            out.append(f"{pad}{scalar(str(key))}:")
            if len(value) == 0:
                out.append(" " * (indent + 2) + ("{}" if isinstance(value, Mapping) else "[]"))
            else:
                _emit(value, indent + 2, out)
        else:
            out.append(f"{pad}{scalar(str(key))}: {scalar(value)}")


def _emit_seq(node: Sequence[Any], indent: int, out: list[str]) -> None:
    pad = " " * indent
    for item in node:
        if _is_node(item) and len(item) > 0:
            sub: list[str] = []
            _emit(item, indent + 2, sub)
            out.append(pad + "- " + sub[0][indent + 2 :])
            out.extend(sub[1:])
        elif _is_node(item):
            out.append(pad + "- " + ("{}" if isinstance(item, Mapping) else "[]"))
        else:
            out.append(pad + "- " + scalar(item))


def _emit(node: Any, indent: int, out: list[str]) -> None:
    if isinstance(node, Mapping):
        _emit_map(node, indent, out)
    elif _is_node(node):
        _emit_seq(node, indent, out)
    else:
        out.append(" " * indent + scalar(node))


def dump(node: Any) -> str:
    """Return ``node`` as yaml-cpp block YAML, without a trailing newline."""
    if _is_node(node) and len(node) == 0:
        return "{}" if isinstance(node, Mapping) else "[]"
    out: list[str] = []
    _emit(node, 0, out)
    return "\n".join(out)
