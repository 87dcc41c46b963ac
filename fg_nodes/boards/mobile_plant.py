"""The ``mobile_plant`` node: the mobile field robot on its oscillating ground; owns sim time.

Wraps :class:`fg_nodes.core.mobile.MobilePlant`: the planar 3-DOF arm of the mobile robot
paper on a vehicle with compliant suspension (the robot file, ``robot``, default
``configs/mobile/robot.yaml``), the ground turning about the vehicle's rest point as
``base_amplitude`` sin(2π ``base_frequency`` t), brought in over ``base_ramp`` s, and the
vehicle sensor (``sensor_noise``, ``sensor_resolution``, ``sensor_seed``).

Lock-step (docs/graph.md): self-clocked, one lag-1 input ``mobile/motor_torques``
(``MotorTorques`` view, θ1–θ3). Tick 0 publishes the initial outputs; tick k ≥ 1 steps
the plant by one period under the torques stamped t_{k−1} (zero before the servo
board's first tick) and publishes, stamped t_k (the topics are relative: in a
namespace, ``/robot_a/mobile/...``):

- ``/clock`` (unless ``publish_clock`` is false: a second plant in the graph);
- ``/mobile/sensors`` (``MobileSensors`` view): the joints' angles, velocities and
  accelerations and the vehicle sensor's (x_v, y_v, θ_v) with its derivatives, what
  the servo board reads;
- ``/mobile/joint_states`` (θ1–θ3: rad, rad/s, and the applied torque, N·m);
- ``/mobile/vehicle`` (sensor_msgs/JointState ``x_v y_v theta_v``: the vehicle's true
  pose and velocity, m, rad);
- ``/mobile/imu`` (sensor_msgs/Imu, frame ``vehicle``: the vehicle sensor's attitude,
  angular rate and linear acceleration);
- ``/mobile/tip`` (geometry_msgs/PoseStamped, frame ``vehicle``: the tip's x, y);
- ``/mobile/zmp`` (geometry_msgs/PoseStamped, frame ``world``): position.x the
  zero-moment point's x on the ground line (NaN when the vehicle would leave the
  ground), position.y and position.z the footprint's ends (the tires' least and
  greatest x), m.

With ``tip_wrench_input`` the plant also reads ``mobile/tip_wrench``
(geometry_msgs/WrenchStamped: F_x, F_y, M_z on the tip in the robot's frame, lag 1, held
over the period as the torques are; what the tip holds, the truss stage's grasp) and
publishes ``mobile/tip_state`` (``TipState`` view: the tip's x, y, φ and their rates in
the robot's frame). A non-finite wrench is applied as zero, logged and reported.

``max_ticks`` > 0 stops the simulation after that tick (``done`` turns true). In
``wallclock`` timing a timer steps the plant with the latest torques. Every parameter
but ``max_ticks`` is read-only. A torque message with a non-finite value is applied as
zero torque, logged and reported as ERROR on ``/diagnostics``; one beyond the actuators'
``torque_limit`` is applied at the limit (they saturate), reported as WARN. Once the servo board
(``peer_nodes``) has left the graph the plant applies zero torque and steps at real time.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from fg_msgs_py.geometry_msgs.msg import PoseStamped, WrenchStamped
from fg_msgs_py.rosgraph_msgs.msg import Clock as ClockMsg
from fg_msgs_py.sensor_msgs.msg import Imu, JointState
from fg_msgs_py.std_msgs.msg import Float64MultiArray
from fg_msgs_py.views import MobileSensors, MotorTorques, TipState
from fg_nodes.boards._common import (
    ERROR,
    Diagnostics,
    StartGate,
    input_torques,
    make_lockstep,
    pose_msg,
    quat_z,
    view_msg,
    view_stamp,
    watch_board,
)
from fg_nodes.core.mobile import DivergedError, MobilePlant
from fg_nodes.params import ParamsError, declare_params
from fg_nodes.params.mobile_plant import MobilePlantParams
from fg_nodes.runtime import Node, qos_profile_lockstep, time_msg
from fg_nodes.runtime.entry import run_node
from fg_nodes.runtime.lockstep import TickInput

__all__ = ["JOINT_NAMES", "VEHICLE_NAMES", "MobilePlantError", "MobilePlantNode", "main"]

#: the mobile arm's joints
JOINT_NAMES = ["theta1", "theta2", "theta3"]
#: the vehicle's coordinates at its centre of gravity
VEHICLE_NAMES = ["x_v", "y_v", "theta_v"]


class MobilePlantError(ValueError):
    """The mobile plant cannot start with its parameters (names the parameter)."""


class MobilePlantNode(Node):
    """The ``mobile_plant`` board: steps the mobile robot once per tick.

    Attributes for tests and tools: ``plant`` (the core :class:`MobilePlant`), ``sync``
    (its LockStep), ``done`` (max_ticks reached), ``diagnostics``.
    """

    def __init__(self, **kwargs: Any) -> None:
        """Declare the parameters, build the plant (raising MobilePlantError on bad ones)."""
        super().__init__("mobile_plant", **kwargs)
        try:
            self._current = declare_params(self, MobilePlantParams, apply=self._apply_params)
        except ParamsError as exc:
            raise MobilePlantError(str(exc)) from exc
        p = self._current()
        self.plant = MobilePlant(
            p.arm(),
            p.ground(),
            p.initial_joint_angles,
            control_period=p.tick_period,
            substeps=p.substeps,
            sensor=p.sensor(),
        )
        self._period_ns = int(round(p.tick_period * 1e9))
        self._max_ticks = p.max_ticks
        self._torque_limit = tuple(p.torque_limit)
        self.done = False
        self._tau = (0.0, 0.0, 0.0)
        q = qos_profile_lockstep
        self._pub_clock = self.create_publisher(ClockMsg, "/clock", q) if p.publish_clock else None
        self._wrench = (0.0, 0.0, 0.0)
        self._torque_topic = self.get_namespace().rstrip("/") + "/mobile/motor_torques"
        self._pub_tip_state = (
            self.create_publisher(Float64MultiArray, "mobile/tip_state", q)
            if p.tip_wrench_input
            else None
        )
        self._pub_sensors = self.create_publisher(Float64MultiArray, "mobile/sensors", q)
        self._pub_js = self.create_publisher(JointState, "mobile/joint_states", q)
        self._pub_vehicle = self.create_publisher(JointState, "mobile/vehicle", q)
        self._pub_imu = self.create_publisher(Imu, "mobile/imu", q)
        self._pub_tip = self.create_publisher(PoseStamped, "mobile/tip", q)
        self._pub_zmp = self.create_publisher(PoseStamped, "mobile/zmp", q)
        self.diagnostics = Diagnostics(self)
        values = p.values()
        inputs = [
            TickInput(
                "torques",
                "mobile/motor_torques",
                Float64MultiArray,
                lag=1,
                stamp=view_stamp(MotorTorques),
            )
        ]
        if p.tip_wrench_input:
            inputs.append(TickInput("wrench", "mobile/tip_wrench", WrenchStamped, lag=1))
        self.sync = make_lockstep(self, values, inputs, self._tick, autostart=False)
        self.peer_fault = ""
        self.watchdog, self.peers = watch_board(
            self,
            self.sync,
            self.diagnostics,
            values,
            lambda: (
                self.start_gate.waiting_for()
                or f"/mobile/motor_torques of tick {self.sync.next_tick - 1}"
            ),
            self._on_peer_lost,
        )
        self.start_gate = StartGate(self, self.sync, values["start_after"])

    def _on_peer_lost(self, peer: str) -> None:
        if not self.peer_fault:
            self.peer_fault = f"node {peer} left the graph; zero joint torque"
        for name in [i.name for i in self.sync.inputs]:
            self.sync.release(name, free_run=True)

    @property
    def params(self) -> MobilePlantParams:
        """The parameters in force."""
        return self._current()

    def _apply_params(self, p: MobilePlantParams, names: frozenset[str]) -> None:
        self._max_ticks = p.max_ticks

    # ------------------------------------------------------------------ tick
    def _tick(self, k: int, t_ns: int, inputs: Mapping[str, Any]) -> None:
        t_ns = k * self._period_ns
        if k > 0:
            msg = None if self.peer_fault else inputs["torques"]
            self._tau = input_torques(
                self, self.diagnostics, msg, self._torque_topic, t_ns, self._torque_limit
            )
            if self._pub_tip_state is not None:
                self._wrench = self._input_wrench(inputs.get("wrench"), t_ns)
            self._step(t_ns)
        if self.peer_fault:
            self._tau = (0.0, 0.0, 0.0)
            self.diagnostics.report(ERROR, self.peer_fault, t_ns)
        self._publish(t_ns)
        if self._max_ticks and k >= self._max_ticks:
            self.sync.stop()
            self.watchdog.timer.cancel()
            self.peers.cancel()
            self.done = True

    def _step(self, t_ns: int) -> None:
        """One period under the tick's torques (and tip wrench); one the integration cannot
        carry (a non-finite state) is stepped under zero torque and wrench instead, ERROR."""
        wrench = self._wrench if self._pub_tip_state is not None else None
        try:
            self.plant.step(self._tau, wrench)
        except DivergedError as exc:
            reason = f"{exc}; stepped under zero torque and wrench"
            self.get_logger().error(f"t = {t_ns / 1e9:.3f} s: {reason}")
            self.diagnostics.report(ERROR, reason, t_ns)
            self._tau = (0.0, 0.0, 0.0)
            self._wrench = (0.0, 0.0, 0.0)
            self.plant.step(self._tau, None if wrench is None else self._wrench)

    def _input_wrench(self, msg: Any, t_ns: int) -> tuple[float, float, float]:
        """The held object's wrench on the tip (F_x, F_y, M_z); zero before the first one
        and, with an ERROR, for a non-finite one."""
        if msg is None:
            return (0.0, 0.0, 0.0)
        w = (float(msg.wrench.force.x), float(msg.wrench.force.y), float(msg.wrench.torque.z))
        if not all(math.isfinite(x) for x in w):
            reason = f"non-finite mobile/tip_wrench {list(w)}; zero wrench"
            self.get_logger().error(f"t = {t_ns / 1e9:.3f} s: {reason}")
            self.diagnostics.report(ERROR, reason, t_ns)
            return (0.0, 0.0, 0.0)
        return w

    def _publish(self, t_ns: int) -> None:
        plant = self.plant
        stamp = time_msg(t_ns)
        if self._pub_clock is not None:
            self._pub_clock.publish(ClockMsg(clock=stamp))
        if self._pub_tip_state is not None:
            s = plant.tip_state()
            self._pub_tip_state.publish(view_msg(TipState, t_ns, [float(x) for x in s]))
        imu = plant.measure()
        q, v, a = plant.q, plant.v, plant.a
        self._pub_sensors.publish(view_msg(MobileSensors, t_ns, [*q[3:], *v[3:], *a[3:], *imu]))
        js = JointState(
            name=JOINT_NAMES,
            position=q[3:].tolist(),
            velocity=v[3:].tolist(),
            effort=list(self._tau),
        )
        js.header.stamp = stamp
        self._pub_js.publish(js)
        veh = JointState(name=VEHICLE_NAMES, position=q[:3].tolist(), velocity=v[:3].tolist())
        veh.header.stamp = stamp
        self._pub_vehicle.publish(veh)
        m = Imu()
        m.header.stamp = stamp
        m.header.frame_id = "vehicle"
        o = m.orientation
        o.x, o.y, o.z, o.w = quat_z(float(imu[2]))
        m.angular_velocity.z = float(imu[5])
        m.linear_acceleration.x = float(imu[6])
        m.linear_acceleration.y = float(imu[7])
        self._pub_imu.publish(m)
        tip = plant.tip()
        self._pub_tip.publish(pose_msg(stamp, "vehicle", tip[0], tip[1]))
        lo, hi = plant.footprint()
        self._pub_zmp.publish(pose_msg(stamp, "world", plant.zmp(), lo, hi))


def main(args: list[str] | None = None) -> int:
    """Run the mobile plant (``ros2 run fg_nodes mobile_plant``)."""
    return run_node(MobilePlantNode, args)
