"""Link faults: the core's drop and delay decisions, the fault_relay board, and what the
lock-step alignment graph does when the sequencer's commands stop reaching the servo."""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any

import pytest

import fg_msgs_py
from fg_msgs_py.diagnostic_msgs.msg import DiagnosticArray
from fg_msgs_py.std_msgs.msg import Float64MultiArray
from fg_msgs_py.views import MotorTorques
from fg_nodes.boards._common import QOS_DIAGNOSTICS
from fg_nodes.boards.fault_relay import FaultRelay, FaultRelayError
from fg_nodes.core.faults import LinkFault, LinkFaultError
from fg_nodes.runtime import Node, ParameterError, SingleThreadedExecutor, qos_profile_lockstep
from fg_nodes.runtime.context import create_context

T_NS = 1_000_000


def test_a_link_fault_drops_by_its_seed_inside_its_window_only() -> None:
    def run(seed: int) -> list[float | None]:
        f = LinkFault(drop=0.3, delay=0.01, start=0.1, end=0.3, seed=seed)
        return [f.decide(k * 0.001) for k in range(400)]

    a, b = run(7), run(7)
    assert a == b  # reproducible
    assert a != run(8)
    outside = a[:100] + a[300:]
    assert outside == [0.0] * 200  # passed at once
    inside = a[100:300]
    dropped = sum(d is None for d in inside)
    assert 40 <= dropped <= 80  # about 30 % of 200
    assert all(d == 0.01 for d in inside if d is not None)


@pytest.mark.parametrize(
    ("kw", "words"),
    [
        ({"drop": 1.5}, "drop must be a probability"),
        ({"drop": math.nan}, "drop must be a probability"),
        ({"delay": -1.0}, "delay must be a finite time"),
        ({"start": 2.0, "end": 1.0}, "must end after it starts"),
    ],
)
def test_a_link_fault_that_cannot_be_is_refused_naming_it(kw: dict[str, float], words: str) -> None:
    with pytest.raises(LinkFaultError, match=words):
        LinkFault(**kw)


class _Ends:
    """A producer of stamped MotorTorques and a consumer of the relay's output."""

    def __init__(self, relay_args: list[str]) -> None:
        self.ctx = create_context([])
        self.relay = FaultRelay(
            context=self.ctx,
            cli_args=[
                "--ros-args",
                "-p",
                "input:=/torques",
                "-p",
                "output:=/torques/faulty",
                *relay_args,
            ],
        )
        self.node = Node("ends", context=self.ctx)
        self.pub = self.node.create_publisher(Float64MultiArray, "/torques", qos_profile_lockstep)
        self.got: list[tuple[float, bytes]] = []
        self.node.create_subscription(
            Float64MultiArray,
            "/torques/faulty",
            lambda m: self.got.append((time.monotonic(), fg_msgs_py.serialize(m))),
            qos_profile_lockstep,
        )
        self.diag: list[Any] = []
        self.node.create_subscription(
            DiagnosticArray, "/diagnostics", self.diag.append, QOS_DIAGNOSTICS
        )
        self.ex = SingleThreadedExecutor(context=self.ctx)
        self.ex.add_node(self.relay)
        self.ex.add_node(self.node)

    def send(self, k: int) -> tuple[float, bytes]:
        msg = MotorTorques(k * T_NS, (float(k), 0.5, -0.25)).to_msg()
        self.pub.publish(msg)
        return time.monotonic(), fg_msgs_py.serialize(msg)


def test_the_relay_passes_bytes_unchanged_and_drops_what_its_fault_drops() -> None:
    ends = _Ends(["-p", "drop:=0.5", "-p", "fault_start:=0.02", "-p", "fault_end:=0.06"])
    sent = []
    for k in range(100):
        sent.append(ends.send(k)[1])
        ends.ex.spin_until_idle()
    replay = LinkFault(drop=0.5, start=0.02, end=0.06)
    kept = [data for k, data in enumerate(sent) if replay.decide(k * 0.001) is not None]
    assert [data for _, data in ends.got] == kept
    assert len(kept) < 100 and sent[:20] == [d for _, d in ends.got[:20]]
    assert (ends.relay.fault.dropped, ends.relay.fault.passed) == (replay.dropped, replay.passed)
    texts = [(st.level, st.message) for arr in ends.diag for st in arr.status]
    assert texts[0][0] == 1 and texts[0][1].startswith("faulty link /torques -> /torques/faulty")
    assert texts[-1][0] == 0 and texts[-1][1].startswith("link restored")
    ends.ctx.shutdown()


def test_the_relay_delays_in_order() -> None:
    ends = _Ends(["-p", "delay:=0.05"])
    sent = [ends.send(k) for k in range(5)]
    assert ends.ex.spin_until(lambda: len(ends.got) == 5, timeout_sec=30.0)
    assert [d for _, d in ends.got] == [d for _, d in sent]
    assert all(g[0] - s[0] >= 0.05 for g, s in zip(ends.got, sent, strict=True))
    assert ends.relay.fault.delayed == 5
    ends.ctx.shutdown()


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["-p", "drop:=2.0"], "drop"),
        (["-p", "message_type:=std_msgs/msg/NoSuch"], "message_type"),
        (["-p", "output:=/torques"], "input and output are both"),
        (["-p", "fault_start:=2.0", "-p", "fault_end:=1.0"], "must end after it starts"),
    ],
)
def test_a_relay_with_bad_parameters_does_not_start_and_says_why(
    args: list[str], words: str
) -> None:
    ctx = create_context([])
    with pytest.raises((FaultRelayError, ParameterError), match=words):
        FaultRelay(context=ctx, cli_args=["--ros-args", "-p", "input:=/torques", *args])
    ctx.shutdown()


#: where the sequencer's commands stop reaching the servo board (s), and the topic the
#: servo board then reads
FAULT_S = 1.0
FAULTY = "/sequencer/command/faulty"
#: the messages logged before this are those of the run without the fault (ns)
FAULT_NS = int(FAULT_S * 1e9) - 5 * T_NS


def _with_commands_lost(graph: Any) -> tuple[Any, SingleThreadedExecutor, dict[str, Any]]:
    """``graph`` with every ``/sequencer/command`` from ``FAULT_S`` dropped on its way to
    the servo board, built in one process: context, executor, nodes by name."""
    from fg_nodes.graphs import with_fault_relay
    from fg_nodes.runtime.compose import build_nodes

    faulty = with_fault_relay(
        graph,
        "servo_board",
        "/sequencer/command",
        "std_msgs/msg/Float64MultiArray",
        drop=1.0,
        fault_start=FAULT_S,
    )
    ctx = create_context([], backend="inproc")
    ex = SingleThreadedExecutor(context=ctx)
    nodes = {n.get_name(): n for n in build_nodes(faulty.nodes, ctx)}
    for n in nodes.values():
        ex.add_node(n)
    return ctx, ex, nodes


def test_commands_lost_from_1_s_stall_the_lockstep_graph_and_the_servo_reports_it(
    tmp_path: Path,
) -> None:
    """Every ``/sequencer/command`` from t = 1 s dropped on its way to the servo board: the
    lock-step graph waits (simulated time stops, so the arm does not move on a command it
    lacks), the servo board reports the stall after ``stall_timeout``, and the bag up to
    the fault is the bag of the same run without it."""
    from fg_nodes.analysis.compare import compare_runs
    from fg_nodes.graphs import alignment
    from fg_nodes.runtime.compose import run_until_idle

    def graph(bag: Path) -> Any:
        args = {"controller": "nac", "max_time": "1.5", "bag_path": str(bag)}
        return alignment(args, overrides={"servo_board": {"stall_timeout": 0.3}})

    run_until_idle(graph(tmp_path / "ref"))
    ctx, ex, nodes = _with_commands_lost(graph(tmp_path / "faulty"))
    ex.spin_until_idle()  # runs dry at the fault
    plant, servo = nodes["plant"], nodes["servo_board"]
    stopped = plant.sync.next_tick
    assert 1000 <= stopped <= 1010
    t0 = time.monotonic()
    assert ex.spin_until(lambda: servo.watchdog.stalled, timeout_sec=30.0)
    waited = time.monotonic() - t0
    assert plant.sync.next_tick == stopped  # nothing moved while it waited
    level, message = servo.diagnostics.history[-1]
    assert level == 2 and "waiting for" in message and "/sequencer/command" in message
    print(f"\nstall reported {waited:.2f} s after the graph stopped (stall_timeout 0.3 s)")
    assert waited >= 0.3
    ctx.shutdown()
    assert not compare_runs(
        tmp_path / "faulty", tmp_path / "ref", extra=[FAULTY], before_ns=FAULT_NS
    )


def test_in_wallclock_timing_lost_commands_trip_the_servo_to_zero_torque(
    tmp_path: Path,
) -> None:
    """The same link fault with the boards on wall-clock timers (latest value, no waiting):
    the servo board keeps driving on its last command until it is ``command_timeout_ticks``
    old, then trips to zero torque (latched, reported); the plant runs on."""
    from fg_nodes.graphs import alignment

    timeout_ticks = 20
    overrides: dict[str, dict[str, Any]] = {
        b: {"timing": "wallclock", "real_time_factor": 0.25}
        for b in ("plant", "jr3_board", "sequencer", "servo_board")
    }
    overrides["servo_board"]["command_timeout_ticks"] = timeout_ticks
    args = {"controller": "nac", "max_time": "1.4", "bag_path": str(tmp_path / "bag")}
    ctx, ex, nodes = _with_commands_lost(alignment(args, overrides=overrides))
    torques: list[MotorTorques] = []
    watch = Node("watch", context=ctx)
    watch.create_subscription(
        Float64MultiArray,
        "/servo/motor_torques",
        lambda m: torques.append(MotorTorques.from_msg(m)),
        qos_profile_lockstep,
    )
    ex.add_node(watch)
    servo = nodes["servo_board"]
    assert ex.spin_until(lambda: servo.guard.latch.tripped, timeout_sec=120.0)
    ex.spin_until(lambda: bool(torques) and torques[-1].stamp_ns > 1.2e9, timeout_sec=60.0)
    ctx.shutdown()
    before = [t for t in torques if 0.9e9 <= t.stamp_ns < 1.0e9]
    assert before and all(any(x != 0.0 for x in t.tau) for t in before)  # driving
    zero = [t for t in torques if all(x == 0.0 for x in t.tau) and t.stamp_ns >= 1.0e9]
    first = min(t.stamp_ns for t in zero)
    # the last command that came is stamped 0.999 s; the trip comes on the first servo
    # tick at which it is more than the timeout old (a wall-clock tick the machine
    # missed is skipped, so that tick may come later than the timeout itself)
    last_command = 999 * T_NS
    assert first - last_command > timeout_ticks * T_NS
    prior = max(t.stamp_ns for t in torques if t.stamp_ns < first)
    assert prior - last_command <= timeout_ticks * T_NS  # driving until then
    assert all(all(x == 0.0 for x in t.tau) for t in torques if t.stamp_ns >= first)  # latched
    reaction_ms = (first - last_command) / 1e6
    print(f"\nzero torque {reaction_ms:.0f} ms after the last command (timeout {timeout_ticks} ms)")
