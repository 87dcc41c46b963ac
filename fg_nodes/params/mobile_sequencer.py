"""The mobile sequencer's parameter model: the schema's fields plus the guard's rules."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fg_nodes.core.mobile import (
    DDCController,
    MobileArm,
    TipOverError,
    ZmpGuard,
)
from fg_nodes.loaders import load_mobile_params
from fg_nodes.params._fields import MobileSequencerFields

__all__ = ["MobileSequencerParams"]


@dataclass(frozen=True)
class MobileSequencerParams(MobileSequencerFields):
    """The mobile sequencer's parameters, typed and validated whole."""

    def validate(self) -> None:
        """The robot file reads and the guard accepts its band and times."""
        arm = self.arm()
        try:
            self.make_guard(arm)
        except TipOverError as exc:
            raise ValueError(str(exc)) from exc

    def arm(self) -> MobileArm:
        """The guard's model of vehicle and arm (the ``robot`` file)."""
        return MobileArm(load_mobile_params(self.robot or None))

    def controller(self, arm: MobileArm) -> DDCController:
        """The servo law the set points are sent with (the guard predicts under it)."""
        return DDCController(
            arm,
            np.array(self.start_angles, dtype=np.float64),
            kp=np.array(self.kp, dtype=np.float64),
            kd=np.array(self.kd, dtype=np.float64),
            ki=np.array(self.ki, dtype=np.float64),
            ddc=self.ddc,
        )

    def make_guard(self, arm: MobileArm) -> ZmpGuard:
        """The tip-over guard on ``arm`` with a fresh copy of the servo law."""
        return ZmpGuard(
            arm,
            self.controller(arm),
            margin=self.zmp_margin,
            ramp_time=self.guard_ramp_time,
            replan=self.guard_replan,
            horizon=self.guard_horizon,
            rollout_step=self.tick_period,
        )
