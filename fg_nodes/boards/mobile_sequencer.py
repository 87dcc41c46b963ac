"""The ``mobile_sequencer`` node: the mobile arm's motion and its tip-over guard.

The motion (``motion``): ``hold`` keeps ``start_angles``; ``reach`` moves from
``start_angles`` to ``target_angles`` along a smoothstep that takes ``motion_duration``
s of plan time from ``motion_start``. With ``guard`` true the plan's clock is the tip-over
guard's (:class:`fg_nodes.core.mobile.ZmpGuard`, the mobile robot paper's eq. 21): every
``guard_replan`` s it takes the fastest pace (up from the last by ``guard_replan`` /
``guard_ramp_time``, the same, half, or a stop) after which a stop keeps the predicted
zero-moment point inside the footprint less ``zmp_margin``, predicting the motion under
the servo law from the measured state with its model of the robot (the robot file,
``robot``); with no pace safe it stops the motion. Without the guard the plan runs at
full pace.

Lock-step (docs/graph.md): one lag-0 input ``/mobile/sensors`` (``MobileSensors`` view).
At tick k it publishes, stamped t_k, ``/mobile/command`` (``JointSetPoint`` view: the set
point and the servo law ``kp``, ``kd``, ``ki``, ``ddc``, which the servo board applies
from tick k + 1), and every ``status_period_ticks`` ticks ``/mobile/sequencer_status``
(diagnostic_msgs/DiagnosticArray, one status ``mobile_sequencer``, keys ``motion``,
``plan_time`` (s), ``pace`` (0–1), ``zmp`` (m, the measured ZMP), ``predicted_zmp`` (m,
the extreme of the last accepted prediction), ``trips`` (replans where the guard slowed
the motion), ``first_trip`` (s, or empty), ``stopped`` (true while the guard holds the
motion still)). The first slowing is reported as WARN on ``/diagnostics``; a malformed
or non-finite sensor reading holds the last set point and is reported as ERROR.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from fg_msgs_py.diagnostic_msgs.msg import DiagnosticArray
from fg_msgs_py.std_msgs.msg import Float64MultiArray
from fg_msgs_py.views import JointSetPoint, MobileSensors, ViewError
from fg_nodes.boards._common import (
    ERROR,
    OK,
    WARN,
    Diagnostics,
    make_lockstep,
    status_array,
    view_msg,
    view_stamp,
    watch_board,
)
from fg_nodes.core.mobile import ZmpGuard
from fg_nodes.params import ParamsError, declare_params
from fg_nodes.params.mobile_sequencer import MobileSequencerParams
from fg_nodes.runtime import Node, qos_profile_lockstep
from fg_nodes.runtime.entry import run_node
from fg_nodes.runtime.lockstep import TickInput

__all__ = ["MobileSequencer", "MobileSequencerError", "main", "smoothstep_reach"]

FloatArray = Any


class MobileSequencerError(ValueError):
    """The mobile sequencer cannot start with its parameters (names the parameter)."""


def smoothstep_reach(start: FloatArray, target: FloatArray, t0: float, duration: float) -> Any:
    """Θ(s): ``start`` until ``t0``, then a smoothstep to ``target`` over ``duration`` s."""
    a = np.asarray(start, dtype=np.float64)
    b = np.asarray(target, dtype=np.float64)

    def trajectory(s: float) -> FloatArray:
        u = min(max((s - t0) / duration, 0.0), 1.0)
        return a + (b - a) * (u * u * (3.0 - 2.0 * u))

    return trajectory


class MobileSequencer(Node):
    """The mobile arm's sequencer (rad, s, m).

    Attributes for tests and tools: ``guard`` (the core :class:`ZmpGuard`, or None without
    it), ``plan_time`` (s), ``sync``, ``diagnostics``.
    """

    def __init__(self, **kwargs: Any) -> None:
        """Declare the parameters; raises MobileSequencerError for bad ones."""
        super().__init__("mobile_sequencer", **kwargs)
        try:
            self._current = declare_params(self, MobileSequencerParams)
        except ParamsError as exc:
            raise MobileSequencerError(str(exc)) from exc
        p = self._current()
        self._arm = p.arm()
        self.guard: ZmpGuard | None = p.make_guard(self._arm) if p.guard else None
        if self.guard is not None:
            self.guard.controller.rest_attitude = float(
                self._arm.rest_pose(np.array(p.start_angles))[2]
            )
        if p.motion == "reach":
            self._trajectory = smoothstep_reach(
                p.start_angles, p.target_angles, p.motion_start, p.motion_duration
            )
        else:
            self._trajectory = smoothstep_reach(p.start_angles, p.start_angles, 0.0, 1.0)
        self._dt = p.period
        self._law = [*p.kp, *p.kd, *p.ki, 1.0 if p.ddc else 0.0]
        self._set_point = np.array(p.start_angles, dtype=np.float64)
        self.plan_time = 0.0
        self._zmp = math.nan
        q = qos_profile_lockstep
        self._pub_cmd = self.create_publisher(Float64MultiArray, "mobile/command", q)
        self._pub_status = self.create_publisher(DiagnosticArray, "mobile/sequencer_status", q)
        self.diagnostics = Diagnostics(self)
        values = p.values()
        self.sync = make_lockstep(
            self,
            values,
            [
                TickInput(
                    "sensors",
                    "mobile/sensors",
                    Float64MultiArray,
                    lag=0,
                    stamp=view_stamp(MobileSensors),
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
            lambda: f"/mobile/sensors for tick {self.sync.next_tick}",
        )
        self.sync.start()

    @property
    def params(self) -> MobileSequencerParams:
        """The parameters in force."""
        return self._current()

    # ------------------------------------------------------------------ tick
    def _tick(self, k: int, t_ns: int, inputs: Mapping[str, Any]) -> None:
        status_due = k % self.params.status_period_ticks == 0
        msg = inputs["sensors"]
        reading = self._reading(msg, t_ns) if msg is not None else None
        t = t_ns / 1e9
        if reading is not None:
            q, v, a = reading
            if self.guard is not None:
                trips = self.guard.trips
                self._set_point = self.guard.step(t, self._dt, self._trajectory, q, v, a)
                self.plan_time = self.guard.s
                self._zmp = self.guard.last_zmp
                if self.guard.trips > trips and trips == 0:
                    self.diagnostics.report(
                        WARN,
                        f"zmp guard slowed the motion at t = {t:.3f} s (plan time"
                        f" {self.guard.s:.3f} s)",
                        t_ns,
                    )
            else:
                self.plan_time = t + self._dt
                self._set_point = np.asarray(self._trajectory(self.plan_time), dtype=np.float64)
                if status_due:  # the guard has it every tick; unguarded, only the status needs it
                    self._zmp = self._arm.zmp(q, v, a)
        self._pub_cmd.publish(view_msg(JointSetPoint, t_ns, [*self._set_point, *self._law]))
        if status_due:
            self._publish_status(t_ns)

    def _reading(self, msg: Any, t_ns: int) -> tuple[FloatArray, FloatArray, FloatArray] | None:
        try:
            s = MobileSensors.from_msg(msg)
        except ViewError as exc:
            self._fault(t_ns, f"malformed /mobile/sensors: {exc}; holding the set point")
            return None
        values = (*s.theta, *s.omega, *s.alpha, *s.pose, *s.velocity, *s.acceleration)
        if not all(math.isfinite(x) for x in values):
            self._fault(t_ns, "non-finite /mobile/sensors reading; holding the set point")
            return None
        if self.diagnostics.level == ERROR:
            self.diagnostics.report(OK, "running", t_ns)
        return (
            np.array([*s.pose, *s.theta], dtype=np.float64),
            np.array([*s.velocity, *s.omega], dtype=np.float64),
            np.array([*s.acceleration, *s.alpha], dtype=np.float64),
        )

    def _fault(self, t_ns: int, reason: str) -> None:
        self.get_logger().error(f"t = {t_ns / 1e9:.3f} s: {reason}")
        self.diagnostics.report(ERROR, reason, t_ns)

    def _publish_status(self, t_ns: int) -> None:
        g = self.guard
        pace = 1.0 if g is None else g.rate
        values = {
            "motion": self.params.motion,
            "plan_time": f"{self.plan_time:.4f}",
            "pace": f"{pace:.3f}",
            "zmp": f"{self._zmp:.5f}",
            "predicted_zmp": "" if g is None else f"{g.predicted_zmp:.5f}",
            "trips": "0" if g is None else str(g.trips),
            "first_trip": "" if g is None or g.first_trip is None else f"{g.first_trip:.4f}",
            "stopped": "true" if g is not None and g.stopped else "false",
        }
        level = WARN if g is not None and g.trips else OK
        message = "stopped by the zmp guard" if values["stopped"] == "true" else "running"
        self._pub_status.publish(status_array(level, "mobile_sequencer", message, t_ns, values))


def main(args: list[str] | None = None) -> int:
    """Run the mobile sequencer (``ros2 run fg_nodes mobile_sequencer``)."""
    return run_node(MobileSequencer, args)
