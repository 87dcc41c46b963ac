"""The JR3 board's parameter model: the schema's fields plus the processor's rules."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from fg_nodes.core.jr3 import Jr3Params
from fg_nodes.params._fields import Jr3BoardFields

__all__ = ["PROCESSOR_PARAMETERS", "Jr3BoardParams"]

#: parameters that rebuild the processor (and restart its filters) when set: the board's
#: parameters that are fields of the core processor's Jr3Params
PROCESSOR_PARAMETERS = frozenset(
    f.name for f in dataclasses.fields(Jr3Params) if f.name in Jr3BoardFields.schema().params
)


@dataclass(frozen=True)
class Jr3BoardParams(Jr3BoardFields):
    """The JR3 board's parameters, typed and validated whole."""

    def validate(self) -> None:
        """The decoupling, scale and filter settings build a processor (raises naming the fault)."""
        self.processor_params()

    def processor_params(self) -> Jr3Params:
        """The core processor's parameters (decoupling, full scale, filter, tare)."""
        values = self.values()
        return Jr3Params.from_ros_parameters({n: values[n] for n in PROCESSOR_PARAMETERS})
