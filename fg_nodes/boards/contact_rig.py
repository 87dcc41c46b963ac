"""The ``contact_rig`` node: a held object put in each contact state, read by its sensor.

Wraps :class:`fg_nodes.core.contact_state.PegAtSite`, the quasi-static contact model of a
rectangular object at a similarly shaped insertion site (penalty contacts with sliding
Coulomb friction), and the six poses of :func:`~fg_nodes.core.contact_state.state_poses`.
The object is put in each state of ``states`` in turn for ``samples`` ticks; each tick's
force/torque reading has white noise of ``noise`` × the sensor's limits (``force_limit``,
``moment_limit``; seeded by ``seed``).

With ``motion`` ``insert`` the object starts at ``start`` and moves instead by the twist
commanded on ``/contact/command`` (geometry_msgs/TwistStamped: linear.x, linear.y,
angular.z) through the compliant wrist (``compliance``;
:func:`fg_nodes.core.insertion.wrist_step`), until ``max_ticks``; the true state is the
contacts' (:func:`fg_nodes.core.insertion.true_state`).

Lock-step (docs/graph.md): self-clocked, one lag-1 input: ``/contact/state`` (the
estimator's answer to the last reading: the rig paces itself on it), or in ``insert``
``/contact/command`` (the twist of tick k − 1 moves the object from t_{k−1} to t_k). At
tick k it publishes, stamped t_k: ``/clock``; ``/contact/wrench`` (geometry_msgs/WrenchStamped,
frame ``world``: the noisy force and moment the hand applies, moment about the sensor);
``/contact/object_pose`` (geometry_msgs/PoseStamped: the middle of the object's bottom
face and its angle); ``/contact/true_state`` (``ContactState`` view: the state the rig
put the object in, confidence 1, the true contact points). After the last state's last
sample (``insert``: at ``max_ticks``) it stops (``done``).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from fg_msgs_py.geometry_msgs.msg import PoseStamped, TwistStamped, WrenchStamped
from fg_msgs_py.rosgraph_msgs.msg import Clock as ClockMsg
from fg_msgs_py.std_msgs.msg import Float64MultiArray
from fg_msgs_py.views import ContactState
from fg_nodes.boards._common import (
    Diagnostics,
    StartGate,
    contact_state_msg,
    make_lockstep,
    pose_msg,
    view_stamp,
    watch_board,
    wrench_msg,
)
from fg_nodes.core.insertion import true_state, wrist_step
from fg_nodes.params import ParamsError, declare_params
from fg_nodes.params.contact_rig import ContactRigParams
from fg_nodes.runtime import Node, qos_profile_lockstep, time_msg
from fg_nodes.runtime.entry import run_node
from fg_nodes.runtime.lockstep import TickInput

__all__ = ["ContactRig", "ContactRigError", "main"]


class ContactRigError(ValueError):
    """The contact rig cannot start with its parameters (names the parameter)."""


class ContactRig(Node):
    """The contact rig (m, N, N·m, rad). ``done`` turns true after the last reading."""

    def __init__(self, **kwargs: Any) -> None:
        """Declare the parameters, place the poses; raises ContactRigError for bad ones."""
        super().__init__("contact_rig", **kwargs)
        try:
            self._current = declare_params(self, ContactRigParams)
        except ParamsError as exc:
            raise ContactRigError(str(exc)) from exc
        p = self._current()
        self._model = p.model()
        self._poses = p.poses()
        self._insert = p.motion == "insert"
        self._plan = [s for s in p.states for _ in range(p.samples)]
        if self._insert:
            self._p = np.array(p.start[:2], dtype=np.float64)
            self._th = float(p.start[2])
            self._twist = np.zeros(3)
            self._compliance = (p.compliance[0], p.compliance[1])
            self._last = p.max_ticks
        self._rng = np.random.default_rng(p.seed)
        self._sigma = (p.noise * p.force_limit, p.noise * p.moment_limit)
        self._period_ns = int(round(p.tick_period * 1e9))
        self.done = False
        q = qos_profile_lockstep
        self._pub_clock = self.create_publisher(ClockMsg, "/clock", q)
        self._pub_wrench = self.create_publisher(WrenchStamped, "/contact/wrench", q)
        self._pub_pose = self.create_publisher(PoseStamped, "/contact/object_pose", q)
        self._pub_true = self.create_publisher(Float64MultiArray, "/contact/true_state", q)
        self.diagnostics = Diagnostics(self)
        values = p.values()
        self.sync = make_lockstep(
            self,
            values,
            [
                TickInput("command", "/contact/command", TwistStamped, lag=1)
                if self._insert
                else TickInput(
                    "answer",
                    "/contact/state",
                    Float64MultiArray,
                    lag=1,
                    stamp=view_stamp(ContactState),
                )
            ],
            self._tick,
            autostart=False,
        )
        self.watchdog, self.peers = watch_board(
            self,
            self.sync,
            self.diagnostics,
            values,
            lambda: (
                self.start_gate.waiting_for()
                or (
                    f"{'/contact/command' if self._insert else '/contact/state'} of tick"
                    f" {self.sync.next_tick - 1}"
                )
            ),
            lambda peer: self.sync.release(self.sync.inputs[0].name, free_run=True),
        )
        self.start_gate = StartGate(self, self.sync, values["start_after"])

    def _tick(self, k: int, t_ns: int, inputs: Mapping[str, Any]) -> None:
        t_ns = k * self._period_ns
        if self._insert:
            if k > 0:
                self._move(inputs.get("command"))
            p, theta = self._p, self._th
            F, M = self._model.reading(p, theta, self._twist[:2])
            state = true_state(self._model, self._model.contacts_found)
        else:
            state = self._plan[k]
            p, theta = self._poses[state]
            F, M = self._model.reading(p, theta)
        F = F + self._sigma[0] * self._rng.standard_normal(2)
        M = M + self._sigma[1] * float(self._rng.standard_normal())
        stamp = time_msg(t_ns)
        self._pub_clock.publish(ClockMsg(clock=stamp))
        self._pub_wrench.publish(wrench_msg(stamp, "world", (F[0], F[1], 0.0, 0.0, 0.0, M)))
        self._pub_pose.publish(pose_msg(stamp, "world", p[0], p[1], theta=theta))
        points = [r for r, _ in self._model.contacts_found]
        self._pub_true.publish(contact_state_msg(t_ns, state, 1.0, points))
        if k + 1 >= (self._last + 1 if self._insert else len(self._plan)):
            self.sync.stop()
            self.watchdog.timer.cancel()
            self.peers.cancel()
            self.done = True

    def _move(self, msg: Any) -> None:
        """One wrist step under the twist commanded at the last tick (none: held)."""
        cmd = np.zeros(3)
        if msg is not None:
            cmd = np.array([msg.twist.linear.x, msg.twist.linear.y, msg.twist.angular.z])
            if not np.all(np.isfinite(cmd)):
                self.get_logger().error(f"non-finite /contact/command {cmd.tolist()}: held")
                cmd = np.zeros(3)
        self._p, self._th, self._twist = wrist_step(
            self._model.peg,
            self._model.contacts_found,  # of the last tick's reading
            self._p,
            self._th,
            cmd,
            self._compliance,
            self._period_ns / 1e9,
        )


def main(args: list[str] | None = None) -> int:
    """Run the contact rig (``ros2 run fg_nodes contact_rig``)."""
    return run_node(ContactRig, args)
