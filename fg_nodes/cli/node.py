"""``fg node list|info``: the nodes of the graph, like ``ros2 node``."""

from __future__ import annotations

import argparse
from typing import Any

from fg_nodes.cli._graph import (
    add_backend_option,
    add_backend_to_subcommands,
    cli_node,
    settled_graph,
)
from fg_nodes.runtime.names import fully_qualified_node_name


def main(argv: list[str]) -> int:
    """Run ``fg node``; returns the exit status."""
    p = argparse.ArgumentParser(prog="fg node", description="Nodes of the graph.")
    add_backend_option(p)
    p.add_argument(
        "--wait", type=float, default=5.0, help="longest wait for discovery to settle [s]"
    )
    sub = p.add_subparsers(dest="cmd", required=True)
    sub.add_parser("list", help="every node")
    s = sub.add_parser("info", help="a node's publishers, subscribers and services")
    s.add_argument("node")
    add_backend_to_subcommands(sub, wait_help="longest wait for discovery to settle [s]")
    args = p.parse_args(argv)
    with cli_node("node", args.backend) as node:
        me = node.get_fully_qualified_name()

        def others() -> list[str]:
            names = node.get_node_names_and_namespaces()
            return sorted(
                n for n in (fully_qualified_node_name(ns, x) for x, ns in names) if n != me
            )

        nodes = settled_graph(node, others, args.wait)
        if args.cmd == "list":
            for n in nodes:
                print(n)
            return 0
        target = args.node if args.node.startswith("/") else "/" + args.node
        if target not in nodes:
            print(f"Unable to find node '{target}'")
            return 1
        _info(node, target)
        return 0


def _info(node: Any, target: str) -> None:
    ns, _, name = target.rpartition("/")
    ns = ns or "/"
    print(target)
    sections = [
        ("Subscribers", node.get_subscriber_names_and_types_by_node),
        ("Publishers", node.get_publisher_names_and_types_by_node),
        ("Service Servers", node.get_service_names_and_types_by_node),
    ]
    for title, query in sections:
        print(f"  {title}:")
        for topic, types in query(name, ns):
            print(f"    {topic}: {', '.join(types)}")
