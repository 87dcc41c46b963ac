"""NAC's realised admittance: additive (the thesis' v_cmd = v0 + A f_e) versus designed.

A frictionless planar arm (constant J and H) is driven by NACController under a
constant external wrench; the steady velocity it settles at is the admittance
the controller realises: v0 + (A + B_des⁻¹) f_e for the additive command, and
v0 + A f_e for the designed one (v_cmd = v0 + (A − B_des⁻¹) f_e).
"""

from __future__ import annotations

import numpy as np
import pytest

from fg_nodes.core.control import ControlError, NACController, NACParams

J = np.array([[-0.224, -0.37, 0.0], [0.463, 0.064, 0.0], [1.0, 1.0, 1.0]])
H = np.array([[3.8873, 0.7307, 0.0102], [0.7307, 0.9571, 0.0136], [0.0102, 0.0136, 0.0094]])
A = 20.0 * np.array([0.0005, 0.00028, 0.006, 0.000135, 0.000115, 0.0007, 0.006, 0.0036, 0.08])
V0 = np.array([-0.01, 0.02, 0.0])
B_DES = np.array([33.0, 33.0, 0.33])
K_V = np.array([126.0, 126.0, 6.0])


def _steady_twist(
    admittance: str,
    f_e: np.ndarray,
    space: str = "cartesian",
    seconds: float = 10.0,
    tau_c: float = 0.0,
) -> np.ndarray:
    """Simulate H ω̇ = τ_m + Jᵀ f_e at 1 kHz; return the final twist J ω (m/s, rad/s)."""
    b = B_DES if space == "cartesian" else np.array([20.0, 10.0, 0.3])
    ctrl = NACController(
        NACParams.create(
            A,
            V0,
            b,
            K_V,
            n=3,
            space=space,
            admittance=admittance,
            compensation_time_constant=tau_c,
        )
    )
    dt = 1e-3
    q = np.zeros(3)
    w = np.zeros(3)
    ctrl.reset(omega=w)
    for _ in range(int(seconds / dt)):
        tau = ctrl.step(dt, q, w, f_e, J, H)
        w = w + dt * np.linalg.solve(H, tau + J.T @ f_e)
        q = q + dt * w
    return J @ w


@pytest.mark.parametrize("f_e", [np.array([0.5, -1.0, 0.02]), np.array([-0.3, 0.2, -0.01])])
def test_additive_nac_adds_the_damping_compliance(f_e: np.ndarray) -> None:
    v = _steady_twist("additive", f_e)
    Am = A.reshape(3, 3)
    np.testing.assert_allclose(v, V0 + (Am + np.diag(1.0 / B_DES)) @ f_e, atol=2e-5)
    assert np.max(np.abs(v - (V0 + Am @ f_e))) > 1e-3  # the B_des⁻¹ term is not small


@pytest.mark.parametrize("f_e", [np.array([0.5, -1.0, 0.02]), np.array([-0.3, 0.2, -0.01])])
def test_designed_nac_realises_the_accommodation_matrix(f_e: np.ndarray) -> None:
    v = _steady_twist("designed", f_e)
    np.testing.assert_allclose(v, V0 + A.reshape(3, 3) @ f_e, atol=2e-5)


def test_designed_joint_space_nac_realises_the_accommodation_matrix() -> None:
    f_e = np.array([0.5, -1.0, 0.02])
    v = _steady_twist("designed", f_e, space="joint")
    np.testing.assert_allclose(v, V0 + A.reshape(3, 3) @ f_e, atol=2e-5)
    additive = _steady_twist("additive", f_e, space="joint")
    Bj_inv = np.diag(1.0 / np.array([20.0, 10.0, 0.3]))
    np.testing.assert_allclose(additive, V0 + (A.reshape(3, 3) + J @ Bj_inv @ J.T) @ f_e, atol=2e-5)


def test_designed_admittance_needs_positive_damping() -> None:
    with pytest.raises(ControlError, match="b_des > 0"):
        NACParams.create(A, V0, [33.0, 0.0, 0.33], K_V, admittance="designed")
    with pytest.raises(ControlError, match="admittance"):
        NACParams.create(A, V0, B_DES, K_V, admittance="subtractive")


def test_sequencer_parameters_select_the_admittance_and_space() -> None:
    from fg_nodes.params import ParamsError
    from fg_nodes.params.sequencer import SequencerParams

    p = SequencerParams.from_values({"controller": "nac"}).controller_params()
    assert isinstance(p, NACParams) and p.admittance == "additive"
    values = {"controller": "nac", "nac_admittance": "designed", "nac_space": "joint"}
    p = SequencerParams.from_values(values).controller_params()
    assert isinstance(p, NACParams) and p.admittance == "designed" and p.space == "joint"
    with pytest.raises(ParamsError, match="nac_admittance"):
        SequencerParams.from_values({"controller": "nac", "nac_admittance": "both"})
    with pytest.raises(ControlError, match="admittance"):
        NACParams.create(A.reshape(3, 3), V0, B_DES, K_V, admittance="both")


def test_low_passed_compensation_keeps_the_quasi_static_admittance() -> None:
    f_e = np.array([0.5, -1.0, 0.02])
    v = _steady_twist("designed", f_e, tau_c=0.3)
    np.testing.assert_allclose(v, V0 + A.reshape(3, 3) @ f_e, atol=2e-5)
    # shortly after the wrench appears the filtered law still moves like the additive one
    early = _steady_twist("designed", f_e, tau_c=5.0, seconds=0.5)
    additive = _steady_twist("additive", f_e, seconds=0.5)
    designed = _steady_twist("designed", f_e, seconds=0.5)
    assert np.linalg.norm(early - additive) < np.linalg.norm(early - designed)


def test_negative_compensation_time_constant_is_refused() -> None:
    with pytest.raises(ControlError, match="compensation_time_constant"):
        NACParams.create(A, V0, B_DES, K_V, admittance="designed", compensation_time_constant=-1.0)
