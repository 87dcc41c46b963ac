"""``talker``: publishes ``std_msgs/String`` on ``chatter`` with a tunable message and period."""

from __future__ import annotations

import math
from typing import Any

from fg_msgs_py.rcl_interfaces.msg import (
    FloatingPointRange,
    ParameterDescriptor,
    SetParametersResult,
)
from fg_msgs_py.std_msgs.msg import String
from fg_nodes.runtime import Node, Parameter
from fg_nodes.runtime.entry import run_node


class Talker(Node):
    """Publishes ``<message> <count>`` every ``period`` seconds.

    Parameters: ``message`` (string, must not be empty), ``period`` (double, s,
    in (0, 10]).
    """

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("talker", **kwargs)
        self.declare_parameter(
            "message",
            "hello",
            ParameterDescriptor(description="text published before the counter"),
        )
        self.declare_parameter(
            "period",
            0.5,
            ParameterDescriptor(
                description="publication period [s]",
                floating_point_range=[
                    FloatingPointRange(from_value=0.001, to_value=10.0, step=0.0)
                ],
            ),
        )
        self.add_on_set_parameters_callback(self._validate)
        self.add_post_set_parameters_callback(self._applied)
        self._pub = self.create_publisher(String, "chatter", 10)
        self._count = 0
        self._timer = self.create_timer(float(self.get_parameter("period").value), self._tick)

    def _validate(self, params: list[Parameter]) -> SetParametersResult:
        for p in params:
            if p.name == "message" and not str(p.value).strip():
                return SetParametersResult(successful=False, reason="message must not be empty")
            if p.name == "period" and not math.isfinite(float(p.value)):
                return SetParametersResult(successful=False, reason="period must be finite")
        return SetParametersResult(successful=True)

    def _applied(self, params: list[Parameter]) -> None:
        for p in params:
            if p.name == "period":
                self.destroy_timer(self._timer)
                self._timer = self.create_timer(float(p.value), self._tick)

    def _tick(self) -> None:
        self._count += 1
        text = f"{self.get_parameter('message').value} {self._count}"
        self._pub.publish(String(data=text))
        self.get_logger().debug(f"published {text!r}")


def main(args: list[str] | None = None) -> int:
    """Run the talker until Ctrl-C."""
    return run_node(Talker, args)
