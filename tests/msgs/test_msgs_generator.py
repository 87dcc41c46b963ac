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
