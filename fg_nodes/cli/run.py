"""``fg run <executable> [--backend B] [--ros-args ...]``: start one node (as ``ros2 run``)."""

from __future__ import annotations

import argparse
import os
import sys

from fg_nodes.cli._graph import default_backend


def main(argv: list[str]) -> int:
    """Run one executable; returns its exit status."""
    from fg_nodes.executables import EXECUTABLES

    parser = argparse.ArgumentParser(
        prog="fg run",
        description="Start one fg_nodes executable in this process.",
        epilog="executables: " + ", ".join(sorted(EXECUTABLES)),
    )
    parser.add_argument(
        "--backend", default=None, help="inproc or dds (default: dds where available)"
    )
    parser.add_argument("executable", help="node executable name")
    # everything after the executable (including --ros-args) goes to the node
    parser.add_argument("node_args", nargs=argparse.REMAINDER, help=argparse.SUPPRESS)
    if not argv:
        parser.print_help()
        return 0
    ns = parser.parse_args(argv)
    backend, rest = ns.backend, list(ns.node_args)
    if rest[:1] == ["--backend"] and len(rest) >= 2:
        backend, rest = rest[1], rest[2:]
    if ns.executable not in EXECUTABLES:
        print(
            f"fg run: no executable {ns.executable!r}; available: {', '.join(sorted(EXECUTABLES))}",
            file=sys.stderr,
        )
        return 2
    os.environ["FG_BACKEND"] = backend or default_backend()
    from fg_nodes.runtime.compose import entry_point

    status = entry_point(ns.executable)(rest)
    return int(status or 0)
