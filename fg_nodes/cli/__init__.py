"""The ``fg`` command: mirrors the ros2 verbs and adds the experiment tools.

Each verb lives in its own module ``fg_nodes.cli.<verb>`` exposing
``main(argv: list[str]) -> int`` so tests call it directly.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Sequence

#: verb -> (module, one-line help). Modules are imported lazily so a verb's
#: heavy dependencies (pinocchio, matplotlib, DDS) load only when it is used.
VERBS: dict[str, tuple[str, str]] = {
    "run": ("fg_nodes.cli.run", "run one node executable: fg run <node> [--ros-args ...]"),
    "launch": ("fg_nodes.cli.launch", "start a graph of nodes: fg launch <name> [arg:=value ...]"),
    "param": ("fg_nodes.cli.param", "list|get|set|describe|dump|load node parameters"),
    "topic": ("fg_nodes.cli.topic", "list|echo|hz topics"),
    "node": ("fg_nodes.cli.node", "list|info nodes"),
    "service": ("fg_nodes.cli.service", "list|type|call services"),
    "bag": ("fg_nodes.cli.bag", "info|reindex|play|compare|report on rosbag2 MCAP bags"),
    "design": ("fg_nodes.cli.design", "accommodation-matrix design for a fixel geometry"),
    "stability": ("fg_nodes.cli.stability", "force-feedback stability limits of a gain set"),
    "experiment": ("fg_nodes.cli.experiment", "run a thesis experiment end to end"),
    "reproduce": ("fg_nodes.cli.reproduce", "rerun the thesis' families; a report from the bags"),
    "bench": ("fg_nodes.cli.bench", "print speed figures of this machine"),
}


def _usage() -> str:
    lines = ["usage: fg <verb> [args ...]", "", "verbs:"]
    for verb, (_mod, text) in VERBS.items():
        lines.append(f"  {verb:<11} {text}")
    lines += ["", "'fg <verb> --help' describes a verb."]
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``fg``; returns the process exit status."""
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] in ("-h", "--help", "help"):
        print(_usage())
        return 0
    verb, rest = args[0], args[1:]
    if verb not in VERBS:
        print(f"fg: unknown verb {verb!r}\n\n{_usage()}", file=sys.stderr)
        return 2
    _select_message_classes(rest)
    module_name = VERBS[verb][0]
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        if exc.name == module_name:
            print(f"fg {verb}: not available in this build", file=sys.stderr)
            return 2
        raise
    status: int = module.main(rest)
    return status


def _select_message_classes(args: Sequence[str]) -> None:
    """Set ``FG_BACKEND`` from a ``--backend`` option before any message class is imported.

    fg_msgs_py hands out the rosidl classes under ``FG_BACKEND=rclpy`` and its own
    classes otherwise; a verb's context and its messages then always agree.
    Arguments after ``--ros-args`` belong to a node and are not looked at.
    """
    import os

    for i, a in enumerate(args):
        if a in ("--ros-args", "--"):
            return
        if a == "--backend" and i + 1 < len(args):
            os.environ["FG_BACKEND"] = args[i + 1]
            return
        if a.startswith("--backend="):
            os.environ["FG_BACKEND"] = a.split("=", 1)[1]
            return


def entry() -> int:
    """Console-script entry: ``main()`` that exits quietly when stdout is closed (``| head``),
    and stops on SIGINT even when started with it ignored (a background job)."""
    from fg_nodes.runtime.entry import restore_sigint

    restore_sigint()
    try:
        return main()
    except BrokenPipeError:
        import os

        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141


if __name__ == "__main__":
    raise SystemExit(main())
