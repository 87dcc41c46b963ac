"""The servo board's parameter model: the schema's fields plus the joint servo's rules."""

from __future__ import annotations

from dataclasses import dataclass

from fg_nodes.core.servo import ServoGains
from fg_nodes.params._fields import ServoBoardFields

__all__ = ["ServoBoardParams"]


@dataclass(frozen=True)
class ServoBoardParams(ServoBoardFields):
    """The servo board's parameters, typed and validated whole."""

    def validate(self) -> None:
        """Every gain set builds the joint servo (raises naming the gain)."""
        self.gains()

    def gains(self) -> ServoGains:
        """The joint servo's gains, limits and observer settings."""
        return ServoGains.create(
            pd_kp=self.pd_kp,
            pd_kd=self.pd_kd,
            pid_kp=self.pid_kp,
            pid_ki=self.pid_ki,
            pid_kd=self.pid_kd,
            pid_integral_limit=self.pid_integral_limit,
            torque_limit=self.torque_limit,
            observer_inertia=self.observer_inertia,
            observer_bandwidth=self.observer_bandwidth,
        )
