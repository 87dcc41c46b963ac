"""VME board 2: the JR3 board — raw channels to a decoupled, tared, filtered wrench.

Inputs (lock-step, lag 0): ``/plant/jr3_raw`` (``Jr3Raw`` view, A/D counts) and
``/joint_states`` (q in rad, for the sensor pose). Outputs, stamped t_k:

* ``/jr3/wrench_sensor`` (``geometry_msgs/WrenchStamped``, frame ``jr3``): the
  decoupled, tared and filtered wrench in sensor axes (N, N·m);
* ``/jr3/wrench`` (frame ``base_link``): the same in base axes with the moments
  about the fixture origin, so f_e = (force.x, force.y, torque.z) pairs with
  ``ArmModel.jacobian`` and the plant's ``GroundTruth.wrench_base``;
* ``/diagnostics``: saturation (raw channel beyond full scale or at the A/D
  limit), non-finite input or a count outside the A/D's 16-bit word (refused: the last
  reading is held), tare progress, and a producer (``peer_nodes``: the
  plant, the servo board) that left the graph (docs/graph.md, Node loss).

Tare: with ``tare_on_start`` the first ``tare_samples`` ticks are averaged into
the bias (the arm at rest); during that window the published wrench uses the
running mean of the samples so far. Service ``~/calibrate`` (std_srvs/Trigger)
starts a new tare over the next ``tare_samples`` ticks; it replies at once
(the tare completes later, the reply says when) and the previous bias stays in
use until the new one is complete. All numerics (processor, tare window, the
sensor-to-base transform) are in ``fg_nodes.core.jr3`` and ``fg_nodes.core.jr3_station``.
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
    report_wall_timing,
    view_stamp,
    wrench_msg,
)
from fg_nodes.core.checks import all_finite
from fg_nodes.core.jr3 import ADC_WORD_RANGE, CHANNELS, Jr3Error, Jr3Processor
from fg_nodes.core.jr3_station import Jr3Station
from fg_nodes.loaders import load_arm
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
        self.station = Jr3Station(
            p.processor_params(), load_arm(), tare_on_start=p.tare_on_start
        )
        self._dt = p.period
        self.last_saturated: tuple[bool, ...] = (False,) * 6
        #: ticks whose input was refused (malformed or non-finite): the last good reading
        #: was published again for them
        self.rejected = 0
        self._held: tuple[np.ndarray, np.ndarray] = (np.zeros(6), np.zeros(6))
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
        report_wall_timing(self, self.sync, self.diagnostics)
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
            self.station.reconfigure(p.processor_params())

    @property
    def processor(self) -> Jr3Processor:
        """The processor in use (tare bias, decoupling, filters)."""
        return self.station.processor

    @property
    def tares_completed(self) -> int:
        """Tares finished since the board started."""
        return self.station.tares_completed

    # ------------------------------------------------------------------ service
    def _on_calibrate(self, request: Any, response: Any) -> Any:
        """Start a tare over the next ``tare_samples`` ticks; reply before it completes."""
        n = self.processor.params.tare_samples
        if not self.station.start_tare():
            response.success = False
            response.message = (
                f"a tare is already in progress ({self.station.tare_progress} of {n} samples)"
            )
            return response
        response.success = True
        response.message = (
            f"tare started at tick {self.sync.next_tick}: averaging the next {n} samples;"
            " it completes after them, the previous bias is used until then"
        )
        return response

    @property
    def taring(self) -> bool:
        """True while a tare window is being collected."""
        return self.station.taring

    # ------------------------------------------------------------------ tick
    def _joint_q(self, msg: Any) -> np.ndarray | None:
        if msg is None or len(msg.position) < 3:
            return None
        q = np.asarray(msg.position[:3], dtype=np.float64)
        return q if all_finite(q) else None

    def _tick(self, k: int, t_ns: int, inputs: Mapping[str, Any]) -> None:
        raw_msg = inputs["raw"]
        if raw_msg is None:
            self.diagnostics.report(WARN, "no raw JR3 sample yet", t_ns)
            return
        try:
            raw = np.asarray(Jr3Raw.from_msg(raw_msg).channels, dtype=np.float64)
        except ViewError as exc:
            self._refuse(t_ns, f"malformed /plant/jr3_raw: {exc}")
            return
        if not all_finite(raw):
            self._refuse(t_ns, "non-finite raw JR3 channel")
            return
        lo, hi = ADC_WORD_RANGE
        if np.any((raw < lo) | (raw > hi)):
            self._refuse(t_ns, f"raw JR3 channel outside the A/D's 16-bit word [{lo}, {hi}]")
            return
        q = self._joint_q(inputs["joints"])
        if q is None:
            self._refuse(t_ns, "missing or non-finite /joint_states position")
            return
        out = self.station.step(self._dt, raw, q, self.params.adc_limit)
        if out.tare_error:
            self.diagnostics.report(ERROR, f"tare failed: {out.tare_error}", t_ns)
        if out.tare_completed:
            n = self.processor.params.tare_samples
            self.get_logger().info(f"tare complete over {n} samples at t = {t_ns / 1e9:.3f} s")
        self.last_saturated = out.saturated
        if any(out.at_adc):
            names = [c for c, s in zip(CHANNELS, out.at_adc, strict=True) if s]
            self.diagnostics.report(ERROR, f"A/D saturated on {', '.join(names)}", t_ns)
        elif any(out.saturated):
            names = [c for c, s in zip(CHANNELS, out.saturated, strict=True) if s]
            self.diagnostics.report(WARN, f"beyond full scale on {', '.join(names)}", t_ns)
        elif out.taring:
            self.diagnostics.report(OK, "taring", t_ns)
        else:
            self.diagnostics.report(OK, "ok", t_ns)
        self._held = (np.array(out.reading.wrench, dtype=np.float64), np.array(out.wrench_base))
        self._publish_held(t_ns)

    def _refuse(self, t_ns: int, reason: str) -> None:
        """A tick whose input is refused: report it and publish the last good reading again
        (sample and hold), so the boards that read this one keep the graph's pace."""
        self.rejected += 1
        self.diagnostics.report(ERROR, f"{reason}; holding the last reading", t_ns)
        self._publish_held(t_ns)

    def _publish_held(self, t_ns: int) -> None:
        stamp = time_msg(int(t_ns))
        self._pub_sensor.publish(wrench_msg(stamp, "jr3", self._held[0]))
        self._pub_base.publish(wrench_msg(stamp, "base_link", self._held[1]))


def main(args: list[str] | None = None) -> int:
    """Run the JR3 board node."""
    return run_node(Jr3Board, args)
