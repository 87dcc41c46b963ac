"""``fg launch <graph> [name:=value ...] [--ros-args ...]``: start a graph of nodes.

The graphs are those of ``fg_nodes.graphs`` (the Jazzy launch files read the
same specs). Runs until Ctrl-C, until ``--duration`` seconds have passed, or
with ``--until-idle`` until no callback is pending and no timer is due (a
lock-step graph that has finished).

``--ros-args ... [--]`` is given to every node of the graph after its own arguments,
as a node's command line takes it: ``-p <node>:<name>:=<value>`` sets one node's
parameter, ``--params-file F`` adds a parameters file, ``--log-level L`` the level.
Bags are written where the graph's ``bag_path:=`` says, relative to the current
directory (the recorder's default: ``bags/<UTC time>_<experiment>``).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time

from fg_nodes.graphs import GRAPHS, get_graph, unknown_launch_args
from fg_nodes.runtime.compose import NodeSpec


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="fg launch",
        description=__doc__.splitlines()[0],
        epilog="graphs: " + ", ".join(sorted(GRAPHS)),
    )
    p.add_argument("graph", help="graph name (or <name>.launch.py)")
    p.add_argument("launch_args", nargs="*", metavar="name:=value", help="launch arguments")
    p.add_argument(
        "--backend",
        default=None,
        help="in one process inproc (default) or rclpy; with --processes dds (default) or rclpy",
    )
    p.add_argument(
        "--processes",
        action="store_true",
        help="one process per node (as ros2 launch does); Ctrl-C stops all",
    )
    p.add_argument("--duration", type=float, default=None, help="stop after this many wall seconds")
    p.add_argument("--until-idle", action="store_true", help="stop when nothing is left to run")
    p.add_argument(
        "--shuffle-seed", type=int, default=None, help="run callbacks in a seeded random order"
    )
    return p


def parse_launch_args(items: list[str]) -> dict[str, str]:
    """``name:=value`` strings to a dict; ValueError names a malformed one."""
    out = {}
    for it in items:
        if ":=" not in it:
            raise ValueError(f"launch argument {it!r} is not name:=value")
        k, v = it.split(":=", 1)
        out[k] = v
    return out


def run_processes(specs: list[NodeSpec], duration: float | None, backend: str = "dds") -> int:
    """Start each spec as ``python -m fg_nodes run <exe> --backend <backend> ...``; stop together.

    As ``ros2 launch`` does, a process that ends is reported by name: ``[INFO]
    [<node>-<pid>]: process has finished cleanly`` or ``[ERROR] [<node>-<pid>]:
    process has died [pid P, exit code C, cmd '...']``. A node that finishes cleanly
    (the recorder once its bag holds the run through ``max_time``:
    :func:`fg_nodes.graphs.ending`) ends the launch: the run is over. A node that dies
    does not: the others keep running, so they notice the loss, command zero torque
    and report which node is missing (docs/graph.md, Node loss), until Ctrl-C,
    SIGTERM, ``duration`` or the last of them ends. Then every process gets SIGINT,
    the recorder last so it still records the others' last messages, and is killed
    if it has not ended within 10 s. Returns 1 if a process died, else 0.
    """
    from fg_nodes.runtime.processes import ProcessGroup, sigterm_as_interrupt

    group: ProcessGroup | None = None
    died = False
    with sigterm_as_interrupt():
        try:
            group = ProcessGroup(specs, backend=backend)
            end = None if duration is None else time.monotonic() + duration
            reported: set[str] = set()
            finished = False
            while not finished and not (end is not None and time.monotonic() >= end):
                for event in group.ended(since=reported):
                    reported.add(event.name)
                    print(event.line(), file=sys.stderr, flush=True)
                    died = died or not event.clean
                    finished = finished or event.clean
                if len(reported) == len(group.procs):
                    break
                time.sleep(0.1)
        except KeyboardInterrupt:
            pass
        finally:
            if group is not None:
                group.stop()
    return 1 if died else 0


def split_ros_args(argv: list[str]) -> tuple[list[str], list[str]]:
    """(the launcher's own arguments, the ``--ros-args ... [--]`` block for every node)."""
    if "--ros-args" not in argv:
        return list(argv), []
    i = argv.index("--ros-args")
    j = argv.index("--", i) if "--" in argv[i:] else len(argv)
    return [*argv[:i], *argv[j + 1 :]], list(argv[i + 1 : j])


def main(argv: list[str]) -> int:
    """Run ``fg launch``; returns the exit status."""
    own, ros_args = split_ros_args(list(argv))
    args = _parser().parse_intermixed_args(own)
    try:
        launch_args = parse_launch_args(args.launch_args)
        graph = get_graph(args.graph, launch_args)
    except (KeyError, ValueError) as exc:
        print(f"fg launch: {exc.args[0] if exc.args else exc}", file=sys.stderr)
        return 2
    for warning in unknown_launch_args(args.graph, launch_args):
        print(f"fg launch: warning: {warning}", file=sys.stderr)
    if ros_args:
        from fg_nodes.runtime.args import parse_ros_args

        try:
            parse_ros_args(["--ros-args", *ros_args])
        except ValueError as exc:
            print(f"fg launch: --ros-args: {exc}", file=sys.stderr)
            return 2
        nodes = [dataclasses.replace(s, arguments=[*s.arguments, *ros_args]) for s in graph.nodes]
        graph = dataclasses.replace(graph, nodes=nodes)
    if args.processes:
        backend = args.backend or "dds"
        if backend not in ("dds", "rclpy"):
            print(f"fg launch: --processes runs on dds or rclpy, not {backend!r}", file=sys.stderr)
            return 2
        from fg_nodes.graphs import ending

        return run_processes(ending(graph.nodes), args.duration, backend)
    from fg_nodes.runtime.compose import build_nodes
    from fg_nodes.runtime.context import create_context
    from fg_nodes.runtime.executors import SingleThreadedExecutor

    kwargs = {"shuffle_seed": args.shuffle_seed} if args.shuffle_seed is not None else {}
    ctx = create_context([], backend=args.backend or "inproc", **kwargs)
    executor = SingleThreadedExecutor(context=ctx)
    try:
        for node in build_nodes(graph.nodes, ctx):
            executor.add_node(node)
        if args.until_idle:
            executor.spin_until_idle()
        elif args.duration is not None:
            end = time.monotonic() + args.duration
            executor.spin_until(lambda: time.monotonic() >= end)
        else:
            executor.spin()
    except KeyboardInterrupt:
        pass
    finally:
        ctx.shutdown()
    return 0
