"""Sensor models: the JR3 raw channels and the motor encoders.

JR3: the wrench transmitted by the sensor body (sensor frame, force on the robot,
``(f_x, f_y, f_z, m_x, m_y, m_z)`` in N and N·m) is scaled to *decoupled counts*
(16384 counts = the channel's full-scale load), mixed by the coupling matrix C
(the strain-gauge cross-talk the vendor's decoupling matrix undoes), offset,
given white noise, rounded by the A/D and saturated at ``±adc_limit``:

    raw = sat(round(C · (16384 · w / FS) + offset + noise))

Encoders count motor angle: ``counts = floor(θ · N / 2π)`` with N counts/rev.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from fg_nodes.core.plant.params import PlantParams

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

#: Decoupled counts at full-scale load.
DECOUPLED_FULL_SCALE_COUNTS: int = 16384


@dataclass(frozen=True)
class Jr3Model:
    """JR3 channel model: coupling (6×6), full scale (N, N·m), offsets/noise (counts)."""

    coupling: FloatArray
    full_scale: FloatArray
    offset: FloatArray
    noise_std: FloatArray
    adc_limit: int

    @classmethod
    def from_params(cls, p: PlantParams) -> Jr3Model:
        """Build the sensor model from plant parameters."""
        return cls(
            coupling=np.array(p.jr3_coupling, dtype=np.float64).reshape(6, 6),
            full_scale=np.array(p.jr3_full_scale, dtype=np.float64),
            offset=np.array(p.jr3_offset, dtype=np.float64),
            noise_std=np.array(p.jr3_noise, dtype=np.float64),
            adc_limit=int(p.jr3_adc_limit),
        )

    @property
    def resolution(self) -> FloatArray:
        """Load per decoupled count (N, N, N, N·m, N·m, N·m)."""
        return self.full_scale / DECOUPLED_FULL_SCALE_COUNTS

    def raw(self, wrench: npt.ArrayLike, rng: np.random.Generator | None) -> IntArray:
        """Raw A/D channels (int counts) for a sensor-frame wrench (N, N·m); rng=None: no noise."""
        w = np.asarray(wrench, dtype=np.float64)
        dec = DECOUPLED_FULL_SCALE_COUNTS * w / self.full_scale
        r = self.coupling @ dec + self.offset
        if rng is not None:
            r = r + self.noise_std * rng.standard_normal(6)
        lim = self.adc_limit
        return np.clip(np.rint(r), -lim, lim).astype(np.int64)

    def wrench_from_raw(
        self, raw: npt.ArrayLike, offset: npt.ArrayLike | None = None
    ) -> FloatArray:
        """Invert :meth:`raw` (without noise): wrench in N, N·m from raw counts.

        ``offset`` defaults to the model's true offsets (a real board tares instead).
        """
        off = self.offset if offset is None else np.asarray(offset, dtype=np.float64)
        dec = np.linalg.solve(self.coupling, np.asarray(raw, dtype=np.float64) - off)
        return np.asarray(dec * self.full_scale / DECOUPLED_FULL_SCALE_COUNTS, dtype=np.float64)


def encoder_counts(angles: npt.ArrayLike, counts_per_rev: npt.ArrayLike) -> IntArray:
    """Quantized encoder counts floor(θ·N/2π) for angles θ (rad) and N counts/rev."""
    a = np.asarray(angles, dtype=np.float64)
    n = np.asarray(counts_per_rev, dtype=np.float64)
    return np.floor(a * n / (2.0 * math.pi)).astype(np.int64)


def angles_from_counts(counts: npt.ArrayLike, counts_per_rev: npt.ArrayLike) -> FloatArray:
    """Angles (rad) of encoder counts: counts·2π/N (the lower edge of the count's bin)."""
    c = np.asarray(counts, dtype=np.float64)
    n = np.asarray(counts_per_rev, dtype=np.float64)
    return np.asarray(c * (2.0 * math.pi) / n, dtype=np.float64)
