"""Physical parameters of the simulated plant (``configs/plant.yaml``; ``fg_nodes.loaders``).

:class:`PlantParams` is frozen; every field carries its unit and meaning in its
``metadata`` (``units``, ``description``) so the plant node can declare the same
names as ROS parameters.  The YAML layout is the ROS one::

    plant:
      ros__parameters:
        servo_period: 0.001
        ...

Array parameters are flat lists (``double[n]``) in the order given by each
field's description.  :func:`load_plant_params` validates every value and
raises :class:`PlantConfigError` naming the offending parameter.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any


class PlantConfigError(ValueError):
    """A plant parameter is missing, malformed or physically impossible; names the parameter."""

    def __init__(self, name: str, problem: str) -> None:
        """Build the error for parameter ``name`` with a human-readable ``problem``."""
        super().__init__(f"plant parameter {name!r}: {problem}")
        self.parameter = name


def _f(default: float, units: str, description: str) -> Any:
    return field(default=default, metadata={"units": units, "description": description})


def _v(default: tuple[float, ...], units: str, description: str) -> Any:
    return field(default=default, metadata={"units": units, "description": description})


@dataclass(frozen=True)
class PlantParams:
    """Every physical constant of the plant, in SI units (see each field's metadata).

    Joint-indexed triples are ordered (joint 1, joint 2, joint 4) and expressed on the
    link side (motor angles and torques referred through the transmission).
    """

    # --- time --------------------------------------------------------------
    servo_period: float = _f(0.001, "s", "servo tick T; the plant advances by T per step()")
    substeps: int = field(
        default=20, metadata={"units": "1", "description": "integration substeps per servo tick"}
    )
    # --- robot -------------------------------------------------------------
    urdf: str = field(
        default="",
        metadata={"units": "", "description": "robot description path; '' = configs/adeptone.urdf"},
    )
    joint3_position: float = _f(0.0, "m", "locked position of the prismatic joint 3")
    initial_configuration: tuple[float, ...] = _v(
        (-0.35, 1.75, -1.4), "rad", "start joint angles (q1, q2, q4)"
    )
    # --- drives ------------------------------------------------------------
    drive_inertia_ratio: float = _f(
        1.5,
        "1",
        "motor-side / link-side inertia J_m,i / H_ii(q_ref): sets the passive force-feedback "
        "limit; fitted to Table I (see docs/plant.md)",
    )
    drive_reference_configuration: tuple[float, ...] = _v(
        (0.0, 1.5707963267948966, 0.0), "rad", "q_ref at which H_ii is taken for the ratio"
    )
    drive_stiffness: tuple[float, ...] = _v(
        (2.0e4, 6.0e3, 60.0), "N·m/rad", "motor-to-link coupling stiffness per joint"
    )
    drive_damping: tuple[float, ...] = _v(
        (120.0, 30.0, 0.3), "N·m·s/rad", "motor-to-link coupling damping per joint"
    )
    torque_limit: tuple[float, ...] = _v((150.0, 60.0, 8.0), "N·m", "motor torque limit per joint")
    torque_bandwidth: tuple[float, ...] = _v(
        (0.0, 0.0, 0.0), "Hz", "first-order current-loop bandwidth per joint; 0 = ideal"
    )
    # --- friction (motor side) ---------------------------------------------
    friction_coulomb: tuple[float, ...] = _v((3.0, 2.0, 0.3), "N·m", "Coulomb friction per joint")
    friction_static: tuple[float, ...] = _v(
        (4.5, 3.0, 0.8), "N·m", "static (breakaway) friction per joint, >= Coulomb"
    )
    friction_viscous: tuple[float, ...] = _v(
        (1.0, 0.5, 0.02), "N·m·s/rad", "viscous friction per joint"
    )
    # --- JR3 compliance and sensing -----------------------------------------
    jr3_stiffness_force: float = _f(2.0e6, "N/m", "planar translational stiffness of the JR3")
    jr3_stiffness_torque: float = _f(5.0e3, "N·m/rad", "torsional (z) stiffness of the JR3")
    jr3_damping_force: float = _f(100.0, "N·s/m", "translational structural damping of the JR3")
    jr3_damping_torque: float = _f(0.3, "N·m·s/rad", "torsional structural damping of the JR3")
    jr3_full_scale: tuple[float, ...] = _v(
        (200.0, 200.0, 400.0, 20.0, 20.0, 20.0),
        "N, N, N, N·m, N·m, N·m",
        "load giving 16384 decoupled counts on (fx, fy, fz, mx, my, mz)",
    )
    jr3_coupling: tuple[float, ...] = _v(
        (
            *(1.0, 0.02, -0.01, 0.0, 0.01, 0.0),
            *(-0.015, 1.0, 0.0, 0.01, 0.0, -0.01),
            *(0.01, 0.0, 1.0, 0.0, -0.02, 0.0),
            *(0.0, 0.01, 0.0, 1.0, 0.015, 0.0),
            *(0.0, 0.0, 0.02, -0.01, 1.0, 0.01),
            *(0.01, -0.01, 0.0, 0.0, 0.0, 1.0),
        ),
        "1",
        "6x6 row-major coupling matrix: raw = C · decoupled counts (the board inverts it)",
    )
    jr3_offset: tuple[float, ...] = _v(
        (120.0, -85.0, 300.0, 40.0, -60.0, 15.0), "counts", "raw channel offsets"
    )
    jr3_noise: tuple[float, ...] = _v(
        (1.5, 1.5, 2.0, 1.0, 1.0, 1.0), "counts", "raw channel white-noise standard deviation"
    )
    jr3_adc_limit: int = field(
        default=32767, metadata={"units": "counts", "description": "raw A/D saturation (±)"}
    )
    noise_seed: int = field(
        default=12345, metadata={"units": "", "description": "seed of the sensor noise generator"}
    )
    gravity: float = _f(9.81, "m/s²", "gravity along -z (loads the JR3 fz, mx, my only)")
    # --- encoders ----------------------------------------------------------
    encoder_counts_per_rev: tuple[float, ...] = _v(
        (1048576.0, 1048576.0, 262144.0), "counts/rev", "motor encoder resolution per joint"
    )
    # --- fixture and contact -----------------------------------------------
    fixel_positions: tuple[float, ...] = _v(
        (-0.05, 0.0, 0.0, 0.05, 0.0, 0.10),
        "m",
        "fixel centres (x1, y1, x2, y2, x3, y3) in the fixture frame",
    )
    fixel_radius: float = _f(0.005, "m", "radius of the fixel sheaths")
    contact_stiffness: float = _f(1.5e6, "N/m", "penalty stiffness of one fixel contact")
    contact_damping: float = _f(50.0, "N·s/m", "penalty damping of one fixel contact")
    contact_relaxation: float = _f(
        0.0,
        "1",
        "part of a fixel contact's stiffness that relaxes under a held load (a viscoelastic"
        " plastic sheath, standard linear solid; 0: elastic)",
    )
    contact_relaxation_time: float = _f(
        1.0, "s", "relaxation time of the viscoelastic part of a fixel contact"
    )
    contact_friction: float = _f(0.05, "1", "Coulomb coefficient of a fixel (rolling sheath)")
    contact_friction_velocity: float = _f(
        2.0e-3, "m/s", "slip speed at which fixel friction reaches μ·f_n (regularisation)"
    )
    block_pose: tuple[float, ...] = _v(
        (0.40597, 0.25381, 0.06), "m, m, rad", "block corner frame (x, y, θ) in base_link"
    )
    block_size: tuple[float, ...] = _v(
        (0.15, 0.10), "m", "block extent (Lx, Ly): occupies [-Lx, 0] x [0, Ly] in its frame"
    )
    # --- the other environment: a rectangular peg in a slot ----------------
    environment: str = field(
        default="fixels",
        metadata={
            "units": "",
            "description": "what the fixture meets: fixels (the thesis' three fixels against"
            " the block) or slot (a chamfer-free rectangular peg on the fixture, inserted into"
            " a slot)",
        },
    )
    peg_size: tuple[float, ...] = _v(
        (0.04, 0.08), "m", "slot environment: the peg's width and length"
    )
    peg_pose: tuple[float, ...] = _v(
        (0.08, 0.0, 3.141592653589793),
        "m, m, rad",
        "slot environment: the middle of the peg's tip face (x, y) in the fixture frame and"
        " the direction from its tip to its root (rad from the fixture's x axis)",
    )
    slot_pose: tuple[float, ...] = _v(
        (0.4, 0.2, 0.0),
        "m, m, rad",
        "slot environment: the middle of the slot's mouth (x, y) in base_link and the angle of"
        " the slot frame, whose y axis points out of the slot",
    )
    slot_size: tuple[float, ...] = _v(
        (0.042, 0.04), "m", "slot environment: the slot's width and depth"
    )
    # --- external push ------------------------------------------------------
    push_start: float = _f(-1.0, "s", "start time of the endpoint push; < 0 disables it")
    push_rate: float = _f(2.0, "N/s", "ramp rate of the push force")
    push_peak: float = _f(0.0, "N", "peak push force (ramp saturates there)")
    push_hold: float = _f(math.inf, "s", "time the push is held at its peak, then released")
    push_direction: tuple[float, ...] = _v((1.0, 0.0), "1", "push direction (x, y) in base_link")
    push_point: tuple[float, ...] = _v(
        (0.0, 0.0), "m", "point of application (x, y) in the fixture frame"
    )

    # ------------------------------------------------------------------ helpers
    @classmethod
    def field_info(cls) -> dict[str, tuple[str, str]]:
        """Return {name: (units, description)} for every parameter."""
        return {
            f.name: (str(f.metadata.get("units", "")), str(f.metadata.get("description", "")))
            for f in dataclasses.fields(cls)
        }

    def to_ros_parameters(self) -> dict[str, Any]:
        """Flat {name: value} with lists for arrays, as a ``ros__parameters`` mapping."""
        out: dict[str, Any] = {}
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            out[f.name] = list(v) if isinstance(v, tuple) else v
        return out

    def replace(self, **changes: Any) -> PlantParams:
        """Return a validated copy with ``changes`` applied (same rules as the YAML loader)."""
        merged = self.to_ros_parameters()
        for k in changes:
            if k not in merged:
                raise PlantConfigError(k, "unknown parameter")
        merged.update(changes)
        return plant_params_from_mapping(merged)


_ARRAY_LEN: dict[str, int] = {
    "initial_configuration": 3,
    "drive_reference_configuration": 3,
    "drive_stiffness": 3,
    "drive_damping": 3,
    "torque_limit": 3,
    "torque_bandwidth": 3,
    "friction_coulomb": 3,
    "friction_static": 3,
    "friction_viscous": 3,
    "jr3_full_scale": 6,
    "jr3_coupling": 36,
    "jr3_offset": 6,
    "jr3_noise": 6,
    "encoder_counts_per_rev": 3,
    "fixel_positions": 6,
    "block_pose": 3,
    "block_size": 2,
    "push_direction": 2,
    "push_point": 2,
    "peg_size": 2,
    "peg_pose": 3,
    "slot_pose": 3,
    "slot_size": 2,
}

_POSITIVE = {
    "servo_period",
    "drive_inertia_ratio",
    "drive_stiffness",
    "torque_limit",
    "jr3_stiffness_force",
    "jr3_stiffness_torque",
    "jr3_full_scale",
    "encoder_counts_per_rev",
    "contact_stiffness",
    "contact_friction_velocity",
    "contact_relaxation_time",
    "block_size",
    "fixel_radius",
    "peg_size",
    "slot_size",
}
_NON_NEGATIVE = {
    "drive_damping",
    "torque_bandwidth",
    "friction_coulomb",
    "friction_static",
    "friction_viscous",
    "jr3_damping_force",
    "jr3_damping_torque",
    "jr3_noise",
    "contact_damping",
    "contact_relaxation",
    "contact_friction",
    "gravity",
    "push_rate",
    "push_peak",
    "push_hold",
}
_MAY_BE_INF = {"push_hold"}


def _coerce(name: str, value: Any, default: Any) -> Any:
    if isinstance(default, bool):
        raise PlantConfigError(name, "booleans are not plant parameters")  # pragma: no cover
    if isinstance(default, int):
        if isinstance(value, bool) or not isinstance(value, int):
            raise PlantConfigError(name, f"must be an integer, got {value!r}")
        return int(value)
    if isinstance(default, str):
        if not isinstance(value, str):
            raise PlantConfigError(name, f"must be a string, got {value!r}")
        return value
    if isinstance(default, tuple):
        if isinstance(value, str | bytes) or not hasattr(value, "__iter__"):
            raise PlantConfigError(name, f"must be a list of numbers, got {value!r}")
        try:
            vals = tuple(float(x) for x in value)
        except (TypeError, ValueError) as exc:
            raise PlantConfigError(name, f"must be a list of numbers, got {value!r}") from exc
        n = _ARRAY_LEN[name]
        if len(vals) != n:
            raise PlantConfigError(name, f"must have {n} entries, got {len(vals)}")
        return vals
    if isinstance(value, bool):
        raise PlantConfigError(name, f"must be a number, got {value!r}")
    try:
        return float(value)
    except (TypeError, ValueError) as exc:
        raise PlantConfigError(name, f"must be a number, got {value!r}") from exc


def _check(p: PlantParams) -> None:
    for f in dataclasses.fields(p):
        v = getattr(p, f.name)
        vals: tuple[float, ...]
        if isinstance(v, str):
            continue
        vals = v if isinstance(v, tuple) else (float(v),)
        for x in vals:
            if math.isnan(x) or (math.isinf(x) and f.name not in _MAY_BE_INF):
                raise PlantConfigError(f.name, f"must be finite, got {list(vals)}")
        if f.name in _POSITIVE and any(x <= 0 for x in vals):
            raise PlantConfigError(f.name, f"must be > 0 ({f.metadata['units']}), got {list(vals)}")
        if f.name in _NON_NEGATIVE and any(x < 0 for x in vals):
            raise PlantConfigError(
                f.name, f"must be >= 0 ({f.metadata['units']}), got {list(vals)}"
            )
    if p.substeps < 1:
        raise PlantConfigError("substeps", f"must be >= 1, got {p.substeps}")
    if p.jr3_adc_limit < 16384:
        raise PlantConfigError("jr3_adc_limit", "must be >= 16384 (the decoupled full scale)")
    if p.contact_relaxation >= 1.0:
        raise PlantConfigError(
            "contact_relaxation", f"must be below 1 (a contact keeps some stiffness), got"
            f" {p.contact_relaxation}"
        )
    for i, (fs, fc) in enumerate(zip(p.friction_static, p.friction_coulomb, strict=True)):
        if fs < fc:
            raise PlantConfigError(
                "friction_static", f"joint index {i}: static {fs} N·m below Coulomb {fc} N·m"
            )
    if p.environment not in ("fixels", "slot"):
        raise PlantConfigError("environment", f"must be fixels or slot, got {p.environment!r}")
    if p.slot_size[0] <= p.peg_size[0]:
        raise PlantConfigError(
            "slot_size",
            f"the slot ({p.slot_size[0]} m) must be wider than the peg ({p.peg_size[0]} m)",
        )
    if math.hypot(*p.push_direction) < 1e-12:
        raise PlantConfigError("push_direction", "must be a non-zero vector")
    import numpy as np

    C = np.array(p.jr3_coupling).reshape(6, 6)
    if abs(np.linalg.det(C)) < 1e-9 or np.linalg.cond(C) > 1e6:
        raise PlantConfigError("jr3_coupling", "matrix is singular or ill-conditioned")


def plant_params_from_mapping(values: Mapping[str, Any]) -> PlantParams:
    """Build validated :class:`PlantParams` from a flat {name: value} mapping (SI units).

    Unknown names, wrong types or lengths, non-finite or negative values raise
    :class:`PlantConfigError` naming the parameter.  Missing names take the defaults.
    """
    defaults = PlantParams()
    kwargs: dict[str, Any] = {}
    known = {f.name for f in dataclasses.fields(PlantParams)}
    for name, value in values.items():
        if name not in known:
            raise PlantConfigError(name, "unknown parameter")
        kwargs[name] = _coerce(name, value, getattr(defaults, name))
    p = dataclasses.replace(defaults, **kwargs)
    _check(p)
    return p
