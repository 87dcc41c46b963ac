"""A client of another node's parameter services (what ``ros2 param`` and the host board use).

Every call goes through the six ``rcl_interfaces`` services of the target
node; there is no side channel. Calls return futures; the ``*_sync`` helpers
spin the caller's context until the reply is in or the timeout passes.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from fg_nodes.runtime.parameters import Parameter, ParameterType, value_from_msg


class ParameterServiceError(RuntimeError):
    """The target node's parameter services are not reachable or did not answer in time."""


class ParameterClient:
    """Talks to the parameter services of ``target`` (a fully qualified node name)."""

    def __init__(self, node: Any, target: str) -> None:
        from fg_msgs_py.rcl_interfaces import srv

        self._node = node
        self.target = target if target.startswith("/") else "/" + target
        base = self.target
        self._srv = srv
        self._clients = {
            "describe": node.create_client(srv.DescribeParameters, f"{base}/describe_parameters"),
            "types": node.create_client(srv.GetParameterTypes, f"{base}/get_parameter_types"),
            "get": node.create_client(srv.GetParameters, f"{base}/get_parameters"),
            "list": node.create_client(srv.ListParameters, f"{base}/list_parameters"),
            "set": node.create_client(srv.SetParameters, f"{base}/set_parameters"),
            "set_atomic": node.create_client(
                srv.SetParametersAtomically, f"{base}/set_parameters_atomically"
            ),
        }

    def services_ready(self) -> bool:
        """True when all six services are matched."""
        return all(c.service_is_ready() for c in self._clients.values())

    def wait_for_services(self, timeout_sec: float = 5.0) -> bool:
        """Wait until all six services are available (as ros2param does)."""
        return bool(self._node.context.wait_until(self.services_ready, timeout_sec))

    def destroy(self) -> None:
        """Remove the clients."""
        for c in self._clients.values():
            self._node.destroy_client(c)

    # -- async ----------------------------------------------------------------------
    def list_parameters(self, prefixes: Sequence[str] = (), depth: int = 0) -> Any:
        """Future of ``ListParameters.Response``."""
        req = self._srv.ListParameters.Request(prefixes=list(prefixes), depth=depth)
        return self._clients["list"].call_async(req)

    def get_parameters(self, names: Sequence[str]) -> Any:
        """Future of ``GetParameters.Response``."""
        return self._clients["get"].call_async(self._srv.GetParameters.Request(names=list(names)))

    def describe_parameters(self, names: Sequence[str]) -> Any:
        """Future of ``DescribeParameters.Response``."""
        req = self._srv.DescribeParameters.Request(names=list(names))
        return self._clients["describe"].call_async(req)

    def set_parameters(self, params: Sequence[Parameter]) -> Any:
        """Future of ``SetParameters.Response``."""
        req = self._srv.SetParameters.Request(parameters=[p.to_parameter_msg() for p in params])
        return self._clients["set"].call_async(req)

    def set_parameters_atomically(self, params: Sequence[Parameter]) -> Any:
        """Future of ``SetParametersAtomically.Response``."""
        req = self._srv.SetParametersAtomically.Request(
            parameters=[p.to_parameter_msg() for p in params]
        )
        return self._clients["set_atomic"].call_async(req)

    # -- sync -----------------------------------------------------------------------
    def _wait(self, future: Any, timeout_sec: float) -> Any:
        if not self._node.context.wait_until(future.done, timeout_sec):
            raise ParameterServiceError(f"{self.target}: no reply within {timeout_sec} s")
        return future.result()

    def unreachable_reason(self) -> str | None:
        """Why the target's services are in the graph but cannot answer this client, if known."""
        for c in self._clients.values():
            why = getattr(c._handle, "unreachable_reason", None)
            reason = why() if callable(why) else None
            if reason:
                return str(reason)
        return None

    def _ensure(self, timeout_sec: float) -> None:
        if not self.wait_for_services(timeout_sec):
            reason = self.unreachable_reason()
            if reason:
                raise ParameterServiceError(f"node {self.target}: {reason}")
            raise ParameterServiceError(
                f"node {self.target} not found (its parameter services did not appear within"
                f" {timeout_sec} s)"
            )

    def list_sync(self, prefixes: Sequence[str] = (), timeout_sec: float = 5.0) -> list[str]:
        """Sorted parameter names."""
        self._ensure(timeout_sec)
        resp = self._wait(self.list_parameters(prefixes), timeout_sec)
        return sorted(resp.result.names)

    def get_sync(
        self, names: Sequence[str], timeout_sec: float = 5.0
    ) -> list[tuple[ParameterType, Any]]:
        """(type, value) of each name; NOT_SET for undeclared ones."""
        self._ensure(timeout_sec)
        resp = self._wait(self.get_parameters(names), timeout_sec)
        return [value_from_msg(v) for v in resp.values]

    def describe_sync(self, names: Sequence[str], timeout_sec: float = 5.0) -> list[Any]:
        """``ParameterDescriptor`` of each name."""
        self._ensure(timeout_sec)
        return list(self._wait(self.describe_parameters(names), timeout_sec).descriptors)

    def set_sync(self, params: Sequence[Parameter], timeout_sec: float = 5.0) -> list[Any]:
        """``SetParametersResult`` of each parameter."""
        self._ensure(timeout_sec)
        return list(self._wait(self.set_parameters(params), timeout_sec).results)
