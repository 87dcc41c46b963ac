"""Board parameter schemas: YAML -> declared parameters with descriptors, validated on set."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from fg_nodes.runtime import Parameter
from fg_nodes.runtime.context import Context, create_context
from fg_nodes.runtime.node import Node
from fg_nodes.runtime.schema import SchemaError, declare_schema, load_schema

SCHEMA = """
demo_board:
  velocity_gain:
    type: double_array
    default: [126.0, 126.0, 0.5]
    units: N·m·s/rad
    description: velocity-loop gain per joint
    min: 0.0
    length: 3
  controller:
    type: string
    default: nac
    choices: [nac, accommodation]
  stages:
    type: integer
    default: 2
    min: 0
    max: 6
  period: {type: double, default: 1, min: 0.0001}
  scale: {type: double, default: 1.0}
"""


@pytest.fixture
def ctx() -> Iterator[Context]:
    c = create_context([])
    yield c
    c.shutdown()


def schema_file(tmp_path: Path, text: str = SCHEMA) -> Path:
    p = tmp_path / "demo_board.yaml"
    p.write_text(text)
    return p


def test_declares_with_descriptors_and_validates(ctx: Context, tmp_path: Path) -> None:
    schema = load_schema(schema_file(tmp_path))
    node = Node("demo_board", context=ctx)
    values = declare_schema(node, schema)
    assert values() == {
        "velocity_gain": [126.0, 126.0, 0.5],
        "controller": "nac",
        "stages": 2,
        "period": 1.0,
        "scale": 1.0,
    }
    d = node.describe_parameter("velocity_gain")
    assert "N·m·s/rad" in d.description and d.floating_point_range[0].from_value == 0.0
    assert "length 3" in d.additional_constraints
    cases = {
        "velocity_gain": ([1.0, 2.0], "expected 3 values"),
        "controller": ("pid", "not one of nac, accommodation"),
        "stages": (7, "doesn't comply"),
        "period": (0.0, "doesn't comply"),
        "scale": (float("nan"), "scale: nan is not finite"),
    }
    for name, (value, reason) in cases.items():
        r = node.set_parameters([Parameter(name, value=value)])[0]
        assert not r.successful and reason in r.reason, (name, r.reason)
    r = node.set_parameters([Parameter("velocity_gain", value=[1.0, -2.0, 3.0])])[0]
    assert not r.successful and "velocity_gain" in r.reason and "-2.0" in r.reason
    assert node.set_parameters([Parameter("controller", value="accommodation")])[0].successful


def test_bad_override_stops_the_node(ctx: Context, tmp_path: Path) -> None:
    schema = load_schema(schema_file(tmp_path))
    node = Node("demo_board", context=ctx, cli_args=["--ros-args", "-p", "controller:=pid"])
    with pytest.raises(Exception, match="controller"):
        declare_schema(node, schema)


@pytest.mark.parametrize(
    "text",
    [
        "demo_board:\n  x: {type: double}\n",
        "demo_board:\n  x: {type: float, default: 1.0}\n",
        "demo_board:\n  x: {type: double, default: abc}\n",
        "demo_board:\n  x: {type: double, default: 1.0, unit: m}\n",
        "demo_board:\n  x: {type: double, default: -1.0, min: 0.0}\n",
        "- 1\n",
    ],
)
def test_malformed_schemas(tmp_path: Path, text: str) -> None:
    with pytest.raises(SchemaError, match="demo_board"):
        load_schema(schema_file(tmp_path, text))


def test_board_check_sees_the_whole_set_and_apply_runs_after_success(
    ctx: Context, tmp_path: Path
) -> None:
    schema = load_schema(schema_file(tmp_path))
    node = Node("demo_board", context=ctx)
    applied: list[dict[str, object]] = []

    def check(values: dict[str, object]) -> str:
        if values["controller"] == "accommodation" and values["stages"] == 0:
            return "accommodation needs at least one filter stage"
        return ""

    declare_schema(node, schema, check=check, apply=applied.append)
    ok = node.set_parameters_atomically([Parameter("stages", value=0)])
    assert ok.successful and applied[-1]["stages"] == 0
    r = node.set_parameters([Parameter("controller", value="accommodation")])[0]
    assert (r.successful, r.reason) == (False, "accommodation needs at least one filter stage")
    assert len(applied) == 1 and node.get_parameter("controller").value == "nac"
    r = node.set_parameters_atomically(
        [Parameter("controller", value="accommodation"), Parameter("stages", value=2)]
    )
    assert r.successful and applied[-1]["controller"] == "accommodation"


SCALAR_SCHEMA = """
demo_board:
  damping:
    type: double_array
    default: [33.0, 33.0, 0.33]
    min: 0.0
    length: 3
    scalar: true
"""


def test_scalar_array_takes_one_double_or_the_array(tmp_path: Path, ctx: Context) -> None:
    path = tmp_path / "s.yaml"
    path.write_text(SCALAR_SCHEMA)
    schema = load_schema(path)
    node = Node("scalar_board", context=ctx)
    declare_schema(node, schema)
    assert node.describe_parameter("damping").dynamic_typing
    assert node.set_parameters([Parameter("damping", value=40.0)])[0].successful
    assert node.get_parameter("damping").value == 40.0
    assert node.set_parameters([Parameter("damping", value=[1.0, 2.0, 3.0])])[0].successful
    for bad, reason in [
        (40, "damping: expected a double or 3 doubles, got int 40"),
        ("40", "damping: expected a double or 3 doubles, got str '40'"),
        ([1.0, 2.0], "damping: expected 3 values, got 2"),
        ([40, 40, 1], "damping: expected a double or 3 doubles, got list [40, 40, 1]"),
        ([True, True, True], "got list [True, True, True]"),
        (["a", "b", "c"], "got list ['a', 'b', 'c']"),
        (-1.0, "-1.0"),
    ]:
        res = node.set_parameters([Parameter("damping", value=bad)])[0]
        assert not res.successful and reason in res.reason, (bad, res.reason)
    assert node.get_parameter("damping").value == [1.0, 2.0, 3.0]


def test_scalar_only_for_double_arrays(tmp_path: Path) -> None:
    path = tmp_path / "s.yaml"
    path.write_text("b:\n  x: {type: double, default: 1.0, scalar: true}\n")
    with pytest.raises(SchemaError, match="'scalar' is for double_array"):
        load_schema(path)
