"""Tuning the running alignment: ``fg param set`` changes the sequencer's gains mid-align."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

from fg_msgs_py.diagnostic_msgs.msg import DiagnosticArray
from fg_msgs_py.rcl_interfaces.msg import ParameterEvent
from fg_nodes.cli import main as fg_main
from fg_nodes.experiment import SequencerStatus
from fg_nodes.graphs import alignment
from fg_nodes.runtime import context as ctxmod
from fg_nodes.runtime.compose import build_nodes
from fg_nodes.runtime.executors import SingleThreadedExecutor
from fg_nodes.runtime.node import Node
from fg_nodes.runtime.qos import qos_profile_lockstep


@pytest.fixture
def graph(tmp_path: Any) -> Iterator[tuple[list[Any], SingleThreadedExecutor, dict[str, Any]]]:
    ctx = ctxmod.init(backend="inproc")
    spec = alignment({"controller": "nac", "bag_path": str(tmp_path / "bag"), "max_time": "4"})
    nodes = build_nodes(spec.nodes, ctx)
    watch = Node("watch", context=ctx, start_parameter_services=False)
    seen: dict[str, Any] = {"state": "", "events": []}

    def on_status(msg: Any) -> None:
        st = SequencerStatus.from_msg(msg)
        if st is not None:
            seen["state"] = st.state

    watch.create_subscription(DiagnosticArray, "/sequencer/status", on_status, qos_profile_lockstep)
    watch.create_subscription(ParameterEvent, "/parameter_events", seen["events"].append, 1000)
    ex = SingleThreadedExecutor(context=ctx)
    for n in [*nodes, watch]:
        ex.add_node(n)
    yield nodes, ex, seen
    ctxmod.shutdown()


def test_gains_change_mid_align_and_strategy_is_refused(
    graph: tuple[list[Any], SingleThreadedExecutor, dict[str, Any]],
    capsys: pytest.CaptureFixture[str],
) -> None:
    nodes, ex, seen = graph
    seq = next(n for n in nodes if n.get_name() == "sequencer")
    assert ex.spin_until(lambda: seen["state"] == "align", timeout_sec=60)
    assert fg_main(["param", "set", "/sequencer", "b_des", "[40.0, 40.0, 0.4]"]) == 0
    assert "Set parameter successful" in capsys.readouterr().out
    np.testing.assert_allclose(np.asarray(seq._ctrl.params.b_des).ravel()[:3], [40.0, 40.0, 0.4])
    assert ex.spin_until(
        lambda: any(
            e.node == "/sequencer" and any(p.name == "b_des" for p in e.changed_parameters)
            for e in seen["events"]
        ),
        timeout_sec=10,
    )
    # the strategy itself may not change mid-align: the node's reason reaches the caller
    assert fg_main(["param", "set", "/sequencer", "controller", "accommodation"]) == 1
    assert "cannot change during an align step" in capsys.readouterr().err
    # one number is the thesis' single B_des: (b, b, b l^2), l = 0.1 m the farthest fixel
    assert fg_main(["param", "set", "/sequencer", "b_des", "50.0"]) == 0
    capsys.readouterr()
    np.testing.assert_allclose(np.asarray(seq._ctrl.params.b_des).ravel()[:3], [50.0, 50.0, 0.5])
    assert fg_main(["param", "set", "/sequencer", "b_des", "50"]) == 1  # an integer
    assert "b_des: expected a double or 3 doubles, got int 50" in capsys.readouterr().err
