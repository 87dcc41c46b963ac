"""Running a thesis experiment end to end: build the graph, run it in lock-step, watch the status.

``run_alignment`` composes the alignment graph of ``fg_nodes.graphs`` in one
process on the inproc backend (deterministic: the result depends only on
the configuration and the seed), runs it until the sequencer reports an
outcome or the simulated time limit passes, shuts the graph down (the
recorder closes its bag) and returns where the bag is.

With ``processes=True`` the same graph runs as one process per node on the
dds backend (``fg launch alignment --processes``), watched from this process
over DDS; the plant's stop tick is set through its parameter services, so the
run ends at the same tick and records the same messages as inproc.
"""

from __future__ import annotations

import dataclasses
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

from fg_nodes.graphs import alignment
from fg_nodes.params.sequencer import ALIGNMENT_MULTIPLE
from fg_nodes.runtime.clock import stamp_ns


@dataclass(frozen=True)
class SequencerStatus:
    """The sequencer's ``/sequencer/status`` key/values (see docs/graph.md)."""

    stamp_ns: int
    values: dict[str, str] = field(default_factory=dict)

    @property
    def outcome(self) -> str:
        """ "" while running; e.g. "converged" or "failed" at the end."""
        return self.values.get("outcome", "")

    @property
    def state(self) -> str:
        """The current step of the sequence."""
        return self.values.get("state", "")

    @classmethod
    def from_msg(cls, msg: Any) -> SequencerStatus | None:
        """Parse a ``diagnostic_msgs/DiagnosticArray``; None if it has no sequencer entry."""
        for st in msg.status:
            if st.name.endswith("sequencer"):
                return cls(stamp_ns(msg.header.stamp), {kv.key: kv.value for kv in st.values})
        return None


class ExperimentError(RuntimeError):
    """The experiment could not run to its end (a process died, the graph stalled)."""


@dataclass
class ExperimentResult:
    """What a run produced."""

    bag_path: Path
    status: SequencerStatus | None
    sim_time_s: float
    wall_time_s: float
    timed_out: bool


class _RunWatch:
    """What a runner follows of the running graph (the monitor node's subscriptions).

    It keeps the latest ``/sequencer/status`` and sim time, reports progress, and at
    the first outcome hands ``end_run`` the tick ``settle_s`` later at which the run
    should end (unless ``stop_after_s`` fixed the end already). ``tick_ns`` (ns) may
    be set once the plant's period is known; before that no end is asked for.
    """

    def __init__(
        self,
        end_run: Callable[[int], None],
        *,
        settle_s: float,
        stop_after_s: float | None,
        progress: Callable[[float, SequencerStatus | None], None] | None,
        tick_ns: int = 0,
    ) -> None:
        self.status: SequencerStatus | None = None
        self.t_ns = 0
        #: the run's last tick time (ns) once known: later clocks and statuses (a graph that
        #: runs on past its end) are not the run's
        self.end_ns: int | None = None
        #: steady-clock time (s) of the last ``/clock`` message
        self.wall = time.monotonic()
        self.tick_ns = tick_ns
        self._end_run = end_run
        self._settle_s = settle_s
        self._stop_after_s = stop_after_s
        self._progress = progress

    def subscribe(self, node: Any) -> None:
        """Create the monitor's subscriptions on ``node``."""
        from fg_msgs_py.diagnostic_msgs.msg import DiagnosticArray
        from fg_msgs_py.rosgraph_msgs.msg import Clock
        from fg_nodes.runtime.qos import qos_profile_lockstep

        node.create_subscription(
            DiagnosticArray, "/sequencer/status", self.on_status, qos_profile_lockstep
        )
        node.create_subscription(Clock, "/clock", self.on_clock, qos_profile_lockstep)

    def on_status(self, msg: Any) -> None:
        st = SequencerStatus.from_msg(msg)
        if st is None or (self.end_ns is not None and st.stamp_ns > self.end_ns):
            return
        first_outcome = st.outcome and (self.status is None or not self.status.outcome)
        self.status = st
        if first_outcome and self._stop_after_s is None and self.tick_ns > 0:
            self._end_run(
                st.stamp_ns // self.tick_ns + int(round(self._settle_s * 1e9 / self.tick_ns))
            )

    def on_clock(self, msg: Any) -> None:
        t_ns = stamp_ns(msg.clock)
        self.t_ns = t_ns if self.end_ns is None else min(t_ns, self.end_ns)
        self.wall = time.monotonic()
        if self._progress is not None:
            self._progress(self.t_ns / 1e9, self.status)

    def result(self, bag_path: Path, wall_time_s: float) -> ExperimentResult:
        """The run's result as seen by the watch."""
        st = self.status
        return ExperimentResult(
            bag_path=bag_path,
            status=st,
            sim_time_s=self.t_ns / 1e9,
            wall_time_s=wall_time_s,
            timed_out=st is None or st.outcome == "",
        )


class ProgressBar:
    """A one-line text progress bar on a terminal (plain lines when not a TTY)."""

    def __init__(self, total: float, stream: TextIO | None = None, width: int = 30) -> None:
        self.total = max(total, 1e-9)
        self.stream = stream or sys.stderr
        self.width = width
        self._last = -1.0
        self._tty = hasattr(self.stream, "isatty") and self.stream.isatty()

    def update(self, value: float, text: str = "") -> None:
        """Show ``value`` of ``total`` (redraws at most every 1 % or on a TTY every 0.5 %)."""
        frac = min(max(value / self.total, 0.0), 1.0)
        step = 0.005 if self._tty else 0.1
        if frac - self._last < step and frac < 1.0:
            return
        self._last = frac
        filled = int(round(frac * self.width))
        bar = "#" * filled + "-" * (self.width - filled)
        line = f"[{bar}] {100 * frac:5.1f}% {text}"
        if self._tty:
            self.stream.write("\r" + line.ljust(79)[:120])
        else:
            self.stream.write(line + "\n")
        self.stream.flush()

    def finish(self, text: str = "") -> None:
        """Show the run as complete (it may end before ``total``: the outcome came first)."""
        self._last = -1.0
        self.update(self.total, text)

    def close(self) -> None:
        """End the bar's line."""
        if self._tty:
            self.stream.write("\n")
            self.stream.flush()


def run_alignment(
    controller: str = "nac",
    *,
    n: int = ALIGNMENT_MULTIPLE,
    seed: int = 0,
    bag_path: Path | None = None,
    max_time_s: float = 20.0,
    overrides: dict[str, dict[str, Any]] | None = None,
    shuffle_seed: int | None = None,
    progress: Callable[[float, SequencerStatus | None], None] | None = None,
    stop_after_s: float | None = None,
    settle_s: float = 0.5,
    processes: bool = False,
    stall_timeout_s: float = 30.0,
    flush_timeout_s: float = 60.0,
    backend: str | None = None,
    backends: dict[str, str] | None = None,
) -> ExperimentResult:
    """Run the force-guided alignment with ``controller`` (``nac`` | ``accommodation``).

    ``n`` is the nominal-twist multiple, ``seed`` the plant's noise seed,
    ``max_time_s`` the simulated-time limit (s), ``overrides`` extra parameters
    per node name. ``stop_after_s`` ends the run early at that simulated time
    (as if killed), leaving the bag as recorded so far. After the sequencer's
    outcome the simulation goes on for ``settle_s`` (s) of simulated time and
    then stops at that tick, so the recording ends at the same tick whatever
    order the callbacks ran in.

    ``processes``: run each node as its own process on the dds backend (the
    domain is ``ROS_DOMAIN_ID``); ExperimentError if a process exits before the
    end or simulated time stands still for ``stall_timeout_s`` s of wall time
    (the processes are stopped and the bag keeps what was recorded). The plant
    runs ``OVERRUN_TICKS`` past the end (the recorder keeps nothing after it), and
    the graph is stopped when the recorder reports on ``/diagnostics`` that every
    topic of the graph's pace has delivered a message from after the end, so the
    bag holds the last tick whole; after ``flush_timeout_s`` s of wall time without
    that report it is stopped anyway, with a warning.

    ``backend``: in one process ``inproc`` (the default) or ``rclpy`` (the real
    rclpy, every node an rclpy node of one context); with ``processes`` ``dds``
    (the default) or ``rclpy``, and ``backends`` may put single nodes on the
    other one (node name -> backend: a mixed graph; the watching node here runs
    on ``backend``).
    """
    from fg_nodes.paths import bags_dir
    from fg_nodes.runtime.compose import build_nodes
    from fg_nodes.runtime.context import create_context
    from fg_nodes.runtime.executors import SingleThreadedExecutor
    from fg_nodes.runtime.node import Node
    from fg_nodes.runtime.parameters import Parameter

    if bag_path is None:
        stamp = time.strftime("%Y%m%dT%H%M%SZ", time.gmtime())
        bag_path = bags_dir() / f"alignment_{controller}_n{n}_s{seed}_{stamp}"
    Path(bag_path).parent.mkdir(parents=True, exist_ok=True)  # the bag itself is never reused
    limit_s = max_time_s if stop_after_s is None else min(max_time_s, stop_after_s)
    graph = alignment(
        {
            "controller": controller,
            "n": str(n),
            "seed": str(seed),
            "bag_path": str(bag_path),
            "max_time": str(limit_s),
        },
        overrides=overrides,
    )
    if processes:
        if (backend or "dds") not in ("dds", "rclpy"):
            raise ValueError(f"a run in processes uses dds or rclpy, not {backend!r}")
        return _run_processes(
            graph,
            Path(bag_path),
            limit_s,
            stop_after_s,
            settle_s,
            progress,
            stall_timeout_s,
            flush_timeout_s,
            backend or "dds",
            backends or {},
        )
    if backends:
        raise ValueError("backends (a mixed graph) needs processes=True")
    backend = backend or "inproc"
    if backend not in ("inproc", "rclpy"):
        raise ValueError(
            f"an in-process run uses inproc or rclpy, not {backend!r} (dds: with --processes)"
        )
    kwargs = {"shuffle_seed": shuffle_seed} if shuffle_seed is not None else {}
    ctx = create_context([], backend=backend, **kwargs)
    try:
        nodes = build_nodes(graph.nodes, ctx)
        monitor = Node("_experiment_monitor", context=ctx, start_parameter_services=False)

        plant = next(n for n in nodes if n.get_name() == "plant")
        recorder = next(n for n in nodes if n.get_name() == "recorder")
        tick_ns = int(round(float(plant.get_parameter("tick_period").value) * 1e9))

        def end_run(end: int) -> None:
            end = min(end, int(plant.get_parameter("max_ticks").value))
            plant.set_parameters([Parameter("max_ticks", value=end)])
            recorder.set_parameters([Parameter("end_time", value=end * tick_ns / 1e9)])

        watch = _RunWatch(
            end_run,
            settle_s=settle_s,
            stop_after_s=stop_after_s,
            progress=progress,
            tick_ns=tick_ns,
        )
        watch.subscribe(monitor)
        ex = SingleThreadedExecutor(context=ctx)
        for node in [*nodes, monitor]:
            ex.add_node(node)
        t0 = time.monotonic()
        ex.spin_until_idle()  # the plant stops at max_ticks; the graph then runs dry
        wall = time.monotonic() - t0
    finally:
        ctx.shutdown()
    return watch.result(Path(bag_path), wall)


#: ticks the plant runs past a processes run's end, so that each topic of the graph's pace
#: shows the recorder a message from after the end (``Recorder.through_end``); more than
#: the slowest such topic's period (``/sequencer/status``: 10 ticks)
OVERRUN_TICKS = 20


def with_overrun(spec: Any) -> Any:
    """The plant's spec with ``max_ticks`` raised by ``OVERRUN_TICKS`` (if it has one)."""
    params: list[Any] = []
    for p in spec.parameters:
        if isinstance(p, dict) and int(p.get("max_ticks", 0)) > 0:
            p = {**p, "max_ticks": int(p["max_ticks"]) + OVERRUN_TICKS}
        params.append(p)
    return dataclasses.replace(spec, parameters=params)


def _run_processes(
    graph: Any,
    bag_path: Path,
    limit_s: float,
    stop_after_s: float | None,
    settle_s: float,
    progress: Callable[[float, SequencerStatus | None], None] | None,
    stall_timeout_s: float,
    flush_timeout_s: float,
    backend: str,
    backends: dict[str, str],
) -> ExperimentResult:
    """``run_alignment`` with one process per node, watched from a monitor node here."""
    from fg_nodes.boards.recorder import through_end_reports
    from fg_nodes.runtime.context import create_context
    from fg_nodes.runtime.executors import SingleThreadedExecutor
    from fg_nodes.runtime.node import Node
    from fg_nodes.runtime.param_client import ParameterClient
    from fg_nodes.runtime.parameters import Parameter
    from fg_nodes.runtime.processes import ProcessGroup

    plant_spec = with_overrun(next(s for s in graph.nodes if s.node_name == "plant"))
    # its first tick waits for the recorder's subscriptions: the bag holds tick 0 on
    plant_spec = dataclasses.replace(
        plant_spec, parameters=[*plant_spec.parameters, {"start_after": ["/recorder"]}]
    )
    ctx = create_context([], backend=backend)
    group: ProcessGroup | None = None
    t0 = time.monotonic()
    try:
        monitor = Node("_experiment_monitor", context=ctx, start_parameter_services=False)
        plant_params = ParameterClient(monitor, "/plant")
        recorder_params = ParameterClient(monitor, "/recorder")
        pending: list[Any] = []

        def end_run(end: int) -> None:
            if watch.end_ns is not None and end * watch.tick_ns < watch.end_ns:
                watch.end_ns = end * watch.tick_ns
                overrun = Parameter("max_ticks", value=end + OVERRUN_TICKS)
                pending.append(plant_params.set_parameters([overrun]))
                end_time = Parameter("end_time", value=end * watch.tick_ns / 1e9)
                pending.append(recorder_params.set_parameters([end_time]))

        watch = _RunWatch(end_run, settle_s=settle_s, stop_after_s=stop_after_s, progress=progress)
        watch.subscribe(monitor)
        recorded_through: list[int] = []  # ends (ns) the recorder reports complete
        from fg_msgs_py.diagnostic_msgs.msg import DiagnosticArray
        from fg_nodes.boards._common import DIAGNOSTICS_TOPIC, QOS_DIAGNOSTICS

        monitor.create_subscription(
            DiagnosticArray,
            DIAGNOSTICS_TOPIC,
            lambda msg: recorded_through.extend(through_end_reports(msg)),
            QOS_DIAGNOSTICS,
        )
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(monitor)
        logs = bag_path.parent / f"{bag_path.name}_logs"
        # the boards first, the plant (which owns time and ticks at once) when they are up:
        # a board's watchdog then never sees the others' start-up as a stall
        boards = [s for s in graph.nodes if s.node_name != plant_spec.node_name]
        group = ProcessGroup(boards, log_dir=logs, backend=backend, backends=backends)
        wanted = {s.node_name for s in boards}

        def up() -> bool:
            names = {n for n, _ns in monitor.get_node_names_and_namespaces()}
            return wanted <= names

        if not ex.spin_until(up, timeout_sec=stall_timeout_s):
            raise ExperimentError(
                f"the boards did not all come up within {stall_timeout_s:g} s; logs in {logs}"
            )
        group.start(plant_spec)
        try:
            (_, period), *_ = plant_params.get_sync(["tick_period"], timeout_sec=stall_timeout_s)
        except Exception as exc:
            raise ExperimentError(f"the plant did not come up: {exc}; logs in {logs}") from exc
        watch.tick_ns = int(round(float(period) * 1e9))
        watch.end_ns = int(round(limit_s / float(period))) * watch.tick_ns
        watch.wall = time.monotonic()
        while watch.t_ns < watch.end_ns:
            ex.spin_once(timeout_sec=0.05)
            if not group.all_running():
                gone = ", ".join(f"{n} (exit status {c})" for n, c in group.exited())
                raise ExperimentError(
                    f"a node process ended before the run did: {gone}; logs in {logs}"
                )
            if time.monotonic() - watch.wall > stall_timeout_s:
                raise ExperimentError(
                    f"no simulated time for {stall_timeout_s:g} s of wall time at "
                    f"t = {watch.t_ns / 1e9:.3f} s; see the nodes' /diagnostics"
                )
        # the boards' outputs of the last tick follow the plant's; the plant runs on for
        # OVERRUN_TICKS, so every topic of the graph's pace delivers a message from after
        # the end, which tells the recorder it has that topic whole
        end_ns = watch.end_ns
        end_s = end_ns / 1e9
        if not ex.spin_until(lambda: end_ns in recorded_through, timeout_sec=flush_timeout_s):
            print(
                f"warning: the recorder did not report every topic through the end "
                f"({end_s:g} s) within {flush_timeout_s:g} s; the bag may lack the last "
                "tick's messages",
                file=sys.stderr,
            )
        if not ex.spin_until(lambda: all(f.done() for f in pending), timeout_sec=10.0):
            raise ExperimentError("the plant or the recorder did not answer setting the run's end")
        for fut in pending:
            result = fut.result()
            if result is None or not all(r.successful for r in result.results):
                raise ExperimentError(f"the run's end was refused: {result}")
        wall = time.monotonic() - t0
    finally:
        if group is not None:
            group.stop()  # the recorder last: it drains what it received and closes the bag
        ctx.shutdown()
    return watch.result(bag_path, wall)
