"""JR3 six-axis force/torque sensor processing: decoupling, tare, filters, frame transform.

The JR3 board of the thesis (section 4.3) "reads the force and torque data
from a JR3 sensor, including three force and three torque axes, decouples the
force and torque signals using a vendor-supplied matrix, and transforms the
data into the robot's base frame coordinates". Here:

* Raw channels: six A/D counts r (dimensionless integers), full scale
  ±16384 counts, in the channel order (f_x, f_y, f_z, m_x, m_y, m_z).
* Bias (tare): b = mean of a window of raw samples taken with the sensor
  unloaded (:meth:`Jr3Processor.tare`).
* Decoupling: c = D (r − b), D the 6×6 vendor decoupling matrix
  (dimensionless, near identity with small cross-coupling). Calibration
  scale: w = s ⊙ c with s_i = full_scale_i / 16384 (N or N·m per count).
  The inverse map, raw = D⁻¹ (w / s) + b, is :func:`raw_from_wrench`.
* Saturation: a channel whose raw count is within one count of ±16384 is
  flagged; its decoupled value is then unreliable.
* Filters: like the JR3 DSP, a cascade of low-pass stages, stage k having
  cutoff f0 / 4^k (k = 0, 1, ...), each stage filtering the output of the
  previous one. Each stage is a first-order recursive section
  y ← y + α (x − y) whose α is chosen so that the section's own −3 dB
  frequency is exactly f_k at the sample period in use (closed form in
  :func:`first_order_alpha`); the cascade up to stage k therefore has its
  −3 dB point slightly below f_k because of the earlier, wider stages.
* Frame transform: a wrench (f_s, m_s) at the sensor origin in sensor axes
  becomes, in base axes with the moment about a reference point p,
  f_b = R f_s, m_b = R m_s + r × f_b with r = o_s − p, where R = R_z(θ_s)
  (the sensor rotates about z with the arm) and o_s the sensor origin in the
  base frame. The planar reduction keeps (f_x, f_y, m_z).

Pure numpy; no middleware.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fg_nodes.core.checks import all_finite, as_vector, cross3, read_only

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

__all__ = [
    "ADC_WORD_RANGE",
    "CHANNELS",
    "FULL_SCALE_COUNTS",
    "CascadedLowPass",
    "Jr3Error",
    "Jr3Params",
    "Jr3Processor",
    "Jr3Reading",
    "decouple",
    "first_order_alpha",
    "planar_wrench",
    "raw_from_wrench",
    "saturation_flags",
    "sensor_to_base_planar",
    "twist_sensor_to_base",
    "wrench_sensor_to_base",
]

#: Channel order of raw samples and wrenches.
CHANNELS: tuple[str, ...] = ("fx", "fy", "fz", "mx", "my", "mz")
#: JR3 full-scale count: ±16384 counts correspond to the full-scale loads.
FULL_SCALE_COUNTS = 16384
#: The range of a raw channel: the A/D's word is a signed 16-bit integer, so a count
#: outside it is no reading the sensor can give.
ADC_WORD_RANGE: tuple[int, int] = (-32768, 32767)


class Jr3Error(ValueError):
    """A JR3 parameter or sample is malformed (shape, range, non-finite)."""


def _vec(value: ArrayLike, n: int, name: str) -> FloatArray:
    """``value`` as a finite float vector of length ``n``; Jr3Error."""
    return as_vector(value, n, name, Jr3Error, broadcast=False)


_readonly = read_only


# ----------------------------------------------------------------------------- parameters


@dataclass(frozen=True)
class Jr3Params:
    """Immutable JR3 board parameters.

    decoupling_matrix: D, 6×6 dimensionless; full_scale: loads at full-scale
    count, (N, N, N, N·m, N·m, N·m); full_scale_counts: counts at full scale
    (16384); filter_cutoff_hz: f0 of stage 0 (Hz); filter_stages: number of
    cascaded stages; filter_stage: stage whose output is reported (−1 = none);
    sensor_offset: sensor origin relative to the joint-4 (flange) frame (m);
    sensor_yaw: sensor axes' rotation about z relative to that frame (rad);
    tare_samples: window length used for the tare.
    """

    decoupling_matrix: FloatArray
    full_scale: FloatArray
    full_scale_counts: int = FULL_SCALE_COUNTS
    filter_cutoff_hz: float = 125.0
    filter_stages: int = 6
    filter_stage: int = 0
    sensor_offset: FloatArray = field(default_factory=lambda: _readonly(np.zeros(3)))
    sensor_yaw: float = 0.0
    tare_samples: int = 200

    @classmethod
    def create(
        cls,
        decoupling_matrix: ArrayLike,
        full_scale: ArrayLike,
        *,
        full_scale_counts: int = FULL_SCALE_COUNTS,
        filter_cutoff_hz: float = 125.0,
        filter_stages: int = 6,
        filter_stage: int = 0,
        sensor_offset: ArrayLike = (0.0, 0.0, 0.0),
        sensor_yaw: float = 0.0,
        tare_samples: int = 200,
    ) -> Jr3Params:
        """Build validated parameters; D may be given as 36 row-major numbers."""
        try:
            D = np.asarray(decoupling_matrix, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise Jr3Error("decoupling_matrix must be numeric") from exc
        if D.ndim == 1 and D.size == 36:
            D = D.reshape(6, 6)
        if D.shape != (6, 6) or not all_finite(D):
            raise Jr3Error(f"decoupling_matrix must be a finite 6x6 matrix, got shape {D.shape}")
        cond = np.linalg.cond(D)
        if not np.isfinite(cond) or cond > 1e6:
            raise Jr3Error(f"decoupling_matrix is singular (condition number {cond:.3g})")
        fs = _vec(full_scale, 6, "full_scale")
        if np.any(fs <= 0.0):
            raise Jr3Error(f"full_scale must be > 0 on every channel, got {fs}")
        if int(full_scale_counts) <= 1:
            raise Jr3Error(f"full_scale_counts must be > 1, got {full_scale_counts}")
        f0 = float(filter_cutoff_hz)
        if not np.isfinite(f0) or f0 <= 0.0:
            raise Jr3Error(f"filter_cutoff_hz must be > 0 Hz, got {filter_cutoff_hz}")
        if int(filter_stages) < 1:
            raise Jr3Error(f"filter_stages must be >= 1, got {filter_stages}")
        if not -1 <= int(filter_stage) < int(filter_stages):
            raise Jr3Error(
                f"filter_stage must be -1 (unfiltered) or 0..{int(filter_stages) - 1}, "
                f"got {filter_stage}"
            )
        if int(tare_samples) < 1:
            raise Jr3Error(f"tare_samples must be >= 1, got {tare_samples}")
        yaw = float(sensor_yaw)
        if not np.isfinite(yaw):
            raise Jr3Error(f"sensor_yaw must be finite, got {sensor_yaw}")
        return cls(
            decoupling_matrix=_readonly(D.copy()),
            full_scale=_readonly(fs),
            full_scale_counts=int(full_scale_counts),
            filter_cutoff_hz=f0,
            filter_stages=int(filter_stages),
            filter_stage=int(filter_stage),
            sensor_offset=_readonly(_vec(sensor_offset, 3, "sensor_offset")),
            sensor_yaw=yaw,
            tare_samples=int(tare_samples),
        )

    @classmethod
    def from_ros_parameters(cls, params: Mapping[str, Any]) -> Jr3Params:
        """Build from a ``ros__parameters`` mapping (names as in ``configs/jr3.yaml``)."""
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(params) - known - {"use_sim_time"})
        if unknown:
            raise Jr3Error(f"unknown jr3 parameters: {', '.join(unknown)}")
        for required in ("decoupling_matrix", "full_scale"):
            if required not in params:
                raise Jr3Error(f"jr3 parameter {required!r} is missing")
        kwargs = {k: v for k, v in params.items() if k in known}
        D = kwargs.pop("decoupling_matrix")
        fs = kwargs.pop("full_scale")
        return cls.create(D, fs, **kwargs)

    @property
    def scale(self) -> FloatArray:
        """Calibration scale s (N or N·m per decoupled count) per channel."""
        return np.asarray(self.full_scale / float(self.full_scale_counts), dtype=np.float64)

    @property
    def coupling_matrix(self) -> FloatArray:
        """D⁻¹: the sensor's own cross-coupling, raw counts per decoupled count."""
        return np.asarray(np.linalg.inv(self.decoupling_matrix), dtype=np.float64)

    @property
    def stage_cutoffs_hz(self) -> FloatArray:
        """Cutoff f0 / 4^k (Hz) of every filter stage k."""
        return np.asarray(
            self.filter_cutoff_hz / 4.0 ** np.arange(self.filter_stages), dtype=np.float64
        )


# ----------------------------------------------------------------------------- decoupling


def _raw(raw: ArrayLike) -> FloatArray:
    return _vec(raw, 6, "raw")


def decouple(raw: ArrayLike, params: Jr3Params, bias: ArrayLike | None = None) -> FloatArray:
    """Map raw counts to the wrench (N, N·m) in sensor axes: s ⊙ (D (raw − bias))."""
    r = _raw(raw)
    b = np.zeros(6) if bias is None else _vec(bias, 6, "bias")
    return np.asarray(params.scale * (params.decoupling_matrix @ (r - b)), dtype=np.float64)


def raw_from_wrench(
    wrench: ArrayLike, params: Jr3Params, bias: ArrayLike | None = None
) -> FloatArray:
    """Inverse of :func:`decouple`: raw counts (unquantized) that read as ``wrench``."""
    w = _vec(wrench, 6, "wrench")
    b = np.zeros(6) if bias is None else _vec(bias, 6, "bias")
    return np.asarray(params.coupling_matrix @ (w / params.scale) + b, dtype=np.float64)


def saturation_flags(raw: ArrayLike, full_scale_counts: int = FULL_SCALE_COUNTS) -> BoolArray:
    """True on every channel whose raw count is within one count of ±full scale."""
    r = _raw(raw)
    return np.asarray(np.abs(r) >= full_scale_counts - 1, dtype=np.bool_)


# ----------------------------------------------------------------------------- filters


def first_order_alpha(cutoff_hz: float, dt: float) -> float:
    """Gain α of y ← y + α (x − y) whose −3 dB frequency is exactly ``cutoff_hz`` at period dt.

    With β = 1 − α, |H(e^{jΩ})|² = α² / (1 − 2β cos Ω + β²) = 1/2 at Ω = 2π f_c dt
    gives β = c − √(c² − 1), c = 2 − cos Ω. Requires f_c below the Nyquist
    frequency 1 / (2 dt).
    """
    fc, T = float(cutoff_hz), float(dt)
    if not (np.isfinite(T) and T > 0.0):
        raise Jr3Error(f"dt must be a positive time in seconds, got {dt}")
    if not (np.isfinite(fc) and 0.0 < fc < 0.5 / T):
        raise Jr3Error(f"filter cutoff {fc} Hz must lie in (0, Nyquist = {0.5 / T} Hz)")
    c = 2.0 - np.cos(2.0 * np.pi * fc * T)
    beta = c - np.sqrt(c * c - 1.0)
    return float(1.0 - beta)


class CascadedLowPass:
    """Cascade of first-order low-pass stages with cutoffs f0 / 4^k, over ``width`` channels."""

    def __init__(self, cutoff_hz: float, stages: int = 6, width: int = 6) -> None:
        """Stage 0 has cutoff ``cutoff_hz`` (Hz); each further stage a quarter of the previous."""
        if int(stages) < 1 or int(width) < 1:
            raise Jr3Error(f"stages and width must be >= 1, got {stages}, {width}")
        if not (np.isfinite(cutoff_hz) and cutoff_hz > 0.0):
            raise Jr3Error(f"cutoff_hz must be > 0, got {cutoff_hz}")
        self.cutoffs_hz: FloatArray = np.asarray(
            float(cutoff_hz) / 4.0 ** np.arange(int(stages)), dtype=np.float64
        )
        self.stages = int(stages)
        self.width = int(width)
        self._alpha = np.zeros(self.stages)
        self._dt: float | None = None
        self._y: FloatArray | None = None

    def reset(self, value: ArrayLike | None = None) -> None:
        """Set every stage's output to ``value`` (default: start from the next input)."""
        self._y = (
            None if value is None else np.tile(_vec(value, self.width, "value"), (self.stages, 1))
        )

    def step(self, dt: float, x: ArrayLike) -> FloatArray:
        """Filter one sample ``x`` taken ``dt`` s after the previous; return (stages, width)."""
        xv = _vec(x, self.width, "x")
        if self._dt is None or abs(self._dt - dt) > 1e-12 * dt:
            self._alpha = np.array([first_order_alpha(fc, dt) for fc in self.cutoffs_hz])
            self._dt = float(dt)
        if self._y is None:
            self._y = np.tile(xv, (self.stages, 1))
            return self._y.copy()
        inp = xv
        for k in range(self.stages):
            self._y[k] += self._alpha[k] * (inp - self._y[k])
            inp = self._y[k]
        return self._y.copy()


# ----------------------------------------------------------------------------- processor


@dataclass(frozen=True)
class Jr3Reading:
    """One processed JR3 sample in sensor axes.

    wrench: the reported (filtered per ``filter_stage``) wrench (N, N·m);
    unfiltered: decoupled, tared wrench before filtering (N, N·m); stages: every
    stage's output, shape (filter_stages, 6); saturated: per-channel flags.
    """

    wrench: FloatArray
    unfiltered: FloatArray
    stages: FloatArray
    saturated: BoolArray

    @property
    def any_saturated(self) -> bool:
        """True if any raw channel was at full scale."""
        return bool(np.any(self.saturated))


class Jr3Processor:
    """The JR3 board's numerics: tare, decouple, filter and flag saturation."""

    def __init__(self, params: Jr3Params) -> None:
        """Wrap ``params``; the bias starts at zero counts."""
        self.params = params
        self.bias: FloatArray = np.zeros(6)
        self.filters = CascadedLowPass(params.filter_cutoff_hz, params.filter_stages, 6)

    def tare(self, raw_samples: ArrayLike) -> FloatArray:
        """Set the bias (counts) to the mean of a window of unloaded raw samples, shape (N, 6).

        Saturated samples cannot be tared. The filters restart from zero load.
        """
        arr = np.asarray(raw_samples, dtype=np.float64)
        if arr.ndim != 2 or arr.shape[1] != 6 or arr.shape[0] < 1:
            raise Jr3Error(f"raw_samples must have shape (N, 6) with N >= 1, got {arr.shape}")
        if not all_finite(arr):
            raise Jr3Error("raw_samples must be finite")
        if np.any(np.abs(arr) >= self.params.full_scale_counts - 1):
            raise Jr3Error("cannot tare on saturated raw samples")
        self.bias = arr.mean(axis=0)
        self.filters.reset(np.zeros(6))
        return self.bias.copy()

    def step(self, dt: float, raw: ArrayLike) -> Jr3Reading:
        """Process one raw sample (counts) taken ``dt`` s after the previous one."""
        r = _raw(raw)
        w = decouple(r, self.params, self.bias)
        stages = self.filters.step(dt, w)
        k = self.params.filter_stage
        out = w.copy() if k < 0 else stages[k].copy()
        return Jr3Reading(
            wrench=out,
            unfiltered=w,
            stages=stages,
            saturated=saturation_flags(r, self.params.full_scale_counts),
        )


# ----------------------------------------------------------------------------- frames


def _rot_z(yaw: float) -> FloatArray:
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _point(p: ArrayLike | None, name: str) -> FloatArray:
    """A point (m) given as (x, y) or (x, y, z); None is the origin."""
    if p is None:
        return np.zeros(3)
    arr = np.asarray(p, dtype=np.float64)
    if arr.shape == (2,):
        arr = np.array([arr[0], arr[1], 0.0])
    if arr.shape != (3,) or not all_finite(arr):
        raise Jr3Error(f"{name} must be a finite (2,) or (3,) point in m, got {arr.shape}")
    return arr


def wrench_sensor_to_base(
    wrench_s: ArrayLike,
    sensor_yaw: float,
    sensor_origin: ArrayLike,
    ref_point: ArrayLike | None = None,
) -> FloatArray:
    """Express a sensor-frame wrench (N, N·m, at the sensor origin) in base axes.

    sensor_yaw: rotation θ_s (rad) of the sensor axes about base z; sensor_origin:
    its position in the base frame (m); ref_point: the point (m, base frame) the
    moment is taken about, default the base origin. Returns (f_b, m_b) with
    m_b = R m_s + (o_s − p) × R f_s.
    """
    w = _vec(wrench_s, 6, "wrench_s")
    R = _rot_z(float(sensor_yaw))
    r = _point(sensor_origin, "sensor_origin") - _point(ref_point, "ref_point")
    f = R @ w[:3]
    m = R @ w[3:] + cross3(r, f)
    return np.concatenate([f, m])


def twist_sensor_to_base(
    twist_s: ArrayLike,
    sensor_yaw: float,
    sensor_origin: ArrayLike,
    ref_point: ArrayLike | None = None,
) -> FloatArray:
    """Express a sensor-frame twist (v of the sensor origin, ω; m/s, rad/s) in base axes.

    The linear part returned is the velocity of the body point at ``ref_point``
    (default base origin): v_p = R v_s + ω × (p − o_s). Dual to
    :func:`wrench_sensor_to_base`, so power is preserved.
    """
    t = _vec(twist_s, 6, "twist_s")
    R = _rot_z(float(sensor_yaw))
    r = _point(sensor_origin, "sensor_origin") - _point(ref_point, "ref_point")
    w = R @ t[3:]
    v = R @ t[:3] - cross3(w, r)
    return np.concatenate([v, w])


def planar_wrench(wrench: ArrayLike) -> FloatArray:
    """Planar reduction (f_x, f_y, m_z) of a 6-axis wrench (N, N, N·m)."""
    w = _vec(wrench, 6, "wrench")
    return np.array([w[0], w[1], w[5]])


def sensor_to_base_planar(
    wrench_s: ArrayLike,
    sensor_pose: ArrayLike,
    ref_point: ArrayLike | None = None,
    sensor_z: float = 0.0,
) -> FloatArray:
    """Planar base-frame wrench (f_x, f_y, m_z) in N, N, N·m from a sensor-frame wrench.

    sensor_pose: planar pose (x, y, θ) of the sensor frame in ``base_link`` (m, m,
    rad), e.g. ``ArmModel.sensor_pose(q)``; sensor_z: its height (m, does not
    affect m_z); ref_point: the point (m) m_z is taken about, default the base
    origin. Pass the fixture origin to pair the result with a Jacobian of the
    fixture point.
    """
    pose = _vec(sensor_pose, 3, "sensor_pose")
    origin = np.array([pose[0], pose[1], float(sensor_z)])
    return planar_wrench(wrench_sensor_to_base(wrench_s, float(pose[2]), origin, ref_point))
