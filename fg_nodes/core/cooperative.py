"""Two mobile robots inserting a truss segment into a slanted stage (the mobile field robot
paper's second test, Figs. 12–16): a master under position control and a slave under
hybrid position/force control, feeling their way by the contact state.

Planar model, world frame x right, y up (m, N, N·m, rad), the origin at the master's
vehicle's centre of gravity at rest. Two robots of the paper's Table 1
(:class:`fg_nodes.core.mobile.MobileArm`), their bases ``base_distance`` (2.5 m) apart;
the slave (robot b) faces the master, so its own frame is the world's mirrored about its
base: x_w = base_distance − x_b, y_w = y_b, φ_w = π − φ_b (:class:`Mount`).

**The segment** (:class:`Segment`): a rigid bar of the paper's 2 kg and 0.21 kg·m²; as a
uniform bar that makes it L = √(12 I / m) = 1.12 m long, its width is ours (5 cm). It is a
:class:`fg_nodes.core.contact_state.Peg` standing on its bottom face: its pose is the
bottom face's middle p and the angle β of its axis from the vertical. Both hands hold its
top face, the master at the left end, the slave at the right end, each through a compliant
grasp (:class:`Grasp`: a spring and a damper in x, y and angle between the tip and its
grip point, the wrist whose force/torque sensor reads the grasp's wrench).

**The stage** (:class:`Stage`): the site of the contact-state model (a socket of width W
and depth D at the surface) turned by the stage's slant, 6°: its axis stands at 84° from
the horizontal (the paper's insertion angle). Contacts are the penalty contacts of
:class:`~fg_nodes.core.contact_state.PegAtSite` in the stage's frame, with normal damping
and regularised Coulomb friction, since here the segment moves under its own dynamics.

**The control** (Fig. 12, eq. 9): each robot's joint servo is the paper's PID through the
model (:class:`~fg_nodes.core.mobile.DDCController`, Table 1's gains, with or without
DDC), carrying the interaction wrench its wrist measures (the Jᵀ F of eq. 9). The master
holds the set point the plan gives; the slave (:class:`HybridController`) holds position
along x and the angle and controls the vertical force it applies to the segment to half
the segment's weight, with Table 1's force gains K_fp, K_fi per joint. The plan
(:class:`CooperativePlan`) moves the segment by the insertion strategy of
:mod:`fg_nodes.core.insertion` (surrogate sensing: the contact state estimated from the
sum of both wrists' wrenches, the direction of least resistance) through the thesis'
accommodation law, and tells each robot its grip's set point (the inter-robot messages).

:func:`simulate` runs it all, one 1 ms period at a time, in the order the
``cooperative`` graph's boards run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from fg_nodes.core.checks import all_finite
from fg_nodes.core.contact_state import (
    ContactEstimate,
    FloatArray,
    Peg,
    PegAtSite,
    Site,
    _cross,
    _rot,
    estimate,
)
from fg_nodes.core.insertion import InsertionStrategy, true_state
from fg_nodes.core.mobile import (
    DDCController,
    DivergedError,
    MobileArm,
    MobileParams,
    MobilePlant,
    mobile_params_from_mapping,
)

__all__ = [
    "FORCE_KI",
    "FORCE_KP",
    "CooperativePlan",
    "CooperativeRun",
    "CooperativeSetup",
    "Grasp",
    "HybridController",
    "Mount",
    "Segment",
    "SegmentBody",
    "Stage",
    "cooperative_setup_from_mapping",
    "rest_and_angles",
    "simulate",
    "tip_ik",
]

#: Table 1's force control gains per joint: proportional (dimensionless), integral (s⁻¹)
FORCE_KP = (1.0, 1.4, 1.4)
FORCE_KI = (0.5, 0.5, 0.5)


def _wrap(a: float) -> float:
    """An angle in (−π, π]."""
    return math.atan2(math.sin(a), math.cos(a))


@dataclass(frozen=True)
class Mount:
    """Where a robot's own frame sits in the world: its base's x (m) and whether it faces
    −x (mirrored)."""

    x: float = 0.0
    mirrored: bool = False

    def to_world(self, state: ArrayLike) -> FloatArray:
        """A tip state (x, y, φ, ẋ, ẏ, φ̇) of the robot's frame in the world's."""
        s = np.asarray(state, dtype=np.float64).reshape(6)
        if not self.mirrored:
            return np.array([s[0] + self.x, s[1], s[2], s[3], s[4], s[5]])
        return np.array([self.x - s[0], s[1], math.pi - s[2], -s[3], s[4], -s[5]])

    def pose_to_robot(self, x: float, y: float, phi: float) -> tuple[float, float, float]:
        """A world pose (x, y, φ) in the robot's frame."""
        if not self.mirrored:
            return x - self.x, y, phi
        return self.x - x, y, math.pi - phi

    def wrench_to_robot(self, w: ArrayLike) -> FloatArray:
        """A wrench (F_x, F_y, M_z) of the world's frame in the robot's (and back: the
        mirror is its own inverse)."""
        f = np.asarray(w, dtype=np.float64).reshape(3)
        return f.copy() if not self.mirrored else np.array([-f[0], f[1], -f[2]])


@dataclass(frozen=True)
class Segment:
    """The truss segment: ``mass`` (kg), ``inertia`` about its centre (kg·m², the paper's),
    ``width`` (m, ours); its length is a uniform bar's of that mass and inertia."""

    mass: float = 2.0
    inertia: float = 0.21
    width: float = 0.05
    gravity: float = 9.81

    def __post_init__(self) -> None:
        """Reject non-physical values, naming them."""
        for name in ("mass", "inertia", "width"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0.0):
                raise ValueError(f"segment {name} must be > 0, got {v!r}")

    @property
    def length(self) -> float:
        """√(12 I / m), m."""
        return math.sqrt(12.0 * self.inertia / self.mass)

    def peg(self) -> Peg:
        """The segment as the contact model's object."""
        return Peg(w=self.width, h=self.length, m=self.mass, g=self.gravity)


@dataclass(frozen=True)
class Stage:
    """The slanted stage: ``slant`` (rad, the socket's axis from the vertical, towards +x at
    the top), the socket's mouth (``mouth_x``, ``mouth_y``, world, m), ``width`` and
    ``depth`` (m), the contacts' ``mu``, ``stiffness`` (N/m), ``damping`` (N·s/m) and
    ``slip_velocity`` (m/s)."""

    slant: float = math.radians(6.0)
    mouth_x: float = 1.143
    mouth_y: float = -0.017
    width: float = 0.056
    depth: float = 0.1
    mu: float = 0.2
    stiffness: float = 1.0e5
    damping: float = 600.0
    slip_velocity: float = 2e-3

    def __post_init__(self) -> None:
        """Reject non-physical values, naming them."""
        if not (math.isfinite(self.slant) and abs(self.slant) < math.radians(45.0)):
            raise ValueError(f"stage slant must be within ±45°, got {self.slant!r} rad")
        for name in ("width", "depth", "stiffness"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0.0):
                raise ValueError(f"stage {name} must be > 0, got {v!r}")
        for name in ("mu", "damping", "slip_velocity"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0.0):
                raise ValueError(f"stage {name} must be ≥ 0, got {v!r}")

    @property
    def rotation(self) -> float:
        """The stage frame's angle in the world (−slant), rad."""
        return -self.slant

    def model(self, peg: Peg) -> PegAtSite:
        """The contact model in the stage's frame."""
        return PegAtSite(
            peg,
            Site(W=self.width, D=self.depth, x=0.0),
            mu=self.mu,
            stiffness=self.stiffness,
            damping=self.damping,
            slip_velocity=self.slip_velocity,
        )

    def to_stage(self, r: ArrayLike) -> FloatArray:
        """A world point in the stage's frame."""
        d = np.asarray(r, dtype=np.float64) - np.array([self.mouth_x, self.mouth_y])
        return np.asarray(_rot(-self.rotation) @ d, dtype=np.float64)

    def to_world(self, r: ArrayLike) -> FloatArray:
        """A stage-frame point in the world."""
        return np.asarray(
            np.array([self.mouth_x, self.mouth_y]) + _rot(self.rotation) @ np.asarray(r),
            dtype=np.float64,
        )


@dataclass(frozen=True)
class Grasp:
    """Each hand's compliant grasp: translational ``stiffness`` (N/m) and ``damping``
    (N·s/m), rotational ``rot_stiffness`` (N·m/rad) and ``rot_damping`` (N·m·s/rad)."""

    stiffness: float = 5.0e3
    damping: float = 50.0
    rot_stiffness: float = 3.0e3
    rot_damping: float = 10.0

    def __post_init__(self) -> None:
        """Reject non-physical values, naming them."""
        for name in ("stiffness", "damping", "rot_stiffness", "rot_damping"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0.0):
                raise ValueError(f"grasp {name} must be ≥ 0, got {v!r}")


#: the grips on the segment's top face, in its frame from the bottom middle (x across,
#: y along the axis) as a fraction of (width/2, length), and the tip's angle from the
#: segment's across axis: the master (left end, pointing +x), the slave (right end, −x)
GRIPS = (((-1.0, 1.0), 0.0), ((1.0, 1.0), math.pi))


def _grip_offset(peg: Peg, beta: float, i: int, *, from_centre: bool = False) -> FloatArray:
    """Grip ``i``'s point from the segment's bottom middle (or its centre) at angle β, in
    the world's axes."""
    (fx, fy), _ = GRIPS[i]
    along = (fy - 0.5) * peg.h if from_centre else fy * peg.h
    return np.asarray(_rot(beta) @ np.array([0.5 * fx * peg.w, along]), dtype=np.float64)


@dataclass
class SegmentBody:
    """The segment's dynamics at the stage, held by the two grasps.

    State: the centre ``c`` (world, m), the angle ``beta`` (rad, the axis from the
    vertical, anticlockwise), their rates ``v``, ``omega``. :meth:`grasp` gives the
    grasps' wrenches from the tips' states; :meth:`step` integrates one period under
    those wrenches (held) with gravity and the stage's contacts (``substeps`` per period).
    """

    segment: Segment
    stage: Stage
    grasp_law: Grasp
    c: FloatArray
    beta: float
    v: FloatArray = field(default_factory=lambda: np.zeros(2))
    omega: float = 0.0

    def __post_init__(self) -> None:
        """Build the contact model."""
        self.peg = self.segment.peg()
        self.model = self.stage.model(self.peg)

    @classmethod
    def at(
        cls, segment: Segment, stage: Stage, grasp: Grasp, p: ArrayLike, beta: float
    ) -> SegmentBody:
        """The segment at rest with its bottom face's middle at ``p`` (world) and angle β."""
        peg = segment.peg()
        c = np.asarray(p, dtype=np.float64) + _rot(beta) @ np.array([0.0, 0.5 * peg.h])
        return cls(segment, stage, grasp, c, float(beta))

    @property
    def bottom(self) -> FloatArray:
        """The bottom face's middle p (world)."""
        return np.asarray(self.c - _rot(self.beta) @ np.array([0.0, 0.5 * self.peg.h]))

    def grip(self, i: int) -> tuple[FloatArray, FloatArray, float]:
        """Grip ``i``'s point and velocity (world) and the angle its tip is to have."""
        r = _grip_offset(self.peg, self.beta, i, from_centre=True)
        vel = self.v + self.omega * np.array([-r[1], r[0]])
        return self.c + r, vel, self.beta + GRIPS[i][1]

    def grasp(self, tips: list[FloatArray]) -> list[FloatArray]:
        """The wrench (F_x, F_y, M_z; world) each grasp applies to its tip, from the tips'
        world states (x, y, φ, ẋ, ẏ, φ̇)."""
        g = self.grasp_law
        out = []
        for i, tip in enumerate(tips):
            r, vel, angle = self.grip(i)
            f = -g.stiffness * (tip[:2] - r) - g.damping * (tip[3:5] - vel)
            m = -g.rot_stiffness * _wrap(float(tip[2]) - angle) - g.rot_damping * (
                float(tip[5]) - self.omega
            )
            out.append(np.array([f[0], f[1], m]))
        return out

    def stage_pose(self) -> tuple[FloatArray, float, FloatArray, float]:
        """(p, θ, ṗ, θ̇) of the segment in the stage's frame."""
        rot = self.stage.rotation
        p = self.bottom
        r = p - self.c
        vp = self.v + self.omega * np.array([-r[1], r[0]])
        return self.stage.to_stage(p), self.beta - rot, _rot(-rot) @ vp, self.omega

    def contact_forces(self) -> list[tuple[FloatArray, FloatArray]]:
        """The stage's contacts now: (point, force on the segment), world."""
        p, th, vp, w = self.stage_pose()
        R = _rot(self.stage.rotation)
        return [
            (self.stage.to_world(r), np.asarray(R @ f, dtype=np.float64))
            for r, f in self.model.contacts(p, th, vp, w)
        ]

    def step(self, dt: float, tip_wrenches: list[FloatArray], substeps: int = 10) -> None:
        """One period ``dt`` under the grasps' wrenches on the tips (held; the segment
        feels their opposite at its grips).

        :class:`DivergedError`, the state left as it was, if the period would leave the
        segment in a non-finite state (wrenches too large for the integration to carry)."""
        h = dt / substeps
        before = (self.c, self.beta, self.v, self.omega)
        try:
            self._substeps(h, tip_wrenches, substeps)
        except (ArithmeticError, ValueError) as exc:  # an overflow in the contact model
            self.c, self.beta, self.v, self.omega = before
            raise DivergedError(f"the segment's period cannot be computed: {exc}") from exc
        if not all_finite([*self.c, self.beta, *self.v, self.omega]):
            self.c, self.beta, self.v, self.omega = before
            raise DivergedError(
                f"the segment's period under the tip wrenches"
                f" {[w.tolist() for w in tip_wrenches]} gives a non-finite state"
            )

    def _substeps(self, h: float, tip_wrenches: list[FloatArray], substeps: int) -> None:
        """:meth:`step`'s integration (a non-finite angle makes the next substep's
        trigonometry raise, which :meth:`step` turns into :class:`DivergedError`)."""
        seg = self.segment
        with np.errstate(over="ignore", invalid="ignore"):
            for _ in range(substeps):
                f = np.array([0.0, -seg.mass * seg.gravity])
                m = 0.0
                for i, w in enumerate(tip_wrenches):
                    r = _grip_offset(self.peg, self.beta, i, from_centre=True)
                    f = f - w[:2]
                    m += -float(w[2]) + _cross(r, -w[:2])
                for r, fc in self.contact_forces():
                    f = f + fc
                    m += _cross(r - self.c, fc)
                self.v = self.v + h * f / seg.mass
                self.omega += h * m / seg.inertia
                self.c = self.c + h * self.v
                self.beta += h * self.omega

    def true_state(self) -> int:
        """The contact state the stage's contacts make (for the record)."""
        return self.true_contacts()[0]

    def true_contacts(self) -> tuple[int, list[FloatArray]]:
        """The contact state the stage's contacts make and their points (world), for the
        record."""
        p, th, vp, w = self.stage_pose()
        contacts = self.model.contacts(p, th, vp, w)
        return true_state(self.model, contacts), [self.stage.to_world(r) for r, _ in contacts]


def tip_ik(
    params: MobileParams, d: ArrayLike, x: float, y: float, phi: float, elbow: float = -1.0
) -> FloatArray:
    """Joint angles Θ (rad) that put the tip at (x, y, φ) of the robot's frame with the
    vehicle at pose ``d`` (x_v, y_v, θ_v); ``elbow`` the sign of θ2. ValueError when the
    pose is out of reach."""
    xv, yv, tv = (float(c) for c in np.asarray(d, dtype=np.float64).reshape(3))
    l1, l2, l3 = params.link_lengths
    # the wrist (joint 3) in the vehicle's frame, from its first joint
    wx, wy = x - l3 * math.cos(phi) - xv, y - l3 * math.sin(phi) - yv
    c, s = math.cos(-tv), math.sin(-tv)
    wx, wy = c * wx - s * wy - params.mount[0], s * wx + c * wy - params.mount[1]
    r2 = wx * wx + wy * wy
    c2 = (r2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
    if not -1.0 <= c2 <= 1.0:
        raise ValueError(f"tip pose ({x:.3f}, {y:.3f}, {phi:.3f}) out of the arm's reach")
    t2 = math.copysign(math.acos(c2), elbow)
    t1 = math.atan2(wy, wx) - math.atan2(l2 * math.sin(t2), l1 + l2 * math.cos(t2))
    return np.array([t1, t2, _wrap(phi - tv - t1 - t2)])


def rest_and_angles(
    arm: MobileArm, mount: Mount, target: tuple[float, float, float]
) -> tuple[FloatArray, FloatArray]:
    """The vehicle's static rest under the arm holding its tip at the world pose
    ``target`` (unloaded), and the joint angles that do it: the pose the plan's set
    points are computed for."""
    rest = arm.rest_pose(np.zeros(3))
    for _ in range(3):
        theta = tip_ik(arm.params, rest, *mount.pose_to_robot(*target))
        rest = arm.rest_pose(theta)
    return rest, tip_ik(arm.params, rest, *mount.pose_to_robot(*target))


@dataclass
class HybridController(DDCController):
    """The slave's hybrid position/force servo (Fig. 12).

    On the force-controlled task directions (``axes``: 1 for x, y, φ of the robot's
    frame) the hand is to apply ``f_des`` (N, N·m) to the object, with Table 1's per-joint
    gains ``kfp`` and ``kfi`` (s⁻¹) on the force error in joint space, e = Jᵀ S (f_des −
    f); on the others the PID of :class:`DDCController` holds the joint errors of those
    directions only. The wrist's wrench is carried as in eq. 9 (Jᵀ F), so the force loop
    leaves the joints with the acceleration a_cmd + H⁻¹((1 + K_fp) e + K_fi ∫ e), and that
    acceleration is what the computed torque, and DDC's prediction of the vehicle, work
    with."""

    axes: FloatArray = field(default_factory=lambda: np.array([0.0, 1.0, 0.0]))
    f_des: FloatArray = field(default_factory=lambda: np.zeros(3))
    kfp: FloatArray = field(default_factory=lambda: np.array(FORCE_KP))
    kfi: FloatArray = field(default_factory=lambda: np.array(FORCE_KI))
    force_integral: FloatArray = field(default_factory=lambda: np.zeros(3))

    def forget(self) -> None:
        """As :meth:`DDCController.forget`, and the force loop's integral too."""
        super().forget()
        self.force_integral = np.zeros(3)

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
        """Joint torques (N·m); ``wrench`` (required) is the wrist's reading of what the
        object applies to the tip, robot frame."""
        if wrench is None:
            raise ValueError("the hybrid servo needs the wrist's wrench")
        w = np.asarray(wrench, dtype=np.float64)
        # the model's pose, the tip's Jacobian and the mass matrix, once for the force law
        # and the computed torque
        q = self.model_pose(theta, d)
        J_full = self.arm.tip_jacobian(q)
        H_full = self.arm.mass_matrix(q)
        J = J_full[:, 3:]
        S = np.diag(self.axes)
        # the position error of the position-controlled directions, as joint angles
        P = np.linalg.solve(J, (np.eye(3) - S) @ J)
        a_cmd = self.pid(dt, P @ (self.theta_d - theta), omega)
        err = J.T @ (S @ (self.f_des + w))  # f_des minus the hand's force, −w
        self.force_integral = self.force_integral + dt * err
        H = H_full[3:, 3:]
        a_force = np.linalg.solve(H, (1.0 + self.kfp) * err + self.kfi * self.force_integral)
        return self._computed_torque(
            a_cmd + a_force, q, J_full, H_full, omega, alpha, dd, ddd, w, cancel=True
        )


@dataclass
class CooperativePlan:
    """The insertion plan (the master's sequencer): every ``period`` s it reads both wrists
    and the master's tip, names the contact state from the sum of the wrenches (the
    segment's pose from the master's kinematics and its grasp), and moves the segment's
    desired pose by the strategy's twist (stage frame) plus ``compliance`` (m/s per N,
    rad/s per N·m) times the contact wrench it estimates: the thesis' accommodation law.
    ``estimated``: the states named; ``inserted_at``: the time the strategy ended."""

    segment: Segment
    stage: Stage
    strategy: InsertionStrategy
    p_des: FloatArray
    beta_des: float
    period: float = 0.01
    compliance: tuple[float, float] = (2e-4, 5e-3)
    force_noise: float = 0.5
    moment_noise: float = 0.05
    estimated: list[int] = field(default_factory=list)
    last: ContactEstimate | None = None
    inserted_at: float | None = None

    def __post_init__(self) -> None:
        """The contact model's object."""
        self.peg = self.segment.peg()

    def segment_pose(self, master_tip: ArrayLike) -> tuple[FloatArray, float]:
        """The segment's bottom middle and angle (world) from the master's tip (world)."""
        tip = np.asarray(master_tip, dtype=np.float64)
        beta = float(tip[2]) - GRIPS[0][1]
        return tip[:2] - _grip_offset(self.peg, beta, 0), beta

    def hand_wrench(
        self, p: FloatArray, beta: float, wrenches: list[FloatArray]
    ) -> tuple[FloatArray, float]:
        """The hands' summed force on the segment and its moment about the top face's
        middle (world), from the wrists' readings (what the segment applies to each tip,
        world)."""
        s = p + _rot(beta) @ np.array([0.0, self.peg.h])
        F = np.zeros(2)
        M = 0.0
        for i, w in enumerate(wrenches):
            r = p + _grip_offset(self.peg, beta, i)
            F = F - w[:2]
            M += -float(w[2]) + _cross(r - s, -w[:2])
        return F, M

    def step(self, t: float, master_tip: ArrayLike, wrenches: list[FloatArray]) -> None:
        """One planning period at time ``t`` (s) from the master's tip and both wrists'
        readings (world)."""
        if self.inserted_at is not None:
            return
        p, beta = self.segment_pose(master_tip)
        F, M = self.hand_wrench(p, beta, wrenches)
        rot = self.stage.rotation
        Rs = _rot(-rot)
        ps, th = self.stage.to_stage(p), beta - rot
        Fs = Rs @ F
        # the estimator takes the weight along its frame's −y: in the stage's frame it
        # leans by the slant, so the reading it is given carries the difference
        _, s_pt, centre = self.peg.frame(ps, th)
        fg = Rs @ np.array([0.0, -self.peg.m * self.peg.g])
        lean = fg - np.array([0.0, -self.peg.m * self.peg.g])
        e = estimate(
            Fs + lean,
            M + _cross(centre - s_pt, lean),
            self.peg,
            ps,
            th,
            site_depth=self.stage.depth,
            friction_angle=math.atan(self.stage.mu),
            force_noise=self.force_noise,
            moment_noise=self.moment_noise,
        )
        self.last = e
        self.estimated.append(e.state)
        if self.strategy.done(self.estimated):
            self.inserted_at = t
            return
        cmd = self.strategy.command(e, ps, th, self.peg.w)
        # the contacts' wrench on the segment about its centre: what the hands and the
        # weight leave over
        fc = -(Fs + fg)
        mc = -(M + _cross(centre - s_pt, fg)) - _cross(centre - s_pt, fc)
        twist_s = np.array(
            [
                cmd[0] + self.compliance[0] * fc[0],
                cmd[1] + self.compliance[0] * fc[1],
                cmd[2] + self.compliance[1] * mc,
            ]
        )
        # the desired pose moves by the twist (of the bottom middle, stage frame → world)
        self.p_des = self.p_des + self.period * (_rot(rot) @ twist_s[:2])
        self.beta_des += self.period * float(twist_s[2])

    def joint_targets(
        self, params: MobileParams, mounts: tuple[Mount, Mount], rests: list[FloatArray]
    ) -> list[FloatArray]:
        """Each robot's joint set point for its grip's desired pose (its own frame, the
        vehicle at its unloaded rest ``rests[i]``); ValueError when one is out of reach."""
        return [
            tip_ik(params, rest, *mount.pose_to_robot(*target))
            for mount, rest, target in zip(mounts, rests, self.grip_targets(), strict=True)
        ]

    def grip_targets(self) -> list[tuple[float, float, float]]:
        """Each hand's desired tip pose (x, y, φ; world) for the segment's desired pose."""
        out = []
        for i, (_, angle) in enumerate(GRIPS):
            r = self.p_des + _grip_offset(self.peg, self.beta_des, i)
            out.append((float(r[0]), float(r[1]), self.beta_des + angle))
        return out


@dataclass(frozen=True)
class CooperativeSetup:
    """The task (module docstring): the robot (``arm``, no payload: the segment is the
    load), the two bases, the segment, the stage, the grasps, the segment's start (its
    bottom's middle ``start`` in the stage's frame, m, and angle ``start_beta`` from the
    vertical, rad), where the plan believes the socket is along the stage (``site_guess``,
    stage frame, m), the strategy's ``speed`` (m/s), the slave's share of the weight
    (``slave_share``), the plan's ``plan_period`` (s) and the estimator's noise levels."""

    arm: MobileParams = field(default_factory=lambda: MobileParams(payload=0.0))
    base_distance: float = 2.5
    segment: Segment = field(default_factory=Segment)
    stage: Stage = field(default_factory=Stage)
    grasp: Grasp = field(default_factory=Grasp)
    start: tuple[float, float] = (0.015, 0.08)
    start_beta: float = 0.0
    site_guess: float = 0.0
    speed: float = 0.02
    slide: float = 0.01
    slave_share: float = 0.5
    plan_period: float = 0.01
    control_period: float = 1e-3
    substeps: int = 10
    force_noise: float = 0.5
    moment_noise: float = 0.05

    def mounts(self) -> tuple[Mount, Mount]:
        """The master's and the slave's frames in the world."""
        return Mount(0.0, False), Mount(self.base_distance, True)

    def initial_segment(self) -> SegmentBody:
        """The segment at its start."""
        p = self.stage.to_world(self.start)
        return SegmentBody.at(self.segment, self.stage, self.grasp, p, self.start_beta)

    def plan(self, feel: bool = True) -> CooperativePlan:
        """The master's plan, its desired pose the segment's start (``feel`` false: the
        strategy without the estimated contacts, straight down the socket's axis)."""
        body = self.initial_segment()
        strategy = InsertionStrategy(
            site_guess=self.site_guess, speed=self.speed, slide=self.slide, feel=feel
        )
        return CooperativePlan(
            self.segment,
            self.stage,
            strategy,
            body.bottom.copy(),
            body.beta,
            period=self.plan_period,
            force_noise=self.force_noise,
            moment_noise=self.moment_noise,
        )

    def start_angles(self) -> list[tuple[FloatArray, FloatArray]]:
        """Each robot's (vehicle rest, joint angles) holding its grip of the segment's
        start, unloaded (:func:`rest_and_angles`)."""
        arm = MobileArm(self.arm)
        targets = self.plan().grip_targets()
        return [rest_and_angles(arm, m, t) for m, t in zip(self.mounts(), targets, strict=True)]

    def slave_force(self) -> FloatArray:
        """The force the slave's hand is to apply to the segment (its frame): its share of
        the weight, up."""
        return np.array([0.0, self.slave_share * self.segment.mass * self.segment.gravity, 0.0])


def _section(doc: Any, name: str, cls: type, rename: dict[str, str] | None = None) -> Any:
    """Dataclass ``cls`` from the mapping ``doc[name]`` (ValueError names the section and
    the key)."""
    import dataclasses

    raw = doc.get(name, {}) if isinstance(doc, dict) else None
    if not isinstance(raw, dict):
        raise ValueError(f"{name}: expected a mapping, got {raw!r}")
    values = dict(raw)
    for old, new in (rename or {}).items():
        if old in values:
            v = values.pop(old)
            values[new] = math.radians(float(v)) if old.endswith("_deg") else v
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(values) - known)
    if unknown:
        raise ValueError(f"{name}: unknown key(s) {unknown}; known: {sorted(known)}")
    try:
        out = {
            k: tuple(float(x) for x in v) if isinstance(v, list | tuple) else float(v)
            for k, v in values.items()
        }
        return cls(**out)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: {exc}") from exc


def cooperative_setup_from_mapping(doc: dict[str, Any]) -> CooperativeSetup:
    """The task from a mapping of sections ``robot`` (its payload 0 unless given: the
    segment is the load), ``segment``, ``stage`` (``slant_deg`` in degrees), ``grasp``,
    ``task`` and ``estimator`` (configs/mobile/cooperative.yaml); ValueError names the
    section and the key."""
    sections = {"robot", "segment", "stage", "grasp", "task", "estimator"}
    unknown = sorted(set(doc) - sections)
    if unknown:
        raise ValueError(f"unknown section(s) {unknown}; known: {sorted(sections)}")
    task = dict(doc.get("task", {}) or {})
    task.update(doc.get("estimator", {}) or {})
    known = {
        "base_distance",
        "start",
        "start_beta",
        "site_guess",
        "speed",
        "slide",
        "slave_share",
        "plan_period",
        "force_noise",
        "moment_noise",
    }
    bad = sorted(set(task) - known)
    if bad:
        raise ValueError(f"task/estimator: unknown key(s) {bad}; known: {sorted(known)}")
    try:
        kwargs: dict[str, Any] = {
            k: tuple(float(x) for x in v) if isinstance(v, list | tuple) else float(v)
            for k, v in task.items()
        }
    except (TypeError, ValueError) as exc:
        raise ValueError(f"task: {exc}") from exc
    if "start" in kwargs and len(kwargs["start"]) != 2:
        raise ValueError(f"task: start must be [x, y], got {task['start']!r}")
    return CooperativeSetup(
        arm=mobile_params_from_mapping({"payload": 0.0, **(doc.get("robot", {}) or {})}),
        segment=_section(doc, "segment", Segment),
        stage=_section(doc, "stage", Stage, {"slant_deg": "slant"}),
        grasp=_section(doc, "grasp", Grasp),
        **kwargs,
    )


@dataclass
class CooperativeRun:
    """A simulated insertion: per period the time (s), each robot's tip in the world (x,
    y, φ), each wrist's reading in its robot's frame (what the segment applies to the
    tip), the vehicles' poses (own frames), the segment's bottom middle and angle
    (world), the true contact state; per plan period the estimated state; and when the
    insertion ended (s, None: it did not)."""

    t: FloatArray
    tips: FloatArray
    wrenches: FloatArray
    vehicles: FloatArray
    segment: FloatArray
    true_states: FloatArray
    estimated: list[int]
    inserted_at: float | None


def simulate(
    setup: CooperativeSetup | None = None,
    *,
    ddc: bool = True,
    feel: bool = True,
    duration: float = 20.0,
    hold_after: float = 2.0,
    record_every: int = 10,
) -> CooperativeRun:
    """Run the cooperative insertion for ``duration`` s (or until ``hold_after`` s after
    the plan has ended it), both servos with or without DDC, in the order of the
    ``cooperative`` graph's boards: at tick k both plants give their tips (t_k), the
    segment the grasps' wrenches and the wrists' readings, the plan (every plan period)
    the set points the servos take at tick k + 1, the servos their torques; then plants
    and segment step to t_{k+1} under the torques and wrenches of t_k."""
    su = setup or CooperativeSetup()
    mounts = su.mounts()
    body = su.initial_segment()
    plan = su.plan(feel)
    zero = (np.zeros(3), np.zeros(3))
    plants: list[MobilePlant] = []
    servos: list[DDCController] = []
    rests: list[FloatArray] = []
    for i, (rest, theta0) in enumerate(su.start_angles()):
        arm = MobileArm(su.arm)
        rests.append(rest)
        plant = MobilePlant(
            arm, lambda t: zero, theta0, control_period=su.control_period, substeps=su.substeps
        )
        plants.append(plant)
        kwargs: dict[str, Any] = {"theta_d": theta0.copy(), "ddc": ddc}
        servo: DDCController = (
            DDCController(arm, **kwargs)
            if i == 0
            else HybridController(arm, f_des=su.slave_force(), **kwargs)
        )
        servo.rest_attitude = float(plant.q[2])
        servos.append(servo)
    every = max(1, round(su.plan_period / su.control_period))
    n = int(round(duration / su.control_period))
    rows: dict[str, list[Any]] = {k: [] for k in ("t", "tips", "w", "veh", "seg", "true")}
    end: int | None = None
    for k in range(n):
        t = k * su.control_period
        tips = [m.to_world(p.tip_state()) for m, p in zip(mounts, plants, strict=True)]
        on_tips = body.grasp(tips)  # world
        readings = [m.wrench_to_robot(w) for m, w in zip(mounts, on_tips, strict=True)]
        targets = None
        if k % every == 0:
            plan.step(t, tips[0], on_tips)
            if plan.inserted_at is not None and end is None:
                end = k + int(round(hold_after / su.control_period))
            targets = plan.joint_targets(su.arm, mounts, rests)
        if k % record_every == 0:
            rows["t"].append(t)
            rows["tips"].append([tp[:3] for tp in tips])
            rows["w"].append(readings)
            rows["veh"].append([p.q[:3].copy() for p in plants])
            rows["seg"].append([*body.bottom, body.beta])
            rows["true"].append(body.true_state())
        taus = []
        for i, (plant, servo) in enumerate(zip(plants, servos, strict=True)):
            imu = plant.measure()
            q, v = plant.q, plant.v
            taus.append(
                servo.torque(
                    su.control_period,
                    q[3:],
                    v[3:],
                    plant.a[3:],
                    imu[:3],
                    imu[3:6],
                    imu[6:],
                    readings[i],
                )
            )
        if targets is not None:  # the servos read the plan's set points one tick later
            for servo, theta_d in zip(servos, targets, strict=True):
                servo.theta_d = theta_d
        for plant, tau, w in zip(plants, taus, readings, strict=True):
            plant.step(tau, w)
        body.step(su.control_period, on_tips, su.substeps)
        if end is not None and k >= end:
            break
    return CooperativeRun(
        np.array(rows["t"]),
        np.array(rows["tips"]),
        np.array(rows["w"]),
        np.array(rows["veh"]),
        np.array(rows["seg"]),
        np.array(rows["true"]),
        plan.estimated,
        plan.inserted_at,
    )
