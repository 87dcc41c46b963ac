"""A plain rclpy program (no fg_nodes) that talks to a node's parameters as ``ros2 param`` does.

``python rclpy_param_probe.py /node_name`` waits for the node's six parameter
services with ``rclpy.parameter_client.AsyncParameterClient``, lists its
parameters, describes them, picks the first writable double (or double array) with a
range, sets it to its own value (accepted) and past its range (refused), reads
it back, and prints
one JSON object with what happened. Exit status 0 unless the node never came.
"""

from __future__ import annotations

import json
import sys
from typing import Any

import rclpy
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter_client import AsyncParameterClient


def _wait(ex: SingleThreadedExecutor, future: Any, timeout: float = 30.0) -> Any:
    ex.spin_until_future_complete(future, timeout_sec=timeout)
    if not future.done():
        raise TimeoutError("no reply")
    return future.result()


def main(target: str) -> int:
    rclpy.init()
    node = Node("rclpy_param_probe")
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    client = AsyncParameterClient(node, target)
    out: dict[str, Any] = {"target": target}
    try:
        if not client.wait_for_services(timeout_sec=60.0):
            out["error"] = "services not ready"
            print(json.dumps(out))
            return 1
        names = list(_wait(ex, client.list_parameters()).result.names)
        out["names"] = sorted(names)
        descs = _wait(ex, client.describe_parameters(names)).descriptors
        values = _wait(ex, client.get_parameters(names)).values
        pick = None
        for d, v in zip(descs, values, strict=True):
            if d.read_only or not (d.floating_point_range or d.integer_range):
                continue
            if d.type in (ParameterType.PARAMETER_DOUBLE, ParameterType.PARAMETER_DOUBLE_ARRAY):
                pick = (d, v)
                break
        if pick is None:
            out["picked"] = None
        else:
            d, v = pick
            out["picked"] = d.name
            out["description"] = d.description
            hi = d.floating_point_range[0].to_value
            past = ParameterValue(type=d.type)
            if d.type == ParameterType.PARAMETER_DOUBLE:
                out["value"] = v.double_value
                past.double_value = hi + 1.0
            else:
                out["value"] = list(v.double_array_value)
                past.double_array_value = [hi + 1.0, *list(v.double_array_value)[1:]]
            res_same = _wait(ex, client.set_parameters([Parameter(name=d.name, value=v)]))
            res_past = _wait(ex, client.set_parameters([Parameter(name=d.name, value=past)]))
            r0, r1 = res_same.results[0], res_past.results[0]
            out["set_same"] = [bool(r0.successful), r0.reason]
            out["set_past_range"] = [bool(r1.successful), r1.reason]
            after = _wait(ex, client.get_parameters([d.name])).values[0]
            out["after"] = (
                after.double_value
                if d.type == ParameterType.PARAMETER_DOUBLE
                else list(after.double_array_value)
            )
        print(json.dumps(out))
        return 0
    finally:
        node.destroy_node()
        rclpy.shutdown()


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1]))
