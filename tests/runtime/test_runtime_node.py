"""Node semantics on inproc: parameters the rclpy way, QoS delivery, services, timers, names."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from fg_msgs_py.rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    ParameterEvent,
    SetParametersResult,
)
from fg_msgs_py.rosgraph_msgs.msg import Clock as ClockMsg
from fg_msgs_py.std_msgs.msg import String
from fg_msgs_py.std_srvs.srv import SetBool
from fg_nodes.runtime import (
    DurabilityPolicy,
    InvalidParameterTypeException,
    InvalidParameterValueException,
    Parameter,
    ParameterAlreadyDeclaredException,
    ParameterNotDeclaredException,
    QoSProfile,
    ReliabilityPolicy,
    time_msg,
)
from fg_nodes.runtime.context import Context, create_context
from fg_nodes.runtime.executors import SingleThreadedExecutor
from fg_nodes.runtime.names import InvalidNameError
from fg_nodes.runtime.node import Node


@pytest.fixture
def ctx() -> Iterator[Context]:
    c = create_context([])
    yield c
    c.shutdown()


def spin(ctx: Context) -> int:
    ex = SingleThreadedExecutor(context=ctx)
    for n in ctx.nodes:
        ex.add_node(n)
    return ex.spin_until_idle()


def test_parameter_types_are_static(ctx: Context) -> None:
    n = Node("n", context=ctx)
    n.declare_parameter("gain", 1.0)
    n.declare_parameter("count", 3)
    n.declare_parameter("flag", False)
    n.declare_parameter("names", ["a"])
    assert n.set_parameters([Parameter("gain", value=2.5)])[0].successful
    bad = [
        Parameter("gain", value=2),  # int into double
        Parameter("count", value=2.0),  # double into int
        Parameter("flag", value=1),  # int into bool
        Parameter("names", value=[1.0]),
    ]
    for p in bad:
        r = n.set_parameters([p])[0]
        assert not r.successful
        assert "Wrong parameter type" in r.reason and p.name in r.reason
    assert n.get_parameter("gain").value == 2.5
    assert n.get_parameter("count").value == 3
    with pytest.raises(ParameterAlreadyDeclaredException):
        n.declare_parameter("gain", 1.0)
    with pytest.raises(ParameterNotDeclaredException):
        n.get_parameter("nope")
    assert not n.set_parameters([Parameter("nope", value=1.0)])[0].successful


def test_overrides_and_their_types(ctx: Context) -> None:
    n = Node("seq", context=ctx, cli_args=["--ros-args", "-p", "b_des:=40.0", "-p", "n:=2"])
    assert n.declare_parameter("b_des", 33.0).value == 40.0
    assert n.declare_parameter("n", 1).value == 2
    m = Node("seq2", context=ctx, cli_args=["--ros-args", "-p", "b_des:=40"])
    with pytest.raises(InvalidParameterTypeException, match="b_des"):
        m.declare_parameter("b_des", 33.0)


def test_ranges_read_only_and_callbacks(ctx: Context) -> None:
    n = Node("n", context=ctx)
    n.declare_parameter(
        "b_des",
        33.0,
        ParameterDescriptor(
            floating_point_range=[FloatingPointRange(from_value=0.0, to_value=100.0)]
        ),
    )
    n.declare_parameter(
        "stages",
        2,
        ParameterDescriptor(integer_range=[IntegerRange(from_value=0, to_value=6, step=1)]),
    )
    n.declare_parameter("model", "adeptone", ParameterDescriptor(read_only=True))
    assert not n.set_parameters([Parameter("b_des", value=120.0)])[0].successful
    assert not n.set_parameters([Parameter("stages", value=7)])[0].successful
    r = n.set_parameters([Parameter("model", value="x")])[0]
    assert not r.successful and "read-only" in r.reason

    def no_odd(params: list[Parameter]) -> SetParametersResult:
        for p in params:
            if p.name == "stages" and p.value % 2:
                return SetParametersResult(successful=False, reason="stages must be even")
        return SetParametersResult(successful=True)

    n.add_on_set_parameters_callback(no_odd)
    r = n.set_parameters([Parameter("stages", value=3)])[0]
    assert (r.successful, r.reason) == (False, "stages must be even")
    assert n.get_parameter("stages").value == 2
    # atomically: one bad value rejects all
    r = n.set_parameters_atomically([Parameter("b_des", value=50.0), Parameter("stages", value=5)])
    assert not r.successful
    assert n.get_parameter("b_des").value == 33.0
    with pytest.raises(InvalidParameterValueException):
        n.declare_parameter(
            "x",
            5.0,
            ParameterDescriptor(
                floating_point_range=[FloatingPointRange(from_value=0.0, to_value=1.0)]
            ),
        )


def test_parameter_events_are_published(ctx: Context) -> None:
    n = Node("n", context=ctx)
    watcher = Node("watcher", context=ctx)
    events: list[ParameterEvent] = []
    watcher.create_subscription(ParameterEvent, "/parameter_events", events.append, 100)
    n.declare_parameter("gain", 1.0)
    n.set_parameters([Parameter("gain", value=3.0)])
    spin(ctx)
    mine = [e for e in events if e.node == "/n"]
    assert [p.name for p in mine[-2].new_parameters] == ["gain"]
    assert mine[-1].changed_parameters[0].value.double_value == 3.0


def test_keep_last_drops_oldest_and_transient_local_replays(ctx: Context) -> None:
    a = Node("a", context=ctx)
    got: list[str] = []
    a.create_subscription(String, "t", lambda m: got.append(m.data), 3)
    pub = a.create_publisher(String, "t", 10)
    for i in range(6):
        pub.publish(String(data=str(i)))
    spin(ctx)
    assert got == ["3", "4", "5"]

    latched = QoSProfile(depth=2, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    lp = a.create_publisher(String, "/robot_description", latched)
    for i in range(3):
        lp.publish(String(data=f"urdf{i}"))
    late: list[str] = []
    b = Node("b", context=ctx)
    b.create_subscription(String, "/robot_description", lambda m: late.append(m.data), latched)
    volatile_late: list[str] = []
    b.create_subscription(String, "/robot_description", lambda m: volatile_late.append(m.data), 10)
    spin(ctx)
    assert late == ["urdf1", "urdf2"]
    assert volatile_late == []


def test_incompatible_qos_does_not_match(ctx: Context) -> None:
    a = Node("a", context=ctx)
    got: list[str] = []
    a.create_subscription(String, "t", lambda m: got.append(m.data), QoSProfile(depth=5))
    pub = a.create_publisher(
        String, "t", QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT)
    )
    assert pub.get_subscription_count() == 0
    pub.publish(String(data="x"))
    spin(ctx)
    assert got == []
    with pytest.raises(TypeError, match="expects"):
        pub.publish("not a message")  # type: ignore[arg-type]


def test_names_namespaces_and_remaps(ctx: Context) -> None:
    n = Node(
        "servo_board",
        context=ctx,
        cli_args=["--ros-args", "-r", "__ns:=/robot_a", "-r", "torques:=/plant/motor_torques"],
    )
    assert n.get_fully_qualified_name() == "/robot_a/servo_board"
    assert n.create_publisher(String, "joint_states", 1).topic_name == "/robot_a/joint_states"
    assert n.create_publisher(String, "~/status", 1).topic_name == "/robot_a/servo_board/status"
    assert n.create_publisher(String, "torques", 1).topic_name == "/plant/motor_torques"
    with pytest.raises(InvalidNameError):
        n.create_publisher(String, "bad name", 1)
    with pytest.raises(InvalidNameError):
        Node("9lives", context=ctx)


def test_services_round_trip(ctx: Context) -> None:
    server = Node("server", context=ctx)
    state = {"on": False}

    def handle(req: SetBool.Request, resp: SetBool.Response) -> SetBool.Response:
        state["on"] = req.data
        resp.success = True
        resp.message = f"set to {req.data}"
        return resp

    server.create_service(SetBool, "~/enable", handle)
    client_node = Node("client", context=ctx)
    cli = client_node.create_client(SetBool, "/server/enable")
    assert cli.wait_for_service(1.0)
    fut = cli.call_async(SetBool.Request(data=True))
    spin(ctx)
    assert fut.done() and fut.result().message == "set to True" and state["on"]
    missing = client_node.create_client(SetBool, "/nobody/enable")
    assert not missing.wait_for_service(0.05)


def test_sim_time_follows_clock(ctx: Context) -> None:
    n = Node("n", context=ctx, cli_args=["--ros-args", "-p", "use_sim_time:=true"])
    fired: list[int] = []
    n.create_timer(0.01, lambda: fired.append(n.get_clock().now().nanoseconds))
    clock_pub = Node("plant", context=ctx).create_publisher(ClockMsg, "/clock", 10)
    assert n.get_clock().now().nanoseconds == 0
    for k in range(1, 51):
        clock_pub.publish(ClockMsg(clock=time_msg(k * 1_000_000)))
        spin(ctx)
    assert n.get_clock().now().nanoseconds == 50_000_000
    assert fired == [10_000_000 * i for i in range(1, 6)]
    n.set_parameters([Parameter("use_sim_time", value=False)])
    assert n.get_clock().now().nanoseconds > 10**18  # wall time again


def test_qos_profiles_in_bag_metadata_form() -> None:
    """The recorder writes a publisher's QoS as rosbag2 does (matches the Jazzy fixture's entry)."""
    from pathlib import Path

    import yaml

    fixture = Path(__file__).resolve().parents[1] / "fixtures" / "jazzy_sample" / "metadata.yaml"
    meta = yaml.safe_load(fixture.read_text())["rosbag2_bagfile_information"]
    offered = meta["topics_with_message_count"][0]["topic_metadata"]["offered_qos_profiles"][0]
    assert QoSProfile().to_bag_dict() == offered
    latched = QoSProfile(
        depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL, deadline_ns=5_000_000
    )
    d = latched.to_bag_dict()
    assert d["durability"] == "transient_local" and d["depth"] == 1
    assert d["deadline"] == {"sec": 0, "nsec": 5_000_000}


def test_endpoint_info_reports_qos(ctx: Context) -> None:
    a = Node("a", context=ctx, cli_args=["--ros-args", "-r", "__ns:=/robot"])
    latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    a.create_publisher(String, "/robot_description", latched)
    a.create_subscription(String, "/robot_description", lambda m: None, latched)
    (info,) = a.get_publishers_info_by_topic("/robot_description")
    assert (info.node_name, info.node_namespace, info.topic_type) == (
        "a",
        "/robot",
        "std_msgs/msg/String",
    )
    assert info.qos_profile == latched
    assert len(a.get_subscriptions_info_by_topic("/robot_description")) == 1
    assert a.get_publishers_info_by_topic("/nothing") == []


def test_bag_qos_dict_accepts_an_rclpy_style_profile() -> None:
    """Under rclpy the recorder gets rclpy QoSProfiles: durations as Duration, 0 = default."""
    from types import SimpleNamespace

    from fg_nodes.runtime.qos import bag_qos_dict

    def dur(ns: int) -> SimpleNamespace:
        return SimpleNamespace(nanoseconds=ns)

    rclpy_like = SimpleNamespace(
        history=1,
        depth=1,
        reliability=1,
        durability=1,
        deadline=dur(0),
        lifespan=dur(0),
        liveliness=1,
        liveliness_lease_duration=dur(0),
        avoid_ros_namespace_conventions=False,
    )
    ours = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    assert bag_qos_dict(rclpy_like) == bag_qos_dict(ours) == ours.to_bag_dict()
    rclpy_like.deadline = dur(5_000_000)
    assert bag_qos_dict(rclpy_like)["deadline"] == {"sec": 0, "nsec": 5_000_000}


def test_empty_arrays_take_the_declared_array_type(ctx: Context) -> None:
    n = Node("rec", context=ctx, cli_args=["--ros-args", "-p", "exclude:=[]", "-p", "gains:=[1.0]"])
    desc = ParameterDescriptor(type=int(Parameter.Type.STRING_ARRAY))
    assert n.declare_parameter("topics", [], desc).type_ == Parameter.Type.STRING_ARRAY
    p = n.declare_parameter("exclude", ["/a"])
    assert (p.type_, p.value) == (Parameter.Type.STRING_ARRAY, [])
    n.declare_parameter("gains", [0.0])
    assert n.set_parameters([Parameter("topics", value=["/x"])])[0].successful
    r = n.set_parameters([Parameter("topics", value=[])])[0]
    assert r.successful and n.get_parameter("topics").value == []
    assert n.get_parameter("topics").type_ == Parameter.Type.STRING_ARRAY
    assert not n.set_parameters([Parameter("topics", value=[1.0])])[0].successful
    assert n.get_parameter("gains").value == [1.0]


def test_a_parameter_given_by_name_but_never_declared_is_named(tmp_path: Path) -> None:
    """A typo in a node's own section or ``-p`` is warned about; a ``/**`` section is not."""
    from fg_nodes.runtime.context import create_context
    from fg_nodes.runtime.node import Node

    f = tmp_path / "p.yaml"
    f.write_text(
        "/**:\n  ros__parameters:\n    shared_elsewhere: 1\n"
        "probe:\n  ros__parameters:\n    gian: 2.0\n    gain: 1.0\n"
    )
    ctx = create_context([])
    args = ["--ros-args", "--params-file", str(f), "-p", "x:=1"]
    node = Node("probe", context=ctx, cli_args=args)
    node.declare_parameter("gain", 0.5)
    warnings = node.undeclared_overrides()
    assert len(warnings) == 2, warnings
    gian = [w for w in warnings if "'gian'" in w]
    assert gian and "did you mean gain" in gian[0] and "p.yaml [probe]" in gian[0]
    assert any("'x' (-p)" in w for w in warnings)
    ctx.shutdown()


def test_log_lines_go_to_rosout_unless_disabled() -> None:
    """Every node publishes its log lines on /rosout (rcl_interfaces/Log), as rcl does."""
    import fg_msgs_py
    from fg_nodes.runtime.qos import qos_profile_rosout

    ctx = create_context([])
    try:
        talker = Node("talker_a", context=ctx)
        quiet = Node("quiet_b", context=ctx, cli_args=["--ros-args", "--disable-rosout-logs"])
        got: list[Any] = []
        quiet.create_subscription(
            fg_msgs_py.get_type("rcl_interfaces/msg/Log"), "/rosout", got.append, qos_profile_rosout
        )
        talker.get_logger().warning("disk nearly full")
        quiet.get_logger().error("not published")
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(talker)
        ex.add_node(quiet)
        ex.spin_until_idle()
        assert [(m.name, m.msg, int(m.level)) for m in got] == [
            ("talker_a", "disk nearly full", 30)
        ]
    finally:
        ctx.shutdown()


def test_every_node_describes_the_types_it_uses(ctx: Context) -> None:
    """``~/get_type_description`` as a Jazzy node serves it: by type hash, for the node's
    own publishers, subscriptions, services and clients; read-only switch parameter."""
    from fg_msgs_py.sensor_msgs.msg import JointState
    from fg_msgs_py.type_description_interfaces.srv import GetTypeDescription
    from fg_nodes.runtime import type_description_service as tds

    node = Node("described", context=ctx)
    node.create_subscription(JointState, "/joint_states", lambda _m: None, 10)
    asker = Node("asker", context=ctx)
    cli = asker.create_client(GetTypeDescription, "/described/get_type_description")
    assert cli.wait_for_service(1.0)

    def ask(name: str, type_hash: str, sources: bool = True) -> Any:
        fut = cli.call_async(
            GetTypeDescription.Request(
                type_name=name, type_hash=type_hash, include_type_sources=sources
            )
        )
        spin(ctx)
        assert fut.done()
        return fut.result()

    r = ask("sensor_msgs/msg/JointState", JointState.__type_hash__)
    assert r.successful, r.failure_reason
    assert r.type_description.type_description.type_name == "sensor_msgs/msg/JointState"
    assert [t.type_name for t in r.type_description.referenced_type_descriptions] == [
        "builtin_interfaces/msg/Time",
        "std_msgs/msg/Header",
    ]
    assert r.type_sources[0].type_name == "sensor_msgs/msg/JointState"
    assert r.type_sources[0].raw_file_contents.startswith("std_msgs/Header header\n")
    assert ask("sensor_msgs/msg/JointState", JointState.__type_hash__, False).type_sources == []
    # a service type the node serves (its parameter services)
    from fg_msgs_py.rcl_interfaces.srv import GetParameters

    assert ask("rcl_interfaces/srv/GetParameters", GetParameters.__type_hash__).successful
    # a type the node does not use, and a name that does not go with the hash
    r = ask("std_msgs/msg/String", String.__type_hash__)
    assert (r.successful, r.failure_reason) == (False, tds.NOT_IN_USE)
    r = ask("std_msgs/msg/String", JointState.__type_hash__)
    assert (r.successful, r.failure_reason) == (False, tds.NAME_MISMATCH)
    # the switch: declared read-only, true by default; false means no service
    assert node.get_parameter(tds.PARAMETER).value is True
    assert node.describe_parameter(tds.PARAMETER).read_only
    result = node.set_parameters([Parameter(tds.PARAMETER, value=False)])[0]
    assert not result.successful
    quiet = Node(
        "quiet", context=ctx, cli_args=["--ros-args", "-p", f"{tds.PARAMETER}:=false"]
    )
    assert not quiet.get_parameter(tds.PARAMETER).value
    probe = asker.create_client(GetTypeDescription, "/quiet/get_type_description")
    assert not probe.wait_for_service(0.05)
