"""The plant node on inproc, driven by a test node that publishes motor torques."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any, ClassVar

import numpy as np
import pytest
import yaml

from fg_msgs_py.diagnostic_msgs.msg import DiagnosticArray
from fg_msgs_py.geometry_msgs.msg import WrenchStamped
from fg_msgs_py.rosgraph_msgs.msg import Clock as ClockMsg
from fg_msgs_py.sensor_msgs.msg import JointState
from fg_msgs_py.std_msgs.msg import Float64MultiArray, String
from fg_msgs_py.tf2_msgs.msg import TFMessage
from fg_msgs_py.views import FixelForces, Jr3Raw, MotorTorques
from fg_nodes.boards.plant import PlantNode, PlantNodeError, plant_schema_document
from fg_nodes.core.plant import PlantParams
from fg_nodes.loaders import build_plant, load_plant_params
from fg_nodes.params.plant import plant_params_from_ros
from fg_nodes.paths import config_path
from fg_nodes.runtime import (
    Parameter,
    ParameterError,
    qos_profile_latched,
    qos_profile_lockstep,
    stamp_ns,
)
from fg_nodes.runtime.context import Context, create_context
from fg_nodes.runtime.executors import SingleThreadedExecutor
from fg_nodes.runtime.lockstep import LockStep, TickInput
from fg_nodes.runtime.node import Node
from fg_nodes.runtime.schema import SchemaError, board_schema

TorqueFn = Callable[[int], tuple[float, float, float]]
T_NS = 1_000_000


class TorqueSource(Node):
    """Publishes ``torques(k)`` (N·m) stamped t_k once the plant's encoders of t_k are in."""

    def __init__(self, torques: TorqueFn, **kwargs: Any) -> None:
        super().__init__("torque_source", **kwargs)
        self.torques = torques
        self.pub = self.create_publisher(
            Float64MultiArray, "/servo/motor_torques", qos_profile_lockstep
        )
        self.sync = LockStep(
            self,
            base_period_ns=T_NS,
            inputs=[TickInput("enc", "/plant/encoders", JointState)],
            on_tick=self.tick,
        )

    def tick(self, k: int, t_ns: int, inputs: Mapping[str, Any]) -> None:
        self.pub.publish(MotorTorques(t_ns, self.torques(k)).to_msg())


class Probe(Node):
    """Records every message of the plant's outputs."""

    TOPICS: ClassVar[dict[str, type]] = {
        "/clock": ClockMsg,
        "/plant/encoders": JointState,
        "/plant/jr3_raw": Float64MultiArray,
        "/plant/true_joint_states": JointState,
        "/plant/true_wrench": WrenchStamped,
        "/plant/contact_forces": Float64MultiArray,
        "/tf": TFMessage,
    }

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("probe", **kwargs)
        self.got: dict[str, list[Any]] = {t: [] for t in self.TOPICS}
        self.diag: list[Any] = []
        for topic, cls in self.TOPICS.items():
            self.create_subscription(cls, topic, self.got[topic].append, qos_profile_lockstep)
        self.create_subscription(DiagnosticArray, "/diagnostics", self.diag.append, 10)


def run_plant(
    torques: TorqueFn,
    ticks: int,
    params: list[str] | None = None,
    *,
    seed: int | None = None,
) -> tuple[PlantNode, Probe, Context]:
    """Plant + torque source + probe for ``ticks`` ticks; returns the nodes and the context."""
    ctx = create_context([], shuffle_seed=seed)
    args = ["--ros-args", "-p", f"max_ticks:={ticks}"]
    for p in params or []:
        args += ["-p", p]
    probe = Probe(context=ctx)
    plant = PlantNode(context=ctx, cli_args=args)
    src = TorqueSource(torques, context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    for n in (probe, plant, src):
        ex.add_node(n)
    ex.spin_until_idle()
    return plant, probe, ctx


def zero(k: int) -> tuple[float, float, float]:
    return (0.0, 0.0, 0.0)


def test_zero_torque_stays_at_rest_without_creep() -> None:
    plant, probe, ctx = run_plant(zero, 500)
    assert plant.done
    enc = [tuple(m.position) for m in probe.got["/plant/encoders"]]
    assert len(enc) == 501 and len(set(enc)) == 1
    q0 = probe.got["/plant/true_joint_states"][0].position
    last = probe.got["/plant/true_joint_states"][-1]
    assert list(last.position) == list(q0)
    assert max(abs(v) for v in last.velocity) < 1e-12  # rounding only
    ctx.shutdown()


@pytest.mark.parametrize(
    ("joint", "torque"), [(0, 8.0), (0, -8.0), (1, 5.0), (1, -5.0), (2, 1.5), (2, -1.5)]
)
def test_constant_torque_moves_that_joint_its_way(joint: int, torque: float) -> None:
    tau = [0.0, 0.0, 0.0]
    tau[joint] = torque

    def fn(k: int) -> tuple[float, float, float]:
        return (tau[0], tau[1], tau[2])

    _, probe, ctx = run_plant(fn, 150)
    q0 = np.array(probe.got["/plant/true_joint_states"][0].position)
    q1 = np.array(probe.got["/plant/true_joint_states"][-1].position)
    dq = q1 - q0
    assert math.copysign(1.0, dq[joint]) == math.copysign(1.0, torque)
    assert abs(dq[joint]) > 1e-3
    assert abs(dq[joint]) == max(abs(dq))
    # the applied torque is reported as effort
    assert probe.got["/plant/true_joint_states"][-1].effort[joint] == torque
    ctx.shutdown()


def _random_torques(seed: int) -> TorqueFn:
    rng = np.random.default_rng(seed)
    table = rng.uniform(-1.0, 1.0, size=(400, 3)) * np.array([30.0, 10.0, 1.5])

    def fn(k: int) -> tuple[float, float, float]:
        return (float(table[k, 0]), float(table[k, 1]), float(table[k, 2]))

    return fn


def test_outputs_on_the_grid_and_bit_identical_to_the_core_plant() -> None:
    fn = _random_torques(7)
    ticks = 300
    _, probe, ctx = run_plant(fn, ticks)
    for topic, msgs in probe.got.items():
        assert len(msgs) == ticks + 1, topic
    for k in range(ticks + 1):
        assert stamp_ns(probe.got["/clock"][k].clock) == k * T_NS
        for topic in ("/plant/encoders", "/plant/true_joint_states", "/plant/true_wrench"):
            assert stamp_ns(probe.got[topic][k].header.stamp) == k * T_NS
        assert Jr3Raw.from_msg(probe.got["/plant/jr3_raw"][k]).stamp_ns == k * T_NS
        assert FixelForces.from_msg(probe.got["/plant/contact_forces"][k]).stamp_ns == k * T_NS
        assert all(stamp_ns(t.header.stamp) == k * T_NS for t in probe.got["/tf"][k].transforms)

    ref = build_plant(load_plant_params())
    for k in range(ticks + 1):
        if k > 0:
            ref.step(0.001, fn(k - 1))
        gt = ref.ground_truth()
        enc = probe.got["/plant/encoders"][k]
        assert list(enc.name) == ["j1", "j2", "j4"]
        assert list(enc.position) == ref.encoder_angles().tolist()
        assert list(Jr3Raw.from_msg(probe.got["/plant/jr3_raw"][k]).channels) == [
            float(x) for x in ref.jr3_raw()
        ]
        true = probe.got["/plant/true_joint_states"][k]
        assert list(true.position) == gt.q.tolist()
        assert list(true.velocity) == gt.qdot.tolist()
        assert list(true.effort) == gt.motor_torque.tolist()
        w = probe.got["/plant/true_wrench"][k]
        assert w.header.frame_id == "base_link"
        assert [w.wrench.force.x, w.wrench.force.y, w.wrench.torque.z] == gt.wrench_base.tolist()
        forces = FixelForces.from_msg(probe.got["/plant/contact_forces"][k]).forces
        assert list(forces) == gt.contact_normal_forces.tolist()
    # the torques really moved the arm (else bit-identity would be trivial)
    assert (
        np.max(np.abs(ref.ground_truth().q - np.array(PlantParams().initial_configuration))) > 1e-3
    )
    ctx.shutdown()


def test_a_finished_run_is_not_reported_as_a_stall() -> None:
    plant, _, ctx = run_plant(zero, 5, ["stall_timeout:=0.02"])
    assert plant.done
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(plant)
    assert not ex.spin_until(lambda: plant.watchdog.stalled, timeout_sec=0.2)
    assert plant.diagnostics.history == []
    ctx.shutdown()


def test_start_after_holds_the_first_tick_until_the_recorder_subscribes(tmp_path: Any) -> None:
    """``start_after: [/recorder]``: no tick while the recorder is not up (a launch starts
    every process at once); once it subscribes to each of the plant's topics the run starts,
    and the bag holds it from tick 0."""
    from fg_nodes.bag import BagReader
    from fg_nodes.boards.recorder import Recorder

    ctx = create_context([])
    args = ["--ros-args", "-p", "max_ticks:=20", "-p", "start_after:=[/recorder]"]
    plant = PlantNode(context=ctx, cli_args=args)
    ex = SingleThreadedExecutor(context=ctx)
    for n in (plant, TorqueSource(zero, context=ctx)):
        ex.add_node(n)
    assert not ex.spin_until(lambda: plant.sync.ticks_fired > 0, timeout_sec=0.2)
    waiting = plant.watchdog._waiting_for()
    assert waiting.startswith("/recorder to subscribe to /clock, /diagnostics, /plant/")
    assert "/rosout" not in waiting and "/parameter_events" not in waiting
    rec = Recorder(context=ctx, cli_args=["--ros-args", "-p", f"bag_path:={tmp_path / 'bag'}"])
    ex.add_node(rec)
    assert ex.spin_until(lambda: plant.done, timeout_sec=30.0)
    assert plant.start_gate.waiting_for() == ""
    ctx.shutdown()
    clocks = [m.log_time_ns for m in BagReader(tmp_path / "bag") if m.topic == "/clock"]
    assert clocks == [k * T_NS for k in range(21)]


def test_tf_and_latched_robot_description() -> None:
    plant, probe, ctx = run_plant(zero, 3)
    tf = probe.got["/tf"][-1].transforms
    assert [t.child_frame_id for t in tf] == ["jr3", "fixture", "block"]
    assert all(t.header.frame_id == "base_link" for t in tf)
    gt = plant.plant.ground_truth()
    fx = tf[1].transform
    assert (fx.translation.x, fx.translation.y) == (gt.fixture_pose[0], gt.fixture_pose[1])
    assert math.isclose(2.0 * math.atan2(fx.rotation.z, fx.rotation.w), gt.fixture_pose[2])
    # a subscriber that joins late still gets the URDF once
    late = Node("late", context=ctx)
    got: list[Any] = []
    late.create_subscription(String, "/robot_description", got.append, qos_profile_latched)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(late)
    ex.spin_until_idle()
    assert len(got) == 1 and "<robot" in got[0].data
    ctx.shutdown()


def test_non_finite_torque_is_zero_with_a_diagnostic() -> None:
    def fn(k: int) -> tuple[float, float, float]:
        return (math.nan, 0.0, 0.0) if k == 5 else (0.0, 0.0, 1.5)

    _, probe, ctx = run_plant(fn, 10)
    efforts = [list(m.effort) for m in probe.got["/plant/true_joint_states"]]
    assert efforts[6] == [0.0, 0.0, 0.0]  # tick 6 applied the torques of tick 5
    assert efforts[5] == efforts[7] == [0.0, 0.0, 1.5]
    levels = [(s.level, s.message) for d in probe.diag for s in d.status if s.name == "plant"]
    assert levels[0][0] == 2 and "non-finite" in levels[0][1]
    assert levels[1][0] == 0  # cleared at the next finite message
    ctx.shutdown()


def test_push_parameter_set_while_running_pushes_at_its_time() -> None:
    ctx = create_context([])
    plant = PlantNode(context=ctx, cli_args=["--ros-args", "-p", "max_ticks:=200"])
    res = plant.set_parameters_atomically(
        [
            Parameter("push_start", value=0.1),
            Parameter("push_peak", value=4.0),
            Parameter("push_rate", value=400.0),
            Parameter("push_direction", value=[0.0, 1.0]),
        ]
    )
    assert res.successful, res.reason
    forces: list[float] = []
    src = TorqueSource(zero, context=ctx)
    tap = Node("tap", context=ctx)
    tap.create_subscription(
        JointState,
        "/plant/encoders",
        lambda m: forces.append(plant.plant.ground_truth().external_force[1]),
        qos_profile_lockstep,
    )
    ex = SingleThreadedExecutor(context=ctx)
    for n in (plant, src, tap):
        ex.add_node(n)
    ex.spin_until_idle()
    assert plant.done
    assert max(forces[:100]) == 0.0
    assert math.isclose(max(forces), 4.0)
    ctx.shutdown()


@pytest.mark.parametrize(
    ("override", "name"),
    [
        ("drive_stiffness:=[-1.0, 6000.0, 60.0]", "drive_stiffness"),
        ("contact_stiffness:=0.0", "contact_stiffness"),
        ("jr3_stiffness_force:=.inf", "jr3_stiffness_force"),
        ("friction_static:=[1.0, 3.0, 0.8]", "friction_static"),
        ("substeps:=2", "substeps"),
        ("tick_period:=0.002", "tick_period"),
        ("initial_configuration:=[0.0, 1.0]", "initial_configuration"),
    ],
)
def test_startup_rejects_bad_parameters_naming_them(override: str, name: str) -> None:
    ctx = create_context([])
    with pytest.raises((PlantNodeError, SchemaError, ParameterError)) as info:
        PlantNode(context=ctx, cli_args=["--ros-args", "-p", override])
    assert name in str(info.value)
    ctx.shutdown()


def test_block_over_the_start_pose_is_rejected_with_the_overlap() -> None:
    gt = build_plant().ground_truth()
    x, y, th = gt.fixture_pose
    ctx = create_context([])
    with pytest.raises(PlantNodeError, match=r"block_pose.*overlaps"):
        PlantNode(context=ctx, cli_args=["--ros-args", "-p", f"block_pose:=[{x}, {y}, {th}]"])
    ctx.shutdown()


@pytest.mark.parametrize(
    ("name", "value", "reason"),
    [
        ("drive_stiffness", [1.0, 2.0, 3.0], "read-only"),
        ("contact_stiffness", 1.0e5, "read-only"),
        ("push_peak", -1.0, "push_peak"),
        ("push_rate", math.nan, "push_rate"),
        ("push_direction", [0.0, 0.0], "push_direction"),
        ("push_point", [0.0], "push_point"),
        ("max_ticks", -3, "max_ticks"),
    ],
)
def test_set_rejects_with_the_reason(name: str, value: Any, reason: str) -> None:
    ctx = create_context([])
    plant = PlantNode(context=ctx, cli_args=["--ros-args", "-p", "max_ticks:=1"])
    before = plant.get_parameter(name).value
    res = plant.set_parameters_atomically([Parameter(name, value=value)])
    assert not res.successful
    assert reason in res.reason
    assert plant.get_parameter(name).value == before
    ctx.shutdown()


def test_watchdog_reports_a_stall_without_a_servo_board() -> None:
    ctx = create_context([])
    plant = PlantNode(context=ctx, cli_args=["--ros-args", "-p", "stall_timeout:=0.05"])
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(plant)
    assert ex.spin_until(lambda: plant.watchdog.stalled, timeout_sec=2.0)
    level, msg = plant.diagnostics.history[-1]
    assert level == 2 and "stalled" in msg and "/servo/motor_torques" in msg
    assert plant.sync.ticks_fired == 1  # tick 0 only: it still waits
    ctx.shutdown()


def test_wallclock_steps_on_a_timer_with_the_latest_torque() -> None:
    ctx = create_context([])
    plant = PlantNode(
        context=ctx,
        cli_args=[
            "--ros-args",
            "-p",
            "timing:=wallclock",
            "-p",
            "real_time_factor:=20.0",
            "-p",
            "max_ticks:=30",
        ],
    )
    drv = Node("drv", context=ctx)
    pub = drv.create_publisher(Float64MultiArray, "/servo/motor_torques", qos_profile_lockstep)
    pub.publish(MotorTorques(0, (0.0, 0.0, 1.5)).to_msg())
    stamps: list[int] = []
    drv.create_subscription(
        ClockMsg, "/clock", lambda m: stamps.append(stamp_ns(m.clock)), qos_profile_lockstep
    )
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(plant)
    ex.add_node(drv)
    assert ex.spin_until(lambda: plant.done, timeout_sec=5.0)
    ex.spin_until_idle()
    assert stamps == [k * T_NS for k in range(31)]
    assert plant.plant.ground_truth().motor_torque.tolist() == [0.0, 0.0, 1.5]
    ctx.shutdown()


def test_schema_file_is_generated_from_plant_params() -> None:
    doc = yaml.safe_load(config_path("schema/plant.yaml").read_text())
    assert doc == plant_schema_document(), (
        "configs/schema/plant.yaml is stale: run fg_nodes.boards.plant.write_plant_schema"
        "(fg_nodes.paths.config_path('schema/plant.yaml'))"
    )
    schema = board_schema("plant")
    info = PlantParams.field_info()
    yaml_defaults = load_plant_params().to_ros_parameters()
    for name, (units, description) in info.items():
        spec = schema.params[name]
        assert spec.units == units, name
        assert spec.description.startswith(description), name
        if name == "push_hold":  # inf in PlantParams, "< 0 = held forever" as a parameter
            assert math.isinf(yaml_defaults[name]) and spec.default < 0
        else:
            assert spec.default == yaml_defaults[name], name
    # and the declared defaults reproduce the configured plant exactly
    assert plant_params_from_ros(schema.defaults()) == load_plant_params()
