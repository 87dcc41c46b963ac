"""The mobile servo board's parameter model: the schema's fields plus the servo's rules."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fg_nodes.core.cooperative import HybridController
from fg_nodes.core.mobile import DDCController, MobileArm
from fg_nodes.loaders import load_mobile_params
from fg_nodes.params._fields import MobileServoBoardFields

__all__ = ["MobileServoBoardParams"]


@dataclass(frozen=True)
class MobileServoBoardParams(MobileServoBoardFields):
    """The mobile servo board's parameters, typed and validated whole."""

    def validate(self) -> None:
        """The robot file reads (the controller's model); force control needs the wrist."""
        load_mobile_params(self.robot or None)
        if any(a not in (0.0, 1.0) for a in self.force_axes):
            raise ValueError(f"force_axes: each must be 0 or 1, got {list(self.force_axes)}")
        if self.hybrid and not self.wrench_input:
            raise ValueError(
                f"force_axes {list(self.force_axes)} put a direction under force control,"
                " which needs wrench_input true (the wrist's sensor)"
            )

    @property
    def hybrid(self) -> bool:
        """Some direction is under force control."""
        return any(a == 1.0 for a in self.force_axes)

    def arm(self) -> MobileArm:
        """The controller's model of vehicle and arm (the ``robot`` file)."""
        return MobileArm(load_mobile_params(self.robot or None))

    def controller(self, arm: MobileArm) -> DDCController:
        """A fresh controller on ``arm`` holding ``set_point`` with these gains (the hybrid
        position/force servo when a direction is under force control)."""
        cls = HybridController if self.hybrid else DDCController
        c = cls(
            arm,
            np.array(self.set_point, dtype=np.float64),
            kp=np.array(self.kp, dtype=np.float64),
            kd=np.array(self.kd, dtype=np.float64),
            ki=np.array(self.ki, dtype=np.float64),
            ddc=self.ddc,
        )
        if isinstance(c, HybridController):
            self.apply_force_law(c)
        return c

    def apply_force_law(self, c: HybridController) -> None:
        """Put the force law's directions, set point and gains on ``c``."""
        c.axes = np.array(self.force_axes, dtype=np.float64)
        c.f_des = np.array(self.force_setpoint, dtype=np.float64)
        c.kfp = np.array(self.force_kp, dtype=np.float64)
        c.kfi = np.array(self.force_ki, dtype=np.float64)
