"""The GUI on the six-process graph (``fg launch alignment gui:=true --processes``): the
same page as in one process, a ``fg param set`` from another process shows in it, and a
board whose process is killed shows as lost."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from tests.gui.conftest import GuiGraph, Page
from tests.system.test_launch_processes import _children, _cmdline

pytestmark = [
    pytest.mark.dds,
    pytest.mark.slow,
    pytest.mark.skipif(not os.path.isdir("/proc"), reason="needs /proc"),
]

BOARDS = ["/plant", "/servo_board", "/jr3_board", "/sequencer", "/recorder", "/host"]


@pytest.fixture
def graph(tmp_path: Path) -> Iterator[GuiGraph]:
    g = GuiGraph(tmp_path, processes=True)
    try:
        yield g
    finally:
        g.stop()


def test_the_page_follows_other_processes_and_shows_a_lost_board(graph: GuiGraph) -> None:
    page = Page(graph.url)
    for node in BOARDS:
        page.wait_for(lambda e, n=node: page.present(n) and bool(page.values(n)), timeout=180)
    assert page.values("/sequencer")["controller"] == "nac"
    # a set from another process, as ros2 param set: the page hears the node's event
    env = dict(os.environ, ROS_DOMAIN_ID=graph.env["ROS_DOMAIN_ID"])
    cli = [sys.executable, "-m", "fg_nodes", "param", "--timeout", "60"]
    res = subprocess.run(
        [*cli, "set", "/sequencer", "b_des", "[34.0, 34.0, 0.34]"],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert res.returncode == 0, res.stderr
    done = time.monotonic()
    ev = page.wait_for(
        lambda e: (
            e.get("type") == "param"
            and e.get("name") == "b_des"
            and e["value"] == [34.0, 34.0, 0.34]
        ),
        timeout=30,
    )
    print(f"fg param set -> page: {1e3 * (time.monotonic() - done):.0f} ms after the CLI returned")
    assert ev["node"] == "/sequencer"
    # the same Trigger calls as in one process
    assert page.request("call", service="/jr3_board/calibrate")["ok"]
    # SIGKILL the JR3 board's process: no goodbye on the wire, its lease runs out
    kids = {_cmdline(k).split(" run ", 1)[-1].split()[0]: k for k in _children(graph.proc.pid)}
    os.kill(kids["jr3_board"], signal.SIGKILL)
    killed = time.monotonic()
    page.wait_for(
        lambda e: (
            e.get("type") == "board" and e.get("node") == "/jr3_board" and e.get("present") is False
        ),
        timeout=60,
    )
    print(f"jr3_board killed -> shown lost after {time.monotonic() - killed:.2f} s")
    ev = page.wait_for(
        lambda e: e.get("type") == "diagnostic" and "left the graph" in e.get("message", ""),
        timeout=60,
    )
    assert "jr3_board" in ev["message"]
    page.close()
