"""The contact estimator's parameter model: the schema's fields plus the estimator's rules."""

from __future__ import annotations

from dataclasses import dataclass

from fg_nodes.core.contact_state import Peg
from fg_nodes.params._fields import ContactEstimatorFields

__all__ = ["ContactEstimatorParams"]


@dataclass(frozen=True)
class ContactEstimatorParams(ContactEstimatorFields):
    """The contact estimator's parameters, typed and validated whole."""

    def validate(self) -> None:
        """The object's size and mass make an object (raises naming the value)."""
        self.peg()

    def peg(self) -> Peg:
        """The held object."""
        return Peg(self.object_width, self.object_height, self.object_mass, self.gravity)
