"""``fg service list|type|call``: the services of the graph, like ``ros2 service``.

``call NAME TYPE [VALUES]`` fills the request from ``VALUES``, a YAML mapping of field
names (nested messages as nested mappings), waits for the service (saying so once) and
prints the request and the response as ``ros2 service call`` does. The exit status is 0
when the service answered, 1 when it did not within ``--timeout`` (default: wait for
ever) and 2 for a bad type or bad values.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

import yaml

from fg_nodes.cli._graph import (
    add_backend_option,
    add_backend_to_subcommands,
    cli_node,
    settled_graph,
)

__all__ = ["fill", "main"]


class ValuesError(ValueError):
    """Request values that do not fit the request type (names the field)."""


def fill(msg: Any, values: Any, where: str = "") -> None:
    """Set the fields of ``msg`` from the mapping ``values`` (recursively into messages)."""
    from fg_msgs_py.yaml_text import message_fields

    if values is None:
        return
    if not isinstance(values, dict):
        raise ValuesError(f"{where or 'the request'} needs a mapping of fields, got {values!r}")
    fields = message_fields(msg)
    for key, value in values.items():
        name = f"{where}.{key}" if where else str(key)
        if key not in fields:
            raise ValuesError(f"{name}: no such field (fields: {', '.join(fields)})")
        current = getattr(msg, key)
        if isinstance(value, dict):
            fill(current, value, name)
            continue
        try:
            setattr(msg, key, value)
        except (TypeError, ValueError, AssertionError) as exc:
            raise ValuesError(f"{name}: {exc}") from exc


def main(argv: list[str]) -> int:
    """Run ``fg service``; returns the exit status."""
    p = argparse.ArgumentParser(prog="fg service", description="Services of the graph.")
    add_backend_option(p)
    p.add_argument("--wait", type=float, default=5.0, help="longest wait for discovery [s]")
    sub = p.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("list", help="every service")
    s.add_argument("-t", "--show-types", action="store_true")
    s = sub.add_parser("type", help="the type of a service")
    s.add_argument("service_name")
    s = sub.add_parser("call", help="call a service and print its response")
    s.add_argument("service_name")
    s.add_argument("service_type", help="e.g. std_srvs/srv/Trigger")
    s.add_argument("values", nargs="?", default="{}", help="request fields as YAML")
    s.add_argument("--timeout", type=float, default=None, help="longest wait for the answer [s]")
    add_backend_to_subcommands(sub, wait_help="longest wait for discovery [s]")
    args = p.parse_args(argv)
    if args.cmd == "call":
        return _call(args)
    with cli_node("service", args.backend) as node:
        services = dict(settled_graph(node, node.get_service_names_and_types, args.wait))
        mine = node.get_fully_qualified_name() + "/"
        services = {n: t for n, t in services.items() if not n.startswith(mine)}
        if args.cmd == "list":
            for name in sorted(services):
                print(f"{name} [{', '.join(services[name])}]" if args.show_types else name)
            return 0
        name = args.service_name if args.service_name.startswith("/") else "/" + args.service_name
        if name not in services:
            print(f"fg service type: service {name} not found", file=sys.stderr)
            return 1
        print("\n".join(services[name]))
        return 0


def _call(args: argparse.Namespace) -> int:
    import fg_msgs_py

    try:
        srv_type = fg_msgs_py.get_type(args.service_type)
        request = srv_type.Request()  # type: ignore[attr-defined]
        values = yaml.safe_load(args.values)
        fill(request, values)
    except (fg_msgs_py.UnknownTypeError, AttributeError, TypeError) as exc:
        print(
            f"fg service call: {args.service_type!r} is not a service type: {exc}", file=sys.stderr
        )
        return 2
    except yaml.YAMLError as exc:
        print(f"fg service call: the values are not YAML: {exc}", file=sys.stderr)
        return 2
    except ValuesError as exc:
        print(f"fg service call: {exc}", file=sys.stderr)
        return 2
    with cli_node("service", args.backend) as node:
        name = node.resolve_service_name(args.service_name)
        client = node.create_client(srv_type, name)
        if not node.context.wait_until(client.service_is_ready, min(args.wait, 1.0)):
            print("waiting for service to become available...", flush=True)
            if not node.context.wait_until(client.service_is_ready, args.timeout):
                print(f"fg service call: {name} is not available", file=sys.stderr)
                return 1
        print(f"requester: making request: {request!r}\n", flush=True)
        future = client.call_async(request)
        if not node.context.wait_until(future.done, args.timeout):
            print(f"fg service call: {name} did not answer", file=sys.stderr)
            return 1
        print(f"response:\n{future.result()!r}\n")
        return 0
