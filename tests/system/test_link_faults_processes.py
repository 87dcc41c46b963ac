"""Faults between the alignment graph's dds processes: the ``fault_relay`` board dropping
the sequencer's commands to the servo board, and the recorder's process stopped."""

from __future__ import annotations

import dataclasses
import os
import signal
import threading
import time
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("cyclonedds")

from fg_msgs_py.diagnostic_msgs.msg import DiagnosticArray
from fg_msgs_py.rosgraph_msgs.msg import Clock
from fg_nodes.analysis.compare import compare_runs
from fg_nodes.boards._common import DIAGNOSTICS_TOPIC, QOS_DIAGNOSTICS
from fg_nodes.graphs import alignment, ending, with_fault_relay
from fg_nodes.runtime.compose import run_until_idle
from fg_nodes.runtime.context import create_context
from fg_nodes.runtime.executors import SingleThreadedExecutor
from fg_nodes.runtime.node import Node
from fg_nodes.runtime.processes import ProcessGroup
from fg_nodes.runtime.qos import qos_profile_lockstep

pytestmark = [pytest.mark.dds, pytest.mark.slow]

STALL_TIMEOUT_S = 1.0
#: how long the recorder is stopped (s), well inside the participant lease
FREEZE_S = 1.0


def _graph(bag: Path) -> Any:
    args = {"controller": "nac", "max_time": "1.5", "bag_path": str(bag)}
    return alignment(args, overrides={"servo_board": {"stall_timeout": STALL_TIMEOUT_S}})


def _clock_watch() -> tuple[Any, Node, list[tuple[float, int]]]:
    """A dds context and a node that keeps (wall s, simulated ns) of each ``/clock``."""
    ctx = create_context([], backend="dds")
    watch = Node("watch", context=ctx, start_parameter_services=False)
    clocks: list[tuple[float, int]] = []
    watch.create_subscription(
        Clock,
        "/clock",
        lambda m: clocks.append((time.monotonic(), m.clock.sec * 10**9 + m.clock.nanosec)),
        qos_profile_lockstep,
    )
    return ctx, watch, clocks


def test_commands_lost_between_processes_stall_the_graph_which_reports_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """From t = 1 s no command reaches the servo board's process: the graph stops where the
    commands stop, the servo board reports the stall on ``/diagnostics`` after its
    ``stall_timeout``, no node is reported lost, and the bag up to the fault is the
    in-process bag of the same run without the fault."""
    run_until_idle(_graph(tmp_path / "ref"))
    monkeypatch.setenv("ROS_DOMAIN_ID", str(1 + (os.getpid() * 23 + 11) % 200))
    graph = with_fault_relay(
        _graph(tmp_path / "faulty"),
        "servo_board",
        "/sequencer/command",
        "std_msgs/msg/Float64MultiArray",
        drop=1.0,
        fault_start=1.0,
    )
    ctx, watch, clocks = _clock_watch()
    reports: list[tuple[float, str, int, str]] = []

    def on_diag(msg: Any) -> None:
        for st in msg.status:
            reports.append((time.monotonic(), st.name, st.level, st.message))

    watch.create_subscription(DiagnosticArray, DIAGNOSTICS_TOPIC, on_diag, QOS_DIAGNOSTICS)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(watch)
    group = ProcessGroup(ending(graph.nodes), log_dir=tmp_path / "logs")
    try:

        def stalled() -> bool:
            return any(n == "servo_board" and "stalled" in m for _, n, _, m in reports)

        assert ex.spin_until(stalled, timeout_sec=180.0), reports[-5:]
        assert group.all_running()
    finally:
        group.stop()
        ctx.shutdown()
    last_wall, last_t = clocks[-1]
    assert 1.0e9 <= last_t <= 1.01e9  # the graph stopped where the commands did
    report_wall = next(w for w, n, _, m in reports if n == "servo_board" and "stalled" in m)
    waited = report_wall - last_wall
    print(f"\nthe servo board reported the stall {waited:.2f} s after the last tick")
    assert waited >= STALL_TIMEOUT_S * 0.9
    assert not [m for _, _, _, m in reports if "left the graph" in m]
    faulty = ["/sequencer/command/faulty"]
    got, ref = tmp_path / "faulty", tmp_path / "ref"
    assert not compare_runs(got, ref, extra=faulty, before_ns=995_000_000)


def test_a_stopped_recorder_neither_holds_the_graph_nor_loses_or_misplaces_a_message(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The recorder's process stopped (SIGSTOP) for 1 s at t = 1 s and resumed (well inside
    the 3 s participant lease): the graph ticks on meanwhile (the recorder is no part of
    the lock-step), the writers' histories (1000 messages a topic) keep what it has not
    taken, and when it resumes it gets each topic's backlog in turn and waits for the
    lagging ones (``lag_limit``; its ``reorder_window`` is cut to 0.1 s, less than the
    backlog, so that the wait is what keeps the order): the bag is the in-process bag,
    every message at its own stamp.

    The graph runs without the host. Once, on a loaded machine, the resumed recorder got
    the host's transient-local ``/diagnostics`` "ready" a second time and wrote it late: the
    mark of a rediscovery. The host publishes almost nothing, so only discovery traffic
    renews its participant's lease (docs/faults.md).
    """
    args = {"controller": "nac", "max_time": "3.0"}

    def boards(bag: str) -> Any:
        graph = alignment({**args, "bag_path": bag})
        return dataclasses.replace(graph, nodes=[n for n in graph.nodes if n.executable != "host"])

    run_until_idle(boards(str(tmp_path / "ref")))
    monkeypatch.setenv("ROS_DOMAIN_ID", str(1 + (os.getpid() * 29 + 13) % 200))
    specs = [
        dataclasses.replace(s, parameters=[*s.parameters, {"reorder_window": 0.1}])
        if s.executable == "recorder"
        else s
        for s in ending(boards(str(tmp_path / "got")).nodes)
    ]
    ctx, watch, clocks = _clock_watch()
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(watch)
    group = ProcessGroup(specs, log_dir=tmp_path / "logs")
    recorder = group.by_name("recorder")
    frozen: dict[str, float] = {}

    def freeze_then_done() -> bool:
        if not frozen and clocks and clocks[-1][1] >= 1_000_000_000:
            os.kill(recorder.pid, signal.SIGSTOP)
            frozen["wall"] = time.monotonic()
            threading.Timer(FREEZE_S, os.kill, (recorder.pid, signal.SIGCONT)).start()
        return recorder.poll() is not None

    try:
        assert ex.spin_until(freeze_then_done, timeout_sec=300.0)
        assert recorder.returncode == 0
    finally:
        group.stop()
        ctx.shutdown()
    t0 = frozen["wall"]
    during = [t for w, t in clocks if t0 + 0.1 <= w <= t0 + FREEZE_S - 0.1]
    assert during and during[-1] - during[0] > 50_000_000  # simulated time went on
    print(f"\n{(during[-1] - during[0]) / 1e9:.3f} s simulated while the recorder was stopped")
    assert compare_runs(tmp_path / "got", tmp_path / "ref") == []
