"""Entry points of node executables: ``main(args)`` for ``ros2 run`` and ``fg run``."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any


def run_node(factory: Callable[[], Any], args: Sequence[str] | None = None) -> int:
    """Init the runtime with ``args``, build the node, spin until Ctrl-C or shutdown, clean up.

    Returns the process exit status. Works the same under every backend.
    """
    from fg_nodes import runtime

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
