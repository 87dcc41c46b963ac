"""Sequencer core: fixel-force resolution, strategy validation, detectors and the step machine."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from fg_nodes.core.accommodation import design_geometry
from fg_nodes.core.sequence import (
    ChatterDetector,
    CompletionDetector,
    Phase,
    SequenceError,
    SequenceMachine,
    StrategyRejectedError,
    fixel_wrench_matrix,
    resolve_fixel_forces,
    sequence_from_dict,
    validate_strategy,
)
from fg_nodes.loaders import load_arm, load_geometry, load_sequence

POS = [-0.05, 0.0, 0.0, 0.05, 0.0, 0.10]
NRM = [0.0, -1.0, 1.0, 0.0, 1.0, 0.0]
V0 = np.array([-0.01, 0.02, 0.0])


def test_wrench_matrix_is_the_appendix_a_geometry_in_si() -> None:
    W = fixel_wrench_matrix(POS, NRM)
    np.testing.assert_allclose(W, load_geometry().W_si, atol=1e-15)


def test_fixel_forces_resolve_a_synthetic_contact_wrench_at_any_yaw() -> None:
    rng = np.random.default_rng(4)
    for yaw in (0.0, 0.06, -0.3):
        W = fixel_wrench_matrix(POS, NRM, yaw)
        f = rng.uniform(0.5, 20.0, 3)
        np.testing.assert_allclose(resolve_fixel_forces(W, W @ f), f, rtol=1e-12)
        # a pure push on fixel 1 only: the others resolve to zero
        np.testing.assert_allclose(resolve_fixel_forces(W, W[:, 0] * 3.0), [3.0, 0, 0], atol=1e-12)
    with pytest.raises(SequenceError, match="singular"):
        resolve_fixel_forces(fixel_wrench_matrix([0, 0, 0, 1, 0, 2], [1, 0, 1, 0, 1, 0]), V0)
    with pytest.raises(SequenceError, match="normal 2 is zero"):
        fixel_wrench_matrix(POS, [0, -1, 0, 0, 1, 0])


def _design() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    A = 0.002 * design_geometry(load_geometry(), velocity_scale=0.05).A_si
    J = load_arm().jacobian([-0.35, 1.75, -1.4])
    return A, fixel_wrench_matrix(POS, NRM), J


def test_validate_strategy_accepts_the_default_and_names_each_failing_test() -> None:
    A, W, J = _design()
    gv = [126.0, 126.0, 6.0]
    ok = validate_strategy(A, V0, W, J, "accommodation", g_v=gv, b_des=None, max_stable_gain=1.8)
    assert ok.stable and max(ok.g_tau_diag) < 1.8 and all(x < 0 for x in ok.t1)
    ok = validate_strategy(
        A, V0, W, J, "nac", g_v=None, b_des=[33.0, 33.0, 0.33], max_stable_gain=1.8
    )
    assert ok.stable
    with pytest.raises(StrategyRejectedError, match="test 1") as e1:
        validate_strategy(A, -V0, W, J, "accommodation", g_v=gv, b_des=None, max_stable_gain=1.8)
    assert e1.value.test.startswith("test 1") and "fixel 1" in str(e1.value)
    with pytest.raises(StrategyRejectedError, match="test 3"):
        validate_strategy(-A, V0, W, J, "accommodation", g_v=gv, b_des=None, max_stable_gain=1.8)
    with pytest.raises(StrategyRejectedError, match="stability limit") as e3:
        validate_strategy(
            A, V0, W, J, "accommodation", g_v=[126, 126, 60.0], b_des=None, max_stable_gain=1.8
        )
    assert "G_tau[q4,q4]" in str(e3.value)
    # allowed on request: the check still reports the set unstable
    r = validate_strategy(
        A,
        V0,
        W,
        J,
        "accommodation",
        g_v=[126, 126, 60.0],
        b_des=None,
        max_stable_gain=1.8,
        allow_unstable_gains=True,
    )
    assert not r.stable and r.g_tau_diag[2] > 1.8


def test_completion_needs_all_fixels_loaded_at_rest_on_average_over_the_hold_time() -> None:
    det = CompletionDetector(force=1.0, speed=1e-3, hold=0.05)
    dt = 0.001
    fired = [det.update(dt, [2.0, 1.5, 1.2], 0.0) for _ in range(60)]
    assert fired.index(True) == 49  # 50 samples of 1 ms = 0.05 s
    det.reset()
    assert not any(det.update(dt, [2.0, 0.5, 1.2], 0.0) for _ in range(100))  # fixel 2 light
    assert not any(det.update(dt, [2.0, 2.0, 2.0], 0.01) for _ in range(100))  # moving
    # stick-slip at rest: fixels 2 and 3 take turns, each loaded on average -> fires
    det.reset()
    hunt = [[2.0, 3.0, 0.2] if (k // 7) % 2 else [2.0, 0.1, 2.5] for k in range(60)]
    assert any(det.update(dt, f, 0.0) for f in hunt)
    # fixel 3 lifted for most of the window -> its mean is below the threshold
    det.reset()
    lift = [[2.0, 2.0, 2.0]] * 20 + [[2.0, 2.0, 0.0]] * 40
    assert not any(det.update(dt, f, 0.0) for f in lift)
    # a non-finite sample empties the window: the full hold is needed again
    det.reset()
    seq = [[2, 2, 2]] * 40 + [[2, float("nan"), 2]] + [[2, 2, 2]] * 49
    assert not any(det.update(dt, f, 0.0) for f in seq)
    assert det.update(dt, [2, 2, 2], 0.0)


def test_chatter_detector_fires_on_oscillation_not_on_noise_or_steps() -> None:
    dt = 0.001
    rng = np.random.default_rng(9)
    t = np.arange(400) * dt
    noise = 0.02 * rng.standard_normal((400, 3))  # JR3 noise level, N
    ramp = np.column_stack([np.minimum(t * 50.0, 10.0), -np.minimum(t * 80, 12), 0 * t])
    chatter = np.column_stack([5.0 * np.sin(2 * np.pi * 180.0 * t), 0 * t, 0 * t])
    for signal, expect in ((noise + ramp, False), (noise + ramp + chatter, True)):
        det = ChatterDetector(window=0.05, rate=100.0, amplitude=0.3, dt=dt)
        fired = [det.update(x) for x in signal]
        assert any(fired) is expect
    # slow oscillation (a 5 Hz wobble of the contact) is not chatter
    det = ChatterDetector(window=0.05, rate=100.0, amplitude=0.3, dt=dt)
    slow = np.column_stack([8.0 * np.sin(2 * np.pi * 5.0 * t), 0 * t, 0 * t]) + noise
    assert not any(det.update(x) for x in slow)
    # a decaying bounce shorter than the hold time is not chatter; the same kept up is
    det = ChatterDetector(window=0.05, rate=100.0, amplitude=0.3, dt=dt, hold=0.2)
    burst = chatter * np.exp(-t / 0.05)[:, None] + noise
    assert not any(det.update(x) for x in burst)
    det.reset()
    fired = [det.update(x) for x in chatter + noise]
    assert fired.index(True) == pytest.approx(250, abs=3)  # window 50 + hold 200 samples
    with pytest.raises(SequenceError, match="chatter_rate"):
        ChatterDetector(window=0.05, rate=0.0, amplitude=0.3, dt=dt)


def _machine(**kw: float) -> SequenceMachine:
    return SequenceMachine(
        spec=load_sequence("alignment"),
        completion=CompletionDetector(1.0, 1e-3, 0.02),
        chatter=ChatterDetector(0.05, 100.0, 0.3, 0.001),
        timeout=kw.get("timeout", 2.0),
        force_limit=kw.get("force_limit", 50.0),
    )


def test_machine_runs_hold_align_done_on_synthetic_contact() -> None:
    m = _machine()
    assert m.state == "idle"
    m.start(0.0)
    dt = 0.001
    states, entered = [], []
    W = fixel_wrench_matrix(POS, NRM)
    for k in range(1, 1200):
        t = k * dt
        f = np.clip((t - 0.6) * 20.0, 0.0, 3.0) * np.array([1.0, 0.7, 0.9])  # fixels load up
        r = m.update(t, dt, W @ f, f, 0.0 if t > 0.7 else 0.02)
        states.append(m.state)
        if r.entered:
            entered.append((round(t, 3), m.state))
    assert entered[:2] == [(0.001, "hold"), (0.5, "align")]  # start is reported on the first tick
    assert entered[2][1] == "done" and 0.7 < entered[2][0] < 0.9
    assert m.outcome == "converged" and m.phase is Phase.DONE


@pytest.mark.parametrize(
    ("case", "reason"),
    [("timeout", "timeout"), ("force", "force limit"), ("chatter", "chatter")],
)
def test_machine_failures(case: str, reason: str) -> None:
    m = _machine(timeout=0.3)
    m.start(0.0)
    dt = 0.001
    for k in range(1, 1500):
        t = k * dt
        fe = np.zeros(3)
        if case == "force" and t > 0.6:
            fe = np.array([60.0, 0.0, 0.0])
        if case == "chatter" and t > 0.55:
            fe = np.array([0.0, 4.0 * np.sin(2 * np.pi * 200 * t), 0.0])
        m.update(t, dt, fe, np.zeros(3), 0.0)
        if m.outcome:
            break
    assert m.outcome == "failed" and m.phase is Phase.FAILED
    assert reason in m.reason
    if case == "timeout":
        assert abs(t - 0.8) < 2e-3


def test_machine_step_and_abort() -> None:
    m = _machine()
    with pytest.raises(SequenceError, match="cannot step"):
        m.step(0.0)
    m.start(0.0)
    with pytest.raises(SequenceError, match="already running"):
        m.start(0.1)
    assert m.step(0.1) == "align"
    m.abort("operator")
    assert m.outcome == "aborted" and m.state == "aborted"
    with pytest.raises(SequenceError, match="cannot abort"):
        m.abort()


def test_a_paused_step_keeps_its_clock_and_detectors_stopped() -> None:
    m = _machine(timeout=0.3)
    with pytest.raises(SequenceError, match="cannot pause"):
        m.pause(0.0)
    m.start(0.0)
    dt = 0.001
    for k in range(1, 600):  # into the align step (the hold lasts 0.5 s)
        m.update(k * dt, dt, np.zeros(3), np.zeros(3), 0.0)
    assert m.state == "align"
    m.pause(0.6)
    assert m.state == "paused" and m.outcome == "" and m.active
    with pytest.raises(SequenceError, match="already paused"):
        m.start(0.7)
    with pytest.raises(SequenceError, match="cannot step"):
        m.step(0.7)
    # 5 s paused: far past the 0.3 s timeout, and a force past the limit; neither counts
    for k in range(600, 5600):
        m.update(k * dt, dt, np.array([90.0, 0.0, 0.0]), np.zeros(3), 0.0)
    assert m.phase is Phase.PAUSED and m.outcome == ""
    assert m.elapsed(5.6) == pytest.approx(0.6)
    m.resume(5.6)
    assert m.state == "align" and m.elapsed(5.7) == pytest.approx(0.7)
    with pytest.raises(SequenceError, match="cannot resume"):
        m.resume(5.7)
    t = 5.6
    while not m.outcome:
        t += dt
        m.update(t, dt, np.zeros(3), np.zeros(3), 0.0)
    # the step had run 0.1 s before the pause: its timeout ends 0.2 s after the resume
    assert "timeout" in m.reason and t == pytest.approx(5.8, abs=2e-3)


def test_a_paused_sequence_can_be_aborted() -> None:
    m = _machine()
    m.start(0.0)
    m.pause(0.1)
    m.abort("operator")
    assert m.outcome == "aborted" and m.state == "aborted"


@pytest.mark.parametrize(
    ("doc", "match"),
    [
        ({"steps": []}, "non-empty"),
        ({"steps": [{"kind": "spin"}]}, "not one of"),
        ({"steps": [{"kind": "hold", "duration": -1}, {"kind": "done"}]}, "duration"),
        ({"steps": [{"kind": "hold"}]}, "last step"),
        ({"steps": [{"kind": "done", "speed": 3}]}, "unknown keys"),
        (
            {"steps": [{"kind": "align", "duration": 1.0, "timeout": 2.0}, {"kind": "done"}]},
            "a duration .* or a timeout",
        ),
    ],
)
def test_bad_sequences_are_rejected(doc: dict[str, object], match: str) -> None:
    with pytest.raises(SequenceError, match=match):
        sequence_from_dict(doc)


def test_unknown_sequence_name() -> None:
    with pytest.raises(SequenceError, match="no sequence named"):
        load_sequence("no_such_sequence")


def test_an_align_step_with_a_duration_settles_without_completion_and_keeps_failing() -> None:
    spec = load_sequence("alignment_equilibrium")
    assert [(s.name, s.kind, s.duration) for s in spec.steps] == [
        ("hold", "hold", 0.5),
        ("align", "align", 0.0),
        ("settle", "align", 3.0),
        ("done", "done", 0.0),
    ]

    def run(force_after: float | None) -> tuple[list[tuple[float, str]], SequenceMachine]:
        m = SequenceMachine(
            spec=spec,
            completion=CompletionDetector(1.0, 1e-3, 0.02),
            chatter=ChatterDetector(0.05, 100.0, 0.3, 0.001),
            timeout=2.0,  # shorter than hold + align + settle: the settle step has no timeout
            force_limit=50.0,
        )
        m.start(0.0)
        W = fixel_wrench_matrix(POS, NRM)
        entered = []
        for k in range(1, 6000):
            t = k * 0.001
            f = np.clip((t - 0.6) * 20.0, 0.0, 3.0) * np.array([1.0, 0.7, 0.9])
            fe = W @ f
            if force_after is not None and t > force_after:
                fe = np.array([60.0, 0.0, 0.0])
            if m.update(t, 0.001, fe, f, 0.0 if t > 0.7 else 0.02).entered:
                entered.append((round(t, 3), m.state))
            if m.outcome:
                break
        return entered, m

    entered, m = run(None)
    (_, s1), (t_settle, s2), (t_done, s3) = entered[1:4]
    assert (s1, s2, s3) == ("align", "settle", "done")
    assert 0.7 < t_settle < 0.9 and t_done == pytest.approx(t_settle + 3.0, abs=2e-3)
    assert m.outcome == "converged" and "fixel forces" in m.reason  # the align step's reason
    # a failure during settling still ends the sequence
    _, failed = run(2.0)
    assert failed.outcome == "failed" and "force limit" in failed.reason


def _settle_run(contact: Callable[[int, float, np.ndarray], np.ndarray]) -> SequenceMachine:
    """alignment_equilibrium on fixel forces ramping to (3, 2.1, 2.7) N from 0.6 s, at rest
    from 0.7 s; ``contact(k, t, f)`` changes tick k's forces."""
    m = SequenceMachine(
        spec=load_sequence("alignment_equilibrium"),
        completion=CompletionDetector(1.0, 1e-3, 0.02),
        chatter=ChatterDetector(0.05, 100.0, 0.3, 0.001),
        timeout=5.0,
        force_limit=50.0,
    )
    m.start(0.0)
    W = fixel_wrench_matrix(POS, NRM)
    for k in range(1, 6000):
        t = k * 0.001
        f = contact(k, t, np.clip((t - 0.6) * 20.0, 0.0, 3.0) * np.array([1.0, 0.7, 0.9]))
        m.update(t, 0.001, W @ f, f, 0.0 if t > 0.7 else 0.02)
        if m.outcome:
            break
    return m


def test_a_settle_step_that_ends_out_of_contact_fails_naming_the_fixel() -> None:
    def lift(k: int, t: float, f: np.ndarray) -> np.ndarray:
        if t > 2.0:  # fixel 2 lifts off while the strategy settles
            f[1] = 0.0
        return f

    m = _settle_run(lift)
    assert m.outcome == "failed"
    assert "step settle: after 3 s fixel 2 below 1 N" in m.reason


def test_a_settle_step_judges_the_contact_on_average_so_hunting_fixels_pass() -> None:
    """Stick-slip at rest: fixels 2 and 3 take turns; each is loaded on average over the step."""

    def hunt(k: int, t: float, f: np.ndarray) -> np.ndarray:
        if t > 1.0 and (k // 40) % 2:  # from then on, fixels 2 and 3 alternate every 40 ms
            f[1], f[2] = 0.0, 2 * f[2]
        elif t > 1.0:
            f[1], f[2] = 2 * f[1], 0.0
        return f

    m = _settle_run(hunt)
    assert m.outcome == "converged", m.reason


def test_completion_takes_the_net_motion_so_micro_slips_at_rest_do_not_count() -> None:
    dt = 0.001
    det = CompletionDetector(force=1.0, speed=2e-3, hold=0.05)
    # a hunting contact: the velocity swings ±7 mm/s every 10 ms around no net motion
    slips = [[0.007 if (k // 10) % 2 else -0.007, 0.0] for k in range(60)]
    assert any(det.update(dt, [2.0, 2.0, 2.0], v) for v in slips)
    # a steady drift of 3 mm/s is motion, whatever its sign changes elsewhere
    det.reset()
    assert not any(det.update(dt, [2.0, 2.0, 2.0], [0.0, -0.003]) for _ in range(100))
    # a scalar speed is averaged as it comes: 7 mm/s is not at rest
    det.reset()
    assert not any(det.update(dt, [2.0, 2.0, 2.0], 0.007) for _ in range(100))
