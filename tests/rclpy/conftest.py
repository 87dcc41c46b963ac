"""The rclpy tier: the boards and graphs on the real rclpy (rmw_fastrtps_cpp), loopback only.

Each test starts its rclpy programs as processes of their own with
``FG_BACKEND=rclpy`` (fg_msgs_py then hands out the rosidl classes there), so
this pytest process keeps the pure-Python classes the other tests use. Without
rclpy (``pip install -e '.[rclpy]'``) the tier is skipped, except in CI
(``CI`` set), where a missing rclpy is a failure.
"""

from __future__ import annotations

import importlib.util
import itertools
import os
import re
import subprocess
import sys
import time
import types
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
PROFILE = REPO / "configs" / "dds" / "fastdds_loopback.xml"
HAVE_RCLPY = importlib.util.find_spec("rclpy") is not None
_counter = itertools.count()


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Every test of this directory carries the ``rclpy`` marker."""
    here = Path(__file__).parent
    for item in items:
        if item.path.parent == here:
            item.add_marker(pytest.mark.rclpy)


@pytest.fixture
def rclpy_env(monkeypatch: pytest.MonkeyPatch) -> dict[str, str]:
    """The environment of an rclpy-backend process: FG_BACKEND=rclpy, a test-unique domain."""
    if not HAVE_RCLPY:
        if os.environ.get("CI"):
            pytest.fail("rclpy is not installed: CI installs the rclpy extra (see .ci/run)")
        pytest.skip("rclpy is not installed (pip install -e '.[rclpy]')")
    d = 1 + (os.getpid() * 13 + 29 + next(_counter) * 41) % 200
    monkeypatch.setenv("ROS_DOMAIN_ID", str(d))
    for var in ("ROS_AUTOMATIC_DISCOVERY_RANGE", "FASTDDS_DEFAULT_PROFILES_FILE", "FG_BACKEND"):
        monkeypatch.delenv(var, raising=False)
    return {**os.environ, "FG_BACKEND": "rclpy", "PYTHONUNBUFFERED": "1"}


@pytest.fixture
def plain_rclpy_env(rclpy_env: dict[str, str]) -> dict[str, str]:
    """A program that uses rclpy without fg_nodes: the loopback profile set by hand."""
    return {
        **rclpy_env,
        "FASTDDS_DEFAULT_PROFILES_FILE": str(PROFILE),
        "ROS_AUTOMATIC_DISCOVERY_RANGE": "SYSTEM_DEFAULT",
    }


def fg(*args: str, env: dict[str, str], timeout: float = 120.0) -> subprocess.CompletedProcess[str]:
    """``python -m fg_nodes <args>`` in a process of its own."""
    return subprocess.run(
        [sys.executable, "-m", "fg_nodes", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
    )


def node_list(backend: str, env: dict[str, str]) -> set[str]:
    """What ``fg node list --backend <backend>`` prints (as a set; empty if it failed)."""
    res = fg("node", "list", "--backend", backend, env={**env, "FG_BACKEND": backend})
    return set(res.stdout.split()) if res.returncode == 0 else set()


@pytest.fixture
def processes() -> Iterator[Callable[..., subprocess.Popen[str]]]:
    """Start processes (stdout+stderr to a log file); all are interrupted at the end."""
    started: list[subprocess.Popen[str]] = []

    def start(cmd: list[str], env: dict[str, str], log: Path) -> subprocess.Popen[str]:
        out = open(log, "w")  # noqa: SIM115 - closed with the process
        p = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT, text=True, env=env)
        started.append(p)
        return p

    yield start
    for p in started:
        if p.poll() is None:
            p.send_signal(2)
    for p in started:
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def wait_for(predicate: Callable[[], bool], timeout: float, what: str) -> None:
    """Poll ``predicate`` every 0.1 s until true; fail naming ``what`` after ``timeout`` s."""
    end = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > end:
            pytest.fail(f"timed out after {timeout} s waiting for {what}")
        time.sleep(0.1)


# -- sockets ----------------------------------------------------------------------------


def _hex_ip(addr: str) -> str:
    if len(addr) == 8:
        return ".".join(str(int(addr[i : i + 2], 16)) for i in (6, 4, 2, 0))
    words = [addr[i : i + 8] for i in range(0, 32, 8)]
    raw = b"".join(bytes.fromhex(w)[::-1] for w in words)
    return ":".join(raw[i : i + 2].hex() for i in range(0, 16, 2))


def bound_udp_addresses(pid: int) -> list[str]:
    """The local IP addresses of every UDP socket process ``pid`` holds (from /proc)."""
    inodes = set()
    fd_dir = Path(f"/proc/{pid}/fd")
    for fd in fd_dir.iterdir():
        try:
            target = os.readlink(fd)
        except OSError:
            continue
        m = re.fullmatch(r"socket:\[(\d+)\]", target)
        if m:
            inodes.add(m.group(1))
    out = []
    for table in ("udp", "udp6"):
        path = Path(f"/proc/{pid}/net/{table}")
        if not path.exists():
            continue
        for line in path.read_text().splitlines()[1:]:
            cols = line.split()
            if len(cols) > 9 and cols[9] in inodes:
                out.append(_hex_ip(cols[1].split(":")[0]))
    return out


LOOPBACK = ("127.0.0.1", "0000:0000:0000:0000:0000:0000:0000:0001")


# -- bags -------------------------------------------------------------------------------


def assert_same_messages(got: Path, want: Path, *, absent: tuple[str, ...] = ()) -> None:
    """``got`` records what ``want`` records, byte for byte at the same log times.

    ``absent``: topics ``want`` has that ``got`` may not (and then must not) have.
    """
    from fg_nodes.analysis.compare import compare_runs

    differences = compare_runs(got, want, absent=absent)
    assert not differences, "\n".join(differences)


@pytest.fixture
def tier() -> types.ModuleType:
    """This module: the tier's helpers (test modules are not a package)."""
    return sys.modules[__name__]
