"""``~/get_type_description``: every Jazzy node describes the types it uses, as rcl does.

A node serves ``type_description_interfaces/srv/GetTypeDescription`` when its read-only
parameter ``start_type_description_service`` is true (the default). It answers for the
message and service types of its own publishers, subscriptions, services and clients,
looked up by type hash: the description of the type and of every type it refers to
(``fg_msgs_py.description``), and with ``include_type_sources`` their ``.msg`` texts. On
the rclpy backend rcl serves the service itself, for the rclpy node under the seam's node.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from fg_nodes.runtime.node import Node

PARAMETER = "start_type_description_service"
SERVICE_SUFFIX = "get_type_description"

#: failure reasons, as rcl words them
NOT_IN_USE = "Type not currently in use by this node"
NAME_MISMATCH = "Type name does not match the type hash"


class TypeDescriptionService:
    """Serves ``~/get_type_description`` for one node."""

    def __init__(self, node: Node) -> None:
        from fg_msgs_py.type_description_interfaces.srv import GetTypeDescription

        self._node = node
        node.create_service(GetTypeDescription, f"~/{SERVICE_SUFFIX}", self._describe)

    def types_in_use(self) -> dict[str, str]:
        """Type hash -> type name of everything the node publishes, takes, serves or calls."""
        return {h: c.__ros_type__ for h, c in self._classes_in_use().items()}

    def _classes_in_use(self) -> dict[str, Any]:
        ents = self._node._entities
        classes: list[Any] = [p.msg_type for p in ents.publishers]
        classes += [s.msg_type for s in ents.subscriptions]
        classes += [s.srv_type for s in ents.services]
        classes += [c.srv_type for c in ents.clients]
        return {c.__type_hash__: c for c in classes}

    def _describe(self, request: Any, response: Any) -> Any:
        from fg_msgs_py.description import description_msg, type_description_msg, type_sources

        cls = self._classes_in_use().get(request.type_hash)
        name = None if cls is None else cls.__ros_type__
        if name is None:
            response.successful = False
            response.failure_reason = NOT_IN_USE
            return response
        if request.type_name != name:
            response.successful = False
            response.failure_reason = NAME_MISMATCH
            return response
        dynamic = getattr(cls, "_FG_DYNAMIC", None)  # a type known from its description
        if dynamic is not None:
            response.type_description = description_msg(dynamic.description)
            if request.include_type_sources:
                response.type_sources = dynamic.type_sources()
        else:
            response.type_description = type_description_msg(name)
            if request.include_type_sources:
                response.type_sources = type_sources(name)
        response.successful = True
        return response
