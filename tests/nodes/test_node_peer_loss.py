"""A board that leaves the graph mid-run: the others command zero torque and name it.

The alignment graph runs in-process; mid-align one board is destroyed (what a
process exit looks like to the others). The remaining boards' steady-clock graph
polls (``peer_nodes``, every ``peer_poll_period`` s) must notice, report the
missing node on ``/diagnostics`` and put the arm under zero torque; what the arm
then does (it coasts to rest under friction) comes from the plant.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

from fg_msgs_py.diagnostic_msgs.msg import DiagnosticArray
from fg_msgs_py.sensor_msgs.msg import JointState
from fg_msgs_py.std_msgs.msg import Float64MultiArray
from fg_msgs_py.views import MotorTorques, ServoCommand, ServoMode
from fg_nodes.experiment import SequencerStatus
from fg_nodes.graphs import alignment
from fg_nodes.runtime import context as ctxmod
from fg_nodes.runtime.compose import build_nodes
from fg_nodes.runtime.executors import SingleThreadedExecutor
from fg_nodes.runtime.node import Node
from fg_nodes.runtime.qos import qos_profile_lockstep, qos_profile_system_default

POLL_S = 0.05


@pytest.fixture
def graph(tmp_path: Any) -> Iterator[dict[str, Any]]:
    ctx = ctxmod.init(backend="inproc")
    poll = {"peer_poll_period": POLL_S}
    spec = alignment(
        {"controller": "nac", "bag_path": str(tmp_path / "bag"), "max_time": "30"},
        overrides={"plant": dict(poll), "servo_board": dict(poll), "sequencer": dict(poll)},
    )
    nodes = {n.get_name(): n for n in build_nodes(spec.nodes, ctx)}
    watch = Node("watch", context=ctx, start_parameter_services=False)
    seen: dict[str, Any] = {"state": "", "status": [], "diag": [], "tau": [], "cmd": [], "true": []}

    def on_status(msg: Any) -> None:
        st = SequencerStatus.from_msg(msg)
        if st is not None:
            seen["state"] = st.state
            seen["status"].append(st)

    def on_diag(msg: Any) -> None:
        for st in msg.status:
            seen["diag"].append((time.monotonic(), st.name, _level(st.level), st.message))

    watch.create_subscription(DiagnosticArray, "/sequencer/status", on_status, qos_profile_lockstep)
    watch.create_subscription(DiagnosticArray, "/diagnostics", on_diag, qos_profile_system_default)
    watch.create_subscription(
        Float64MultiArray,
        "/servo/motor_torques",
        lambda m: seen["tau"].append(MotorTorques.from_msg(m)),
        qos_profile_lockstep,
    )
    watch.create_subscription(
        Float64MultiArray,
        "/sequencer/command",
        lambda m: seen["cmd"].append(ServoCommand.from_msg(m)),
        qos_profile_lockstep,
    )
    watch.create_subscription(
        JointState, "/plant/true_joint_states", seen["true"].append, qos_profile_lockstep
    )
    ex = SingleThreadedExecutor(context=ctx)
    for n in [*nodes.values(), watch]:
        ex.add_node(n)
    yield {"nodes": nodes, "ex": ex, "seen": seen}
    ctxmod.shutdown()


def _level(level: Any) -> int:
    return int.from_bytes(level) if isinstance(level, bytes) else int(level)


def _kill(g: dict[str, Any], name: str) -> float:
    node = g["nodes"][name]
    g["ex"].remove_node(node)
    node.destroy_node()
    return time.monotonic()


def _errors(seen: dict[str, Any], node: str, since: float) -> list[tuple[float, str]]:
    return [(t, msg) for t, n, lvl, msg in seen["diag"] if n == node and lvl == 2 and t >= since]


def test_sequencer_lost_servo_board_zero_torque(graph: dict[str, Any]) -> None:
    ex, seen = graph["ex"], graph["seen"]
    assert ex.spin_until(lambda: seen["state"] == "align", timeout_sec=60)
    # run into the align step until the arm moves, so stopping it is a physical effect
    n0 = len(seen["true"])
    assert ex.spin_until(lambda: len(seen["true"]) > n0 + 200, timeout_sec=30)
    killed = _kill(graph, "sequencer")
    n_tau = len(seen["tau"])
    n_true = len(seen["true"])
    # the servo board reports the loss within a few polls and the graph ticks on
    assert ex.spin_until(
        lambda: bool(_errors(seen, "servo_board", killed)) and len(seen["true"]) > n_true + 1500,
        timeout_sec=20,
    )
    t_err, msg = _errors(seen, "servo_board", killed)[0]
    assert "node /sequencer left the graph" in msg
    assert t_err - killed < 10 * POLL_S
    # the ticks the servo board ran without the sequencer: zero torque, every joint
    after = seen["tau"][n_tau:]
    zero_from = next(i for i, m in enumerate(after) if not any(m.tau))
    assert all(not any(m.tau) for m in after[zero_from:])
    assert len(after) - zero_from > 1000
    # under zero torque the arm coasts to rest (joint friction), it is not held
    qd = np.array([js.velocity for js in seen["true"][-50:]])
    assert np.max(np.abs(qd)) < 1e-3
    torque = np.array([js.effort for js in seen["true"][-50:]])
    assert np.max(np.abs(torque)) == 0.0


def test_servo_board_lost_plant_and_sequencer(graph: dict[str, Any]) -> None:
    ex, seen = graph["ex"], graph["seen"]
    assert ex.spin_until(lambda: seen["state"] == "align", timeout_sec=60)
    killed = _kill(graph, "servo_board")
    n_true = len(seen["true"])
    n_status = len(seen["status"])
    # the plant goes on at real time under zero torque; the sequencer fails naming the node
    assert ex.spin_until(
        lambda: (
            bool(_errors(seen, "plant", killed))
            and any(s.outcome == "failed" for s in seen["status"][n_status:])
            and len(seen["true"]) > n_true + 100
        ),
        timeout_sec=20,
    )
    assert "node /servo_board left the graph" in _errors(seen, "plant", killed)[0][1]
    failed = next(s for s in seen["status"][n_status:] if s.outcome == "failed")
    assert failed.values["reason"] == "node /servo_board left the graph"
    assert all(js.effort == [0.0, 0.0, 0.0] for js in seen["true"][n_true + 50 :])
    plant = graph["nodes"]["plant"]
    assert plant.sync.released == {"torques"}


def test_jr3_board_lost_sequencer_commands_zero_torque(graph: dict[str, Any]) -> None:
    ex, seen = graph["ex"], graph["seen"]
    assert ex.spin_until(lambda: seen["state"] == "align", timeout_sec=60)
    killed = _kill(graph, "jr3_board")
    n_cmd = len(seen["cmd"])
    assert ex.spin_until(
        lambda: bool(_errors(seen, "sequencer", killed)) and len(seen["cmd"]) > n_cmd + 200,
        timeout_sec=20,
    )
    assert "node /jr3_board left the graph" in _errors(seen, "sequencer", killed)[0][1]
    last = seen["cmd"][-100:]
    assert all(c.mode == (ServoMode.OFF,) * 3 and not any(c.tau_ff) for c in last)
    assert seen["status"][-1].outcome == "failed"
    assert all(not any(m.tau) for m in seen["tau"][-100:])


def test_peer_watch_latches_a_loss_and_ignores_peers_never_seen() -> None:
    from fg_nodes.boards._common import Diagnostics, PeerWatch

    ctx = ctxmod.init(backend="inproc")
    try:
        me = Node("me", context=ctx)
        lost: list[str] = []
        diag = Diagnostics(me)
        watch = PeerWatch(me, ["/a", "b"], diag, lost.append, 10.0, stamp=lambda: 7)
        watch.check()
        assert lost == [] and watch.seen == set()  # neither was ever there: not lost
        a = Node("a", context=ctx)
        watch.check()
        assert watch.seen == {"/a"}
        a.destroy_node()
        watch.check()
        watch.check()
        assert lost == ["/a"] and watch.lost == ["/a"]  # reported once
        assert diag.history[-1] == (2, "node /a left the graph")
        Node("a", context=ctx)  # back: logged, the loss stays
        watch.check()
        assert watch.lost == ["/a"] and lost == ["/a"]
        with pytest.raises(ValueError, match="positive"):
            PeerWatch(me, ["/a"], diag, lost.append, 0.0)
    finally:
        ctxmod.shutdown()


def test_plant_lost_servo_board_and_sequencer_report_it(graph: dict[str, Any]) -> None:
    ex, seen = graph["ex"], graph["seen"]
    assert ex.spin_until(lambda: seen["state"] == "align", timeout_sec=60)
    killed = _kill(graph, "plant")
    n_status = len(seen["status"])
    assert ex.spin_until(
        lambda: (
            bool(_errors(seen, "servo_board", killed))
            and any(s.outcome == "failed" for s in seen["status"][n_status:])
        ),
        timeout_sec=20,
    )
    assert "node /plant left the graph" in _errors(seen, "servo_board", killed)[0][1]
    failed = next(s for s in seen["status"][n_status:] if s.outcome == "failed")
    assert failed.values["reason"] == "node /plant left the graph"
