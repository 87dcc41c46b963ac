"""A plain rclpy program: what rcl's ``~/get_type_description`` says of some types (JSON).

Run by ``test_rclpy_type_description.py`` with the loopback Fast DDS profile: one node
publishes each type named on the command line (``pkg/msg/Type=RIHS01_...``), another asks
the first for each description by that hash and prints one JSON line: type name -> the
description as plain data. rcl looks the type up by hash, so a wrong hash fails the request.
"""

from __future__ import annotations

import importlib
import json
import sys
from typing import Any

import rclpy
from rclpy.node import Node
from type_description_interfaces.srv import GetTypeDescription


def _individual(d: Any) -> dict[str, Any]:
    return {
        "type_name": d.type_name,
        "fields": [
            {
                "name": f.name,
                "type": {
                    "type_id": int(f.type.type_id),
                    "capacity": int(f.type.capacity),
                    "string_capacity": int(f.type.string_capacity),
                    "nested_type_name": f.type.nested_type_name,
                },
                "default_value": f.default_value,
            }
            for f in d.fields
        ],
    }


def main() -> int:
    rclpy.init()
    owner, asker = Node("described"), Node("asker")
    wanted = dict(arg.split("=", 1) for arg in sys.argv[1:])
    for name in wanted:
        pkg, _msg, cls = name.split("/")
        owner.create_publisher(getattr(importlib.import_module(f"{pkg}.msg"), cls), "/td/" + cls, 1)
    cli = asker.create_client(GetTypeDescription, "/described/get_type_description")
    executor = rclpy.executors.SingleThreadedExecutor()
    executor.add_node(owner)
    executor.add_node(asker)
    if not cli.wait_for_service(timeout_sec=60.0):
        print("no ~/get_type_description service", file=sys.stderr)
        return 1
    out: dict[str, Any] = {}
    for name, type_hash in wanted.items():
        req = GetTypeDescription.Request(
            type_name=name, type_hash=type_hash, include_type_sources=False
        )
        fut = cli.call_async(req)
        executor.spin_until_future_complete(fut, timeout_sec=60.0)
        res = fut.result()
        if res is None or not res.successful:
            print(f"{name}: {getattr(res, 'failure_reason', 'no reply')}", file=sys.stderr)
            return 1
        out[name] = {
            "type_description": _individual(res.type_description.type_description),
            "referenced_type_descriptions": [
                _individual(r) for r in res.type_description.referenced_type_descriptions
            ],
        }
    print(json.dumps(out))
    rclpy.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
