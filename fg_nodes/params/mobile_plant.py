"""The mobile plant's parameter model: the schema's fields plus the plant's rules."""

from __future__ import annotations

from dataclasses import dataclass

from fg_nodes.core.mobile import (
    BaseOscillation,
    MobileArm,
    MobileParams,
    VehicleSensor,
)
from fg_nodes.loaders import load_mobile_params
from fg_nodes.params._fields import MobilePlantFields

__all__ = ["MobilePlantParams"]


@dataclass(frozen=True)
class MobilePlantParams(MobilePlantFields):
    """The mobile plant's parameters, typed and validated whole."""

    def validate(self) -> None:
        """The robot file reads and the ground's oscillation is one the substeps resolve."""
        self.robot_params()
        substep = self.tick_period / self.substeps
        if substep * self.base_frequency > 0.05:
            raise ValueError(
                f"substeps: {self.substeps} per {self.tick_period} s tick resolve a"
                f" base_frequency of {self.base_frequency} Hz with fewer than 20 substeps per"
                " period: raise substeps"
            )

    def robot_params(self) -> MobileParams:
        """The robot the plant simulates (the ``robot`` file)."""
        return load_mobile_params(self.robot or None)

    def arm(self) -> MobileArm:
        """The model of vehicle and arm."""
        return MobileArm(self.robot_params())

    def ground(self) -> BaseOscillation:
        """The ground's imposed motion."""
        return BaseOscillation(self.base_amplitude, self.base_frequency, self.base_ramp)

    def sensor(self) -> VehicleSensor:
        """The vehicle sensor."""
        n, r = self.sensor_noise, self.sensor_resolution
        return VehicleSensor((n[0], n[1], n[2]), (r[0], r[1], r[2]), self.sensor_seed)
