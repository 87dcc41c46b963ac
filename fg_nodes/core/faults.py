"""Injected link faults: which messages of a topic a faulty link drops or delays.

:class:`LinkFault` decides, message by message, what a link between two boards does to
what it carries: inside its window of message times (``start`` to ``end``, s) it drops
each message with probability ``drop`` (a seeded generator, so a run is reproducible)
and delays each one it passes by ``delay`` s of wall time; outside the window it passes
each message at once. The ``fault_relay`` board applies it to a topic
(``fg_nodes.boards.fault_relay``, docs/faults.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["LinkFault", "LinkFaultError"]


class LinkFaultError(ValueError):
    """A link fault that cannot be (names the quantity)."""


@dataclass
class LinkFault:
    """Drops and delays of one link; :meth:`decide` for each message in order."""

    #: probability that a message in the window is dropped
    drop: float = 0.0
    #: wall time (s) a passed message in the window waits before it is sent on
    delay: float = 0.0
    #: the window's first message time (s, the message's stamp)
    start: float = 0.0
    #: the window's end (s; inf: never ends)
    end: float = math.inf
    seed: int = 0
    dropped: int = 0
    delayed: int = 0
    passed: int = 0
    _rng: np.random.Generator = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not (0.0 <= self.drop <= 1.0):
            raise LinkFaultError(f"drop must be a probability in [0, 1], got {self.drop}")
        if not (math.isfinite(self.delay) and self.delay >= 0.0):
            raise LinkFaultError(f"delay must be a finite time >= 0 s, got {self.delay}")
        if math.isnan(self.start) or math.isnan(self.end) or self.end < self.start:
            raise LinkFaultError(
                f"the fault window must end after it starts, got {self.start} to {self.end} s"
            )
        self._rng = np.random.default_rng(self.seed)

    def in_window(self, t_s: float) -> bool:
        """Whether a message of time ``t_s`` (s) is subject to the fault."""
        return self.start <= t_s < self.end

    def decide(self, t_s: float) -> float | None:
        """For the next message (time ``t_s``, s): None to drop it, else the wall time
        (s) it waits before it is sent on."""
        if not self.in_window(t_s):
            self.passed += 1
            return 0.0
        # one draw per message in the window, so the drops depend on the seed and the
        # message's place in the sequence only
        if self.drop > 0.0 and self._rng.random() < self.drop:
            self.dropped += 1
            return None
        self.passed += 1
        if self.delay > 0.0:
            self.delayed += 1
        return self.delay
