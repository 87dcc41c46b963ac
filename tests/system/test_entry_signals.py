"""A node process ends cleanly on SIGTERM as on Ctrl-C (``run_node``)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_node_process_exits_cleanly(sig: signal.Signals) -> None:
    env = dict(os.environ, FG_BACKEND="inproc")
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "fg_nodes",
            "run",
            "--backend",
            "inproc",
            "talker",
            "--ros-args",
            "-p",
            "period:=0.05",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=env,
    )
    # wait for the node's start-up line, however long the imports take on a busy machine
    seen: list[bytes] = []

    def read() -> None:
        assert proc.stderr is not None
        for line in proc.stderr:
            seen.append(line)

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    deadline = time.monotonic() + 120
    while not any(b"running on the inproc backend" in x for x in seen):
        assert time.monotonic() < deadline and proc.poll() is None, b"".join(seen)[-2000:]
        time.sleep(0.05)
    proc.send_signal(sig)
    proc.wait(timeout=20)
    reader.join(timeout=10)
    err = b"".join(seen)
    assert proc.returncode == 0, err.decode()[-2000:]
    assert b"Traceback" not in err


@pytest.mark.parametrize(
    ("command", "ready"),
    [
        (["run", "--backend", "inproc", "talker"], b"running on the inproc backend"),
        # a whole graph in one process (fg launch): up once the listener hears the talker
        (["launch", "talker_listener"], b"I heard"),
    ],
)
def test_started_with_sigint_ignored_it_still_stops_on_it(command: list[str], ready: bytes) -> None:
    """A shell starts background jobs with SIGINT ignored; ``kill -INT`` must still stop a
    node, and a graph ``fg launch`` runs."""
    env = dict(os.environ, FG_BACKEND="inproc")
    proc = subprocess.Popen(
        [sys.executable, "-m", "fg_nodes", *command],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        env=env,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN),
    )
    seen: list[bytes] = []

    def read() -> None:
        assert proc.stderr is not None
        for line in proc.stderr:
            seen.append(line)

    threading.Thread(target=read, daemon=True).start()
    deadline = time.monotonic() + 120
    while not any(ready in x for x in seen):
        assert time.monotonic() < deadline and proc.poll() is None, b"".join(seen)[-2000:]
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    try:
        assert proc.wait(timeout=20) == 0, b"".join(seen)[-2000:]
    finally:
        if proc.poll() is None:
            proc.kill()


_RUN_SEQUENCER = [sys.executable, "-m", "fg_nodes", "run", "--backend", "inproc", "sequencer"]
_RUN_SEQUENCER.append("--ros-args")


def _fatal_start(command: list[str]) -> str:
    """Run a node that must refuse to start: assert it exits 2 with exactly one
    ``[FATAL]`` line and no traceback; return that line."""
    env = dict(os.environ, FG_BACKEND="inproc")
    env.pop("FG_DEBUG", None)
    res = subprocess.run(command, capture_output=True, text=True, env=env, timeout=120)
    assert res.returncode == 2, res.stderr[-2000:]
    assert "Traceback" not in res.stderr, res.stderr[-2000:]
    fatal = [line for line in res.stderr.splitlines() if line.startswith("[FATAL]")]
    assert len(fatal) == 1, res.stderr[-2000:]
    return fatal[0]


@pytest.mark.parametrize(
    ("args", "says"),
    [
        (["--params-file", "/no/such/params.yaml"], "parameters file /no/such/params.yaml"),
        (["-p", "b_des:=abc"], "sequencer: b_des:"),
        (["-r", "__node:=bad-name"], "bad-name"),
    ],
)
def test_a_node_that_cannot_start_says_why_in_one_line(args: list[str], says: str) -> None:
    assert says in _fatal_start([*_RUN_SEQUENCER, *args])


@pytest.mark.parametrize(
    ("content", "says"),
    [
        ("sequencer: {ros__parameters: {b_des: [1", "is not valid YAML"),
        ("sequencer: {ros__parameters: {b_des: -1.0}}", "{b_des}"),
        (
            "sequencer: {ros__parameters: {accommodation_matrix:"
            " [1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0]}}",
            "Re eig(A) > 0",
        ),
    ],
)
def test_a_bad_params_file_stops_the_node_before_it_runs(
    tmp_path: Path, content: str, says: str
) -> None:
    """A params file that is not YAML, a value out of its range, a non-positive-definite
    accommodation matrix: the node exits 2 with one FATAL line naming the problem."""
    path = tmp_path / "bad.yaml"
    path.write_text(content + "\n")
    assert says in _fatal_start([*_RUN_SEQUENCER, "--params-file", str(path)])


def test_a_recorder_that_cannot_open_its_bag_says_so_before_it_runs(tmp_path: Path) -> None:
    """A bag_path whose parent is a file (an unwritable place, even for root): the recorder
    exits 2 with one FATAL line naming the path, and leaves nothing behind."""
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    recorder = [sys.executable, "-m", "fg_nodes", "run", "--backend", "inproc", "recorder"]
    line = _fatal_start([*recorder, "--ros-args", "-p", f"bag_path:={blocker / 'bag'}"])
    assert "cannot open bag_path" in line and str(blocker / "bag") in line
    assert blocker.read_text() == "" and sorted(tmp_path.iterdir()) == [blocker]


@pytest.mark.parametrize("value", ["-1", "0", "nan", "soon"])
def test_experiment_refuses_a_time_limit_that_is_not_positive(value: str) -> None:
    res = subprocess.run(
        [sys.executable, "-m", "fg_nodes", "experiment", "alignment", "--max-time", value],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 2
    assert "--max-time" in res.stderr and "Traceback" not in res.stderr, res.stderr


@pytest.mark.parametrize("board", ["plant", "servo_board", "jr3_board", "sequencer", "host"])
def test_node_help_lists_its_parameters_and_exits(board: str) -> None:
    from fg_nodes.runtime.schema import board_schema

    res = subprocess.run(
        [sys.executable, "-m", "fg_nodes", "run", board, "--help"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 0, res.stderr[-2000:]
    assert f"ros2 run fg_nodes {board}" in res.stdout
    for name in board_schema(board).params:
        assert f"  {name} (" in res.stdout, name


def test_a_console_script_node_reads_the_process_arguments(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """``ros2 run fg_nodes <node> --ros-args ...`` calls ``main()``: the ROS args are sys.argv's."""
    from fg_nodes import runtime
    from fg_nodes.examples.talker import main

    seen: list[object] = []

    def init(*, args: object = None, **kwargs: object) -> None:
        seen.append(args)
        raise KeyboardInterrupt  # stop before a context exists

    monkeypatch.setattr(runtime, "init", init)
    monkeypatch.setattr(sys, "argv", ["talker", "--ros-args", "-p", "message:=zz"])
    assert main() == 0
    assert seen == [["--ros-args", "-p", "message:=zz"]]
