"""Contact instability out of the drive physics: Table I of the thesis.

Joint 1 runs the explicit force-feedback loop of accommodation control,
τ1 = G_v (ω_ff + G_A τ_e1 − ω1), with τ_e = Jᵀ f_e from the decoded JR3 channels,
ω from encoder differences, one servo tick of board-to-board delay; joints 2 and 4
are servo-held.  The pose has the joint-2 motion tangent to the block face, so the
contact loads joint 1 only (thesis: "joints 1 and 2 correspond to x and y").  Two
fixels placed symmetrically about the joint 4 axis press on the face, so the
plate does not pivot on the wrist.  Nothing in the loop or the plant knows a
gain limit: chatter comes from the motor/link inertia ratio of the drives.
"""

from __future__ import annotations

import numpy as np
import pytest

from fg_nodes.press import press_once, table_one


def _force_feedback_run(
    Gv: float, GA: float, ratio: float | None = None, T_end: float = 0.6
) -> tuple[float, float, float, float]:
    """(mean τ_e1, std τ_e1, fraction of ticks without contact, predicted τ_e1), of the
    second half of a press."""
    run = press_once(Gv, GA, ratio=ratio, duration=T_end)
    half = len(run.t) // 2
    tail = run.tau_e1[half:]
    lost = np.all(run.contact[half:] == 0.0, axis=1)
    return float(tail.mean()), float(tail.std()), float(np.mean(lost)), run.expected


@pytest.mark.parametrize(("Gv", "GA", "response"), table_one())
def test_table_one_rows(Gv: float, GA: float, response: str) -> None:
    mean, std, lost, eq = _force_feedback_run(Gv, GA)
    if response == "stable":
        assert lost == 0.0
        assert std < 0.05 * abs(eq), f"force ripple {std:.3f} N·m at G_v G_A = {Gv * GA}"
        # and it settles on the accommodation equilibrium -g_v v0 / (1 + g_v g_A)
        assert mean == pytest.approx(eq, rel=0.02)
    else:
        assert lost > 0.2, f"contact kept {1 - lost:.0%} of the time at G_v G_A = {Gv * GA}"
        assert std > 0.5 * abs(eq)


def test_transition_moves_with_the_inertia_ratio() -> None:
    # a product stable at the fitted ratio chatters when the motors are lighter ...
    _, std, lost, eq = _force_feedback_run(125.0, 0.0128)  # product 1.6
    assert lost == 0.0 and std < 0.05 * abs(eq)
    _, std, lost, eq = _force_feedback_run(125.0, 0.0128, ratio=1.0)
    assert lost > 0.2
    # ... and a chattering one becomes stable when they are heavier
    _, std, lost, eq = _force_feedback_run(125.0, 0.020, ratio=2.2)  # product 2.5
    assert lost == 0.0 and std < 0.05 * abs(eq)
