"""Fixel unit wrenches, determinism, twist classification and geometry files."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fg_nodes.core.fixels import (
    Fixel,
    FixelError,
    GeometryFileError,
    NonDeterministicGeometryError,
    TwistClass,
    check_nominal_twist,
    classify_twist,
    is_deterministic,
    nominal_twist_basis,
    require_deterministic,
    unit_wrench,
    wrench_matrix,
)
from fg_nodes.loaders import load_geometry
from fg_nodes.paths import config_path

finite = st.floats(-5.0, 5.0, allow_nan=False)


def penetration_rate(fixel: Fixel, v: np.ndarray, dt: float = 1e-6) -> float:
    """Rate (m/s) at which the robot-mounted fixel point moves into the block.

    The block pushes the robot along n, so it occupies the half plane on the −n
    side of the contact point. Move the robot rigidly by the twist for dt and
    measure how far the contact point went into that half plane.
    """
    cx, cy = fixel.position
    vx, vy, wz = v
    # rigid-body motion of the point (cx, cy) under a twist about the origin
    c = np.array([cx, cy])
    th = wz * dt
    R = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
    moved = R @ c + np.array([vx, vy]) * dt
    n = np.array(fixel.normal)
    return float(-(n @ (moved - c)) / dt)


def test_appendix_a_wrenches_from_positions() -> None:
    geo = load_geometry(config_path("geometry/thesis.yaml"))
    W = geo.W
    np.testing.assert_allclose(W[:, 0], [0, -1, 1])
    np.testing.assert_allclose(W[:, 1], [1, 0, -1])
    np.testing.assert_allclose(W[:, 2], [1, 0, -2])
    assert geo.spacing == pytest.approx(0.05)
    assert geo.moment_scale == pytest.approx(20.0)
    assert geo.is_deterministic()


@settings(max_examples=60, deadline=None, derandomize=True)
@given(finite, finite, st.floats(0, 2 * math.pi))
def test_moment_is_planar_cross_product(x: float, y: float, ang: float) -> None:
    f = Fixel((x, y), (math.cos(ang), math.sin(ang)))
    w = unit_wrench(f)
    expected = np.cross([x, y, 0.0], [w[0], w[1], 0.0])[2]
    assert w[2] == pytest.approx(expected, abs=1e-12)
    assert math.hypot(w[0], w[1]) == pytest.approx(1.0)


def test_normal_is_normalised_and_bad_fixels_rejected() -> None:
    f = Fixel((1.0, 2.0), (3.0, 4.0))
    assert f.normal == pytest.approx((0.6, 0.8))
    with pytest.raises(FixelError, match="non-zero"):
        Fixel((0.0, 0.0), (0.0, 0.0))
    with pytest.raises(FixelError, match="finite"):
        Fixel((math.nan, 0.0), (1.0, 0.0))
    with pytest.raises(FixelError, match=r"shape \(2,\)"):
        Fixel((0.0, 0.0, 1.0), (1.0, 0.0))  # type: ignore[arg-type]
    with pytest.raises(FixelError, match="3×n"):
        is_deterministic(np.eye(2))


def test_nondeterministic_file_has_rank_two() -> None:
    geo = load_geometry(config_path("geometry/nondeterministic.yaml"))
    assert not geo.is_deterministic()
    assert np.linalg.matrix_rank(geo.W) == 2
    with pytest.raises(NonDeterministicGeometryError, match="rank W = 2"):
        require_deterministic(geo.W)
    with pytest.raises(NonDeterministicGeometryError, match="exactly 3 fixels"):
        require_deterministic(geo.W[:, :2])


@settings(max_examples=100, deadline=None, derandomize=True)
@given(finite, finite, st.floats(0, 2 * math.pi), finite, finite, finite)
def test_classification_matches_penetration(
    x: float, y: float, ang: float, vx: float, vy: float, wz: float
) -> None:
    """Contrary ⇔ the robot's contact point moves into the block (kinematic check)."""
    f = Fixel((x, y), (math.cos(ang), math.sin(ang)))
    v = np.array([vx, vy, wz])
    rate = penetration_rate(f, v)
    cls = classify_twist(v, f, tol=1e-6)
    if rate > 1e-4:
        assert cls is TwistClass.CONTRARY
    elif rate < -1e-4:
        assert cls is TwistClass.REPELLING


@settings(max_examples=50, deadline=None, derandomize=True)
@given(finite, finite, st.floats(0, 2 * math.pi), st.floats(-3, 3))
def test_rotation_about_contact_and_sliding_are_reciprocal(
    x: float, y: float, ang: float, w: float
) -> None:
    f = Fixel((x, y), (math.cos(ang), math.sin(ang)))
    # twist of a rotation w about the contact point (x, y)
    assert classify_twist([y * w, -x * w, w], f, tol=1e-9) is TwistClass.RECIPROCAL
    tx, ty = -f.normal[1], f.normal[0]
    assert classify_twist([tx, ty, 0.0], f, tol=1e-9) is TwistClass.RECIPROCAL
    assert classify_twist([-f.normal[0], -f.normal[1], 0.0], f) is TwistClass.CONTRARY
    assert classify_twist([f.normal[0], f.normal[1], 0.0], f) is TwistClass.REPELLING


def test_nominal_twist_basis_and_thesis_v0() -> None:
    geo = load_geometry()
    W = geo.W
    Bv = nominal_twist_basis(W)
    for k in range(3):
        for i, f in enumerate(geo.fixels):
            cls = classify_twist(Bv[:, k], f)
            assert cls is (TwistClass.CONTRARY if i == k else TwistClass.RECIPROCAL)
    rng = np.random.default_rng(7)
    for _ in range(50):
        beta = rng.uniform(0.01, 1.0, 3)
        assert check_nominal_twist(W, Bv @ beta).passed
    assert geo.nominal_twist is not None
    chk = check_nominal_twist(W, geo.nominal_twist)
    assert chk.passed and all(c is TwistClass.CONTRARY for c in chk.classes)
    # moving along +x slides along fixel 1 and leaves fixels 2 and 3 (they push along +x)
    bad = check_nominal_twist(W, [0.01, 0.0, 0.0])
    assert not bad.passed and bad.failing() == [0, 1, 2]
    assert bad.classes == (TwistClass.RECIPROCAL, TwistClass.REPELLING, TwistClass.REPELLING)


def test_basis_rejects_nondeterministic() -> None:
    W = wrench_matrix([Fixel((0, 1), (1, 0)), Fixel((0, 2), (1, 0)), Fixel((0, 3), (1, 0))])
    with pytest.raises(NonDeterministicGeometryError):
        nominal_twist_basis(W)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("fixels: []\n", "non-empty 'fixels'"),
        ("fixels:\n  - {position: [0, 0]}\n", "fixel 1"),
        ("spacing: -1\nfixels:\n  - {position: [0, 0], normal: [1, 0]}\n", "spacing"),
        ("fixels:\n  - {position: [0, 0], normal: [0, 0]}\n", "non-zero"),
        ("[1, 2\n", "not valid YAML"),
        ("- 1\n", "mapping"),
    ],
)
def test_bad_geometry_files(tmp_path: Path, text: str, match: str) -> None:
    p = tmp_path / "g.yaml"
    p.write_text(text)
    with pytest.raises(GeometryFileError, match=match):
        load_geometry(p)


def test_missing_geometry_file(tmp_path: Path) -> None:
    with pytest.raises(GeometryFileError, match="cannot read"):
        load_geometry(tmp_path / "absent.yaml")
