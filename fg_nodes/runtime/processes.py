"""A graph of node specs run as one process per node (as ``ros2 launch``).

Each :class:`~fg_nodes.runtime.compose.NodeSpec` becomes
``python -m fg_nodes run <executable> --backend <dds|rclpy> --ros-args ...``; a
mixed graph names the backend of each node. The group
stops together: every process gets SIGINT (the ones named ``last``, e.g. the
recorder, after the others so they still record the others' last messages)
and is killed if it has not ended within ``grace_s``.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

from fg_nodes.runtime.compose import NodeSpec
from fg_nodes.runtime.entry import PARENT_PID_ENV

__all__ = [
    "PROCESS_BACKENDS",
    "ProcessEnded",
    "ProcessGroup",
    "node_command",
    "sigterm_as_interrupt",
]

#: exit statuses of a node that ended because it was asked to (SIGINT / SIGTERM)
_CLEAN_EXITS = (0, -signal.SIGINT, -signal.SIGTERM, 130, 143)


@contextlib.contextmanager
def sigterm_as_interrupt() -> Iterator[None]:
    """Within the block SIGTERM raises ``KeyboardInterrupt`` as Ctrl-C does (main thread only),
    so a runner that is terminated still stops its node processes."""
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum: int, frame: object) -> None:
        raise KeyboardInterrupt(signal.Signals(signum).name)

    old = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


#: the backends a node process can run on (the inproc backend reaches no other process)
PROCESS_BACKENDS = ("dds", "rclpy")


def node_command(spec: NodeSpec, backend: str = "dds") -> list[str]:
    """The command line that runs ``spec`` alone on ``backend`` (dds or rclpy)."""
    if backend not in PROCESS_BACKENDS:
        raise ValueError(
            f"a node process runs on {' or '.join(PROCESS_BACKENDS)}, not {backend!r}"
        )
    return [
        sys.executable,
        "-m",
        "fg_nodes",
        "run",
        spec.executable,
        "--backend",
        backend,
        *spec.ros_args(),
    ]


@dataclass(frozen=True)
class ProcessEnded:
    """A node process that has ended: its node name, pid, exit status and command."""

    name: str
    pid: int
    returncode: int
    cmd: tuple[str, ...]

    @property
    def clean(self) -> bool:
        """True if it ended by itself or because it was asked to (SIGINT, SIGTERM)."""
        return self.returncode in _CLEAN_EXITS

    def line(self) -> str:
        """The line ``ros2 launch`` logs for it."""
        if self.clean:
            return f"[INFO] [{self.name}-{self.pid}]: process has finished cleanly [pid {self.pid}]"
        return (
            f"[ERROR] [{self.name}-{self.pid}]: process has died [pid {self.pid},"
            f" exit code {self.returncode}, cmd '{' '.join(self.cmd)}']"
        )


def _args(p: subprocess.Popen[bytes]) -> tuple[str, ...]:
    args = p.args
    if isinstance(args, list | tuple):
        return tuple(str(a) for a in args)
    return (str(args),)


class ProcessGroup:
    """The processes of a graph; ``stop()`` ends them all (recorder-like ``last`` ones last)."""

    def __init__(
        self,
        specs: Sequence[NodeSpec],
        *,
        last: Iterable[str] = ("recorder",),
        grace_s: float = 10.0,
        log_dir: str | Path | None = None,
        backend: str = "dds",
        backends: Mapping[str, str] | None = None,
        **popen: Any,
    ) -> None:
        """Start one process per spec; ``popen`` goes to ``subprocess.Popen`` (env, ...).

        ``backend``: what each node runs on (dds or rclpy); ``backends`` names
        another for some nodes (node name -> backend): a mixed graph.

        Each node runs in its own session (a Ctrl-C in the terminal reaches only this
        process, which stops the nodes in order) and ends by itself if this process
        dies (``FG_PARENT_PID``, see :func:`fg_nodes.runtime.entry.run_node`).

        ``log_dir``: each node's stdout and stderr go to ``<log_dir>/<node>.log``
        (default: inherited from this process).
        """
        self.grace_s = float(grace_s)
        self.backend = backend
        self.backends = dict(backends or {})
        for b in (backend, *self.backends.values()):
            if b not in PROCESS_BACKENDS:
                raise ValueError(
                    f"a node process runs on {' or '.join(PROCESS_BACKENDS)}, not {b!r}"
                )
        self._last = set(last)
        self.procs: list[tuple[NodeSpec, subprocess.Popen[bytes]]] = []
        self._logs: list[IO[bytes]] = []
        self._log_dir = None if log_dir is None else Path(log_dir)
        self._env = dict(popen.pop("env", None) or os.environ)
        self._env[PARENT_PID_ENV] = str(os.getpid())  # a node ends when this process dies
        self._popen = popen
        try:
            if self._log_dir is not None:
                self._log_dir.mkdir(parents=True, exist_ok=True)
            for spec in specs:
                self.start(spec)
        except BaseException:
            self.stop()
            raise

    def start(self, spec: NodeSpec) -> subprocess.Popen[bytes]:
        """Start one more node process (stopped with the others)."""
        # its own session: a terminal's Ctrl-C reaches this process only, which then
        # stops the nodes in order (the recorder last)
        kw: dict[str, Any] = {"start_new_session": True, **self._popen, "env": self._env}
        if self._log_dir is not None:
            log = open(self._log_dir / f"{spec.node_name}.log", "wb")  # noqa: SIM115
            self._logs.append(log)
            kw.update(stdout=log, stderr=subprocess.STDOUT)
        backend = self.backends.get(spec.node_name, self.backend)
        proc = subprocess.Popen(node_command(spec, backend), **kw)
        self.procs.append((spec, proc))
        return proc

    def by_name(self, name: str) -> subprocess.Popen[bytes]:
        """The process running the node named ``name`` (KeyError if none)."""
        for spec, p in self.procs:
            if spec.node_name == name:
                return p
        raise KeyError(f"no process for node {name!r}")

    def exited(self) -> list[tuple[str, int]]:
        """(node name, exit status) of the processes that have ended."""
        return [(spec.node_name, p.returncode) for spec, p in self.procs if p.poll() is not None]

    def ended(self, since: Iterable[str] = ()) -> list[ProcessEnded]:
        """The processes that have ended, but for the nodes named in ``since``."""
        skip = set(since)
        return [
            ProcessEnded(spec.node_name, p.pid, int(p.returncode), _args(p))
            for spec, p in self.procs
            if spec.node_name not in skip and p.poll() is not None
        ]

    def all_running(self) -> bool:
        """True while no process has ended."""
        return all(p.poll() is None for _, p in self.procs)

    def stop(self) -> list[int]:
        """SIGINT every process still running, ``last`` ones after the others; their statuses.

        The first group gets its SIGINT at once, so the boards stop together rather than
        one after another (each would otherwise see the ones before it leave the graph
        and report a lost peer for what is a user's stop).
        """
        first = [p for spec, p in self.procs if spec.node_name not in self._last]
        last = [p for spec, p in self.procs if spec.node_name in self._last]
        for group in (first, last):
            for p in group:
                if p.poll() is None:
                    p.send_signal(signal.SIGINT)
            deadline = time.monotonic() + self.grace_s
            for p in group:
                with contextlib.suppress(subprocess.TimeoutExpired):
                    p.wait(timeout=max(0.0, deadline - time.monotonic()))
                if p.poll() is None:
                    p.kill()
                    p.wait()
        for log in self._logs:
            log.close()
        return [int(p.returncode) for _, p in self.procs]

    def first_failure(self) -> int:
        """The first exit status that is not a clean end (0 if all ended cleanly)."""
        bad = [p.returncode for _, p in self.procs if p.returncode not in _CLEAN_EXITS]
        return int(bad[0]) if bad and bad[0] is not None else 0

    def __enter__(self) -> ProcessGroup:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()
