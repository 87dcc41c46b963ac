"""The ``contact_sequencer`` node: insertion of a held object by feeling its way.

Runs :class:`fg_nodes.core.insertion.InsertionStrategy` (the mobile robot paper's
surrogate sensing) on the contact estimator's answers: each tick it commands the hand's
twist from the estimated state, its contact points and normals and the object's pose,
down in the direction of least resistance, and ends the insertion when four fifths of the
last ``settle_steps`` estimates name state 5 (the object on the site's floor); from then
on it commands no motion. Its parameters may be changed while it runs.

Lock-step (docs/graph.md): ``/contact/state`` (``ContactState`` view) and
``/contact/object_pose`` (geometry_msgs/PoseStamped), both lag 0. At tick k it publishes,
stamped t_k, ``/contact/command`` (geometry_msgs/TwistStamped: linear.x, linear.y,
angular.z) and, every 10 ticks and when the insertion ends, ``/contact/insertion_status``
(diagnostic_msgs/DiagnosticArray, one status ``contact_sequencer``, keys ``inserted``
(true/false), ``inserted_at`` (s, or empty), ``state`` (the last estimate), ``steps``).
A malformed or non-finite input gives a zero command for the tick and an ERROR on
``/diagnostics``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from fg_msgs_py.diagnostic_msgs.msg import DiagnosticArray
from fg_msgs_py.geometry_msgs.msg import PoseStamped, TwistStamped
from fg_msgs_py.std_msgs.msg import Float64MultiArray
from fg_msgs_py.views import ContactState, ViewError
from fg_nodes.boards._common import (
    ERROR,
    OK,
    Diagnostics,
    make_lockstep,
    status_array,
    view_stamp,
    watch_board,
    yaw_of,
)
from fg_nodes.core.contact_state import ContactEstimate
from fg_nodes.params import ParamsError, declare_params
from fg_nodes.params.contact_sequencer import ContactSequencerParams
from fg_nodes.runtime import Node, qos_profile_lockstep, time_msg
from fg_nodes.runtime.entry import run_node
from fg_nodes.runtime.lockstep import TickInput

__all__ = ["ContactSequencer", "ContactSequencerError", "main"]


class ContactSequencerError(ValueError):
    """The contact sequencer cannot start with its parameters (names the parameter)."""


def _pairs(values: tuple[float, ...]) -> tuple[tuple[float, float], ...]:
    """(x1, y1, x2, y2) without the NaN pairs."""
    return tuple(
        (values[i], values[i + 1])
        for i in (0, 2)
        if math.isfinite(values[i]) and math.isfinite(values[i + 1])
    )


class ContactSequencer(Node):
    """The insertion sequencer. Attributes for tests and tools: ``estimated`` (the states
    seen, oldest first), ``inserted_at`` (s, None before), ``sync``, ``diagnostics``."""

    def __init__(self, **kwargs: Any) -> None:
        """Declare the parameters and inputs; raises ContactSequencerError for bad ones."""
        super().__init__("contact_sequencer", **kwargs)
        try:
            self._current = declare_params(self, ContactSequencerParams, apply=self._apply)
        except ParamsError as exc:
            raise ContactSequencerError(str(exc)) from exc
        self._apply(self._current(), frozenset())
        self.estimated: list[int] = []
        self.inserted_at: float | None = None
        q = qos_profile_lockstep
        self._pub_cmd = self.create_publisher(TwistStamped, "/contact/command", q)
        self._pub_status = self.create_publisher(DiagnosticArray, "/contact/insertion_status", q)
        self.diagnostics = Diagnostics(self)
        values = self._current().values()
        self.sync = make_lockstep(
            self,
            values,
            [
                TickInput(
                    "state",
                    "/contact/state",
                    Float64MultiArray,
                    lag=0,
                    stamp=view_stamp(ContactState),
                ),
                TickInput("pose", "/contact/object_pose", PoseStamped, lag=0),
            ],
            self._tick,
            autostart=False,
        )
        self.watchdog, self.peers = watch_board(
            self,
            self.sync,
            self.diagnostics,
            values,
            lambda: f"/contact/state and /contact/object_pose for tick {self.sync.next_tick}",
        )
        self.sync.start()

    def _apply(self, p: ContactSequencerParams, names: frozenset[str]) -> None:
        """The strategy of the parameters in force (rebuilt when they change)."""
        self._strategy = p.strategy()
        self._width = p.object_width

    def _tick(self, k: int, t_ns: int, inputs: Mapping[str, Any]) -> None:
        cmd = np.zeros(3)
        msg, pose = inputs["state"], inputs["pose"]
        if msg is not None and pose is not None and self.inserted_at is None:
            try:
                v = ContactState.from_msg(msg)
                p = np.array([float(pose.pose.position.x), float(pose.pose.position.y)])
                theta = yaw_of(pose.pose.orientation)
                if not (np.all(np.isfinite(p)) and math.isfinite(theta)):
                    raise ValueError(f"non-finite object pose {p.tolist()}, {theta}")
            except (ViewError, ValueError, AttributeError) as exc:
                reason = f"no command: {exc}"
                self.get_logger().error(f"t = {t_ns / 1e9:.3f} s: {reason}")
                self.diagnostics.report(ERROR, reason, t_ns)
            else:
                if self.diagnostics.level != OK:
                    self.diagnostics.report(OK, "inserting", t_ns)
                self.estimated.append(v.state)
                strategy = self._strategy
                if strategy.done(self.estimated):
                    self.inserted_at = t_ns / 1e9
                    self.diagnostics.report(OK, f"inserted at t = {t_ns / 1e9:.3f} s", t_ns)
                else:
                    e = ContactEstimate(
                        v.state, _pairs(v.points), (), v.confidence, {}, _pairs(v.normals)
                    )
                    cmd = strategy.command(e, p, theta, self._width)
        out = TwistStamped()
        out.header.stamp = time_msg(t_ns)
        out.header.frame_id = "world"
        out.twist.linear.x, out.twist.linear.y = float(cmd[0]), float(cmd[1])
        out.twist.angular.z = float(cmd[2])
        self._pub_cmd.publish(out)
        if k % 10 == 0 or (self.inserted_at is not None and self.inserted_at * 1e9 == t_ns):
            self._status(t_ns)

    def _status(self, t_ns: int) -> None:
        done = self.inserted_at is not None
        values = {
            "inserted": "true" if done else "false",
            "inserted_at": f"{self.inserted_at:.4f}" if done else "",
            "state": str(self.estimated[-1]) if self.estimated else "",
            "steps": str(len(self.estimated)),
        }
        message = "inserted" if done else "inserting"
        self._pub_status.publish(status_array(OK, "contact_sequencer", message, t_ns, values))


def main(args: list[str] | None = None) -> int:
    """Run the contact sequencer (``ros2 run fg_nodes contact_sequencer``)."""
    return run_node(ContactSequencer, args)
