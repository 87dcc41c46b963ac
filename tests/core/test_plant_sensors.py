"""JR3 channels, encoders, external push, torque limits and input checks of the plant."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fg_nodes.core.plant import (
    DECOUPLED_FULL_SCALE_COUNTS,
    ExternalPush,
    Jr3Model,
    PlantError,
    PlantParams,
    angles_from_counts,
    encoder_counts,
)
from fg_nodes.loaders import build_plant

FAR_BLOCK = (5.0, 5.0, 0.0)


@pytest.fixture(scope="module")
def jr3() -> Jr3Model:
    return Jr3Model.from_params(PlantParams())


def test_jr3_raw_roundtrip_within_quantization(jr3: Jr3Model) -> None:
    rng = np.random.default_rng(3)
    for _ in range(50):
        w = rng.uniform(-0.5, 0.5, 6) * jr3.full_scale
        raw = jr3.raw(w, None)
        assert raw.dtype == np.int64
        back = jr3.wrench_from_raw(raw)
        # rounding to 1 count, spread by the inverse coupling
        tol = 0.5 * np.abs(np.linalg.inv(jr3.coupling)).sum(axis=1) * jr3.resolution
        assert np.all(np.abs(back - w) <= tol + 1e-12)
    # coupling is real: a pure f_x load shows up on other raw channels
    raw = jr3.raw([100.0, 0, 0, 0, 0, 0], None) - jr3.raw([0.0] * 6, None)
    assert np.count_nonzero(raw) > 1
    # full scale maps to 16384 decoupled counts
    dec = np.linalg.solve(jr3.coupling, jr3.raw(jr3.full_scale, None) - jr3.offset)
    np.testing.assert_allclose(dec, DECOUPLED_FULL_SCALE_COUNTS, atol=1.0)


def test_jr3_saturates_at_adc_limit(jr3: Jr3Model) -> None:
    raw = jr3.raw(5.0 * jr3.full_scale, None)
    assert np.all(raw == jr3.adc_limit)
    raw = jr3.raw(-5.0 * jr3.full_scale, None)
    assert np.all(raw == -jr3.adc_limit)


def test_jr3_noise_is_seeded_and_has_the_configured_spread() -> None:
    p = PlantParams().replace(block_pose=FAR_BLOCK)
    a, b = build_plant(p), build_plant(p)
    c = build_plant(p.replace(noise_seed=99))
    ra, rb, rc = [], [], []
    for _ in range(1500):
        for plant, out in ((a, ra), (b, rb), (c, rc)):
            plant.step(p.servo_period, [0.0, 0.0, 0.0])
            out.append(plant.jr3_raw())
    assert np.array_equal(np.array(ra), np.array(rb))
    assert not np.array_equal(np.array(ra), np.array(rc))
    std = np.array(ra).std(axis=0)
    np.testing.assert_allclose(std, np.hypot(p.jr3_noise, 1 / math.sqrt(12)), rtol=0.15)
    # at rest the sensor reads the plate's weight on f_z
    w = a.jr3.wrench_from_raw(np.array(ra).mean(axis=0))
    assert w[2] == pytest.approx(-a.plate_mass * p.gravity, abs=0.05)
    assert np.abs(w[[0, 1, 5]]).max() < 0.02


def test_encoders_quantize_motor_angles() -> None:
    n = np.array([1024.0, 4096.0, 360.0])
    th = np.array([0.0, 1e-4, -1e-4])
    c = encoder_counts(th, n)
    assert c.tolist() == [0, 0, -1]
    rng = np.random.default_rng(5)
    for _ in range(100):
        a = rng.uniform(-7, 7, 3)
        k = encoder_counts(a, n)
        lo = angles_from_counts(k, n)
        assert np.all(lo <= a + 1e-15)
        assert np.all(a - lo < 2 * math.pi / n)
    p = PlantParams().replace(block_pose=FAR_BLOCK)
    plant = build_plant(p)
    for _ in range(100):
        plant.step(p.servo_period, [20.0, 5.0, 1.0])
    gt = plant.ground_truth()
    assert (
        plant.encoder_counts().tolist()
        == encoder_counts(gt.motor_angle, p.encoder_counts_per_rev).tolist()
    )
    assert np.all(np.abs(plant.encoder_angles() - gt.motor_angle) < 2 * math.pi / 262144)


def test_external_push_profile() -> None:
    push = ExternalPush(start=1.0, rate=2.0, peak=3.0, hold=0.5)
    assert push.magnitude(0.99) == 0.0
    assert push.magnitude(1.5) == pytest.approx(1.0)
    assert push.magnitude(2.4) == pytest.approx(2.8)
    assert push.magnitude(2.6) == pytest.approx(3.0)
    assert push.magnitude(2.99) == pytest.approx(3.0)
    assert push.magnitude(3.01) == 0.0
    p = PlantParams().replace(
        block_pose=FAR_BLOCK, push_start=0.0, push_rate=10.0, push_peak=5.0, push_direction=(0, 2)
    )
    plant = build_plant(p)
    for _ in range(200):
        plant.step(p.servo_period, [0.0, 0.0, 0.0])
    np.testing.assert_allclose(plant.ground_truth().external_force, [0.0, 2.0], atol=0.02)


def test_torque_limit_and_current_loop_lag() -> None:
    p = PlantParams().replace(block_pose=FAR_BLOCK, torque_bandwidth=(0.0, 10.0, 0.0))
    plant = build_plant(p)
    plant.step(p.servo_period, [1e4, 0.0, -1e4])
    gt = plant.ground_truth()
    assert gt.motor_torque[0] == pytest.approx(p.torque_limit[0])
    assert gt.motor_torque[2] == pytest.approx(-p.torque_limit[2])
    plant.reset()
    tau_lag = 1.0 / (2 * math.pi * 10.0)
    for _ in range(round(tau_lag / p.servo_period)):
        plant.step(p.servo_period, [0.0, 10.0, 0.0])
    assert plant.ground_truth().motor_torque[1] == pytest.approx(
        10.0 * (1 - math.exp(-1)), rel=0.03
    )


def test_step_rejects_bad_input() -> None:
    plant = build_plant(PlantParams().replace(block_pose=FAR_BLOCK))
    with pytest.raises(PlantError, match="dt"):
        plant.step(0.0, [0, 0, 0])
    with pytest.raises(PlantError, match="3 numbers"):
        plant.step(0.001, [0, 0])
    with pytest.raises(PlantError, match="finite"):
        plant.step(0.001, [0, math.inf, 0])


def test_step_length_other_than_servo_period_uses_the_same_substep() -> None:
    p = PlantParams().replace(block_pose=FAR_BLOCK)
    a, b = build_plant(p), build_plant(p)
    for _ in range(10):
        a.step(p.servo_period, [5.0, 5.0, 1.0])
    b.step(10 * p.servo_period, [5.0, 5.0, 1.0])
    np.testing.assert_allclose(a.ground_truth().q, b.ground_truth().q, atol=1e-12)
    assert a.time == pytest.approx(b.time)


def test_reset_validates_the_configuration() -> None:
    plant = build_plant(PlantParams())
    with pytest.raises(PlantError, match="3 joint angles"):
        plant.reset([0.0, 1.0])
    with pytest.raises(PlantError, match="finite"):
        plant.reset([0.0, math.nan, 0.0])
    q_far = np.array(plant.params.initial_configuration)
    plant.reset(q_far + np.array([0.0, 0.1, 0.0]))
    assert plant.time == 0.0
    assert np.allclose(plant.ground_truth().q, q_far + np.array([0.0, 0.1, 0.0]))
    # a pose with the fixels inside the block is refused and leaves the default start
    inside = None
    for q1 in np.linspace(-0.6, 0.2, 81):
        cand = q_far + np.array([q1 - q_far[0], 0.0, 0.0])
        f = plant.arm.fixture_pose(cand)
        if plant.block.penetration(f[0], f[1], 0.0)[0] > 0.01:
            inside = cand
            break
    assert inside is not None
    with pytest.raises(PlantError, match="into the block"):
        plant.reset(inside)
    np.testing.assert_allclose(plant.ground_truth().q, q_far)
