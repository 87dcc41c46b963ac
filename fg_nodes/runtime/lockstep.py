"""Lock-step simulated time: a board fires tick k once every input for tick k is in.

The plant owns time. Tick k is the instant ``t_k = k * base_period_ns`` of sim
time. A board ticks every ``period`` base ticks; at its tick k it needs, from
each input, the message stamped at the producer's latest tick at or before
``k - lag`` (``lag`` is the declared board-to-board delay, which keeps the
dataflow acyclic within a tick: a VME board reads what its neighbour wrote
one tick earlier). When all are in, ``on_tick(k, t_k, inputs)`` runs and the
board publishes its outputs stamped ``t_k``. Nothing blocks: the check runs
on every arrival, so the protocol behaves the same on every backend and the
result does not depend on the order callbacks run in.

An input whose required tick is before the producer's first tick is ``None``
(the board uses its initial value). A node whose inputs are all lagged (the
plant: torques of tick k-1 move it to tick k) fires tick 0 at ``start()``.

In ``wallclock`` mode the same board runs on a wall timer with the latest
value of each input instead, for hardware-like runs.

An input whose producer has gone (its node left the graph) can be
released (``release``): from then on the board's ticks no longer wait for it and see
``None`` in its place. A board whose inputs are all released stops ticking,
or, if it asked for ``free_run``, keeps ticking on a steady-clock timer at
``real_time_factor`` × real time (the plant, once the servo board is gone,
goes on integrating under zero torque).

Only the rclpy API subset is used here, so this runs under rclpy too.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from fg_nodes.runtime.clock import stamp_ns
from fg_nodes.runtime.qos import QoSProfile, qos_profile_lockstep


class LockStepError(ValueError):
    """A malformed tick declaration or an input stamped off the tick grid."""


def header_stamp_ns(msg: Any) -> int:
    """Stamp of a message with a ``std_msgs/Header`` (ns)."""
    return stamp_ns(msg.header.stamp)


@dataclass(frozen=True)
class TickInput:
    """One input of a lock-step board.

    ``lag``: ticks (of the base period) between the producer's output and this
    board's use of it. ``source_period``: the producer's period in base ticks.
    ``source_phase``: the producer's first tick. ``stamp``: message -> stamp in ns
    (default: ``header.stamp``).
    """

    name: str
    topic: str
    msg_type: type
    lag: int = 0
    source_period: int = 1
    source_phase: int = 0
    stamp: Callable[[Any], int] = header_stamp_ns
    qos: QoSProfile = qos_profile_lockstep

    def __post_init__(self) -> None:
        if self.lag < 0:
            raise LockStepError(f"input {self.name}: lag must be >= 0, got {self.lag}")
        if self.source_period < 1:
            raise LockStepError(
                f"input {self.name}: source_period must be >= 1, got {self.source_period}"
            )

    def required_tick(self, k: int) -> int | None:
        """The producer tick this input comes from at consumer tick ``k`` (None: before start)."""
        j = k - self.lag - self.source_phase
        if j < 0:
            return None
        return (j // self.source_period) * self.source_period + self.source_phase


TickCallback = Callable[[int, int, Mapping[str, Any]], None]


@dataclass(frozen=True)
class WallTiming:
    """How a board's wall-clock ticks kept their deadlines.

    Each tick's slot starts at a multiple of the tick's wall period from the first
    tick (steady clock); its lateness is how far into its slot it ran, and a slot
    without a tick is a missed tick. ``ticks`` and ``missed`` count from the start;
    the percentiles (µs) are of the last ``WALL_TIMING_WINDOW`` ticks.
    """

    ticks: int
    missed: int
    lateness_p50_us: float
    lateness_p99_us: float
    lateness_max_us: float

    def describe(self) -> str:
        """``tick lateness p50 X µs, p99 Y µs; missed N of M ticks``."""
        slots = self.ticks + self.missed
        return (
            f"tick lateness p50 {self.lateness_p50_us:.0f} µs, p99 {self.lateness_p99_us:.0f} µs;"
            f" missed {self.missed} of {slots} ticks"
        )


#: ticks whose lateness the percentiles of :class:`WallTiming` are taken over
WALL_TIMING_WINDOW = 5000


class LockStep:
    """Fires ``on_tick(k, t_k_ns, inputs)`` for k = phase, phase+period, ... in order."""

    def __init__(
        self,
        node: Any,
        *,
        base_period_ns: int,
        inputs: Sequence[TickInput],
        on_tick: TickCallback,
        period: int = 1,
        phase: int = 0,
        mode: str = "lockstep",
        real_time_factor: float = 1.0,
        autostart: bool = True,
    ) -> None:
        if base_period_ns <= 0:
            raise LockStepError(f"base_period_ns must be positive, got {base_period_ns}")
        if period < 1 or phase < 0:
            raise LockStepError(f"period must be >= 1 and phase >= 0, got {period}, {phase}")
        if mode not in ("lockstep", "wallclock"):
            raise LockStepError(f"mode must be 'lockstep' or 'wallclock', got {mode!r}")
        names = [i.name for i in inputs]
        if len(set(names)) != len(names):
            raise LockStepError(f"duplicate input names in {names}")
        self._node = node
        self.base_period_ns = int(base_period_ns)
        self.period = int(period)
        self.phase = int(phase)
        self.mode = mode
        self._inputs = list(inputs)
        self._on_tick = on_tick
        self._buffers: dict[str, dict[int, Any]] = {i.name: {} for i in inputs}
        self._latest: dict[str, Any] = {i.name: None for i in inputs}
        self._next = self.phase
        self._started = False
        self._stopped = False
        self._firing = False
        self._released: set[str] = set()
        self._pace_timer: Any = None
        self.ticks_fired = 0
        #: messages dropped because their stamp was off the tick grid
        self.dropped = 0
        self._subs = [
            node.create_subscription(i.msg_type, i.topic, self._make_cb(i), i.qos) for i in inputs
        ]
        self._timer = None
        #: a tick's length in wall time (the wallclock timer's, and a free run's, period)
        self._wall_period_ns = max(
            1, int(round(self.period * self.base_period_ns / max(real_time_factor, 1e-12)))
        )
        self._wall_t0: int | None = None
        self._wall_slot = 0
        self._wall_ticks = 0
        self._wall_missed = 0
        self._lateness: deque[int] = deque(maxlen=WALL_TIMING_WINDOW)
        if mode == "wallclock":
            if real_time_factor <= 0:
                raise LockStepError(f"real_time_factor must be positive, got {real_time_factor}")
            from fg_nodes.runtime import Clock, ClockType

            # the steady clock: a board on sim time would otherwise wait for the /clock
            # that the plant's own ticks publish
            self._timer = node.create_timer(
                self._wall_period_ns / 1e9,
                self._wall_tick,
                clock=Clock(clock_type=ClockType.STEADY_TIME),
            )
        if autostart:
            self.start()

    @property
    def inputs(self) -> tuple[TickInput, ...]:
        """The declared inputs."""
        return tuple(self._inputs)

    @property
    def next_tick(self) -> int:
        """The tick this board waits for."""
        return self._next

    def missing(self) -> list[str]:
        """What the next tick still lacks: ``<topic> of tick <j>`` for each input whose
        message for it has not come (empty: it fires, or it waits on nothing)."""
        k = self._next
        out = []
        for inp in self._inputs:
            j = inp.required_tick(k)
            if (
                j is not None
                and inp.name not in self._released
                and j not in self._buffers[inp.name]
            ):
                out.append(f"{inp.topic} of tick {j}")
        return out

    def tick_time_ns(self, k: int) -> int:
        """``t_k`` in ns."""
        return k * self.base_period_ns

    def start(self) -> None:
        """Begin firing (ticks whose inputs are all before their producers' start fire now)."""
        self._started = True
        if self.mode == "lockstep":
            self._try_fire()

    def stop(self) -> None:
        """Fire no more ticks."""
        self._stopped = True
        for timer in (self._timer, self._pace_timer):
            if timer is not None:
                timer.cancel()

    @property
    def released(self) -> frozenset[str]:
        """Names of the inputs released with :meth:`release`."""
        return frozenset(self._released)

    def release(self, name: str, *, free_run: bool = False) -> None:
        """Stop waiting for input ``name`` (its producer is gone); it reads ``None`` from now.

        Once every input is released the board stops ticking, or with ``free_run``
        ticks on a steady-clock timer, one tick per ``period`` × base period /
        ``real_time_factor`` s of wall time. LockStepError for an unknown input.
        """
        if name not in self._buffers:
            raise LockStepError(f"no input {name!r}; inputs: {', '.join(self._buffers)}")
        if name in self._released:
            return
        self._released.add(name)
        self._buffers[name].clear()
        self._latest[name] = None
        if self.mode != "lockstep":
            return
        if self._released < set(self._buffers):
            self._try_fire()
        elif not free_run:
            self._stopped = True  # nothing left to tick on
        elif self._pace_timer is None and not self._stopped:
            from fg_nodes.runtime import Clock, ClockType

            self._pace_timer = self._node.create_timer(
                self._wall_period_ns / 1e9,
                self._paced_tick,
                clock=Clock(clock_type=ClockType.STEADY_TIME),
            )

    def _advance(self) -> int:
        """Take the next tick to fire: its number k; counts it."""
        k = self._next
        self._next = k + self.period
        self.ticks_fired += 1
        return k

    def _paced_tick(self) -> None:
        if not self._started or self._stopped or self._firing:
            return
        k = self._advance()
        self._firing = True
        try:
            self._on_tick(k, self.tick_time_ns(k), {i.name: None for i in self._inputs})
        finally:
            self._firing = False

    def _make_cb(self, inp: TickInput) -> Callable[[Any], None]:
        def cb(msg: Any) -> None:
            self._receive(inp, msg)

        return cb

    def _receive(self, inp: TickInput, msg: Any) -> None:
        if inp.name in self._released:
            return
        self._latest[inp.name] = msg
        if self.mode != "lockstep":
            return
        ns = inp.stamp(msg)
        tick, rem = divmod(ns, self.base_period_ns)
        if rem:
            self._node.get_logger().error(
                f"dropped a message on {inp.topic}: stamp {ns} ns is not on the"
                f" {self.base_period_ns} ns tick grid"
            )
            self.dropped += 1
            return
        needed = inp.required_tick(self._next)
        if needed is not None and tick < needed:
            return  # older than anything still needed
        self._buffers[inp.name][tick] = msg
        self._try_fire()

    def _ready(self, k: int) -> dict[str, Any] | None:
        got: dict[str, Any] = {}
        for inp in self._inputs:
            j = inp.required_tick(k)
            if j is None or inp.name in self._released:
                got[inp.name] = None
                continue
            msg = self._buffers[inp.name].get(j)
            if msg is None:
                return None
            got[inp.name] = msg
        return got

    def _try_fire(self) -> None:
        if not self._started or self._stopped or self._firing or self._pace_timer is not None:
            return
        self._firing = True  # on_tick may publish and, in-process, re-enter through delivery
        try:
            while not self._stopped:
                k = self._next
                inputs = self._ready(k)
                if inputs is None:
                    break
                self._advance()
                self._prune()
                self._on_tick(k, self.tick_time_ns(k), inputs)
        finally:
            self._firing = False

    def _prune(self) -> None:
        for inp in self._inputs:
            keep_from = inp.required_tick(self._next)
            if keep_from is None:
                continue
            buf = self._buffers[inp.name]
            for t in [t for t in buf if t < keep_from]:
                del buf[t]

    def wall_timing(self) -> WallTiming | None:
        """The wall-clock ticks' lateness and missed ticks (None before the first, or when
        not in ``wallclock`` timing)."""
        if not self._lateness:
            return None
        late = sorted(self._lateness)

        def pct(q: float) -> float:
            return late[min(len(late) - 1, int(q * (len(late) - 1) + 0.5))] / 1e3

        return WallTiming(self._wall_ticks, self._wall_missed, pct(0.5), pct(0.99), late[-1] / 1e3)

    def _wall_tick(self) -> None:
        if not self._started or self._stopped:
            return
        now = time.monotonic_ns()
        if self._wall_t0 is None:
            self._wall_t0, slot = now, 0
        else:
            slot = max(self._wall_slot + 1, (now - self._wall_t0) // self._wall_period_ns)
            self._wall_missed += slot - self._wall_slot - 1
        self._wall_slot = slot
        self._wall_ticks += 1
        self._lateness.append(max(0, now - self._wall_t0 - slot * self._wall_period_ns))
        k = self._advance()
        self._on_tick(k, self._node.get_clock().now().nanoseconds, dict(self._latest))
