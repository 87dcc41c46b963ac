"""The servo board's parameter model: the schema's fields plus the joint servo's rules."""

from __future__ import annotations

from dataclasses import dataclass

from fg_nodes.core.safety import JointLimits
from fg_nodes.core.servo import ServoGains
from fg_nodes.params._fields import ServoBoardFields

__all__ = ["ServoBoardParams"]


@dataclass(frozen=True)
class ServoBoardParams(ServoBoardFields):
    """The servo board's parameters, typed and validated whole."""

    def validate(self) -> None:
        """Every gain set builds the joint servo and the guard (raises naming the value)."""
        self.gains()
        self.limits()

    def limits(self) -> JointLimits:
        """The safety guard's velocity and joint limits."""
        v, lo, hi = self.velocity_limit, self.joint_lower, self.joint_upper
        return JointLimits((v[0], v[1], v[2]), (lo[0], lo[1], lo[2]), (hi[0], hi[1], hi[2]))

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
