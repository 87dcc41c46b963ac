"""The sequencer's tick as pure numerics: measured q, ω and wrench in, servo references out.

:class:`SequencerCore` is everything VME board 3 computes once per control period T,
without middleware: the fixel forces f = W⁻¹ f_e (eq. 73–74; with ``fixel_friction`` > 0
the smallest forces that explain f_e for completion), the fixture speed, the step
machine (:class:`fg_nodes.core.sequence.SequenceMachine`) and, in an align step, the force
strategy's control law, computed once here:

- accommodation (eq. 11, 24): q̇_des = J⁻¹ (n v0 + A f_e), τ_ff = 0, k_v = G_v;
- NAC (eq. 59–66): q̇_des = ω_des, τ_ff = τ_imp, k_v = K_v.

The result is a :class:`JointReference` per joint (mode, q_des, q̇_des, τ_ff, k_v) that the
servo board applies as τ = k_v (q̇_des − ω̂) + τ_ff at its own rate and clips at its own
limit; NAC's anti-windup follows the torque it reports having applied (the ``effort`` of
:meth:`SequencerCore.tick`). Outside an align step the reference is a PD hold of the pose
the step was entered at; after a lost peer it is zero torque.

Units: rad, rad/s, N, N·m, s; joints (q1, q2, q4); task axes (x, y, θz) in base_link.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fg_nodes.core.control import (
    AccommodationController,
    AccommodationParams,
    NACController,
    NACParams,
)
from fg_nodes.core.kinematics import ArmModel
from fg_nodes.core.modes import ServoMode
from fg_nodes.core.peg import PegInsertion
from fg_nodes.core.safety import SafetyLatch
from fg_nodes.core.sequence import (
    Phase,
    SequenceMachine,
    TickResult,
    fixel_force_lower_bounds,
    fixel_tangent_matrix,
    fixel_wrench_matrix,
    resolve_fixel_forces,
)

FloatArray = NDArray[np.float64]

__all__ = ["JointReference", "SequencerCore", "SequencerSettings", "SequencerTick"]

_ZERO = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class JointReference:
    """What the servo board is told for joints (q1, q2, q4): a mode and its references.

    mode: one :class:`ServoMode` per joint; q_des rad; qd_des rad/s; tau_ff N·m; kv: the
    velocity-loop gain of ``VELOCITY`` mode, N·m·s/rad.
    """

    mode: tuple[ServoMode, ServoMode, ServoMode]
    q_des: tuple[float, float, float]
    qd_des: tuple[float, float, float] = _ZERO
    tau_ff: tuple[float, float, float] = _ZERO
    kv: tuple[float, float, float] = _ZERO

    @staticmethod
    def _vec(x: ArrayLike) -> tuple[float, float, float]:
        a = np.asarray(x, dtype=np.float64).reshape(3)
        return (float(a[0]), float(a[1]), float(a[2]))

    @classmethod
    def hold(cls, q: ArrayLike) -> JointReference:
        """A PD hold of joint angles ``q``."""
        return cls((ServoMode.PD,) * 3, cls._vec(q))

    @classmethod
    def zero_torque(cls) -> JointReference:
        """Zero torque on every joint (mode OFF)."""
        return cls((ServoMode.OFF,) * 3, _ZERO)

    @classmethod
    def velocity(
        cls, q: ArrayLike, qd: ArrayLike, tau_ff: ArrayLike, kv: ArrayLike
    ) -> JointReference:
        """The velocity loop τ = kv (qd − ω̂) + tau_ff on every joint."""
        v = cls._vec
        return cls((ServoMode.VELOCITY,) * 3, v(q), v(qd), v(tau_ff), v(kv))


@dataclass(frozen=True)
class SequencerSettings:
    """What the tick needs besides the step machine.

    strategy: the align step's controller parameters; fixel_positions, fixel_normals: the
    fixels in the fixture frame (m, and the direction of each contact force on the robot);
    fixel_friction: μ assumed for completion (0: W⁻¹ f_e); completion_force: N; period: T, s;
    force_limit: the safety guard's |(f_x, f_y)|, N; back_off_distance: m.
    """

    strategy: AccommodationParams | NACParams
    fixel_positions: tuple[float, ...]
    fixel_normals: tuple[float, ...]
    fixel_friction: float
    completion_force: float
    period: float
    force_limit: float = float("inf")
    back_off_distance: float = 0.0
    #: a fresh peg-in-slot insertion for an insert step (None: the sequence has none)
    insertion: Callable[[], PegInsertion] | None = None


@dataclass(frozen=True)
class SequencerTick:
    """One tick's outputs: the servo reference, the fixel forces (N) and the machine's result."""

    reference: JointReference
    fixel_forces: FloatArray
    result: TickResult


@dataclass
class SequencerCore:
    """The sequencer's state and tick (module docstring)."""

    arm: ArmModel
    machine: SequenceMachine
    settings: SequencerSettings
    start_requested: bool = False
    q_last: FloatArray | None = None
    q_hold: FloatArray | None = None
    controller: AccommodationController | NACController | None = None
    fixel_forces: FloatArray = field(default_factory=lambda: np.zeros(3))
    #: the safety latch (force limit, chatter)
    latch: SafetyLatch = field(default_factory=SafetyLatch)
    #: the last sensed wrench (N, N·m), None before the first tick
    f_last: FloatArray | None = None
    #: the running insert step's insertion (fg_nodes.core.peg), None outside one
    insertion: PegInsertion | None = None

    def jacobian(self, q: ArrayLike | None = None) -> FloatArray:
        """The planar Jacobian d(x, y, θz)/dq at ``q`` (default: the last measured q)."""
        if q is None:
            q = self.q_last
        return np.asarray(self.arm.jacobian(np.asarray(q, dtype=np.float64)), dtype=np.float64)

    def retune(self, settings: SequencerSettings) -> None:
        """New settings; a running controller keeps its state and takes the new gains."""
        self.settings = settings
        ctrl, p = self.controller, settings.strategy
        if ctrl is None:
            return
        if isinstance(p, NACParams) != isinstance(ctrl, NACController):
            raise ValueError("the controller cannot change during an align step")
        ctrl.params = p if self.insertion is None else self._insert_params(p, self.insertion)

    @staticmethod
    def _insert_params(p: Any, ins: PegInsertion) -> Any:
        """The force strategy's parameters with the insertion's A and nominal twist."""
        return dataclasses.replace(p, accommodation_matrix=ins.accommodation, nominal_twist=ins.v0)

    def hold_reference(self) -> JointReference:
        """The PD hold of the pose the current step was entered at (zero torque before any
        pose is known: a hold of a pose the arm is not at would drive it there)."""
        if self.q_hold is None:
            return JointReference.zero_torque()
        return JointReference.hold(self.q_hold)

    def abort(self, reason: str) -> None:
        """Stop the sequence and hold the current pose."""
        self.machine.abort(reason)
        self.controller = None
        self.q_hold = self.q_last

    def pause(self, t: float) -> None:
        """Pause the running sequence at time ``t`` (s) and hold the current pose."""
        self.machine.pause(t)
        self.controller = None
        self.q_hold = self.q_last

    def resume(self, t: float) -> None:
        """Run a paused sequence on from time ``t`` (s); an align step gets a new
        controller (its state starts again from the measured motion)."""
        self.machine.resume(t)
        self._enter_step()

    def fail(self, reason: str) -> None:
        """Fail the sequence (a lost peer); the controller stops."""
        self.machine.fail(reason)
        self.controller = None

    def trip(self, cause: str, detail: str, t: float, force: ArrayLike | None = None) -> bool:
        """Latch a safety trip: fail the sequence, stop the controller, back off the contact
        along ``force`` (default the last sensed wrench). Returns True if the trip is new."""
        if not self.latch.set(cause, detail, t):
            return False
        self.machine.fail(detail, cause)
        self.controller = None
        self.q_hold = self._backed_off(self.f_last if force is None else np.asarray(force))
        return True

    def reset_safety(self) -> tuple[bool, str]:
        """Clear the latch unless the last sensed force is still above the limit."""
        still = ""
        fe = self.f_last
        if fe is not None:
            fmag = float(np.hypot(fe[0], fe[1]))
            if fmag > self.settings.force_limit:
                still = f"|f| = {fmag:.3g} N > {self.settings.force_limit:.3g} N"
        return self.latch.reset(still)

    def _backed_off(self, fe: FloatArray | None) -> FloatArray | None:
        """The last measured pose moved ``back_off_distance`` along the force ``fe``."""
        q, d = self.q_last, self.settings.back_off_distance
        if q is None:
            return None
        fmag = 0.0 if fe is None else float(np.hypot(fe[0], fe[1]))
        if d <= 0.0 or fe is None or fmag <= 0.0:
            return q.copy()
        dx = np.array([d * fe[0] / fmag, d * fe[1] / fmag, 0.0])
        try:
            dq = np.linalg.solve(self.jacobian(q), dx)
        except np.linalg.LinAlgError:  # at a singularity: hold in place
            return q.copy()
        return np.asarray(q + dq, dtype=np.float64)

    def advance(self, t: float) -> str:
        """Move to the next step by hand; returns its name."""
        name = self.machine.step(t)
        self._enter_step()
        return name

    def _enter_step(self) -> None:
        st = self.machine.current
        running = self.machine.phase is Phase.RUNNING
        if st is not None and st.kind == "insert" and running:
            if self.settings.insertion is None:
                self.machine.fail(f"step {st.name}: no peg-in-slot insertion is configured")
                self.controller, self.insertion = None, None
                self.q_hold = self.q_last
                return
            self.insertion = ins = self.settings.insertion()
            p = self._insert_params(self.settings.strategy, ins)
            self.controller = (
                NACController(p) if isinstance(p, NACParams) else AccommodationController(p)
            )
            return
        self.insertion = None
        if st is not None and st.kind == "align" and running:
            if self.controller is not None:
                return  # align after align: the same controller runs on, state and all
            p = self.settings.strategy
            self.controller = (
                NACController(p) if isinstance(p, NACParams) else AccommodationController(p)
            )
        else:
            self.controller = None
            self.q_hold = self.q_last

    def tick(
        self,
        t: float,
        q: ArrayLike,
        omega: ArrayLike,
        f_e: ArrayLike,
        effort: ArrayLike | None = None,
    ) -> SequencerTick:
        """One control period at time ``t`` (s) on finite measurements.

        q: joint angles (rad); omega: observed joint velocities (rad/s); f_e: the wrench on
        the robot (f_x, f_y, m_z) about the fixture origin in base_link (N, N·m); effort:
        the torque (N·m) the servo board applied at this sample, when it reports one.
        """
        s = self.settings
        qv = np.asarray(q, dtype=np.float64)
        w = np.asarray(omega, dtype=np.float64)
        fe = np.asarray(f_e, dtype=np.float64)
        self.q_last = qv
        self.f_last = fe
        if self.q_hold is None:
            self.q_hold = qv.copy()
        fmag = float(np.hypot(fe[0], fe[1]))
        if fmag > s.force_limit and not self.latch.tripped:
            self.trip("force_limit", f"force limit: |f| = {fmag:.3g} N > {s.force_limit:.3g} N", t)
        J = self.jacobian(qv)
        yaw = float(self.arm.fixture_pose(qv)[2])
        W = fixel_wrench_matrix(s.fixel_positions, s.fixel_normals, yaw)
        self.fixel_forces = resolve_fixel_forces(W, fe)
        velocity = (J @ w)[:2]  # the fixture origin's planar velocity, m/s
        completion_forces = self.fixel_forces
        if s.fixel_friction > 0.0 and np.all(self.fixel_forces >= s.completion_force):
            # only candidates: the friction-aware bound never exceeds W⁻¹ f_e
            T = fixel_tangent_matrix(s.fixel_positions, s.fixel_normals, yaw)
            completion_forces = fixel_force_lower_bounds(W, T, fe, s.fixel_friction)
        if self.start_requested and self.machine.phase is not Phase.RUNNING:
            self.start_requested = False
            if not self.latch.tripped:  # a latched trip refuses the start
                self.machine.start(t)
        res = self.machine.update(t, s.period, fe, completion_forces, velocity)
        m = self.machine
        if res.phase is Phase.FAILED and m.cause == "chatter" and not self.latch.tripped:
            self.trip("chatter", m.reason, t, m.chatter.mean())  # away from the mean load
        if res.entered or (res.phase is not Phase.RUNNING and self.controller is not None):
            self._enter_step()
        ins = self.insertion
        if ins is not None and self.controller is not None:
            if ins.tick(self.arm.fixture_pose(qv), fe):
                self.machine.complete(
                    t, "the insertion strategy named the peg on the slot's floor (state 5)"
                )
                self._enter_step()
            else:
                self.controller.params = self._insert_params(self.controller.params, ins)
        ref = self.hold_reference()
        ctrl = self.controller
        if isinstance(ctrl, NACController):
            if ctrl.omega_des is None:
                ctrl.reset(omega=w)
            H = self.arm.inertia(qv)
            ctrl.step(s.period, qv, w, fe, J, H, tau_applied=effort)
            wd = ctrl.omega_des
            assert wd is not None
            ref = JointReference.velocity(qv, wd, ctrl.state.tau_imp, ctrl.params.k_v)
        elif isinstance(ctrl, AccommodationController):
            ctrl.step(s.period, qv, w, fe, J)
            ref = JointReference.velocity(qv, ctrl.omega_cmd, _ZERO, ctrl.params.g_v)
        return SequencerTick(ref, self.fixel_forces.copy(), res)
