"""Entry points of node executables: ``main(args)`` for ``ros2 run`` and ``fg run``."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from fg_nodes.runtime.parameters import ParameterError


def run_node(factory: Callable[[], Any], args: Sequence[str] | None = None) -> int:
    """Init the runtime with ``args``, build the node, spin until Ctrl-C or shutdown, clean up.

    Returns the process exit status (2: the node could not start; the reason is
    printed as one line, its traceback with ``FG_DEBUG=1``). Works the same under
    every backend.
    SIGTERM is handled like Ctrl-C, so the node leaves the graph (and a
    recorder closes its bag) on either. A node with a ``finished`` Future (a recorder
    with ``exit_when_complete``) spins until it completes and then ends cleanly (status 0).
    """
    import os
    import signal
    import sys
    import threading

    from fg_nodes import runtime

    def _terminate(signum: int, frame: object) -> None:
        raise KeyboardInterrupt  # SIGTERM ends the node as Ctrl-C does: cleanly

    main = threading.current_thread() is threading.main_thread()
    if main and signal.getsignal(signal.SIGTERM) is signal.SIG_DFL:
        signal.signal(signal.SIGTERM, _terminate)  # unless the node installed its own
    restore_sigint()
    argv = list(args) if args is not None else sys.argv[1:]
    if help_requested(argv):
        print(node_usage(factory))
        return 0
    _watch_parent()
    node = None
    try:
        runtime.init(args=argv)  # None (a console script): the process's own arguments
        node = factory()
    except KeyboardInterrupt:  # stopped while starting: leave the graph as cleanly as later
        if runtime.ok():
            runtime.shutdown()
        return 0
    except STARTUP_ERRORS as exc:
        # a bad parameters file, value, name or backend: one line naming it, no traceback
        # (FG_DEBUG=1 shows it)
        if os.environ.get(DEBUG_ENV, "").strip() not in ("", "0"):
            raise
        print(f"[FATAL] {exc}", file=sys.stderr)
        if runtime.ok():
            runtime.shutdown()
        return 2
    try:
        node.get_logger().info(f"running on the {node.context.describe()}")
        for warning in node.undeclared_overrides():
            node.get_logger().warning(warning)
        finished = getattr(node, "finished", None)
        if finished is None:
            runtime.spin(node)
        else:  # a node whose run ends (a recorder with exit_when_complete)
            runtime.spin_until_future_complete(node, finished)
            if finished.done():
                node.get_logger().info("run over: leaving the graph")
    except KeyboardInterrupt:
        pass
    finally:
        if node is not None:
            node.destroy_node()
        if runtime.ok():
            runtime.shutdown()
    return 0


def restore_sigint() -> None:
    """Stop on SIGINT (``KeyboardInterrupt``) even when it was inherited ignored.

    A shell starts background jobs with SIGINT ignored, and so does everything they
    start; a node or a graph still stops on Ctrl-C / ``kill -INT`` (as an rclpy node
    does), so the one that stops it need not wait and kill. Main thread only.
    """
    import signal
    import threading

    main = threading.current_thread() is threading.main_thread()
    if main and signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)


def help_requested(args: Sequence[str]) -> bool:
    """True if ``-h``/``--help`` comes before ``--ros-args`` (after it, the words are ROS's)."""
    for a in args:
        if a in ("--ros-args", "--"):
            return False
        if a in ("-h", "--help"):
            return True
    return False


def node_usage(factory: Callable[[], Any]) -> str:
    """What ``<node> --help`` prints: usage, the node's description, its schema's parameters."""
    import inspect

    from fg_nodes.executables import EXECUTABLES

    target = f"{getattr(factory, '__module__', '')}:{getattr(factory, '__qualname__', '')}"
    name = next((n for n, (_e, cls) in EXECUTABLES.items() if cls == target), "node")
    module = inspect.getmodule(factory)
    doc = inspect.cleandoc(module.__doc__ or "") if module is not None else ""
    lines = [
        f"usage: ros2 run fg_nodes {name} [--ros-args -p name:=value --params-file FILE"
        " -r __ns:=/ns -r __node:=name --log-level LEVEL]",
        f"       python -m fg_nodes run {name} [--backend inproc|dds|rclpy] [--ros-args ...]",
        "",
        doc.split("\n\n")[0] if doc else "",
    ]
    try:
        from fg_nodes.runtime.schema import board_schema

        schema = board_schema(name)
    except (OSError, LookupError, ValueError, ParameterError):
        return "\n".join(lines)
    lines += ["", f"parameters (configs/schema/{name}.yaml):"]
    for spec in schema.params.values():
        rng = ""
        if spec.min is not None or spec.max is not None:
            lo = "-inf" if spec.min is None else f"{spec.min:g}"
            hi = "inf" if spec.max is None else f"{spec.max:g}"
            rng = f" in [{lo}, {hi}]"
        if spec.choices:
            rng = f" one of {', '.join(spec.choices)}"
        units = f" [{spec.units}]" if spec.units else ""
        ro = " (read-only)" if spec.read_only else ""
        lines.append(f"  {spec.name} ({spec.type.name.lower()}{ro}) = {spec.default!r}{units}{rng}")
        if spec.description:
            lines.append(f"      {spec.description}")
    return "\n".join(lines)


#: set to 1 to see the traceback of a start-up error instead of its one line
DEBUG_ENV = "FG_DEBUG"

#: what a node's start-up raises for bad input (parameters, names, files, backends)
STARTUP_ERRORS: tuple[type[BaseException], ...] = (
    ParameterError,
    ValueError,
    LookupError,
    OSError,
    RuntimeError,
)

#: set by the process that started this node (``fg launch --processes``): its pid
PARENT_PID_ENV = "FG_PARENT_PID"


def _watch_parent() -> None:
    """If started by a runner that set ``FG_PARENT_PID``, end like Ctrl-C when it dies.

    A runner killed without the chance to stop its node processes would otherwise
    leave them running on the DDS domain; the process is reparented, so a poll of
    ``os.getppid()`` (every 0.5 s, a daemon thread) notices.
    """
    import _thread
    import os
    import signal
    import threading
    import time

    value = os.environ.get(PARENT_PID_ENV, "")
    if not value.isdigit() or threading.current_thread() is not threading.main_thread():
        return
    parent = int(value)
    if os.getppid() != parent:
        return  # not the runner's direct child (e.g. under a wrapper): nothing to watch

    def poll() -> None:
        while os.getppid() == parent:
            time.sleep(0.5)
        _thread.interrupt_main(signal.SIGINT)

    threading.Thread(target=poll, name="fg-parent-watch", daemon=True).start()
