"""Unit tests of the joint loops, accommodation and NAC on small explicit matrices."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from fg_nodes.core.control import (
    AccommodationController,
    AccommodationParams,
    ControlError,
    DirectTorqueController,
    DirectTorqueParams,
    NACController,
    NACParams,
    PDController,
    PDParams,
    PIDController,
    PIDParams,
    SingularJacobianError,
    VelocityLoopController,
    VelocityLoopParams,
    saturate,
)

T = 1e-3
RNG_SEED = 20261214


def _random_jacobian(rng: np.random.Generator) -> np.ndarray:
    """A well-conditioned random 3×3 Jacobian."""
    J = rng.normal(size=(3, 3)) + 3.0 * np.eye(3)
    assert np.linalg.cond(J) < 20
    return J


def _inertia() -> np.ndarray:
    """A symmetric positive definite 3×3 inertia (kg·m²) like a SCARA's H(q1, q2, q4)."""
    return np.array([[4.0, 1.2, 0.05], [1.2, 1.5, 0.05], [0.05, 0.05, 0.1]])


def test_saturate_flags_clipped_joints() -> None:
    out, sat = saturate([3.0, -5.0, 0.5], [2.0, 4.0, 1.0])
    assert np.allclose(out, [2.0, -4.0, 0.5])
    assert sat.tolist() == [True, True, False]


def test_pd_torque_and_saturation() -> None:
    ctl = PDController(PDParams.create(3, kp=[100.0, 50.0, 10.0], kd=2.0, torque_limit=5.0))
    tau = ctl.step(T, q=[0.0, 0.0, 0.0], omega=[1.0, 0.0, 0.0], q_des=[0.01, -0.2, 0.1])
    assert np.allclose(ctl.unsaturated_torque, [1.0 - 2.0, -10.0, 1.0])
    assert np.allclose(tau, [-1.0, -5.0, 1.0])
    assert ctl.saturated.tolist() == [False, True, False]
    assert ctl.any_saturated


def _simulate_joint(
    ctl: PIDController, inertia: float, disturbance: float, steps: int, q_des: float
) -> tuple[np.ndarray, np.ndarray]:
    """A single frictionless joint with a constant disturbance torque, ZOH torque."""
    q, w = 0.0, 0.0
    qs, taus = np.empty(steps), np.empty(steps)
    for k in range(steps):
        tau = float(ctl.step(T, [q], [w], [q_des])[0])
        a = (tau + disturbance) / inertia
        q += w * T + 0.5 * a * T * T
        w += a * T
        qs[k], taus[k] = q, tau
    return qs, taus


def test_pid_integrator_removes_steady_error_that_pd_leaves() -> None:
    pid = PIDController(PIDParams.create(1, kp=400.0, ki=2000.0, kd=40.0, torque_limit=50.0))
    pd = PIDController(PIDParams.create(1, kp=400.0, ki=0.0, kd=40.0, torque_limit=50.0))
    q_pid, _ = _simulate_joint(pid, 1.0, disturbance=-4.0, steps=4000, q_des=0.1)
    q_pd, _ = _simulate_joint(pd, 1.0, disturbance=-4.0, steps=4000, q_des=0.1)
    assert abs(q_pd[-1] - 0.1) == pytest.approx(4.0 / 400.0, rel=0.02)
    assert abs(q_pid[-1] - 0.1) < 1e-5
    assert pid.integral_torque[0] == pytest.approx(4.0, rel=1e-3)


def test_pid_anti_windup_limits_integral_and_overshoot() -> None:
    """A large step saturates the motor; the conditional integrator must not wind up.

    The overshoot is compared with the same loop without integral action (the
    overshoot that saturation alone causes) and with a naive integrator that keeps
    integrating while saturated.
    """
    kp, ki, kd, lim = 200.0, 1000.0, 30.0, 5.0
    pid = PIDController(PIDParams.create(1, kp=kp, ki=ki, kd=kd, torque_limit=lim))
    q, tau = _simulate_joint(pid, 1.0, disturbance=0.0, steps=6000, q_des=1.0)
    pd = PIDController(PIDParams.create(1, kp=kp, ki=0.0, kd=kd, torque_limit=lim))
    q_pd, _ = _simulate_joint(pd, 1.0, disturbance=0.0, steps=6000, q_des=1.0)
    # naive PID: integral of the error regardless of saturation
    qn, wn, integ = 0.0, 0.0, 0.0
    q_naive = np.empty(6000)
    for k in range(6000):
        e = 1.0 - qn
        integ += ki * e * T
        tn = float(np.clip(kp * e - kd * wn + integ, -lim, lim))
        qn += wn * T + 0.5 * tn * T * T
        wn += tn * T
        q_naive[k] = qn
    assert np.any(np.abs(tau) >= lim - 1e-12)
    assert np.all(np.abs(tau) <= lim + 1e-12)
    assert abs(q[-1] - 1.0) < 1e-4
    over, over_pd, over_naive = q.max() - 1.0, q_pd.max() - 1.0, q_naive.max() - 1.0
    assert over < over_naive
    assert over <= over_pd + 0.5 * (over_naive - over_pd)
    assert abs(pid.integral_torque[0]) <= lim


def test_velocity_loop_and_direct_torque() -> None:
    vl = VelocityLoopController(
        VelocityLoopParams.create(3, g_v=[10.0, 20.0, 1.0], torque_limit=[100, 5, 100])
    )
    tau = vl.step(T, omega=[0.1, 0.0, -1.0], omega_cmd=[0.2, 1.0, 0.0])
    assert np.allclose(tau, [1.0, 5.0, 1.0])
    assert vl.saturated.tolist() == [False, True, False]
    dt_ctl = DirectTorqueController(DirectTorqueParams.create(3, torque_limit=[1.0, 2.0, 3.0]))
    assert np.allclose(dt_ctl.step(T, [0.5, -7.0, 3.5]), [0.5, -2.0, 3.0])
    assert dt_ctl.saturated.tolist() == [False, True, True]


def test_accommodation_matches_eq_24_on_random_inputs() -> None:
    rng = np.random.default_rng(RNG_SEED)
    for _ in range(20):
        J = _random_jacobian(rng)
        A = rng.normal(size=(3, 3)) * 0.01
        v0 = rng.normal(size=3) * 0.01
        g_v = rng.uniform(10, 200, size=3)
        f_e = rng.normal(size=3)
        w = rng.normal(size=3) * 0.1
        ctl = AccommodationController(AccommodationParams.create(A, v0, g_v))
        tau = ctl.step(T, np.zeros(3), w, f_e, J)
        v_cmd = v0 + A @ f_e
        assert np.allclose(ctl.v_cmd, v_cmd)
        assert np.allclose(J @ ctl.omega_cmd, v_cmd)
        assert np.allclose(tau, g_v * (np.linalg.solve(J, v_cmd) - w))


def test_accommodation_rejects_bad_input() -> None:
    params = AccommodationParams.create(np.eye(3).ravel() * 0.01, [0.01, 0, 0], 100.0)
    ctl = AccommodationController(params)
    J_sing = np.array([[1.0, 1.0, 0.0], [1.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    with pytest.raises(SingularJacobianError, match="singular"):
        ctl.step(T, np.zeros(3), np.zeros(3), np.zeros(3), J_sing)
    with pytest.raises(ControlError, match="f_e"):
        ctl.step(T, np.zeros(3), np.zeros(3), np.zeros(2), np.eye(3))
    with pytest.raises(ControlError, match="dt"):
        ctl.step(0.0, np.zeros(3), np.zeros(3), np.zeros(3), np.eye(3))
    with pytest.raises(ControlError, match="g_v"):
        AccommodationParams.create(None, [0, 0, 0], -1.0)
    with pytest.raises(ControlError, match="accommodation_matrix"):
        AccommodationParams.create(np.eye(2), [0, 0, 0], 1.0)
    with pytest.raises(ControlError, match="torque_limit"):
        AccommodationParams.create(None, [0, 0, 0], 1.0, torque_limit=[1.0, 0.0, 1.0])


def test_params_are_immutable() -> None:
    params = NACParams.create(None, [0.0, 0.0, 0.0], 10.0, 100.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        params.b_des = np.ones(3)  # type: ignore[misc]
    with pytest.raises(ValueError):
        params.k_v[0] = 5.0


def test_nac_single_step_follows_eq_59_to_66() -> None:
    rng = np.random.default_rng(RNG_SEED + 1)
    J, H = _random_jacobian(rng), _inertia()
    A = np.diag([0.01, 0.01, 0.1])
    v0, b, kv = np.array([0.01, 0.0, 0.0]), np.array([30.0, 30.0, 2.0]), np.array([300, 200, 20])
    f_e, w, w0 = rng.normal(size=3), rng.normal(size=3) * 0.1, rng.normal(size=3) * 0.1
    ctl = NACController(NACParams.create(A, v0, b, kv))
    ctl.reset(omega=w0)
    tau = ctl.step(T, np.zeros(3), w, f_e, J, H)
    f_imp = b * (v0 + A @ f_e - J @ w)
    tau_imp = J.T @ f_imp
    wd = w0 + T * np.linalg.solve(H, tau_imp + J.T @ f_e)
    assert np.allclose(ctl.omega_des, wd)
    assert np.allclose(tau, tau_imp + kv * (wd - w))


def test_nac_joint_space_form_eq_68() -> None:
    rng = np.random.default_rng(RNG_SEED + 2)
    J, H = _random_jacobian(rng), _inertia()
    v0 = np.array([0.0, 0.01, 0.0])
    b_j, kv = np.array([5.0, 3.0, 0.5]), 100.0
    ctl = NACController(NACParams.create(None, v0, b_j, kv, space="joint"))
    w = rng.normal(size=3) * 0.1
    ctl.reset(omega=w)
    tau = ctl.step(T, np.zeros(3), w, np.zeros(3), J, H)
    tau_imp = b_j * (np.linalg.solve(J, v0) - w)
    wd = w + T * np.linalg.solve(H, tau_imp)
    assert np.allclose(tau, tau_imp + kv * (wd - w))


def test_nac_initialises_omega_des_from_first_observation() -> None:
    ctl = NACController(NACParams.create(None, np.zeros(3), 0.0, 100.0))
    assert ctl.omega_des is None
    w = np.array([0.3, -0.2, 0.1])
    tau = ctl.step(T, np.zeros(3), w, np.zeros(3), np.eye(3), _inertia())
    # no force, no damping: ω_des = ω, no torque (a bumpless mode entry)
    assert np.allclose(ctl.omega_des, w)
    assert np.allclose(tau, 0.0)


def _simulate_arm(
    ctl: NACController,
    J: np.ndarray,
    H: np.ndarray,
    steps: int,
    friction: np.ndarray,
    f_ext: np.ndarray,
    q0: np.ndarray,
    substeps: int = 10,
) -> dict[str, np.ndarray]:
    """A constant-J, constant-H 3-joint arm with viscous+Coulomb friction; x = J q."""
    q, w = q0.astype(float).copy(), np.zeros(3)
    out = {"q": np.empty((steps, 3)), "w": np.empty((steps, 3)), "wd": np.empty((steps, 3))}
    Hinv = np.linalg.inv(H)
    h = T / substeps
    for k in range(steps):
        tau = ctl.step(T, q, w, f_ext, J, H, x=J @ q)
        for _ in range(substeps):
            tau_f = -friction * np.tanh(w / 1e-3)
            w = w + h * Hinv @ (tau + J.T @ f_ext + tau_f)
            q = q + h * w
        out["q"][k], out["w"][k] = q, w
        out["wd"][k] = ctl.omega_des
    return out


def test_nac_tracks_desired_dynamics_despite_friction() -> None:
    """Under a constant push, the joint velocity follows ω_des (the frictionless ideal)."""
    rng = np.random.default_rng(RNG_SEED + 3)
    J, H = _random_jacobian(rng), _inertia()
    friction = np.array([0.5, 0.3, 0.05])
    f_ext = np.array([2.0, -1.0, 0.05])
    ctl = NACController(NACParams.create(None, np.zeros(3), [20.0, 20.0, 1.0], [400, 150, 10]))
    ctl.reset(omega=np.zeros(3))
    out = _simulate_arm(ctl, J, H, 1500, friction, f_ext, np.zeros(3))
    # the ideal: frictionless H ω̇ = Jᵀ(b (−J ω)) + Jᵀ f_ext, integrated finely
    b = np.array([20.0, 20.0, 1.0])
    Hinv = np.linalg.inv(H)
    w_ideal = np.zeros(3)
    ideal = np.empty((1500, 3))
    for k in range(1500):
        for _ in range(10):
            w_ideal = w_ideal + T / 10 * Hinv @ (J.T @ (b * (-J @ w_ideal)) + J.T @ f_ext)
        ideal[k] = w_ideal
    # the same impedance applied directly as motor torque (eq. 61 alone, no inner loop)
    direct = NACController(NACParams.create(None, np.zeros(3), b, 0.0))
    direct.reset(omega=np.zeros(3))
    out_direct = _simulate_arm(direct, J, H, 1500, friction, f_ext, np.zeros(3))
    err_nac = np.abs(out["w"] - ideal).max()
    err_direct = np.abs(out_direct["w"] - ideal).max()
    # steady state: the twist J ω = f_ext / b_des that the ideal reaches
    assert np.allclose(J @ out["w"][-1], f_ext / b, rtol=0.02, atol=1e-4)
    assert np.allclose(J @ ideal[-1], f_ext / b, rtol=0.02, atol=1e-4)
    assert err_nac < err_direct
    assert err_nac < 0.1 * np.abs(ideal).max()


def test_nac_stiffness_returns_to_desired_pose() -> None:
    rng = np.random.default_rng(RNG_SEED + 4)
    J, H = _random_jacobian(rng), _inertia()
    k_des, b_des = np.array([200.0, 200.0, 5.0]), np.array([40.0, 40.0, 1.0])
    ctl = NACController(NACParams.create(None, np.zeros(3), b_des, [400, 200, 20], k_des=k_des))
    x_des = np.zeros(3)
    ctl.reset(omega=np.zeros(3), x_des=x_des)
    q0 = np.linalg.solve(J, np.array([0.01, -0.02, 0.05]))
    out = _simulate_arm(ctl, J, H, 4000, np.array([0.2, 0.2, 0.01]), np.zeros(3), q0)
    assert np.abs(J @ out["q"][-1] - x_des).max() < 0.1 * 0.05
    with pytest.raises(ControlError, match="x"):
        NACController(ctl.params).step(T, q0, np.zeros(3), np.zeros(3), J, H)


def test_nac_anti_windup_bounds_omega_des_when_saturated() -> None:
    """A blocked joint under a steady push saturates; ω_des must stay bounded."""
    H, J = _inertia(), np.eye(3)
    limit = np.array([1.0, 1.0, 0.2])
    kv = np.array([100.0, 100.0, 10.0])
    ctl = NACController(NACParams.create(None, np.zeros(3), 5.0, kv, torque_limit=limit))
    ctl.reset(omega=np.zeros(3))
    f_e = np.array([5.0, -5.0, 1.0])
    for _ in range(2000):
        tau = ctl.step(T, np.zeros(3), np.zeros(3), f_e, J, H)
    assert ctl.saturated.all()
    assert np.allclose(np.abs(tau), limit)
    wd = ctl.omega_des
    assert wd is not None
    # back-calculated: exactly the velocity error that the saturated torque stands for
    assert np.allclose(kv * wd, tau)
    # without back-calculation ω_des would have integrated H⁻¹ f_e over 2 s
    assert np.abs(wd).max() < 0.1 * np.abs(np.linalg.solve(H, f_e) * 2.0).max()
    # once the push is removed the command leaves saturation at once
    ctl.step(T, np.zeros(3), np.zeros(3), np.zeros(3), J, H)
    assert not ctl.any_saturated


def test_sequencer_parameters_build_the_controller_parameters() -> None:
    """The sequencer's typed parameters give the law its parameters (n v0, A, gains)."""
    from fg_nodes.params import ParamsError
    from fg_nodes.params.sequencer import SequencerParams

    base = {
        "accommodation_matrix": [0.01, 0.0, 0.0, 0.0, 0.02, 0.0, 0.0, 0.0, 0.5],
        "nominal_twist": [-0.001, 0.002, 0.0],
        "nominal_twist_multiple": 3,
        "g_v": [126.0, 126.0, 25.0],
        "b_des": [33.0, 33.0, 3.0],
        "nac_space": "joint",
        "k_v": [400.0, 400.0, 40.0],
    }
    acc = SequencerParams.from_values({**base, "controller": "accommodation"}).controller_params()
    assert isinstance(acc, AccommodationParams)
    assert np.allclose(acc.nominal_twist, [-0.003, 0.006, 0.0])
    assert np.allclose(acc.accommodation_matrix, np.diag([0.01, 0.02, 0.5]))
    assert np.allclose(acc.g_v, [126.0, 126.0, 25.0])
    nac = SequencerParams.from_values({**base, "controller": "nac"}).controller_params()
    assert isinstance(nac, NACParams)
    assert np.allclose(nac.b_des, [33.0, 33.0, 3.0]) and np.allclose(nac.k_v, [400.0, 400.0, 40.0])
    with pytest.raises(ParamsError, match="controller"):
        SequencerParams.from_values({**base, "controller": "pid"})
    with pytest.raises(ParamsError, match="nominal_twist_multiple"):
        SequencerParams.from_values({**base, "controller": "nac", "nominal_twist_multiple": 0})


def test_nac_omega_des_limit_bounds_desired_speed() -> None:
    H = _inertia()
    limit = np.array([0.05, 0.05, 0.2])
    ctl = NACController(NACParams.create(None, np.zeros(3), 0.0, 50.0, omega_des_limit=limit))
    ctl.reset(omega=np.zeros(3))
    for _ in range(500):
        ctl.step(T, np.zeros(3), np.zeros(3), np.array([10.0, -10.0, 1.0]), np.eye(3), H)
    wd = ctl.omega_des
    assert wd is not None
    assert np.all(np.abs(wd) <= limit + 1e-15)
    assert np.any(np.isclose(np.abs(wd), limit))
