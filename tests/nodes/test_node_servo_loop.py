"""Plant + servo board in closed loop on inproc, commanded by a scripted sequencer."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
import pytest

from fg_msgs_py.sensor_msgs.msg import JointState
from fg_msgs_py.std_msgs.msg import Float64MultiArray
from fg_msgs_py.views import MotorTorques, ServoCommand, ServoMode
from fg_nodes.boards.plant import PlantNode
from fg_nodes.boards.servo_board import ServoBoard
from fg_nodes.core.plant import PlantParams
from fg_nodes.runtime import qos_profile_lockstep
from fg_nodes.runtime.context import create_context
from fg_nodes.runtime.executors import SingleThreadedExecutor
from fg_nodes.runtime.lockstep import LockStep, TickInput
from fg_nodes.runtime.node import Node
from fg_nodes.runtime.schema import board_schema

T_NS = 1_000_000
Script = Callable[[int, np.ndarray], ServoCommand]
PLANT = PlantParams()
Q0 = np.array(PLANT.initial_configuration)


class Commander(Node):
    """A sequencer stand-in: at tick k reads /joint_states (lag 0), publishes script(k, q)."""

    def __init__(self, script: Script, **kwargs: Any) -> None:
        super().__init__("sequencer", **kwargs)
        self.script = script
        self.pub = self.create_publisher(
            Float64MultiArray, "/sequencer/command", qos_profile_lockstep
        )
        self.sync = LockStep(
            self,
            base_period_ns=T_NS,
            inputs=[TickInput("js", "/joint_states", JointState)],
            on_tick=self.tick,
        )

    def tick(self, k: int, t_ns: int, inputs: Mapping[str, Any]) -> None:
        cmd = self.script(k, np.array(inputs["js"].position))
        self.pub.publish(
            ServoCommand(t_ns, cmd.mode, cmd.q_des, cmd.qd_des, cmd.tau_ff, cmd.kv).to_msg()
        )


class Log(Node):
    """Records the servo board's torques and states and the plant's true states."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("log", **kwargs)
        self.torques: list[tuple[int, tuple[float, ...]]] = []
        self.states: list[JointState] = []
        self.truth: list[JointState] = []
        self.create_subscription(
            Float64MultiArray, "/servo/motor_torques", self._tau, qos_profile_lockstep
        )
        self.create_subscription(
            JointState, "/joint_states", self.states.append, qos_profile_lockstep
        )
        self.create_subscription(
            JointState, "/plant/true_joint_states", self.truth.append, qos_profile_lockstep
        )

    def _tau(self, msg: Any) -> None:
        v = MotorTorques.from_msg(msg)
        self.torques.append((v.stamp_ns, v.tau))


def run_loop(
    script: Script, ticks: int, *, seed: int | None = None, servo: list[str] | None = None
) -> tuple[Log, PlantNode]:
    """Plant, servo board, scripted sequencer and a log for ``ticks`` plant ticks."""
    ctx = create_context([], shuffle_seed=seed)
    log = Log(context=ctx)
    args = ["--ros-args"]
    for p in servo or []:
        args += ["-p", p]
    nodes: list[Node] = [
        log,
        Commander(script, context=ctx),
        ServoBoard(context=ctx, cli_args=args),
        PlantNode(context=ctx, cli_args=["--ros-args", "-p", f"max_ticks:={ticks}"]),
    ]
    ex = SingleThreadedExecutor(context=ctx)
    for n in nodes:
        ex.add_node(n)
    ex.spin_until_idle()
    plant = nodes[-1]
    assert isinstance(plant, PlantNode) and plant.done
    ctx.shutdown()
    return log, plant


def pd(q_des: np.ndarray) -> ServoCommand:
    return ServoCommand(0, (ServoMode.PD,) * 3, tuple(q_des), (0.0,) * 3, (0.0,) * 3)


def velocity(qd: np.ndarray, kv: np.ndarray) -> ServoCommand:
    return ServoCommand(
        0, (ServoMode.VELOCITY,) * 3, (0.0,) * 3, tuple(qd), (0.0,) * 3, tuple(kv.tolist())
    )


STEP = np.array([0.02, -0.03, 0.1])


def test_pd_holds_a_setpoint_against_the_plant() -> None:
    target = Q0 + STEP
    _, plant = run_loop(lambda k, q: pd(target), 1500)
    gt = plant.plant.ground_truth()
    err = np.abs(gt.motor_angle - target)
    # a PD loop stops where the error torque no longer breaks the static friction
    kp = np.array(board_schema("servo_board").defaults()["pd_kp"])
    bound = np.array(PLANT.friction_static) / kp
    assert np.all(err <= bound + 1e-5), (err, bound)
    assert np.all(err < 0.5 * np.abs(STEP))
    assert np.all(np.abs(gt.qdot) < 1e-6)  # at rest
    assert np.all(np.abs(gt.q - target) < np.abs(STEP))


def test_velocity_mode_tracks_a_speed_and_the_observer_follows() -> None:
    gains = np.array([1000.0, 500.0, 5.0])
    qd = np.array([0.1, -0.15, 0.4])
    log, _ = run_loop(lambda k, q: velocity(qd, gains), 400)
    true_v = np.array([m.velocity for m in log.truth[300:400]])
    obs_v = np.array([m.velocity for m in log.states[300:400]])
    # steady state of a P velocity loop against Coulomb and viscous motor friction
    predicted = (gains * qd - np.sign(qd) * np.array(PLANT.friction_coulomb)) / (
        gains + np.array(PLANT.friction_viscous)
    )
    mean_v = true_v.mean(axis=0)
    assert np.allclose(mean_v, predicted, rtol=1e-3), (mean_v, predicted)
    assert np.all(np.sign(mean_v) == np.sign(qd))
    # the observer's ω (from motor encoders and the commanded torque) matches the true speed
    assert np.allclose(obs_v.mean(axis=0), mean_v, rtol=2e-3)
    assert np.max(np.abs(obs_v - true_v) / np.abs(qd)) < 0.02


def _hold_then_velocity(k: int, q: np.ndarray) -> ServoCommand:
    if k < 200:
        return pd(Q0 + STEP)
    return velocity(np.array([0.1, -0.1, 0.3]), np.array([126.0, 126.0, 6.0]))


def test_closed_loop_is_identical_under_every_callback_order() -> None:
    ref, _ = run_loop(_hold_then_velocity, 400)
    assert [t for t, _ in ref.torques] == [k * T_NS for k in range(401)]
    taus = np.array([tau for _, tau in ref.torques])
    assert np.any(taus[1:200] != 0.0) and np.any(taus[200:] != taus[199])
    for seed in (1, 2, 3):
        log, _ = run_loop(_hold_then_velocity, 400, seed=seed)
        assert log.torques == ref.torques, f"seed {seed}"


@pytest.mark.parametrize("stall_timeout", ["0.01"])
def test_watchdog_does_not_change_lockstep_results(stall_timeout: str) -> None:
    ref, _ = run_loop(_hold_then_velocity, 150)
    log, _ = run_loop(_hold_then_velocity, 150, servo=[f"stall_timeout:={stall_timeout}"])
    assert log.torques == ref.torques
