"""Fixel geometry, unit wrenches and twist classification (thesis §2.2–2.3, Appendix A).

A *fixel* (fixture element) is a frictionless point contact. In the planar task
space (x, y, θz) of ``base_link`` a fixel at position p = (x, y) whose contact
force on the robot points along the unit normal n = (nx, ny) has the unit wrench

    w = (nx, ny, x·ny − y·nx)            (f_x [N], f_y [N], m_z [N·m] per N of contact force)

i.e. the wrench exerted ON the robot by the environment, with m_z = x f_y − y f_x.
The wrench matrix W (3×n) has the unit wrenches as columns; a fixel set is
*deterministic* iff rank W = n (thesis eq. 3; three independent wrenches in the
plane).

A twist v = (v_x [m/s], v_y [m/s], ω_z [rad/s]) relative to a fixel is classified
by the sign of the virtual power wᵀv of the unit contact wrench:

* wᵀv < 0: **contrary** – the robot moves into the fixel, so the contact pushes
  back (the motion an assembly needs);
* wᵀv = 0: **reciprocal** – the contact is kept without penetrating;
* wᵀv > 0: **repelling** – the robot moves away from the fixel.

Nominal twists contrary to every fixel (Wᵀ v0 < 0) are the positive combinations
of the columns of Bv = −(Wᵀ)⁻¹ (thesis eq. 8): Wᵀ Bv β = −β < 0 for β > 0.

Geometry files (``configs/geometry/*.yaml``) state positions in units of the
fixel spacing, as the thesis' Appendix A does, together with the physical
spacing in metres and the unit-scaling factors of thesis eq. 21–23.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fg_nodes.core.checks import as_vector

__all__ = [
    "DEFAULT_TOLERANCE",
    "Fixel",
    "FixelError",
    "FixelGeometry",
    "GeometryFileError",
    "NominalTwistCheck",
    "NonDeterministicGeometryError",
    "TwistClass",
    "check_nominal_twist",
    "classify_twist",
    "is_deterministic",
    "nominal_twist_basis",
    "tangent_wrench",
    "unit_wrench",
    "wrench_matrix",
]

#: Default tolerance on wᵀv (units of W·N⁻¹, i.e. m/s for a unit force) and on
#: singular values when deciding ranks.
DEFAULT_TOLERANCE = 1e-9


class FixelError(ValueError):
    """Bad fixel data (non-finite numbers, zero normal, wrong shapes)."""


class NonDeterministicGeometryError(FixelError):
    """The fixel set does not fix the workpiece: rank W < number of fixels (or < 3)."""


class GeometryFileError(FixelError):
    """A geometry YAML file is missing, unreadable or malformed."""


def _vec(values: ArrayLike, size: int, what: str) -> NDArray[np.float64]:
    return as_vector(values, size, what, FixelError, broadcast=False, flatten=True)


@dataclass(frozen=True)
class Fixel:
    """A frictionless point contact in the plane.

    Attributes:
        position: contact point (x, y) in the task frame, in metres or in units
            of the fixel spacing (whatever the enclosing geometry uses).
        normal: direction (nx, ny) of the force the block exerts ON the robot at
            this contact; normalised to unit length on construction.
    """

    position: tuple[float, float]
    normal: tuple[float, float]

    def __post_init__(self) -> None:
        p = _vec(self.position, 2, "fixel position")
        n = _vec(self.normal, 2, "fixel normal")
        norm = float(np.hypot(n[0], n[1]))
        if norm < 1e-12:
            raise FixelError(f"fixel normal must be non-zero, got {n.tolist()}")
        object.__setattr__(self, "position", (float(p[0]), float(p[1])))
        object.__setattr__(self, "normal", (float(n[0] / norm), float(n[1] / norm)))

    def scaled(self, factor: float) -> Fixel:
        """Return the fixel with its position multiplied by ``factor`` (e.g. spacing in m)."""
        return Fixel((self.position[0] * factor, self.position[1] * factor), self.normal)


def unit_wrench(fixel: Fixel) -> NDArray[np.float64]:
    """Unit wrench (f_x [N], f_y [N], m_z [N·m]) of one newton of contact force at ``fixel``.

    m_z = x f_y − y f_x about the task-frame origin (position units as in the fixel).
    """
    x, y = fixel.position
    nx, ny = fixel.normal
    return np.array([nx, ny, x * ny - y * nx], dtype=np.float64)


def tangent_wrench(fixel: Fixel) -> NDArray[np.float64]:
    """Unit wrench of a tangential (friction) force at ``fixel``: direction n rotated by +90°."""
    x, y = fixel.position
    tx, ty = -fixel.normal[1], fixel.normal[0]
    return np.array([tx, ty, x * ty - y * tx], dtype=np.float64)


def wrench_matrix(fixels: Sequence[Fixel]) -> NDArray[np.float64]:
    """Wrench matrix W (3×n): column k is the unit wrench of fixel k (thesis eq. 2)."""
    if len(fixels) == 0:
        raise FixelError("at least one fixel is needed to form a wrench matrix")
    return np.column_stack([unit_wrench(f) for f in fixels])


def _as_w(W: ArrayLike) -> NDArray[np.float64]:
    try:
        arr = np.asarray(W, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise FixelError(f"wrench matrix must be numeric, got {W!r}") from exc
    if arr.ndim != 2 or arr.shape[0] != 3:
        raise FixelError(f"wrench matrix must be 3×n, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise FixelError("wrench matrix must be finite")
    return arr


def wrench_rank(W: ArrayLike, tol: float = DEFAULT_TOLERANCE) -> int:
    """Numerical rank of W (singular values above ``tol`` times the largest one)."""
    arr = _as_w(W)
    s = np.linalg.svd(arr, compute_uv=False)
    if s.size == 0 or s[0] == 0.0:
        return 0
    return int(np.sum(s > tol * s[0] * max(arr.shape)))


def is_deterministic(W: ArrayLike, tol: float = DEFAULT_TOLERANCE) -> bool:
    """True iff the fixel set fixes the planar workpiece: W is 3×3 with rank 3 (thesis eq. 3)."""
    arr = _as_w(W)
    return arr.shape[1] == 3 and wrench_rank(arr, tol) == 3


def require_deterministic(W: ArrayLike, tol: float = DEFAULT_TOLERANCE) -> NDArray[np.float64]:
    """Return W as a 3×3 array, raising NonDeterministicGeometryError with the rank otherwise."""
    arr = _as_w(W)
    if arr.shape[1] != 3:
        raise NonDeterministicGeometryError(
            f"a planar deterministic fixture needs exactly 3 fixels, got {arr.shape[1]}"
        )
    r = wrench_rank(arr, tol)
    if r != 3:
        raise NonDeterministicGeometryError(
            f"fixel geometry is not deterministic: rank W = {r} < 3 "
            "(the fixels do not give three independent wrenches)"
        )
    return arr


class TwistClass(enum.Enum):
    """Relative motion of a twist with respect to one fixel (thesis eq. 4–5)."""

    REPELLING = "repelling"
    RECIPROCAL = "reciprocal"
    CONTRARY = "contrary"


def classify_twist(v: ArrayLike, fixel: Fixel, tol: float = DEFAULT_TOLERANCE) -> TwistClass:
    """Classify twist v = (v_x [m/s], v_y [m/s], ω_z [rad/s]) against ``fixel``.

    Contrary iff wᵀv < −tol (moving into the fixel, the contact pushes back),
    repelling iff wᵀv > tol, reciprocal otherwise.
    """
    vv = _vec(v, 3, "twist")
    p = float(unit_wrench(fixel) @ vv)
    if p < -tol:
        return TwistClass.CONTRARY
    if p > tol:
        return TwistClass.REPELLING
    return TwistClass.RECIPROCAL


def nominal_twist_basis(W: ArrayLike, tol: float = DEFAULT_TOLERANCE) -> NDArray[np.float64]:
    """Basis Bv = −(Wᵀ)⁻¹ of nominal twists contrary to every fixel (thesis eq. 8).

    Column k is contrary to fixel k (wₖᵀ b_k = −1) and reciprocal to the others;
    every combination Bv β with β > 0 satisfies Wᵀ v0 = −β < 0.
    """
    arr = require_deterministic(W, tol)
    return np.asarray(-np.linalg.inv(arr.T), dtype=np.float64)


@dataclass(frozen=True)
class NominalTwistCheck:
    """Result of test 1, Wᵀ v0 < 0.

    Attributes:
        values: wₖᵀ v0 per fixel (virtual power per newton of contact force, m/s).
        classes: the TwistClass of v0 against each fixel.
        passed: True iff every value is < −tol (v0 contrary to every fixel).
    """

    values: tuple[float, ...]
    classes: tuple[TwistClass, ...]
    passed: bool

    def failing(self) -> list[int]:
        """Zero-based indices of the fixels to which v0 is not contrary."""
        return [k for k, c in enumerate(self.classes) if c is not TwistClass.CONTRARY]


def check_nominal_twist(
    W: ArrayLike, v0: ArrayLike, tol: float = DEFAULT_TOLERANCE
) -> NominalTwistCheck:
    """Test 1 of Appendix A: t1 = Wᵀ v0 must be < 0 elementwise (v0 contrary to every fixel)."""
    arr = _as_w(W)
    vv = _vec(v0, 3, "nominal twist v0")
    vals = arr.T @ vv
    classes = tuple(
        TwistClass.CONTRARY
        if x < -tol
        else (TwistClass.REPELLING if x > tol else TwistClass.RECIPROCAL)
        for x in vals
    )
    return NominalTwistCheck(
        values=tuple(float(x) for x in vals),
        classes=classes,
        passed=all(c is TwistClass.CONTRARY for c in classes),
    )


@dataclass(frozen=True)
class FixelGeometry:
    """A fixel set with its physical scale and (optionally) the design inputs.

    Attributes:
        name: label of the geometry.
        fixels: the contacts, positions in units of the fixel spacing.
        spacing: physical length of one geometry unit, m (thesis: ≈ 0.05 m).
        moment_scale: factor applied to the sensed m_z [N·m] before A (thesis
            eq. 21: ×20 = 1/spacing), 1/m.
        velocity_scale: factor applied to the x, y velocities A commands
            (thesis eq. 22: ×1/100), m per geometry unit.
        nominal_twist: default v0 (v_x m/s, v_y m/s, ω_z rad/s), or None.
        alpha: default design vector α (9 values ≥ 0), or None.
        description: free text.
    """

    name: str
    fixels: tuple[Fixel, ...]
    spacing: float
    moment_scale: float
    velocity_scale: float
    nominal_twist: tuple[float, float, float] | None = None
    alpha: tuple[float, ...] | None = None
    description: str = ""
    source: str | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        for what, val in (
            ("spacing", self.spacing),
            ("moment_scale", self.moment_scale),
            ("velocity_scale", self.velocity_scale),
        ):
            if not (isinstance(val, int | float) and math.isfinite(val) and val > 0):
                raise FixelError(f"geometry {what} must be a positive finite number, got {val!r}")
        if len(self.fixels) == 0:
            raise FixelError("geometry has no fixels")
        if self.nominal_twist is not None:
            v = _vec(self.nominal_twist, 3, "nominal_twist")
            object.__setattr__(self, "nominal_twist", (float(v[0]), float(v[1]), float(v[2])))
        if self.alpha is not None:
            a = _vec(self.alpha, 9, "alpha")
            object.__setattr__(self, "alpha", tuple(float(x) for x in a))

    @property
    def W(self) -> NDArray[np.float64]:
        """Wrench matrix in geometry units (moments per unit spacing), 3×n."""
        return wrench_matrix(self.fixels)

    @property
    def W_si(self) -> NDArray[np.float64]:
        """Wrench matrix with positions in metres (m_z in N·m per N), 3×n."""
        return wrench_matrix([f.scaled(self.spacing) for f in self.fixels])

    def is_deterministic(self) -> bool:
        """True iff rank W = 3 with three fixels."""
        return is_deterministic(self.W)


def _stem(source: str) -> str:
    """``configs/geometry/thesis.yaml`` → ``thesis``."""
    return source.replace("\\", "/").rsplit("/", 1)[-1].rsplit(".", 1)[0]


def _fixel_from_mapping(item: Any, k: int) -> Fixel:
    if not isinstance(item, dict) or "position" not in item or "normal" not in item:
        raise GeometryFileError(f"fixel {k + 1} must be a mapping with 'position' and 'normal'")
    try:
        return Fixel(tuple(item["position"]), tuple(item["normal"]))
    except (FixelError, TypeError) as exc:
        raise GeometryFileError(f"fixel {k + 1}: {exc}") from exc


def geometry_from_dict(data: Any, source: str | None = None) -> FixelGeometry:
    """Build a FixelGeometry from a parsed geometry mapping (``fg_nodes.loaders.load_geometry``)."""
    where = f" in {source}" if source else ""
    if not isinstance(data, dict):
        raise GeometryFileError(f"geometry must be a YAML mapping{where}")
    fixels_raw = data.get("fixels")
    if not isinstance(fixels_raw, list) or not fixels_raw:
        raise GeometryFileError(f"geometry needs a non-empty 'fixels' list{where}")
    fixels = tuple(_fixel_from_mapping(item, k) for k, item in enumerate(fixels_raw))
    try:
        spacing = float(data.get("spacing", 1.0))
        scaling = data.get("scaling", {}) or {}
        if not isinstance(scaling, dict):
            raise GeometryFileError(f"'scaling' must be a mapping{where}")
        moment_scale = float(scaling.get("moment", 1.0 / spacing))
        velocity_scale = float(scaling.get("velocity_xy", spacing))
        v0 = data.get("nominal_twist")
        alpha = data.get("alpha")
        return FixelGeometry(
            name=str(data.get("name", _stem(source) if source else "geometry")),
            fixels=fixels,
            spacing=spacing,
            moment_scale=moment_scale,
            velocity_scale=velocity_scale,
            nominal_twist=None if v0 is None else tuple(v0),
            alpha=None if alpha is None else tuple(alpha),
            description=str(data.get("description", "")),
            source=source,
        )
    except GeometryFileError:
        raise
    except (FixelError, TypeError, ValueError, ZeroDivisionError) as exc:
        raise GeometryFileError(f"bad geometry{where}: {exc}") from exc
