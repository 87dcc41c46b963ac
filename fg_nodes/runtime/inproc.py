"""The ``inproc`` backend: every node in one process, one deterministic executor.

Messages are passed by reference, without serialization (a publisher hands
ownership of a message to the middleware and must not change it afterwards).
Delivery follows the QoS rules that matter for results: a subscription keeps
at most ``depth`` undelivered messages (KEEP_LAST), transient-local publishers
replay their last ``depth`` messages to late subscribers, incompatible
reliability/durability pairs do not match. Every callback runs through the
context's work queue in publication order, or in a seeded random order
across subscriptions (``shuffle_seed``) to show results do not depend on it.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import fg_msgs_py
from fg_nodes.runtime.context import Context, QueuedSubscription, register_backend
from fg_nodes.runtime.qos import DurabilityPolicy, QoSProfile, compatible

if TYPE_CHECKING:
    from fg_nodes.runtime.node import Client, Future, Node, Service, Subscription


def _type_name(t: type) -> str:
    return str(getattr(t, "__ros_type__", f"{t.__module__}.{t.__qualname__}"))


class _Pub:
    def __init__(
        self, ctx: InprocContext, node: Node, topic: str, msg_type: type, qos: QoSProfile
    ) -> None:
        self.ctx, self.node, self.topic, self.msg_type, self.qos = ctx, node, topic, msg_type, qos
        keep = qos.depth if qos.durability == DurabilityPolicy.TRANSIENT_LOCAL else 0
        self.history: deque[Any] = deque(maxlen=keep) if keep else deque(maxlen=1)
        self.latched = keep > 0

    def publish(self, msg: Any) -> None:
        if isinstance(msg, (bytes, bytearray, memoryview)):  # serialized: carried as a message
            msg = fg_msgs_py.deserialize(msg, self.msg_type)
        if self.latched:
            self.history.append(msg)
        for sub in list(self.ctx._subs.get(self.topic, [])):
            if compatible(self.qos, sub.sub.qos_profile):
                sub.deliver(msg)

    def subscription_count(self) -> int:
        return sum(
            1 for s in self.ctx._subs.get(self.topic, []) if compatible(self.qos, s.sub.qos_profile)
        )

    def destroy(self) -> None:
        pubs = self.ctx._pubs.get(self.topic, [])
        if self in pubs:
            pubs.remove(self)


class _Sub(QueuedSubscription):
    ctx: InprocContext

    def publisher_count(self) -> int:
        return sum(
            1
            for p in self.ctx._pubs.get(self.sub.topic_name, [])
            if compatible(p.qos, self.sub.qos_profile)
        )

    def destroy(self) -> None:
        self.alive = False
        subs = self.ctx._subs.get(self.sub.topic_name, [])
        if self in subs:
            subs.remove(self)


class _Srv:
    def __init__(self, ctx: InprocContext, node: Node, srv: Service) -> None:
        self.ctx, self.node, self.srv = ctx, node, srv

    def destroy(self) -> None:
        if self.ctx._services.get(self.srv.srv_name) is self:
            del self.ctx._services[self.srv.srv_name]


class _Cli:
    def __init__(self, ctx: InprocContext, node: Node, cli: Client) -> None:
        self.ctx, self.node, self.cli = ctx, node, cli

    def send(self, request: Any, future: Future) -> None:
        server = self.ctx._services.get(self.cli.srv_name)
        if server is None:
            future.set_exception(RuntimeError(f"service {self.cli.srv_name} is not available"))
            return

        def handle() -> None:
            try:
                response = server.srv.handle_request(request)
            except Exception as exc:  # the server's failure is reported to the caller
                server.node.get_logger().error(f"service {self.cli.srv_name} failed: {exc!r}")
                err = RuntimeError(f"service {self.cli.srv_name} failed: {exc}")
                self.ctx.post(self.node, self, lambda: future.set_exception(err))
                return
            self.ctx.post(self.node, self, lambda: future.set_result(response))

        self.ctx.post(server.node, server, handle)

    def service_is_ready(self) -> bool:
        return self.cli.srv_name in self.ctx._services

    def destroy(self) -> None:
        pass


class InprocContext(Context):
    """All nodes in one process on an in-memory bus."""

    backend_name = "inproc"

    def __init__(
        self, args: Sequence[str] | None = None, *, shuffle_seed: int | None = None
    ) -> None:
        super().__init__(args, shuffle_seed=shuffle_seed)
        self._pubs: dict[str, list[_Pub]] = {}
        self._subs: dict[str, list[_Sub]] = {}
        self._services: dict[str, _Srv] = {}

    def wait_for_work(self, timeout_s: float) -> None:
        """Nothing outside the executor can produce work in-process: sleep only for timers."""
        if timeout_s > 0 and not self._queue and self._ok:
            import time

            time.sleep(min(timeout_s, 0.01))

    def create_publisher_handle(
        self, node: Node, topic: str, msg_type: type, qos: QoSProfile
    ) -> Any:
        others: list[Any] = [
            *self._pubs.get(topic, []),
            *(s.sub for s in self._subs.get(topic, [])),
        ]
        for other in others:
            other_type = other.msg_type
            if other_type is not msg_type and _type_name(other_type) != _type_name(msg_type):
                raise TypeError(
                    f"topic {topic} already carries {_type_name(other_type)}; cannot publish"
                    f" {_type_name(msg_type)}"
                )
        pub = _Pub(self, node, topic, msg_type, qos)
        self._pubs.setdefault(topic, []).append(pub)
        return pub

    def create_subscription_handle(self, node: Node, sub: Subscription) -> Any:
        handle = _Sub(self, node, sub)
        self._subs.setdefault(sub.topic_name, []).append(handle)
        if sub.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL:
            for pub in self._pubs.get(sub.topic_name, []):
                if pub.latched and compatible(pub.qos, sub.qos_profile):
                    for msg in pub.history:
                        handle.deliver(msg)
        return handle

    def create_service_handle(self, node: Node, srv: Service) -> Any:
        if srv.srv_name in self._services:
            raise RuntimeError(f"service {srv.srv_name} is already served in this context")
        handle = _Srv(self, node, srv)
        self._services[srv.srv_name] = handle
        return handle

    def create_client_handle(self, node: Node, cli: Client) -> Any:
        return _Cli(self, node, cli)

    def topic_names_and_types(self) -> list[tuple[str, list[str]]]:
        out: dict[str, set[str]] = {}
        for topic, pubs in self._pubs.items():
            for p in pubs:
                out.setdefault(topic, set()).add(_type_name(p.msg_type))
        for topic, subs in self._subs.items():
            for s in subs:
                out.setdefault(topic, set()).add(_type_name(s.sub.msg_type))
        return sorted((t, sorted(ts)) for t, ts in out.items())

    def service_names_and_types(self) -> list[tuple[str, list[str]]]:
        return sorted((n, [_type_name(s.srv.srv_type)]) for n, s in self._services.items())

    def node_names_and_namespaces(self) -> list[tuple[str, str]]:
        return sorted((n.get_name(), n.get_namespace()) for n in self._nodes)

    def endpoints_info(self, topic: str, *, publishers: bool) -> list[Any]:
        from fg_nodes.runtime.node import TopicEndpointInfo

        if publishers:
            ends = [(p.node, p.msg_type, p.qos) for p in self._pubs.get(topic, [])]
        else:
            ends = [(s.node, s.sub.msg_type, s.sub.qos_profile) for s in self._subs.get(topic, [])]
        return [
            TopicEndpointInfo(
                n.get_name(), n.get_namespace(), _type_name(t), q, getattr(t, "__type_hash__", "")
            )
            for n, t, q in ends
        ]

    def count_publishers(self, topic: str) -> int:
        return len(self._pubs.get(topic, []))

    def count_subscribers(self, topic: str) -> int:
        return len(self._subs.get(topic, []))


register_backend("inproc", InprocContext)
