"""Real CDR payloads and Jazzy message definitions for the bag tests.

Also runnable as a script: ``python bag_payloads.py <bag> <flush_period_s> <n_then_hold>``
writes a bag and, after ``n_then_hold`` messages, reports on stdout and keeps
writing slowly (or holds) until it is killed.  The crash tests SIGKILL it.
"""

from __future__ import annotations

import sys
import threading
from pathlib import Path

import numpy as np
from mcap.reader import make_reader
from rosbags.typesys import Stores, get_typestore

from fg_nodes.bag import BagWriter

FIXTURE_MCAP = (
    Path(__file__).resolve().parents[1] / "fixtures" / "jazzy_sample" / "jazzy_sample_0.mcap"
)
JS = "sensor_msgs/msg/JointState"
WS = "geometry_msgs/msg/WrenchStamped"
TOPICS = {"/fg/joint_states": JS, "/fg/wrench": WS}
PERIOD_NS = 2_000_000  # 500 Hz per topic
T0_NS = 1_700_000_000_000_000_000

_TS = get_typestore(Stores.ROS2_JAZZY)


def fixture_defs() -> tuple[dict[str, str], dict[str, str]]:
    """Return (msgdef by type, type hash by type) as the Jazzy fixture bag stores them."""
    with open(FIXTURE_MCAP, "rb") as fh:
        summary = make_reader(fh).get_summary()
    assert summary is not None
    defs = {s.name: s.data.decode() for s in summary.schemas.values()}
    hashes = {
        summary.schemas[c.schema_id].name: c.metadata["topic_type_hash"]
        for c in summary.channels.values()
    }
    return defs, hashes


def joint_state(i: int) -> bytes:
    """CDR of a JointState for step ``i`` (stamp = step time, three joints)."""
    t = _TS.types
    ns = T0_NS + i * PERIOD_NS
    msg = t[JS](
        header=t["std_msgs/msg/Header"](
            stamp=t["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9),
            frame_id="base_link",
        ),
        name=["j1", "j2", "j4"],
        position=np.array([0.1 + 1e-4 * i, -0.2, 0.3 * np.sin(i * 1e-2)]),
        velocity=np.array([0.0, 0.5, -0.5]),
        effort=np.array([1.0, 2.0, float(i)]),
    )
    return bytes(_TS.serialize_cdr(msg, JS))


def wrench(i: int) -> bytes:
    """CDR of a WrenchStamped for step ``i`` (frame jr3)."""
    t = _TS.types
    ns = T0_NS + i * PERIOD_NS
    v3 = t["geometry_msgs/msg/Vector3"]
    msg = t[WS](
        header=t["std_msgs/msg/Header"](
            stamp=t["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9),
            frame_id="jr3",
        ),
        wrench=t["geometry_msgs/msg/Wrench"](
            force=v3(x=1.5, y=-3.0, z=1e-3 * i), torque=v3(x=0.0, y=0.0, z=0.25)
        ),
    )
    return bytes(_TS.serialize_cdr(msg, WS))


def stream(n_steps: int) -> list[tuple[str, bytes, int]]:
    """Return the (topic, data, log_time_ns) sequence of ``n_steps`` steps, two topics each."""
    out: list[tuple[str, bytes, int]] = []
    for i in range(n_steps):
        ns = T0_NS + i * PERIOD_NS
        out.append(("/fg/joint_states", joint_state(i), ns))
        out.append(("/fg/wrench", wrench(i), ns + 1000))
    return out


def add_topics(writer: BagWriter) -> None:
    """Register both test topics with the fixture's definitions and hashes."""
    defs, hashes = fixture_defs()
    for name, type_name in TOPICS.items():
        writer.add_topic(name, type_name, defs[type_name], type_hash=hashes[type_name])


def _child(bag: Path, flush_period_s: float, n_then_hold: int, mode: str) -> None:
    writer = BagWriter(bag, flush_period_s=flush_period_s, chunk_size=64 * 1024)
    add_topics(writer)
    i = 0
    while True:
        topic, data, ns = ("/fg/joint_states", joint_state(i // 2), T0_NS + (i // 2) * PERIOD_NS)
        if i % 2:
            topic, data, ns = "/fg/wrench", wrench(i // 2), ns + 1000
        writer.write(topic, data, ns)
        i += 1
        if i == n_then_hold:
            print(f"READY {i}", flush=True)
            if mode == "hold":
                threading.Event().wait()  # until the test kills this process
        elif mode == "run" and i > n_then_hold and i % 50 == 0:
            print(f"WROTE {i}", flush=True)


if __name__ == "__main__":
    _child(Path(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3]), sys.argv[4])
