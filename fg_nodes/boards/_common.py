"""Small helpers shared by the board nodes (rclpy API subset only).

- :func:`view_stamp`: a :class:`~fg_nodes.runtime.lockstep.TickInput` stamp getter for a
  ``fg_msgs_py.views`` view; a malformed message gets stamp -1 (off the tick grid), so
  the lock-step layer logs and drops it instead of the callback raising.
- :func:`view_msg`: the ``std_msgs/Float64MultiArray`` of a view from its values, with
  the view's layout built once (``View.to_msg`` rebuilds and re-checks it every call,
  which costs ~10x more at 1 kHz).
- :func:`make_lockstep`: a :class:`~fg_nodes.runtime.lockstep.LockStep` from the common
  board parameters ``tick_period`` (s), ``period_ticks``, ``timing`` and
  ``real_time_factor``.
- :class:`Diagnostics`: one ``diagnostic_msgs/DiagnosticStatus`` per board on
  ``/diagnostics``, published when its level or message changes.
- :class:`StallWatchdog`: a steady-clock timer that reports on ``/diagnostics`` when a
  lock-step board has not fired a tick for ``stall_timeout`` s of wall time. It only
  reads the tick counter, so it cannot change lock-step results.
- :class:`PeerWatch`: a steady-clock poll of the ROS graph for the nodes a board
  depends on (``peer_nodes``); a peer that was in the graph and left it is reported
  once at ERROR and handed to the board's ``on_lost``, which puts the board in its
  safe state (zero torque). Detection bound: docs/graph.md, Node loss.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

from fg_msgs_py.diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from fg_msgs_py.geometry_msgs.msg import PoseStamped, WrenchStamped
from fg_msgs_py.std_msgs.msg import Float64MultiArray
from fg_msgs_py.views import View, ViewError
from fg_nodes.runtime import Clock, ClockType, time_msg
from fg_nodes.runtime.lockstep import LockStep, TickCallback, TickInput
from fg_nodes.runtime.names import fully_qualified_node_name
from fg_nodes.runtime.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

__all__ = [
    "DIAGNOSTICS_TOPIC",
    "ERROR",
    "OK",
    "QOS_DIAGNOSTICS",
    "WARN",
    "Diagnostics",
    "PeerWatch",
    "StallWatchdog",
    "contact_state_msg",
    "input_torques",
    "make_lockstep",
    "pose_msg",
    "quat_z",
    "status_array",
    "view_msg",
    "view_stamp",
    "watch_board",
    "yaw_of",
]

DIAGNOSTICS_TOPIC = "/diagnostics"

#: ``/diagnostics`` publishers: reliable, transient local, last 100 reports, so a node
#: that joins late (the recorder in another process, a monitor) still gets the reports
#: made before it came up; volatile subscribers (rqt, ros2 topic echo) match it too
QOS_DIAGNOSTICS = QoSProfile(
    depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)
OK = 0
WARN = 1
ERROR = 2


def status_array(
    level: int,
    name: str,
    message: str,
    stamp_ns: int,
    values: Mapping[str, Any],
    hardware_id: str = "",
) -> DiagnosticArray:
    """A ``DiagnosticArray`` stamped ``stamp_ns`` (ns) holding one ``DiagnosticStatus``:
    ``level``, ``name``, ``message`` and the key/values ``values`` (as strings)."""
    arr = DiagnosticArray()
    arr.header.stamp = time_msg(int(stamp_ns))
    arr.status = [
        DiagnosticStatus(
            level=bytes([level]) if isinstance(DiagnosticStatus.OK, bytes) else level,
            name=name,
            message=message,
            hardware_id=hardware_id or name,
            values=[KeyValue(key=str(k), value=str(v)) for k, v in values.items()],
        )
    ]
    return arr


def diagnostic_level(value: Any) -> int:
    """A DiagnosticStatus level as an int (the field is a byte)."""
    if isinstance(value, bytes | bytearray):
        return value[0] if value else 0
    return int(value)


def view_stamp(view: type[View]) -> Callable[[Any], int]:
    """Stamp getter (ns) for messages carrying ``view``; -1 for a malformed message."""

    def stamp(msg: Any) -> int:
        try:
            view.check_msg(msg)
            value = float(msg.data[0])
        except (ViewError, IndexError, TypeError, ValueError):
            return -1
        if not math.isfinite(value) or not value.is_integer():
            return -1
        return int(value)

    return stamp


def quat_z(theta: float) -> tuple[float, float, float, float]:
    """The quaternion (x, y, z, w) of a turn by ``theta`` (rad) about z."""
    return (0.0, 0.0, math.sin(0.5 * theta), math.cos(0.5 * theta))


def yaw_of(q: Any) -> float:
    """The angle about z (rad) of a quaternion that turns about z only (a planar pose)."""
    return 2.0 * math.atan2(float(q.z), float(q.w))


def pose_msg(
    stamp: Any, frame: str, x: float, y: float, z: float = 0.0, theta: float = 0.0
) -> PoseStamped:
    """A ``geometry_msgs/PoseStamped`` at (x, y, z) in ``frame``, turned by ``theta`` (rad)
    about z, stamped ``stamp`` (a ``builtin_interfaces/Time``)."""
    m = PoseStamped()
    m.header.stamp = stamp
    m.header.frame_id = frame
    m.pose.position.x, m.pose.position.y, m.pose.position.z = float(x), float(y), float(z)
    o = m.pose.orientation
    o.x, o.y, o.z, o.w = quat_z(float(theta))
    return m


def wrench_msg(stamp: Any, frame: str, wrench: Iterable[float]) -> WrenchStamped:
    """A ``geometry_msgs/WrenchStamped`` of ``wrench`` = (f_x, f_y, f_z, m_x, m_y, m_z)
    (N, N·m) in ``frame``, stamped ``stamp`` (a ``builtin_interfaces/Time``)."""
    msg = WrenchStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = frame
    f, m = msg.wrench.force, msg.wrench.torque
    f.x, f.y, f.z, m.x, m.y, m.z = (float(x) for x in wrench)
    return msg


def contact_state_msg(
    t_ns: int,
    state: int,
    confidence: float,
    points: Sequence[Iterable[float]] = (),
    normals: Sequence[Iterable[float]] = (),
) -> Any:
    """A ``ContactState`` view (``Float64MultiArray``) of ``state`` and ``confidence``
    with up to two contact points and normals, NaN where there are fewer."""
    from fg_msgs_py.views import ContactState

    def four(pairs: Sequence[Iterable[float]]) -> list[float]:
        flat = [float(c) for pair in pairs[:2] for c in pair]
        return flat + [math.nan] * (4 - len(flat))

    return view_msg(ContactState, t_ns, [float(state), confidence, *four(points), *four(normals)])


_LAYOUTS: dict[type[View], tuple[Any, int]] = {}


def view_msg(view: type[View], stamp_ns: int, values: Sequence[float]) -> Any:
    """``Float64MultiArray`` carrying ``view`` with ``stamp_ns`` (ns) and the other fields'
    concatenated ``values`` (in the view's units); equal to ``view(...).to_msg()``.
    """
    cached = _LAYOUTS.get(view)
    if cached is None:
        from fg_msgs_py.std_msgs.msg import MultiArrayDimension, MultiArrayLayout

        counts = list(view.field_sizes().values())
        dims = [
            MultiArrayDimension(label=label, size=c, stride=c)
            for label, c in zip(view.labels(), counts, strict=True)
        ]
        cached = (MultiArrayLayout(dim=dims, data_offset=0), sum(counts) - 1)
        _LAYOUTS[view] = cached
    layout, n = cached
    if len(values) != n:
        raise ViewError(f"{view.__name__}: expected {n} values after the stamp, got {len(values)}")
    msg = Float64MultiArray()
    msg.layout = layout
    msg.data = [float(stamp_ns), *(float(v) for v in values)]
    return msg


def make_lockstep(
    node: Any,
    values: Mapping[str, Any],
    inputs: Sequence[TickInput],
    on_tick: TickCallback,
    *,
    autostart: bool = True,
) -> LockStep:
    """A LockStep on ``node`` from the board parameters in ``values``.

    Uses ``tick_period`` (s, the plant's servo period), ``period_ticks`` (base ticks
    per board tick), ``timing`` (``lockstep`` | ``wallclock``) and ``real_time_factor``.
    """
    return LockStep(
        node,
        base_period_ns=int(round(float(values["tick_period"]) * 1e9)),
        inputs=inputs,
        on_tick=on_tick,
        period=int(values["period_ticks"]),
        mode=str(values["timing"]),
        real_time_factor=float(values["real_time_factor"]),
        autostart=autostart,
    )


#: the name of a board's wall-clock timing status on /diagnostics, after the node's
TIMING_STATUS = "tick timing"
#: how often (s of wall time) a board in wallclock timing reports its ticks' timing
TIMING_REPORT_S = 1.0


class Diagnostics:
    """The board's health status on ``/diagnostics``, published on change.

    ``report(level, message, **values)`` publishes a ``DiagnosticArray`` holding one
    ``DiagnosticStatus`` named after the node when ``(level, message)`` differs from
    the last report; ``stamp_ns`` (ns) stamps the array header. ``history`` keeps
    every published ``(level, message)`` pair.
    """

    def __init__(self, node: Any, hardware_id: str = "") -> None:
        """Create the ``/diagnostics`` publisher for ``node``."""
        self._node = node
        self._name = node.get_name()
        self._hw = hardware_id or self._name
        self._pub = node.create_publisher(DiagnosticArray, DIAGNOSTICS_TOPIC, QOS_DIAGNOSTICS)
        self._last: tuple[int, str] | None = None
        self.history: list[tuple[int, str]] = []

    @property
    def level(self) -> int:
        """Level of the last report (OK before any)."""
        return OK if self._last is None else self._last[0]

    def report(self, level: int, message: str, stamp_ns: int = 0, **values: Any) -> bool:
        """Publish (level, message) if it changed; returns True if published."""
        key = (int(level), str(message))
        if key == self._last:
            return False
        self._last = key
        self.history.append(key)
        self._publish(key[0], self._name, key[1], stamp_ns, values)
        return True

    def _publish(
        self, level: int, name: str, message: str, stamp_ns: int, values: Mapping[str, Any]
    ) -> None:
        """Publish one DiagnosticStatus of this board in a DiagnosticArray stamped ``stamp_ns``."""
        self._pub.publish(status_array(level, name, message, stamp_ns, values, self._hw))

    def report_timing(self, timing: Any, stamp_ns: int) -> None:
        """Publish how the board's wall-clock ticks kept their deadlines
        (``fg_nodes.runtime.lockstep.WallTiming``) as a status of its own,
        ``<node>: tick timing``: WARN once a tick was missed, else OK. The board's
        health status is left as it is."""
        values = {
            "ticks": timing.ticks,
            "missed_ticks": timing.missed,
            "lateness_p50_us": f"{timing.lateness_p50_us:.1f}",
            "lateness_p99_us": f"{timing.lateness_p99_us:.1f}",
            "lateness_max_us": f"{timing.lateness_max_us:.1f}",
        }
        level = WARN if timing.missed else OK
        name = f"{self._name}: {TIMING_STATUS}"
        self._publish(level, name, timing.describe(), stamp_ns, values)

    def report_trip(self, trip: Any, reaction: str, stamp_ns: int) -> None:
        """Report a latched safety trip (``fg_nodes.core.safety.Trip``) as ERROR with its
        cause, detail and time, and log it, once per trip; ``reaction`` says what the board
        does meanwhile."""
        text = f"safety trip: {trip.describe()}; {reaction}"
        if self.report(
            ERROR, text, stamp_ns, trip=trip.cause, detail=trip.detail, trip_time=f"{trip.t:.6f}"
        ):
            self._node.get_logger().error(text)


def serve_safety_reset(
    node: Any,
    latch: Any,
    reset: Callable[[], tuple[bool, str]],
    on_cleared: Callable[[], object] | None = None,
) -> None:
    """``~/reset_safety`` (std_srvs/Trigger) on ``node``: answers with ``reset()``'s
    (granted, message); a trip of ``latch`` it clears is logged and ``on_cleared`` called."""
    from fg_msgs_py.std_srvs.srv import Trigger

    def handle(request: Any, response: Any) -> Any:
        was_tripped = latch.tripped
        response.success, response.message = reset()
        if response.success and was_tripped:
            node.get_logger().info(f"safety reset: {response.message}")
            if on_cleared is not None:
                on_cleared()
        return response

    node.create_service(Trigger, "~/reset_safety", handle)


class StallWatchdog:
    """Steady-clock watchdog: reports when ``lockstep`` fired no tick for ``timeout`` s.

    ``waiting_for()`` names what the board waits for (used in the message). A stall
    is reported at ERROR once; the next tick clears it with an OK report. Before the
    board's first tick the graph is still starting (processes import, discover each
    other, the plant comes last): a wait then is logged, not reported on
    ``/diagnostics``, so what is recorded does not depend on how long start-up took.
    """

    def __init__(
        self,
        node: Any,
        lockstep: LockStep,
        diagnostics: Diagnostics,
        timeout: float,
        waiting_for: Callable[[], str],
    ) -> None:
        """Start the watchdog timer (period timeout/4, steady clock); ``timeout`` in s."""
        self._lockstep = lockstep
        self._diag = diagnostics
        self._timeout_ns = int(timeout * 1e9)
        self._waiting_for = waiting_for
        self._clock = Clock(clock_type=ClockType.STEADY_TIME)
        self._last_count = lockstep.ticks_fired
        self._last_change = self._clock.now().nanoseconds
        self.stalled = False
        self._logger = node.get_logger()
        self._waiting_logged = False
        self.timer = node.create_timer(max(timeout / 4.0, 1e-3), self.check, clock=self._clock)

    def check(self) -> None:
        """Compare the tick counter with its last value; report a stall or its end."""
        now = self._clock.now().nanoseconds
        count = self._lockstep.ticks_fired
        if count != self._last_count:
            self._last_count = count
            self._last_change = now
            if self.stalled:
                self.stalled = False
                self._diag.report(
                    OK, "ticking again", self._lockstep.tick_time_ns(self._lockstep.next_tick)
                )
            return
        if count == 0:  # start-up: no tick yet
            if not self._waiting_logged and now - self._last_change >= self._timeout_ns:
                self._waiting_logged = True
                self._logger.warning(
                    f"no first tick after {(now - self._last_change) / 1e9:.1f} s, waiting"
                    f" for {self._waiting_for()}"
                )
            return
        if not self.stalled and now - self._last_change >= self._timeout_ns:
            self.stalled = True
            waited = (now - self._last_change) / 1e9
            self._diag.report(
                ERROR,
                f"stalled: no tick for {waited:.1f} s, waiting for {self._waiting_for()}",
                self._lockstep.tick_time_ns(self._lockstep.next_tick),
                next_tick=self._lockstep.next_tick,
            )


#: topics of the ROS graph itself, which a start gate does not wait on (recorders leave
#: them out of a run's bag)
GRAPH_TOPICS = frozenset({"/rosout", "/parameter_events"})
#: wall-time period (s) of a start gate's graph poll
START_GATE_POLL_S = 0.02


class StartGate:
    """Holds a time owner's first tick until the nodes named in ``start_after`` (full
    names, such as ``/recorder``) subscribe to every topic the board publishes (but for
    :data:`GRAPH_TOPICS`), then starts ``lockstep``.

    A launch starts all its processes at once; a time owner that ticked at once could run
    ahead of a recorder still importing, and the bag would lack the start of the run.
    Empty ``start_after``: the lock-step starts now. The graph is polled every
    :data:`START_GATE_POLL_S` s of wall time (``get_subscriptions_info_by_topic``, the rclpy
    graph API, so it works on every backend).
    """

    def __init__(self, node: Any, lockstep: LockStep, start_after: Sequence[str]) -> None:
        """Start ``lockstep`` now, or once every node of ``start_after`` has subscribed."""
        self._node = node
        self._lockstep = lockstep
        self.nodes = [n if n.startswith("/") else f"/{n}" for n in start_after if n.strip()]
        self.started = False
        self.timer: Any = None
        if not self.nodes:
            self._start()
            return
        self.timer = node.create_timer(
            START_GATE_POLL_S, self.check, clock=Clock(clock_type=ClockType.STEADY_TIME)
        )
        self.check()

    def missing(self) -> list[tuple[str, str]]:
        """(node, topic) of each subscription the first tick still waits for."""
        topics = sorted({p.topic_name for p in self._node.publishers} - GRAPH_TOPICS)
        out: list[tuple[str, str]] = []
        for topic in topics:
            have = {
                fully_qualified_node_name(e.node_namespace, e.node_name)
                for e in self._node.get_subscriptions_info_by_topic(topic)
            }
            out.extend((n, topic) for n in self.nodes if n not in have)
        return out

    def check(self) -> None:
        """Poll the graph once; start the lock-step once nothing is missing."""
        if not self.started and not self.missing():
            self._node.get_logger().info(
                f"{', '.join(self.nodes)} subscribed to every topic of this board: first tick"
            )
            self._start()

    def waiting_for(self) -> str:
        """What the first tick waits for, as a phrase (empty once started)."""
        if self.started:
            return ""
        missing = self.missing()
        nodes = sorted({n for n, _ in missing})
        topics = sorted({t for _, t in missing})
        return f"{' and '.join(nodes)} to subscribe to {', '.join(topics)} (start_after)"

    def _start(self) -> None:
        self.started = True
        if self.timer is not None:
            self.timer.cancel()
        self._lockstep.start()


def report_wall_timing(node: Any, lockstep: LockStep, diagnostics: Diagnostics) -> None:
    """In ``wallclock`` timing, publish the board's tick timing (lateness, missed ticks)
    on ``/diagnostics`` every ``TIMING_REPORT_S`` s of wall time; nothing in lock-step."""
    if lockstep.mode != "wallclock":
        return

    def report() -> None:
        timing = lockstep.wall_timing()
        if timing is not None:
            diagnostics.report_timing(timing, lockstep.tick_time_ns(lockstep.next_tick))

    node.create_timer(TIMING_REPORT_S, report, clock=Clock(clock_type=ClockType.STEADY_TIME))


class PeerWatch:
    """Steady-clock watch of the graph for the nodes a board needs (``peers``: full names).

    Every ``period`` s of wall time it reads ``node.get_node_names_and_namespaces()``
    (the rclpy graph API, so it works on every backend). A peer is *present* once
    seen; a present peer missing from the graph is *lost*: the watch logs it, reports
    ERROR ``node <peer> left the graph`` on ``/diagnostics`` and calls
    ``on_lost(peer)`` once. A loss is latched: a peer that comes back is logged but
    the board stays in its safe state (its state no longer matches the peer's).
    A peer never seen is not lost (the graph may still be starting).
    """

    def __init__(
        self,
        node: Any,
        peers: Sequence[str],
        diagnostics: Diagnostics,
        on_lost: Callable[[str], None],
        period: float,
        stamp: Callable[[], int] | None = None,
    ) -> None:
        """Start polling every ``period`` s (steady clock); ``peers`` like ``/sequencer``.

        ``stamp()`` gives the stamp (ns) of the ERROR report (default: the node's clock,
        sim time under ``use_sim_time``).
        """
        if not period > 0 or not math.isfinite(period):
            raise ValueError(f"peer poll period must be a positive number of s, got {period}")
        self._node = node
        self.peers = [p if p.startswith("/") else f"/{p}" for p in peers]
        self._diag = diagnostics
        self._on_lost = on_lost
        self._stamp = stamp or (lambda: int(node.get_clock().now().nanoseconds))
        self._clock = Clock(clock_type=ClockType.STEADY_TIME)
        self.seen: set[str] = set()
        self.lost: list[str] = []
        self.timer = (
            node.create_timer(float(period), self.check, clock=self._clock) if self.peers else None
        )

    @classmethod
    def for_board(
        cls,
        node: Any,
        values: Mapping[str, Any],
        diagnostics: Diagnostics,
        lockstep: LockStep,
        on_lost: Callable[[str], None] = lambda peer: None,
    ) -> PeerWatch:
        """The watch of a lock-step board from its ``peer_nodes`` and ``peer_poll_period``
        parameters; losses are stamped with the tick the board waits for (ns)."""
        return cls(
            node,
            list(values["peer_nodes"]),
            diagnostics,
            on_lost,
            float(values["peer_poll_period"]),
            stamp=lambda: lockstep.tick_time_ns(lockstep.next_tick),
        )

    def check(self) -> None:
        """Poll the graph once; report and hand over each newly lost peer."""
        present = {
            fully_qualified_node_name(ns, n) for n, ns in self._node.get_node_names_and_namespaces()
        }
        for peer in self.peers:
            if peer in present:
                if peer in self.lost and peer not in self.seen:
                    self._node.get_logger().warn(
                        f"node {peer} is back in the graph; staying in the safe state"
                    )
                self.seen.add(peer)
            elif peer in self.seen:
                self.seen.discard(peer)
                if peer in self.lost:
                    continue
                self.lost.append(peer)
                reason = f"node {peer} left the graph"
                self._node.get_logger().error(reason)
                self._diag.report(ERROR, reason, self._stamp(), missing=" ".join(self.lost))
                self._on_lost(peer)

    def cancel(self) -> None:
        """Stop polling."""
        if self.timer is not None:
            self.timer.cancel()


def watch_board(
    node: Any,
    lockstep: LockStep,
    diagnostics: Diagnostics,
    values: Mapping[str, Any],
    waiting_for: Callable[[], str],
    on_lost: Callable[[str], None] = lambda peer: None,
) -> tuple[StallWatchdog, PeerWatch]:
    """The watches of a lock-step board from its ``stall_timeout``, ``peer_nodes`` and
    ``peer_poll_period`` parameters: its :class:`StallWatchdog` (``waiting_for`` names what
    it waits for), its :class:`PeerWatch` (``on_lost`` puts it in its safe state) and, in
    ``wallclock`` timing, its tick-timing reports (:func:`report_wall_timing`)."""
    watchdog = StallWatchdog(
        node, lockstep, diagnostics, float(values["stall_timeout"]), waiting_for
    )
    peers = PeerWatch.for_board(node, values, diagnostics, lockstep, on_lost)
    report_wall_timing(node, lockstep, diagnostics)
    return watchdog, peers


def input_torques(
    node: Any,
    diagnostics: Diagnostics,
    msg: Any,
    topic: str,
    t_ns: int,
    limit: Sequence[float] | None = None,
) -> tuple[float, float, float]:
    """The ``MotorTorques`` a plant board applies from ``msg`` of ``topic`` at ``t_ns``:
    zero without a message; zero, a log line and an ERROR on ``/diagnostics`` for a
    malformed or non-finite one; with ``limit`` (N·m per joint, the actuators'
    saturation) clipped to it, WARN while clipped; OK reported again once they are finite
    and within it."""
    from fg_msgs_py.views import MotorTorques

    if msg is None:
        return (0.0, 0.0, 0.0)
    try:
        tau = MotorTorques.from_msg(msg).tau
    except Exception as exc:  # a malformed message in wallclock timing
        reason = f"malformed {topic}: {exc}"
    else:
        if all(math.isfinite(x) for x in tau):
            if limit is not None:
                a, b, c = (max(-m, min(m, x)) for x, m in zip(tau, limit, strict=True))
                if (a, b, c) != tuple(tau):
                    over = " ".join(str(i + 1) for i, x in enumerate(tau) if x != (a, b, c)[i])
                    diagnostics.report(WARN, f"actuator limit on joint(s) {over}", t_ns)
                    return (a, b, c)
            if diagnostics.level != OK:
                diagnostics.report(OK, "torques finite", t_ns)
            return (tau[0], tau[1], tau[2])
        reason = f"non-finite {topic} {list(tau)} N·m: applying zero torque"
    node.get_logger().error(f"t = {t_ns / 1e9:.3f} s: {reason}")
    diagnostics.report(ERROR, reason, t_ns)
    return (0.0, 0.0, 0.0)
