"""Host board: pushes the configuration to boards, reports rejections, forwards services."""

from __future__ import annotations

from typing import Any

import pytest

from fg_msgs_py.diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from fg_msgs_py.rcl_interfaces.msg import SetParametersResult
from fg_msgs_py.std_srvs.srv import Trigger
from fg_nodes.boards.host import Host, host_schema
from fg_nodes.runtime import Node, Parameter, QoSProfile, SingleThreadedExecutor
from fg_nodes.runtime.context import Context, create_context
from fg_nodes.runtime.schema import board_schema


class FakeSequencer(Node):
    """Declares the sequencer's experiment parameters; refuses g_v above 200 on any joint."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("sequencer", **kwargs)
        self.declare_parameter("controller", "nac")
        self.declare_parameter("accommodation_matrix", [0.0] * 9)
        self.declare_parameter("nominal_twist", [0.0, 0.0, 0.0])
        self.declare_parameter("nominal_twist_multiple", 1)
        for name in ("g_v", "k_v", "b_des", "k_des"):
            self.declare_parameter(name, [1.0, 1.0, 1.0])
        self.add_on_set_parameters_callback(self._check)
        self.calls: list[str] = []
        for srv in ("start", "step", "abort"):
            self.create_service(Trigger, f"~/{srv}", self._handler(srv))

    def _check(self, params: list[Any]) -> SetParametersResult:
        for p in params:
            if p.name == "g_v" and max(p.value) > 200.0:
                return SetParametersResult(successful=False, reason="g_v above 200 N·m·s/rad")
        return SetParametersResult(successful=True)

    def _handler(self, srv: str) -> Any:
        def handle(req: Any, resp: Any) -> Any:
            self.calls.append(srv)
            resp.success = srv != "abort"
            resp.message = f"{srv} done" if resp.success else "nothing to abort"
            return resp

        return handle


class FakeServo(Node):
    """A servo board: the host must not push anything to it."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("servo_board", **kwargs)
        self.declare_parameter("torque_limit", [150.0, 60.0, 8.0])


def graph(*nodes: type[Node], host_args: list[str] | None = None) -> tuple[Context, Any, dict]:
    ctx = create_context([])
    made = {cls.__name__: cls(context=ctx) for cls in nodes}
    host = Host(context=ctx, cli_args=["--ros-args", *(host_args or [])])
    ex = SingleThreadedExecutor(context=ctx)
    for n in [*made.values(), host]:
        ex.add_node(n)
    made["host"] = host
    return ctx, ex, made


def settle(ex: SingleThreadedExecutor, pred: Any) -> None:
    assert ex.spin_until(pred, timeout_sec=5.0)


def test_experiment_parameters_are_the_sequencers() -> None:
    """One owner: the host declares the experiment with the sequencer's own specs."""
    host, seq = host_schema(), board_schema("sequencer")
    for name in ("controller", "accommodation_matrix", "g_v", "k_v", "b_des", "k_des"):
        assert host.params[name] == seq.params[name]
    assert "velocity_gain" not in host.params and "servo_node" not in host.params


def test_push_on_start_and_controller_switch() -> None:
    ctx, ex, n = graph(FakeSequencer, FakeServo, host_args=["-p", "k_v:=[100.0, 100.0, 0.4]"])
    seq, host = n["FakeSequencer"], n["host"]
    settle(ex, lambda: bool(host.pushes) and all(p.successful is not None for p in host.pushes))
    cfg = host.experiment_config()
    assert all(p.successful for p in host.pushes)
    assert {p.board for p in host.pushes} == {"/sequencer"}  # nothing goes to the servo board
    for name, value in cfg.items():
        assert seq.get_parameter(name).value == value
    assert cfg["k_v"] == [100.0, 100.0, 0.4]

    res = host.set_parameters([Parameter("controller", value="accommodation")])
    assert res[0].successful
    settle(ex, lambda: seq.get_parameter("controller").value == "accommodation")
    assert {p.board for p in host.pushes} == {"/sequencer"}
    ctx.shutdown()


def test_board_rejection_is_reported() -> None:
    ctx, ex, n = graph(FakeSequencer, host_args=["-p", "controller:=accommodation"])
    seq, host = n["FakeSequencer"], n["host"]
    seen: list[DiagnosticStatus] = []
    probe = Node("probe", context=ctx)
    probe.create_subscription(
        DiagnosticArray, "/diagnostics", lambda m: seen.extend(m.status), QoSProfile(depth=100)
    )
    ex.add_node(probe)
    settle(ex, lambda: bool(host.pushes) and all(p.successful is not None for p in host.pushes))
    before = seq.get_parameter("g_v").value
    assert before == host.get_parameter("g_v").value

    assert host.set_parameters([Parameter("g_v", value=[300.0, 300.0, 0.5])])[0].successful
    settle(ex, lambda: host.pushes[-1].successful is not None)
    refused = host.pushes[-1]
    assert refused.board == "/sequencer" and refused.name == "g_v"
    assert refused.successful is False and "above 200" in refused.reason
    assert seq.get_parameter("g_v").value == before
    # the host's own value returns to what the sequencer accepted
    assert host.get_parameter("g_v").value == before
    ex.spin_until_idle()
    errors = [s for s in seen if s.name == "host" and int(s.level) == 2]
    assert errors[-1].message == "/sequencer: g_v not set: g_v above 200 N·m·s/rad"
    assert errors[-1].values[0].key == "g_v"
    # the host schema itself refuses bad values synchronously, naming the parameter
    bad = host.set_parameters([Parameter("nominal_twist_multiple", value=9)])[0]
    assert not bad.successful and "nominal_twist_multiple" in bad.reason
    ctx.shutdown()


def test_absent_board_reported() -> None:
    ctx, ex, n = graph()  # no sequencer
    host = n["host"]

    host.set_parameters([Parameter("controller", value="accommodation")])
    settle(ex, lambda: any(p.board == "/sequencer" for p in host.pushes))
    push = [p for p in host.pushes if p.board == "/sequencer"]
    assert push and push[0].successful is False
    assert "not available" in push[0].reason
    ctx.shutdown()


def call(ex: SingleThreadedExecutor, node: Node, name: str) -> Any:
    cli = node.create_client(Trigger, name)
    fut = cli.call_async(Trigger.Request())
    settle(ex, fut.done)
    return fut.result()


@pytest.mark.parametrize("srv", ["start", "step", "abort"])
def test_services_forward_to_sequencer(srv: str) -> None:
    ctx, ex, n = graph(FakeSequencer, FakeServo)
    seq, host = n["FakeSequencer"], n["host"]
    resp = call(ex, host, f"/host/{srv}")
    assert resp.success and "/sequencer/" + srv in resp.message
    settle(ex, lambda: host.forwarded[-1].successful is not None)
    assert seq.calls == [srv]
    assert host.forwarded[-1].successful is (srv != "abort")
    assert host.forwarded[-1].message == ("nothing to abort" if srv == "abort" else f"{srv} done")
    ctx.shutdown()


def test_calibrate_forwards_to_jr3_or_refuses() -> None:
    class FakeJr3(Node):
        def __init__(self, **kwargs: Any) -> None:
            super().__init__("jr3_board", **kwargs)
            self.n = 0
            self.create_service(Trigger, "~/calibrate", self._cal)

        def _cal(self, req: Any, resp: Any) -> Any:
            self.n += 1
            resp.success, resp.message = True, "tared"
            return resp

    ctx, ex, n = graph(FakeSequencer)
    resp = call(ex, n["host"], "/host/calibrate")
    assert not resp.success and "/jr3_board/calibrate" in resp.message
    ctx.shutdown()

    ctx, ex, n = graph(FakeJr3)
    resp = call(ex, n["host"], "/host/calibrate")
    assert resp.success
    settle(ex, lambda: n["host"].forwarded[-1].successful is True)
    assert n["FakeJr3"].n == 1
    ctx.shutdown()


def test_status_changes_logged_once() -> None:
    ctx, ex, n = graph()
    host = n["host"]
    pub_node = Node("fake_seq", context=ctx)
    ex.add_node(pub_node)
    pub = pub_node.create_publisher(DiagnosticArray, "/sequencer/status", QoSProfile(depth=100))
    diag = pub_node.create_publisher(DiagnosticArray, "/diagnostics", QoSProfile(depth=100))

    def status(state: str, step: str) -> DiagnosticArray:
        kv = [KeyValue(key="state", value=state), KeyValue(key="step", value=step)]
        return DiagnosticArray(status=[DiagnosticStatus(name="sequencer", values=kv)])

    for state, step in [("idle", "0"), ("idle", "0"), ("approach", "1"), ("approach", "1")]:
        pub.publish(status(state, step))
    for msg in ["ok", "ok", "missing input /jr3/wrench"]:
        diag.publish(DiagnosticArray(status=[DiagnosticStatus(name="jr3_board", message=msg)]))
    ex.spin_until_idle()
    seq_lines = [s for s in host.status_log if s.startswith("sequencer:")]
    assert len(seq_lines) == 2 and "state=approach step=1" in seq_lines[1]
    assert host.sequencer_state["state"] == "approach"
    jr3_lines = [s for s in host.status_log if s.startswith("jr3_board:")]
    assert len(jr3_lines) == 2 and "missing input" in jr3_lines[1]
    ctx.shutdown()
