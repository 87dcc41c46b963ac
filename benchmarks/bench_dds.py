"""Print one-way latency (p50/p99, µs) of a JointState between two processes over Cyclone DDS.

Three cases, each a sender and a receiver process on loopback (their own ROS_DOMAIN_ID):

- ``fg``: two ``fg_nodes.runtime`` dds nodes: ``Publisher.publish`` ->
  ``fg_msgs_py.serialize`` -> raw write; listener take -> ``deserialize`` ->
  executor queue -> subscription callback;
- ``bare``: two plain cyclonedds-python ``IdlStruct`` endpoints (its pure-Python
  CDR on both sides, a listener calling ``take``);
- ``rclpy``: the same two nodes on the rclpy backend (rmw_fastrtps_cpp, loopback
  only), when rclpy is installed.

The sender builds the message, then puts ``time.monotonic_ns()`` (system-wide on
Linux) in the header stamp and publishes; the receiver subtracts the stamp from its
own clock in the callback, so the figure is one way, from before serialization to
the user callback. Run:
``python benchmarks/bench_dds.py [--count N] [--rate HZ]``. Figures only.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import subprocess
import sys
import threading
import time
from typing import Any

import numpy as np

from fg_nodes.cli.bench import record_figure

TOPIC = "/bench/joints"


def _joint_state(t_ns: int) -> Any:
    from fg_msgs_py.sensor_msgs.msg import JointState
    from fg_nodes.runtime.clock import time_msg

    msg = JointState(
        name=["j1", "j2", "j3", "j4"],
        position=[0.1, -0.2, 0.3, 0.4],
        velocity=[0.0, 0.5, -0.5, 0.1],
        effort=[1.0, 2.0, 3.0, 4.0],
    )
    msg.header.stamp = time_msg(t_ns)
    msg.header.frame_id = "base_link"
    return msg


# -- fg runtime -----------------------------------------------------------------------


def fg_send(count: int, rate: float, backend: str = "dds") -> None:
    """Publish ``count`` JointStates at ``rate`` Hz once a subscriber is matched."""
    from fg_msgs_py.sensor_msgs.msg import JointState
    from fg_nodes.runtime.context import create_context
    from fg_nodes.runtime.node import Node

    ctx = create_context([], backend=backend)
    node = Node("bench_sender", context=ctx, start_parameter_services=False)
    pub = node.create_publisher(JointState, TOPIC, 100)
    _wait(lambda: pub.get_subscription_count() > 0, 10)
    time.sleep(0.3)
    from fg_nodes.runtime.clock import time_msg

    for _ in range(count):
        msg = _joint_state(0)
        msg.header.stamp = time_msg(time.monotonic_ns())
        pub.publish(msg)
        time.sleep(1.0 / rate)
    time.sleep(0.5)
    ctx.shutdown()


def fg_recv(count: int, backend: str = "dds") -> list[float]:
    """Receive ``count`` JointStates; return one-way latencies (µs)."""
    from fg_msgs_py.sensor_msgs.msg import JointState
    from fg_nodes.runtime.context import create_context
    from fg_nodes.runtime.executors import SingleThreadedExecutor
    from fg_nodes.runtime.node import Node

    ctx = create_context([], backend=backend)
    node = Node("bench_receiver", context=ctx, start_parameter_services=False)
    lat: list[float] = []

    def on_msg(m: Any) -> None:
        now = time.monotonic_ns()
        lat.append((now - (m.header.stamp.sec * 10**9 + m.header.stamp.nanosec)) / 1e3)

    node.create_subscription(JointState, TOPIC, on_msg, 100)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    ex.spin_until(lambda: len(lat) >= count, 60)
    ctx.shutdown()
    return lat


# -- bare cyclonedds --------------------------------------------------------------------


def _bare_endpoints() -> tuple[Any, Any, Any]:
    from cyclonedds.domain import Domain, DomainParticipant
    from cyclonedds.qos import Policy, Qos
    from cyclonedds.topic import Topic

    from fg_msgs_py.sensor_msgs.msg import JointState
    from fg_nodes.runtime import dds

    dom = Domain(dds.domain_id_from_env(), dds.LOOPBACK_CONFIG)
    dp = DomainParticipant(dds.domain_id_from_env())
    qos = Qos(
        Policy.Reliability.Reliable(100_000_000),
        Policy.History.KeepLast(100),
        Policy.DataRepresentation(use_cdrv0_representation=True),
    )
    tp: Any = Topic(dp, "rt" + TOPIC, dds.idl_type(JointState), qos=qos)
    return (dom, dp, tp), qos, dds.idl_type(JointState)


def bare_send(count: int, rate: float) -> None:
    """Publish ``count`` IdlStruct JointStates at ``rate`` Hz."""
    from cyclonedds.pub import DataWriter

    from fg_nodes.runtime import dds

    (dom, dp, tp), qos, js = _bare_endpoints()
    hdr = dds.idl_type(__import__("fg_msgs_py").get_type("std_msgs/msg/Header"))
    stamp_t = dds.idl_type(__import__("fg_msgs_py").get_type("builtin_interfaces/msg/Time"))
    w = DataWriter(dp, tp, qos=qos)
    _wait(lambda: len(w.get_matched_subscriptions()) > 0, 10)
    time.sleep(0.3)
    for _ in range(count):
        sample = js(
            header=hdr(stamp=stamp_t(sec=0, nanosec=0), frame_id="base_link"),
            name=["j1", "j2", "j3", "j4"],
            position=[0.1, -0.2, 0.3, 0.4],
            velocity=[0.0, 0.5, -0.5, 0.1],
            effort=[1.0, 2.0, 3.0, 4.0],
        )
        t = time.monotonic_ns()
        sample.header.stamp = stamp_t(sec=t // 10**9, nanosec=t % 10**9)
        w.write(sample)
        time.sleep(1.0 / rate)
    time.sleep(0.5)
    dds._delete_entity(dp)
    dds._delete_entity(dom)


def bare_recv(count: int) -> list[float]:
    """Receive ``count`` IdlStruct JointStates with a listener; return latencies (µs)."""
    from cyclonedds.core import Listener
    from cyclonedds.sub import DataReader

    from fg_nodes.runtime import dds

    (dom, dp, tp), qos, _ = _bare_endpoints()
    lat: list[float] = []
    done = threading.Event()

    def on_data(reader: Any) -> None:
        if reader is None:
            return
        for s in reader.take(N=100):
            if getattr(s, "header", None) is None:
                continue
            now = time.monotonic_ns()
            st = s.header.stamp
            lat.append((now - (st.sec * 10**9 + st.nanosec)) / 1e3)
        if len(lat) >= count:
            done.set()

    r = DataReader(dp, tp, qos=qos, listener=Listener(on_data_available=on_data))
    done.wait(60)
    del r
    dds._delete_entity(dp)
    dds._delete_entity(dom)
    return lat


# -- driver -----------------------------------------------------------------------------------


def _wait(pred: Any, timeout: float) -> None:
    deadline = time.monotonic() + timeout
    while not pred() and time.monotonic() < deadline:
        time.sleep(0.01)


def _child(role: str, mode: str, count: int, rate: float) -> int:
    if role == "send":
        if mode == "bare":
            bare_send(count, rate)
        else:
            fg_send(count, rate, "rclpy" if mode == "rclpy" else "dds")
        return 0
    lat = (
        bare_recv(count)
        if mode == "bare"
        else fg_recv(count, "rclpy" if mode == "rclpy" else "dds")
    )
    print(json.dumps(lat))
    return 0


def run_case(mode: str, count: int, rate: float, domain: int) -> np.ndarray:
    """Start a receiver and a sender process; return the receiver's latencies (µs)."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain))
    if mode == "rclpy":
        env["FG_BACKEND"] = "rclpy"  # the rosidl message classes
    me = [sys.executable, __file__, "--child"]
    recv = subprocess.Popen(
        [*me, "recv", mode, "--count", str(count)], env=env, stdout=subprocess.PIPE, text=True
    )
    send = subprocess.Popen(
        [*me, "send", mode, "--count", str(count), "--rate", str(rate)], env=env
    )
    out, _ = recv.communicate(timeout=120)
    send.wait(60)
    return np.asarray(json.loads(out.strip().splitlines()[-1]))


def main(argv: list[str] | None = None) -> int:
    """Run both cases and print a table; returns the exit code."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=2000, help="messages per case")
    ap.add_argument("--rate", type=float, default=500.0, help="messages per second")
    ap.add_argument("--child", nargs=2, metavar=("ROLE", "MODE"), help=argparse.SUPPRESS)
    ns = ap.parse_args(argv)
    if ns.child:
        return _child(ns.child[0], ns.child[1], ns.count, ns.rate)
    base = 200 + os.getpid() % 30
    print(f"one-way JointState latency, 2 processes, loopback, {ns.count} msgs at {ns.rate:g} Hz")
    print(f"{'case':<34} {'n':>6} {'p50 µs':>8} {'p99 µs':>8} {'max µs':>8}")
    cases = [("fg", "fg_nodes dds (raw CDR)"), ("bare", "bare cyclonedds IdlStruct")]
    if importlib.util.find_spec("rclpy") is not None:
        cases.append(("rclpy", "rclpy (rmw_fastrtps_cpp)"))
    p50s: dict[str, float] = {}
    for i, (mode, label) in enumerate(cases):
        lat = run_case(mode, ns.count, ns.rate, base + i)
        p50, p99 = np.percentile(lat, [50, 99])
        p50s[mode] = float(p50)
        record_figure(f"latency_{mode}_p50_us", float(p50), "µs")
        record_figure(f"latency_{mode}_p99_us", float(p99), "µs")
        print(f"{label:<34} {lat.size:>6} {p50:>8.1f} {p99:>8.1f} {lat.max():>8.1f}")
    ratio = p50s["fg"] / p50s["bare"]
    record_figure("hop_ratio_fg_bare", ratio, "x")
    print(f"fg_nodes dds / bare cyclonedds (p50): {ratio:.2f}x")
    if "rclpy" in p50s:
        record_figure("hop_ratio_fg_rclpy", p50s["fg"] / p50s["rclpy"], "x")
        print(f"fg_nodes dds / rclpy (p50): {p50s['fg'] / p50s['rclpy']:.2f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
