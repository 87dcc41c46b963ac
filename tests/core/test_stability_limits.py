"""Force-feedback gain limits (Table I, eq. 25–29), the rotated 2×2 case and passivity."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fg_nodes.core.stability import (
    StabilityError,
    check_diagonal_limits,
    check_passivity,
    check_rotated_block,
    principal_gains,
    rotated_gain,
    stability_report,
    torque_feedback_gain,
    transformed_accommodation,
)

#: Table I of the thesis: (G_v, G_A, response)
TABLE_I = [
    (125.0, 0.020, "unstable"),
    (500.0, 0.005, "unstable"),
    (12.5, 0.200, "unstable"),
    (125.0, 0.010, "stable"),
    (250.0, 0.005, "stable"),
    (12.5, 0.100, "stable"),
]


def _random_jacobian(rng: np.random.Generator) -> np.ndarray:
    """A SCARA-like planar Jacobian at a random non-singular configuration."""
    l1, l2 = 0.425, 0.375
    while True:
        q1, q2 = rng.uniform(-math.pi, math.pi, 2)
        if abs(math.sin(q2)) > 0.3:
            break
    s1, c1 = math.sin(q1), math.cos(q1)
    s12, c12 = math.sin(q1 + q2), math.cos(q1 + q2)
    return np.array(
        [
            [-l1 * s1 - l2 * s12, -l2 * s12, 0.0],
            [l1 * c1 + l2 * c12, l2 * c12, 0.0],
            [1.0, 1.0, 1.0],
        ]
    )


def test_G_A_maps_joint_torque_to_joint_velocity() -> None:
    """G_A τ_e = J⁻¹ A f_e with τ_e = Jᵀ f_e, checked by solving, not by inverting."""
    rng = np.random.default_rng(2)
    for _ in range(20):
        J = _random_jacobian(rng)
        A = rng.normal(size=(3, 3))
        f = rng.normal(size=3)
        tau_e = J.T @ f
        omega = np.linalg.solve(J, A @ f)
        np.testing.assert_allclose(transformed_accommodation(A, J) @ tau_e, omega, atol=1e-9)
        Gt = torque_feedback_gain(A, J, "accommodation", g_v=[10.0, 20.0, 30.0])
        np.testing.assert_allclose(Gt @ tau_e, np.array([10.0, 20.0, 30.0]) * omega, atol=1e-8)


def test_nac_force_path_uses_b_des() -> None:
    """Under NAC τ_imp = Jᵀ B_des (v0 + A f_e − v): the f_e part per τ_e is G_τ."""
    rng = np.random.default_rng(4)
    J = _random_jacobian(rng)
    A = rng.normal(size=(3, 3))
    f = rng.normal(size=3)
    b = 33.0
    tau_imp = J.T @ (b * (A @ f))
    Gt = torque_feedback_gain(A, J, "nac", b_des=b)
    np.testing.assert_allclose(Gt @ (J.T @ f), tau_imp, atol=1e-9)
    # joint-space form (68): τ_imp = B_j (J⁻¹ v_cmd − ω), force part B_j J⁻¹ A f_e
    bj = np.array([33.0, 20.0, 2.0])
    tau_j = bj * np.linalg.solve(J, A @ f)
    Gj = torque_feedback_gain(A, J, "nac", b_des=bj, nac_space="joint")
    np.testing.assert_allclose(Gj @ (J.T @ f), tau_j, atol=1e-9)
    with pytest.raises(StabilityError, match="nac_space"):
        torque_feedback_gain(A, J, "nac", b_des=b, nac_space="polar")


@pytest.mark.parametrize("limit", [1.3, 1.8, 2.4])
def test_table_I_products_classify_for_any_split(limit: float) -> None:
    rng = np.random.default_rng(8)
    J = _random_jacobian(rng)
    products: dict[float, list[np.ndarray]] = {}
    for g_v, g_a, response in TABLE_I:
        # an A whose G_A is diag(g_a) at this configuration (the thesis' decoupled pose)
        A = J @ np.diag([g_a, g_a, g_a]) @ J.T
        rep = stability_report(A, J, limit, "accommodation", g_v=g_v)
        assert rep.passed == (response == "stable"), (g_v, g_a)
        np.testing.assert_allclose(np.diag(rep.G_tau), g_v * g_a, rtol=1e-9)
        products.setdefault(round(g_v * g_a, 6), []).append(rep.G_tau)
    # only the product matters: every split of one product gives the same G_τ
    for mats in products.values():
        for M in mats[1:]:
            np.testing.assert_allclose(M, mats[0], atol=1e-9)


@settings(max_examples=40, deadline=None, derandomize=True)
@given(st.floats(1.26, 2.49), st.floats(1.0, 1000.0))
def test_limit_between_table_rows_separates_them(limit: float, g_v: float) -> None:
    J = np.diag([0.4, 0.4, 1.0])
    for product, stable in ((2.5, False), (1.25, True)):
        g_a = product / g_v
        A = J @ np.diag([g_a, g_a, g_a]) @ J.T
        assert stability_report(A, J, limit, g_v=g_v).passed == stable


def test_diagonal_limits_report_margins() -> None:
    checks = check_diagonal_limits(np.diag([1.0, 2.0, -0.5]), [1.5, 1.5, 1.5])
    assert [c.passed for c in checks] == [True, False, False]
    assert [c.margin for c in checks] == pytest.approx([0.5, -0.5, -0.5])
    with pytest.raises(StabilityError, match="positive"):
        check_diagonal_limits(np.eye(3), [1.0, -1.0, 1.0])


@settings(max_examples=60, deadline=None, derandomize=True)
@given(st.floats(0.1, 3.0), st.floats(0.1, 3.0), st.floats(-1.5, 1.5))
def test_principal_gains_recover_rotation(k1: float, k2: float, psi: float) -> None:
    B = rotated_gain(k1, k2, psi)
    vals, ang = principal_gains(B)
    np.testing.assert_allclose(vals, sorted([k1, k2]), atol=1e-9)
    if abs(k1 - k2) > 1e-3:
        # the axis of the larger gain: ψ if K1 is larger, ψ ± π/2 otherwise (mod π)
        axis = psi if k1 > k2 else psi + math.pi / 2
        d = (ang - axis) % math.pi
        assert min(d, math.pi - d) < 1e-6


def test_rotated_block_diagonal_check_is_not_sufficient() -> None:
    """Eq. 37–46: diagonal entries inside their limits while a principal gain is not."""
    k_max = (2.0, 1.5)
    B = rotated_gain(1.0, 1.7, math.radians(60.0))
    assert B[0, 0] < k_max[0] and B[1, 1] < k_max[1]
    assert all(c.passed for c in check_diagonal_limits(B, k_max))
    res = check_rotated_block(B, k_max)
    assert not res.passed
    failing = [c.name for c in res.checks if not c.passed]
    assert failing == ["principal gain K_max (12 block)"]
    # the same principal gains below both limits pass at every angle
    for ang in np.linspace(0, math.pi, 7):
        assert check_rotated_block(rotated_gain(1.0, 1.4, ang), k_max).passed


def test_rotated_block_needs_positive_determinant() -> None:
    res = check_rotated_block([[1.0, 1.2], [1.2, 1.0]], (2.0, 2.0))
    assert not res.passed
    assert {c.name for c in res.checks if not c.passed} >= {"det G_tau[12 block]"}


def test_passivity_of_damper_mass_and_negative_damper() -> None:
    b, m = 40.0, 2.0
    damper = check_passivity(lambda w: 1.0 / b)
    assert damper.passed and damper.margin == pytest.approx(1.0 / b)
    mass = check_passivity(lambda w: 1.0 / (1j * w * m))
    assert mass.passed and abs(mass.margin) < 1e-12
    neg = check_passivity(lambda w: -1.0 / b)
    assert not neg.passed and neg.margin == pytest.approx(-1.0 / b)
    # mass with negative damping: fails at low frequency where the damper dominates
    active = check_passivity(lambda w: 1.0 / (1j * w * m - b))
    assert not active.passed and active.worst_frequency < b / m


def test_passivity_2x2_coupling_and_delay() -> None:
    # skew coupling is lossless: passive
    assert check_passivity(lambda w: np.array([[1.0, 3.0], [-3.0, 1.0]])).passed
    # positive diagonal but one-sided coupling: delivers power for some inputs (eq. 50)
    one_sided = check_passivity(lambda w: np.array([[1.0, 3.0], [0.0, 1.0]]))
    assert not one_sided.passed and one_sided.margin == pytest.approx(-0.5)
    u = np.array([1.0, -1.0])
    assert (u @ np.array([[1.0, 3.0], [0.0, 1.0]]) @ u) < 0
    # damper seen through a delay T: Re Y = cos(ωT)/b < 0 above ω = π/(2T)
    T, b = 2e-3, 10.0
    delayed = check_passivity(lambda w: np.exp(-1j * w * T) / b, 1.0, 1e4, 2000)
    assert not delayed.passed
    assert math.cos(delayed.worst_frequency * T) < 0
    assert delayed.margin == pytest.approx(-1.0 / b, rel=1e-3)


def test_passivity_matches_random_power_samples() -> None:
    """Eq. 49–50 literally: Re(uᴴ Y u) over random real a1, b1, a2, b2."""
    rng = np.random.default_rng(12)
    for _ in range(30):
        Y0 = rng.normal(size=(2, 2)) + 1j * rng.normal(size=(2, 2))
        res = check_passivity(lambda w, Y=Y0: Y, 1.0, 10.0, 3)  # type: ignore[misc]
        u = rng.normal(size=(4000, 2)) + 1j * rng.normal(size=(4000, 2))
        power = np.einsum("ki,ij,kj->k", u.conj(), Y0, u).real
        if power.min() < -1e-9:
            assert not res.passed
        else:
            assert res.margin > -1e-2


def test_report_includes_passivity_of_an_admittance_model() -> None:
    """A model of the eq. 31 form, Y_e = y_ee − y_em G_τ y_me with y_ee = 1/b (a damper)
    and constant coupling admittances y: passive while 1/b − y² g ≥ 0, which here
    binds before the diagonal limit does."""
    J = np.eye(3)
    b, y = 10.0, 0.1

    def Ye(w: float, Gt: np.ndarray) -> np.ndarray:
        return np.asarray(np.eye(2) / b - y * y * Gt[:2, :2], dtype=np.complex128)

    A_ok = 0.5 * np.eye(3) / 125.0  # G_τ = 0.5·I: 1/b − 0.01·0.5 > 0
    A_bad = 15.0 * np.eye(3) / 125.0  # G_τ = 15·I: 0.1 − 0.15 < 0
    ok = stability_report(A_ok, J, 20.0, g_v=125.0, admittance=Ye)
    bad = stability_report(A_bad, J, 20.0, g_v=125.0, admittance=Ye)
    assert ok.passivity is not None and ok.passivity.passed and ok.passed
    assert bad.passivity is not None and not bad.passivity.passed
    assert all(c.passed for c in bad.checks) and not bad.passed
    assert bad.passivity.margin == pytest.approx(1 / b - y * y * 15.0)


def test_max_scale_is_the_boundary() -> None:
    rng = np.random.default_rng(21)
    J = _random_jacobian(rng)
    A = J @ (np.diag([0.02, 0.01, 0.005]) + 0.002 * rng.normal(size=(3, 3))) @ J.T
    rep = stability_report(A, J, 1.8, g_v=125.0)
    k = rep.max_scale()
    assert 0 < k < math.inf
    assert stability_report(0.99 * k * A, J, 1.8, g_v=125.0).passed
    assert not stability_report(1.01 * k * A, J, 1.8, g_v=125.0).passed


def test_bad_stability_input() -> None:
    J_sing = np.array([[1.0, 1.0, 0.0], [0.0, 0.0, 0.0], [1.0, 1.0, 1.0]])
    with pytest.raises(StabilityError, match="singular"):
        transformed_accommodation(np.eye(3), J_sing)
    with pytest.raises(StabilityError, match="g_v"):
        torque_feedback_gain(np.eye(3), np.eye(3), "accommodation")
    with pytest.raises(StabilityError, match="controller"):
        torque_feedback_gain(np.eye(3), np.eye(3), "pid", g_v=1.0)
    with pytest.raises(StabilityError, match="3×3"):
        transformed_accommodation(np.eye(2), np.eye(3))
    with pytest.raises(StabilityError, match="omega_min"):
        check_passivity(lambda w: 1.0, 10.0, 1.0)
