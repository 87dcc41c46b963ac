"""The cooperative graph: two mobile plants in their namespaces, their servo boards (the
slave's under force control), the truss stage and the master's plan record the core
loop's numbers; its bag is told apart and reported; bad set-ups are refused by name; the
whole insertion completes with the load shared."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from fg_nodes.analysis.family import detect_family, family_report
from fg_nodes.boards.mobile_servo_board import MobileServoBoard, MobileServoBoardError
from fg_nodes.boards.truss_stage import TrussStage, TrussStageError
from fg_nodes.cooperative import ROBOTS, CooperativeResult, cooperative_from_bag
from fg_nodes.core.cooperative import simulate
from fg_nodes.graphs import cooperative
from fg_nodes.runtime.compose import run_until_idle
from fg_nodes.runtime.context import create_context

SHORT = 0.3


@pytest.fixture(scope="module")
def short_run(tmp_path_factory: pytest.TempPathFactory) -> CooperativeResult:
    bag = tmp_path_factory.mktemp("coop") / "bag"
    run_until_idle(cooperative({"max_time": repr(SHORT), "bag_path": str(bag)}))
    return cooperative_from_bag(bag)


def test_the_graph_records_the_core_loops_numbers(short_run: CooperativeResult) -> None:
    core = simulate(duration=SHORT, record_every=1)
    n = len(core.t)
    assert len(short_run.t) == n + 1  # the plants' last tick, t = SHORT, too
    assert (short_run.tips[:n] == core.tips).all()
    assert (short_run.forces[:n] == -core.wrenches).all()
    assert (short_run.vehicles[:n] == core.vehicles).all()
    axis = core.segment[:, 2] + 0.5 * math.pi
    assert np.abs(short_run.segment[:n, 2] - axis).max() < 1e-12
    assert (short_run.segment[:n, :2] == core.segment[:, :2]).all()


def test_both_robots_carry_the_segment_from_the_start(short_run: CooperativeResult) -> None:
    late = short_run.t > 0.2
    lift = short_run.forces[late, :, 1].sum(axis=1)  # both hands' vertical force, N
    assert lift.mean() == pytest.approx(2.0 * 9.81, rel=0.1)
    assert (short_run.forces[late, 1, 1] > 5.0).all()  # the slave holds its share


def test_the_bag_is_of_the_cooperative_family(short_run: CooperativeResult) -> None:
    assert detect_family(short_run.bag) == "cooperative"
    rep = family_report(short_run.bag)
    assert "steady vertical force: robot_a" in rep.markdown
    assert "inserted: no" in rep.markdown
    assert all(f.exists() for f in rep.files)


def test_a_bag_without_the_truss_topics_is_refused(tmp_path: Path) -> None:
    from fg_nodes.graphs import ddc

    bag = tmp_path / "ddc"
    run_until_idle(ddc({"max_time": "0.02", "bag_path": str(bag)}))
    with pytest.raises(ValueError, match=r"no topic .*truss.* in the bag"):
        cooperative_from_bag(bag)


@pytest.mark.parametrize(
    ("values", "match"),
    [
        ({"force_axes": [0.0, 1.0, 0.0]}, "force_axes.*wrench_input"),
        ({"force_axes": [0.0, 0.5, 0.0], "wrench_input": True}, "force_axes: each must be 0 or 1"),
    ],
)
def test_force_control_without_the_wrist_is_refused_by_name(
    values: dict[str, object], match: str
) -> None:
    ctx = create_context([])
    try:
        with pytest.raises(MobileServoBoardError, match=match):
            MobileServoBoard(context=ctx, parameter_overrides=_overrides(values))
    finally:
        ctx.shutdown()


def test_a_bad_task_file_is_named(tmp_path: Path) -> None:
    bad = tmp_path / "task.yaml"
    bad.write_text("stage:\n  slant_deg: 70\n")
    ctx = create_context([])
    try:
        with pytest.raises(TrussStageError, match=r"task\.yaml.*stage slant"):
            TrussStage(context=ctx, parameter_overrides=_overrides({"task": str(bad)}))
    finally:
        ctx.shutdown()


def _overrides(values: dict[str, object]) -> list[object]:
    from fg_nodes.runtime.parameters import Parameter

    return [Parameter(k, value=v) for k, v in values.items()]


@pytest.mark.slow
def test_the_insertion_completes_with_the_load_shared(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from fg_nodes.cli.experiment import main

    assert main(["cooperative", "--ddc", "on", "--out", str(tmp_path)]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[-2].startswith("inserted: yes at ")
    assert lines[-1].startswith("steady vertical force: robot_a ")
    run = cooperative_from_bag(tmp_path / "cooperative_ddc_on")
    assert run.inserted and abs(run.angle_at_insertion - 84.0) < 1.0
    fa, fb = run.steady_vertical_force()
    assert abs(fa - 9.81) < 1.0 and abs(fb - 9.81) < 1.0
    assert abs(fa + fb - 2 * 9.81) < 0.1
    assert run.segment[-1, 1] < -0.1  # the bottom down in the socket
    assert ROBOTS == ("/robot_a", "/robot_b")
