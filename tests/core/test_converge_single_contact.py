"""Quasi-static motion on one fixel: why the default strategy turns more than it slides."""

from __future__ import annotations

import numpy as np
import pytest

from fg_nodes.core.accommodation import AccommodationDesignError, single_contact_motion

A0 = np.array([0.0005, 0.00028, 0.006, 0.000135, 0.000115, 0.0007, 0.006, 0.0036, 0.08]).reshape(
    3, 3
)
V0 = np.array([-0.01, 0.02, 0.0])
LEVER = np.array([-0.05, 0.0])  # fixel 1 relative to the fixture origin at yaw 0, m


def _normal(tilt: float) -> np.ndarray:
    return np.array([np.sin(tilt), -np.cos(tilt)])


def test_contact_is_kept_and_force_is_positive() -> None:
    for tilt in (0.0, 0.06):
        for mu in (0.0, 0.05):
            m = single_contact_motion(A0, V0, LEVER, _normal(tilt), mu)
            n = _normal(tilt)
            point = m.twist[:2] + m.twist[2] * np.array([-LEVER[1], LEVER[0]])
            assert abs(n @ point) < 1e-12  # the fixel neither leaves nor enters the face
            assert m.normal_force > 0.0


def test_the_motion_does_not_depend_on_the_magnitude_of_A() -> None:
    a = single_contact_motion(A0, V0, LEVER, _normal(0.06), 0.05)
    b = single_contact_motion(180.0 * A0, V0, LEVER, _normal(0.06), 0.05)
    np.testing.assert_allclose(b.twist, a.twist, atol=1e-12)
    assert b.normal_force == pytest.approx(a.normal_force / 180.0)


def test_tilt_and_friction_stop_the_slide_of_the_default_design() -> None:
    free = single_contact_motion(A0, V0, LEVER, _normal(0.0), 0.0)
    assert free.slide == pytest.approx(-0.006) and free.twist[2] == pytest.approx(0.08)
    tilted = single_contact_motion(A0, V0, LEVER, _normal(0.06), 0.0)
    rough = single_contact_motion(A0, V0, LEVER, _normal(0.0), 0.05)
    for m in (tilted, rough):
        assert abs(m.slide) < 0.3 * abs(free.slide)
        assert m.twist[2] > 1.5 * free.twist[2]


def test_bad_input_is_named() -> None:
    with pytest.raises(AccommodationDesignError, match="normal"):
        single_contact_motion(A0, V0, LEVER, [0.0, 0.0])
    with pytest.raises(AccommodationDesignError, match="friction"):
        single_contact_motion(A0, V0, LEVER, _normal(0.0), -0.1)
    with pytest.raises(AccommodationDesignError, match="3×3"):
        single_contact_motion(np.eye(2), V0, LEVER, _normal(0.0))
    with pytest.raises(AccommodationDesignError, match="compliance"):
        single_contact_motion(np.zeros((3, 3)), V0, LEVER, _normal(0.0))
