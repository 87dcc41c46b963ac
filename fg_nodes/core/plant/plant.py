"""The simulated AdeptOne plant: drives, arm, JR3 body, fixel plate and iron block.

Bodies and couplings (planar task; joint 3 locked):

    motor i (J_m,i) --k_d,b_d--> link joint i   (arm: pinocchio, joints 1, 2, 4)
    arm jr3 frame  --JR3 spring (k, b planar)--> fixel plate (rigid body, m_f, I_f)
    fixels (3 circles on the plate) --penalty contact--> fixed block
    external push --> plate

* **Arm**: the URDF's links up to and including the arm side of the JR3; the
  plate's inertia is removed from joint 4 and simulated as its own body, so the
  total inertia equals the URDF's.  Link accelerations come from pinocchio's ABA
  with the coupling torques and the JR3 reaction mapped by the jr3 frame Jacobian.
* **Drives**: each motor inertia is ``J_m,i = drive_inertia_ratio · H_ii(q_ref)``
  (the fitted ratio that sets the passive force-feedback limit, see
  docs/plant.md); motor torques are clipped at their limits and optionally
  lagged by a first-order current loop; friction acts on the motor side
  (see :mod:`fg_nodes.core.plant.friction`).
* **JR3**: a planar spring-damper between the arm's jr3 point and the plate's
  attachment point (the fixture frame origin); the sensor reads the spring part
  (strain), plus the plate's weight on f_z, m_x, m_y.
* **End stops**: one-sided spring-dampers (20 Hz, ζ = 0.7) at the URDF joint limits.
* **Integration**: semi-implicit (symplectic) Euler with ``substeps`` per servo
  tick: all forces from the current positions and velocities, then velocities,
  then positions with the new velocities.  The constructor refuses substeps too
  long for the stiffest local mode.

State lives in plain attributes (``q``, ``qd``, ``qm``, ``qmd`` in rad and rad/s,
``plate`` = plate centre of mass (x, y) m and angle rad, ``time`` s); read it
through :meth:`Plant.ground_truth` rather than relying on their layout.

The plant is driven by :meth:`Plant.step` (servo period, motor torques) and read
through :meth:`encoder_counts`, :meth:`jr3_raw` and :meth:`ground_truth`.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from fg_nodes.core.checks import all_finite
from fg_nodes.core.contact_state import Peg, PegAtSite, Site
from fg_nodes.core.insertion import true_state
from fg_nodes.core.kinematics import FIXTURE_FRAME, SENSOR_FRAME, ArmModel
from fg_nodes.core.plant.contact import Block, contact_force
from fg_nodes.core.plant.friction import friction_velocity_update
from fg_nodes.core.plant.params import PlantConfigError, PlantParams
from fg_nodes.core.plant.sensors import Jr3Model, encoder_counts

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

#: Natural frequency (Hz) of the mechanical end stops at the URDF joint limits.
STOP_FREQUENCY: float = 20.0
#: Damping ratio of the end stops.
STOP_DAMPING_RATIO: float = 0.7


def _stop(q: float, v: float, lo: float, hi: float, k: float, b: float) -> float:
    """End-stop torque (N·m) on a joint at q (rad), q̇ (rad/s) beyond [lo, hi]; pushes only."""
    if q < lo:
        t = k * (lo - q) - b * v
        return t if t > 0.0 else 0.0
    if q > hi:
        t = k * (hi - q) - b * v
        return t if t < 0.0 else 0.0
    return 0.0


class PlantError(RuntimeError):
    """Bad input to a running plant (e.g. wrong torque vector, non-positive dt)."""


@dataclass(frozen=True)
class ExternalPush:
    """A ramped force on the fixel plate, like a hand push at the endpoint.

    The force (N, base_link) is ``direction · min(rate·(t − start), peak)`` for
    ``start ≤ t < start + peak/rate + hold`` and zero otherwise; it acts at ``point``
    (m, fixture frame).
    """

    start: float
    rate: float
    peak: float
    hold: float = math.inf
    direction: tuple[float, float] = (1.0, 0.0)
    point: tuple[float, float] = (0.0, 0.0)

    def magnitude(self, t: float) -> float:
        """Push magnitude (N) at time t (s)."""
        if t < self.start or self.peak <= 0.0 or self.rate <= 0.0:
            return 0.0
        t_peak = self.peak / self.rate
        if t - self.start >= t_peak + self.hold:
            return 0.0
        return min(self.rate * (t - self.start), self.peak)

    @classmethod
    def from_params(cls, p: PlantParams) -> ExternalPush | None:
        """The push configured in ``p`` or None if disabled (push_start < 0 or peak 0)."""
        if p.push_start < 0.0 or p.push_peak <= 0.0:
            return None
        dx, dy = p.push_direction
        n = math.hypot(dx, dy)
        return cls(
            p.push_start,
            p.push_rate,
            p.push_peak,
            p.push_hold,
            (dx / n, dy / n),
            (p.push_point[0], p.push_point[1]),
        )


@dataclass(frozen=True)
class GroundTruth:
    """A snapshot of the true plant state (SI units; planar vectors in base_link).

    ``sensor_wrench`` is what the JR3 body transmits in its own frame
    (f_x, f_y, f_z, m_x, m_y, m_z; force ON the robot); ``wrench_base`` is its
    planar part (f_x, f_y, m_z) in base_link axes about the fixture origin —
    the f_e of the controllers.  ``contact_wrench_base`` is the sum of the
    fixel contact forces and the push, about the same point.
    """

    time: float
    q: FloatArray
    qdot: FloatArray
    motor_angle: FloatArray
    motor_velocity: FloatArray
    motor_torque: FloatArray
    friction_torque: FloatArray
    stuck: tuple[bool, bool, bool]
    fixture_pose: FloatArray
    fixture_twist: FloatArray
    sensor_pose: FloatArray
    sensor_wrench: FloatArray
    wrench_base: FloatArray
    contact_wrench_base: FloatArray
    contact_forces: FloatArray
    contact_normal_forces: FloatArray
    contact_flags: tuple[bool, bool, bool]
    penetration: FloatArray
    external_force: FloatArray


@dataclass(frozen=True)
class _PlateInertia:
    mass: float
    izz: float  # about its centre of mass, kg m²
    com: tuple[float, float]  # in the fixture frame, m
    com_sensor: tuple[float, float, float]  # in the jr3 frame, m
    #: where the sensor's axis (the plate's attachment) is in the fixture frame, m
    sensor: tuple[float, float] = (0.0, 0.0)


def _plate_inertia(arm: ArmModel) -> _PlateInertia:
    """Read the fixture link's inertial block from the URDF."""
    try:
        root = ET.fromstring(arm.urdf_xml)
    except ET.ParseError as exc:
        raise PlantConfigError("urdf", f"cannot read {arm.source}: {exc}") from exc
    link = next((lk for lk in root.findall("link") if lk.attrib.get("name") == FIXTURE_FRAME), None)
    inert = None if link is None else link.find("inertial")
    if inert is None:
        raise PlantConfigError("urdf", f"{arm.source}: link 'fixture' has no <inertial>")
    try:
        m = float(inert.find("mass").attrib["value"])  # type: ignore[union-attr]
        org = inert.find("origin")
        c = [0.0, 0.0, 0.0] if org is None else [float(v) for v in org.attrib["xyz"].split()]
        izz = float(inert.find("inertia").attrib["izz"])  # type: ignore[union-attr]
    except (AttributeError, KeyError, ValueError) as exc:
        raise PlantConfigError("urdf", f"{arm.source}: bad fixture <inertial>: {exc}") from exc
    if m <= 0 or izz <= 0:
        raise PlantConfigError("urdf", f"{arm.source}: fixture mass and izz must be > 0")
    model = arm.model
    f_fix = model.frames[model.getFrameId(FIXTURE_FRAME)]
    f_jr3 = model.frames[model.getFrameId(SENSOR_FRAME)]
    if f_fix.parentJoint != f_jr3.parentJoint:
        raise PlantConfigError("urdf", "fixture and jr3 must hang on the same joint")
    rel = f_jr3.placement.inverse() * f_fix.placement
    rot = rel.rotation
    if abs(rot[2, 2] - 1.0) > 1e-9 or abs(rot[0, 1]) > 1e-9:
        raise PlantConfigError("urdf", "fixture frame must be parallel to the jr3 frame")
    cs = rel.act(np.array(c))
    on_axis = rel.inverse().translation  # the jr3 origin in the fixture frame
    return _PlateInertia(
        m,
        izz,
        (c[0], c[1]),
        (float(cs[0]), float(cs[1]), float(cs[2])),
        (float(on_axis[0]), float(on_axis[1])),
    )


def _arm_without_plate(arm: ArmModel, plate: _PlateInertia) -> Any:
    """Copy of the reduced model with the plate's inertia taken off joint 4."""
    model = pin.Model(arm.model)
    fr = model.frames[model.getFrameId(FIXTURE_FRAME)]
    j = fr.parentJoint
    I3 = np.diag([1e-12, 1e-12, plate.izz])
    # only the planar part (mass, com x/y, izz) matters for joints about z
    inert = pin.Inertia(plate.mass, np.array([plate.com[0], plate.com[1], 0.0]), I3)
    placement = pin.SE3(fr.placement.rotation, fr.placement.translation)
    model.inertias[j] = model.inertias[j] - placement.act(inert)
    return model


def _planar_chain(model: Any, fid: int) -> tuple[tuple[float, float, float], ...]:
    """Planar offsets (x, y, yaw) of joints 1, 2, 4 and of the jr3 frame, for float FK.

    Valid because every active joint turns about its local z axis and every placement
    is a translation plus a rotation about z; both are checked here.
    """
    out: list[tuple[float, float, float]] = []
    for j in range(1, model.njoints):
        if model.joints[j].shortname() != "JointModelRZ":
            raise PlantConfigError("urdf", f"joint {model.names[j]!r} is not a revolute z joint")
        out.append(_yaw_offset(model.jointPlacements[j], str(model.names[j])))
    fr = model.frames[fid]
    if fr.parentJoint != model.njoints - 1:
        raise PlantConfigError("urdf", "the jr3 frame must hang on joint 4")
    out.append(_yaw_offset(fr.placement, fr.name))
    return tuple(out)


def _yaw_offset(m: Any, name: str) -> tuple[float, float, float]:
    R = m.rotation
    if abs(R[2, 2] - 1.0) > 1e-9:
        raise PlantConfigError("urdf", f"placement of {name!r} is not a rotation about z")
    return float(m.translation[0]), float(m.translation[1]), math.atan2(R[1, 0], R[0, 0])


class Plant:
    """The simulated plant; mutable state over immutable :class:`PlantParams`.

    Call :meth:`step` once per servo tick with the motor torques (N·m, joints
    1, 2, 4); read :meth:`encoder_counts`, :meth:`jr3_raw`, :meth:`ground_truth`.
    """

    def __init__(self, params: PlantParams, arm: ArmModel) -> None:
        """Build the plant of ``params`` on ``arm`` (``fg_nodes.loaders.build_plant`` loads the
        arm ``params.urdf`` names); raises PlantConfigError for a model or a block that cannot
        be used."""
        self.params = params
        p = self.params
        if abs(arm.joint3_position - p.joint3_position) > 1e-12:
            raise PlantConfigError(
                "joint3_position",
                f"{p.joint3_position} m, but the arm model locks joint 3 at"
                f" {arm.joint3_position} m",
            )
        self.arm = arm
        self._plate = _plate_inertia(arm)
        self._model = _arm_without_plate(arm, self._plate)
        self._data = self._model.createData()
        self._fid_s = int(self._model.getFrameId(SENSOR_FRAME))
        self._chain = _planar_chain(self._model, self._fid_s)
        lim_lo = [float(x) for x in self._model.lowerPositionLimit]
        lim_hi = [float(x) for x in self._model.upperPositionLimit]
        self._limits = (tuple(lim_lo), tuple(lim_hi))
        H_ref = arm.inertia(p.drive_reference_configuration)
        #: motor-side inertias (kg·m²), link-side units
        self.motor_inertia = p.drive_inertia_ratio * np.diag(H_ref).copy()
        # end stops: a 20 Hz, ζ = 0.7 spring-damper on the link side of each joint
        w_stop = 2.0 * math.pi * STOP_FREQUENCY
        self._stop_gains = (
            tuple(float(h * w_stop**2) for h in np.diag(H_ref)),
            tuple(float(2.0 * STOP_DAMPING_RATIO * h * w_stop) for h in np.diag(H_ref)),
        )
        self.jr3 = Jr3Model.from_params(p)
        self.block = Block(*p.block_pose, *p.block_size)
        #: the slot environment's contact model (slot frame), None with the fixels
        self._slot: PegAtSite | None = None
        if p.environment == "slot":
            self._slot = PegAtSite(
                Peg(w=p.peg_size[0], h=p.peg_size[1], m=0.0, g=0.0),
                Site(W=p.slot_size[0], D=p.slot_size[1], x=0.0),
                mu=p.contact_friction,
                stiffness=p.contact_stiffness,
                damping=p.contact_damping,
                slip_velocity=p.contact_friction_velocity,
            )
        self._fixels = tuple(
            (p.fixel_positions[2 * i], p.fixel_positions[2 * i + 1]) for i in range(3)
        )
        cx, cy = self._plate.com
        #: largest distance (m) of a fixel centre from the plate's centre of mass
        self._plate_radius = max(math.hypot(x - cx, y - cy) for x, y in self._fixels)
        lo = self._model.lowerPositionLimit
        hi = self._model.upperPositionLimit
        q0 = np.array(p.initial_configuration)
        if np.any(q0 < lo) or np.any(q0 > hi):
            raise PlantConfigError(
                "initial_configuration",
                f"{q0.tolist()} rad outside the joint limits {lo.tolist()}..{hi.tolist()}",
            )
        self._push: ExternalPush | None = ExternalPush.from_params(p)
        self._check_substep()
        self.reset()
        pen = self._last_pen
        if self._slot is not None:
            touching = self.slot_contacts()
            if touching:
                raise PlantConfigError(
                    "slot_pose",
                    f"slot {list(p.slot_pose)} touches the peg at the start pose (contacts at"
                    f" {[[round(float(c), 4) for c in r] for r, _ in touching]} m)",
                )
        elif max(pen) > 0.0:
            raise PlantConfigError(
                "block_pose",
                f"block {list(p.block_pose)} overlaps the fixels at the start pose "
                f"(penetrations {[round(x, 6) for x in pen]} m)",
            )

    def _check_substep(self) -> None:
        """Refuse a substep too long for the stiffest local mode (explicit integration).

        Symplectic Euler is stable for ω·h < 2; this asks ω·h ≤ 1 for the plate held by
        the JR3 and all three fixels, in translation and rotation, and for every drive
        with its link fixed.
        """
        p = self.params
        h = p.servo_period / p.substeps
        m, izz = self._plate.mass, self._plate.izz
        cx, cy = self._plate.com
        ox, oy = self._plate.sensor
        k_rot = p.jr3_stiffness_torque + p.jr3_stiffness_force * ((ox - cx) ** 2 + (oy - cy) ** 2)
        k_rot += sum(p.contact_stiffness * ((x - cx) ** 2 + (y - cy) ** 2) for x, y in self._fixels)
        omegas = {
            "plate translation": math.sqrt((p.jr3_stiffness_force + 3 * p.contact_stiffness) / m),
            "plate rotation": math.sqrt(k_rot / izz),
        }
        for i, name in enumerate(("joint 1", "joint 2", "joint 4")):
            omegas[f"{name} drive"] = math.sqrt(p.drive_stiffness[i] / self.motor_inertia[i])
        name, w = max(omegas.items(), key=lambda kv: kv[1])
        if w * h > 1.0:
            need = math.ceil(w * p.servo_period)
            raise PlantConfigError(
                "substeps",
                f"{p.substeps} substeps per {p.servo_period} s tick are too few for the "
                f"{name} mode ({w / (2 * math.pi):.0f} Hz); use at least {need}",
            )

    # ----------------------------------------------------------------- state
    def reset(self, q: npt.ArrayLike | None = None) -> None:
        """Put the plant at rest at ``q`` (rad; default initial_configuration), time 0.

        Motors are aligned with the links, the JR3 is undeflected, every joint is stuck,
        the noise generator is re-seeded.
        """
        p = self.params
        try:
            q0 = np.array(p.initial_configuration if q is None else q, dtype=np.float64).reshape(3)
        except (TypeError, ValueError) as exc:
            raise PlantError(f"reset q must be 3 joint angles in rad, got {q!r}") from exc
        if not all_finite(q0):
            raise PlantError(f"reset q must be finite, got {q0.tolist()}")
        self.time = 0.0
        self.q = q0.copy()
        self.qd = np.zeros(3)
        self.qm = q0.copy()
        self.qmd = np.zeros(3)
        self.tau_act = np.zeros(3)
        self.tau_cmd = np.zeros(3)
        self.tau_fric = np.zeros(3)
        self.stuck = [True, True, True]
        self._rng = np.random.default_rng(p.noise_seed)
        pin.framesForwardKinematics(self._model, self._data, self.q)
        M = self._data.oMf[self._fid_s]
        ths = math.atan2(M.rotation[1, 0], M.rotation[0, 0])
        c, s = math.cos(ths), math.sin(ths)
        cx, cy = self._plate.com
        ox, oy = self._plate.sensor
        dx, dy = cx - ox, cy - oy  # COM - attachment, fixture frame
        # plate at rest on the undeflected sensor
        self.plate = [M.translation[0] + c * dx - s * dy, M.translation[1] + s * dx + c * dy, ths]
        self.plate_v = [0.0, 0.0, 0.0]
        self._meas = (0.0, 0.0, 0.0)
        self._env = (0.0, 0.0, 0.0)
        self._cf = np.zeros(6)
        self._cn = [0.0, 0.0, 0.0]
        #: the relaxed part of each fixel's indentation (m; viscoelastic sheath)
        self._dv = [0.0, 0.0, 0.0]
        self._last_pen = self._fixel_penetrations()
        self._f_ext = (0.0, 0.0)
        self._sw6 = self._sensor_wrench6()  # q and the JR3 deflection change only here
        self._raw = self.jr3.raw(self._sw6, self._rng)
        if q is not None and self._slot is None and max(self._last_pen) > 0.0:
            pen = [round(x, 6) for x in self._last_pen]
            self.reset()
            raise PlantError(
                f"reset q {q0.tolist()} puts fixels into the block (penetrations {pen} m)"
            )

    def set_external_push(self, push: ExternalPush | None) -> None:
        """Replace the endpoint push (None: no push).  Times are plant times (s)."""
        self._push = push

    def _peg_in_slot(
        self, xc: float, yc: float, th: float, vx: float, vy: float, w: float
    ) -> tuple[FloatArray, float, FloatArray]:
        """The peg's tip-face middle and angle in the slot frame, and that point's velocity
        there, for the plate at (xc, yc, th) moving at (vx, vy, w)."""
        p = self.params
        cx, cy = self._plate.com
        c, s = math.cos(th), math.sin(th)
        ox, oy = p.peg_pose[0] - cx, p.peg_pose[1] - cy
        rx, ry = c * ox - s * oy, s * ox + c * oy
        sx, sy, sa = p.slot_pose
        cs, ss = math.cos(sa), math.sin(sa)
        dx, dy = xc + rx - sx, yc + ry - sy
        bvx, bvy = vx - w * ry, vy + w * rx
        return (
            np.array([cs * dx + ss * dy, -ss * dx + cs * dy]),
            th + p.peg_pose[2] - 0.5 * math.pi - sa,
            np.array([cs * bvx + ss * bvy, -ss * bvx + cs * bvy]),
        )

    def _slot_forces(
        self, xc: float, yc: float, th: float, vx: float, vy: float, w: float
    ) -> list[tuple[float, float, float, float]]:
        """The slot's contacts on the peg: (r_x, r_y) from the plate's centre of mass and
        the force (f_x, f_y), base_link."""
        assert self._slot is not None
        p_s, th_s, v_s = self._peg_in_slot(xc, yc, th, vx, vy, w)
        # broad phase: a peg wholly above the slot's surface touches nothing
        peg = self._slot.peg
        sn, cs_ = math.sin(th_s), math.cos(th_s)
        across, along = 0.5 * peg.w * abs(sn), peg.h * cs_
        if float(p_s[1]) - across + min(0.0, along) > 0.0:
            self._slot.contacts_found = []
            return []
        sx, sy, sa = self.params.slot_pose
        cs, ss = math.cos(sa), math.sin(sa)
        out = []
        for r, f in self._slot.contacts(p_s, th_s, v_s, w):
            rwx, rwy = sx + cs * r[0] - ss * r[1], sy + ss * r[0] + cs * r[1]
            fx, fy = cs * f[0] - ss * f[1], ss * f[0] + cs * f[1]
            out.append((rwx - xc, rwy - yc, float(fx), float(fy)))
        return out

    def slot_contacts(self) -> list[tuple[FloatArray, FloatArray]]:
        """The slot environment's contacts now: (point, force on the peg) in base_link;
        empty with the fixels."""
        if self._slot is None:
            return []
        xc, yc, th = self.plate
        vx, vy, w = self.plate_v
        return [
            (np.array([xc + rx, yc + ry]), np.array([fx, fy]))
            for rx, ry, fx, fy in self._slot_forces(xc, yc, th, vx, vy, w)
        ]

    def slot_state(self) -> tuple[int, list[FloatArray]]:
        """The contact state (0–5, docs/contact.md) the slot's contacts make now and their
        points (base_link); (0, []) with the fixels."""
        if self._slot is None:
            return 0, []
        p_s, th_s, v_s = self._peg_in_slot(*self.plate, *self.plate_v)
        found = self._slot.contacts(p_s, th_s, v_s, self.plate_v[2])
        sx, sy, sa = self.params.slot_pose
        cs, ss = math.cos(sa), math.sin(sa)
        points = [
            np.array([sx + cs * r[0] - ss * r[1], sy + ss * r[0] + cs * r[1]]) for r, _ in found
        ]
        return true_state(self._slot, found), points

    def _fixel_penetrations(self) -> list[float]:
        xc, yc, th = self.plate
        c, s = math.cos(th), math.sin(th)
        cx, cy = self._plate.com
        r = self.params.fixel_radius
        out = []
        for lx, ly in self._fixels:
            ox, oy = lx - cx, ly - cy
            pen, _, _ = self.block.penetration(xc + c * ox - s * oy, yc + s * ox + c * oy, r)
            out.append(pen)
        return out

    # ------------------------------------------------------------------ step
    def step(self, dt: float, motor_torques: npt.ArrayLike) -> None:
        """Advance the plant by ``dt`` seconds under constant commanded motor torques (N·m).

        The substep length is ``servo_period / substeps``; ``dt`` is split into
        ``round(dt / substep)`` (at least one) equal substeps.  The commanded torques
        are clipped at ``torque_limit``.  The JR3 is sampled once at the end.
        """
        if not (dt > 0.0 and math.isfinite(dt)):
            raise PlantError(f"step dt must be a positive finite time in s, got {dt}")
        try:
            tau = np.asarray(motor_torques, dtype=np.float64).reshape(3)
        except (TypeError, ValueError) as exc:
            raise PlantError(
                f"motor_torques must be 3 numbers (N·m, joints 1, 2, 4), got {motor_torques!r}"
            ) from exc
        if not all_finite(tau):
            raise PlantError(f"motor_torques must be finite, got {tau.tolist()}")
        p = self.params
        lim = np.array(p.torque_limit)
        self.tau_cmd = np.clip(tau, -lim, lim)
        h_nom = p.servo_period / p.substeps
        n = max(1, round(dt / h_nom))
        h = dt / n
        self._integrate(n, h)
        self._sw6 = self._sensor_wrench6()  # q and the JR3 deflection change only here
        self._raw = self.jr3.raw(self._sw6, self._rng)

    def _integrate(self, n: int, h: float) -> None:
        p = self.params
        model, data = self._model, self._data
        kd1, kd2, kd4 = p.drive_stiffness
        bd1, bd2, bd4 = p.drive_damping
        Jm = (
            float(self.motor_inertia[0]),
            float(self.motor_inertia[1]),
            float(self.motor_inertia[2]),
        )
        al = tuple(
            1.0 - math.exp(-2.0 * math.pi * bw * h) if bw > 0 else 1.0 for bw in p.torque_bandwidth
        )
        fc, fs, fv = p.friction_coulomb, p.friction_static, p.friction_viscous
        kxy, kth = p.jr3_stiffness_force, p.jr3_stiffness_torque
        bxy, bth = p.jr3_damping_force, p.jr3_damping_torque
        kc, bc = p.contact_stiffness, p.contact_damping
        rlx, rate = p.contact_relaxation, h / p.contact_relaxation_time
        dv = self._dv
        mu, veps = p.contact_friction, p.contact_friction_velocity
        rad = p.fixel_radius
        mf, If = self._plate.mass, self._plate.izz
        cx, cy = self._plate.com
        ox_s, oy_s = self._plate.sensor
        block = self.block
        push = self._push
        (t1x, t1y, b1), (t2x, t2y, b2), (t4x, t4y, b4), (tsx, tsy, bs) = self._chain
        (lo1, lo2, lo4), (hi1, hi2, hi4) = self._limits
        ks, bs_ = self._stop_gains
        q1, q2, q4 = (float(x) for x in self.q)
        u1, u2, u4 = (float(x) for x in self.qd)
        m1, m2, m4 = (float(x) for x in self.qm)
        w1, w2, w4 = (float(x) for x in self.qmd)
        tc1, tc2, tc4 = (float(x) for x in self.tau_cmd)
        ta1, ta2, ta4 = (float(x) for x in self.tau_act)
        xc, yc, th = self.plate
        vx, vy, w = self.plate_v
        t = self.time
        stuck = self.stuck
        fr = [0.0, 0.0, 0.0]
        # broad phase: fixels far from the block (more than they can travel this tick
        # with a generous margin) are skipped for the whole tick
        pen0 = self._fixel_penetrations()
        reach = 3.0 * (math.hypot(vx, vy) + abs(w) * self._plate_radius) * n * h + 1e-3
        slot = self._slot
        active = [] if slot is not None else [i for i in range(3) if pen0[i] > -(reach + rad)]
        fixels = [(i, self._fixels[i][0] - cx, self._fixels[i][1] - cy) for i in active]
        cf = self._cf
        cn = self._cn
        for i in range(3):
            if i not in active:
                cf[2 * i] = cf[2 * i + 1] = 0.0
                cn[i] = 0.0
                dv[i] *= math.exp(-n * rate)  # the sheath recovers
        qv = np.empty(3)
        vv = np.empty(3)
        tv = np.empty(3)
        fmx = fmy = mm = ex_fx = ex_fy = ex_m = fex = fey = 0.0
        for _ in range(n):
            # ---- planar forward kinematics of the arm (all joints revolute about z)
            p1 = b1 + q1
            c1, s1 = math.cos(p1), math.sin(p1)
            o2x, o2y = t1x + c1 * t2x - s1 * t2y, t1y + s1 * t2x + c1 * t2y
            p2 = p1 + b2 + q2
            c2, s2 = math.cos(p2), math.sin(p2)
            o4x, o4y = o2x + c2 * t4x - s2 * t4y, o2y + s2 * t4x + c2 * t4y
            p4 = p2 + b4 + q4
            c4, s4 = math.cos(p4), math.sin(p4)
            psx, psy = o4x + c4 * tsx - s4 * tsy, o4y + s4 * tsx + c4 * tsy
            ths = p4 + bs
            # sensor point velocity: sum of z x (p_s - o_k) q̇_k
            r1x, r1y = psx - t1x, psy - t1y
            r2x, r2y = psx - o2x, psy - o2y
            r4x, r4y = psx - o4x, psy - o4y
            vsx = -(r1y * u1 + r2y * u2 + r4y * u4)
            vsy = r1x * u1 + r2x * u2 + r4x * u4
            wsz = u1 + u2 + u4
            # ---- JR3 spring-damper between the arm and the plate attachment point
            c, s = math.cos(th), math.sin(th)
            rax, ray = c * (ox_s - cx) - s * (oy_s - cy), s * (ox_s - cx) + c * (oy_s - cy)
            fox, foy = -(c * cx - s * cy), -(s * cx + c * cy)  # fixture origin - COM
            ax, ay = xc + rax, yc + ray  # the attachment on the sensor axis
            avx, avy = vx - w * ray, vy + w * rax
            dth = math.remainder(th - ths, 2.0 * math.pi)
            fmx = kxy * (ax - psx)
            fmy = kxy * (ay - psy)
            mm = kth * dth
            Fx = fmx + bxy * (avx - vsx)
            Fy = fmy + bxy * (avy - vsy)
            Mz = mm + bth * (w - wsz)
            # ---- forces on the plate: JR3 reaction, contacts, push
            px_ = -Fx
            py_ = -Fy
            pm = -Mz + (rax * (-Fy) - ray * (-Fx))
            ex_fx = ex_fy = ex_m = 0.0
            for i, ox, oy in fixels:
                rx, ry = c * ox - s * oy, s * ox + c * oy
                pen, nx, ny = block.penetration(xc + rx, yc + ry, rad)
                if rlx > 0.0:  # standard linear solid: k (pen - rlx dv), dv -> pen in time
                    dv[i] += rate * ((pen if pen > 0.0 else 0.0) - dv[i])
                    pen -= rlx * dv[i]
                if pen > 0.0:
                    fx, fy, fn, _ = contact_force(
                        pen, nx, ny, vx - w * ry, vy + w * rx, kc, bc, mu, veps
                    )
                    px_ += fx
                    py_ += fy
                    pm += rx * fy - ry * fx
                    ex_fx += fx
                    ex_fy += fy
                    ex_m += (rx - fox) * fy - (ry - foy) * fx
                    cf[2 * i] = fx
                    cf[2 * i + 1] = fy
                    cn[i] = fn
                else:
                    cf[2 * i] = cf[2 * i + 1] = 0.0
                    cn[i] = 0.0
            if slot is not None:
                for k, (rx, ry, fx, fy) in enumerate(self._slot_forces(xc, yc, th, vx, vy, w)):
                    px_ += fx
                    py_ += fy
                    pm += rx * fy - ry * fx
                    ex_fx += fx
                    ex_fy += fy
                    ex_m += (rx - fox) * fy - (ry - foy) * fx
                    if k < 3:
                        cf[2 * k], cf[2 * k + 1] = fx, fy
                        cn[k] = math.hypot(fx, fy)
                for k in range(len(slot.contacts_found), 3):
                    cf[2 * k] = cf[2 * k + 1] = cn[k] = 0.0
            fex = fey = 0.0
            if push is not None:
                mag = push.magnitude(t)
                if mag != 0.0:
                    fex, fey = mag * push.direction[0], mag * push.direction[1]
                    ox, oy = push.point[0] - cx, push.point[1] - cy
                    rx, ry = c * ox - s * oy, s * ox + c * oy
                    px_ += fex
                    py_ += fey
                    pm += rx * fey - ry * fex
                    ex_fx += fex
                    ex_fy += fey
                    ex_m += (rx - fox) * fey - (ry - foy) * fex
            # ---- drives: current loop, coupling
            ta1 += al[0] * (tc1 - ta1)
            ta2 += al[1] * (tc2 - ta2)
            ta4 += al[2] * (tc4 - ta4)
            k1 = kd1 * (m1 - q1) + bd1 * (w1 - u1)
            k2 = kd2 * (m2 - q2) + bd2 * (w2 - u2)
            k4 = kd4 * (m4 - q4) + bd4 * (w4 - u4)
            # ---- arm: ABA with coupling torques and the JR3 wrench at the sensor point
            qv[0], qv[1], qv[2] = q1, q2, q4
            vv[0], vv[1], vv[2] = u1, u2, u4
            tv[0] = k1 + r1x * Fy - r1y * Fx + Mz
            tv[1] = k2 + r2x * Fy - r2y * Fx + Mz
            tv[2] = k4 + r4x * Fy - r4y * Fx + Mz
            # mechanical end stops at the URDF joint limits (one-sided spring-dampers)
            if not (lo1 <= q1 <= hi1 and lo2 <= q2 <= hi2 and lo4 <= q4 <= hi4):
                tv[0] += _stop(q1, u1, lo1, hi1, ks[0], bs_[0])
                tv[1] += _stop(q2, u2, lo2, hi2, ks[1], bs_[1])
                tv[2] += _stop(q4, u4, lo4, hi4, ks[2], bs_[2])
            a = pin.aba(model, data, qv, vv, tv)
            # ---- motors with stick/slip friction
            w1, st1, fr[0] = friction_velocity_update(
                w1, stuck[0], ta1 - k1, Jm[0], h, fc[0], fs[0], fv[0]
            )
            w2, st2, fr[1] = friction_velocity_update(
                w2, stuck[1], ta2 - k2, Jm[1], h, fc[1], fs[1], fv[1]
            )
            w4, st4, fr[2] = friction_velocity_update(
                w4, stuck[2], ta4 - k4, Jm[2], h, fc[2], fs[2], fv[2]
            )
            stuck[0], stuck[1], stuck[2] = st1, st2, st4
            # ---- velocities, then positions (symplectic Euler)
            u1 += h * float(a[0])
            u2 += h * float(a[1])
            u4 += h * float(a[2])
            vx += h * px_ / mf
            vy += h * py_ / mf
            w += h * pm / If
            q1 += h * u1
            q2 += h * u2
            q4 += h * u4
            m1 += h * w1
            m2 += h * w2
            m4 += h * w4
            xc += h * vx
            yc += h * vy
            th += h * w
            t += h
        self.q = np.array([q1, q2, q4])
        self.qd = np.array([u1, u2, u4])
        self.qm = np.array([m1, m2, m4])
        self.qmd = np.array([w1, w2, w4])
        self.tau_act = np.array([ta1, ta2, ta4])
        self.tau_fric = np.array(fr)
        self.plate = [xc, yc, th]
        self.plate_v = [vx, vy, w]
        self.time = t
        self._meas = (fmx, fmy, mm)
        self._env = (ex_fx, ex_fy, ex_m)
        self._f_ext = (fex, fey)
        self._last_pen = self._fixel_penetrations()

    # ------------------------------------------------------------- readouts
    def _sensor_wrench6(self) -> FloatArray:
        """JR3-transmitted wrench in the sensor frame (force on the robot), N and N·m."""
        pin.framesForwardKinematics(self._model, self._data, self.q)
        R = self._data.oMf[self._fid_s].rotation
        ths = math.atan2(R[1, 0], R[0, 0])
        c, s = math.cos(ths), math.sin(ths)
        fx, fy, mz = self._meas
        g = self.params.gravity * self._plate.mass
        ccx, ccy, _ = self._plate.com_sensor
        return np.array([c * fx + s * fy, -s * fx + c * fy, -g, -ccy * g, ccx * g, mz])

    def encoder_counts(self) -> IntArray:
        """Motor encoder counts (int64, joints 1, 2, 4), floor(θ_m · N / 2π)."""
        return encoder_counts(self.qm, self.params.encoder_counts_per_rev)

    def encoder_angles(self) -> FloatArray:
        """Quantized motor angles (rad) as the encoder reports them."""
        n = np.array(self.params.encoder_counts_per_rev)
        return np.asarray(self.encoder_counts() * (2.0 * math.pi) / n, dtype=np.float64)

    def jr3_raw(self) -> IntArray:
        """Raw JR3 A/D channels (int64, 6) sampled at the end of the last step."""
        return self._raw.copy()

    def ground_truth(self) -> GroundTruth:
        """Snapshot of the true state (see :class:`GroundTruth`)."""
        xc, yc, th = self.plate
        vx, vy, w = self.plate_v
        c, s = math.cos(th), math.sin(th)
        cx, cy = self._plate.com
        rax, ray = -(c * cx - s * cy), -(s * cx + c * cy)
        pen = self._last_pen
        return GroundTruth(
            time=self.time,
            q=self.q.copy(),
            qdot=self.qd.copy(),
            motor_angle=self.qm.copy(),
            motor_velocity=self.qmd.copy(),
            motor_torque=self.tau_act.copy(),
            friction_torque=self.tau_fric.copy(),
            stuck=(self.stuck[0], self.stuck[1], self.stuck[2]),
            fixture_pose=np.array([xc + rax, yc + ray, th]),
            fixture_twist=np.array([vx - w * ray, vy + w * rax, w]),
            sensor_pose=self.arm.sensor_pose(self.q),
            sensor_wrench=self._sw6.copy(),
            wrench_base=np.array(self._meas),
            contact_wrench_base=np.array(self._env),
            contact_forces=self._cf.reshape(3, 2).copy(),
            contact_normal_forces=np.array(self._cn),
            contact_flags=(pen[0] > 0.0, pen[1] > 0.0, pen[2] > 0.0),
            penetration=np.array([max(0.0, x) for x in pen]),
            external_force=np.array(self._f_ext),
        )

    def energy(self) -> float:
        """Mechanical energy (J): kinetic of motors, arm and plate, plus drive and JR3 springs."""
        p = self.params
        ke_arm = float(pin.computeKineticEnergy(self._model, self._data, self.q, self.qd))
        ke_m = 0.5 * float(np.sum(self.motor_inertia * self.qmd**2))
        vx, vy, w = self.plate_v
        ke_p = 0.5 * self._plate.mass * (vx * vx + vy * vy) + 0.5 * self._plate.izz * w * w
        pe_d = 0.5 * float(np.sum(np.array(p.drive_stiffness) * (self.qm - self.q) ** 2))
        pin.framesForwardKinematics(self._model, self._data, self.q)
        M = self._data.oMf[self._fid_s]
        ths = math.atan2(M.rotation[1, 0], M.rotation[0, 0])
        xc, yc, th = self.plate
        c, s = math.cos(th), math.sin(th)
        cx, cy = self._plate.com
        ox, oy = self._plate.sensor
        ax = xc + c * (ox - cx) - s * (oy - cy)
        ay = yc + s * (ox - cx) + c * (oy - cy)
        dx, dy = ax - M.translation[0], ay - M.translation[1]
        dth = math.remainder(th - ths, 2.0 * math.pi)
        pe_s = (
            0.5 * p.jr3_stiffness_force * (dx * dx + dy * dy)
            + 0.5 * p.jr3_stiffness_torque * dth**2
        )
        return ke_arm + ke_m + ke_p + pe_d + pe_s

    @property
    def plate_mass(self) -> float:
        """Mass (kg) of the fixel plate beyond the JR3."""
        return self._plate.mass

    @property
    def model(self) -> Any:
        """The plant's pinocchio arm model (plate inertia removed from joint 4)."""
        return self._model
