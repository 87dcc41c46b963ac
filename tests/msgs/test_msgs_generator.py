"""The generator: committed output up to date, and a wrong definition is caught on the wire."""

from __future__ import annotations

import copy
import importlib.util
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest
from rosbags.interfaces import Nodetype
from rosbags.typesys import Stores, get_typestore

PKG = Path(__file__).resolve().parents[2] / "fg_msgs_py"


def test_committed_modules_are_up_to_date(gen: ModuleType, tmp_path: Path) -> None:
    files = gen.generate(tmp_path)
    assert len(files) > 20
    stale = [str(rel) for rel, text in files.items() if (PKG / rel).read_text() != text]
    assert stale == []


def test_check_mode_reports_a_stale_file(gen: ModuleType, tmp_path: Path) -> None:
    gen.generate(tmp_path)
    assert gen.main(["--out", str(tmp_path), "--check"]) == 0
    target = tmp_path / "std_msgs" / "_msg.py"
    target.write_text(target.read_text() + "\n# edited\n")
    assert gen.main(["--out", str(tmp_path), "--check"]) == 1


def _load(path: Path, name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    try:
        spec.loader.exec_module(mod)
    finally:
        del sys.modules[name]
    return mod


def test_wrong_field_type_is_caught_by_the_byte_comparison(gen: ModuleType, tmp_path: Path) -> None:
    """Mutate geometry_msgs/Vector3.x from float64 to int32 and compare with rosbags' bytes."""
    ts = get_typestore(Stores.ROS2_JAZZY)
    fielddefs: dict[str, Any] = copy.deepcopy(dict(ts.fielddefs))
    _consts, fields = fielddefs["geometry_msgs/msg/Vector3"]
    assert fields[0] == ("x", (Nodetype.BASE, ("float64", 0)))
    fields[0] = ("x", (Nodetype.BASE, ("int32", 0)))
    gen.generate(tmp_path, fielddefs=fielddefs)
    mutated = _load(tmp_path / "geometry_msgs" / "_msg.py", "fg_mutated_geometry_msgs")
    good = ts.serialize_cdr(ts.types["geometry_msgs/msg/Vector3"](x=1.0, y=2.0, z=3.0),
                            "geometry_msgs/msg/Vector3")  # fmt: skip
    bad_msg = mutated.Vector3(x=1, y=2.0, z=3.0)
    b = bytearray(b"\x00\x01\x00\x00")
    mutated.Vector3._fg_ser(b, bad_msg)
    assert bytes(b) != bytes(good)
    # the int32 lands in 4 bytes + 4 padding where Jazzy has an 8-byte double
    assert bytes(b)[4:12] == bytes.fromhex("0100000000000000")
    decoded, _ = mutated.Vector3._fg_des(memoryview(bytes(good)), 4)
    assert decoded.x != 1
    # and the unmutated generator output matches
    from fg_msgs_py import serialize
    from fg_msgs_py.geometry_msgs import Vector3

    assert serialize(Vector3(x=1.0, y=2.0, z=3.0)) == bytes(good)


def test_unsupported_definitions_raise(gen: ModuleType) -> None:
    with pytest.raises(gen.GenError, match="wstring"):
        gen.typedef_from_fielddefs("a/msg/B", [], [("w", (Nodetype.BASE, ("wstring", 0)))])
    with pytest.raises(gen.GenError, match="separator"):
        gen.service_typedefs("a/srv/B", "bool x\n")
    with pytest.raises(gen.GenError, match="not in the Jazzy typestore"):
        fd = dict(get_typestore(Stores.ROS2_JAZZY).fielddefs)
        del fd["builtin_interfaces/msg/Time"]
        gen.load_definitions(fd)


def _base(t: str, bound: int = 0) -> Any:
    return (Nodetype.BASE, (t, bound))


SYNTHETIC = "fg_test/msg/Arrays"
SYNTHETIC_FIELDS = [
    ("flag", _base("bool")),
    ("f32", _base("float32")),
    ("short_name", _base("string", 5)),
    ("names", (Nodetype.ARRAY, (_base("string"), 2))),
    ("vecs", (Nodetype.ARRAY, ((Nodetype.NAME, "geometry_msgs/msg/Vector3"), 2))),
    ("flags", (Nodetype.ARRAY, (_base("bool"), 3))),
    ("f32s", (Nodetype.SEQUENCE, (_base("float32"), 0))),
    ("shorts", (Nodetype.ARRAY, (_base("int16"), 2))),
    ("octets", (Nodetype.SEQUENCE, (_base("uint8"), 0))),
    ("few", (Nodetype.SEQUENCE, (_base("float64"), 3))),
    ("i8s", (Nodetype.SEQUENCE, (_base("int8"), 0))),
    ("u64s", (Nodetype.SEQUENCE, (_base("uint64"), 0))),
    ("bools", (Nodetype.SEQUENCE, (_base("bool"), 0))),
    ("points", (Nodetype.SEQUENCE, ((Nodetype.NAME, "geometry_msgs/msg/Point"), 0))),
    ("tail", _base("uint16")),
]


def test_synthetic_type_exercises_every_layout_path(
    gen: ModuleType, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A type with fixed string/message/bool arrays, bounds, float32 and odd alignments."""
    import numpy as np

    from fg_msgs_py import _index

    ts = get_typestore(Stores.ROS2_JAZZY)
    fielddefs: dict[str, Any] = dict(ts.fielddefs)
    fielddefs[SYNTHETIC] = ([], SYNTHETIC_FIELDS)
    gen.generate(tmp_path, fielddefs=fielddefs, roots=(*gen.ROOT_TYPES, SYNTHETIC))
    tmp_index = _load(tmp_path / "_index.py", "fg_tmp_index")
    monkeypatch.setitem(_index.COMPUTED_HASHES, SYNTHETIC, tmp_index.COMPUTED_HASHES[SYNTHETIC])
    mod = _load(tmp_path / "fg_test" / "_msg.py", "fg_tmp_fg_test_msg")
    ts.register({SYNTHETIC: ([], SYNTHETIC_FIELDS)})
    from fg_msgs_py.geometry_msgs import Point, Vector3

    values: dict[str, Any] = {
        "flag": True,
        "f32": 0.5,
        "short_name": "abc",
        "names": ["x", "yz"],
        "flags": [True, False, True],
        "f32s": [1.25, -2.0],
        "shorts": [-32768, 32767],
        "octets": [0, 255, 7],
        "few": [1.0],
        "i8s": [-128, 127],
        "u64s": [2**64 - 1],
        "bools": [False, True],
        "tail": 65535,
    }
    ours = mod.Arrays(
        **values,
        vecs=[Vector3(x=1.0), Vector3(z=2.0)],
        points=[Point(y=3.0)],
    )
    numeric = {"flags": np.bool_, "f32s": np.float32, "shorts": np.int16, "octets": np.uint8,
               "few": np.float64, "i8s": np.int8, "u64s": np.uint64, "bools": np.bool_}  # fmt: skip
    rb_vals = {k: (np.array(v, dtype=numeric[k]) if k in numeric else v) for k, v in values.items()}
    V3, P = ts.types["geometry_msgs/msg/Vector3"], ts.types["geometry_msgs/msg/Point"]
    theirs = ts.types[SYNTHETIC](
        **rb_vals,
        vecs=[V3(x=1.0, y=0.0, z=0.0), V3(x=0.0, y=0.0, z=2.0)],
        points=[P(x=0.0, y=3.0, z=0.0)],
    )
    expected = bytes(ts.serialize_cdr(theirs, SYNTHETIC))
    from fg_msgs_py import deserialize, serialize

    data = serialize(ours)
    assert data == expected
    back = deserialize(expected, mod.Arrays)
    assert back == ours
    # empty variants too
    empty = mod.Arrays()
    assert empty.names == ["", ""] and len(empty.vecs) == 2
    assert empty.vecs[0] is not empty.vecs[1]
    rb_empty = ts.deserialize_cdr(serialize(empty), SYNTHETIC)
    assert list(rb_empty.names) == ["", ""]
    assert bytes(ts.serialize_cdr(rb_empty, SYNTHETIC)) == serialize(empty)
    with pytest.raises(ValueError, match="bound 5"):
        mod.Arrays(short_name="toolong")
    with pytest.raises(ValueError, match="at most 3"):
        mod.Arrays(few=[0.0] * 4)
    with pytest.raises(ValueError, match="float32 range"):
        mod.Arrays(f32s=[1e39])
