"""AdeptOne arm model: planar kinematics and joint-space inertia from the URDF.

The arm has four joints (1, 2 revolute about z; 3 prismatic along z; 4 revolute
about z).  The planar task uses the active joints ``q = (q1, q2, q4)`` in rad
with joint 3 locked at a fixed value (m).  :class:`ArmModel` wraps a reduced
:class:`pinocchio.Model` in which joint 3 is locked; it is immutable, and keeps
one :class:`pinocchio.Data` as its private workspace (so one instance must not
be used from several threads at once).

Planar poses are ``(x, y, θ)`` in ``base_link``: x, y in m, θ the rotation about
z in rad.  Jacobians map ``(q̇1, q̇2, q̇4)`` in rad/s to ``(ẋ, ẏ, θ̇)`` in
(m/s, m/s, rad/s).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from fg_nodes.core.checks import as_vector

FloatArray = npt.NDArray[np.float64]

#: Names of the active joints, in the order of ``q``.
ACTIVE_JOINTS: tuple[str, str, str] = ("joint1", "joint2", "joint4")
#: Name of the locked prismatic joint.
LOCKED_JOINT: str = "joint3"
#: Frame of the fixel plate.
FIXTURE_FRAME: str = "fixture"
#: Sensing frame of the JR3 force/torque sensor.
SENSOR_FRAME: str = "jr3"
#: Root frame of the planar task space.
BASE_FRAME: str = "base_link"
#: Below-diagonal (row, column) entries of the 3×3 joint-space inertia.
_LOWER: tuple[tuple[int, int], ...] = ((1, 0), (2, 0), (2, 1))


class KinematicsError(ValueError):
    """Raised for a bad robot model file, an unknown frame or a malformed joint vector."""


def _as_q(q: Sequence[float] | npt.ArrayLike, n: int = 3) -> FloatArray:
    """Return ``q`` (rad, q1, q2, q4) as a finite float vector of length ``n``; KinematicsError."""
    return as_vector(q, n, "joint vector q", KinematicsError, broadcast=False, flatten=True)


def planar_pose_from_se3(m: Any) -> FloatArray:
    """Project a pinocchio SE3 onto the plane: ``(x, y, θ)`` in (m, m, rad), θ in (−π, π]."""
    R = m.rotation
    t = m.translation
    return np.array([t[0], t[1], math.atan2(R[1, 0], R[0, 0])])


class ArmModel:
    """Immutable AdeptOne model for the planar task (joints 1, 2, 4 active, joint 3 locked).

    Build it with :meth:`from_xml` (``fg_nodes.loaders.load_arm`` reads a URDF file).
    Attributes:

    * ``model`` — the reduced pinocchio model (nq = nv = 3, joint order 1, 2, 4).
    * ``full_model`` — the four-joint pinocchio model read from the URDF.
    * ``joint3_position`` — the locked quill position in m.
    * ``urdf_xml`` — the robot description (URDF text) the model was built from.
    * ``source`` — where that text came from (a file name, for messages).

    Do not mutate the pinocchio models; the class gives no way to.
    """

    __slots__ = (
        "_data",
        "_fixture_id",
        "_frame_ids",
        "_sensor_id",
        "full_model",
        "joint3_position",
        "model",
        "source",
        "urdf_xml",
    )

    full_model: Any
    model: Any
    joint3_position: float
    source: str
    urdf_xml: str
    _data: Any
    _fixture_id: int
    _sensor_id: int
    _frame_ids: dict[str, int]

    def __init__(
        self, full_model: Any, joint3_position: float, urdf_xml: str, source: str = "<urdf>"
    ) -> None:
        """Wrap ``full_model`` (pinocchio Model, joints 1–4); lock joint 3 at ``joint3_position`` m.

        Prefer :meth:`from_xml`.
        """
        urdf_path = source
        names = list(full_model.names)
        for j in (*ACTIVE_JOINTS, LOCKED_JOINT):
            if j not in names:
                raise KinematicsError(f"robot model {urdf_path} has no joint {j!r}")
        for fr in (FIXTURE_FRAME, SENSOR_FRAME, BASE_FRAME):
            if not full_model.existFrame(fr):
                raise KinematicsError(f"robot model {urdf_path} has no frame {fr!r}")
        if not math.isfinite(joint3_position):
            raise KinematicsError(f"joint3_position must be finite, got {joint3_position}")
        j3 = full_model.getJointId(LOCKED_JOINT)
        lo = float(full_model.lowerPositionLimit[full_model.idx_qs[j3]])
        hi = float(full_model.upperPositionLimit[full_model.idx_qs[j3]])
        if not lo - 1e-12 <= joint3_position <= hi + 1e-12:
            raise KinematicsError(
                f"joint3_position {joint3_position} m is outside the joint 3 limits [{lo}, {hi}] m"
            )
        q_ref = pin.neutral(full_model)
        q_ref[full_model.idx_qs[j3]] = joint3_position
        reduced = pin.buildReducedModel(full_model, [j3], q_ref)
        if list(reduced.names)[1:] != list(ACTIVE_JOINTS):
            raise KinematicsError(
                f"robot model {urdf_path}: active joints must be ordered {ACTIVE_JOINTS}, "
                f"got {list(reduced.names)[1:]}"
            )
        object.__setattr__(self, "full_model", full_model)
        object.__setattr__(self, "model", reduced)
        object.__setattr__(self, "_frame_ids", {})
        object.__setattr__(self, "joint3_position", float(joint3_position))
        object.__setattr__(self, "urdf_xml", urdf_xml)
        object.__setattr__(self, "source", source)
        object.__setattr__(self, "_data", reduced.createData())
        object.__setattr__(self, "_fixture_id", reduced.getFrameId(FIXTURE_FRAME))
        object.__setattr__(self, "_sensor_id", reduced.getFrameId(SENSOR_FRAME))

    def __setattr__(self, name: str, value: object) -> None:
        """Refuse attribute assignment: the model is immutable."""
        raise AttributeError(f"ArmModel is immutable (tried to set {name!r})")

    def __repr__(self) -> str:
        """Short description naming the URDF and the locked joint 3 position (m)."""
        return f"ArmModel(urdf={self.source!r}, joint3_position={self.joint3_position})"

    @classmethod
    def from_xml(
        cls, urdf_xml: str, source: str = "<urdf>", joint3_position: float = 0.0
    ) -> ArmModel:
        """Build the arm from URDF text; ``source`` names it in messages.

        ``joint3_position`` is the locked quill position in m (within the joint 3 limits).
        Raises :class:`KinematicsError` naming the source if it cannot be parsed.
        """
        try:
            full = pin.buildModelFromXML(urdf_xml)
        except Exception as exc:  # pinocchio raises plain RuntimeError/ValueError
            raise KinematicsError(f"cannot parse robot description {source}: {exc}") from exc
        return cls(full, joint3_position, urdf_xml, source)

    # ------------------------------------------------------------------ frames
    def frame_id(self, frame: str) -> int:
        """Return the pinocchio frame index of ``frame`` in the reduced model."""
        ids = self._frame_ids
        fid = ids.get(frame)
        if fid is not None:
            return fid
        if not self.model.existFrame(frame):
            known = sorted({f.name for f in self.model.frames})
            raise KinematicsError(f"unknown frame {frame!r}; known frames: {known}")
        fid = ids[frame] = int(self.model.getFrameId(frame))
        return fid

    def frame_placement(self, q: npt.ArrayLike, frame: str) -> Any:
        """Return the full pinocchio SE3 placement of ``frame`` in ``base_link`` at ``q`` (rad)."""
        fid = self.frame_id(frame)
        qa = _as_q(q)
        pin.framesForwardKinematics(self.model, self._data, qa)
        return self._data.oMf[fid].copy()

    def frame_pose(self, q: npt.ArrayLike, frame: str) -> FloatArray:
        """Planar pose ``(x, y, θ)`` (m, m, rad) of ``frame`` in ``base_link`` at ``q`` (rad)."""
        return planar_pose_from_se3(self.frame_placement(q, frame))

    def fixture_pose(self, q: npt.ArrayLike) -> FloatArray:
        """Planar pose ``(x, y, θ)`` (m, m, rad) of the ``fixture`` frame at ``q`` (rad)."""
        return self.frame_pose(q, FIXTURE_FRAME)

    def sensor_pose(self, q: npt.ArrayLike) -> FloatArray:
        """Planar pose ``(x, y, θ)`` (m, m, rad) of the ``jr3`` sensor frame at ``q`` (rad)."""
        return self.frame_pose(q, SENSOR_FRAME)

    def frame_jacobian(self, q: npt.ArrayLike, frame: str) -> FloatArray:
        """Planar Jacobian d(x, y, θ)/d(q1, q2, q4) of ``frame`` origin, shape (3, 3).

        Rows: ẋ, ẏ (m/s per rad/s) of the frame origin in ``base_link`` and θ̇ (rad/s per rad/s).
        """
        fid = self.frame_id(frame)
        qa = _as_q(q)
        J6 = pin.computeFrameJacobian(
            self.model, self._data, qa, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )
        return np.array(J6[[0, 1, 5], :], dtype=np.float64)

    def jacobian(self, q: npt.ArrayLike) -> FloatArray:
        """Planar Jacobian d(x, y, θ)/d(q1, q2, q4) of the ``fixture`` frame, shape (3, 3)."""
        return self.frame_jacobian(q, FIXTURE_FRAME)

    # ---------------------------------------------------------------- dynamics
    def inertia(self, q: npt.ArrayLike) -> FloatArray:
        """Joint-space inertia H(q) for joints (1, 2, 4) with joint 3 locked, kg·m², shape (3, 3).

        Symmetric positive definite; includes every link, the JR3 and the fixel plate,
        but no motor rotor inertia (that belongs to the drives of the plant).
        """
        qa = _as_q(q)
        # crba fills the upper triangle: mirror it (+ 0.0 as triu(M) + triu(M, 1)ᵀ adds it)
        S = np.asarray(pin.crba(self.model, self._data, qa), dtype=np.float64) + 0.0
        for i, j in _LOWER:
            S[i, j] = S[j, i]
        return S

    def bias_torques(self, q: npt.ArrayLike, qdot: npt.ArrayLike) -> FloatArray:
        """Coriolis, centrifugal and gravity torques C(q, q̇)q̇ + g(q) in N·m at q (rad), q̇ (rad/s).

        Gravity is along −z, so for this arm (all active axes vertical) g(q) = 0.
        """
        return np.array(
            pin.nonLinearEffects(self.model, self._data, _as_q(q), _as_q(qdot)), dtype=np.float64
        )

    def kinetic_energy(self, q: npt.ArrayLike, qdot: npt.ArrayLike) -> float:
        """Kinetic energy ½ q̇ᵀ H(q) q̇ of the arm in J at q (rad), q̇ (rad/s)."""
        return float(pin.computeKineticEnergy(self.model, self._data, _as_q(q), _as_q(qdot)))

    @property
    def link_lengths(self) -> tuple[float, float]:
        """Planar lengths (m) shoulder→elbow and elbow→quill axis, from the joint placements."""
        m = self.full_model
        a1 = m.jointPlacements[m.getJointId("joint2")].translation
        a2 = m.jointPlacements[m.getJointId("joint3")].translation
        return (float(math.hypot(a1[0], a1[1])), float(math.hypot(a2[0], a2[1])))
