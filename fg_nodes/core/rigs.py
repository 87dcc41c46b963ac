"""Single-joint rigs on the plant: a slowly rising push at the endpoint (thesis 3.4, 4.2),
and the sensor pressed against a stiff face under force feedback (3.2, Table I).

The thesis measures friction rejection with a hand push at the endpoint that rises until
the arm moves: with zero motor torque (Fig. 7), under accommodation with the product
G_v·G_A at its stable maximum and a low G_v (Fig. 8), and under NAC with the same G_A and
B_des equal to that low G_v (Fig. 9). :func:`push_breakaway` runs that test on one joint:
the plant is pushed along the direction joint 1 moves the fixture, joint 1 runs the law
under test on the JR3's τ_e1 = (Jᵀ f_e)₁ and encoder-difference velocity with one servo
tick of delay, joints 2 and 4 are servo-held. Nothing here knows a friction level: the
arm moves when the plant's stick/slip friction lets it.

Laws on joint 1 (ω₁ measured, τ_e1 sensed, T the servo period):

* ``off``: τ₁ = 0;
* ``accommodation`` (eq. 24 with v0 = 0): τ₁ = G_v (G_A τ_e1 − ω₁);
* ``nac`` (eq. 59–66, joint form, v0 = 0): τ_imp = B_des (G_A τ_e1 − ω₁),
  ω_des ← ω_des + T (τ_imp + τ_e1)/H₁₁, τ₁ = τ_imp + K_v (ω_des − ω₁).

:func:`force_feedback_press` runs Table I's test: joint 1 under the explicit
force-feedback loop of accommodation, τ₁ = G_v (ω_ff + G_A τ_e1 − ω₁), pressing the
fixture on a face; whether the contact holds or chatters comes out of the drive physics.

Units: N, N·m, rad, rad/s, s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from fg_nodes.core.plant import Plant
from fg_nodes.core.plant.plant import ExternalPush

FloatArray = NDArray[np.float64]

__all__ = [
    "HOLD_KD",
    "HOLD_KP",
    "ImpedanceLaw",
    "ImpedanceRun",
    "Joint1Law",
    "PressRun",
    "PushRun",
    "force_feedback_press",
    "impedance_push",
    "push_breakaway",
    "push_direction",
    "sense",
    "sensed_wrench",
]

#: PD gains (N·m/rad, N·m·s/rad) holding joints 2 and 4 while joint 1 is under test
HOLD_KP = np.array([0.0, 4000.0, 40.0])
HOLD_KD = np.array([0.0, 150.0, 1.0])


def sensed_wrench(plant: Plant, qe: FloatArray) -> FloatArray:
    """The decoded JR3 wrench (f_x, f_y, m_z) turned into the base frame (N, N·m) at the
    encoder angles ``qe``."""
    ws = plant.jr3.wrench_from_raw(plant.jr3_raw())
    th = plant.arm.sensor_pose(qe)[2]
    c, s = math.cos(th), math.sin(th)
    return np.array([c * ws[0] - s * ws[1], s * ws[0] + c * ws[1], ws[5]])


def sense(plant: Plant, prev: FloatArray, dt: float) -> tuple[FloatArray, FloatArray, FloatArray]:
    """What a joint loop on the boards sees: the encoder angles q (rad), their difference
    velocity over ``dt`` from ``prev`` (rad/s) and τ_e = Jᵀ f_e (N·m) of the decoded JR3
    wrench turned into the base frame."""
    qe, w, _fe, tau_e = _sense_with_wrench(plant, prev, dt)
    return qe, w, tau_e


def _sense_with_wrench(
    plant: Plant, prev: FloatArray, dt: float
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """:func:`sense` and the base-frame wrench f_e it computed τ_e from."""
    qe = plant.encoder_angles()
    w = (qe - prev) / dt
    fe = sensed_wrench(plant, qe)
    return qe, w, fe, np.asarray(plant.arm.jacobian(qe).T @ fe, dtype=np.float64)


class RigError(ValueError):
    """A rig set up with bad values (names the value)."""


@dataclass(frozen=True)
class Joint1Law:
    """The law on joint 1: ``kind`` with its gains (unused ones ignored).

    g_v: velocity gain, N·m·s/rad; g_a: joint-space admittance G_A = J⁻¹ A J⁻ᵀ for
    joint 1, rad/(N·m·s); b_des: NAC damping, N·m·s/rad; k_v: NAC inner velocity gain,
    N·m·s/rad; inertia: the NAC model's H₁₁, kg·m².
    """

    kind: Literal["off", "accommodation", "nac"]
    g_v: float = 0.0
    g_a: float = 0.0
    b_des: float = 0.0
    k_v: float = 0.0
    inertia: float = 1.0

    def __post_init__(self) -> None:
        if self.kind not in ("off", "accommodation", "nac"):
            raise RigError(f"law must be off, accommodation or nac, got {self.kind!r}")
        for name in ("g_v", "g_a", "b_des", "k_v"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0.0):
                raise RigError(f"{name} must be finite and >= 0, got {v!r}")
        if not (math.isfinite(self.inertia) and self.inertia > 0.0):
            raise RigError(f"inertia must be > 0 kg·m², got {self.inertia!r}")


@dataclass(frozen=True)
class PushRun:
    """One push, a sample per servo tick: times t (s), push force (N), the link angles q and
    velocities q̇ (rad, rad/s; (n, 3)), the motor torques commanded (N·m, (n, 3)) and the
    true wrench on the robot (f_x, f_y, m_z; N, N·m, base frame; (n, 3)).

    direction: the push's unit direction (base_link); breakaway_force: the push force (N)
    when joint 1 first moved faster than the run's threshold for its hold time, or None if
    it never did; breakaway_time: s, or None.
    """

    t: FloatArray
    push: FloatArray
    q: FloatArray
    qdot: FloatArray
    torque: FloatArray
    wrench: FloatArray
    direction: tuple[float, float]
    breakaway_force: float | None
    breakaway_time: float | None


def push_direction(plant: Plant, q: FloatArray) -> tuple[float, float]:
    """The unit direction (base_link) in which joint 1 moves the fixture origin at ``q``."""
    col = plant.arm.jacobian(q)[:2, 0]
    n = float(np.hypot(col[0], col[1]))
    if n <= 0.0:
        raise RigError("joint 1 does not move the fixture origin at this configuration")
    return float(col[0] / n), float(col[1] / n)


def push_breakaway(
    plant: Plant,
    law: Joint1Law,
    *,
    rate: float,
    peak: float,
    start: float = 0.1,
    duration: float | None = None,
    speed: float = 2e-3,
    hold: float = 0.02,
) -> PushRun:
    """Push ``plant`` at its fixture origin along :func:`push_direction`, rising at ``rate``
    N/s from ``start`` s to ``peak`` N, with joint 1 under ``law``; stop ``hold`` s after
    joint 1 has moved faster than ``speed`` rad/s for ``hold`` s, or after ``duration``
    (default: the ramp's length plus 1 s).

    The plant should be clear of the block: nothing but the push loads the fixture.
    """
    for name, v in (("rate", rate), ("peak", peak), ("speed", speed)):
        if not (math.isfinite(v) and v > 0.0):
            raise RigError(f"{name} must be positive, got {v!r}")
    dt = plant.params.servo_period
    q_hold = plant.encoder_angles()
    d = push_direction(plant, q_hold)
    push = ExternalPush(start, rate, peak, math.inf, d, (0.0, 0.0))
    plant.set_external_push(push)
    end = start + peak / rate + 1.0 if duration is None else duration
    prev = q_hold.copy()
    pending = np.zeros(3)
    omega_des = 0.0
    ts: list[float] = []
    pushes: list[float] = []
    qs: list[FloatArray] = []
    qds: list[FloatArray] = []
    torques: list[FloatArray] = []
    wrenches: list[FloatArray] = []
    moving = 0.0
    brk_t: float | None = None
    brk_f: float | None = None
    t = 0.0
    while t < end:
        qe, w, tau_e = sense(plant, prev, dt)
        prev = qe
        tau_e1 = float(tau_e[0])
        tau = -HOLD_KP * (qe - q_hold) - HOLD_KD * w
        if law.kind == "accommodation":
            tau[0] = law.g_v * (law.g_a * tau_e1 - w[0])
        elif law.kind == "nac":
            tau_imp = law.b_des * (law.g_a * tau_e1 - w[0])
            omega_des += dt * (tau_imp + tau_e1) / law.inertia
            tau[0] = tau_imp + law.k_v * (omega_des - w[0])
        else:
            tau[0] = 0.0
        plant.step(dt, pending)  # the torque computed last tick reaches the motors now
        applied, pending = pending, tau
        t = plant.time
        gt = plant.ground_truth()
        force = push.magnitude(t)
        v1 = float(gt.qdot[0])
        ts.append(t)
        pushes.append(force)
        qs.append(np.array(gt.q, dtype=np.float64))
        qds.append(np.array(gt.qdot, dtype=np.float64))
        torques.append(np.array(applied, dtype=np.float64))
        wrenches.append(np.array(gt.wrench_base, dtype=np.float64))
        if brk_t is None:
            moving = moving + dt if abs(v1) > speed else 0.0
            if moving >= hold - 1e-12:
                brk_t = t - moving
                brk_f = push.magnitude(brk_t)
                end = min(end, t + hold)
    return PushRun(
        np.array(ts),
        np.array(pushes),
        np.array(qs),
        np.array(qds),
        np.array(torques),
        np.array(wrenches),
        d,
        brk_f,
        brk_t,
    )


@dataclass(frozen=True)
class PressRun:
    """One press, a sample per servo tick: times t (s), the sensed joint-1 contact torque
    τ_e1 (N·m), link angles q (rad, (n, 3)), the true wrench on the robot (f_x, f_y, m_z;
    base frame, (n, 3)) and the fixels' normal contact forces (N, (n, 3)); ``expected``: the
    accommodation equilibrium −G_v ω_ff / (1 + G_v G_A) of τ_e1 (N·m)."""

    t: FloatArray
    tau_e1: FloatArray
    q: FloatArray
    wrench: FloatArray
    contact: FloatArray
    expected: float


def force_feedback_press(
    plant: Plant,
    q_hold: FloatArray,
    *,
    g_v: float,
    g_a: float,
    tau_static: float = 4.0,
    duration: float = 0.6,
) -> PressRun:
    """Press ``plant`` (posed so that joint 1 drives the fixture into a face) with joint 1
    under τ₁ = G_v (ω_ff + G_A τ_e1 − ω₁), ω_ff chosen so the equilibrium contact torque is
    ``tau_static`` N·m, joints 2 and 4 held at ``q_hold``; one tick of board delay."""
    for name, v in (("g_v", g_v), ("g_a", g_a), ("duration", duration)):
        if not (math.isfinite(v) and v > 0.0):
            raise RigError(f"{name} must be positive, got {v!r}")
    dt = plant.params.servo_period
    w_ff = tau_static * (1.0 + g_v * g_a) / g_v
    prev = plant.encoder_angles()
    pending = np.zeros(3)
    ts, te, qs, ws, cs = [], [], [], [], []
    for _ in range(int(round(duration / dt))):
        qe, w, tau_e = sense(plant, prev, dt)
        prev = qe
        tau = -HOLD_KP * (qe - q_hold) - HOLD_KD * w
        tau[0] = g_v * (w_ff + g_a * tau_e[0] - w[0])
        plant.step(dt, pending)  # the torque computed last tick reaches the motors now
        pending = tau
        gt = plant.ground_truth()
        ts.append(plant.time)
        te.append(float(tau_e[0]))
        qs.append(np.array(gt.q, dtype=np.float64))
        ws.append(np.array(gt.contact_wrench_base, dtype=np.float64))
        cs.append(np.array(gt.contact_normal_forces, dtype=np.float64))
    return PressRun(
        np.array(ts),
        np.array(te),
        np.array(qs),
        np.array(ws),
        np.array(cs),
        -g_v * w_ff / (1.0 + g_v * g_a),
    )


@dataclass(frozen=True)
class ImpedanceLaw:
    """A desired stiffness and damping on joints 1 and 2 (N·m/rad, N·m·s/rad; joint 4 held):

    * ``accommodation`` (eq. 61 on the motors): τ = −K_des (q − q0) − B_des ω;
    * ``nac`` (eq. 64–66, 69): τ_imp = −K_des (q − q0) − B_des ω, ω_des ← ω_des +
      T H⁻¹ (τ_imp + τ_e), τ = τ_imp + K_v (ω_des − ω), with ``inertia`` the 2×2 model H
      of joints 1, 2 (kg·m²).
    """

    kind: Literal["accommodation", "nac"]
    k_des: tuple[float, float]
    b_des: tuple[float, float]
    k_v: float = 126.0
    inertia: tuple[tuple[float, float], tuple[float, float]] = ((1.0, 0.0), (0.0, 1.0))


@dataclass(frozen=True)
class ImpedanceRun:
    """One push under an impedance law, a sample per servo tick: times t (s), encoder
    angles q (rad, (n, 3)), the sensed wrench f_e in base (N, N·m, (n, 3)), the push
    magnitude (N) along ``direction``, and the held pose q0 (rad)."""

    t: FloatArray
    q: FloatArray
    sensed: FloatArray
    push: FloatArray
    direction: tuple[float, float]
    q0: FloatArray


def impedance_push(
    plant: Plant, law: ImpedanceLaw, push: ExternalPush, *, duration: float
) -> ImpedanceRun:
    """Push ``plant`` with ``push`` while joints 1, 2 run ``law`` about the start pose and
    joint 4 is held; one tick of board delay, encoder-difference velocities."""
    if not (math.isfinite(duration) and duration > 0.0):
        raise RigError(f"duration must be positive, got {duration!r}")
    dt = plant.params.servo_period
    q0 = plant.encoder_angles()
    k = np.array(law.k_des, dtype=np.float64)
    b = np.array(law.b_des, dtype=np.float64)
    h_inv = np.linalg.inv(np.array(law.inertia, dtype=np.float64))
    plant.set_external_push(push)
    prev = q0.copy()
    pending = np.zeros(3)
    omega_des = np.zeros(2)
    ts, qs, fs, ps = [], [], [], []
    for _ in range(int(round(duration / dt))):
        qe, w, fe, tau_e = _sense_with_wrench(plant, prev, dt)
        prev = qe
        tau = -HOLD_KP * (qe - q0) - HOLD_KD * w
        tau_imp = -k * (qe[:2] - q0[:2]) - b * w[:2]
        if law.kind == "nac":
            omega_des = omega_des + dt * (h_inv @ (tau_imp + tau_e[:2]))
            tau[:2] = tau_imp + law.k_v * (omega_des - w[:2])
        else:
            tau[:2] = tau_imp
        ts.append(plant.time)
        qs.append(qe.copy())
        fs.append(fe)
        ps.append(push.magnitude(plant.time))
        plant.step(dt, pending)  # the torque computed last tick reaches the motors now
        pending = tau
    return ImpedanceRun(
        np.array(ts), np.array(qs), np.array(fs), np.array(ps), push.direction, q0.copy()
    )
