"""The type descriptions ``~/get_type_description`` serves equal rcl's own (rclpy, Jazzy API).

A plain rclpy program publishes each type and asks rcl's ``~/get_type_description`` for it
by our RIHS01 hash (rcl looks types up by hash, so an unequal hash fails the call). Its
answer, field by field, is what ``fg_msgs_py.description`` builds and the dds and inproc
nodes serve. Default values are the one part not compared: rcl carries the ``.msg``
defaults (``bool read_only false`` -> ``"False"``), the generated types do not.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

import fg_msgs_py
from fg_msgs_py.description import type_description

TYPES = (
    "sensor_msgs/msg/JointState",
    "geometry_msgs/msg/WrenchStamped",
    "std_msgs/msg/Float64MultiArray",
    "diagnostic_msgs/msg/DiagnosticArray",
    "rcl_interfaces/msg/ParameterEvent",
    "rmw_dds_common/msg/ParticipantEntitiesInfo",
    "sensor_msgs/msg/Imu",
)


def _without_defaults(desc: dict[str, Any]) -> dict[str, Any]:
    def strip(d: dict[str, Any]) -> dict[str, Any]:
        return {
            "type_name": d["type_name"],
            "fields": [{"name": f["name"], "type": f["type"]} for f in d["fields"]],
        }

    return {
        "type_description": strip(desc["type_description"]),
        "referenced_type_descriptions": [strip(r) for r in desc["referenced_type_descriptions"]],
    }


@pytest.mark.slow
def test_descriptions_equal_rcls(plain_rclpy_env: dict[str, str]) -> None:
    probe = Path(__file__).with_name("rclpy_type_description_probe.py")
    args = [f"{t}={fg_msgs_py.type_hash(t)}" for t in TYPES]
    res = subprocess.run(
        [sys.executable, str(probe), *args],
        capture_output=True,
        text=True,
        env=plain_rclpy_env,
        timeout=180,
    )
    assert res.returncode == 0, res.stdout + res.stderr
    theirs = json.loads(res.stdout.strip().splitlines()[-1])
    assert sorted(theirs) == sorted(TYPES)
    for name in TYPES:
        assert _without_defaults(theirs[name]) == _without_defaults(type_description(name)), name
