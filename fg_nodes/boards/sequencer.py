"""VME board 3: the sequencer — step sequences, NAC / accommodation, completion and failure.

Inputs (lock-step, lag 0): ``/joint_states`` (q rad, observed ω rad/s) and
``/jr3/wrench`` (f_e = (force.x, force.y, torque.z) in base_link about the
fixture origin, N and N·m). Outputs, stamped t_k:

* ``/sequencer/command`` (``ServoCommand``): ``PD`` hold of the pose a hold/done
  step was entered at; in the align step ``VELOCITY`` mode with
  accommodation q̇_des = J⁻¹(n v0 + A f_e), τ_ff = 0, or NAC q̇_des = ω_des,
  τ_ff = τ_imp = Jᵀ B_des (v_cmd − J ω) (docs/graph.md, Control modes);
* ``/sequencer/fixel_forces`` (``FixelForces``): W⁻¹ f_e, N (completion uses, with
  ``fixel_friction`` > 0, the smallest forces that explain f_e with that friction:
  :func:`fg_nodes.core.sequence.fixel_force_lower_bounds`);
* ``/sequencer/status`` (``DiagnosticArray``, one status ``sequencer``, keys
  ``state`` (step name or idle/failed/aborted), ``step`` (index), ``elapsed`` (s
  since start), ``controller``, ``fixel_forces`` (N, comma separated),
  ``outcome`` ("" / converged / failed / aborted), ``reason``), published on every
  change of state or outcome and every ``status_period`` s;
* ``/diagnostics``: missing or non-finite inputs, rejected commands, lost peers.

Node loss (docs/graph.md): a steady-clock poll of the graph every
``peer_poll_period`` s watches ``peer_nodes`` (default the plant, the servo board
and the JR3 board). When one leaves, the sequence fails with reason ``node <name>
left the graph`` (status published at once), the board stops waiting for that
node's input and commands zero torque (``OFF`` on every joint) from then on.

Services (std_srvs/Trigger): ``~/start``, ``~/step`` (advance to the next step),
``~/abort``. The force strategy and gains are validated at start-up and on every
set (:func:`fg_nodes.core.sequence.validate_strategy`, naming the failing test).
The state machine, the detectors and the fixel forces are in
``fg_nodes.core.sequence``; the control laws in ``fg_nodes.core.control``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from fg_msgs_py.diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from fg_msgs_py.geometry_msgs.msg import WrenchStamped
from fg_msgs_py.rcl_interfaces.msg import SetParametersResult
from fg_msgs_py.sensor_msgs.msg import JointState
from fg_msgs_py.std_msgs.msg import Float64MultiArray
from fg_msgs_py.std_srvs.srv import Trigger
from fg_msgs_py.views import FixelForces, ServoCommand, ServoMode
from fg_nodes.boards._common import ERROR, OK, Diagnostics, PeerWatch, make_lockstep
from fg_nodes.core.control import (
    AccommodationController,
    AccommodationParams,
    ControlError,
    NACController,
    NACParams,
    params_from_sequencer,
)
from fg_nodes.core.kinematics import ArmModel
from fg_nodes.core.sequence import (
    ChatterDetector,
    CompletionDetector,
    Phase,
    SequenceError,
    SequenceMachine,
    StrategyCheck,
    check_fixel_friction,
    fixel_force_lower_bounds,
    fixel_tangent_matrix,
    fixel_wrench_matrix,
    load_sequence,
    resolve_fixel_forces,
    single_b_des,
    validate_strategy,
)
from fg_nodes.runtime import Node, qos_profile_lockstep, time_msg
from fg_nodes.runtime.entry import run_node
from fg_nodes.runtime.lockstep import TickInput
from fg_nodes.runtime.schema import board_schema, declare_schema

__all__ = ["STRATEGY_PARAMETERS", "Sequencer", "SequencerError", "main", "task_gains"]

#: parameters whose change re-runs the strategy validation
#: strategy parameters that may change during an align step (tuning live, as on the
#: thesis' host): the controller keeps its state and uses the new gains from the next tick
LIVE_GAINS = frozenset({"g_v", "b_des", "k_v", "k_des"})

STRATEGY_PARAMETERS = (
    "controller",
    "accommodation_matrix",
    "nominal_twist",
    "nominal_twist_multiple",
    "g_v",
    "b_des",
    "k_v",
    "k_des",
    "nac_space",
    "nac_admittance",
    "nac_compensation_time_constant",
    "max_stable_gain",
    "allow_unstable_gains",
    "fixel_positions",
    "fixel_normals",
    "torque_limit",
)
_DETECTOR_PARAMETERS = (
    "completion_force",
    "fixel_friction",
    "completion_speed",
    "completion_hold",
    "timeout",
    "force_limit",
    "chatter_window",
    "chatter_rate",
    "chatter_amplitude",
    "chatter_hold",
    "sequence",
)


#: which node of the alignment graph produces each lock-step input
_INPUT_PRODUCERS = {"joints": "servo_board", "wrench": "jr3_board"}

#: the command sent once a peer is lost: zero torque (mode OFF) on every joint
_ZERO_TORQUE = (ServoMode.OFF, np.zeros(3), np.zeros(3), np.zeros(3))


def task_gains(values: Mapping[str, Any]) -> dict[str, Any]:
    """``values`` with a single-number ``b_des`` expanded by :func:`single_b_des`."""
    out = dict(values)
    b = out.get("b_des")
    if b is not None and not isinstance(b, list | tuple | np.ndarray):
        out["b_des"] = single_b_des(float(b), out["fixel_positions"])
    return out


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
        self._schema = board_schema("sequencer")
        self._values = declare_schema(self, self._schema)
        values = self._values()
        self.arm = ArmModel.from_urdf()
        self._dt = float(values["tick_period"]) * int(values["period_ticks"])
        self._q_last: np.ndarray | None = None
        try:
            self.check: StrategyCheck = self._validate(values)
            self.machine = self._build_machine(values)
        except (SequenceError, ControlError) as exc:
            raise SequencerError(f"sequencer: {exc}") from exc
        self.add_on_set_parameters_callback(self._check_params)
        self.add_post_set_parameters_callback(self._retune)
        self._q_hold: np.ndarray | None = None
        self._ctrl: AccommodationController | NACController | None = None
        self._t_ns = 0
        self._last_status: tuple[str, str, str] | None = None
        self._last_status_ns = -(10**18)
        self._start_requested = bool(values["autostart"])
        self.fixel_forces = np.zeros(3)
        self._pub_cmd = self.create_publisher(
            Float64MultiArray, "/sequencer/command", qos_profile_lockstep
        )
        self._pub_ff = self.create_publisher(
            Float64MultiArray, "/sequencer/fixel_forces", qos_profile_lockstep
        )
        self._pub_status = self.create_publisher(
            DiagnosticArray, "/sequencer/status", qos_profile_lockstep
        )
        self.diagnostics = Diagnostics(self, "sequencer")
        self.create_service(Trigger, "~/start", self._on_start)
        self.create_service(Trigger, "~/step", self._on_step)
        self.create_service(Trigger, "~/abort", self._on_abort)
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
        self.sync.start()

    def _on_peer_lost(self, peer: str) -> None:
        """A board left the graph: fail the sequence, command zero torque, stop waiting for it."""
        reason = f"node {peer} left the graph"
        if not self.peer_fault:
            self.peer_fault = reason
        self.machine.fail(reason)
        self._ctrl = None
        # the loss is noticed after the last tick ran: it belongs to the next one
        t_ns = self.sync.tick_time_ns(self.sync.next_tick)
        self._publish_status(t_ns, str(self._values()["controller"]), 0.0)
        # stop waiting for what the lost node produced: its input by the board's name, or
        # any input whose topic has no publisher left (renamed or namespaced boards)
        base = peer.rsplit("/", 1)[-1]
        for inp in self.sync.inputs:
            if _INPUT_PRODUCERS.get(inp.name) == base or self.count_publishers(inp.topic) == 0:
                self.sync.release(inp.name)

    # ------------------------------------------------------------------ parameters
    def _jacobian(self, values: Mapping[str, Any]) -> np.ndarray:
        q = self._q_last if self._q_last is not None else np.asarray(values["joint_configuration"])
        return np.asarray(self.arm.jacobian(q), dtype=np.float64)

    def _validate(self, values: Mapping[str, Any]) -> StrategyCheck:
        """Strategy and gains: test 1, test 3, the stability limit; the controller builds."""
        values = task_gains(values)
        controller = str(values["controller"])
        if controller not in ("nac", "accommodation"):
            raise SequenceError(f"controller must be 'nac' or 'accommodation', got {controller!r}")
        W = fixel_wrench_matrix(values["fixel_positions"], values["fixel_normals"])
        check_fixel_friction(
            values["fixel_positions"], values["fixel_normals"], float(values["fixel_friction"])
        )
        v0 = np.asarray(values["nominal_twist"], dtype=np.float64) * int(
            values["nominal_twist_multiple"]
        )
        check = validate_strategy(
            np.asarray(values["accommodation_matrix"], dtype=np.float64),
            v0,
            W,
            self._jacobian(values),
            controller,
            g_v=values["g_v"] if controller == "accommodation" else None,
            b_des=values["b_des"] if controller == "nac" else None,
            max_stable_gain=float(values["max_stable_gain"]),
            allow_unstable_gains=bool(values["allow_unstable_gains"]),
            nac_space=str(values["nac_space"]),
            nac_admittance=str(values["nac_admittance"]),
            compensation_time_constant=float(values["nac_compensation_time_constant"]),
            period=self._dt,
        )
        self._controller_params(values)
        return check

    def _controller_params(self, values: Mapping[str, Any]) -> AccommodationParams | NACParams:
        values = task_gains(values)
        return params_from_sequencer(
            {k: values[k] for k in STRATEGY_PARAMETERS if k in values},
            n=3,
            torque_limit=values["torque_limit"],
        )

    def _build_machine(self, values: Mapping[str, Any]) -> SequenceMachine:
        return SequenceMachine(
            spec=load_sequence(str(values["sequence"])),
            completion=CompletionDetector(
                float(values["completion_force"]),
                float(values["completion_speed"]),
                float(values["completion_hold"]),
            ),
            chatter=ChatterDetector(
                float(values["chatter_window"]),
                float(values["chatter_rate"]),
                float(values["chatter_amplitude"]),
                self._dt,
                float(values["chatter_hold"]),
            ),
            timeout=float(values["timeout"]),
            force_limit=float(values["force_limit"]),
        )

    def _check_params(self, params: list[Any]) -> SetParametersResult:
        """Validate a set together with the current values; reject naming the test."""
        for p in params:
            spec = self._schema.params.get(p.name)
            reason = spec.check(p.value) if spec is not None else ""
            if reason:
                return SetParametersResult(successful=False, reason=reason)
        names = {p.name for p in params}
        values = dict(self._values())
        values.update({p.name: p.value for p in params})
        try:
            if "fixel_friction" in names and not names & set(STRATEGY_PARAMETERS):
                check_fixel_friction(
                    values["fixel_positions"],
                    values["fixel_normals"],
                    float(values["fixel_friction"]),
                )
            if names & set(STRATEGY_PARAMETERS):
                if (
                    self.machine.phase is Phase.RUNNING
                    and self._ctrl is not None
                    and not names <= LIVE_GAINS
                ):
                    return SetParametersResult(
                        successful=False,
                        reason="the force strategy cannot change during an align step; abort"
                        f" first (gains {', '.join(sorted(LIVE_GAINS))} can)",
                    )
                self.check = self._validate(values)
            if names & set(_DETECTOR_PARAMETERS):
                if self.machine.phase is Phase.RUNNING:
                    return SetParametersResult(
                        successful=False,
                        reason="sequence and detector settings cannot change while running",
                    )
                self.machine = self._build_machine(values)
        except (SequenceError, ControlError) as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        except (ValueError, TypeError) as exc:  # a value the numerics cannot take
            names_list = ", ".join(sorted(names))
            return SetParametersResult(successful=False, reason=f"{names_list}: {exc}")
        return SetParametersResult(successful=True, reason="")

    def _retune(self, params: list[Any]) -> None:
        """Gains set during an align step take effect at the next tick; the state is kept."""
        if self._ctrl is not None and {p.name for p in params} & LIVE_GAINS:
            self._ctrl.params = self._controller_params(self._values())

    # ------------------------------------------------------------------ services
    def _on_start(self, request: Any, response: Any) -> Any:
        if self.machine.phase is Phase.RUNNING or self._start_requested:
            response.success = False
            response.message = f"the sequence is already {self.machine.phase.value}"
            return response
        if self.machine.phase is not Phase.IDLE:
            self.machine = self._build_machine(self._values())
        self._start_requested = True
        response.success = True
        response.message = f"sequence {self.machine.spec.name} starts at the next tick"
        return response

    def _on_step(self, request: Any, response: Any) -> Any:
        try:
            name = self.machine.step(self._t_ns / 1e9)
        except SequenceError as exc:
            response.success = False
            response.message = str(exc)
            return response
        self._enter_step()
        response.success = True
        response.message = f"stepped to {name}"
        return response

    def _on_abort(self, request: Any, response: Any) -> Any:
        try:
            self.machine.abort("aborted by request")
        except SequenceError as exc:
            response.success = False
            response.message = str(exc)
            return response
        self._ctrl = None
        self._q_hold = self._q_last
        response.success = True
        response.message = "aborted; holding the current pose"
        return response

    # ------------------------------------------------------------------ tick
    def _enter_step(self) -> None:
        """Set up the step just entered: hold pose or a fresh force-strategy controller."""
        st = self.machine.current
        if st is not None and st.kind == "align" and self.machine.phase is Phase.RUNNING:
            if self._ctrl is not None:
                return  # align after align: the same controller runs on, state and all
            params = self._controller_params(self._values())
            self._ctrl = (
                NACController(params)
                if isinstance(params, NACParams)
                else AccommodationController(params)
            )
        else:
            self._ctrl = None
            self._q_hold = self._q_last

    def _tick(self, k: int, t_ns: int, inputs: Mapping[str, Any]) -> None:
        self._t_ns = t_ns
        t = t_ns / 1e9
        js, wr = inputs["joints"], inputs["wrench"]
        if self.peer_fault:
            self._publish_command(t_ns, _ZERO_TORQUE)
            values = self._values()
            self._publish_status(t_ns, str(values["controller"]), float(values["status_period"]))
            return
        if js is None or wr is None or len(js.position) < 3 or len(js.velocity) < 3:
            self.diagnostics.report(ERROR, "missing /joint_states or /jr3/wrench", t_ns)
            return
        q = np.asarray(js.position[:3], dtype=np.float64)
        w = np.asarray(js.velocity[:3], dtype=np.float64)
        f_e = np.array([wr.wrench.force.x, wr.wrench.force.y, wr.wrench.torque.z])
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(w)) and np.all(np.isfinite(f_e))):
            self.diagnostics.report(ERROR, "non-finite joint state or wrench; holding", t_ns)
            self._publish_command(t_ns, self._hold_command())
            return
        self.diagnostics.report(OK, "ok", t_ns)
        self._q_last = q
        if self._q_hold is None:
            self._q_hold = q.copy()
        values = self._values()
        J = np.asarray(self.arm.jacobian(q), dtype=np.float64)
        yaw = float(self.arm.fixture_pose(q)[2])
        W = fixel_wrench_matrix(values["fixel_positions"], values["fixel_normals"], yaw)
        self.fixel_forces = resolve_fixel_forces(W, f_e)
        speed = float(np.hypot(*(J @ w)[:2]))
        completion_forces = self.fixel_forces
        mu = float(values["fixel_friction"])
        if mu > 0.0 and np.all(self.fixel_forces >= float(values["completion_force"])):
            # only candidates: the friction-aware bound never exceeds W⁻¹ f_e
            T = fixel_tangent_matrix(values["fixel_positions"], values["fixel_normals"], yaw)
            completion_forces = fixel_force_lower_bounds(W, T, f_e, mu)
        if self._start_requested and self.machine.phase is not Phase.RUNNING:
            self._start_requested = False
            self.machine.start(t)
        res = self.machine.update(t, self._dt, f_e, completion_forces, speed)
        if res.entered or (res.phase is not Phase.RUNNING and self._ctrl is not None):
            self._enter_step()
        cmd = self._hold_command()
        ctrl = self._ctrl
        if isinstance(ctrl, NACController):
            H = self.arm.inertia(q)
            if ctrl.omega_des is None:
                ctrl.reset(omega=w)
            ctrl.step(self._dt, q, w, f_e, J, H)
            wd = ctrl.omega_des
            assert wd is not None
            cmd = (ServoMode.VELOCITY, q, wd, ctrl.state.tau_imp)
        elif isinstance(ctrl, AccommodationController):
            ctrl.step(self._dt, q, w, f_e, J)
            cmd = (ServoMode.VELOCITY, q, ctrl.omega_cmd, np.zeros(3))
        self._publish_command(t_ns, cmd)
        self._pub_ff.publish(
            FixelForces(stamp_ns=t_ns, forces=tuple(float(x) for x in self.fixel_forces)).to_msg()
        )
        self._publish_status(t_ns, str(values["controller"]), float(values["status_period"]))

    def _hold_command(self) -> tuple[ServoMode, Any, Any, Any]:
        q = self._q_hold if self._q_hold is not None else np.zeros(3)
        return (ServoMode.PD, q, np.zeros(3), np.zeros(3))

    def _publish_command(self, t_ns: int, cmd: tuple[ServoMode, Any, Any, Any]) -> None:
        mode, q_des, qd_des, tau_ff = cmd
        self._pub_cmd.publish(
            ServoCommand(
                stamp_ns=t_ns,
                mode=(int(mode),) * 3,
                q_des=tuple(float(x) for x in q_des),
                qd_des=tuple(float(x) for x in qd_des),
                tau_ff=tuple(float(x) for x in tau_ff),
            ).to_msg()
        )

    def _publish_status(self, t_ns: int, controller: str, period: float) -> None:
        m = self.machine
        key = (m.state, m.outcome, m.reason)
        due = t_ns - self._last_status_ns >= int(round(period * 1e9))
        if key == self._last_status and not due:
            return
        self._last_status = key
        self._last_status_ns = t_ns
        level = ERROR if m.outcome == "failed" else OK
        st = DiagnosticStatus(
            level=bytes([level]) if isinstance(DiagnosticStatus.OK, bytes) else level,
            name="sequencer",
            message=m.outcome or m.state,
            hardware_id="sequencer",
            values=[
                KeyValue(key="state", value=m.state),
                KeyValue(key="step", value=str(m.index)),
                KeyValue(key="elapsed", value=f"{m.elapsed(t_ns / 1e9):.3f}"),
                KeyValue(key="controller", value=controller),
                KeyValue(key="fixel_forces", value=",".join(f"{f:.4f}" for f in self.fixel_forces)),
                KeyValue(key="outcome", value=m.outcome),
                KeyValue(key="reason", value=m.reason),
            ],
        )
        arr = DiagnosticArray()
        arr.header.stamp = time_msg(t_ns)
        arr.status = [st]
        self._pub_status.publish(arr)


def main(args: list[str] | None = None) -> int:
    """Run the sequencer node."""
    return run_node(Sequencer, args)
