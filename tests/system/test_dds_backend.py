"""The dds backend on Cyclone DDS (loopback): wire conventions, services, graph, lock-step.

Every test runs on its own ``ROS_DOMAIN_ID`` (from the pid and a counter) so the
set can run in parallel with other DDS users on this machine.
"""

from __future__ import annotations

import importlib.util
import itertools
import os
import signal
import struct
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("cyclonedds")

import fg_msgs_py
from fg_msgs_py.rcl_interfaces.msg import Parameter as ParameterMsg
from fg_msgs_py.rcl_interfaces.msg import ParameterEvent, ParameterValue
from fg_msgs_py.rcl_interfaces.srv import GetParameters, SetParameters
from fg_msgs_py.sensor_msgs.msg import JointState
from fg_msgs_py.std_msgs.msg import String
from fg_nodes.runtime import dds
from fg_nodes.runtime.context import create_context
from fg_nodes.runtime.executors import SingleThreadedExecutor
from fg_nodes.runtime.node import Node
from fg_nodes.runtime.qos import (
    DurabilityPolicy,
    QoSProfile,
    ReliabilityPolicy,
    qos_profile_lockstep,
)

pytestmark = pytest.mark.dds

REPO = Path(__file__).resolve().parents[2]
_counter = itertools.count()


def unique_domain() -> int:
    """A domain id in 1..200 unlikely to be used by a concurrent test process.

    (Above ~200 the unicast ports of the higher participant indices pass 65535.)
    """
    return 1 + (os.getpid() * 7 + next(_counter) * 31) % 200


@pytest.fixture
def domain(monkeypatch: pytest.MonkeyPatch) -> int:
    """A test-unique ROS_DOMAIN_ID, set for this process and the subprocesses it starts."""
    d = unique_domain()
    monkeypatch.setenv("ROS_DOMAIN_ID", str(d))
    monkeypatch.delenv("ROS_AUTOMATIC_DISCOVERY_RANGE", raising=False)
    return d


@pytest.fixture
def ctx(domain: int) -> Iterator[dds.DdsContext]:
    """A dds context on the test's domain."""
    c = create_context([], backend="dds")
    assert isinstance(c, dds.DdsContext)
    yield c
    c.shutdown()


class Proc:
    """A ``python -m fg_nodes ...`` subprocess that is always cleaned up; its output is read
    as it comes (``wait_for``), so a test waits for what it needs, not a fixed time."""

    def __init__(self, *args: str) -> None:
        env = dict(os.environ)
        env["PYTHONUNBUFFERED"] = "1"
        self.p = subprocess.Popen(
            [sys.executable, "-m", "fg_nodes", *args],
            cwd=REPO,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        self._lines: list[str] = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        assert self.p.stdout is not None
        for line in self.p.stdout:
            self._lines.append(line)

    def output(self) -> str:
        """What the process printed so far."""
        return "".join(self._lines)

    def wait_for(self, text: str, count: int = 1, timeout: float = 60.0) -> bool:
        """Wait until ``text`` appears in ``count`` lines (or the process ended, or the timeout)."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if sum(text in line for line in list(self._lines)) >= count:
                return True
            if self.p.poll() is not None and not self._reader.is_alive():
                break
            time.sleep(0.05)
        return sum(text in line for line in list(self._lines)) >= count

    def stop(self) -> str:
        if self.p.poll() is None:
            self.p.send_signal(signal.SIGINT)
            try:
                self.p.wait(5)
            except subprocess.TimeoutExpired:
                self.p.kill()
                self.p.wait(5)
        self._reader.join(timeout=5)
        return self.output()


@pytest.fixture
def procs() -> Iterator[list[Proc]]:
    """Subprocesses started by a test; stopped at teardown."""
    started: list[Proc] = []
    yield started
    for p in started:
        p.stop()


def spin_until(ctx: Any, nodes: list[Node], pred: Callable[[], bool], timeout: float) -> bool:
    ex = SingleThreadedExecutor(context=ctx)
    for n in nodes:
        ex.add_node(n)
    return ex.spin_until(pred, timeout)


def wait(pred: Callable[[], bool], timeout: float) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if pred():
            return True
        time.sleep(0.02)
    return pred()


# -- configuration -----------------------------------------------------------------------


def test_loopback_config_is_the_design_xml() -> None:
    cfg = dds.LOOPBACK_CONFIG
    assert '<NetworkInterface name="lo"/>' in cfg
    assert "<AllowMulticast>false</AllowMulticast>" in cfg
    assert '<Peer address="127.0.0.1"/>' in cfg
    assert cfg.count("<Peer ") == 1


def test_bad_environment_is_refused(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ROS_DOMAIN_ID", "abc")
    with pytest.raises(dds.DdsConfigError, match="ROS_DOMAIN_ID"):
        dds.domain_id_from_env()
    monkeypatch.setenv("ROS_DOMAIN_ID", "233")
    with pytest.raises(dds.DdsConfigError, match=r"0\.\.232"):
        dds.domain_id_from_env()
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET")
    with pytest.raises(dds.DdsConfigError, match="loopback"):
        dds.config_from_env()
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "OFF")
    assert "<Peer " not in dds.config_from_env()


def test_padding_round_trip() -> None:
    for n in range(1, 12):
        data = fg_msgs_py.serialize(String(data="x" * n))
        padded = dds.pad_payload(data)
        assert len(padded) % 4 == 0
        assert dds.unpad_payload(padded) == data


def test_idl_mirror_encodes_like_fg_msgs() -> None:
    """The IdlStruct that carries the XTypes info serializes the same bytes as fg_msgs_py."""
    js = JointState(name=["a", "bb"], position=[1.0, -2.5], velocity=[0.25], effort=[])
    js.header.stamp.sec = 7
    js.header.frame_id = "base"
    mirror = dds.idl_type(JointState)
    from fg_msgs_py.builtin_interfaces.msg import Time as TimeMsg  # noqa: F401

    stamp = dds.idl_type(fg_msgs_py.get_type("builtin_interfaces/msg/Time"))(sec=7, nanosec=0)
    header = dds.idl_type(fg_msgs_py.get_type("std_msgs/msg/Header"))(stamp=stamp, frame_id="base")
    sample = mirror(
        header=header, name=["a", "bb"], position=[1.0, -2.5], velocity=[0.25], effort=[]
    )
    assert sample.serialize(use_version_2=False) == fg_msgs_py.serialize(js)
    assert mirror.__idl_typename__ == "sensor_msgs::msg::dds_::JointState_"  # type: ignore[attr-defined]


# -- one process, two contexts -----------------------------------------------------------


def test_talker_listener_two_contexts(domain: int) -> None:
    from fg_nodes.examples.listener import Listener
    from fg_nodes.examples.talker import Talker

    c1 = create_context([], backend="dds")
    c2 = create_context([], backend="dds")
    try:
        talker = Talker(context=c1, cli_args=["--ros-args", "-p", "period:=0.02"])
        listener = Listener(context=c2)
        ex1 = SingleThreadedExecutor(context=c1)
        ex1.add_node(talker)
        stop = threading.Event()
        th = threading.Thread(target=lambda: [ex1.spin_once(0.01) for _ in iter(stop.is_set, True)])
        th.start()
        try:
            assert spin_until(c2, [listener], lambda: len(listener.heard) >= 5, 10.0)
        finally:
            stop.set()
            th.join(5)
        # in order, each once, starting wherever discovery let the listener in
        counts = [int(s.split()[-1]) for s in listener.heard]
        assert counts == list(range(counts[0], counts[0] + len(counts)))
        assert all(s.startswith("hello ") for s in listener.heard)
        # each context sees the other's node through ros_discovery_info
        assert wait(lambda: ("talker", "/") in c2.node_names_and_namespaces(), 5)
        assert ("listener", "/") in c1.node_names_and_namespaces()
        topics = dict(c2.topic_names_and_types())
        assert topics["/chatter"] == ["std_msgs/msg/String"]
        pubs = c2.endpoints_info("/chatter", publishers=True)
        assert [(p.node_name, p.node_namespace, p.topic_type) for p in pubs] == [
            ("talker", "/", "std_msgs/msg/String")
        ]
        assert pubs[0].qos_profile.depth == 10
        assert pubs[0].qos_profile.reliability == ReliabilityPolicy.RELIABLE
        assert c1.count_subscribers("/chatter") == 1
        services = dict(c2.service_names_and_types())
        assert services["/talker/set_parameters"] == ["rcl_interfaces/srv/SetParameters"]
        assert len([s for s in services if s.startswith("/talker/")]) == 7  # + get_type_description
    finally:
        c1.shutdown()
        c2.shutdown()


def test_wire_names_user_data_and_payload_bytes(ctx: dds.DdsContext) -> None:
    """A bare cyclonedds reader sees rt/<topic>, the DDS type name, user data, our exact bytes."""
    from cyclonedds._clayer import ddspy_take
    from cyclonedds.builtin import BuiltinDataReader, BuiltinTopicDcpsParticipant
    from cyclonedds.domain import DomainParticipant
    from cyclonedds.qos import Policy, Qos
    from cyclonedds.sub import DataReader
    from cyclonedds.topic import Topic

    node = Node("wire", context=ctx)
    pub = node.create_publisher(JointState, "joints", qos_profile_lockstep)
    msg = JointState(name=["j1", "j2", "j3"], position=[0.1, 0.2, 0.3], velocity=[1.0, 2.0, 3.0])
    msg.header.stamp.sec, msg.header.stamp.nanosec = 12, 345
    pub.publish(msg)  # transient local: a late reader still gets it

    bare = DomainParticipant(ctx.domain_id)
    tp: Any = Topic(bare, "rt/joints", dds.idl_type(JointState))
    qos = Qos(
        Policy.Reliability.Reliable(0),
        Policy.Durability.TransientLocal,
        Policy.History.KeepLast(10),
        Policy.DataRepresentation(use_cdrv0_representation=True),
    )
    reader = DataReader(bare, tp, qos=qos)
    got: list[bytes] = []

    def poll() -> bool:
        ret = ddspy_take(reader._ref, 0xFFFFFFFF, 10)
        got.extend(dds.unpad_payload(d) for d, info in ret if info.valid_data)
        return bool(got)

    assert wait(poll, 5)
    assert got[0] == fg_msgs_py.serialize(msg)
    # the writer as a peer sees it: topic and type names, RIHS01 type hash in user data
    pubs = [p for p in reader.get_matched_publications() if p is not None]
    assert len(pubs) == 1
    ep = reader.get_matched_publication_data(pubs[0])
    assert ep is not None
    assert ep.topic_name == "rt/joints"
    assert ep.type_name == "sensor_msgs::msg::dds_::JointState_"
    ud = ep.qos[Policy.Userdata].data
    assert ud == f"typehash={fg_msgs_py.type_hash('sensor_msgs/msg/JointState')};".encode()
    # participant user data
    parts = BuiltinDataReader(bare, BuiltinTopicDcpsParticipant)
    seen: dict[bytes, bytes] = {}

    def poll_pp() -> bool:
        for s in parts.take(N=50):
            if s.sample_info.valid_data and s.qos[Policy.Userdata] is not None:
                seen[s.key.bytes] = s.qos[Policy.Userdata].data
        return ctx.gid in seen

    assert wait(poll_pp, 5)
    assert seen[ctx.gid] == b"enclave=/;"
    # ros_discovery_info announces the node with this participant's GUID as gid
    info = ctx.participant_info()
    assert bytes(info.gid.data) == ctx.gid
    (entry,) = [n for n in info.node_entities_info_seq if n.node_name == "wire"]
    assert pub._handle.w.guid in [bytes(g.data) for g in entry.writer_gid_seq]
    dds._delete_entity(bare)


def test_reader_of_bare_idlstruct_writer(ctx: dds.DdsContext) -> None:
    """A plain cyclonedds IdlStruct writer (as a foreign DDS program) reaches our subscription."""
    from cyclonedds.domain import DomainParticipant
    from cyclonedds.pub import DataWriter
    from cyclonedds.qos import Policy, Qos
    from cyclonedds.topic import Topic

    node = Node("echo", context=ctx)
    heard: list[str] = []
    node.create_subscription(String, "/bare", lambda m: heard.append(m.data), 10)
    bare = DomainParticipant(ctx.domain_id)
    mirror = dds.idl_type(String)
    w: Any = DataWriter(
        bare,
        Topic(bare, "rt/bare", mirror),
        qos=Qos(Policy.DataRepresentation(use_cdrv0_representation=True)),
    )

    def publish_and_check() -> bool:
        w.write(mirror(data="odd length!"))
        return bool(heard)

    assert spin_until(ctx, [node], lambda: publish_and_check() and bool(heard), 5)
    assert heard[0] == "odd length!"
    dds._delete_entity(bare)


def test_qos_mismatch_does_not_match(ctx: dds.DdsContext) -> None:
    node = Node("q", context=ctx)
    be = QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT)
    tl = QoSProfile(depth=5, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    pub = node.create_publisher(String, "q", be)
    sub_rel = node.create_subscription(String, "q", lambda m: None, QoSProfile(depth=5))
    sub_be = node.create_subscription(String, "q", lambda m: None, be)
    sub_tl = node.create_subscription(String, "q", lambda m: None, tl)
    assert wait(lambda: pub.get_subscription_count() == 1, 3)
    time.sleep(0.2)
    assert (sub_rel.get_publisher_count(), sub_be.get_publisher_count()) == (0, 1)
    assert sub_tl.get_publisher_count() == 0


def test_services_in_process(ctx: dds.DdsContext) -> None:
    server = Node("srv_node", context=ctx)
    server.declare_parameter("gain", 1.5)
    client_node = Node("cli_node", context=ctx, start_parameter_services=False)
    cli = client_node.create_client(GetParameters, "/srv_node/get_parameters")
    assert cli.wait_for_service(5)
    fut = cli.call_async(GetParameters.Request(names=["gain"]))
    assert spin_until(ctx, [server, client_node], fut.done, 5)
    (value,) = fut.result().values
    assert value.double_value == 1.5
    # two calls in flight: each reply reaches its own future
    f1 = cli.call_async(GetParameters.Request(names=["gain"]))
    f2 = cli.call_async(GetParameters.Request(names=["use_sim_time"]))
    assert spin_until(ctx, [server, client_node], lambda: f1.done() and f2.done(), 5)
    assert f1.result().values[0].double_value == 1.5
    assert f2.result().values[0].type == 1  # bool


def test_sequence_numbers_are_process_wide() -> None:
    a, b = dds.next_sequence_number(), dds.next_sequence_number()
    assert b == a + 1 and a >= 1


# -- several processes -------------------------------------------------------------------


def test_talker_and_listener_processes(domain: int, procs: list[Proc]) -> None:
    procs.append(Proc("run", "talker", "--backend", "dds", "--ros-args", "-p", "period:=0.05"))
    procs.append(Proc("run", "listener", "--backend", "dds"))
    assert procs[1].wait_for("I heard", count=5, timeout=60), procs[1].output()
    out = procs[1].stop()
    procs[0].stop()
    heard = [line for line in out.splitlines() if "I heard" in line]
    assert len(heard) >= 5, out


def test_parameters_across_processes(domain: int, ctx: dds.DdsContext, procs: list[Proc]) -> None:
    procs.append(Proc("run", "talker", "--backend", "dds", "--ros-args", "-p", "period:=0.05"))
    node = Node("tester", context=ctx, start_parameter_services=False)
    events: list[Any] = []
    node.create_subscription(ParameterEvent, "/parameter_events", events.append, 1000)
    heard: list[str] = []
    node.create_subscription(String, "/chatter", lambda m: heard.append(m.data), 10)
    cli = node.create_client(SetParameters, "/talker/set_parameters")
    assert cli.wait_for_service(10), procs[0].stop()
    assert ("talker", "/") in node.get_node_names_and_namespaces()
    # the other process's node, entity by entity, from the graph alone
    assert wait(
        lambda: (
            ("/chatter", ["std_msgs/msg/String"])
            in ctx.publisher_names_and_types_by_node("talker", "/")
        ),
        5,
    )
    assert ctx.subscriber_names_and_types_by_node("talker", "/") == []
    services = dict(ctx.service_names_and_types_by_node("talker", "/"))
    assert services["/talker/set_parameters"] == ["rcl_interfaces/srv/SetParameters"]
    assert services["/talker/get_type_description"] == [
        "type_description_interfaces/srv/GetTypeDescription"
    ]
    assert len(services) == 7
    assert ctx.client_names_and_types_by_node("tester", "/") == [
        ("/talker/set_parameters", ["rcl_interfaces/srv/SetParameters"])
    ]
    req = SetParameters.Request(
        parameters=[
            ParameterMsg(name="message", value=ParameterValue(type=4, string_value="from test"))
        ]
    )
    fut = cli.call_async(req)
    assert spin_until(ctx, [node], fut.done, 5)
    assert fut.result().results[0].successful
    assert spin_until(ctx, [node], lambda: any(h.startswith("from test") for h in heard), 5)
    # the param CLI in a third process, only through the parameter services
    cli_proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "fg_nodes",
            "param",
            "--backend",
            "dds",
            "set",
            "/talker",
            "message",
            "x",
        ],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert cli_proc.returncode == 0, cli_proc.stdout + cli_proc.stderr
    assert spin_until(ctx, [node], lambda: any(h.startswith("x ") for h in heard), 5)

    # /parameter_events from the other process: the two changes of "message"
    def changed() -> list[str]:
        return [
            p.value.string_value
            for e in events
            if e.node == "/talker"
            for p in e.changed_parameters
            if p.name == "message"
        ]

    assert spin_until(ctx, [node], lambda: changed() == ["from test", "x"], 5), changed()


def _load_lockstep_reference() -> Callable[..., list[tuple[float, float]]]:
    path = REPO / "tests" / "runtime" / "test_runtime_lockstep.py"
    spec = importlib.util.spec_from_file_location("_lockstep_ref", path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    ref: Callable[..., list[tuple[float, float]]] = mod.reference
    return ref


def test_toy_lockstep_across_processes_equals_inproc(
    domain: int, ctx: dds.DdsContext, procs: list[Proc]
) -> None:
    ticks, period = 300, 5
    node = Node("probe", context=ctx, start_parameter_services=False)
    trace: list[tuple[int, float, float]] = []
    node.create_subscription(
        JointState,
        "/toy/state",
        lambda m: trace.append(
            (m.header.stamp.sec * 10**9 + m.header.stamp.nanosec, m.position[0], m.velocity[0])
        ),
        qos_profile_lockstep,
    )
    # the controller first: the graph must not depend on start order
    procs.append(
        Proc(
            "run",
            "toy_controller",
            "--backend",
            "dds",
            "--ros-args",
            "-p",
            f"period_ticks:={period}",
        )
    )
    procs.append(
        Proc(
            "run",
            "toy_plant",
            "--backend",
            "dds",
            "--ros-args",
            "-p",
            f"ticks:={ticks}",
            "-p",
            f"controller_period_ticks:={period}",
        )
    )
    assert spin_until(ctx, [node], lambda: len(trace) >= ticks + 1, 30), len(trace)
    ref = _load_lockstep_reference()(ticks, period)
    assert len(trace) == len(ref)
    for k, ((t, x, v), (xr, vr)) in enumerate(zip(trace, ref, strict=True)):
        assert t == k * 1_000_000
        assert struct.pack("<dd", x, v) == struct.pack("<dd", xr, vr), f"tick {k}"
    # a subscriber joining after the run still gets every state (transient local, depth 1000)
    late: list[tuple[int, float, float]] = []
    node.create_subscription(
        JointState,
        "/toy/state",
        lambda m: late.append(
            (m.header.stamp.sec * 10**9 + m.header.stamp.nanosec, m.position[0], m.velocity[0])
        ),
        qos_profile_lockstep,
    )
    assert spin_until(ctx, [node], lambda: len(late) >= ticks + 1, 10), len(late)
    assert late == trace


def test_killed_process_leaves_the_graph(
    domain: int, ctx: dds.DdsContext, procs: list[Proc]
) -> None:
    procs.append(Proc("run", "talker", "--backend", "dds"))
    assert wait(lambda: ("talker", "/") in ctx.node_names_and_namespaces(), 10)
    assert wait(lambda: ctx.count_publishers("/chatter") == 1, 5)
    t0 = time.monotonic()
    procs[0].p.kill()  # SIGKILL: no goodbye on the wire, only the lease expires
    procs[0].p.wait(5)
    bound = dds.PARTICIPANT_LEASE_S + 2.0
    assert wait(lambda: ("talker", "/") not in ctx.node_names_and_namespaces(), bound + 1)
    gone_after = time.monotonic() - t0
    assert wait(lambda: ctx.count_publishers("/chatter") == 0, 2)
    assert gone_after <= bound, gone_after


def test_interrupted_process_leaves_at_once(
    domain: int, ctx: dds.DdsContext, procs: list[Proc]
) -> None:
    procs.append(Proc("run", "listener", "--backend", "dds"))
    assert wait(lambda: ("listener", "/") in ctx.node_names_and_namespaces(), 10)
    t0 = time.monotonic()
    procs[0].stop()  # SIGINT: the node and participant are deleted, peers are told
    assert wait(lambda: ("listener", "/") not in ctx.node_names_and_namespaces(), 2)
    assert time.monotonic() - t0 < 2.0


def test_client_service_ids_as_rmw_cyclonedds_prints_them() -> None:
    csid = bytes([0x01, 0x10, 0xAB, 0x00] + [0x0F] * 8 + [0, 0, 0, 3])
    assert dds.csid_to_string(csid) == " 1.10.ab.0." + ".".join(["f"] * 8) + ".0.0.0.3"
    assert dds.parse_user_data(b"serviceid= 1.2;typehash=RIHS01_ab;") == {
        "serviceid": " 1.2",
        "typehash": "RIHS01_ab",
    }


def test_service_endpoints_carry_ids_and_type_hashes(ctx: dds.DdsContext) -> None:
    """Request reader and reply writer share a serviceid; the client's pair a clientid."""
    from cyclonedds.builtin import (
        BuiltinDataReader,
        BuiltinTopicDcpsPublication,
        BuiltinTopicDcpsSubscription,
    )
    from cyclonedds.domain import DomainParticipant

    server = Node("ids", context=ctx)
    client_node = Node("ids_client", context=ctx, start_parameter_services=False)
    cli = client_node.create_client(GetParameters, "/ids/get_parameters")
    assert cli.wait_for_service(5)
    bare = DomainParticipant(ctx.domain_id)
    pubs = BuiltinDataReader(bare, BuiltinTopicDcpsPublication)
    subs = BuiltinDataReader(bare, BuiltinTopicDcpsSubscription)
    found: dict[tuple[str, str], dict[str, str]] = {}

    def poll() -> bool:
        for kind, reader in (("w", pubs), ("r", subs)):
            for s in reader.take(N=200):
                if s.sample_info.valid_data and "/ids/get_parameters" in s.topic_name:
                    found[(kind, s.topic_name)] = dds.endpoint_user_data(s)
        return len(found) == 4

    assert wait(poll, 5), found
    rq, rr = "rq/ids/get_parametersRequest", "rr/ids/get_parametersReply"
    srv_r, srv_w = found[("r", rq)], found[("w", rr)]
    cli_w, cli_r = found[("w", rq)], found[("r", rr)]
    assert srv_r["serviceid"] == srv_w["serviceid"]
    assert cli_w["clientid"] == cli_r["clientid"] != srv_r["serviceid"]
    assert srv_r["typehash"] == fg_msgs_py.type_hash("rcl_interfaces/srv/GetParameters_Request")
    assert srv_w["typehash"] == fg_msgs_py.type_hash("rcl_interfaces/srv/GetParameters_Response")
    # the ids start with this participant's GUID prefix
    prefix = dds.csid_to_string(ctx.gid[:12] + bytes(4)).rsplit(".", 4)[0]
    assert srv_r["serviceid"].startswith(prefix)
    assert server is not None
    dds._delete_entity(bare)


def test_discovered_qos_round_trips(ctx: dds.DdsContext) -> None:
    """endpoints_info reports each offered policy as set (a recorder subscribes from it)."""
    from fg_nodes.runtime.qos import HistoryPolicy, LivelinessPolicy, qos_profile_latched

    node = Node("qos_pub", context=ctx)
    profiles = {
        "/lockstep": qos_profile_lockstep,
        "/latched": qos_profile_latched,
        "/all": QoSProfile(history=HistoryPolicy.KEEP_ALL),
        "/timed": QoSProfile(
            depth=3,
            reliability=ReliabilityPolicy.BEST_EFFORT,
            deadline_ns=10**9,
            lifespan_ns=2 * 10**9,
            liveliness=LivelinessPolicy.MANUAL_BY_TOPIC,
            liveliness_lease_duration_ns=5 * 10**9,
        ),
    }
    for topic, q in profiles.items():
        node.create_publisher(String, topic, q)
    for topic, q in profiles.items():
        (info,) = ctx.endpoints_info(topic, publishers=True)
        got = info.qos_profile
        assert (got.reliability, got.durability, got.history) == (
            q.reliability,
            q.durability,
            q.history,
        ), topic
        if q.history == HistoryPolicy.KEEP_LAST:
            assert got.depth == q.depth, topic
        assert (got.deadline_ns, got.lifespan_ns) == (q.deadline_ns, q.lifespan_ns), topic
        assert (got.liveliness, got.liveliness_lease_duration_ns) == (
            q.liveliness,
            q.liveliness_lease_duration_ns,
        ), topic


@pytest.mark.slow
def test_alignment_graph_on_dds_records_what_inproc_records(
    domain: int, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The six boards in one dds context: 300 ticks, every lock-step topic bit-identical."""
    from collections import defaultdict

    from fg_nodes.bag import BagReader
    from fg_nodes.experiment import run_alignment
    from fg_nodes.runtime import context as ctxmod

    def topics(bag: Path) -> dict[str, list[tuple[int, bytes]]]:
        out: dict[str, list[tuple[int, bytes]]] = defaultdict(list)
        for m in BagReader(bag):
            out[m[0]].append((m[2], bytes(m[3])))
        return out

    ref = topics(run_alignment("nac", bag_path=tmp_path / "inproc", stop_after_s=0.3).bag_path)
    real_create = ctxmod.create_context

    def on_dds(args: Any = None, backend: str | None = None, **kw: Any) -> Any:
        return real_create(args, backend="dds", **kw)

    monkeypatch.setattr(ctxmod, "create_context", on_dds)
    got = topics(run_alignment("nac", bag_path=tmp_path / "dds", stop_after_s=0.3).bag_path)
    assert sorted(got) == sorted(ref)
    lockstep = [t for t in ref if len(ref[t]) == 301]
    assert "/joint_states" in lockstep and "/servo/motor_torques" in lockstep
    for t in ref:
        if t == "/parameter_events":  # one event carries a wall-clock stamp
            assert len(got[t]) == len(ref[t])
            continue
        assert got[t] == ref[t], t


def test_late_joiner_gets_the_whole_transient_local_history(domain: int) -> None:
    """Cyclone keeps only the durability service's history for late joiners: it must be depth."""
    c1 = create_context([], backend="dds")
    c2 = create_context([], backend="dds")
    try:
        pub = Node("early", context=c1).create_publisher(String, "/hist", qos_profile_lockstep)
        for i in range(50):
            pub.publish(String(data=str(i)))
        node = Node("late", context=c2)
        got: list[str] = []
        node.create_subscription(
            String, "/hist", lambda m: got.append(m.data), qos_profile_lockstep
        )
        assert spin_until(c2, [node], lambda: len(got) >= 50, 5), got
        assert got == [str(i) for i in range(50)]
        # keep last 1 (latched): only the newest
        one = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        pub1 = Node("early1", context=c1).create_publisher(String, "/hist1", one)
        for i in range(5):
            pub1.publish(String(data=str(i)))
        got1: list[str] = []
        node.create_subscription(String, "/hist1", lambda m: got1.append(m.data), one)
        assert spin_until(c2, [node], lambda: bool(got1), 5)
        time.sleep(0.1)
        spin_until(c2, [node], lambda: False, 0.1)
        assert got1 == ["4"]
    finally:
        c1.shutdown()
        c2.shutdown()


@pytest.mark.slow
def test_alignment_graph_in_six_processes_records_what_inproc_records(
    domain: int, ctx: dds.DdsContext, procs: list[Proc], tmp_path: Path
) -> None:
    """One process per board (as on the VME rack): the recorded lock-step data equal inproc's."""
    from collections import defaultdict

    from fg_msgs_py.diagnostic_msgs.msg import DiagnosticArray
    from fg_nodes.bag import BagReader
    from fg_nodes.boards._common import QOS_DIAGNOSTICS
    from fg_nodes.boards.recorder import through_end_reports
    from fg_nodes.experiment import run_alignment, with_overrun
    from fg_nodes.graphs import alignment

    bag = tmp_path / "dds"
    graph = alignment({"controller": "nac", "bag_path": str(bag), "max_time": "0.3"})
    node = Node("watch", context=ctx, start_parameter_services=False)
    complete: list[int] = []  # the ends (ns) the recorder reports complete
    node.create_subscription(
        DiagnosticArray,
        "/diagnostics",
        lambda msg: complete.extend(through_end_reports(msg)),
        QOS_DIAGNOSTICS,
    )
    # the plant runs on past the end (0.3 s) until the recorder has each topic through it
    specs = [with_overrun(s) if s.node_name == "plant" else s for s in graph.nodes]
    for spec in specs:
        args = ["run", spec.executable, "--backend", "dds", "--ros-args"]
        for item in spec.parameters:
            if isinstance(item, dict):
                args += [a for k, v in item.items() for a in ("-p", f"{k}:={v}")]
            else:
                args += ["--params-file", str(item)]
        procs.append(Proc(*args))
    assert spin_until(ctx, [node], lambda: bool(complete), 120), "the recorder never completed"
    # the recorder last, as fg launch stops a graph: a board that ends delivers what it
    # published, and the recorder drains what it received before it closes the bag; what
    # the boards say while they leave is stamped after the run's end_time and not recorded
    for p in procs:
        p.stop()

    def topics(path: Path) -> dict[str, list[tuple[int, bytes]]]:
        out: dict[str, list[tuple[int, bytes]]] = defaultdict(list)
        for m in BagReader(path):
            out[m[0]].append((m[2], bytes(m[3])))
        return out

    got = topics(bag)
    ref = topics(run_alignment("nac", bag_path=tmp_path / "inproc", stop_after_s=0.3).bag_path)
    assert sorted(got) == sorted(ref)
    for t in ref:
        # events, not ticks: what they say (and when) depends on the order the processes came up
        if t in ("/parameter_events", "/diagnostics"):
            continue
        if t == "/robot_description":  # latched: logged when the recorder received it
            assert [b for _, b in got[t]] == [b for _, b in ref[t]]
            continue
        assert got[t] == ref[t], t


def test_each_client_gets_only_its_own_replies(domain: int) -> None:
    """Two clients of one service: replies go to every reader, each client keeps its own."""
    c_srv = create_context([], backend="dds")
    c_cli = create_context([], backend="dds")
    try:
        server = Node("answer", context=c_srv)
        server.declare_parameter("x", 1.0)
        ex_srv = SingleThreadedExecutor(context=c_srv)
        ex_srv.add_node(server)
        stop = threading.Event()
        th = threading.Thread(
            target=lambda: [ex_srv.spin_once(0.01) for _ in iter(stop.is_set, True)]
        )
        th.start()
        try:
            a = Node("client_a", context=c_cli, start_parameter_services=False)
            b = Node("client_b", context=c_cli, start_parameter_services=False)
            ca = a.create_client(GetParameters, "/answer/get_parameters")
            cb = b.create_client(GetParameters, "/answer/get_parameters")
            assert ca.wait_for_service(5) and cb.wait_for_service(5)
            assert ca._handle.guid != cb._handle.guid
            fa = [ca.call_async(GetParameters.Request(names=["x"])) for _ in range(5)]
            fb = [cb.call_async(GetParameters.Request(names=["use_sim_time"])) for _ in range(5)]
            done = lambda: all(f.done() for f in fa + fb)  # noqa: E731
            assert spin_until(c_cli, [a, b], done, 10)
            assert all(f.result().values[0].double_value == 1.0 for f in fa)
            assert all(f.result().values[0].type == 1 for f in fb)  # bool: b's own question
            assert not ca._handle._pending and not cb._handle._pending
        finally:
            stop.set()
            th.join(5)
    finally:
        c_cli.shutdown()
        c_srv.shutdown()


def test_reply_with_a_foreign_guid_is_dropped(ctx: dds.DdsContext) -> None:
    """Sequence numbers collide across processes; the guid decides whose reply it is."""
    node = Node("guid_check", context=ctx, start_parameter_services=False)
    cli = node.create_client(GetParameters, "/nobody/get_parameters")
    handle = cli._handle
    fut = cli.call_async(GetParameters.Request(names=["x"]))
    (seq,) = handle._pending
    resp = GetParameters.Response(values=[ParameterValue(type=3, double_value=2.0)])
    foreign = fg_msgs_py.serialize_service_payload(resp, handle.guid ^ 1, seq)
    handle._on_reply(foreign, None)
    spin_until(ctx, [node], fut.done, 0.2)
    assert not fut.done()
    own = fg_msgs_py.serialize_service_payload(resp, handle.guid, seq)
    handle._on_reply(own, None)
    assert spin_until(ctx, [node], fut.done, 2)
    assert fut.result().values[0].double_value == 2.0


def test_one_topic_one_type(ctx: dds.DdsContext) -> None:
    node = Node("typed", context=ctx, start_parameter_services=False)
    node.create_publisher(String, "/typed", 10)
    with pytest.raises(TypeError, match="std_msgs/msg/String"):
        node.create_subscription(JointState, "/typed", lambda m: None, 10)


def test_interrupt_inside_a_local_delivery_reaches_the_spin(ctx: dds.DdsContext) -> None:
    """A Ctrl-C that lands while Cyclone runs a reader callback (a local delivery inside
    ``dds_write``, or a listener thread) is not lost under Cyclone's C frames: the writer
    or the executor raises it."""
    node = Node("interrupted", context=ctx)
    got: list[str] = []

    def callback(msg: String) -> None:
        got.append(msg.data)

    sub = node.create_subscription(String, "/interrupted", callback, 10)
    pub = node.create_publisher(String, "/interrupted", 10)
    assert wait(lambda: pub.get_subscription_count() == 1, 10)
    handle = sub._handle
    original = handle.r._on_payload

    def interrupted(data: bytes, info: Any) -> None:
        handle.r._on_payload = original
        raise KeyboardInterrupt  # what the SIGINT handler raises on the thread it lands on

    handle.r._on_payload = interrupted
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    with pytest.raises(KeyboardInterrupt):
        pub.publish(String(data="first"))
        ex.spin_until(lambda: False, 10.0)
    # the interrupt was raised once; the node goes on working after it
    pub.publish(String(data="second"))
    assert ex.spin_until(lambda: got == ["second"], 10.0), got
    node.destroy_node()
