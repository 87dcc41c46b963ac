"""What the graph verbs (param, topic, node) share: a context and a short-lived CLI node."""

from __future__ import annotations

import argparse
import os
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any


def add_backend_option(parser: argparse.ArgumentParser, *, sub: bool = False) -> None:
    """``--backend`` (default ``$FG_BACKEND``, else dds where available, else inproc).

    ``sub``: the same option on a subcommand's parser (``fg node list --backend
    rclpy``, as well as ``fg node --backend rclpy list``).
    """
    parser.add_argument(
        "--backend",
        default=argparse.SUPPRESS if sub else None,
        help=(
            "middleware backend (inproc, dds, rclpy); default $FG_BACKEND, else rclpy in a"
            " sourced ROS 2 environment, else dds"
        ),
    )


def default_backend() -> str:
    """The backend a stand-alone CLI process uses to reach other processes.

    ``$FG_BACKEND`` if set; else rclpy in a sourced ROS 2 environment (where
    fg_msgs_py hands out rosidl classes), else dds where cyclonedds imports.
    """
    from fg_msgs_py import rosidl_enabled
    from fg_nodes.runtime.context import available_backends

    env = os.environ.get("FG_BACKEND", "").strip().lower()
    if env and env != "auto":
        return env
    if rosidl_enabled():
        return "rclpy"
    return "dds" if "dds" in available_backends() else "inproc"


def add_backend_to_subcommands(subparsers: Any, *, wait_help: str | None = None) -> None:
    """Let every subcommand of ``subparsers`` take ``--backend`` (and ``--wait``, given its
    help) after its name too, as ``ros2 node list --spin-time`` does."""
    for parser in subparsers.choices.values():
        add_backend_option(parser, sub=True)
        if wait_help is not None:
            parser.add_argument("--wait", type=float, default=argparse.SUPPRESS, help=wait_help)


#: how long the graph must stay unchanged before a listing verb prints it (s)
GRAPH_QUIET_S = 1.5


def settled_graph(node: Any, query: Any, timeout: float, quiet_s: float = GRAPH_QUIET_S) -> Any:
    """``query()`` once discovery has settled: unchanged for ``quiet_s`` s, or ``timeout`` s.

    Peers are discovered one by one (on rclpy a node is known only once its
    participant's ``ros_discovery_info`` arrives), so the first answer that is
    not empty may still miss some; an empty graph is waited for up to ``timeout``.
    """
    import time

    end = time.monotonic() + timeout
    last = query()
    since = time.monotonic()
    while time.monotonic() < end:
        node.context.wait_until(lambda: False, 0.1)
        now = query()
        if now != last:
            last, since = now, time.monotonic()
        elif last and time.monotonic() - since >= quiet_s:
            break
    return last


@contextmanager
def cli_node(name: str, backend: str | None = None) -> Iterator[Any]:
    """A node for a CLI verb: in the running context if this process has one, else a new one."""
    from fg_nodes.runtime import context as ctxmod
    from fg_nodes.runtime.node import Node

    own = None
    ctx = ctxmod._default if ctxmod._default is not None and ctxmod._default.ok() else None
    if ctx is None:
        own = ctxmod.create_context([], backend=backend or default_backend())
        ctx = own
    node = Node(f"_fg_{name}_{os.getpid()}", context=ctx, start_parameter_services=False)
    try:
        yield node
    finally:
        node.destroy_node()
        if own is not None:
            own.shutdown()
