"""Stick/slip friction: breakaway at the static torque, no creep below it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fg_nodes.core.plant import ExternalPush, Plant, PlantParams, friction_velocity_update
from fg_nodes.loaders import build_plant

FAR_BLOCK = (5.0, 5.0, 0.0)


@pytest.fixture(scope="module")
def plant() -> Plant:
    return build_plant(PlantParams().replace(block_pose=FAR_BLOCK))


@pytest.mark.parametrize("joint", [0, 1, 2])
def test_torque_ramp_breaks_away_at_static_friction(plant: Plant, joint: int) -> None:
    plant.reset()
    p = plant.params
    T = p.servo_period
    rate = 2.0 * p.friction_static[joint]  # N·m/s: breakaway after ~0.5 s
    qm0 = plant.ground_truth().motor_angle.copy()
    tau_break = None
    for k in range(1, 800):
        tau = np.zeros(3)
        tau[joint] = rate * k * T
        plant.step(T, tau)
        gt = plant.ground_truth()
        if gt.motor_angle[joint] != qm0[joint]:
            tau_break = tau[joint]
            break
        # below breakaway nothing moves at all, not even by a rounding error
        assert np.array_equal(gt.motor_angle, qm0)
        assert gt.stuck == (True, True, True)
    assert tau_break is not None, "joint never broke away"
    # the torque that broke it loose is the static friction (within one ramp step)
    assert tau_break == pytest.approx(p.friction_static[joint], abs=rate * T * 1.01)
    # once sliding, friction drops to Coulomb: it accelerates under the same torque
    v = []
    for _ in range(50):
        tau = np.zeros(3)
        tau[joint] = tau_break
        plant.step(T, tau)
        v.append(plant.ground_truth().motor_velocity[joint])
    assert v[-1] > v[0] > 0.0


def test_no_creep_under_sub_breakaway_torque(plant: Plant) -> None:
    plant.reset()
    p = plant.params
    tau = 0.97 * np.array(p.friction_static)
    T = p.servo_period
    start = plant.encoder_counts()
    for _ in range(2000):
        plant.step(T, tau)
    gt = plant.ground_truth()
    assert np.array_equal(plant.encoder_counts(), start)
    assert np.array_equal(gt.motor_velocity, np.zeros(3))
    np.testing.assert_array_equal(gt.q, np.array(p.initial_configuration))


def test_endpoint_push_breakaway_force() -> None:
    """A slow hand push at the endpoint starts the arm moving when J^T F reaches τ_s."""
    params = PlantParams().replace(block_pose=FAR_BLOCK)
    plant = build_plant(params)
    d = np.array([0.6, -0.8])
    rate = 4.0
    plant.set_external_push(ExternalPush(start=0.0, rate=rate, peak=100.0, direction=(d[0], d[1])))
    J = plant.arm.jacobian(params.initial_configuration)
    tau_per_newton = np.abs(J[:2, :].T @ d)
    fs = np.array(params.friction_static)
    with np.errstate(divide="ignore"):
        f_joint = np.where(tau_per_newton > 1e-9, fs / tau_per_newton, np.inf)
    f_pred = float(np.min(f_joint))
    joint_pred = int(np.argmin(f_joint))
    T = params.servo_period
    qm0 = plant.ground_truth().motor_angle.copy()
    q_hist = []
    f_break = None
    for _ in range(int(2.0 * f_pred / rate / T)):
        plant.step(T, [0.0, 0.0, 0.0])
        gt = plant.ground_truth()
        q_hist.append(gt.q.copy())
        if not np.array_equal(gt.motor_angle, qm0):
            f_break = float(np.hypot(*gt.external_force))
            moved = int(np.argmax(np.abs(gt.motor_angle - qm0)))
            break
    assert f_break is not None
    assert moved == joint_pred
    assert f_break == pytest.approx(f_pred, rel=0.02)
    # before breakaway the links only deflect the drive springs: bounded, no drift
    q_arr = np.array(q_hist[: len(q_hist) // 2])
    kd = np.array(params.drive_stiffness)
    bound = (f_break * tau_per_newton) / kd * 1.5
    excess = np.abs(q_arr - q_arr[0]) - (bound + 1e-5)
    assert excess.max() <= 0.0, f"deflection exceeds the elastic bound by {excess.max():.2e} rad"


def test_friction_update_is_exactly_frictionless_with_zero_coefficients() -> None:
    v, stuck = 0.3, False
    for tau in (-5.0, -5.0, -5.0, 2.0):
        v_new, stuck, f = friction_velocity_update(v, stuck, tau, 0.5, 0.1, 0.0, 0.0, 0.0)
        assert v_new == pytest.approx(v + tau * 0.1 / 0.5)
        assert f == 0.0
        v = v_new
    # a sliding body that friction stops sticks exactly at rest
    v_new, stuck, f = friction_velocity_update(0.01, False, 0.0, 1.0, 0.01, 2.0, 3.0, 0.0)
    assert (v_new, stuck) == (0.0, True)
    assert f == pytest.approx(-1.0)
    assert math.isfinite(f)
