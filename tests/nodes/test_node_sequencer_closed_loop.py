"""Closed loop: plant + servo_board + jr3_board + sequencer (NAC) on the default experiment.

The arm holds while the JR3 board tares, moves along v0 in the align step, and
fixel 1 lands on the block's −y face. Once the impact bounce has died out the
fixel slides along the face with the contact force NAC's quasi-static
admittance predicts: with Y = A + B_des⁻¹ and the contact constraint w₁ᵀ v = 0,
f₁ = −w₁ᵀ v0 / (w₁ᵀ Y w₁). The sequencer's resolved fixel forces W⁻¹ f_e match
the plant's true contact forces.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from fg_msgs_py.diagnostic_msgs.msg import DiagnosticArray
from fg_nodes.boards.jr3_board import Jr3Board
from fg_nodes.boards.plant import PlantNode
from fg_nodes.boards.sequencer import Sequencer
from fg_nodes.boards.servo_board import ServoBoard
from fg_nodes.core.sequence import fixel_wrench_matrix
from fg_nodes.runtime import qos_profile_lockstep
from fg_nodes.runtime.context import create_context
from fg_nodes.runtime.executors import SingleThreadedExecutor


def _past(plant: PlantNode, tick: int) -> Callable[[], bool]:
    return lambda: bool(plant.sync.next_tick > tick)


def test_nac_approach_contact_and_fixel_forces_against_the_plant() -> None:
    ctx = create_context([])
    try:
        seq = Sequencer(context=ctx, cli_args=["--ros-args", "-p", "controller:=nac"])
        plant = PlantNode(context=ctx, cli_args=["--ros-args", "-p", "max_ticks:=3400"])
        servo = ServoBoard(context=ctx)  # the velocity-loop gain comes in each command
        jr3 = Jr3Board(context=ctx)
        states: list[tuple[int, str]] = []

        def on_status(msg: Any) -> None:
            vals = {kv.key: kv.value for kv in msg.status[0].values}
            t = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
            if not states or states[-1][1] != vals["state"]:
                states.append((t, vals["state"]))

        seq.create_subscription(
            DiagnosticArray, "/sequencer/status", on_status, qos_profile_lockstep
        )
        ex = SingleThreadedExecutor(context=ctx)
        for n in (plant, servo, jr3, seq):
            ex.add_node(n)
        record: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        for T in [*range(100, 2500, 100), *range(3000, 3400, 10)]:
            assert ex.spin_until(_past(plant, T), timeout_sec=60)
            gt = plant.plant.ground_truth()
            record[T] = (gt.fixture_pose.copy(), gt.contact_normal_forces.copy(), seq.fixel_forces)
        assert states[:2] == [(0, "hold"), (500_000_000, "align")]
        assert seq.machine.outcome == ""  # no false failure through the impact
        # hold: the arm stays put while the JR3 board tares
        drift = np.linalg.norm(record[500][0][:2] - record[100][0][:2])
        assert drift < 2e-4
        # free motion along v0 (friction lets it lag, not turn)
        v0 = np.array(seq.get_parameter("nominal_twist").value)
        d = record[2400][0][:2] - record[800][0][:2]
        assert np.dot(d, v0[:2]) / (np.linalg.norm(d) * np.linalg.norm(v0[:2])) > 0.95
        assert np.linalg.norm(d) > 0.4 * np.linalg.norm(v0[:2]) * 1.6
        # sliding contact on fixel 1 only
        late = [record[T] for T in range(3100, 3400, 10)]
        true_f = np.array([r[1] for r in late])
        seq_f = np.array([r[2] for r in late])
        assert np.all(true_f[:, 0] > 0.2) and np.all(true_f[:, 1:] == 0.0)
        np.testing.assert_allclose(seq_f.mean(axis=0), true_f.mean(axis=0), atol=0.05)
        A = np.array(seq.get_parameter("accommodation_matrix").value).reshape(3, 3)
        B = np.array(seq.get_parameter("b_des").value)
        w1 = fixel_wrench_matrix(
            seq.get_parameter("fixel_positions").value,
            seq.get_parameter("fixel_normals").value,
            float(np.mean([r[0][2] for r in late])),
        )[:, 0]
        predicted = -w1 @ v0 / (w1 @ (A + np.diag(1.0 / B)) @ w1)
        assert abs(true_f[:, 0].mean() - predicted) < 0.1 * predicted
    finally:
        ctx.shutdown()
