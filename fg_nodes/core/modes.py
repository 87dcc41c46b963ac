"""The joint-loop modes of the servo board, as numbered on the wire (``ServoCommand.mode``)."""

from __future__ import annotations

import enum

__all__ = ["ServoMode"]


class ServoMode(enum.IntEnum):
    """Servo loop selected per joint on the servo board."""

    OFF = 0
    TORQUE = 1
    PD = 2
    PID = 3
    VELOCITY = 4
