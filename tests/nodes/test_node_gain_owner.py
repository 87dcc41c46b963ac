"""One owner for the velocity-loop gain: a live set of the sequencer's g_v acts on the motors.

The alignment graph runs accommodation in process. In the align step the gain is set
through the sequencer's parameter services (the path ``fg param set`` and ``ros2 param
set`` take): the next command carries it and the servo board's torque follows it; a gain
beyond the force-feedback limit is refused with the check's reason, and ``fg stability``
gives the same verdict on a file holding the same values at the same configuration.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from fg_msgs_py.sensor_msgs.msg import JointState
from fg_msgs_py.std_msgs.msg import Float64MultiArray
from fg_msgs_py.views import MotorTorques, ServoCommand, ServoMode
from fg_nodes.cli import stability as stability_cli
from fg_nodes.graphs import alignment
from fg_nodes.runtime import Node, Parameter, SingleThreadedExecutor, qos_profile_lockstep
from fg_nodes.runtime.compose import build_nodes
from fg_nodes.runtime.context import create_context
from fg_nodes.runtime.param_client import ParameterClient


def _stamp(msg: JointState) -> int:
    return int(msg.header.stamp.sec) * 10**9 + int(msg.header.stamp.nanosec)


def _set(ex: SingleThreadedExecutor, client: ParameterClient, name: str, value: Any) -> Any:
    future = client.set_parameters([Parameter(name, value=value)])
    assert ex.spin_until(future.done, 30.0), "no reply from the sequencer"
    return future.result().results[0]


def test_live_gain_acts_next_tick_and_beyond_the_limit_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    graph = alignment(
        {"controller": "accommodation", "bag_path": str(tmp_path / "bag"), "max_time": "6"}
    )
    ctx = create_context([])
    nodes = {n.get_name(): n for n in build_nodes(graph.nodes, ctx)}
    probe = Node("probe", context=ctx)
    cmds: list[ServoCommand] = []
    torques: list[MotorTorques] = []
    states: list[JointState] = []
    probe.create_subscription(
        Float64MultiArray,
        "/sequencer/command",
        lambda m: cmds.append(ServoCommand.from_msg(m)),
        qos_profile_lockstep,
    )
    probe.create_subscription(
        Float64MultiArray,
        "/servo/motor_torques",
        lambda m: torques.append(MotorTorques.from_msg(m)),
        qos_profile_lockstep,
    )
    probe.create_subscription(JointState, "/joint_states", states.append, qos_profile_lockstep)
    ex = SingleThreadedExecutor(context=ctx)
    for n in [*nodes.values(), probe]:
        ex.add_node(n)
    seq = nodes["sequencer"]
    client = ParameterClient(probe, "/sequencer")
    try:
        assert ex.spin_until(lambda: bool(cmds) and cmds[-1].mode[0] == ServoMode.VELOCITY, 120.0)
        before = seq.get_parameter("g_v").value
        assert list(cmds[-1].kv) == before  # the gain that acts is the sequencer's

        new = [100.0, 110.0, 5.0]
        assert _set(ex, client, "g_v", new).successful
        assert ex.spin_until(lambda: list(cmds[-1].kv) == new, 10.0)
        first = next(i for i, c in enumerate(cmds) if list(c.kv) == new)
        assert all(list(c.kv) == before for c in cmds[:first] if c.mode[0] == ServoMode.VELOCITY)
        cmd = cmds[first]
        # the servo board applies it at the next tick: tau = kv (qd_des - omega) + tau_ff
        t_next = cmd.stamp_ns + 1_000_000
        assert ex.spin_until(
            lambda: torques[-1].stamp_ns >= t_next and _stamp(states[-1]) >= t_next, 10.0
        )
        tau = next(m.tau for m in torques if m.stamp_ns == t_next)
        js = next(m for m in states if _stamp(m) == t_next)
        expected = np.asarray(new) * (np.asarray(cmd.qd_des) - np.asarray(js.velocity))
        np.testing.assert_allclose(tau, np.clip(expected, -150.0, 150.0), rtol=1e-12)

        # beyond the force-feedback limit at the arm's configuration: refused, nothing changes
        huge = [5000.0, 5000.0, 300.0]
        res = _set(ex, client, "g_v", huge)
        assert not res.successful and "force-feedback stability limit" in res.reason
        assert seq.get_parameter("g_v").value == new
        n_cmds = len(cmds)
        assert ex.spin_until(lambda: len(cmds) > n_cmds + 5, 10.0)
        assert all(list(c.kv) == new for c in cmds[n_cmds:])

        # fg stability on the same values at the same configuration gives the same verdict
        q = [float(x) for x in states[-1].position]
        values = {**seq.params.values(), "g_v": huge, "joint_configuration": q}
        path = tmp_path / "live.yaml"
        path.write_text(yaml.safe_dump({"sequencer": {"ros__parameters": values}}))
        rc = stability_cli.main([str(path)])
        out = capsys.readouterr().out
        assert rc == 1 and "verdict: the sequencer refuses this set" in out
        assert "force-feedback stability limit" in out
    finally:
        ctx.shutdown()
