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
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fg_msgs_py.diagnostic_msgs.msg import DiagnosticArray
from fg_msgs_py.geometry_msgs.msg import WrenchStamped
from fg_msgs_py.rosgraph_msgs.msg import Clock
from fg_msgs_py.sensor_msgs.msg import JointState
from fg_msgs_py.std_msgs.msg import Float64MultiArray, MultiArrayDimension, MultiArrayLayout
from fg_msgs_py.views import Jr3Raw, MotorTorques, ServoCommand
from fg_nodes.boards._common import QOS_DIAGNOSTICS, view_msg
from fg_nodes.graphs import alignment
from fg_nodes.runtime.clock import time_msg
from fg_nodes.runtime.compose import build_nodes
from fg_nodes.runtime.context import Context, create_context
from fg_nodes.runtime.executors import SingleThreadedExecutor
from fg_nodes.runtime.node import Node
from fg_nodes.runtime.qos import qos_profile_lockstep

TICK_NS = 1_000_000
BUDGET = 50  # examples per topic, each of one to four hostile messages or bursts
BURST = 10  # messages of a burst, all for the same tick

TOPICS: dict[str, type] = {
    "/plant/encoders": JointState,  # servo board
    "/sequencer/command": Float64MultiArray,  # servo board
    "/servo/motor_torques": Float64MultiArray,  # plant
    "/plant/jr3_raw": Float64MultiArray,  # JR3 board
    "/joint_states": JointState,  # JR3 board, sequencer
    "/jr3/wrench": WrenchStamped,  # sequencer
}
VIEWS: dict[str, Any] = {
    "/sequencer/command": ServoCommand,
    "/servo/motor_torques": MotorTorques,
    "/plant/jr3_raw": Jr3Raw,
}

values = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.floats(min_value=-10.0, max_value=10.0),
)
when = st.sampled_from(["now", "next", "off_grid", "stale", "future"])
bursts = st.sampled_from([1, 1, 1, BURST])  # copies of a message sent at once


@st.composite
def hostile(draw: st.DrawFn, topic: str) -> tuple[str, str, Any]:
    """(topic, stamp kind, a builder of the message given the stamp in ns)."""
    kind = draw(when)
    cls = TOPICS[topic]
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
    view = VIEWS[topic]
    if draw(st.booleans()):  # the right layout, hostile values
        count = sum(view.field_sizes().values()) - 1  # after the stamp
        data = draw(st.lists(values, min_size=count, max_size=count))

        def build_view(t: int) -> Any:
            return view_msg(view, t, data)

        return topic, kind, build_view
    labels = draw(
        st.lists(st.sampled_from(["x", *(v.labels()[0] for v in VIEWS.values())]), max_size=3)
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
    """The alignment graph on inproc with a hostile publisher beside it."""

    def __init__(self, tmp: Path) -> None:
        graph = alignment({"controller": "nac", "bag_path": str(tmp / "bag"), "max_time": "60"})
        self.ctx: Context = create_context([], backend="inproc")
        self.nodes = build_nodes(graph.nodes, self.ctx)
        self.fuzzer = Node("fuzzer", context=self.ctx)
        self.pubs = {
            t: self.fuzzer.create_publisher(c, t, qos_profile_lockstep) for t, c in TOPICS.items()
        }
        self.sent: set[int] = set()  # the hostile messages (by identity), kept alive below
        self.keep: list[Any] = []
        self.torques: list[tuple[float, ...]] = []
        self.errors: list[str] = []
        self.clock_ns = 0
        self.tried: dict[str, int] = dict.fromkeys(TOPICS, 0)  # messages sent, per topic
        self.examples: dict[str, int] = dict.fromkeys(TOPICS, 0)
        f = self.fuzzer
        f.create_subscription(Float64MultiArray, "/servo/motor_torques", self._tau, 1000)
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
        return self.ex.spin_until(lambda: self.clock_ns >= target, timeout)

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
def graph(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Graph]:
    g = Graph(tmp_path_factory.mktemp("hostile"))
    assert g.advance(300), "the graph did not reach 0.3 s before the fuzz"
    yield g
    g.ctx.shutdown()


@settings(
    max_examples=BUDGET,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@pytest.mark.parametrize("topic", sorted(TOPICS))
@given(data=st.data())
def test_no_board_raises_stalls_or_commands_a_non_finite_torque(
    graph: Graph, topic: str, data: st.DataObject
) -> None:
    messages = data.draw(st.lists(st.tuples(hostile(topic), bursts), min_size=1, max_size=4))
    for (_, kind, build), copies in messages:
        graph.send(topic, kind, build, copies)
    graph.examples[topic] += 1
    assert graph.advance(3), f"the graph stalled after {[(k, n) for (_, k, _), n in messages]}"
    assert all(math.isfinite(x) for tau in graph.torques for x in tau)


def test_the_fuzz_was_reported(graph: Graph) -> None:
    """After the fuzz (the test above, same module graph): every topic had its budget of
    examples, and refused inputs were reported by name; the graph still ticks."""
    print(f"\nhostile inputs, budget {BUDGET} examples per topic (bursts of {BURST}):")
    for topic in sorted(TOPICS):
        print(f"  {topic}: {graph.examples[topic]} examples, {graph.tried[topic]} messages")
    print(f"servo torques checked: {len(graph.torques)}")
    assert all(graph.examples[t] >= BUDGET for t in TOPICS), graph.examples
    assert graph.advance(10)
    text = " | ".join(graph.errors)
    assert "non-finite" in text or "malformed" in text, text[:2000]
