"""One parameter schema per board: name, type, default, units, description, validation.

A schema is YAML (``configs/schema/<board>.yaml``)::

    sequencer:
      g_v:
        type: double_array        # bool | integer | double | string | *_array
        default: [126.0, 126.0, 6.0]
        units: N·m·s/rad
        description: accommodation velocity gain G_v per joint (q1, q2, q4)
        min: 0.0                  # optional, each element for arrays
        max: 1.0e4                # optional
        length: 3                 # optional, arrays only
        choices: [nac, accommodation]   # optional, strings only
        read_only: false          # optional
        scalar: true              # optional, double_array only: one double is accepted
                                  # too (dynamic typing; the board says what it means)

``declare_schema(node, schema)`` declares every parameter with a descriptor
carrying the description, units and range, and registers an on-set callback
that rejects, with a reason naming the parameter, a wrong length, a value
outside the range, a non-finite double or a string not among the choices.
Cross-parameter checks are the board's: its typed model (``fg_nodes.params``,
declared with :func:`fg_nodes.params.declare_params`) validates a set whole.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from fg_nodes.runtime.parameters import ParameterError, ParameterType, normalize_value

_TYPES: dict[str, ParameterType] = {
    "bool": ParameterType.BOOL,
    "integer": ParameterType.INTEGER,
    "double": ParameterType.DOUBLE,
    "string": ParameterType.STRING,
    "bool_array": ParameterType.BOOL_ARRAY,
    "integer_array": ParameterType.INTEGER_ARRAY,
    "double_array": ParameterType.DOUBLE_ARRAY,
    "string_array": ParameterType.STRING_ARRAY,
}


class SchemaError(ParameterError):
    """A malformed schema file or entry."""


@dataclass(frozen=True)
class ParamSpec:
    """One parameter of a board's schema (see the module docstring for the YAML form)."""

    name: str
    type: ParameterType
    default: Any
    units: str = ""
    description: str = ""
    min: float | None = None
    max: float | None = None
    length: int | None = None
    choices: tuple[str, ...] = ()
    read_only: bool = False
    scalar: bool = False

    def check(self, value: Any) -> str:
        """Return "" if ``value`` is acceptable, else the reason (naming the parameter)."""
        value = normalize_value(value)
        is_array = isinstance(value, list)
        if self.scalar and not (
            isinstance(value, float)
            or (isinstance(value, list) and all(isinstance(v, float) for v in value))
        ):
            # dynamic typing: the declared type no longer guards the values, so check here
            return (
                f"{self.name}: expected a double or {self.length or 'an array of'} doubles,"
                f" got {type(value).__name__} {value!r}"
            )
        if self.length is not None and is_array and len(value) != self.length:
            return f"{self.name}: expected {self.length} values, got {len(value)}"
        items = value if is_array else [value]
        for i, v in enumerate(items):
            where = f"{self.name}[{i}]" if is_array else self.name
            if isinstance(v, float) and not math.isfinite(v):
                return f"{where}: {v} is not finite"
            if isinstance(v, int | float) and not isinstance(v, bool):
                if self.min is not None and v < self.min:
                    return f"{where}: {v} is below the minimum {self.min} {self.units}".rstrip()
                if self.max is not None and v > self.max:
                    return f"{where}: {v} is above the maximum {self.max} {self.units}".rstrip()
            if self.choices and isinstance(v, str) and v not in self.choices:
                return f"{where}: {v!r} is not one of {', '.join(self.choices)}"
        return ""

    def descriptor(self) -> Any:
        """The ``rcl_interfaces/ParameterDescriptor`` for this parameter."""
        from fg_msgs_py.rcl_interfaces.msg import (
            FloatingPointRange,
            IntegerRange,
            ParameterDescriptor,
        )

        desc = ParameterDescriptor(
            name=self.name,
            type=int(self.type),
            description=f"{self.description} [{self.units}]" if self.units else self.description,
            read_only=self.read_only,
            dynamic_typing=self.scalar,
        )
        constraints = []
        if self.length is not None:
            constraints.append(f"length {self.length}")
        if self.choices:
            constraints.append("one of " + ", ".join(self.choices))
        desc.additional_constraints = "; ".join(constraints)
        lo = -math.inf if self.min is None else float(self.min)
        hi = math.inf if self.max is None else float(self.max)
        if self.min is not None or self.max is not None:
            if self.type in (ParameterType.DOUBLE, ParameterType.DOUBLE_ARRAY):
                desc.floating_point_range = [FloatingPointRange(from_value=lo, to_value=hi)]
            elif self.type in (ParameterType.INTEGER, ParameterType.INTEGER_ARRAY):
                desc.integer_range = [
                    IntegerRange(
                        from_value=int(max(lo, -(2**63))) if math.isfinite(lo) else -(2**63),
                        to_value=int(min(hi, 2**63 - 1)) if math.isfinite(hi) else 2**63 - 1,
                        step=0,
                    )
                ]
        return desc


@dataclass(frozen=True)
class Schema:
    """The parameter schema of one board."""

    board: str
    params: Mapping[str, ParamSpec] = field(default_factory=dict)

    def defaults(self) -> dict[str, Any]:
        """Every parameter's default value."""
        return {n: p.default for n, p in self.params.items()}

    def validate(self, values: Mapping[str, Any]) -> None:
        """Raise SchemaError naming the first unknown or invalid value."""
        for name, value in values.items():
            spec = self.params.get(name)
            if spec is None:
                raise SchemaError(f"{self.board}: unknown parameter {name!r}")
            reason = spec.check(value)
            if reason:
                raise SchemaError(f"{self.board}: {reason}")


def _spec(board: str, name: str, entry: Any, path: Path) -> ParamSpec:
    if not isinstance(entry, dict) or "type" not in entry or "default" not in entry:
        raise SchemaError(f"{path}: {board}.{name} needs at least 'type' and 'default'")
    tname = str(entry["type"])
    if tname not in _TYPES:
        raise SchemaError(f"{path}: {board}.{name}: unknown type {tname!r}")
    ptype = _TYPES[tname]
    default = normalize_value(entry["default"])
    if ptype == ParameterType.DOUBLE_ARRAY and isinstance(default, list):
        default = [float(v) for v in default]
    if ptype == ParameterType.DOUBLE and isinstance(default, int) and not isinstance(default, bool):
        default = float(default)
    if not ptype.check(default):
        raise SchemaError(f"{path}: {board}.{name}: default {default!r} is not a {tname}")
    known = {
        "type",
        "default",
        "units",
        "description",
        "min",
        "max",
        "length",
        "choices",
        "read_only",
        "scalar",
    }
    extra = set(entry) - known
    if extra:
        raise SchemaError(f"{path}: {board}.{name}: unknown keys {sorted(extra)}")
    spec = ParamSpec(
        name=name,
        type=ptype,
        default=default,
        units=str(entry.get("units", "")),
        description=str(entry.get("description", "")),
        min=entry.get("min"),
        max=entry.get("max"),
        length=entry.get("length"),
        choices=tuple(entry.get("choices", ())),
        read_only=bool(entry.get("read_only", False)),
        scalar=bool(entry.get("scalar", False)),
    )
    if spec.scalar and ptype != ParameterType.DOUBLE_ARRAY:
        raise SchemaError(f"{path}: {board}.{name}: 'scalar' is for double_array parameters")
    reason = spec.check(default)
    if reason:
        raise SchemaError(f"{path}: default of {reason}")
    return spec


def load_schema(path: str | Path, board: str | None = None) -> Schema:
    """Read a schema file; ``board`` picks the top-level key (default: the only one)."""
    p = Path(path)
    try:
        doc = yaml.safe_load(p.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise SchemaError(f"cannot read schema {p}: {exc}") from exc
    if not isinstance(doc, dict) or not doc:
        raise SchemaError(f"{p}: a schema is a mapping board -> parameters")
    if board is None:
        if len(doc) != 1:
            raise SchemaError(f"{p}: several boards ({', '.join(doc)}); name one")
        board = next(iter(doc))
    if board not in doc or not isinstance(doc[board], dict):
        raise SchemaError(f"{p}: no schema for board {board!r}")
    return Schema(board, {n: _spec(board, n, e, p) for n, e in doc[board].items()})


def board_schema(board: str) -> Schema:
    """The schema of a board from ``configs/schema/<board>.yaml``."""
    from fg_nodes.paths import config_path

    return load_schema(config_path(f"schema/{board}.yaml"), board)


def declare_specs(node: Any, schema: Schema) -> Callable[[], dict[str, Any]]:
    """Declare every parameter of ``schema`` on ``node``; returns the current values.

    An override (command line, params file) that breaks its spec raises SchemaError
    naming the node and the parameter.
    """
    for spec in schema.params.values():
        p = node.declare_parameter(spec.name, spec.default, spec.descriptor())
        reason = spec.check(p.value)
        if reason:
            raise SchemaError(f"{node.get_name()}: {reason}")

    def values() -> dict[str, Any]:
        return {n: node.get_parameter(n).value for n in schema.params}

    return values


def declare_schema(
    node: Any,
    schema: Schema,
    *,
    check: Callable[[dict[str, Any]], str] | None = None,
    apply: Callable[[dict[str, Any]], None] | None = None,
) -> Callable[[], dict[str, Any]]:
    """Declare every schema parameter on ``node`` and validate sets against the schema.

    Returns a function giving the current values as a dict. Overrides from the
    command line or params files that break the schema raise at declaration
    (the node cannot start with an invalid configuration). A set is checked
    per parameter against its spec, then, with ``check``, as a whole: ``check``
    gets every value as it would be after the set and returns "" or the reason
    to refuse it (cross-parameter rules: the board's own). ``apply`` gets the
    values once a set has succeeded (every validator agreed), to update the
    board's state.
    """
    from fg_msgs_py.rcl_interfaces.msg import SetParametersResult

    values = declare_specs(node, schema)

    def on_set(params: list[Any]) -> Any:
        for p in params:
            spec = schema.params.get(p.name)
            if spec is None:
                continue
            reason = spec.check(p.value)
            if reason:
                return SetParametersResult(successful=False, reason=reason)
        if check is not None:
            merged = values()
            merged.update({p.name: p.value for p in params if p.name in schema.params})
            reason = check(merged)
            if reason:
                return SetParametersResult(successful=False, reason=reason)
        return SetParametersResult(successful=True, reason="")

    node.add_on_set_parameters_callback(on_set)
    if apply is not None:
        node.add_post_set_parameters_callback(
            lambda params: apply(values()) if any(p.name in schema.params for p in params) else None
        )
    return values
