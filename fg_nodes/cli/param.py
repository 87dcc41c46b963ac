"""``fg param``: list, get, set, describe, dump and load node parameters, like ``ros2 param``.

Values on the command line follow ros2param's YAML rules: ``true`` is a bool,
``1`` an integer, ``1.0`` a double, ``[1.0, 2.0]`` a double array and
``'!!str off'`` the string "off". Everything goes through the target node's
parameter services.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import yaml

from fg_nodes.cli._graph import add_backend_option, add_backend_to_subcommands, cli_node
from fg_nodes.runtime.param_client import ParameterClient, ParameterServiceError
from fg_nodes.runtime.parameters import (
    TYPE_NAMES,
    Parameter,
    ParameterError,
    ParameterType,
    load_params_file,
    node_key_matches,
    parse_value_string,
)

_VALUE_WORDS = {
    ParameterType.BOOL: "Boolean value is",
    ParameterType.INTEGER: "Integer value is",
    ParameterType.DOUBLE: "Double value is",
    ParameterType.STRING: "String value is",
    ParameterType.BYTE_ARRAY: "Byte values are",
    ParameterType.BOOL_ARRAY: "Boolean values are",
    ParameterType.INTEGER_ARRAY: "Integer values are",
    ParameterType.DOUBLE_ARRAY: "Double values are",
    ParameterType.STRING_ARRAY: "String values are",
}


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="fg param", description=__doc__.splitlines()[0])
    add_backend_option(p)
    p.add_argument(
        "--timeout", type=float, default=5.0, help="seconds to wait for a node (default 5)"
    )
    sub = p.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("list", help="names of a node's parameters (every node's without a name)")
    s.add_argument("node", nargs="?", help="fully qualified node name, e.g. /sequencer")
    s.add_argument("--filter", default=None, help="only names containing this text")
    s = sub.add_parser("get", help="a parameter's value")
    s.add_argument("node")
    s.add_argument("name")
    s = sub.add_parser("set", help="set a parameter (value in YAML syntax)")
    s.add_argument("node")
    s.add_argument("name")
    s.add_argument("value")
    s = sub.add_parser("describe", help="a parameter's type, description and constraints")
    s.add_argument("node")
    s.add_argument("names", nargs="+")
    s = sub.add_parser("dump", help="all parameters of a node as a params YAML file")
    s.add_argument("node")
    s.add_argument("--output", "-o", default=None, help="write to this file instead of stdout")
    s = sub.add_parser("load", help="set parameters from a params YAML file")
    s.add_argument("node")
    s.add_argument("file")
    add_backend_to_subcommands(sub)
    return p


def main(argv: list[str]) -> int:
    """Run ``fg param``; returns the exit status."""
    args = _parser().parse_args(argv)
    try:
        with cli_node("param", args.backend) as node:
            return _run(node, args)
    except (ParameterServiceError, ParameterError) as exc:
        print(f"fg param: {exc}", file=sys.stderr)
        return 1


def _client(node: Any, target: str, timeout: float) -> ParameterClient:
    client = ParameterClient(node, target)
    if not client.wait_for_services(timeout):
        reason = client.unreachable_reason()
        client.destroy()
        if reason:
            raise ParameterServiceError(f"Node {client.target} cannot be reached: {reason}")
        raise ParameterServiceError(f"Node not found: {client.target}")
    return client


def _run(node: Any, args: argparse.Namespace) -> int:
    if args.cmd == "list":
        targets = [args.node] if args.node else _all_nodes(node, args.timeout)
        for t in targets:
            names = _client(node, t, args.timeout).list_sync(timeout_sec=args.timeout)
            print(f"{t if t.startswith('/') else '/' + t}:")
            for n in names:
                if args.filter is None or args.filter in n:
                    print(f"  {n}")
        return 0
    client = _client(node, args.node, args.timeout)
    if args.cmd == "get":
        ((ptype, value),) = client.get_sync([args.name], args.timeout)
        if ptype == ParameterType.NOT_SET:
            print("Parameter not set.", file=sys.stderr)
            return 1
        print(f"{_VALUE_WORDS[ptype]}: {value}")
        return 0
    if args.cmd == "set":
        value = parse_value_string(args.value)
        (result,) = client.set_sync([Parameter(args.name, value=value)], args.timeout)
        if result.successful:
            print("Set parameter successful")
            return 0
        print(
            "Set parameter failed" + (f": {result.reason}" if result.reason else ""),
            file=sys.stderr,
        )
        return 1
    if args.cmd == "describe":
        for d in client.describe_sync(args.names, args.timeout):
            _print_descriptor(d)
        return 0
    if args.cmd == "dump":
        names = client.list_sync(timeout_sec=args.timeout)
        values = client.get_sync(names, args.timeout)
        params = {n: v for n, (_t, v) in zip(names, values, strict=True)}
        text = yaml.safe_dump({client.target: {"ros__parameters": _nest(params)}}, sort_keys=True)
        if args.output:
            Path(args.output).write_text(text)
        else:
            print(text, end="")
        return 0
    if args.cmd == "load":
        doc = load_params_file(args.file)
        to_set: dict[str, Any] = {}
        for key, params in doc.items():
            if node_key_matches(key, client.target):
                to_set.update(params)
        if not to_set:
            print(f"fg param: {args.file} has no parameters for {client.target}", file=sys.stderr)
            return 1
        # a read-only parameter the file gives its current value (a dump of the same node
        # holds them all) is not a change: it is skipped, not refused
        names = list(to_set)
        descriptors = client.describe_sync(names, args.timeout)
        read_only = [n for n, d in zip(names, descriptors, strict=True) if d.read_only]
        if read_only:
            current = client.get_sync(read_only, args.timeout)
            for n, (_t, value) in zip(read_only, current, strict=True):
                if value == to_set[n]:
                    del to_set[n]
                    print(f"Set parameter {n} skipped: read-only and already {value!r}")
        if not to_set:
            return 0
        results = client.set_sync([Parameter(n, value=v) for n, v in to_set.items()], args.timeout)
        status = 0
        for n, r in zip(to_set, results, strict=True):
            if r.successful:
                print(f"Set parameter {n} successful")
            else:
                print(f"Set parameter {n} failed: {r.reason}", file=sys.stderr)
                status = 1
        return status
    raise AssertionError(args.cmd)


def _all_nodes(node: Any, timeout: float) -> list[str]:
    node.context.wait_until(lambda: bool(node.get_node_names_and_namespaces()), min(timeout, 1.0))
    me = node.get_fully_qualified_name()
    out = []
    for name, ns in node.get_node_names_and_namespaces():
        fqn = f"/{name}" if ns == "/" else f"{ns}/{name}"
        if fqn != me and not name.startswith("_"):
            out.append(fqn)
    return sorted(out)


def _nest(flat: dict[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for name, value in flat.items():
        parts = name.split(".")
        d = out
        for p in parts[:-1]:
            d = d.setdefault(p, {})
        d[parts[-1]] = value
    return out


def _print_descriptor(d: Any) -> None:
    print(f"Parameter name: {d.name}")
    print(f"  Type: {TYPE_NAMES[ParameterType(int(d.type))]}")
    if d.description:
        print(f"  Description: {d.description}")
    constraints = []
    if d.read_only:
        constraints.append("    Read only: true")
    for r in d.floating_point_range:
        constraints += [f"    Min value: {r.from_value}", f"    Max value: {r.to_value}"]
        if r.step:
            constraints.append(f"    Step: {r.step}")
    for r in d.integer_range:
        constraints += [f"    Min value: {r.from_value}", f"    Max value: {r.to_value}"]
        if r.step:
            constraints.append(f"    Step: {r.step}")
    if d.additional_constraints:
        constraints.append(f"    {d.additional_constraints}")
    if constraints:
        print("  Constraints:")
        print("\n".join(constraints))
