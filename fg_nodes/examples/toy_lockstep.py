"""A toy lock-step pair: a 1-DOF mass (``toy_plant``) and a PD controller (``toy_controller``).

The plant integrates m x'' = f - c x' at ``base_period`` and publishes its
state as ``sensor_msgs/JointState`` stamped t_k; the controller runs every
``period_ticks`` plant ticks and publishes ``geometry_msgs/WrenchStamped``
(force.x = f) stamped with its tick. The plant moves from t_k to t_{k+1} with
the force of the controller's latest tick at or before k (a one-tick lag).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from fg_msgs_py.geometry_msgs.msg import WrenchStamped
from fg_msgs_py.sensor_msgs.msg import JointState
from fg_nodes.runtime import Node, qos_profile_lockstep, time_msg
from fg_nodes.runtime.entry import run_node
from fg_nodes.runtime.lockstep import LockStep, TickInput


class ToyPlant(Node):
    """A damped mass driven by the controller's force (units: kg, N·s/m, m, s)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("toy_plant", **kwargs)
        self.declare_parameter("mass", 2.0)
        self.declare_parameter("damping", 0.5)
        self.declare_parameter("base_period", 0.001)
        self.declare_parameter("controller_period_ticks", 5)
        self.declare_parameter("ticks", 200)
        self.x, self.v = 0.0, 0.0
        self._pub = self.create_publisher(JointState, "toy/state", qos_profile_lockstep)
        period_ns = int(round(float(self.get_parameter("base_period").value) * 1e9))
        self._dt = period_ns / 1e9
        self._ticks = int(self.get_parameter("ticks").value)
        self.done = False
        self.sync = LockStep(
            self,
            base_period_ns=period_ns,
            inputs=[
                TickInput(
                    "force",
                    "toy/force",
                    WrenchStamped,
                    lag=1,
                    source_period=int(self.get_parameter("controller_period_ticks").value),
                )
            ],
            on_tick=self._tick,
        )

    def _tick(self, k: int, t_ns: int, inputs: Mapping[str, Any]) -> None:
        if k > 0:
            f = inputs["force"].wrench.force.x if inputs["force"] is not None else 0.0
            m = float(self.get_parameter("mass").value)
            c = float(self.get_parameter("damping").value)
            self.v += self._dt * (f - c * self.v) / m
            self.x += self._dt * self.v
        msg = JointState(name=["x"], position=[self.x], velocity=[self.v])
        msg.header.stamp = time_msg(t_ns)
        self._pub.publish(msg)
        if k >= self._ticks:
            self.sync.stop()
            self.done = True


class ToyController(Node):
    """PD control of the toy mass to ``setpoint`` (m) with gains ``kp`` (N/m), ``kd`` (N·s/m)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("toy_controller", **kwargs)
        self.declare_parameter("kp", 40.0)
        self.declare_parameter("kd", 6.0)
        self.declare_parameter("setpoint", 0.1)
        self.declare_parameter("base_period", 0.001)
        self.declare_parameter("period_ticks", 5)
        self._pub = self.create_publisher(WrenchStamped, "toy/force", qos_profile_lockstep)
        self.sync = LockStep(
            self,
            base_period_ns=int(round(float(self.get_parameter("base_period").value) * 1e9)),
            period=int(self.get_parameter("period_ticks").value),
            inputs=[TickInput("state", "toy/state", JointState)],
            on_tick=self._tick,
        )

    def _tick(self, k: int, t_ns: int, inputs: Mapping[str, Any]) -> None:
        st = inputs["state"]
        kp = float(self.get_parameter("kp").value)
        kd = float(self.get_parameter("kd").value)
        sp = float(self.get_parameter("setpoint").value)
        out = WrenchStamped()
        out.header.stamp = time_msg(t_ns)
        out.wrench.force.x = kp * (sp - st.position[0]) - kd * st.velocity[0]
        self._pub.publish(out)


def main_plant(args: list[str] | None = None) -> int:
    """Run the toy plant alone (it waits for a toy_controller)."""
    return run_node(ToyPlant, args)


def main_controller(args: list[str] | None = None) -> int:
    """Run the toy controller alone."""
    return run_node(ToyController, args)
