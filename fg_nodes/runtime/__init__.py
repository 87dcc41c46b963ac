"""The middleware seam: the rclpy subset the boards are written against.

Board code imports from here only::

    from fg_nodes import runtime
    from fg_nodes.runtime import Node, QoSProfile

    runtime.init(args=argv)
    node = MyBoard()
    runtime.spin(node)

Backends:

- ``rclpy`` -- on a ROS 2 Jazzy machine: ``Node`` *is* ``rclpy.node.Node`` and
  ``init/spin/shutdown`` are rclpy's. Chosen when ``FG_BACKEND=rclpy``, or when
  ``FG_BACKEND`` is unset/``auto`` and ``import rclpy`` works.
- ``inproc`` -- every node in one process, one deterministic executor.
- ``dds`` -- one process per node on Cyclone DDS, speaking the ROS 2 wire
  conventions.

The choice between rclpy and the others is made once, at import; inproc vs
dds is the context given to ``init(backend=...)``. Under rclpy, ``Clock``,
``ClockType``, ``Time`` and ``Duration`` are rclpy's too, so a board may hand a
``Clock(clock_type=ClockType.STEADY_TIME)`` to ``create_timer(..., clock=...)``.
"""

from __future__ import annotations

from typing import Any

from fg_msgs_py import rosidl_enabled
from fg_nodes.runtime.clock import Clock, ClockType, Duration, Time, stamp_ns, time_msg
from fg_nodes.runtime.parameters import (
    InvalidParameterTypeException,
    InvalidParameterValueException,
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

BACKEND_IS_RCLPY: bool = rosidl_enabled()

if BACKEND_IS_RCLPY:  # pragma: no cover - exercised on a ROS 2 machine
    import rclpy
    from rclpy.clock import Clock, ClockType  # type: ignore[no-redef]
    from rclpy.duration import Duration  # type: ignore[no-redef]
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from rclpy.time import Time  # type: ignore[no-redef]

    def init(*, args: Any = None, backend: str | None = None, **kwargs: Any) -> Any:
        """``rclpy.init`` (``backend`` is ignored under rclpy)."""
        return rclpy.init(args=args, **kwargs)

    spin = rclpy.spin
    spin_once = rclpy.spin_once
    spin_until_future_complete = rclpy.spin_until_future_complete
    shutdown = rclpy.shutdown
    ok = rclpy.ok

    def backend_name() -> str:
        """The active backend."""
        return "rclpy"

else:
    from fg_nodes.runtime.context import (
        Context,
        available_backends,
        create_context,
        get_default_context,
        init,
        ok,
        shutdown,
    )

    __all_backends__ = (Context, available_backends, create_context, get_default_context)
    from fg_nodes.runtime.executors import (
        SingleThreadedExecutor,
        spin,
        spin_once,
        spin_until_future_complete,
    )
    from fg_nodes.runtime.node import Node
    from fg_nodes.runtime.parameters import Parameter

    def backend_name() -> str:
        """The active backend: the default context's, or what ``init()`` would choose."""
        import os

        from fg_nodes.runtime import context as _ctx

        if _ctx._default is not None:
            return _ctx._default.backend_name
        return os.environ.get("FG_BACKEND", "") or "inproc"


__all__ = [
    "BACKEND_IS_RCLPY",
    "Clock",
    "ClockType",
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
    "backend_name",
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
