"""The ``plant`` node: the simulated AdeptOne, fixture, JR3 body and iron block; owns sim time.

Wraps :class:`fg_nodes.core.plant.Plant`. Every :class:`~fg_nodes.core.plant.PlantParams`
field is a ROS parameter of the same name, units and description
(``configs/schema/plant.yaml``, generated from ``PlantParams.field_info()`` by
:func:`plant_schema_document`), plus the lock-step board parameters and ``max_ticks``.

Lock-step (docs/graph.md): self-clocked, one lag-1 input ``/servo/motor_torques``.
Tick 0 publishes the initial outputs; tick k ≥ 1 steps the plant by the servo
period T under the torques stamped t_{k−1} (zero before the servo board's first
tick) and publishes, stamped t_k: ``/clock``, ``/plant/encoders``,
``/plant/jr3_raw``, ``/plant/true_joint_states``, ``/plant/true_wrench``,
``/plant/contact_forces`` and ``/tf``; ``/robot_description`` is latched once at
start. ``max_ticks`` > 0 stops the simulation after that tick (``done`` turns true).
In ``wallclock`` timing a timer steps the plant every T / ``real_time_factor`` s of
wall time with the latest torques; stamps are still the plant's t_k.

Parameter changes while running: only the external push (``push_*``) and
``max_ticks`` may change; the push takes effect from the next tick (times are sim
times). Every other physical parameter is read-only — a new mass, stiffness or
geometry mid-run would break the state the plant integrates. ``push_hold`` < 0 means
"held forever" (``PlantParams.push_hold = inf``; ROS parameter schemas hold finite
values only).

A torque message with a non-finite value is applied as zero torque on all joints;
the node logs it and reports ERROR on ``/diagnostics``.

Node loss (docs/graph.md): a steady-clock poll of the graph every
``peer_poll_period`` s watches ``peer_nodes`` (default ``/servo_board``). Once the
servo board has left the graph its amplifiers get no command: the plant applies
zero motor torque from then on and, with nothing left to wait for, steps on a
steady-clock timer at real time (lock-step) so the arm coasts to rest under
friction and the other nodes keep seeing sim time advance; ERROR on
``/diagnostics`` names the node.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

import fg_msgs_py
from fg_msgs_py.geometry_msgs.msg import TransformStamped, WrenchStamped
from fg_msgs_py.rosgraph_msgs.msg import Clock as ClockMsg
from fg_msgs_py.sensor_msgs.msg import JointState
from fg_msgs_py.std_msgs.msg import Float64MultiArray, String
from fg_msgs_py.views import FixelForces, Jr3Raw, MotorTorques
from fg_nodes.boards._common import (
    ERROR,
    Diagnostics,
    StartGate,
    contact_state_msg,
    input_torques,
    make_lockstep,
    quat_z,
    view_msg,
    view_stamp,
    watch_board,
    wrench_msg,
)
from fg_nodes.core.plant import (
    ExternalPush,
    PlantConfigError,
    PlantParams,
)
from fg_nodes.core.plant.params import _ARRAY_LEN, _NON_NEGATIVE, _POSITIVE
from fg_nodes.loaders import build_plant
from fg_nodes.params import ParamsError, declare_params
from fg_nodes.params.plant import PlantNodeParams
from fg_nodes.runtime import Node, qos_profile_latched, qos_profile_lockstep, time_msg
from fg_nodes.runtime.entry import run_node
from fg_nodes.runtime.lockstep import TickInput

__all__ = [
    "JOINT_NAMES",
    "NODE_PARAMETERS",
    "PlantNode",
    "PlantNodeError",
    "main",
    "plant_schema_document",
    "write_plant_schema",
]

#: joint names on every JointState of the graph (joints 1, 2, 4)
JOINT_NAMES = ["j1", "j2", "j4"]

#: parameters that may change while the plant runs (everything else is read-only)
RUNTIME_PARAMETERS = frozenset(
    {"push_start", "push_rate", "push_peak", "push_hold", "push_direction", "push_point"}
)

#: the plant node's own parameters (not PlantParams fields), as schema entries
NODE_PARAMETERS: dict[str, dict[str, Any]] = {
    "tick_period": {
        "type": "double",
        "default": 0.001,
        "units": "s",
        "description": "lock-step base tick; must equal servo_period",
        "min": 1.0e-6,
        "read_only": True,
    },
    "period_ticks": {
        "type": "integer",
        "default": 1,
        "units": "1",
        "description": "base ticks per plant tick (the plant defines the base tick: 1)",
        "min": 1,
        "max": 1,
        "read_only": True,
    },
    "timing": {
        "type": "string",
        "default": "lockstep",
        "units": "",
        "description": "lockstep: step when the torques of the previous tick are in; "
        "wallclock: step on a wall timer with the latest torques",
        "choices": ["lockstep", "wallclock"],
        "read_only": True,
    },
    "real_time_factor": {
        "type": "double",
        "default": 1.0,
        "units": "1",
        "description": "sim seconds per wall second (wallclock timing only)",
        "min": 1.0e-3,
        "max": 1.0e3,
        "read_only": True,
    },
    "max_ticks": {
        "type": "integer",
        "default": 0,
        "units": "ticks",
        "description": "stop after this tick; 0 = run until shut down",
        "min": 0,
    },
    "stall_timeout": {
        "type": "double",
        "default": 5.0,
        "units": "s",
        "description": "wall time without a tick before a stall is reported on /diagnostics",
        "min": 0.01,
        "read_only": True,
    },
    "peer_nodes": {
        "type": "string_array",
        "default": ["/servo_board"],
        "units": "",
        "description": "node whose motor torques drive the plant; once it leaves the graph the "
        "plant applies zero torque and keeps integrating at real time (empty: no watch)",
        "read_only": True,
    },
    "start_after": {
        "type": "string_array",
        "default": [],
        "units": "",
        "description": "full names of nodes (a recorder) whose subscriptions to every topic the "
        "plant publishes (but /rosout and /parameter_events) hold its first tick; a launch that "
        "records its run names its recorder (empty: start at once)",
        "read_only": True,
    },
    "peer_poll_period": {
        "type": "double",
        "default": 0.25,
        "units": "s",
        "description": "wall-time period of the graph poll that detects a lost peer node",
        "min": 0.01,
        "max": 10.0,
        "read_only": True,
    },
}


class PlantNodeError(ValueError):
    """The plant node cannot start with its parameters (names the parameter)."""


def _field_type(name: str, default: Any) -> str:
    if isinstance(default, tuple):
        return "double_array"
    if isinstance(default, bool):  # pragma: no cover - PlantParams has no bools
        return "bool"
    if isinstance(default, int):
        return "integer"
    if isinstance(default, str):
        return "string"
    return "double"


def _ros_default(name: str, value: Any) -> Any:
    """PlantParams value -> ROS parameter value (push_hold inf -> -1)."""
    if name == "push_hold" and math.isinf(value):
        return -1.0
    return list(value) if isinstance(value, tuple) else value


def plant_schema_document() -> dict[str, dict[str, dict[str, Any]]]:
    """The plant's parameter schema as a mapping (what ``configs/schema/plant.yaml`` holds).

    One entry per ``PlantParams`` field (type, default, units, description from
    ``field_info()``, lower bound 0 for the physical quantities that must not be
    negative, array length, read-only unless in :data:`RUNTIME_PARAMETERS`), then
    :data:`NODE_PARAMETERS`.
    """
    info = PlantParams.field_info()
    defaults = PlantParams()
    entries: dict[str, dict[str, Any]] = {}
    for f in dataclasses.fields(PlantParams):
        units, description = info[f.name]
        value = getattr(defaults, f.name)
        entry: dict[str, Any] = {
            "type": _field_type(f.name, value),
            "default": _ros_default(f.name, value),
            "units": units,
            "description": description,
        }
        if f.name == "push_hold":
            entry["description"] = description + "; < 0 = held forever"
        elif f.name in _POSITIVE or f.name in _NON_NEGATIVE:
            entry["min"] = 0.0
        if f.name == "substeps":
            entry["min"] = 1
        if f.name in _ARRAY_LEN:
            entry["length"] = _ARRAY_LEN[f.name]
        entry["read_only"] = f.name not in RUNTIME_PARAMETERS
        entries[f.name] = entry
    entries.update({k: dict(v) for k, v in NODE_PARAMETERS.items()})
    return {"plant": entries}


def write_plant_schema(path: str | Path) -> None:
    """Write :func:`plant_schema_document` as YAML to ``path``."""
    header = (
        "# Parameter schema of the plant node, generated from PlantParams.field_info()\n"
        "# by fg_nodes.boards.plant.write_plant_schema; do not edit by hand.\n"
    )
    text = yaml.safe_dump(
        plant_schema_document(),
        sort_keys=False,
        allow_unicode=True,
        width=100,
        default_flow_style=None,
    )
    Path(path).write_text(header + text, encoding="utf-8")


class PlantNode(Node):
    """The ``plant`` board: steps the simulated plant once per tick (T = servo_period s).

    Attributes for tests and tools: ``plant`` (the core :class:`Plant`), ``sync``
    (its LockStep), ``done`` (max_ticks reached), ``diagnostics``.
    """

    def __init__(self, **kwargs: Any) -> None:
        """Declare the parameters, build the plant (raising PlantNodeError on bad ones)."""
        super().__init__("plant", **kwargs)
        try:
            self._current = declare_params(self, PlantNodeParams, apply=self._apply_params)
            params = self._current().physical()
            self.plant = build_plant(params)
        except (ParamsError, PlantConfigError) as exc:
            raise PlantNodeError(str(exc)) from exc
        values = self._current().values()
        self._dt = params.servo_period
        self._period_ns = int(round(params.servo_period * 1e9))
        self._max_ticks = self._current().max_ticks
        self.done = False
        self._torques = (0.0, 0.0, 0.0)

        q = qos_profile_lockstep
        self._pub_clock = self.create_publisher(ClockMsg, "/clock", q)
        self._pub_enc = self.create_publisher(JointState, "/plant/encoders", q)
        self._pub_jr3 = self.create_publisher(Float64MultiArray, "/plant/jr3_raw", q)
        self._pub_true = self.create_publisher(JointState, "/plant/true_joint_states", q)
        self._pub_wrench = self.create_publisher(WrenchStamped, "/plant/true_wrench", q)
        self._pub_contact = self.create_publisher(Float64MultiArray, "/plant/contact_forces", q)
        self._pub_slot = (
            self.create_publisher(Float64MultiArray, "/plant/slot_state", q)
            if params.environment == "slot"
            else None
        )
        tf_type = fg_msgs_py.find_type("tf2_msgs/msg/TFMessage")
        self._pub_tf = None if tf_type is None else self.create_publisher(tf_type, "/tf", q)
        if self._pub_tf is None:
            self.get_logger().warning(
                "tf2_msgs is not installed beside this rclpy: /tf is not published"
            )
        self._pub_desc = self.create_publisher(String, "/robot_description", qos_profile_latched)
        self._pub_desc.publish(String(data=self.plant.arm.urdf_xml))
        self.diagnostics = Diagnostics(self)
        self._mt_stamp = view_stamp(MotorTorques)
        self.sync = make_lockstep(
            self,
            {**values, "tick_period": params.servo_period},
            [
                TickInput(
                    "torques",
                    "/servo/motor_torques",
                    Float64MultiArray,
                    lag=1,
                    stamp=self._mt_stamp,
                )
            ],
            self._tick,
            autostart=False,
        )
        self.peer_fault = ""
        self.watchdog, self.peers = watch_board(
            self,
            self.sync,
            self.diagnostics,
            values,
            lambda: (
                self.start_gate.waiting_for()
                or f"/servo/motor_torques of tick {self.sync.next_tick - 1}"
            ),
            self._on_peer_lost,
        )
        self.start_gate = StartGate(self, self.sync, values["start_after"])

    def _on_peer_lost(self, peer: str) -> None:
        """The torque source left the graph: zero torque, and stop waiting for it."""
        if not self.peer_fault:
            self.peer_fault = f"node {peer} left the graph; zero motor torque"
        self.sync.release("torques", free_run=True)

    # ------------------------------------------------------------ parameters
    # (the schema refuses each bad value; physical constants are read-only while running)
    @property
    def params(self) -> PlantNodeParams:
        """The parameters in force (every set is validated and applied whole)."""
        return self._current()

    def _apply_params(self, p: PlantNodeParams, names: frozenset[str]) -> None:
        self._max_ticks = p.max_ticks
        self.plant.set_external_push(ExternalPush.from_params(p.physical()))

    # ------------------------------------------------------------------ tick
    def _tick(self, k: int, t_ns: int, inputs: Mapping[str, Any]) -> None:
        t_ns = k * self._period_ns
        if k > 0:
            self.plant.step(
                self._dt,
                input_torques(
                    self, self.diagnostics, inputs["torques"], "/servo/motor_torques", t_ns
                ),
            )
        if self.peer_fault:
            self.diagnostics.report(ERROR, self.peer_fault, t_ns)
        self._publish(t_ns)
        if self._max_ticks and k >= self._max_ticks:
            self.sync.stop()
            self.watchdog.timer.cancel()  # finished, not stalled
            self.peers.cancel()
            self.done = True

    def _publish(self, t_ns: int) -> None:
        plant = self.plant
        stamp = time_msg(t_ns)
        gt = plant.ground_truth()
        self._pub_clock.publish(ClockMsg(clock=stamp))

        enc = JointState(name=JOINT_NAMES, position=plant.encoder_angles().tolist())
        enc.header.stamp = stamp
        self._pub_enc.publish(enc)

        raw = [float(x) for x in plant.jr3_raw()]
        self._pub_jr3.publish(view_msg(Jr3Raw, t_ns, raw))

        true = JointState(
            name=JOINT_NAMES,
            position=gt.q.tolist(),
            velocity=gt.qdot.tolist(),
            effort=gt.motor_torque.tolist(),
        )
        true.header.stamp = stamp
        self._pub_true.publish(true)

        fx, fy, mz = gt.wrench_base
        self._pub_wrench.publish(wrench_msg(stamp, "base_link", (fx, fy, 0.0, 0.0, 0.0, mz)))

        self._pub_contact.publish(view_msg(FixelForces, t_ns, gt.contact_normal_forces.tolist()))
        if self._pub_slot is not None:
            state, points = plant.slot_state()
            self._pub_slot.publish(contact_state_msg(t_ns, state, 1.0, points))

        poses = (
            ("jr3", gt.sensor_pose),
            ("fixture", gt.fixture_pose),
            ("block", plant.params.block_pose),
        )
        if self._pub_tf is None:
            return
        transforms = []
        for child, (x, y, th) in poses:
            tf = TransformStamped()
            tf.header.stamp = stamp
            tf.header.frame_id = "base_link"
            tf.child_frame_id = child
            tf.transform.translation.x = float(x)
            tf.transform.translation.y = float(y)
            qx, qy, qz, qw = quat_z(float(th))
            r = tf.transform.rotation
            r.x, r.y, r.z, r.w = qx, qy, qz, qw
            transforms.append(tf)
        self._pub_tf.publish(self._pub_tf.msg_type(transforms=transforms))


def main(args: list[str] | None = None) -> int:
    """Run the plant node (``ros2 run fg_nodes plant``)."""
    return run_node(PlantNode, args)
