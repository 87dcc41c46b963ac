"""ArmModel against closed-form two-link kinematics, finite differences and an
independent kinetic-energy sum over the URDF bodies."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest

from fg_nodes.core.kinematics import ArmModel, KinematicsError
from fg_nodes.loaders import load_arm
from fg_nodes.paths import config_path

L1, L2 = 0.425, 0.375


@pytest.fixture(scope="module")
def arm() -> ArmModel:
    return load_arm()


def _random_qs(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform([-2.5, -2.5, -3.0], [2.5, 2.5, 3.0], size=(n, 3))


def test_link_lengths(arm: ArmModel) -> None:
    assert arm.link_lengths == pytest.approx((L1, L2), abs=1e-12)


def test_planar_fk_matches_closed_form(arm: ArmModel) -> None:
    for q in _random_qs(50, 1):
        x = L1 * math.cos(q[0]) + L2 * math.cos(q[0] + q[1])
        y = L1 * math.sin(q[0]) + L2 * math.sin(q[0] + q[1])
        th = math.remainder(q[0] + q[1] + q[2], 2 * math.pi)
        for pose in (arm.fixture_pose(q), arm.sensor_pose(q)):
            assert pose[:2] == pytest.approx([x, y], abs=1e-12)
            assert math.remainder(pose[2] - th, 2 * math.pi) == pytest.approx(0.0, abs=1e-12)


def test_jacobian_matches_finite_differences(arm: ArmModel) -> None:
    h = 1e-6
    for q in _random_qs(30, 2):
        for frame in ("fixture", "jr3", "link2"):
            J = arm.frame_jacobian(q, frame)
            Jfd = np.zeros((3, 3))
            for k in range(3):
                dq = np.zeros(3)
                dq[k] = h
                p1, p0 = arm.frame_pose(q + dq, frame), arm.frame_pose(q - dq, frame)
                d = p1 - p0
                d[2] = math.remainder(d[2], 2 * math.pi)
                Jfd[:, k] = d / (2 * h)
            np.testing.assert_allclose(J, Jfd, atol=1e-8)
        np.testing.assert_allclose(arm.jacobian(q), arm.frame_jacobian(q, "fixture"))


def _urdf_bodies() -> dict[str, tuple[float, np.ndarray, np.ndarray]]:
    """Parse link inertials straight from the URDF XML (independent of pinocchio)."""
    root = ET.parse(config_path("adeptone.urdf")).getroot()
    out = {}
    for link in root.findall("link"):
        inert = link.find("inertial")
        assert inert is not None
        m = float(inert.find("mass").attrib["value"])  # type: ignore[union-attr]
        c = np.array([float(v) for v in inert.find("origin").attrib["xyz"].split()])  # type: ignore[union-attr]
        a = inert.find("inertia").attrib  # type: ignore[union-attr]
        I = np.array(
            [
                [float(a["ixx"]), float(a["ixy"]), float(a["ixz"])],
                [float(a["ixy"]), float(a["iyy"]), float(a["iyz"])],
                [float(a["ixz"]), float(a["iyz"]), float(a["izz"])],
            ]
        )
        out[link.attrib["name"]] = (m, c, I)
    return out


def _kinetic_energy_fd(arm: ArmModel, q: np.ndarray, qd: np.ndarray) -> float:
    """½ Σ (m |v_c|² + ωᵀ I ω) with body velocities from finite differences of placements."""
    bodies = _urdf_bodies()
    h = 1e-6
    ke = 0.0
    for name, (m, c, I) in bodies.items():
        if name == "base_link":
            continue
        Mp = arm.frame_placement(q + h * qd, name)
        Mm = arm.frame_placement(q - h * qd, name)
        M0 = arm.frame_placement(q, name)
        v = (Mp.act(c) - Mm.act(c)) / (2 * h)
        dR = (Mp.rotation - Mm.rotation) / (2 * h)
        W = dR @ M0.rotation.T
        w = np.array([W[2, 1], W[0, 2], W[1, 0]])
        Iw = M0.rotation @ I @ M0.rotation.T
        ke += 0.5 * m * float(v @ v) + 0.5 * float(w @ Iw @ w)
    return ke


def test_inertia_matches_independent_kinetic_energy(arm: ArmModel) -> None:
    for q in _random_qs(8, 3):
        H = arm.inertia(q)
        assert np.allclose(H, H.T)
        assert np.all(np.linalg.eigvalsh(H) > 0)
        E = np.eye(3)
        Hke = np.zeros((3, 3))
        for i in range(3):
            Hke[i, i] = 2 * _kinetic_energy_fd(arm, q, E[i])
        for i in range(3):
            for j in range(i + 1, 3):
                kij = _kinetic_energy_fd(arm, q, E[i] + E[j])
                Hke[i, j] = Hke[j, i] = kij - 0.5 * (Hke[i, i] + Hke[j, j])
        np.testing.assert_allclose(H, Hke, rtol=1e-6, atol=1e-8)


def test_inertia_consistent_with_rnea(arm: ArmModel) -> None:
    rng = np.random.default_rng(4)
    for q in _random_qs(10, 4):
        qdd = rng.normal(size=3)
        tau = pin.rnea(arm.model, arm.model.createData(), q, np.zeros(3), qdd)
        np.testing.assert_allclose(arm.inertia(q) @ qdd, tau, atol=1e-10)


def test_joint3_lock_changes_nothing_planar_but_is_validated() -> None:
    a = load_arm(joint3_position=-0.1)
    b = load_arm()
    q = np.array([0.3, 1.1, -0.4])
    np.testing.assert_allclose(a.fixture_pose(q), b.fixture_pose(q), atol=1e-12)
    np.testing.assert_allclose(a.inertia(q), b.inertia(q), atol=1e-12)
    with pytest.raises(KinematicsError, match="joint3_position"):
        load_arm(joint3_position=0.5)


def test_bad_inputs_raise(arm: ArmModel, tmp_path) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(KinematicsError, match=r"shape \(3,\)"):
        arm.fixture_pose([0.0, 1.0])
    with pytest.raises(KinematicsError, match="finite"):
        arm.jacobian([0.0, math.nan, 0.0])
    with pytest.raises(KinematicsError, match="unknown frame"):
        arm.frame_pose([0, 0, 0], "nope")
    with pytest.raises(KinematicsError, match="does not exist"):
        load_arm(tmp_path / "missing.urdf")
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='base_link'/></robot>")
    with pytest.raises(KinematicsError, match="joint1"):
        load_arm(bad)
    with pytest.raises(AttributeError, match="immutable"):
        arm.joint3_position = 1.0  # type: ignore[misc]
