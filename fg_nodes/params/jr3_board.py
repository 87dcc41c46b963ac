"""The JR3 board's parameter model: the schema's fields plus the processor's rules."""

from __future__ import annotations

from dataclasses import dataclass

from fg_nodes.core.jr3 import Jr3Params
from fg_nodes.params._fields import Jr3BoardFields

__all__ = ["PROCESSOR_PARAMETERS", "Jr3BoardParams"]

#: parameters that rebuild the processor (and restart its filters) when set
PROCESSOR_PARAMETERS = frozenset(
    {
        "decoupling_matrix",
        "full_scale",
        "full_scale_counts",
        "filter_cutoff_hz",
        "filter_stages",
        "filter_stage",
        "tare_samples",
    }
)


@dataclass(frozen=True)
class Jr3BoardParams(Jr3BoardFields):
    """The JR3 board's parameters, typed and validated whole."""

    @property
    def period(self) -> float:
        """The board's period, s."""
        return self.tick_period * self.period_ticks

    def validate(self) -> None:
        """The decoupling, scale and filter settings build a processor (raises naming the fault)."""
        self.processor_params()

    def processor_params(self) -> Jr3Params:
        """The core processor's parameters (decoupling, full scale, filter, tare)."""
        return Jr3Params.create(
            list(self.decoupling_matrix),
            list(self.full_scale),
            full_scale_counts=self.full_scale_counts,
            filter_cutoff_hz=self.filter_cutoff_hz,
            filter_stages=self.filter_stages,
            filter_stage=self.filter_stage,
            tare_samples=self.tare_samples,
        )
