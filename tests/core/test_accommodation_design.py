"""The Appendix A accommodation-matrix program, its SI re-check and the α search."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from fg_nodes.core.accommodation import (
    AccommodationDesignError,
    NoValidDesignError,
    accommodation_basis,
    check_eigenvalues,
    design,
    design_geometry,
    friction_tolerance,
    propose_alpha,
    rsoh,
    scale_accommodation,
    soh,
)
from fg_nodes.core.fixels import (
    Fixel,
    FixelGeometry,
    NonDeterministicGeometryError,
    tangent_wrench,
    wrench_matrix,
)
from fg_nodes.loaders import load_geometry
from fg_nodes.paths import config_path


def _hurwitz_positive(A: np.ndarray) -> bool:
    """Re λ(A) > 0 for a 3×3 A by Routh–Hurwitz on det(sI + A) (no eigen-solver).

    det(sI + A) = s³ + c2 s² + c1 s + c0 with c2 = tr A, c1 = Σ principal 2×2
    minors, c0 = det A; −A is Hurwitz iff c2, c1, c0 > 0 and c2 c1 > c0.
    """
    c2 = A[0, 0] + A[1, 1] + A[2, 2]
    c1 = (
        A[0, 0] * A[1, 1]
        - A[0, 1] * A[1, 0]
        + A[0, 0] * A[2, 2]
        - A[0, 2] * A[2, 0]
        + A[1, 1] * A[2, 2]
        - A[1, 2] * A[2, 1]
    )
    c0 = (
        A[0, 0] * (A[1, 1] * A[2, 2] - A[1, 2] * A[2, 1])
        - A[0, 1] * (A[1, 0] * A[2, 2] - A[1, 2] * A[2, 0])
        + A[0, 2] * (A[1, 0] * A[2, 1] - A[1, 1] * A[2, 0])
    )
    return bool(c2 > 0 and c1 > 0 and c0 > 0 and c2 * c1 > c0)


def _normal_rate(W: np.ndarray, i: int, v: np.ndarray) -> float:
    """Velocity (explicit sum) with which twist v moves away from fixel i: Σ_k W[k, i] v[k]."""
    return sum(W[k, i] * v[k] for k in range(3))


def _random_geometry(rng: np.random.Generator) -> list[Fixel]:
    while True:
        fx = [Fixel(tuple(rng.uniform(-2, 2, 2)), tuple(rng.normal(size=2))) for _ in range(3)]
        if abs(np.linalg.det(wrench_matrix(fx))) > 0.2:
            return fx


def test_soh_strings_rows_like_the_matlab_loops() -> None:
    M = np.arange(12.0).reshape(3, 4)
    v = soh(M)
    for i in range(3):
        for j in range(4):
            assert v[i * 4 + j] == M[i, j]
    S = np.arange(9.0).reshape(3, 3)
    np.testing.assert_array_equal(rsoh(soh(S)), S)
    with pytest.raises(AccommodationDesignError, match="n²"):
        rsoh(np.zeros(8))


def test_appendix_a_program_recomputed_by_hand() -> None:
    """Every step of wrenches2.m with explicit loops, compared with design()."""
    geo = load_geometry(config_path("geometry/thesis.yaml"))
    w = [[0.0, -1.0, 1.0], [1.0, 0.0, -1.0], [1.0, 0.0, -2.0]]
    v0 = [-0.01, 0.02, 0.0]
    alpha = [1.0, 0.0, 1.65, 0.0, 1.0, 0.0, 0.2, 0.0, 1.0]
    assert geo.alpha == pytest.approx(tuple(alpha))
    assert geo.nominal_twist == pytest.approx(tuple(v0))
    # G: column c = 3 i + j holds s_ij soh(w_i w_jᵀ); soh index 3 k + l holds (w_i)_k (w_j)_l
    G = np.zeros((9, 9))
    for i in range(3):
        for j in range(3):
            s = -1.0 if i == j else 1.0
            for k in range(3):
                for m in range(3):
                    G[3 * k + m, 3 * i + j] = s * w[i][k] * w[j][m]
    Ba = -np.linalg.inv(G.T)
    A = np.zeros((3, 3))
    for k in range(3):
        for m in range(3):
            A[k, m] = sum(Ba[3 * k + m, c] * alpha[c] for c in range(9))
    rep = design_geometry(geo)
    np.testing.assert_allclose(rep.A, A, atol=1e-12)
    np.testing.assert_allclose(accommodation_basis(geo.W), Ba, atol=1e-12)
    # test 1 by hand (v0 in geometry units: translations per 0.05 m)
    vu = [v0[0] / 0.05, v0[1] / 0.05, v0[2]]
    t1 = [sum(w[i][k] * vu[k] for k in range(3)) for i in range(3)]
    assert all(x < 0 for x in t1)
    np.testing.assert_allclose(rep.unit.t1.values, t1)
    # test 2 by hand: s_ij w_iᵀ A w_j, which must equal −α
    t2 = []
    for i in range(3):
        for j in range(3):
            s = -1.0 if i == j else 1.0
            t2.append(s * sum(w[i][k] * A[k, m] * w[j][m] for k in range(3) for m in range(3)))
    np.testing.assert_allclose(t2, [-a for a in alpha], atol=1e-12)
    np.testing.assert_allclose(rep.unit.t2.values, t2, atol=1e-12)
    # test 3 by Routh–Hurwitz, not by an eigen-solver
    assert _hurwitz_positive(A)
    assert rep.unit.passed
    assert rep.unit.t3.positive_definite
    # structure: Wᵀ A W = M with M_ii = α_ii, M_ij = −α_ij
    Wm = np.array(w).T
    M = np.array([[alpha[3 * i + j] * (1 if i == j else -1) for j in range(3)] for i in range(3)])
    np.testing.assert_allclose(Wm.T @ rep.A @ Wm, M, atol=1e-12)


def test_scaling_by_elements_and_thesis_si_recheck() -> None:
    geo = load_geometry()
    rep = design_geometry(geo)
    A = rep.A
    for k in range(3):
        for m in range(3):
            cv = 0.01 if k < 2 else 1.0
            cm = 20.0 if m == 2 else 1.0
            assert rep.A_si[k, m] == pytest.approx(cv * A[k, m] * cm)
    assert rep.accommodation_parameter() == pytest.approx(list(rep.A_si.reshape(-1)))
    # SI re-check against the kinematic meaning of test 2 in metres:
    # a force at fixel j must not move the robot into fixel j and must not pull it off fixel i
    W_si = np.diag([1.0, 1.0, 0.05]) @ geo.W
    for i, j in itertools.product(range(3), range(3)):
        v = rep.A_si @ W_si[:, j]
        rate = _normal_rate(W_si, i, v)
        ok = rate >= -1e-12 if i == j else rate <= 1e-12
        assert ok == ((i + 1, j + 1) not in rep.si.t2.failing())
    # the thesis' c_v = 0.01 ≠ spacing breaks test 2 for fixel 2; eigenvalues stay positive
    assert not rep.si.t2.passed and rep.si.t3.passed
    assert not rep.passed
    consistent = design_geometry(geo, velocity_scale=geo.spacing)
    assert consistent.passed


def test_random_geometries_test2_both_ways() -> None:
    """Test 2 passes iff every accommodation twist A w_j has the required normal rates."""
    rng = np.random.default_rng(11)
    n_pass = n_fail = 0
    for _ in range(80):
        fx = _random_geometry(rng)
        W = wrench_matrix(fx)
        alpha = rng.uniform(0.0, 1.0, 9)
        if rng.random() < 0.5:
            alpha[rng.integers(9)] = -rng.uniform(0.05, 1.0)
        rep = design(W, [0.0, 0.0, 0.0], alpha)
        kinematic_ok = True
        for i, j in itertools.product(range(3), range(3)):
            rate = _normal_rate(W, i, rep.A @ W[:, j])
            if (i == j and rate < -1e-9) or (i != j and rate > 1e-9):
                kinematic_ok = False
        assert rep.unit.t2.passed == kinematic_ok == bool(np.all(alpha >= 0))
        n_pass += kinematic_ok
        n_fail += not kinematic_ok
        # test 3 agrees with Routh–Hurwitz on the same matrix
        assert rep.unit.t3.passed == _hurwitz_positive(rep.A)
    assert n_pass > 10 and n_fail > 10


def test_eigen_test_on_random_matrices_both_ways() -> None:
    rng = np.random.default_rng(5)
    seen = {True: 0, False: 0}
    for _ in range(300):
        A = rng.normal(size=(3, 3)) + rng.uniform(-1, 2) * np.eye(3)
        res = check_eigenvalues(A)
        assert res.passed == _hurwitz_positive(A)
        seen[res.passed] += 1
        # symmetric-part positive definiteness implies test 3, never the other way round
        if res.positive_definite:
            assert res.passed
    assert seen[True] > 20 and seen[False] > 20


def test_diagonal_alpha_always_valid() -> None:
    """α only on i = j gives the symmetric PD A = W⁻ᵀ diag W⁻¹ for any deterministic set."""
    rng = np.random.default_rng(3)
    for _ in range(30):
        W = wrench_matrix(_random_geometry(rng))
        alpha = np.zeros(9)
        alpha[[0, 4, 8]] = rng.uniform(0.1, 2.0, 3)
        rep = design(W, [0, 0, 0], alpha)
        assert rep.unit.t2.passed and rep.unit.t3.passed and rep.unit.t3.positive_definite
        np.testing.assert_allclose(rep.A, rep.A.T, atol=1e-9)


def test_nondeterministic_design_is_refused() -> None:
    geo = load_geometry(config_path("geometry/nondeterministic.yaml"))
    with pytest.raises(NonDeterministicGeometryError, match="rank W = 2"):
        design_geometry(geo, alpha=np.ones(9))
    with pytest.raises(NoValidDesignError, match=r"no valid A exists for this geometry.*rank W"):
        propose_alpha(geo)


def test_bad_design_input() -> None:
    geo = load_geometry()
    with pytest.raises(AccommodationDesignError, match=r"shape \(9,\)"):
        design_geometry(geo, alpha=[1.0, 2.0])
    with pytest.raises(AccommodationDesignError, match="v0"):
        design_geometry(geo, v0=[0.0, math.nan, 0.0])
    with pytest.raises(AccommodationDesignError, match="unknown objective"):
        propose_alpha(geo, objective="speed")
    with pytest.raises(AccommodationDesignError, match="velocity_scale"):
        scale_accommodation(np.eye(3), 20.0, 0.0)


def test_propose_alpha_rejects_non_contrary_v0() -> None:
    geo = load_geometry()
    with pytest.raises(NoValidDesignError, match=r"test 1 .*fixel\(s\) 1, 2, 3"):
        propose_alpha(geo, v0=[0.01, 0.0, 0.0])


def test_propose_alpha_passivity_beats_samples() -> None:
    geo = load_geometry()
    alpha = propose_alpha(geo, objective="passivity", total=3.0, seed=1)
    assert np.all(alpha >= 0) and alpha.sum() == pytest.approx(3.0)
    rep = design_geometry(geo, alpha=alpha, velocity_scale=geo.spacing)
    assert rep.passed
    best = min(np.linalg.eigvalsh(0.5 * (rep.A + rep.A.T)))
    rng = np.random.default_rng(99)
    Ba = accommodation_basis(geo.W)
    for a in rng.dirichlet(np.ones(9), size=300) * 3.0:
        A = rsoh(Ba @ a)
        assert min(np.linalg.eigvalsh(0.5 * (A + A.T))) <= best + 1e-9
    thesis = design_geometry(geo)
    scaled = thesis.A * 3.0 / sum(geo.alpha or ())
    assert best > min(np.linalg.eigvalsh(0.5 * (scaled + scaled.T)))


def test_propose_alpha_friction_tolerance_is_real() -> None:
    """Below the proposed μ*, test 2 survives every friction direction; above it, not."""
    geo = load_geometry()
    W = geo.W
    T = np.column_stack([tangent_wrench(f) for f in geo.fixels])
    alpha = propose_alpha(geo, objective="friction")
    rep = design_geometry(geo, alpha=alpha)
    assert rep.unit.passed
    mu = friction_tolerance(W, T, rep.A)
    thesis_mu = friction_tolerance(W, T, design_geometry(geo).A)
    assert mu > 0.1 > thesis_mu

    def holds(m: float) -> bool:
        for i, j in itertools.product(range(3), range(3)):
            for sgn in (-1.0, 1.0):
                f = W[:, j] + sgn * m * T[:, j]
                rate = _normal_rate(W, i, rep.A @ f)
                if (i == j and rate < -1e-12) or (i != j and rate > 1e-12):
                    return False
        return True

    assert holds(0.98 * mu)
    assert not holds(1.02 * mu)


def test_thesis_velocity_scale_admits_no_si_design() -> None:
    """With c_v = 0.01 m and c_m = 20 /m, W_SIᵀ A_SI W_SI = P M with P[1,1] < 0 and
    P[1,0] = 0 for the Appendix A wrenches, so the (2,2) entry of test 2 can hold
    only with α_22 = α_32 = 0, which makes A singular: no α passes in SI."""
    geo = load_geometry()
    with pytest.raises(NoValidDesignError, match="SI re-check"):
        propose_alpha(geo, require_si=True, samples=300, iterations=50)
    alpha = propose_alpha(geo, require_si=True, velocity_scale=geo.spacing)
    assert design_geometry(geo, alpha=alpha, velocity_scale=geo.spacing).passed


def test_unit_consistent_scaling_preserves_every_test() -> None:
    geo = FixelGeometry(
        name="g",
        fixels=tuple(load_geometry().fixels),
        spacing=0.04,
        moment_scale=25.0,
        velocity_scale=0.04,
        alpha=(1, 0, 0, 0, 1, 0, 0, 0, 1),
        nominal_twist=(-0.01, 0.02, 0.0),
    )
    rep = design_geometry(geo)
    assert rep.passed
    # unit-consistent scaling is a change of length unit: Wᵀ A W is preserved up to s
    np.testing.assert_allclose(
        rep.si.W.T @ rep.A_si @ rep.si.W, 0.04 * (rep.unit.W.T @ rep.A @ rep.unit.W), atol=1e-12
    )
