"""The cooperative sequencer's parameter model: the schema's fields plus the task they read."""

from __future__ import annotations

from dataclasses import dataclass

from fg_nodes.core.cooperative import CooperativeSetup
from fg_nodes.loaders import load_cooperative_setup
from fg_nodes.params._fields import CoopSequencerFields

__all__ = ["CoopSequencerParams"]


@dataclass(frozen=True)
class CoopSequencerParams(CoopSequencerFields):
    """The cooperative sequencer's parameters, typed and validated whole."""

    def validate(self) -> None:
        """The task file reads, names two robots and its plan period is whole ticks."""
        su = self.setup()
        if len(self.robots) != 2 or not all(r.startswith("/") for r in self.robots):
            raise ValueError(f"robots: two absolute namespaces, got {list(self.robots)}")
        ticks = su.plan_period / self.tick_period
        if abs(ticks - round(ticks)) > 1e-9 or round(ticks) < 1:
            raise ValueError(
                f"task: plan_period {su.plan_period} s is not a whole number of"
                f" {self.tick_period} s ticks"
            )

    def setup(self) -> CooperativeSetup:
        """The task (the ``task`` file)."""
        return load_cooperative_setup(self.task or None)

    @property
    def plan_ticks(self) -> int:
        """Base ticks per plan period."""
        return int(round(self.setup().plan_period / self.tick_period))
