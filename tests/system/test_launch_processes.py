"""``fg launch <graph> --processes``: one dds process per node, all stopped together."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

pytestmark = pytest.mark.dds


def test_fg_launch_processes_talker_listener() -> None:
    env = dict(os.environ, ROS_DOMAIN_ID=str(1 + (os.getpid() * 13 + 5) % 200))
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "fg_nodes",
            "launch",
            "talker_listener",
            "--processes",
            "--duration",
            "4",
            "message:=across",
        ],
        capture_output=True,
        text=True,
        timeout=60,
        env=env,
    )
    assert res.returncode == 0, res.stderr[-2000:]
    assert "I heard: 'across" in res.stderr


def _children(pid: int) -> list[int]:
    """Pids whose parent is ``pid`` (Linux /proc)."""
    out = []
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                stat = Path(f"/proc/{d}/stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                out.append(int(d))
    return out


def _lines(stream: Any) -> list[bytes]:
    """The lines of ``stream`` as they come (read on a thread, so nothing blocks)."""
    import threading

    out: list[bytes] = []

    def read() -> None:
        for line in stream:
            out.append(line)

    threading.Thread(target=read, daemon=True).start()
    return out


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # a zombie is not running
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.skipif(not os.path.isdir("/proc"), reason="needs /proc")
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL])
def test_no_node_process_outlives_its_runner(sig: signal.Signals) -> None:
    import time

    env = dict(os.environ, ROS_DOMAIN_ID=str(1 + (os.getpid() * 17 + int(sig)) % 200))
    runner = subprocess.Popen(
        [sys.executable, "-m", "fg_nodes", "launch", "talker_listener", "--processes"],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,  # the nodes' logs too: they inherit it
    )
    try:
        deadline = time.monotonic() + 30
        kids: list[int] = []
        while time.monotonic() < deadline and len(kids) < 2:
            time.sleep(0.2)
            kids = _children(runner.pid)
        assert len(kids) == 2
        # both nodes are up once each has logged its start-up line
        seen = _lines(runner.stderr)
        deadline = time.monotonic() + 120
        while sum(b"running on the dds backend" in x for x in seen) < 2:
            assert time.monotonic() < deadline, b"".join(seen)[-2000:]
            time.sleep(0.1)
        runner.send_signal(sig)
        runner.wait(timeout=30)
        deadline = time.monotonic() + 15
        while time.monotonic() < deadline and any(_alive(k) for k in kids):
            time.sleep(0.2)
        assert not any(_alive(k) for k in kids)
    finally:
        if runner.poll() is None:
            runner.kill()
        for k in _children(runner.pid):
            os.kill(k, signal.SIGKILL)


def _cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
    except OSError:
        return ""


@pytest.mark.skipif(not os.path.isdir("/proc"), reason="needs /proc")
def test_a_dying_node_is_named_and_the_others_keep_running() -> None:
    """As ros2 launch: "process has died [pid, exit code]" by name; the rest stay up."""
    import time

    env = dict(os.environ, ROS_DOMAIN_ID=str(1 + (os.getpid() * 19 + 3) % 200))
    runner = subprocess.Popen(
        [sys.executable, "-m", "fg_nodes", "launch", "talker_listener", "--processes"],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    try:
        seen = _lines(runner.stderr)
        deadline = time.monotonic() + 120
        while sum(b"running on the dds backend" in x for x in seen) < 2:
            assert time.monotonic() < deadline, b"".join(seen)[-2000:]
            time.sleep(0.1)
        kids = {_cmdline(k).split(" run ", 1)[-1].split()[0]: k for k in _children(runner.pid)}
        talker, listener = kids["talker"], kids["listener"]
        os.kill(talker, signal.SIGKILL)
        died = f"[ERROR] [talker-{talker}]: process has died [pid {talker}, exit code -9".encode()
        deadline = time.monotonic() + 30
        while not any(died in x for x in seen):
            assert time.monotonic() < deadline, b"".join(seen)[-2000:]
            time.sleep(0.1)
        assert runner.poll() is None and _alive(listener)  # the launch goes on
        runner.send_signal(signal.SIGTERM)
        assert runner.wait(timeout=60) == 1  # a process died
        deadline = time.monotonic() + 15
        while time.monotonic() < deadline and _alive(listener):
            time.sleep(0.2)
        assert not _alive(listener)
    finally:
        if runner.poll() is None:
            runner.kill()
        for k in _children(runner.pid):
            os.kill(k, signal.SIGKILL)


def test_ros_args_reach_every_node_of_the_launch() -> None:
    """``fg launch ... --ros-args -p talker:message:=...``: as a node's own command line."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(1 + (os.getpid() * 23 + 7) % 200))
    cmd = [sys.executable, "-m", "fg_nodes", "launch", "talker_listener", "--processes"]
    cmd += ["--duration", "4", "--ros-args", "-p", "talker:message:=via ros-args"]
    res = subprocess.run(
        cmd,
        capture_output=True,
        text=True,
        timeout=60,
        env=env,
    )
    assert res.returncode == 0, res.stderr[-2000:]
    assert "I heard: 'via ros-args" in res.stderr
    bad = subprocess.run(
        [sys.executable, "-m", "fg_nodes", "launch", "talker_listener", "--ros-args", "-p", "x"],
        capture_output=True,
        text=True,
        timeout=60,
        env=env,
    )
    assert bad.returncode == 2 and "--ros-args" in bad.stderr and "Traceback" not in bad.stderr


@pytest.mark.slow
@pytest.mark.parametrize("graph", ["cooperative", "contact_insert"])
def test_a_run_to_max_time_ends_the_launch_and_the_bag_is_whole(
    tmp_path: Path, graph: str
) -> None:
    """``fg launch --processes <graph> max_time:=T`` ends by itself: the time owners run a
    few ticks past T, the recorder closes its bag once every topic is recorded through T
    and finishes cleanly, the launch stops the rest, and the bag records what the
    in-process graph records."""
    from fg_nodes.analysis.compare import compare_runs
    from fg_nodes.graphs import get_graph
    from fg_nodes.runtime.compose import run_until_idle

    ref = tmp_path / "inproc"
    run_until_idle(get_graph(graph, {"max_time": "0.2", "bag_path": str(ref)}))
    bag = tmp_path / "processes"
    env = dict(os.environ, ROS_DOMAIN_ID=str(1 + (os.getpid() * 17 + 3) % 200))
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "fg_nodes",
            "launch",
            graph,
            "--processes",
            "max_time:=0.2",
            f"bag_path:={bag}",
        ],
        capture_output=True,
        text=True,
        timeout=300,
        env=env,
    )
    assert res.returncode == 0, res.stderr[-3000:]
    assert "[recorder]: run over: leaving the graph" in res.stderr, res.stderr[-3000:]
    assert "process has finished cleanly" in res.stderr
    assert not compare_runs(bag, ref)


def test_a_launch_ends_only_when_its_graph_has_an_end() -> None:
    from fg_nodes.graphs import ending, get_graph

    timed = ending(get_graph("ddc", {"max_time": "1"}).nodes)
    recorder = next(s for s in timed if s.executable == "recorder")
    assert {"exit_when_complete": True} in list(recorder.parameters)
    plant = next(s for s in timed if s.executable == "mobile_plant")
    assert [p["max_ticks"] for p in plant.parameters if "max_ticks" in p][-1] > 1000
    assert {"start_after": ["/recorder"]} in list(plant.parameters)  # first tick waits for it
    untimed = get_graph("ddc", {}).nodes
    assert ending(untimed) == list(untimed)


@pytest.mark.slow
def test_a_recorder_that_comes_up_last_still_records_the_run_from_its_start(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The launch's processes with the recorder started only once every other node is up:
    the time owner does not tick before the recorder has subscribed (``start_after``), and
    the bag records what the in-process graph records."""
    from fg_msgs_py.rosgraph_msgs.msg import Clock
    from fg_nodes.analysis.compare import compare_runs
    from fg_nodes.graphs import ending, get_graph
    from fg_nodes.runtime.compose import run_until_idle
    from fg_nodes.runtime.context import create_context
    from fg_nodes.runtime.executors import SingleThreadedExecutor
    from fg_nodes.runtime.node import Node
    from fg_nodes.runtime.processes import ProcessGroup
    from fg_nodes.runtime.qos import qos_profile_lockstep

    ref = tmp_path / "inproc"
    run_until_idle(get_graph("contact_insert", {"max_time": "0.2", "bag_path": str(ref)}))
    monkeypatch.setenv("ROS_DOMAIN_ID", str(1 + (os.getpid() * 19 + 7) % 200))
    bag = tmp_path / "processes"
    specs = ending(get_graph("contact_insert", {"max_time": "0.2", "bag_path": str(bag)}).nodes)
    recorder = next(s for s in specs if s.executable == "recorder")
    ctx = create_context([], backend="dds")
    watch = Node("watch", context=ctx, start_parameter_services=False)
    clocks: list[Any] = []
    watch.create_subscription(Clock, "/clock", clocks.append, qos_profile_lockstep)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(watch)
    group = ProcessGroup([s for s in specs if s is not recorder], log_dir=tmp_path / "logs")
    try:
        wanted = {s.node_name for s in specs if s is not recorder}

        def up() -> bool:
            return wanted <= {n for n, _ in watch.get_node_names_and_namespaces()}

        assert ex.spin_until(up, timeout_sec=120.0)
        assert not ex.spin_until(lambda: bool(clocks), timeout_sec=1.0)  # held: no tick yet
        rec = group.start(recorder)
        assert ex.spin_until(lambda: rec.poll() is not None, timeout_sec=120.0)
        assert rec.returncode == 0
    finally:
        group.stop()
        ctx.shutdown()
    assert clocks and clocks[0].clock.sec == 0 and clocks[0].clock.nanosec == 0
    assert not compare_runs(bag, ref)
