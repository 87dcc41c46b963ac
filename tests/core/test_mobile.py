"""The mobile arm of the mobile field robot paper: suspension (eq. 1), dynamics, the closed loop's
Lyapunov function (eq. 17–20), dynamic disturbance compensation and the ZMP (eq. 21)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fg_nodes.core.mobile import (
    BaseOscillation,
    DDCController,
    MobileArm,
    MobileParams,
    TipOverError,
    VehicleSensor,
    ZmpGuard,
    simulate,
    suspension_matrix,
)

THETA = np.array([math.pi / 4, -math.pi / 2, math.pi / 4])


def _still(t: float) -> tuple[np.ndarray, np.ndarray]:
    return np.zeros(3), np.zeros(3)


def test_the_suspension_is_the_tires_springs_seen_at_the_centre_of_gravity() -> None:
    tires = [(-0.4, -0.3), (0.5, -0.25)]
    k = (1.0e5, 2.0e5)
    K = suspension_matrix(tires, k)

    def energy(d: np.ndarray) -> float:  # the springs' energy for a rigid motion d
        x, y, th = d
        e = 0.0
        for dx, dy in tires:
            ux = x + dx * (math.cos(th) - 1) - dy * math.sin(th)
            uy = y + dx * math.sin(th) + dy * (math.cos(th) - 1)
            e += 0.5 * (k[0] * ux**2 + k[1] * uy**2)
        return e

    h = 1e-5
    H = np.zeros((3, 3))
    for i in range(3):
        for j in range(3):
            ei, ej = np.eye(3)[i] * h, np.eye(3)[j] * h
            H[i, j] = (energy(ei + ej) - energy(ei - ej) - energy(-ei + ej) + energy(-ei - ej)) / (
                4 * h * h
            )
    np.testing.assert_allclose(K, H, rtol=1e-4, atol=1.0)
    assert K[0, 0] == 2 * k[0] and K[1, 1] == 2 * k[1]
    # the paper's 200 kN/m in each linear direction from two tires
    K0 = MobileArm().K
    assert K0[0, 0] == pytest.approx(200e3) and K0[1, 1] == pytest.approx(200e3)


def test_the_model_is_at_rest_in_its_rest_pose_under_gravity_compensation() -> None:
    arm = MobileArm()
    q = np.concatenate([arm.rest_pose(THETA), THETA])
    H = arm.mass_matrix(q)
    np.testing.assert_allclose(H, H.T, atol=1e-12)
    assert np.all(np.linalg.eigvalsh(H) > 0)
    tau = arm.inverse_dynamics(q, np.zeros(6), np.zeros(6))[3:]
    a = arm.acceleration(q, np.zeros(6), tau, np.zeros(3), np.zeros(3))
    np.testing.assert_allclose(a, 0.0, atol=1e-9)
    # the mass matrix carries every body: vehicle, links and payload
    p = arm.params
    total = p.vehicle_mass + sum(p.link_masses) + p.payload
    assert H[0, 0] == pytest.approx(total) and H[1, 1] == pytest.approx(total)


def test_the_closed_loop_lyapunov_function_decreases_and_the_error_vanishes() -> None:
    """Eq. 17–20 for the computed-torque PD (K_i = 0): V = ½ eᵀK_p e + ½ ėᵀė never grows
    along the closed loop on a still ground, and the arm comes to its set point."""
    arm = MobileArm()
    c = DDCController(arm, THETA + np.array([0.1, -0.08, 0.05]), ki=np.zeros(3), ddc=True)
    r = simulate(arm, c, _still, 6.0, substeps=5, theta0=THETA)  # a step of the set point
    e = c.theta_d - r.q[:, 3:]
    V = 0.5 * np.einsum("ij,j,ij->i", e, c.kp, e) + 0.5 * np.einsum(
        "ij,ij->i", r.v[:, 3:], r.v[:, 3:]
    )
    assert np.all(np.diff(V) <= 1e-6 * V[0])
    assert V[-1] < 1e-3 * V[0]
    assert np.abs(e[-1]).max() < 2e-3


def _amplitude(f: float, ddc: bool) -> np.ndarray:
    arm = MobileArm()
    settle = 4.0
    r = simulate(
        arm,
        DDCController(arm, THETA.copy(), ddc=ddc),
        BaseOscillation(math.radians(2.0), f),
        settle + 2.0 / f,
        substeps=5,
    )
    return r.amplitude(settle)


def test_ddc_cuts_the_tips_oscillation_by_an_order_of_magnitude() -> None:
    off, on = _amplitude(0.5, False), _amplitude(0.5, True)  # 1 Hz: tests/analysis
    assert np.all(off > 1e-3)  # millimetres without DDC: the tip wanders with the base
    assert np.all(on < off / 8.0), (off, on)


def test_the_zmp_is_the_centre_of_mass_at_rest_and_moves_back_under_acceleration() -> None:
    arm = MobileArm()
    q = np.concatenate([arm.rest_pose(THETA), THETA])
    import pinocchio as pin

    c = pin.centerOfMass(arm.model, arm.data, q)
    assert arm.zmp(q, np.zeros(6), np.zeros(6)) == pytest.approx(c[0], abs=1e-9)
    a = np.zeros(6)
    a[0] = 1.0  # the whole system accelerating forward at 1 m/s²
    y_g = min(dy for _, dy in arm.params.tires)
    expect = c[0] - (c[1] - y_g) * 1.0 / arm.params.gravity
    assert arm.zmp(q, np.zeros(6), a) == pytest.approx(expect, rel=1e-9)
    lo, hi = arm.footprint(q)
    assert lo < arm.zmp(q, np.zeros(6), np.zeros(6)) < hi
    # a heavy payload held out beyond the footprint puts the static ZMP outside it
    heavy = MobileArm(MobileParams(payload=60.0))
    out = np.array([-0.1, 0.0, 0.0])
    qh = np.concatenate([heavy.rest_pose(out), out])
    assert heavy.zmp(qh, np.zeros(6), np.zeros(6)) > heavy.footprint(qh)[1]


def test_the_vehicle_sensor_rounds_to_its_resolution() -> None:
    s = VehicleSensor(resolution=(0.01, 0.0, 1e-3))
    np.testing.assert_allclose(s.measure(np.array([0.123, 0.4567, 0.0044])), [0.12, 0.4567, 0.004])
    with pytest.raises(ValueError, match="vehicle_mass"):
        MobileParams(vehicle_mass=0.0)


UP = np.array([math.pi / 2, 0.0, 0.0])  # the arm upright
OUT = np.zeros(3)  # the arm stretched out along the vehicle's +x


def _swing(duration: float):  # type: ignore[no-untyped-def]
    """Upright to stretched out in ``duration`` s (a smoothstep)."""

    def trajectory(t: float) -> np.ndarray:
        s = min(max(t / duration, 0.0), 1.0)
        return UP + (OUT - UP) * (s * s * (3.0 - 2.0 * s))

    return trajectory


def _guarded(params: MobileParams, swing: float, duration: float, guard: bool):  # type: ignore[no-untyped-def]
    arm = MobileArm(params)
    ctl = DDCController(arm, UP.copy(), ddc=False)
    g = ZmpGuard(arm, ctl, margin=0.05) if guard else None
    run = simulate(
        arm, ctl, _still, duration, trajectory=_swing(swing), theta0=UP, guard=g, record_every=5
    )
    outside = (run.zmp < run.footprint[:, 0]) | (run.zmp > run.footprint[:, 1])
    return run, g, outside | np.isnan(run.zmp)


@pytest.mark.slow
def test_the_zmp_guard_stops_a_reach_that_would_tip_the_vehicle() -> None:
    # a light vehicle and a heavy payload: stretched out, the centre of mass is beyond
    # the front tire, and reaching there tips the vehicle over
    p = MobileParams(vehicle_mass=50.0, payload=25.0)
    run, _, tipped = _guarded(p, 2.0, 2.5, guard=False)
    assert tipped.any() and run.zmp.max() > run.footprint[0, 1] + 0.2
    run, guard, tipped = _guarded(p, 2.0, 2.5, guard=True)
    assert guard is not None
    assert not tipped.any()  # the ZMP never left the footprint
    assert run.zmp.max() < run.footprint[0, 1] - 0.02  # nor the guard's 5 cm margin, nearly
    assert guard.trips > 0 and guard.first_trip is not None
    assert math.degrees(run.q[-1, 3]) > 45.0  # the reach stopped well short of stretched out


@pytest.mark.slow
def test_the_zmp_guard_slows_a_swing_too_fast_for_the_vehicle_and_then_completes_it() -> None:
    p = MobileParams()
    run, _, tipped = _guarded(p, 0.5, 3.0, guard=False)
    assert tipped.mean() > 0.1  # the reaction of the swing lifts a tire
    run, guard, tipped = _guarded(p, 0.5, 3.0, guard=True)
    assert guard is not None and guard.trips > 0
    assert not tipped.any()
    assert abs(math.degrees(run.q[-1, 3])) < 5.0  # the swing got there, later


def test_the_zmp_guard_refuses_an_empty_band() -> None:
    arm = MobileArm()
    ctl = DDCController(arm, UP.copy(), ddc=False)
    with pytest.raises(TipOverError, match="margin"):
        ZmpGuard(arm, ctl, margin=0.4)
    with pytest.raises(TipOverError, match="horizon"):
        ZmpGuard(arm, ctl, horizon=0.0)
