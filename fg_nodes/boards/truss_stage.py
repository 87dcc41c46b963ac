"""The ``truss_stage`` node: the truss segment two mobile robots hold, and the slanted stage.

Wraps :class:`fg_nodes.core.cooperative.SegmentBody`: the segment's planar dynamics under
gravity, the stage's penalty contacts and the two compliant grasps (the task file,
``task``, default ``configs/mobile/cooperative.yaml``). The master and the slave are the
robots of the namespaces ``robots`` (default ``/robot_a``, ``/robot_b``); the task's
mounts put their frames in the world (the slave's mirrored, ``base_distance`` away).

Lock-step (docs/graph.md): ``<robot>/mobile/tip_state`` of both robots (``TipState``
view, lag 0). At tick k it computes each grasp's wrench on its tip from the tips of t_k
and publishes, stamped t_k, for each robot:

- ``<robot>/mobile/tip_wrench`` (geometry_msgs/WrenchStamped, the robot's frame): the
  wrench on the tip, what its mobile plant applies over the next period;
- ``<robot>/mobile/ft_sensor`` (geometry_msgs/WrenchStamped): the wrist sensor's reading
  of it, with white noise ``sensor_noise`` (N, N, N·m; ``sensor_seed``);

and, in the world frame, ``/truss/segment`` (geometry_msgs/PoseStamped: position the
middle of the segment's bottom face, orientation the angle of its axis from the
horizontal: 90° upright, 84° along the stage's socket) and ``/truss/true_state``
(``ContactState`` view: the state the stage's contacts make and up to two contact
points, confidence 1). Then it steps the segment to t_{k+1} under those wrenches.

A tip state with a non-finite value, or one that gives non-finite grasp wrenches or a
period the segment's integration cannot carry (a non-finite state), stops the segment's
step for the tick (the grasps keep their last wrenches) and is reported as ERROR on
``/diagnostics``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from fg_msgs_py.geometry_msgs.msg import PoseStamped, WrenchStamped
from fg_msgs_py.std_msgs.msg import Float64MultiArray
from fg_msgs_py.views import TipState, ViewError
from fg_nodes.boards._common import (
    ERROR,
    OK,
    Diagnostics,
    contact_state_msg,
    make_lockstep,
    pose_msg,
    view_stamp,
    watch_board,
    wrench_msg,
)
from fg_nodes.core.cooperative import SegmentBody
from fg_nodes.core.mobile import DivergedError
from fg_nodes.params import ParamsError, declare_params
from fg_nodes.params.truss_stage import TrussStageParams
from fg_nodes.runtime import Node, qos_profile_lockstep, time_msg
from fg_nodes.runtime.entry import run_node
from fg_nodes.runtime.lockstep import TickInput

__all__ = ["TrussStage", "TrussStageError", "main"]


class TrussStageError(ValueError):
    """The truss stage cannot start with its parameters (names the parameter)."""


def _planar(w: Any) -> tuple[float, ...]:
    """A planar wrench (F_x, F_y, M_z) as the six of a ``WrenchStamped``."""
    return (float(w[0]), float(w[1]), 0.0, 0.0, 0.0, float(w[2]))


class TrussStage(Node):
    """The segment and the stage. Attributes for tests and tools: ``body`` (the core
    :class:`SegmentBody`), ``sync``, ``diagnostics``."""

    def __init__(self, **kwargs: Any) -> None:
        """Declare the parameters and inputs; raises TrussStageError for bad ones."""
        super().__init__("truss_stage", **kwargs)
        try:
            self._current = declare_params(self, TrussStageParams)
        except ParamsError as exc:
            raise TrussStageError(str(exc)) from exc
        p = self._current()
        su = p.setup()
        self.body: SegmentBody = su.initial_segment()
        self._mounts = su.mounts()
        self._period = p.tick_period
        self._substeps = p.substeps
        self._noise = np.array(p.sensor_noise, dtype=np.float64)
        self._rng = np.random.default_rng(p.sensor_seed)
        self._on_tips = [np.zeros(3), np.zeros(3)]
        q = qos_profile_lockstep
        self._robots = list(p.robots)
        #: each robot's frame: its ground, the vehicle's centre of gravity at rest at 0
        self._frames = [f"{r.strip('/')}/ground" for r in p.robots]
        self._pub_wrench = [
            self.create_publisher(WrenchStamped, f"{r}/mobile/tip_wrench", q) for r in p.robots
        ]
        self._pub_sensor = [
            self.create_publisher(WrenchStamped, f"{r}/mobile/ft_sensor", q) for r in p.robots
        ]
        self._pub_segment = self.create_publisher(PoseStamped, "/truss/segment", q)
        self._pub_true = self.create_publisher(Float64MultiArray, "/truss/true_state", q)
        self.diagnostics = Diagnostics(self)
        inputs = [
            TickInput(
                f"tip{i}",
                f"{r}/mobile/tip_state",
                Float64MultiArray,
                lag=0,
                stamp=view_stamp(TipState),
            )
            for i, r in enumerate(p.robots)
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

    def _tips(self, inputs: Mapping[str, Any], t_ns: int) -> list[Any] | None:
        """Both tips in the world, or None (reported) when one is missing or bad."""
        tips = []
        for i, mount in enumerate(self._mounts):
            msg = inputs[f"tip{i}"]
            if msg is None:
                return None
            try:
                v = TipState.from_msg(msg)
            except ViewError as exc:
                self._fault(t_ns, f"malformed {self._robots[i]}/mobile/tip_state: {exc}")
                return None
            values = (*v.pose, *v.velocity)
            if not all(math.isfinite(x) for x in values):
                self._fault(t_ns, f"non-finite {self._robots[i]}/mobile/tip_state {list(values)}")
                return None
            tips.append(mount.to_world(values))
        return tips

    def _tick(self, k: int, t_ns: int, inputs: Mapping[str, Any]) -> None:
        tips = self._tips(inputs, t_ns)
        if tips is not None:
            try:
                with np.errstate(over="ignore", invalid="ignore"):
                    on_tips = self.body.grasp(tips)
            except (ArithmeticError, ValueError):  # an overflow: as a non-finite wrench
                on_tips = [np.full(3, math.nan)] * len(tips)
            if all(np.all(np.isfinite(w)) for w in on_tips):
                self._on_tips = on_tips
                if self.diagnostics.level != OK:
                    self.diagnostics.report(OK, "holding", t_ns)
            else:
                got = [list(t) for t in tips]
                self._fault(t_ns, f"the grasps' wrenches from the tips {got} are not finite")
                tips = None
        stamp = time_msg(t_ns)
        for i, mount in enumerate(self._mounts):
            w = mount.wrench_to_robot(self._on_tips[i])
            self._pub_wrench[i].publish(wrench_msg(stamp, self._frames[i], _planar(w)))
            if self._noise.any():
                w = w + self._noise * self._rng.standard_normal(3)
            self._pub_sensor[i].publish(wrench_msg(stamp, self._frames[i], _planar(w)))
        b = self.body
        p = b.bottom
        self._pub_segment.publish(
            pose_msg(stamp, "world", p[0], p[1], theta=0.5 * math.pi + b.beta)
        )
        try:
            state, points = b.true_contacts()
        except (ArithmeticError, ValueError) as exc:  # a segment the contact model overflows at
            self._fault(t_ns, f"the segment's contacts cannot be computed ({exc})")
            tips = None
        else:
            self._pub_true.publish(contact_state_msg(t_ns, state, 1.0, points))
        if tips is not None:
            try:
                b.step(self._period, self._on_tips, self._substeps)
            except DivergedError as exc:
                self._fault(t_ns, str(exc))

    def _fault(self, t_ns: int, reason: str) -> None:
        self.get_logger().error(f"t = {t_ns / 1e9:.3f} s: {reason}; the segment waits")
        self.diagnostics.report(ERROR, reason, t_ns)


def main(args: list[str] | None = None) -> int:
    """Run the truss stage (``ros2 run fg_nodes truss_stage``)."""
    return run_node(TrussStage, args)
