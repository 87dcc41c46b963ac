"""One-degree-of-freedom closed-loop checks of accommodation and NAC (thesis eq. 51–58).

An ideal mass m ẍ = f_m + f_e + f_friction meets a stiff wall (spring k_w for
x > x_w). The controllers run at a 1 kHz servo with zero-order hold; the mass
is integrated with substeps well below the servo period. Equilibrium forces,
friction rejection and breakaway come out of this simulation only.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pytest

from fg_nodes.core.control import (
    AccommodationController,
    AccommodationParams,
    NACController,
    NACParams,
)
from fg_nodes.core.observer import ObserverParams, VelocityObserver, quantize_encoder

T = 1e-3  # servo period, s
SUBSTEPS = 20
MASS = 2.0  # kg
K_WALL = 2e4  # N/m
X_WALL = 0.002  # m
V0 = 0.01  # m/s towards the wall
G_A = 0.01  # (m/s)/N


@dataclass
class MassWithFriction:
    """Ideal mass with a unilateral wall spring and Karnopp-style Coulomb/static friction."""

    mass: float = MASS
    k_wall: float = K_WALL
    x_wall: float = X_WALL
    f_coulomb: float = 0.0  # N
    f_static: float = 0.0  # N, >= f_coulomb
    x: float = 0.0
    v: float = 0.0
    stuck: bool = True

    def wall_force(self) -> float:
        """Force of the wall on the mass (N), negative when pressed into it."""
        pen = self.x - self.x_wall
        return -self.k_wall * pen if pen > 0.0 else 0.0

    def advance(self, f_motor: float, f_ext: float, dt: float) -> None:
        """Advance by ``dt`` (s) under motor force and an extra external force (N)."""
        h = dt / SUBSTEPS
        for _ in range(SUBSTEPS):
            F = f_motor + f_ext + self.wall_force()
            if self.stuck:
                if abs(F) <= self.f_static:
                    continue
                self.stuck = False
                a = (F - self.f_coulomb * np.sign(F)) / self.mass
            else:
                a = (F - self.f_coulomb * np.sign(self.v)) / self.mass
            v_new = self.v + a * h
            if self.f_coulomb > 0.0 and self.v != 0.0 and np.sign(v_new) != np.sign(self.v):
                v_new = 0.0
                self.stuck = True
            self.v = v_new
            self.x += self.v * h


Law = Callable[[MassWithFriction, float], float]


def accommodation_law(g_v: float, g_a: float = G_A, v0: float = V0) -> Law:
    """Return a 1-DOF accommodation servo f_m(plant, sensed f_e)."""
    ctl = AccommodationController(AccommodationParams.create([[g_a]], [v0], g_v))

    def law(plant: MassWithFriction, f_e: float) -> float:
        return float(ctl.step(T, [plant.x], [plant.v], [f_e], [[1.0]])[0])

    return law


def nac_law(b_des: float, k_v: float, g_a: float = G_A, v0: float = V0) -> Law:
    """Return a 1-DOF NAC servo with the controller's own model inertia = MASS."""
    ctl = NACController(NACParams.create([[g_a]], [v0], b_des, k_v))
    ctl.reset(omega=[0.0])

    def law(plant: MassWithFriction, f_e: float) -> float:
        return float(ctl.step(T, [plant.x], [plant.v], [f_e], [[1.0]], [[MASS]])[0])

    return law


def run(
    law: Law, plant: MassWithFriction, t_end: float, f_ext: Callable[[float], float] | None = None
) -> dict[str, np.ndarray]:
    """Run the sampled loop; the sensed force is the wall force plus any external force."""
    n = round(t_end / T)
    xs, vs, fs = np.empty(n), np.empty(n), np.empty(n)
    for k in range(n):
        ext = 0.0 if f_ext is None else f_ext(k * T)
        f_e = plant.wall_force() + ext
        f_m = law(plant, f_e)
        xs[k], vs[k], fs[k] = plant.x, plant.v, f_e
        plant.advance(f_m, ext, T)
    return {"x": xs, "v": vs, "f": fs, "t": np.arange(n) * T}


@pytest.mark.parametrize("g_v", [40.0, 126.0])
def test_accommodation_equilibrium_force(g_v: float) -> None:
    out = run(accommodation_law(g_v), MassWithFriction(), 2.0)
    expected = -g_v * V0 / (1.0 + g_v * G_A)
    final = out["f"][-200:].mean()
    assert final == pytest.approx(expected, rel=0.01)
    assert np.ptp(out["f"][-200:]) < 0.01 * abs(expected)  # settled, not chattering


@pytest.mark.parametrize("k_v", [100.0, 500.0, 2000.0])
def test_nac_equilibrium_force_independent_of_kv(k_v: float) -> None:
    b_des = 33.0
    out = run(nac_law(b_des, k_v), MassWithFriction(), 2.0)
    expected = -b_des * V0 / (1.0 + b_des * G_A)
    final = out["f"][-200:].mean()
    assert final == pytest.approx(expected, rel=0.01)
    assert np.ptp(out["f"][-200:]) < 0.01 * abs(expected)


def test_nac_and_accommodation_differ_as_predicted() -> None:
    """Same v0 and g_A: the equilibrium force scales with g_v (accommodation) or b_des (NAC)."""
    acc = run(accommodation_law(126.0), MassWithFriction(), 2.0)["f"][-1]
    nac = run(nac_law(33.0, 500.0), MassWithFriction(), 2.0)["f"][-1]
    ratio = (126.0 / (1 + 126.0 * G_A)) / (33.0 / (1 + 33.0 * G_A))
    assert acc / nac == pytest.approx(ratio, rel=0.02)


def _friction_plant() -> MassWithFriction:
    return MassWithFriction(f_coulomb=0.15, f_static=0.25)


def test_nac_rejects_coulomb_friction_in_free_motion() -> None:
    """At matched equilibrium force (g_v = b_des), compare the approach-velocity error."""
    gain = 33.0
    wall_far = 10.0  # keep the wall out of reach: free motion only
    acc = run(
        accommodation_law(gain),
        MassWithFriction(x_wall=wall_far, f_coulomb=0.15, f_static=0.25),
        1.5,
    )
    nac = run(
        nac_law(gain, 500.0), MassWithFriction(x_wall=wall_far, f_coulomb=0.15, f_static=0.25), 1.5
    )
    err_acc = abs(V0 - acc["v"][-300:].mean())
    err_nac = abs(V0 - nac["v"][-300:].mean())
    # Accommodation's velocity loop leaves the steady error f_c / g_v of a P loop.
    assert err_acc == pytest.approx(0.15 / gain, rel=0.05)
    # NAC's integrating inner structure drives the steady error towards zero.
    # NAC integrates the velocity error through ω_des: no steady error is left but
    # round-off.
    assert err_nac < err_acc
    assert err_nac < 1e-6


def test_nac_rejects_friction_at_equilibrium_force() -> None:
    """Contact equilibrium with friction: the deviation from the frictionless force is measured."""
    gain = 33.0
    expected = -gain * V0 / (1.0 + gain * G_A)
    acc = run(accommodation_law(gain), _friction_plant(), 3.0)
    nac = run(nac_law(gain, 500.0), _friction_plant(), 3.0)
    dev_acc = abs(acc["f"][-300:].mean() - expected)
    dev_nac = abs(nac["f"][-300:].mean() - expected)
    assert dev_nac < dev_acc


def test_breakaway_force_under_slow_push() -> None:
    """Thesis Fig. 7–9: push the resting mass with a slowly rising force, v0 = 0.

    The force at which the mass starts to move is measured for open loop,
    accommodation and NAC. Accommodation lowers it to about f_s / (1 + g_v g_A);
    NAC, which integrates the force, lowers it much further.
    """
    g_a, gain, f_s = 0.05, 15.0, 0.3
    rate = 0.1  # N/s

    def breakaway(law: Law | None) -> float:
        plant = MassWithFriction(x_wall=10.0, f_coulomb=0.2, f_static=f_s)
        zero: Law = lambda _p, _f: 0.0  # noqa: E731
        out = run(law or zero, plant, 5.0, f_ext=lambda t: rate * t)
        moved = np.nonzero(np.abs(out["x"]) > 1e-5)[0]
        assert moved.size, "mass never moved"
        return float(out["f"][moved[0]])

    f_open = breakaway(None)
    f_acc = breakaway(accommodation_law(gain, g_a=g_a, v0=0.0))
    f_nac = breakaway(nac_law(gain, 300.0, g_a=g_a, v0=0.0))
    assert f_open == pytest.approx(f_s, abs=0.01)
    assert f_acc == pytest.approx(f_s / (1.0 + gain * g_a), rel=0.1)
    assert f_nac < f_acc


def test_equilibria_hold_with_observed_velocity_from_a_quantized_encoder() -> None:
    """The loops run on the observer's velocity estimate from a 1 µm encoder and the
    motor command; the equilibrium forces still land on eq. (55) and (58)."""
    counts = round(2 * np.pi / 1e-6)  # one count per µm of travel
    for kind, gain in (("accommodation", 126.0), ("nac", 33.0)):
        plant = MassWithFriction()
        obs = VelocityObserver(ObserverParams.create([MASS], 150.0))
        if kind == "accommodation":
            acc = AccommodationController(AccommodationParams.create([[G_A]], [V0], gain))
        else:
            nac = NACController(NACParams.create([[G_A]], [V0], gain, 500.0))
        f_prev = 0.0
        forces = []
        for _ in range(2000):
            f_e = plant.wall_force()
            _, v_hat = obs.step(T, quantize_encoder([plant.x], counts), [f_prev])
            if kind == "accommodation":
                f_m = float(acc.step(T, [plant.x], v_hat, [f_e], [[1.0]])[0])
            else:
                f_m = float(nac.step(T, [plant.x], v_hat, [f_e], [[1.0]], [[MASS]])[0])
            forces.append(f_e)
            # like the servo board, the observer knows only the motor command; the
            # contact force enters as its disturbance state
            f_prev = f_m
            plant.advance(f_m, 0.0, T)
        expected = -gain * V0 / (1.0 + gain * G_A)
        assert np.mean(forces[-300:]) == pytest.approx(expected, rel=0.01), kind
