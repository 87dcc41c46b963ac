"""Insertion by feeling the way (the mobile robot paper's surrogate sensing): from a missed
site, with a noisy force/torque sensor and only a rough guess of where the site is, the
object gets to the slot's floor by moving in the direction of least resistance from the
estimated contact state; pushing straight down instead stalls on the surface."""

from __future__ import annotations

import pytest

from fg_nodes.core.contact_state import Peg, PegAtSite, Site
from fg_nodes.core.insertion import insert

MODEL = PegAtSite(Peg(), Site(), mu=0.2, stiffness=2.0e5)
NOISE = (2.0, 0.2)  # N, N·m: 1 % of a 200 N, 20 N·m sensor's limits


@pytest.mark.parametrize(
    ("dx", "theta0", "guess"),
    [(0.008, 0.03, 0.003), (-0.015, 0.04, 0.002), (0.02, 0.05, 0.004), (0.0, 0.0, 0.0)],
)
def test_the_object_feels_its_way_to_the_floor(dx: float, theta0: float, guess: float) -> None:
    run = insert(MODEL, (dx, 0.02), theta0, guess, noise=NOISE, seed=3)
    assert run.inserted, (run.steps, run.poses[-1])
    x, y, th = run.poses[-1]
    assert y == pytest.approx(-MODEL.site.D, abs=1e-3) and abs(x) < 3e-3 and abs(th) < 2e-3
    assert run.true_states[-1] == 5  # the contact model agrees: on the floor
    assert max(run.max_force) < 150.0  # no jam on the way


def test_pushing_straight_down_stalls_on_the_surface() -> None:
    run = insert(MODEL, (0.02, 0.02), 0.05, 0.004, noise=NOISE, seed=3, feel=False, max_steps=3000)
    assert not run.inserted
    _, y, _ = run.poses[-1]
    assert y > -0.002  # still on the surface beside the slot
    assert run.true_states[-1] == 1
