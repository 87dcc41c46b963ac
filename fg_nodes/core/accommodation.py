"""Accommodation-matrix design for force-guided assembly (thesis §2.4–2.5, Appendix A).

This is the program of Appendix A (``wrenches2.m``, after Peshkin and Schimmels):

* ``soh`` ("string out horizontally") turns an m×n matrix into the column vector
  of its elements read row by row: ``soh(M)[(i−1)n + j] = M[i, j]`` — row-major
  vectorisation. ``rsoh`` reverses it for a square matrix.
* g_ij = s_ij · soh(w_i w_jᵀ) with s_ii = −1 and s_ij = +1 (i ≠ j); G (9×9) has
  the columns g_11, g_12, g_13, g_21, …, g_33 in that order.
* Ba = −(Gᵀ)⁻¹; A = rsoh(Ba α) for a design vector α ≥ 0 (ordered like the
  columns of G).
* The three tests: (1) t1 = Wᵀ v0 < 0; (2) t2 = Gᵀ soh(A) ≤ 0; (3) t3 = eig(A) > 0.

Reconstruction of test 2. Row (i, j) of Gᵀ is s_ij soh(w_i w_jᵀ)ᵀ, and
soh(w_i w_jᵀ)ᵀ soh(A) = Σ_kl (w_i)_k (w_j)_l A_kl = w_iᵀ A w_j, so

    t2_ij = s_ij · w_iᵀ A w_j ≤ 0  ⇔  w_iᵀ A w_i ≥ 0  and  w_iᵀ A w_j ≤ 0 (i ≠ j).

w_iᵀ A w_j is the normal velocity at fixel i of the accommodation twist A w_j that a
unit force at fixel j causes: the force at a fixel must move the robot away from
(or along) that fixel and into (or along) every other fixel — Peshkin's error-
correcting condition. Because Gᵀ Ba = −I, t2 = −α exactly, so test 2 holds iff
α ≥ 0: the α are the margins of test 2 (α_ij is the magnitude of w_iᵀ A w_j).
Equivalently A = W⁻ᵀ M W⁻¹ with M_ii = α_ii, M_ij = −α_ij.

Test 3. The thesis asks for A "positive definite or, equivalently, all the
eigenvalues of A are positive" and tests ``eig(A)' > 0`` in Matlab, whose ``>``
compares only the real parts of complex numbers. A need not be symmetric, so
test 3 here is Re λ(A) > 0 (as the thesis' program evaluates it). The
eigenvalues of the symmetric part (A + Aᵀ)/2 are reported as well: they are all
positive iff fᵀ A f > 0 for every wrench f (the accommodation motion never does
work on the environment), which is stronger than test 3 for non-symmetric A.
A design with α_ij = 0 for i ≠ j and α_ii > 0 gives the symmetric positive
definite A = W⁻ᵀ diag(α_ii) W⁻¹, so every deterministic geometry admits a
valid A; what can make a design impossible is a singular G (rank W < 3) or a
nominal twist that is not contrary to every fixel.

Unit scaling (eq. 21–23). The design works in units of the fixel spacing s
(≈ 0.05 m). The thesis multiplied the joint-4 torque / m_z by 20 (= 1/s) before
A and scaled the x, y velocities from A down by 100:

    A_SI = diag(c_v, c_v, 1) · A · diag(1, 1, c_m),   c_m = 20 /m, c_v = 0.01 m.

The tests are re-run in SI with the physical wrenches W_SI = diag(1, 1, s) W,
G_SI built from W_SI and t2_SI = G_SIᵀ soh(A_SI). Since c_m s = 1,
W_SIᵀ A_SI W_SI = Wᵀ diag(c_v, c_v, s) A W: the tests carry over unchanged iff
c_v = s (a unit-consistent change of length unit). The thesis' c_v = 0.01 ≠
0.05 weights rotation five times more strongly than translation, and the SI
re-run shows where that breaks test 2.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fg_nodes.core.checks import all_finite, as_vector
from fg_nodes.core.fixels import (
    DEFAULT_TOLERANCE,
    FixelError,
    FixelGeometry,
    NominalTwistCheck,
    NonDeterministicGeometryError,
    check_nominal_twist,
    require_deterministic,
    tangent_wrench,
)

__all__ = [
    "OBJECTIVES",
    "AccommodationDesignError",
    "CheckSet",
    "DesignReport",
    "DiagonalMarginTest",
    "EigenTest",
    "NoValidDesignError",
    "Objective",
    "SingleContactMotion",
    "accommodation_basis",
    "accommodation_from_alpha",
    "basis_matrices",
    "check_accommodation",
    "check_eigenvalues",
    "design",
    "design_geometry",
    "design_matrix",
    "friction_tolerance",
    "propose_alpha",
    "rsoh",
    "scale_accommodation",
    "single_contact_motion",
    "soh",
]

Objective = Literal["passivity", "eig", "friction"]
#: Objectives understood by :func:`propose_alpha`.
OBJECTIVES: tuple[str, ...] = ("passivity", "eig", "friction")


class AccommodationDesignError(ValueError):
    """Bad input to the accommodation-matrix design (shapes, negative α, non-finite values)."""


class NoValidDesignError(AccommodationDesignError):
    """No accommodation matrix passing the Appendix A tests exists for this input."""


def soh(M: ArrayLike) -> NDArray[np.float64]:
    """String out horizontally: the elements of M row by row as a flat vector (row-major)."""
    arr = np.asarray(M, dtype=np.float64)
    if arr.ndim != 2:
        raise AccommodationDesignError(f"soh needs a matrix, got shape {arr.shape}")
    return arr.reshape(-1).copy()


def rsoh(v: ArrayLike) -> NDArray[np.float64]:
    """Reverse soh: an n²-vector back to the n×n matrix whose rows were strung out."""
    arr = np.asarray(v, dtype=np.float64).reshape(-1)
    n = math.isqrt(arr.size)
    if n * n != arr.size:
        raise AccommodationDesignError(f"rsoh needs n² elements, got {arr.size}")
    return arr.reshape(n, n).copy()


def design_matrix(W: ArrayLike) -> NDArray[np.float64]:
    """G (n²×n²) with columns g_ij = s_ij soh(w_i w_jᵀ), s_ii = −1, s_ij = +1, order 11, 12, …"""
    try:
        arr = np.asarray(W, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise AccommodationDesignError(f"wrench matrix must be numeric, got {W!r}") from exc
    if arr.ndim != 2:
        raise AccommodationDesignError(f"wrench matrix must be 2-D, got shape {arr.shape}")
    n = arr.shape[1]
    cols = []
    for i in range(n):
        for j in range(n):
            sign = -1.0 if i == j else 1.0
            cols.append(sign * soh(np.outer(arr[:, i], arr[:, j])))
    return np.column_stack(cols)


def accommodation_basis(W: ArrayLike, tol: float = DEFAULT_TOLERANCE) -> NDArray[np.float64]:
    """Ba = −(Gᵀ)⁻¹ (9×9): column k, unstrung, is the k-th basis accommodation matrix.

    Raises NonDeterministicGeometryError when rank W < 3 (then G is singular).
    """
    arr = require_deterministic(W, tol)
    G = design_matrix(arr)
    return np.asarray(-np.linalg.inv(G.T), dtype=np.float64)


def _alpha(alpha: ArrayLike, n: int = 9) -> NDArray[np.float64]:
    return as_vector(
        alpha, n, "design vector α", AccommodationDesignError, broadcast=False, flatten=True
    )


def accommodation_from_alpha(W: ArrayLike, alpha: ArrayLike) -> NDArray[np.float64]:
    """A = rsoh(Ba α) in geometry units (twist per unit-spacing wrench).

    Negative α entries are accepted here (test 2 then fails and says so); use
    :func:`design` for the full checked program.
    """
    Ba = accommodation_basis(W)
    return rsoh(Ba @ _alpha(alpha))


def scale_accommodation(
    A: ArrayLike, moment_scale: float, velocity_scale: float
) -> NDArray[np.float64]:
    """A_SI = diag(c_v, c_v, 1) A diag(1, 1, c_m) (thesis eq. 21–23).

    Args:
        A: 3×3 accommodation matrix in geometry units.
        moment_scale: c_m, factor on the sensed m_z [N·m] (thesis: 20 = 1/spacing), 1/m.
        velocity_scale: c_v, factor on the commanded v_x, v_y (thesis: 0.01), m.

    Returns:
        A in SI: maps (f_x N, f_y N, m_z N·m) to (v_x m/s, v_y m/s, ω_z rad/s).
    """
    arr = np.asarray(A, dtype=np.float64)
    if arr.shape != (3, 3):
        raise AccommodationDesignError(f"accommodation matrix must be 3×3, got {arr.shape}")
    for what, val in (("moment_scale", moment_scale), ("velocity_scale", velocity_scale)):
        if not (math.isfinite(val) and val > 0):
            raise AccommodationDesignError(f"{what} must be positive and finite, got {val!r}")
    return np.diag([velocity_scale, velocity_scale, 1.0]) @ arr @ np.diag([1.0, 1.0, moment_scale])


@dataclass(frozen=True)
class DiagonalMarginTest:
    """Test 2, t2 = Gᵀ soh(A) ≤ 0.

    Attributes:
        values: the 9 entries t2_ij = s_ij w_iᵀ A w_j, order 11, 12, …, 33
            (twist per wrench units: m/s per N in SI).
        tol: the tolerance used (values ≤ tol pass).
        passed: True iff every value ≤ tol.
    """

    values: tuple[float, ...]
    tol: float
    passed: bool

    def failing(self) -> list[tuple[int, int]]:
        """One-based fixel pairs (i, j) whose entry is positive."""
        n = math.isqrt(len(self.values))
        return [(k // n + 1, k % n + 1) for k, val in enumerate(self.values) if val > self.tol]


@dataclass(frozen=True)
class EigenTest:
    """Test 3, eig(A) > 0 (real parts; Matlab's ``>`` on complex numbers).

    Attributes:
        eigenvalues: eigenvalues of A (complex in general), sorted by real part.
        symmetric_eigenvalues: eigenvalues of (A + Aᵀ)/2, ascending (all > 0 iff
            fᵀAf > 0 for every wrench f); reported, not part of the pass criterion.
        passed: True iff every eigenvalue has real part > tol.
    """

    eigenvalues: tuple[complex, ...]
    symmetric_eigenvalues: tuple[float, ...]
    tol: float
    passed: bool

    @property
    def min_real(self) -> float:
        """Smallest real part of the eigenvalues of A."""
        return min(e.real for e in self.eigenvalues)

    @property
    def positive_definite(self) -> bool:
        """True iff the symmetric part of A is positive definite (fᵀAf > 0 for f ≠ 0)."""
        return min(self.symmetric_eigenvalues) > self.tol


def _test2(W: NDArray[np.float64], A: NDArray[np.float64], tol: float) -> DiagonalMarginTest:
    G = design_matrix(W)
    t2 = G.T @ soh(A)
    scale = max(1.0, float(np.max(np.abs(A))) * float(np.max(np.abs(W))) ** 2)
    eff = tol * scale
    return DiagonalMarginTest(
        values=tuple(float(x) for x in t2), tol=eff, passed=bool(np.all(t2 <= eff))
    )


def check_eigenvalues(A: ArrayLike, tol: float = DEFAULT_TOLERANCE) -> EigenTest:
    """Test 3 on a 3×3 (or n×n) accommodation matrix: Re λ(A) > tol."""
    arr = np.asarray(A, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[0] != arr.shape[1]:
        raise AccommodationDesignError(f"accommodation matrix must be square, got {arr.shape}")
    ev = np.linalg.eigvals(arr)
    ev = ev[np.argsort(ev.real)]
    sev = np.linalg.eigvalsh(0.5 * (arr + arr.T))
    return EigenTest(
        eigenvalues=tuple(complex(e) for e in ev),
        symmetric_eigenvalues=tuple(float(e) for e in sev),
        tol=tol,
        passed=bool(np.all(ev.real > tol)),
    )


@dataclass(frozen=True)
class CheckSet:
    """The three Appendix A tests evaluated in one system of units."""

    units: str
    W: NDArray[np.float64]
    A: NDArray[np.float64]
    v0: NDArray[np.float64]
    t1: NominalTwistCheck
    t2: DiagonalMarginTest
    t3: EigenTest

    @property
    def passed(self) -> bool:
        """True iff all three tests pass."""
        return self.t1.passed and self.t2.passed and self.t3.passed

    def failures(self) -> list[str]:
        """Human-readable reasons for each failing test (empty when all pass)."""
        out: list[str] = []
        if not self.t1.passed:
            fx = ", ".join(str(k + 1) for k in self.t1.failing())
            out.append(f"{self.units} test 1 (Wᵀv0 < 0) fails: v0 is not contrary to fixel(s) {fx}")
        if not self.t2.passed:
            pairs = ", ".join(f"({i},{j})" for i, j in self.t2.failing())
            out.append(f"{self.units} test 2 (Gᵀ soh(A) ≤ 0) fails at fixel pair(s) {pairs}")
        if not self.t3.passed:
            out.append(
                f"{self.units} test 3 (eig(A) > 0) fails: smallest real part {self.t3.min_real:.6g}"
            )
        return out


def check_accommodation(
    W: ArrayLike, A: ArrayLike, v0: ArrayLike, units: str = "unit", tol: float = DEFAULT_TOLERANCE
) -> CheckSet:
    """Run the three Appendix A tests on a given W (3×3), A (3×3) and v0 (3)."""
    Warr = require_deterministic(W, tol)
    Aarr = np.asarray(A, dtype=np.float64)
    if Aarr.shape != (3, 3) or not all_finite(Aarr):
        raise AccommodationDesignError(f"accommodation matrix must be finite 3×3, got {Aarr}")
    v = np.asarray(v0, dtype=np.float64).reshape(-1)
    try:
        t1 = check_nominal_twist(Warr, v, tol)
    except FixelError as exc:
        raise AccommodationDesignError(str(exc)) from exc
    return CheckSet(
        units=units,
        W=Warr,
        A=Aarr,
        v0=v,
        t1=t1,
        t2=_test2(Warr, Aarr, tol),
        t3=check_eigenvalues(Aarr, tol),
    )


@dataclass(frozen=True)
class DesignReport:
    """Everything the Appendix A program computes, in geometry units and in SI.

    Attributes:
        name: geometry label.
        alpha: the design vector α (9).
        basis_v0: Bv = −(Wᵀ)⁻¹ in SI wrench units (columns: nominal-twist basis).
        unit: tests in geometry units (W, v0 in geometry units/s, A).
        si: tests re-run in SI (W_SI, v0 in m/s, rad/s, A_SI).
        spacing, moment_scale, velocity_scale: the scaling used (m, 1/m, m).
    """

    name: str
    alpha: NDArray[np.float64]
    basis_v0: NDArray[np.float64]
    unit: CheckSet
    si: CheckSet
    spacing: float
    moment_scale: float
    velocity_scale: float

    @property
    def A(self) -> NDArray[np.float64]:
        """Accommodation matrix in geometry units."""
        return self.unit.A

    @property
    def A_si(self) -> NDArray[np.float64]:
        """Accommodation matrix in SI, for the sequencer parameter ``accommodation_matrix``."""
        return self.si.A

    @property
    def passed(self) -> bool:
        """True iff every test passes in both systems of units."""
        return self.unit.passed and self.si.passed

    def failures(self) -> list[str]:
        """Reasons for every failing test, geometry units first."""
        return self.unit.failures() + self.si.failures()

    def accommodation_parameter(self) -> list[float]:
        """A_SI row-major as the 9 doubles of the sequencer's ``accommodation_matrix``."""
        return [float(x) for x in self.A_si.reshape(-1)]


def design(
    W: ArrayLike,
    v0: ArrayLike,
    alpha: ArrayLike,
    *,
    spacing: float = 1.0,
    moment_scale: float | None = None,
    velocity_scale: float | None = None,
    name: str = "geometry",
    tol: float = DEFAULT_TOLERANCE,
) -> DesignReport:
    """Run the Appendix A program and its SI re-check.

    Args:
        W: 3×3 wrench matrix in geometry units (positions per fixel spacing).
        v0: nominal twist (v_x m/s, v_y m/s, ω_z rad/s); test 1 in geometry units
            uses (v_x/s, v_y/s, ω_z), which has the signs of W_SIᵀ v0.
        alpha: design vector α (9 values; negative entries make test 2 fail).
        spacing: physical length of one geometry unit, m.
        moment_scale: c_m on m_z, 1/m (default 1/spacing).
        velocity_scale: c_v on v_x, v_y, m (default spacing: unit-consistent).
        name: label for the report.
        tol: test tolerance.

    Raises:
        NonDeterministicGeometryError: rank W < 3 (G singular, no basis Ba).
        AccommodationDesignError: malformed input.
    """
    if not (math.isfinite(spacing) and spacing > 0):
        raise AccommodationDesignError(f"spacing must be positive and finite, got {spacing!r}")
    c_m = 1.0 / spacing if moment_scale is None else float(moment_scale)
    c_v = spacing if velocity_scale is None else float(velocity_scale)
    Warr = require_deterministic(W, tol)
    a = _alpha(alpha)
    A = rsoh(accommodation_basis(Warr, tol) @ a)
    v = np.asarray(v0, dtype=np.float64).reshape(-1)
    if v.shape != (3,) or not all_finite(v):
        raise AccommodationDesignError(f"nominal twist v0 must be 3 finite numbers, got {v0!r}")
    # v0 is given in SI; in geometry units the translations are per fixel spacing.
    v_unit = np.array([v[0] / spacing, v[1] / spacing, v[2]])
    unit = check_accommodation(Warr, A, v_unit, units="unit", tol=tol)
    W_si = np.diag([1.0, 1.0, spacing]) @ Warr
    A_si = scale_accommodation(A, c_m, c_v)
    si = check_accommodation(W_si, A_si, v, units="SI", tol=tol)
    return DesignReport(
        name=name,
        alpha=a,
        basis_v0=np.asarray(-np.linalg.inv(W_si.T), dtype=np.float64),
        unit=unit,
        si=si,
        spacing=float(spacing),
        moment_scale=c_m,
        velocity_scale=c_v,
    )


def design_geometry(
    geometry: FixelGeometry,
    v0: ArrayLike | None = None,
    alpha: ArrayLike | None = None,
    *,
    velocity_scale: float | None = None,
    tol: float = DEFAULT_TOLERANCE,
) -> DesignReport:
    """:func:`design` on a loaded geometry; v0, α and c_v default to the geometry's own."""
    v = geometry.nominal_twist if v0 is None else v0
    a = geometry.alpha if alpha is None else alpha
    if v is None:
        raise AccommodationDesignError(f"geometry {geometry.name!r} gives no nominal_twist")
    if a is None:
        raise AccommodationDesignError(f"geometry {geometry.name!r} gives no alpha")
    return design(
        geometry.W,
        v,
        a,
        spacing=geometry.spacing,
        moment_scale=geometry.moment_scale,
        velocity_scale=geometry.velocity_scale if velocity_scale is None else velocity_scale,
        name=geometry.name,
        tol=tol,
    )


# --------------------------------------------------------------------------- α search


def friction_tolerance(W: ArrayLike, T: ArrayLike, A: ArrayLike) -> float:
    """Largest friction coefficient μ for which test 2 still holds with friction.

    With Coulomb friction a contact force at fixel j is w_j + σ μ t_j (|σ| ≤ 1,
    t_j the tangential unit wrench, columns of T). Test 2 with friction asks
    s_ij w_iᵀ A (w_j + σ μ t_j) ≤ 0 for every σ, i.e. μ |w_iᵀ A t_j| ≤ −s_ij w_iᵀ A w_j.
    Returns min over (i, j) of the ratio (0 if test 2 already fails, inf if A is
    insensitive to friction). Dimensionless.
    """
    Warr = np.asarray(W, dtype=np.float64)
    Tarr = np.asarray(T, dtype=np.float64)
    Aarr = np.asarray(A, dtype=np.float64)
    M = Warr.T @ Aarr @ Warr
    F = np.abs(Warr.T @ Aarr @ Tarr)
    n = M.shape[0]
    margin = np.where(np.eye(n, dtype=bool), M, -M)
    if np.any(margin < -1e-12 * max(1.0, float(np.max(np.abs(M))))):
        return 0.0
    margin = np.maximum(margin, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(1e-12 * max(1.0, float(np.max(F))) < F, margin / F, np.inf)
    return float(np.min(ratio))


def _batch_A(Ba: NDArray[np.float64], alphas: NDArray[np.float64]) -> NDArray[np.float64]:
    return (alphas @ Ba.T).reshape(-1, 3, 3)


def _passivity_scores(Ba: NDArray[np.float64], al: NDArray[np.float64]) -> NDArray[np.float64]:
    As = _batch_A(Ba, al)
    sym = 0.5 * (As + np.transpose(As, (0, 2, 1)))
    return np.asarray(np.linalg.eigvalsh(sym)[:, 0], dtype=np.float64)


def _eig_scores(Ba: NDArray[np.float64], al: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.min(np.linalg.eigvals(_batch_A(Ba, al)).real, axis=1)


def _pattern_search(
    score: Callable[[NDArray[np.float64]], NDArray[np.float64]],
    total: float,
    seed: int,
    samples: int,
    iterations: int,
) -> tuple[NDArray[np.float64], float]:
    """Maximise ``score`` over {α ≥ 0, Σα = total}: seeded samples, then pairwise moves."""
    rng = np.random.default_rng(seed)
    cand = rng.dirichlet(np.full(9, 0.7), size=samples) * total
    diag = np.zeros((1, 9))
    diag[0, [0, 4, 8]] = total / 3.0  # the symmetric design A = W⁻ᵀ diag W⁻¹
    cand = np.vstack([cand, diag])
    scores = score(cand)
    best = cand[int(np.argmax(scores))].copy()
    best_s = float(np.max(scores))
    step = 0.25 * total
    pairs = [(i, j) for i in range(9) for j in range(9) if i != j]
    src = np.array([j for _, j in pairs])
    dst = np.array([i for i, _ in pairs])
    rows = np.arange(len(pairs))
    for _ in range(iterations):
        trial = np.repeat(best[None, :], len(pairs), axis=0)
        d = np.minimum(step, trial[rows, src])
        trial[rows, dst] += d
        trial[rows, src] -= d
        ts = score(trial)
        k = int(np.argmax(ts))
        if np.isfinite(ts[k]) and ts[k] > best_s + 1e-12 * max(1.0, abs(best_s)):
            best, best_s = trial[k].copy(), float(ts[k])
        else:
            step *= 0.5
            if step < 1e-9 * total:
                break
    return best, best_s


def propose_alpha(
    geometry: FixelGeometry | ArrayLike,
    v0: ArrayLike | None = None,
    objective: str = "passivity",
    *,
    total: float = 3.0,
    seed: int = 0,
    samples: int = 2000,
    iterations: int = 300,
    require_si: bool = False,
    velocity_scale: float | None = None,
    passivity_fraction: float = 0.25,
) -> NDArray[np.float64]:
    """Propose a design vector α ≥ 0 with Σα = ``total`` that maximises ``objective``.

    Objectives (all scale-free in α, hence the normalisation Σα = total; the
    magnitude of A is bounded by the force-feedback stability limit instead):

    * ``"passivity"``: the smallest eigenvalue of (A + Aᵀ)/2 (concave in α, so
      the search finds the global optimum); > 0 guarantees test 3.
    * ``"eig"``: the smallest real part of eig(A) (test 3's margin).
    * ``"friction"``: :func:`friction_tolerance`, the friction coefficient up to
      which test 2 survives (the thesis' "minimise the effect of disturbances
      due to contact friction"), among α whose passivity margin is at least
      ``passivity_fraction`` of the best one (otherwise the optimum drifts to a
      nearly singular A).

    Search: seeded Dirichlet samples, then a pattern search that moves weight
    between pairs of entries with halving steps. With ``require_si`` only α
    whose SI re-check (tests 2 and 3 on A_SI) passes count.

    Args:
        geometry: a FixelGeometry, or a 3×3 wrench matrix in geometry units.
        v0: nominal twist (m/s, m/s, rad/s); default the geometry's; None skips test 1.
        velocity_scale: c_v override for the SI re-check, m.

    Raises:
        NoValidDesignError: naming the failing test when no valid A exists
            (non-deterministic geometry, v0 not contrary to every fixel, or no
            α found passing the tests).
        AccommodationDesignError: bad arguments.
    """
    if objective not in OBJECTIVES:
        raise AccommodationDesignError(
            f"unknown objective {objective!r}; choose one of {', '.join(OBJECTIVES)}"
        )
    if not (math.isfinite(total) and total > 0):
        raise AccommodationDesignError(f"total must be positive and finite, got {total!r}")
    if isinstance(geometry, FixelGeometry):
        W = geometry.W
        T = np.column_stack([tangent_wrench(f) for f in geometry.fixels])
        spacing = geometry.spacing
        c_m = geometry.moment_scale
        c_v = geometry.velocity_scale if velocity_scale is None else velocity_scale
        if v0 is None:
            v0 = geometry.nominal_twist
    else:
        if objective == "friction":
            raise AccommodationDesignError("the friction objective needs a FixelGeometry")
        W = np.asarray(geometry, dtype=np.float64)
        T = np.zeros_like(W)
        spacing, c_m = 1.0, 1.0
        c_v = 1.0 if velocity_scale is None else velocity_scale
    try:
        W = require_deterministic(W)
    except NonDeterministicGeometryError as exc:
        raise NoValidDesignError(f"no valid A exists for this geometry: {exc}") from exc
    if v0 is not None:
        v = np.asarray(v0, dtype=np.float64).reshape(-1)
        t1 = check_nominal_twist(np.diag([1.0, 1.0, spacing]) @ W, v)
        if not t1.passed:
            fx = ", ".join(str(k + 1) for k in t1.failing())
            raise NoValidDesignError(
                "no valid A exists for this nominal twist: test 1 (Wᵀv0 < 0) fails, "
                f"v0 is not contrary to fixel(s) {fx} (Wᵀv0 = {list(t1.values)})"
            )
    Ba = accommodation_basis(W)
    W_si = np.diag([1.0, 1.0, spacing]) @ W

    signs = np.where(np.eye(3, dtype=bool), -1.0, 1.0)
    Dv = np.diag([c_v, c_v, 1.0])
    Dm = np.diag([1.0, 1.0, c_m])
    w_max2 = float(np.max(np.abs(W_si))) ** 2

    def si_ok(al: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Tests 2 and 3 on A_SI for a batch of α (same tolerances as check_accommodation)."""
        if not require_si:
            return np.ones(len(al), dtype=bool)
        A_si = Dv @ _batch_A(Ba, al) @ Dm
        t2 = signs * (W_si.T @ A_si @ W_si)
        eff = DEFAULT_TOLERANCE * np.maximum(1.0, np.max(np.abs(A_si), axis=(1, 2)) * w_max2)
        ok2 = np.all(t2 <= eff[:, None, None], axis=(1, 2))
        ok3 = np.all(np.linalg.eigvals(A_si).real > DEFAULT_TOLERANCE, axis=1)
        return np.asarray(ok2 & ok3, dtype=np.bool_)

    def passivity(al: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.where(si_ok(al), _passivity_scores(Ba, al), -np.inf)

    def eig(al: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.where(si_ok(al), _eig_scores(Ba, al), -np.inf)

    search = (total, seed, samples, iterations)
    if objective == "passivity":
        best, best_s = _pattern_search(passivity, *search)
        valid = best_s > 0
    elif objective == "eig":
        best, best_s = _pattern_search(eig, *search)
        valid = best_s > 0
    else:
        _, p_best = _pattern_search(passivity, *search)
        floor = passivity_fraction * p_best

        def friction(al: NDArray[np.float64]) -> NDArray[np.float64]:
            mu = np.array([min(friction_tolerance(W, T, a), 1e6) for a in _batch_A(Ba, al)])
            ok = si_ok(al) & (_passivity_scores(Ba, al) >= floor)
            return np.where(ok, mu, -np.inf)

        best, best_s = _pattern_search(friction, *search)
        valid = p_best > 0 and np.isfinite(best_s)
    if not valid:
        if require_si:
            which = (
                f"the SI re-check of tests 2 and 3 (c_m = {c_m:g} /m, c_v = {c_v:g} m; "
                f"c_v = spacing = {spacing:g} m preserves the tests)"
            )
        else:
            which = "test 3 (eig(A) > 0)"
        score_txt = "no α passes" if not np.isfinite(best_s) else f"best {objective} {best_s:.6g}"
        raise NoValidDesignError(
            f"no valid A exists for this geometry: {which} fails for every α ≥ 0 searched "
            f"({score_txt})"
        )
    return best


def basis_matrices(W: ArrayLike) -> list[NDArray[np.float64]]:
    """The nine basis accommodation matrices rsoh(Ba[:, k]), k = 11, 12, …, 33."""
    Ba = accommodation_basis(W)
    return [rsoh(Ba[:, k]) for k in range(Ba.shape[1])]


# --------------------------------------------------------------------------- one contact


@dataclass(frozen=True)
class SingleContactMotion:
    """Quasi-static motion of the robot under v = v0 + A f_e while one fixel slides on a face.

    normal_force: the fixel's contact force magnitude f_n, N; twist: the
    fixture-origin twist (v_x m/s, v_y m/s, ω_z rad/s) in base coordinates;
    slide: the fixel point's velocity along the face tangent t, m/s (negative:
    towards −t, the direction friction was assumed to oppose); slide_per_radian:
    |slide| / |ω_z|, m/rad (inf without rotation).
    """

    normal_force: float
    twist: NDArray[np.float64]
    slide: float
    slide_per_radian: float


def single_contact_motion(
    A: ArrayLike,
    v0: ArrayLike,
    lever: ArrayLike,
    normal: ArrayLike,
    friction: float = 0.0,
) -> SingleContactMotion:
    """Twist realised by the admittance v = v0 + A f_e with one fixel on a flat face.

    A: 3×3 accommodation matrix in SI ((m/s)/N, ...) mapping (f_x, f_y, m_z)
    about the fixture origin to its twist; v0: nominal twist (m/s, m/s, rad/s);
    lever: the fixel's position relative to the fixture origin, base
    coordinates, m; normal: the face's outward normal (the direction of the
    contact force on the robot), base coordinates (normalised here); friction:
    Coulomb coefficient μ; the friction force μ f_n acts along the face tangent
    t ⟂ n with t_x > 0 (t_y > 0 if t_x = 0), i.e. it opposes a slide towards −t
    (when the returned ``slide`` is positive, that assumption was wrong and the
    fixel sticks or slides the other way). Contact is kept: the fixel point's
    normal velocity is zero, which fixes
    f_n = −w_nᵀ v0 / (w_nᵀ A (w_n + μ w_t)), with w = (d, r × d) for a direction d.

    Raises AccommodationDesignError for malformed input or when A gives the
    fixel no normal compliance (w_nᵀ A w = 0).
    """
    Aarr = np.asarray(A, dtype=np.float64)
    v = np.asarray(v0, dtype=np.float64).reshape(-1)
    r = np.asarray(lever, dtype=np.float64).reshape(-1)
    n = np.asarray(normal, dtype=np.float64).reshape(-1)
    if Aarr.shape != (3, 3) or v.shape != (3,) or r.shape != (2,) or n.shape != (2,):
        raise AccommodationDesignError(
            "single_contact_motion needs A 3×3, v0 (3,), lever (2,) and normal (2,)"
        )
    if not (all_finite(Aarr) and all_finite(v) and all_finite(r)):
        raise AccommodationDesignError("single_contact_motion: non-finite input")
    norm = float(np.hypot(n[0], n[1]))
    if not (math.isfinite(norm) and norm > 0.0):
        raise AccommodationDesignError(f"normal must be a non-zero direction, got {normal!r}")
    if not (math.isfinite(friction) and friction >= 0.0):
        raise AccommodationDesignError(f"friction must be >= 0, got {friction!r}")
    n = n / norm
    t = np.array([-n[1], n[0]])
    if t[0] < 0.0 or (t[0] == 0.0 and t[1] < 0.0):
        t = -t

    def wrench(d: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.array([d[0], d[1], r[0] * d[1] - r[1] * d[0]])

    wn, wt = wrench(n), wrench(t)
    w = wn + friction * wt
    den = float(wn @ Aarr @ w)
    if abs(den) < 1e-15 * max(1.0, float(np.max(np.abs(Aarr)))):
        raise AccommodationDesignError("A gives the fixel no normal compliance (w_nᵀ A w = 0)")
    f_n = -float(wn @ v) / den
    twist = v + Aarr @ w * f_n
    point = twist[:2] + twist[2] * np.array([-r[1], r[0]])
    slide = float(t @ point)
    rate = abs(float(twist[2]))
    return SingleContactMotion(
        normal_force=f_n,
        twist=twist,
        slide=slide,
        slide_per_radian=abs(slide) / rate if rate > 0.0 else math.inf,
    )
