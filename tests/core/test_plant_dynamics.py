"""Plant dynamics against an independent rigid-body integration, and energy conservation."""

from __future__ import annotations

import numpy as np

from fg_nodes.core.kinematics import ArmModel
from fg_nodes.core.plant import PlantParams
from fg_nodes.loaders import build_plant

ZERO3 = (0.0, 0.0, 0.0)
FAR_BLOCK = (5.0, 5.0, 0.0)


def _rk4_rigid(arm: ArmModel, Jm: np.ndarray, q0: np.ndarray, torques: np.ndarray, T: float):
    """RK4 of (H(q) + diag(J_m)) q̈ = τ − C(q, q̇)q̇ at step 1e-4 s, τ held per servo tick T."""
    h = 1e-4
    sub = round(T / h)

    def f(x: np.ndarray, tau: np.ndarray) -> np.ndarray:
        q, qd = x[:3], x[3:]
        M = arm.inertia(q) + np.diag(Jm)
        qdd = np.linalg.solve(M, tau - arm.bias_torques(q, qd))
        return np.concatenate([qd, qdd])

    x = np.concatenate([q0, np.zeros(3)])
    out = []
    for tau in torques:
        for _ in range(sub):
            k1 = f(x, tau)
            k2 = f(x + 0.5 * h * k1, tau)
            k3 = f(x + 0.5 * h * k2, tau)
            k4 = f(x + h * k3, tau)
            x = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        out.append(x.copy())
    return np.array(out)


def test_free_motion_matches_rigid_rk4_with_stiff_drives() -> None:
    params = PlantParams().replace(
        friction_coulomb=ZERO3,
        friction_static=ZERO3,
        friction_viscous=ZERO3,
        drive_stiffness=(1.0e6, 2.0e5, 2.0e3),
        drive_damping=(960.0, 200.0, 2.0),
        block_pose=FAR_BLOCK,
    )
    plant = build_plant(params)
    rng = np.random.default_rng(7)
    T = params.servo_period
    n = 500  # 0.5 s
    seg = rng.uniform(-1, 1, size=(10, 3)) * np.array([20.0, 5.0, 0.2])
    torques = np.repeat(seg, n // 10, axis=0)
    q_plant = []
    for tau in torques:
        plant.step(T, tau)
        q_plant.append(plant.ground_truth().q)
    ref = _rk4_rigid(
        plant.arm, plant.motor_inertia, np.array(params.initial_configuration), torques, T
    )
    err = np.abs(np.array(q_plant) - ref[:, :3])
    travel = np.abs(ref[-1, :3] - ref[0, :3])
    assert np.all(travel > 0.05)  # the arm really moved
    assert err.max() < 1e-4, f"max joint error {err.max():.2e} rad"
    gt = plant.ground_truth()
    np.testing.assert_allclose(gt.qdot, ref[-1, 3:], atol=2e-3)
    # the motors follow the links through the stiff couplings
    np.testing.assert_allclose(gt.motor_angle, gt.q, atol=1e-4)


def test_energy_conserved_without_friction_and_damping() -> None:
    params = PlantParams().replace(
        friction_coulomb=ZERO3,
        friction_static=ZERO3,
        friction_viscous=ZERO3,
        drive_damping=ZERO3,
        jr3_damping_force=0.0,
        jr3_damping_torque=0.0,
        block_pose=FAR_BLOCK,
    )
    plant = build_plant(params)
    T = params.servo_period
    for _ in range(200):  # spin up, exciting the drive and JR3 modes
        plant.step(T, [20.0, -5.0, 0.02])
    E = []
    for _ in range(3000):  # 3 s of free motion
        plant.step(T, [0.0, 0.0, 0.0])
        E.append(plant.energy())
        q = plant.ground_truth().q
        assert np.all(q > plant.model.lowerPositionLimit)  # no end stop touched
        assert np.all(q < plant.model.upperPositionLimit)
    E_arr = np.array(E)
    e0 = E_arr[0]
    assert e0 > 1.0  # joules: a real motion
    t = np.arange(len(E_arr)) * T
    slope = np.polyfit(t, E_arr, 1)[0]
    drift_per_minute = abs(slope) * 60.0 / e0
    spread = (E_arr.max() - E_arr.min()) / e0
    assert drift_per_minute < 1e-3, f"energy drift {drift_per_minute:.2e} per simulated minute"
    assert spread < 5e-4, f"energy fluctuation {spread:.2e}"


def test_end_stop_holds_the_joint_at_its_limit() -> None:
    plant = build_plant(PlantParams().replace(block_pose=FAR_BLOCK))
    hi = float(plant.model.upperPositionLimit[2])
    for _ in range(3000):
        plant.step(plant.params.servo_period, [0.0, 0.0, 1.0])
    gt = plant.ground_truth()
    assert hi < gt.q[2] < hi + 0.02  # rests on the stop, a few mrad into it
    assert abs(gt.qdot[2]) < 1e-6
