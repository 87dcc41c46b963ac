"""Chatter onset of NAC's designed admittance on the plant, against designed_nac_gain.

The pose and contact of the Table I fit (tests/core/test_plant_stability.py,
docs/plant.md): q = (0, π/2, −π), two fixels symmetric about the joint-4 axis
0.1 mm from a block face that loads joint 1; no friction.  One joint runs
``NACController`` (fg_nodes.core.control) as a one-joint law — task = that joint,
so f_e is its contact torque τ_e = Jᵀ f_e from the decoded JR3 channels, H its model
inertia H_ii(q), b_des, k_v per joint — with ω from encoder differences and one
servo tick of board delay; the others are servo-held.  Chatter = contact lost in
more than 20 % of the second half of the run, as in the fit.  The onset is
bisected in the additive product G = b_des·A (G_add of the thesis' NAC check) and
compared with the G at which designed_nac_gain's product P reaches the onset of
the same loop with k_v = 0 (NAC without its inner loop is accommodation control
with G_v = b_des, the fitted limit ≈ 2.0).  Nothing in the loop or the plant knows
a gain limit.
"""

from __future__ import annotations

import numpy as np
import pytest

from fg_nodes.core.control import (
    AccommodationController,
    AccommodationParams,
    NACController,
    NACParams,
)
from fg_nodes.core.rigs import HOLD_KD, HOLD_KP, sense
from fg_nodes.core.stability import designed_nac_gain
from fg_nodes.loaders import drive_model
from fg_nodes.press import table_one_plant

# bisections of the chatter onset on the plant: minutes of simulation, the slow tier
pytestmark = pytest.mark.slow

ZERO3 = (0.0, 0.0, 0.0)
TAU_STATIC = 4.0  # N·m: the joint-1 contact torque each run settles on
B_J1 = 9.0  # N·m·s/rad: Jᵀ B_des J on joint 1 for B_des = 33 N·s/m at the start pose
B_J4 = 0.33  # N·m·s/rad: B_des on the rotation


def _lost_fraction(G: float, joint: int, law: str, tau_c: float, k_v: float) -> float:
    """Fraction of the second half of the run with a fixel off the face."""
    plant, q0 = table_one_plant()
    i = {1: 0, 4: 2}[joint]
    b = B_J1 if joint == 1 else B_J4
    g = G / b  # the per-joint accommodation, rad/(N·m·s)
    # v0 such that the quasi-static contact torque is −TAU_STATIC on joint 1; none on joint 4
    w0 = TAU_STATIC * (g if law == "designed" else g + 1.0 / b) if joint == 1 else 0.0
    nac = NACController(
        NACParams.create(
            [[g]], [w0], [b], [k_v], n=1, admittance=law, compensation_time_constant=tau_c
        )
    )
    nac.reset(omega=[0.0])
    press = AccommodationController(  # joint 1 presses with a stable product (1.0) for joint 4
        AccommodationParams.create([[0.008]], [TAU_STATIC * 2.0 / 125.0], [125.0], n=1)
    )
    H_ii = float(plant.arm.inertia(q0)[i, i])
    dt = plant.params.servo_period
    prev = plant.encoder_angles()
    pending = np.zeros(3)
    T_end = 0.6 if joint == 1 else 1.0
    lost = []
    for _ in range(int(T_end / dt)):
        qe, w, tau_e = sense(plant, prev, dt)
        prev = qe
        tau = -HOLD_KP * (qe - q0) - HOLD_KD * w
        if joint == 4:
            tau[0] = press.step(dt, [qe[0]], [w[0]], [tau_e[0]], [[1.0]])[0]
            tau[1] = -4000.0 * (qe[1] - q0[1]) - 150.0 * w[1]
        tau[i] = nac.step(dt, [qe[i]], [w[i]], [tau_e[i]], [[1.0]], [[H_ii]])[0]
        plant.step(dt, pending)  # the torque computed last tick reaches the motors now
        pending = tau
        flags = plant.ground_truth().contact_flags
        lost.append(not (flags[1] and flags[2]))
    return float(np.mean(lost[len(lost) // 2 :]))


def _onset(joint: int, law: str, tau_c: float, k_v: float, lo: float, hi: float) -> float:
    """Bisected G_add at which the loop starts to chatter (resolution (hi − lo)/2⁷)."""
    assert _lost_fraction(lo, joint, law, tau_c, k_v) <= 0.2
    assert _lost_fraction(hi, joint, law, tau_c, k_v) > 0.2
    for _ in range(7):
        mid = 0.5 * (lo + hi)
        if _lost_fraction(mid, joint, law, tau_c, k_v) > 0.2:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


def _predicted_onset(
    joint: int, law: str, tau_c: float, k_v: float, limit: float, correction: bool = True
) -> float:
    """The G_add at which designed_nac_gain's P on ``joint`` reaches ``limit``."""
    plant, q0 = table_one_plant()
    i = {1: 0, 4: 2}[joint]
    b = B_J1 if joint == 1 else B_J4
    H = np.diag([1.0, 1.0, 1.0])
    H[i, i] = float(plant.arm.inertia(q0)[i, i])
    bs = np.ones(3)
    bs[i] = b
    kv = np.zeros(3)
    kv[i] = k_v
    drive = drive_model(plant.params)

    def P(G: float) -> float:
        A = np.zeros((3, 3))
        A[i, i] = G / b
        M = designed_nac_gain(
            A,
            np.eye(3),  # task = joint: Cartesian and joint forms coincide
            bs,
            compensation_time_constant=tau_c if law == "designed" else 1e9,
            drive=drive,
            k_v=kv if correction else None,
            H=H if correction else None,
        )
        return float(M[i, i])

    p0, p1 = P(0.0), P(1.0)  # P is affine in A
    return (limit - p0) / (p1 - p0)


@pytest.fixture(scope="module")
def joint1_limit() -> float:
    """Onset on joint 1 without the inner loop (accommodation with G_v = b_des)."""
    g = _onset(1, "additive", 0.0, 0.0, 0.5, 4.0)
    assert 1.75 < g < 2.25  # the fitted Table I limit, docs/plant.md
    return g


@pytest.mark.parametrize(
    ("law", "tau_c", "k_v"),
    [
        ("additive", 0.0, 126.0),
        ("designed", 0.0, 126.0),
        ("designed", 0.005, 126.0),
        ("designed", 0.02, 126.0),
        ("designed", 0.1, 126.0),
        ("designed", 0.005, 500.0),
    ],
)
def test_designed_onset_on_joint_1(joint1_limit: float, law: str, tau_c: float, k_v: float) -> None:
    # the unfiltered law with its inner loop also loses contact below G_add ≈ 0.5
    # (measured, not covered by the check): bisect the upper onset from inside the window
    measured = _onset(1, law, tau_c, k_v, 1.2 if tau_c == 0.0 and law == "designed" else 0.3, 4.0)
    predicted = _predicted_onset(1, law, tau_c, k_v, joint1_limit)
    assert measured == pytest.approx(predicted, abs=0.08), (measured, predicted)


def test_compensation_moves_the_onset_by_its_in_phase_part(joint1_limit: float) -> None:
    """Without the inner loop the designed law's onset is the limit plus ℓ = Re L(jω_p):
    1 unfiltered, → 0 for a long τ_c; a K_v-blind check (correction off) predicts it."""
    for tau_c, lo, hi in ((0.0, 2.0, 4.0), (0.02, 1.5, 3.5)):
        measured = _onset(1, "designed", tau_c, 0.0, lo, hi)
        predicted = _predicted_onset(1, "designed", tau_c, 0.0, joint1_limit, correction=False)
        assert measured - joint1_limit == pytest.approx(predicted - joint1_limit, abs=0.08)


def test_joint_4_inner_loop_correction_is_conservative() -> None:
    """Joint 4 pinned by both fixels: its k_v = 0 onset is far above 2; with k_v = 6 the
    measured onset lies between the corrected prediction and the experiment's gain."""
    limit = _onset(4, "additive", 0.0, 0.0, 1.0, 8.0)
    assert limit > 3.0
    measured = _onset(4, "designed", 0.1, 6.0, 0.05, 1.5)
    predicted = _predicted_onset(4, "designed", 0.1, 6.0, limit)
    assert predicted < measured < limit
    # the NAC experiment's P[q4,q4] (0.1 A_S, B_des 0.33, τ_c = 0.1 s) is 0.20
    assert measured > 0.2
