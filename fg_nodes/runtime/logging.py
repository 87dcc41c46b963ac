"""Node loggers with rclpy's interface (``node.get_logger().info(...)``) and severities.

Lines go to stderr as ``[LEVEL] [seconds.nanoseconds] [logger]: message``,
the format of ROS 2's default console output.
"""

from __future__ import annotations

import enum
import sys
import time
from collections.abc import Callable
from typing import TextIO


class LoggingSeverity(enum.IntEnum):
    """rcutils severities."""

    UNSET = 0
    DEBUG = 10
    INFO = 20
    WARN = 30
    ERROR = 40
    FATAL = 50


_BY_NAME = {
    "unset": LoggingSeverity.UNSET,
    "debug": LoggingSeverity.DEBUG,
    "info": LoggingSeverity.INFO,
    "warn": LoggingSeverity.WARN,
    "error": LoggingSeverity.ERROR,
    "fatal": LoggingSeverity.FATAL,
}

#: process-wide default level, set by ``--log-level LEVEL``
_default_level = LoggingSeverity.INFO
_levels: dict[str, LoggingSeverity] = {}


def severity_from_name(name: str) -> LoggingSeverity:
    """Return the severity for a name such as ``info``; ValueError names a bad one."""
    try:
        return _BY_NAME[name.lower()]
    except KeyError as exc:
        raise ValueError(
            f"unknown log level {name!r}; expected one of {', '.join(_BY_NAME)}"
        ) from exc


def set_default_level(level: str | LoggingSeverity) -> None:
    """Set the level of loggers that have none of their own."""
    global _default_level
    _default_level = severity_from_name(level) if isinstance(level, str) else level


def set_logger_level(name: str, level: str | LoggingSeverity) -> None:
    """Set one logger's level."""
    _levels[name] = severity_from_name(level) if isinstance(level, str) else level


#: extra sinks (e.g. a node's /rosout publisher): called with (severity, logger name, message)
Sink = Callable[[LoggingSeverity, str, str], None]


class RcutilsLogger:
    """A named logger; methods return True when the message was emitted."""

    def __init__(self, name: str, stream: TextIO | None = None) -> None:
        self.name = name
        self._stream = stream
        self._sinks: list[Sink] = []

    def add_sink(self, sink: Sink) -> None:
        """Also send every emitted message to ``sink``."""
        self._sinks.append(sink)

    def get_child(self, name: str) -> RcutilsLogger:
        """A child logger ``parent.name`` sharing this logger's sinks."""
        child = RcutilsLogger(f"{self.name}.{name}", self._stream)
        child._sinks = self._sinks
        return child

    def get_effective_level(self) -> LoggingSeverity:
        """This logger's level, or the process default."""
        level = _levels.get(self.name, LoggingSeverity.UNSET)
        return level if level != LoggingSeverity.UNSET else _default_level

    def set_level(self, level: str | LoggingSeverity) -> None:
        """Set this logger's level."""
        set_logger_level(self.name, level)

    def is_enabled_for(self, severity: LoggingSeverity) -> bool:
        """True if a message at ``severity`` would be emitted."""
        return severity >= self.get_effective_level()

    def log(self, message: str, severity: LoggingSeverity) -> bool:
        """Emit ``message`` at ``severity``."""
        if not self.is_enabled_for(severity):
            return False
        ns = time.time_ns()
        stream = self._stream or sys.stderr
        stamp = f"{ns // 1_000_000_000}.{ns % 1_000_000_000:09d}"
        print(
            f"[{severity.name}] [{stamp}] [{self.name}]: {message}",
            file=stream,
            flush=True,
        )
        for sink in self._sinks:
            sink(severity, self.name, message)
        return True

    def debug(self, message: str) -> bool:
        """Log at DEBUG."""
        return self.log(message, LoggingSeverity.DEBUG)

    def info(self, message: str) -> bool:
        """Log at INFO."""
        return self.log(message, LoggingSeverity.INFO)

    def warning(self, message: str) -> bool:
        """Log at WARN."""
        return self.log(message, LoggingSeverity.WARN)

    warn = warning

    def error(self, message: str) -> bool:
        """Log at ERROR."""
        return self.log(message, LoggingSeverity.ERROR)

    def fatal(self, message: str) -> bool:
        """Log at FATAL."""
        return self.log(message, LoggingSeverity.FATAL)


def get_logger(name: str) -> RcutilsLogger:
    """``rclpy.logging.get_logger``."""
    return RcutilsLogger(name)
