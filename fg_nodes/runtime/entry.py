"""Entry points of node executables: ``main(args)`` for ``ros2 run`` and ``fg run``."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any


def run_node(factory: Callable[[], Any], args: Sequence[str] | None = None) -> int:
    """Init the runtime with ``args``, build the node, spin until Ctrl-C or shutdown, clean up.

    Returns the process exit status. Works the same under every backend.
    SIGTERM is handled like Ctrl-C, so the node leaves the graph (and a
    recorder closes its bag) on either.
    """
    import signal
    import threading

    from fg_nodes import runtime

    def _terminate(signum: int, frame: object) -> None:
        raise KeyboardInterrupt  # SIGTERM ends the node as Ctrl-C does: cleanly

    if (
        threading.current_thread() is threading.main_thread()
        and signal.getsignal(signal.SIGTERM) is signal.SIG_DFL
    ):
        signal.signal(signal.SIGTERM, _terminate)  # unless the node installed its own
    runtime.init(args=list(args) if args is not None else None)
    node = None
    try:
        node = factory()
        runtime.spin(node)
    except KeyboardInterrupt:
        pass
    finally:
        if node is not None:
            node.destroy_node()
        if runtime.ok():
            runtime.shutdown()
    return 0
