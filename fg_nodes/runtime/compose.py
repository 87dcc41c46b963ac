"""Several nodes in one process: resolve executables to node classes and build them.

``NodeSpec`` says what ``launch_ros.actions.Node`` says (executable, name,
namespace, parameters, remappings, extra arguments); the Jazzy launch files
and ``fg launch`` read the same specs, so both start the same graph.
"""

from __future__ import annotations

import importlib
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any


class UnknownExecutableError(LookupError):
    """An executable name that fg_nodes does not have."""


@dataclass(frozen=True)
class NodeSpec:
    """One node of a graph.

    ``parameters``: params-file paths and/or ``{name: value}`` dicts, in order
    (later wins). ``remappings``: ``(from, to)`` pairs. ``arguments``: extra
    ``--ros-args`` for this node.
    """

    executable: str
    name: str | None = None
    namespace: str | None = None
    parameters: Sequence[str | Path | dict[str, Any]] = ()
    remappings: Sequence[tuple[str, str]] = ()
    arguments: Sequence[str] = ()

    @property
    def node_name(self) -> str:
        """The node's name: ``name``, else the executable's."""
        return self.name or self.executable

    def ros_args(self) -> list[str]:
        """This spec as a ``--ros-args`` command line."""
        from fg_nodes.runtime.parameters import format_value

        out = ["--ros-args"]
        if self.name:
            out += ["-r", f"__node:={self.name}"]
        if self.namespace:
            ns = self.namespace if self.namespace.startswith("/") else "/" + self.namespace
            out += ["-r", f"__ns:={ns}"]
        for src, dst in self.remappings:
            out += ["-r", f"{src}:={dst}"]
        for p in self.parameters:
            if isinstance(p, dict):
                for k, v in p.items():
                    out += ["-p", f"{k}:={_yaml_value(v, format_value)}"]
            else:
                out += ["--params-file", str(p)]
        out += list(self.arguments)
        return out


def _yaml_value(v: Any, fmt: Any) -> str:
    import yaml

    if isinstance(v, str):
        return yaml.safe_dump(v, default_style="'").strip().removesuffix("...").strip()
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_yaml_value(x, fmt) for x in v) + "]"
    return str(fmt(v))


@dataclass
class Graph:
    """A named set of node specs with launch arguments and their defaults."""

    name: str
    nodes: list[NodeSpec] = field(default_factory=list)
    description: str = ""


def _load(ref: str) -> Any:
    module, _, attr = ref.partition(":")
    return getattr(importlib.import_module(module), attr)


def node_class(executable: str) -> type:
    """The node class of an executable."""
    from fg_nodes.executables import EXECUTABLES

    if executable not in EXECUTABLES:
        raise UnknownExecutableError(
            f"no executable {executable!r} in fg_nodes; available: {', '.join(sorted(EXECUTABLES))}"
        )
    cls: type = _load(EXECUTABLES[executable][1])
    return cls


def entry_point(executable: str) -> Any:
    """The ``main(args)`` function of an executable."""
    from fg_nodes.executables import EXECUTABLES

    if executable not in EXECUTABLES:
        raise UnknownExecutableError(
            f"no executable {executable!r} in fg_nodes; available: {', '.join(sorted(EXECUTABLES))}"
        )
    return _load(EXECUTABLES[executable][0])


def build_nodes(specs: Sequence[NodeSpec], context: Any) -> list[Any]:
    """Instantiate every spec's node in ``context`` (in order), each with its own ``--ros-args``."""
    nodes = []
    for spec in specs:
        cls = node_class(spec.executable)
        node = cls(context=context, cli_args=spec.ros_args())
        for warning in node.undeclared_overrides():
            node.get_logger().warning(warning)
        nodes.append(node)
    return nodes


def run_until_idle(graph: Graph) -> float:
    """Run ``graph``'s nodes in one process on the inproc executor until the graph runs
    dry (a lock-step graph whose plant stops at ``max_ticks``); the wall time it took, s."""
    import time

    from fg_nodes.runtime.context import create_context
    from fg_nodes.runtime.executors import SingleThreadedExecutor

    ctx = create_context([], backend="inproc")
    t0 = time.monotonic()
    try:
        ex = SingleThreadedExecutor(context=ctx)
        for node in build_nodes(graph.nodes, ctx):
            ex.add_node(node)
        ex.spin_until_idle()
    finally:
        ctx.shutdown()
    return time.monotonic() - t0
