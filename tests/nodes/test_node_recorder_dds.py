"""Recorder as its own process on the dds backend: the same bag content as in-process."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from fg_msgs_py.sensor_msgs.msg import JointState
from fg_nodes.bag import BagReader
from fg_nodes.bag.metadata import load_metadata
from fg_nodes.boards.recorder import Recorder
from fg_nodes.examples.toy_lockstep import ToyController, ToyPlant
from fg_nodes.runtime import DurabilityPolicy, SingleThreadedExecutor
from fg_nodes.runtime.context import create_context
from fg_nodes.runtime.node import Node
from fg_nodes.runtime.qos import qos_profile_lockstep

pytestmark = pytest.mark.dds

TOY = ["/toy/force", "/toy/state"]
TICKS = 300


def toy_messages(bag: Path) -> list[tuple[str, int, bytes]]:
    return [(m.topic, m.log_time_ns, m.data) for m in BagReader(bag) if m.topic in TOY]


def record_inproc(bag: Path, ticks: int = TICKS) -> None:
    ctx = create_context([])
    nodes = [
        Recorder(context=ctx, cli_args=["--ros-args", "-p", f"bag_path:={bag}"]),
        ToyPlant(context=ctx, cli_args=["--ros-args", "-p", f"ticks:={ticks}"]),
        ToyController(context=ctx),
    ]
    ex = SingleThreadedExecutor(context=ctx)
    for n in nodes:
        ex.add_node(n)
    ex.spin_until_idle()
    ctx.shutdown()


def start_recorder(bag: Path, *args: str) -> subprocess.Popen[str]:
    """``fg run recorder`` on dds recording the toy topics to ``bag`` (``args``: more
    ``-p`` overrides), once it has opened its bag."""
    env = {**os.environ, "FG_BACKEND": "dds", "PYTHONUNBUFFERED": "1"}
    params = ["-p", f"bag_path:={bag}", "-p", "topics:=[/toy/state, /toy/force]", *args]
    rec = subprocess.Popen(
        [sys.executable, "-m", "fg_nodes", "run", "recorder", "--ros-args", *params],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    deadline = time.monotonic() + 30.0
    while not (bag / "metadata.yaml").exists():
        if rec.poll() is not None or time.monotonic() > deadline:
            rec.kill()
            out, _ = rec.communicate()
            pytest.fail(f"the recorder did not start: {out[-2000:]}")
        time.sleep(0.05)
    return rec


@pytest.mark.slow
@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_dds_recorder_process_matches_inproc(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    pytest.importorskip("cyclonedds")
    domain = 1 + (os.getpid() * 13 + 101) % 232
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    monkeypatch.delenv("ROS_AUTOMATIC_DISCOVERY_RANGE", raising=False)
    record_inproc(tmp_path / "inproc")

    bag = tmp_path / "dds"
    # write and flush at every tick, so metadata.yaml shows how far the recorder got
    rec = start_recorder(bag, "-p", "reorder_window:=0.0", "-p", "flush_period:=0.001")
    try:
        ctx = create_context([], backend="dds")
        plant = ToyPlant(context=ctx, cli_args=["--ros-args", "-p", f"ticks:={TICKS}"])
        ctrl = ToyController(context=ctx)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(plant)
        ex.add_node(ctrl)
        # start ticking once the recorder's readers are matched (controller + recorder)
        matched = ctx.wait_for_graph(  # type: ignore[attr-defined]
            lambda: (
                plant.count_subscribers("/toy/state") >= 2
                and ctrl.count_subscribers("/toy/force") >= 2
            ),
            20.0,
        )
        assert matched, "the recorder did not subscribe to the toy topics"
        assert ex.spin_until(lambda: plant.done, 30.0)
        offered = plant.get_publishers_info_by_topic("/toy/state")[0].qos_profile
        # caught up: the last tick stays buffered until a later stamp or the close, and
        # a flush follows the first message of each new log time
        want = TICKS + 1 + TICKS // 5 + 1
        assert ex.spin_until(lambda: _count(bag) >= want - 5, 20.0)
        ex.spin_until(lambda: False, 1.0)  # the controller's last tick, and its delivery
        rec.send_signal(signal.SIGINT)
        assert rec.wait(20) == 0
        ctx.shutdown()
    finally:
        if rec.poll() is None:
            rec.kill()
            rec.wait(5)
    assert not BagReader(bag).info().recovered
    got, ref = toy_messages(bag), toy_messages(tmp_path / "inproc")
    # the lock-step writers are offered transient local, so the recorder gets tick 0
    # even though it matched after the plant published it
    assert offered.durability == DurabilityPolicy.TRANSIENT_LOCAL
    assert got == ref


def _count(bag: Path) -> int:
    try:
        return load_metadata(bag).message_count
    except Exception:  # metadata.yaml being rewritten: read it again later
        return 0


@pytest.mark.slow
@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_a_recorder_stopped_past_its_publishers_history_counts_what_it_lost(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The recorder's process stopped (SIGSTOP) for 1.5 s while the toy graph runs on: the
    writers keep the last 1000 messages a topic (KEEP_LAST), so what the recorder did not
    take before that is gone. It counts the messages missing at each topic's pace, and
    what it wrote plus what it counted is, topic by topic, the in-process run."""
    pytest.importorskip("cyclonedds")
    ticks = 8000
    monkeypatch.setenv("ROS_DOMAIN_ID", str(1 + (os.getpid() * 17 + 59) % 232))
    monkeypatch.delenv("ROS_AUTOMATIC_DISCOVERY_RANGE", raising=False)
    record_inproc(tmp_path / "ref", ticks)
    bag = tmp_path / "dds"
    rec = start_recorder(bag)
    try:
        ctx = create_context([], backend="dds")
        plant = ToyPlant(context=ctx, cli_args=["--ros-args", "-p", f"ticks:={ticks}"])
        ctrl = ToyController(context=ctx)
        watch = Node("watch", context=ctx, start_parameter_services=False)
        seen = [0]
        watch.create_subscription(
            JointState,
            "/toy/state",
            lambda m: seen.__setitem__(0, seen[0] + 1),
            qos_profile_lockstep,
        )
        ex = SingleThreadedExecutor(context=ctx)
        for n in (plant, ctrl, watch):
            ex.add_node(n)
        matched = ctx.wait_for_graph(  # type: ignore[attr-defined]
            lambda: (
                plant.count_subscribers("/toy/state") >= 3
                and ctrl.count_subscribers("/toy/force") >= 2
            ),
            30.0,
        )
        assert matched, "the recorder did not subscribe to the toy topics"
        frozen: dict[str, int] = {}

        def freeze_then_done() -> bool:
            if not frozen and seen[0] >= 500:
                os.kill(rec.pid, signal.SIGSTOP)
                frozen["at"] = seen[0]
                threading.Timer(1.5, os.kill, (rec.pid, signal.SIGCONT)).start()
            return plant.done

        assert ex.spin_until(freeze_then_done, 120.0)
        ex.spin_until(lambda: False, 2.0)  # the recorder catches up with what is left
        rec.send_signal(signal.SIGINT)
        out, _ = rec.communicate(timeout=30)
        assert rec.returncode == 0, out[-2000:]
        ctx.shutdown()
    finally:
        if rec.poll() is None:
            rec.kill()
            rec.wait(5)
    got, ref = toy_messages(bag), toy_messages(tmp_path / "ref")
    closed = next(line for line in out.splitlines() if "closed" in line)
    missing = int(closed.split(" missing")[0].rsplit(", ", 1)[1]) if "missing" in closed else 0
    assert len(got) + missing == len(ref)
    assert set(got) <= set(ref)  # what it has, it has whole and at its own stamp
    print(f"\nstopped at tick {frozen['at']}: {missing} messages lost and counted; {closed}")
