"""Joint velocity estimation from quantized encoder angles and the commanded torque.

The servo board of the thesis "estimates joint velocities using an observer"
(section 4.3) without giving its form. The choice made here is a discrete
Luenberger observer per joint on the rigid-joint model

    I q̈ = τ + d,        ḋ = 0

with state (q, ω, d): the joint angle (rad), velocity (rad/s) and a lumped
disturbance torque d (N·m) that absorbs friction, gravity-free load torques
and inertia error. The model is discretised exactly for a torque held
constant over the servo period (zero-order hold), and the observer is run as
a predictor–corrector ("current") estimator:

    x⁻_k = Φ x̂_{k−1} + Γ τ_{k−1}
    x̂_k  = x⁻_k + L (q_k − C x⁻_k)

so the estimation error evolves as e_k = (I − L C) Φ e_{k−1}. L places all
eigenvalues of (I − L C) Φ at z = exp(−ω_o T) (Ackermann's formula on the
pair (Φ, CΦ)), ω_o being the observer bandwidth in rad/s. A triple real pole
gives a well-damped, overshoot-free error response; ω_o trades quantization
noise (lower ω_o) against tracking of unmodelled torques (higher ω_o). With the
disturbance state the velocity estimate is unbiased for any constant
unmodelled torque; without it (``estimate_disturbance=False``, a two-state
observer with a double pole) it is unbiased only when the inertia is exact and
there is no disturbance. A steady-state Kalman filter would give the same
structure with L from the noise covariances; pole placement is used because
its single parameter, ω_o, is easy to reason about.

:class:`FiniteDifferenceVelocity` is the plain backward difference
(q_k − q_{k−1})/T for comparison, and :func:`quantize_encoder` models an
incremental encoder.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fg_nodes.core.checks import as_vector

FloatArray = NDArray[np.float64]

__all__ = [
    "FiniteDifferenceVelocity",
    "ObserverError",
    "ObserverParams",
    "VelocityObserver",
    "quantize_encoder",
]


class ObserverError(ValueError):
    """An observer parameter or input is malformed (shape, sign, non-finite)."""


def _vec(value: ArrayLike, n: int | None, name: str, *, positive: bool = False) -> FloatArray:
    """``value`` as a finite float vector of length ``n`` (scalars broadcast); ObserverError."""
    return as_vector(value, n, name, ObserverError, positive=positive)


def _check_dt(dt: float) -> float:
    """Validate a sample period ``dt`` in seconds."""
    dt = float(dt)
    if not np.isfinite(dt) or dt <= 0.0:
        raise ObserverError(f"dt must be a positive finite time in seconds, got {dt}")
    return dt


def quantize_encoder(q: ArrayLike, counts_per_rev: int) -> FloatArray:
    """Return the angle (rad) an incremental encoder with ``counts_per_rev`` counts reports.

    The count is the floor of q / (2π / counts_per_rev), as an edge counter gives.
    """
    if int(counts_per_rev) <= 0:
        raise ObserverError(f"counts_per_rev must be a positive integer, got {counts_per_rev}")
    step = 2.0 * np.pi / int(counts_per_rev)
    return np.asarray(np.floor(np.asarray(q, dtype=np.float64) / step) * step, dtype=np.float64)


@dataclass(frozen=True)
class ObserverParams:
    """Per-joint observer parameters.

    inertia: model inertia I per joint (kg·m²; kg for a prismatic joint);
    bandwidth: observer bandwidth ω_o per joint (rad/s), the error poles sit at
    z = exp(−ω_o T); estimate_disturbance: include the constant disturbance
    torque state d (N·m).
    """

    inertia: FloatArray
    bandwidth: FloatArray
    estimate_disturbance: bool = True

    @classmethod
    def create(
        cls,
        inertia: ArrayLike,
        bandwidth: ArrayLike,
        n: int | None = None,
        estimate_disturbance: bool = True,
    ) -> ObserverParams:
        """Build validated parameters; ``n`` defaults to the length of ``inertia``."""
        inertia_v = _vec(inertia, n, "inertia", positive=True)
        nj = int(inertia_v.shape[0])
        bw = _vec(bandwidth, nj, "bandwidth", positive=True)
        inertia_v.setflags(write=False)
        bw.setflags(write=False)
        return cls(inertia=inertia_v, bandwidth=bw, estimate_disturbance=bool(estimate_disturbance))

    @property
    def n(self) -> int:
        """Number of joints."""
        return int(self.inertia.shape[0])

    @property
    def order(self) -> int:
        """Observer states per joint: 3 with the disturbance state, else 2."""
        return 3 if self.estimate_disturbance else 2


def _model(inertia: float, dt: float, order: int) -> tuple[FloatArray, FloatArray]:
    """Exact ZOH discretisation (Φ, Γ) of I q̈ = τ (+ d) for one joint."""
    a = dt * dt / (2.0 * inertia)
    b = dt / inertia
    if order == 3:
        Phi = np.array([[1.0, dt, a], [0.0, 1.0, b], [0.0, 0.0, 1.0]])
        Gam = np.array([a, b, 0.0])
    else:
        Phi = np.array([[1.0, dt], [0.0, 1.0]])
        Gam = np.array([a, b])
    return Phi, Gam


def _ackermann_current(Phi: FloatArray, z_pole: float) -> FloatArray:
    """Gain L putting all eigenvalues of (I − L C) Φ at ``z_pole`` (C = [1, 0, ...])."""
    s = Phi.shape[0]
    C = np.zeros(s)
    C[0] = 1.0
    rows = []
    P = Phi.copy()
    for _ in range(s):
        rows.append(C @ P)
        P = P @ Phi
    O = np.array(rows)
    # desired characteristic polynomial (z − z_pole)^s evaluated at Φ
    alpha = np.eye(s)
    for _ in range(s):
        alpha = alpha @ (Phi - z_pole * np.eye(s))
    e_last = np.zeros(s)
    e_last[-1] = 1.0
    try:
        return np.asarray(alpha @ np.linalg.solve(O, e_last), dtype=np.float64)
    except np.linalg.LinAlgError as exc:
        raise ObserverError("observer model is not observable at this dt") from exc


class VelocityObserver:
    """Luenberger velocity observer for ``n`` joints (see the module docstring).

    ``step(dt, q_measured, tau)`` takes the encoder angles q_k (rad) read at
    tick k and the torque τ_{k−1} (N·m) that was applied during the period that
    just ended, and returns (q̂_k, ω̂_k) in rad and rad/s.
    """

    def __init__(self, params: ObserverParams) -> None:
        """Wrap observer ``params``; the state is set on the first step or by :meth:`reset`."""
        self.params = params
        self.n = params.n
        self._dt: float | None = None
        self._Phi = np.zeros((self.n, params.order, params.order))
        self._Gam = np.zeros((self.n, params.order))
        self._L = np.zeros((self.n, params.order))
        self._x: FloatArray | None = None

    def reset(
        self,
        q: ArrayLike,
        omega: ArrayLike | None = None,
        disturbance: ArrayLike | None = None,
    ) -> None:
        """Set the estimate: angles ``q`` (rad), velocities (rad/s), disturbance torques (N·m)."""
        x = np.zeros((self.n, self.params.order))
        x[:, 0] = _vec(q, self.n, "q")
        if omega is not None:
            x[:, 1] = _vec(omega, self.n, "omega")
        if disturbance is not None:
            if not self.params.estimate_disturbance:
                raise ObserverError("disturbance given but estimate_disturbance is False")
            x[:, 2] = _vec(disturbance, self.n, "disturbance")
        self._x = x

    def _design(self, dt: float) -> None:
        """(Re)compute the per-joint model and gains for sample period ``dt`` (s)."""
        if self._dt is not None and abs(self._dt - dt) <= 1e-12 * dt:
            return
        p = self.params
        for j in range(self.n):
            Phi, Gam = _model(float(p.inertia[j]), dt, p.order)
            self._Phi[j], self._Gam[j] = Phi, Gam
            self._L[j] = _ackermann_current(Phi, float(np.exp(-p.bandwidth[j] * dt)))
        self._dt = dt

    def gain(self, dt: float) -> FloatArray:
        """Observer gains L (n, order) for sample period ``dt`` (s)."""
        self._design(_check_dt(dt))
        return self._L.copy()

    def error_dynamics(self, dt: float) -> FloatArray:
        """Error transition matrices (I − L C) Φ, shape (n, order, order), for ``dt`` (s)."""
        self._design(_check_dt(dt))
        s = self.params.order
        C = np.zeros(s)
        C[0] = 1.0
        return np.stack(
            [(np.eye(s) - np.outer(self._L[j], C)) @ self._Phi[j] for j in range(self.n)]
        )

    @property
    def q_hat(self) -> FloatArray | None:
        """Estimated joint angles (rad), or None before initialisation."""
        return None if self._x is None else self._x[:, 0].copy()

    @property
    def omega_hat(self) -> FloatArray | None:
        """Estimated joint velocities (rad/s), or None before initialisation."""
        return None if self._x is None else self._x[:, 1].copy()

    @property
    def disturbance(self) -> FloatArray:
        """Estimated disturbance torques (N·m); zeros without the disturbance state."""
        if self._x is None or not self.params.estimate_disturbance:
            return np.zeros(self.n)
        return self._x[:, 2].copy()

    def step(
        self, dt: float, q_measured: ArrayLike, tau: ArrayLike
    ) -> tuple[FloatArray, FloatArray]:
        """Advance one sample period ``dt`` (s); return (q̂, ω̂) in rad, rad/s.

        q_measured: encoder angles (rad) at this tick; tau: torque (N·m) applied
        over the period that just ended. The first call without :meth:`reset`
        starts the estimate at the measured angle, at rest.
        """
        dt = _check_dt(dt)
        y = _vec(q_measured, self.n, "q_measured")
        u = _vec(tau, self.n, "tau")
        if self._x is None:
            self.reset(y)
            assert self._x is not None
            return self._x[:, 0].copy(), self._x[:, 1].copy()
        self._design(dt)
        x_pred = np.einsum("jab,jb->ja", self._Phi, self._x) + self._Gam * u[:, None]
        innov = y - x_pred[:, 0]
        self._x = x_pred + self._L * innov[:, None]
        return self._x[:, 0].copy(), self._x[:, 1].copy()


class FiniteDifferenceVelocity:
    """Backward-difference velocity (q_k − q_{k−1}) / T, for comparison with the observer."""

    def __init__(self, n: int) -> None:
        """Prepare for ``n`` joints."""
        if int(n) <= 0:
            raise ObserverError(f"n must be a positive number of joints, got {n}")
        self.n = int(n)
        self._q: FloatArray | None = None

    def reset(self, q: ArrayLike | None = None) -> None:
        """Forget the previous sample, or set it to ``q`` (rad)."""
        self._q = None if q is None else _vec(q, self.n, "q")

    def step(self, dt: float, q_measured: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Return (q, ω) in rad, rad/s; ω is zero on the first sample."""
        dt = _check_dt(dt)
        y = _vec(q_measured, self.n, "q_measured")
        w = np.zeros(self.n) if self._q is None else (y - self._q) / dt
        self._q = y
        return y.copy(), w
