"""JR3 decoupling, tare, cascaded filters, saturation flags and the sensor→base transform."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fg_nodes.core.jr3 import (
    FULL_SCALE_COUNTS,
    CascadedLowPass,
    Jr3Error,
    Jr3Params,
    Jr3Processor,
    decouple,
    first_order_alpha,
    planar_wrench,
    raw_from_wrench,
    saturation_flags,
    sensor_to_base_planar,
    twist_sensor_to_base,
    wrench_sensor_to_base,
)
from fg_nodes.loaders import load_jr3_params

SEED = 31337
T = 1e-3


def _coupling(rng: np.random.Generator) -> np.ndarray:
    """A sensor's cross-coupling: identity plus a few per cent of random coupling."""
    return np.eye(6) + rng.normal(scale=0.03, size=(6, 6))


def test_config_loads_and_is_plausible() -> None:
    p = load_jr3_params()
    D = p.decoupling_matrix
    assert D.shape == (6, 6)
    off = D - np.diag(np.diag(D))
    assert np.all(np.abs(np.diag(D) - 1.0) < 0.1)
    assert 0.0 < np.abs(off).max() < 0.1
    assert np.allclose(p.stage_cutoffs_hz, p.filter_cutoff_hz / 4.0 ** np.arange(6))
    assert p.full_scale_counts == FULL_SCALE_COUNTS


def test_decoupling_inverts_coupling_on_quantized_counts() -> None:
    rng = np.random.default_rng(SEED)
    C = _coupling(rng)
    full_scale = np.array([100.0, 100.0, 200.0, 10.0, 10.0, 10.0])
    params = Jr3Params.create(np.linalg.inv(C), full_scale)
    scale = full_scale / FULL_SCALE_COUNTS
    offset = rng.uniform(-300, 300, size=6)
    proc = Jr3Processor(params)
    proc.tare(np.round(offset + rng.normal(scale=0.5, size=(400, 6))))
    for _ in range(50):
        w = rng.uniform(-0.5, 0.5, size=6) * full_scale
        raw = np.round(C @ (w / scale) + offset)
        got = proc.step(T, raw).unfiltered
        # error: half a count of rounding plus the tare's residual, through D
        bound = scale * (np.abs(params.decoupling_matrix).sum(axis=1) * (0.5 + 0.2))
        assert np.all(np.abs(got - w) <= bound)
    # the helper pair is an exact inverse without quantization
    w = rng.normal(size=6)
    assert np.allclose(decouple(raw_from_wrench(w, params, offset), params, offset), w)


def test_tare_removes_offsets() -> None:
    rng = np.random.default_rng(SEED + 1)
    params = load_jr3_params()
    offset = rng.uniform(-500, 500, size=6)
    noise = 2.0
    window = np.round(offset + rng.normal(scale=noise, size=(params.tare_samples, 6)))
    proc = Jr3Processor(params)
    untared = proc.step(T, window[0]).unfiltered
    assert np.all(np.abs(untared) > 10 * params.scale)  # the offsets read as a load
    bias = proc.tare(window)
    assert np.allclose(bias, offset, atol=5 * noise / np.sqrt(params.tare_samples) + 0.5)
    zero_load = np.round(offset + rng.normal(scale=noise, size=(200, 6)))
    readings = np.array([proc.step(T, r).unfiltered for r in zero_load])
    mean = readings.mean(axis=0)
    assert np.all(np.abs(mean) < params.scale * 1.5)


def _gain_at(filt: CascadedLowPass, freq: float, dt: float) -> np.ndarray:
    """Steady-state amplitude ratio of every stage for a sinusoid at ``freq`` Hz."""
    periods = 20
    n = max(round(periods / (freq * dt)), 200)
    t = np.arange(n) * dt
    x = np.sin(2 * np.pi * freq * t)
    filt.reset(np.zeros(filt.width))
    out = np.array([filt.step(dt, np.full(filt.width, xi))[:, 0] for xi in x])
    keep = t >= t[-1] - 5.0 / freq  # the last five periods
    basis = np.column_stack(
        [np.sin(2 * np.pi * freq * t[keep]), np.cos(2 * np.pi * freq * t[keep])]
    )
    coef, *_ = np.linalg.lstsq(basis, out[keep], rcond=None)
    return np.hypot(coef[0], coef[1])


def test_each_stage_is_3db_down_at_its_cutoff() -> None:
    """Each stage's own response (stage output over stage input) at f0 / 4^k is 1/√2."""
    dt, f0 = T, 125.0
    filt = CascadedLowPass(f0, stages=4, width=1)
    for k, fk in enumerate(filt.cutoffs_hz):
        gains = _gain_at(filt, float(fk), dt)
        own = gains[k] / (gains[k - 1] if k > 0 else 1.0)
        assert own == pytest.approx(1 / np.sqrt(2), rel=0.01)
        assert fk == pytest.approx(f0 / 4**k)


def test_cascade_cutoff_measured_by_bisection() -> None:
    """The −3 dB point of the cascade up to stage k, found by bisection on the measured
    response, lies just below f0 / 4^k as predicted by the product of the stage responses."""
    dt, f0 = T, 125.0
    filt = CascadedLowPass(f0, stages=3, width=1)

    def stage_mag(fc: float, f: float) -> float:
        a = first_order_alpha(fc, dt)
        z = np.exp(2j * np.pi * f * dt)
        return float(abs(a / (1 - (1 - a) / z)))

    for k, fk in enumerate(filt.cutoffs_hz):
        lo, hi = 0.5 * fk, 1.2 * fk
        for _ in range(12):
            mid = 0.5 * (lo + hi)
            if _gain_at(filt, mid, dt)[k] > 1 / np.sqrt(2):
                lo = mid
            else:
                hi = mid
        measured = 0.5 * (lo + hi)
        lo_p, hi_p = 0.5 * fk, 1.2 * fk
        for _ in range(40):
            mid = 0.5 * (lo_p + hi_p)
            mag = np.prod([stage_mag(float(c), mid) for c in filt.cutoffs_hz[: k + 1]])
            lo_p, hi_p = (mid, hi_p) if mag > 1 / np.sqrt(2) else (lo_p, mid)
        assert measured == pytest.approx(0.5 * (lo_p + hi_p), rel=0.01)
        assert 0.85 * fk < measured <= fk * 1.001


def test_step_response_time_constant_of_a_slow_stage() -> None:
    """Well below the sample rate a stage behaves as a continuous first-order lag τ = 1/(2π f)."""
    fc = 125.0 / 4**3
    filt = CascadedLowPass(fc, stages=1, width=1)
    filt.reset(np.zeros(1))
    y = np.array([filt.step(T, np.ones(1))[0, 0] for _ in range(2000)])
    t63 = (np.argmax(y >= 1 - np.exp(-1.0)) + 1) * T
    assert t63 == pytest.approx(1 / (2 * np.pi * fc), rel=0.02)


def test_reported_stage_follows_filter_stage() -> None:
    rng = np.random.default_rng(SEED + 2)
    base = load_jr3_params()
    for stage in (-1, 0, 2):
        p = Jr3Params.create(base.decoupling_matrix, base.full_scale, filter_stage=stage)
        proc = Jr3Processor(p)
        proc.tare(np.zeros((4, 6)))
        for raw in np.round(rng.normal(scale=300, size=(20, 6))):
            r = proc.step(T, raw)
        expected = r.unfiltered if stage < 0 else r.stages[stage]
        assert np.array_equal(r.wrench, expected)


def test_saturation_flagged() -> None:
    flags = saturation_flags([16384, -16384, 16383, 16000, 0, -16383])
    assert flags.tolist() == [True, True, True, False, False, True]
    params = load_jr3_params()
    proc = Jr3Processor(params)
    overload = np.zeros(6)
    overload[2] = 1.5 * params.full_scale[2]
    raw = np.clip(np.round(raw_from_wrench(overload, params)), -16384, 16383)
    reading = proc.step(T, raw)
    assert reading.any_saturated and reading.saturated[2]
    assert not proc.step(T, np.zeros(6)).any_saturated
    with pytest.raises(Jr3Error, match="saturated"):
        proc.tare(np.tile(raw, (5, 1)))


def test_frame_transform_preserves_power() -> None:
    """Virtual work: f_bᵀ v_b = f_sᵀ v_s for random wrenches, twists, poses, reference points."""
    rng = np.random.default_rng(SEED + 3)
    for _ in range(100):
        w_s, t_s = rng.normal(size=6), rng.normal(size=6)
        yaw = rng.uniform(-np.pi, np.pi)
        origin, ref = rng.normal(size=3), rng.normal(size=3)
        w_b = wrench_sensor_to_base(w_s, yaw, origin, ref)
        t_b = twist_sensor_to_base(t_s, yaw, origin, ref)
        assert w_b @ t_b == pytest.approx(w_s @ t_s, rel=1e-10, abs=1e-12)
        assert np.linalg.norm(w_b[:3]) == pytest.approx(np.linalg.norm(w_s[:3]))


def test_moment_transfer_by_finite_difference_work() -> None:
    """m_z about p equals the work of the wrench per unit rotation of the body about p."""
    rng = np.random.default_rng(SEED + 4)
    eps = 1e-6
    for _ in range(20):
        w_s = rng.normal(size=6)
        yaw = rng.uniform(-np.pi, np.pi)
        origin, ref = rng.normal(size=3), rng.normal(size=3)
        w_b = wrench_sensor_to_base(w_s, yaw, origin, ref)
        c, s = np.cos(eps), np.sin(eps)
        Rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
        d_origin = (Rz - np.eye(3)) @ (origin - ref)  # displacement of the sensing point
        f_b = w_b[:3]
        m_at_sensor = wrench_sensor_to_base(w_s, yaw, origin, origin)[3:]
        work = f_b @ d_origin + m_at_sensor[2] * eps
        assert w_b[5] == pytest.approx(work / eps, rel=1e-5, abs=1e-8)


def test_planar_reduction_matches_fixel_convention() -> None:
    """A pure force f at sensor point (x, y) gives m_z = x f_y − y f_x about the base origin."""
    f = np.array([2.0, -3.0, 0.0, 0.0, 0.0, 0.0])
    x, y = 0.5, 0.3
    fb = planar_wrench(wrench_sensor_to_base(f, 0.0, [x, y, -0.1]))
    assert np.allclose(fb, [2.0, -3.0, x * -3.0 - y * 2.0])
    yaw = 0.7
    fb = planar_wrench(wrench_sensor_to_base(f, yaw, [x, y]))
    fx = 2.0 * np.cos(yaw) + 3.0 * np.sin(yaw)
    fy = 2.0 * np.sin(yaw) - 3.0 * np.cos(yaw)
    assert np.allclose(fb, [fx, fy, x * fy - y * fx])


def test_bad_parameters_are_rejected(tmp_path: Path) -> None:
    D, fs = np.eye(6), np.ones(6)
    with pytest.raises(Jr3Error, match="decoupling_matrix"):
        Jr3Params.create(np.eye(5), fs)
    with pytest.raises(Jr3Error, match="singular"):
        Jr3Params.create(np.zeros((6, 6)), fs)
    with pytest.raises(Jr3Error, match="full_scale"):
        Jr3Params.create(D, -fs)
    with pytest.raises(Jr3Error, match="filter_stage"):
        Jr3Params.create(D, fs, filter_stage=6)
    with pytest.raises(Jr3Error, match="unknown"):
        Jr3Params.from_ros_parameters({"decoupling_matrix": D.ravel(), "full_scale": fs, "x": 1})
    with pytest.raises(Jr3Error, match="Nyquist"):
        first_order_alpha(600.0, 1e-3)
    bad = tmp_path / "jr3.yaml"
    bad.write_text("other_board:\n  ros__parameters: {}\n")
    with pytest.raises(Jr3Error, match="jr3_board"):
        load_jr3_params(bad)
    with pytest.raises(Jr3Error, match="raw"):
        Jr3Processor(Jr3Params.create(D, fs)).step(T, np.zeros(5))


def test_planar_helper_matches_full_transform() -> None:
    rng = np.random.default_rng(SEED + 5)
    for _ in range(10):
        w_s = rng.normal(size=6)
        pose = rng.normal(size=3)
        ref = rng.normal(size=2)
        full = wrench_sensor_to_base(w_s, pose[2], [pose[0], pose[1], 0.4], ref)
        assert np.allclose(sensor_to_base_planar(w_s, pose, ref, sensor_z=0.4), planar_wrench(full))
    # about the sensor point itself only the rotation acts
    w_s = np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.2])
    pose = np.array([0.4, 0.3, np.pi / 2])
    assert np.allclose(sensor_to_base_planar(w_s, pose, pose[:2]), [0.0, 1.0, 0.2])
