"""VME board 3: the sequencer — step sequences, NAC / accommodation, completion and failure.

Inputs (lock-step, lag 0): ``/joint_states`` (q rad, observed ω rad/s) and
``/jr3/wrench`` (f_e = (force.x, force.y, torque.z) in base_link about the
fixture origin, N and N·m). Outputs, stamped t_k:

* ``/sequencer/command`` (``ServoCommand``): ``PD`` hold of the pose a hold/done
  step was entered at; in the align step ``VELOCITY`` mode with
  accommodation q̇_des = J⁻¹(n v0 + A f_e), τ_ff = 0, kv = ``g_v`` (eq. 24), or NAC
  q̇_des = ω_des, τ_ff = τ_imp = Jᵀ B_des (v_cmd − J ω), kv = ``k_v`` (eq. 66)
  (docs/graph.md, Control modes). The velocity-loop gain is the sequencer's: it
  travels in every command and the servo board applies τ = kv (q̇_des − ω̂) + τ_ff,
  clipped at its own ``torque_limit``; NAC's anti-windup follows the torque the
  servo board reports having applied (``/joint_states`` effort), so both act on the
  gain and the limit that the motors see;
* ``/sequencer/fixel_forces`` (``FixelForces``): W⁻¹ f_e, N (completion uses, with
  ``fixel_friction`` > 0, the smallest forces that explain f_e with that friction:
  :func:`fg_nodes.core.sequence.fixel_force_lower_bounds`);
* ``/sequencer/status`` (``DiagnosticArray``, one status ``sequencer``, keys
  ``state`` (step name or idle/paused/failed/aborted), ``step`` (index), ``elapsed``
  (s run since start, pauses left out), ``controller``, ``fixel_forces`` (N, comma separated),
  ``outcome`` ("" / converged / failed / aborted), ``reason``), published on every
  change of state or outcome and every ``status_period`` s;
* ``/diagnostics``: missing or non-finite inputs, rejected commands, lost peers.

Node loss (docs/graph.md): a steady-clock poll of the graph every
``peer_poll_period`` s watches ``peer_nodes`` (default the plant, the servo board
and the JR3 board). When one leaves, the sequence fails with reason ``node <name>
left the graph`` (status published at once), the board stops waiting for that
node's input and commands zero torque (``OFF`` on every joint) from then on.

Safety (``fg_nodes.core.sequencer``): a sensed |(f_x, f_y)| above ``force_limit`` at
any tick, or contact chatter in an align step, trips the sequencer: the sequence fails,
the arm backs off ``back_off_distance`` along the sensed force and holds there. The trip
is latched: it is reported as ERROR ``safety trip: <cause> ...`` on ``/diagnostics``
(keys ``trip``, ``detail``, ``trip_time``) and in the status (key ``safety``), and
``~/start`` is refused until ``~/reset_safety`` clears it, which it refuses while the
force is still above the limit.

Services (std_srvs/Trigger): ``~/start`` (or resume a paused sequence), ``~/step``
(advance to the next step), ``~/pause`` (hold the current pose; the step's clock stops),
``~/abort``, ``~/reset_safety``. The parameters are
:class:`fg_nodes.params.sequencer.SequencerParams`: a set is validated whole (the
model's rules, then the strategy and stability check at the arm's current
configuration, naming the failing test) and applied whole, or refused with nothing
changed.
The state machine, the detectors and the fixel forces are in
``fg_nodes.core.sequence``; the control laws in ``fg_nodes.core.control``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from fg_msgs_py.diagnostic_msgs.msg import DiagnosticArray
from fg_msgs_py.geometry_msgs.msg import WrenchStamped
from fg_msgs_py.sensor_msgs.msg import JointState
from fg_msgs_py.std_msgs.msg import Float64MultiArray
from fg_msgs_py.std_srvs.srv import Trigger
from fg_msgs_py.views import FixelForces, ServoCommand
from fg_nodes.boards._common import (
    ERROR,
    OK,
    Diagnostics,
    PeerWatch,
    contact_state_msg,
    make_lockstep,
    report_wall_timing,
    serve_safety_reset,
    status_array,
    view_msg,
)
from fg_nodes.core.checks import all_finite
from fg_nodes.core.control import (
    AccommodationController,
    ControlError,
    NACController,
    SingularJacobianError,
)
from fg_nodes.core.sequence import (
    ChatterDetector,
    CompletionDetector,
    Phase,
    SequenceError,
    SequenceMachine,
    StrategyCheck,
)
from fg_nodes.core.sequencer import JointReference, SequencerCore
from fg_nodes.loaders import load_arm, load_sequence
from fg_nodes.params import ParamsError, declare_params
from fg_nodes.params.sequencer import LIVE_GAINS, STRATEGY_PARAMETERS, SequencerParams
from fg_nodes.runtime import Node, qos_profile_lockstep
from fg_nodes.runtime.entry import run_node
from fg_nodes.runtime.lockstep import TickInput

__all__ = ["Sequencer", "SequencerError", "main"]

#: parameters of the state machine and its detectors (not changeable while running)
_DETECTOR_PARAMETERS = frozenset(
    {
        "completion_force",
        "completion_speed",
        "completion_hold",
        "timeout",
        "force_limit",
        "chatter_window",
        "chatter_rate",
        "chatter_amplitude",
        "chatter_hold",
        "sequence",
    }
)


#: which node of the alignment graph produces each lock-step input
_INPUT_PRODUCERS = {"joints": "servo_board", "wrench": "jr3_board"}


class SequencerError(ValueError):
    """The sequencer cannot start with its parameters (the message names the test or value)."""


class Sequencer(Node):
    """The sequencer node (``sequencer``); topics, services and units in the module docstring."""

    def __init__(self, **kwargs: Any) -> None:
        """Declare and validate the parameters, build the state machine, start ticking."""
        super().__init__("sequencer", **kwargs)
        try:
            self._build()
        except Exception:
            self.destroy_node()  # a node that cannot start leaves nothing in the graph
            raise

    def _build(self) -> None:
        """Declare the parameters, validate them, create the entities and start ticking."""
        self.arm = load_arm()
        self.core: SequencerCore | None = None
        try:
            self._current = declare_params(
                self, SequencerParams, check=self._check_params, apply=self._apply_params
            )
            p = self._current()
            self.check: StrategyCheck = p.strategy_check(self._jacobian(p))
            self.core = SequencerCore(
                self.arm, self._build_machine(p), p.settings(), start_requested=p.autostart
            )
        except (ParamsError, SequenceError, ControlError) as exc:
            raise SequencerError(f"sequencer: {str(exc).removeprefix('sequencer: ')}") from exc
        values = p.values()
        self._t_ns = 0
        self._last_status: tuple[str, str, str, str] | None = None
        self._last_status_ns = -(10**18)
        self._pub_cmd = self.create_publisher(
            Float64MultiArray, "/sequencer/command", qos_profile_lockstep
        )
        self._pub_ff = self.create_publisher(
            Float64MultiArray, "/sequencer/fixel_forces", qos_profile_lockstep
        )
        self._pub_status = self.create_publisher(
            DiagnosticArray, "/sequencer/status", qos_profile_lockstep
        )
        #: the contact states an insert step names (only for a sequence with one)
        self._pub_estimate = (
            self.create_publisher(
                Float64MultiArray, "/sequencer/contact_estimate", qos_profile_lockstep
            )
            if any(st.kind == "insert" for st in self.machine.spec.steps)
            else None
        )
        self._estimates = 0
        self.diagnostics = Diagnostics(self, "sequencer")
        self.create_service(Trigger, "~/start", self._on_start)
        self.create_service(Trigger, "~/step", self._on_step)
        self.create_service(Trigger, "~/abort", self._on_abort)
        self.create_service(Trigger, "~/pause", self._on_pause)
        serve_safety_reset(self, self._core.latch, self._core.reset_safety)
        self.sync = make_lockstep(
            self,
            values,
            [
                TickInput("joints", "/joint_states", JointState, lag=0),
                TickInput("wrench", "/jr3/wrench", WrenchStamped, lag=0),
            ],
            self._tick,
            autostart=False,
        )
        self.peer_fault = ""
        self.peers = PeerWatch.for_board(
            self, values, self.diagnostics, self.sync, self._on_peer_lost
        )
        report_wall_timing(self, self.sync, self.diagnostics)
        self.sync.start()

    def _on_peer_lost(self, peer: str) -> None:
        """A board left the graph: fail the sequence, command zero torque, stop waiting for it."""
        reason = f"node {peer} left the graph"
        if not self.peer_fault:
            self.peer_fault = reason
        self._core.fail(reason)
        # the loss is noticed after the last tick ran: it belongs to the next one
        t_ns = self.sync.tick_time_ns(self.sync.next_tick)
        self._publish_status(t_ns, self.params.controller, 0.0)
        # stop waiting for what the lost node produced: its input by the board's name, or
        # any input whose topic has no publisher left (renamed or namespaced boards)
        base = peer.rsplit("/", 1)[-1]
        for inp in self.sync.inputs:
            if _INPUT_PRODUCERS.get(inp.name) == base or self.count_publishers(inp.topic) == 0:
                self.sync.release(inp.name)

    # ------------------------------------------------------------------ parameters
    @property
    def params(self) -> SequencerParams:
        """The parameters in force (typed; every set is validated and applied whole)."""
        return self._current()

    @property
    def _core(self) -> SequencerCore:
        assert self.core is not None
        return self.core

    @property
    def machine(self) -> SequenceMachine:
        """The step machine (state, step, outcome)."""
        return self._core.machine

    @property
    def fixel_forces(self) -> np.ndarray:
        """The fixel forces W⁻¹ f_e of the last tick, N."""
        return self._core.fixel_forces

    @property
    def _ctrl(self) -> AccommodationController | NACController | None:
        return None if self.core is None else self.core.controller

    def _jacobian(self, p: SequencerParams) -> np.ndarray:
        """J at the arm's last measured configuration (``joint_configuration`` before one)."""
        q = None if self.core is None else self.core.q_last
        return self.arm.jacobian(p.joint_configuration if q is None else q)

    def _build_machine(self, p: SequencerParams) -> SequenceMachine:
        return SequenceMachine(
            spec=load_sequence(p.sequence),
            completion=CompletionDetector(
                p.completion_force, p.completion_speed, p.completion_hold
            ),
            chatter=ChatterDetector(
                p.chatter_window, p.chatter_rate, p.chatter_amplitude, p.period, p.chatter_hold
            ),
            timeout=p.timeout,
            force_limit=p.force_limit,
        )

    def _check_params(self, p: SequencerParams, names: frozenset[str]) -> str:
        """The rules on the board's state; the strategy check at the current configuration."""
        running = self.machine.active
        live = self.machine.phase is Phase.RUNNING and self._ctrl is not None
        if names & STRATEGY_PARAMETERS and live and not names <= LIVE_GAINS:
            return (
                "the force strategy cannot change during an align step; abort"
                f" first (gains {', '.join(sorted(LIVE_GAINS))} can)"
            )
        if names & _DETECTOR_PARAMETERS and running:
            return "sequence and detector settings cannot change while running"
        try:
            if names & STRATEGY_PARAMETERS:
                p.strategy_check(self._jacobian(p))
            if names & _DETECTOR_PARAMETERS:
                self._build_machine(p)
        except (SequenceError, ControlError) as exc:
            return str(exc)
        return ""

    def _apply_params(self, p: SequencerParams, names: frozenset[str]) -> None:
        """An accepted set: new check, machine or gains (live gains from the next tick)."""
        if names & STRATEGY_PARAMETERS:
            self.check = p.strategy_check(self._jacobian(p))
        if names & _DETECTOR_PARAMETERS:
            self._core.machine = self._build_machine(p)
        self._core.retune(p.settings())

    # ------------------------------------------------------------------ services
    def _on_start(self, request: Any, response: Any) -> Any:
        core = self._core
        trip = core.latch.trip
        if trip is not None:
            response.success = False
            response.message = (
                f"a safety trip is latched ({trip.describe()}): call ~/reset_safety first"
            )
            return response
        if core.machine.phase is Phase.PAUSED:
            core.resume(self._t_ns / 1e9)
            response.success = True
            response.message = f"sequence {self.machine.spec.name} resumed in {self.machine.state}"
            return response
        if core.machine.phase is Phase.RUNNING or core.start_requested:
            response.success = False
            response.message = f"the sequence is already {core.machine.phase.value}"
            return response
        if core.machine.phase is not Phase.IDLE:
            core.machine = self._build_machine(self.params)
        core.start_requested = True
        response.success = True
        response.message = f"sequence {self.machine.spec.name} starts at the next tick"
        return response

    @staticmethod
    def _answer(response: Any, action: Callable[[], str]) -> Any:
        """Run a machine request: its message on success, the SequenceError's otherwise."""
        try:
            message = action()
        except SequenceError as exc:
            response.success, response.message = False, str(exc)
            return response
        response.success, response.message = True, message
        return response

    def _on_step(self, request: Any, response: Any) -> Any:
        def step() -> str:
            return f"stepped to {self._core.advance(self._t_ns / 1e9)}"

        return self._answer(response, step)

    def _on_pause(self, request: Any, response: Any) -> Any:
        def pause() -> str:
            self._core.pause(self._t_ns / 1e9)
            step = self.machine.current.name if self.machine.current else "-"
            return f"paused in {step}; holding the current pose (~/start resumes)"

        return self._answer(response, pause)

    def _on_abort(self, request: Any, response: Any) -> Any:
        def abort() -> str:
            self._core.abort("aborted by request")
            return "aborted; holding the current pose"

        return self._answer(response, abort)

    # ------------------------------------------------------------------ tick
    def _tick(self, k: int, t_ns: int, inputs: Mapping[str, Any]) -> None:
        self._t_ns = t_ns
        js, wr = inputs["joints"], inputs["wrench"]
        p = self.params
        if self.peer_fault:
            self._publish_command(t_ns, JointReference.zero_torque())
            self._publish_status(t_ns, p.controller, p.status_period)
            return
        if js is None or wr is None or len(js.position) < 3 or len(js.velocity) < 3:
            # still a command for this tick (the servo board waits for it): hold
            self.diagnostics.report(ERROR, "missing /joint_states or /jr3/wrench; holding", t_ns)
            self._publish_command(t_ns, self._core.hold_reference())
            return
        q = np.asarray(js.position[:3], dtype=np.float64)
        w = np.asarray(js.velocity[:3], dtype=np.float64)
        f_e = np.array([wr.wrench.force.x, wr.wrench.force.y, wr.wrench.torque.z])
        if not (all_finite(q) and all_finite(w) and all_finite(f_e)):
            self.diagnostics.report(ERROR, "non-finite joint state or wrench; holding", t_ns)
            self._publish_command(t_ns, self._core.hold_reference())
            return
        effort = js.effort[:3] if len(js.effort) >= 3 else None
        try:
            out = self._core.tick(t_ns / 1e9, q, w, f_e, effort)
        except SingularJacobianError as exc:  # a reading at the arm's singular pose
            self.diagnostics.report(ERROR, f"the law cannot be computed here: {exc}; holding", t_ns)
            self._publish_command(t_ns, self._core.hold_reference())
            return
        trip = self._core.latch.trip
        if trip is None:
            self.diagnostics.report(OK, "ok", t_ns)
        else:
            self.diagnostics.report_trip(trip, "backed off, holding until ~/reset_safety", t_ns)
        self._publish_command(t_ns, out.reference)
        self._pub_ff.publish(view_msg(FixelForces, t_ns, out.fixel_forces.tolist()))
        ins = self._core.insertion
        fresh = ins is not None and ins.last is not None and len(ins.estimated) != self._estimates
        if self._pub_estimate is not None and ins is not None and fresh:
            self._estimates = len(ins.estimated)
            e = ins.estimate_in_base()
            self._pub_estimate.publish(
                contact_state_msg(t_ns, e.state, e.confidence, e.points, e.normals)
            )
        self._publish_status(t_ns, p.controller, p.status_period)

    def _publish_command(self, t_ns: int, ref: JointReference) -> None:
        modes = tuple(float(int(m)) for m in ref.mode)
        values = (*modes, *ref.q_des, *ref.qd_des, *ref.tau_ff, *ref.kv)
        self._pub_cmd.publish(view_msg(ServoCommand, t_ns, values))

    def _publish_status(self, t_ns: int, controller: str, period: float) -> None:
        m = self.machine
        trip = self._core.latch.trip
        safety = "" if trip is None else trip.describe()
        key = (m.state, m.outcome, m.reason, safety)
        due = t_ns - self._last_status_ns >= int(round(period * 1e9))
        if key == self._last_status and not due:
            return
        self._last_status = key
        self._last_status_ns = t_ns
        level = ERROR if m.outcome == "failed" else OK
        values = {
            "state": m.state,
            "step": str(m.index),
            "elapsed": f"{m.elapsed(t_ns / 1e9):.3f}",
            "controller": controller,
            "fixel_forces": ",".join(f"{f:.4f}" for f in self.fixel_forces),
            "outcome": m.outcome,
            "reason": m.reason,
            "safety": safety,
        }
        message = m.outcome or m.state
        self._pub_status.publish(status_array(level, "sequencer", message, t_ns, values))


def main(args: list[str] | None = None) -> int:
    """Run the sequencer node."""
    return run_node(Sequencer, args)
