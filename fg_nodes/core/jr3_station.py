"""The JR3 board's tick as pure numerics: raw counts and joint angles in, wrenches out.

:class:`Jr3Station` holds the :class:`~fg_nodes.core.jr3.Jr3Processor` (tare, decouple,
filter), the tare window and the arm model. Each :meth:`Jr3Station.step` takes one raw
sample (A/D counts, the sensor's channel order) and the joint angles of the same tick,
and returns the wrench in sensor axes and in base_link about the fixture origin
(f_x, f_y, f_z, m_x, m_y, m_z; N, N·m), the saturation flags and what the tare did.

Tare: a window of ``tare_samples`` raw samples is averaged into the bias. During the
start-up window (``tare_on_start``) the bias is re-estimated from the samples so far at
every tick (a provisional bias, filters restarted), so the board reports a sensible
wrench from its first tick; a tare requested later keeps the previous bias until its
window is full.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fg_nodes.core.jr3 import Jr3Error, Jr3Params, Jr3Processor, Jr3Reading, wrench_sensor_to_base
from fg_nodes.core.kinematics import ArmModel

FloatArray = NDArray[np.float64]

__all__ = ["Jr3Sample", "Jr3Station"]


@dataclass(frozen=True)
class Jr3Sample:
    """One processed tick.

    reading: the processor's output (sensor axes); wrench_base: the wrench in base_link
    about the fixture origin (N, N·m); at_adc: channels at the A/D limit; saturated:
    channels beyond full scale or at the A/D limit; taring: a tare window is open;
    tare_completed: a tare finished this tick; tare_error: why a tare failed ("" if not).
    """

    reading: Jr3Reading
    wrench_base: FloatArray
    at_adc: tuple[bool, ...]
    saturated: tuple[bool, ...]
    taring: bool
    tare_completed: bool = False
    tare_error: str = ""


class Jr3Station:
    """The JR3 board's state: processor, tare window and the sensor → base transform."""

    def __init__(self, params: Jr3Params, arm: ArmModel, *, tare_on_start: bool) -> None:
        """``params``: the processor's; ``arm``: the robot model for the sensor's pose."""
        self.processor = Jr3Processor(params)
        self.arm = arm
        #: raw samples of the tare in progress (None: no tare running)
        self._tare_buf: list[FloatArray] | None = [] if tare_on_start else None
        self._initial = tare_on_start
        self.tares_completed = 0

    @property
    def taring(self) -> bool:
        """True while a tare window is being collected."""
        return self._tare_buf is not None

    @property
    def tare_progress(self) -> int:
        """Samples collected by the tare in progress (0 when none is)."""
        return 0 if self._tare_buf is None else len(self._tare_buf)

    def reconfigure(self, params: Jr3Params) -> None:
        """New processor settings; the bias is kept, the filters restart."""
        bias = self.processor.bias.copy()
        self.processor = Jr3Processor(params)
        self.processor.bias = bias

    def start_tare(self) -> bool:
        """Open a tare window over the next ``tare_samples`` samples; False if one is open."""
        if self._tare_buf is not None:
            return False
        self._tare_buf = []
        self._initial = False
        return True

    def _update_tare(self, raw: FloatArray) -> tuple[bool, str]:
        buf = self._tare_buf
        if buf is None:
            return False, ""
        buf.append(raw.copy())
        done = len(buf) >= self.processor.params.tare_samples
        if not (done or self._initial):
            return False, ""
        try:
            self.processor.tare(np.asarray(buf))
        except Jr3Error as exc:
            self._tare_buf = None
            return False, str(exc)
        if done:
            self._tare_buf = None
            self._initial = False
            self.tares_completed += 1
            return True, ""
        # provisional bias while the start-up window fills: keep the filters running
        self.processor.filters.reset(None)
        return False, ""

    def step(self, dt: float, raw: ArrayLike, q: ArrayLike, adc_limit: float) -> Jr3Sample:
        """Process raw counts ``raw`` (6) taken ``dt`` s after the last, at joint angles ``q``.

        ``adc_limit``: counts at which a channel counts as at the A/D's end.
        """
        r = np.asarray(raw, dtype=np.float64)
        completed, error = self._update_tare(r)
        reading = self.processor.step(dt, r)
        at_adc = tuple(bool(x) for x in np.abs(r) >= adc_limit)
        sat = tuple(bool(a or b) for a, b in zip(reading.saturated, at_adc, strict=True))
        qv = np.asarray(q, dtype=np.float64)
        jr3 = self.arm.frame_placement(qv, "jr3")
        fixture = self.arm.frame_placement(qv, "fixture")
        yaw = float(self.arm.sensor_pose(qv)[2])
        w_b = wrench_sensor_to_base(
            reading.wrench, yaw, np.asarray(jr3.translation), np.asarray(fixture.translation)
        )
        return Jr3Sample(reading, w_b, at_adc, sat, self.taring, completed, error)
