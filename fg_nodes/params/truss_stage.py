"""The truss stage's parameter model: the schema's fields plus the task they read."""

from __future__ import annotations

from dataclasses import dataclass

from fg_nodes.core.cooperative import CooperativeSetup
from fg_nodes.loaders import load_cooperative_setup
from fg_nodes.params._fields import TrussStageFields

__all__ = ["TrussStageParams"]


@dataclass(frozen=True)
class TrussStageParams(TrussStageFields):
    """The truss stage's parameters, typed and validated whole."""

    def validate(self) -> None:
        """The task file reads and names two robots."""
        self.setup()
        if len(self.robots) != 2 or not all(r.startswith("/") for r in self.robots):
            raise ValueError(f"robots: two absolute namespaces, got {list(self.robots)}")

    def setup(self) -> CooperativeSetup:
        """The task (the ``task`` file)."""
        return load_cooperative_setup(self.task or None)
