"""The contact rig's parameter model: the schema's fields plus the rig's rules."""

from __future__ import annotations

from dataclasses import dataclass

from fg_nodes.core.contact_state import STATES, FloatArray, Peg, PegAtSite, Site, state_poses
from fg_nodes.params._fields import ContactRigFields

__all__ = ["ContactRigParams"]


@dataclass(frozen=True)
class ContactRigParams(ContactRigFields):
    """The contact rig's parameters, typed and validated whole."""

    def validate(self) -> None:
        """The states exist and the object fits the site for every state's pose."""
        bad = [s for s in self.states if s not in STATES]
        if bad or not self.states:
            raise ValueError(f"states: {list(self.states)} must be a non-empty list of 0–5")
        self.poses()

    def model(self) -> PegAtSite:
        """The quasi-static contact model."""
        return PegAtSite(
            Peg(self.object_width, self.object_height, self.object_mass, self.gravity),
            Site(self.site_width, self.site_depth, self.site_x),
            mu=self.friction,
            stiffness=self.stiffness,
        )

    def poses(self) -> dict[int, tuple[FloatArray, float]]:
        """The object's pose in each state (raises ValueError when the site does not fit)."""
        m = self.model()
        return state_poses(m.peg, m.site, self.contact_depth)
