"""The ``fault_relay`` node: a topic passed on through a faulty link (fault injection).

It subscribes to ``input`` (type ``message_type``, reliable, transient local, history 1000:
the lock-step QoS) and publishes each message, as its CDR bytes and unchanged, on
``output`` with the same QoS. The consumer is remapped to read ``output``
(:func:`fg_nodes.graphs.with_fault_relay`). Inside the window of message times
``fault_start`` to ``fault_end`` (s: the message's own stamp, else the node's clock) the
link is faulty (:class:`fg_nodes.core.faults.LinkFault`): a message is dropped with
probability ``drop`` (seeded by ``seed``) and one it passes waits ``delay`` s of wall time
first. Messages keep their order.

On ``/diagnostics`` it reports WARN once the first message inside the window comes
(``faulty link <input> -> <output>``), with the counts of messages passed, dropped and
delayed, and again, counts updated, when the window ends. What the consumer makes of
the fault is the consumer's (docs/faults.md, "Link faults").
"""

from __future__ import annotations

import collections
import math
from typing import Any

import fg_msgs_py
from fg_nodes.boards._common import OK, WARN, Diagnostics
from fg_nodes.boards.recorder import message_log_time_ns
from fg_nodes.params import ParamsError, declare_params
from fg_nodes.params.fault_relay import FaultRelayParams
from fg_nodes.runtime import Clock, ClockType, Node, qos_profile_lockstep
from fg_nodes.runtime.entry import run_node

__all__ = ["FaultRelay", "FaultRelayError", "main"]

#: wall-time period (s) of the check for delayed messages that are due
DUE_POLL_S = 0.001


class FaultRelayError(ValueError):
    """The fault relay cannot start with its parameters (names the parameter)."""


class FaultRelay(Node):
    """One faulty link. Attributes for tests and tools: ``fault`` (the core
    :class:`LinkFault`, with its counts), ``diagnostics``."""

    def __init__(self, **kwargs: Any) -> None:
        """Declare the parameters; raises FaultRelayError for bad ones."""
        super().__init__("fault_relay", **kwargs)
        try:
            p = declare_params(self, FaultRelayParams)()
        except ParamsError as exc:
            raise FaultRelayError(str(exc)) from exc
        self.fault = p.link_fault()
        cls = fg_msgs_py.get_type(p.message_type)
        self._cls = cls
        self._type_name = p.message_type
        self._names = f"{self.resolve_topic_name(p.input)} -> {self.resolve_topic_name(p.output)}"
        self.diagnostics = Diagnostics(self)
        self._wall = Clock(clock_type=ClockType.STEADY_TIME)
        self._due: collections.deque[tuple[int, bytes]] = collections.deque()
        self._inside = False
        self._pub = self.create_publisher(cls, p.output, qos_profile_lockstep)
        self._sub = self.create_subscription(
            cls, p.input, self._on_message, qos_profile_lockstep, raw=True
        )
        self._timer = (
            self.create_timer(DUE_POLL_S, self._send_due, clock=self._wall) if p.delay > 0 else None
        )

    def _time_ns(self, data: bytes) -> int:
        """The message's own stamp (ns), else the node's clock."""
        try:
            t = message_log_time_ns(fg_msgs_py.deserialize(data, self._type_name))
        except Exception:  # an undecodable message has no stamp to read: the clock's time
            t = None
        return int(self.get_clock().now().nanoseconds) if t is None else t

    def _on_message(self, data: Any) -> None:
        data = bytes(data)
        t_ns = self._time_ns(data)
        inside = self.fault.in_window(t_ns / 1e9)
        if inside != self._inside:
            self._inside = inside
            self._report(t_ns, "faulty link" if inside else "link restored")
        wait = self.fault.decide(t_ns / 1e9)
        if wait is None:
            return
        if wait > 0.0 or self._due:  # behind a delayed one: order is kept
            self._due.append((self._wall.now().nanoseconds + int(wait * 1e9), data))
            return
        self._pub.publish(data)

    def _send_due(self) -> None:
        now = self._wall.now().nanoseconds
        while self._due and self._due[0][0] <= now:
            self._pub.publish(self._due.popleft()[1])

    def _report(self, t_ns: int, what: str) -> None:
        f = self.fault
        text = (
            f"{what} {self._names}: drop {f.drop:g}, delay {f.delay:g} s from"
            f" {f.start:g} s{'' if math.isinf(f.end) else f' to {f.end:g} s'}"
        )
        self.get_logger().warning(f"t = {t_ns / 1e9:.3f} s: {text}")
        self.diagnostics.report(
            WARN if what == "faulty link" else OK,
            text,
            t_ns,
            passed=f.passed,
            dropped=f.dropped,
            delayed=f.delayed,
        )


def main(args: list[str] | None = None) -> int:
    """Run the fault relay (``ros2 run fg_nodes fault_relay``)."""
    return run_node(FaultRelay, args)
