"""``recorder`` (VME board 4): records the graph's topics to a rosbag2 MCAP bag.

Parameters (``configs/schema/recorder.yaml``): ``topics`` (empty strings are
ignored; the default ``[""]`` records every topic — the runtime cannot declare
an empty array), ``exclude`` (default ``[""]``, nothing), ``decimation``
(keep every n-th message per topic),
``bag_path`` (default ``bags/<UTC time>_<experiment>``; an existing path is
refused), ``time_base`` (``stamp`` | ``receive``), ``storage_compression``
(``none`` | ``zstd``), ``flush_period`` (s of log time), ``reorder_window``
(s), ``discovery_period`` (s, wall clock), ``discovery_every`` (messages) and
``end_time`` (s of log time; messages logged later are not written, counted in
``after_end``: the end of an experiment, so what the nodes say while the graph
shuts down stays out of its bag; 0 = no end). Once every stamped topic that
published within ``END_LOOKBACK_NS`` of the end, at the graph's pace, has
delivered a message from after it (per topic, messages arrive in order), the bag
holds everything up to the end: the recorder says so once on ``/diagnostics``
(key ``through_end``), which a runner waits for before it stops the graph; with
``exit_when_complete`` it then closes the bag and its process ends cleanly (a
launch of processes ends with it: ``fg_nodes.graphs.ending``).

Discovery. The graph is checked for topics at start, on a wall-clock timer,
after every ``discovery_every`` received messages and on every
``/parameter_events`` message (a starting node declares its parameters); a topic that appears
later is added then. Each topic is subscribed with a QoS its publishers can
serve: reliable only when all of them are reliable, transient local when all
of them offer it (so a lock-step topic's history published before the
recorder joined is not missed), keep-all history so nothing is dropped.
A topic is written to the bag with its publishers' offered QoS profiles.

Types fg_msgs_py does not provide. On a backend that can take them
(``supports_dynamic_types``: the dds backend), a topic of such a type is
recorded as ``ros2 bag record`` does: the recorder asks the publisher's node
for the type on its ``~/get_type_description`` service (with the ``.msg``
sources), checks the description's RIHS01 hash against the hash the publisher
announces, and then takes the topic's messages as CDR bytes, written
unchanged, with the publisher's ``.msg`` texts as the bag's schema. Messages
published before the answer came are not in the bag. A publisher that gives
no description within ``DESCRIBE_TIMEOUT_S`` (wall clock), announces no hash
or describes another type leaves the topic unrecorded, with the reason; so do
the inproc and rclpy backends, which take only the types fg_msgs_py provides.

Log times. A message's log time is its own stamp in ns: ``header.stamp``, a
``Float64MultiArray`` view's ``stamp_ns``, ``rosgraph_msgs/Clock.clock`` or
the first transform's stamp of a ``tf2_msgs/TFMessage``. A message without a
stamp gets the node's sim clock when ``use_sim_time`` is true (run the
recorder so in a graph with a ``/clock``); without sim time it gets the newest
stamp seen so far, so wall-clock times never mix with the experiment's time
base (in a graph without any stamps, every log time is then 0: record such a
graph with ``time_base:=receive``, which logs every message at the node clock's
time of receipt, as ``ros2 bag record`` does). Messages wait
in a buffer until the newest log time seen is more than ``reorder_window``
past them (with a window of 0: until a later log time is seen), and while a topic
at the graph's pace lags further behind, by up to ``lag_limit``, until it catches up (a
recorder that fell behind gets each topic's backlog in turn). They are then
written sorted by (log time, topic, bytes); topics enter the bag
when their first message is written. So the bag's content and byte layout
depend only on the messages and their stamps, never on callback order or
wall-clock time: two runs of one lock-step experiment give byte-identical
bags (unstamped topics are stamped by the receive-time sim clock and are
deterministic only as far as its value is). A message older than what was
already written (later than the window) is written at the last written log
time and counted in ``late``.

Failures. A message that cannot be serialized (a field of the wrong type) is
logged and counted in ``serialize_errors``; the rest of the bag is unaffected.
A write that fails (disk full) stops the recording and closes the bag on what
was written. Messages that never came are counted in ``missing``: on a topic at the
graph's pace (its last ``REGULAR_STEPS`` stamp steps equal), a jump by several steps
(a recorder further behind than its publishers' histories, a publisher that skipped
ticks). Each of these, late messages and topics that cannot be recorded
are also reported on ``/diagnostics`` (status ``recorder``, on change).
The bag is closed cleanly by :meth:`Recorder.destroy_node`, which context
shutdown calls; :func:`main` also turns SIGINT and SIGTERM into a clean
shutdown. A SIGKILL loses at most what came after the bag layer's last
periodic flush (``fg bag reindex`` repairs the bag).
"""

from __future__ import annotations

import contextlib
import functools
import heapq
import signal
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import FrameType
from typing import Any

import fg_msgs_py
from fg_msgs_py.dynamic import DynamicType, DynamicTypeError, from_response
from fg_msgs_py.views import ViewError, view_stamp_ns
from fg_nodes.bag import BagError, BagWriter
from fg_nodes.boards._common import ERROR, OK, WARN, Diagnostics
from fg_nodes.params import declare_params
from fg_nodes.params.recorder import RecorderParams
from fg_nodes.runtime import (
    Clock,
    ClockType,
    Node,
    QoSProfile,
    qos_profile_parameter_events,
    stamp_ns,
)
from fg_nodes.runtime.entry import run_node
from fg_nodes.runtime.node import Future
from fg_nodes.runtime.qos import bag_qos_dict, subscription_qos

_SERIALIZE_ERRORS = (
    fg_msgs_py.SerializationError,
    fg_msgs_py.MessageTypeError,
    fg_msgs_py.MessageValueError,
    TypeError,
    ValueError,
    AttributeError,
    OverflowError,
)


class RecorderError(RuntimeError):
    """The recorder cannot start (bad bag path, compression or parameters)."""


def message_log_time_ns(msg: Any) -> int | None:
    """Return a message's own stamp in ns (see the module docstring), or None without one."""
    header = getattr(msg, "header", None)
    if header is not None and hasattr(header, "stamp"):
        return stamp_ns(header.stamp)
    type_name = fg_msgs_py.ros_type_name(msg)
    if type_name == "rosgraph_msgs/msg/Clock":
        return stamp_ns(msg.clock)
    if type_name == "tf2_msgs/msg/TFMessage":
        return stamp_ns(msg.transforms[0].header.stamp) if msg.transforms else None
    if type_name == "std_msgs/msg/Float64MultiArray":
        try:
            return view_stamp_ns(msg)
        except (ViewError, ValueError, TypeError, IndexError):
            return None
    return None


def default_bag_path(experiment: str, now_s: float | None = None) -> Path:
    """Return ``bags/<UTC time>_<experiment>`` for the wall time ``now_s`` (s since the epoch)."""
    t = time.time() if now_s is None else now_s
    stamp = time.strftime("%Y_%m_%d-%H_%M_%S", time.gmtime(t))
    safe = "".join(c if c.isalnum() or c in "-_" else "_" for c in experiment) or "run"
    return Path("bags") / f"{stamp}_{safe}"


@dataclass
class TopicState:
    """What the recorder knows of one recorded topic."""

    name: str
    type_name: str
    qos: list[dict[str, Any]]
    subscription: Any = None
    received: int = 0
    kept: int = 0
    written: int = 0
    in_bag: bool = False
    failed: bool = False
    #: newest log time received (ns), kept or not, of a message that carried its own stamp
    #: (or of any message when logging receive times); -1 before the first
    newest_ns: int = -1
    #: the log time before ``newest_ns`` (ns; -1 before the second)
    previous_ns: int = -1
    #: monotonic time (ns, time.monotonic_ns) of the subscription or of the newest message
    active_ns: int = 0
    #: messages missing at the topic's pace (:attr:`RecorderStats.missing`)
    missing: int = 0
    #: its stamp step (ns) and how many steps in a row were that one, jumps by several
    #: steps aside (a lock-step topic's are equal; an event topic's, stamped when
    #: something happened, are not)
    pace_ns: int = 0
    regular: int = 0
    #: a type fg_msgs_py does not provide, as its publisher described it (messages are bytes)
    dynamic: DynamicType | None = None

    def definition(self) -> tuple[str, str]:
        """The topic's ``ros2msg`` schema text and RIHS01 hash: its type's, or as described."""
        if self.dynamic is not None:
            return self.dynamic.msgdef(), self.dynamic.type_hash
        return fg_msgs_py.msgdef(self.type_name), fg_msgs_py.type_hash(self.type_name)


#: how long (s, wall clock) a publisher's node has to describe a type fg_msgs_py lacks
DESCRIBE_TIMEOUT_S = 10.0


@dataclass
class _Describing:
    """A request for the description of a topic's type, sent or waiting for the service."""

    type_name: str
    type_hash: str
    qos: list[QoSProfile]
    client: Any
    started_s: float
    future: Any = None


#: A topic whose last two messages are at most this far apart (ns of log time) publishes
#: at the graph's pace: the recorder has it all once one of its messages from after the
#: end has come (in order, per topic).
END_LOOKBACK_NS = 5_000_000
#: equal stamp steps in a row that make a topic's pace regular enough to count a jump in
#: its stamps as missing messages
REGULAR_STEPS = 3
#: the key of the recorder's ``/diagnostics`` status once every such topic is complete
THROUGH_END_KEY = "through_end"


def _regular(state: TopicState) -> bool:
    """Whether ``state``'s topic keeps a regular pace: its last ``REGULAR_STEPS`` stamp
    steps were equal (``pace_ns``), whatever that pace is."""
    return state.regular >= REGULAR_STEPS and state.pace_ns > 0


def _paced(state: TopicState) -> bool:
    """Whether ``state``'s topic keeps the graph's pace: its last ``REGULAR_STEPS`` stamp
    steps were equal and at most ``END_LOOKBACK_NS``."""
    return _regular(state) and state.pace_ns <= END_LOOKBACK_NS


def through_end_reports(msg: Any) -> list[int]:
    """The ends (ns of log time) a ``/diagnostics`` message reports the recorder complete
    through (:meth:`Recorder.through_end`); empty for any other message."""
    out = []
    for st in msg.status:
        values = {kv.key: kv.value for kv in st.values}
        if st.name == "recorder" and values.get(THROUGH_END_KEY) == "true":
            out.append(int(round(float(values["end_time"]) * 1e9)))
    return out


def _end_ns(end_time: Any) -> int | None:
    """``end_time`` (s of log time, 0 = none) in ns."""
    return None if float(end_time) <= 0 else int(round(float(end_time) * 1e9))


@dataclass
class RecorderStats:
    """Counters of a recording (messages)."""

    received: int = 0
    written: int = 0
    decimated: int = 0
    serialize_errors: int = 0
    late: int = 0
    after_end: int = 0
    write_errors: int = 0
    #: messages missing from topics at the graph's pace: a stamp that jumped by several
    #: of the topic's periods (the recorder fell behind its publishers' histories, or a
    #: publisher skipped ticks)
    missing: int = 0
    skipped_topics: dict[str, str] = field(default_factory=dict)


class Recorder(Node):
    """Board 4: subscribes to the graph's topics and writes them to a rosbag2 MCAP bag."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("recorder", **kwargs)
        self._current = declare_params(self, RecorderParams, apply=self._apply_params)
        p = self._current()
        self._include = self._topic_set(p.topics)
        self._exclude = self._topic_set(p.exclude)
        self._decimation = p.decimation
        self._window_ns = int(round(p.reorder_window * 1e9))
        self._lag_limit_ns = int(round(p.lag_limit * 1e9))
        self._end_grace_ns = int(round(p.end_grace * 1e9))
        self._end_ns = _end_ns(p.end_time)
        self._discovery_every = p.discovery_every
        self._stamp_base = p.time_base == "stamp"
        compression = p.storage_compression
        path = Path(p.bag_path) if p.bag_path else default_bag_path(p.experiment)
        if not p.bag_path:
            path.parent.mkdir(parents=True, exist_ok=True)
        self.stats = RecorderStats()
        self.diagnostics = Diagnostics(self)
        self.topics: dict[str, TopicState] = {}
        self._describing: dict[str, _Describing] = {}
        self._buffer: list[tuple[int, str, bytes]] = []
        self._max_seen_ns = -1
        #: the lagging topic whose newest message bounds what is written (None: none)
        self._holder: str | None = None
        self._last_written_ns = 0
        self._reported_end: int | None = None
        #: completes once the bag is recorded through end_time (``exit_when_complete``),
        #: which ends the process's spin; None: the recorder runs until it is stopped
        self.finished: Future | None = Future() if p.exit_when_complete else None
        try:
            # as ros2 bag record -o: missing parent directories are made; the bag is new
            Path(path).parent.mkdir(parents=True, exist_ok=True)
            self._writer: BagWriter | None = BagWriter(
                path,
                compression=None if compression == "none" else compression,
                flush_period_s=p.flush_period,
                custom_data={"experiment": p.experiment, "recorder": "fg_nodes"},
            )
        except (BagError, OSError) as exc:
            super().destroy_node()
            raise RecorderError(f"recorder: cannot open bag_path {str(path)!r}: {exc}") from exc
        self.bag_path = path
        self.get_logger().info(f"recording to {path}")
        # a node that starts declares its parameters: a cheap cue that the graph changed
        self._graph_cue = self.create_subscription(
            fg_msgs_py.get_type("rcl_interfaces/msg/ParameterEvent"),
            "/parameter_events",
            self._on_graph_cue,
            qos_profile_parameter_events,
        )
        self._wall = Clock(clock_type=ClockType.STEADY_TIME)
        self.discover()
        self._discovery_timer = self.create_timer(
            p.discovery_period, self._on_graph_cue, clock=self._wall
        )

    def _on_graph_cue(self, _msg: Any = None) -> None:
        self.discover()
        self._check_through_end()  # a topic's silence may be what completes the recording

    # -- parameters -------------------------------------------------------------------------
    def _apply_params(self, p: RecorderParams, names: frozenset[str]) -> None:
        self._decimation = p.decimation
        self._window_ns = int(round(p.reorder_window * 1e9))
        self._lag_limit_ns = int(round(p.lag_limit * 1e9))
        self._end_grace_ns = int(round(p.end_grace * 1e9))
        self._discovery_every = p.discovery_every
        self._include = self._topic_set(p.topics)
        self._exclude = self._topic_set(p.exclude)
        if "end_time" in names:
            self._end_ns = _end_ns(p.end_time)
            end = self._end_ns
            if end is not None:
                kept = [item for item in self._buffer if item[0] <= end]
                self.stats.after_end += len(self._buffer) - len(kept)
                heapq.heapify(kept)
                self._buffer = kept
                self._check_through_end()

    def _topic_set(self, names: Sequence[str]) -> set[str]:
        return {self.resolve_topic_name(t) for t in names if t.strip()}

    # -- discovery --------------------------------------------------------------------------
    def wanted(self, topic: str) -> bool:
        """True if ``topic`` passes the ``topics`` and ``exclude`` filters."""
        if topic in self._exclude:
            return False
        return not self._include or topic in self._include

    def discover(self) -> int:
        """Subscribe to every wanted topic that has publishers; return how many were added."""
        _Guard.busy += 1
        try:
            return self._discover()
        finally:
            _Guard.leave()

    def _discover(self) -> int:
        if self._writer is None:
            return 0
        added = 0
        for topic in list(self._describing):
            self._poll_description(topic)
        for topic, types in self.get_topic_names_and_types():
            if (
                topic in self.topics
                or topic in self.stats.skipped_topics
                or topic in self._describing
                or not self.wanted(topic)
            ):
                continue
            infos = self.get_publishers_info_by_topic(topic)
            if not infos:
                continue  # only subscribers so far: look again later
            if len(types) != 1:
                self._skip(topic, f"carries several types {types}")
                continue
            try:
                cls = fg_msgs_py.get_type(types[0])
                type_name = fg_msgs_py.ros_type_name(cls)
            except (fg_msgs_py.UnknownTypeError, TypeError, ValueError) as exc:
                if not self.context.supports_dynamic_types:
                    self._skip(
                        topic,
                        f"type {types[0]} is unknown: {exc} (the {self.context.backend_name}"
                        " backend records only the types fg_msgs_py provides)",
                    )
                else:
                    self._ask_description(topic, types[0], infos)
                continue
            self._subscribe(topic, type_name, cls, [i.qos_profile for i in infos])
            added += 1
            self.get_logger().debug(f"recording {topic} [{type_name}]")
        return added

    def _subscribe(
        self,
        topic: str,
        type_name: str,
        cls: type,
        offered: list[QoSProfile],
        dynamic: DynamicType | None = None,
    ) -> None:
        """Record ``topic`` from now on, with a QoS its publishers' ``offered`` profiles
        serve (a described type's messages come as their CDR bytes)."""
        state = TopicState(topic, type_name, [bag_qos_dict(q) for q in offered], dynamic=dynamic)
        state.active_ns = time.monotonic_ns()
        self.topics[topic] = state
        state.subscription = self.create_subscription(
            cls,
            topic,
            functools.partial(self._on_message, state),
            subscription_qos(offered),
            raw=dynamic is not None,
        )

    # -- types fg_msgs_py does not provide ----------------------------------------------------
    def _ask_description(self, topic: str, type_name: str, infos: list[Any]) -> None:
        """Ask a publisher's node to describe ``type_name`` (the answer comes later)."""
        from fg_msgs_py.type_description_interfaces.srv import GetTypeDescription

        known = [i for i in infos if i.topic_type_hash and not i.node_name.startswith("_")]
        if not known:
            self._skip(
                topic,
                f"type {type_name} is unknown and no publisher announces its type hash and node",
            )
            return
        info = known[0]
        ns = info.node_namespace.rstrip("/")
        service = f"{ns}/{info.node_name}/get_type_description"
        client = self.create_client(GetTypeDescription, service)
        self._describing[topic] = _Describing(
            type_name,
            info.topic_type_hash,
            [i.qos_profile for i in infos],
            client,
            self._wall.now().nanoseconds / 1e9,
        )
        self.get_logger().info(f"{topic}: type {type_name} is unknown; asking {service}")
        self._poll_description(topic)

    def _poll_description(self, topic: str) -> None:
        """Send the pending request once its service is up; give up after the timeout."""
        pending = self._describing[topic]
        if pending.future is None and pending.client.service_is_ready():
            from fg_msgs_py.type_description_interfaces.srv import GetTypeDescription

            request = GetTypeDescription.Request(
                type_name=pending.type_name,
                type_hash=pending.type_hash,
                include_type_sources=True,
            )
            pending.future = pending.client.call_async(request)
            pending.future.add_done_callback(
                functools.partial(self._on_description, topic, pending)
            )
            return
        waited = self._wall.now().nanoseconds / 1e9 - pending.started_s
        if waited > DESCRIBE_TIMEOUT_S:  # no service, or no answer
            self._end_description(topic, pending)
            self._skip(
                topic,
                f"type {pending.type_name} is unknown and {pending.client.srv_name} gave no"
                f" description within {DESCRIBE_TIMEOUT_S:g} s",
            )

    def _on_description(self, topic: str, pending: _Describing, future: Any) -> None:
        if self._describing.get(topic) is not pending or self._writer is None:
            return
        self._end_description(topic, pending)
        try:
            dynamic = from_response(future.result())
            if dynamic.name != pending.type_name:
                raise DynamicTypeError(f"the answer describes {dynamic.name}")
            if dynamic.type_hash != pending.type_hash:
                raise DynamicTypeError(
                    f"the description hashes to {dynamic.type_hash}, the publisher announces"
                    f" {pending.type_hash}"
                )
            cls = dynamic.message_class()
        except Exception as exc:  # a peer's bad answer costs this topic only
            self._skip(topic, f"type {pending.type_name} is unknown and its description: {exc}")
            return
        self._subscribe(topic, dynamic.name, cls, pending.qos, dynamic)
        self.get_logger().info(f"recording {topic} [{dynamic.name}] from its description")

    def _end_description(self, topic: str, pending: _Describing) -> None:
        del self._describing[topic]
        with contextlib.suppress(Exception):
            self.destroy_client(pending.client)

    def _skip(self, topic: str, reason: str) -> None:
        self.stats.skipped_topics[topic] = reason
        self.get_logger().warning(f"not recording {topic}: {reason}")
        self.diagnostics.report(WARN, f"not recording {topic}: {reason}", self._last_written_ns)

    # -- messages ---------------------------------------------------------------------------
    def _on_message(self, state: TopicState, msg: Any) -> None:
        _Guard.busy += 1
        try:
            self._record(state, msg)
        finally:
            _Guard.leave()

    def _record(self, state: TopicState, msg: Any) -> None:
        if self._writer is None:
            return
        self.stats.received += 1
        state.received += 1
        state.active_ns = time.monotonic_ns()
        if self.stats.received % self._discovery_every == 0:
            self._discover()
        if (state.received - 1) % self._decimation:
            self.stats.decimated += 1
            return
        try:
            data = bytes(msg) if state.dynamic is not None else fg_msgs_py.serialize(msg)
        except _SERIALIZE_ERRORS as exc:
            self.stats.serialize_errors += 1
            self.get_logger().error(f"cannot serialize a message on {state.name}: {exc}")
            self.diagnostics.report(
                WARN,
                f"unserializable messages on {state.name} left out",
                self._last_written_ns,
                count=self.stats.serialize_errors,
                error=str(exc),
            )
            return
        t: int | None = None
        if self._stamp_base:
            try:
                t = (
                    state.dynamic.log_time_ns(data)
                    if state.dynamic is not None
                    else message_log_time_ns(msg)
                )
            except (AttributeError, TypeError, ValueError):
                t = None
        else:
            t = int(self.get_clock().now().nanoseconds)
        if t is None or t < 0:
            t = self._fallback_time_ns()
        elif t > state.newest_ns:
            missing = self._step(state, t)
            if missing and self._stamp_base:
                self._count_missing(state, t, missing)
            state.previous_ns, state.newest_ns = state.newest_ns, t
        if self._end_ns is not None and t > self._end_ns:
            if self.stats.after_end == 0:
                self.get_logger().info(
                    f"end_time {self._end_ns / 1e9:g} s reached: later messages are not recorded"
                )
            self.stats.after_end += 1
            self._check_through_end()
            return
        state.kept += 1
        heapq.heappush(self._buffer, (t, state.name, data))
        if t > self._max_seen_ns:
            self._max_seen_ns = t
            self._release(self._release_bound())
        elif state.name == self._holder:  # the topic the writing waits for moved on
            self._release(self._release_bound())

    @staticmethod
    def _step(state: TopicState, t: int) -> int:
        """Follow the topic's stamp steps up to ``t``; the messages missing before ``t``:
        on a topic at the graph's pace (its last ``REGULAR_STEPS`` steps equal and at most
        ``END_LOOKBACK_NS``) a jump by several steps is messages that never came (per
        topic, messages arrive in order). Such a jump keeps the topic's pace."""
        if state.newest_ns < 0:
            return 0
        gap, pace = t - state.newest_ns, state.pace_ns
        if gap == pace:
            state.regular += 1
            return 0
        if _paced(state) and 2 * gap > 3 * pace:
            return round(gap / pace) - 1
        state.pace_ns, state.regular = gap, 0
        return 0

    def _count_missing(self, state: TopicState, t: int, missing: int) -> None:
        """Count ``missing`` messages before ``t`` on ``state``; report a topic's first."""
        pace = state.pace_ns
        state.missing += missing
        self.stats.missing += missing
        if state.missing == missing:  # the topic's first gap
            text = (
                f"{state.name}: {missing} messages missing between"
                f" {state.newest_ns / 1e9:.3f} and {t / 1e9:.3f} s (every {pace / 1e6:g} ms"
                " before): the recorder fell behind its publishers' histories, or the"
                " publisher skipped them"
            )
            self.get_logger().warning(text)
            self.diagnostics.report(WARN, text, t, missing=self.stats.missing)

    def _release_bound(self) -> int:
        """The log time (ns) below which buffered messages are written: ``reorder_window``
        behind the newest message, and not past the newest message of any topic of a
        regular pace whose next message is overdue there (its backlog still to come: a
        recorder that fell behind gets one topic's history after another; a status every
        10 ms lags as a 1 ms topic does), unless it lags by more than ``lag_limit``. The
        topic that sets the bound, if one does, is ``_holder``."""
        newest = self._max_seen_ns
        bound = newest - self._window_ns
        floor = newest - self._lag_limit_ns
        self._holder = None
        for st in self.topics.values():
            t = st.newest_ns
            if floor <= t and t + st.pace_ns < bound and _regular(st):
                bound, self._holder = t, st.name
        return bound

    def through_end(self) -> bool:
        """True once the graph's time has passed ``end_time`` and each topic is complete.
        Per topic, messages arrive in order, so a topic is complete once

        - one of its messages from after the end has come, or
        - it publishes slower than the graph's pace (its last two messages more than
          ``END_LOOKBACK_NS`` apart: a status every 10 ms) and the next at that pace falls
          after the end, or
        - its messages carry no stamps of their own (logged at a fallback time, they keep
          no order to wait on) and one has come, or
        - it has been silent for ``end_grace`` s of wall time (since its subscription or
          its last message): its publisher has nothing more before the end.

        A topic that has delivered nothing yet, or only part of a backlog (a recorder
        that subscribes late gets a transient-local history topic after topic), is not
        complete until its messages pass the end or it falls silent. False while no end
        is set, and while a topic's type is still being described."""
        end = self._end_ns
        if end is None:
            return False
        if self._reported_end == end:
            return True  # once complete, complete
        states = list(self.topics.values())
        if self._describing or not states or max(st.newest_ns for st in states) <= end:
            return False  # the graph's time has not passed the end yet
        now = time.monotonic_ns()
        return all(self._completion(st, end, now) for st in states)

    def _completion(self, st: TopicState, end: int, now: int) -> str:
        """Why ``st`` holds everything it will log up to ``end`` (:meth:`through_end`), or
        "" while it may not."""
        if st.failed or st.newest_ns > end:
            return "past the end"
        gap = st.newest_ns - st.previous_ns
        if st.previous_ns >= 0 and gap > END_LOOKBACK_NS and st.newest_ns + gap > end:
            return "its next message falls after the end"
        if st.newest_ns < 0 and st.received > 0:
            return "unstamped"
        if now - st.active_ns >= self._end_grace_ns:
            return "silent"
        return ""

    def _check_through_end(self) -> None:
        """Report on ``/diagnostics`` (once per end) that the recording is complete."""
        end = self._end_ns
        if end is None or self._reported_end == end or not self.through_end():
            return
        self._reported_end = end
        now = time.monotonic_ns()
        silent = [
            st.name for st in self.topics.values() if self._completion(st, end, now) == "silent"
        ]
        if silent:
            self.get_logger().info(
                f"recorded through end_time {end / 1e9:g} s; silent for end_grace"
                f" ({self._end_grace_ns / 1e9:g} s) with nothing after the end:"
                f" {', '.join(sorted(silent))}"
            )
        # stamped after the end, as it is made: it stays out of the bag it speaks of
        after = max(st.newest_ns for st in self.topics.values())
        self.diagnostics.report(
            OK,
            f"recorded every topic through end_time {end / 1e9:g} s",
            after,
            **{THROUGH_END_KEY: "true", "end_time": f"{end / 1e9:.9f}"},
        )
        if self.finished is not None and not self.finished.done():
            self.close_bag()
            self.finished.set_result(True)

    def _fallback_time_ns(self) -> int:
        """Log time of an unstamped message: sim time, else the newest stamp seen (ns)."""
        if self.get_clock().ros_time_is_active:
            return int(self.get_clock().now().nanoseconds)
        return max(self._max_seen_ns, 0)

    def _release(self, upto_ns: int | None) -> None:
        """Write buffered messages with log time < ``upto_ns`` (all when None) in sorted order."""
        w = self._writer
        if w is None:
            return
        buf = self._buffer
        while buf and (upto_ns is None or buf[0][0] < upto_ns):
            t, topic, data = heapq.heappop(buf)
            state = self.topics[topic]
            if state.failed:
                continue
            if not state.in_bag:
                try:
                    msgdef, type_hash = state.definition()
                    w.add_topic(
                        topic,
                        state.type_name,
                        msgdef,
                        qos=state.qos,  # type: ignore[arg-type]
                        type_hash=type_hash,
                    )
                except (BagError, fg_msgs_py.UnknownTypeError, ValueError) as exc:
                    state.failed = True
                    self._skip(topic, f"cannot be added to the bag: {exc}")
                    continue
                state.in_bag = True
            if t < self._last_written_ns:
                self.stats.late += 1
                if self.stats.late == 1:
                    self.get_logger().warning(
                        f"{topic}: a message stamped {t} ns came after {self._last_written_ns} ns"
                        " was written; written at that time (raise reorder_window)"
                    )
                    self.diagnostics.report(
                        WARN,
                        f"messages later than reorder_window (first on {topic})",
                        self._last_written_ns,
                    )
                t = self._last_written_ns
            try:
                w.write(topic, data, t)
            except (BagError, OSError) as exc:
                self.stats.write_errors += 1
                text = f"cannot write to {self.bag_path}: {exc}; recording stopped"
                self.get_logger().error(text)
                self.diagnostics.report(ERROR, text, self._last_written_ns)
                self._writer, self._buffer = None, []
                with contextlib.suppress(BagError, OSError):
                    w.close()
                return
            self._last_written_ns = t
            state.written += 1
            self.stats.written += 1

    # -- closing ----------------------------------------------------------------------------
    @property
    def is_open(self) -> bool:
        """True until the bag is closed."""
        return self._writer is not None

    def close_bag(self) -> None:
        """Write every buffered message and finish the bag (idempotent)."""
        w = self._writer
        if w is None:
            return
        _Guard.busy += 1
        try:
            self._release(None)
        finally:
            self._writer = None
            w.close()
            _Guard.busy -= 1
        self.get_logger().info(
            f"closed {self.bag_path}: {self.stats.written} messages on "
            f"{sum(1 for s in self.topics.values() if s.in_bag)} topics"
            + (
                f", {self.stats.serialize_errors} unserializable"
                if self.stats.serialize_errors
                else ""
            )
            + (f", {self.stats.missing} missing at their pace" if self.stats.missing else "")
        )

    def drain(self, max_s: float = 2.0) -> int:
        """Run the deliveries already queued for this node (at most ``max_s`` s); how many ran.

        At shutdown the other nodes' last messages may have arrived but not been
        written yet; draining puts them in the bag before it closes (every backend's
        context has the queue: ``Context.take``).
        """
        take = self.context.take
        end = time.monotonic() + max_s
        count = 0
        while time.monotonic() < end:
            fn = take({self})
            if fn is None:
                break
            fn()
            count += 1
        return count

    def destroy_node(self) -> None:
        """Write what already arrived, close the bag, then remove the node from the graph.

        A signal that arrives meanwhile does not cut the close short: it is dropped, as
        the node is going away anyway.
        """
        _Guard.busy += 1
        try:
            if self._writer is not None:
                with contextlib.suppress(Exception):
                    self.drain()
        finally:
            try:
                self.close_bag()
            finally:
                try:
                    super().destroy_node()
                finally:
                    _Guard.busy -= 1
                    if _Guard.busy == 0:
                        _Guard.pending = None


class _Guard:
    """Defers a signal's ``KeyboardInterrupt`` while a recorder is writing to its bag."""

    busy = 0
    pending: str | None = None

    @classmethod
    def leave(cls) -> None:
        cls.busy -= 1
        if cls.busy == 0 and cls.pending is not None:
            name, cls.pending = cls.pending, None
            raise KeyboardInterrupt(name)


def install_signal_handlers() -> None:
    """Turn SIGINT and SIGTERM into ``KeyboardInterrupt`` so the process closes its bag cleanly.

    The exception is raised at once, or, if the signal arrives while a recorder
    writes to its bag, when that write is complete (a bag record is never cut).
    Only for a process whose main loop is :func:`fg_nodes.runtime.entry.run_node`
    (or catches ``KeyboardInterrupt`` and destroys its nodes).
    """

    def handler(signum: int, frame: FrameType | None) -> None:
        name = signal.Signals(signum).name
        if _Guard.busy:
            _Guard.pending = name
            return
        raise KeyboardInterrupt(name)

    signal.signal(signal.SIGINT, handler)
    signal.signal(signal.SIGTERM, handler)


def main(args: list[str] | None = None) -> int:
    """Run the recorder as its own process until SIGINT/SIGTERM; the bag is closed cleanly."""
    install_signal_handlers()
    return run_node(Recorder, args)
