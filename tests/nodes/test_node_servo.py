"""The servo board on inproc with a fake encoder source and a fake sequencer."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from fg_msgs_py.diagnostic_msgs.msg import DiagnosticArray
from fg_msgs_py.sensor_msgs.msg import JointState
from fg_msgs_py.std_msgs.msg import Float64MultiArray
from fg_msgs_py.views import MotorTorques, ServoCommand, ServoMode
from fg_nodes.boards._common import view_msg
from fg_nodes.boards.servo_board import ServoBoard, ServoBoardError
from fg_nodes.runtime import Parameter, ParameterError, qos_profile_lockstep, stamp_ns, time_msg
from fg_nodes.runtime.context import create_context
from fg_nodes.runtime.executors import SingleThreadedExecutor
from fg_nodes.runtime.node import Node
from fg_nodes.runtime.schema import SchemaError, board_schema

T_NS = 1_000_000
SCHEMA = board_schema("servo_board").defaults()
KP = np.array(SCHEMA["pd_kp"])
KD = np.array(SCHEMA["pd_kd"])
GV = np.array([126.0, 126.0, 6.0])  # the velocity-loop gain the commands below carry
LIMIT = np.array(SCHEMA["torque_limit"])
Q0 = [-0.35, 1.75, -1.4]
ZERO = (0.0, 0.0, 0.0)


def command(
    mode: ServoMode, q_des: Any = ZERO, qd_des: Any = ZERO, tau_ff: Any = ZERO, kv: Any = GV
) -> tuple:
    """(modes, q_des, qd_des, tau_ff, kv) with the same mode on every joint."""
    return ((mode,) * 3, tuple(q_des), tuple(qd_des), tuple(tau_ff), tuple(float(x) for x in kv))


class Rig:
    """A servo board fed by hand: encoders of t_k and the command of t_{k−1}."""

    def __init__(self, *params: str) -> None:
        self.ctx = create_context([], shuffle_seed=3)
        args = ["--ros-args"]
        for p in params:
            args += ["-p", p]
        self.board = ServoBoard(context=self.ctx, cli_args=args)
        self.src = Node("fake_plant", context=self.ctx)
        self.enc_pub = self.src.create_publisher(
            JointState, "/plant/encoders", qos_profile_lockstep
        )
        self.cmd_pub = self.src.create_publisher(
            Float64MultiArray, "/sequencer/command", qos_profile_lockstep
        )
        self.torques: list[MotorTorques] = []
        self.states: list[JointState] = []
        self.diag: list[Any] = []
        self.src.create_subscription(
            Float64MultiArray,
            "/servo/motor_torques",
            lambda m: self.torques.append(MotorTorques.from_msg(m)),
            qos_profile_lockstep,
        )
        self.src.create_subscription(
            JointState, "/joint_states", self.states.append, qos_profile_lockstep
        )
        self.src.create_subscription(DiagnosticArray, "/diagnostics", self.diag.append, 10)
        self.ex = SingleThreadedExecutor(context=self.ctx)
        self.ex.add_node(self.board)
        self.ex.add_node(self.src)
        self.k = 0

    def encoders(self, q: Any, t_ns: int) -> None:
        msg = JointState(name=["j1", "j2", "j4"], position=[float(x) for x in q])
        msg.header.stamp = time_msg(t_ns)
        self.enc_pub.publish(msg)

    def send(self, cmd: tuple, t_ns: int) -> None:
        modes, q_des, qd_des, tau_ff, *kv = cmd
        self.cmd_pub.publish(
            ServoCommand(t_ns, modes, q_des, qd_des, tau_ff, *[tuple(k) for k in kv]).to_msg()
        )

    def tick(self, q: Any, cmd: tuple | None = None) -> np.ndarray:
        """Run one tick with encoder angles ``q`` and ``cmd`` as the command of t_{k−1}."""
        if self.k > 0 and cmd is not None:
            self.send(cmd, (self.k - 1) * T_NS)
        self.encoders(q, self.k * T_NS)
        self.ex.spin_until_idle()
        assert len(self.torques) == self.k + 1, "the board did not fire"
        out = self.torques[-1]
        assert out.stamp_ns == self.k * T_NS
        self.k += 1
        return np.array(out.tau)

    def levels(self) -> list[tuple[int, str]]:
        return [(int(s.level), s.message) for d in self.diag for s in d.status]

    def close(self) -> None:
        self.ctx.shutdown()


def test_initial_hold_is_pd_on_the_first_reading() -> None:
    rig = Rig()
    assert rig.tick(Q0).tolist() == [0.0, 0.0, 0.0]
    q = np.array(Q0) + np.array([0.001, -0.002, 0.01])
    # without a sequencer the board keeps holding the first reading
    rig2 = Rig("command_input:=false")
    rig2.tick(Q0)
    tau = rig2.tick(q)
    omega = np.array(rig2.states[-1].velocity)
    expected = KP * (np.array(Q0) - q) - KD * omega
    assert np.allclose(tau, expected, rtol=1e-12, atol=1e-12)
    assert np.all(np.sign(tau) == -np.sign(q - np.array(Q0)))
    rig.close()
    rig2.close()


def test_initial_mode_off_commands_zero() -> None:
    rig = Rig("command_input:=false", "initial_mode:=zero")
    rig.tick(Q0)
    assert rig.tick(np.array(Q0) + 0.01).tolist() == [0.0, 0.0, 0.0]
    rig.close()


def test_off_and_torque_modes() -> None:
    rig = Rig()
    rig.tick(Q0)
    assert rig.tick(Q0, command(ServoMode.OFF, tau_ff=(5.0, 5.0, 1.0))).tolist() == [0, 0, 0]
    tau = rig.tick(Q0, command(ServoMode.TORQUE, tau_ff=(5.0, -3.0, 0.5)))
    assert tau.tolist() == [5.0, -3.0, 0.5]
    rig.close()


def test_torque_limit_clips_every_mode_and_is_reported() -> None:
    rig = Rig("torque_limit:=[10.0, 5.0, 1.0]")
    rig.tick(Q0)
    tau = rig.tick(Q0, command(ServoMode.TORQUE, tau_ff=(50.0, -50.0, 0.5)))
    assert tau.tolist() == [10.0, -5.0, 0.5]
    warn = rig.levels()[-1]
    assert warn[0] == 1 and "j1 j2" in warn[1] and "j4" not in warn[1]
    tau = rig.tick(Q0, command(ServoMode.PD, q_des=np.array(Q0) + 1.0))
    assert tau.tolist() == [10.0, 5.0, 1.0]
    tau = rig.tick(Q0, command(ServoMode.VELOCITY, qd_des=(-100.0, -100.0, -100.0)))
    assert tau.tolist() == [-10.0, -5.0, -1.0]
    rig.close()


def test_pd_and_velocity_laws_on_a_resting_reading() -> None:
    rig = Rig()
    rig.tick(Q0)
    for _ in range(2):
        rig.tick(Q0, command(ServoMode.OFF))
    assert list(rig.states[-1].velocity) == [0.0, 0.0, 0.0]
    dq = np.array([0.001, -0.002, 0.01])
    tau = rig.tick(Q0, command(ServoMode.PD, q_des=np.array(Q0) + dq, tau_ff=(1.0, 0.0, 0.0)))
    assert np.allclose(tau, KP * dq + [1.0, 0.0, 0.0], rtol=1e-12)
    qd = np.array([0.01, 0.02, -0.5])
    tau = rig.tick(Q0, command(ServoMode.VELOCITY, qd_des=qd, tau_ff=(0.0, 0.5, 0.0)))
    # the observer saw the PD torque of the last tick act on a reading that did not move
    omega = np.array(rig.states[-1].velocity)
    assert np.all(omega != 0.0)
    assert np.allclose(tau, GV * (qd - omega) + [0.0, 0.5, 0.0], rtol=1e-12)
    # mixed modes: one loop per joint
    modes = (ServoMode.TORQUE, ServoMode.OFF, ServoMode.VELOCITY)
    tau = rig.tick(Q0, (modes, ZERO, (0.0, 0.0, 1.0), (2.0, 2.0, 0.0), tuple(GV)))
    omega = np.array(rig.states[-1].velocity)
    assert np.allclose(tau, [2.0, 0.0, GV[2] * (1.0 - omega[2])], rtol=1e-12)
    state = rig.states[-1]
    assert list(state.name) == ["j1", "j2", "j4"]
    assert list(state.position) == Q0 and list(state.effort) == tau.tolist()
    rig.close()


def test_pid_integrates_only_while_in_pid() -> None:
    rig = Rig(
        "pid_ki:=[1000.0, 1000.0, 10.0]", "pid_kp:=[0.0, 0.0, 0.0]", "pid_kd:=[0.0, 0.0, 0.0]"
    )
    rig.tick(Q0)
    q_des = np.array(Q0) + 0.01
    taus = [rig.tick(Q0, command(ServoMode.PID, q_des=q_des)) for _ in range(5)]
    steps = np.diff(np.array(taus), axis=0)
    assert np.allclose(steps, np.array([1000.0, 1000.0, 10.0]) * 0.01 * 0.001)
    rig.tick(Q0, command(ServoMode.OFF))
    again = rig.tick(Q0, command(ServoMode.PID, q_des=q_des))
    assert np.allclose(again, taus[0])  # the integral restarted empty
    rig.close()


@pytest.mark.parametrize("bad", ["encoder", "command", "mode"])
def test_bad_input_gives_zero_torque_and_an_error(bad: str) -> None:
    rig = Rig()
    rig.tick(Q0)
    cmd = command(ServoMode.TORQUE, tau_ff=(1.0, 1.0, 0.5))
    assert rig.tick(Q0, cmd).tolist() == [1.0, 1.0, 0.5]
    if bad == "encoder":
        tau = rig.tick([math.nan, Q0[1], Q0[2]], cmd)
    elif bad == "command":
        tau = rig.tick(Q0, command(ServoMode.TORQUE, tau_ff=(1.0, math.inf, 0.5)))
    else:  # an unknown mode code on joint 2
        rig.cmd_pub.publish(view_msg(ServoCommand, (rig.k - 1) * T_NS, [1, 9, 1, *[0.0] * 12]))
        tau = rig.tick(Q0)
    assert tau.tolist() == [0.0, 0.0, 0.0]
    assert list(rig.states[-1].effort) == [0.0, 0.0, 0.0]
    level, msg = rig.levels()[-1]
    expected = {
        "encoder": "non-finite encoder",
        "command": "non-finite /sequencer/command",
        "mode": "malformed /sequencer/command",
    }[bad]
    assert level == 2 and expected in msg, msg
    assert rig.tick(Q0, cmd).tolist() == [1.0, 1.0, 0.5]
    assert rig.levels()[-1][0] == 0
    rig.close()


def test_observer_velocity_of_a_ramp() -> None:
    rig = Rig()
    rig.tick(Q0)
    w = np.array([0.2, -0.1, 1.0])
    off = command(ServoMode.OFF)
    for k in range(1, 200):
        rig.tick(np.array(Q0) + w * k * 1e-3, off)
    assert np.allclose(rig.states[-1].velocity, w, rtol=1e-3)
    rig.close()


def test_velocity_gain_comes_with_each_command() -> None:
    rig = Rig()
    rig.tick(Q0)
    tau = rig.tick(Q0, command(ServoMode.VELOCITY, qd_des=(1.0, 1.0, 1.0), kv=(10.0, 20.0, 0.1)))
    assert np.allclose(tau, [10.0, 20.0, 0.1])
    tau = rig.tick(Q0, command(ServoMode.VELOCITY, qd_des=(1.0, 1.0, 1.0), kv=(1.0, 2.0, 3.0)))
    omega = np.array(rig.states[-1].velocity)
    assert np.allclose(tau, [1.0, 2.0, 3.0] * (1.0 - omega), rtol=1e-12)
    # the board has no gain of its own to set
    assert not rig.board.has_parameter("velocity_gain")
    tau = rig.tick(Q0, command(ServoMode.VELOCITY, qd_des=(1.0, 1.0, 1.0), kv=(1.0, -2.0, 3.0)))
    assert tau.tolist() == [0.0, 0.0, 0.0]
    assert "negative velocity-loop gain" in rig.levels()[-1][1]
    res = rig.board.set_parameters_atomically([Parameter("tick_period", value=0.002)])
    assert not res.successful and "read-only" in res.reason
    rig.close()


@pytest.mark.parametrize(
    ("override", "name"),
    [
        ("torque_limit:=[0.0, 1.0, 1.0]", "torque_limit"),
        ("observer_bandwidth:=[100.0, .nan, 100.0]", "observer_bandwidth"),
        ("pd_kp:=[1.0, 2.0]", "pd_kp"),
        ("initial_mode:=float", "initial_mode"),
        ("timing:=sometimes", "timing"),
    ],
)
def test_startup_rejects_bad_parameters(override: str, name: str) -> None:
    ctx = create_context([])
    with pytest.raises((ServoBoardError, SchemaError, ParameterError)) as info:
        ServoBoard(context=ctx, cli_args=["--ros-args", "-p", override])
    assert name in str(info.value)
    ctx.shutdown()


def test_watchdog_reports_a_missing_command() -> None:
    rig = Rig("stall_timeout:=0.05")
    rig.tick(Q0)
    rig.encoders(Q0, T_NS)  # tick 1 also needs the command of tick 0, which never comes
    assert rig.ex.spin_until(lambda: rig.board.watchdog.stalled, timeout_sec=2.0)
    rig.ex.spin_until_idle()
    level, msg = rig.levels()[-1]
    assert level == 2 and "stalled" in msg and "/sequencer/command" in msg
    rig.send(command(ServoMode.OFF), 0)
    rig.ex.spin_until_idle()
    assert len(rig.torques) == 2
    assert rig.ex.spin_until(lambda: not rig.board.watchdog.stalled, timeout_sec=2.0)
    rig.close()


def test_wallclock_stale_command_times_out() -> None:
    rig = Rig("timing:=wallclock", "real_time_factor:=20.0", "command_timeout_ticks:=10")
    rig.send(command(ServoMode.TORQUE, tau_ff=(1.0, 1.0, 0.5)), 5 * T_NS)
    rig.encoders(Q0, 10 * T_NS)
    assert rig.ex.spin_until(lambda: len(rig.torques) >= 2, timeout_sec=2.0)
    assert list(rig.torques[-1].tau) == [1.0, 1.0, 0.5]
    assert rig.torques[-1].stamp_ns == 10 * T_NS  # stamped with the plant's time
    rig.encoders(Q0, 16 * T_NS)  # the command is now 11 ticks old
    n = len(rig.torques)
    assert rig.ex.spin_until(lambda: len(rig.torques) >= n + 2, timeout_sec=2.0)
    assert list(rig.torques[-1].tau) == [0.0, 0.0, 0.0]
    level, msg = rig.levels()[-1]
    assert level == 2 and "11 ticks old" in msg
    assert stamp_ns(rig.states[-1].header.stamp) == 16 * T_NS
    rig.close()


def test_start_up_wait_is_logged_not_reported_then_a_stall_is() -> None:
    """Waiting for the first tick is start-up (not on /diagnostics); a later wait is a stall."""
    rig = Rig("stall_timeout:=0.05", "command_input:=false")
    rig.ex.spin_until(lambda: False, timeout_sec=0.3)  # no plant yet: > 4 watchdog periods
    assert not rig.board.watchdog.stalled
    assert not any("stalled" in m for _, m in rig.levels())
    rig.tick(Q0)
    assert rig.ex.spin_until(
        lambda: any(level == 2 and "stalled" in m for level, m in rig.levels()), timeout_sec=5.0
    )
    rig.close()
