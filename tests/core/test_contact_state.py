"""Contact states of a rectangular object at its insertion site (the mobile robot paper's
Figs. 5–11): the quasi-static contact model puts the object in each of the six states, and
the estimator names each state from the force/torque reading alone, locates the contact,
and loses accuracy as the reading's noise grows (Fig. 11)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fg_nodes.core.contact_state import (
    ContactStateError,
    Peg,
    PegAtSite,
    Site,
    contact_point,
    contact_point_rms,
    estimate,
    state_poses,
)

PEG, SITE = Peg(), Site()
MU = 0.2
MODEL = PegAtSite(PEG, SITE, mu=MU, stiffness=2.0e5)


POSES = state_poses(PEG, SITE)


def pose(state: int) -> tuple[np.ndarray, float]:
    """The pose of the object in ``state`` (its contacts 0.5 mm deep)."""
    return POSES[state]


#: how many contacts each state has
CONTACTS = {0: 0, 1: 1, 2: 1, 3: 1, 4: 2, 5: 2}


def _estimate(F: np.ndarray, M: float, state: int, noise: float = 0.5) -> object:
    p, th = pose(state)
    return estimate(
        F, M, PEG, p, th, site_depth=SITE.D, friction_angle=math.atan(MU), force_noise=noise
    )


@pytest.mark.parametrize("state", range(6))
def test_each_state_is_named_from_the_reading_and_its_contacts_located(state: int) -> None:
    p, th = pose(state)
    F, M = MODEL.reading(p, th)
    assert len(MODEL.contacts_found) == CONTACTS[state]
    e = _estimate(F, M, state)
    assert e.state == state, e.scores  # type: ignore[attr-defined]
    assert e.confidence > 0.99  # type: ignore[attr-defined]
    true = sorted(tuple(r) for r, _ in MODEL.contacts_found)
    got = sorted(e.points)  # type: ignore[attr-defined]
    assert len(got) == len(true)
    for a, b in zip(got, true, strict=True):
        assert math.dist(a, b) < 1.5e-3  # within 1.5 mm
    if CONTACTS[state]:  # the contact forces balance the reading
        total = np.sum([f for _, f in MODEL.contacts_found], axis=0)
        assert np.sum(e.forces, axis=0) == pytest.approx(total, rel=0.05, abs=1.0)  # type: ignore[attr-defined]


def test_the_states_are_named_under_a_little_noise() -> None:
    rng = np.random.default_rng(7)
    right = {s: 0 for s in range(6)}
    for state in range(6):
        p, th = pose(state)
        F, M = MODEL.reading(p, th)
        for _ in range(40):
            # 1 % of a 200 N, 20 N·m sensor's limits
            Fn, Mn = F + rng.normal(0.0, 2.0, 2), M + rng.normal(0.0, 0.2)
            right[state] += _estimate(Fn, Mn, state, noise=2.0).state == state  # type: ignore[attr-defined]
    assert all(n >= 0.85 * 40 for n in right.values()), right


def test_the_contact_points_error_grows_with_the_readings_noise() -> None:
    for state, feature in ((1, "bottom"), (2, "right side"), (3, "left side")):
        p, th = pose(state)
        errors = [
            contact_point_rms(MODEL, p, th, feature, n, samples=300) for n in (0.0, 0.01, 0.05, 0.1)
        ]
        assert errors[0] < 2e-3
        assert errors[1] < errors[2] < errors[3], (state, errors)


def test_bad_geometry_and_readings_are_refused_naming_them() -> None:
    with pytest.raises(ContactStateError, match="peg w"):
        Peg(w=0.0)
    with pytest.raises(ContactStateError, match="site D"):
        Site(D=-1.0)
    with pytest.raises(ContactStateError, match="non-finite"):
        _estimate(np.array([math.nan, 0.0]), 0.0, 0)
    with pytest.raises(ContactStateError, match="feature"):
        contact_point((0.0, 1.0), 0.0, PEG, (0.0, 0.0), 0.0, "top")
    p, th = pose(4)
    with pytest.raises(ContactStateError, match="2 contacts"):
        contact_point_rms(MODEL, p, th, "left side", 0.01)
