"""Each board under the real rclpy, started as ``ros2 run`` starts it, driven by rclpy's own client.

* Every board starts with ``fg run <board> --backend rclpy`` (what the
  ``ros2 run fg_nodes <board>`` executable runs), declares its schema's
  parameters and answers ``rclpy.parameter_client.AsyncParameterClient`` (a
  plain rclpy program, as ``ros2 param`` is): a value in range is taken, one
  past the range is refused with the schema's reason naming the parameter.
* ``fg param`` and ``fg node`` reach them with ``--backend rclpy``; a dds
  client is told, by name, that ROS 2 services do not cross DDS vendors.
* No socket of a board process is bound to anything but loopback (Fast DDS);
  a Cyclone DDS process binds 127.0.0.1 and, for receiving, the wildcard.
* Ctrl-C ends every board with exit status 0 and no traceback.
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest
import yaml

BOARDS = ("plant", "servo_board", "jr3_board", "sequencer", "host", "recorder")


@pytest.mark.slow
def test_every_board_answers_rclpys_parameter_client(
    tier: ModuleType,
    rclpy_env: dict[str, str],
    plain_rclpy_env: dict[str, str],
    processes: Any,
    tmp_path: Path,
) -> None:
    fg, loopback = tier.fg, tier.LOOPBACK
    procs = {}
    for board in BOARDS:
        args = ["--ros-args", "-p", f"bag_path:={tmp_path / 'bag'}"] if board == "recorder" else []
        procs[board] = processes(
            [*_fg_run(board, "rclpy"), *args],
            rclpy_env,
            tmp_path / f"{board}.log",
        )
    probe = str(Path(__file__).with_name("rclpy_param_probe.py"))
    for board in BOARDS:
        res = _probe(probe, f"/{board}", plain_rclpy_env)
        schema_file = tier.REPO / "configs" / "schema" / f"{board}.yaml"
        schema = yaml.safe_load(schema_file.read_text())[board]
        assert set(schema) <= set(res["names"]), board
        name = res["picked"]
        assert name is not None, f"{board} has no writable ranged double"
        assert res["set_same"] == [True, ""], (board, res)
        ok, reason = res["set_past_range"]
        assert not ok and name in reason, (board, res)
        assert res["after"] == res["value"], board  # the refused value changed nothing
        assert procs[board].poll() is None, f"{board} died: see {tmp_path / (board + '.log')}"
        addrs = tier.bound_udp_addresses(procs[board].pid)
        assert addrs and all(a in loopback for a in addrs), (board, addrs)

    # the project's own CLI, on the backend of the nodes it talks to
    tier.wait_for(
        lambda: {f"/{b}" for b in BOARDS} <= tier.node_list("rclpy", rclpy_env),
        60,
        "fg node list --backend rclpy to list the six boards",
    )
    done = fg("param", "set", "--backend", "rclpy", "/sequencer", "b_des", "40.0", env=rclpy_env)
    assert done.returncode == 0 and "Set parameter successful" in done.stdout, done.stderr
    got = fg("param", "get", "--backend", "rclpy", "/sequencer", "b_des", env=rclpy_env)
    assert got.returncode == 0 and "40.0" in got.stdout, got.stdout + got.stderr
    dds_env = {**rclpy_env, "FG_BACKEND": "dds"}
    other = fg("param", "get", "--backend", "dds", "/sequencer", "b_des", env=dds_env)
    assert other.returncode != 0
    assert "do not cross DDS vendors" in other.stderr, other.stderr

    for p in procs.values():
        p.send_signal(signal.SIGINT)
    for board, p in procs.items():
        try:
            status = p.wait(timeout=60)
        except subprocess.TimeoutExpired:
            p.kill()
            pytest.fail(f"{board} did not end within 60 s of SIGINT")
        log = (tmp_path / f"{board}.log").read_text()
        assert status == 0, f"{board} exit status {status}: {log[-1200:]}"
        assert "Traceback" not in log, log[-3000:]


def _fg_run(executable: str, backend: str) -> list[str]:
    return [sys.executable, "-m", "fg_nodes", "run", executable, "--backend", backend]


def _probe(probe: str, target: str, env: dict[str, str]) -> dict[str, Any]:
    res = subprocess.run(
        [sys.executable, probe, target], capture_output=True, text=True, env=env, timeout=120
    )
    assert res.returncode == 0, res.stdout + res.stderr
    out: dict[str, Any] = json.loads(res.stdout.strip().splitlines()[-1])
    return out


@pytest.mark.slow
def test_topics_cross_vendors_and_both_stay_on_loopback(
    tier: ModuleType, rclpy_env: dict[str, str], processes: Any, tmp_path: Path
) -> None:
    """A Cyclone DDS talker (dds backend) and an rclpy listener (Fast DDS) on one domain."""
    dds_env = {**rclpy_env, "FG_BACKEND": "dds"}
    talker = processes(
        [*_fg_run("talker", "dds"), "--ros-args", "-p", "period:=0.05"],
        dds_env,
        tmp_path / "talker.log",
    )
    listener = processes(
        _fg_run("listener", "rclpy"),
        rclpy_env,
        tmp_path / "listener.log",
    )
    log = tmp_path / "listener.log"
    tier.wait_for(lambda: log.read_text().count("I heard") >= 3, 60, "the rclpy listener to hear")
    fast = tier.bound_udp_addresses(listener.pid)
    assert fast and all(a in tier.LOOPBACK for a in fast), fast
    # Cyclone DDS 11 binds its unicast receive sockets to the wildcard address when one
    # interface is configured (docs/dds.md); it announces and sends on 127.0.0.1 only
    cyclone = tier.bound_udp_addresses(talker.pid)
    assert "127.0.0.1" in cyclone, cyclone
    assert all(a in (*tier.LOOPBACK, "0.0.0.0") for a in cyclone), cyclone
    for backend, env in (("rclpy", rclpy_env), ("dds", dds_env)):
        tier.wait_for(
            lambda b=backend, e=env: {"/talker", "/listener"} <= tier.node_list(b, e),
            60,
            f"fg node list --backend {backend} to list both",
        )
