"""Shared fixtures for the wire-type tests: generator definitions, rosbags typestore, value trees.

A *value tree* is a plain-Python description of a message built from the field definitions:
dicts for messages, lists for arrays/sequences, and scalars. The same tree is turned into one of
our messages and into a rosbags message, so both serializers can be compared byte for byte.
"""

from __future__ import annotations

import importlib.util
import math
import sys
from functools import lru_cache
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import pytest
from hypothesis import strategies as st

REPO = Path(__file__).resolve().parents[2]

NUMPY_DTYPES = {
    "bool": np.bool_,
    "byte": np.int8,
    "char": np.uint8,
    "int8": np.int8,
    "uint8": np.uint8,
    "int16": np.int16,
    "uint16": np.uint16,
    "int32": np.int32,
    "uint32": np.uint32,
    "int64": np.int64,
    "uint64": np.uint64,
    "float32": np.float32,
    "float64": np.float64,
}


@lru_cache(maxsize=1)
def load_gen() -> ModuleType:
    """Import tools/gen_msgs.py as a module."""
    spec = importlib.util.spec_from_file_location("fg_gen_msgs", REPO / "tools" / "gen_msgs.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules["fg_gen_msgs"] = mod
    spec.loader.exec_module(mod)
    return mod


def jazzy_typestore(defs: dict[str, Any]) -> Any:
    """A fresh rosbags Jazzy typestore with our service Request/Response/Event types added."""
    from rosbags.typesys import Stores, get_typestore

    gen = load_gen()
    ts = get_typestore(Stores.ROS2_JAZZY)
    extra = {n: gen.to_rosbags_fielddefs(td) for n, td in defs.items() if n not in ts.fielddefs}
    ts.register(extra)
    return ts


class Wire:
    """Value-tree helpers bound to the generator's definitions and a rosbags typestore."""

    def __init__(self, defs: dict[str, Any], ts: Any) -> None:
        self.defs = defs
        self.ts = ts

    # -- strategies
    def strategy(self, kind: tuple[Any, ...], depth: int = 0) -> st.SearchStrategy[Any]:
        """Hypothesis strategy for the value tree of a field kind."""
        from fg_msgs_py._runtime import INT_RANGES

        tag = kind[0]
        if tag == "p":
            t = kind[1]
            if t == "bool":
                return st.booleans()
            if t == "float64":
                return st.floats(allow_nan=True, allow_infinity=True)
            if t == "float32":
                return st.floats(width=32, allow_nan=True, allow_infinity=True)
            lo, hi = INT_RANGES[t]
            return st.integers(lo, hi) | st.sampled_from([lo, hi])
        if tag == "s":
            chars = st.characters(blacklist_characters="\x00", blacklist_categories=("Cs",))
            return st.text(chars, max_size=kind[1] or 40)
        if tag == "m":
            td = self.defs[kind[1]]
            return st.fixed_dictionaries(
                {f.name: self.strategy(f.kind, depth + 1) for f in td.fields}
            )
        elem = self.strategy(kind[1], depth + 1)
        if tag == "a":
            return st.lists(elem, min_size=kind[2], max_size=kind[2])
        cap = 3 if kind[1][0] == "m" else 60
        cap = min(cap, kind[2]) if kind[2] else cap
        return st.lists(elem, max_size=max(0, cap - depth))

    def message_strategy(self, name: str) -> st.SearchStrategy[Any]:
        """Strategy for the value tree of a whole message type."""
        return self.strategy(("m", name))

    # -- builders
    def ours(self, name: str, tree: dict[str, Any]) -> Any:
        """Build our message from a value tree."""
        from fg_msgs_py import get_type

        td = self.defs[name]
        kwargs = {f.name: self._ours_value(f.kind, tree[f.name]) for f in td.fields}
        return get_type(name)(**kwargs)

    def _ours_value(self, kind: tuple[Any, ...], value: Any) -> Any:
        if kind[0] == "m":
            return self.ours(kind[1], value)
        if kind[0] in ("a", "q") and kind[1][0] == "m":
            return [self.ours(kind[1][1], v) for v in value]
        return value

    def rosbags(self, name: str, tree: dict[str, Any]) -> Any:
        """Build the rosbags message from a value tree."""
        td = self.defs[name]
        cls = self.ts.types[name]
        if td.empty:
            return cls(structure_needs_at_least_one_member=0)
        return cls(**{f.name: self._rb_value(f.kind, tree[f.name]) for f in td.fields})

    def _rb_value(self, kind: tuple[Any, ...], value: Any) -> Any:
        # rosbags models ``byte`` (IDL octet) as int8; we follow rosidl (0..255): same bits.
        tag = kind[0]
        if kind == ("p", "byte"):
            return value - 256 if value > 127 else value
        if tag in ("a", "q") and kind[1] == ("p", "byte"):
            value = [v - 256 if v > 127 else v for v in value]
        if tag == "m":
            return self.rosbags(kind[1], value)
        if tag in ("a", "q"):
            elem = kind[1]
            if elem[0] == "p":
                return np.array(value, dtype=NUMPY_DTYPES[elem[1]])
            if elem[0] == "m":
                return [self.rosbags(elem[1], v) for v in value]
            return list(value)
        return value

    # -- back to trees
    def tree_of_ours(self, name: str, msg: Any) -> dict[str, Any]:
        """Value tree of one of our messages."""
        td = self.defs[name]
        return {
            f.name: self._tree(f.kind, getattr(msg, f.name), self.tree_of_ours) for f in td.fields
        }

    def tree_of_rosbags(self, name: str, msg: Any) -> dict[str, Any]:
        """Value tree of a rosbags message (``byte`` values mapped back to 0..255)."""
        td = self.defs[name]
        out = {}
        for f in td.fields:
            value = self._tree(f.kind, getattr(msg, f.name), self.tree_of_rosbags)
            if f.kind == ("p", "byte"):
                value &= 0xFF
            elif f.kind[0] in ("a", "q") and f.kind[1] == ("p", "byte"):
                value = [v & 0xFF for v in value]
            out[f.name] = value
        return out

    def _tree(self, kind: tuple[Any, ...], value: Any, rec: Any) -> Any:
        tag = kind[0]
        if tag == "m":
            return rec(kind[1], value)
        if tag in ("a", "q"):
            if kind[1][0] == "m":
                return [rec(kind[1][1], v) for v in value]
            if kind[1][0] == "p":
                return [v.item() if hasattr(v, "item") else v for v in value]
            return list(value)
        if hasattr(value, "item"):
            return value.item()
        return value


def trees_equal(a: Any, b: Any) -> bool:
    """Structural equality where NaN equals NaN (compared bit-for-bit as float64)."""
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(trees_equal(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(trees_equal(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, float) or isinstance(b, float):
        if not (isinstance(a, float) and isinstance(b, float)):
            return False
        return (math.isnan(a) and math.isnan(b)) or a == b
    return type(a) is type(b) and a == b


@pytest.fixture(scope="session")
def gen() -> ModuleType:
    """The generator module (tools/gen_msgs.py)."""
    return load_gen()


@pytest.fixture(scope="session")
def defs(gen: ModuleType) -> dict[str, Any]:
    """Normalised definitions of every generated type."""
    return dict(gen.load_definitions())


@pytest.fixture(scope="session")
def wire(defs: dict[str, Any]) -> Wire:
    """Value-tree helpers with a Jazzy typestore (services registered)."""
    return Wire(defs, jazzy_typestore(defs))


@pytest.fixture(scope="session")
def trees_eq() -> Any:
    """The NaN-aware tree comparison."""
    return trees_equal
