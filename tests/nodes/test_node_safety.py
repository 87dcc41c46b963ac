"""Safety trips in closed loop against the plant: latched, reported, cleared only by a reset.

The servo board's velocity guard trips on a joint the plant accelerates under a constant
torque; the sequencer's force limit trips on the impact of the alignment approach and
backs the arm off the block. Each reaction is measured on the plant's ground truth.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from fg_msgs_py.diagnostic_msgs.msg import DiagnosticArray
from fg_msgs_py.std_srvs.srv import Trigger
from fg_msgs_py.views import ServoCommand, ServoMode
from fg_nodes.boards.jr3_board import Jr3Board
from fg_nodes.boards.plant import PlantNode
from fg_nodes.boards.sequencer import Sequencer
from fg_nodes.boards.servo_board import ServoBoard
from fg_nodes.runtime.context import create_context
from fg_nodes.runtime.executors import SingleThreadedExecutor
from fg_nodes.runtime.node import Node

from .test_node_servo_loop import Commander, Log

T_S = 1e-3
#: joint 4's constant push, N·m (above its 0.8 N·m breakaway)
PUSH = 1.0


def call(ex: SingleThreadedExecutor, node: Node, service: str) -> Any:
    """Call a std_srvs/Trigger service in the executor's graph and return the response."""
    cli = node.create_client(Trigger, service)
    future = cli.call_async(Trigger.Request())
    assert ex.spin_until(future.done, timeout_sec=30.0)
    node.destroy_client(cli)
    return future.result()


class Diagnostics(Node):
    """Collects (t, node, level, message, key/values) of every /diagnostics status."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("diag_log", **kwargs)
        self.items: list[tuple[float, str, int, str, dict[str, str]]] = []
        self.create_subscription(DiagnosticArray, "/diagnostics", self._on, 100)

    def _on(self, msg: Any) -> None:
        t = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        for st in msg.status:
            level = st.level[0] if isinstance(st.level, bytes) else int(st.level)
            self.items.append((t, st.name, level, st.message, {v.key: v.value for v in st.values}))

    def trips(self, name: str) -> list[dict[str, str]]:
        return [kv for _, n, _, _, kv in self.items if n == name and "trip" in kv]


def _past(plant: PlantNode, tick: int) -> Callable[[], bool]:
    return lambda: bool(plant.sync.next_tick > tick)


def test_servo_velocity_guard_trips_latches_and_resets() -> None:
    """A constant torque accelerates joint 4 past its velocity limit: from the tick the
    observer sees it, the board commands zero torque, friction stops the joint, and only
    ~/reset_safety gives the command back."""
    limit = 1.0
    push = ServoCommand(0, (ServoMode.TORQUE,) * 3, (0.0,) * 3, (0.0,) * 3, (0.0, 0.0, PUSH))
    ctx = create_context([])
    try:
        log, diag = Log(context=ctx), Diagnostics(context=ctx)
        servo = ServoBoard(
            context=ctx,
            cli_args=["--ros-args", "-p", f"velocity_limit:=[6.0, 8.0, {limit}]"],
        )
        plant = PlantNode(context=ctx, cli_args=["--ros-args", "-p", "max_ticks:=6000"])
        nodes = [log, diag, Commander(lambda k, q: push, context=ctx), servo, plant]
        ex = SingleThreadedExecutor(context=ctx)
        for n in nodes:
            ex.add_node(n)
        assert ex.spin_until(lambda: servo.guard.latch.tripped, timeout_sec=60.0)
        trip = servo.guard.latch.trip
        assert trip is not None and trip.cause == "velocity_limit" and "j4" in trip.detail
        k_trip = round(trip.t / T_S)
        # the joint really was that fast: the plant's own joint-4 motor speed at the trip
        assert abs(plant.plant.ground_truth().motor_velocity[2]) > 0.9 * limit
        assert ex.spin_until(_past(plant, k_trip + 1500), timeout_sec=60.0)
        taus = {round(t * 1e-9 / T_S): tau for t, tau in log.torques}
        assert taus[k_trip - 1][2] == PUSH  # the push ran until the trip
        assert all(taus[k] == (0.0, 0.0, 0.0) for k in taus if k >= k_trip)
        # with zero torque the joint's friction stops it: latched, it stays off
        gt = plant.plant.ground_truth()
        assert abs(gt.qdot[2]) < 1e-6
        assert servo.guard.latch.tripped
        trips = diag.trips("servo_board")
        assert trips and trips[0]["trip"] == "velocity_limit"
        assert float(trips[0]["trip_time"]) == trip.t
        # at rest the reset is granted and the command acts again
        response = call(ex, log, "/servo_board/reset_safety")
        assert response.success and "cleared velocity_limit" in response.message
        n = len(log.torques)
        assert ex.spin_until(lambda: len(log.torques) > n + 5, timeout_sec=60.0)
        assert log.torques[-1][1][2] == PUSH
    finally:
        ctx.shutdown()


def test_servo_reset_is_refused_while_the_joint_is_too_fast() -> None:
    ctx = create_context([])
    try:
        log = Log(context=ctx)
        push = ServoCommand(0, (ServoMode.TORQUE,) * 3, (0.0,) * 3, (0.0,) * 3, (0.0, 0.0, PUSH))
        servo = ServoBoard(
            context=ctx, cli_args=["--ros-args", "-p", "velocity_limit:=[6.0, 8.0, 1.0]"]
        )
        plant = PlantNode(context=ctx, cli_args=["--ros-args", "-p", "max_ticks:=4000"])
        ex = SingleThreadedExecutor(context=ctx)
        for n in (log, Commander(lambda k, q: push, context=ctx), servo, plant):
            ex.add_node(n)
        assert ex.spin_until(lambda: servo.guard.latch.tripped, timeout_sec=60.0)
        # right after the trip the joint still coasts above the limit
        response = call(ex, log, "/servo_board/reset_safety")
        assert not response.success and "still holds" in response.message
        assert servo.guard.latch.tripped
    finally:
        ctx.shutdown()


@pytest.mark.slow
def test_sequencer_force_limit_trips_backs_off_and_refuses_a_start() -> None:
    """The approach's impact exceeds a low force limit: the sequence fails, the arm backs
    off the block until no fixel touches it, a start is refused while latched, and after
    the reset the sequence starts again."""
    ctx = create_context([])
    try:
        seq = Sequencer(
            context=ctx,
            cli_args=[
                "--ros-args",
                "-p",
                "controller:=nac",
                "-p",
                "force_limit:=3.0",
                "-p",
                "back_off_distance:=0.005",
            ],
        )
        plant = PlantNode(context=ctx, cli_args=["--ros-args", "-p", "max_ticks:=6000"])
        servo = ServoBoard(context=ctx)  # the velocity-loop gain comes in each command
        diag = Diagnostics(context=ctx)
        ex = SingleThreadedExecutor(context=ctx)
        for n in (plant, servo, Jr3Board(context=ctx), seq, diag):
            ex.add_node(n)
        assert ex.spin_until(lambda: seq.core is not None and seq.core.latch.tripped, 120.0)
        assert seq.core is not None
        trip = seq.core.latch.trip
        assert trip is not None and trip.cause == "force_limit"
        assert seq.machine.outcome == "failed" and seq.machine.reason.startswith("force limit")
        k_trip = round(trip.t / T_S)
        f_trip = seq.core.f_last
        assert f_trip is not None
        pose_trip = plant.plant.ground_truth().fixture_pose.copy()
        # the arm leaves the block: no contact force within 0.3 s, and it stays off
        free_at = None
        for k in [*range(k_trip + 1, k_trip + 300), *range(k_trip + 300, k_trip + 1500, 50)]:
            assert ex.spin_until(_past(plant, k), timeout_sec=60.0)
            if free_at is None and np.all(plant.plant.ground_truth().contact_normal_forces == 0):
                free_at = k
        assert free_at is not None and (free_at - k_trip) * T_S < 0.3, free_at
        print(
            f"force limit: |f| {np.hypot(*f_trip[:2]):.2f} N at {trip.t:.3f} s, off the"
            f" block {(free_at - k_trip) * T_S * 1e3:.0f} ms later"
        )
        gt = plant.plant.ground_truth()
        assert np.all(gt.contact_normal_forces == 0.0)
        moved = gt.fixture_pose[:2] - pose_trip[:2]
        direction = f_trip[:2] / np.linalg.norm(f_trip[:2])
        assert 0.5 * 0.005 < float(moved @ direction) < 1.5 * 0.005
        assert diag.trips("sequencer")[0]["trip"] == "force_limit"
        # latched: a start is refused; the reset is granted (no force now); then it starts
        refused = call(ex, diag, "/sequencer/start")
        assert not refused.success and "reset_safety" in refused.message
        assert call(ex, diag, "/sequencer/reset_safety").success
        assert not seq.core.latch.tripped
        assert call(ex, diag, "/sequencer/start").success
        assert ex.spin_until(lambda: seq.machine.outcome == "", timeout_sec=60.0)
    finally:
        ctx.shutdown()
