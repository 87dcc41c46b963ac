"""``fg topic list|echo|hz``: the topics of the graph, like ``ros2 topic``.

``echo`` prints each message as YAML followed by ``---``, as ``ros2 topic echo`` does
(strings and arrays cut after ``--truncate-length`` items unless ``--full-length``). It
waits for the topic to be published (saying so once) unless the message type is given,
in which case it subscribes at once; either way until ``--timeout`` if one is given. The
subscription's QoS is one every current publisher can serve (reliable, transient local
only where all of them are).
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any

from fg_nodes.cli._graph import (
    add_backend_option,
    add_backend_to_subcommands,
    cli_node,
    settled_graph,
)


def main(argv: list[str]) -> int:
    """Run ``fg topic``; returns the exit status."""
    p = argparse.ArgumentParser(prog="fg topic", description="Topics of the graph.")
    add_backend_option(p)
    p.add_argument("--wait", type=float, default=5.0, help="longest wait for discovery [s]")
    sub = p.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("list", help="every topic")
    s.add_argument("-t", "--show-types", action="store_true")
    s = sub.add_parser("echo", help="print messages of a topic")
    s.add_argument("topic")
    s.add_argument("message_type", nargs="?", help="e.g. std_msgs/msg/String: no wait for a type")
    s.add_argument("-f", "--full-length", action="store_true", help="never cut arrays, strings")
    s.add_argument(
        "-l", "--truncate-length", type=int, default=128, help="cut arrays, strings at this length"
    )
    s.add_argument("-n", "--count", type=int, default=None, help="stop after this many messages")
    s.add_argument("--once", action="store_true", help="print one message and stop")
    s.add_argument("--timeout", type=float, default=None, help="stop after this many seconds")
    s = sub.add_parser("hz", help="message rate of a topic")
    s.add_argument("topic")
    s.add_argument("--window", type=float, default=2.0, help="measurement time in seconds")
    add_backend_to_subcommands(sub, wait_help="longest wait for discovery [s]")
    args = p.parse_args(argv)
    with cli_node("topic", args.backend) as node:
        if args.cmd == "list":
            topics = dict(settled_graph(node, node.get_topic_names_and_types, args.wait))
        elif args.cmd == "echo":
            return _echo(node, args)
        else:
            node.context.wait_until(
                lambda: args.topic in dict(node.get_topic_names_and_types()), args.wait
            )
            topics = dict(node.get_topic_names_and_types())
        if args.cmd == "list":
            for name in sorted(topics):
                print(f"{name} [{', '.join(topics[name])}]" if args.show_types else name)
            return 0
        if args.topic not in topics:
            print(f"fg topic: topic {args.topic} not found", file=sys.stderr)
            return 1
        import fg_msgs_py

        msg_type = fg_msgs_py.get_type(topics[args.topic][0])
        received: list[tuple[float, Any]] = []
        node.create_subscription(
            msg_type, args.topic, lambda m: received.append((time.monotonic(), m)), 100
        )
        node.context.wait_until(lambda: False, args.window)
        if len(received) < 2:
            print("no new messages")
            return 1
        span = received[-1][0] - received[0][0]
        rate = (len(received) - 1) / span if span > 0 else float("inf")
        print(f"average rate: {rate:.3f}\n\twindow: {len(received)}")
        return 0


def _echo(node: Any, args: argparse.Namespace) -> int:
    import fg_msgs_py
    from fg_msgs_py.yaml_text import message_to_yaml
    from fg_nodes.runtime.qos import HistoryPolicy, QoSProfile, subscription_qos

    topic = node.resolve_topic_name(args.topic)
    if args.truncate_length < 0:
        print("fg topic echo: --truncate-length must be >= 0", file=sys.stderr)
        return 2
    if args.message_type:
        try:
            msg_type = fg_msgs_py.get_type(args.message_type)
        except (fg_msgs_py.UnknownTypeError, TypeError, ValueError) as exc:
            print(f"fg topic echo: {exc}", file=sys.stderr)
            return 2
    else:

        def published() -> bool:
            return topic in dict(node.get_topic_names_and_types())

        if not node.context.wait_until(published, min(args.wait, 1.0)):
            print(f"WARNING: topic [{topic}] does not appear to be published yet", file=sys.stderr)
            if not node.context.wait_until(published, args.timeout):
                print(f"fg topic echo: topic {topic} was not published", file=sys.stderr)
                return 1
        types = dict(node.get_topic_names_and_types())[topic]
        try:
            msg_type = fg_msgs_py.get_type(types[0])
        except (fg_msgs_py.UnknownTypeError, TypeError, ValueError) as exc:
            print(f"fg topic echo: {topic} carries {types[0]}: {exc}", file=sys.stderr)
            return 1
    offered = [i.qos_profile for i in node.get_publishers_info_by_topic(topic)]
    served = subscription_qos(offered)
    # keep the last 100: a fast topic outruns the terminal, and ros2 topic echo drops too
    qos = QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=100,
        reliability=served.reliability,
        durability=served.durability,
    )
    received: list[Any] = []
    node.create_subscription(msg_type, topic, received.append, qos)
    limit = 1 if args.once else args.count
    truncate = None if args.full_length else args.truncate_length
    shown = 0

    def done() -> bool:
        nonlocal shown
        while shown < len(received):
            print(message_to_yaml(received[shown], truncate) + "---", flush=True)
            shown += 1
        return limit is not None and shown >= limit

    node.context.wait_until(done, args.timeout)
    return 0
