"""QoS profiles with rclpy's names (``rclpy.qos``) and their rosbag2 metadata form.

Only what the graph uses is modelled: reliability, durability, history/depth,
deadline, lifespan, liveliness and its lease duration. Durations are in
nanoseconds; ``INFINITE_NS`` marks "unset/infinite" as rmw does.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, replace
from typing import Any

#: rmw's "infinite" duration: 9223372036 s + 854775807 ns as rosbag2 writes it.
INFINITE_SEC = 9223372036
INFINITE_NSEC = 854775807
INFINITE_NS = INFINITE_SEC * 1_000_000_000 + INFINITE_NSEC


class ReliabilityPolicy(enum.IntEnum):
    """Delivery guarantee (rmw_qos_reliability_policy_e)."""

    SYSTEM_DEFAULT = 0
    RELIABLE = 1
    BEST_EFFORT = 2
    UNKNOWN = 3
    BEST_AVAILABLE = 4


class DurabilityPolicy(enum.IntEnum):
    """Whether late-joining readers get past samples (rmw_qos_durability_policy_e)."""

    SYSTEM_DEFAULT = 0
    TRANSIENT_LOCAL = 1
    VOLATILE = 2
    UNKNOWN = 3
    BEST_AVAILABLE = 4


class HistoryPolicy(enum.IntEnum):
    """How many samples are kept (rmw_qos_history_policy_e)."""

    SYSTEM_DEFAULT = 0
    KEEP_LAST = 1
    KEEP_ALL = 2
    UNKNOWN = 3


class LivelinessPolicy(enum.IntEnum):
    """Liveliness assertion kind (rmw_qos_liveliness_policy_e)."""

    SYSTEM_DEFAULT = 0
    AUTOMATIC = 1
    MANUAL_BY_TOPIC = 3
    UNKNOWN = 4
    BEST_AVAILABLE = 5


@dataclass(frozen=True)
class QoSProfile:
    """A QoS profile; keyword names follow ``rclpy.qos.QoSProfile``.

    ``depth`` is the history depth in samples (ignored for KEEP_ALL); durations
    (``deadline_ns``, ``lifespan_ns``, ``liveliness_lease_duration_ns``) are in
    nanoseconds, ``INFINITE_NS`` meaning none.
    """

    history: HistoryPolicy = HistoryPolicy.KEEP_LAST
    depth: int = 10
    reliability: ReliabilityPolicy = ReliabilityPolicy.RELIABLE
    durability: DurabilityPolicy = DurabilityPolicy.VOLATILE
    deadline_ns: int = INFINITE_NS
    lifespan_ns: int = INFINITE_NS
    liveliness: LivelinessPolicy = LivelinessPolicy.AUTOMATIC
    liveliness_lease_duration_ns: int = INFINITE_NS
    avoid_ros_namespace_conventions: bool = False

    def __post_init__(self) -> None:
        if self.history == HistoryPolicy.KEEP_LAST and self.depth < 1:
            raise ValueError(f"QoS depth must be >= 1 for KEEP_LAST, got {self.depth}")

    def with_depth(self, depth: int) -> QoSProfile:
        """Return a copy with another history depth."""
        return replace(self, depth=depth)

    def to_bag_dict(self) -> dict[str, Any]:
        """Return this profile as one entry of rosbag2's ``offered_qos_profiles`` (Jazzy format)."""
        from fg_nodes.bag.qos import duration_dict, validate_qos

        def dur(ns: int) -> Any:
            return duration_dict(None if ns >= INFINITE_NS else ns)

        return dict(
            validate_qos(
                {
                    "history": _HIST_NAMES[self.history],
                    "depth": int(self.depth),
                    "reliability": _REL_NAMES[self.reliability],
                    "durability": _DUR_NAMES[self.durability],
                    "deadline": dur(self.deadline_ns),
                    "lifespan": dur(self.lifespan_ns),
                    "liveliness": _LIV_NAMES[self.liveliness],
                    "liveliness_lease_duration": dur(self.liveliness_lease_duration_ns),
                    "avoid_ros_namespace_conventions": bool(self.avoid_ros_namespace_conventions),
                }
            )
        )


_HIST_NAMES = {
    HistoryPolicy.SYSTEM_DEFAULT: "system_default",
    HistoryPolicy.KEEP_LAST: "keep_last",
    HistoryPolicy.KEEP_ALL: "keep_all",
    HistoryPolicy.UNKNOWN: "unknown",
}
_REL_NAMES = {
    ReliabilityPolicy.SYSTEM_DEFAULT: "system_default",
    ReliabilityPolicy.RELIABLE: "reliable",
    ReliabilityPolicy.BEST_EFFORT: "best_effort",
    ReliabilityPolicy.UNKNOWN: "unknown",
    ReliabilityPolicy.BEST_AVAILABLE: "best_available",
}
_DUR_NAMES = {
    DurabilityPolicy.SYSTEM_DEFAULT: "system_default",
    DurabilityPolicy.TRANSIENT_LOCAL: "transient_local",
    DurabilityPolicy.VOLATILE: "volatile",
    DurabilityPolicy.UNKNOWN: "unknown",
    DurabilityPolicy.BEST_AVAILABLE: "best_available",
}
_LIV_NAMES = {
    LivelinessPolicy.SYSTEM_DEFAULT: "system_default",
    LivelinessPolicy.AUTOMATIC: "automatic",
    LivelinessPolicy.MANUAL_BY_TOPIC: "manual_by_topic",
    LivelinessPolicy.UNKNOWN: "unknown",
    LivelinessPolicy.BEST_AVAILABLE: "best_available",
}


def bag_qos_dict(profile: Any) -> dict[str, Any]:
    """rosbag2's metadata form of a QoS profile: ours, or an ``rclpy.qos.QoSProfile``.

    rclpy's profile has the same policy names, with durations as
    ``rclpy.duration.Duration`` (``.nanoseconds``) and policies as enums whose
    values are rmw's, which are the values of the enums here.
    """
    if isinstance(profile, QoSProfile):
        return profile.to_bag_dict()

    def ns(d: Any) -> int:
        value = int(getattr(d, "nanoseconds", 0))
        return INFINITE_NS if value <= 0 or value >= INFINITE_NS else value

    ours = QoSProfile(
        history=HistoryPolicy(int(profile.history)),
        depth=max(1, int(profile.depth)),
        reliability=ReliabilityPolicy(int(profile.reliability)),
        durability=DurabilityPolicy(int(profile.durability)),
        deadline_ns=ns(profile.deadline),
        lifespan_ns=ns(profile.lifespan),
        liveliness=LivelinessPolicy(int(profile.liveliness)),
        liveliness_lease_duration_ns=ns(profile.liveliness_lease_duration),
        avoid_ros_namespace_conventions=bool(profile.avoid_ros_namespace_conventions),
    )
    return ours.to_bag_dict()


def as_profile(qos: QoSProfile | int) -> QoSProfile:
    """Accept rclpy's shorthand: an int is a KEEP_LAST depth with default policies."""
    if isinstance(qos, QoSProfile):
        return qos
    if isinstance(qos, bool) or not isinstance(qos, int):
        raise TypeError(f"qos_profile must be a QoSProfile or an int depth, got {qos!r}")
    return QoSProfile(depth=qos)


def compatible(offered: QoSProfile, requested: QoSProfile) -> bool:
    """Return True if a writer offering ``offered`` matches a reader requesting ``requested``.

    DDS request/offered rules for the policies modelled here: a BEST_EFFORT
    writer cannot serve a RELIABLE reader; a VOLATILE writer cannot serve a
    TRANSIENT_LOCAL reader; an offered deadline must not exceed the requested one.
    """
    if (
        offered.reliability == ReliabilityPolicy.BEST_EFFORT
        and requested.reliability == ReliabilityPolicy.RELIABLE
    ):
        return False
    if (
        offered.durability == DurabilityPolicy.VOLATILE
        and requested.durability == DurabilityPolicy.TRANSIENT_LOCAL
    ):
        return False
    return offered.deadline_ns <= requested.deadline_ns


#: rclpy.qos.qos_profile_sensor_data
qos_profile_sensor_data = QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT)
#: rclpy.qos.qos_profile_system_default
qos_profile_system_default = QoSProfile()
#: rclpy.qos.qos_profile_parameter_events
qos_profile_parameter_events = QoSProfile(depth=1000)
#: rcl's rosout publisher (rmw_qos_profile_rosout_default): reliable, transient local,
#: keep last 1000, messages live 10 s
qos_profile_rosout = QoSProfile(
    depth=1000, durability=DurabilityPolicy.TRANSIENT_LOCAL, lifespan_ns=10_000_000_000
)
#: rclpy.qos.qos_profile_services_default
qos_profile_services_default = QoSProfile(depth=10)
#: latched topics (``/robot_description``): transient local, keep last 1
qos_profile_latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
#: the lock-step tick protocol: reliable and deep enough that nothing it waits for is dropped;
#: transient local, so a board that joins after the plant published tick 0 still gets it
#: (the graph then starts in any order, in-process or across processes)
qos_profile_lockstep = QoSProfile(
    depth=1000,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)


def subscription_qos(offered: list[QoSProfile]) -> QoSProfile:
    """Return a keep-all QoS served by every offered profile (transient local if all offer it)."""
    reliable = bool(offered) and all(q.reliability == ReliabilityPolicy.RELIABLE for q in offered)
    latched = bool(offered) and all(
        q.durability == DurabilityPolicy.TRANSIENT_LOCAL for q in offered
    )
    depth = max((q.depth for q in offered), default=10)
    return QoSProfile(
        depth=max(depth, 1),
        history=HistoryPolicy.KEEP_ALL,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )
