"""``fg node list|info``: the nodes of the graph, like ``ros2 node``."""

from __future__ import annotations

import argparse
from typing import Any

from fg_nodes.cli._graph import add_backend_option, cli_node


def _fqn(name: str, ns: str) -> str:
    return f"/{name}" if ns == "/" else f"{ns}/{name}"


def main(argv: list[str]) -> int:
    """Run ``fg node``; returns the exit status."""
    p = argparse.ArgumentParser(prog="fg node", description="Nodes of the graph.")
    add_backend_option(p)
    p.add_argument("--wait", type=float, default=1.0, help="seconds to wait for discovery")
    sub = p.add_subparsers(dest="cmd", required=True)
    sub.add_parser("list", help="every node")
    s = sub.add_parser("info", help="a node's publishers, subscribers and services")
    s.add_argument("node")
    args = p.parse_args(argv)
    with cli_node("node", args.backend) as node:
        node.context.wait_until(lambda: len(node.get_node_names_and_namespaces()) > 1, args.wait)
        me = node.get_fully_qualified_name()
        nodes = sorted(
            _fqn(n, ns) for n, ns in node.get_node_names_and_namespaces() if _fqn(n, ns) != me
        )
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
    ctx = node.context
    # entities are listed for nodes of this process; a remote node is named only
    other = next((n for n in ctx.nodes if n.get_fully_qualified_name() == target), None)
    print(target)
    if other is None:
        return
    print("  Subscribers:")
    for s in other.subscriptions:
        print(f"    {s.topic_name}: {getattr(s.msg_type, '__ros_type__', s.msg_type.__name__)}")
    print("  Publishers:")
    for pub in other.publishers:
        print(
            f"    {pub.topic_name}: {getattr(pub.msg_type, '__ros_type__', pub.msg_type.__name__)}"
        )
    print("  Service Servers:")
    for srv in other.services:
        print(f"    {srv.srv_name}: {getattr(srv.srv_type, '__ros_type__', srv.srv_type.__name__)}")
