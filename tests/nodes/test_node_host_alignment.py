"""Host with the real boards of the alignment graph: pushes, a refused gain, forwarding."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from fg_msgs_py.std_srvs.srv import Trigger
from fg_nodes.graphs import alignment
from fg_nodes.runtime import Parameter, SingleThreadedExecutor
from fg_nodes.runtime.compose import build_nodes
from fg_nodes.runtime.context import create_context


def test_host_with_real_boards(tmp_path: Path) -> None:
    graph = alignment(
        {"controller": "accommodation", "bag_path": str(tmp_path / "bag"), "max_time": "0.05"}
    )
    ctx = create_context([])
    nodes: dict[str, Any] = {n.get_name(): n for n in build_nodes(graph.nodes, ctx)}
    ex = SingleThreadedExecutor(context=ctx)
    for n in nodes.values():
        ex.add_node(n)
    host, seq, servo = nodes["host"], nodes["sequencer"], nodes["servo_board"]
    assert ex.spin_until(
        lambda: bool(host.pushes) and all(p.successful is not None for p in host.pushes), 5.0
    )
    assert all(p.successful for p in host.pushes), [p for p in host.pushes if not p.successful]
    g_v = host.get_parameter("g_v").value
    assert seq.get_parameter("g_v").value == g_v
    assert not servo.has_parameter("velocity_gain")  # the sequencer owns the gain
    assert {p.board for p in host.pushes} == {"/sequencer"}

    # far beyond the force-feedback limit: the sequencer's stability check refuses it
    assert host.set_parameters([Parameter("g_v", value=[5000.0, 5000.0, 300.0])])[0].successful
    assert ex.spin_until(lambda: host.pushes[-1].successful is not None, 5.0)
    refused = host.pushes[-1]
    assert refused.name == "g_v" and refused.successful is False
    assert "stability" in refused.reason
    assert seq.get_parameter("g_v").value == g_v
    assert host.get_parameter("g_v").value == g_v

    for srv, target in (("calibrate", "/jr3_board/calibrate"), ("abort", "/sequencer/abort")):
        cli = host.create_client(Trigger, f"/host/{srv}")
        fut = cli.call_async(Trigger.Request())
        assert ex.spin_until(fut.done, 5.0)
        assert fut.result().success and target in fut.result().message
        assert ex.spin_until(lambda: host.forwarded[-1].successful is not None, 5.0)
        assert host.forwarded[-1].target == target
    ctx.shutdown()
