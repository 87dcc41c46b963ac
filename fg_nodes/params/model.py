"""The typed parameter model of a board and its declaration on a node.

A board's model is a frozen dataclass deriving from a generated ``<Board>Fields``
(:mod:`fg_nodes.params._fields`, one typed field per entry of
``configs/schema/<board>.yaml``) and adding :meth:`BoardParams.validate`, the board's
cross-parameter rules. :meth:`BoardParams.from_values` is the one way to get one: it
fills the schema defaults, checks every value against its spec (type, length, range,
choices: :meth:`fg_nodes.runtime.schema.ParamSpec.check`), converts it to the field's
type (arrays become tuples) and runs ``validate()``; anything wrong raises
:class:`ParamsError` naming the parameter.

:func:`declare_params` declares a model's parameters on a node. A set is validated
whole — the node's current values with the set applied, through ``from_values`` and
the board's optional ``check`` (rules that need the node's state, e.g. "not while
running") — and is then applied whole through ``apply``, or refused with the reason
and nothing changed.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable, Mapping
from typing import Any, ClassVar, TypeVar

from fg_nodes.runtime.names import did_you_mean
from fg_nodes.runtime.parameters import (
    TYPE_NAMES,
    ParameterError,
    ParameterType,
    normalize_value,
)
from fg_nodes.runtime.schema import ParamSpec, Schema, board_schema, declare_specs

__all__ = ["BoardParams", "ParamsError", "declare_params"]

P = TypeVar("P", bound="BoardParams")


class ParamsError(ParameterError):
    """A board parameter set that its schema or its cross-parameter rules refuse."""


@functools.cache
def _schema(board: str) -> Schema:
    return board_schema(board)


def _typed(spec: ParamSpec, value: Any) -> Any:
    """``value`` (already checked against ``spec``) as the field's Python type."""
    value = normalize_value(value)
    if isinstance(value, list):
        if spec.type == ParameterType.DOUBLE_ARRAY:
            return tuple(float(v) for v in value)
        return tuple(value)
    if spec.type in (ParameterType.DOUBLE, ParameterType.DOUBLE_ARRAY) and not isinstance(
        value, bool
    ):
        return float(value)
    return value


def _ros(value: Any) -> Any:
    """A field value as a ROS parameter value (tuples become lists)."""
    return list(value) if isinstance(value, tuple) else value


@dataclasses.dataclass(frozen=True)
class BoardParams:
    """Base of the board parameter models (see the module docstring)."""

    BOARD: ClassVar[str] = ""

    @classmethod
    def schema(cls) -> Schema:
        """The board's schema (``configs/schema/<BOARD>.yaml``), read once."""
        return _schema(cls.BOARD)

    @classmethod
    def from_values(
        cls: type[P], values: Mapping[str, Any] | None = None, *, validate: bool = True
    ) -> P:
        """The model of ``values`` (name → value) over the schema defaults; validated.

        ``validate=False`` skips only the cross-parameter rules (a tool that reports on a
        set the board refuses); every value is still checked against its spec.

        Raises:
            ParamsError: an unknown name, a value its spec refuses, or a broken
                cross-parameter rule (the message names the parameter and the rule).
        """
        schema = cls.schema()
        merged = schema.defaults()
        for name, value in (values or {}).items():
            if name not in schema.params:
                raise ParamsError(
                    f"{cls.BOARD}: unknown parameter {name!r}" + did_you_mean(name, schema.params)
                )
            reason = cls.check_value(name, value)
            if reason:
                raise ParamsError(f"{cls.BOARD}: {reason}")
            merged[name] = normalize_value(value)
        fields = {f.name for f in dataclasses.fields(cls)}
        obj = cls(**{n: _typed(schema.params[n], merged[n]) for n in schema.params if n in fields})
        if not validate:
            return obj
        try:
            obj.validate()
        except (ValueError, TypeError) as exc:
            if isinstance(exc, ParamsError):
                raise
            raise ParamsError(f"{cls.BOARD}: {exc}") from exc
        return obj

    @classmethod
    def check_value(cls, name: str, value: Any) -> str:
        """"" if parameter ``name`` may take ``value`` on its own (type, length, range,
        choices), else the reason naming it; the cross-parameter rules are not run."""
        spec = cls.schema().params.get(name)
        if spec is None:
            return f"{cls.BOARD} has no parameter {name!r}" + did_you_mean(
                name, cls.schema().params
            )
        value = normalize_value(value)
        if not spec.scalar and not spec.type.check(value):
            return f"{name}: expected {TYPE_NAMES[spec.type]}, got {type(value).__name__} {value!r}"
        return spec.check(value)

    @classmethod
    def choices(cls, name: str) -> tuple[str, ...]:
        """The values a string parameter ``name`` may take."""
        return cls.schema().params[name].choices

    @classmethod
    def bounds(cls, name: str) -> tuple[float | None, float | None]:
        """The (min, max) of a numeric parameter ``name`` (None: unbounded)."""
        spec = cls.schema().params[name]
        return spec.min, spec.max

    def validate(self) -> None:
        """The board's cross-parameter rules; raise :class:`ParamsError` (or ValueError)."""

    def values(self) -> dict[str, Any]:
        """Every parameter as a ROS parameter value (arrays as lists)."""
        return {f.name: _ros(getattr(self, f.name)) for f in dataclasses.fields(self)}

    def replace(self: P, **changes: Any) -> P:
        """A new model with ``changes`` applied, validated like :meth:`from_values`."""
        return type(self).from_values({**self.values(), **changes})


def declare_params(
    node: Any,
    cls: type[P],
    *,
    check: Callable[[P, frozenset[str]], str] | None = None,
    apply: Callable[[P, frozenset[str]], None] | None = None,
) -> Callable[[], P]:
    """Declare the parameters of model ``cls`` on ``node``; returns the current model.

    Overrides (command line, params files) that the model refuses raise
    :class:`ParamsError` (the node cannot start with them). Each later set is checked
    whole: the model of the values after the set, then ``check(model, names)`` for
    rules on the node's state (returns "" or the reason). Accepted sets reach
    ``apply(model, names)`` after every on-set callback agreed; refused ones change
    nothing.
    """
    from fg_msgs_py.rcl_interfaces.msg import SetParametersResult

    schema = cls.schema()
    values = declare_specs(node, schema)
    try:
        state = {"params": cls.from_values(values())}
    except ParamsError as exc:
        raise ParamsError(f"{node.get_name()}: {exc}".replace(f": {cls.BOARD}: ", ": ")) from exc

    def on_set(params: list[Any]) -> Any:
        changes = {p.name: p.value for p in params if p.name in schema.params}
        if not changes:
            return SetParametersResult(successful=True, reason="")
        try:
            candidate = cls.from_values({**values(), **changes})
        except ParamsError as exc:
            return SetParametersResult(
                successful=False, reason=str(exc).removeprefix(f"{cls.BOARD}: ")
            )
        if check is not None:
            reason = check(candidate, frozenset(changes))
            if reason:
                return SetParametersResult(successful=False, reason=reason)
        return SetParametersResult(successful=True, reason="")

    def post_set(params: list[Any]) -> None:
        names = frozenset(p.name for p in params if p.name in schema.params)
        if not names:
            return
        state["params"] = cls.from_values(values())
        if apply is not None:
            apply(state["params"], names)

    node.add_on_set_parameters_callback(on_set)
    node.add_post_set_parameters_callback(post_set)
    return lambda: state["params"]
