"""ROS 2 parameters: values, types and their rules, as ``rclpy.parameter`` has them.

A parameter's type is fixed when it is declared (unless its descriptor says
``dynamic_typing``): an integer does not become a double, a double does not
accept an integer, a bool is not an integer. Values come from Python, from
``rcl_interfaces/ParameterValue`` messages, from ``-p name:=value`` and from
``--params-file`` YAML, all through the same rules.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import yaml


class ParameterError(Exception):
    """Base of parameter errors; the message names the parameter and the problem."""


class ParameterNotDeclaredException(ParameterError):  # noqa: N818 - rclpy's name
    """A parameter was used before it was declared."""


class ParameterAlreadyDeclaredException(ParameterError):  # noqa: N818 - rclpy's name
    """A parameter was declared twice."""


class InvalidParameterTypeException(ParameterError):  # noqa: N818 - rclpy's name
    """A value of the wrong type was given for a statically typed parameter."""


class InvalidParameterValueException(ParameterError):  # noqa: N818 - rclpy's name
    """A value was rejected (range, read-only, or an on-set callback said no)."""


class ParameterUninitializedException(ParameterError):  # noqa: N818 - rclpy's name
    """A statically typed parameter was read before it got a value."""


class ParameterType(enum.IntEnum):
    """``rcl_interfaces/msg/ParameterType`` codes (``rclpy.Parameter.Type``)."""

    NOT_SET = 0
    BOOL = 1
    INTEGER = 2
    DOUBLE = 3
    STRING = 4
    BYTE_ARRAY = 5
    BOOL_ARRAY = 6
    INTEGER_ARRAY = 7
    DOUBLE_ARRAY = 8
    STRING_ARRAY = 9

    @classmethod
    def from_parameter_value(cls, value: Any) -> ParameterType:
        """Infer the ROS type of a Python value, as rclpy does (a list must be homogeneous)."""
        if value is None:
            return cls.NOT_SET
        if isinstance(value, bool):
            return cls.BOOL
        if isinstance(value, int):
            return cls.INTEGER
        if isinstance(value, float):
            return cls.DOUBLE
        if isinstance(value, str):
            return cls.STRING
        if isinstance(value, bytes | bytearray):
            return cls.BYTE_ARRAY
        if isinstance(value, list | tuple) or hasattr(value, "tolist"):
            items = list(value.tolist() if hasattr(value, "tolist") else value)
            if not items:
                # rclpy's reading of []; an empty list also fits any declared array type
                return cls.BYTE_ARRAY
            if all(isinstance(v, bool) for v in items):
                return cls.BOOL_ARRAY
            if all(isinstance(v, int) and not isinstance(v, bool) for v in items):
                return cls.INTEGER_ARRAY
            if all(isinstance(v, float) for v in items):
                return cls.DOUBLE_ARRAY
            if all(isinstance(v, str) for v in items):
                return cls.STRING_ARRAY
            if all(isinstance(v, bytes) and len(v) == 1 for v in items):
                return cls.BYTE_ARRAY
            raise TypeError(
                f"the list {items!r} mixes element types; a parameter array is homogeneous"
            )
        raise TypeError(f"{type(value).__name__} is not a parameter type")

    def check(self, value: Any) -> bool:
        """Return True if ``value`` is of this parameter type."""
        if self in _ARRAY_TYPES and _is_empty_sequence(value):
            return True
        try:
            return ParameterType.from_parameter_value(value) == self
        except TypeError:
            return False


_ARRAY_TYPES = frozenset(
    {
        ParameterType.BYTE_ARRAY,
        ParameterType.BOOL_ARRAY,
        ParameterType.INTEGER_ARRAY,
        ParameterType.DOUBLE_ARRAY,
        ParameterType.STRING_ARRAY,
    }
)

#: the names ros2param prints for each type
TYPE_NAMES: dict[ParameterType, str] = {
    ParameterType.NOT_SET: "not set",
    ParameterType.BOOL: "boolean",
    ParameterType.INTEGER: "integer",
    ParameterType.DOUBLE: "double",
    ParameterType.STRING: "string",
    ParameterType.BYTE_ARRAY: "byte array",
    ParameterType.BOOL_ARRAY: "boolean array",
    ParameterType.INTEGER_ARRAY: "integer array",
    ParameterType.DOUBLE_ARRAY: "double array",
    ParameterType.STRING_ARRAY: "string array",
}


def _is_empty_sequence(value: Any) -> bool:
    if isinstance(value, str | bytes):
        return len(value) == 0
    if isinstance(value, list | tuple):
        return len(value) == 0
    return False


def normalize_value(value: Any) -> Any:
    """Return a canonical Python value: numpy scalars/arrays to builtins, tuples to lists."""
    if hasattr(value, "tolist") and not isinstance(value, bytes | bytearray):
        value = value.tolist()
    if isinstance(value, tuple):
        value = list(value)
    if isinstance(value, bytearray):
        value = bytes(value)
    return value


class Parameter:
    """A named, typed parameter value, like ``rclpy.parameter.Parameter``."""

    Type = ParameterType

    __slots__ = ("_name", "_type", "_value")

    def __init__(self, name: str, type_: ParameterType | None = None, value: Any = None) -> None:
        value = normalize_value(value)
        if type_ is None:
            type_ = ParameterType.from_parameter_value(value)
        type_ = ParameterType(type_)
        if value is not None and not type_.check(value):
            raise InvalidParameterTypeException(
                f"parameter {name!r}: value {value!r} is not of type {TYPE_NAMES[type_]}"
            )
        self._name = name
        self._type = type_
        self._value = value

    @property
    def name(self) -> str:
        """The parameter's name (dots separate namespaces)."""
        return self._name

    @property
    def type_(self) -> ParameterType:
        """The parameter's ROS type."""
        return self._type

    @property
    def value(self) -> Any:
        """The Python value (None when NOT_SET)."""
        return self._value

    def __repr__(self) -> str:
        return f"Parameter({self._name!r}, {self._type.name}, {self._value!r})"

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Parameter):
            return NotImplemented
        return (self._name, self._type, self._value) == (other._name, other._type, other._value)

    def __hash__(self) -> int:
        return hash((self._name, self._type))

    def get_parameter_value(self) -> Any:
        """Return this value as an ``rcl_interfaces/ParameterValue`` message."""
        return value_to_msg(self._type, self._value)

    def to_parameter_msg(self) -> Any:
        """Return this parameter as an ``rcl_interfaces/Parameter`` message."""
        from fg_msgs_py.rcl_interfaces.msg import Parameter as ParameterMsg

        return ParameterMsg(name=self._name, value=self.get_parameter_value())

    @classmethod
    def from_parameter_msg(cls, msg: Any) -> Parameter:
        """Build from an ``rcl_interfaces/Parameter`` message."""
        type_, value = value_from_msg(msg.value)
        return cls(msg.name, type_, value)


_VALUE_FIELDS: dict[ParameterType, str] = {
    ParameterType.BOOL: "bool_value",
    ParameterType.INTEGER: "integer_value",
    ParameterType.DOUBLE: "double_value",
    ParameterType.STRING: "string_value",
    ParameterType.BYTE_ARRAY: "byte_array_value",
    ParameterType.BOOL_ARRAY: "bool_array_value",
    ParameterType.INTEGER_ARRAY: "integer_array_value",
    ParameterType.DOUBLE_ARRAY: "double_array_value",
    ParameterType.STRING_ARRAY: "string_array_value",
}


def value_to_msg(type_: ParameterType, value: Any) -> Any:
    """Return ``rcl_interfaces/ParameterValue`` for a typed Python value."""
    from fg_msgs_py.rcl_interfaces.msg import ParameterValue

    msg = ParameterValue(type=int(type_))
    if type_ != ParameterType.NOT_SET:
        if type_ == ParameterType.BYTE_ARRAY:
            value = [bytes([b]) for b in value] if isinstance(value, bytes) else list(value)
        setattr(msg, _VALUE_FIELDS[type_], value)
    return msg


def value_from_msg(msg: Any) -> tuple[ParameterType, Any]:
    """Return (type, Python value) from an ``rcl_interfaces/ParameterValue`` message."""
    try:
        type_ = ParameterType(int(msg.type))
    except ValueError as exc:
        raise InvalidParameterTypeException(f"unknown parameter type code {msg.type}") from exc
    if type_ == ParameterType.NOT_SET:
        return type_, None
    value = getattr(msg, _VALUE_FIELDS[type_])
    if type_ == ParameterType.BYTE_ARRAY:
        value = b"".join(bytes(v) if not isinstance(v, int) else bytes([v]) for v in value)
    elif type_ in _ARRAY_TYPES:
        value = list(value)
    return type_, value


def parse_value_string(text: str) -> Any:
    """Turn a command-line value into a Python value with YAML rules, as ros2param does.

    ``true`` -> bool, ``1`` -> int, ``1.0`` -> float, ``[1.0, 2.0]`` -> list of float,
    ``'!!str off'`` -> the string "off"; anything YAML cannot type stays a string.
    """
    try:
        value = yaml.safe_load(text)
    except yaml.YAMLError:
        return text
    if value is None:
        return text
    if isinstance(value, dict):
        return text
    if isinstance(value, list):
        kinds = {type(v) for v in value}
        if kinds == {int, float}:
            # ros2param keeps YAML's typing; a mixed list is an error there too
            raise InvalidParameterTypeException(
                f"{text!r}: a list mixing integers and doubles has no parameter type"
            )
    return value


def check_finite(name: str, value: Any) -> None:
    """Raise InvalidParameterValueException if a double (or double array) value is not finite."""
    vals = value if isinstance(value, list) else [value]
    for v in vals:
        if isinstance(v, float) and not math.isfinite(v):
            raise InvalidParameterValueException(f"parameter {name!r}: value {v} is not finite")


def flatten_ros_parameters(tree: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """Flatten nested ``ros__parameters`` mappings into dotted parameter names."""
    out: dict[str, Any] = {}
    for key, val in tree.items():
        name = f"{prefix}{key}"
        if isinstance(val, dict):
            out.update(flatten_ros_parameters(val, name + "."))
        else:
            out[name] = normalize_value(val)
    return out


def load_params_file(path: str | Path) -> dict[str, dict[str, Any]]:
    """Read a ROS 2 parameters YAML file.

    Returns ``{node_key: {param: value}}`` where ``node_key`` is the file's
    top-level key: ``/**`` (every node), ``node_name``, ``/ns/node_name`` or a
    wildcard pattern. Raises ParameterError naming the file on malformed content.
    """
    p = Path(path)
    try:
        doc = yaml.safe_load(p.read_text())
    except FileNotFoundError as exc:
        raise ParameterError(f"parameters file {p} does not exist") from exc
    except yaml.YAMLError as exc:
        raise ParameterError(f"parameters file {p} is not valid YAML: {exc}") from exc
    if doc is None:
        return {}
    if not isinstance(doc, dict):
        raise ParameterError(f"parameters file {p}: the top level must be a mapping of node names")
    out: dict[str, dict[str, Any]] = {}
    for node_key, body in doc.items():
        body = _unwrap_namespaces(str(node_key), body, p)
        for key, params in body:
            out.setdefault(key, {}).update(params)
    return out


def _unwrap_namespaces(key: str, body: Any, path: Path) -> list[tuple[str, dict[str, Any]]]:
    """Handle both ``/ns/node: ros__parameters:`` and nested ``ns: node: ros__parameters:``."""
    if not isinstance(body, dict):
        raise ParameterError(f"parameters file {path}: entry {key!r} must be a mapping")
    if "ros__parameters" in body:
        params = body["ros__parameters"]
        if params is None:
            params = {}
        if not isinstance(params, dict):
            raise ParameterError(f"parameters file {path}: {key}.ros__parameters must be a mapping")
        result = [(key, flatten_ros_parameters(params))]
        others = [k for k in body if k != "ros__parameters"]
        for k in others:
            result += _unwrap_namespaces(f"{key.rstrip('/')}/{k}", body[k], path)
        return result
    result = []
    for k, v in body.items():
        result += _unwrap_namespaces(f"{key.rstrip('/')}/{k}", v, path)
    if not result:
        raise ParameterError(f"parameters file {path}: entry {key!r} has no ros__parameters")
    return result


def node_key_matches(key: str, node_fqn: str) -> bool:
    """Return True if a parameters-file key applies to the node ``node_fqn`` (e.g. ``/ns/name``).

    Keys may be ``/**``, ``name``, ``/ns/name``, and may use ``*`` (one token)
    and ``**`` (any number of tokens) wildcards as rcl does.
    """
    import re

    k = key if key.startswith("/") else "/" + key
    if k == "/**":
        return True
    if "*" not in k:
        # a bare node name matches that node in any namespace? rcl: only in the root,
        # but 'name' without a slash is also accepted for the node's own name.
        if not key.startswith("/"):
            return node_fqn.rsplit("/", 1)[-1] == key or node_fqn == k
        return node_fqn == k
    pattern = "^" + re.escape(k).replace(r"\*\*", ".*").replace(r"\*", "[^/]*") + "$"
    return re.match(pattern, node_fqn) is not None


def parameters_for_node(
    files: Iterable[dict[str, dict[str, Any]]], node_fqn: str
) -> dict[str, Any]:
    """Merge the parameter values of several loaded files that apply to one node (later wins)."""
    out: dict[str, Any] = {}
    for doc in files:
        for key, params in doc.items():
            if node_key_matches(key, node_fqn):
                out.update(params)
    return out


def format_value(value: Any) -> str:
    """Format a value the way ``ros2 param get`` prints it."""
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


def as_parameter_list(items: Sequence[Parameter | tuple[str, Any]]) -> list[Parameter]:
    """Accept Parameters or (name, value) tuples."""
    out = []
    for it in items:
        out.append(it if isinstance(it, Parameter) else Parameter(it[0], value=it[1]))
    return out
