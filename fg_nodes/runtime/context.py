"""Contexts: one per middleware session, holding the ROS arguments and the work queue.

A context owns the transport (how messages, requests and replies travel) and
a queue of ready work items that an executor runs one at a time on its
thread. Transports that receive on other threads (DDS listeners) put items on
the same queue, so callbacks always run on the executor thread, in order.
"""

from __future__ import annotations

import contextlib
import importlib
import random
import threading
from abc import ABC, abstractmethod
from collections import deque
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import fg_msgs_py
from fg_nodes.runtime.args import parse_ros_args

if TYPE_CHECKING:
    from fg_nodes.runtime.node import Client, Node, Service, Subscription, Timer
    from fg_nodes.runtime.qos import QoSProfile

WorkItem = tuple[int, "Node", Any, Callable[[], None]]


class Context(ABC):
    """Base of the inproc and dds contexts: node registry, ROS args, the work queue.

    Work items are ``(seq, node, entity, fn)``; ``entity`` groups items that must
    run in order (one subscription's messages). With ``shuffle_seed`` set the
    executor picks among the entities' oldest items at random: a test of
    independence from callback order.
    """

    backend_name = "base"
    #: True if subscriptions may take types known only from their description, raw
    supports_dynamic_types = False

    def __init__(
        self, args: Sequence[str] | None = None, *, shuffle_seed: int | None = None
    ) -> None:
        self.ros_args, self.unparsed_args = parse_ros_args(list(args or []))
        self._ok = True
        self._nodes: list[Node] = []
        self._queue: deque[WorkItem] = deque()
        self._cv = threading.Condition()
        self._seq = 0
        self._rng = random.Random(shuffle_seed) if shuffle_seed is not None else None
        self._shutdown_callbacks: list[Callable[[], None]] = []
        if self.ros_args.default_log_level:
            from fg_nodes.runtime.logging import set_default_level

            set_default_level(self.ros_args.default_log_level)

    def describe(self) -> str:
        """One line for logs: the backend and the middleware under it."""
        return f"{self.backend_name} backend"

    # -- lifecycle ----------------------------------------------------------------
    def ok(self) -> bool:
        """True until shut down."""
        return self._ok

    def shutdown(self) -> None:
        """Stop the context: destroy its nodes and wake any waiting executor."""
        if not self._ok:
            return
        for node in list(self._nodes):
            node.destroy_node()
        self._ok = False
        for cb in self._shutdown_callbacks:
            cb()
        with self._cv:
            self._cv.notify_all()

    def on_shutdown(self, callback: Callable[[], None]) -> None:
        """Run ``callback()`` when the context shuts down."""
        self._shutdown_callbacks.append(callback)

    def register_node(self, node: Node) -> None:
        """Add a node to the graph."""
        fqn = node.get_fully_qualified_name()
        if any(n.get_fully_qualified_name() == fqn for n in self._nodes):
            node.get_logger().warning(f"a node named {fqn} already exists in this context")
        self._nodes.append(node)

    def unregister_node(self, node: Node) -> None:
        """Remove a node from the graph."""
        if node in self._nodes:
            self._nodes.remove(node)

    @property
    def nodes(self) -> list[Node]:
        """Nodes created in this context."""
        return list(self._nodes)

    # -- work queue ----------------------------------------------------------------
    def post(self, node: Node, entity: Any, fn: Callable[[], None]) -> None:
        """Queue ``fn`` to run on the executor thread for ``node`` (thread safe)."""
        with self._cv:
            self._seq += 1
            self._queue.append((self._seq, node, entity, fn))
            self._cv.notify()

    def take(self, nodes: set[Node]) -> Callable[[], None] | None:
        """Remove and return the next work item for one of ``nodes`` (None if none is ready)."""
        with self._cv:
            if not self._queue:
                return None
            if self._rng is None:
                for i, item in enumerate(self._queue):
                    if item[1] in nodes:
                        del self._queue[i]
                        return item[3]
                return None
            heads: dict[int, int] = {}
            for i, item in enumerate(self._queue):
                if item[1] in nodes and id(item[2]) not in heads:
                    heads[id(item[2])] = i
            if not heads:
                return None
            i = self._rng.choice(sorted(heads.values()))
            item = self._queue[i]
            del self._queue[i]
            return item[3]

    def has_work(self, nodes: set[Node]) -> bool:
        """True if an item for one of ``nodes`` is queued."""
        with self._cv:
            return any(item[1] in nodes for item in self._queue)

    def wait_for_work(self, timeout_s: float) -> None:
        """Block up to ``timeout_s`` for new work (returns at once if some is queued)."""
        if timeout_s <= 0:
            return
        with self._cv:
            if self._queue or not self._ok:
                return
            self._cv.wait(timeout_s)

    def settle(self) -> bool:
        """Wait briefly for work still in transit inside the middleware; True if some arrived.

        An executor asks before it calls the graph idle. In-process delivery is
        immediate (nothing in transit); a backend whose messages pass through a DDS
        participant first, even between nodes of one process, waits a moment.
        """
        return False

    def wait_until(self, predicate: Callable[[], bool], timeout_sec: float | None) -> bool:
        """Run this context's work until ``predicate()`` is true or the timeout passes."""
        from fg_nodes.runtime.executors import executor_for_context

        return executor_for_context(self).spin_until(predicate, timeout_sec)

    # -- timers and sim time -------------------------------------------------------
    def notify_timer(self, timer: Timer) -> None:  # noqa: B027 - optional hook
        """A timer was created (executors look at node timers themselves)."""

    def notify_clock(self, node: Node) -> None:  # noqa: B027 - optional hook
        """A node's sim clock advanced (sim-time timers may now be ready)."""

    # -- transport: implemented by backends ----------------------------------------
    @abstractmethod
    def create_publisher_handle(
        self, node: Node, topic: str, msg_type: type, qos: QoSProfile
    ) -> Any:
        """Return an object with ``publish(msg)``, ``subscription_count()``, ``destroy()``."""

    @abstractmethod
    def create_subscription_handle(self, node: Node, sub: Subscription) -> Any:
        """Return an object with ``publisher_count()``, ``destroy()``; deliver via ``post``."""

    @abstractmethod
    def create_service_handle(self, node: Node, srv: Service) -> Any:
        """Return an object with ``destroy()``; run requests via ``post``."""

    @abstractmethod
    def create_client_handle(self, node: Node, cli: Client) -> Any:
        """Return a handle: ``send(request, future)``, ``service_is_ready()``, ``destroy()``.

        Replies complete the future through ``post``.
        """

    @abstractmethod
    def topic_names_and_types(self) -> list[tuple[str, list[str]]]:
        """Every topic with its ROS type names."""

    @abstractmethod
    def node_names_and_namespaces(self) -> list[tuple[str, str]]:
        """Every node in the graph."""

    @abstractmethod
    def count_publishers(self, topic: str) -> int:
        """Publishers on ``topic``."""

    @abstractmethod
    def count_subscribers(self, topic: str) -> int:
        """Subscribers on ``topic``."""

    @abstractmethod
    def endpoints_info(self, topic: str, *, publishers: bool) -> list[Any]:
        """``TopicEndpointInfo`` of the publishers (or subscriptions) of ``topic``."""

    def _local_node(self, node_name: str, node_namespace: str) -> Node | None:
        for n in self._nodes:
            if n.get_name() == node_name and n.get_namespace() == node_namespace:
                return n
        return None

    def publisher_names_and_types_by_node(
        self, node_name: str, node_namespace: str
    ) -> list[tuple[str, list[str]]]:
        """Topics a node publishes, with types (this process's nodes; dds sees all)."""
        n = self._local_node(node_name, node_namespace)
        return _names_types([(p.topic_name, p.msg_type) for p in n.publishers] if n else [])

    def subscriber_names_and_types_by_node(
        self, node_name: str, node_namespace: str
    ) -> list[tuple[str, list[str]]]:
        """Topics a node subscribes to, with types."""
        n = self._local_node(node_name, node_namespace)
        return _names_types([(s.topic_name, s.msg_type) for s in n.subscriptions] if n else [])

    def service_names_and_types_by_node(
        self, node_name: str, node_namespace: str
    ) -> list[tuple[str, list[str]]]:
        """Services a node serves, with types."""
        n = self._local_node(node_name, node_namespace)
        return _names_types([(s.srv_name, s.srv_type) for s in n.services] if n else [])

    def service_names_and_types(self) -> list[tuple[str, list[str]]]:
        """Every service with its ROS type names."""
        return []


class QueuedSubscription:
    """A subscription's undelivered messages, run one by one through the context's queue.

    KEEP_LAST keeps at most ``depth`` messages (the oldest is dropped, as DDS does);
    KEEP_ALL keeps every one. Single-threaded: deliveries come from the executor's
    thread (the inproc bus, rclpy's callbacks inside the executor's wait).
    """

    def __init__(self, ctx: Context, node: Node, sub: Subscription) -> None:
        from fg_nodes.runtime.qos import HistoryPolicy

        self.ctx, self.node, self.sub = ctx, node, sub
        qos = sub.qos_profile
        depth = None if qos.history == HistoryPolicy.KEEP_ALL else qos.depth
        self.pending: deque[Any] = deque(maxlen=depth)
        self.alive = True

    def deliver(self, msg: Any) -> None:
        """Queue ``msg``; one work item runs it unless it only replaced the oldest."""
        dropped = self.pending.maxlen is not None and len(self.pending) == self.pending.maxlen
        self.pending.append(msg)
        if not dropped:
            self.ctx.post(self.node, self, self._run)

    def _run(self) -> None:
        if self.alive and self.pending:
            msg = self.pending.popleft()
            if self.sub.raw and not isinstance(msg, bytes):
                msg = fg_msgs_py.serialize(msg)
            self.sub.callback(msg)


def _names_types(pairs: list[tuple[str, Any]]) -> list[tuple[str, list[str]]]:
    out: dict[str, set[str]] = {}
    for name, t in pairs:
        out.setdefault(name, set()).add(str(getattr(t, "__ros_type__", t.__name__)))
    return sorted((name, sorted(ts)) for name, ts in out.items())


# -- backend registry and the default context -------------------------------------

_BACKENDS: dict[str, Callable[..., Context]] = {}
_default: Context | None = None


def register_backend(name: str, factory: Callable[..., Context]) -> None:
    """Make a context factory available as ``init(backend=name)``."""
    _BACKENDS[name] = factory


def available_backends() -> list[str]:
    """Names accepted by ``init(backend=...)``."""
    _load_builtin_backends()
    return sorted(_BACKENDS)


def _load_builtin_backends() -> None:
    if "inproc" not in _BACKENDS:
        from fg_nodes.runtime import inproc  # noqa: F401  (registers itself)
    if "dds" not in _BACKENDS:
        with contextlib.suppress(ImportError):
            importlib.import_module("fg_nodes.runtime.dds")
    if "rclpy" not in _BACKENDS:
        # registers itself; rclpy is imported only when a context is created
        importlib.import_module("fg_nodes.runtime.rclpy_backend")


def resolve_backend_name(backend: str | None) -> str:
    """The backend ``create_context(backend=backend)`` uses.

    ``backend``, else ``$FG_BACKEND``; ``auto`` or nothing means ``rclpy`` where
    fg_msgs_py hands out rosidl classes (a sourced ROS 2 environment, see
    ``fg_msgs_py.rosidl_enabled``) and ``inproc`` elsewhere, so a context never
    meets message classes of another backend.
    """
    import os

    from fg_msgs_py import rosidl_enabled

    name = (backend or os.environ.get("FG_BACKEND", "")).strip().lower()
    if name in ("", "auto"):
        return "rclpy" if rosidl_enabled() else "inproc"
    return name


def create_context(
    args: Sequence[str] | None = None, *, backend: str | None = None, **kwargs: Any
) -> Context:
    """Create a context of the named backend (default: see :func:`resolve_backend_name`)."""
    _load_builtin_backends()
    name = resolve_backend_name(backend)
    if name not in _BACKENDS:
        raise ValueError(
            f"unknown runtime backend {name!r}; available: {', '.join(sorted(_BACKENDS))}"
        )
    return _BACKENDS[name](args, **kwargs)


def init(
    *,
    args: Sequence[str] | None = None,
    context: Context | None = None,
    backend: str | None = None,
    **kwargs: Any,
) -> Context:
    """``rclpy.init``: create (or install) the default context."""
    global _default
    if context is not None:
        _default = context
        return context
    if _default is not None and _default.ok():
        raise RuntimeError("init() called twice without shutdown()")
    _default = create_context(args, backend=backend, **kwargs)
    return _default


def get_default_context() -> Context:
    """The context made by ``init()``; raises if there is none."""
    if _default is None:
        raise RuntimeError("no context: call fg_nodes.runtime.init() first")
    return _default


def shutdown(*, context: Context | None = None) -> None:
    """``rclpy.shutdown``."""
    global _default
    ctx = context or _default
    if ctx is None:
        raise RuntimeError("shutdown() without init()")
    ctx.shutdown()
    if ctx is _default:
        _default = None


def ok(*, context: Context | None = None) -> bool:
    """``rclpy.ok``."""
    ctx = context or _default
    return ctx is not None and ctx.ok()
