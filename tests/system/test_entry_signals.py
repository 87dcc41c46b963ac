"""A node process ends cleanly on SIGTERM as on Ctrl-C (``run_node``)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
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
    time.sleep(2.0)
    proc.send_signal(sig)
    _out, err = proc.communicate(timeout=20)
    assert proc.returncode == 0, err.decode()[-2000:]
    assert b"Traceback" not in err
