"""Safety latches and guards (fg_nodes.core.safety) and the sequencer core's force trip."""

from __future__ import annotations

import numpy as np
import pytest

from fg_nodes.core.safety import JointGuard, JointLimits, SafetyLatch
from fg_nodes.core.sequence import ChatterDetector, CompletionDetector, Phase, SequenceMachine
from fg_nodes.core.sequencer import SequencerCore
from fg_nodes.loaders import load_arm, load_sequence
from fg_nodes.params.sequencer import SequencerParams
from fg_nodes.runtime.schema import board_schema

LIMITS = JointLimits((6.0, 8.0, 10.0), (-2.6, -2.5, -4.6), (2.6, 2.5, 4.6))


def test_the_first_cause_is_kept_and_a_reset_is_refused_while_it_holds() -> None:
    latch = SafetyLatch()
    assert latch.reset() == (True, "no safety trip is latched")
    assert latch.set("force_limit", "|f| = 90 N", 1.0)
    assert not latch.set("chatter", "later", 2.0)
    assert latch.trip is not None and latch.trip.cause == "force_limit" and latch.count == 1
    granted, message = latch.reset("|f| = 85 N")
    assert not granted and "still holds: |f| = 85 N" in message and latch.tripped
    granted, message = latch.reset()
    assert granted and "cleared force_limit at t = 1.000 s" in message and not latch.tripped


def test_joint_guard_velocity_and_outward_motion_beyond_a_limit() -> None:
    guard = JointGuard(LIMITS)
    q_in = [0.0, 0.0, 0.0]
    assert not guard.check(0.0, q_in, [5.9, -7.9, 9.9])
    assert guard.violation(q_in, [0.0, -8.1, 0.0]) == (
        "velocity_limit",
        "j2 at -8.1 rad/s, limit 8 rad/s",
    )
    beyond = [2.7, 0.0, 0.0]
    assert guard.violation(beyond, [-0.1, 0.0, 0.0]) is None  # moving back in
    assert guard.violation(beyond, [0.0, 0.0, 0.0]) is None  # at rest: may be driven back
    cause, detail = guard.violation(beyond, [0.1, 0.0, 0.0]) or ("", "")
    assert cause == "joint_limit" and "j1 at 2.7 rad moving out" in detail
    assert guard.check(3.0, [0.0, -2.6, 0.0], [0.0, -0.2, 0.0])
    assert guard.latch.trip is not None and guard.latch.trip.t == 3.0
    # latched: the condition gone, it stays until a reset, refused while the limit is broken
    assert guard.check(3.1, q_in, [0.0, 0.0, 0.0])
    assert not guard.reset(q_in, [0.0, 9.0, 0.0])[0]
    assert guard.reset(q_in, [0.0, 0.0, 0.0])[0] and not guard.latch.tripped


@pytest.mark.parametrize(
    ("velocity", "lower", "upper", "match"),
    [
        ((0.0, 8.0, 10.0), (-1.0,) * 3, (1.0,) * 3, r"velocity_limit\[0\]"),
        ((6.0, 8.0, float("nan")), (-1.0,) * 3, (1.0,) * 3, r"velocity_limit\[2\]"),
        ((6.0, 8.0, 10.0), (-1.0, 1.0, -1.0), (1.0,) * 3, r"joint_lower\[1\] = 1.0 must be below"),
    ],
)
def test_limits_name_the_bad_value(
    velocity: tuple[float, float, float],
    lower: tuple[float, float, float],
    upper: tuple[float, float, float],
    match: str,
) -> None:
    with pytest.raises(ValueError, match=match):
        JointLimits(velocity, lower, upper)


def _core(**overrides: object) -> SequencerCore:
    values = {**board_schema("sequencer").defaults(), **overrides}
    p = SequencerParams.from_values(values)
    machine = SequenceMachine(
        spec=load_sequence(p.sequence),
        completion=CompletionDetector(p.completion_force, p.completion_speed, p.completion_hold),
        chatter=ChatterDetector(
            p.chatter_window, p.chatter_rate, p.chatter_amplitude, p.period, p.chatter_hold
        ),
        timeout=p.timeout,
        force_limit=p.force_limit,
    )
    return SequencerCore(load_arm(), machine, p.settings(), start_requested=True)


def test_a_force_above_the_limit_trips_in_any_phase_and_backs_off_along_it() -> None:
    core = _core(force_limit=20.0, back_off_distance=0.004)
    q = np.array([-2.0, 1.75, 0.31])
    core.tick(0.0, q, np.zeros(3), np.zeros(3))
    assert core.machine.phase is Phase.RUNNING  # the hold step, not an align step
    f = np.array([15.0, -20.0, 0.3])  # |f| = 25 N
    core.tick(0.001, q, np.zeros(3), f)
    assert core.latch.trip is not None and core.latch.trip.cause == "force_limit"
    assert core.machine.phase is Phase.FAILED and core.machine.cause == "force_limit"
    assert core.q_hold is not None
    moved = core.jacobian(q) @ (core.q_hold - q)
    np.testing.assert_allclose(moved, [0.004 * 0.6, -0.004 * 0.8, 0.0], atol=1e-12)
    # latched: a start request does not start; a reset waits for the force to drop
    core.start_requested = True
    core.tick(0.002, q, np.zeros(3), f)
    assert core.machine.phase is Phase.FAILED
    assert not core.reset_safety()[0]
    core.tick(0.003, q, np.zeros(3), np.zeros(3))
    assert core.reset_safety()[0] and not core.latch.tripped
    core.start_requested = True
    core.tick(0.004, q, np.zeros(3), np.zeros(3))
    assert core.machine.phase is Phase.RUNNING and core.machine.cause == ""


def test_chatter_in_an_align_step_trips_the_latch() -> None:
    core = _core(force_limit=80.0)
    q = np.array([-2.0, 1.75, 0.31])
    t, k = 0.0, 0
    while core.machine.state != "align":
        core.tick(t, q, np.zeros(3), np.zeros(3))
        k += 1
        t = k * 1e-3
        assert k < 5000
    # a 180 Hz oscillation of the contact force, 5 N about 4 N: chatter, not a bounce
    began = t
    while not core.latch.tripped:
        f = 4.0 + 5.0 * np.sin(2 * np.pi * 180.0 * t)
        core.tick(t, q, np.zeros(3), np.array([0.0, -f, 0.0]))
        k += 1
        t = k * 1e-3
        assert k < 5000
    assert core.latch.trip is not None and core.latch.trip.cause == "chatter"
    print(f"\nchatter tripped {core.latch.trip.t - began:.3f} s after the oscillation began")
    assert core.machine.cause == "chatter" and core.controller is None
    # backed off along the mean load (4 N towards −y), whatever the phase of the oscillation
    assert core.q_hold is not None
    moved = core.jacobian(q) @ (core.q_hold - q)
    np.testing.assert_allclose(moved, [0.0, -0.005, 0.0], atol=1e-4)
