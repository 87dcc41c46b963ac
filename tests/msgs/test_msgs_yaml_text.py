"""Messages as YAML the way ros2 topic echo prints them (fg_msgs_py.yaml_text)."""

from __future__ import annotations

import numpy as np
import yaml

from fg_msgs_py.sensor_msgs.msg import JointState
from fg_msgs_py.std_msgs.msg import Empty, Float64MultiArray, String
from fg_msgs_py.yaml_text import message_to_ordered, message_to_yaml


def test_block_style_in_field_order() -> None:
    js = JointState(name=["j1", "j2"], position=[0.1, -0.2], velocity=[], effort=[1.0, 2.0])
    js.header.frame_id = "base_link"
    js.header.stamp.sec = 7
    assert message_to_yaml(js) == (
        "header:\n  stamp:\n    sec: 7\n    nanosec: 0\n  frame_id: base_link\n"
        "name:\n- j1\n- j2\nposition:\n- 0.1\n- -0.2\nvelocity: []\neffort:\n- 1.0\n- 2.0\n"
    )
    assert message_to_yaml(String(data="yes")) == "data: 'yes'\n"  # quoted where YAML needs
    assert message_to_yaml(Empty()) == "{}\n"


def test_long_arrays_and_strings_are_cut_unless_asked() -> None:
    msg = Float64MultiArray(data=np.arange(200.0))
    cut = yaml.safe_load(message_to_yaml(msg))
    assert cut["data"][:3] == [0.0, 1.0, 2.0] and cut["data"][-1] == "..."
    assert len(cut["data"]) == 129
    assert yaml.safe_load(message_to_yaml(msg, None))["data"] == list(np.arange(200.0))
    assert message_to_ordered(String(data="x" * 10), 4) == {"data": "xxxx..."}
