"""Safety trips: latched, reported with their cause, cleared only by an explicit reset.

A force controller that misbehaves breaks parts, so each board that can stop the arm keeps
a :class:`SafetyLatch`. A guard that finds its condition violated trips the latch with a
cause and a detail; the board then commands its safe reaction on every tick (zero torque
on the servo board, a PD hold backed off the contact on the sequencer) until a reset is
asked for and granted. A reset is refused while the condition that tripped still holds, so
it cannot clear a fault that is still there. The first trip is kept: a second cause while
latched does not overwrite what stopped the arm.

:class:`JointGuard` is the servo board's: a velocity limit and a joint-limit guard on the
observed ω and the measured q. The joint-limit guard trips when a joint is beyond its limit
and moving further out, so after a reset the arm may be driven back in from beyond a limit.

Units: rad, rad/s, s. Joints (q1, q2, q4).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

__all__ = ["JointGuard", "JointLimits", "SafetyLatch", "Trip"]

_NAMES = ("j1", "j2", "j4")


@dataclass(frozen=True)
class Trip:
    """Why the arm was stopped: ``cause`` (a short key such as ``velocity_limit``), a
    human-readable ``detail`` and the time ``t`` (s) it tripped."""

    cause: str
    detail: str
    t: float

    def describe(self) -> str:
        """One line: cause, detail and time."""
        return f"{self.cause} at t = {self.t:.3f} s: {self.detail}"


class SafetyLatch:
    """A latched trip (None while clear)."""

    def __init__(self) -> None:
        self.trip: Trip | None = None
        #: how many trips were latched since start
        self.count = 0

    @property
    def tripped(self) -> bool:
        """True while a trip is latched."""
        return self.trip is not None

    def set(self, cause: str, detail: str, t: float) -> bool:
        """Latch a trip; returns True if this one is new (the first cause is kept)."""
        if self.trip is not None:
            return False
        self.trip = Trip(cause, detail, float(t))
        self.count += 1
        return True

    def reset(self, still: str = "") -> tuple[bool, str]:
        """Clear the trip unless ``still`` says its condition holds; (granted, message)."""
        if self.trip is None:
            return True, "no safety trip is latched"
        if still:
            return False, f"{self.trip.cause} still holds: {still}; the trip stays latched"
        cleared = self.trip
        self.trip = None
        return True, f"cleared {cleared.describe()}"


@dataclass(frozen=True)
class JointLimits:
    """The servo board's guard limits: |ω_i| ≤ velocity_i (rad/s), lower_i ≤ q_i ≤ upper_i
    (rad)."""

    velocity: tuple[float, float, float]
    lower: tuple[float, float, float]
    upper: tuple[float, float, float]

    def __post_init__(self) -> None:
        for i, (v, lo, hi) in enumerate(zip(self.velocity, self.lower, self.upper, strict=True)):
            if not (math.isfinite(v) and v > 0.0):
                raise ValueError(f"velocity_limit[{i}] must be positive and finite, got {v}")
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise ValueError(
                    f"joint_lower[{i}] = {lo} must be below joint_upper[{i}] = {hi} (both"
                    f" finite, rad, joint {_NAMES[i]})"
                )


class JointGuard:
    """The servo board's velocity limit and joint-limit guard on one latch."""

    def __init__(self, limits: JointLimits) -> None:
        self.limits = limits
        self.latch = SafetyLatch()

    def violation(self, q: Sequence[float], omega: Sequence[float]) -> tuple[str, str] | None:
        """(cause, detail) of the first limit ``q``, ``omega`` break, or None."""
        lim = self.limits
        for i, w in enumerate(omega):
            if abs(w) > lim.velocity[i]:
                return (
                    "velocity_limit",
                    f"{_NAMES[i]} at {w:.3g} rad/s, limit {lim.velocity[i]:g} rad/s",
                )
        for i, (x, w) in enumerate(zip(q, omega, strict=True)):
            if (x > lim.upper[i] and w > 0.0) or (x < lim.lower[i] and w < 0.0):
                return (
                    "joint_limit",
                    f"{_NAMES[i]} at {x:.4g} rad moving out of [{lim.lower[i]:g},"
                    f" {lim.upper[i]:g}] rad at {w:.3g} rad/s",
                )
        return None

    def check(self, t: float, q: Sequence[float], omega: Sequence[float]) -> bool:
        """Trip on a violation; True if a trip is latched (new or old)."""
        v = self.violation(q, omega)
        if v is not None:
            self.latch.set(v[0], v[1], t)
        return self.latch.tripped

    def reset(self, q: Sequence[float] | None, omega: Sequence[float] | None) -> tuple[bool, str]:
        """Clear the latch unless the last measured ``q``, ``omega`` still break a limit."""
        v = None if q is None or omega is None else self.violation(q, omega)
        return self.latch.reset("" if v is None else v[1])
