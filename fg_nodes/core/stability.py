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
  Evaluated on a log-spaced grid; the worst frequency and margin are reported.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "BlockCheck",
    "LimitCheck",
    "PassivityCheck",
    "StabilityError",
    "StabilityReport",
    "check_diagonal_limits",
    "check_passivity",
    "check_rotated_block",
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
    """

    controller: str
    G_A: NDArray[np.float64]
    G_tau: NDArray[np.float64]
    accommodation_eigenvalues: tuple[complex, ...]
    diagonal: tuple[LimitCheck, ...]
    block: BlockCheck
    passivity: PassivityCheck | None = None

    @property
    def checks(self) -> list[LimitCheck]:
        """All limit checks, A's eigenvalue check first."""
        ev = LimitCheck(
            "min Re eig(A)", min(e.real for e in self.accommodation_eigenvalues), math.inf
        )
        # the block's own diagonal checks repeat ``diagonal``; keep its coupled ones
        return [ev, *self.diagonal, *self.block.checks[2:]]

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
        """
        if any(c.value <= c.lower for c in self.checks):
            return 0.0
        ratios = [c.limit / c.value for c in self.checks if math.isfinite(c.limit)]
        return float(min(ratios)) if ratios else math.inf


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
    """
    Aa = _mat(A, (3, 3), "accommodation matrix A")
    Jj = _mat(J, (3, 3), "Jacobian J")
    GA = transformed_accommodation(Aa, Jj)
    Gt = torque_feedback_gain(Aa, Jj, controller, g_v=g_v, b_des=b_des, nac_space=nac_space)
    lim = _limits(max_stable_gain, 3)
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
