"""The typed parameter models: generated from the schemas, validated whole, one owner each."""

from __future__ import annotations

import dataclasses
import importlib

import pytest

from fg_nodes.params import BoardParams, ParamsError
from fg_nodes.params import generate as gen
from fg_nodes.params.contact_estimator import ContactEstimatorParams
from fg_nodes.params.contact_rig import ContactRigParams
from fg_nodes.params.contact_sequencer import ContactSequencerParams
from fg_nodes.params.coop_sequencer import CoopSequencerParams
from fg_nodes.params.fault_relay import FaultRelayParams
from fg_nodes.params.jr3_board import Jr3BoardParams
from fg_nodes.params.mobile_plant import MobilePlantParams
from fg_nodes.params.mobile_sequencer import MobileSequencerParams
from fg_nodes.params.mobile_servo_board import MobileServoBoardParams
from fg_nodes.params.plant import PlantNodeParams
from fg_nodes.params.recorder import RecorderParams
from fg_nodes.params.sequencer import SequencerParams
from fg_nodes.params.servo_board import ServoBoardParams
from fg_nodes.params.truss_stage import TrussStageParams
from fg_nodes.runtime.schema import board_schema

MODELS: list[type[BoardParams]] = [
    PlantNodeParams,
    ServoBoardParams,
    Jr3BoardParams,
    SequencerParams,
    RecorderParams,
    MobilePlantParams,
    MobileServoBoardParams,
    MobileSequencerParams,
    ContactEstimatorParams,
    ContactRigParams,
    ContactSequencerParams,
    TrussStageParams,
    CoopSequencerParams,
    FaultRelayParams,
]


def test_generated_fields_are_current() -> None:
    assert gen.OUTPUT.read_text(encoding="utf-8") == gen.render(), (
        "fg_nodes/params/_fields.py is stale: run python -m fg_nodes.params.generate"
    )


@pytest.mark.parametrize("model", MODELS, ids=lambda m: m.BOARD)
def test_model_fields_are_the_schema(model: type[BoardParams]) -> None:
    schema = board_schema(model.BOARD)
    assert [f.name for f in dataclasses.fields(model)] == list(schema.params)
    p = model.from_values()
    assert p.values() == schema.defaults()
    assert model.from_values(p.values()) == p


def test_every_board_with_a_schema_has_a_model() -> None:
    fields = importlib.import_module("fg_nodes.params._fields")
    names = {gen.class_name(b) for b in gen.BOARDS}
    assert names == set(fields.__all__)
    assert {m.BOARD for m in MODELS} | {"host"} == set(gen.BOARDS)


def test_values_are_typed_and_checked() -> None:
    p = SequencerParams.from_values({"g_v": 125.0, "nominal_twist_multiple": 2})
    assert p.g_v == 125.0 and list(p.g_v_joint) == [125.0] * 3
    assert p.nominal_twist == (-0.01, 0.02, 0.0) and list(p.v0) == [-0.02, 0.04, 0.0]
    assert list(p.velocity_gain) == list(p.k_v_joint)  # default controller NAC
    assert list(p.replace(controller="accommodation").velocity_gain) == [125.0] * 3
    for values, match in (
        ({"nominal_twist_multiple": 7}, "nominal_twist_multiple: 7 is above the maximum 6"),
        ({"nominal_twist_multiple": 2.0}, "nominal_twist_multiple: expected integer"),
        ({"controller": "pid"}, "controller: 'pid' is not one of nac, accommodation"),
        ({"g_vv": [1.0, 1.0, 1.0]}, "unknown parameter 'g_vv'.*g_v"),
        ({"nominal_twist": [0.01, -0.02, 0.0]}, "test 1"),
        ({"fixel_friction": 5.0}, "fixel_friction 5 is too large"),
    ):
        with pytest.raises(ParamsError, match=match):
            SequencerParams.from_values(values)


def test_cross_parameter_rules_of_the_other_boards() -> None:
    with pytest.raises(ParamsError, match="tick_period"):
        PlantNodeParams.from_values({"tick_period": 0.002})
    with pytest.raises(ParamsError, match="filter_stage"):
        Jr3BoardParams.from_values({"filter_stage": 7})
    with pytest.raises(ParamsError, match="pid_integral_limit"):
        ServoBoardParams.from_values({"pid_integral_limit": [0.0, 1.0, 1.0]})
    assert SequencerParams.check_value("nominal_twist_multiple", 6) == ""
    assert "no parameter 'velocity_gain'" in ServoBoardParams.check_value("velocity_gain", 1.0)


def test_a_scalar_form_is_described_as_it_is() -> None:
    """b_des takes one double (the thesis' single B_des): describe and get say so after."""
    from fg_nodes.boards.sequencer import Sequencer
    from fg_nodes.runtime import Parameter, ParameterType
    from fg_nodes.runtime.context import create_context

    ctx = create_context([])
    try:
        seq = Sequencer(context=ctx)
        assert seq.describe_parameter("b_des").dynamic_typing
        assert seq.set_parameters([Parameter("b_des", value=40.0)])[0].successful
        assert seq.get_parameter("b_des").type_ == ParameterType.DOUBLE
        assert seq.describe_parameter("b_des").type == int(ParameterType.DOUBLE)
        assert list(seq.params.b_des_task) == pytest.approx([40.0, 40.0, 0.4])
        # a parameter without the scalar form keeps its type: the change is refused
        res = seq.set_parameters([Parameter("completion_force", value=[1.0])])[0]
        assert not res.successful and "Wrong parameter type" in res.reason
        assert seq.describe_parameter("completion_force").type == int(ParameterType.DOUBLE)
    finally:
        ctx.shutdown()
