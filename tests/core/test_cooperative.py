"""The cooperative insertion's pieces: frames, the arm's inverse kinematics, the hybrid
servo holding a force, DDC's prediction under a changing wrench, the task file."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fg_nodes.core.cooperative import (
    CooperativeSetup,
    HybridController,
    Mount,
    Segment,
    cooperative_setup_from_mapping,
    tip_ik,
)
from fg_nodes.core.mobile import DDCController, MobileArm, MobileParams, MobilePlant

ARM = MobileParams(payload=0.0)
STILL = (np.zeros(3), np.zeros(3))


def test_a_mirrored_mount_maps_poses_and_wrenches_both_ways() -> None:
    m = Mount(2.5, mirrored=True)
    w = m.to_world((1.0, 0.7, 0.2, 0.1, -0.3, 0.5))
    assert w.tolist() == pytest.approx([1.5, 0.7, math.pi - 0.2, -0.1, -0.3, -0.5])
    assert m.pose_to_robot(*w[:3]) == pytest.approx((1.0, 0.7, 0.2))
    f = np.array([3.0, -4.0, 0.25])
    assert m.wrench_to_robot(m.wrench_to_robot(f)).tolist() == f.tolist()
    assert Mount().to_world((1.0, 2.0, 0.3, 0, 0, 0))[:3].tolist() == [1.0, 2.0, 0.3]


def test_the_segment_is_a_uniform_bar_of_the_papers_mass_and_inertia() -> None:
    s = Segment()
    assert s.mass * s.length**2 / 12.0 == pytest.approx(0.21)
    assert s.length == pytest.approx(1.1225, abs=1e-4)
    with pytest.raises(ValueError, match="segment inertia"):
        Segment(inertia=0.0)


@pytest.mark.parametrize("vehicle", [(0.0, 0.0, 0.0), (0.003, -0.002, 0.004)])
def test_tip_ik_puts_the_tip_where_asked(vehicle: tuple[float, float, float]) -> None:
    arm = MobileArm(ARM)
    target = (1.14, 1.18, -0.1)
    theta = tip_ik(ARM, vehicle, *target)
    got = arm.tip_pose(np.concatenate([vehicle, theta]))
    assert got[:2].tolist() == pytest.approx(target[:2], abs=1e-12)
    assert math.remainder(got[2] - target[2], 2 * math.pi) == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(ValueError, match="out of the arm's reach"):
        tip_ik(ARM, vehicle, 3.0, 1.0, 0.0)


def test_the_hybrid_servo_holds_its_force_against_a_spring() -> None:
    """The slave's force law (Table 1's K_fp, K_fi) pressing up into a stiff spring above its
    tip: the force it applies settles on the set point, from the plant's dynamics."""
    arm = MobileArm(ARM)
    theta0 = tip_ik(ARM, arm.rest_pose(np.zeros(3)), 1.2, 1.0, 0.0)
    plant = MobilePlant(arm, lambda t: STILL, theta0)
    c = HybridController(arm, theta0.copy(), f_des=np.array([0.0, 12.0, 0.0]), ddc=True)
    c.rest_attitude = float(plant.q[2])
    anchor = plant.tip_state()[:2] + np.array([0.0, 0.002])  # the spring's end, 2 mm up
    k, damp = 5.0e3, 50.0
    pushed = []
    for _ in range(2000):
        s = plant.tip_state()
        # the spring pushes the tip down when the tip presses past its end
        fy = -max(0.0, k * (s[1] - anchor[1])) - (damp * s[4] if s[1] > anchor[1] else 0.0)
        w = np.array([0.0, fy, 0.0])
        imu = plant.measure()
        tau = c.torque(1e-3, plant.q[3:], plant.v[3:], plant.a[3:], imu[:3], imu[3:6], imu[6:], w)
        plant.step(tau, w)
        pushed.append(-fy)
    assert np.mean(pushed[-200:]) == pytest.approx(12.0, abs=0.2)
    assert np.ptp(pushed[-200:]) < 0.5


def _worst_joint_error(correct: bool) -> float:
    """The largest |q̈ − a_cmd| of the arm (rad/s²) under DDC with a wrench that steps every
    period; ``correct`` false drops DDC's knowledge of the last period's wrench."""
    arm = MobileArm(ARM)
    theta0 = tip_ik(ARM, arm.rest_pose(np.zeros(3)), 1.2, 1.0, 0.0)
    plant = MobilePlant(arm, lambda t: STILL, theta0)
    c = DDCController(arm, theta0 + 0.01, ddc=True)
    c.rest_attitude = float(plant.q[2])
    worst = 0.0
    for k in range(300):
        w = np.array([30.0 * math.sin(0.7 * k), 20.0 * math.cos(1.3 * k), 0.0])
        imu = plant.measure()
        a_cmd = c.command(1e-3, c.theta_d, plant.q[3:], plant.v[3:])
        if not correct:
            c.last_wrench = None
        tau = c.torque(1e-3, plant.q[3:], plant.v[3:], plant.a[3:], imu[:3], imu[3:6], imu[6:], w)
        plant.step(tau, w)
        if k > 5:
            worst = max(worst, float(np.abs(plant.a[3:] - a_cmd).max()))
    return worst


def test_ddc_with_a_changing_wrench_gives_the_commanded_joint_acceleration() -> None:
    """DDC's prediction carries the change of the wrench on the vehicle: under a wrench that
    steps every period the joints follow the commanded acceleration some thirty times
    closer than a prediction that takes the last period's wrench to hold."""
    ours, stale = _worst_joint_error(True), _worst_joint_error(False)
    assert ours < stale / 20.0
    assert ours < 3.0


def test_the_task_file_reads_and_names_what_is_wrong() -> None:
    doc = {"stage": {"slant_deg": 6.0}, "task": {"base_distance": 2.5}}
    su = cooperative_setup_from_mapping(doc)
    assert su.stage.slant == pytest.approx(math.radians(6.0))
    assert su == CooperativeSetup()
    with pytest.raises(ValueError, match="unknown section"):
        cooperative_setup_from_mapping({"stages": {}})
    with pytest.raises(ValueError, match=r"grasp: unknown key\(s\) \['stiff'\]"):
        cooperative_setup_from_mapping({"grasp": {"stiff": 1.0}})
    with pytest.raises(ValueError, match="task: start must be"):
        cooperative_setup_from_mapping({"task": {"start": [0.0]}})
    with pytest.raises(ValueError, match="stage slant"):
        cooperative_setup_from_mapping({"stage": {"slant_deg": 60.0}})
