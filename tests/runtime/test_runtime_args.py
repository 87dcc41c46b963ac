"""ROS command-line parsing and parameter files, as rcl reads them."""

from __future__ import annotations

from pathlib import Path

import pytest

from fg_nodes.runtime.args import RosArgsError, parse_ros_args
from fg_nodes.runtime.parameters import (
    InvalidParameterTypeException,
    ParameterError,
    load_params_file,
    node_key_matches,
    parse_value_string,
)


@pytest.mark.parametrize(
    ("text", "value"),
    [
        ("true", True),
        ("False", False),
        ("1", 1),
        ("1.0", 1.0),
        ("-2.5e-3", -2.5e-3),
        ("[1.0, 2.0]", [1.0, 2.0]),
        ("[1, 2]", [1, 2]),
        ("[a, b]", ["a", "b"]),
        ("'!!str off'", "!!str off"),
        ("!!str off", "off"),
        ("hello world", "hello world"),
        ("nac", "nac"),
    ],
)
def test_value_strings_follow_yaml_rules(text: str, value: object) -> None:
    got = parse_value_string(text)
    assert got == value
    assert type(got) is type(value)


def test_mixed_int_double_list_is_rejected() -> None:
    with pytest.raises(InvalidParameterTypeException):
        parse_value_string("[1, 2.0]")


def test_parse_ros_args_sections() -> None:
    ros, rest = parse_ros_args(
        [
            "positional",
            "--ros-args",
            "-p",
            "b_des:=33.0",
            "-p",
            "sequencer:n:=2",
            "-r",
            "__ns:=/robot_a",
            "-r",
            "__node:=seq2",
            "-r",
            "chatter:=talk",
            "--log-level",
            "debug",
            "--log-level",
            "seq2:=warn",
            "--",
            "after",
        ]
    )
    assert rest == ["positional", "after"]
    assert ros.params == [(None, "b_des", 33.0), ("sequencer", "n", 2)]
    assert ros.node_name("sequencer") == "seq2"
    assert ros.namespace("seq2", "/") == "/robot_a"
    assert ros.topic_remaps("seq2") == [("chatter", "talk")]
    assert ros.default_log_level == "debug"
    assert ros.log_levels == {"seq2": "warn"}


@pytest.mark.parametrize(
    "argv",
    [
        ["--ros-args", "-p"],
        ["--ros-args", "-p", "novalue"],
        ["--ros-args", "-r", "__ns:=relative"],
        ["--ros-args", "--log-level", "loud"],
        ["--ros-args", "--bogus"],
    ],
)
def test_malformed_ros_args_name_the_problem(argv: list[str]) -> None:
    with pytest.raises(RosArgsError) as err:
        parse_ros_args(argv)
    assert str(err.value)


def test_params_file_layouts(tmp_path: Path) -> None:
    f = tmp_path / "p.yaml"
    f.write_text(
        "/**:\n  ros__parameters:\n    use_sim_time: true\n"
        "sequencer:\n  ros__parameters:\n    b_des: 33.0\n    gains:\n      k_v: 126.0\n"
        "/robot_a/servo_board:\n  ros__parameters:\n    period_ticks: 1\n"
        "robot_b:\n  jr3_board:\n    ros__parameters:\n      stages: 2\n"
    )
    doc = load_params_file(f)
    assert doc["/**"] == {"use_sim_time": True}
    assert doc["sequencer"] == {"b_des": 33.0, "gains.k_v": 126.0}
    assert doc["/robot_a/servo_board"] == {"period_ticks": 1}
    assert doc["robot_b/jr3_board"] == {"stages": 2}
    ros, _ = parse_ros_args(["--ros-args", "--params-file", str(f), "-p", "b_des:=40.0"])
    assert ros.parameter_overrides("sequencer", "/sequencer") == {
        "use_sim_time": True,
        "b_des": 40.0,
        "gains.k_v": 126.0,
    }
    # a -p without a node prefix applies to every node, as in rcl
    assert ros.parameter_overrides("servo_board", "/robot_a/servo_board") == {
        "use_sim_time": True,
        "period_ticks": 1,
        "b_des": 40.0,
    }


def test_node_key_wildcards() -> None:
    assert node_key_matches("/**", "/a/b")
    assert node_key_matches("/robot_*/servo_board", "/robot_a/servo_board")
    assert not node_key_matches("/robot_*/servo_board", "/robot_a/x/servo_board")
    assert node_key_matches("/**/servo_board", "/robot_a/x/servo_board")
    assert not node_key_matches("/other", "/sequencer")


@pytest.mark.parametrize(
    "content",
    ["sequencer: [1, 2]\n", "a: b: c\n", "sequencer:\n  ros__parameters: 3\n", "- 1\n"],
)
def test_malformed_params_files(tmp_path: Path, content: str) -> None:
    f = tmp_path / "bad.yaml"
    f.write_text(content)
    with pytest.raises(ParameterError, match=r"bad\.yaml"):
        load_params_file(f)


def test_missing_params_file(tmp_path: Path) -> None:
    with pytest.raises(ParameterError, match="does not exist"):
        load_params_file(tmp_path / "nope.yaml")
