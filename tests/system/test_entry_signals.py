"""A node process ends cleanly on SIGTERM as on Ctrl-C (``run_node``)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time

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
