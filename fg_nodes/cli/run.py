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
    parser.add_argument("executable", help="node executable name")
    parser.add_argument(
        "--backend", default=None, help="inproc or dds (default: dds where available)"
    )
    # everything after the executable (including --ros-args) goes to the node
    if not argv or argv[0] in ("-h", "--help"):
        parser.print_help()
        return 0
    head = [a for a in argv[:1]]
    rest = argv[1:]
    backend = None
    if rest[:1] == ["--backend"] and len(rest) >= 2:
        backend, rest = rest[1], rest[2:]
    ns = parser.parse_args(head)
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
