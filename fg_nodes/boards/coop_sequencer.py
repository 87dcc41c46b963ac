"""The ``coop_sequencer`` node: the master's plan for inserting the truss segment.

Runs :class:`fg_nodes.core.cooperative.CooperativePlan` (the mobile robot paper's Fig. 12:
surrogate sensing and the master/slave scheme). Every plan period (the task's
``plan_period``) it reads the master's tip and both wrists, names the segment's contact
state from the sum of their wrenches, moves the segment's desired pose in the direction
of least resistance through the accommodation law, and sends each robot the joint set
point of its grip: the inter-robot messages. The commands carry the servo law, Table 1's
``kp``, ``kd``, ``ki`` with ``ddc`` on or off (both may be changed while it runs); the
slave's servo board adds its force control. Once four fifths of the last estimates name
state 5 the insertion ends and the set points hold.

Lock-step (docs/graph.md): ``<master>/mobile/tip_state`` (``TipState`` view) and
``<robot>/mobile/ft_sensor`` of both robots (geometry_msgs/WrenchStamped), all lag 0.
Every tick it publishes, stamped t_k, ``<robot>/mobile/command`` (``JointSetPoint``
view) for both robots (the set points of the last plan period); every plan period
``/truss/estimate`` (``ContactState`` view, world frame: the estimated state, its
confidence, contact points and normals) and ``/truss/desired`` (geometry_msgs/PoseStamped:
the segment's desired bottom middle and axis angle from the horizontal); every
``status_every`` plan periods and when the insertion ends ``/truss/insertion_status``
(diagnostic_msgs/DiagnosticArray, one status ``coop_sequencer``: ``inserted``,
``inserted_at`` (s), ``state``, ``steps``, ``ddc``). A missing or non-finite input, one
too large for the plan to compute with (an overflow), or a grip out of an arm's reach,
holds the last set points for the period and is reported as ERROR on ``/diagnostics``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from fg_msgs_py.diagnostic_msgs.msg import DiagnosticArray
from fg_msgs_py.geometry_msgs.msg import PoseStamped, WrenchStamped
from fg_msgs_py.std_msgs.msg import Float64MultiArray
from fg_msgs_py.views import JointSetPoint, TipState, ViewError
from fg_nodes.boards._common import (
    ERROR,
    OK,
    Diagnostics,
    contact_state_msg,
    make_lockstep,
    pose_msg,
    status_array,
    view_msg,
    view_stamp,
    watch_board,
)
from fg_nodes.params import ParamsError, declare_params
from fg_nodes.params.coop_sequencer import CoopSequencerParams
from fg_nodes.runtime import Node, qos_profile_lockstep, time_msg
from fg_nodes.runtime.entry import run_node
from fg_nodes.runtime.lockstep import TickInput

__all__ = ["CoopSequencer", "CoopSequencerError", "main"]


class CoopSequencerError(ValueError):
    """The cooperative sequencer cannot start with its parameters (names the parameter)."""


class CoopSequencer(Node):
    """The master's plan. Attributes for tests and tools: ``plan`` (the core
    :class:`CooperativePlan`), ``sync``, ``diagnostics``."""

    def __init__(self, **kwargs: Any) -> None:
        """Declare the parameters and inputs; raises CoopSequencerError for bad ones."""
        super().__init__("coop_sequencer", **kwargs)
        try:
            self._current = declare_params(self, CoopSequencerParams)
        except ParamsError as exc:
            raise CoopSequencerError(str(exc)) from exc
        p = self._current()
        self._su = su = p.setup()
        self.plan = su.plan(p.feel)
        self._mounts = su.mounts()
        starts = su.start_angles()
        self._rests = [r for r, _ in starts]
        self._targets = [a for _, a in starts]
        self._every = p.plan_ticks
        self._robots = list(p.robots)
        self._plans = 0
        q = qos_profile_lockstep
        self._pub_cmd = [
            self.create_publisher(Float64MultiArray, f"{r}/mobile/command", q) for r in p.robots
        ]
        self._pub_estimate = self.create_publisher(Float64MultiArray, "/truss/estimate", q)
        self._pub_desired = self.create_publisher(PoseStamped, "/truss/desired", q)
        self._pub_status = self.create_publisher(DiagnosticArray, "/truss/insertion_status", q)
        self.diagnostics = Diagnostics(self)
        inputs = [
            TickInput(
                "tip",
                f"{p.robots[0]}/mobile/tip_state",
                Float64MultiArray,
                lag=0,
                stamp=view_stamp(TipState),
            ),
            *(
                TickInput(f"ft{i}", f"{r}/mobile/ft_sensor", WrenchStamped, lag=0)
                for i, r in enumerate(p.robots)
            ),
        ]
        values = p.values()
        self.sync = make_lockstep(self, values, inputs, self._tick, autostart=False)
        names = ", ".join(i.topic for i in inputs)
        self.watchdog, self.peers = watch_board(
            self,
            self.sync,
            self.diagnostics,
            values,
            lambda: f"{names} for tick {self.sync.next_tick}",
        )
        self.sync.start()

    @property
    def params(self) -> CoopSequencerParams:
        """The parameters in force."""
        return self._current()

    def _readings(self, inputs: Mapping[str, Any]) -> tuple[Any, list[Any]]:
        """The master's tip and both wrists' wrenches in the world (ValueError: bad)."""
        msg = inputs["tip"]
        if msg is None:
            raise ValueError(f"no {self._robots[0]}/mobile/tip_state")
        try:
            v = TipState.from_msg(msg)
        except ViewError as exc:
            raise ValueError(f"malformed {self._robots[0]}/mobile/tip_state: {exc}") from exc
        tip = self._mounts[0].to_world((*v.pose, *v.velocity))
        wrenches = []
        for i, mount in enumerate(self._mounts):
            ft = inputs[f"ft{i}"]
            if ft is None:
                raise ValueError(f"no {self._robots[i]}/mobile/ft_sensor")
            w = (ft.wrench.force.x, ft.wrench.force.y, ft.wrench.torque.z)
            wrenches.append(mount.wrench_to_robot([float(x) for x in w]))
        values = [*tip, *(x for w in wrenches for x in w)]
        if not all(math.isfinite(x) for x in values):
            raise ValueError(f"non-finite tip state or wrist reading {values}")
        return tip, wrenches

    def _tick(self, k: int, t_ns: int, inputs: Mapping[str, Any]) -> None:
        if k % self._every == 0:
            self._plan(t_ns, inputs)
        p = self.params
        for pub, theta in zip(self._pub_cmd, self._targets, strict=True):
            pub.publish(
                view_msg(
                    JointSetPoint,
                    t_ns,
                    [*theta, *p.kp, *p.kd, *p.ki, 1.0 if p.ddc else 0.0],
                )
            )

    def _plan(self, t_ns: int, inputs: Mapping[str, Any]) -> None:
        plan = self.plan
        ended = plan.inserted_at is not None
        try:
            tip, wrenches = self._readings(inputs)
            plan.step(t_ns / 1e9, tip, wrenches)
            self._targets = plan.joint_targets(self._su.arm, self._mounts, self._rests)
        except (ValueError, ArithmeticError) as exc:  # a reading the plan cannot compute with
            reason = f"set points held: {exc}"
            self.get_logger().error(f"t = {t_ns / 1e9:.3f} s: {reason}")
            self.diagnostics.report(ERROR, reason, t_ns)
            return
        if self.diagnostics.level != OK:
            self.diagnostics.report(OK, "inserting", t_ns)
        self._plans += 1
        stamp = time_msg(t_ns)
        if not ended:
            self._publish_estimate(t_ns)
        axis = 0.5 * math.pi + plan.beta_des
        x, y = (float(c) for c in plan.p_des)
        self._pub_desired.publish(pose_msg(stamp, "world", x, y, theta=axis))
        just_ended = not ended and plan.inserted_at is not None
        if just_ended:
            self.diagnostics.report(OK, f"inserted at t = {plan.inserted_at:.3f} s", t_ns)
        if just_ended or self._plans % self.params.status_every == 1:
            self._status(t_ns)

    def _publish_estimate(self, t_ns: int) -> None:
        if self.plan.last is None:
            return
        stage = self.plan.stage
        e = self.plan.last.in_frame((stage.mouth_x, stage.mouth_y), stage.rotation)
        self._pub_estimate.publish(
            contact_state_msg(t_ns, e.state, e.confidence, e.points, e.normals)
        )

    def _status(self, t_ns: int) -> None:
        plan = self.plan
        done = plan.inserted_at is not None
        values = {
            "inserted": "true" if done else "false",
            "inserted_at": f"{plan.inserted_at:.4f}" if done else "",
            "state": str(plan.estimated[-1]) if plan.estimated else "",
            "steps": str(len(plan.estimated)),
            "ddc": "true" if self.params.ddc else "false",
        }
        message = "inserted" if done else "inserting"
        self._pub_status.publish(status_array(OK, "coop_sequencer", message, t_ns, values))


def main(args: list[str] | None = None) -> int:
    """Run the cooperative sequencer (``ros2 run fg_nodes coop_sequencer``)."""
    return run_node(CoopSequencer, args)
