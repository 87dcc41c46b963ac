"""The recorder's parameter model (``configs/schema/recorder.yaml``; no cross-parameter rule)."""

from __future__ import annotations

from dataclasses import dataclass

from fg_nodes.params._fields import RecorderFields

__all__ = ["RecorderParams"]


@dataclass(frozen=True)
class RecorderParams(RecorderFields):
    """The recorder's parameters, typed."""
