"""What the graph verbs (param, topic, node) share: a context and a short-lived CLI node."""

from __future__ import annotations

import argparse
import os
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any


def add_backend_option(parser: argparse.ArgumentParser) -> None:
    """``--backend`` (default ``$FG_BACKEND``, else dds where available, else inproc)."""
    parser.add_argument(
        "--backend",
        default=None,
        help="middleware backend (inproc, dds); default $FG_BACKEND, else dds where available",
    )


def default_backend() -> str:
    """The backend a stand-alone CLI process uses."""
    from fg_nodes.runtime.context import available_backends

    env = os.environ.get("FG_BACKEND", "")
    if env and env not in ("auto", "rclpy"):
        return env
    return "dds" if "dds" in available_backends() else "inproc"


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
