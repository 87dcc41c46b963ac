"""The mobile robot paper's graphs on the real rclpy record what the inproc graphs record.

``fg launch --until-idle --backend rclpy ddc`` (every board an rclpy node of one context),
``... mobile_reach`` (with the sequencer and its tip-over guard), ``... contact_insert``
(the contact rig, estimator and insertion sequencer) and ``... cooperative`` (two robots in
their namespaces, the truss stage and the plan): the bags hold the inproc bags' messages
byte for byte at the same log times.
"""

from __future__ import annotations

from pathlib import Path
from types import ModuleType

import pytest

from fg_nodes.graphs import get_graph
from fg_nodes.runtime.compose import run_until_idle

SIM_S = "0.4"


@pytest.mark.slow
@pytest.mark.parametrize(
    ("graph", "args"),
    [
        ("ddc", ["freq:=1", "ddc:=on"]),
        ("mobile_reach", ["guard:=true", "duration:=0.5"]),
        ("contact_insert", ["noise:=0.01"]),
        ("cooperative", ["ddc:=on"]),
    ],
)
def test_the_mobile_graphs_on_rclpy_record_the_inproc_bag(
    tier: ModuleType, rclpy_env: dict[str, str], tmp_path: Path, graph: str, args: list[str]
) -> None:
    ref = tmp_path / "inproc"
    launch = dict(a.split(":=", 1) for a in args)
    run_until_idle(get_graph(graph, {**launch, "bag_path": str(ref), "max_time": SIM_S}))
    bag = tmp_path / "rclpy"
    res = tier.fg(
        "launch",
        "--until-idle",
        "--backend",
        "rclpy",
        graph,
        *args,
        f"max_time:={SIM_S}",
        f"bag_path:={bag}",
        env=rclpy_env,
        timeout=600,
    )
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-3000:]
    tier.assert_same_messages(bag, ref)
