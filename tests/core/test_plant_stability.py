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

import math

import numpy as np
import pytest

from fg_nodes.core.plant import Plant, PlantParams
from fg_nodes.core.rigs import HOLD_KD, HOLD_KP, sense
from fg_nodes.loaders import build_plant

ZERO3 = (0.0, 0.0, 0.0)
TAU_STATIC = 4.0  # N·m, the joint-1 contact torque the feed-forward asks for


def _table_one_plant(ratio: float | None) -> tuple[Plant, np.ndarray]:
    base = PlantParams()
    q1, q2 = 0.0, math.pi / 2
    thf = -math.pi / 2  # fixture x axis along -y of base: the face normal
    q0 = np.array([q1, q2, thf - q1 - q2])
    changes: dict[str, object] = dict(
        initial_configuration=tuple(q0),
        friction_coulomb=ZERO3,
        friction_static=ZERO3,
        friction_viscous=ZERO3,
        fixel_positions=(0.05, 0.0, 0.0, -0.05, 0.0, 0.05),
        block_size=(0.1, 0.16),
        block_pose=(5.0, 5.0, 0.0),
    )
    if ratio is not None:
        changes["drive_inertia_ratio"] = ratio
    probe = build_plant(base.replace(**changes))
    x, y, th = probe.ground_truth().fixture_pose
    r = base.fixel_radius
    lx, ly = -r - 1e-4, -0.08  # block corner in fixture coordinates: face 0.1 mm away
    c, s = math.cos(th), math.sin(th)
    changes["block_pose"] = (x + c * lx - s * ly, y + s * lx + c * ly, th)
    return build_plant(base.replace(**changes)), q0


def _force_feedback_run(Gv: float, GA: float, ratio: float | None = None, T_end: float = 0.6):
    """Return (mean τ_e1, std τ_e1, fraction of ticks without contact, predicted τ_e1)."""
    plant, q0 = _table_one_plant(ratio)
    P = Gv * GA
    w_ff = TAU_STATIC * (1.0 + P) / Gv
    dt = plant.params.servo_period
    prev = plant.encoder_angles()
    pending = np.zeros(3)
    te1, lost = [], []
    for _ in range(int(T_end / dt)):
        qe, w, tau_e = sense(plant, prev, dt)
        prev = qe
        tau = -HOLD_KP * (qe - q0) - HOLD_KD * w
        tau[0] = Gv * (w_ff + GA * tau_e[0] - w[0])
        plant.step(dt, pending)  # the torque computed last tick reaches the motors now
        pending = tau
        te1.append(tau_e[0])
        lost.append(not any(plant.ground_truth().contact_flags))
    tail = np.array(te1[len(te1) // 2 :])
    return tail.mean(), tail.std(), float(np.mean(lost[len(lost) // 2 :])), -Gv * w_ff / (1 + P)


TABLE_ONE = [  # (G_v N·m·s/rad, G_A rad/(N·m·s), thesis response)
    (125.0, 0.020, "unstable"),
    (500.0, 0.005, "unstable"),
    (12.5, 0.200, "unstable"),
    (125.0, 0.010, "stable"),
    (250.0, 0.005, "stable"),
    (12.5, 0.100, "stable"),
]


@pytest.mark.parametrize(("Gv", "GA", "response"), TABLE_ONE)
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
