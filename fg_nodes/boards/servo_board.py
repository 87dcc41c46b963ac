"""The ``servo_board`` node (VME board 1): encoders in, joint loops, motor torques out.

Lock-step inputs (docs/graph.md): ``/plant/encoders`` (lag 0) and
``/sequencer/command`` (``ServoCommand`` view, lag 1; not subscribed when
``command_input`` is false). At tick k the board reads the encoder angles of t_k,
runs the velocity observer (:class:`fg_nodes.core.servo.JointServo`, fed the torque
it commanded at t_{k−1}), then the loop each joint's ``ServoCommand.mode`` selects
with the command of t_{k−1}, clips at ``torque_limit`` and publishes, stamped t_k,
``/servo/motor_torques`` and ``/joint_states`` (names ``j1 j2 j4``; position = q
from the encoders, velocity = observed ω, effort = commanded τ).

Before the sequencer's first command (tick 0, or always with ``command_input``
false) the board runs ``initial_mode``: ``hold`` (default) is a PD hold, with
``pd_kp``/``pd_kd``, of the first encoder reading, so the arm stays where it is
when the graph starts; ``zero`` commands zero torque (mode OFF).

Safety: a non-finite or missing encoder angle, or a malformed or non-finite
command, gives zero torque on every joint for that tick, an ERROR on
``/diagnostics`` naming the reason and a log line. In ``wallclock`` timing a
command older than ``command_timeout_ticks`` (measured against the encoder stamp)
gives zero torque and an ERROR too. A saturated joint is reported as WARN. A
steady-clock watchdog reports when no tick has fired for ``stall_timeout`` s of
wall time (lock-step waits for missing inputs); it only reads the tick counter.
A steady-clock poll of the graph (``peer_nodes``, default ``/plant`` and
``/sequencer``, every ``peer_poll_period`` s) detects a node that left the graph:
the board then commands zero torque on every joint for good (its ticks no longer
wait for the sequencer's command), reports ERROR ``node <name> left the graph``
and logs it (docs/graph.md, Node loss).

Safety guards (``fg_nodes.core.safety``): an observed joint speed above
``velocity_limit``, a joint beyond ``joint_lower``/``joint_upper`` and still moving
out, or (``wallclock``) a command older than ``command_timeout_ticks`` trips the
board: zero torque on every joint from that tick on, latched, reported as ERROR
``safety trip: <cause> ...`` on ``/diagnostics`` (keys ``trip``, ``detail``,
``trip_time``) and logged. Only ``~/reset_safety`` (std_srvs/Trigger) clears it, and
it refuses while the arm still breaks the limit that tripped.

Gains, limits, observer settings, ``initial_mode`` and ``command_timeout_ticks``
may be changed while running; the timing parameters and ``encoder_offset`` are
read-only. The velocity-loop gain of ``VELOCITY`` mode is not the board's: each
command carries it (``ServoCommand.kv``, the sequencer's ``g_v`` or ``k_v``), so the
gain that acts is the one the sequencer's stability check accepted.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from fg_msgs_py.sensor_msgs.msg import JointState
from fg_msgs_py.std_msgs.msg import Float64MultiArray
from fg_msgs_py.views import MotorTorques, ServoCommand, ServoMode, ViewError
from fg_nodes.boards._common import (
    ERROR,
    OK,
    WARN,
    Diagnostics,
    make_lockstep,
    serve_safety_reset,
    view_msg,
    view_stamp,
    watch_board,
)
from fg_nodes.core.safety import JointGuard
from fg_nodes.core.servo import JointServo
from fg_nodes.params import ParamsError, declare_params
from fg_nodes.params.servo_board import ServoBoardParams
from fg_nodes.runtime import Node, qos_profile_lockstep, stamp_ns, time_msg
from fg_nodes.runtime.entry import run_node
from fg_nodes.runtime.lockstep import TickInput

__all__ = ["JOINT_NAMES", "ServoBoard", "ServoBoardError", "hold_command", "main"]

#: joint names of the servoed joints (q1, q2, q4)
JOINT_NAMES = ["j1", "j2", "j4"]

_ZERO_COMMAND = ServoCommand(0, (ServoMode.OFF,) * 3, (0.0,) * 3, (0.0,) * 3, (0.0,) * 3)


class ServoBoardError(ValueError):
    """The servo board cannot start with its parameters (names the parameter)."""


class ServoBoard(Node):
    """VME board 1: velocity observer and PD/PID/velocity/torque joint loops (N·m, rad, s).

    Attributes for tests and tools: ``servo`` (the core :class:`JointServo`), ``sync``
    (its LockStep), ``diagnostics``, ``watchdog``, ``guard`` (the safety guard and its
    latch).
    """

    def __init__(self, **kwargs: Any) -> None:
        """Declare the parameters and inputs; raises ServoBoardError for bad gains."""
        super().__init__("servo_board", **kwargs)
        try:
            self._current = declare_params(self, ServoBoardParams, apply=self._apply_params)
        except ParamsError as exc:
            raise ServoBoardError(str(exc)) from exc
        p = self._current()
        values = p.values()
        self.servo = JointServo(p.gains())
        self._dt = p.period
        self._period_ns = int(round(p.tick_period * 1e9))
        self._offset = list(p.encoder_offset)
        self._wallclock = p.timing == "wallclock"
        self._hold: ServoCommand | None = None
        self._skipped = 0
        #: why the board commands zero torque for good ("" while its peers are present)
        self.peer_fault = ""
        self.guard = JointGuard(p.limits())
        self._last_q: list[float] | None = None
        self._last_omega: list[float] | None = None
        serve_safety_reset(
            self,
            self.guard.latch,
            lambda: self.guard.reset(self._last_q, self._last_omega),
            lambda: self.diagnostics.report(
                OK, "safety trip reset", self.sync.tick_time_ns(self.sync.next_tick)
            ),
        )

        self._pub_tau = self.create_publisher(
            Float64MultiArray, "/servo/motor_torques", qos_profile_lockstep
        )
        self._pub_js = self.create_publisher(JointState, "/joint_states", qos_profile_lockstep)
        self.diagnostics = Diagnostics(self)
        inputs = [TickInput("encoders", "/plant/encoders", JointState, lag=0)]
        if p.command_input:
            inputs.append(
                TickInput(
                    "command",
                    "/sequencer/command",
                    Float64MultiArray,
                    lag=1,
                    stamp=view_stamp(ServoCommand),
                )
            )
        names = ", ".join(i.topic for i in inputs)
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
        """A peer left the graph: zero torque from the next tick on, without its command."""
        if not self.peer_fault:
            self.peer_fault = f"node {peer} left the graph"
        if "command" in {i.name for i in self.sync.inputs}:
            self.sync.release("command")

    # ------------------------------------------------------------ parameters
    @property
    def params(self) -> ServoBoardParams:
        """The parameters in force (every set is validated and applied whole)."""
        return self._current()

    def _apply_params(self, p: ServoBoardParams, names: frozenset[str]) -> None:
        self.servo.set_gains(p.gains())
        self.guard.limits = p.limits()

    # ------------------------------------------------------------------ tick
    def _tick(self, k: int, t_ns: int, inputs: Mapping[str, Any]) -> None:
        enc = inputs["encoders"]
        if enc is None:  # wallclock, before the plant's first output
            self._publish(t_ns, [math.nan] * 3, [0.0] * 3, [0.0] * 3)
            return
        if self._wallclock:
            t_ns = stamp_ns(enc.header.stamp)
        q = self._joint_angles(enc)
        if isinstance(q, str):
            self._skipped += 1  # the observer catches up over the missed periods
            self._fault(t_ns, q, [math.nan] * 3)
            return
        omega = self.servo.observe(self._dt * (1 + self._skipped), q)
        self._skipped = 0
        w = omega.tolist()
        self._last_q, self._last_omega = q, w
        if self.peer_fault:
            self.servo.hold_zero()
            self.diagnostics.report(ERROR, f"{self.peer_fault}; zero torque", t_ns)
            self._publish(t_ns, q, w, [0.0, 0.0, 0.0])
            return
        if self.guard.check(t_ns / 1e9, q, w):
            self._tripped(t_ns, q, w)
            return
        cmd = self._command(inputs.get("command"), q, t_ns)
        if isinstance(cmd, str):
            if self.guard.latch.tripped:  # the command watchdog
                self._tripped(t_ns, q, w)
            else:
                self._fault(t_ns, cmd, q)
            return
        out = self.servo.control(
            self._dt, q, omega, cmd.mode, cmd.q_des, cmd.qd_des, cmd.tau_ff, cmd.kv
        )
        if any(out.saturated):
            clipped = [n for n, s in zip(JOINT_NAMES, out.saturated, strict=True) if s]
            self.diagnostics.report(WARN, f"torque limit on {' '.join(clipped)}", t_ns)
        elif self.diagnostics.level != OK:
            self.diagnostics.report(OK, "running", t_ns)
        self._publish(t_ns, q, out.omega.tolist(), out.tau.tolist())

    def _joint_angles(self, enc: Any) -> list[float] | str:
        names = list(enc.name)
        pos = list(enc.position)
        if names != JOINT_NAMES:
            try:
                pos = [pos[names.index(n)] for n in JOINT_NAMES]
            except (ValueError, IndexError):
                return f"/plant/encoders lacks joints of {JOINT_NAMES}: names {names}"
        elif len(pos) != 3:
            return f"/plant/encoders has {len(pos)} positions, expected 3"
        if not all(math.isfinite(x) for x in pos):
            return f"non-finite encoder reading {pos} rad"
        return [float(x) - o for x, o in zip(pos, self._offset, strict=True)]

    def _command(self, msg: Any, q: list[float], t_ns: int) -> ServoCommand | str:
        if msg is None:
            if self._hold is None:
                self._hold = hold_command(0, q)
            if self.params.initial_mode == "zero":
                return _ZERO_COMMAND
            return self._hold
        try:
            cmd: ServoCommand = ServoCommand.from_msg(msg)
        except ViewError as exc:
            return f"malformed /sequencer/command: {exc}"
        values = (*cmd.q_des, *cmd.qd_des, *cmd.tau_ff, *cmd.kv)
        if not all(math.isfinite(x) for x in values):
            return (
                f"non-finite /sequencer/command: q_des {list(cmd.q_des)}, "
                f"qd_des {list(cmd.qd_des)}, tau_ff {list(cmd.tau_ff)}, kv {list(cmd.kv)}"
            )
        if any(x < 0.0 for x in cmd.kv):
            return f"negative velocity-loop gain in /sequencer/command: kv {list(cmd.kv)}"
        if self._wallclock:
            age = (t_ns - cmd.stamp_ns) / self._period_ns
            limit = self.params.command_timeout_ticks
            if age > limit:
                detail = f"/sequencer/command is {age:.0f} ticks old (timeout {limit})"
                self.guard.latch.set("command_timeout", detail, t_ns / 1e9)
                return detail
        return cmd

    def _tripped(self, t_ns: int, q: list[float], omega: list[float]) -> None:
        """Zero torque while a safety trip is latched (reported and logged once per trip)."""
        trip = self.guard.latch.trip
        assert trip is not None
        self.diagnostics.report_trip(trip, "zero torque until ~/reset_safety", t_ns)
        self.servo.hold_zero()
        self._publish(t_ns, q, omega, [0.0, 0.0, 0.0])

    def _fault(self, t_ns: int, reason: str, q: list[float]) -> None:
        self.get_logger().error(f"t = {t_ns / 1e9:.3f} s: {reason}; zero torque")
        self.diagnostics.report(ERROR, reason, t_ns)
        self.servo.hold_zero()
        self._publish(t_ns, q, self.servo.omega.tolist(), [0.0, 0.0, 0.0])

    def _publish(self, t_ns: int, q: list[float], omega: list[float], tau: list[float]) -> None:
        self._pub_tau.publish(view_msg(MotorTorques, t_ns, tau))
        js = JointState(name=JOINT_NAMES, position=q, velocity=omega, effort=tau)
        js.header.stamp = time_msg(t_ns)
        self._pub_js.publish(js)


def hold_command(stamp: int, q: list[float]) -> ServoCommand:
    """A PD hold of joint angles ``q`` (rad) stamped ``stamp`` (ns)."""
    return ServoCommand(stamp, (ServoMode.PD,) * 3, tuple(q), (0.0,) * 3, (0.0,) * 3)


def main(args: list[str] | None = None) -> int:
    """Run the servo board (``ros2 run fg_nodes servo_board``)."""
    return run_node(ServoBoard, args)
