"""The Jazzy launch files start the graphs of ``fg_nodes.graphs`` (stand-in launch modules).

``launch`` and ``launch_ros`` exist only on a ROS 2 machine; here small
stand-ins record what the launch files ask for, which must be exactly the
node specs ``fg launch`` composes.
"""

from __future__ import annotations

import runpy
import sys
import types
from pathlib import Path
from typing import Any

import pytest

from fg_nodes.graphs import ending, get_graph

LAUNCH_DIR = Path(__file__).resolve().parents[2] / "fg_nodes" / "launch"


class _Recorded:
    def __init__(self, *args: Any, **kwargs: Any) -> None:
        self.args, self.kwargs = args, kwargs


@pytest.fixture
def fake_launch(monkeypatch: pytest.MonkeyPatch) -> dict[str, str]:
    config: dict[str, str] = {}

    class LaunchConfiguration:
        def __init__(self, name: str) -> None:
            self.name = name

        def perform(self, context: Any) -> str:
            return config[self.name]

    class DeclareLaunchArgument(_Recorded):
        def __init__(self, name: str, default_value: str = "") -> None:
            super().__init__(name, default_value=default_value)
            config.setdefault(name, default_value)

    mods = {
        "launch": types.ModuleType("launch"),
        "launch.actions": types.ModuleType("launch.actions"),
        "launch.substitutions": types.ModuleType("launch.substitutions"),
        "launch_ros": types.ModuleType("launch_ros"),
        "launch_ros.actions": types.ModuleType("launch_ros.actions"),
    }
    mods["launch"].LaunchDescription = lambda entities: list(entities)  # type: ignore[attr-defined]
    mods["launch.actions"].DeclareLaunchArgument = DeclareLaunchArgument  # type: ignore[attr-defined]
    mods["launch.actions"].OpaqueFunction = _Recorded  # type: ignore[attr-defined]
    mods["launch.actions"].Shutdown = _Recorded  # type: ignore[attr-defined]
    mods["launch.substitutions"].LaunchConfiguration = LaunchConfiguration  # type: ignore[attr-defined]
    mods["launch_ros.actions"].Node = _Recorded  # type: ignore[attr-defined]
    for name, mod in mods.items():
        monkeypatch.setitem(sys.modules, name, mod)
    return config


def _launch(path: Path, config: dict[str, str], args: dict[str, str]) -> list[_Recorded]:
    ns = runpy.run_path(str(path))
    entities = ns["generate_launch_description"]()
    config.update(args)
    opaque = [e for e in entities if isinstance(e, _Recorded) and "function" in e.kwargs]
    assert len(opaque) == 1
    nodes: list[_Recorded] = opaque[0].kwargs["function"](None)
    return nodes


@pytest.mark.parametrize("controller", ["nac", "accommodation"])
def test_alignment_launch_matches_fg_launch(fake_launch: dict[str, str], controller: str) -> None:
    nodes = _launch(
        LAUNCH_DIR / "alignment.launch.py", fake_launch, {"controller": controller, "n": "2"}
    )
    graph = get_graph(
        "alignment", {"controller": controller, "n": "2", "seed": "0", "max_time": "20.0"}
    )
    specs = ending(graph.nodes)  # the run ends with its bag: the recorder finishes
    assert {"exit_when_complete": True} in next(
        n for n in nodes if n.kwargs["executable"] == "recorder"
    ).kwargs["parameters"]
    assert [n.kwargs["executable"] for n in nodes] == [s.executable for s in specs]
    assert [n.kwargs["namespace"] for n in nodes] == [s.namespace for s in specs]
    for action, spec in zip(nodes, specs, strict=True):
        assert action.kwargs["package"] == "fg_nodes"
        expected = [p if isinstance(p, dict) else str(p) for p in spec.parameters]
        assert action.kwargs["parameters"] == expected
        # a board that finishes stops the launch, saying which; one that dies does not
        on_exit = action.kwargs["on_exit"]
        (shutdown,) = on_exit(types.SimpleNamespace(returncode=0), None)
        assert spec.node_name in shutdown.kwargs["reason"]
        assert on_exit(types.SimpleNamespace(returncode=-9), None) is None
    seq = next(n for n in nodes if n.kwargs["executable"] == "sequencer")
    assert {"controller": controller, "nominal_twist_multiple": 2} == seq.kwargs["parameters"][-1]


def test_talker_listener_launch(fake_launch: dict[str, str]) -> None:
    nodes = _launch(LAUNCH_DIR / "talker_listener.launch.py", fake_launch, {"message": "hi"})
    assert [n.kwargs["executable"] for n in nodes] == ["talker", "listener"]
    assert nodes[0].kwargs["parameters"] == [{"message": "hi"}]


def test_an_unknown_launch_argument_is_named_with_the_closest_known() -> None:
    from fg_nodes.graphs import unknown_launch_args

    (warning,) = unknown_launch_args("alignment", {"contoller": "nac", "n": "2"})
    assert "'contoller'" in warning and "did you mean controller" in warning
    assert unknown_launch_args("alignment.launch.py", {"controller": "nac", "seed": "1"}) == []


@pytest.mark.parametrize(
    ("name", "args"),
    [
        ("ddc", {"freq": "0.5", "ddc": "off", "max_time": "6.0"}),
        ("mobile_reach", {"guard": "false", "max_time": "3.0"}),
        ("contact", {"noise": "0.02", "samples": "10"}),
        ("contact_insert", {"guess": "0.001", "feel": "false"}),
        ("cooperative", {"ddc": "off", "max_time": "2"}),
        ("peg_insert", {"feel": "false", "max_time": "3"}),
    ],
)
def test_the_mobile_launch_files_match_fg_launch(
    fake_launch: dict[str, str], name: str, args: dict[str, str]
) -> None:
    nodes = _launch(LAUNCH_DIR / f"{name}.launch.py", fake_launch, args)
    defaults = {k: v for k, v in fake_launch.items() if v != ""}
    specs = ending(get_graph(name, {**defaults, **args}).nodes)
    assert [n.kwargs["executable"] for n in nodes] == [s.executable for s in specs]
    assert [n.kwargs["namespace"] for n in nodes] == [s.namespace for s in specs]
    for action, spec in zip(nodes, specs, strict=True):
        assert action.kwargs["parameters"] == [
            p if isinstance(p, dict) else str(p) for p in spec.parameters
        ]
