"""Bad inputs to the cooperative graph's boards: a non-finite wrist reading, tip state or
tip wrench is refused, reported by name on /diagnostics, and met with the safe reaction
(zero torque, the segment waiting, the set points held, a zero wrench)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from fg_msgs_py.diagnostic_msgs.msg import DiagnosticArray
from fg_msgs_py.geometry_msgs.msg import WrenchStamped
from fg_msgs_py.std_msgs.msg import Float64MultiArray
from fg_msgs_py.views import JointSetPoint, MobileSensors, MotorTorques, TipState
from fg_nodes.boards._common import view_msg, wrench_msg
from fg_nodes.boards.coop_sequencer import CoopSequencer
from fg_nodes.boards.mobile_plant import MobilePlantNode
from fg_nodes.boards.mobile_servo_board import MobileServoBoard
from fg_nodes.boards.truss_stage import TrussStage
from fg_nodes.core.cooperative import CooperativeSetup
from fg_nodes.runtime import qos_profile_lockstep, time_msg
from fg_nodes.runtime.context import create_context
from fg_nodes.runtime.executors import SingleThreadedExecutor
from fg_nodes.runtime.node import Node
from fg_nodes.runtime.parameters import Parameter

T_NS = 1_000_000
NAN3 = (math.nan, 0.0, 0.0)


class Rig:
    """One board and a fake neighbour that publishes its inputs tick by tick."""

    def __init__(self, board_cls: Any, params: dict[str, Any], namespace: str | None = None):
        self.ctx = create_context([], shuffle_seed=5)
        overrides = [Parameter(k, value=v) for k, v in params.items()]
        kwargs: dict[str, Any] = {"context": self.ctx, "parameter_overrides": overrides}
        if namespace:
            kwargs["namespace"] = namespace
        self.board = board_cls(**kwargs)
        self.src = Node("fake_peer", context=self.ctx)
        self.got: dict[str, list[Any]] = {}
        self.diag: list[Any] = []
        self.src.create_subscription(DiagnosticArray, "/diagnostics", self.diag.append, 10)
        self.ex = SingleThreadedExecutor(context=self.ctx)
        self.ex.add_node(self.board)
        self.ex.add_node(self.src)
        self._pubs: dict[str, Any] = {}

    def listen(self, topic: str, msg_type: type = Float64MultiArray) -> list[Any]:
        out: list[Any] = []
        self.src.create_subscription(msg_type, topic, out.append, qos_profile_lockstep)
        self.got[topic] = out
        return out

    def publish(self, topic: str, msg: Any) -> None:
        if topic not in self._pubs:
            self._pubs[topic] = self.src.create_publisher(type(msg), topic, qos_profile_lockstep)
        self._pubs[topic].publish(msg)

    def errors(self, name: str) -> list[str]:
        return [s.message for a in self.diag for s in a.status if s.name == name and s.level == 2]

    def spin(self) -> None:
        self.ex.spin_until_idle()

    def close(self) -> None:
        self.ctx.shutdown()


def _wrench(k: int, w: tuple[float, float, float]) -> WrenchStamped:
    return wrench_msg(time_msg(k * T_NS), "robot_a/ground", (w[0], w[1], 0.0, 0.0, 0.0, w[2]))


def _servo_run(
    readings: list[list[float]],
    wrenches: list[tuple[float, float, float]],
    params: dict[str, Any] | None = None,
) -> tuple[list[tuple[float, ...]], list[str]]:
    """The mobile servo board's torques over one tick per (sensors, wrist) reading, and its
    ERRORs."""
    rig = Rig(MobileServoBoard, {"wrench_input": True, **(params or {})})
    try:
        torques = rig.listen("/mobile/motor_torques")
        for k, (reading, w) in enumerate(zip(readings, wrenches, strict=True)):
            rig.publish("/mobile/sensors", view_msg(MobileSensors, k * T_NS, reading))
            rig.publish("/mobile/ft_sensor", _wrench(k, w))
            rig.spin()
        return [MotorTorques.from_msg(m).tau for m in torques], rig.errors("mobile_servo_board")
    finally:
        rig.close()


READING = [0.8, -1.5, 0.7, *[0.0] * 15]
WEIGHT = (0.0, -9.8, 0.0)


def test_a_non_finite_wrist_reading_gives_zero_torque() -> None:
    tau, errors = _servo_run([READING] * 3, [WEIGHT, NAN3, WEIGHT])
    assert len(tau) == 3
    assert tau[1] == (0.0, 0.0, 0.0) and all(abs(x) > 0.0 for x in tau[0])
    assert any("non-finite mobile/ft_sensor" in e for e in errors), errors


def _tips(rig: Rig, k: int, bad: bool) -> None:
    su = CooperativeSetup()
    for i, (r, mount) in enumerate(zip(("/robot_a", "/robot_b"), su.mounts(), strict=True)):
        target = su.plan().grip_targets()[i]
        pose = mount.pose_to_robot(*target)
        values = [math.nan if bad and i == 1 else pose[0], pose[1], pose[2], 0.0, 0.0, 0.0]
        rig.publish(f"{r}/mobile/tip_state", view_msg(TipState, k * T_NS, values))


def test_a_non_finite_tip_state_holds_the_segment_and_is_reported() -> None:
    rig = Rig(TrussStage, {})
    try:
        poses = rig.listen("/truss/segment", type(_pose_type()))
        for k, bad in enumerate((False, True, False)):
            _tips(rig, k, bad)
            rig.spin()
        y = [float(m.pose.position.y) for m in poses]
        errors = rig.errors("truss_stage")
    finally:
        rig.close()
    assert len(y) == 3
    assert any("non-finite /robot_b/mobile/tip_state" in e for e in errors), errors
    assert y[2] == y[1]  # the tick with the bad tip did not step the segment


def _pose_type() -> Any:
    from fg_msgs_py.geometry_msgs.msg import PoseStamped

    return PoseStamped()


def test_a_non_finite_wrist_reading_holds_the_plans_set_points() -> None:
    rig = Rig(CoopSequencer, {}, namespace="/robot_a")
    try:
        cmds = rig.listen("/robot_b/mobile/command")
        for k in range(12):
            _tips(rig, k, False)
            bad = k == 10  # a plan tick
            rig.publish("/robot_a/mobile/ft_sensor", _wrench(k, NAN3 if bad else (0.0, -9.8, 0.0)))
            rig.publish("/robot_b/mobile/ft_sensor", _wrench(k, (0.0, -9.8, 0.0)))
            rig.spin()
        q = [JointSetPoint.from_msg(m).q_des for m in cmds]
        errors = rig.errors("coop_sequencer")
    finally:
        rig.close()
    assert len(q) == 12 and all(np.isfinite(x).all() for x in q)
    assert q[10] == q[9]
    assert any("set points held" in e and "non-finite" in e for e in errors), errors


def _plant_run(second: tuple[float, float, float]) -> tuple[list[Any], list[str]]:
    rig = Rig(MobilePlantNode, {"tip_wrench_input": True, "base_amplitude": 0.0})
    try:
        states = rig.listen("/mobile/tip_state")
        rig.spin()  # tick 0: the initial outputs
        for k, w in enumerate(((0.0, -50.0, 0.0), second)):
            rig.publish("/mobile/motor_torques", view_msg(MotorTorques, k * T_NS, [0.0] * 3))
            rig.publish("/mobile/tip_wrench", _wrench(k, w))
            rig.spin()
        return [TipState.from_msg(m) for m in states], rig.errors("mobile_plant")
    finally:
        rig.close()


def test_a_non_finite_tip_wrench_is_applied_as_zero() -> None:
    bad, errors = _plant_run(NAN3)
    zero, none = _plant_run((0.0, 0.0, 0.0))
    assert len(bad) == 3 and bad == zero and none == []
    assert any("non-finite mobile/tip_wrench" in e for e in errors), errors


def test_a_wrist_reading_that_overflows_the_law_gives_zero_torque_and_a_fresh_law() -> None:
    """A finite reading so large that DDC's prediction overflows: zero torque that tick (not
    NaN), the law's memory cleared, so the next good tick's torque is finite again."""
    tau, errors = _servo_run([READING] * 3, [WEIGHT, (1e308, -1e308, 1e308), WEIGHT])
    assert len(tau) == 3 and tau[1] == (0.0, 0.0, 0.0)
    assert all(math.isfinite(x) and x != 0.0 for x in (*tau[0], *tau[2]))
    assert any("non-finite torque" in e and "memory cleared" in e for e in errors), errors


def _plant_torques(tau: tuple[float, float, float]) -> tuple[list[Any], list[Any]]:
    """The plant's tip states over two ticks under ``tau``, and its /diagnostics."""
    rig = Rig(MobilePlantNode, {"tip_wrench_input": True, "base_amplitude": 0.0})
    try:
        states = rig.listen("/mobile/tip_state")
        rig.spin()
        for k in range(2):
            rig.publish("/mobile/motor_torques", view_msg(MotorTorques, k * T_NS, list(tau)))
            rig.publish("/mobile/tip_wrench", _wrench(k, (0.0, 0.0, 0.0)))
            rig.spin()
        return [TipState.from_msg(m) for m in states], [s for a in rig.diag for s in a.status]
    finally:
        rig.close()


def test_the_plants_actuators_saturate_at_their_limit() -> None:
    """A torque far past the actuators' torque_limit (10 kN·m by default) moves the arm as
    the limit does, and is reported as WARN; beyond that, a state never goes non-finite."""
    huge, diag = _plant_torques((1e300, -1e300, 1e300))
    at_limit, _ = _plant_torques((1e4, -1e4, 1e4))
    assert huge == at_limit and len(huge) == 3
    assert all(math.isfinite(x) for s in huge for x in (*s.pose, *s.velocity))
    assert any(s.level == 1 and "actuator limit on joint(s) 1 2 3" in s.message for s in diag)


def test_a_period_the_plant_cannot_integrate_is_stepped_under_zero_inputs() -> None:
    """A tip wrench so large that the period's state is not finite: the period is stepped
    under zero torque and wrench instead, as an ERROR, and the state stays finite."""
    bad, errors = _plant_run((1e300, -1e300, 1e300))
    zero, _ = _plant_run((0.0, 0.0, 0.0))
    assert len(bad) == 3 and all(math.isfinite(x) for s in bad for x in (*s.pose, *s.velocity))
    assert bad[2] == zero[2]
    assert any("non-finite state; stepped under zero torque and wrench" in e for e in errors)


def test_a_reading_at_a_singular_pose_gives_the_hybrid_servo_zero_torque() -> None:
    """The hybrid law solves with the tip's Jacobian; at a reading with the arm stretched
    along x (no joint moves the tip along x: J has a zero row) it cannot: zero torque that
    tick, reported; it raised out of the tick before, and the graph stalled."""
    straight = [0.0] * 18
    tau, errors = _servo_run(
        [READING, straight, READING], [WEIGHT] * 3, {"force_axes": [0.0, 1.0, 0.0]}
    )
    assert len(tau) == 3 and tau[1] == (0.0, 0.0, 0.0)
    assert all(math.isfinite(x) and x != 0.0 for x in (*tau[0], *tau[2]))
    assert any("the law cannot be computed at this reading" in e for e in errors), errors
