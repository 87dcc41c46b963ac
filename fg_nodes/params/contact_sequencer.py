"""The contact sequencer's parameter model: the schema's fields plus the strategy they make."""

from __future__ import annotations

from dataclasses import dataclass

from fg_nodes.core.insertion import InsertionStrategy
from fg_nodes.params._fields import ContactSequencerFields

__all__ = ["ContactSequencerParams"]


@dataclass(frozen=True)
class ContactSequencerParams(ContactSequencerFields):
    """The contact sequencer's parameters, typed and validated whole."""

    def strategy(self) -> InsertionStrategy:
        """The insertion strategy."""
        return InsertionStrategy(
            self.site_guess,
            self.speed,
            self.slide,
            self.turn_gain,
            self.preload,
            self.settle_steps,
            self.feel,
        )
