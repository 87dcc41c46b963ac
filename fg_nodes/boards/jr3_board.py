"""VME board 2: the JR3 board — raw channels to a decoupled, tared, filtered wrench.

Inputs (lock-step, lag 0): ``/plant/jr3_raw`` (``Jr3Raw`` view, A/D counts) and
``/joint_states`` (q in rad, for the sensor pose). Outputs, stamped t_k:

* ``/jr3/wrench_sensor`` (``geometry_msgs/WrenchStamped``, frame ``jr3``): the
  decoupled, tared and filtered wrench in sensor axes (N, N·m);
* ``/jr3/wrench`` (frame ``base_link``): the same in base axes with the moments
  about the fixture origin, so f_e = (force.x, force.y, torque.z) pairs with
  ``ArmModel.jacobian`` and the plant's ``GroundTruth.wrench_base``;
* ``/diagnostics``: saturation (raw channel beyond full scale or at the A/D
  limit), non-finite input, tare progress, and a producer (``peer_nodes``: the
  plant, the servo board) that left the graph (docs/graph.md, Node loss).

Tare: with ``tare_on_start`` the first ``tare_samples`` ticks are averaged into
the bias (the arm at rest); during that window the published wrench uses the
running mean of the samples so far. Service ``~/calibrate`` (std_srvs/Trigger)
starts a new tare over the next ``tare_samples`` ticks; it replies at once
(the tare completes later, the reply says when) and the previous bias stays in
use until the new one is complete. All numerics are in ``fg_nodes.core.jr3``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from fg_msgs_py.geometry_msgs.msg import WrenchStamped
from fg_msgs_py.sensor_msgs.msg import JointState
from fg_msgs_py.std_msgs.msg import Float64MultiArray
from fg_msgs_py.std_srvs.srv import Trigger
from fg_msgs_py.views import Jr3Raw, ViewError
from fg_nodes.boards._common import (
    ERROR,
    OK,
    WARN,
    Diagnostics,
    PeerWatch,
    make_lockstep,
    view_stamp,
)
from fg_nodes.core.jr3 import CHANNELS, Jr3Error, Jr3Processor, wrench_sensor_to_base
from fg_nodes.core.kinematics import ArmModel
from fg_nodes.params import ParamsError, declare_params
from fg_nodes.params.jr3_board import PROCESSOR_PARAMETERS, Jr3BoardParams
from fg_nodes.runtime import Node, qos_profile_lockstep, time_msg
from fg_nodes.runtime.entry import run_node
from fg_nodes.runtime.lockstep import TickInput

__all__ = ["Jr3Board", "main"]

class Jr3Board(Node):
    """The JR3 board node (``jr3_board``); see the module docstring for topics and units."""

    def __init__(self, **kwargs: Any) -> None:
        """Declare the schema parameters, build the processor, subscribe and start ticking."""
        super().__init__("jr3_board", **kwargs)
        try:
            self._build()
        except Exception:
            self.destroy_node()  # a node that cannot start leaves nothing in the graph
            raise

    def _build(self) -> None:
        """Declare the parameters, validate them, create the entities and start ticking."""
        try:
            self._current = declare_params(self, Jr3BoardParams, apply=self._apply_params)
        except ParamsError as exc:
            raise Jr3Error(str(exc)) from exc
        p = self._current()
        values = p.values()
        self.processor = Jr3Processor(p.processor_params())
        self._dt = p.period
        self.arm = ArmModel.from_urdf()
        #: raw samples of the tare in progress (None: no tare running)
        self._tare_buf: list[np.ndarray] | None = [] if p.tare_on_start else None
        self._initial_tare = self._tare_buf is not None
        self.tares_completed = 0
        self.last_saturated: tuple[bool, ...] = (False,) * 6
        self._pub_sensor = self.create_publisher(
            WrenchStamped, "/jr3/wrench_sensor", qos_profile_lockstep
        )
        self._pub_base = self.create_publisher(WrenchStamped, "/jr3/wrench", qos_profile_lockstep)
        self.diagnostics = Diagnostics(self, "jr3")
        self.create_service(Trigger, "~/calibrate", self._on_calibrate)
        self.sync = make_lockstep(
            self,
            values,
            [
                TickInput(
                    "raw", "/plant/jr3_raw", Float64MultiArray, lag=0, stamp=view_stamp(Jr3Raw)
                ),
                TickInput("joints", "/joint_states", JointState, lag=0),
            ],
            self._tick,
        )
        # a lost producer (plant, servo board) is reported; the board has no actuator
        self.peers = PeerWatch.for_board(self, values, self.diagnostics, self.sync)

    # ------------------------------------------------------------------ parameters
    @property
    def params(self) -> Jr3BoardParams:
        """The parameters in force (every set is validated and applied whole)."""
        return self._current()

    def _apply_params(self, p: Jr3BoardParams, names: frozenset[str]) -> None:
        """An accepted set: a new processor (the bias kept) if its settings changed."""
        if names & PROCESSOR_PARAMETERS:
            bias = self.processor.bias.copy()
            self.processor = Jr3Processor(p.processor_params())
            self.processor.bias = bias

    # ------------------------------------------------------------------ service
    def _on_calibrate(self, request: Any, response: Any) -> Any:
        """Start a tare over the next ``tare_samples`` ticks; reply before it completes."""
        n = self.processor.params.tare_samples
        if self._tare_buf is not None:
            response.success = False
            response.message = (
                f"a tare is already in progress ({len(self._tare_buf)} of {n} samples)"
            )
            return response
        self._tare_buf = []
        self._initial_tare = False
        response.success = True
        response.message = (
            f"tare started at tick {self.sync.next_tick}: averaging the next {n} samples;"
            " it completes after them, the previous bias is used until then"
        )
        return response

    @property
    def taring(self) -> bool:
        """True while a tare window is being collected."""
        return self._tare_buf is not None

    # ------------------------------------------------------------------ tick
    def _joint_q(self, msg: Any) -> np.ndarray | None:
        if msg is None or len(msg.position) < 3:
            return None
        q = np.asarray(msg.position[:3], dtype=np.float64)
        return q if np.all(np.isfinite(q)) else None

    def _tick(self, k: int, t_ns: int, inputs: Mapping[str, Any]) -> None:
        raw_msg = inputs["raw"]
        if raw_msg is None:
            self.diagnostics.report(WARN, "no raw JR3 sample yet", t_ns)
            return
        try:
            raw = np.asarray(Jr3Raw.from_msg(raw_msg).channels, dtype=np.float64)
        except ViewError as exc:
            self.diagnostics.report(ERROR, f"malformed /plant/jr3_raw: {exc}", t_ns)
            return
        if not np.all(np.isfinite(raw)):
            self.diagnostics.report(ERROR, "non-finite raw JR3 channel", t_ns)
            return
        q = self._joint_q(inputs["joints"])
        if q is None:
            self.diagnostics.report(ERROR, "missing or non-finite /joint_states position", t_ns)
            return
        self._update_tare(raw, t_ns)
        reading = self.processor.step(self._dt, raw)
        at_adc = np.abs(raw) >= self.params.adc_limit
        sat = tuple(bool(a or b) for a, b in zip(reading.saturated, at_adc, strict=True))
        self.last_saturated = sat
        if any(at_adc):
            names = [c for c, s in zip(CHANNELS, at_adc, strict=True) if s]
            self.diagnostics.report(ERROR, f"A/D saturated on {', '.join(names)}", t_ns)
        elif any(sat):
            names = [c for c, s in zip(CHANNELS, sat, strict=True) if s]
            self.diagnostics.report(WARN, f"beyond full scale on {', '.join(names)}", t_ns)
        elif self.taring:
            self.diagnostics.report(OK, "taring", t_ns)
        else:
            self.diagnostics.report(OK, "ok", t_ns)
        w_s = reading.wrench
        jr3 = self.arm.frame_placement(q, "jr3")
        fixture = self.arm.frame_placement(q, "fixture")
        yaw = float(self.arm.sensor_pose(q)[2])
        w_b = wrench_sensor_to_base(
            w_s, yaw, np.asarray(jr3.translation), np.asarray(fixture.translation)
        )
        self._pub_sensor.publish(_wrench_msg(w_s, t_ns, "jr3"))
        self._pub_base.publish(_wrench_msg(w_b, t_ns, "base_link"))

    def _update_tare(self, raw: np.ndarray, t_ns: int) -> None:
        buf = self._tare_buf
        if buf is None:
            return
        buf.append(raw.copy())
        n = self.processor.params.tare_samples
        done = len(buf) >= n
        if not (done or self._initial_tare):
            return
        try:
            self.processor.tare(np.asarray(buf))
        except Jr3Error as exc:
            self._tare_buf = None
            self.diagnostics.report(ERROR, f"tare failed: {exc}", t_ns)
            return
        if done:
            self._tare_buf = None
            self._initial_tare = False
            self.tares_completed += 1
            self.get_logger().info(f"tare complete over {n} samples at t = {t_ns / 1e9:.3f} s")
        else:
            # provisional bias while the start-up window fills: keep the filters running
            self.processor.filters.reset(None)


def _wrench_msg(w: np.ndarray, t_ns: int, frame: str) -> WrenchStamped:
    """A WrenchStamped (N, N·m) stamped ``t_ns`` in ``frame``."""
    msg = WrenchStamped()
    msg.header.stamp = time_msg(int(t_ns))
    msg.header.frame_id = frame
    msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z = (float(x) for x in w[:3])
    msg.wrench.torque.x, msg.wrench.torque.y, msg.wrench.torque.z = (float(x) for x in w[3:])
    return msg


def main(args: list[str] | None = None) -> int:
    """Run the JR3 board node."""
    return run_node(Jr3Board, args)
