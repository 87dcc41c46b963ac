"""Hostile inputs on every lock-step topic of the alignment graph (seeded property-based fuzz).

A seventh node publishes, beside the real producers, messages that are malformed (wrong
lengths, unknown joint names, a layout of another view or of none), non-finite (NaN, ±inf)
or stamped off the tick grid, stale, for this tick or for the next one, one at a time or in
bursts of ten (ten times the topic's rate), on every topic a board reads for its tick.
Whatever arrives, no callback raises, the graph keeps its pace (each refused input is
answered with a safe output for that tick: the JR3 board holds its last reading, the
sequencer holds, the servo board and the plant apply zero torque), the servo board never
commands a non-finite torque, and what was refused is reported on
``/diagnostics``. The budget is fixed per topic and the examples derandomized, so the run
is reproducible; the budget and the number of inputs tried on each topic are printed.
"""

from __future__ import annotations

import math
import traceback
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from fg_msgs_py.diagnostic_msgs.msg import DiagnosticArray
from fg_msgs_py.geometry_msgs.msg import WrenchStamped
from fg_msgs_py.rosgraph_msgs.msg import Clock
from fg_msgs_py.sensor_msgs.msg import JointState
from fg_msgs_py.std_msgs.msg import Float64MultiArray, MultiArrayDimension, MultiArrayLayout
from fg_msgs_py.views import (
    JointSetPoint,
    Jr3Raw,
    MobileSensors,
    MotorTorques,
    ServoCommand,
    TipState,
)
from fg_nodes.boards._common import QOS_DIAGNOSTICS, view_msg
from fg_nodes.graphs import alignment, cooperative
from fg_nodes.runtime.clock import time_msg
from fg_nodes.runtime.compose import build_nodes
from fg_nodes.runtime.context import Context, create_context
from fg_nodes.runtime.executors import SingleThreadedExecutor
from fg_nodes.runtime.node import Node
from fg_nodes.runtime.qos import qos_profile_lockstep

TICK_NS = 1_000_000
BUDGET = 50  # examples per topic, each of one to four hostile messages or bursts
BURST = 10  # messages of a burst, all for the same tick

ALIGNMENT_TOPICS: dict[str, tuple[type, Any]] = {  # topic: (type, the view it carries)
    "/plant/encoders": (JointState, None),  # servo board
    "/sequencer/command": (Float64MultiArray, ServoCommand),  # servo board
    "/servo/motor_torques": (Float64MultiArray, MotorTorques),  # plant
    "/plant/jr3_raw": (Float64MultiArray, Jr3Raw),  # JR3 board
    "/joint_states": (JointState, None),  # JR3 board, sequencer
    "/jr3/wrench": (WrenchStamped, None),  # sequencer
}
COOPERATIVE_TOPICS: dict[str, tuple[type, Any]] = {
    f"/{robot}/mobile/{name}": kind
    for robot in ("robot_a", "robot_b")
    for name, kind in {
        "motor_torques": (Float64MultiArray, MotorTorques),  # mobile plant
        "tip_wrench": (WrenchStamped, None),  # mobile plant
        "sensors": (Float64MultiArray, MobileSensors),  # mobile servo board
        "ft_sensor": (WrenchStamped, None),  # mobile servo board, coop sequencer
        "command": (Float64MultiArray, JointSetPoint),  # mobile servo board
        "tip_state": (Float64MultiArray, TipState),  # truss stage, coop sequencer
    }.items()
}
#: each graph under fuzz: its spec given a bag path, its hostile topics, the servos' torques
GRAPHS: dict[str, tuple[Any, dict[str, tuple[type, Any]], tuple[str, ...]]] = {
    "alignment": (
        lambda bag: alignment({"controller": "nac", "bag_path": bag, "max_time": "60"}),
        ALIGNMENT_TOPICS,
        ("/servo/motor_torques",),
    ),
    "cooperative": (
        lambda bag: cooperative({"bag_path": bag, "max_time": "60"}),
        COOPERATIVE_TOPICS,
        ("/robot_a/mobile/motor_torques", "/robot_b/mobile/motor_torques"),
    ),
}
VIEWS = [v for _, (_, v) in ALIGNMENT_TOPICS.items() | COOPERATIVE_TOPICS.items() if v]

values = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.floats(min_value=-10.0, max_value=10.0),
)
when = st.sampled_from(["now", "next", "off_grid", "stale", "future"])
bursts = st.sampled_from([1, 1, 1, BURST])  # copies of a message sent at once


@st.composite
def hostile(draw: st.DrawFn, topic: str, cls: type, view: Any) -> tuple[str, str, Any]:
    """(topic, stamp kind, a builder of the message given the stamp in ns)."""
    kind = draw(when)
    if cls is JointState:
        n = draw(st.integers(0, 4))
        names = draw(st.sampled_from([["j1", "j2", "j4"], ["a", "b", "c"], [], ["j1"] * n]))
        pos = draw(st.lists(values, min_size=n, max_size=n))
        vel = draw(st.lists(values, min_size=0, max_size=4))
        eff = draw(st.lists(values, min_size=0, max_size=4))

        def build(t: int) -> Any:
            m = JointState(name=names, position=pos, velocity=vel, effort=eff)
            m.header.stamp = time_msg(t)
            return m

        return topic, kind, build
    if cls is WrenchStamped:
        f = draw(st.lists(values, min_size=6, max_size=6))
        frame = draw(st.sampled_from(["base_link", "jr3", ""]))

        def build_wrench(t: int) -> Any:
            m = WrenchStamped()
            m.header.stamp = time_msg(t)
            m.header.frame_id = frame
            w = m.wrench
            w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z = f
            return m

        return topic, kind, build_wrench
    if draw(st.booleans()):  # the right layout, hostile values
        count = sum(view.field_sizes().values()) - 1  # after the stamp
        data = draw(st.lists(values, min_size=count, max_size=count))

        def build_view(t: int) -> Any:
            return view_msg(view, t, data)

        return topic, kind, build_view
    labels = draw(
        st.lists(st.sampled_from(["x", *sorted({v.labels()[0] for v in VIEWS})]), max_size=3)
    )
    sizes = draw(st.lists(st.integers(0, 6), min_size=len(labels), max_size=len(labels)))
    data = draw(st.lists(values, max_size=12))

    def build_garbage(t: int) -> Any:
        dims = [
            MultiArrayDimension(label=label, size=s, stride=s)
            for label, s in zip(labels, sizes, strict=True)
        ]
        return Float64MultiArray(
            layout=MultiArrayLayout(dim=dims, data_offset=0), data=[float(t), *data]
        )

    return topic, kind, build_garbage


class Graph:
    """A graph on inproc with a hostile publisher beside it."""

    def __init__(self, name: str, tmp: Path) -> None:
        spec, self.topics, torques = GRAPHS[name]
        graph = spec(str(tmp / "bag"))
        self.ctx: Context = create_context([], backend="inproc")
        self.nodes = build_nodes(graph.nodes, self.ctx)
        self.fuzzer = Node("fuzzer", context=self.ctx)
        self.pubs = {
            t: self.fuzzer.create_publisher(c, t, qos_profile_lockstep)
            for t, (c, _) in self.topics.items()
        }
        self.sent: set[int] = set()  # the hostile messages (by identity), kept alive below
        self.keep: list[Any] = []
        self.torques: list[tuple[float, ...]] = []
        self.errors: list[str] = []
        self.clock_ns = 0
        self.raised: list[str] = []  # tracebacks of ticks that raised
        self.tried: dict[str, int] = dict.fromkeys(self.topics, 0)  # messages sent, per topic
        self.examples: dict[str, int] = dict.fromkeys(self.topics, 0)
        f = self.fuzzer
        for topic in torques:
            f.create_subscription(Float64MultiArray, topic, self._tau, 1000)
        f.create_subscription(Clock, "/clock", self._clock, qos_profile_lockstep)
        f.create_subscription(DiagnosticArray, "/diagnostics", self._diag, QOS_DIAGNOSTICS)
        self.ex = SingleThreadedExecutor(context=self.ctx)
        for n in [*self.nodes, self.fuzzer]:
            self.ex.add_node(n)

    def _tau(self, msg: Any) -> None:
        if id(msg) not in self.sent:
            self.torques.append(tuple(MotorTorques.from_msg(msg).tau))

    def _clock(self, msg: Any) -> None:
        self.clock_ns = msg.clock.sec * 1_000_000_000 + msg.clock.nanosec

    def _diag(self, msg: Any) -> None:
        self.errors += [s.message for s in msg.status if s.level in (2, b"\x02")]

    def advance(self, ticks: int, timeout: float = 30.0) -> bool:
        """Spin until the plant has ticked ``ticks`` more times; False if it stalled."""
        target = self.clock_ns + ticks * TICK_NS
        try:
            return self.ex.spin_until(lambda: self.clock_ns >= target, timeout)
        except Exception:
            # kept: hypothesis replays a failing example, and the replay of a tick that
            # raised stalls instead, so a stall's message names what raised first
            self.raised.append(traceback.format_exc(limit=-8))
            raise

    def waits(self) -> str:
        """What each board's next tick lacks (for a stall's message)."""
        lacks = "; ".join(
            f"{n.get_fully_qualified_name()} tick {n.sync.next_tick} lacks {n.sync.missing()}"
            for n in self.nodes
            if getattr(n, "sync", None) is not None and n.sync.missing()
        )
        return lacks + "".join(f"\nraised before:\n{tb}" for tb in self.raised[:1])

    def send(self, topic: str, kind: str, build: Any, copies: int = 1) -> None:
        t = self.clock_ns
        stamp = {
            "now": t,
            "next": t + TICK_NS,
            "off_grid": t + TICK_NS // 2,
            "stale": max(0, t - 10 * TICK_NS),
            "future": t + 100 * TICK_NS,
        }[kind]
        for _ in range(copies):
            msg = build(stamp)
            self.sent.add(id(msg))
            self.keep.append(msg)
            self.pubs[topic].publish(msg)
            self.tried[topic] += 1


@pytest.fixture(scope="module")
def graphs(tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict[str, Graph]]:
    """Each graph under fuzz, started on first use and run to 0.3 s before its fuzz."""
    started: dict[str, Graph] = {}

    class Started(dict[str, Graph]):
        def __missing__(self, name: str) -> Graph:
            g = started[name] = self[name] = Graph(name, tmp_path_factory.mktemp(name))
            assert g.advance(300), f"the {name} graph did not reach 0.3 s before the fuzz"
            return g

    yield Started()
    for g in started.values():
        g.ctx.shutdown()


CASES = [(name, topic) for name, (_, topics, _) in GRAPHS.items() for topic in sorted(topics)]


@settings(
    max_examples=BUDGET,
    derandomize=True,
    deadline=None,
    # no shrinking: after a stall every later example waits out its timeout; the failing
    # example is reported as drawn
    phases=(Phase.generate,),
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@pytest.mark.parametrize(("name", "topic"), CASES)
@given(data=st.data())
def test_no_board_raises_stalls_or_commands_a_non_finite_torque(
    graphs: dict[str, Graph], name: str, topic: str, data: st.DataObject
) -> None:
    graph = graphs[name]
    cls, view = graph.topics[topic]
    messages = data.draw(
        st.lists(st.tuples(hostile(topic, cls, view), bursts), min_size=1, max_size=4)
    )
    for (_, kind, build), copies in messages:
        graph.send(topic, kind, build, copies)
    graph.examples[topic] += 1
    assert graph.advance(3), (
        f"the graph stalled after {[(k, n) for (_, k, _), n in messages]}: {graph.waits()}"
    )
    assert all(math.isfinite(x) for tau in graph.torques for x in tau)


@pytest.mark.parametrize("name", sorted(GRAPHS))
def test_the_fuzz_was_reported(graphs: dict[str, Graph], name: str) -> None:
    """After the fuzz (the test above, same module graphs): every topic had its budget of
    examples, and refused inputs were reported by name; the graph still ticks."""
    graph = graphs[name]
    print(f"\n{name}: hostile inputs, budget {BUDGET} examples per topic (bursts of {BURST}):")
    for topic in sorted(graph.topics):
        print(f"  {topic}: {graph.examples[topic]} examples, {graph.tried[topic]} messages")
    print(f"servo torques checked: {len(graph.torques)}")
    assert all(graph.examples[t] >= BUDGET for t in graph.topics), graph.examples
    assert graph.advance(10)
    text = " | ".join(graph.errors)
    assert "non-finite" in text or "malformed" in text, text[:2000]
