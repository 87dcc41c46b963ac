"""The second paper's insertion strategy on the AdeptOne (the peg_insert graph): feeling
its way by the contact state estimated from the JR3's wrench, the peg goes into the slot
it missed; pushed straight down the slot's axis it stays on the surface beside it."""

from __future__ import annotations

from pathlib import Path

import pytest

from fg_nodes.analysis.family import detect_family
from fg_nodes.graphs import peg_insert
from fg_nodes.loaders import load_sequence
from fg_nodes.peg import peg_from_bag, run_peg


def test_the_graph_puts_the_slot_beside_the_peg_and_the_insert_sequence_loads() -> None:
    g = peg_insert({"offset": "0.004", "guess": "0.002"})
    plant = next(s for s in g.nodes if s.executable == "plant").parameters[-1]
    seq = next(s for s in g.nodes if s.executable == "sequencer").parameters[-1]
    assert plant["environment"] == "slot" and seq["sequence"] == "insert"
    # the robot believes the slot 2 mm from where it is, the same angle
    dx = plant["slot_pose"][0] - seq["insert_slot_guess"][0]
    dy = plant["slot_pose"][1] - seq["insert_slot_guess"][1]
    assert (dx * dx + dy * dy) ** 0.5 == pytest.approx(0.002)
    assert plant["slot_pose"][2] == seq["insert_slot_guess"][2]
    kinds = [st.kind for st in load_sequence("insert").steps]
    assert kinds == ["hold", "insert", "done"]


@pytest.mark.slow
def test_feeling_its_way_inserts_the_peg_and_pushing_straight_down_does_not(
    tmp_path: Path,
) -> None:
    feel = run_peg(True, tmp_path / "on", max_time=9.0)
    assert feel.inserted_at is not None and feel.final_state == 5, feel
    assert feel.outcome == "converged" and "state 5" in feel.reason
    straight = run_peg(False, tmp_path / "off", max_time=9.0)
    assert straight.inserted_at is None and straight.final_state == 1, straight
    assert detect_family(tmp_path / "on") == "peg_insert"
    assert peg_from_bag(tmp_path / "off").summary() == "inserted: no"
