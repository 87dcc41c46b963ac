"""DDS stays on loopback: what a participant of each backend announces and binds.

A socket of the test takes the discovery port of one participant index; the participant
under test sends its SPDP announcements there (the unicast peer 127.0.0.1 covers the
indices 0..99). Their parameter lists carry the locators other participants would send
to: every one must be UDPv4 on 127.0.0.1 (or Fast DDS' shared memory, which is local by
nature), and none may be a multicast locator. The process' UDP and TCP sockets are read
from ``/proc``: none may be bound to a specific address other than 127.0.0.1. Cyclone DDS
binds its receive sockets to the wildcard address, which it cannot be configured out of
(its sockets must receive on every selected interface); it announces and sends to
loopback only, which is what this test holds it to.
"""

from __future__ import annotations

import importlib.util
import os
import socket
import struct
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

CHILD = (
    "import sys\n"
    "from fg_nodes.runtime.context import create_context\n"
    "from fg_nodes.runtime.node import Node\n"
    "ctx = create_context([], backend=sys.argv[1])\n"
    "node = Node('loopback_probe', context=ctx)\n"
    "print('ready', flush=True)\n"
    "sys.stdin.read()\n"
    "ctx.shutdown()\n"
)
SNIFF_INDEX = 90
LOCATOR_PIDS = {0x0031: "default unicast", 0x0032: "metatraffic unicast"}
MULTICAST_PIDS = {0x0033: "metatraffic multicast", 0x0048: "default multicast"}
UDPV4, SHM = 1, 16
LOOPBACK = "127.0.0.1"


def spdp_locators(datagram: bytes) -> list[tuple[str, int, str]]:
    """(parameter name, locator kind, IPv4 address) of each locator a DATA(p) announces."""
    assert datagram[:4] == b"RTPS"
    out: list[tuple[str, int, str]] = []
    i = 20  # after the RTPS header
    while i + 4 <= len(datagram):
        sid, flags = datagram[i], datagram[i + 1]
        e = "<" if flags & 1 else ">"
        (length,) = struct.unpack_from(e + "H", datagram, i + 2)
        body = datagram[i + 4 : i + 4 + length] if length else datagram[i + 4 :]
        if sid == 0x15 and flags & 0x04:  # DATA with a serialized payload
            p = 4 + struct.unpack_from(e + "H", body, 2)[0]
            if flags & 0x02:  # inline QoS: a parameter list up to its sentinel
                while True:
                    pid, plen = struct.unpack_from(e + "HH", body, p)
                    p += 4 + plen
                    if pid == 1:
                        break
            pe = "<" if body[p : p + 2] == b"\x00\x03" else ">"  # PL_CDR_LE or _BE
            p += 4
            while p + 4 <= len(body):
                pid, plen = struct.unpack_from(pe + "HH", body, p)
                value = body[p + 4 : p + 4 + plen]
                p += 4 + plen
                if pid == 1:
                    break
                names = {**LOCATOR_PIDS, **MULTICAST_PIDS}
                if pid in names:
                    (kind,) = struct.unpack_from(pe + "i", value, 0)
                    out.append((names[pid], kind, socket.inet_ntoa(value[20:24])))
        if length == 0:
            break
        i += 4 + length
    return out


def bound_addresses(pid: int) -> list[tuple[str, str, int]]:
    """(protocol, local address, port) of every IPv4/IPv6 UDP and TCP socket of ``pid``."""
    inodes = set()
    for fd in os.listdir(f"/proc/{pid}/fd"):
        try:
            target = os.readlink(f"/proc/{pid}/fd/{fd}")
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    out = []
    for proto in ("udp", "tcp", "udp6", "tcp6"):
        for line in Path(f"/proc/{pid}/net/{proto}").read_text().splitlines()[1:]:
            fields = line.split()
            if fields[9] not in inodes:
                continue
            hexaddr, hexport = fields[1].split(":")
            raw = bytes.fromhex(hexaddr)
            if len(raw) == 4:
                addr = socket.inet_ntop(socket.AF_INET, raw[::-1])
            else:  # /proc prints IPv6 as four little-endian 32-bit words
                words = b"".join(raw[k : k + 4][::-1] for k in range(0, 16, 4))
                addr = socket.inet_ntop(socket.AF_INET6, words)
            out.append((proto, addr, int(hexport, 16)))
    return out


def probe(backend: str, domain: int, env: dict[str, str]) -> tuple[list[Any], list[Any]]:
    """Start a one-node process of ``backend``; its announced locators and its sockets."""
    port = 7400 + 250 * domain + 10 + 2 * SNIFF_INDEX
    sniffer = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sniffer.bind((LOOPBACK, port))
    sniffer.settimeout(1.0)
    child = subprocess.Popen(
        [sys.executable, "-c", CHILD, backend],
        env={**env, "ROS_DOMAIN_ID": str(domain), "PYTHONUNBUFFERED": "1"},
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert child.stdout is not None and child.stdout.readline().strip() == "ready"
        announced: list[Any] = []
        deadline = time.monotonic() + 60.0
        while not announced and time.monotonic() < deadline:
            try:
                data, _ = sniffer.recvfrom(65536)
            except TimeoutError:
                continue
            if data[:4] == b"RTPS":
                announced = spdp_locators(data)
        assert announced, f"no SPDP announcement of the {backend} participant reached port {port}"
        return announced, bound_addresses(child.pid)
    finally:
        sniffer.close()
        assert child.stdin is not None
        child.stdin.close()
        try:
            child.wait(timeout=60)
        except subprocess.TimeoutExpired:
            child.kill()
            child.wait()


def _check(announced: list[Any], binds: list[Any], wildcard_ok: bool) -> None:
    multicast = [a for a in announced if a[0] in MULTICAST_PIDS.values()]
    assert not multicast, f"multicast locators announced: {multicast}"
    for name, kind, addr in announced:
        assert kind == SHM or (kind == UDPV4 and addr == LOOPBACK), (name, kind, addr)
    assert any(kind == UDPV4 for _, kind, _ in announced)
    allowed = {LOOPBACK, "::1"} | ({"0.0.0.0", "::"} if wildcard_ok else set())
    bad = [b for b in binds if b[1] not in allowed]
    assert not bad, f"sockets bound off loopback: {bad}"


def _domain() -> int:
    return 1 + (os.getpid() * 17 + 83) % 150


@pytest.mark.dds
def test_dds_participant_announces_only_loopback() -> None:
    pytest.importorskip("cyclonedds")
    env = {k: v for k, v in os.environ.items() if k != "ROS_AUTOMATIC_DISCOVERY_RANGE"}
    announced, binds = probe("dds", _domain(), env)
    _check(announced, binds, wildcard_ok=True)


@pytest.mark.rclpy
@pytest.mark.slow
def test_rclpy_participant_announces_and_binds_only_loopback() -> None:
    if importlib.util.find_spec("rclpy") is None:
        if os.environ.get("CI"):
            pytest.fail("rclpy is not installed: CI installs the rclpy extra (see .ci/run)")
        pytest.skip("rclpy is not installed (pip install -e '.[rclpy]')")
    drop = ("ROS_AUTOMATIC_DISCOVERY_RANGE", "FASTDDS_DEFAULT_PROFILES_FILE", "FG_BACKEND")
    env = {k: v for k, v in os.environ.items() if k not in drop}
    announced, binds = probe("rclpy", _domain() + 1, {**env, "FG_BACKEND": "rclpy"})
    _check(announced, binds, wildcard_ok=False)
