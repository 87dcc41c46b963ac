"""``fg launch <graph> --processes``: one dds process per node, all stopped together."""

from __future__ import annotations

import os
import subprocess
import sys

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
