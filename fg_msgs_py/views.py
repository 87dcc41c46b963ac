"""Typed domain views: frozen dataclasses carried on the wire as ``std_msgs/Float64MultiArray``.

Where no common_interfaces type fits, the boards exchange small fixed records. A *view* is a
frozen dataclass deriving from :class:`View` whose fields are ``int``, ``float`` or fixed-length
tuples ``Annotated[tuple[float, ...], Size(n)]`` (or ``tuple[int, ...]``). Every view starts with
``stamp_ns: int`` (the sample time in integer nanoseconds of the ROS/sim clock).

Mapping onto ``std_msgs/Float64MultiArray`` (schema ``fg/<Name>/<version>``):

- ``layout.dim`` holds one ``MultiArrayDimension(label=<field name>, size=n, stride=n)`` per
  field, in declaration order (``n = 1`` for scalar fields);
- the first dim's label carries the schema: ``"fg/<Name>/<version>:<field>"``, e.g.
  ``"fg/ServoCommand/2:stamp_ns"``; a receiver checks the schema name, version, every label and
  size before decoding (:meth:`View.from_msg` raises :class:`ViewError` naming the mismatch);
- ``layout.data_offset = 0``; ``data`` is the concatenation of the fields as float64.

Integers are carried as float64 and must round-trip exactly: ``|value| <= 2**53`` is enforced
on construction and non-integral values are rejected on decoding. 2**53 ns is about 104 days,
so ``stamp_ns`` is a sim-clock or steady-clock time; Unix-epoch nanoseconds (~1.8e18) do not fit
and raise :class:`ViewError`.

Concrete views (units SI):

============== ======================================================================
view           fields (``data`` layout, 64-bit floats)
============== ======================================================================
ServoCommand   ``stamp_ns`` (1), ``mode`` (3, :class:`ServoMode` code per joint q1, q2, q4),
               ``q_des`` (3, rad), ``qd_des`` (3, rad/s), ``tau_ff`` (3, N·m), ``kv`` (3,
               N·m·s/rad, the velocity-loop gain of ``VELOCITY`` mode) — 16 values
Jr3Raw         ``stamp_ns`` (1), ``channels`` (6, raw JR3 A/D counts, Fx Fy Fz Mx My Mz
               order of the sensor's channels) — 7 values
MotorTorques   ``stamp_ns`` (1), ``tau`` (3, N·m, joints q1, q2, q4) — 4 values
FixelForces    ``stamp_ns`` (1), ``forces`` (3, N, one per fixel contact) — 4 values
MobileSensors  ``stamp_ns`` (1), ``theta``, ``omega``, ``alpha`` (3 each: the mobile arm's
               joint angles rad, velocities rad/s, accelerations rad/s²), ``pose``,
               ``velocity``, ``acceleration`` (3 each: the vehicle sensor's (x_v, y_v,
               θ_v) m, m, rad and derivatives) — 19 values
JointSetPoint  ``stamp_ns`` (1), ``q_des`` (3, rad, the mobile arm's θ1–θ3), ``kp``, ``kd``,
               ``ki`` (3 each, s⁻², s⁻¹, s⁻³), ``ddc`` (1: 0 off, 1 on) — 14 values
ContactState   ``stamp_ns`` (1), ``state`` (1, 0–5), ``confidence`` (1, 0–1), ``points``
               (4: x1, y1, x2, y2 of the contact points, m, world; NaN where there is none),
               ``normals`` (4: the contacts' unit normals into the object, NaN likewise)
               — 11 values
============== ======================================================================
"""

from __future__ import annotations

import dataclasses
import math
import typing
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Annotated, Any, ClassVar

from fg_nodes.core.modes import ServoMode

__all__ = [
    "MAX_EXACT_INT",
    "SCHEMA_PREFIX",
    "ContactState",
    "FixelForces",
    "JointSetPoint",
    "Jr3Raw",
    "MobileSensors",
    "MotorTorques",
    "ServoCommand",
    "ServoMode",
    "Size",
    "TipState",
    "View",
    "ViewError",
    "decode_view",
    "view_stamp_ns",
    "view_types",
]

SCHEMA_PREFIX = "fg"
"""Namespace of the view schemas: a schema id reads ``fg/<Name>/<version>``."""

MAX_EXACT_INT = 2**53
"""Largest integer magnitude carried exactly by a float64."""


class ViewError(ValueError):
    """A view value or a Float64MultiArray does not fit the view's schema."""


@dataclass(frozen=True)
class Size:
    """``Annotated`` marker declaring the fixed length of a tuple field."""

    n: int


@dataclass(frozen=True)
class _FieldSpec:
    name: str
    size: int  # 0: scalar (one value)
    elem: type  # int or float

    @property
    def count(self) -> int:
        return self.size or 1


_REGISTRY: dict[str, type[View]] = {}


class View:
    """Base class of the views; subclass as ``class X(View, schema="X", version=1)``.

    The subclass must also be decorated with ``@dataclass(frozen=True)`` and declare
    ``stamp_ns: int`` as its first field.
    """

    __fg_schema__: ClassVar[str] = ""
    __fg_version__: ClassVar[int] = 0
    __fg_spec__: ClassVar[tuple[_FieldSpec, ...] | None] = None

    def __init_subclass__(cls, *, schema: str, version: int, **kwargs: Any) -> None:
        """Register the subclass under ``fg/<schema>/<version>``."""
        super().__init_subclass__(**kwargs)
        if not schema or "/" in schema or ":" in schema:
            raise ViewError(f"view schema name {schema!r} must be non-empty without '/' or ':'")
        if not isinstance(version, int) or version < 1:
            raise ViewError(f"view {schema}: version must be an int >= 1, got {version!r}")
        cls.__fg_schema__ = schema
        cls.__fg_version__ = version
        cls.__fg_spec__ = None
        key = cls.schema_id()
        if key in _REGISTRY and _REGISTRY[key].__qualname__ != cls.__qualname__:
            raise ViewError(f"view schema {key} is already defined by {_REGISTRY[key]!r}")
        _REGISTRY[key] = cls

    @classmethod
    def schema_id(cls) -> str:
        """``fg/<Name>/<version>``."""
        return f"{SCHEMA_PREFIX}/{cls.__fg_schema__}/{cls.__fg_version__}"

    @classmethod
    def _spec(cls) -> tuple[_FieldSpec, ...]:
        spec = cls.__dict__.get("__fg_spec__")
        if spec is not None:
            return spec
        params = getattr(cls, "__dataclass_params__", None)
        if not dataclasses.is_dataclass(cls) or params is None or not params.frozen:
            raise ViewError(f"view {cls.__name__} must be a @dataclass(frozen=True)")
        hints = typing.get_type_hints(cls, include_extras=True)
        out = []
        for f in dataclasses.fields(cls):
            out.append(_field_spec(cls.__name__, f.name, hints[f.name]))
        if not out or out[0].name != "stamp_ns" or out[0].elem is not int or out[0].size:
            raise ViewError(f"view {cls.__name__} must declare 'stamp_ns: int' as its first field")
        result = tuple(out)
        cls.__fg_spec__ = result
        return result

    @classmethod
    def field_sizes(cls) -> dict[str, int]:
        """``{field: number of float64 values}`` in declaration order."""
        return {s.name: s.count for s in cls._spec()}

    @classmethod
    def labels(cls) -> list[str]:
        """The dim labels of the layout (the first one prefixed with the schema id)."""
        return list(cls._labels())

    @classmethod
    def _labels(cls) -> tuple[str, ...]:
        cached = cls.__dict__.get("__fg_labels__")
        if cached is not None:
            return cached
        names = [s.name for s in cls._spec()]
        names[0] = f"{cls.schema_id()}:{names[0]}"
        result = tuple(names)
        cls.__fg_labels__ = result  # type: ignore[attr-defined]
        return result

    @classmethod
    def _plan(cls) -> tuple[tuple[tuple[str, int, int, int, type], ...], int]:
        """``((field, start, end, size, elem), ...)`` over ``data`` and the value count."""
        cached = cls.__dict__.get("__fg_plan__")
        if cached is not None:
            return cached
        rows = []
        i = 0
        for s in cls._spec():
            rows.append((s.name, i, i + s.count, s.size, s.elem))
            i += s.count
        result = (tuple(rows), i)
        cls.__fg_plan__ = result  # type: ignore[attr-defined]
        return result

    @classmethod
    def _dims(cls) -> tuple[tuple[str, int], ...]:
        """``((label, size), ...)``: the layout every message of this view carries."""
        cached = cls.__dict__.get("__fg_dims__")
        if cached is not None:
            return cached
        result = tuple(
            (label, s.count) for label, s in zip(cls._labels(), cls._spec(), strict=True)
        )
        cls.__fg_dims__ = result  # type: ignore[attr-defined]
        return result

    def __post_init__(self) -> None:
        """Check and normalise the field values (tuples of the declared length, exact ints)."""
        owner = type(self).__name__
        for s in type(self)._spec():
            value = getattr(self, s.name)
            if s.elem is float and (
                type(value) is float
                if not s.size
                else type(value) is tuple
                and len(value) == s.size
                and all(type(v) is float for v in value)
            ):
                continue  # already normalised (what from_msg builds)
            object.__setattr__(self, s.name, _check_value(owner, s, value))

    def to_values(self) -> list[float]:
        """The concatenated float64 values, in field order."""
        out: list[float] = []
        for s in type(self)._spec():
            value = getattr(self, s.name)
            if s.size:
                out.extend(float(v) for v in value)
            else:
                out.append(float(value))
        return out

    def to_msg(self) -> Any:
        """Return the ``std_msgs/Float64MultiArray`` carrying this view."""
        dim_cls, layout_cls, array_cls = _array_classes()
        dims = [dim_cls(label=label, size=n, stride=n) for label, n in type(self)._dims()]
        layout = layout_cls(dim=dims, data_offset=0)
        return array_cls(layout=layout, data=self.to_values())

    @classmethod
    def check_msg(cls, msg: Any) -> None:
        """Raise :class:`ViewError` naming the first mismatch between ``msg`` and the schema."""
        try:
            layout = msg.layout
            dims = layout.dim
            offset = layout.data_offset
            data = msg.data
        except AttributeError as exc:
            raise ViewError(
                f"{cls.__name__}: expected a std_msgs/Float64MultiArray, got {msg!r}"
            ) from exc
        expected = cls._dims()
        if offset == 0 and len(dims) == len(expected) and len(data) == cls._plan()[1]:
            for dim, (label, n) in zip(dims, expected, strict=True):
                if dim.label != label or dim.size != n or dim.stride != n:
                    break
            else:
                return  # the layout every well-formed message carries
        cls._mismatch(list(dims), offset, data)

    @classmethod
    def _mismatch(cls, dims: list[Any], offset: Any, data: Any) -> None:
        """Raise :class:`ViewError` naming the first way the layout differs from the schema."""
        name = cls.__name__
        spec = cls._spec()
        labels = cls._labels()
        if dims and dims[0].label.partition(":")[0] != cls.schema_id():
            raise ViewError(
                f"{name}: schema {dims[0].label.partition(':')[0]!r} in the first dim label, "
                f"expected {cls.schema_id()!r}"
            )
        if len(dims) != len(spec):
            raise ViewError(f"{name}: layout has {len(dims)} dims, schema has {len(spec)}")
        for i, (dim, label, s) in enumerate(zip(dims, labels, spec, strict=True)):
            if dim.label != label:
                raise ViewError(f"{name}: dim {i} label {dim.label!r}, expected {label!r}")
            if dim.size != s.count or dim.stride != s.count:
                raise ViewError(
                    f"{name}: dim {i} ({s.name}) size/stride {dim.size}/{dim.stride}, "
                    f"expected {s.count}/{s.count}"
                )
        if offset != 0:
            raise ViewError(f"{name}: layout.data_offset is {offset}, expected 0")
        total = sum(s.count for s in spec)
        if len(data) != total:
            raise ViewError(f"{name}: data has {len(data)} values, schema has {total}")

    @classmethod
    def from_msg(cls, msg: Any) -> Any:
        """Decode a ``std_msgs/Float64MultiArray``; raises :class:`ViewError` on mismatch."""
        cls.check_msg(msg)
        data = msg.data
        if type(data) is not list:
            data = list(data)
        owner = cls.__name__
        kwargs: dict[str, Any] = {}
        for name, a, b, size, elem in cls._plan()[0]:
            if elem is int:
                chunk = [_exact_int(owner, name, v) for v in data[a:b]]
                kwargs[name] = tuple(chunk) if size else chunk[0]
            else:
                kwargs[name] = tuple(data[a:b]) if size else data[a]
        return cls(**kwargs)

    @classmethod
    def stamp_of(cls, msg: Any) -> int:
        """The ``stamp_ns`` of a message of this view, checked as :meth:`from_msg` checks it,
        without decoding the other fields."""
        cls.check_msg(msg)
        return _exact_int(cls.__name__, "stamp_ns", msg.data[0])


def _array_classes() -> tuple[Any, ...]:
    """MultiArrayDimension, MultiArrayLayout and Float64MultiArray of the active backend,
    looked up once per message rather than once per dimension."""
    from fg_msgs_py._backend import classes

    return classes(
        "std_msgs", "msg", "MultiArrayDimension", "MultiArrayLayout", "Float64MultiArray"
    )


def _field_spec(owner: str, name: str, hint: Any) -> _FieldSpec:
    size = 0
    if typing.get_origin(hint) is Annotated:
        base, *extras = typing.get_args(hint)
        sizes = [e for e in extras if isinstance(e, Size)]
        if len(sizes) != 1:
            raise ViewError(f"view {owner}.{name}: Annotated tuple needs exactly one Size(n)")
        size = sizes[0].n
        hint = base
    if hint in (int, float) and not size:
        return _FieldSpec(name, 0, hint)
    if typing.get_origin(hint) is tuple:
        args = typing.get_args(hint)
        if len(args) == 2 and args[1] is Ellipsis and args[0] in (int, float):
            if size < 1:
                raise ViewError(f"view {owner}.{name}: tuple field needs Annotated[..., Size(n)]")
            return _FieldSpec(name, size, args[0])
    raise ViewError(
        f"view {owner}.{name}: unsupported field type {hint!r} (int, float or "
        "Annotated[tuple[float, ...], Size(n)])"
    )


def _exact_int(owner: str, field: str, value: Any) -> int:
    if type(value) is int and -MAX_EXACT_INT <= value <= MAX_EXACT_INT:
        return value  # already exact (the common case, checked first for speed)
    if isinstance(value, bool) or not isinstance(value, int | float):
        if hasattr(value, "__index__"):
            value = int(value.__index__())
        else:
            raise ViewError(f"{owner}.{field}: expected int, got {type(value).__name__}")
    if isinstance(value, float):
        if not math.isfinite(value) or not value.is_integer():
            raise ViewError(f"{owner}.{field}: {value!r} is not an integer")
        value = int(value)
    if abs(value) > MAX_EXACT_INT:
        raise ViewError(f"{owner}.{field}: {value} exceeds 2**53, not exact in float64")
    return int(value)


def _float(owner: str, field: str, value: Any) -> float:
    if type(value) is float:
        return value
    if isinstance(value, bool | str | bytes) or not hasattr(value, "__float__"):
        raise ViewError(f"{owner}.{field}: expected float, got {type(value).__name__} {value!r}")
    return float(value)


def _check_value(owner: str, s: _FieldSpec, value: Any) -> Any:
    conv = _exact_int if s.elem is int else _float
    if not s.size:
        return conv(owner, s.name, value)
    if (
        type(value) is tuple
        and len(value) == s.size
        and s.elem is float
        and all(type(v) is float for v in value)
    ):
        return value  # already normalised (what from_msg builds)
    if isinstance(value, str | bytes) or not isinstance(value, Iterable):
        raise ViewError(f"{owner}.{s.name}: expected {s.size} values, got {value!r}")
    items = list(value)
    if len(items) != s.size:
        raise ViewError(f"{owner}.{s.name}: expected {s.size} values, got {len(items)}")
    return tuple(conv(owner, s.name, v) for v in items)


def view_types() -> dict[str, type[View]]:
    """All registered views by schema id (``fg/<Name>/<version>``)."""
    return dict(_REGISTRY)


def _view_class(msg: Any) -> type[View]:
    """The view a Float64MultiArray names in its first dim label."""
    try:
        first = msg.layout.dim[0].label
    except (AttributeError, IndexError) as exc:
        raise ViewError("not a view: the layout has no labelled first dim") from exc
    schema = first.partition(":")[0]
    cls = _REGISTRY.get(schema)
    if cls is None:
        raise ViewError(f"unknown view schema {schema!r}; known: {sorted(_REGISTRY)}")
    return cls


def decode_view(msg: Any) -> View:
    """Decode a Float64MultiArray into the view named by its first dim label."""
    result: View = _view_class(msg).from_msg(msg)
    return result


def view_stamp_ns(msg: Any) -> int:
    """The ``stamp_ns`` of the view a Float64MultiArray carries (its layout checked as
    :func:`decode_view` checks it; the other fields are not decoded)."""
    return _view_class(msg).stamp_of(msg)


Vec3 = Annotated[tuple[float, ...], Size(3)]

_SERVO_MODES: dict[int, ServoMode] = {int(m): m for m in ServoMode}


@dataclass(frozen=True)
class ServoCommand(View, schema="ServoCommand", version=2):
    """Sequencer → servo board command for joints (q1, q2, q4).

    ``mode``: :class:`ServoMode` code per joint; ``q_des`` rad; ``qd_des`` rad/s; ``tau_ff``
    feed-forward torque N·m; ``kv``: velocity-loop gain N·m·s/rad of a joint in ``VELOCITY``
    mode, τ = kv (qd_des − ω̂) + tau_ff (the sequencer owns it: G_v of eq. 24, K_v of eq. 66;
    ignored in the other modes); ``stamp_ns`` integer nanoseconds.
    """

    stamp_ns: int
    mode: Annotated[tuple[int, ...], Size(3)]
    q_des: Vec3
    qd_des: Vec3
    tau_ff: Vec3
    kv: Vec3 = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        """Validate the fields and that every mode is a :class:`ServoMode` code."""
        super().__post_init__()
        try:
            modes = tuple(_SERVO_MODES[m] for m in self.mode)
        except (KeyError, TypeError) as exc:
            raise ViewError(f"ServoCommand.mode: {self.mode} holds an unknown ServoMode") from exc
        object.__setattr__(self, "mode", modes)


@dataclass(frozen=True)
class Jr3Raw(View, schema="Jr3Raw", version=1):
    """Raw JR3 channels as read from the A/D (counts, in the sensor's channel order)."""

    stamp_ns: int
    channels: Annotated[tuple[float, ...], Size(6)]


@dataclass(frozen=True)
class MotorTorques(View, schema="MotorTorques", version=1):
    """Servo board → plant motor torques for joints (q1, q2, q4), N·m."""

    stamp_ns: int
    tau: Vec3


@dataclass(frozen=True)
class FixelForces(View, schema="FixelForces", version=1):
    """Contact forces resolved at the three fixels, N (one per fixel)."""

    stamp_ns: int
    forces: Vec3


@dataclass(frozen=True)
class MobileSensors(View, schema="MobileSensors", version=1):
    """Mobile plant → mobile servo board: one reading of the mobile robot's sensors — the
    arm's joints (angles, velocities, accelerations; rad, s) and the vehicle sensor (the
    vehicle's (x_v, y_v, θ_v) and its first two derivatives; m, rad, s, with the sensor's
    noise and resolution)."""

    stamp_ns: int
    theta: Vec3
    omega: Vec3
    alpha: Vec3
    pose: Vec3
    velocity: Vec3
    acceleration: Vec3


@dataclass(frozen=True)
class TipState(View, schema="TipState", version=1):
    """Mobile plant → whatever the tip holds: the tip's pose (x, y in m, φ in rad) and its
    rates in the robot's frame (the ground's, the vehicle's centre of gravity at rest at
    the origin)."""

    stamp_ns: int
    pose: Vec3
    velocity: Vec3


@dataclass(frozen=True)
class JointSetPoint(View, schema="JointSetPoint", version=1):
    """Mobile sequencer → mobile servo board: the joint set point θ1–θ3 (rad) and the servo
    law it is to be held with — the PID gains ``kp``, ``kd``, ``ki`` (s⁻², s⁻¹, s⁻³) and
    ``ddc`` (1: dynamic disturbance compensation on, 0: off). The sequencer owns the law:
    its tip-over guard predicts the motion under it."""

    stamp_ns: int
    q_des: Vec3
    kp: Vec3
    kd: Vec3
    ki: Vec3
    ddc: int


@dataclass(frozen=True)
class ContactState(View, schema="ContactState", version=1):
    """Contact estimator → anyone: the most likely contact state (0–5) of a held object at
    its insertion site, the estimator's confidence (0–1), the contact points (x1, y1, x2,
    y2 in m, world frame) and their unit normals into the object (NaN where there is no
    such contact)."""

    stamp_ns: int
    state: int
    confidence: float
    points: Annotated[tuple[float, ...], Size(4)]
    normals: Annotated[tuple[float, ...], Size(4)] = (math.nan,) * 4
