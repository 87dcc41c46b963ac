"""A planar 3-DOF arm on a vehicle with compliant suspension, and dynamic disturbance
compensation (the mobile field robot paper: a manipulator on a mobile field robot).

Model (the paper's Fig. 3, planar): the vehicle's centre of gravity moves in the vertical
plane, ``d = (x_v, y_v, θ_v)`` (m, m, rad; y up), held by its suspension: springs and
dampers at each tire (per-tire stiffness and damping along x and y) between the vehicle and
the ground beneath it. The ground moves as imposed (an oscillation of its angle about the
vehicle's rest point, the paper's artificial base oscillation). The arm's three revolute
joints ``Θ = (θ1, θ2, θ3)`` stand on the vehicle at ``mount``; each link's centroid is at
its middle; an end-point payload is a point mass at the tip. The dynamics of arm and
vehicle together (the paper's eq. 2–8, generalised coordinates ``q = (x_v, y_v, θ_v, θ1,
θ2, θ3)``, eq. 7) come from pinocchio (two prismatic joints and a revolute joint carry
the vehicle).

Suspension (eq. 1): for small motions the tires' springs sum to a 3×3 stiffness at the
centre of gravity, :func:`suspension_matrix`: tire n at (dx_n, dy_n) from the centre with
stiffnesses (k_xn, k_yn) gives K_xx = Σ k_x, K_yy = Σ k_y, K_θθ = Σ (k_x dy² + k_y dx²),
K_xθ = −Σ k_x dy, K_yθ = Σ k_y dx; the damping likewise.

Control (eq. 9, 16): a PID on the joint errors through the arm's own inertia (computed
torque: the PID output is a joint acceleration, s⁻², s⁻¹, s⁻³) with the Coriolis,
centrifugal and gravity terms. Without dynamic disturbance compensation (DDC) the model
holds the vehicle still at its rest attitude (the arm's own H_M, h_M and G: gravity
compensation as on a fixed base). With DDC the vehicle's measured motion (d, ḋ and the
acceleration predicted from it) enters the same inverse dynamics, which adds the terms
F_v d̈ + f_v ḋ of the augmented H and h (eq. 10) and gravity at the measured attitude.

Units: m, rad, kg, s, N, N·m.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from fg_nodes.core.checks import all_finite

FloatArray = NDArray[np.float64]

__all__ = [
    "BaseOscillation",
    "DDCController",
    "DivergedError",
    "MobileArm",
    "MobileParams",
    "MobilePlant",
    "MobileRun",
    "TipOverError",
    "VehicleSensor",
    "ZmpGuard",
    "mobile_params_from_mapping",
    "simulate",
    "suspension_matrix",
]


@dataclass(frozen=True)
class MobileParams:
    """The vehicle, its suspension and the arm (the paper's section "Simulation Results").

    Defaults: Table 1's arm; the paper's suspension, 200 kN/m and 1.0 kN/(m/s) in each
    linear direction, shared by two tires 0.8 m apart, 0.3 m below the centre of gravity;
    vehicle inertia 1.0 kg·m². The paper's vehicle mass is unreadable ("assumed to g 1@ith
    moment of inertia 1.0"): 100 kg is taken, the heaviest reading, since 10 kg would put
    a vehicle lighter than the arm and its 8 kg payload (19 kg) under them.
    """

    link_lengths: tuple[float, float, float] = (0.813, 0.508, 0.508)
    link_masses: tuple[float, float, float] = (5.0, 3.0, 3.0)
    link_inertias: tuple[float, float, float] = (0.523, 0.360, 0.360)
    vehicle_mass: float = 100.0
    vehicle_inertia: float = 1.0
    #: tire positions (dx, dy) from the vehicle's centre of gravity, m
    tires: tuple[tuple[float, float], ...] = ((-0.4, -0.3), (0.4, -0.3))
    #: per-tire stiffness (k_x, k_y), N/m
    tire_stiffness: tuple[float, float] = (100e3, 100e3)
    #: per-tire damping (c_x, c_y), N·s/m
    tire_damping: tuple[float, float] = (500.0, 500.0)
    #: the arm's first joint, from the vehicle's centre of gravity, m
    mount: tuple[float, float] = (0.0, 0.2)
    payload: float = 8.0
    gravity: float = 9.81

    def __post_init__(self) -> None:
        """Reject non-physical values, naming the field."""
        for name in ("vehicle_mass", "vehicle_inertia"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)}")
        for name in ("link_lengths", "link_masses", "link_inertias"):
            v = getattr(self, name)
            if len(v) != 3 or not all(x > 0.0 and math.isfinite(x) for x in v):
                raise ValueError(f"{name} must be three positive numbers, got {v}")
        if not self.tires:
            raise ValueError("the vehicle needs at least one tire")
        if self.payload < 0.0:
            raise ValueError(f"payload must be ≥ 0 kg, got {self.payload}")


def _mobile_value(name: str, value: Any) -> Any:
    """A mapping's value as the MobileParams field's type (ValueError naming the field)."""
    try:
        if name == "tires":
            tires = tuple((float(x), float(y)) for x, y in value)
            if not all(math.isfinite(c) for t in tires for c in t):
                raise ValueError("not finite")
            return tires
        if isinstance(value, list | tuple):
            out = tuple(float(x) for x in value)
            if not all(math.isfinite(x) for x in out):
                raise ValueError("not finite")
            return out
        out_f = float(value)
        if not math.isfinite(out_f):
            raise ValueError("not finite")
        return out_f
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: {value!r} is not a valid value ({exc})") from exc


def mobile_params_from_mapping(values: dict[str, Any]) -> MobileParams:
    """MobileParams from a mapping of its fields (``tires`` a list of (dx, dy) pairs);
    ValueError names an unknown field or a bad value."""
    fields = {f.name: f for f in dataclasses.fields(MobileParams)}
    unknown = sorted(set(values) - set(fields))
    if unknown:
        raise ValueError(f"unknown mobile robot parameter(s) {unknown}; known: {sorted(fields)}")
    kwargs = {k: _mobile_value(k, v) for k, v in values.items()}
    for k in ("tire_stiffness", "tire_damping", "mount"):
        if k in kwargs and len(kwargs[k]) != 2:
            raise ValueError(f"{k} must hold two numbers, got {values[k]!r}")
    return MobileParams(**kwargs)


def suspension_matrix(tires: ArrayLike, per_tire: ArrayLike) -> FloatArray:
    """The 3×3 stiffness (or damping) of springs at ``tires`` (n×2, m) with per-tire
    (k_x, k_y), about the centre of gravity, over (x, y, θ) (eq. 1 for small motions)."""
    P = np.asarray(tires, dtype=np.float64).reshape(-1, 2)
    kx, ky = (float(k) for k in np.asarray(per_tire, dtype=np.float64).reshape(2))
    K = np.zeros((3, 3))
    for dx, dy in P:
        # a tire at (dx, dy) moves by (x − θ dy, y + θ dx) for a small vehicle motion
        G = np.array([[1.0, 0.0, -dy], [0.0, 1.0, dx]])
        K += G.T @ np.diag([kx, ky]) @ G
    return K


@dataclass(frozen=True)
class BaseOscillation:
    """The ground's angle about the vehicle's rest point, A sin(2π f t) rad, brought in over
    ``ramp`` s (a half-cosine on the amplitude, so the start kicks no mode of the system)."""

    amplitude: float = math.radians(2.0)
    frequency: float = 1.0
    ramp: float = 1.0

    def __call__(self, t: float) -> tuple[FloatArray, FloatArray]:
        """(d_g, ḋ_g): the ground's pose and velocity (x, y, θ) at time t (s)."""
        w = 2.0 * math.pi * self.frequency
        if self.ramp > 0.0 and t < self.ramp:
            g = 0.5 * (1.0 - math.cos(math.pi * t / self.ramp))
            dg = 0.5 * math.pi / self.ramp * math.sin(math.pi * t / self.ramp)
        else:
            g, dg = 1.0, 0.0
        th = self.amplitude * g * math.sin(w * t)
        dth = self.amplitude * (g * w * math.cos(w * t) + dg * math.sin(w * t))
        return np.array([0.0, 0.0, th]), np.array([0.0, 0.0, dth])


class MobileArm:
    """The pinocchio model of vehicle and arm, and its forward dynamics."""

    def __init__(self, params: MobileParams | None = None) -> None:
        self.params = p = params or MobileParams()
        m = pin.Model()
        m.gravity.linear = np.array([0.0, -p.gravity, 0.0])
        j = m.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "vehicle_x")
        j = m.addJoint(j, pin.JointModelPY(), pin.SE3.Identity(), "vehicle_y")
        j = m.addJoint(j, pin.JointModelRZ(), pin.SE3.Identity(), "vehicle_theta")
        inertia = np.diag([p.vehicle_inertia, p.vehicle_inertia, p.vehicle_inertia])
        m.appendBodyToJoint(
            j, pin.Inertia(p.vehicle_mass, np.zeros(3), inertia), pin.SE3.Identity()
        )
        place = pin.SE3(np.eye(3), np.array([p.mount[0], p.mount[1], 0.0]))
        for i, (ell, mass, izz) in enumerate(
            zip(p.link_lengths, p.link_masses, p.link_inertias, strict=True)
        ):
            j = m.addJoint(j, pin.JointModelRZ(), place, f"theta{i + 1}")
            I3 = np.diag([izz, izz, izz])
            m.appendBodyToJoint(
                j, pin.Inertia(mass, np.array([ell / 2.0, 0.0, 0.0]), I3), pin.SE3.Identity()
            )
            place = pin.SE3(np.eye(3), np.array([ell, 0.0, 0.0]))
        if p.payload > 0.0:
            m.appendBodyToJoint(
                j,
                pin.Inertia(p.payload, np.array([p.link_lengths[2], 0.0, 0.0]), np.zeros((3, 3))),
                pin.SE3.Identity(),
            )
        tip = pin.Frame("tip", j, 0, place, pin.FrameType.OP_FRAME)
        self.tip_frame = m.addFrame(tip)
        self.model = m
        self.data = m.createData()
        self.K = suspension_matrix(p.tires, p.tire_stiffness)
        self.C = suspension_matrix(p.tires, p.tire_damping)

    def mass_matrix(self, q: ArrayLike) -> FloatArray:
        """The augmented inertia H(q), 6×6 (eq. 3)."""
        H = pin.crba(self.model, self.data, np.asarray(q, dtype=np.float64))
        return np.asarray(np.triu(H) + np.triu(H, 1).T, dtype=np.float64)

    def inverse_dynamics(self, q: ArrayLike, v: ArrayLike, a: ArrayLike) -> FloatArray:
        """Generalised forces H a + h(q, v) v + G(q) (eq. 2)."""
        return np.asarray(
            pin.rnea(
                self.model,
                self.data,
                np.asarray(q, dtype=np.float64),
                np.asarray(v, dtype=np.float64),
                np.asarray(a, dtype=np.float64),
            ),
            dtype=np.float64,
        )

    def acceleration(
        self,
        q: FloatArray,
        v: FloatArray,
        tau_arm: FloatArray,
        d_g: FloatArray,
        dd_g: FloatArray,
        tip_wrench: FloatArray | None = None,
    ) -> FloatArray:
        """q̈ under the arm's joint torques and the suspension's forces on the vehicle;
        ``tip_wrench`` (F_x, F_y, M_z, robot frame) acts on the tip."""
        f = np.zeros(6)
        f[:3] = -self.K @ (q[:3] - d_g) - self.C @ (v[:3] - dd_g)
        f[3:] = tau_arm
        if tip_wrench is not None:
            f = f + self.tip_jacobian(q).T @ tip_wrench
        return np.asarray(pin.aba(self.model, self.data, q, v, f), dtype=np.float64)

    def tip_in_vehicle(self, theta: ArrayLike) -> FloatArray:
        """The tip's (x, y) in the vehicle frame for joint angles Θ (rad), m."""
        q = np.concatenate([np.zeros(3), np.asarray(theta, dtype=np.float64)])
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateFramePlacement(self.model, self.data, self.tip_frame)
        return np.array(self.data.oMf[self.tip_frame].translation[:2], dtype=np.float64)

    def tip_pose(self, q: ArrayLike) -> FloatArray:
        """The tip's (x, y, φ) in the robot's frame (the ground's, the vehicle's centre of
        gravity at rest at the origin) at the pose q of vehicle and arm, m and rad."""
        qa = np.asarray(q, dtype=np.float64)
        pin.forwardKinematics(self.model, self.data, qa)
        pin.updateFramePlacement(self.model, self.data, self.tip_frame)
        x, y = (float(c) for c in self.data.oMf[self.tip_frame].translation[:2])
        return np.array([x, y, float(qa[2] + qa[3] + qa[4] + qa[5])])

    def tip_jacobian(self, q: ArrayLike) -> FloatArray:
        """The 3×6 Jacobian of the tip's (x, y, φ) over q (robot frame)."""
        qa = np.asarray(q, dtype=np.float64)
        J = pin.computeFrameJacobian(
            self.model, self.data, qa, self.tip_frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )
        return np.asarray(J[[0, 1, 5], :], dtype=np.float64)

    def zmp(self, q: ArrayLike, v: ArrayLike, a: ArrayLike) -> float:
        """The zero-moment point's x on the ground line (eq. 21, planar), world frame, m.

        The point of the ground (y = the tires' rest height) about which gravity and the
        inertial forces of every body have no moment: x_c + (L̇ − (y_c − y_g) M c̈_x) /
        (M (c̈_y + g)), with c the centre of mass and L̇ the rate of the angular momentum
        about it (pinocchio's centroidal momentum).
        """
        qa, va, aa = (np.asarray(x, dtype=np.float64) for x in (q, v, a))
        pin.computeCentroidalMomentumTimeVariation(self.model, self.data, qa, va, aa)
        mass = float(self.data.mass[0])
        c = self.data.com[0]
        dh = self.data.dhg
        normal = float(dh.linear[1]) + mass * self.params.gravity
        if normal <= 0.0:
            return math.nan  # the vehicle leaves the ground
        y_g = min(dy for _, dy in self.params.tires)
        return float(c[0] + (float(dh.angular[2]) - (c[1] - y_g) * float(dh.linear[0])) / normal)

    def footprint(self, q: ArrayLike) -> tuple[float, float]:
        """The tires' x extent (min, max) in the world frame at the vehicle's pose, m."""
        x_v, _, th = (float(x) for x in np.asarray(q, dtype=np.float64)[:3])
        xs = [x_v + dx * math.cos(th) - dy * math.sin(th) for dx, dy in self.params.tires]
        return min(xs), max(xs)

    def rest_pose(self, theta: ArrayLike) -> FloatArray:
        """The vehicle's static deflection d under the arm held at Θ: K d balances the
        weight on the vehicle at d itself (a fixed point, a few iterations)."""
        th = np.asarray(theta, dtype=np.float64)
        d = np.zeros(3)
        for _ in range(50):
            g = self.inverse_dynamics(np.concatenate([d, th]), np.zeros(6), np.zeros(6))[:3]
            new = np.asarray(np.linalg.solve(self.K, -g), dtype=np.float64)
            if np.abs(new - d).max() < 1e-15:
                break
            d = new
        return new


@dataclass
class VehicleSensor:
    """The IMU-like measurement of the vehicle's motion: (d, ḋ, d̈) each with white noise of
    standard deviation ``noise`` and rounded to ``resolution`` (per component x, y, θ)."""

    noise: tuple[float, float, float] = (0.0, 0.0, 0.0)
    resolution: tuple[float, float, float] = (1e-5, 1e-5, 1e-5)
    seed: int = 0
    rng: np.random.Generator = field(init=False, repr=False)

    def __post_init__(self) -> None:
        """Seed the noise."""
        self.rng = np.random.default_rng(self.seed)

    def measure(self, x: FloatArray) -> FloatArray:
        """One reading of the 3-vector ``x``."""
        r = np.asarray(self.resolution, dtype=np.float64)
        y = x + np.asarray(self.noise, dtype=np.float64) * self.rng.standard_normal(3)
        return np.where(r > 0.0, np.round(y / np.where(r > 0, r, 1.0)) * r, y)


@dataclass
class DDCController:
    """PID through the arm's inertia, gravity at the measured attitude, optional DDC (eq. 16).

    Gains per joint (Table 1): K_p (s⁻²), K_d (s⁻¹), K_i (s⁻³).
    """

    arm: MobileArm
    theta_d: FloatArray
    kp: FloatArray = field(default_factory=lambda: np.array([80.0, 110.0, 150.0]))
    kd: FloatArray = field(default_factory=lambda: np.array([7.0, 6.0, 9.0]))
    ki: FloatArray = field(default_factory=lambda: np.array([1.0, 1.0, 1.0]))
    ddc: bool = True
    #: the vehicle's attitude the controller assumes without DDC (its static rest), rad
    rest_attitude: float = 0.0
    integral: FloatArray = field(default_factory=lambda: np.zeros(3))
    #: the wrist's wrench of the last period (DDC's prediction with a wrench)
    last_wrench: FloatArray | None = None

    def command(
        self, dt: float, theta_d: FloatArray, theta: FloatArray, omega: FloatArray
    ) -> FloatArray:
        """The joint acceleration (rad/s²) the next :meth:`torque` would command for the set
        point ``theta_d``, without changing the controller's state."""
        e = np.asarray(theta_d, dtype=np.float64) - theta
        return np.asarray(
            self.kp * e - self.kd * omega + self.ki * (self.integral + dt * e), dtype=np.float64
        )

    def torque(
        self,
        dt: float,
        theta: FloatArray,
        omega: FloatArray,
        alpha: FloatArray,
        d: FloatArray,
        dd: FloatArray,
        ddd: FloatArray,
        wrench: FloatArray | None = None,
    ) -> FloatArray:
        """Joint torques (N·m) from the joints' angles, velocities and accelerations (the
        last period's) and the measured vehicle motion (d, ḋ, d̈).

        With DDC the vehicle's acceleration over the coming period is predicted, not
        taken as measured: the suspension's force on the vehicle is recovered from the
        last measurements through the model (the vehicle rows of H q̈ + h), and the
        vehicle's acceleration under that force and the commanded joint acceleration
        follows from the same rows. The measured d̈ holds the reaction of the arm's own
        last torques, so feeding it forward would close a loop through the vehicle's
        inertia that a light vehicle cannot carry.

        The joint accelerations must be of the instant the vehicle's d̈ belongs to (the
        plant's at the end of the last period): the prediction balances the two through
        the vehicle rows, and accelerations of another instant (velocities differenced
        over the period, say) unbalance it, and the loop through the vehicle diverges.

        ``wrench``: the wrench (F_x, F_y, M_z; N, N·m, robot frame) the environment
        applies on the tip, as the wrist's force/torque sensor reads it; the torques then
        carry the interaction term Jᵀ F of eq. 9 (the arm pushes back what it feels).
        """
        a_cmd = self.pid(dt, self.theta_d - theta, omega)
        return self.computed_torque(a_cmd, theta, omega, alpha, d, dd, ddd, wrench)

    def forget(self) -> None:
        """Drop what the law remembers of earlier periods (the PID's integral, the last
        wrist wrench): after an input that made its torque non-finite, the next period
        starts afresh instead of carrying that input on."""
        self.integral = np.zeros(3)
        self.last_wrench = None

    def pid(self, dt: float, e: FloatArray, omega: FloatArray) -> FloatArray:
        """The PID's joint acceleration (rad/s²) for the joint error ``e`` (rad) and the
        joints' velocities; the integral takes this period's error."""
        self.integral = self.integral + dt * e
        return np.asarray(self.kp * e - self.kd * omega + self.ki * self.integral)

    def model_pose(self, theta: FloatArray, d: FloatArray) -> FloatArray:
        """The pose q of vehicle and arm the law computes with: the vehicle at its rest
        attitude without DDC, at the measured attitude with it."""
        attitude = float(d[2]) if self.ddc else self.rest_attitude
        return np.concatenate([np.array([0.0, 0.0, attitude]), theta])

    def computed_torque(
        self,
        a_cmd: FloatArray,
        theta: FloatArray,
        omega: FloatArray,
        alpha: FloatArray,
        d: FloatArray,
        dd: FloatArray,
        ddd: FloatArray,
        wrench: FloatArray | None = None,
        cancel: bool = True,
    ) -> FloatArray:
        """The joint torques that give the joint acceleration ``a_cmd`` through the model
        (eq. 9, 16; :meth:`torque`'s arguments); ``cancel`` false leaves the interaction
        term out of the torques (the wrench then only enters DDC's prediction).

        With DDC and a wrench, the prediction of the vehicle's acceleration also carries
        the change of the wrench on the vehicle since the last period (the vehicle rows of
        Jᵀ F): the measured d̈ holds the last period's wrench, the next period holds this
        one."""
        w = None if wrench is None else np.asarray(wrench, dtype=np.float64)
        q = self.model_pose(theta, d)
        J = None if w is None else self.arm.tip_jacobian(q)
        H = self.arm.mass_matrix(q) if self.ddc else None
        return self._computed_torque(a_cmd, q, J, H, omega, alpha, dd, ddd, w, cancel)

    def _computed_torque(
        self,
        a_cmd: FloatArray,
        q: FloatArray,
        J: FloatArray | None,
        H: FloatArray | None,
        omega: FloatArray,
        alpha: FloatArray,
        dd: FloatArray,
        ddd: FloatArray,
        w: FloatArray | None,
        cancel: bool,
    ) -> FloatArray:
        """:meth:`computed_torque` at the model's pose ``q``, with the tip's Jacobian ``J``
        (None without a wrench ``w``) and, under DDC, the mass matrix ``H`` there."""
        if not self.ddc:
            # the vehicle taken at its rest attitude and at rest: gravity as it stands there
            v0 = np.concatenate([np.zeros(3), omega])
            tau = self.arm.inverse_dynamics(q, v0, np.concatenate([np.zeros(3), a_cmd]))[3:]
        else:
            v = np.concatenate([dd, omega])
            # the vehicle rows: H_vv d̈ + H_va Θ̈ + h_v = suspension force, which the last
            # measurements (d̈, Θ̈) give; the same force under the commanded Θ̈ predicts d̈
            assert H is not None
            push = H[:3, 3:] @ (alpha - a_cmd)
            if J is not None and w is not None and self.last_wrench is not None:
                push = push + J[:, :3].T @ (w - self.last_wrench)
            d_pred = ddd + np.linalg.solve(H[:3, :3], push)
            tau = self.arm.inverse_dynamics(q, v, np.concatenate([d_pred, a_cmd]))[3:]
        if J is not None and w is not None:
            self.last_wrench = w
            if cancel:
                tau = tau - J[:, 3:].T @ w
        return tau


class DivergedError(ValueError):
    """A plant's period would leave it in a non-finite state."""


class TipOverError(ValueError):
    """A tip-over guard cannot work with the margin it is given."""


@dataclass
class ZmpGuard:
    """The tip-over guard (eq. 21): it paces a planned motion so that the zero-moment
    point stays inside the footprint less a ``margin`` (m) on either side, slowing the
    motion and, where no pace is safe, stopping it.

    The guard owns the motion's clock: it advances the time ``s`` at which the planned
    trajectory Θ(s) is read by ``rate`` × period, ``rate`` ∈ [0, 1], and chooses the rate
    every ``replan`` s. Of the rates it may take next (faster by replan / ``ramp_time``,
    the same, half, and zero: a stop) it takes the fastest after which a stop is still
    safe: from the measured motion, the set point moved along the plan for one replan
    period at that rate and then held, the joint servo (``controller``, a copy of it) and
    the model of arm and vehicle (the ground at rest) are run ahead for ``horizon`` s, and
    the ZMP must stay in the band all along; so must the centre of mass at the set point
    (the static ZMP). With no rate safe it stops at once. A motion starts from rest.

    ``trips`` counts the replans where the guard slowed the motion, ``first_trip`` (s) is
    the first; ``stopped``: the guard holds the motion still; ``predicted_zmp``: the ZMP's
    extreme (m, farthest from the band's middle) over the last accepted run ahead.
    """

    arm: MobileArm
    controller: DDCController
    margin: float = 0.05
    ramp_time: float = 0.2
    replan: float = 0.02
    horizon: float = 0.3
    rollout_step: float = 1e-3
    s: float = 0.0
    rate: float = 0.0
    trips: int = 0
    first_trip: float | None = None
    last_zmp: float = math.nan
    predicted_zmp: float = math.nan
    _next_plan: float = field(default=-math.inf, repr=False)

    def __post_init__(self) -> None:
        """Check that the band is not empty and the times are positive."""
        xs = [dx for dx, _ in self.arm.params.tires]
        half = 0.5 * (max(xs) - min(xs))
        if not (math.isfinite(self.margin) and 0.0 <= self.margin < half):
            raise TipOverError(
                f"zmp margin must be ≥ 0 m and less than half the footprint ({half:g} m),"
                f" got {self.margin!r}"
            )
        for name in ("ramp_time", "replan", "horizon", "rollout_step"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise TipOverError(f"{name} must be > 0 s, got {value!r}")

    @property
    def stopped(self) -> bool:
        """The guard holds the motion still."""
        return self.rate == 0.0 and self.trips > 0

    def static_zmp(self, d: FloatArray, theta: FloatArray) -> float:
        """The centre of mass's x (world frame) with the vehicle at ``d`` and the arm at Θ."""
        q = np.concatenate([np.asarray(d, dtype=np.float64), np.asarray(theta, dtype=np.float64)])
        return float(pin.centerOfMass(self.arm.model, self.arm.data, q)[0])

    def _band(self, q: FloatArray) -> tuple[float, float]:
        lo, hi = self.arm.footprint(q)
        return lo + self.margin, hi - self.margin

    def _safe_stop(
        self,
        trajectory: Callable[[float], FloatArray],
        rate: float,
        q: FloatArray,
        v: FloatArray,
        a: FloatArray,
    ) -> tuple[bool, float]:
        """Whether moving on at ``rate`` for one replan period and then holding keeps the
        ZMP in the band over the horizon; and the ZMP's extreme on the way."""
        ctl = dataclasses.replace(self.controller, integral=self.controller.integral.copy())
        h = self.rollout_step
        q, v, a = q.copy(), v.copy(), a.copy()
        zero = np.zeros(3)
        worst, mid = 0.0, 0.5 * sum(self._band(q))
        for k in range(max(1, round((self.replan + self.horizon) / h))):
            t = k * h
            ctl.theta_d = np.asarray(trajectory(self.s + rate * min(t, self.replan)))
            tau = ctl.torque(h, q[3:], v[3:], a[3:], q[:3], v[:3], a[:3])
            a = self.arm.acceleration(q, v, tau, zero, zero)
            v = v + h * a
            q = q + h * v
            if k % 2:
                continue  # the ZMP every other step: its swings last tens of steps
            x = self.arm.zmp(q, v, a)
            lo, hi = self._band(q)
            if not lo <= x <= hi:  # NaN (leaving the ground) fails too
                return False, x
            if abs(x - mid) > abs(worst - mid):
                worst = x
        return True, worst

    def step(
        self,
        t: float,
        dt: float,
        trajectory: Callable[[float], FloatArray],
        q: FloatArray,
        v: FloatArray,
        a: FloatArray,
    ) -> FloatArray:
        """The set point (rad) for the period starting at ``t`` (s), from the measured state
        q, q̇, q̈ of vehicle and arm (the IMU's d, ḋ, d̈ and the joints)."""
        self.last_zmp = self.arm.zmp(q, v, a)
        if t >= self._next_plan:
            self._next_plan = t + self.replan - 1e-12
            faster = min(1.0, self.rate + self.replan / self.ramp_time)
            chosen = None
            lo, hi = self._band(q)
            for rate in dict.fromkeys((faster, self.rate, 0.5 * self.rate, 0.0)):
                x_static = self.static_zmp(q[:3], trajectory(self.s + rate * self.replan))
                if not lo <= x_static <= hi:
                    continue
                safe, worst = self._safe_stop(trajectory, rate, q, v, a)
                if safe:
                    chosen, self.predicted_zmp = rate, worst
                    break
            if chosen is None:
                chosen = 0.0  # nothing is safe: stop where the plan is
            if chosen < self.rate:
                self.trips += 1
                if self.first_trip is None:
                    self.first_trip = t
            self.rate = chosen
        self.s += self.rate * dt
        return np.asarray(trajectory(self.s), dtype=np.float64)


@dataclass
class MobileRun:
    """A simulated run: times (s), vehicle and arm states, torques and the tip in the
    vehicle frame."""

    t: FloatArray
    q: FloatArray
    v: FloatArray
    tau: FloatArray
    tip: FloatArray
    tip_d: FloatArray
    #: the ZMP's x and the footprint (min, max) per record, world frame, m (NaN: the
    #: vehicle would leave the ground)
    zmp: FloatArray = field(default_factory=lambda: np.zeros(0))
    footprint: FloatArray = field(default_factory=lambda: np.zeros((0, 2)))
    #: the IMU's readings (d, ḋ, d̈) per record
    imu: FloatArray = field(default_factory=lambda: np.zeros((0, 9)))

    def amplitude(self, settle: float) -> FloatArray:
        """Half the peak-to-peak of the tip's (x, y) error after ``settle`` s, m."""
        sel = self.t >= settle
        err = self.tip[sel] - self.tip_d
        return np.asarray(0.5 * (err.max(axis=0) - err.min(axis=0)), dtype=np.float64)


class MobilePlant:
    """Arm and vehicle stepped one control period at a time under held joint torques (the
    ``mobile_plant`` board's core and :func:`simulate`'s).

    It starts at rest at joint angles ``theta0`` (rad) with the vehicle in its static rest
    under the arm. :meth:`step` integrates semi-implicitly ``substeps`` times per period
    with the ground moving as ``ground(t)`` gives; :meth:`measure` is the vehicle sensor's
    reading (d, ḋ, d̈) at the start of the next period, the acceleration being the last
    substep's.
    """

    def __init__(
        self,
        arm: MobileArm,
        ground: Callable[[float], tuple[FloatArray, FloatArray]],
        theta0: ArrayLike,
        *,
        control_period: float = 1e-3,
        substeps: int = 10,
        sensor: VehicleSensor | None = None,
    ) -> None:
        """Place the plant at rest at ``theta0``; ValueError for a bad period or substeps."""
        if not (math.isfinite(control_period) and control_period > 0.0):
            raise ValueError(f"control_period must be > 0 s, got {control_period!r}")
        if int(substeps) < 1:
            raise ValueError(f"substeps must be ≥ 1, got {substeps!r}")
        self.arm = arm
        self.ground = ground
        self.period = float(control_period)
        self.substeps = int(substeps)
        self.sensor = sensor or VehicleSensor()
        start = np.asarray(theta0, dtype=np.float64).reshape(3)
        self.q = np.concatenate([arm.rest_pose(start), start])
        self.v = np.zeros(6)
        self.a = np.zeros(6)
        #: periods stepped
        self.k = 0

    @property
    def t(self) -> float:
        """The plant's time, s."""
        return self.k * self.period

    def measure(self) -> FloatArray:
        """The vehicle sensor's reading (d, ḋ, d̈), 9 values."""
        q, v, a = self.q, self.v, self.a
        m = self.sensor.measure
        return np.concatenate([m(q[:3]), m(v[:3]), m(a[:3])])

    def step(self, tau: ArrayLike, tip_wrench: ArrayLike | None = None) -> None:
        """One period under the joint torques ``tau`` (N·m) and the wrench ``tip_wrench``
        on the tip (F_x, F_y, M_z in the robot's frame; N, N·m), both held.

        :class:`DivergedError`, the state left as it was, if the period's integration
        gives a non-finite state (inputs too large for it to carry)."""
        tau = np.asarray(tau, dtype=np.float64)
        w = None if tip_wrench is None else np.asarray(tip_wrench, dtype=np.float64).reshape(3)
        h = self.period / self.substeps
        t = self.t
        q, v, a = self.q, self.v, self.a
        with np.errstate(over="ignore", invalid="ignore"):
            for s in range(self.substeps):
                d_g, dd_g = self.ground(t + s * h)
                a = self.arm.acceleration(q, v, tau, d_g, dd_g, w)
                v = v + h * a
                q = q + h * v
        if not (all_finite(q) and all_finite(v) and all_finite(a)):
            raise DivergedError(
                f"the period from t = {t:.3f} s under torques {tau.tolist()} N·m and tip wrench"
                f" {None if w is None else w.tolist()} gives a non-finite state"
            )
        self.q, self.v, self.a = q, v, a
        self.k += 1

    def zmp(self) -> float:
        """The zero-moment point's x on the ground line now, world frame, m (NaN: the
        vehicle would leave the ground)."""
        return self.arm.zmp(self.q, self.v, self.a)

    def footprint(self) -> tuple[float, float]:
        """The tires' x extent (min, max) now, world frame, m."""
        return self.arm.footprint(self.q)

    def tip(self) -> FloatArray:
        """The tip's (x, y) in the vehicle frame now, m."""
        return self.arm.tip_in_vehicle(self.q[3:])

    def tip_state(self) -> FloatArray:
        """The tip's pose and velocity (x, y, φ, ẋ, ẏ, φ̇) in the robot's frame now."""
        pose = self.arm.tip_pose(self.q)
        return np.concatenate([pose, self.arm.tip_jacobian(self.q) @ self.v])


def simulate(
    arm: MobileArm,
    controller: DDCController,
    ground: Callable[[float], tuple[FloatArray, FloatArray]],
    duration: float,
    *,
    control_period: float = 1e-3,
    substeps: int = 10,
    sensor: VehicleSensor | None = None,
    record_every: int = 1,
    trajectory: Callable[[float], FloatArray] | None = None,
    theta0: ArrayLike | None = None,
    guard: ZmpGuard | None = None,
) -> MobileRun:
    """Run arm and vehicle for ``duration`` s from rest at joint angles ``theta0`` (default
    the controller's set point), the vehicle in its static rest under the arm.

    The plant (:class:`MobilePlant`) steps semi-implicitly ``substeps`` times per control
    period; the controller reads the joints (with the plant's last accelerations) and the
    vehicle sensor once per period and holds its torques. ``trajectory(t)`` moves the set
    point (rad); with a ``guard`` the trajectory is read at the guard's time, from the
    measured motion (:class:`ZmpGuard`). The zero-moment point and the footprint are recorded every
    period. The ``ddc`` graph (``fg experiment ddc``) runs the same plant and servo as
    boards.
    """
    set_point = np.asarray(controller.theta_d, dtype=np.float64)
    start = set_point if theta0 is None else np.asarray(theta0, dtype=np.float64)
    plant = MobilePlant(
        arm, ground, start, control_period=control_period, substeps=substeps, sensor=sensor
    )
    controller.rest_attitude = float(plant.q[2])
    n = int(round(duration / control_period))
    rows: dict[str, list[Any]] = {k: [] for k in ("t", "q", "v", "tau", "tip", "zmp", "fp", "imu")}
    for k in range(n):
        t = k * control_period
        imu = plant.measure()
        q, v = plant.q, plant.v
        if trajectory is not None and guard is not None:
            measured = (
                np.concatenate([imu[:3], q[3:]]),
                np.concatenate([imu[3:6], v[3:]]),
                np.concatenate([imu[6:], plant.a[3:]]),
            )
            controller.theta_d = guard.step(t, control_period, trajectory, *measured)
        elif trajectory is not None:
            controller.theta_d = np.asarray(trajectory(t), dtype=np.float64)
        tau = controller.torque(
            control_period, q[3:], v[3:], plant.a[3:], imu[:3], imu[3:6], imu[6:]
        )
        plant.step(tau)
        if k % record_every == 0:
            rows["t"].append(plant.t)
            rows["q"].append(plant.q.copy())
            rows["v"].append(plant.v.copy())
            rows["tau"].append(tau.copy())
            rows["tip"].append(plant.tip())
            rows["zmp"].append(plant.zmp())
            rows["fp"].append(plant.footprint())
            rows["imu"].append(imu)
    return MobileRun(
        np.array(rows["t"]),
        np.array(rows["q"]),
        np.array(rows["v"]),
        np.array(rows["tau"]),
        np.array(rows["tip"]),
        arm.tip_in_vehicle(controller.theta_d if trajectory is None else set_point),
        np.array(rows["zmp"]),
        np.array(rows["fp"]),
        np.array(rows["imu"]),
    )
