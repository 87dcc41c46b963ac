"""Every configuration file the numerics need, read in one place.

``fg_nodes.core`` takes data (URDF text, parameter mappings, parsed YAML) and never opens
a file; the boards, the CLI and the tools load the files through these functions:

- :func:`load_arm`: the robot model from a URDF (default ``configs/adeptone.urdf``);
- :func:`load_plant_params`, :func:`build_plant`, :func:`load_plant`: the simulated plant
  (``configs/plant.yaml``), with the model its ``urdf`` parameter names;
- :func:`plant_drive`: the plant's drive model (the designed NAC law's stability check);
- :func:`load_jr3_params`: the JR3 board's calibration (``configs/jr3.yaml``);
- :func:`load_sequence`: a step sequence (``configs/sequences/<name>.yaml`` or a path);
- :func:`load_geometry`: a fixel geometry (default ``configs/geometry/thesis.yaml``);
- :func:`load_mobile_params`: the mobile field robot (default ``configs/mobile/robot.yaml``).

Each raises the error type of the core object it builds, naming the file.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import yaml

from fg_nodes.core.cooperative import CooperativeSetup, cooperative_setup_from_mapping
from fg_nodes.core.fixels import FixelGeometry, GeometryFileError, geometry_from_dict
from fg_nodes.core.jr3 import Jr3Error, Jr3Params
from fg_nodes.core.kinematics import ArmModel, KinematicsError
from fg_nodes.core.mobile import MobileParams, mobile_params_from_mapping
from fg_nodes.core.plant import Plant, PlantConfigError, PlantParams, plant_params_from_mapping
from fg_nodes.core.sequence import SequenceError, SequenceSpec, sequence_from_dict
from fg_nodes.core.stability import DriveModel
from fg_nodes.paths import config_path
from fg_nodes.runtime.parameters import (
    ParameterError,
    load_params_file,
    node_key_matches,
    parameters_for_node,
)

__all__ = [
    "build_plant",
    "drive_model",
    "load_arm",
    "load_geometry",
    "load_jr3_params",
    "load_mobile_params",
    "load_plant",
    "load_plant_params",
    "load_sequence",
    "plant_drive",
]


def load_arm(path: str | Path | None = None, joint3_position: float = 0.0) -> ArmModel:
    """The arm from a URDF file (default ``configs/adeptone.urdf``); joint 3 locked (m)."""
    p = config_path("adeptone.urdf") if path is None else Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise KinematicsError(f"robot description {p} does not exist or cannot be read") from exc
    return ArmModel.from_xml(text, source=str(p), joint3_position=joint3_position)


def _ros_section(path: Path, node: str, error: Callable[[str], Exception]) -> Mapping[str, Any]:
    """The parameters a ROS 2 params file gives ``node`` (read as the nodes read it)."""
    try:
        doc = load_params_file(path)
    except ParameterError as exc:
        raise error(f"cannot read {path}: {exc}") from exc
    fqn = node if node.startswith("/") else "/" + node
    if not any(node_key_matches(k, fqn) for k in doc if k != "/**"):
        raise error(f"{path} has no '{node}: ros__parameters:' section")
    return parameters_for_node([doc], fqn)


def load_plant_params(path: str | Path | None = None, node: str = "plant") -> PlantParams:
    """The plant's ``<node>: ros__parameters:`` (default ``configs/plant.yaml``).

    Raises :class:`PlantConfigError` (parameter ``'<file>'``) if the file is unreadable or
    lacks the section, and for any bad value.
    """
    p = config_path("plant.yaml") if path is None else Path(path)
    section = _ros_section(p, node, _plant_file_error)
    return plant_params_from_mapping(section)


def load_thesis_plant_params() -> PlantParams:
    """The thesis robot: ``configs/plant.yaml`` with what ``configs/thesis/alignment.yaml``
    fits for it (its ``plant`` section: friction, the block and the start pose)."""
    values = dict(_ros_section(config_path("plant.yaml"), "plant", _plant_file_error))
    values.update(_ros_section(config_path("thesis/alignment.yaml"), "plant", _plant_file_error))
    values.pop("use_sim_time", None)
    return plant_params_from_mapping(values)


def _plant_file_error(msg: str) -> PlantConfigError:
    return PlantConfigError("<file>", msg)


def build_plant(params: PlantParams | None = None) -> Plant:
    """A plant of ``params`` (default the built-in defaults) on the arm its ``urdf`` names."""
    p = PlantParams() if params is None else params
    try:
        arm = load_arm(p.urdf or None, joint3_position=p.joint3_position)
    except KinematicsError as exc:
        name = "joint3_position" if "joint3" in str(exc) else "urdf"
        raise PlantConfigError(name, str(exc)) from exc
    return Plant(p, arm)


def load_plant(path: str | Path | None = None) -> Plant:
    """The plant of ``configs/plant.yaml`` (or ``path``)."""
    return build_plant(load_plant_params(path))


def drive_model(params: PlantParams) -> DriveModel:
    """A plant's drives: J_m,i = drive_inertia_ratio · H_ii(q_ref), as the plant builds them."""
    arm = load_arm(params.urdf or None, joint3_position=params.joint3_position)
    return DriveModel.from_plant_params(params, arm)


@functools.cache
def plant_drive() -> DriveModel:
    """The drive model of ``configs/plant.yaml`` (read once)."""
    return drive_model(load_plant_params())


def load_jr3_params(path: str | Path | None = None, node: str = "jr3_board") -> Jr3Params:
    """The JR3 calibration of ``<node>: ros__parameters:`` (default ``configs/jr3.yaml``)."""
    p = config_path("jr3.yaml") if path is None else Path(path)
    return Jr3Params.from_ros_parameters(_ros_section(p, node, Jr3Error))


def load_sequence(name_or_path: str | Path) -> SequenceSpec:
    """``configs/sequences/<name>.yaml`` (a bare name) or a YAML file path."""
    text = str(name_or_path)
    if text.endswith((".yaml", ".yml")) or "/" in text:
        path = Path(text)
    else:
        try:
            path = config_path(f"sequences/{text}.yaml")
        except FileNotFoundError as exc:
            raise SequenceError(f"no sequence named {text!r}: {exc}") from exc
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as exc:
        raise SequenceError(f"cannot read sequence {path}: {exc}") from exc
    return sequence_from_dict(data, str(path))


def load_geometry(path: str | Path | None = None) -> FixelGeometry:
    """A fixel geometry YAML file; default ``configs/geometry/thesis.yaml`` (Appendix A)."""
    p = config_path("geometry/thesis.yaml") if path is None else Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise GeometryFileError(f"cannot read geometry file {p}: {exc.strerror}") from exc
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise GeometryFileError(f"geometry file {p} is not valid YAML: {exc}") from exc
    return geometry_from_dict(data, str(p))


def load_mobile_params(path: str | Path | None = None) -> MobileParams:
    """The mobile robot's MobileParams from a YAML file's ``robot`` mapping (default
    ``configs/mobile/robot.yaml``). ValueError names the file and what is wrong in it."""
    p = Path(path) if path else config_path("mobile/robot.yaml")
    try:
        doc = yaml.safe_load(p.read_text(encoding="utf-8"))
        if not isinstance(doc, dict) or not isinstance(doc.get("robot"), dict):
            raise ValueError("no 'robot' mapping")
        return mobile_params_from_mapping(doc["robot"])
    except (OSError, yaml.YAMLError, ValueError, TypeError) as exc:
        raise ValueError(f"cannot read the mobile robot from {p}: {exc}") from exc


def load_cooperative_setup(path: str | Path | None = None) -> CooperativeSetup:
    """The two-robot insertion task from a YAML file (default
    ``configs/mobile/cooperative.yaml``). ValueError names the file and what is wrong in
    it."""
    p = Path(path) if path else config_path("mobile/cooperative.yaml")
    try:
        doc = yaml.safe_load(p.read_text(encoding="utf-8"))
        if not isinstance(doc, dict):
            raise ValueError("not a mapping of sections")
        return cooperative_setup_from_mapping(doc)
    except (OSError, yaml.YAMLError, ValueError, TypeError) as exc:
        raise ValueError(f"cannot read the cooperative task from {p}: {exc}") from exc
