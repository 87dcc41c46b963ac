"""The fault relay's parameter model: the schema's fields, checked as one link fault."""

from __future__ import annotations

import math
from dataclasses import dataclass

import fg_msgs_py
from fg_nodes.core.faults import LinkFault
from fg_nodes.params._fields import FaultRelayFields

__all__ = ["FaultRelayParams"]


@dataclass(frozen=True)
class FaultRelayParams(FaultRelayFields):
    """The fault relay's parameters, typed and validated whole."""

    def validate(self) -> None:
        """A type fg_msgs_py provides, two topics, and a link fault that can be."""
        try:
            fg_msgs_py.get_type(self.message_type)
        except Exception as exc:
            raise ValueError(f"message_type {self.message_type!r}: {exc}") from exc
        if self.input == self.output:
            raise ValueError(f"input and output are both {self.input!r}")
        self.link_fault()

    def link_fault(self) -> LinkFault:
        """The link fault these parameters describe (a new one: its counts at zero)."""
        end = math.inf if self.fault_end < 0 else self.fault_end
        return LinkFault(
            drop=self.drop, delay=self.delay, start=self.fault_start, end=end, seed=self.seed
        )
