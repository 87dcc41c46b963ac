"""The designed NAC law's torque feedback (nac_torque_feedback, designed_nac_gain) and report."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fg_nodes.core.control import NACController, NACParams
from fg_nodes.core.stability import (
    DriveModel,
    StabilityError,
    compensation_response,
    designed_nac_gain,
    nac_torque_feedback,
    stability_report,
    torque_feedback_gain,
)
from fg_nodes.loaders import plant_drive
from fg_nodes.params import ParamsError
from fg_nodes.params.sequencer import SequencerParams

J = np.array([[-0.224, -0.37, 0.0], [0.463, 0.064, 0.0], [1.0, 1.0, 1.0]])
H = np.array([[3.8873, 0.7307, 0.0102], [0.7307, 0.9571, 0.0136], [0.0102, 0.0136, 0.0094]])
#: 0.1 × the sliding Appendix A design of docs/alignment.md section 4
A_S10 = np.array(
    [0.003715, 0.0025805, 0.0448, 0.0046655, 0.0133005, 0.04656, 0.04591, 0.03323, 0.6118]
).reshape(3, 3)
B_DES = np.array([33.0, 33.0, 0.33])
K_V = np.array([126.0, 126.0, 6.0])
T = 1e-3


def _measured_feedback(space: str, admittance: str, tau_c: float, w: float) -> np.ndarray:
    """Drive NACController with ω = 0 and f_e = Jᵀ⁻¹ e_i sin/cos(ωt); fit τ_m per unit τ_e."""
    b = B_DES if space == "cartesian" else np.array([20.0, 10.0, 0.3])
    n = int(round(40 * 2 * math.pi / (w * T)))  # 40 periods
    t = np.arange(n) * T
    out = np.zeros((3, 3), dtype=np.complex128)
    for i in range(3):
        ctrl = NACController(
            NACParams.create(
                A_S10,
                np.zeros(3),
                b,
                K_V,
                n=3,
                space=space,
                admittance=admittance,
                compensation_time_constant=tau_c,
            )
        )
        ctrl.reset(omega=np.zeros(3))
        tau = np.zeros((n, 3))
        tau_e_i = np.sin(w * t)
        for k in range(n):
            tau_e = np.zeros(3)
            tau_e[i] = tau_e_i[k]
            f_e = np.linalg.solve(J.T, tau_e)
            tau[k] = ctrl.step(T, np.zeros(3), np.zeros(3), f_e, J, H)
        # least squares over the last half: τ_j = a sin + b cos (+ drift c + d t)
        half = slice(n // 2, n)
        X = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones(n), t])[half]
        for j in range(3):
            coef, *_ = np.linalg.lstsq(X, tau[half, j], rcond=None)
            # τ = Re(C e^{jωt}) per unit sin(ωt) = Im(e^{jωt}): C = a + j b
            out[j, i] = coef[0] + 1j * coef[1]
    return out


@pytest.mark.parametrize(
    ("space", "admittance", "tau_c", "w"),
    [
        ("cartesian", "designed", 0.1, 30.0),
        ("cartesian", "designed", 0.0, 55.0),
        ("cartesian", "additive", 0.0, 90.0),
        ("joint", "designed", 0.02, 55.0),
    ],
)
def test_feedback_formula_is_the_controllers_response(
    space: str, admittance: str, tau_c: float, w: float
) -> None:
    """C_f(e^{jωT}) of nac_torque_feedback is what NACController does with ω held at 0."""
    b = B_DES if space == "cartesian" else np.array([20.0, 10.0, 0.3])
    C = nac_torque_feedback(
        A_S10,
        J,
        H,
        b,
        K_V,
        w,
        nac_space=space,
        admittance=admittance,
        compensation_time_constant=tau_c,
        period=T,
    )
    measured = _measured_feedback(space, admittance, tau_c, w)
    np.testing.assert_allclose(measured, C, atol=2e-3 * np.max(np.abs(C)))


def test_feedback_limits_high_frequency_and_quasi_static() -> None:
    """Far above 1/τ_c the filtered law feeds back the additive G_add (+ the K_v model path);
    the unfiltered law feeds back G_add − I at every frequency."""
    G = torque_feedback_gain(A_S10, J, "nac", b_des=B_DES)
    zero_kv = np.zeros(3)
    hi = nac_torque_feedback(A_S10, J, H, B_DES, zero_kv, 2000.0, compensation_time_constant=0.1)
    np.testing.assert_allclose(hi.real, G, atol=0.01)
    for w in (1.0, 55.0, 2000.0):
        un = nac_torque_feedback(A_S10, J, H, B_DES, zero_kv, w, compensation_time_constant=0.0)
        np.testing.assert_allclose(un, G - np.eye(3), atol=1e-12)
        add = nac_torque_feedback(A_S10, J, H, B_DES, zero_kv, w, admittance="additive")
        np.testing.assert_allclose(add, G, atol=1e-12)
    # slow: the filtered compensation is whole again
    lo = nac_torque_feedback(A_S10, J, H, B_DES, zero_kv, 0.05, compensation_time_constant=0.1)
    np.testing.assert_allclose(lo.real, G - np.eye(3), atol=0.01)
    # the model path: K_v H⁻¹ (G_add + (1 − L) I) through the Euler integrator T/(1 − z⁻¹)
    w = 300.0
    C = nac_torque_feedback(A_S10, J, H, B_DES, K_V, w, compensation_time_constant=0.1)
    L = compensation_response(w, 0.1, T)
    integ = T / (1 - np.exp(-1j * w * T))
    expect = G - L * np.eye(3) + integ * np.diag(K_V) @ np.linalg.solve(H, G + (1 - L) * np.eye(3))
    np.testing.assert_allclose(C, expect, atol=1e-12)


def test_compensation_response_is_the_filter() -> None:
    assert compensation_response(10.0, 0.0, T) == 1.0
    assert compensation_response(0.0, 0.1, T) == pytest.approx(1.0)
    # first order: |L| ≈ 1/√2 at ω = 1/τ_c (within the discretisation)
    assert abs(compensation_response(10.0, 0.1, T)) == pytest.approx(1 / math.sqrt(2), rel=0.01)
    with pytest.raises(StabilityError, match="compensation_time_constant"):
        compensation_response(1.0, -0.1, T)
    with pytest.raises(StabilityError, match="period"):
        compensation_response(1.0, 0.1, 0.0)


def test_designed_product_moves_between_the_limits_with_tau_c() -> None:
    G = torque_feedback_gain(A_S10, J, "nac", b_des=B_DES)
    wp = 55.6
    P0 = designed_nac_gain(A_S10, J, B_DES, compensation_time_constant=0.0, mode_frequency=wp)
    np.testing.assert_allclose(P0, G - np.eye(3), atol=1e-12)
    prev = np.diag(P0)
    for tau_c in (0.002, 0.005, 0.02, 0.1, 1.0):
        P = designed_nac_gain(A_S10, J, B_DES, compensation_time_constant=tau_c, mode_frequency=wp)
        np.testing.assert_allclose(P - np.diag(np.diag(P)), G - np.diag(np.diag(G)), atol=1e-12)
        ell = np.diag(G) - np.diag(P)
        assert np.all(ell > 0) and np.all(ell < 1)
        assert np.all(np.diag(P) > prev)  # a longer τ_c leaves less of the compensation
        prev = np.diag(P)
    np.testing.assert_allclose(prev, np.diag(G), atol=2e-3)


def test_inner_loop_correction_needs_the_drive_and_raises_the_product() -> None:
    drive = DriveModel((2.0e4, 6.0e3, 60.0), (120.0, 30.0, 0.3), (6.48, 1.42, 0.0141))
    np.testing.assert_allclose(drive.pinned_frequency, [55.56, 65.0, 65.2], rtol=2e-3)
    np.testing.assert_allclose(drive.time_constant, [0.006, 0.005, 0.005])
    base = designed_nac_gain(A_S10, J, B_DES, compensation_time_constant=0.1, drive=drive)
    corr = designed_nac_gain(
        A_S10, J, B_DES, compensation_time_constant=0.1, drive=drive, k_v=K_V, H=H
    )
    X = np.diag(drive.time_constant) @ np.diag(K_V) @ np.linalg.inv(H)
    np.testing.assert_allclose(corr, (np.eye(3) + X) @ base + X, atol=1e-12)
    assert np.all(np.diag(corr) > np.diag(base))
    with pytest.raises(StabilityError, match="drive stiffness"):
        DriveModel((0.0, 1.0, 1.0), (1.0, 1.0, 1.0), (1.0, 1.0, 1.0))


def test_report_for_the_nac_experiment_gain_set() -> None:
    """0.1 A_S, B_des = (33, 33, 0.33), τ_c = 0.1 s: the designed law's check passes, the
    additive law's check of the same numbers fails on a negative principal gain."""
    values = {
        "controller": "nac",
        "accommodation_matrix": A_S10.reshape(-1).tolist(),
        "b_des": B_DES.tolist(),
        "k_v": K_V.tolist(),
        "nac_space": "cartesian",
        "nac_admittance": "designed",
        "nac_compensation_time_constant": 0.1,
        "max_stable_gain": 1.8,
        "tick_period": 0.001,
        "period_ticks": 1,
    }
    rep = SequencerParams.from_values(values).stability_report(J)
    assert rep.admittance == "designed" and rep.passed, rep.failures()
    additive_set = SequencerParams.from_values({**values, "nac_admittance": "additive"})
    additive = additive_set.stability_report(J)
    assert not additive.passed
    assert [c.name for c in additive.failures()] == ["principal gain K_min (q1q2 block)"]
    # the boundary of the designed check is where its product reaches the limit
    k = rep.max_scale()
    assert 1.0 < k < math.inf
    args = dict(
        b_des=B_DES, nac_admittance="designed", compensation_time_constant=0.1, drive=plant_drive()
    )
    assert stability_report(0.99 * k * A_S10, J, 1.8, "nac", **args).passed  # type: ignore[arg-type]
    over = stability_report(1.01 * k * A_S10, J, 1.8, "nac", **args)  # type: ignore[arg-type]
    assert not over.passed and max(c.value for c in over.failures()) > 1.8
    # joint-space NAC is checked as joint-space NAC: b_des per joint, G_add = B_j G_A
    joint = SequencerParams.from_values({**values, "nac_space": "joint"}).stability_report(J)
    G_joint = torque_feedback_gain(A_S10, J, "nac", b_des=B_DES, nac_space="joint")
    assert joint.G_tau[0, 1] == pytest.approx(G_joint[0, 1])


def test_designed_report_needs_a_quasi_static_passive_admittance() -> None:
    """Re eig(A) > 0 (test 3) but an indefinite symmetric part: the designed law realises A
    itself, so some stiff contact direction n sees nᵀ A n < 0 and the check fails at any scale."""
    A_bad = np.array([[0.01, 0.05, 0.0], [-0.001, 0.01, 0.0], [0.0, 0.0, 0.1]])
    assert np.all(np.linalg.eigvals(A_bad).real > 0)
    rep = stability_report(
        A_bad * 0.01, J, 1.8, "nac", b_des=B_DES, nac_admittance="designed", drive=plant_drive()
    )
    assert [c.name for c in rep.failures()] == ["min eig sym(A) (quasi-static admittance)"]
    assert rep.max_scale() == 0.0


def test_bad_designed_input() -> None:
    with pytest.raises(StabilityError, match="nac_admittance"):
        stability_report(A_S10, J, 1.8, "nac", b_des=B_DES, nac_admittance="both")
    with pytest.raises(StabilityError, match="b_des"):
        stability_report(A_S10, J, 1.8, "nac", nac_admittance="designed")
    with pytest.raises(StabilityError, match="inertia H"):
        nac_torque_feedback(A_S10, J, np.zeros(3), B_DES, K_V, 10.0)
    with pytest.raises(StabilityError, match="frequency"):
        nac_torque_feedback(A_S10, J, H, B_DES, K_V, 0.0)
    with pytest.raises(StabilityError, match="mode_frequency"):
        designed_nac_gain(A_S10, J, B_DES, mode_frequency=[50.0, -1.0, 50.0])
    with pytest.raises(ParamsError, match="max_stable_gain"):
        SequencerParams.from_values({"controller": "nac", "max_stable_gain": -1.0})
