"""Time, Duration and Clock with the ``rclpy.time`` / ``rclpy.clock`` names.

A node's clock is ROS time: wall time normally, and with ``use_sim_time`` the
last ``/clock`` message (zero until one arrives).
"""

from __future__ import annotations

import enum
import time as _time
from functools import total_ordering
from typing import Any

NS_PER_S = 1_000_000_000


class ClockType(enum.IntEnum):
    """rcl clock types."""

    UNINITIALIZED = 0
    ROS_TIME = 1
    SYSTEM_TIME = 2
    STEADY_TIME = 3


@total_ordering
class Duration:
    """A signed span of time in integer nanoseconds."""

    __slots__ = ("_ns",)

    def __init__(self, *, seconds: float = 0, nanoseconds: int = 0) -> None:
        self._ns = int(round(seconds * NS_PER_S)) + int(nanoseconds)

    @property
    def nanoseconds(self) -> int:
        """The duration in ns."""
        return self._ns

    def to_msg(self) -> Any:
        """Return a ``builtin_interfaces/Duration``."""
        from fg_msgs_py.builtin_interfaces.msg import Duration as DurationMsg

        sec, nsec = divmod(self._ns, NS_PER_S)
        return DurationMsg(sec=sec, nanosec=nsec)

    @classmethod
    def from_msg(cls, msg: Any) -> Duration:
        """Build from a ``builtin_interfaces/Duration``."""
        return cls(nanoseconds=int(msg.sec) * NS_PER_S + int(msg.nanosec))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Duration) and self._ns == other._ns

    def __lt__(self, other: Duration) -> bool:
        return self._ns < other._ns

    def __hash__(self) -> int:
        return hash(self._ns)

    def __repr__(self) -> str:
        return f"Duration(nanoseconds={self._ns})"


@total_ordering
class Time:
    """A point in time on a clock, in integer nanoseconds since the clock's epoch."""

    __slots__ = ("_clock_type", "_ns")

    def __init__(
        self,
        *,
        seconds: float = 0,
        nanoseconds: int = 0,
        clock_type: ClockType = ClockType.SYSTEM_TIME,
    ) -> None:
        ns = int(round(seconds * NS_PER_S)) + int(nanoseconds)
        if ns < 0:
            raise ValueError(f"Time must be non-negative, got {ns} ns")
        self._ns = ns
        self._clock_type = clock_type

    @property
    def nanoseconds(self) -> int:
        """Nanoseconds since the epoch of this clock."""
        return self._ns

    @property
    def clock_type(self) -> ClockType:
        """The clock this time belongs to."""
        return self._clock_type

    def seconds_nanoseconds(self) -> tuple[int, int]:
        """Return (sec, nanosec) as in ``builtin_interfaces/Time``."""
        sec, nsec = divmod(self._ns, NS_PER_S)
        return sec, nsec

    def to_msg(self) -> Any:
        """Return a ``builtin_interfaces/Time``."""
        return time_msg(self._ns)

    @classmethod
    def from_msg(cls, msg: Any, clock_type: ClockType = ClockType.ROS_TIME) -> Time:
        """Build from a ``builtin_interfaces/Time``."""
        return cls(nanoseconds=stamp_ns(msg), clock_type=clock_type)

    def __add__(self, other: Duration) -> Time:
        return Time(nanoseconds=self._ns + other.nanoseconds, clock_type=self._clock_type)

    def __sub__(self, other: Time | Duration) -> Any:
        if isinstance(other, Time):
            return Duration(nanoseconds=self._ns - other._ns)
        return Time(nanoseconds=self._ns - other.nanoseconds, clock_type=self._clock_type)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Time) and self._ns == other._ns

    def __lt__(self, other: Time) -> bool:
        return self._ns < other._ns

    def __hash__(self) -> int:
        return hash(self._ns)

    def __repr__(self) -> str:
        return f"Time(nanoseconds={self._ns}, clock_type={self._clock_type.name})"


def time_msg(ns: int) -> Any:
    """Return ``builtin_interfaces/Time`` for integer nanoseconds."""
    from fg_msgs_py._backend import classes

    (TimeMsg,) = classes("builtin_interfaces", "msg", "Time")
    sec, nsec = divmod(int(ns), NS_PER_S)
    return TimeMsg(sec=sec, nanosec=nsec)


def stamp_ns(msg: Any) -> int:
    """Return integer nanoseconds of a ``builtin_interfaces/Time``."""
    return int(msg.sec) * NS_PER_S + int(msg.nanosec)


class Clock:
    """A node clock: system time, or ROS time that follows ``/clock`` when sim time is on."""

    def __init__(self, clock_type: ClockType = ClockType.ROS_TIME) -> None:
        self._type = clock_type
        self._sim = False
        self._sim_ns = 0
        self._wall_offset_ns = 0

    @property
    def clock_type(self) -> ClockType:
        """This clock's type."""
        return self._type

    @property
    def ros_time_is_active(self) -> bool:
        """True when the clock follows ``/clock`` (``use_sim_time``)."""
        return self._sim

    def _set_ros_time_override(self, enabled: bool) -> None:
        self._sim = enabled and self._type == ClockType.ROS_TIME

    def _set_sim_time(self, ns: int) -> None:
        self._sim_ns = int(ns)

    def now(self) -> Time:
        """The current time on this clock."""
        if self._sim:
            return Time(nanoseconds=self._sim_ns, clock_type=self._type)
        if self._type == ClockType.STEADY_TIME:
            return Time(nanoseconds=_time.monotonic_ns(), clock_type=self._type)
        return Time(nanoseconds=_time.time_ns(), clock_type=self._type)
