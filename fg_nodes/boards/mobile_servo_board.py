"""The ``mobile_servo_board`` node: the mobile field robot's joint servo, with or without
dynamic disturbance compensation (DDC).

Runs :class:`fg_nodes.core.mobile.DDCController`: a PID on the joint errors through the
arm's model (computed torque, gains ``kp``, ``kd``, ``ki`` in s⁻², s⁻¹, s⁻³: the mobile
robot paper's Table 1) with gravity compensation. With ``ddc`` true the vehicle's
measured motion enters the same inverse dynamics, which adds the feed-forward
F_v d̈ + f_v ḋ of the augmented model and gravity at the measured attitude (eq. 9–16);
with ``ddc`` false the vehicle is taken at rest in its static attitude. ``ddc`` and the
gains may be changed while running. The model is built from the robot file (``robot``,
default ``configs/mobile/robot.yaml``, the file the mobile plant simulates).

Lock-step (docs/graph.md): ``mobile/sensors`` (``MobileSensors`` view, lag 0), with
``wrench_input`` ``mobile/ft_sensor`` (geometry_msgs/WrenchStamped, lag 0: the wrist's
reading, whose wrench the torques carry, the Jᵀ F of eq. 9) and, with
``command_input``, ``mobile/command`` (``JointSetPoint`` view, lag 1); the topics are
relative, so a namespace moves them. At tick k the
board reads the sensors of t_k and the command of t_{k−1}: a command carries the set
point and the law (gains and DDC on or off) of the sequencer, whose tip-over guard
predicts the motion under that law; before the first command, or always without
``command_input``, the board holds ``set_point`` with its own ``kp``, ``kd``, ``ki`` and
``ddc``. It publishes, stamped t_k,
``/mobile/motor_torques`` (``MotorTorques`` view, θ1–θ3, N·m, clipped at
``torque_limit``) and ``/mobile/tip_desired`` (geometry_msgs/PoseStamped, frame
``vehicle``: the set point's tip).

Hybrid control: ``force_axes`` (x, y, φ of the robot's frame, 1 each under force control)
makes the servo :class:`fg_nodes.core.cooperative.HybridController`: along those
directions the hand applies ``force_setpoint`` to what it holds, with the per-joint gains
``force_kp`` and ``force_ki`` (Table 1's force control gains); the set point and the
gains may be changed while it runs, the directions only at start-up.

Safety: a malformed or non-finite sensor reading or set point, or one the law cannot
compute with (a non-finite torque, a singular pose), gives zero torque for that tick, an
ERROR on ``/diagnostics`` naming the reason and a log line (after the law's failure its
memory is cleared); a clipped torque is reported as WARN. A node of ``peer_nodes`` that
leaves the graph puts the board at zero torque for good.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from fg_msgs_py.geometry_msgs.msg import PoseStamped, WrenchStamped
from fg_msgs_py.std_msgs.msg import Float64MultiArray
from fg_msgs_py.views import JointSetPoint, MobileSensors, MotorTorques, ViewError
from fg_nodes.boards._common import (
    ERROR,
    OK,
    WARN,
    Diagnostics,
    make_lockstep,
    pose_msg,
    view_msg,
    view_stamp,
    watch_board,
)
from fg_nodes.boards.mobile_plant import JOINT_NAMES
from fg_nodes.core.cooperative import HybridController
from fg_nodes.params import ParamsError, declare_params
from fg_nodes.params.mobile_servo_board import MobileServoBoardParams
from fg_nodes.runtime import Node, qos_profile_lockstep, time_msg
from fg_nodes.runtime.entry import run_node
from fg_nodes.runtime.lockstep import TickInput

__all__ = ["MobileServoBoard", "MobileServoBoardError", "main"]


class MobileServoBoardError(ValueError):
    """The mobile servo board cannot start with its parameters (names the parameter)."""


def _law(p: MobileServoBoardParams) -> tuple[Any, Any, Any, bool]:
    """The board's own law: (kp, kd, ki, ddc)."""
    return (
        np.array(p.kp, dtype=np.float64),
        np.array(p.kd, dtype=np.float64),
        np.array(p.ki, dtype=np.float64),
        bool(p.ddc),
    )


class MobileServoBoard(Node):
    """The mobile arm's servo board (N·m, rad, s).

    Attributes for tests and tools: ``controller`` (the core :class:`DDCController`),
    ``sync`` (its LockStep), ``diagnostics``.
    """

    def __init__(self, **kwargs: Any) -> None:
        """Declare the parameters and inputs; raises MobileServoBoardError for bad ones."""
        super().__init__("mobile_servo_board", **kwargs)
        try:
            self._current = declare_params(self, MobileServoBoardParams, apply=self._apply_params)
        except ParamsError as exc:
            raise MobileServoBoardError(str(exc)) from exc
        p = self._current()
        self._arm = p.arm()
        self.controller = c = p.controller(self._arm)
        # the attitude the controller takes without DDC: the vehicle's static rest under
        # the arm at its set point
        c.rest_attitude = float(self._arm.rest_pose(c.theta_d)[2])
        self._dt = p.period
        #: the set point whose tip was last computed, and that tip (vehicle frame, m)
        self._tip_of: tuple[tuple[float, ...], Any] = ((), None)
        self._set_point = tuple(p.set_point)
        self._own_law = _law(p)
        self._limit = np.array(p.torque_limit, dtype=np.float64)
        self.peer_fault = ""
        q = qos_profile_lockstep
        self._pub_tau = self.create_publisher(Float64MultiArray, "mobile/motor_torques", q)
        self._pub_tip = self.create_publisher(PoseStamped, "mobile/tip_desired", q)
        self.diagnostics = Diagnostics(self)
        inputs = [
            TickInput(
                "sensors",
                "mobile/sensors",
                Float64MultiArray,
                lag=0,
                stamp=view_stamp(MobileSensors),
            )
        ]
        if p.wrench_input:
            inputs.append(TickInput("wrench", "mobile/ft_sensor", WrenchStamped, lag=0))
        if p.command_input:
            inputs.append(
                TickInput(
                    "command",
                    "mobile/command",
                    Float64MultiArray,
                    lag=1,
                    stamp=view_stamp(JointSetPoint),
                )
            )
        names = ", ".join(i.topic for i in inputs)
        values = p.values()
        self.sync = make_lockstep(self, values, inputs, self._tick, autostart=False)
        self.watchdog, self.peers = watch_board(
            self,
            self.sync,
            self.diagnostics,
            values,
            lambda: f"{names} for tick {self.sync.next_tick}",
            self._on_peer_lost,
        )
        self.sync.start()

    def _on_peer_lost(self, peer: str) -> None:
        if not self.peer_fault:
            self.peer_fault = f"node {peer} left the graph"
        if "command" in {i.name for i in self.sync.inputs}:
            self.sync.release("command")

    @property
    def params(self) -> MobileServoBoardParams:
        """The parameters in force (every set is validated and applied whole)."""
        return self._current()

    def _apply_params(self, p: MobileServoBoardParams, names: frozenset[str]) -> None:
        if hasattr(self, "controller"):
            hybrid = isinstance(self.controller, HybridController)
            if p.hybrid != hybrid:
                raise ValueError(
                    "force_axes: a board started under "
                    + ("hybrid" if hybrid else "position")
                    + " control keeps it (set force_axes at start-up)"
                )
            if isinstance(self.controller, HybridController):
                p.apply_force_law(self.controller)
        self._own_law = _law(p)
        self._limit = np.array(p.torque_limit, dtype=np.float64)
        self._set_point = tuple(p.set_point)

    # ------------------------------------------------------------------ tick
    def _tick(self, k: int, t_ns: int, inputs: Mapping[str, Any]) -> None:
        msg = inputs["sensors"]
        if msg is None:  # wallclock, before the plant's first output
            return
        try:
            s = MobileSensors.from_msg(msg)
        except ViewError as exc:
            self._fault(t_ns, f"malformed /mobile/sensors: {exc}")
            return
        values = (*s.theta, *s.omega, *s.alpha, *s.pose, *s.velocity, *s.acceleration)
        if not all(math.isfinite(x) for x in values):
            self._fault(t_ns, f"non-finite /mobile/sensors reading {list(values)}")
            return
        if self.peer_fault:
            self.diagnostics.report(ERROR, f"{self.peer_fault}; zero torque", t_ns)
            self._publish(t_ns, (0.0, 0.0, 0.0))
            return
        wrench = None
        if "wrench" in inputs:
            wrench = self._wrench(inputs["wrench"], t_ns)
            if wrench is None:
                return
        law = self._command(inputs.get("command"), t_ns)
        if law is None:
            return
        c = self.controller
        if isinstance(law, JointSetPoint):
            c.theta_d = np.array(law.q_des, dtype=np.float64)
            c.kp = np.array(law.kp, dtype=np.float64)
            c.kd = np.array(law.kd, dtype=np.float64)
            c.ki = np.array(law.ki, dtype=np.float64)
            c.ddc = bool(law.ddc)
        else:
            c.theta_d = np.array(self._set_point, dtype=np.float64)
            c.kp, c.kd, c.ki, c.ddc = self._own_law
        theta, omega, alpha, d, dd, ddd = (
            np.array(x, dtype=np.float64)
            for x in (s.theta, s.omega, s.alpha, s.pose, s.velocity, s.acceleration)
        )
        try:
            with np.errstate(over="ignore", invalid="ignore"):  # a non-finite result is refused
                tau = c.torque(self._dt, theta, omega, alpha, d, dd, ddd, wrench)
        except (ValueError, ArithmeticError) as exc:  # e.g. a singular pose (hybrid law)
            c.forget()
            self._fault(t_ns, f"the law cannot be computed at this reading ({exc}); memory cleared")
            return
        if not np.all(np.isfinite(tau)):
            c.forget()
            self._fault(t_ns, f"the law gave the non-finite torque {tau.tolist()}; memory cleared")
            return
        clipped = np.abs(tau) > self._limit
        if clipped.any():
            tau = np.clip(tau, -self._limit, self._limit)
            which = " ".join(n for n, c_ in zip(JOINT_NAMES, clipped, strict=True) if c_)
            self.diagnostics.report(WARN, f"torque limit on {which}", t_ns)
        elif self.diagnostics.level != OK:
            self.diagnostics.report(OK, "running", t_ns)
        self._publish(t_ns, (float(tau[0]), float(tau[1]), float(tau[2])))

    def _wrench(self, msg: Any, t_ns: int) -> Any:
        """The wrist's reading (F_x, F_y, M_z) as an array; None: a missing or non-finite
        one (zero torque published)."""
        if msg is None:
            self._fault(t_ns, "no mobile/ft_sensor reading for the tick")
            return None
        f, m = msg.wrench.force, msg.wrench.torque
        w = (float(f.x), float(f.y), float(m.z))
        if not all(math.isfinite(x) for x in w):
            self._fault(t_ns, f"non-finite mobile/ft_sensor reading {list(w)}")
            return None
        return np.array(w, dtype=np.float64)

    def _command(self, msg: Any, t_ns: int) -> JointSetPoint | bool | None:
        """The command of the tick; True: hold ``set_point`` by the board's own law; None:
        a bad command (zero torque published)."""
        if msg is None:
            return True
        try:
            cmd = JointSetPoint.from_msg(msg)
        except ViewError as exc:
            self._fault(t_ns, f"malformed /mobile/command: {exc}")
            return None
        values = (*cmd.q_des, *cmd.kp, *cmd.kd, *cmd.ki)
        if not all(math.isfinite(x) for x in values):
            self._fault(
                t_ns,
                f"non-finite /mobile/command: q_des {list(cmd.q_des)} rad, kp {list(cmd.kp)},"
                f" kd {list(cmd.kd)}, ki {list(cmd.ki)}",
            )
            return None
        if min(*cmd.kp, *cmd.kd, *cmd.ki) < 0.0 or cmd.ddc not in (0, 1):
            self._fault(
                t_ns,
                f"/mobile/command: negative gain or ddc {cmd.ddc} not 0/1 (kp {list(cmd.kp)},"
                f" kd {list(cmd.kd)}, ki {list(cmd.ki)})",
            )
            return None
        return cmd

    def _fault(self, t_ns: int, reason: str) -> None:
        self.get_logger().error(f"t = {t_ns / 1e9:.3f} s: {reason}; zero torque")
        self.diagnostics.report(ERROR, reason, t_ns)
        self._publish(t_ns, (0.0, 0.0, 0.0))

    def _publish(self, t_ns: int, tau: tuple[float, float, float]) -> None:
        self._pub_tau.publish(view_msg(MotorTorques, t_ns, tau))
        set_point = tuple(float(x) for x in self.controller.theta_d)
        if set_point != self._tip_of[0]:  # the tip's kinematics only when the set point moves
            self._tip_of = (set_point, self._arm.tip_in_vehicle(self.controller.theta_d))
        tip = self._tip_of[1]
        self._pub_tip.publish(pose_msg(time_msg(t_ns), "vehicle", tip[0], tip[1]))


def main(args: list[str] | None = None) -> int:
    """Run the mobile servo board (``ros2 run fg_nodes mobile_servo_board``)."""
    return run_node(MobileServoBoard, args)
