"""Accommodation control's realised admittance: the velocity loop adds J G_v⁻¹ Jᵀ to A.

A planar arm (constant J; link inertia plus rigidly coupled rotors, H) is driven by
AccommodationController, τ_m = G_v (J⁻¹ (v0 + A f_e) − ω), under a constant external
wrench. Quasi-statically G_v (J⁻¹ v_cmd − ω) + Jᵀ f_e = τ_friction, so the arm
settles at

    v = v0 + (A + J G_v⁻¹ Jᵀ) f_e − J G_v⁻¹ τ_friction

(m/s, rad/s): the finite velocity gain is a compliance of its own, and a joint's
Coulomb friction τ_c (N·m) costs it τ_c / G_v (rad/s) of the commanded velocity.
These are the two effects docs/alignment.md section 8 measures on the plant.
"""

from __future__ import annotations

import numpy as np
import pytest

from fg_nodes.core.control import AccommodationController, AccommodationParams

J = np.array([[-0.224, -0.37, 0.0], [0.463, 0.064, 0.0], [1.0, 1.0, 1.0]])
H_LINK = np.array([[3.8873, 0.7307, 0.0102], [0.7307, 0.9571, 0.0136], [0.0102, 0.0136, 0.0094]])
# rigidly coupled motor rotors (the plant's drive_inertia_ratio 1.5 x H_ii), kg m^2
H = H_LINK + 1.5 * np.diag(np.diag(H_LINK))
A = np.array([0.000365, 0.000285, 0.00395, 0.000199, 0.000961, 0.00221, 0.00393, 0.00209, 0.045])
V0 = 2.0 * np.array([-0.01, 0.02, 0.0])
G_V = np.array([126.0, 126.0, 20.0])


def _steady_twist(
    f_e: np.ndarray, coulomb: np.ndarray | None = None, seconds: float = 4.0
) -> tuple[np.ndarray, np.ndarray]:
    """Simulate H ω̇ = τ_m + Jᵀ f_e − τ_c sgn(ω) at 1 kHz; return (J ω, ω) at the end."""
    ctrl = AccommodationController(AccommodationParams.create(A, V0, G_V, n=3))
    tc = np.zeros(3) if coulomb is None else coulomb
    dt = 1e-3
    q = np.zeros(3)
    w = np.zeros(3)
    for _ in range(int(seconds / dt)):
        tau = ctrl.step(dt, q, w, f_e, J)
        w = w + dt * np.linalg.solve(H, tau + J.T @ f_e - tc * np.tanh(w / 1e-4))
        q = q + dt * w
    return J @ w, w


@pytest.mark.parametrize("f_e", [np.array([0.5, -1.0, 0.02]), np.array([-2.0, 3.0, -0.05])])
def test_the_velocity_loop_adds_its_own_compliance(f_e: np.ndarray) -> None:
    v, _ = _steady_twist(f_e)
    C = J @ np.diag(1.0 / G_V) @ J.T
    np.testing.assert_allclose(v, V0 + (A.reshape(3, 3) + C) @ f_e, atol=2e-6)
    # the loop's compliance is not negligible beside a stable A
    assert np.max(np.abs(C @ f_e)) > 0.2 * np.max(np.abs(A.reshape(3, 3) @ f_e))


def test_coulomb_friction_costs_tau_c_over_g_v_of_the_joint_velocity() -> None:
    f_e = np.zeros(3)
    coulomb = np.array([3.0, 2.0, 0.3])
    _, w_free = _steady_twist(f_e)
    v, w = _steady_twist(f_e, coulomb)
    moving = np.abs(w_free) > 2.0 * coulomb / G_V
    assert moving.any()
    deficit = (w_free - w) * np.sign(w_free)
    np.testing.assert_allclose(deficit[moving], (coulomb / G_V)[moving], rtol=0.02)
    assert np.linalg.norm(v - V0) > 1e-3
