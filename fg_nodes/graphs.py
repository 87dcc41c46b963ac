"""The node graphs that ``fg launch <name>`` and the Jazzy launch files start.

A graph is a function of its launch arguments (``name:=value`` strings)
returning a ``Graph``; ``fg_nodes/launch/<name>.launch.py`` turns the same
specs into ``launch_ros`` actions on a ROS 2 machine.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

from fg_nodes.runtime.compose import Graph, NodeSpec


def talker_listener(args: Mapping[str, str]) -> Graph:
    """A talker and a listener; ``message:=text`` sets the talker's message."""
    params = {"message": args["message"]} if "message" in args else {}
    return Graph(
        "talker_listener",
        [NodeSpec("talker", parameters=[params] if params else []), NodeSpec("listener")],
        "two-node example",
    )


def toy_lockstep(args: Mapping[str, str]) -> Graph:
    """The toy lock-step plant and PD controller; ``ticks:=N`` sets the run length."""
    ticks = int(args.get("ticks", "200"))
    return Graph(
        "toy_lockstep",
        [NodeSpec("toy_plant", parameters=[{"ticks": ticks}]), NodeSpec("toy_controller")],
        "1-DOF mass and PD controller on two rates, in lock-step",
    )


GRAPHS: dict[str, Callable[[Mapping[str, str]], Graph]] = {
    "talker_listener": talker_listener,
    "toy_lockstep": toy_lockstep,
}


def get_graph(name: str, args: Mapping[str, str]) -> Graph:
    """The graph ``name`` for launch arguments ``args``; KeyError lists the known graphs."""
    key = name.removesuffix(".launch.py")
    if key not in GRAPHS:
        raise KeyError(f"no graph {name!r}; available: {', '.join(sorted(GRAPHS))}")
    return GRAPHS[key](args)
