"""The plant node's parameter model: the physical constants (PlantParams) and the node's own."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from fg_nodes.core.plant import PlantParams
from fg_nodes.core.plant.params import plant_params_from_mapping
from fg_nodes.params._fields import PlantFields

__all__ = ["PlantNodeParams", "plant_params_from_ros"]


def _plant_value(name: str, value: Any) -> Any:
    """ROS parameter value -> PlantParams value (push_hold < 0 -> inf)."""
    if name == "push_hold" and float(value) < 0.0:
        return math.inf
    return value


def plant_params_from_ros(values: Mapping[str, Any]) -> PlantParams:
    """Validated PlantParams from ROS parameter values (node parameters are ignored).

    Raises :class:`~fg_nodes.core.plant.PlantConfigError` naming the parameter.
    """
    fields = {f.name for f in dataclasses.fields(PlantParams)}
    return plant_params_from_mapping(
        {k: _plant_value(k, v) for k, v in values.items() if k in fields}
    )


@dataclass(frozen=True)
class PlantNodeParams(PlantFields):
    """The plant node's parameters, typed and validated whole."""

    def physical(self) -> PlantParams:
        """The simulated plant's physical parameters (core ``PlantParams``)."""
        return plant_params_from_ros(self.values())

    def validate(self) -> None:
        """The constants build a plant, and the lock-step tick is the servo period."""
        params = self.physical()
        if abs(self.tick_period - params.servo_period) > 1e-12:
            raise ValueError(
                f"tick_period: {self.tick_period} s must equal servo_period"
                f" {params.servo_period} s"
            )
