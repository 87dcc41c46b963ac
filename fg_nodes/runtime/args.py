"""The ROS 2 command line (``--ros-args ... [--]``), parsed as rcl does.

Supported: ``-p/--param [node:]name:=value``, ``--params-file FILE``,
``-r/--remap [node:]from:=to`` (including ``__ns``, ``__node`` and ``__name``),
``--log-level [logger:=]LEVEL``, ``-e/--enclave`` (accepted, ignored). Anything
outside ``--ros-args`` blocks is returned to the program untouched.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from fg_nodes.runtime.parameters import (
    ParameterError,
    load_params_file,
    node_key_matches,
    parse_value_string,
)


class RosArgsError(ValueError):
    """A malformed ``--ros-args`` section; the message names the offending argument."""


@dataclass(frozen=True)
class Remap:
    """One remapping rule; ``node`` restricts it to one node name (None: every node)."""

    src: str
    dst: str
    node: str | None = None


@dataclass
class RosArgs:
    """The parsed ROS part of a command line."""

    params: list[tuple[str | None, str, Any]] = field(default_factory=list)
    params_files: list[str] = field(default_factory=list)
    remaps: list[Remap] = field(default_factory=list)
    log_levels: dict[str, str] = field(default_factory=dict)
    default_log_level: str | None = None
    enclave: str | None = None
    #: ``--enable-rosout-logs`` / ``--disable-rosout-logs`` (None: not given, on by default)
    rosout: bool | None = None

    def merged(self, other: RosArgs) -> RosArgs:
        """Return global args followed by node-local ones (the latter take precedence)."""
        levels = dict(self.log_levels)
        levels.update(other.log_levels)
        return RosArgs(
            params=self.params + other.params,
            params_files=self.params_files + other.params_files,
            remaps=other.remaps + self.remaps,
            log_levels=levels,
            default_log_level=other.default_log_level or self.default_log_level,
            enclave=other.enclave or self.enclave,
            rosout=other.rosout if other.rosout is not None else self.rosout,
        )

    def node_name(self, default: str) -> str:
        """The node name after ``__node``/``__name`` remapping."""
        for r in self.remaps:
            if r.src in ("__node", "__name") and r.node in (None, default):
                return r.dst
        return default

    def namespace(self, node_name: str, default: str) -> str:
        """The namespace after ``__ns`` remapping."""
        for r in self.remaps:
            if r.src == "__ns" and r.node in (None, node_name):
                return r.dst
        return default

    def topic_remaps(self, node_name: str) -> list[tuple[str, str]]:
        """Name remaps (not the special ones) that apply to ``node_name``, first match wins."""
        return [
            (r.src, r.dst)
            for r in self.remaps
            if not r.src.startswith("__") and r.node in (None, node_name)
        ]

    def parameter_overrides(self, node_name: str, node_fqn: str) -> dict[str, Any]:
        """Values for one node: params files first (in order), then ``-p`` (later wins)."""
        out: dict[str, Any] = {}
        for f in self.params_files:
            for key, vals in load_params_file(f).items():
                if node_key_matches(key, node_fqn):
                    out.update(vals)
        for node, name, value in self.params:
            if node is None or node in (node_name, node_fqn):
                out[name] = value
        return out

    def addressed_parameters(self, node_name: str, node_fqn: str) -> dict[str, str]:
        """Parameter names given to this node by name (not through a ``*`` / ``**`` key).

        Maps each name to where it was given (``file [key]`` or ``-p``): a name the node
        then never declares is a typo worth a warning, as a wildcard section's are not.
        """
        out: dict[str, str] = {}
        for f in self.params_files:
            for key, vals in load_params_file(f).items():
                if "*" not in key and node_key_matches(key, node_fqn):
                    for name in vals:
                        out[name] = f"{f} [{key}]"
        for node, name, _value in self.params:
            if node is None or node in (node_name, node_fqn):
                out[name] = "-p"
        return out


_LEVELS = ("debug", "info", "warn", "error", "fatal", "unset")


def _split_rule(text: str, opt: str) -> tuple[str | None, str, str]:
    if ":=" not in text:
        raise RosArgsError(f"{opt} {text!r}: expected [node:]name:=value")
    lhs, rhs = text.split(":=", 1)
    node: str | None = None
    if ":" in lhs:
        node, lhs = lhs.split(":", 1)
    if not lhs:
        raise RosArgsError(f"{opt} {text!r}: empty name")
    return node, lhs, rhs


def parse_ros_args(argv: Sequence[str] | None) -> tuple[RosArgs, list[str]]:
    """Split ``argv`` into the ROS arguments and the remaining (non-ROS) arguments.

    ``argv[0]`` is not treated specially: pass the arguments after the program name.
    Raises RosArgsError for a malformed ROS argument, naming it.
    """
    ros = RosArgs()
    rest: list[str] = []
    args = list(argv or [])
    i = 0
    in_ros = False
    while i < len(args):
        a = args[i]
        if a == "--ros-args":
            in_ros = True
            i += 1
            continue
        if not in_ros:
            rest.append(a)
            i += 1
            continue
        if a == "--":
            in_ros = False
            i += 1
            continue

        def value(opt: str, index: int) -> str:
            if index + 1 >= len(args):
                raise RosArgsError(f"{opt} needs a value")
            return args[index + 1]

        if a in ("-p", "--param"):
            node, name, text = _split_rule(value(a, i), a)
            try:
                ros.params.append((node, name, parse_value_string(text)))
            except ParameterError as exc:
                raise RosArgsError(f"{a} {args[i + 1]!r}: {exc}") from exc
            i += 2
        elif a == "--params-file":
            ros.params_files.append(value(a, i))
            i += 2
        elif a in ("-r", "--remap"):
            node, src, dst = _split_rule(value(a, i), a)
            if src in ("__ns",) and not dst.startswith("/"):
                raise RosArgsError(f"{a} {args[i + 1]!r}: a namespace must be absolute")
            ros.remaps.append(Remap(src, dst, node))
            i += 2
        elif a == "--log-level":
            v = value(a, i)
            if ":=" in v:
                logger, level = v.split(":=", 1)
                ros.log_levels[logger] = _check_level(level)
            else:
                ros.default_log_level = _check_level(v)
            i += 2
        elif a in ("-e", "--enclave"):
            ros.enclave = value(a, i)
            i += 2
        elif a in ("--disable-rosout-logs", "--enable-rosout-logs"):
            ros.rosout = a == "--enable-rosout-logs"
            i += 1
        elif a in (
            "--disable-stdout-logs",
            "--enable-stdout-logs",
            "--disable-external-lib-logs",
        ):
            i += 1
        else:
            raise RosArgsError(f"unknown ROS argument {a!r}")
    return ros, rest


def _check_level(level: str) -> str:
    lv = level.lower()
    if lv not in _LEVELS:
        raise RosArgsError(f"--log-level {level!r}: expected one of {', '.join(_LEVELS)}")
    return lv


def remove_ros_args(argv: Sequence[str]) -> list[str]:
    """Return ``argv`` without its ROS arguments (``rclpy.utilities.remove_ros_args``)."""
    return parse_ros_args(argv)[1]
