"""Servo-level control laws: joint loops, accommodation control and natural admittance control.

Every law is a small object: an immutable, validated parameter set (a frozen
dataclass) and a controller holding the mutable state, with ``reset(...)`` and
``step(dt, ...)`` returning motor torques (N·m per joint; N for a prismatic
joint). The kinematics is passed in by the caller as arrays at every step (the
Jacobian ``J`` = d(x, y, θz)/d(q) and the joint-space inertia ``H``); nothing
here imports a robot model or any middleware.

Conventions: joint vectors have ``n`` entries (the planar AdeptOne task uses
q = (q1, q2, q4), so n = 3); task-space vectors have ``m`` entries over
(x, y, θz) in ``base_link`` (m = 3). The wrench ``f_e`` = (f_x, f_y, m_z) is the
wrench exerted ON the robot by the environment, in N and N·m; twists are
(v_x, v_y, ω_z) in m/s and rad/s. ``f_e`` must be expressed at the point whose
velocity ``J`` returns, so that Jᵀ f_e is the equivalent joint torque.

Control laws as reconstructed from Mathewson's thesis (equation numbers are the
thesis')::

    (11)  v_cmd = v0 + A f_e                     force strategy: nominal twist plus
                                                 accommodation of the sensed wrench
    (24)  τ_m = G_v (J⁻¹ v_cmd − ω)              accommodation control: a joint
                                                 velocity loop on the commanded twist
    (26)  G_A = J⁻¹ A J⁻ᵀ,  (28) G_τ = G_v G_A   torque-feedback gain whose product
                                                 is limited for contact stability

    Natural admittance control, Cartesian form:
    (59)  v_cmd = v0 + A f_e                     the same force strategy as (11)
    (60)  f_imp = B_des (v_cmd − J ω) [+ K_des (x_des − x)]
    (61)  τ_imp = Jᵀ f_imp
    (62)  τ_e = Jᵀ f_e                           equivalent joint torque of f_e
    (63)  H ω̇ = τ_imp + τ_e                      idealised natural (frictionless,
                                                 Coriolis-free, planar) dynamics
    (64)  ω̇_des = H⁻¹ (τ_imp + Jᵀ f_e)
    (65)  ω_des ← ω_des + T ω̇_des                first-order Euler at the servo period T
    (66)  τ_m = τ_imp + K_v (ω_des − ω)          high inner velocity gain K_v
    Joint-space form:
    (68)  τ_imp = B_des,j (J⁻¹ v_cmd − ω) [+ K_des,j (q_des − q)]
          then (64)–(66) as above.

    One degree of freedom, m ẍ = f_m + f_e (51): the equilibrium contact force
    is f_e = −g_v v0 / (1 + g_v g_A) under accommodation (55) and
    f_e = −b_des v0 / (1 + b_des g_A) under NAC (58), independent of k_v.

Reconstruction notes. The thesis text lost its equations; the forms above follow
its prose, and the equation labels are placed as well as the extracted text
allows (it also refers to "τ_imp as in (63) from (61) and (62)", so the labels of
(60)–(63) may be shifted by one). In section 4.3 the velocity command of NAC is "our desired force
strategy" from (11), so the accommodation matrix A of the force-guided
strategy enters NAC only through v_cmd, and B_des then sets how hard the
robot is pushed towards v_cmd ("B_des performs a similar function in (57) as
g_v does in (54)"). For the impedance tests of section 4.4 the thesis uses a
zero velocity command and a static desired pose, i.e. v0 = 0, A = 0 and a
stiffness K_des; that is the ``k_des`` option. The thesis does not say what
happens when the motors saturate; here the desired velocity is
back-calculated so that the unsaturated command equals the saturated torque
(ω_des = ω + (τ_sat − τ_imp)/K_v on the saturated joints), so ω_des cannot run
away while the motor is at its limit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fg_nodes.core.checks import as_matrix, as_vector, read_only

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

__all__ = [
    "AccommodationController",
    "AccommodationParams",
    "ControlError",
    "DirectTorqueController",
    "DirectTorqueParams",
    "NACController",
    "NACParams",
    "PDController",
    "PDParams",
    "PIDController",
    "PIDParams",
    "SingularJacobianError",
    "VelocityLoopController",
    "VelocityLoopParams",
    "saturate",
]

#: Jacobians with a condition number above this are treated as singular.
MAX_JACOBIAN_CONDITION = 1e8


class ControlError(ValueError):
    """A control parameter or input is malformed (wrong shape, non-finite, negative gain, ...)."""


class SingularJacobianError(ControlError):
    """The Jacobian (or inertia) passed to a controller cannot be inverted."""


# ----------------------------------------------------------------------------- helpers


def _as_vector(value: ArrayLike, n: int | None, name: str, *, nonneg: bool = False) -> FloatArray:
    """``value`` as a finite float vector of length ``n`` (scalars broadcast); ControlError."""
    return as_vector(value, n, name, ControlError, nonneg=nonneg)


def _as_matrix(value: ArrayLike, rows: int, cols: int, name: str) -> FloatArray:
    """``value`` as a finite (rows, cols) float matrix (flat row-major accepted); ControlError."""
    return as_matrix(value, rows, cols, name, ControlError)


_freeze = read_only


def _check_dt(dt: float) -> float:
    """Validate a servo period ``dt`` in seconds."""
    dt = float(dt)
    if not np.isfinite(dt) or dt <= 0.0:
        raise ControlError(f"dt must be a positive finite time in seconds, got {dt}")
    return dt


def _limits(torque_limit: ArrayLike | None, n: int) -> FloatArray:
    """Per-joint torque limits (N·m); ``None`` means unlimited (inf)."""
    if torque_limit is None:
        return np.full(n, np.inf)
    arr = np.asarray(torque_limit, dtype=np.float64)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise ControlError(f"torque_limit must have shape ({n},) or be a scalar, got {arr.shape}")
    if np.any(np.isnan(arr)) or np.any(arr <= 0.0):
        raise ControlError(f"torque_limit must be > 0 (inf allowed), got {arr}")
    return arr.copy()


def condition_number(M: FloatArray) -> float:
    """The 2-norm condition number σ_max/σ_min of a square matrix, as ``np.linalg.cond``
    gives it (inf when singular or not finite), from one singular value decomposition."""
    try:
        sv = np.linalg.svd(M, compute_uv=False)
    except np.linalg.LinAlgError:
        return math.inf
    smax, smin = float(sv[0]), float(sv[-1])
    return smax / smin if smin > 0.0 and math.isfinite(smax) else math.inf


def _solve(M: FloatArray, b: FloatArray, name: str) -> FloatArray:
    """Solve M x = b, raising SingularJacobianError naming ``name`` when M is singular."""
    cond = condition_number(M)
    if not math.isfinite(cond) or cond > MAX_JACOBIAN_CONDITION:
        raise SingularJacobianError(f"{name} is singular (condition number {cond:.3g})")
    try:
        return np.asarray(np.linalg.solve(M, b), dtype=np.float64)
    except np.linalg.LinAlgError as exc:
        raise SingularJacobianError(f"{name} is singular") from exc


def saturate(tau: ArrayLike, limit: ArrayLike) -> tuple[FloatArray, BoolArray]:
    """Clip torques ``tau`` (N·m) to ±``limit`` (N·m) per joint.

    Returns the clipped torques and a boolean mask, True where a joint was clipped.
    """
    t = np.asarray(tau, dtype=np.float64)
    lim = np.asarray(limit, dtype=np.float64)
    clipped = np.clip(t, -lim, lim)
    return clipped, np.asarray(np.abs(t) > lim, dtype=np.bool_)


def _state_vector(value: ArrayLike, n: int, name: str) -> FloatArray:
    """Validate a per-joint state/input vector of length ``n``."""
    return _as_vector(value, n, name)


class _Saturating:
    """Mixin holding the saturation report of the last step."""

    n: int

    def _init_report(self) -> None:
        self.saturated: BoolArray = np.zeros(self.n, dtype=np.bool_)
        self.unsaturated_torque: FloatArray = np.zeros(self.n)

    def reset(self) -> None:
        """Clear the saturation report (stateless loops have nothing else to reset)."""
        self._init_report()

    @property
    def any_saturated(self) -> bool:
        """True if any joint torque was clipped at the last step."""
        return bool(np.any(self.saturated))

    def _report(self, tau: FloatArray, limit: FloatArray) -> FloatArray:
        self.unsaturated_torque = tau.copy()
        out, self.saturated = saturate(tau, limit)
        return out


# ----------------------------------------------------------------------------- joint loops


@dataclass(frozen=True)
class PDParams:
    """PD joint position loop τ = K_p (q_des − q) + K_d (ω_des − ω) + τ_ff.

    kp: N·m/rad per joint; kd: N·m·s/rad per joint; torque_limit: N·m per joint
    (None = unlimited). Scalars broadcast to ``n`` joints.
    """

    kp: FloatArray
    kd: FloatArray
    torque_limit: FloatArray

    @classmethod
    def create(
        cls, n: int, kp: ArrayLike, kd: ArrayLike, torque_limit: ArrayLike | None = None
    ) -> PDParams:
        """Build validated PD gains for ``n`` joints (kp N·m/rad, kd N·m·s/rad, limits N·m)."""
        return cls(
            kp=_freeze(_as_vector(kp, n, "kp", nonneg=True)),
            kd=_freeze(_as_vector(kd, n, "kd", nonneg=True)),
            torque_limit=_freeze(_limits(torque_limit, n)),
        )

    @property
    def n(self) -> int:
        """Number of joints."""
        return int(self.kp.shape[0])


class PDController(_Saturating):
    """PD joint position loop with per-joint torque limits; stateless apart from the report."""

    def __init__(self, params: PDParams) -> None:
        """Wrap PD ``params``."""
        self.params = params
        self.n = params.n
        self._init_report()

    def step(
        self,
        dt: float,
        q: ArrayLike,
        omega: ArrayLike,
        q_des: ArrayLike,
        omega_des: ArrayLike | None = None,
        tau_ff: ArrayLike | None = None,
    ) -> FloatArray:
        """Return motor torques (N·m) for joint angles ``q`` (rad), velocities ``omega`` (rad/s).

        ``q_des`` (rad), ``omega_des`` (rad/s, default 0) and the feed-forward torque
        ``tau_ff`` (N·m, default 0) are the references. ``dt`` (s) is validated only.
        """
        _check_dt(dt)
        n = self.n
        e = _state_vector(q_des, n, "q_des") - _state_vector(q, n, "q")
        wd = np.zeros(n) if omega_des is None else _state_vector(omega_des, n, "omega_des")
        de = wd - _state_vector(omega, n, "omega")
        ff = np.zeros(n) if tau_ff is None else _state_vector(tau_ff, n, "tau_ff")
        tau = self.params.kp * e + self.params.kd * de + ff
        return self._report(tau, self.params.torque_limit)


@dataclass(frozen=True)
class PIDParams:
    """PID joint position loop τ = K_p e + K_i ∫e dt + K_d ė + τ_ff, e = q_des − q.

    kp: N·m/rad; ki: N·m/(rad·s); kd: N·m·s/rad; torque_limit: N·m per joint;
    integral_limit: bound on the integral torque |K_i ∫e| in N·m per joint
    (None = unbounded). Anti-windup: the integrator is frozen on a saturated
    joint whenever integrating would drive it further into saturation
    (conditional integration), and clamped to ``integral_limit``.
    """

    kp: FloatArray
    ki: FloatArray
    kd: FloatArray
    torque_limit: FloatArray
    integral_limit: FloatArray

    @classmethod
    def create(
        cls,
        n: int,
        kp: ArrayLike,
        ki: ArrayLike,
        kd: ArrayLike,
        torque_limit: ArrayLike | None = None,
        integral_limit: ArrayLike | None = None,
    ) -> PIDParams:
        """Build validated PID gains for ``n`` joints (units as in the class docstring)."""
        return cls(
            kp=_freeze(_as_vector(kp, n, "kp", nonneg=True)),
            ki=_freeze(_as_vector(ki, n, "ki", nonneg=True)),
            kd=_freeze(_as_vector(kd, n, "kd", nonneg=True)),
            torque_limit=_freeze(_limits(torque_limit, n)),
            integral_limit=_freeze(_limits(integral_limit, n)),
        )

    @property
    def n(self) -> int:
        """Number of joints."""
        return int(self.kp.shape[0])


class PIDController(_Saturating):
    """PID joint position loop with anti-windup and per-joint torque limits."""

    def __init__(self, params: PIDParams) -> None:
        """Wrap PID ``params``; the integrator starts at zero."""
        self.params = params
        self.n = params.n
        self.reset()

    def reset(self, integral_torque: ArrayLike | None = None) -> None:
        """Reset the integral torque K_i ∫e (N·m, default zero) and the saturation report."""
        self._init_report()
        self.integral_torque: FloatArray = (
            np.zeros(self.n)
            if integral_torque is None
            else _state_vector(integral_torque, self.n, "integral_torque")
        )

    def step(
        self,
        dt: float,
        q: ArrayLike,
        omega: ArrayLike,
        q_des: ArrayLike,
        omega_des: ArrayLike | None = None,
        tau_ff: ArrayLike | None = None,
    ) -> FloatArray:
        """Return motor torques (N·m); arguments as for :meth:`PDController.step`, ``dt`` in s."""
        dt = _check_dt(dt)
        p = self.params
        n = self.n
        e = _state_vector(q_des, n, "q_des") - _state_vector(q, n, "q")
        wd = np.zeros(n) if omega_des is None else _state_vector(omega_des, n, "omega_des")
        de = wd - _state_vector(omega, n, "omega")
        ff = np.zeros(n) if tau_ff is None else _state_vector(tau_ff, n, "tau_ff")
        base = p.kp * e + p.kd * de + ff
        trial = np.clip(self.integral_torque + p.ki * e * dt, -p.integral_limit, p.integral_limit)
        tau_trial = base + trial
        # Conditional integration: keep the old integral where the new one would push a
        # saturated joint deeper into its limit.
        pushing = (np.abs(tau_trial) > p.torque_limit) & (
            np.sign(trial - self.integral_torque) == np.sign(tau_trial)
        )
        self.integral_torque = np.where(pushing, self.integral_torque, trial)
        return self._report(base + self.integral_torque, p.torque_limit)


@dataclass(frozen=True)
class VelocityLoopParams:
    """Joint velocity loop τ = G_v (ω_cmd − ω) + τ_ff.

    g_v: N·m·s/rad per joint (diagonal G_v); torque_limit: N·m per joint.
    """

    g_v: FloatArray
    torque_limit: FloatArray

    @classmethod
    def create(
        cls, n: int, g_v: ArrayLike, torque_limit: ArrayLike | None = None
    ) -> VelocityLoopParams:
        """Build a validated velocity loop for ``n`` joints (g_v N·m·s/rad, limits N·m)."""
        return cls(
            g_v=_freeze(_as_vector(g_v, n, "g_v", nonneg=True)),
            torque_limit=_freeze(_limits(torque_limit, n)),
        )

    @property
    def n(self) -> int:
        """Number of joints."""
        return int(self.g_v.shape[0])


class VelocityLoopController(_Saturating):
    """Joint velocity loop with per-joint torque limits."""

    def __init__(self, params: VelocityLoopParams) -> None:
        """Wrap velocity-loop ``params``."""
        self.params = params
        self.n = params.n
        self._init_report()

    def step(
        self,
        dt: float,
        omega: ArrayLike,
        omega_cmd: ArrayLike,
        tau_ff: ArrayLike | None = None,
    ) -> FloatArray:
        """Return torques (N·m) driving joint velocities ``omega`` towards ``omega_cmd`` (rad/s)."""
        _check_dt(dt)
        n = self.n
        ff = np.zeros(n) if tau_ff is None else _state_vector(tau_ff, n, "tau_ff")
        err = _state_vector(omega_cmd, n, "omega_cmd") - _state_vector(omega, n, "omega")
        return self._report(self.params.g_v * err + ff, self.params.torque_limit)


@dataclass(frozen=True)
class DirectTorqueParams:
    """Direct torque mode: the commanded torque passes through, clipped to torque_limit (N·m)."""

    torque_limit: FloatArray

    @classmethod
    def create(cls, n: int, torque_limit: ArrayLike | None = None) -> DirectTorqueParams:
        """Build a direct-torque pass-through for ``n`` joints with limits in N·m."""
        return cls(torque_limit=_freeze(_limits(torque_limit, n)))

    @property
    def n(self) -> int:
        """Number of joints."""
        return int(self.torque_limit.shape[0])


class DirectTorqueController(_Saturating):
    """Direct torque command with per-joint torque limits."""

    def __init__(self, params: DirectTorqueParams) -> None:
        """Wrap direct-torque ``params``."""
        self.params = params
        self.n = params.n
        self._init_report()

    def step(self, dt: float, tau_cmd: ArrayLike) -> FloatArray:
        """Return ``tau_cmd`` (N·m) clipped to the torque limits."""
        _check_dt(dt)
        tau = _state_vector(tau_cmd, self.n, "tau_cmd")
        return self._report(tau, self.params.torque_limit)


# ----------------------------------------------------------------------------- force strategy


def _strategy(
    A: ArrayLike | None, v0: ArrayLike, m: int | None
) -> tuple[FloatArray, FloatArray, int]:
    """Validate the nominal twist v0 (m/s, rad/s) and accommodation matrix A ((m/s)/N)."""
    v = _as_vector(v0, m, "nominal_twist")
    m_ = int(v.shape[0])
    Am = np.zeros((m_, m_)) if A is None else _as_matrix(A, m_, m_, "accommodation_matrix")
    return Am, v, m_


@dataclass(frozen=True)
class AccommodationParams:
    """Accommodation control, thesis eq. (11) and (24).

    accommodation_matrix: A (m×m), maps wrench (N, N·m) to twist (m/s, rad/s);
    nominal_twist: v0 (m,) in m/s and rad/s (already multiplied by any nominal
    twist multiple); g_v: diagonal velocity gains G_v (n,) in N·m·s/rad;
    torque_limit: N·m per joint.
    """

    accommodation_matrix: FloatArray
    nominal_twist: FloatArray
    g_v: FloatArray
    torque_limit: FloatArray

    @classmethod
    def create(
        cls,
        accommodation_matrix: ArrayLike | None,
        nominal_twist: ArrayLike,
        g_v: ArrayLike,
        n: int | None = None,
        torque_limit: ArrayLike | None = None,
    ) -> AccommodationParams:
        """Build validated parameters; ``n`` (joints) defaults to the task dimension m."""
        A, v0, m = _strategy(accommodation_matrix, nominal_twist, None)
        nj = m if n is None else int(n)
        return cls(
            accommodation_matrix=_freeze(A),
            nominal_twist=_freeze(v0),
            g_v=_freeze(_as_vector(g_v, nj, "g_v", nonneg=True)),
            torque_limit=_freeze(_limits(torque_limit, nj)),
        )

    @property
    def n(self) -> int:
        """Number of joints."""
        return int(self.g_v.shape[0])

    @property
    def m(self) -> int:
        """Task-space dimension."""
        return int(self.nominal_twist.shape[0])


def _check_jacobian(J: ArrayLike, m: int, n: int) -> FloatArray:
    """Validate a square task Jacobian (m×n, m = n), d(x, y, θ)/dq."""
    Jm = _as_matrix(J, m, n, "J")
    if m != n:
        raise ControlError(f"J must be square (non-redundant arm), got ({m}, {n})")
    return Jm


class AccommodationController(_Saturating):
    """Accommodation control τ_m = G_v (J⁻¹ (v0 + A f_e) − ω), eq. (11), (24).

    After each step ``v_cmd`` (m/s, rad/s) and ``omega_cmd`` (rad/s) hold the
    commands used, and ``saturated`` flags the clipped joints.
    """

    def __init__(self, params: AccommodationParams) -> None:
        """Wrap accommodation ``params``."""
        self.params = params
        self.n = params.n
        self.reset()

    def reset(self) -> None:
        """Clear the last commands and the saturation report."""
        self._init_report()
        self.v_cmd: FloatArray = self.params.nominal_twist.copy()
        self.omega_cmd: FloatArray = np.zeros(self.n)

    def step(
        self, dt: float, q: ArrayLike, omega: ArrayLike, f_e: ArrayLike, J: ArrayLike
    ) -> FloatArray:
        """Return motor torques (N·m).

        q: joint angles (rad, validated only); omega: joint velocities (rad/s);
        f_e: sensed wrench on the robot (N, N·m); J: task Jacobian d(x, y, θ)/dq.
        """
        _check_dt(dt)
        p = self.params
        _state_vector(q, self.n, "q")
        w = _state_vector(omega, self.n, "omega")
        fe = _as_vector(f_e, p.m, "f_e")
        Jm = _check_jacobian(J, p.m, self.n)
        self.v_cmd = p.nominal_twist + p.accommodation_matrix @ fe
        self.omega_cmd = _solve(Jm, self.v_cmd, "J")
        return self._report(p.g_v * (self.omega_cmd - w), p.torque_limit)


# ----------------------------------------------------------------------------- NAC


@dataclass(frozen=True)
class NACParams:
    """Natural admittance control, thesis eq. (59)–(66) (Cartesian) and (68) (joint space).

    accommodation_matrix: A (m×m) in (m/s)/N of the force strategy v_cmd = v0 + A f_e;
    nominal_twist: v0 (m,) in m/s, rad/s; b_des: desired damping, per task axis
    (N·s/m, N·m·s/rad) in the Cartesian form or per joint (N·m·s/rad) in the
    joint-space form; k_des: desired stiffness, per task axis (N/m, N·m/rad) or
    per joint (N·m/rad), zero by default; k_v: inner velocity gain per joint
    (N·m·s/rad); torque_limit: N·m per joint; space: "cartesian" (eq. 60–61)
    or "joint" (eq. 68); omega_des_limit: optional bound on |ω_des| (rad/s);
    admittance: "additive" (the thesis' form, v_cmd = v0 + A f_e: quasi-statically
    the robot moves with v = v0 + (A + B_des⁻¹) f_e) or "designed" (v_cmd =
    v0 + (A − B_des⁻¹) f_e, so that quasi-statically v = v0 + A f_e; in the
    joint form ω_cmd = J⁻¹ v_cmd − B_des,j⁻¹ Jᵀ f_e). "designed" needs every
    b_des > 0. compensation_time_constant: with "designed", the B_des⁻¹ f_e
    term is passed through a first-order low-pass of this time constant (s;
    0 = unfiltered), so that a contact transient (an impact) meets the additive
    law's compliance while the quasi-static admittance is still A.
    """

    accommodation_matrix: FloatArray
    nominal_twist: FloatArray
    b_des: FloatArray
    k_v: FloatArray
    k_des: FloatArray
    torque_limit: FloatArray
    omega_des_limit: FloatArray
    space: Literal["cartesian", "joint"] = "cartesian"
    admittance: Literal["additive", "designed"] = "additive"
    compensation_time_constant: float = 0.0

    @classmethod
    def create(
        cls,
        accommodation_matrix: ArrayLike | None,
        nominal_twist: ArrayLike,
        b_des: ArrayLike,
        k_v: ArrayLike,
        n: int | None = None,
        k_des: ArrayLike = 0.0,
        torque_limit: ArrayLike | None = None,
        space: str = "cartesian",
        omega_des_limit: ArrayLike | None = None,
        admittance: str = "additive",
        compensation_time_constant: float = 0.0,
    ) -> NACParams:
        """Build validated NAC parameters (units in the class docstring); n defaults to m."""
        A, v0, m = _strategy(accommodation_matrix, nominal_twist, None)
        nj = m if n is None else int(n)
        if space not in ("cartesian", "joint"):
            raise ControlError(f"space must be 'cartesian' or 'joint', got {space!r}")
        axes = m if space == "cartesian" else nj
        sp: Literal["cartesian", "joint"] = "cartesian" if space == "cartesian" else "joint"
        if admittance not in ("additive", "designed"):
            raise ControlError(f"admittance must be 'additive' or 'designed', got {admittance!r}")
        adm: Literal["additive", "designed"] = (
            "additive" if admittance == "additive" else "designed"
        )
        b = _as_vector(b_des, axes, "b_des", nonneg=True)
        if adm == "designed" and np.any(b <= 0.0):
            raise ControlError(f"admittance 'designed' needs every b_des > 0, got {b}")
        tau_c = float(compensation_time_constant)
        if not (np.isfinite(tau_c) and tau_c >= 0.0):
            raise ControlError(f"compensation_time_constant must be >= 0 s, got {tau_c!r}")
        return cls(
            accommodation_matrix=_freeze(A),
            nominal_twist=_freeze(v0),
            b_des=_freeze(b),
            k_v=_freeze(_as_vector(k_v, nj, "k_v", nonneg=True)),
            k_des=_freeze(_as_vector(k_des, axes, "k_des", nonneg=True)),
            torque_limit=_freeze(_limits(torque_limit, nj)),
            omega_des_limit=_freeze(_limits(omega_des_limit, nj)),
            space=sp,
            admittance=adm,
            compensation_time_constant=tau_c,
        )

    @property
    def n(self) -> int:
        """Number of joints."""
        return int(self.k_v.shape[0])

    @property
    def m(self) -> int:
        """Task-space dimension."""
        return int(self.nominal_twist.shape[0])


@dataclass
class NACState:
    """Mutable NAC state: desired joint velocity ω_des (rad/s), target pose and last terms."""

    omega_des: FloatArray | None = None
    x_des: FloatArray | None = None
    q_des: FloatArray | None = None
    v_cmd: FloatArray = field(default_factory=lambda: np.zeros(0))
    tau_imp: FloatArray = field(default_factory=lambda: np.zeros(0))
    omega_dot_des: FloatArray = field(default_factory=lambda: np.zeros(0))
    compensation: FloatArray | None = None
    #: the inner velocity gain K_v of the last step's command (None before the first step)
    k_v_sent: FloatArray | None = None


def _wrap_pose_error(err: FloatArray, m: int) -> FloatArray:
    """Wrap the orientation component (last entry of a planar (x, y, θ) error) into (−π, π]."""
    if m == 3:
        err = err.copy()
        err[2] = np.pi - np.mod(np.pi - err[2], 2.0 * np.pi)
    return err


class NACController(_Saturating):
    """Natural admittance controller (eq. 59–66 Cartesian, eq. 68 joint space).

    Call :meth:`reset` on mode entry with the observed joint velocity; if the
    first :meth:`step` finds no ω_des it initialises ω_des from that step's ω.
    """

    def __init__(self, params: NACParams) -> None:
        """Wrap NAC ``params``; the state starts empty (ω_des taken from the first step)."""
        self.params = params
        self.n = params.n
        self._init_report()
        self.state = NACState()

    def reset(
        self,
        omega: ArrayLike | None = None,
        x_des: ArrayLike | None = None,
        q_des: ArrayLike | None = None,
    ) -> None:
        """Enter NAC mode.

        omega: observed joint velocity (rad/s) to start ω_des from (None: take it
        from the next step); x_des: desired pose (m, m, rad) for a Cartesian
        stiffness; q_des: desired joint angles (rad) for a joint-space stiffness.
        """
        self._init_report()
        self.state = NACState(
            omega_des=None if omega is None else _state_vector(omega, self.n, "omega"),
            x_des=None if x_des is None else _as_vector(x_des, self.params.m, "x_des"),
            q_des=None if q_des is None else _state_vector(q_des, self.n, "q_des"),
        )

    @property
    def omega_des(self) -> FloatArray | None:
        """The desired joint velocity ω_des (rad/s), or None before the first step."""
        return None if self.state.omega_des is None else self.state.omega_des.copy()

    def step(
        self,
        dt: float,
        q: ArrayLike,
        omega: ArrayLike,
        f_e: ArrayLike,
        J: ArrayLike,
        H: ArrayLike,
        x: ArrayLike | None = None,
        tau_applied: ArrayLike | None = None,
    ) -> FloatArray:
        """Return motor torques (N·m) for one servo period ``dt`` (s).

        q: joint angles (rad); omega: observed joint velocities (rad/s); f_e: sensed
        wrench on the robot (N, N·m); J: task Jacobian d(x, y, θ)/dq; H: joint-space
        inertia (kg·m²) of the frictionless arm; x: current pose (m, m, rad), needed
        only for a Cartesian stiffness; tau_applied: the torque (N·m) the joint servo
        actually applied for the previous step's command at this ``omega``, when the
        servo, not this controller, clips at the motor limits: where it differs from
        τ_imp + K_v (ω_des − ω), ω_des is first back-calculated to the velocity whose
        command equals it (the anti-windup of the module docstring, on the limit that acts).
        """
        dt = _check_dt(dt)
        p = self.params
        st = self.state
        n, m = self.n, p.m
        qv = _state_vector(q, n, "q")
        w = _state_vector(omega, n, "omega")
        fe = _as_vector(f_e, m, "f_e")
        Jm = _check_jacobian(J, m, n)
        Hm = _as_matrix(H, n, n, "H")
        if st.omega_des is None:
            st.omega_des = w.copy()
        elif tau_applied is not None and st.k_v_sent is not None:
            self._back_calculate(w, _state_vector(tau_applied, n, "tau_applied"))

        st.v_cmd = p.nominal_twist + p.accommodation_matrix @ fe  # (59)
        designed = p.admittance == "designed"
        comp = np.zeros(m)
        if designed:
            # B_des⁻¹ f_e (Cartesian) or B_des,j⁻¹ Jᵀ f_e (joint), optionally low-passed
            raw = fe / p.b_des if p.space == "cartesian" else (Jm.T @ fe) / p.b_des
            if p.compensation_time_constant > 0.0 and st.compensation is not None:
                k = dt / (p.compensation_time_constant + dt)
                comp = st.compensation + k * (raw - st.compensation)
            elif p.compensation_time_constant > 0.0:
                comp = np.zeros_like(raw)
            else:
                comp = raw
            st.compensation = comp
        if designed and p.space == "cartesian":
            st.v_cmd = st.v_cmd - comp  # the realised admittance is A, not A + B⁻¹
        stiff = bool(np.any(p.k_des > 0.0))
        if p.space == "cartesian":
            f_imp = p.b_des * (st.v_cmd - Jm @ w)  # (60)
            if stiff:
                if x is None:
                    raise ControlError("x (current pose) is required when k_des is set")
                xv = _as_vector(x, m, "x")
                if st.x_des is None:
                    st.x_des = xv.copy()
                f_imp = f_imp + p.k_des * _wrap_pose_error(st.x_des - xv, m)
            tau_imp = Jm.T @ f_imp  # (61)
        else:
            w_cmd = _solve(Jm, st.v_cmd, "J")
            if designed:
                w_cmd = w_cmd - comp
            tau_imp = p.b_des * (w_cmd - w)  # (68)
            if stiff:
                if st.q_des is None:
                    st.q_des = qv.copy()
                tau_imp = tau_imp + p.k_des * (st.q_des - qv)
        st.tau_imp = tau_imp
        st.omega_dot_des = _solve(Hm, tau_imp + Jm.T @ fe, "H")  # (62)-(64)
        wd = st.omega_des + dt * st.omega_dot_des  # (65)
        wd = np.clip(wd, -p.omega_des_limit, p.omega_des_limit)
        tau = tau_imp + p.k_v * (wd - w)  # (66)
        out = self._report(tau, p.torque_limit)
        # Anti-windup by back-calculation: on a saturated joint, ω_des is moved to the
        # velocity whose command equals the torque actually applied.
        sat = self.saturated & (p.k_v > 0.0)
        if np.any(sat):
            wd = np.where(sat, w + (out - tau_imp) / np.where(sat, p.k_v, 1.0), wd)
            wd = np.clip(wd, -p.omega_des_limit, p.omega_des_limit)
        st.omega_des = wd
        st.k_v_sent = p.k_v.copy()
        return out

    def _back_calculate(self, w: FloatArray, applied: FloatArray) -> None:
        """Move ω_des of the joints the servo clipped so their command equals ``applied``."""
        st, p = self.state, self.params
        assert st.omega_des is not None and st.k_v_sent is not None
        kv = st.k_v_sent
        commanded = st.tau_imp + kv * (st.omega_des - w)
        clipped = (np.abs(commanded - applied) > 1e-9 * np.maximum(1.0, np.abs(commanded))) & (
            kv > 0.0
        )
        if np.any(clipped):
            back = w + (applied - st.tau_imp) / np.where(clipped, kv, 1.0)
            wd = np.where(clipped, back, st.omega_des)
            st.omega_des = np.clip(wd, -p.omega_des_limit, p.omega_des_limit)
