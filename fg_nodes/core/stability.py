"""Force-feedback stability limits of accommodation and NAC gain sets (thesis §3.2–3.3).

Accommodation control (eq. 11, 24) commands τ_m = G_v (J⁻¹ (v0 + A f_e) − ω). With
the joint torques τ_e = Jᵀ f_e equivalent to the endpoint wrench, the only term
that feeds force back is (eq. 25–28)

    τ_fb = G_v G_A τ_e,   G_A = J⁻¹ A J⁻ᵀ,   G_τ = G_v G_A   (dimensionless).

G_v ω only damps and the feed-forward G_v J⁻¹ v0 does not affect stability. The
product G_τ – not G_v or G_A separately – is bounded by the maximum stable
torque-feedback gain found empirically (Table I: products ≈ 2.5 chatter and
≈ 1.25 are stable, whatever the split). Under NAC the explicit force path is
τ_imp = Jᵀ B_des A f_e, i.e. G_τ = Jᵀ B_des A J⁻ᵀ = (Jᵀ B_des J) G_A: the desired
damping B_des, mapped to joint space, takes the place of G_v (in the joint-space
form of eq. 68, τ_imp = B_des,j (J⁻¹ v_cmd − ω), simply G_τ = B_des,j G_A).

Checks provided:

* diagonal limit (eq. 29): 0 < G_τ,ii < G_τ,max,i — necessary; sufficient only
  when G_τ is diagonal;
* the rotated 2×2 case (eq. 37–39): a diagonal gain diag(K1, K2) seen in axes
  rotated by ψ becomes R(ψ) diag(K1, K2) R(ψ)ᵀ with off-diagonal terms. Its
  diagonal entries must be positive and below K1,max and K2,max, and the
  principal gains K1, K2 (eigenvalues along the principal axes) must *both* be
  below *either* limit, i.e. below min(K1,max, K2,max). For a non-symmetric block
  the principal gains are taken from its symmetric part (the part that does
  work) and its determinant must be positive (eq. 47, necessary);
* passivity of an n×n admittance over frequency (eq. 47–50): with inputs
  u = a + j b the real power Re(uᴴ Y(jω) u) must be ≥ 0 for all real a, b, which
  holds iff the Hermitian part (Y + Yᴴ)/2 is positive semidefinite at every ω.
  Evaluated on a log-spaced grid; the worst frequency and margin are reported;
* NAC's designed admittance (``nac_admittance: designed``, v_cmd = v0 + (A − LP[B_des⁻¹]) f_e):
  its torque feedback as a function of frequency (:func:`nac_torque_feedback`) and the
  product that must stay below the limit (:func:`designed_nac_gain`, derivation there
  and in ``docs/stability.md``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "BlockCheck",
    "DriveModel",
    "LimitCheck",
    "PassivityCheck",
    "StabilityError",
    "StabilityReport",
    "check_diagonal_limits",
    "check_passivity",
    "check_rotated_block",
    "compensation_response",
    "designed_nac_gain",
    "nac_torque_feedback",
    "principal_gains",
    "rotated_gain",
    "stability_report",
    "torque_feedback_gain",
    "transformed_accommodation",
]

Controller = Literal["accommodation", "nac"]


class StabilityError(ValueError):
    """Bad input to the stability analysis (shapes, singular Jacobian, bad gains)."""


def _mat(M: ArrayLike, shape: tuple[int, int], what: str) -> NDArray[np.float64]:
    try:
        arr = np.asarray(M, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise StabilityError(f"{what} must be numeric, got {M!r}") from exc
    if arr.size == shape[0] * shape[1] and arr.ndim == 1:
        arr = arr.reshape(shape)
    if arr.shape != shape:
        raise StabilityError(f"{what} must be {shape[0]}×{shape[1]}, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise StabilityError(f"{what} must be finite")
    return arr


def _gain_matrix(g: float | ArrayLike, n: int, what: str) -> NDArray[np.float64]:
    arr = np.asarray(g, dtype=np.float64)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.ndim == 1 and arr.shape == (n,):
        if not np.all(np.isfinite(arr)) or np.any(arr <= 0):
            raise StabilityError(f"{what} must be positive and finite, got {arr.tolist()}")
        return np.diag(arr)
    if arr.shape == (n, n) and np.all(np.isfinite(arr)):
        return arr
    raise StabilityError(f"{what} must be a scalar, {n} diagonal values or {n}×{n}, got {g!r}")


def transformed_accommodation(A: ArrayLike, J: ArrayLike) -> NDArray[np.float64]:
    """G_A = J⁻¹ A J⁻ᵀ: joint velocity (rad/s) per joint torque (N·m) equivalent to f_e.

    Args:
        A: 3×3 accommodation matrix in SI (twist per wrench).
        J: 3×3 planar Jacobian d(x, y, θz)/d(q1, q2, q4) at the configuration.

    Raises:
        StabilityError: on bad shapes or a singular Jacobian.
    """
    Aa = _mat(A, (3, 3), "accommodation matrix A")
    Jj = _mat(J, (3, 3), "Jacobian J")
    if abs(np.linalg.det(Jj)) < 1e-12 * max(1.0, float(np.max(np.abs(Jj)))) ** 3:
        raise StabilityError(
            f"Jacobian is singular at this configuration (det J = {np.linalg.det(Jj):.3g})"
        )
    Jinv = np.linalg.inv(Jj)
    return Jinv @ Aa @ Jinv.T


def torque_feedback_gain(
    A: ArrayLike,
    J: ArrayLike,
    controller: str = "accommodation",
    *,
    g_v: float | ArrayLike | None = None,
    b_des: float | ArrayLike | None = None,
    nac_space: str = "cartesian",
) -> NDArray[np.float64]:
    """Dimensionless torque-feedback gain G_τ (τ_fb = G_τ τ_e).

    Args:
        A: accommodation matrix in SI (3×3).
        J: planar Jacobian (3×3).
        controller: "accommodation" (G_τ = G_v G_A) or "nac" (G_τ = Jᵀ B_des A J⁻ᵀ).
        g_v: velocity gain, N·m·s/rad (scalar, 3 diagonal values or 3×3); accommodation.
        b_des: NAC desired damping, scalar, 3 values or 3×3: Cartesian (N·s/m, N·m·s/rad)
            for ``nac_space="cartesian"`` (eq. 60–61, G_τ = Jᵀ B_des A J⁻ᵀ), per joint
            (N·m·s/rad) for ``nac_space="joint"`` (eq. 68, G_τ = B_des G_A).
        nac_space: "cartesian" or "joint", the NAC form.

    NAC's inner loop also feeds force through ω̇_des = H⁻¹(τ_imp + Jᵀ f_e): after one
    servo period T it adds K_v T H⁻¹ per unit τ_e. That model-based path is what
    makes NAC follow its ideal admittance and is not part of the thesis' limit, so
    it is not included here.
    """
    GA = transformed_accommodation(A, J)
    if controller == "accommodation":
        if g_v is None:
            raise StabilityError("accommodation control needs the velocity gain g_v")
        return _gain_matrix(g_v, 3, "g_v") @ GA
    if controller == "nac":
        if b_des is None:
            raise StabilityError("natural admittance control needs the desired damping b_des")
        B = _gain_matrix(b_des, 3, "b_des")
        if nac_space == "joint":
            return B @ GA
        if nac_space != "cartesian":
            raise StabilityError(f"nac_space must be 'cartesian' or 'joint', got {nac_space!r}")
        Jj = _mat(J, (3, 3), "Jacobian J")
        return (Jj.T @ B @ Jj) @ GA
    raise StabilityError(f"controller must be 'accommodation' or 'nac', got {controller!r}")


# ----------------------------------------------------------------------------- designed NAC


def compensation_response(
    omega: float, compensation_time_constant: float, period: float
) -> complex:
    """L(e^{jωT}): the designed law's low-pass on its B_des⁻¹ f_e compensation, at ω rad/s.

    ``fg_nodes.core.control.NACController`` updates c_k = c_{k−1} + κ (r_k − c_{k−1}),
    κ = T/(τ_c + T), once per servo period T (s), so L(z) = κ / (1 − (1 − κ) z⁻¹);
    τ_c = 0 (s) is no filter, L = 1. Dimensionless.

    Raises:
        StabilityError: for a negative time constant, a non-positive period or ω < 0.
    """
    tau_c, T, w = float(compensation_time_constant), float(period), float(omega)
    if not (math.isfinite(tau_c) and tau_c >= 0.0):
        raise StabilityError(f"compensation_time_constant must be >= 0 s, got {tau_c!r}")
    if not (math.isfinite(T) and T > 0.0):
        raise StabilityError(f"servo period must be positive (s), got {period!r}")
    if not (math.isfinite(w) and w >= 0.0):
        raise StabilityError(f"frequency must be >= 0 rad/s, got {omega!r}")
    if tau_c == 0.0:
        return 1.0 + 0.0j
    k = T / (tau_c + T)
    return complex(k / (1.0 - (1.0 - k) * np.exp(-1j * w * T)))


def _per_joint(
    value: float | ArrayLike, what: str, *, allow_zero: bool = False
) -> NDArray[np.float64]:
    arr = np.asarray(value, dtype=np.float64).reshape(-1)
    if arr.size == 1:
        arr = np.full(3, float(arr[0]))
    ok = np.all(arr >= 0.0) if allow_zero else np.all(arr > 0.0)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)) or not ok:
        sign = "non-negative" if allow_zero else "positive"
        raise StabilityError(f"{what} must be one {sign} number or 3 of them, got {value!r}")
    return arr


def nac_torque_feedback(
    A: ArrayLike,
    J: ArrayLike,
    H: ArrayLike,
    b_des: float | ArrayLike,
    k_v: float | ArrayLike,
    omega: float,
    *,
    nac_space: str = "cartesian",
    admittance: str = "designed",
    compensation_time_constant: float = 0.0,
    period: float = 1e-3,
) -> NDArray[np.complex128]:
    """Motor torque per unit τ_e = Jᵀ f_e of the NAC law at ω rad/s (complex, dimensionless).

    The law of ``NACController.step`` with its inputs ω (the joint velocity) held at 0
    is linear in τ_e; per servo period T, with z = e^{jωT}:

        τ_imp = (G_add − L(z) I) τ_e            G_add = Jᵀ B_des A J⁻ᵀ (Cartesian, eq. 60–61)
                                                       = B_des,j J⁻¹ A J⁻ᵀ (joint form, eq. 68)
        ω̇_des = H⁻¹ (τ_imp + τ_e),  ω_des = T/(1 − z⁻¹) ω̇_des      (eq. 64–65)
        τ_m = τ_imp + K_v ω_des                                        (eq. 66)

    so  C_f(z) = (G_add − L I) + K_v T/(1 − z⁻¹) H⁻¹ (G_add + (1 − L) I).

    The compensation −L τ_e is exact: Jᵀ B_des L(B_des⁻¹ f_e) = L Jᵀ f_e (the joint form
    alike). ``admittance="additive"`` is L = 0 (the thesis' law); ``"designed"`` uses
    :func:`compensation_response` (L = 1 when unfiltered). Limits: far above 1/τ_c the
    compensation is gone and C_f → G_add + K_v H⁻¹/(jω) (G_add + I), the additive
    law's; below 1/τ_c (or τ_c = 0) C_f → G_add − I + K_v H⁻¹/(jω) G_add.

    Args:
        A: accommodation matrix, SI (3×3 or 9 values).
        J: planar Jacobian (3×3).
        H: joint-space inertia the controller uses, kg·m² (3×3).
        b_des: desired damping (N·s/m, N·m·s/rad per Cartesian axis, or N·m·s/rad per joint).
        k_v: inner velocity gain per joint, N·m·s/rad.
        omega: frequency, rad/s (> 0).
        nac_space: "cartesian" or "joint".
        admittance: "additive" or "designed".
        compensation_time_constant: τ_c, s.
        period: servo period T, s.
    """
    Aa = _mat(A, (3, 3), "accommodation matrix A")
    Jj = _mat(J, (3, 3), "Jacobian J")
    Hm = _mat(H, (3, 3), "inertia H")
    K = np.diag(_per_joint(k_v, "k_v", allow_zero=True))
    if admittance not in ("additive", "designed"):
        raise StabilityError(f"admittance must be 'additive' or 'designed', got {admittance!r}")
    w = float(omega)
    if not (math.isfinite(w) and w > 0.0):
        raise StabilityError(f"frequency must be positive (rad/s), got {omega!r}")
    L = (
        compensation_response(w, compensation_time_constant, period)
        if admittance == "designed"
        else 0.0j
    )
    G = torque_feedback_gain(Aa, Jj, "nac", b_des=b_des, nac_space=nac_space)
    T = float(period)
    integ = T / (1.0 - np.exp(-1j * w * T))
    eye = np.eye(3)
    try:
        Hinv = np.linalg.inv(Hm)
    except np.linalg.LinAlgError as exc:
        raise StabilityError("inertia H is singular") from exc
    return np.asarray((G - L * eye) + integ * (K @ Hinv @ (G + (1.0 - L) * eye)), np.complex128)


@dataclass(frozen=True)
class DriveModel:
    """The two-inertia drive of each joint (q1, q2, q4), as in ``docs/plant.md``.

    Attributes:
        stiffness: k_d, motor-to-link coupling stiffness, N·m/rad.
        damping: b_d, coupling damping, N·m·s/rad.
        motor_inertia: J_m, kg·m² (link-side units).
    """

    stiffness: tuple[float, float, float]
    damping: tuple[float, float, float]
    motor_inertia: tuple[float, float, float]

    def __post_init__(self) -> None:
        for name in ("stiffness", "motor_inertia"):
            _per_joint(getattr(self, name), f"drive {name}")
        _per_joint(self.damping, "drive damping", allow_zero=True)

    @property
    def pinned_frequency(self) -> NDArray[np.float64]:
        """√(k_d/J_m): the motor on its drive with the link held by a stiff contact, rad/s."""
        return np.sqrt(np.asarray(self.stiffness) / np.asarray(self.motor_inertia))

    @property
    def time_constant(self) -> NDArray[np.float64]:
        """b_d/k_d, the coupling's damping time constant, s."""
        return np.asarray(self.damping) / np.asarray(self.stiffness)

    @classmethod
    def from_plant_params(cls, params: Any, arm: Any) -> DriveModel:
        """The drives of a plant of ``PlantParams`` ``params`` on robot model ``arm``.

        J_m,i = drive_inertia_ratio · H_ii(q_ref) from the robot model, as the plant builds it.
        """
        p = params
        Jm = p.drive_inertia_ratio * np.diag(arm.inertia(p.drive_reference_configuration))
        as3 = lambda v: (float(v[0]), float(v[1]), float(v[2]))  # noqa: E731
        return cls(as3(p.drive_stiffness), as3(p.drive_damping), as3(Jm))


def designed_nac_gain(
    A: ArrayLike,
    J: ArrayLike,
    b_des: float | ArrayLike,
    *,
    nac_space: str = "cartesian",
    compensation_time_constant: float = 0.0,
    period: float = 1e-3,
    mode_frequency: float | ArrayLike | None = None,
    k_v: float | ArrayLike | None = None,
    H: ArrayLike | None = None,
    drive: DriveModel | None = None,
) -> NDArray[np.float64]:
    """The designed law's torque-feedback product P (dimensionless, joints q1, q2, q4).

    Derivation (the thesis' eq. 26–28 for v_cmd = v0 + (A − L[B_des⁻¹]) f_e): the
    force-fed part of the motor torque per unit τ_e is C_f of :func:`nac_torque_feedback`,

        C_f = (G_add − L I) + K_v H⁻¹/(jω) (G_add + (1 − L) I),   G_add = Jᵀ B_des A J⁻ᵀ.

    Contact chatter on the two-inertia drive is the motor working against its own
    drive spring while the contact holds the link (``docs/plant.md``): the explicit
    torque feedback that matters is the in-phase part at that mode,
    ω_p = √(k_d/J_m) (55.6 rad/s on joint 1 of the plant). The compensation enters
    as −Re L(e^{jω_p T}), so

        P = G_add − ℓ I,   ℓ = Re L(e^{jω_p T}) ∈ (0, 1]

    * high frequency, τ_c ω_p ≫ 1 (the filtered law): ℓ → 0, P → G_add, the additive
      law's product — the low-pass passes nothing of the −Jᵀ f_e compensation there;
    * quasi-static, τ_c ω_p ≪ 1 or τ_c = 0: ℓ → 1, P → G_add − I = Jᵀ B_des (A − B_des⁻¹) J⁻ᵀ:
      the unfiltered law cancels the sensed contact torque and gains exactly 1 of margin.

    Measured on the plant (``tests/core/test_stability_designed_onset.py``): the chatter
    onset in G_add of the designed law lies above the additive law's by ℓ within
    0.08 for τ_c = 0, 0.005, 0.02, 0.1 s and k_v = 0, 126, 500 N·m·s/rad (joint 1).

    Inner-loop correction (only when ``drive``, ``k_v`` and ``H`` are all given): the
    model path K_v H⁻¹/(jω) (G_add + (1 − L) I) is in quadrature with τ_e, but with the
    link held by the contact τ_e is the drive's coupling torque (k_d + jω b_d)(θ_m − q),
    and the path's torque per unit of the elastic part k_d (θ_m − q) has the in-phase
    part X (G_add + (1 − L) I) with X = diag(b_d/k_d) K_v H⁻¹ at every frequency (the
    damper's share of the coupling torque, integrated by the model and multiplied by
    K_v). Counting it with the direct path gives

        P = (I + X)(G_add − ℓ I) + X.

    Measured on joint 1 (b_d/k_d = 0.006 s): onset 1.94 at k_v = 0, 1.85 / 1.47 / 0.75
    at k_v = 30 / 126 / 500 N·m·s/rad, predicted 1.82 / 1.50 / 0.74. On joint 4
    (k_v = 6, H₄₄ = 0.0094 kg·m², X = 3.2) it over-predicts: measured onset 0.67
    against 0.2 predicted from that joint's k_v = 0 onset (≈ 4), i.e. conservative. The
    thesis' limit excludes this model path (see :func:`torque_feedback_gain`), so it is
    off by default.

    Args:
        A, J, b_des, nac_space: as :func:`torque_feedback_gain`.
        compensation_time_constant: τ_c, s (0 = unfiltered).
        period: servo period T, s.
        mode_frequency: ω_p per joint or one value, rad/s; default ``drive``'s
            pinned frequency (one of the two is needed).
        k_v: inner velocity gain per joint, N·m·s/rad (correction only).
        H: joint-space inertia the controller uses, kg·m² (correction only).
        drive: drive model; with k_v and H it switches the inner-loop correction on.
    """
    Aa = _mat(A, (3, 3), "accommodation matrix A")
    Jj = _mat(J, (3, 3), "Jacobian J")
    G = torque_feedback_gain(Aa, Jj, "nac", b_des=b_des, nac_space=nac_space)
    if mode_frequency is None:
        if drive is None:
            raise StabilityError(
                "the designed law's check needs the drives' pinned-mode frequency:"
                " give mode_frequency or drive (fg_nodes.loaders.plant_drive())"
            )
        wp = drive.pinned_frequency
    else:
        wp = _per_joint(mode_frequency, "mode_frequency")
    ell = np.array(
        [compensation_response(float(w), compensation_time_constant, period).real for w in wp]
    )
    P = G - np.diag(ell)
    if drive is not None and k_v is not None and H is not None:
        Hm = _mat(H, (3, 3), "inertia H")
        K = np.diag(_per_joint(k_v, "k_v", allow_zero=True))
        try:
            X = np.diag(drive.time_constant) @ K @ np.linalg.inv(Hm)
        except np.linalg.LinAlgError as exc:
            raise StabilityError("inertia H is singular") from exc
        P = (np.eye(3) + X) @ P + X
    return np.asarray(P, dtype=np.float64)


@dataclass(frozen=True)
class LimitCheck:
    """One inequality: ``lower < value < limit``.

    Attributes:
        name: what is limited (e.g. "G_tau[1,1]").
        value: the quantity (dimensionless gain unless stated).
        limit: the upper bound (inf if none).
        lower: the lower bound (value must exceed it).
        margin: distance to the nearest bound (positive = inside), same units as value.
        passed: True iff lower < value < limit.
    """

    name: str
    value: float
    limit: float
    lower: float = 0.0
    margin: float = field(init=False)
    passed: bool = field(init=False)

    def __post_init__(self) -> None:
        m = min(self.limit - self.value, self.value - self.lower)
        object.__setattr__(self, "margin", float(m))
        object.__setattr__(self, "passed", bool(self.lower < self.value < self.limit))


def _limits(max_gain: ArrayLike, n: int) -> NDArray[np.float64]:
    arr = np.asarray(max_gain, dtype=np.float64).reshape(-1)
    if arr.size == 1:
        arr = np.full(n, float(arr[0]))
    if arr.shape != (n,) or not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise StabilityError(
            f"maximum stable gain must be one positive number or {n} of them, got {max_gain!r}"
        )
    return arr


def check_diagonal_limits(
    G_tau: ArrayLike,
    max_gain: ArrayLike,
    labels: Sequence[str] | None = None,
) -> list[LimitCheck]:
    """Diagonal-limit check (eq. 29): 0 < G_τ,ii < max_gain_i for every joint i."""
    G = np.asarray(G_tau, dtype=np.float64)
    if G.ndim != 2 or G.shape[0] != G.shape[1]:
        raise StabilityError(f"G_tau must be square, got shape {G.shape}")
    n = G.shape[0]
    lim = _limits(max_gain, n)
    names = labels or [f"G_tau[{i + 1},{i + 1}]" for i in range(n)]
    return [LimitCheck(names[i], float(G[i, i]), float(lim[i])) for i in range(n)]


def rotated_gain(k1: float, k2: float, psi: float) -> NDArray[np.float64]:
    """R(ψ) diag(K1, K2) R(ψ)ᵀ: principal gains K1, K2 seen in axes rotated by ψ rad (eq. 38)."""
    c, s = math.cos(psi), math.sin(psi)
    R = np.array([[c, -s], [s, c]])
    return R @ np.diag([k1, k2]) @ R.T


def principal_gains(block: ArrayLike) -> tuple[NDArray[np.float64], float]:
    """Principal gains (ascending) and principal angle ψ (rad) of a 2×2 gain block.

    Uses the symmetric part; for block = rotated_gain(K1, K2, ψ) with K1 ≥ K2 it
    returns ([K2, K1], ψ) with ψ wrapped to (−π/2, π/2] as the axis of K1.
    """
    B = _mat(block, (2, 2), "gain block")
    S = 0.5 * (B + B.T)
    vals, vecs = np.linalg.eigh(S)
    v = vecs[:, 1]
    psi = math.atan2(v[1], v[0])
    if psi <= -math.pi / 2:
        psi += math.pi
    elif psi > math.pi / 2:
        psi -= math.pi
    return vals, psi


@dataclass(frozen=True)
class BlockCheck:
    """The coupled 2×2 check of eq. 37–46.

    Attributes:
        block: the 2×2 torque-feedback block.
        principal: principal gains (ascending) of its symmetric part.
        angle: principal angle ψ of the larger gain, rad.
        checks: diagonal elements vs their own limits, principal gains vs min limit,
            determinant > 0.
    """

    block: NDArray[np.float64]
    principal: NDArray[np.float64]
    angle: float
    checks: tuple[LimitCheck, ...]

    @property
    def passed(self) -> bool:
        """True iff every check of the block passes."""
        return all(c.passed for c in self.checks)


def check_rotated_block(
    block: ArrayLike,
    max_gain: ArrayLike,
    labels: tuple[str, str] = ("1", "2"),
) -> BlockCheck:
    """Check a coupled 2×2 torque-feedback block against K1,max and K2,max (eq. 37–46)."""
    B = _mat(block, (2, 2), "gain block")
    lim = _limits(max_gain, 2)
    vals, psi = principal_gains(B)
    kmin = float(np.min(lim))
    a, b = labels
    checks = [
        LimitCheck(f"G_tau[{a},{a}]", float(B[0, 0]), float(lim[0])),
        LimitCheck(f"G_tau[{b},{b}]", float(B[1, 1]), float(lim[1])),
        LimitCheck(f"principal gain K_min ({a}{b} block)", float(vals[0]), kmin),
        LimitCheck(f"principal gain K_max ({a}{b} block)", float(vals[1]), kmin),
        LimitCheck(f"det G_tau[{a}{b} block]", float(np.linalg.det(B)), math.inf),
    ]
    return BlockCheck(block=B, principal=vals, angle=psi, checks=tuple(checks))


@dataclass(frozen=True)
class PassivityCheck:
    """Passivity of an admittance over a frequency grid (eq. 47–50).

    Attributes:
        omega: the grid, rad/s.
        min_eigenvalues: smallest eigenvalue of (Y + Yᴴ)/2 at each ω (admittance units).
        worst_frequency: ω of the smallest one, rad/s.
        margin: that smallest eigenvalue (negative = the port can deliver power).
        tol: the tolerance used (margin ≥ −tol passes; a lossless mass gives 0).
        passed: True iff margin ≥ −tol.
    """

    omega: NDArray[np.float64]
    min_eigenvalues: NDArray[np.float64]
    worst_frequency: float
    margin: float
    tol: float
    passed: bool


def check_passivity(
    Y: Callable[[float], ArrayLike],
    omega_min: float = 1e-2,
    omega_max: float = 1e4,
    points: int = 400,
    rtol: float = 1e-9,
) -> PassivityCheck:
    """Check Re(uᴴ Y(jω) u) ≥ 0 for all complex u on a log grid of ω.

    Args:
        Y: function of ω (rad/s) returning the n×n complex admittance Y(jω)
            (velocity per force, e.g. m/(N·s)); a scalar is treated as 1×1.
        omega_min, omega_max: grid bounds, rad/s (0 < min < max).
        points: number of grid points (≥ 2).
        rtol: tolerance relative to the largest |Y| seen.
    """
    if not (0 < omega_min < omega_max and math.isfinite(omega_max)) or points < 2:
        raise StabilityError(
            f"frequency grid needs 0 < omega_min < omega_max and ≥ 2 points, got "
            f"({omega_min}, {omega_max}, {points})"
        )
    omega = np.logspace(math.log10(omega_min), math.log10(omega_max), points)
    mins = np.empty(points)
    scale = 0.0
    for k, w in enumerate(omega):
        Yw = np.atleast_2d(np.asarray(Y(float(w)), dtype=np.complex128))
        if Yw.ndim != 2 or Yw.shape[0] != Yw.shape[1]:
            raise StabilityError(f"admittance must be square, got shape {Yw.shape} at ω = {w}")
        if not np.all(np.isfinite(Yw)):
            raise StabilityError(f"admittance is not finite at ω = {w:.6g} rad/s")
        H = 0.5 * (Yw + Yw.conj().T)
        mins[k] = float(np.linalg.eigvalsh(H)[0])
        scale = max(scale, float(np.max(np.abs(Yw))))
    k = int(np.argmin(mins))
    tol = rtol * max(scale, 1e-300)
    return PassivityCheck(
        omega=omega,
        min_eigenvalues=mins,
        worst_frequency=float(omega[k]),
        margin=float(mins[k]),
        tol=tol,
        passed=bool(mins[k] >= -tol),
    )


@dataclass(frozen=True)
class StabilityReport:
    """Every force-feedback limit of one gain set at one configuration.

    Attributes:
        controller: "accommodation" or "nac".
        G_A: J⁻¹ A J⁻ᵀ (rad/(N·m·s)).
        G_tau: torque-feedback gain (dimensionless).
        accommodation_eigenvalues: eigenvalues of A (Re > 0 is necessary, §3.2).
        diagonal: diagonal-limit checks per joint (q1, q2, q4).
        block: coupled check of the joint 1–2 block (eq. 37–46).
        passivity: passivity of a supplied closed-loop admittance model, or None.
        admittance: NAC's "additive" (thesis) or "designed" law; "additive" for
            accommodation. For "designed", G_tau is :func:`designed_nac_gain`'s P and
            the sign conditions are on the realised admittances (``extra``).
        extra: further checks (the designed law's admittance positivity).
        rescale: for reports that are not linear in A, k ↦ whether k·A passes.
    """

    controller: str
    G_A: NDArray[np.float64]
    G_tau: NDArray[np.float64]
    accommodation_eigenvalues: tuple[complex, ...]
    diagonal: tuple[LimitCheck, ...]
    block: BlockCheck
    passivity: PassivityCheck | None = None
    admittance: str = "additive"
    extra: tuple[LimitCheck, ...] = ()
    rescale: Callable[[float], bool] | None = field(default=None, compare=False, repr=False)

    @property
    def checks(self) -> list[LimitCheck]:
        """All limit checks, A's eigenvalue check first."""
        ev = LimitCheck(
            "min Re eig(A)", min(e.real for e in self.accommodation_eigenvalues), math.inf
        )
        # the block's own diagonal checks repeat ``diagonal``; keep its coupled ones
        return [ev, *self.extra, *self.diagonal, *self.block.checks[2:]]

    @property
    def passed(self) -> bool:
        """True iff every check passes (the gain set is predicted not to chatter)."""
        ok = all(c.passed for c in self.checks)
        return ok and (self.passivity is None or self.passivity.passed)

    def failures(self) -> list[LimitCheck]:
        """The checks that fail."""
        return [c for c in self.checks if not c.passed]

    def max_scale(self) -> float:
        """Largest factor k such that k·A (same gains) keeps every upper limit.

        G_τ, its diagonal and its principal gains are linear in A, so each upper
        limit allows k < limit / value for a positive value; 0 when a lower
        bound (positive diagonal, positive principal gains, det > 0, Re eig(A) > 0)
        already fails, since scaling by k > 0 cannot repair it. Dimensionless.
        A report with ``rescale`` (the designed NAC law, affine in A) is bisected instead.
        """
        if self.rescale is not None:
            return _bisect_scale(self.rescale)
        if any(c.value <= c.lower for c in self.checks):
            return 0.0
        ratios = [c.limit / c.value for c in self.checks if math.isfinite(c.limit)]
        return float(min(ratios)) if ratios else math.inf


def _bisect_scale(passes: Callable[[float], bool]) -> float:
    """Largest k with passes(k), for a property that holds on (0, k*) (dimensionless)."""
    if not passes(1e-9):
        return 0.0
    lo, hi = 1e-9, 1.0
    while passes(hi):
        lo, hi = hi, hi * 2.0
        if hi > 1e12:
            return math.inf
    for _ in range(80):
        mid = math.sqrt(lo * hi)
        if passes(mid):
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-12 * hi:
            break
    return lo


def _min_sym_eig(M: NDArray[np.float64]) -> float:
    return float(np.linalg.eigvalsh(0.5 * (M + M.T))[0])


def _designed_report(
    Aa: NDArray[np.float64],
    Jj: NDArray[np.float64],
    lim: NDArray[np.float64],
    b_des: float | ArrayLike | None,
    nac_space: str,
    compensation_time_constant: float,
    period: float,
    mode_frequency: float | ArrayLike | None,
    k_v: float | ArrayLike | None,
    H: ArrayLike | None,
    drive: DriveModel | None,
) -> StabilityReport:
    if b_des is None:
        raise StabilityError("natural admittance control needs the desired damping b_des")
    P = designed_nac_gain(
        Aa,
        Jj,
        b_des,
        nac_space=nac_space,
        compensation_time_constant=compensation_time_constant,
        period=period,
        mode_frequency=mode_frequency,
        k_v=k_v,
        H=H,
        drive=drive,
    )
    B = _gain_matrix(b_des, 3, "b_des")
    try:
        Binv = np.linalg.inv(B)
    except np.linalg.LinAlgError as exc:
        raise StabilityError("b_des must be invertible for the designed admittance") from exc
    # the admittance a fast contact meets: A + B_des⁻¹ (Cartesian), A + J B_j⁻¹ Jᵀ (joint)
    cart = nac_space == "cartesian"
    fast = Aa + (Binv if cart else Jj @ Binv @ Jj.T)
    fast_name = "A + B_des⁻¹" if cart else "A + J B_des⁻¹ Jᵀ"
    extra = (
        LimitCheck("min eig sym(A) (quasi-static admittance)", _min_sym_eig(Aa), math.inf),
        LimitCheck(f"min eig sym({fast_name}) (fast admittance)", _min_sym_eig(fast), math.inf),
    )
    names = ["P[q1,q1]", "P[q2,q2]", "P[q4,q4]"]
    diag = tuple(LimitCheck(names[i], float(P[i, i]), float(lim[i]), -math.inf) for i in range(3))
    vals, psi = principal_gains(P[:2, :2])
    kmin = float(np.min(lim[:2]))
    block = BlockCheck(
        block=P[:2, :2].copy(),
        principal=vals,
        angle=psi,
        checks=(
            diag[0],
            diag[1],
            LimitCheck("principal gain P_min (q1q2 block)", float(vals[0]), kmin, -math.inf),
            LimitCheck("principal gain P_max (q1q2 block)", float(vals[1]), kmin, -math.inf),
        ),
    )
    ev = np.linalg.eigvals(Aa)

    def rescale(k: float) -> bool:
        return _designed_report(
            k * Aa, Jj, lim, b_des, nac_space, compensation_time_constant, period,
            mode_frequency, k_v, H, drive,
        ).passed  # fmt: skip

    return StabilityReport(
        controller="nac",
        G_A=transformed_accommodation(Aa, Jj),
        G_tau=P,
        accommodation_eigenvalues=tuple(complex(e) for e in ev[np.argsort(ev.real)]),
        diagonal=diag,
        block=block,
        admittance="designed",
        extra=extra,
        rescale=rescale,
    )


def stability_report(
    A: ArrayLike,
    J: ArrayLike,
    max_stable_gain: float | Sequence[float],
    controller: str = "accommodation",
    *,
    g_v: float | ArrayLike | None = None,
    b_des: float | ArrayLike | None = None,
    nac_space: str = "cartesian",
    admittance: Callable[[float, NDArray[np.float64]], ArrayLike] | None = None,
    omega_range: tuple[float, float, int] = (1e-2, 1e4, 400),
    nac_admittance: str = "additive",
    compensation_time_constant: float = 0.0,
    period: float = 1e-3,
    mode_frequency: float | ArrayLike | None = None,
    k_v: float | ArrayLike | None = None,
    H: ArrayLike | None = None,
    drive: DriveModel | None = None,
) -> StabilityReport:
    """Evaluate the diagonal and coupled limits of a gain set.

    Args:
        A: accommodation matrix in SI (3×3 or 9 row-major values).
        J: planar Jacobian at the configuration (3×3 or 9 row-major values).
        max_stable_gain: maximum stable torque-feedback gain product (one value or
            one per joint q1, q2, q4), dimensionless.
        controller: "accommodation" or "nac".
        g_v: accommodation velocity gain, N·m·s/rad.
        b_des: NAC desired damping (see :func:`torque_feedback_gain`).
        nac_space: "cartesian" (eq. 60–61) or "joint" (eq. 68) NAC form.
        admittance: optional model Y(ω, G_τ) of the closed-loop endpoint admittance
            (e.g. eq. 31, y_ee + y_em G_τ y_me from a plant model); when given, its
            passivity over ``omega_range`` = (ω_min rad/s, ω_max rad/s, points) is
            part of the report.
        nac_admittance: "additive" (the thesis' NAC, G_τ = Jᵀ B_des A J⁻ᵀ) or
            "designed" (v_cmd = v0 + (A − L[B_des⁻¹]) f_e): then G_tau is the product P
            of :func:`designed_nac_gain`, checked against ``max_stable_gain`` from
            above (diagonal, q1–q2 principal gains), and the sign conditions of eq.
            29–46 become the positivity of the admittances the law realises: sym(A)
            (quasi-static) and sym(A + B_des⁻¹) (a fast contact, above 1/τ_c).
        compensation_time_constant: τ_c of the designed law's low-pass, s.
        period: servo period, s.
        mode_frequency, k_v, H, drive: see :func:`designed_nac_gain`.
    """
    Aa = _mat(A, (3, 3), "accommodation matrix A")
    Jj = _mat(J, (3, 3), "Jacobian J")
    lim = _limits(max_stable_gain, 3)
    if nac_admittance not in ("additive", "designed"):
        raise StabilityError(
            f"nac_admittance must be 'additive' or 'designed', got {nac_admittance!r}"
        )
    if nac_space not in ("cartesian", "joint"):
        raise StabilityError(f"nac_space must be 'cartesian' or 'joint', got {nac_space!r}")
    if controller == "nac" and nac_admittance == "designed":
        if admittance is not None:
            raise StabilityError("an admittance model is not supported for the designed law")
        return _designed_report(
            Aa, Jj, lim, b_des, nac_space, compensation_time_constant, period,
            mode_frequency, k_v, H, drive,
        )  # fmt: skip
    GA = transformed_accommodation(Aa, Jj)
    Gt = torque_feedback_gain(Aa, Jj, controller, g_v=g_v, b_des=b_des, nac_space=nac_space)
    diag = check_diagonal_limits(Gt, lim, ["G_tau[q1,q1]", "G_tau[q2,q2]", "G_tau[q4,q4]"])
    block = check_rotated_block(Gt[:2, :2], lim[:2], ("q1", "q2"))
    ev = np.linalg.eigvals(Aa)
    passivity = None
    if admittance is not None:
        model = admittance
        passivity = check_passivity(lambda w: model(w, Gt), *omega_range)
    return StabilityReport(
        controller=controller,
        G_A=GA,
        G_tau=Gt,
        accommodation_eigenvalues=tuple(complex(e) for e in ev[np.argsort(ev.real)]),
        diagonal=tuple(diag),
        block=block,
        passivity=passivity,
    )
