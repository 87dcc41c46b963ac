"""PlantParams: the YAML file, units metadata and validation errors naming the parameter."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import pytest
import yaml

from fg_nodes.core.plant import (
    PlantConfigError,
    PlantParams,
    plant_params_from_mapping,
)
from fg_nodes.loaders import build_plant, load_plant_params
from fg_nodes.paths import config_path


def test_config_file_matches_the_documented_defaults() -> None:
    assert load_plant_params() == PlantParams()
    doc = yaml.safe_load(config_path("plant.yaml").read_text())
    names = set(doc["plant"]["ros__parameters"])
    assert names == {f.name for f in dataclasses.fields(PlantParams)}


def test_every_parameter_states_its_units() -> None:
    for name, (units, description) in PlantParams.field_info().items():
        assert description, name
        assert name in ("urdf", "noise_seed", "environment") or units, name


def test_params_are_frozen() -> None:
    p = PlantParams()
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.substeps = 3  # type: ignore[misc]


@pytest.mark.parametrize(
    ("name", "value", "match"),
    [
        ("drive_inertia_ratio", -1.5, "> 0"),
        ("drive_stiffness", [2e4, -1.0, 60.0], "> 0"),
        ("jr3_stiffness_force", math.nan, "finite"),
        ("contact_damping", math.inf, "finite"),
        ("friction_coulomb", [-1.0, 0.0, 0.0], ">= 0"),
        ("friction_static", [1.0, 1.0, 0.1], "below Coulomb"),
        ("torque_limit", [1.0, 2.0], "3 entries"),
        ("substeps", 0, ">= 1"),
        ("substeps", 2.5, "integer"),
        ("block_size", "big", "list of numbers"),
        ("jr3_coupling", [0.0] * 36, "singular"),
        ("push_direction", [0.0, 0.0], "non-zero"),
        ("no_such_thing", 1.0, "unknown"),
    ],
)
def test_bad_values_name_the_parameter(name: str, value: object, match: str) -> None:
    with pytest.raises(PlantConfigError, match=match) as ei:
        plant_params_from_mapping({name: value})
    assert ei.value.parameter == name
    assert repr(name) in str(ei.value)


def test_yaml_loader_errors(tmp_path: Path) -> None:
    bad = tmp_path / "p.yaml"
    bad.write_text("other:\n  ros__parameters: {}\n")
    with pytest.raises(PlantConfigError, match="ros__parameters"):
        load_plant_params(bad)
    bad.write_text("plant:\n  ros__parameters:\n    contact_stiffness: -5.0\n")
    with pytest.raises(PlantConfigError, match="contact_stiffness"):
        load_plant_params(bad)
    with pytest.raises(PlantConfigError, match="cannot read"):
        load_plant_params(tmp_path / "missing.yaml")


def test_plant_rejects_unusable_models(tmp_path: Path) -> None:
    with pytest.raises(PlantConfigError, match="initial_configuration"):
        build_plant(PlantParams().replace(initial_configuration=(0.0, 3.0, 0.0)))
    with pytest.raises(PlantConfigError, match="joint3_position"):
        build_plant(PlantParams().replace(joint3_position=0.3))
    text = config_path("adeptone.urdf").read_text()
    start = text.index('<link name="fixture">')
    head, tail = text[:start], text[start:]
    neg = tmp_path / "neg.urdf"
    neg.write_text(head + tail.replace('<mass value="0.40"/>', '<mass value="-0.40"/>', 1))
    with pytest.raises(PlantConfigError, match="urdf"):
        build_plant(PlantParams().replace(urdf=str(neg), block_pose=(5.0, 5.0, 0.0)))


def test_too_few_substeps_for_the_stiffest_mode() -> None:
    with pytest.raises(PlantConfigError, match="substeps") as ei:
        build_plant(PlantParams().replace(substeps=2))
    assert ei.value.parameter == "substeps"
    assert "plate" in str(ei.value)
    build_plant(PlantParams().replace(substeps=10))  # the documented fast setting is fine
