"""The joint servo of VME board 1: velocity observer plus a selectable loop per joint.

:class:`JointServo` runs, once per servo tick, the velocity observer of
:mod:`fg_nodes.core.observer` on the encoder angles and the torque commanded
at the previous tick, then the loop each joint's :class:`ServoMode` selects:

- ``OFF``: τ = 0;
- ``TORQUE``: τ = τ_ff;
- ``PD``: τ = K_p (q_des − q) + K_d (q̇_des − ω̂) + τ_ff;
- ``PID``: the PD law plus K_i ∫(q_des − q) dt with anti-windup;
- ``VELOCITY``: τ = k_v (q̇_des − ω̂) + τ_ff, with the gain k_v the command carries
  (the force-strategy law that sends the command owns it: G_v of eq. 24, K_v of eq. 66),

each clipped at the per-joint torque limit. The laws themselves are the
controllers of :mod:`fg_nodes.core.control`; this module only selects among
them per joint and keeps the PID integrator of a joint at zero while that
joint is not in ``PID`` (so it starts empty on mode entry). Units: rad, rad/s,
N·m, s; joint vectors are ordered (q1, q2, q4).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fg_nodes.core.checks import as_vector
from fg_nodes.core.control import (
    PDController,
    PDParams,
    PIDController,
    PIDParams,
    saturate,
)
from fg_nodes.core.modes import ServoMode
from fg_nodes.core.observer import ObserverParams, VelocityObserver

FloatArray = NDArray[np.float64]

__all__ = ["JointServo", "ServoError", "ServoGains", "ServoOutput"]


class ServoError(ValueError):
    """A malformed servo gain set or input (names the offending quantity)."""


def _vec3(value: ArrayLike, name: str, *, positive: bool = False) -> FloatArray:
    """``value`` as 3 finite entries (q1, q2, q4), ≥ 0 (or > 0); ServoError."""
    return as_vector(value, 3, name, ServoError, broadcast=False, nonneg=True, positive=positive)


@dataclass(frozen=True)
class ServoGains:
    """Gains of the three joint servos (per joint, ordered q1, q2, q4).

    pd_kp N·m/rad, pd_kd N·m·s/rad; pid_kp N·m/rad, pid_ki N·m/(rad·s),
    pid_kd N·m·s/rad, pid_integral_limit N·m;
    torque_limit N·m (> 0); observer_inertia kg·m² (> 0, the rigid inertia the
    observer assumes: motor plus link); observer_bandwidth rad/s (> 0).
    """

    pd_kp: FloatArray
    pd_kd: FloatArray
    pid_kp: FloatArray
    pid_ki: FloatArray
    pid_kd: FloatArray
    pid_integral_limit: FloatArray
    torque_limit: FloatArray
    observer_inertia: FloatArray
    observer_bandwidth: FloatArray

    @classmethod
    def create(
        cls,
        *,
        pd_kp: ArrayLike,
        pd_kd: ArrayLike,
        pid_kp: ArrayLike,
        pid_ki: ArrayLike,
        pid_kd: ArrayLike,
        pid_integral_limit: ArrayLike,
        torque_limit: ArrayLike,
        observer_inertia: ArrayLike,
        observer_bandwidth: ArrayLike,
    ) -> ServoGains:
        """Validate every gain vector (3 finite values, signs as in the class docstring)."""
        return cls(
            pd_kp=_vec3(pd_kp, "pd_kp"),
            pd_kd=_vec3(pd_kd, "pd_kd"),
            pid_kp=_vec3(pid_kp, "pid_kp"),
            pid_ki=_vec3(pid_ki, "pid_ki"),
            pid_kd=_vec3(pid_kd, "pid_kd"),
            pid_integral_limit=_vec3(pid_integral_limit, "pid_integral_limit", positive=True),
            torque_limit=_vec3(torque_limit, "torque_limit", positive=True),
            observer_inertia=_vec3(observer_inertia, "observer_inertia", positive=True),
            observer_bandwidth=_vec3(observer_bandwidth, "observer_bandwidth", positive=True),
        )


@dataclass(frozen=True)
class ServoOutput:
    """One servo tick's result: torques τ (N·m), observed ω̂ (rad/s), clipped joints."""

    tau: FloatArray
    omega: FloatArray
    saturated: tuple[bool, bool, bool]


def _pid_params(gains: ServoGains) -> PIDParams:
    """The PID loop's parameters for three joints from ``gains``."""
    return PIDParams.create(
        3, gains.pid_kp, gains.pid_ki, gains.pid_kd, gains.torque_limit, gains.pid_integral_limit
    )


class JointServo:
    """Observer and joint loops of the three servoed joints (see the module docstring)."""

    def __init__(self, gains: ServoGains) -> None:
        """Build the loops from ``gains``; the observer starts on the first :meth:`step`."""
        self._observer = VelocityObserver(
            ObserverParams.create(gains.observer_inertia, gains.observer_bandwidth)
        )
        self._tau_prev = np.zeros(3)
        self._pid = PIDController(_pid_params(gains))
        self.gains = gains
        self.set_gains(gains)

    def set_gains(self, gains: ServoGains) -> None:
        """Replace the loop gains and limits; the observer state and PID integral are kept.

        A change of the observer inertia or bandwidth rebuilds the observer, restarting
        it from the current estimate.
        """
        old = self.gains
        self._pd = PDController(PDParams.create(3, gains.pd_kp, gains.pd_kd, gains.torque_limit))
        integral = self._pid.integral_torque.copy()
        self._pid = PIDController(_pid_params(gains))
        self._pid.reset(np.clip(integral, -gains.pid_integral_limit, gains.pid_integral_limit))
        if not (
            np.array_equal(old.observer_inertia, gains.observer_inertia)
            and np.array_equal(old.observer_bandwidth, gains.observer_bandwidth)
        ):
            q, w, d = self._observer.q_hat, self._observer.omega_hat, self._observer.disturbance
            self._observer = VelocityObserver(
                ObserverParams.create(gains.observer_inertia, gains.observer_bandwidth)
            )
            if q is not None and w is not None:
                self._observer.reset(q, w, d)
        self.gains = gains

    @property
    def omega(self) -> FloatArray:
        """The latest observed joint velocities ω̂ (rad/s); zeros before the first step."""
        w = self._observer.omega_hat
        return np.zeros(3) if w is None else w

    @property
    def previous_torque(self) -> FloatArray:
        """The torque commanded at the previous tick (N·m), fed to the observer."""
        return self._tau_prev.copy()

    def observe(self, dt: float, q: ArrayLike) -> FloatArray:
        """Run the observer on encoder angles ``q`` (rad) over ``dt`` (s); returns ω̂ (rad/s)."""
        _, w = self._observer.step(dt, q, self._tau_prev)
        return w

    def hold_zero(self) -> None:
        """Record that zero torque was commanded this tick (a fault tick); clears the PID."""
        self._tau_prev = np.zeros(3)
        self._pid.reset()

    def control(
        self,
        dt: float,
        q: ArrayLike,
        omega: ArrayLike,
        modes: Sequence[int],
        q_des: ArrayLike,
        qd_des: ArrayLike,
        tau_ff: ArrayLike,
        kv: ArrayLike = (0.0, 0.0, 0.0),
    ) -> ServoOutput:
        """Torques (N·m) for angles ``q`` (rad) and velocities ``omega`` (rad/s) this tick.

        ``modes``: a :class:`ServoMode` per joint; ``q_des`` rad, ``qd_des`` rad/s,
        ``tau_ff`` N·m and the velocity-loop gain ``kv`` (N·m·s/rad, ``VELOCITY`` joints)
        are the command's; ``dt`` (s) is the servo period.
        """
        m = [ServoMode(int(x)) for x in modes]
        if len(m) != 3:
            raise ServoError(f"modes must name 3 joints, got {len(m)}")
        qd = np.asarray(qd_des, dtype=np.float64)
        ff = np.asarray(tau_ff, dtype=np.float64)
        lim = self.gains.torque_limit
        tau = np.zeros(3)
        sat = np.zeros(3, dtype=bool)
        is_pid = np.array([x == ServoMode.PID for x in m])
        if ServoMode.PD in m:
            t = self._pd.step(dt, q, omega, q_des, qd, ff)
            sel = np.array([x == ServoMode.PD for x in m])
            tau[sel], sat[sel] = t[sel], self._pd.saturated[sel]
        if is_pid.any():
            t = self._pid.step(dt, q, omega, q_des, qd, ff)
            tau[is_pid], sat[is_pid] = t[is_pid], self._pid.saturated[is_pid]
        if not is_pid.all():
            integral = self._pid.integral_torque.copy()
            integral[~is_pid] = 0.0
            self._pid.integral_torque = integral
        if ServoMode.VELOCITY in m:
            gain = _vec3(kv, "kv")
            t, s = saturate(gain * (qd - np.asarray(omega, dtype=np.float64)) + ff, lim)
            sel = np.array([x == ServoMode.VELOCITY for x in m])
            tau[sel], sat[sel] = t[sel], s[sel]
        sel = np.array([x == ServoMode.TORQUE for x in m])
        if sel.any():
            tau[sel] = np.clip(ff[sel], -lim[sel], lim[sel])
            sat[sel] = np.abs(ff[sel]) > lim[sel]
        self._tau_prev = tau.copy()
        return ServoOutput(
            tau=tau,
            omega=np.asarray(omega, dtype=np.float64).copy(),
            saturated=(bool(sat[0]), bool(sat[1]), bool(sat[2])),
        )
