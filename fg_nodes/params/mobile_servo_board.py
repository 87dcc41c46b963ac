"""The mobile servo board's parameter model: the schema's fields plus the servo's rules."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fg_nodes.core.mobile import DDCController, MobileArm
from fg_nodes.loaders import load_mobile_params
from fg_nodes.params._fields import MobileServoBoardFields

__all__ = ["MobileServoBoardParams"]


@dataclass(frozen=True)
class MobileServoBoardParams(MobileServoBoardFields):
    """The mobile servo board's parameters, typed and validated whole."""

    def validate(self) -> None:
        """The robot file reads (the controller's model)."""
        load_mobile_params(self.robot or None)

    def arm(self) -> MobileArm:
        """The controller's model of vehicle and arm (the ``robot`` file)."""
        return MobileArm(load_mobile_params(self.robot or None))

    def controller(self, arm: MobileArm) -> DDCController:
        """A fresh controller on ``arm`` holding ``set_point`` with these gains."""
        return DDCController(
            arm,
            np.array(self.set_point, dtype=np.float64),
            kp=np.array(self.kp, dtype=np.float64),
            kd=np.array(self.kd, dtype=np.float64),
            ki=np.array(self.ki, dtype=np.float64),
            ddc=self.ddc,
        )
