"""Fixels pressed into the block settle to the analytic static contact forces."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from fg_nodes.core.plant import Block, Plant, PlantConfigError, PlantParams
from fg_nodes.loaders import build_plant
from fg_nodes.paths import config_path

ZERO3 = (0.0, 0.0, 0.0)


def _plant_touching_face(**extra: object) -> Plant:
    """Block aligned with the start fixture frame; its +x face just touches fixels 2 and 3."""
    base = PlantParams()
    r = base.fixel_radius
    probe = build_plant(base.replace(block_pose=(5.0, 5.0, 0.0), **extra))
    x, y, th = probe.ground_truth().fixture_pose
    c, s = math.cos(th), math.sin(th)
    lx, ly = -r - 1e-6, 0.02  # corner in fixture coordinates
    block = (x + c * lx - s * ly, y + s * lx + c * ly, th)
    return build_plant(
        base.replace(
            block_pose=block,
            block_size=(0.10, 0.12),
            friction_coulomb=ZERO3,
            friction_static=ZERO3,
            friction_viscous=ZERO3,
            jr3_noise=(0.0,) * 6,
            **extra,
        )
    )


def test_constant_torque_settles_to_static_contact_force() -> None:
    plant = _plant_touching_face()
    p = plant.params
    F = 40.0  # N, total push into the face, shared by fixels 2 and 3
    # wrench ON the robot from the block: +x at (0, 0.05) and (0, 0.10), fixture frame
    th = plant.ground_truth().fixture_pose[2]
    c, s = math.cos(th), math.sin(th)
    fx, fy = c * F, s * F
    mz = -(0.05 + 0.10) * F / 2  # fixture-frame moment about the fixture origin
    w_des = np.array([fx, fy, mz])
    q0 = np.array(p.initial_configuration)
    tau = -plant.arm.jacobian(q0).T @ w_des
    T = p.servo_period
    for _ in range(2500):
        plant.step(T, tau)
    gt = plant.ground_truth()
    assert gt.contact_flags == (False, True, True)
    np.testing.assert_allclose(gt.contact_normal_forces[1:], [F / 2, F / 2], rtol=0.01)
    # penetration is the static spring compression f/k, and stays tiny
    np.testing.assert_allclose(gt.penetration[1:], F / 2 / p.contact_stiffness, rtol=0.01)
    assert gt.penetration.max() < 2e-5  # m, at 40 N
    # the JR3 carries the contact wrench; decoded raw channels agree to the A/D resolution
    np.testing.assert_allclose(gt.wrench_base, w_des, rtol=0.01, atol=0.05)
    ws = plant.jr3.wrench_from_raw(plant.jr3_raw())
    wb = np.array([c * ws[0] - s * ws[1], s * ws[0] + c * ws[1], ws[5]])
    np.testing.assert_allclose(wb, w_des, rtol=0.01, atol=0.05)
    # at rest: no sliding along the face
    assert np.abs(gt.fixture_twist).max() < 1e-4


def test_a_plate_off_the_sensor_axis_carries_the_static_load(tmp_path: Path) -> None:
    """The fixture frame may sit off the sensor's axis (the plate attached off its fixel
    origin): the contacts still carry the analytic static load of a torque τ = −Jᵀ w, and
    the JR3 reads that load about its own axis, w's moment moved there."""
    text = config_path("adeptone.urdf").read_text()
    off = re.sub(
        r'(<joint name="jr3_to_fixture".*?<origin xyz=")0 0 (-0.02")',
        r"\g<1>0.0167 -0.05 \g<2>",
        text,
        flags=re.S,
    )
    assert off != text
    urdf = tmp_path / "offset.urdf"
    urdf.write_text(off)
    plant = _plant_touching_face(urdf=str(urdf))
    p = plant.params
    F = 40.0
    th = plant.ground_truth().fixture_pose[2]
    c, s = math.cos(th), math.sin(th)
    w_des = np.array([c * F, s * F, -(0.05 + 0.10) * F / 2])
    q0 = np.array(p.initial_configuration)
    tau = -plant.arm.jacobian(q0).T @ w_des
    for _ in range(2500):
        plant.step(p.servo_period, tau)
    gt = plant.ground_truth()
    assert gt.contact_flags == (False, True, True)
    np.testing.assert_allclose(gt.contact_normal_forces[1:], [F / 2, F / 2], rtol=0.01)
    np.testing.assert_allclose(gt.contact_wrench_base, w_des, rtol=0.01, atol=0.05)
    # the sensor, 5 cm along the fixture's y and 1.7 cm back along x, reads the moment
    # of the same forces about its own axis
    sensor = gt.sensor_pose[:2] - gt.fixture_pose[:2]
    np.testing.assert_allclose(np.hypot(*sensor), math.hypot(0.0167, 0.05), atol=2e-5)
    m_sensor = w_des[2] - (sensor[0] * w_des[1] - sensor[1] * w_des[0])
    np.testing.assert_allclose(gt.wrench_base, [*w_des[:2], m_sensor], rtol=0.01, atol=0.05)


def test_a_viscoelastic_sheath_creeps_under_a_held_load() -> None:
    """A standard linear solid: loaded through a constant torque, each contact still
    carries its share of the load (statics), while the indentation creeps from the
    elastic F/k to F/((1 - r) k) with the time constant τ/(1 - r)."""
    r, tau_r = 0.3, 1.0
    plant = _plant_touching_face(contact_relaxation=r, contact_relaxation_time=tau_r)
    p = plant.params
    F = 40.0
    th = plant.ground_truth().fixture_pose[2]
    c, s = math.cos(th), math.sin(th)
    w_des = np.array([c * F, s * F, -(0.05 + 0.10) * F / 2])
    tau = -plant.arm.jacobian(np.array(p.initial_configuration)).T @ w_des
    elastic = F / 2 / p.contact_stiffness
    pen: dict[int, float] = {}
    for k in range(1, 8001):
        plant.step(p.servo_period, tau)
        if k in (2000, 4000):
            pen[k] = float(plant.ground_truth().penetration[1])
    gt = plant.ground_truth()
    np.testing.assert_allclose(gt.contact_normal_forces[1:], [F / 2] * 2, rtol=0.01)
    final = elastic / (1.0 - r)
    np.testing.assert_allclose(gt.penetration[1:], final, rtol=0.015)
    # between 2 s and 4 s the creep left closes as exp(-t (1 - r) / tau)
    assert elastic < pen[2000] < pen[4000] < final
    ratio = (final - pen[4000]) / (final - pen[2000])
    assert ratio == pytest.approx(math.exp(-2.0 * (1.0 - r) / tau_r), rel=0.15)


def test_contact_breaks_when_pulled_away() -> None:
    plant = _plant_touching_face()
    T = plant.params.servo_period
    q0 = np.array(plant.params.initial_configuration)
    J = plant.arm.jacobian(q0)
    th = plant.ground_truth().fixture_pose[2]
    into_face = np.array([-math.cos(th), -math.sin(th), 0.0])  # force the robot applies
    for _ in range(500):
        plant.step(T, J.T @ (20.0 * into_face))
    gt = plant.ground_truth()
    assert gt.contact_flags[1] or gt.contact_flags[2]
    assert gt.contact_normal_forces.sum() > 5.0
    for _ in range(300):
        plant.step(T, J.T @ (-20.0 * into_face))
    gt = plant.ground_truth()
    assert gt.contact_flags == (False, False, False)
    assert np.all(gt.contact_normal_forces == 0.0)
    assert np.all(gt.penetration == 0.0)


def test_block_penetration_geometry() -> None:
    b = Block(1.0, 2.0, math.pi / 2, 0.2, 0.1)  # x axis of the block along +y of base
    # a circle right of the +x face (which faces +y in base) by 3 mm, radius 5 mm
    pen, nx, ny = b.penetration(1.0 - 0.05, 2.0 + 0.003, 0.005)
    assert pen == pytest.approx(0.002)
    assert (nx, ny) == pytest.approx((0.0, 1.0), abs=1e-12)
    # deep inside: pushed out through the nearest face
    pen, nx, ny = b.penetration(1.0 - 0.02, 2.0 - 0.01, 0.005)
    assert pen == pytest.approx(0.015)
    assert (nx, ny) == pytest.approx((0.0, 1.0), abs=1e-12)
    # far away: no contact
    assert b.penetration(3.0, 3.0, 0.005)[0] < 0


def test_block_overlapping_start_pose_is_rejected() -> None:
    base = PlantParams()
    probe = build_plant(base.replace(block_pose=(5.0, 5.0, 0.0)))
    x, y, th = probe.ground_truth().fixture_pose
    with pytest.raises(PlantConfigError, match="block_pose") as ei:
        build_plant(base.replace(block_pose=(x + 0.01, y + 0.01, th)))
    assert ei.value.parameter == "block_pose"


def test_default_block_gives_section_5_2_misalignment() -> None:
    """Moving the plate along v0 = (-0.01, 0.02) m/s, fixel 1 touches first, ~4 cm off."""
    p = PlantParams()
    plant = build_plant(p)
    x, y, th = plant.ground_truth().fixture_pose
    r = p.fixel_radius
    v = np.array([-0.01, 0.02])
    first = None
    for k in range(4000):
        t = k * 1e-3
        for i in range(3):
            lx, ly = p.fixel_positions[2 * i], p.fixel_positions[2 * i + 1]
            px = x + math.cos(th) * lx - math.sin(th) * ly + v[0] * t
            py = y + math.sin(th) * lx + math.cos(th) * ly + v[1] * t
            if plant.block.penetration(px, py, r)[0] > 0 and first is None:
                first = (i, t, np.array([px, py]))
        if first is not None:
            break
    assert first is not None
    i, t, pos = first
    assert i == 0
    assert 0.8 < t < 2.0
    # converged fixel 1 position: on the -y face, r outside it, one spacing from the corner
    bx, by, bth = p.block_pose
    cb, sb = math.cos(bth), math.sin(bth)
    conv = np.array([bx, by]) + np.array([cb * (-0.05 + r) + sb * r, sb * (-0.05 + r) - cb * r])
    assert 0.03 < np.linalg.norm(pos - conv) < 0.05
