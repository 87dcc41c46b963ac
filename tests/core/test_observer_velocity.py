"""Velocity observer vs finite differencing on a simulated joint with a quantized encoder."""

from __future__ import annotations

import numpy as np
import pytest

from fg_nodes.core.observer import (
    FiniteDifferenceVelocity,
    ObserverError,
    ObserverParams,
    VelocityObserver,
    quantize_encoder,
)

T = 1e-3
COUNTS = 2**17
DELTA = 2 * np.pi / COUNTS
INERTIA = np.array([3.0, 1.2, 0.05])  # kg·m², joints 1, 2, 4
SEED = 4242


def simulate(
    tau_fn, steps: int, inertia_true: np.ndarray, disturbance: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Exact ZOH simulation of I q̈ = τ + d; returns (q, ω, τ applied before sample k)."""
    n = inertia_true.shape[0]
    d = np.zeros(n) if disturbance is None else disturbance
    q, w = np.full(n, 0.3), np.zeros(n)
    qs, ws, taus = np.empty((steps, n)), np.empty((steps, n)), np.empty((steps, n))
    tau_prev = np.zeros(n)
    for k in range(steps):
        qs[k], ws[k], taus[k] = q, w, tau_prev
        tau = tau_fn(k * T)
        a = (tau + d) / inertia_true
        q = q + w * T + 0.5 * a * T * T
        w = w + a * T
        tau_prev = tau
    return qs, ws, taus


def run_observer(
    obs: VelocityObserver, qs: np.ndarray, taus: np.ndarray, dist: list[np.ndarray] | None = None
) -> np.ndarray:
    """Feed quantized angles and applied torques; return ω̂ per sample (and d̂ into ``dist``)."""
    out = np.empty_like(qs)
    for k in range(qs.shape[0]):
        _, out[k] = obs.step(T, quantize_encoder(qs[k], COUNTS), taus[k])
        if dist is not None:
            dist.append(obs.disturbance)
    return out


def test_error_poles_are_placed() -> None:
    bw = np.array([150.0, 200.0, 300.0])
    for dist in (True, False):
        obs = VelocityObserver(ObserverParams.create(INERTIA, bw, estimate_disturbance=dist))
        for j, M in enumerate(obs.error_dynamics(T)):
            eig = np.linalg.eigvals(M)
            assert np.allclose(eig, np.exp(-bw[j] * T), atol=2e-4)


def test_observer_beats_finite_differences_on_quantized_encoder() -> None:
    rng = np.random.default_rng(SEED)
    amp = np.array([6.0, 2.0, 0.08])
    freq = rng.uniform(0.5, 2.0, size=3)
    noise = rng.normal(size=(3000, 3)) * amp * 0.2

    def tau_fn(t: float) -> np.ndarray:
        return amp * np.sin(2 * np.pi * freq * t) + noise[round(t / T)]

    qs, ws, taus = simulate(tau_fn, 3000, INERTIA)
    obs = VelocityObserver(ObserverParams.create(INERTIA, 150.0))
    w_obs = run_observer(obs, qs, taus)
    fd = FiniteDifferenceVelocity(3)
    w_fd = np.array([fd.step(T, quantize_encoder(q, COUNTS))[1] for q in qs])
    # the finite difference estimates the mean velocity over the last period: compare both
    # estimators against the velocity they aim at, skipping the start-up transient
    w_mid = np.vstack([ws[:1], 0.5 * (ws[1:] + ws[:-1])])
    rms_obs = np.sqrt(np.mean((w_obs[200:] - ws[200:]) ** 2, axis=0))
    rms_fd = np.sqrt(np.mean((w_fd[200:] - w_mid[200:]) ** 2, axis=0))
    # finite-difference quantization noise: two independent uniform errors of one count
    assert rms_fd == pytest.approx(np.full(3, DELTA / T / np.sqrt(6)), rel=0.3)
    assert np.all(rms_obs < rms_fd / 5)


def test_convergence_from_wrong_initial_state() -> None:
    bw = 200.0
    qs, ws, taus = simulate(lambda t: np.array([1.0, -0.5, 0.01]), 400, INERTIA)
    obs = VelocityObserver(ObserverParams.create(INERTIA, bw))
    obs.reset(qs[0] + 0.01, omega=ws[0] + 2.0, disturbance=np.array([1.0, 1.0, 0.1]))
    w_obs = run_observer(obs, qs, taus)
    err = np.abs(w_obs - ws)
    k_settle = round(15 / bw / T)  # 15 time constants of the triple pole
    assert np.all(err[0] > 0.1)
    # after settling only quantization noise is left, well below one count per period
    assert np.all(err[k_settle:] < 0.2 * DELTA / T)
    k1, k2 = round(5 / bw / T), round(10 / bw / T)
    assert np.all(err[k2] < err[k1])


@pytest.mark.parametrize("dist_state", [True, False])
def test_constant_torque_steady_state_bias(dist_state: bool) -> None:
    """Constant torque: unbiased with the exact model; with an unmodelled constant torque
    only the disturbance-state observer stays unbiased."""
    tau = np.array([2.0, 1.0, 0.02])
    qs, ws, taus = simulate(lambda t: tau, 3000, INERTIA)
    obs = VelocityObserver(ObserverParams.create(INERTIA, 150.0, estimate_disturbance=dist_state))
    bias_exact = np.abs(np.mean(run_observer(obs, qs, taus)[1000:] - ws[1000:], axis=0))
    d = np.array([-0.5, 0.3, -0.01])  # e.g. Coulomb friction while sliding one way
    qs, ws, taus = simulate(lambda t: tau, 3000, INERTIA, disturbance=d)
    obs = VelocityObserver(ObserverParams.create(INERTIA, 150.0, estimate_disturbance=dist_state))
    d_hat: list[np.ndarray] = []
    bias_dist = np.abs(np.mean(run_observer(obs, qs, taus, d_hat)[1000:] - ws[1000:], axis=0))
    quant = DELTA / T  # one count per period: the scale of the quantization noise
    assert np.all(bias_exact < 0.01 * quant)
    if dist_state:
        assert np.all(bias_dist < 0.01 * quant)
        assert np.allclose(np.mean(d_hat[1000:], axis=0), d, rtol=0.02)
    else:
        # the two-state observer (double pole at ω_o) reads the unmodelled acceleration
        # d/I as a steady velocity error 2 d / (I ω_o)
        assert bias_dist == pytest.approx(2 * np.abs(d) / (INERTIA * 150.0), rel=0.1)


def test_quantize_and_bad_input() -> None:
    assert quantize_encoder(np.array([DELTA * 3.7]), COUNTS)[0] == pytest.approx(3 * DELTA)
    assert quantize_encoder(np.array([-DELTA * 0.2]), COUNTS)[0] == pytest.approx(-DELTA)
    with pytest.raises(ObserverError, match="counts_per_rev"):
        quantize_encoder(np.zeros(1), 0)
    with pytest.raises(ObserverError, match="inertia"):
        ObserverParams.create([1.0, -1.0], 100.0)
    with pytest.raises(ObserverError, match="bandwidth"):
        ObserverParams.create([1.0, 1.0], [100.0])
    obs = VelocityObserver(ObserverParams.create([1.0], 100.0))
    with pytest.raises(ObserverError, match="dt"):
        obs.step(-1e-3, [0.0], [0.0])
    with pytest.raises(ObserverError, match="q_measured"):
        obs.step(T, [0.0, 1.0], [0.0])
