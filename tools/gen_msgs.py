"""Generate the pure-Python ROS 2 Jazzy wire types of ``fg_msgs_py`` (committed output).

Message field definitions (constants included) come from rosbags' Jazzy typestore
(``rosbags.typesys.get_typestore(Stores.ROS2_JAZZY).fielddefs``). Service definitions are not in
that typestore; the Jazzy ``.srv`` field lists are written below as data (:data:`SERVICES`). Each
service also gets its Jazzy ``<Service>_Event`` type (``service_msgs/ServiceEventInfo info``,
``<Service>_Request[<=1] request``, ``<Service>_Response[<=1] response``).

For every ROS package the generator writes:

- ``fg_msgs_py/<pkg>/_msg.py`` / ``_srv.py``: one class per type with validating properties and
  two specialised XCDR1 little-endian functions per type (serialize into a ``bytearray`` and
  deserialize from a ``memoryview``). Nested single messages are inlined; alignment is tracked
  at generation time so runs of primitives become a single precompiled ``struct.Struct`` call.
- ``fg_msgs_py/<pkg>/msg.py`` / ``srv.py``: the public modules; they resolve names lazily to the
  pure classes or, when :func:`fg_msgs_py.rosidl_enabled` is true, to the real rosidl classes.
- ``fg_msgs_py/<pkg>/__init__.py``: re-exports of both.
- ``fg_msgs_py/_index.py``: type registry and the per-type ``.msg`` text used by ``msgdef``.

Usage: ``python tools/gen_msgs.py [--out DIR] [--check]`` (``DIR`` defaults to the repository's
``fg_msgs_py`` directory; ``--check`` exits 1 if the committed files differ).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parent.parent

ROOT_TYPES: tuple[str, ...] = (
    "builtin_interfaces/msg/Time",
    "builtin_interfaces/msg/Duration",
    "std_msgs/msg/Header",
    "std_msgs/msg/String",
    "std_msgs/msg/Bool",
    "std_msgs/msg/Float64",
    "std_msgs/msg/Float64MultiArray",
    "std_msgs/msg/MultiArrayLayout",
    "std_msgs/msg/MultiArrayDimension",
    "std_msgs/msg/Empty",
    "sensor_msgs/msg/JointState",
    "sensor_msgs/msg/Imu",
    "geometry_msgs/msg/Wrench",
    "geometry_msgs/msg/WrenchStamped",
    "geometry_msgs/msg/Twist",
    "geometry_msgs/msg/TwistStamped",
    "geometry_msgs/msg/Vector3",
    "geometry_msgs/msg/Point",
    "geometry_msgs/msg/Quaternion",
    "geometry_msgs/msg/Pose",
    "geometry_msgs/msg/PoseStamped",
    "geometry_msgs/msg/Transform",
    "geometry_msgs/msg/TransformStamped",
    "trajectory_msgs/msg/JointTrajectory",
    "trajectory_msgs/msg/JointTrajectoryPoint",
    "tf2_msgs/msg/TFMessage",
    "rosgraph_msgs/msg/Clock",
    "diagnostic_msgs/msg/DiagnosticArray",
    "diagnostic_msgs/msg/DiagnosticStatus",
    "diagnostic_msgs/msg/KeyValue",
    "rcl_interfaces/msg/Parameter",
    "rcl_interfaces/msg/ParameterValue",
    "rcl_interfaces/msg/ParameterType",
    "rcl_interfaces/msg/ParameterDescriptor",
    "rcl_interfaces/msg/FloatingPointRange",
    "rcl_interfaces/msg/IntegerRange",
    "rcl_interfaces/msg/SetParametersResult",
    "rcl_interfaces/msg/ParameterEvent",
    "rcl_interfaces/msg/ListParametersResult",
    "rcl_interfaces/msg/Log",
    "rmw_dds_common/msg/Gid",
    "rmw_dds_common/msg/NodeEntitiesInfo",
    "rmw_dds_common/msg/ParticipantEntitiesInfo",
    "service_msgs/msg/ServiceEventInfo",
    "type_description_interfaces/msg/TypeDescription",
    "type_description_interfaces/msg/IndividualTypeDescription",
    "type_description_interfaces/msg/Field",
    "type_description_interfaces/msg/FieldType",
    "type_description_interfaces/msg/TypeSource",
    "type_description_interfaces/msg/KeyValue",
)

# The Jazzy .srv definitions (request --- response), as in ros2/rcl_interfaces and
# ros2/common_interfaces (jazzy). Type names without a package resolve to the service's package.
# Field defaults are not generated (GetTypeDescription's include_type_sources defaults to true
# in Jazzy; here a request builds with false unless set); they are not in the type hash.
SERVICES: dict[str, str] = {
    "rcl_interfaces/srv/DescribeParameters": """
string[] names
---
ParameterDescriptor[] descriptors
""",
    "rcl_interfaces/srv/GetParameterTypes": """
string[] names
---
uint8[] types
""",
    "rcl_interfaces/srv/GetParameters": """
string[] names
---
ParameterValue[] values
""",
    "rcl_interfaces/srv/ListParameters": """
uint64 DEPTH_RECURSIVE=0
string[] prefixes
uint64 depth
---
ListParametersResult result
""",
    "rcl_interfaces/srv/SetParameters": """
Parameter[] parameters
---
SetParametersResult[] results
""",
    "rcl_interfaces/srv/SetParametersAtomically": """
Parameter[] parameters
---
SetParametersResult result
""",
    "type_description_interfaces/srv/GetTypeDescription": """
string type_name
string type_hash
bool include_type_sources
---
bool successful
string failure_reason
TypeDescription type_description
TypeSource[] type_sources
KeyValue[] extra_information
""",
    "std_srvs/srv/Empty": """
---
""",
    "std_srvs/srv/SetBool": """
bool data
---
bool success
string message
""",
    "std_srvs/srv/Trigger": """
---
bool success
string message
""",
}

PRIMS: dict[str, tuple[str, int, str]] = {
    # ros type: (struct code, size, rosidl python type string)
    "bool": ("?", 1, "boolean"),
    "byte": ("B", 1, "octet"),
    "char": ("B", 1, "uint8"),
    "int8": ("b", 1, "int8"),
    "uint8": ("B", 1, "uint8"),
    "int16": ("h", 2, "int16"),
    "uint16": ("H", 2, "uint16"),
    "int32": ("i", 4, "int32"),
    "uint32": ("I", 4, "uint32"),
    "int64": ("q", 8, "int64"),
    "uint64": ("Q", 8, "uint64"),
    "float32": ("f", 4, "float"),
    "float64": ("d", 8, "double"),
}
ARRAY_CODES = {"bool": "B", "byte": "B", "char": "B", "int8": "b", "uint8": "B", "int16": "h",
               "uint16": "H", "int32": "i", "uint32": "I", "int64": "q", "uint64": "Q",
               "float64": "d"}  # fmt: skip

Kind = tuple[Any, ...]
"""Field kinds: ('p', prim) | ('s', bound) | ('m', type) | ('a', elem, n) | ('q', elem, bound)."""


class GenError(Exception):
    """A definition cannot be turned into code."""


@dataclass
class Field:
    """One message field: name and kind."""

    name: str
    kind: Kind


@dataclass
class TypeDef:
    """A message type in the generator's normalised form."""

    name: str
    constants: list[tuple[str, str, Any]] = field(default_factory=list)
    fields: list[Field] = field(default_factory=list)
    empty: bool = False  # no fields: one placeholder uint8 on the wire

    @property
    def pkg(self) -> str:
        """The ROS package."""
        return self.name.split("/")[0]

    @property
    def iface(self) -> str:
        """``msg`` or ``srv``."""
        return self.name.split("/")[1]

    @property
    def short(self) -> str:
        """The class name."""
        return self.name.split("/")[2]


# --------------------------------------------------------------------------- definitions


def _kind_from_rosbags(desc: Any) -> Kind:
    from rosbags.interfaces import Nodetype

    node, arg = desc
    if node == Nodetype.BASE:
        base, bound = arg
        if base == "string":
            return ("s", int(bound))
        if base in PRIMS:
            return ("p", base)
        raise GenError(f"unsupported base type {base!r}")
    if node == Nodetype.NAME:
        return ("m", arg)
    if node == Nodetype.ARRAY:
        sub, n = arg
        return ("a", _kind_from_rosbags(sub), int(n))
    if node == Nodetype.SEQUENCE:
        sub, bound = arg
        return ("q", _kind_from_rosbags(sub), int(bound))
    raise GenError(f"unsupported node type {node!r}")


def typedef_from_fielddefs(name: str, consts: Iterable[Any], fields: Iterable[Any]) -> TypeDef:
    """Normalise one rosbags fielddef entry ``(constants, fields)``."""
    td = TypeDef(name, [(c[0], c[1], c[2]) for c in consts])
    flist = list(fields)
    if len(flist) == 1 and flist[0][0] == "structure_needs_at_least_one_member":
        td.empty = True
        return td
    td.fields = [Field(n, _kind_from_rosbags(d)) for n, d in flist]
    return td


def _parse_type(text: str, pkg: str) -> Kind:
    if text.endswith("]"):
        base, _, rest = text[:-1].partition("[")
        elem = _parse_type(base, pkg)
        if rest == "":
            return ("q", elem, 0)
        if rest.startswith("<="):
            return ("q", elem, int(rest[2:]))
        return ("a", elem, int(rest))
    if text == "string":
        return ("s", 0)
    if text.startswith("string<="):
        return ("s", int(text[8:]))
    if text in PRIMS:
        return ("p", text)
    if "/" in text:
        p, _, t = text.partition("/")
        return ("m", f"{p}/msg/{t}")
    return ("m", f"{pkg}/msg/{text}")


def _parse_msg_text(name: str, text: str) -> TypeDef:
    pkg = name.split("/")[0]
    td = TypeDef(name)
    for raw in text.splitlines():
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        typ, rest = line.split(None, 1)
        if "=" in rest:
            cname, value = (s.strip() for s in rest.split("=", 1))
            cval: Any = (
                value
                if typ == "string"
                else (float(value) if typ.startswith("float") else int(value))
            )
            td.constants.append((cname, typ, cval))
        else:
            td.fields.append(Field(rest.strip(), _parse_type(typ, pkg)))
    td.empty = not td.fields
    return td


def service_typedefs(srv: str, text: str) -> list[TypeDef]:
    """Return the Request, Response and Event type definitions of one service."""
    req_text, sep, resp_text = text.partition("---")
    if not sep:
        raise GenError(f"{srv}: service text needs a '---' separator")
    req = _parse_msg_text(f"{srv}_Request", req_text)
    resp = _parse_msg_text(f"{srv}_Response", resp_text)
    event = TypeDef(
        f"{srv}_Event",
        fields=[
            Field("info", ("m", "service_msgs/msg/ServiceEventInfo")),
            Field("request", ("q", ("m", req.name), 1)),
            Field("response", ("q", ("m", resp.name), 1)),
        ],
    )
    return [req, resp, event]


def load_definitions(
    fielddefs: dict[str, Any] | None = None, roots: Iterable[str] = ROOT_TYPES
) -> dict[str, TypeDef]:
    """Return every type to generate (roots, their dependencies and the service types)."""
    if fielddefs is None:
        from rosbags.typesys import Stores, get_typestore

        fielddefs = dict(get_typestore(Stores.ROS2_JAZZY).fielddefs)
    out: dict[str, TypeDef] = {}
    for srv, text in SERVICES.items():
        for td in service_typedefs(srv, text):
            out[td.name] = td
    todo = list(roots)
    for td in list(out.values()):
        todo.extend(_deps(td))
    while todo:
        name = todo.pop()
        if name in out:
            continue
        if name not in fielddefs:
            raise GenError(f"type {name!r} is not in the Jazzy typestore")
        consts, fields = fielddefs[name]
        td = typedef_from_fielddefs(name, consts, fields)
        out[name] = td
        todo.extend(_deps(td))
    return dict(sorted(out.items()))


def _elem_msg(kind: Kind) -> str | None:
    if kind[0] == "m":
        return str(kind[1])
    if kind[0] in ("a", "q"):
        return _elem_msg(kind[1])
    return None


def _deps(td: TypeDef) -> list[str]:
    return [m for f in td.fields if (m := _elem_msg(f.kind)) is not None]


def to_rosbags_fielddefs(td: TypeDef) -> tuple[list[Any], list[Any]]:
    """Convert a normalised definition back to rosbags' ``(constants, fields)`` form."""
    from rosbags.interfaces import Nodetype

    def conv(kind: Kind) -> Any:
        if kind[0] == "p":
            return (Nodetype.BASE, (kind[1], 0))
        if kind[0] == "s":
            return (Nodetype.BASE, ("string", kind[1]))
        if kind[0] == "m":
            return (Nodetype.NAME, kind[1])
        if kind[0] == "a":
            return (Nodetype.ARRAY, (conv(kind[1]), kind[2]))
        return (Nodetype.SEQUENCE, (conv(kind[1]), kind[2]))

    fields = [(f.name, conv(f.kind)) for f in td.fields]
    if td.empty:
        fields = [("structure_needs_at_least_one_member", (Nodetype.BASE, ("uint8", 0)))]
    return ([list(c) for c in td.constants], fields)


# --------------------------------------------------------------------------- type strings


def _short_ref(name: str) -> str:
    pkg, _, t = name.split("/")
    return f"{pkg}/{t}"


def rosidl_type_string(kind: Kind) -> str:
    """The rosidl Python ``get_fields_and_field_types`` string of a kind."""
    if kind[0] == "p":
        return PRIMS[kind[1]][2]
    if kind[0] == "s":
        return f"string<{kind[1]}>" if kind[1] else "string"
    if kind[0] == "m":
        return _short_ref(kind[1])
    if kind[0] == "a":
        return f"{rosidl_type_string(kind[1])}[{kind[2]}]"
    inner = rosidl_type_string(kind[1])
    return f"sequence<{inner}, {kind[2]}>" if kind[2] else f"sequence<{inner}>"


def msg_type_string(kind: Kind, pkg: str) -> str:
    """The ``.msg`` spelling of a kind (same-package message types unqualified)."""
    if kind[0] == "p":
        return str(kind[1])
    if kind[0] == "s":
        return f"string<={kind[1]}" if kind[1] else "string"
    if kind[0] == "m":
        p, _, t = kind[1].split("/")
        return t if p == pkg else f"{p}/{t}"
    inner = msg_type_string(kind[1], pkg)
    if kind[0] == "a":
        return f"{inner}[{kind[2]}]"
    return f"{inner}[<={kind[2]}]" if kind[2] else f"{inner}[]"


def msg_text(td: TypeDef) -> str:
    """The comment-free ``.msg`` text of one type (constants first, then fields)."""
    lines = []
    for cname, ctype, cval in td.constants:
        lines.append(f"{ctype} {cname}={cval}")
    for f in td.fields:
        lines.append(f"{msg_type_string(f.kind, td.pkg)} {f.name}")
    return "".join(line + "\n" for line in lines)


# --------------------------------------------------------------------------- code generation


class StructPool:
    """Module-level precompiled ``struct.Struct`` objects, deduplicated by format."""

    def __init__(self) -> None:
        self.names: dict[str, str] = {}

    def get(self, fmt: str) -> str:
        """Return the module-level name of the Struct for ``fmt`` (little-endian)."""
        if fmt not in self.names:
            self.names[fmt] = f"_S{len(self.names)}"
        return self.names[fmt]

    def lines(self) -> list[str]:
        """The module-level definitions."""
        return [f"{n} = _Struct({'<' + fmt!r})" for fmt, n in self.names.items()]


class _Gen:
    """Shared state of the serializer/deserializer emitters: code lines and alignment."""

    def __init__(self, pool: StructPool, defs: dict[str, TypeDef], mods: dict[str, str]) -> None:
        self.pool = pool
        self.defs = defs
        self.mods = mods  # ros type -> python expression of its class/module prefix
        self.lines: list[str] = []
        self.indent = 1
        self.fmt = ""
        self.off = 0
        self.mod = 8
        self.ntmp = 0

    def tmp(self, prefix: str = "v") -> str:
        self.ntmp += 1
        return f"{prefix}{self.ntmp}"

    def emit(self, line: str) -> None:
        self.lines.append("    " * self.indent + line)

    def unknown(self) -> None:
        self.off, self.mod = 0, 1

    def static_pad(self, a: int) -> int | None:
        """Padding to alignment ``a`` if it is known at generation time, else None."""
        if a <= self.mod:
            return (-self.off) % a
        return None

    def advance(self, n: int) -> None:
        self.off = (self.off + n) % self.mod

    def after_count_then_elems(self, a: int, before: tuple[int, int]) -> None:
        """Alignment state after a sequence of elements of alignment ``a`` (maybe empty)."""
        off, mod = before  # state right after the uint32 count
        if a >= 8 and mod == 8 and off == 0:
            self.off, self.mod = 0, 8
        else:
            self.off, self.mod = 0, min(a, 4) if a > 1 else 1


class SerGen(_Gen):
    """Emits the body of ``_ser_<T>(b, m)``."""

    def __init__(self, *args: Any) -> None:
        super().__init__(*args)
        self.args: list[str] = []

    def align(self, a: int) -> None:
        if a == 1:
            return
        pad = self.static_pad(a)
        if pad is None:
            self.flush()
            self.emit(f"b += _Z[(4 - len(b)) & {a - 1}]")
            self.off, self.mod = 0, a
        elif pad:
            self.fmt += f"{pad}x"
            self.advance(pad)

    def flush(self) -> None:
        if self.fmt:
            name = self.pool.get(self.fmt)
            self.emit(f"b += {name}.pack({', '.join(self.args)})")
        self.fmt = ""
        self.args = []

    def prim(self, expr: str, t: str) -> None:
        code, size, _ = PRIMS[t]
        self.align(size)
        self.fmt += code
        self.args.append(expr)
        self.advance(size)

    def string(self, expr: str) -> None:
        e = self.tmp("e")
        self.emit(f"{e} = {expr}.encode()")
        self.align(4)
        self.fmt += "I"
        self.args.append(f"len({e}) + 1")
        self.flush()
        self.emit(f"b += {e}")
        self.emit("b += b'\\x00'")
        self.unknown()

    def message(self, expr: str, tname: str) -> None:
        td = self.defs[tname]
        if td.empty:
            self.prim("0", "uint8")
            return
        v = self.tmp()
        self.emit(f"{v} = {expr}")
        for f in td.fields:
            self.field(f"{v}._{f.name}", f.kind)

    def field(self, expr: str, kind: Kind) -> None:
        tag = kind[0]
        if tag == "p":
            self.prim(expr, kind[1])
        elif tag == "s":
            self.string(expr)
        elif tag == "m":
            self.message(expr, kind[1])
        elif tag == "a":
            self.array(expr, kind[1], kind[2])
        else:
            self.sequence(expr, kind[1])

    def array(self, expr: str, elem: Kind, n: int) -> None:
        if elem[0] == "p":
            code, size, _ = PRIMS[elem[1]]
            self.align(size)
            self.fmt += f"{n}{code}"
            self.args.append(f"*{expr}")
            self.advance(n * size)
            return
        v = self.tmp()
        self.emit(f"{v} = {expr}")
        self.emit(f"if len({v}) != {n}:")
        self.emit(f"    raise ValueError('fixed-size array needs {n} elements')")
        self.loop(v, elem)

    def sequence(self, expr: str, elem: Kind) -> None:
        v = self.tmp()
        self.emit(f"{v} = {expr}")
        self.align(4)
        self.fmt += "I"
        self.args.append(f"len({v})")
        self.advance(4)
        before = (self.off, self.mod)
        if elem[0] == "p":
            t = elem[1]
            _, size, _ = PRIMS[t]
            pad = self.static_pad(size)
            self.flush()
            if pad is None:
                self.emit(f"if {v}:")
                self.emit(f"    b += _Z[(4 - len(b)) & {size - 1}]")
            elif pad:
                self.emit(f"if {v}:")
                self.emit(f"    b += _Z[{pad}]")
            if t == "float32":
                self.emit(f"b += _pack('<%df' % len({v}), *{v})")
            else:
                self.emit(f"b += _array({ARRAY_CODES[t]!r}, {v})")
            self.after_count_then_elems(size, before)
            return
        self.flush()
        self.loop(v, elem)
        if elem[0] == "s":
            self.unknown()

    def loop(self, v: str, elem: Kind) -> None:
        self.flush()
        it = self.tmp("it")
        self.emit(f"for {it} in {v}:")
        self.indent += 1
        if elem[0] == "s":
            e = self.tmp("e")
            self.emit(f"{e} = {it}.encode()")
            self.emit("b += _Z[(4 - len(b)) & 3]")
            self.emit(f"b += _U32.pack(len({e}) + 1)")
            self.emit(f"b += {e}")
            self.emit("b += b'\\x00'")
        elif elem[0] == "m":
            self.emit(f"{self.mods[elem[1]]}_ser_{self.defs[elem[1]].short}(b, {it})")
        else:
            raise GenError(f"unsupported array element {elem!r}")
        self.indent -= 1
        self.unknown()


class DesGen(_Gen):
    """Emits the body of ``_des_<T>(d, p)``."""

    def __init__(self, *args: Any) -> None:
        super().__init__(*args)
        self.targets: list[tuple[str, int]] = []  # (variable, count) ; count 0: scalar
        self.deferred: list[str] = []
        self.nvals = 0

    def align(self, a: int) -> None:
        if a == 1:
            return
        pad = self.static_pad(a)
        if pad is None:
            self.flush()
            self.emit(f"p += (4 - p) & {a - 1}")
            self.off, self.mod = 0, a
        elif pad:
            self.fmt += f"{pad}x"
            self.advance(pad)

    def flush(self) -> None:
        if not self.fmt:
            return
        name = self.pool.get(self.fmt)
        if self.targets and all(c == 0 for _, c in self.targets):
            lhs = ", ".join(v for v, _ in self.targets)
            self.emit(f"{lhs}, = {name}.unpack_from(d, p)")
        elif self.targets:
            t = self.tmp("t")
            self.emit(f"{t} = {name}.unpack_from(d, p)")
            i = 0
            for v, c in self.targets:
                if c == 0:
                    self.emit(f"{v} = {t}[{i}]")
                    i += 1
                else:
                    self.emit(f"{v} = list({t}[{i}:{i + c}])")
                    i += c
        self.emit(f"p += {name}.size")
        self.fmt = ""
        self.targets = []

    def prim(self, t: str) -> str:
        code, size, _ = PRIMS[t]
        self.align(size)
        v = self.tmp("x")
        self.fmt += code
        self.targets.append((v, 0))
        self.advance(size)
        return v

    def string(self) -> str:
        self.align(4)
        n = self.tmp("n")
        self.fmt += "I"
        self.targets.append((n, 0))
        self.flush()
        s = self.tmp("s")
        self.emit(f"{s} = str(d[p:p + {n} - 1], 'utf-8')")
        self.emit(f"p += {n}")
        self.unknown()
        return s

    def message(self, tname: str, top: bool = False) -> str:
        td = self.defs[tname]
        if td.empty:
            self.fmt += "x"
            self.advance(1)
            o = self.tmp("o")
            self.deferred.append(f"{o} = _new({self.mods[tname]}{td.short})")
            return o
        vals = [(f.name, self.field(f.kind)) for f in td.fields]
        o = self.tmp("o")
        self.deferred.append(f"{o} = _new({self.mods[tname]}{td.short})")
        for fname, v in vals:
            self.deferred.append(f"{o}._{fname} = {v}")
        return o

    def field(self, kind: Kind) -> str:
        tag = kind[0]
        if tag == "p":
            return self.prim(kind[1])
        if tag == "s":
            return self.string()
        if tag == "m":
            return self.message(kind[1])
        if tag == "a":
            return self.array(kind[1], kind[2])
        return self.sequence(kind[1])

    def array(self, elem: Kind, n: int) -> str:
        if elem[0] == "p":
            code, size, _ = PRIMS[elem[1]]
            self.align(size)
            v = self.tmp("x")
            self.fmt += f"{n}{code}"
            self.targets.append((v, n))
            self.advance(n * size)
            return v
        self.flush()
        return self.loop(str(n), elem)

    def sequence(self, elem: Kind) -> str:
        self.align(4)
        n = self.tmp("n")
        self.fmt += "I"
        self.targets.append((n, 0))
        self.advance(4)
        before = (self.off, self.mod)
        self.flush()
        if elem[0] == "p":
            t = elem[1]
            code, size, _ = PRIMS[t]
            pad = self.static_pad(size)
            if pad is None:
                self.emit(f"if {n}:")
                self.emit(f"    p += (4 - p) & {size - 1}")
            elif pad:
                self.emit(f"if {n}:")
                self.emit(f"    p += {pad}")
            v = self.tmp("q")
            if t == "bool":
                self.emit(f"{v} = [x != 0 for x in d[p:p + {n}]]")
            elif t in ("uint8", "byte", "char"):
                self.emit(f"{v} = list(d[p:p + {n}])")
            else:
                self.emit(f"{v} = d[p:p + {size} * {n}].cast({code!r}).tolist()")
            self.emit(f"p += {size} * {n}" if size > 1 else f"p += {n}")
            self.after_count_then_elems(size, before)
            return v
        v = self.loop(n, elem)
        if elem[0] == "s":
            self.unknown()
        return v

    def loop(self, count: str, elem: Kind) -> str:
        v = self.tmp("q")
        self.emit(f"{v} = []")
        self.emit(f"for _ in range({count}):")
        self.indent += 1
        if elem[0] == "s":
            k = self.tmp("k")
            self.emit("p += (4 - p) & 3")
            self.emit(f"{k}, = _U32.unpack_from(d, p)")
            self.emit(f"{v}.append(str(d[p + 4:p + 3 + {k}], 'utf-8'))")
            self.emit(f"p += 4 + {k}")
        elif elem[0] == "m":
            o = self.tmp("o")
            self.emit(f"{o}, p = {self.mods[elem[1]]}_des_{self.defs[elem[1]].short}(d, p)")
            self.emit(f"{v}.append({o})")
        else:
            raise GenError(f"unsupported array element {elem!r}")
        self.indent -= 1
        self.unknown()
        return v


def _py_value_type(kind: Kind, mods: dict[str, str], defs: dict[str, TypeDef]) -> str:
    tag = kind[0]
    if tag == "p":
        t = kind[1]
        return "bool" if t == "bool" else "float" if t.startswith("float") else "int"
    if tag == "s":
        return "str"
    if tag == "m":
        return f"{mods[kind[1]]}{defs[kind[1]].short}"
    return f"list[{_py_value_type(kind[1], mods, defs)}]"


def _py_input_type(kind: Kind, mods: dict[str, str], defs: dict[str, TypeDef]) -> str:
    if kind[0] in ("a", "q"):
        inner = _py_value_type(kind[1], mods, defs)
        extra = " | bytes" if kind[1] == ("p", "byte") else ""
        return f"Iterable[{inner}]{extra}"
    if kind == ("p", "float64") or kind == ("p", "float32"):
        return "float"
    return _py_value_type(kind, mods, defs)


def _default_expr(kind: Kind, mods: dict[str, str], defs: dict[str, TypeDef]) -> str:
    tag = kind[0]
    if tag == "p":
        t = kind[1]
        return "False" if t == "bool" else "0.0" if t.startswith("float") else "0"
    if tag == "s":
        return "''"
    if tag == "m":
        return f"{mods[kind[1]]}{defs[kind[1]].short}()"
    if tag == "q":
        return "[]"
    elem, n = kind[1], kind[2]
    if elem[0] == "m":
        return f"[{_default_expr(elem, mods, defs)} for _ in range({n})]"
    return f"[{_default_expr(elem, mods, defs)}] * {n}"


def _validator(kind: Kind, val: str, mods: dict[str, str], defs: dict[str, TypeDef],
               fname: str, owner: str) -> str:  # fmt: skip
    tag = kind[0]
    own = repr(owner)
    if tag == "p":
        t = kind[1]
        if t == "bool":
            return f"_rt.v_bool({val}, {own}, {fname!r})"
        if t.startswith("float"):
            return f"_rt.v_float({val}, {t!r}, {own}, {fname!r})"
        return f"_rt.v_int({val}, {t!r}, {own}, {fname!r})"
    if tag == "s":
        return f"_rt.v_str({val}, {kind[1]}, {own}, {fname!r})"
    if tag == "m":
        return f"_rt.v_msg({val}, {mods[kind[1]]}{defs[kind[1]].short}, {own}, {fname!r})"
    elem = kind[1]
    fixed, bound = (kind[2], 0) if tag == "a" else (0, kind[2])
    if elem[0] == "p":
        return f"_rt.v_prim_seq({val}, {elem[1]!r}, {fixed}, {bound}, {own}, {fname!r})"
    if elem[0] == "s":
        return f"_rt.v_str_seq({val}, {fixed}, {bound}, {elem[1]}, {own}, {fname!r})"
    cls = f"{mods[elem[1]]}{defs[elem[1]].short}"
    return f"_rt.v_msg_seq({val}, {cls}, {fixed}, {bound}, {own}, {fname!r})"


HEADER = "# Generated by tools/gen_msgs.py from the ROS 2 Jazzy definitions. Do not edit.\n"


def _module_prefixes(
    defs: dict[str, TypeDef], pkg: str, iface: str
) -> tuple[dict[str, str], list[str]]:
    mods: dict[str, str] = {}
    imports: set[str] = set()
    for name, td in defs.items():
        if td.pkg == pkg and td.iface == iface:
            mods[name] = ""
        else:
            alias = f"_{td.pkg}_{td.iface}"
            mods[name] = f"{alias}."
    used: set[str] = set()
    for td in defs.values():
        if td.pkg == pkg and td.iface == iface:
            for dep in _deps(td):
                used.update(_closure(dep, defs))
    for name in sorted(used):
        td = defs[name]
        if not (td.pkg == pkg and td.iface == iface):
            imports.add(f"from fg_msgs_py.{td.pkg} import _{td.iface} as _{td.pkg}_{td.iface}")
    return mods, sorted(imports)


def _closure(name: str, defs: dict[str, TypeDef]) -> set[str]:
    out = {name}
    for d in _deps(defs[name]):
        out |= _closure(d, defs)
    return out


def _gen_class(td: TypeDef, defs: dict[str, TypeDef], mods: dict[str, str],
               pool: StructPool) -> list[str]:  # fmt: skip
    L: list[str] = []
    a = L.append
    a("")
    a("")
    a(f"class {td.short}(_rt.Message):")
    doc = f'    """{td.name} (ROS 2 Jazzy).'
    a(doc)
    a("")
    a("    Fields (``.msg`` spelling):")
    a("")
    if td.fields:
        for f in td.fields:
            a(f"    - ``{f.name}``: ``{msg_type_string(f.kind, td.pkg)}``")
    else:
        a("    - (none; one placeholder byte on the wire)")
    a("")
    a("    Units are those documented by the ROS interface (SI: m, rad, N, N·m, s).")
    a('    """')
    a("")
    slots = ", ".join(f"'_{f.name}'" for f in td.fields)
    a(f"    __slots__ = ({slots}{',' if len(td.fields) == 1 else ''})")
    a(f"    __ros_type__: ClassVar[str] = {td.name!r}")
    dds = f"{td.pkg}::{td.iface}::dds_::{td.short}_"
    a(f"    __dds_type__: ClassVar[str] = {dds!r}")
    a(f"    __type_hash__: ClassVar[str] = _rt.type_hash({td.name!r})")
    names = ", ".join(repr(f.name) for f in td.fields)
    a(f"    _FG_FIELDS: ClassVar[tuple[str, ...]] = ({names}{',' if len(td.fields) == 1 else ''})")
    a("    _FG_FIELD_TYPES: ClassVar[dict[str, str]] = {")
    for f in td.fields:
        a(f"        {f.name!r}: {rosidl_type_string(f.kind)!r},")
    a("    }")
    for cname, ctype, cval in td.constants:
        pyt = (
            "str"
            if ctype == "string"
            else "float"
            if ctype.startswith("float")
            else ("bool" if ctype == "bool" else "int")
        )
        a(f"    {cname}: ClassVar[{pyt}] = {cval!r}")
    a("")
    # __init__
    if td.fields:
        params = []
        for f in td.fields:
            params.append(f"        {f.name}: {_py_input_type(f.kind, mods, defs)} | None = None,")
        a("    def __init__(")
        a("        self,")
        a("        *,")
        L.extend(params)
        a("    ) -> None:")
        a('        """Build the message; omitted fields take the ROS defaults (zero, empty)."""')
        for f in td.fields:
            dflt = _default_expr(f.kind, mods, defs)
            val = _validator(f.kind, f.name, mods, defs, f.name, td.name)
            a(f"        self._{f.name} = {dflt} if {f.name} is None else {val}")
    else:
        a("    def __init__(self) -> None:")
        a('        """Build the (field-less) message."""')
    # properties
    for f in td.fields:
        vt = _py_value_type(f.kind, mods, defs)
        it = _py_input_type(f.kind, mods, defs)
        a("")
        a("    @property")
        a(f"    def {f.name}(self) -> {vt}:")
        a(f'        """Field ``{f.name}`` (``{msg_type_string(f.kind, td.pkg)}``)."""')
        a(f"        return self._{f.name}")
        a("")
        a(f"    @{f.name}.setter")
        a(f"    def {f.name}(self, value: {it}) -> None:")
        a(f"        self._{f.name} = {_validator(f.kind, 'value', mods, defs, f.name, td.name)}")
    return L


def _gen_ser(td: TypeDef, defs: dict[str, TypeDef], mods: dict[str, str], pool: StructPool,
             top: bool) -> list[str]:  # fmt: skip
    g = SerGen(pool, defs, mods)
    if not top:
        g.unknown()
    suffix = "_top" if top else ""
    g.lines.append("")
    g.lines.append("")
    g.lines.append(f"def _ser{suffix}_{td.short}(b: bytearray, m: {td.short}) -> None:")
    if td.empty:
        g.prim("0", "uint8")
    else:
        for f in td.fields:
            g.field(f"m._{f.name}", f.kind)
    g.flush()
    return g.lines


def _gen_des(td: TypeDef, defs: dict[str, TypeDef], mods: dict[str, str], pool: StructPool,
             top: bool) -> list[str]:  # fmt: skip
    g = DesGen(pool, defs, mods)
    if not top:
        g.unknown()
    suffix = "_top" if top else ""
    g.lines.append("")
    g.lines.append("")
    g.lines.append(f"def _des{suffix}_{td.short}(d: memoryview, p: int) -> tuple[{td.short}, int]:")
    o = g.message(td.name)
    g.flush()
    for line in g.deferred:
        g.emit(line)
    g.emit(f"return {o}, p")
    return g.lines


def gen_impl_module(pkg: str, iface: str, defs: dict[str, TypeDef]) -> str:
    """Source of ``fg_msgs_py/<pkg>/_<iface>.py``."""
    mine = [td for td in defs.values() if td.pkg == pkg and td.iface == iface]
    mods, imports = _module_prefixes(defs, pkg, iface)
    pool = StructPool()
    body: list[str] = []
    for td in mine:
        body.extend(_gen_class(td, defs, mods, pool))
    for td in mine:
        body.extend(_gen_ser(td, defs, mods, pool, top=False))
        body.extend(_gen_ser(td, defs, mods, pool, top=True))
        body.extend(_gen_des(td, defs, mods, pool, top=False))
        body.extend(_gen_des(td, defs, mods, pool, top=True))
    services = [s for s in SERVICES if s.startswith(f"{pkg}/{iface}/")] if iface == "srv" else []
    for srv in services:
        short = srv.split("/")[2]
        body.extend(
            [
                "",
                "",
                f"class {short}(_rt.Service):",
                f'    """{srv} (ROS 2 Jazzy): ``{short}.Request`` / ``{short}.Response``."""',
                "",
                "    __slots__ = ()",
                f"    __ros_type__: ClassVar[str] = {srv!r}",
                f"    __type_hash__: ClassVar[str] = _rt.type_hash({srv!r})",
                f"    Request = {short}_Request",
                f"    Response = {short}_Response",
                f"    Event = {short}_Event",
            ]
        )
    tail = ["", ""]
    for td in mine:
        tail.append(f"{td.short}._fg_ser = _ser_top_{td.short}")
        tail.append(f"{td.short}._fg_des = _des_top_{td.short}")
    names = [td.short for td in mine] + [s.split("/")[2] for s in services]
    head = [
        HEADER.rstrip("\n"),
        f'"""Pure-Python {pkg} {iface} classes (ROS 2 Jazzy) with specialised XCDR1 code."""',
        "",
        "# ruff: noqa",
        "# fmt: off",
        "from __future__ import annotations",
        "",
        "from collections.abc import Iterable",
        "from struct import Struct as _Struct",
        "from struct import pack as _pack",
        "from typing import ClassVar",
        "",
        "from fg_msgs_py import _runtime as _rt",
        "from fg_msgs_py._runtime import ZEROS as _Z",
        *imports,
        "",
        "_array = __import__('array').array",
        "_new = object.__new__",
        "_U32 = _Struct('<I')",
        "__all__ = [" + ", ".join(repr(n) for n in names) + "]",
    ]
    structs = pool.lines()
    return "\n".join([*head, *structs, *body, *tail]) + "\n"


def dq(text: str) -> str:
    """A double-quoted Python literal of a plain identifier-like string."""
    return '"' + text + '"'


def gen_public_module(pkg: str, iface: str, names: list[str]) -> str:
    """Source of ``fg_msgs_py/<pkg>/<iface>.py`` (lazy selection of the backend)."""
    lines = [
        HEADER.rstrip("\n"),
        f'"""{pkg} {iface} types: the rosidl classes under rclpy, else fg_msgs_py\'s own."""',
        "",
        "from __future__ import annotations",
        "",
        "from typing import TYPE_CHECKING, Any",
        "",
        "from fg_msgs_py._backend import resolve as _resolve",
        "",
        "if TYPE_CHECKING:",
    ]
    for n in sorted(names, key=str.lower):
        lines.append(_type_checking_import(pkg, iface, n))
    lines += ["", "__all__ = [", *(f"    {dq(n)}," for n in sorted(names)), "]"]
    lines += [
        "",
        "",
        "def __getattr__(name: str) -> Any:",
        '    """Resolve a type name lazily (rosidl class when rosidl is enabled)."""',
        f"    return _resolve({dq(pkg)}, {dq(iface)}, name, __all__)",
        "",
        "",
        "def __dir__() -> list[str]:",
        '    """List the provided type names."""',
        "    return list(__all__)",
    ]
    return "\n".join(lines) + "\n"


def gen_package_init(pkg: str, ifaces: dict[str, list[str]]) -> str:
    """Source of ``fg_msgs_py/<pkg>/__init__.py``."""
    allnames = [n for names in ifaces.values() for n in names]
    lines = [
        HEADER.rstrip("\n"),
        f'"""ROS 2 Jazzy {pkg} types (messages and services)."""',
        "",
        "from __future__ import annotations",
        "",
        "from typing import TYPE_CHECKING, Any",
        "",
        "from fg_msgs_py._backend import resolve as _resolve",
        "",
        "if TYPE_CHECKING:",
    ]
    for iface, names in ifaces.items():
        for n in sorted(names, key=str.lower):
            lines.append(_type_checking_import(pkg, iface, n))
    lines += ["", "__all__ = [", *(f"    {dq(n)}," for n in sorted(allnames)), "]"]
    lines += ["_IFACE = {", *(f"    {dq(n)}: {dq(i)}," for i, ns in ifaces.items() for n in ns)]
    lines += [
        "}",
        "",
        "",
        "def __getattr__(name: str) -> Any:",
        '    """Resolve a type name lazily (rosidl class when rosidl is enabled)."""',
        "    iface = _IFACE.get(name)",
        "    if iface is None:",
        '        if name in ("msg", "srv"):',
        "            import importlib",
        "",
        '            return importlib.import_module(f"{__name__}.{name}")',
        '        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")',
        f"    return _resolve({dq(pkg)}, iface, name, __all__)",
        "",
        "",
        "def __dir__() -> list[str]:",
        '    """List the provided type names."""',
        "    return list(__all__)",
    ]
    return "\n".join(lines) + "\n"


def gen_index(defs: dict[str, TypeDef]) -> str:
    """Source of ``fg_msgs_py/_index.py``."""
    lines = [
        HEADER.rstrip("\n"),
        '"""Registry of the generated types: module per type and comment-free ``.msg`` text."""',
        "",
        "# ruff: noqa: E501",
        "# fmt: off",
        "",
        "# ros type -> (module of the pure class, class name)",
        "TYPES: dict[str, tuple[str, str]] = {",
    ]
    for name, td in defs.items():
        lines.append(f"    {name!r}: ('fg_msgs_py.{td.pkg}._{td.iface}', {td.short!r}),")
    for srv in SERVICES:
        pkg, iface, short = srv.split("/")
        lines.append(f"    {srv!r}: ('fg_msgs_py.{pkg}._{iface}', {short!r}),")
    lines.append("}")
    lines.append("")
    lines.append("SERVICES: frozenset[str] = frozenset({")
    for srv in SERVICES:
        lines.append(f"    {srv!r},")
    lines.append("})")
    lines.append("")
    lines.append("# ros type -> its own .msg text (no comments; same-package types unqualified)")
    lines.append("TEXT: dict[str, str] = {")
    for name, td in defs.items():
        lines.append(f"    {name!r}: {msg_text(td)!r},")
    lines.append("}")
    lines.append("")
    lines.append("# ros type -> the message types its fields use (pkg/msg/Name), in field order")
    lines.append("DEPS: dict[str, tuple[str, ...]] = {")
    for name, td in defs.items():
        deps = list(dict.fromkeys(_deps(td)))
        lines.append(f"    {name!r}: ({''.join(repr(d) + ', ' for d in deps)}),")
    lines.append("}")
    lines.append("")
    lines.append("# RIHS01 hashes of types missing from data/jazzy_type_hashes.json, computed with")
    lines.append("# rosbags' hash_rihs01 (exact for types without char fields)")
    lines.append("COMPUTED_HASHES: dict[str, str] = {")
    for name, value in computed_hashes(defs).items():
        lines.append(f"    {name!r}: {value!r},")
    lines.append("}")
    return "\n".join(lines) + "\n"


def _has_char(name: str, defs: dict[str, TypeDef]) -> bool:
    for dep in _closure(name, defs):
        for f in defs[dep].fields:
            kind = f.kind
            while kind[0] in ("a", "q"):
                kind = kind[1]
            if kind == ("p", "char"):
                return True
    return False


def _type_checking_import(pkg: str, iface: str, name: str) -> str:
    """One re-export line of an ``if TYPE_CHECKING:`` block, wrapped as ruff formats it."""
    line = f"    from fg_msgs_py.{pkg}._{iface} import {name} as {name}"
    if len(line) <= 100:
        return line
    return f"    from fg_msgs_py.{pkg}._{iface} import (\n        {name} as {name},\n    )"


def computed_hashes(defs: dict[str, TypeDef]) -> dict[str, str]:
    """Hashes for generated types that the Jazzy hash table does not list."""
    import json

    from rosbags.typesys import Stores, get_typestore

    known = json.loads((REPO / "fg_msgs_py" / "data" / "jazzy_type_hashes.json").read_text())
    missing = [n for n in defs if n not in known]
    if not missing:
        return {}
    ts = get_typestore(Stores.ROS2_JAZZY)
    ts.register({n: to_rosbags_fielddefs(td) for n, td in defs.items() if n not in ts.fielddefs})
    out = {}
    for name in missing:
        if _has_char(name, defs):
            raise GenError(f"{name}: no Jazzy hash listed and rosbags cannot hash char fields")
        out[name] = ts.hash_rihs01(name)
    return out


def generate(
    out_dir: Path, fielddefs: dict[str, Any] | None = None, roots: Iterable[str] = ROOT_TYPES
) -> dict[Path, str]:
    """Generate every file into ``out_dir`` (the ``fg_msgs_py`` directory); return their texts."""
    defs = load_definitions(fielddefs, roots)
    files: dict[Path, str] = {}
    pkgs: dict[str, dict[str, list[str]]] = {}
    for td in defs.values():
        names = pkgs.setdefault(td.pkg, {}).setdefault(td.iface, [])
        if td.iface == "msg":
            names.append(td.short)
    for srv in SERVICES:
        pkg, iface, short = srv.split("/")
        pkgs[pkg][iface].append(short)
    for pkg, ifaces in sorted(pkgs.items()):
        ifaces = dict(sorted(ifaces.items()))
        for iface, names in ifaces.items():
            files[Path(pkg) / f"_{iface}.py"] = gen_impl_module(pkg, iface, defs)
            files[Path(pkg) / f"{iface}.py"] = gen_public_module(pkg, iface, names)
        files[Path(pkg) / "__init__.py"] = gen_package_init(pkg, ifaces)
    files[Path("_index.py")] = gen_index(defs)
    for rel, text in files.items():
        path = out_dir / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return files


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point; returns the process exit code."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=REPO / "fg_msgs_py")
    ap.add_argument("--check", action="store_true", help="only compare with the files in --out")
    ns = ap.parse_args(argv)
    if ns.check:
        import tempfile

        with tempfile.TemporaryDirectory() as tmp:
            files = generate(Path(tmp))
        stale = [
            str(rel)
            for rel, text in files.items()
            if not (ns.out / rel).exists() or (ns.out / rel).read_text() != text
        ]
        if stale:
            print("out of date: " + ", ".join(stale), file=sys.stderr)
            return 1
        return 0
    generate(ns.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
