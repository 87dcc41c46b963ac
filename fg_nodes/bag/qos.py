"""QoS profiles in the dict form of a Jazzy ``metadata.yaml``.

rosbag2 (version 9 metadata) stores each topic's offered QoS profiles as a YAML
list of maps::

    - history: keep_last
      depth: 10
      reliability: reliable
      durability: volatile
      deadline: {sec: 9223372036, nsec: 854775807}
      ...

An "infinite" duration (the rmw default for deadline, lifespan and liveliness
lease) is written as ``sec: 9223372036, nsec: 854775807``, i.e. INT64_MAX
nanoseconds split into seconds and nanoseconds.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypedDict

from fg_nodes.bag.errors import BagTopicError

#: INT64_MAX nanoseconds, the rmw "infinite" duration.
INFINITE_NS: int = 2**63 - 1

HISTORY_POLICIES = ("keep_last", "keep_all", "system_default", "unknown")
RELIABILITY_POLICIES = ("reliable", "best_effort", "system_default", "best_available", "unknown")
DURABILITY_POLICIES = (
    "volatile",
    "transient_local",
    "system_default",
    "best_available",
    "unknown",
)
LIVELINESS_POLICIES = (
    "automatic",
    "manual_by_topic",
    "system_default",
    "best_available",
    "unknown",
)

QOS_KEYS = (
    "history",
    "depth",
    "reliability",
    "durability",
    "deadline",
    "lifespan",
    "liveliness",
    "liveliness_lease_duration",
    "avoid_ros_namespace_conventions",
)


class DurationDict(TypedDict):
    """A ROS duration as written in metadata.yaml: whole seconds and nanoseconds (0..1e9-1)."""

    sec: int
    nsec: int


class QosProfileDict(TypedDict):
    """One offered QoS profile in the metadata.yaml (version 9) dict format.

    ``depth`` is a message count; durations are :class:`DurationDict` (s, ns).
    """

    history: str
    depth: int
    reliability: str
    durability: str
    deadline: DurationDict
    lifespan: DurationDict
    liveliness: str
    liveliness_lease_duration: DurationDict
    avoid_ros_namespace_conventions: bool


def duration_dict(ns: int | None) -> DurationDict:
    """Return the metadata.yaml form of a duration of ``ns`` nanoseconds (None = infinite)."""
    if ns is None:
        ns = INFINITE_NS
    if not isinstance(ns, int) or isinstance(ns, bool) or ns < 0:
        raise BagTopicError(f"QoS duration must be a non-negative integer of ns, got {ns!r}")
    return DurationDict(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)


def _seconds_to_ns(value: float | None, what: str) -> int | None:
    if value is None:
        return None
    try:
        seconds = float(value)
    except (TypeError, ValueError) as exc:
        raise BagTopicError(f"QoS {what} must be a number of seconds, got {value!r}") from exc
    if not seconds >= 0.0:
        raise BagTopicError(f"QoS {what} must be >= 0 s, got {value!r}")
    if seconds == float("inf") or seconds * 1e9 >= INFINITE_NS:
        return None
    return round(seconds * 1e9)


def qos_profile(
    *,
    history: str = "keep_last",
    depth: int = 10,
    reliability: str = "reliable",
    durability: str = "volatile",
    deadline_s: float | None = None,
    lifespan_s: float | None = None,
    liveliness: str = "automatic",
    liveliness_lease_duration_s: float | None = None,
    avoid_ros_namespace_conventions: bool = False,
) -> QosProfileDict:
    """Build a QoS profile dict; durations are in seconds, ``None`` meaning infinite.

    The defaults are the rclpy/rclcpp default publisher profile (reliable,
    volatile, keep_last 10, infinite durations, automatic liveliness), which is
    what ``ros2 bag record`` writes for an ordinary publisher.
    """
    profile = QosProfileDict(
        history=history,
        depth=depth,
        reliability=reliability,
        durability=durability,
        deadline=duration_dict(_seconds_to_ns(deadline_s, "deadline")),
        lifespan=duration_dict(_seconds_to_ns(lifespan_s, "lifespan")),
        liveliness=liveliness,
        liveliness_lease_duration=duration_dict(
            _seconds_to_ns(liveliness_lease_duration_s, "liveliness_lease_duration")
        ),
        avoid_ros_namespace_conventions=avoid_ros_namespace_conventions,
    )
    return validate_qos(profile)


def default_qos() -> QosProfileDict:
    """Return the default profile: reliable, volatile, keep_last 10, infinite durations."""
    return qos_profile()


def _check_duration(value: Any, key: str) -> DurationDict:
    if not isinstance(value, Mapping) or set(value) != {"sec", "nsec"}:
        raise BagTopicError(f"QoS {key} must be a map with keys sec and nsec, got {value!r}")
    sec, nsec = value["sec"], value["nsec"]
    for part in (sec, nsec):
        if not isinstance(part, int) or isinstance(part, bool) or part < 0:
            raise BagTopicError(f"QoS {key} must hold non-negative integers, got {value!r}")
    if nsec >= 1_000_000_000 and not (sec == 9223372036 and nsec == 854775807):
        raise BagTopicError(f"QoS {key}.nsec must be below 1e9, got {nsec}")
    return DurationDict(sec=sec, nsec=nsec)


def _check_policy(value: Any, key: str, allowed: tuple[str, ...]) -> str:
    if value not in allowed:
        raise BagTopicError(f"QoS {key} must be one of {', '.join(allowed)}; got {value!r}")
    return str(value)


def validate_qos(profile: Mapping[str, Any]) -> QosProfileDict:
    """Check a QoS profile dict and return a clean copy; raise BagTopicError naming the problem."""
    if not isinstance(profile, Mapping):
        raise BagTopicError(f"a QoS profile must be a dict, got {type(profile).__name__}")
    keys = set(profile)
    missing = [k for k in QOS_KEYS if k not in keys]
    extra = sorted(keys - set(QOS_KEYS))
    if missing or extra:
        raise BagTopicError(
            f"QoS profile keys wrong: missing {missing or 'none'}, unknown {extra or 'none'}"
        )
    depth = profile["depth"]
    if not isinstance(depth, int) or isinstance(depth, bool) or depth < 0:
        raise BagTopicError(f"QoS depth must be a non-negative integer, got {depth!r}")
    avoid = profile["avoid_ros_namespace_conventions"]
    if not isinstance(avoid, bool):
        raise BagTopicError(f"QoS avoid_ros_namespace_conventions must be a bool, got {avoid!r}")
    return QosProfileDict(
        history=_check_policy(profile["history"], "history", HISTORY_POLICIES),
        depth=depth,
        reliability=_check_policy(profile["reliability"], "reliability", RELIABILITY_POLICIES),
        durability=_check_policy(profile["durability"], "durability", DURABILITY_POLICIES),
        deadline=_check_duration(profile["deadline"], "deadline"),
        lifespan=_check_duration(profile["lifespan"], "lifespan"),
        liveliness=_check_policy(profile["liveliness"], "liveliness", LIVELINESS_POLICIES),
        liveliness_lease_duration=_check_duration(
            profile["liveliness_lease_duration"], "liveliness_lease_duration"
        ),
        avoid_ros_namespace_conventions=avoid,
    )
