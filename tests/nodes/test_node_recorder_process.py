"""Recorder in its own process: SIGKILL leaves a bag that reindex repairs, SIGINT a complete one."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from rosbags.rosbag2 import Reader as RosbagsReader

from fg_nodes.bag import BagReader, reindex
from fg_nodes.bag.metadata import load_metadata
from fg_nodes.cli.bag import main as bag_main

# a toy lock-step graph that runs until stopped, with the recorder's signal handlers
# installed and its default reorder window (0.5 s of log time): a message that reaches the
# recorder later than the window is written at the last written log time (counted late),
# and on a loaded machine a 10 ms window was once too short for one /toy/state message
CHILD = r"""
import sys
from fg_nodes.boards.recorder import Recorder, install_signal_handlers
from fg_nodes.examples.toy_lockstep import ToyController, ToyPlant
from fg_nodes.runtime import SingleThreadedExecutor
from fg_nodes.runtime.context import create_context

install_signal_handlers()
ctx = create_context([])
rec = Recorder(context=ctx, cli_args=["--ros-args", "-p", f"bag_path:={sys.argv[1]}",
               "-p", "flush_period:=0.05"])
plant = ToyPlant(context=ctx, cli_args=["--ros-args", "-p", "ticks:=100000000"])
ctrl = ToyController(context=ctx)
ex = SingleThreadedExecutor(context=ctx)
for n in (rec, plant, ctrl):
    ex.add_node(n)
try:
    ex.spin()
except KeyboardInterrupt:
    pass
finally:
    ctx.shutdown()
"""


def start(bag: Path) -> subprocess.Popen[bytes]:
    proc = subprocess.Popen(
        [sys.executable, "-c", CHILD, str(bag)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )
    deadline = time.monotonic() + 30.0
    while time.monotonic() < deadline:
        md = bag / "metadata.yaml"
        if md.exists():
            try:
                if load_metadata(bag).message_count > 500:
                    return proc
            except Exception:  # metadata.yaml being rewritten: try again
                pass
        if proc.poll() is not None:
            raise AssertionError(proc.stderr.read().decode() if proc.stderr else "child died")
        time.sleep(0.02)
    proc.kill()
    raise AssertionError("the recorder did not flush within 30 s")


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_sigkill_then_reindex(tmp_path: Path) -> None:
    bag = tmp_path / "killed"
    proc = start(bag)
    proc.send_signal(signal.SIGKILL)
    proc.wait(10)
    flushed = load_metadata(bag).message_count
    assert bag_main(["reindex", str(bag)]) == 0
    info = BagReader(bag).info()
    assert not info.recovered and info.message_count >= flushed > 500
    with RosbagsReader(bag) as r:
        times = [t for c, t, _d in r.messages() if c.topic == "/toy/state"]
    assert times == [k * 1_000_000 for k in range(len(times))]  # no gap, no duplicate
    assert not reindex(bag).rebuilt_files  # already complete


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_sigint_sigterm_close_cleanly(tmp_path: Path, sig: signal.Signals) -> None:
    bag = tmp_path / "stopped"
    proc = start(bag)
    proc.send_signal(sig)
    assert proc.wait(20) == 0
    log = proc.stderr.read().decode() if proc.stderr else ""
    info = BagReader(bag).info()  # complete without recovery
    assert not info.recovered
    assert info.message_count == load_metadata(bag).message_count > 500
    with RosbagsReader(bag) as r:
        states = [t for c, t, _d in r.messages() if c.topic == "/toy/state"]
        forces = [t for c, t, _d in r.messages() if c.topic == "/toy/force"]
    # a message re-timed as late (the recorder logs it) differs from one lost (nothing said)
    assert states == [k * 1_000_000 for k in range(len(states))], log[-2000:]
    # the controller's tick k*5 is written with the plant's ticks: nothing buffered was lost
    assert forces == [k * 5_000_000 for k in range(len(forces))], log[-2000:]
    # the plant's last state needed the controller's force of the tick before it
    assert len(forces) >= (len(states) - 1) // 5, (
        f"states up to {states[-1] // 1_000_000} ms, forces up to {forces[-1] // 1_000_000} ms"
        f" ({len(states)} and {len(forces)})"
    )
