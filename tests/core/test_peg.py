"""The AdeptOne with a peg and a slot (the plant's slot environment) and the sequencer's
insert step: the peg's contacts come out of the plant's physics, the insertion reads
them as contact states from the JR3's wrench, and the step machine ends or fails it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fg_nodes.core.peg import PegInsertion
from fg_nodes.core.plant.params import PlantConfigError
from fg_nodes.core.sequence import SequenceMachine, sequence_from_dict
from fg_nodes.loaders import build_plant, load_arm, load_plant_params

Q0 = (-1.87425, 1.59435, 0.27990)  # the alignment's start pose (configs/thesis)


def _setup(offset: float) -> tuple[object, object, tuple[float, float, float], tuple[float, ...]]:
    """A plant with the slot 10 mm ahead of the peg's tip, ``offset`` m across its axis."""
    p0 = load_plant_params().replace(initial_configuration=list(Q0))
    arm = load_arm(p0.urdf or None, joint3_position=p0.joint3_position)
    fx, fy, fth = (float(c) for c in arm.fixture_pose(np.array(Q0)))
    px, py, axis = p0.peg_pose
    c, s = math.cos(fth), math.sin(fth)
    tip = np.array([fx + c * px - s * py, fy + s * px + c * py])
    alpha = fth + axis
    inward = np.array([-math.cos(alpha), -math.sin(alpha)])
    across = np.array([-inward[1], inward[0]])
    mouth = tip + 0.01 * inward + offset * across
    slot = (float(mouth[0]), float(mouth[1]), alpha - 0.5 * math.pi)
    p = p0.replace(environment="slot", slot_pose=list(slot), contact_friction=0.2)
    return build_plant(p), arm, slot, tuple(inward)


def _push(plant: object, arm: object, direction: tuple[float, ...], ticks: int) -> None:
    """A stiff Cartesian spring moving the fixture along ``direction`` at 20 mm/s."""
    K, D = np.diag([3000.0, 3000.0, 300.0]), np.diag([100.0, 100.0, 5.0])
    x0 = arm.fixture_pose(plant.q)  # type: ignore[attr-defined]
    for k in range(ticks):
        q, qd = plant.q, plant.qd  # type: ignore[attr-defined]
        J = arm.jacobian(q)  # type: ignore[attr-defined]
        move = min(0.06, 0.02 * k * 1e-3)
        xd = x0 + np.array([direction[0] * move, direction[1] * move, 0.0])
        e = xd - arm.fixture_pose(q)  # type: ignore[attr-defined]
        e[2] = math.remainder(e[2], 2 * math.pi)
        plant.step(1e-3, J.T @ (K @ e - D @ (J @ qd)))  # type: ignore[attr-defined]


def test_a_slot_that_touches_the_peg_at_the_start_is_refused() -> None:
    plant, _, slot, inward = _setup(0.012)
    p = plant.params  # type: ignore[attr-defined]
    mouth = np.array(slot[:2]) - 0.012 * np.array(inward)  # the surface behind the tip
    with pytest.raises(PlantConfigError, match="slot_pose"):
        build_plant(p.replace(slot_pose=[float(mouth[0]), float(mouth[1]), slot[2]]))


@pytest.mark.slow
@pytest.mark.parametrize(("offset", "state"), [(0.0, 5), (0.012, 1)])
def test_the_peg_goes_in_or_lands_beside_the_slot(offset: float, state: int) -> None:
    plant, arm, _, inward = _setup(offset)
    _push(plant, arm, inward, 3500)
    got, points = plant.slot_state()  # type: ignore[attr-defined]
    assert got == state
    assert points
    wrench = plant.ground_truth().contact_wrench_base  # type: ignore[attr-defined]
    assert float(np.hypot(wrench[0], wrench[1])) > 1.0  # the contact pushes back


@pytest.mark.slow
def test_the_insertion_reads_the_plants_contact_from_the_wrench() -> None:
    """At rest on the surface beside the slot, the insert step's estimate (the fixture's
    pose from the kinematics, the wrench the contacts put on the robot) names state 1 and
    puts the contact within 2 mm of the plant's: of its one contact, or, with the peg's
    tip face on the slot's edge and on the surface at once, of the segment between the
    two (the single contact the state assumes lies on their resultant)."""
    plant, arm, slot, inward = _setup(0.012)
    _push(plant, arm, inward, 3500)
    p = plant.params  # type: ignore[attr-defined]
    ins = PegInsertion(
        (p.peg_size[0], p.peg_size[1]),
        (p.peg_pose[0], p.peg_pose[1], p.peg_pose[2]),
        slot,
        p.slot_size[1],
    )
    wrench = plant.ground_truth().contact_wrench_base  # type: ignore[attr-defined]
    ins.tick(arm.fixture_pose(plant.q), wrench)  # type: ignore[attr-defined]
    assert ins.last is not None and ins.last.state == 1
    _, points = plant.slot_state()  # type: ignore[attr-defined]
    a, b = np.asarray(points[0]), np.asarray(points[-1])
    est = np.asarray(ins.estimate_in_base().points[0])
    u = (
        0.0
        if np.allclose(a, b)
        else float(np.clip((est - a) @ (b - a) / ((b - a) @ (b - a)), 0, 1))
    )
    assert float(np.hypot(*(est - (a + u * (b - a))))) < 2e-3


def test_an_insert_step_ends_when_completed_and_times_out() -> None:
    spec = sequence_from_dict(
        {"steps": [{"kind": "insert", "timeout": 1.0}, {"kind": "done"}]}, "test"
    )
    from fg_nodes.core.sequence import ChatterDetector, CompletionDetector

    def machine() -> SequenceMachine:
        return SequenceMachine(
            spec=spec,
            completion=CompletionDetector(1.0, 0.01, 0.1),
            chatter=ChatterDetector(0.1, 50.0, 1.0, 1e-3, 0.1),
            timeout=15.0,
            force_limit=80.0,
        )

    m = machine()
    m.start(0.0)
    m.update(0.5, 1e-3, np.zeros(3))
    m.complete(0.5, "named state 5")
    assert m.outcome == "converged"
    m = machine()
    m.start(0.0)
    m.update(1.0, 1e-3, np.zeros(3))
    assert m.outcome == "failed" and "timeout" in m.reason
