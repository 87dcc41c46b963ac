"""``fg bag play``: republish a bag's messages on their topics, in log-time order.

:class:`BagPlayer` is a node that publishes each recorded message (deserialized
into its message class) with a publisher of the topic's first recorded QoS
profile, and publishes ``/clock`` from the bag's log time before every message
whose time is new (unless the bag records ``/clock`` itself, which is then
replayed as it is). ``rate`` paces log time against the wall clock (1 = real
time, 2 = twice as fast); ``rate = 0`` publishes as fast as the executor runs,
in batches of ``batch`` messages per callback so other nodes keep running.
"""

from __future__ import annotations

import time
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import fg_msgs_py
from fg_nodes.analysis.series import AnalysisError
from fg_nodes.bag import BagMessage, BagReader
from fg_nodes.runtime import (
    Clock,
    ClockType,
    DurabilityPolicy,
    HistoryPolicy,
    Node,
    QoSProfile,
    ReliabilityPolicy,
    time_msg,
)
from fg_nodes.runtime.qos import INFINITE_NS

_REL = {"reliable": ReliabilityPolicy.RELIABLE, "best_effort": ReliabilityPolicy.BEST_EFFORT}
_DUR = {
    "transient_local": DurabilityPolicy.TRANSIENT_LOCAL,
    "volatile": DurabilityPolicy.VOLATILE,
}
_HIST = {"keep_last": HistoryPolicy.KEEP_LAST, "keep_all": HistoryPolicy.KEEP_ALL}


def qos_from_bag(profile: dict[str, Any] | None) -> QoSProfile:
    """Return the :class:`QoSProfile` of one ``offered_qos_profiles`` entry (default if None)."""
    if not profile:
        return QoSProfile(depth=10)

    def dur(key: str) -> int:
        d = profile.get(key) or {}
        ns = int(d.get("sec", 0)) * 1_000_000_000 + int(d.get("nsec", 0))
        return INFINITE_NS if ns >= INFINITE_NS or ns == 0 else ns

    return QoSProfile(
        history=_HIST.get(str(profile.get("history")), HistoryPolicy.KEEP_LAST),
        depth=max(1, int(profile.get("depth", 10) or 10)),
        reliability=_REL.get(str(profile.get("reliability")), ReliabilityPolicy.RELIABLE),
        durability=_DUR.get(str(profile.get("durability")), DurabilityPolicy.VOLATILE),
        deadline_ns=dur("deadline"),
        lifespan_ns=dur("lifespan"),
        liveliness_lease_duration_ns=dur("liveliness_lease_duration"),
    )


class BagPlayer(Node):
    """Republishes a bag (see the module docstring); :attr:`done` turns true at its end.

    Args:
        bag: the bag directory.
        rate: log-time seconds per wall second (> 0), or 0 for as fast as possible.
        topics: only these topics (default: all).
        clock: publish ``/clock`` from the log time (ignored if the bag has ``/clock``).
        batch: messages per callback when ``rate`` is 0.
        kwargs: passed to :class:`Node` (``context``, ``cli_args``, ...).
    """

    def __init__(
        self,
        bag: Path | str,
        *,
        rate: float = 1.0,
        topics: Sequence[str] | None = None,
        clock: bool = True,
        batch: int = 200,
        **kwargs: Any,
    ) -> None:
        if not rate >= 0.0:
            raise AnalysisError(f"rate must be >= 0 (0 = as fast as possible), got {rate!r}")
        if batch < 1:
            raise AnalysisError(f"batch must be >= 1, got {batch}")
        super().__init__("bag_player", **kwargs)
        self._reader = BagReader(bag)
        known = self._reader.topics()
        selected = list(known) if not topics else list(topics)
        missing = [t for t in selected if t not in known]
        if missing:
            self.destroy_node()
            raise AnalysisError(
                f"{bag}: no topic {', '.join(missing)} in the bag (topics: {', '.join(known)})"
            )
        self._pubs: dict[str, tuple[Any, type]] = {}
        for name in selected:
            info = known[name]
            cls = fg_msgs_py.get_type(info.type)
            qos = qos_from_bag(
                dict(info.offered_qos_profiles[0]) if info.offered_qos_profiles else None
            )
            self._pubs[name] = (self.create_publisher(cls, name, qos), cls)
        self._clock_pub = None
        if clock and "/clock" not in known:
            from fg_msgs_py.rosgraph_msgs.msg import Clock as ClockMsg

            self._clock_cls: Any = ClockMsg
            self._clock_pub = self.create_publisher(ClockMsg, "/clock", QoSProfile(depth=10))
        self._iter: Iterator[BagMessage] = self._reader.messages(selected)
        self._next: BagMessage | None = next(self._iter, None)
        self._rate = float(rate)
        self._batch = int(batch)
        self._last_clock: int | None = None
        self._t0_log: int | None = None
        self._t0_wall = 0.0
        self.published = 0
        self.done = self._next is None
        self._wall = Clock(clock_type=ClockType.STEADY_TIME)
        self._play_timer = self.create_timer(0.001, self._step, clock=self._wall)

    def _publish(self, m: BagMessage) -> None:
        if self._clock_pub is not None and m.log_time_ns != self._last_clock:
            self._clock_pub.publish(self._clock_cls(clock=time_msg(m.log_time_ns)))
            self._last_clock = m.log_time_ns
        pub, cls = self._pubs[m.topic]
        pub.publish(fg_msgs_py.deserialize(m.data, cls))
        self.published += 1

    def _step(self) -> None:
        if self._next is None:
            self._finish()
            return
        if self._t0_log is None:
            self._t0_log, self._t0_wall = self._next.log_time_ns, time.monotonic()
        if self._rate == 0.0:
            for _ in range(self._batch):
                if self._next is None:
                    break
                self._publish(self._next)
                self._next = next(self._iter, None)
        else:
            due = self._t0_log + (time.monotonic() - self._t0_wall) * self._rate * 1e9
            while self._next is not None and self._next.log_time_ns <= due:
                self._publish(self._next)
                self._next = next(self._iter, None)
        if self._next is None:
            self._finish()

    def _finish(self) -> None:
        if not self.done:
            self.done = True
            self.get_logger().info(f"played {self.published} messages")
        self._play_timer.cancel()
