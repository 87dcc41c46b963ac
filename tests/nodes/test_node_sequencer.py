"""sequencer: parameter rejections, state transitions from a fake joint-state/wrench source,
completion and failure detection, services, status keys, determinism under shuffled callbacks."""

from __future__ import annotations

import ast
import inspect
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pytest

import fg_nodes.boards.sequencer as seq_mod
from fg_msgs_py.diagnostic_msgs.msg import DiagnosticArray
from fg_msgs_py.geometry_msgs.msg import WrenchStamped
from fg_msgs_py.sensor_msgs.msg import JointState
from fg_msgs_py.std_msgs.msg import Float64MultiArray
from fg_msgs_py.std_srvs.srv import Trigger
from fg_msgs_py.views import FixelForces, ServoCommand, ServoMode
from fg_nodes.boards.sequencer import Sequencer, SequencerError
from fg_nodes.core.sequence import fixel_wrench_matrix
from fg_nodes.loaders import load_arm
from fg_nodes.runtime import Parameter, qos_profile_lockstep, time_msg
from fg_nodes.runtime.context import Context, create_context
from fg_nodes.runtime.executors import SingleThreadedExecutor
from fg_nodes.runtime.node import Node
from fg_nodes.runtime.schema import SchemaError, board_schema

DT_NS = 1_000_000
Q0 = np.array([-0.35, 1.75, -1.4])
ARM = load_arm()
W0 = fixel_wrench_matrix(
    board_schema("sequencer").params["fixel_positions"].default,
    board_schema("sequencer").params["fixel_normals"].default,
    float(ARM.fixture_pose(Q0)[2]),
)


@dataclass
class Rig:
    """A fake source of /joint_states and /jr3/wrench plus probes on the sequencer outputs."""

    ctx: Context
    seq: Sequencer
    ex: SingleThreadedExecutor
    driver: Node
    k: int = 0
    cmds: list[ServoCommand] = field(default_factory=list)
    ffs: list[FixelForces] = field(default_factory=list)
    status: list[Any] = field(default_factory=list)

    def setup(self) -> None:
        d = self.driver
        self._js = d.create_publisher(JointState, "/joint_states", qos_profile_lockstep)
        self._wr = d.create_publisher(WrenchStamped, "/jr3/wrench", qos_profile_lockstep)
        d.create_subscription(
            Float64MultiArray,
            "/sequencer/command",
            lambda m: self.cmds.append(ServoCommand.from_msg(m)),
            qos_profile_lockstep,
        )
        d.create_subscription(
            Float64MultiArray,
            "/sequencer/fixel_forces",
            lambda m: self.ffs.append(FixelForces.from_msg(m)),
            qos_profile_lockstep,
        )
        d.create_subscription(
            DiagnosticArray, "/sequencer/status", self.status.append, qos_profile_lockstep
        )

    def feed(self, q: np.ndarray = Q0, w: np.ndarray | None = None, fe: Any = (0, 0, 0)) -> None:
        """Publish one tick of joint state (rad, rad/s) and base wrench (N, N·m)."""
        t = time_msg(self.k * DT_NS)
        js = JointState(name=["j1", "j2", "j4"], position=[float(x) for x in q])
        js.velocity = [float(x) for x in (np.zeros(3) if w is None else w)]
        # no effort: a servo that reports no applied torque (NAC then does no back-calculation)
        js.header.stamp = t
        wr = WrenchStamped()
        wr.header.stamp = t
        wr.header.frame_id = "base_link"
        wr.wrench.force.x, wr.wrench.force.y, wr.wrench.torque.z = (float(x) for x in fe)
        self._wr.publish(wr)
        self._js.publish(js)
        self.ex.spin_until_idle()
        self.k += 1

    def run(self, n: int, fe: Callable[[int], Any] | Any = (0, 0, 0)) -> None:
        for _ in range(n):
            self.feed(fe=fe(self.k) if callable(fe) else fe)

    def last_status(self) -> dict[str, str]:
        st = self.status[-1].status[0]
        assert st.name == "sequencer"
        return {kv.key: kv.value for kv in st.values}

    def call(self, srv: str) -> Any:
        cli = self.driver.create_client(Trigger, f"/sequencer/{srv}")
        fut = cli.call_async(Trigger.Request())
        self.ex.spin_until_future_complete(fut, timeout_sec=2.0)
        return fut.result()


def _args(params: list[str]) -> list[str]:
    out = ["--ros-args"]
    for p in params:
        out += ["-p", p]
    return out


@pytest.fixture
def rig_factory() -> Iterator[Callable[..., Rig]]:
    made: list[Rig] = []

    def make(params: list[str] | None = None, shuffle_seed: int | None = None) -> Rig:
        ctx = create_context([], shuffle_seed=shuffle_seed)
        seq = Sequencer(context=ctx, cli_args=_args(params or []))
        driver = Node("seq_driver", context=ctx)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(seq)
        ex.add_node(driver)
        r = Rig(ctx, seq, ex, driver)
        r.setup()
        made.append(r)
        return r

    yield make
    for r in made:
        r.ctx.shutdown()


FAST = ["completion_hold:=0.02", "timeout:=0.5", "chatter_hold:=0.05"]


# ----------------------------------------------------------------------------- parameters


def test_defaults_pass_every_check_for_both_controllers(rig_factory: Callable[..., Rig]) -> None:
    for ctrl in ("nac", "accommodation"):
        r = rig_factory([f"controller:={ctrl}"])
        assert r.seq.check.stable and all(x < 0 for x in r.seq.check.t1)
        assert max(r.seq.check.g_tau_diag) < 1.8


def test_each_rejection_names_its_reason(rig_factory: Callable[..., Rig]) -> None:
    r = rig_factory(["controller:=accommodation"])
    A = np.array(r.seq.get_parameter("accommodation_matrix").value)

    def reject(name: str, value: Any) -> str:
        res = r.seq.set_parameters([Parameter(name, value=value)])[0]
        assert not res.successful, (name, value)
        return str(res.reason)

    assert "test 3" in reject("accommodation_matrix", [float(x) for x in -A])
    assert "test 1" in reject("nominal_twist", [0.01, -0.02, 0.0])
    reason = reject("g_v", [126.0, 126.0, 60.0])
    assert "stability limit" in reason and "G_tau[q4,q4]" in reason
    assert "controller" in reject("controller", "impedance")
    assert "expected 9 values" in reject("accommodation_matrix", [1.0, 0.0, 0.0])
    assert "expected 3 values" in reject("g_v", [1.0, 2.0])
    assert "nominal_twist_multiple" in reject("nominal_twist_multiple", 7)
    assert "fixel_friction 0.3 is too large" in reject("fixel_friction", 0.3)
    assert "b_des: expected a double or 3 doubles" in reject("b_des", ["a", "b", "c"])
    # the values stayed; unstable gains go through once allowed
    assert r.seq.get_parameter("g_v").value == [126.0, 126.0, 6.0]
    ok = r.seq.set_parameters([Parameter("allow_unstable_gains", value=True)])[0]
    assert ok.successful
    ok = r.seq.set_parameters([Parameter("g_v", value=[126.0, 126.0, 60.0])])[0]
    assert ok.successful and not r.seq.check.stable
    # NAC: a desired damping that drives the torque-feedback gain over the limit
    r2 = rig_factory(["controller:=nac"])
    res = r2.seq.set_parameters([Parameter("b_des", value=[33.0, 33.0, 30.0])])[0]
    assert not res.successful and "stability limit" in res.reason


def test_startup_rejects_an_invalid_configuration() -> None:
    ctx = create_context([])
    try:
        with pytest.raises(SequencerError, match="test 1"):
            Sequencer(context=ctx, cli_args=_args(["nominal_twist:=[0.01, 0.02, 0.0]"]))
        with pytest.raises(SequencerError, match="stability limit"):
            Sequencer(
                context=ctx,
                cli_args=_args(["controller:=accommodation", "g_v:=[2000.0, 126.0, 6.0]"]),
            )
        with pytest.raises(SchemaError, match="controller"):
            Sequencer(context=ctx, cli_args=_args(["controller:=pid"]))
        with pytest.raises(SequencerError, match="no sequence named"):
            Sequencer(context=ctx, cli_args=_args(["sequence:=nonesuch"]))
    finally:
        ctx.shutdown()


# ----------------------------------------------------------------------------- sequence


def test_hold_align_done_with_accommodation_commands(rig_factory: Callable[..., Rig]) -> None:
    r = rig_factory(["controller:=accommodation", *FAST])
    r.run(500)
    assert all(c.mode == (ServoMode.PD,) * 3 for c in r.cmds[:500])
    np.testing.assert_allclose(r.cmds[10].q_des, Q0)
    r.run(5)
    assert r.last_status()["state"] == "align"
    c = r.cmds[-1]
    assert c.mode == (ServoMode.VELOCITY,) * 3
    J = ARM.jacobian(Q0)
    v0 = np.array(r.seq.get_parameter("nominal_twist").value)
    np.testing.assert_allclose(c.qd_des, np.linalg.solve(J, v0), rtol=1e-9)
    assert c.tau_ff == (0.0, 0.0, 0.0)
    # contact on all three fixels, at rest: completion after completion_hold
    f = np.array([3.0, 2.0, 1.5])
    r.run(30, fe=W0 @ f)
    np.testing.assert_allclose(r.ffs[-1].forces, f, rtol=1e-9)
    st = r.last_status()
    assert st["outcome"] == "converged" and st["state"] == "done"
    assert st["controller"] == "accommodation" and "fixel forces" in st["reason"]
    assert [float(x) for x in st["fixel_forces"].split(",")] == pytest.approx(f, abs=1e-4)
    assert set(st) == {
        "state",
        "step",
        "elapsed",
        "controller",
        "fixel_forces",
        "outcome",
        "reason",
        "safety",
    }
    assert st["safety"] == ""
    assert r.cmds[-1].mode == (ServoMode.PD,) * 3


def test_nac_commands_the_model_velocity_and_impedance_torque(
    rig_factory: Callable[..., Rig],
) -> None:
    r = rig_factory(["controller:=nac", *FAST])
    r.run(502)
    c = r.cmds[-1]
    assert c.mode == (ServoMode.VELOCITY,) * 3
    J = ARM.jacobian(Q0)
    v0 = np.array(r.seq.get_parameter("nominal_twist").value)
    B = np.array(r.seq.get_parameter("b_des").value)
    # at rest: tau_imp = J^T B_des v0, and ω_des moves along H⁻¹ tau_imp
    np.testing.assert_allclose(c.tau_ff, J.T @ (B * v0), rtol=1e-9)
    wd = np.array(c.qd_des)
    assert np.dot(wd, np.linalg.solve(ARM.inertia(Q0), J.T @ (B * v0))) > 0
    # the velocity-loop gain that acts is the sequencer's k_v, sent with the command
    assert list(c.kv) == r.seq.get_parameter("k_v").value


def test_a_reading_at_the_singular_pose_holds_and_is_reported(
    rig_factory: Callable[..., Rig],
) -> None:
    """In an align step under joint-space NAC (eq. 68), a joint state with the arm
    stretched (θ2 = 0, the SCARA's singular pose): the law cannot solve with J there, so
    the tick is answered with the step's PD hold and an ERROR; it had raised out of the
    tick, stalling the graph."""
    r = rig_factory(["controller:=nac", "nac_space:=joint", *FAST])
    diags: list[Any] = []
    r.driver.create_subscription(DiagnosticArray, "/diagnostics", diags.append, 100)
    r.run(502)
    assert r.cmds[-1].mode == (ServoMode.VELOCITY,) * 3
    r.feed(q=np.array([Q0[0], 0.0, Q0[2]]))
    r.feed()
    assert r.cmds[-2].mode == (ServoMode.PD,) * 3  # the hold
    assert r.cmds[-1].mode == (ServoMode.VELOCITY,) * 3  # and on again
    texts = [st.message for a in diags for st in a.status]
    assert any("J is singular" in t and "holding" in t for t in texts), texts


@pytest.mark.parametrize(
    ("fe", "reason"),
    [
        (lambda k: (90.0, 0.0, 0.0) if k > 520 else (0, 0, 0), "force limit"),
        (lambda k: (0.0, 4.0 * (-1) ** k, 0.0) if k > 510 else (0, 0, 0), "chatter"),
        (lambda k: (0.0, 0.0, 0.0), "timeout"),
    ],
)
def test_failures_are_detected_and_reported(
    rig_factory: Callable[..., Rig], fe: Callable[[int], Any], reason: str
) -> None:
    r = rig_factory(["controller:=accommodation", *FAST])
    r.run(1100, fe=fe)
    st = r.last_status()
    assert st["outcome"] == "failed" and reason in st["reason"]
    assert st["state"] == "failed"
    assert r.status[-1].status[0].level in (2, b"\x02")
    assert r.cmds[-1].mode == (ServoMode.PD,) * 3  # holds after a failure


def test_services_start_step_abort(rig_factory: Callable[..., Rig]) -> None:
    r = rig_factory(["autostart:=false", *FAST])
    r.run(20)
    assert r.last_status()["state"] == "idle"
    assert not r.call("step").success
    resp = r.call("start")
    assert resp.success and "next tick" in resp.message
    r.run(3)
    assert r.last_status()["state"] == "hold"
    resp = r.call("step")
    assert resp.success and resp.message == "stepped to align"
    r.run(2)
    assert r.last_status()["state"] == "align" and r.cmds[-1].mode[0] == ServoMode.VELOCITY
    assert r.call("abort").success
    r.run(2)
    st = r.last_status()
    assert st["outcome"] == "aborted" and r.cmds[-1].mode == (ServoMode.PD,) * 3
    assert not r.call("abort").success
    assert r.call("start").success  # a new run after an abort
    r.run(2)
    assert r.last_status()["state"] == "hold" and r.last_status()["outcome"] == ""


def test_pause_holds_the_pose_and_start_resumes_the_step(rig_factory: Callable[..., Rig]) -> None:
    r = rig_factory(["controller:=accommodation", "autostart:=false", *FAST])
    r.run(5)
    assert not r.call("pause").success  # nothing to pause
    assert r.call("start").success
    r.run(505)
    assert r.last_status()["state"] == "align" and r.cmds[-1].mode[0] == ServoMode.VELOCITY
    resp = r.call("pause")
    assert resp.success and "holding" in resp.message
    r.run(2000)  # longer than the align step's timeout: the paused step's clock stands
    st = r.last_status()
    assert st["state"] == "paused" and st["outcome"] == "" and st["step"] == "1"
    assert r.cmds[-1].mode == (ServoMode.PD,) * 3
    elapsed = float(st["elapsed"])
    resp = r.call("start")
    assert resp.success and "resumed in align" in resp.message
    r.run(3)
    st = r.last_status()
    assert st["state"] == "align" and r.cmds[-1].mode == (ServoMode.VELOCITY,) * 3
    assert float(st["elapsed"]) == pytest.approx(elapsed, abs=2e-3)  # not the 2 s paused


def test_status_is_published_on_change_and_at_its_period(rig_factory: Callable[..., Rig]) -> None:
    r = rig_factory(["status_period:=0.05"])
    r.run(300)
    stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in r.status]
    assert stamps[:3] == [0, 50 * DT_NS, 100 * DT_NS]
    assert len(r.cmds) == len(r.ffs) == 300


def test_deterministic_under_shuffled_callbacks(rig_factory: Callable[..., Rig]) -> None:
    traces = []
    rng = np.random.default_rng(5)
    fes = [W0 @ rng.uniform(0, 2, 3) for _ in range(700)]
    for seed in (None, 1, 2):
        r = rig_factory(["controller:=nac"], shuffle_seed=seed)
        r.run(700, fe=lambda k: fes[k])
        traces.append([(c.qd_des, c.tau_ff) for c in r.cmds])
    assert traces[0] == traces[1] == traces[2]


def test_board_file_uses_only_the_seam() -> None:
    tree = ast.parse(inspect.getsource(seq_mod))
    mods = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    assert not any(m and ("inproc" in m or "rclpy" in m or "dds" in m) for m in mods)
