"""Simulated AdeptOne plant: drives, friction, JR3 body, fixel plate and iron block.

Public API: :class:`Plant`, :class:`PlantParams`,
:class:`PlantConfigError`, :class:`ExternalPush`, :class:`GroundTruth`,
:class:`Jr3Model`, :class:`Block`.
"""

from fg_nodes.core.plant.contact import Block, contact_force
from fg_nodes.core.plant.friction import friction_velocity_update
from fg_nodes.core.plant.params import (
    PlantConfigError,
    PlantParams,
    plant_params_from_mapping,
)
from fg_nodes.core.plant.plant import ExternalPush, GroundTruth, Plant, PlantError
from fg_nodes.core.plant.sensors import (
    DECOUPLED_FULL_SCALE_COUNTS,
    Jr3Model,
    angles_from_counts,
    encoder_counts,
)

__all__ = [
    "DECOUPLED_FULL_SCALE_COUNTS",
    "Block",
    "ExternalPush",
    "GroundTruth",
    "Jr3Model",
    "Plant",
    "PlantConfigError",
    "PlantError",
    "PlantParams",
    "angles_from_counts",
    "contact_force",
    "encoder_counts",
    "friction_velocity_update",
    "plant_params_from_mapping",
]
