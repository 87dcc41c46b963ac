"""The middleware seam: the rclpy subset the boards are written against.

Board code imports from here only::

    from fg_nodes import runtime
    from fg_nodes.runtime import Node, QoSProfile

    runtime.init(args=argv)
    node = MyBoard()
    runtime.spin(node)

Backends, each a context behind the same registry (``init(backend=...)``,
``$FG_BACKEND``), the node class the same seam ``Node`` on all three:

- ``rclpy`` -- the real rclpy (``fg_nodes.runtime.rclpy_backend``): every node is
  carried by an ``rclpy.node.Node`` of its name, on rosidl message classes.
  Chosen by ``FG_BACKEND=rclpy``, or by ``auto`` in a sourced ROS 2 environment.
- ``inproc`` -- every node in one process, one deterministic executor.
- ``dds`` -- one process per node on Cyclone DDS, speaking the ROS 2 wire
  conventions.

``Clock``, ``ClockType``, ``Time`` and ``Duration`` are the seam's on every
backend, so a board may hand ``Clock(clock_type=ClockType.STEADY_TIME)`` to
``create_timer(..., clock=...)`` anywhere.
"""

from __future__ import annotations

from fg_nodes.runtime.clock import Clock, ClockType, Duration, Time, stamp_ns, time_msg
from fg_nodes.runtime.context import (
    Context,
    available_backends,
    create_context,
    get_default_context,
    init,
    ok,
    shutdown,
)
from fg_nodes.runtime.executors import (
    SingleThreadedExecutor,
    spin,
    spin_once,
    spin_until_future_complete,
)
from fg_nodes.runtime.node import Node
from fg_nodes.runtime.parameters import (
    InvalidParameterTypeException,
    InvalidParameterValueException,
    Parameter,
    ParameterAlreadyDeclaredException,
    ParameterError,
    ParameterNotDeclaredException,
    ParameterType,
    ParameterUninitializedException,
)
from fg_nodes.runtime.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    LivelinessPolicy,
    QoSProfile,
    ReliabilityPolicy,
    qos_profile_latched,
    qos_profile_lockstep,
    qos_profile_parameter_events,
    qos_profile_sensor_data,
    qos_profile_system_default,
)


def backend_name() -> str:
    """The active backend: the default context's, or the one ``init()`` would choose."""
    from fg_nodes.runtime import context as _ctx

    if _ctx._default is not None:
        return _ctx._default.backend_name
    return _ctx.resolve_backend_name(None)


__all__ = [
    "Clock",
    "ClockType",
    "Context",
    "DurabilityPolicy",
    "Duration",
    "HistoryPolicy",
    "InvalidParameterTypeException",
    "InvalidParameterValueException",
    "LivelinessPolicy",
    "Node",
    "Parameter",
    "ParameterAlreadyDeclaredException",
    "ParameterError",
    "ParameterNotDeclaredException",
    "ParameterType",
    "ParameterUninitializedException",
    "QoSProfile",
    "ReliabilityPolicy",
    "SingleThreadedExecutor",
    "Time",
    "available_backends",
    "backend_name",
    "create_context",
    "get_default_context",
    "init",
    "ok",
    "qos_profile_latched",
    "qos_profile_lockstep",
    "qos_profile_parameter_events",
    "qos_profile_sensor_data",
    "qos_profile_system_default",
    "shutdown",
    "spin",
    "spin_once",
    "spin_until_future_complete",
    "stamp_ns",
    "time_msg",
]
