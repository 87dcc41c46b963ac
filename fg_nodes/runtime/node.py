"""``Node``: the rclpy subset that the boards are written against, over any transport.

This class is the node of every backend (``inproc``, ``dds``, ``rclpy``). The transport
(delivery of messages, service calls, the graph) is the node's context; all
the ROS semantics (names and remapping, parameters and their services,
``/parameter_events``, sim time from ``/clock``, loggers) live here, once.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from fg_nodes.runtime import names
from fg_nodes.runtime.clock import Clock, ClockType, Duration, Time, stamp_ns
from fg_nodes.runtime.logging import RcutilsLogger
from fg_nodes.runtime.parameters import (
    TYPE_NAMES,
    InvalidParameterTypeException,
    InvalidParameterValueException,
    Parameter,
    ParameterAlreadyDeclaredException,
    ParameterNotDeclaredException,
    ParameterType,
    ParameterUninitializedException,
    normalize_value,
)
from fg_nodes.runtime.qos import (
    QoSProfile,
    as_profile,
    qos_profile_parameter_events,
    qos_profile_rosout,
    qos_profile_services_default,
)

if TYPE_CHECKING:
    from fg_nodes.runtime.context import Context

SetParamsCallback = Callable[[list[Parameter]], Any]


@dataclass
class _Declared:
    param: Parameter
    descriptor: Any  # rcl_interfaces/ParameterDescriptor


class Publisher:
    """A topic writer (``rclpy.publisher.Publisher`` subset)."""

    def __init__(
        self, node: Node, msg_type: type, topic: str, qos: QoSProfile, handle: Any
    ) -> None:
        self.msg_type = msg_type
        self.topic_name = topic
        self.qos_profile = qos
        self._node = node
        self._handle = handle

    @property
    def topic(self) -> str:
        """The fully qualified topic name."""
        return self.topic_name

    def publish(self, msg: Any) -> None:
        """Send ``msg`` (ownership passes to the middleware: do not mutate it afterwards),
        or its CDR bytes as :func:`fg_msgs_py.serialize` gives them, as rclpy accepts."""
        if not isinstance(msg, (self.msg_type, bytes, bytearray, memoryview)):
            raise TypeError(
                f"publisher on {self.topic_name} expects {self.msg_type.__name__}, got"
                f" {type(msg).__name__}"
            )
        self._handle.publish(msg)

    def get_subscription_count(self) -> int:
        """The number of matched subscriptions."""
        return int(self._handle.subscription_count())

    def destroy(self) -> None:
        """Stop publishing."""
        self._node.destroy_publisher(self)


class Subscription:
    """A topic reader (``rclpy.subscription.Subscription`` subset)."""

    def __init__(
        self,
        node: Node,
        msg_type: type,
        topic: str,
        callback: Callable[[Any], None],
        qos: QoSProfile,
        raw: bool = False,
    ) -> None:
        self.msg_type = msg_type
        self.topic_name = topic
        self.callback = callback
        self.qos_profile = qos
        #: the callback gets each message's CDR bytes instead of the message (rclpy's raw)
        self.raw = raw
        self._node = node
        self._handle: Any = None

    def get_publisher_count(self) -> int:
        """The number of matched publishers."""
        return int(self._handle.publisher_count()) if self._handle is not None else 0

    def destroy(self) -> None:
        """Stop receiving."""
        self._node.destroy_subscription(self)


class Timer:
    """A periodic callback on the node's clock (``rclpy.timer.Timer`` subset)."""

    def __init__(
        self, node: Node, period_ns: int, callback: Callable[[], None], clock: Clock
    ) -> None:
        if period_ns <= 0:
            raise ValueError(f"timer period must be positive, got {period_ns} ns")
        self.timer_period_ns = period_ns
        self.callback = callback
        self.clock = clock
        self._node = node
        self._canceled = False
        self._last_ns = clock.now().nanoseconds
        self._next_ns = self._last_ns + period_ns

    def is_canceled(self) -> bool:
        """True once canceled (a method, as in rclpy)."""
        return self._canceled

    def cancel(self) -> None:
        """Stop firing."""
        self._canceled = True

    def reset(self) -> None:
        """Restart the period from now."""
        self._canceled = False
        self._last_ns = self.clock.now().nanoseconds
        self._next_ns = self._last_ns + self.timer_period_ns

    def time_until_next_call(self) -> int | None:
        """Nanoseconds until the next call (None if canceled)."""
        if self._canceled:
            return None
        return self._next_ns - self.clock.now().nanoseconds

    def is_ready(self) -> bool:
        """True when the period has elapsed."""
        t = self.time_until_next_call()
        return t is not None and t <= 0

    def _fire(self) -> None:
        now = self.clock.now().nanoseconds
        self._last_ns = now
        # keep the phase; skip missed periods rather than bursting
        periods = max(1, (now - self._next_ns) // self.timer_period_ns + 1)
        self._next_ns += periods * self.timer_period_ns
        self.callback()

    def destroy(self) -> None:
        """Remove the timer."""
        self._node.destroy_timer(self)


class Future:
    """Result of an asynchronous call (``rclpy.task.Future`` subset)."""

    def __init__(self) -> None:
        self._done = False
        self._result: Any = None
        self._exception: BaseException | None = None
        self._callbacks: list[Callable[[Future], None]] = []

    def done(self) -> bool:
        """True when a result or exception is set."""
        return self._done

    def result(self) -> Any:
        """The result; raises the exception if one was set."""
        if self._exception is not None:
            raise self._exception
        return self._result

    def exception(self) -> BaseException | None:
        """The exception, if the call failed."""
        return self._exception

    def set_result(self, result: Any) -> None:
        """Complete with ``result``."""
        self._result = result
        self._done = True
        for cb in self._callbacks:
            cb(self)

    def set_exception(self, exc: BaseException) -> None:
        """Complete with an error."""
        self._exception = exc
        self._done = True
        for cb in self._callbacks:
            cb(self)

    def add_done_callback(self, cb: Callable[[Future], None]) -> None:
        """Call ``cb(self)`` when done (at once if already done)."""
        if self._done:
            cb(self)
        else:
            self._callbacks.append(cb)


class Service:
    """A service server (``rclpy.service.Service`` subset)."""

    def __init__(
        self, node: Node, srv_type: Any, name: str, callback: Callable[[Any, Any], Any]
    ) -> None:
        self.srv_type = srv_type
        self.srv_name = name
        self.callback = callback
        self._node = node
        self._handle: Any = None

    def handle_request(self, request: Any) -> Any:
        """Run the callback on ``request`` and return its response."""
        response = self.srv_type.Response()
        result = self.callback(request, response)
        if result is None:
            raise RuntimeError(
                f"service {self.srv_name}: callback returned None instead of a response"
            )
        return result

    def destroy(self) -> None:
        """Stop serving."""
        self._node.destroy_service(self)


class Client:
    """A service client (``rclpy.client.Client`` subset)."""

    def __init__(self, node: Node, srv_type: Any, name: str) -> None:
        self.srv_type = srv_type
        self.srv_name = name
        self._node = node
        self._handle: Any = None

    def call_async(self, request: Any) -> Future:
        """Send ``request``; the returned future completes with the response."""
        if not isinstance(request, self.srv_type.Request):
            raise TypeError(
                f"client of {self.srv_name} expects {self.srv_type.__name__}.Request, got"
                f" {type(request).__name__}"
            )
        future = Future()
        self._handle.send(request, future)
        return future

    def service_is_ready(self) -> bool:
        """True if a server is matched."""
        return bool(self._handle.service_is_ready())

    def wait_for_service(self, timeout_sec: float | None = None) -> bool:
        """Wait (spinning the context) until a server is available or the timeout passes."""
        return bool(self._node.context.wait_until(self.service_is_ready, timeout_sec))

    def destroy(self) -> None:
        """Remove the client."""
        self._node.destroy_client(self)


@dataclass(frozen=True)
class TopicEndpointInfo:
    """One endpoint of a topic (``rclpy.topic_endpoint_info.TopicEndpointInfo`` subset)."""

    node_name: str
    node_namespace: str
    topic_type: str
    qos_profile: QoSProfile
    #: the RIHS01 hash the endpoint announces for its type ("" if it announces none)
    topic_type_hash: str = ""


@dataclass
class _Entities:
    publishers: list[Publisher] = field(default_factory=list)
    subscriptions: list[Subscription] = field(default_factory=list)
    timers: list[Timer] = field(default_factory=list)
    services: list[Service] = field(default_factory=list)
    clients: list[Client] = field(default_factory=list)


class Node:
    """A ROS 2 node with the rclpy API subset the boards are written against."""

    def __init__(
        self,
        node_name: str,
        *,
        context: Context | None = None,
        cli_args: Sequence[str] | None = None,
        namespace: str | None = None,
        use_global_arguments: bool = True,
        start_parameter_services: bool = True,
        parameter_overrides: list[Parameter] | None = None,
        allow_undeclared_parameters: bool = False,
        automatically_declare_parameters_from_overrides: bool = False,
    ) -> None:
        from fg_nodes.runtime.args import RosArgs, parse_ros_args
        from fg_nodes.runtime.context import get_default_context

        self.context: Context = context or get_default_context()
        if not self.context.ok():
            raise RuntimeError("the context is not initialized or was shut down; call init() first")
        local = parse_ros_args(list(cli_args))[0] if cli_args else RosArgs()
        ros_args = self.context.ros_args.merged(local) if use_global_arguments else local

        names.validate_node_name(node_name)
        self._name = ros_args.node_name(node_name)
        names.validate_node_name(self._name)
        self._namespace = names.normalize_namespace(
            ros_args.namespace(self._name, namespace or "/")
        )
        self._fqn = names.fully_qualified_node_name(self._namespace, self._name)
        self._remaps = ros_args.topic_remaps(self._name)
        self._logger = RcutilsLogger(self._fqn.lstrip("/").replace("/", "."))
        if ros_args.default_log_level:
            self._logger.set_level(ros_args.default_log_level)
        for lname, level in ros_args.log_levels.items():
            if lname == self._logger.name:
                self._logger.set_level(level)

        self._entities = _Entities()
        self._params: dict[str, _Declared] = {}
        self._on_set: list[SetParamsCallback] = []
        self._pre_set: list[Callable[[list[Parameter]], list[Parameter]]] = []
        self._post_set: list[Callable[[list[Parameter]], None]] = []
        self._allow_undeclared = allow_undeclared_parameters
        overrides = ros_args.parameter_overrides(self._name, self._fqn)
        for p in parameter_overrides or []:
            overrides[p.name] = p.value
        self._overrides: dict[str, Any] = overrides
        self._addressed = ros_args.addressed_parameters(self._name, self._fqn)
        self._clock = Clock(ClockType.ROS_TIME)
        self._clock_sub: Subscription | None = None
        self._destroyed = False

        self.context.register_node(self)
        self._param_events_pub = self.create_publisher(
            _msg("rcl_interfaces", "ParameterEvent"),
            "/parameter_events",
            qos_profile_parameter_events,
        )
        if ros_args.rosout is not False:
            self._start_rosout()
        self.declare_parameter("use_sim_time", False)
        self._apply_use_sim_time(bool(self.get_parameter("use_sim_time").value))
        if automatically_declare_parameters_from_overrides:
            for name, value in overrides.items():
                if name not in self._params:
                    self.declare_parameter(name, value)
        if start_parameter_services:
            from fg_nodes.runtime.param_services import ParameterService

            self._param_service = ParameterService(self)
        self._start_type_description_service()

    def _start_type_description_service(self) -> None:
        """Declare ``start_type_description_service`` and serve ``~/get_type_description``.

        As a Jazzy node does; on the rclpy backend rcl serves it for the rclpy node.
        """
        from fg_msgs_py.rcl_interfaces.msg import ParameterDescriptor
        from fg_nodes.runtime import type_description_service as tds

        if not self.has_parameter(tds.PARAMETER):
            self.declare_parameter(
                tds.PARAMETER,
                True,
                ParameterDescriptor(
                    description="If enabled, start the ~/get_type_description service.",
                    read_only=True,
                ),
            )
        enabled = self.get_parameter(tds.PARAMETER).value
        if enabled is True and self.context.backend_name != "rclpy":
            self._type_description_service = tds.TypeDescriptionService(self)

    def _start_rosout(self) -> None:
        """Publish this node's log lines on ``/rosout`` (rcl_interfaces/Log), as rcl does."""
        log_type = _msg("rcl_interfaces", "Log")
        pub = self.create_publisher(log_type, "/rosout", qos_profile_rosout)
        busy = [False]

        def sink(severity: Any, name: str, message: str) -> None:
            if busy[0] or self._destroyed or not self.context.ok():
                return  # a line logged while publishing one, or after the node is gone
            busy[0] = True
            try:
                msg = log_type(level=int(severity), name=name, msg=message)
                msg.stamp = self._clock.now().to_msg()
                pub.publish(msg)
            except Exception:
                pass
            finally:
                busy[0] = False

        self._logger.add_sink(sink)

    # -- identity -----------------------------------------------------------------
    def get_name(self) -> str:
        """The node name (after remapping)."""
        return self._name

    def get_namespace(self) -> str:
        """The node namespace (after remapping)."""
        return self._namespace

    def get_fully_qualified_name(self) -> str:
        """``/namespace/name``."""
        return self._fqn

    def get_logger(self) -> RcutilsLogger:
        """This node's logger."""
        return self._logger

    def get_clock(self) -> Clock:
        """This node's ROS clock (sim time when ``use_sim_time`` is true)."""
        return self._clock

    @property
    def publishers(self) -> list[Publisher]:
        """Publishers created by this node."""
        return list(self._entities.publishers)

    @property
    def subscriptions(self) -> list[Subscription]:
        """Subscriptions created by this node."""
        return list(self._entities.subscriptions)

    @property
    def timers(self) -> list[Timer]:
        """Timers created by this node."""
        return list(self._entities.timers)

    @property
    def services(self) -> list[Service]:
        """Service servers created by this node."""
        return list(self._entities.services)

    @property
    def clients(self) -> list[Client]:
        """Service clients created by this node."""
        return list(self._entities.clients)

    def resolve_topic_name(self, topic: str, *, only_expand: bool = False) -> str:
        """Expand ``topic`` in this node's namespace and apply remapping."""
        fq = names.expand_topic_name(topic, self._name, self._namespace)
        if only_expand:
            return fq
        return names.apply_remaps(fq, self._remaps, self._name, self._namespace)

    resolve_service_name = resolve_topic_name

    # -- entities -----------------------------------------------------------------
    def create_publisher(
        self, msg_type: type, topic: str, qos_profile: QoSProfile | int
    ) -> Publisher:
        """Create a publisher of ``msg_type`` on ``topic``."""
        self._check_alive()
        fq = self.resolve_topic_name(topic)
        qos = as_profile(qos_profile)
        handle = self.context.create_publisher_handle(self, fq, msg_type, qos)
        pub = Publisher(self, msg_type, fq, qos, handle)
        self._entities.publishers.append(pub)
        return pub

    def create_subscription(
        self,
        msg_type: type,
        topic: str,
        callback: Callable[[Any], None],
        qos_profile: QoSProfile | int,
        *,
        raw: bool = False,
    ) -> Subscription:
        """Create a subscription calling ``callback(msg)`` for each message on ``topic``
        (with ``raw``, ``callback(bytes)`` with the message's CDR bytes, as in rclpy).

        ``msg_type`` may be the class of a type known only from its description
        (:meth:`fg_msgs_py.dynamic.DynamicType.message_class`) on a backend whose context
        has ``supports_dynamic_types``; such a subscription must be raw."""
        self._check_alive()
        if getattr(msg_type, "_FG_DYNAMIC", None) is not None:
            if not raw:
                raise TypeError(f"a subscription to {topic} of a described type must be raw")
            if not self.context.supports_dynamic_types:
                raise TypeError(
                    f"the {self.context.backend_name} backend cannot take {topic}'s type"
                    f" {getattr(msg_type, '__ros_type__', msg_type)}, which fg_msgs_py does"
                    " not provide"
                )
        fq = self.resolve_topic_name(topic)
        sub = Subscription(self, msg_type, fq, callback, as_profile(qos_profile), raw)
        sub._handle = self.context.create_subscription_handle(self, sub)
        self._entities.subscriptions.append(sub)
        return sub

    def create_timer(
        self, timer_period_sec: float, callback: Callable[[], None], clock: Clock | None = None
    ) -> Timer:
        """Call ``callback()`` every ``timer_period_sec`` seconds of the node's clock."""
        self._check_alive()
        if not math.isfinite(timer_period_sec) or timer_period_sec <= 0:
            raise ValueError(
                f"timer period must be a positive number of seconds, got {timer_period_sec}"
            )
        timer = Timer(self, int(round(timer_period_sec * 1e9)), callback, clock or self._clock)
        self._entities.timers.append(timer)
        self.context.notify_timer(timer)
        return timer

    def create_service(
        self,
        srv_type: type,
        srv_name: str,
        callback: Callable[[Any, Any], Any],
        *,
        qos_profile: QoSProfile = qos_profile_services_default,
    ) -> Service:
        """Serve ``srv_type`` on ``srv_name``; ``callback(request, response) -> response``."""
        self._check_alive()
        fq = self.resolve_service_name(srv_name)
        srv = Service(self, srv_type, fq, callback)
        srv._handle = self.context.create_service_handle(self, srv)
        self._entities.services.append(srv)
        return srv

    def create_client(
        self,
        srv_type: type,
        srv_name: str,
        *,
        qos_profile: QoSProfile = qos_profile_services_default,
    ) -> Client:
        """Create a client of ``srv_type`` for ``srv_name``."""
        self._check_alive()
        fq = self.resolve_service_name(srv_name)
        cli = Client(self, srv_type, fq)
        cli._handle = self.context.create_client_handle(self, cli)
        self._entities.clients.append(cli)
        return cli

    def destroy_publisher(self, pub: Publisher) -> bool:
        """Remove a publisher."""
        if pub in self._entities.publishers:
            self._entities.publishers.remove(pub)
            pub._handle.destroy()
            return True
        return False

    def destroy_subscription(self, sub: Subscription) -> bool:
        """Remove a subscription."""
        if sub in self._entities.subscriptions:
            self._entities.subscriptions.remove(sub)
            sub._handle.destroy()
            return True
        return False

    def destroy_timer(self, timer: Timer) -> bool:
        """Remove a timer."""
        if timer in self._entities.timers:
            timer.cancel()
            self._entities.timers.remove(timer)
            return True
        return False

    def destroy_service(self, srv: Service) -> bool:
        """Remove a service server."""
        if srv in self._entities.services:
            self._entities.services.remove(srv)
            srv._handle.destroy()
            return True
        return False

    def destroy_client(self, cli: Client) -> bool:
        """Remove a client."""
        if cli in self._entities.clients:
            self._entities.clients.remove(cli)
            cli._handle.destroy()
            return True
        return False

    def destroy_node(self) -> None:
        """Remove every entity of this node from the graph."""
        if self._destroyed:
            return
        for pub in list(self._entities.publishers):
            self.destroy_publisher(pub)
        for sub in list(self._entities.subscriptions):
            self.destroy_subscription(sub)
        for t in list(self._entities.timers):
            self.destroy_timer(t)
        for s in list(self._entities.services):
            self.destroy_service(s)
        for c in list(self._entities.clients):
            self.destroy_client(c)
        self.context.unregister_node(self)
        self._destroyed = True

    def _check_alive(self) -> None:
        if self._destroyed:
            raise RuntimeError(f"node {self._fqn} was destroyed")

    # -- sim time -----------------------------------------------------------------
    def _apply_use_sim_time(self, enabled: bool) -> None:
        self._clock._set_ros_time_override(enabled)
        if enabled and self._clock_sub is None:
            self._clock_sub = self.create_subscription(
                _msg("rosgraph_msgs", "Clock"), "/clock", self._on_clock, QoSProfile(depth=10)
            )
        elif not enabled and self._clock_sub is not None:
            self.destroy_subscription(self._clock_sub)
            self._clock_sub = None

    def _on_clock(self, msg: Any) -> None:
        self._clock._set_sim_time(stamp_ns(msg.clock))
        self.context.notify_clock(self)

    # -- parameters ---------------------------------------------------------------
    def declare_parameter(
        self,
        name: str,
        value: Any = None,
        descriptor: Any = None,
        ignore_override: bool = False,
    ) -> Parameter:
        """Declare a parameter; its type comes from the value (or a ``Parameter.Type``).

        A command-line or params-file override of the same name replaces the
        default, but must have the declared type unless the descriptor allows
        dynamic typing. Raises InvalidParameterTypeException naming both types.
        """
        self._check_alive()
        if name in self._params:
            raise ParameterAlreadyDeclaredException(f"parameter {name!r} is already declared")
        if not name:
            raise InvalidParameterValueException("parameter name must not be empty")
        desc = (
            descriptor
            if descriptor is not None
            else _msg("rcl_interfaces", "ParameterDescriptor")()
        )
        desc.name = name
        if isinstance(value, ParameterType):
            ptype, default = value, None
        else:
            default = normalize_value(value)
            ptype = (
                ParameterType.from_parameter_value(default)
                if default is not None
                else ParameterType.NOT_SET
            )
        if int(desc.type) != 0 and (
            ptype == ParameterType.NOT_SET or (default == [] and desc.type in _ARRAY_CODES)
        ):
            ptype = ParameterType(int(desc.type))
        final = default
        if not ignore_override and name in self._overrides:
            final = normalize_value(self._overrides[name])
        if (
            final is not None
            and ptype != ParameterType.NOT_SET
            and not ptype.check(final)
            and not desc.dynamic_typing
        ):
            raise InvalidParameterTypeException(
                f"Trying to set parameter '{name}' to '{final!r}' of type"
                f" '{_type_name_of(final)}', expecting type '{TYPE_NAMES[ptype].upper()}'"
            )
        if final is not None and not (final == [] and ptype in _ARRAY_CODES):
            ftype = ParameterType.from_parameter_value(final)
            ptype = ftype if (desc.dynamic_typing or ptype == ParameterType.NOT_SET) else ptype
        desc.type = int(ptype)
        param = Parameter(name, ptype, final)
        if final is not None:
            reason = self._range_reason(param, desc)
            if reason:
                raise InvalidParameterValueException(reason)
            result = self._run_on_set([param])
            if not result.successful:
                raise InvalidParameterValueException(
                    f"parameter {name!r} rejected on declaration: {result.reason}"
                )
        self._params[name] = _Declared(param, desc)
        if final is not None:
            for post in self._post_set:
                post([param])
        self._publish_event(new=[param])
        return param

    def declare_parameters(
        self, namespace: str, parameters: Sequence[tuple[Any, ...]], ignore_override: bool = False
    ) -> list[Parameter]:
        """Declare several parameters ``(name, value[, descriptor])`` under ``namespace``."""
        out = []
        for entry in parameters:
            name = f"{namespace}.{entry[0]}" if namespace else entry[0]
            value = entry[1] if len(entry) > 1 else None
            desc = entry[2] if len(entry) > 2 else None
            out.append(self.declare_parameter(name, value, desc, ignore_override))
        return out

    def undeclare_parameter(self, name: str) -> None:
        """Remove a declared parameter."""
        d = self._params.get(name)
        if d is None:
            raise ParameterNotDeclaredException(f"parameter {name!r} is not declared")
        if d.descriptor.read_only:
            raise InvalidParameterValueException(f"parameter {name!r} is read-only")
        del self._params[name]
        self._publish_event(deleted=[d.param])

    def undeclared_overrides(self) -> list[str]:
        """A warning for each parameter given to this node by name that it did not declare.

        Call once the node is built. The closest declared name is suggested.
        """
        if self._allow_undeclared:
            return []
        return [
            f"parameter {name!r} ({where}) is not a parameter of {self._fqn}: ignored"
            + names.did_you_mean(name, self._params)
            for name, where in sorted(self._addressed.items())
            if name not in self._params
        ]

    def has_parameter(self, name: str) -> bool:
        """True if ``name`` is declared."""
        return name in self._params

    def get_parameter(self, name: str) -> Parameter:
        """The declared parameter ``name``; raises ParameterNotDeclaredException otherwise."""
        d = self._params.get(name)
        if d is None:
            if self._allow_undeclared:
                return Parameter(name, ParameterType.NOT_SET, None)
            raise ParameterNotDeclaredException(f"parameter {name!r} is not declared")
        if d.param.value is None and d.param.type_ != ParameterType.NOT_SET:
            raise ParameterUninitializedException(f"parameter {name!r} has no value yet")
        return d.param

    def get_parameter_or(self, name: str, alternative_value: Parameter | None = None) -> Parameter:
        """The parameter, or ``alternative_value`` if not declared."""
        d = self._params.get(name)
        if d is None:
            return alternative_value if alternative_value is not None else Parameter(name)
        return d.param

    def get_parameters(self, names_: Sequence[str]) -> list[Parameter]:
        """Several parameters."""
        return [self.get_parameter(n) for n in names_]

    def get_parameters_by_prefix(self, prefix: str) -> dict[str, Parameter]:
        """Parameters under ``prefix.`` keyed by the rest of their name."""
        pre = prefix + "." if prefix else ""
        return {n[len(pre) :]: d.param for n, d in self._params.items() if n.startswith(pre)}

    def describe_parameter(self, name: str) -> Any:
        """The descriptor of ``name``."""
        d = self._params.get(name)
        if d is None:
            raise ParameterNotDeclaredException(f"parameter {name!r} is not declared")
        return d.descriptor

    def describe_parameters(self, names_: Sequence[str]) -> list[Any]:
        """Descriptors of several parameters."""
        return [self.describe_parameter(n) for n in names_]

    def get_parameter_types(self, names_: Sequence[str]) -> list[ParameterType]:
        """Types of several parameters (NOT_SET for unknown names)."""
        return [
            self._params[n].param.type_ if n in self._params else ParameterType.NOT_SET
            for n in names_
        ]

    def list_parameters(self, prefixes: Sequence[str], depth: int) -> Any:
        """``rcl_interfaces/ListParametersResult`` of names under ``prefixes`` up to ``depth``."""
        result = _msg("rcl_interfaces", "ListParametersResult")()
        found_names: list[str] = []
        found_prefixes: list[str] = []
        for name in sorted(self._params):
            if prefixes and not any(name == p or name.startswith(p + ".") for p in prefixes):
                continue
            if depth:
                base = 0
                for p in prefixes:
                    if name.startswith(p + "."):
                        base = p.count(".") + 1
                if name.count(".") - base >= depth:
                    continue
            found_names.append(name)
            if "." in name:
                pre = name.rsplit(".", 1)[0]
                if pre not in found_prefixes:
                    found_prefixes.append(pre)
        result.names = found_names
        result.prefixes = found_prefixes
        return result

    def add_on_set_parameters_callback(self, callback: SetParamsCallback) -> None:
        """Register a validator ``callback(params) -> SetParametersResult``; it may reject."""
        self._on_set.insert(0, callback)

    def remove_on_set_parameters_callback(self, callback: SetParamsCallback) -> None:
        """Unregister a validator."""
        self._on_set.remove(callback)

    def add_pre_set_parameters_callback(
        self, callback: Callable[[list[Parameter]], list[Parameter]]
    ) -> None:
        """Register a callback that may modify the list of parameters before validation."""
        self._pre_set.append(callback)

    def add_post_set_parameters_callback(self, callback: Callable[[list[Parameter]], None]) -> None:
        """Register a callback run after parameters were set."""
        self._post_set.append(callback)

    def set_parameters(self, parameter_list: Sequence[Parameter]) -> list[Any]:
        """Set each parameter separately; returns one ``SetParametersResult`` per parameter."""
        return [self.set_parameters_atomically([p]) for p in parameter_list]

    def set_parameters_atomically(self, parameter_list: Sequence[Parameter]) -> Any:
        """Set all parameters or none; returns one ``SetParametersResult``."""
        params = list(parameter_list)
        for cb in self._pre_set:
            params = cb(params)
        result_cls = _msg("rcl_interfaces", "SetParametersResult")
        staged: list[tuple[Parameter, Any, bool]] = []
        for p in params:
            d = self._params.get(p.name)
            if d is None:
                if not self._allow_undeclared:
                    return result_cls(
                        successful=False, reason=f"parameter '{p.name}' is not declared"
                    )
                desc = _msg("rcl_interfaces", "ParameterDescriptor")(name=p.name, type=int(p.type_))
                staged.append((p, desc, True))
                continue
            desc = d.descriptor
            if desc.read_only:
                return result_cls(
                    successful=False, reason=f"Trying to set a read-only parameter: {p.name}."
                )
            declared_type = ParameterType(int(desc.type))
            if p.value == [] and declared_type in _ARRAY_CODES:
                p = Parameter(p.name, declared_type, [])  # [] fits every array type
            if (
                not desc.dynamic_typing
                and declared_type != ParameterType.NOT_SET
                and p.type_ != declared_type
            ):
                return result_cls(
                    successful=False,
                    reason=(
                        f"Wrong parameter type, parameter {{{p.name}}} is of type"
                        f" {{{TYPE_NAMES[declared_type]}}}, setting it to {{{TYPE_NAMES[p.type_]}}}"
                        " is not allowed."
                    ),
                )
            reason = self._range_reason(p, desc)
            if reason:
                return result_cls(successful=False, reason=reason)
            staged.append((p, desc, False))
        result = self._run_on_set([p for p, _, _ in staged])
        if not result.successful:
            return result
        new, changed, deleted = [], [], []
        for p, desc, is_new in staged:
            if p.type_ == ParameterType.NOT_SET:
                if p.name in self._params:
                    deleted.append(self._params.pop(p.name).param)
                continue
            if is_new:
                self._params[p.name] = _Declared(p, desc)
                new.append(p)
            else:
                self._params[p.name].param = p
                if desc.dynamic_typing:
                    desc.type = int(p.type_)  # describe tells the type it now has, as rclpy
                changed.append(p)
            if p.name == "use_sim_time":
                self._apply_use_sim_time(bool(p.value))
        for post in self._post_set:
            post([p for p, _, _ in staged])
        self._publish_event(new=new, changed=changed, deleted=deleted)
        return result

    def _run_on_set(self, params: list[Parameter]) -> Any:
        result_cls = _msg("rcl_interfaces", "SetParametersResult")
        for cb in self._on_set:
            res = cb(params)
            if res is None or not hasattr(res, "successful"):
                raise TypeError("an on-set-parameters callback must return a SetParametersResult")
            if not res.successful:
                return res
        return result_cls(successful=True, reason="")

    @staticmethod
    def _range_reason(p: Parameter, desc: Any) -> str:
        values = p.value if isinstance(p.value, list) else [p.value]
        if (
            p.type_ in (ParameterType.DOUBLE, ParameterType.DOUBLE_ARRAY)
            and desc.floating_point_range
        ):
            r = desc.floating_point_range[0]
            for v in values:
                if not (r.from_value <= v <= r.to_value) and not _close(
                    v, r.from_value, r.to_value
                ):
                    return (
                        f"Parameter {{{p.name}}} doesn't comply with floating point range:"
                        f" {v} not in [{r.from_value}, {r.to_value}]"
                    )
                if (
                    r.step > 0
                    and not _on_step(v, r.from_value, r.step)
                    and not _close(v, r.to_value, r.to_value)
                ):
                    return (
                        f"Parameter {{{p.name}}}: {v} is off the step {r.step} from {r.from_value}"
                    )
        if p.type_ in (ParameterType.INTEGER, ParameterType.INTEGER_ARRAY) and desc.integer_range:
            r = desc.integer_range[0]
            for v in values:
                if not (r.from_value <= v <= r.to_value):
                    return (
                        f"Parameter {{{p.name}}} doesn't comply with integer range:"
                        f" {v} not in [{r.from_value}, {r.to_value}]"
                    )
                if r.step > 0 and (v - r.from_value) % r.step and v != r.to_value:
                    return (
                        f"Parameter {{{p.name}}}: {v} is off the step {r.step} from {r.from_value}"
                    )
        return ""

    def _publish_event(
        self,
        new: Sequence[Parameter] = (),
        changed: Sequence[Parameter] = (),
        deleted: Sequence[Parameter] = (),
    ) -> None:
        if not (new or changed or deleted):
            return
        event = _msg("rcl_interfaces", "ParameterEvent")(
            stamp=self._clock.now().to_msg(),
            node=self._fqn,
            new_parameters=[p.to_parameter_msg() for p in new],
            changed_parameters=[p.to_parameter_msg() for p in changed],
            deleted_parameters=[p.to_parameter_msg() for p in deleted],
        )
        self._param_events_pub.publish(event)

    # -- graph ----------------------------------------------------------------------
    def get_topic_names_and_types(self) -> list[tuple[str, list[str]]]:
        """Every topic in the graph with its type names."""
        return self.context.topic_names_and_types()

    def get_service_names_and_types(self) -> list[tuple[str, list[str]]]:
        """Every service in the graph with its type names."""
        return self.context.service_names_and_types()

    def get_node_names_and_namespaces(self) -> list[tuple[str, str]]:
        """Every node in the graph as (name, namespace)."""
        return self.context.node_names_and_namespaces()

    def get_node_names(self) -> list[str]:
        """Every node name in the graph."""
        return [n for n, _ in self.context.node_names_and_namespaces()]

    def get_publishers_info_by_topic(self, topic_name: str) -> list[TopicEndpointInfo]:
        """The publishers of a topic with their node, type and QoS (rclpy's call of that name)."""
        return self.context.endpoints_info(self.resolve_topic_name(topic_name), publishers=True)

    def get_subscriptions_info_by_topic(self, topic_name: str) -> list[TopicEndpointInfo]:
        """The subscriptions of a topic with their node, type and QoS."""
        return self.context.endpoints_info(self.resolve_topic_name(topic_name), publishers=False)

    def get_publisher_names_and_types_by_node(
        self, node_name: str, node_namespace: str
    ) -> list[tuple[str, list[str]]]:
        """Topics ``node_name`` in ``node_namespace`` publishes (rclpy's call of that name)."""
        return self.context.publisher_names_and_types_by_node(node_name, node_namespace)

    def get_subscriber_names_and_types_by_node(
        self, node_name: str, node_namespace: str
    ) -> list[tuple[str, list[str]]]:
        """Topics the node subscribes to."""
        return self.context.subscriber_names_and_types_by_node(node_name, node_namespace)

    def get_service_names_and_types_by_node(
        self, node_name: str, node_namespace: str
    ) -> list[tuple[str, list[str]]]:
        """Services the node serves."""
        return self.context.service_names_and_types_by_node(node_name, node_namespace)

    def count_publishers(self, topic: str) -> int:
        """Publishers on a topic in the whole graph."""
        return self.context.count_publishers(self.resolve_topic_name(topic))

    def count_subscribers(self, topic: str) -> int:
        """Subscribers on a topic in the whole graph."""
        return self.context.count_subscribers(self.resolve_topic_name(topic))


_ARRAY_CODES = frozenset(
    {
        ParameterType.BYTE_ARRAY,
        ParameterType.BOOL_ARRAY,
        ParameterType.INTEGER_ARRAY,
        ParameterType.DOUBLE_ARRAY,
        ParameterType.STRING_ARRAY,
    }
)


def _close(v: float, a: float, b: float) -> bool:
    return math.isclose(v, a, rel_tol=1e-9, abs_tol=1e-12) or math.isclose(
        v, b, rel_tol=1e-9, abs_tol=1e-12
    )


def _on_step(v: float, start: float, step: float) -> bool:
    k = (v - start) / step
    return math.isclose(k, round(k), rel_tol=0, abs_tol=1e-9)


def _type_name_of(value: Any) -> str:
    try:
        return TYPE_NAMES[ParameterType.from_parameter_value(value)]
    except TypeError:
        return type(value).__name__


def _msg(pkg: str, name: str) -> Any:
    import importlib

    return getattr(importlib.import_module(f"fg_msgs_py.{pkg}.msg"), name)


__all__ = [
    "Client",
    "Duration",
    "Future",
    "Node",
    "Publisher",
    "Service",
    "Subscription",
    "Time",
    "Timer",
]
