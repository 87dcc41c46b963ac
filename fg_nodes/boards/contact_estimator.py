"""The ``contact_estimator`` node: the contact state of a held object at its insertion site.

Wraps :func:`fg_nodes.core.contact_state.estimate` (the mobile robot paper's Figs. 5–11):
from the force/torque reading and the object's pose it names the most likely of the six
contact states, locates the contact point(s) and says how confident it is. The object
(``object_width``, ``object_height``, ``object_mass``) and the site (``site_depth``,
``surface_y``, ``friction_angle``) are parameters; so is the reading's noise
(``force_noise``, ``moment_noise``), and all of them may be changed while it runs.

Lock-step (docs/graph.md): ``/contact/wrench`` (geometry_msgs/WrenchStamped: the force
and moment the hand applies to the object, world axes, moment about the sensor at the
middle of the object's top face; force.x, force.y, torque.z) and ``/contact/object_pose``
(geometry_msgs/PoseStamped: the middle of the object's bottom face, position.x, .y, and
its angle about z), both lag 0. At tick k it publishes, stamped t_k, ``/contact/state``
(``ContactState`` view). A non-finite or malformed input is answered with no estimate
for that tick, an ERROR on ``/diagnostics`` naming the input, and a log line.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from fg_msgs_py.geometry_msgs.msg import PoseStamped, WrenchStamped
from fg_msgs_py.std_msgs.msg import Float64MultiArray
from fg_nodes.boards._common import (
    ERROR,
    OK,
    Diagnostics,
    contact_state_msg,
    make_lockstep,
    watch_board,
    yaw_of,
)
from fg_nodes.core.contact_state import ContactStateError, estimate
from fg_nodes.params import ParamsError, declare_params
from fg_nodes.params.contact_estimator import ContactEstimatorParams
from fg_nodes.runtime import Node, qos_profile_lockstep
from fg_nodes.runtime.entry import run_node
from fg_nodes.runtime.lockstep import TickInput

__all__ = ["ContactEstimator", "ContactEstimatorError", "main"]


class ContactEstimatorError(ValueError):
    """The contact estimator cannot start with its parameters (names the parameter)."""


class ContactEstimator(Node):
    """The contact-state estimator (m, N, N·m, rad).

    Attributes for tests and tools: ``last`` (the last :class:`ContactEstimate`, None before
    the first), ``sync``, ``diagnostics``.
    """

    def __init__(self, **kwargs: Any) -> None:
        """Declare the parameters and inputs; raises ContactEstimatorError for bad ones."""
        super().__init__("contact_estimator", **kwargs)
        try:
            self._current = declare_params(self, ContactEstimatorParams)
        except ParamsError as exc:
            raise ContactEstimatorError(str(exc)) from exc
        p = self._current()
        self.last: Any = None
        self._pub = self.create_publisher(Float64MultiArray, "/contact/state", qos_profile_lockstep)
        self.diagnostics = Diagnostics(self)
        values = p.values()
        self.sync = make_lockstep(
            self,
            values,
            [
                TickInput("wrench", "/contact/wrench", WrenchStamped, lag=0),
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
            lambda: f"/contact/wrench and /contact/object_pose for tick {self.sync.next_tick}",
        )
        self.sync.start()

    @property
    def params(self) -> ContactEstimatorParams:
        """The parameters in force."""
        return self._current()

    def _tick(self, k: int, t_ns: int, inputs: Mapping[str, Any]) -> None:
        w, pose = inputs["wrench"], inputs["pose"]
        if w is None or pose is None:  # wallclock, before the first inputs
            return
        p = self.params
        try:
            F = (float(w.wrench.force.x), float(w.wrench.force.y))
            M = float(w.wrench.torque.z)
            xy = (float(pose.pose.position.x), float(pose.pose.position.y))
            theta = yaw_of(pose.pose.orientation)
            e = estimate(
                F,
                M,
                p.peg(),
                xy,
                theta,
                site_depth=p.site_depth,
                surface_y=p.surface_y,
                friction_angle=p.friction_angle,
                force_noise=p.force_noise,
                moment_noise=p.moment_noise,
                length_scale=p.length_scale,
            )
        except (ContactStateError, AttributeError, TypeError, ValueError) as exc:
            reason = f"no contact estimate: {exc}"
            self.get_logger().error(f"t = {t_ns / 1e9:.3f} s: {reason}")
            self.diagnostics.report(ERROR, reason, t_ns)
            return
        if self.diagnostics.level != OK:
            self.diagnostics.report(OK, "estimating", t_ns)
        self.last = e
        self._pub.publish(contact_state_msg(t_ns, e.state, e.confidence, e.points, e.normals))


def main(args: list[str] | None = None) -> int:
    """Run the contact estimator (``ros2 run fg_nodes contact_estimator``)."""
    return run_node(ContactEstimator, args)
