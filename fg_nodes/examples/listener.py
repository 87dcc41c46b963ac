"""``listener``: logs every ``std_msgs/String`` on ``chatter``."""

from __future__ import annotations

from typing import Any

from fg_msgs_py.std_msgs.msg import String
from fg_nodes.runtime import Node
from fg_nodes.runtime.entry import run_node


class Listener(Node):
    """Keeps what it heard in ``heard`` and logs it with the ``prefix`` parameter."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("listener", **kwargs)
        self.declare_parameter("prefix", "I heard")
        self.heard: list[str] = []
        self.create_subscription(String, "chatter", self._on_msg, 10)

    def _on_msg(self, msg: String) -> None:
        self.heard.append(msg.data)
        self.get_logger().info(f"{self.get_parameter('prefix').value}: {msg.data!r}")


def main(args: list[str] | None = None) -> int:
    """Run the listener until Ctrl-C."""
    return run_node(Listener, args)
