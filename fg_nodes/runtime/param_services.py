"""The six ROS 2 parameter services every node serves, as rclpy's ParameterService does.

``~/describe_parameters``, ``~/get_parameter_types``, ``~/get_parameters``,
``~/list_parameters``, ``~/set_parameters``, ``~/set_parameters_atomically``,
with the ``rcl_interfaces`` service types. ``fg param`` and ``ros2 param``
talk to nodes only through these.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from fg_nodes.runtime.parameters import (
    Parameter,
    ParameterError,
    ParameterType,
    value_to_msg,
)

if TYPE_CHECKING:
    from fg_nodes.runtime.node import Node

SERVICE_SUFFIXES = (
    "describe_parameters",
    "get_parameter_types",
    "get_parameters",
    "list_parameters",
    "set_parameters",
    "set_parameters_atomically",
)


def _srv(name: str) -> Any:
    from fg_msgs_py.rcl_interfaces import srv

    return getattr(srv, name)


class ParameterService:
    """Serves a node's parameters over its parameter services."""

    def __init__(self, node: Node) -> None:
        self._node = node
        node.create_service(_srv("DescribeParameters"), "~/describe_parameters", self._describe)
        node.create_service(_srv("GetParameterTypes"), "~/get_parameter_types", self._get_types)
        node.create_service(_srv("GetParameters"), "~/get_parameters", self._get)
        node.create_service(_srv("ListParameters"), "~/list_parameters", self._list)
        node.create_service(_srv("SetParameters"), "~/set_parameters", self._set)
        node.create_service(
            _srv("SetParametersAtomically"), "~/set_parameters_atomically", self._set_atomically
        )

    def _describe(self, request: Any, response: Any) -> Any:
        from fg_msgs_py.rcl_interfaces.msg import ParameterDescriptor

        out = []
        for name in request.names:
            if self._node.has_parameter(name):
                out.append(self._node.describe_parameter(name))
            else:
                out.append(ParameterDescriptor(name=name))
        response.descriptors = out
        return response

    def _get_types(self, request: Any, response: Any) -> Any:
        response.types = [int(t) for t in self._node.get_parameter_types(list(request.names))]
        return response

    def _get(self, request: Any, response: Any) -> Any:
        values = []
        for name in request.names:
            try:
                p = self._node.get_parameter(name)
                values.append(p.get_parameter_value())
            except ParameterError:
                values.append(value_to_msg(ParameterType.NOT_SET, None))
        response.values = values
        return response

    def _list(self, request: Any, response: Any) -> Any:
        response.result = self._node.list_parameters(list(request.prefixes), int(request.depth))
        return response

    def _params(self, request: Any) -> list[Parameter]:
        return [Parameter.from_parameter_msg(m) for m in request.parameters]

    def _set(self, request: Any, response: Any) -> Any:
        from fg_msgs_py.rcl_interfaces.msg import SetParametersResult

        try:
            params = self._params(request)
        except ParameterError as exc:
            response.results = [SetParametersResult(successful=False, reason=str(exc))]
            return response
        response.results = self._node.set_parameters(params)
        return response

    def _set_atomically(self, request: Any, response: Any) -> Any:
        from fg_msgs_py.rcl_interfaces.msg import SetParametersResult

        try:
            params = self._params(request)
        except ParameterError as exc:
            response.result = SetParametersResult(successful=False, reason=str(exc))
            return response
        response.result = self._node.set_parameters_atomically(params)
        return response
