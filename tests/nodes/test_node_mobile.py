"""The mobile field robot's boards: mobile_plant, mobile_servo_board, mobile_sequencer.

The ``ddc`` graph runs the core simulation (``fg_nodes.core.mobile.simulate``) as three
boards in lock-step and must give its numbers exactly; the servo board switches DDC while
running and goes to zero torque on a bad reading; the tip-over guard in the sequencer
stops, in the graph, a reach that tips the vehicle without it.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import fg_msgs_py
from fg_msgs_py.diagnostic_msgs.msg import DiagnosticArray
from fg_msgs_py.std_msgs.msg import Float64MultiArray
from fg_msgs_py.views import MobileSensors, MotorTorques
from fg_nodes.bag import BagReader
from fg_nodes.boards._common import view_msg
from fg_nodes.boards.mobile_plant import MobilePlantError, MobilePlantNode
from fg_nodes.boards.mobile_sequencer import MobileSequencer, MobileSequencerError
from fg_nodes.boards.mobile_servo_board import MobileServoBoard, MobileServoBoardError
from fg_nodes.core.mobile import (
    BaseOscillation,
    DDCController,
    MobileArm,
    simulate,
)
from fg_nodes.ddc import POSE, tip_error_from_bag
from fg_nodes.graphs import ddc, mobile_reach
from fg_nodes.loaders import load_mobile_params
from fg_nodes.paths import config_path
from fg_nodes.runtime import Parameter, qos_profile_lockstep
from fg_nodes.runtime.compose import run_until_idle
from fg_nodes.runtime.context import create_context
from fg_nodes.runtime.executors import SingleThreadedExecutor
from fg_nodes.runtime.node import Node
from fg_nodes.runtime.parameters import InvalidParameterValueException

T_NS = 1_000_000


def test_the_ddc_graph_runs_the_core_simulation_exactly(tmp_path: Path) -> None:
    bag = tmp_path / "ddc"
    run_until_idle(ddc({"freq": "1", "ddc": "on", "bag_path": str(bag), "max_time": "1.5"}))
    t, err = tip_error_from_bag(bag)
    arm = MobileArm()
    run = simulate(
        arm, DDCController(arm, np.array(POSE)), BaseOscillation(math.radians(2.0), 1.0), 1.5
    )
    assert len(t) == len(run.t) + 1  # the graph's bag holds tick 0 too
    assert np.array_equal(t[1:], np.round(run.t * 1e9) * 1e-9)
    assert np.array_equal(err[1:], run.tip - run.tip_d)
    assert np.abs(err[1:]).max() > 1e-5  # the ground moved the tip


class ServoRig:
    """The mobile servo board fed by hand with one sensor reading per tick."""

    def __init__(self, *params: str) -> None:
        self.ctx = create_context([], shuffle_seed=3)
        args = ["--ros-args"]
        for p in params:
            args += ["-p", p]
        self.board = MobileServoBoard(context=self.ctx, cli_args=args)
        self.src = Node("fake_mobile_plant", context=self.ctx)
        self.pub = self.src.create_publisher(
            Float64MultiArray, "/mobile/sensors", qos_profile_lockstep
        )
        self.torques: list[MotorTorques] = []
        self.diag: list[Any] = []
        self.src.create_subscription(
            Float64MultiArray,
            "/mobile/motor_torques",
            lambda m: self.torques.append(MotorTorques.from_msg(m)),
            qos_profile_lockstep,
        )
        self.src.create_subscription(DiagnosticArray, "/diagnostics", self.diag.append, 10)
        self.ex = SingleThreadedExecutor(context=self.ctx)
        self.ex.add_node(self.board)
        self.ex.add_node(self.src)
        self.k = 0

    def tick(self, values: list[float]) -> np.ndarray:
        self.pub.publish(view_msg(MobileSensors, self.k * T_NS, values))
        self.ex.spin_until_idle()
        self.k += 1
        assert len(self.torques) == self.k
        return np.array(self.torques[-1].tau)

    def close(self) -> None:
        self.ctx.shutdown()


#: a reading of the arm at its default pose with the vehicle tilted and moving
READING = [
    *POSE,  # θ
    *(0.1, -0.2, 0.05),  # ω
    *(0.3, 0.0, -0.4),  # α
    *(1e-3, -2e-3, 0.02),  # d
    *(0.01, 0.03, 0.1),  # ḋ
    *(0.2, -0.5, 1.5),  # d̈
]


def test_ddc_is_switched_off_and_on_while_running() -> None:
    rig = ServoRig()
    try:
        on = rig.tick(READING)
        rig.board.set_parameters([Parameter("ddc", value=False)])
        off = rig.tick(READING)
        rig.board.set_parameters([Parameter("ddc", value=True)])
        again = rig.tick(READING)
    finally:
        rig.close()
    arm = MobileArm()
    ctl = DDCController(arm, np.array(POSE), ddc=False)
    ctl.rest_attitude = float(arm.rest_pose(np.array(POSE))[2])
    r = np.array(READING)
    ctl.integral = np.zeros(3)
    ref_off = ctl.torque(1e-3, r[:3], r[3:6], r[6:9], r[9:12], r[12:15], r[15:])
    assert np.abs(off - on).max() > 1.0  # the vehicle's motion matters, N·m
    assert off == pytest.approx(ref_off, abs=1e-6)  # the core's law with DDC off
    assert again == pytest.approx(on, abs=1e-6)


def test_a_non_finite_reading_gives_zero_torque_and_an_error() -> None:
    rig = ServoRig()
    try:
        rig.tick(READING)
        bad = list(READING)
        bad[7] = math.nan
        tau = rig.tick(bad)
        diag = [s.message for a in rig.diag for s in a.status if s.name == "mobile_servo_board"]
        good = rig.tick(READING)
    finally:
        rig.close()
    assert list(tau) == [0.0, 0.0, 0.0]
    assert any("non-finite /mobile/sensors" in m for m in diag)
    assert np.all(np.isfinite(good)) and np.abs(good).max() > 0.0


def _start(cls: Any, *params: str) -> None:
    ctx = create_context([])
    try:
        args = ["--ros-args"]
        for p in params:
            args += ["-p", p]
        cls(context=ctx, cli_args=args)
    finally:
        ctx.shutdown()


def test_bad_parameters_are_refused_naming_them(tmp_path: Path) -> None:
    with pytest.raises(MobilePlantError, match="robot"):
        _start(MobilePlantNode, "robot:=/nowhere.yaml")
    with pytest.raises(MobilePlantError, match="substeps"):
        _start(MobilePlantNode, "base_frequency:=1000.0", "substeps:=10")
    bad = tmp_path / "robot.yaml"
    bad.write_text("robot:\n  vehicle_mass: -3.0\n")
    with pytest.raises(MobileServoBoardError, match="vehicle_mass"):
        _start(MobileServoBoard, f"robot:={bad}")
    with pytest.raises(InvalidParameterValueException, match="kp"):
        _start(MobileServoBoard, "kp:=[1.0, -1.0, 1.0]")
    with pytest.raises(MobileSequencerError, match="margin"):
        _start(MobileSequencer, "zmp_margin:=0.4")


def test_the_robot_file_is_the_core_default() -> None:
    from fg_nodes.core.mobile import MobileParams

    assert load_mobile_params(config_path("mobile/robot.yaml")) == MobileParams()
    with pytest.raises(ValueError, match="wheels"):
        from fg_nodes.core.mobile import mobile_params_from_mapping

        mobile_params_from_mapping({"wheels": 4})


def _reach(tmp_path: Path, guard: bool) -> tuple[np.ndarray, dict[str, str], np.ndarray]:
    robot = tmp_path / "heavy.yaml"
    # a light vehicle and a heavy payload: stretched out, the centre of mass is beyond
    # the front tire, and reaching there tips the vehicle over
    text = config_path("mobile/robot.yaml").read_text()
    robot.write_text(
        text.replace("vehicle_mass: 100.0", "vehicle_mass: 50.0").replace(
            "payload: 8.0", "payload: 25.0"
        )
    )
    bag = tmp_path / f"reach_{guard}"
    graph = mobile_reach(
        {"guard": str(guard).lower(), "robot": str(robot), "bag_path": str(bag), "max_time": "2.5"}
    )
    run_until_idle(graph)
    zmp, status, q = [], {}, []
    for topic, type_name, _, data in BagReader(bag).messages(
        ["/mobile/zmp", "/mobile/sequencer_status", "/mobile/joint_states"]
    ):
        m = fg_msgs_py.deserialize(data, type_name)
        if topic == "/mobile/zmp":
            zmp.append((m.pose.position.x, m.pose.position.y, m.pose.position.z))
        elif topic == "/mobile/joint_states":
            q.append(list(m.position))
        else:
            status = {kv.key: kv.value for kv in m.status[0].values}
    return np.array(zmp), status, np.array(q)


@pytest.mark.slow
def test_the_sequencers_guard_stops_a_reach_that_would_tip_the_vehicle(tmp_path: Path) -> None:
    zmp, status, q = _reach(tmp_path, guard=False)
    x, lo, hi = zmp[:, 0], zmp[:, 1], zmp[:, 2]
    assert (np.isnan(x) | (x > hi + 0.2)).any()  # unguarded, the ZMP leaves the footprint
    assert status["trips"] == "0"
    zmp, status, q = _reach(tmp_path, guard=True)
    x, lo, hi = zmp[:, 0], zmp[:, 1], zmp[:, 2]
    assert not np.isnan(x).any() and np.all((lo <= x) & (x <= hi))
    assert x.max() < hi[0] - 0.02  # nor the guard's 5 cm margin, nearly
    assert int(status["trips"]) > 0 and status["first_trip"]
    assert math.degrees(q[-1, 0]) > 45.0  # the reach stopped well short of stretched out
