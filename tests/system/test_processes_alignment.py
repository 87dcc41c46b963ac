"""The alignment as six dds processes (one per board, as on the VME rack) against inproc.

* The whole experiment, run to its outcome with ``processes=True``, records the
  same messages, byte for byte and at the same log times, as the inproc run; and so it
  does (but for /clock, docs/faults.md) with the plant's process frozen (SIGSTOP) for
  1 s of wall time mid-align: the lock-step graph waits for it, and no node is
  reported lost (the freeze is inside the participant lease).
* Tuning the running graph from another process: ``fg param set /sequencer
  b_des 40.0`` changes the sequencer mid-align (``/parameter_events`` says so),
  a rejected value returns the sequencer's reason to the caller.
* Killing the sequencer's process mid-align (SIGKILL, no goodbye on the wire):
  within the bound of docs/graph.md (Node loss) the servo board reports the
  missing node and commands zero torque, and the bag of the run stays readable.
* Killing every board in turn (host, JR3 board, sequencer, servo board, recorder), and
  the plant alone: each loss is reported within the bound by the boards that watch it,
  they go to their safe states, and the bag is the in-process run's up to the first
  fault.
"""

from __future__ import annotations

import itertools
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("cyclonedds")

import fg_msgs_py
from fg_msgs_py.diagnostic_msgs.msg import DiagnosticArray
from fg_msgs_py.rcl_interfaces.msg import ParameterEvent
from fg_msgs_py.rosgraph_msgs.msg import Clock
from fg_msgs_py.std_msgs.msg import Float64MultiArray
from fg_msgs_py.views import MotorTorques
from fg_nodes.analysis.compare import compare_runs, messages_by_topic
from fg_nodes.bag import BagError, load_metadata, reindex
from fg_nodes.experiment import ExperimentError, SequencerStatus, run_alignment
from fg_nodes.graphs import alignment
from fg_nodes.runtime.context import create_context
from fg_nodes.runtime.dds import PARTICIPANT_LEASE_S
from fg_nodes.runtime.executors import SingleThreadedExecutor
from fg_nodes.runtime.node import Node
from fg_nodes.runtime.processes import ProcessGroup
from fg_nodes.runtime.qos import qos_profile_lockstep, qos_profile_system_default

pytestmark = [pytest.mark.dds, pytest.mark.slow]

_counter = itertools.count()


@pytest.fixture
def domain(monkeypatch: pytest.MonkeyPatch) -> int:
    """A test-unique ROS_DOMAIN_ID for this process and the node processes it starts."""
    d = 1 + (os.getpid() * 11 + 17 + next(_counter) * 37) % 200
    monkeypatch.setenv("ROS_DOMAIN_ID", str(d))
    monkeypatch.delenv("ROS_AUTOMATIC_DISCOVERY_RANGE", raising=False)
    return d


def _child_pid(executable: str) -> int | None:
    """The pid of this process' child running ``fg_nodes run <executable>``."""
    me = os.getpid()
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            argv = (entry / "cmdline").read_bytes().split(b"\0")
        except (OSError, ValueError, IndexError):
            continue
        if ppid == me and b"run" in argv and executable.encode() in argv:
            return int(entry.name)
    return None


#: how long the plant is stopped (s): well inside the participant lease, so that a loaded
#: machine's delay in resuming it does not make the others drop its endpoints (a freeze
#: past the lease is a lost node: its peers report it and go to their safe states)
FREEZE_S = 1.0
assert FREEZE_S < PARTICIPANT_LEASE_S / 2


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> Any:
    """The in-process run the process runs are compared with."""
    ref = run_alignment("nac", bag_path=tmp_path_factory.mktemp("ref") / "inproc", max_time_s=14.0)
    assert ref.status is not None and ref.status.outcome == "converged"
    return ref


def test_whole_experiment_in_processes_records_what_inproc_records(
    domain: int, tmp_path: Path, reference: Any
) -> None:
    dds = run_alignment("nac", bag_path=tmp_path / "dds", max_time_s=14.0, processes=True)
    ref = reference
    assert dds.status is not None and dds.status.outcome == "converged"
    assert dds.sim_time_s == ref.sim_time_s
    print(
        f"\nprocesses: {dds.sim_time_s:.3f} s simulated in {dds.wall_time_s:.1f} s wall;"
        f" inproc {ref.wall_time_s:.1f} s"
    )
    assert compare_runs(dds.bag_path, ref.bag_path) == []
    joint_states = messages_by_topic(ref.bag_path)["/joint_states"]
    assert len(joint_states) == round(ref.sim_time_s * 1000) + 1


def test_a_frozen_plant_process_is_waited_for(domain: int, tmp_path: Path, reference: Any) -> None:
    """The plant's process stopped (SIGSTOP) for 1 s mid-align and resumed: the graph waits,
    no node is reported lost, and the run records what the in-process run records on every
    board topic. /clock is left out of the comparison: under a loaded machine the recorder
    lost the /clock samples the plant had published just before the freeze (an open defect,
    docs/faults.md)."""
    frozen: dict[str, float] = {}
    walls: list[float] = []

    def freeze_the_plant(t_s: float, status: SequencerStatus | None) -> None:
        walls.append(time.monotonic())
        if frozen or status is None or status.state != "align" or t_s < 2.0:
            return
        pid = _child_pid("plant")
        assert pid is not None
        os.kill(pid, signal.SIGSTOP)
        frozen["at"] = t_s
        threading.Timer(FREEZE_S, os.kill, (pid, signal.SIGCONT)).start()

    try:
        dds = run_alignment(
            "nac",
            bag_path=tmp_path / "dds",
            max_time_s=14.0,
            processes=True,
            progress=freeze_the_plant,
        )
    except ExperimentError as exc:
        pytest.fail(f"{exc} (frozen at {frozen}){_log_tails(tmp_path / 'dds_logs')}")
    assert "at" in frozen  # the freeze happened mid-align, and the graph waited through it
    assert max(b - a for a, b in itertools.pairwise(walls)) >= 0.9 * FREEZE_S
    assert dds.status is not None and dds.status.outcome == "converged"
    assert dds.sim_time_s == reference.sim_time_s
    differences = compare_runs(dds.bag_path, reference.bag_path)
    assert [d for d in differences if not d.startswith("/clock:")] == []


def _log_tails(logs: Path, lines: int = 15) -> str:
    """The last ``lines`` lines of each node's log in ``logs``, for a failure's message."""
    out = []
    for log in sorted(logs.glob("*.log")):
        tail = log.read_text(errors="replace").splitlines()[-lines:]
        out.append(f"\n--- {log.name}\n" + "\n".join(tail))
    return "".join(out)


def _fg(*args: str) -> subprocess.CompletedProcess[str]:
    """``fg <args>`` in its own process (another program on the same domain)."""
    return subprocess.run(
        [sys.executable, "-m", "fg_nodes", *args], capture_output=True, text=True, timeout=60
    )


def test_tune_then_kill_the_sequencer_process(domain: int, tmp_path: Path) -> None:
    bag = tmp_path / "bag"
    graph = alignment({"controller": "nac", "bag_path": str(bag), "max_time": "30"})
    ctx = create_context([], backend="dds")
    node = Node("watch", context=ctx, start_parameter_services=False)
    seen: dict[str, Any] = {"state": "", "diag": [], "tau": []}

    def on_status(msg: Any) -> None:
        st = SequencerStatus.from_msg(msg)
        if st is not None:
            seen["state"] = st.state

    def on_diag(msg: Any) -> None:
        for st in msg.status:
            seen["diag"].append((time.monotonic(), st.name, st.message))

    node.create_subscription(DiagnosticArray, "/sequencer/status", on_status, qos_profile_lockstep)
    node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, qos_profile_system_default)
    events: list[Any] = []
    node.create_subscription(ParameterEvent, "/parameter_events", events.append, 1000)
    node.create_subscription(
        Float64MultiArray,
        "/servo/motor_torques",
        lambda m: seen["tau"].append((time.monotonic(), MotorTorques.from_msg(m))),
        qos_profile_lockstep,
    )
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    group = ProcessGroup(graph.nodes, log_dir=tmp_path / "logs")
    try:
        assert ex.spin_until(lambda: seen["state"] == "align", timeout_sec=90), seen["state"]
        # tuning mid-align from another process, through the parameter services only
        res = _fg("param", "set", "/sequencer", "b_des", "40.0")
        assert res.returncode == 0 and "Set parameter successful" in res.stdout, res.stderr

        def b_des_event() -> bool:
            return any(
                e.node == "/sequencer"
                and any(
                    p.name == "b_des" and p.value.double_value == 40.0 for p in e.changed_parameters
                )
                for e in events
            )

        assert ex.spin_until(b_des_event, timeout_sec=10)
        res = _fg("param", "get", "/sequencer", "b_des")
        assert res.returncode == 0 and "40.0" in res.stdout, (res.stdout, res.stderr)
        res = _fg("param", "set", "/sequencer", "b_des", "-1.0")
        assert res.returncode == 1 and "floating point range" in res.stderr, res.stderr
        res = _fg("param", "set", "/sequencer", "controller", "accommodation")
        assert res.returncode == 1 and "cannot change during an align step" in res.stderr
        n_tau = len(seen["tau"])
        assert ex.spin_until(lambda: len(seen["tau"]) > n_tau + 100, timeout_sec=30)
        group.by_name("sequencer").send_signal(signal.SIGKILL)
        killed = time.monotonic()

        def reported() -> list[tuple[float, str, str]]:
            return [
                d
                for d in seen["diag"]
                if d[0] >= killed and d[1] == "servo_board" and "/sequencer left" in d[2]
            ]

        bound = PARTICIPANT_LEASE_S + 2 * 0.25  # docs/graph.md, Node loss
        assert ex.spin_until(lambda: bool(reported()), timeout_sec=bound + 10)
        detected = reported()[0][0] - killed
        print(
            f"\nservo_board reported the killed sequencer after {detected:.2f} s (bound {bound} s)"
        )
        assert detected <= bound + 1.0  # scheduling margin on a loaded machine
        n_after = len(seen["tau"])
        assert ex.spin_until(lambda: len(seen["tau"]) > n_after + 200, timeout_sec=30)
        assert all(not any(tau.tau) for _, tau in seen["tau"][n_after:])
    finally:
        group.stop()
        ctx.shutdown()
    # the bag holds the run before and after the kill
    topics = messages_by_topic(bag)
    torques = [
        MotorTorques.from_msg(fg_msgs_py.deserialize(b, "std_msgs/msg/Float64MultiArray"))
        for _, b in topics["/servo/motor_torques"]
    ]
    assert any(any(m.tau) for m in torques)
    assert len(torques) >= n_after + 200 and not any(torques[-1].tau)
    assert len(topics["/sequencer/command"]) < len(torques)


def test_realtime_run_reports_each_boards_tick_timing(domain: int, tmp_path: Path) -> None:
    """``fg experiment alignment --realtime``: the boards tick on wall-clock timers (they
    run on sim time, so a timer on their own clock would never fire), and the summary
    reports each board's tick lateness and missed ticks from the bag's /diagnostics."""
    bag = tmp_path / "rt"
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "fg_nodes",
            "experiment",
            "alignment",
            "--realtime",
            "--rtf",
            "0.5",
            "--max-time",
            "1.0",
            "--bag",
            str(bag),
            "--no-plots",
            "--quiet",
        ],
        capture_output=True,
        text=True,
        timeout=240,
        env={**os.environ, "FG_BACKEND": "dds"},
    )
    assert res.returncode in (0, 1), res.stderr[-2000:]  # converged or not: it ran
    lines = {ln.split(":", 1)[0]: ln for ln in res.stdout.splitlines() if "tick lateness" in ln}
    assert set(lines) == {"plant", "jr3_board", "sequencer", "servo_board"}, res.stdout
    for line in lines.values():
        assert " µs, p99 " in line and " ticks" in line.split("missed", 1)[1]
    assert "simulated 1.000 s" in res.stdout


class _Watch:
    """A dds node beside the graph's processes: the plant's /clock, the sequencer's status,
    every /diagnostics status and the servo board's torques, with the wall time each came."""

    def __init__(self) -> None:
        self.ctx = create_context([], backend="dds")
        self.node = Node("watch", context=self.ctx, start_parameter_services=False)
        self.clock_ns = 0
        self.status: SequencerStatus | None = None
        self.diag: list[tuple[float, int, str, str]] = []  # wall, stamp ns, name, message
        self.tau: list[MotorTorques] = []
        n = self.node
        n.create_subscription(Clock, "/clock", self._on_clock, qos_profile_lockstep)
        n.create_subscription(
            DiagnosticArray, "/sequencer/status", self._on_status, qos_profile_lockstep
        )
        n.create_subscription(
            DiagnosticArray, "/diagnostics", self._on_diag, qos_profile_system_default
        )
        n.create_subscription(
            Float64MultiArray,
            "/servo/motor_torques",
            lambda m: self.tau.append(MotorTorques.from_msg(m)),
            qos_profile_lockstep,
        )
        self.ex = SingleThreadedExecutor(context=self.ctx)
        self.ex.add_node(n)

    def _on_clock(self, msg: Any) -> None:
        self.clock_ns = msg.clock.sec * 1_000_000_000 + msg.clock.nanosec

    def _on_status(self, msg: Any) -> None:
        self.status = SequencerStatus.from_msg(msg) or self.status

    def _on_diag(self, msg: Any) -> None:
        stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        for st in msg.status:
            self.diag.append((time.monotonic(), stamp, st.name, st.message))

    def until(self, done: Any, timeout: float, what: str) -> None:
        assert self.ex.spin_until(done, timeout_sec=timeout), f"timed out waiting for {what}"

    def report(self, board: str, text: str) -> tuple[float, int] | None:
        """(wall time, stamp) of ``board``'s first /diagnostics status containing ``text``."""
        return next(((w, s) for w, s, n, m in self.diag if n == board and text in m), None)

    def until_failed(self, reason: str) -> None:
        """Wait for the sequence to fail; assert it names ``reason``."""
        self.until(
            lambda: self.status is not None and self.status.outcome == "failed",
            30,
            "the failed sequence",
        )
        assert self.status is not None and self.status.values.get("reason") == reason

    def torques_go_on(self, count: int, timeout: float = 60) -> list[MotorTorques]:
        """The next ``count`` torque messages of the servo board (the graph ticks on)."""
        n = len(self.tau)
        self.until(lambda: len(self.tau) >= n + count, timeout, f"{count} more torques")
        return self.tau[n : n + count]

    def close(self) -> None:
        self.ctx.shutdown()


def _start_at_align(tmp_path: Path) -> tuple[Path, _Watch, ProcessGroup]:
    """The alignment graph's processes recording to ``tmp_path/bag`` and a watch beside
    them, returned once the align step runs."""
    bag = tmp_path / "bag"
    graph = alignment({"controller": "nac", "bag_path": str(bag), "max_time": "60"})
    watch = _Watch()
    group = ProcessGroup(graph.nodes, log_dir=tmp_path / "logs")
    try:
        watch.until(
            lambda: watch.status is not None and watch.status.state == "align", 120, "align"
        )
    except BaseException:
        group.stop()
        watch.close()
        raise
    return bag, watch, group


#: a SIGKILLed process is noticed within the lease and two polls (docs/graph.md, Node loss)
LOSS_BOUND_S = PARTICIPANT_LEASE_S + 2 * 0.25


def _kill_and_time_the_reports(
    watch: _Watch, group: ProcessGroup, victim: str, reporters: tuple[str, ...]
) -> int:
    """SIGKILL ``victim``'s process; wait for each reporter's loss report; print and bound
    the detection times. Returns the simulated time (ns) the victim was last seen at."""
    last_ns = watch.clock_ns
    group.by_name(victim).send_signal(signal.SIGKILL)
    killed = time.monotonic()
    text = f"node /{victim} left the graph"
    watch.until(
        lambda: all(watch.report(r, text) for r in reporters),
        LOSS_BOUND_S + 20,
        f"{reporters} to report {text}",
    )
    for r in reporters:
        wall, _ = watch.report(r, text) or (0.0, 0)
        detected = wall - killed
        print(f"\n{r} reported the killed {victim} after {detected:.2f} s (bound {LOSS_BOUND_S} s)")
        assert detected <= LOSS_BOUND_S + 1.0  # scheduling margin on a loaded machine
    return last_ns


def test_each_board_killed_in_turn_goes_safe_and_the_bag_holds_the_run(
    domain: int, tmp_path: Path, reference: Any
) -> None:
    """Mid-align, SIGKILL the host, then the JR3 board, the sequencer, the servo board and
    last the recorder, each once the others have reacted to the one before:

    * the host: nothing in the control loop waits for it, the graph ticks on as before;
    * the JR3 board: the sequencer reports it, the sequence fails and it commands zero
      torque, the graph ticks on without the wrench;
    * the sequencer: the servo board reports it and drives zero torque without commands;
    * the servo board: the plant reports it, applies zero torque and steps on at real time;
    * the recorder: its bag, repaired by ``reindex``, is the in-process run's up to the JR3
      board's kill and holds the three loss reports after it.
    """
    bag, watch, group = _start_at_align(tmp_path)
    try:
        group.by_name("host").send_signal(signal.SIGKILL)
        assert any(any(t.tau) for t in watch.torques_go_on(300))  # the servo still drives

        jr3_ns = _kill_and_time_the_reports(watch, group, "jr3_board", ("sequencer",))
        watch.until_failed("node /jr3_board left the graph")
        assert not any(any(t.tau) for t in watch.torques_go_on(300)[-100:])  # OFF

        _kill_and_time_the_reports(watch, group, "sequencer", ("servo_board",))
        assert not any(any(t.tau) for t in watch.torques_go_on(300))

        _kill_and_time_the_reports(watch, group, "servo_board", ("plant",))
        resumed = watch.clock_ns
        watch.until(lambda: watch.clock_ns > resumed + 500_000_000, 30, "/clock at real time")

        # the recorder: killed once its bag's last flush is past the plant's report
        reported_ns = (watch.report("plant", "node /servo_board left") or (0.0, 0))[1]

        def flushed_past_the_report() -> bool:
            try:
                return load_metadata(bag).end_time_ns > reported_ns
            except (OSError, BagError):
                return False

        watch.until(flushed_past_the_report, 60, "the recorder's flush past the last report")
        group.by_name("recorder").send_signal(signal.SIGKILL)
        assert group.by_name("recorder").wait(timeout=30) == -signal.SIGKILL
    finally:
        group.stop()
        watch.close()
    reindex(bag)
    assert compare_runs(bag, reference.bag_path, before_ns=jr3_ns) == []
    reports = [
        fg_msgs_py.deserialize(b, "diagnostic_msgs/msg/DiagnosticArray")
        for t, b in messages_by_topic(bag)["/diagnostics"]
        if t >= jr3_ns
    ]
    texts = {(st.name, st.message.split(";")[0]) for arr in reports for st in arr.status}
    for board, victim in (("sequencer", "jr3_board"), ("servo_board", "sequencer")):
        assert (board, f"node /{victim} left the graph") in texts, texts
    assert ("plant", "node /servo_board left the graph") in texts, texts


def test_a_killed_plant_is_reported_by_every_board(
    domain: int, tmp_path: Path, reference: Any
) -> None:
    """Mid-align, SIGKILL the plant: the servo board, the JR3 board and the sequencer each
    report it within the bound, the sequence fails naming it, and the bag, closed when the
    graph is stopped, is the in-process run's up to the kill."""
    bag, watch, group = _start_at_align(tmp_path)
    try:
        killed_ns = _kill_and_time_the_reports(
            watch, group, "plant", ("servo_board", "jr3_board", "sequencer")
        )
        watch.until_failed("node /plant left the graph")
    finally:
        group.stop()
        watch.close()
    assert compare_runs(bag, reference.bag_path, before_ns=killed_ns) == []
