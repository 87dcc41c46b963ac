"""The sequencer's numerics: sequences, the step state machine, detectors, fixel forces.

Pure numpy; no middleware. The sequencer board (VME board 3) calls into this.

* **Sequences** are YAML (``configs/sequences/<name>.yaml``)::

      name: alignment
      steps:
        - {name: hold, kind: hold, duration: 0.5}     # PD hold at the entry pose, s
        - {name: align, kind: align}                  # force-guided alignment
        - {name: done, kind: done}                    # PD hold, outcome "converged"

  ``hold`` holds the pose it was entered at for ``duration`` s and then moves
  on; ``align`` runs the selected force-strategy controller (NAC or
  accommodation) until the completion detector fires (then the next step) or a
  failure detector does (outcome "failed"); ``done`` ends the sequence with
  outcome "converged" and holds the final pose.
* **Fixel forces** (thesis eq. 73–74): f_fixel = W⁻¹ f_e with W the 3×3 matrix of
  unit fixel wrenches in SI (N per N of contact force, m_z in N·m), expressed in
  base axes about the fixture origin at the current fixture yaw
  (:func:`fixel_wrench_matrix`). All are ≥ 0 when every fixel touches.
* **Completion**: over the last ``hold`` s, the mean of every resolved fixel force
  ≥ ``force`` (N) and the fixture's net speed (its mean velocity) ≤ ``speed`` (m/s)
  (:class:`CompletionDetector`).
* **Failure**: the step's ``timeout`` (s); the sensed force magnitude above
  ``force_limit`` (N); chatter (:class:`ChatterDetector`): a sliding window of
  the sensed wrench whose first differences reverse sign more often than
  ``rate`` Hz while their RMS exceeds ``amplitude`` (N) — contact chatter is a
  fast oscillation of the measured force, quasi-static contact is not.
* **Strategy validation** (:func:`validate_strategy`): the Appendix A tests that
  the sequencer can check online — test 1 (v0 contrary to every fixel,
  Wᵀ v0 < 0) and test 3 (Re eig(A) > 0) — plus the force-feedback limit of
  ``fg_nodes.core.stability.stability_report`` at the current configuration.
"""

from __future__ import annotations

import enum
import functools
import itertools
import math
from collections import deque
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fg_nodes.core.accommodation import check_eigenvalues
from fg_nodes.core.checks import all_finite, read_only
from fg_nodes.core.fixels import check_nominal_twist
from fg_nodes.core.stability import DriveModel, StabilityError, StabilityReport, stability_report

FloatArray = NDArray[np.float64]

__all__ = [
    "STEP_KINDS",
    "ChatterDetector",
    "CompletionDetector",
    "Phase",
    "SequenceError",
    "SequenceMachine",
    "SequenceSpec",
    "StepSpec",
    "StrategyCheck",
    "StrategyRejectedError",
    "TickResult",
    "check_design_tests",
    "check_fixel_friction",
    "fixel_force_lower_bounds",
    "fixel_tangent_matrix",
    "fixel_wrench_matrix",
    "resolve_fixel_forces",
    "sequence_from_dict",
    "single_b_des",
    "validate_strategy",
]

#: Step kinds a sequence may use.
STEP_KINDS: tuple[str, ...] = ("hold", "align", "insert", "done")


class SequenceError(ValueError):
    """A malformed sequence, detector setting or state-machine request."""


class StrategyRejectedError(SequenceError):
    """A force strategy or gain set failed a design or stability test.

    ``test`` names the failing test ("test 1 (v0 contrary to every fixel)",
    "test 3 (eig(A) > 0)", "force-feedback stability limit").
    """

    def __init__(self, test: str, detail: str) -> None:
        """``test``: the failing test's name; ``detail``: the numbers."""
        super().__init__(f"{test} failed: {detail}")
        self.test = test
        self.detail = detail


# ----------------------------------------------------------------------------- fixels


def fixel_wrench_matrix(
    positions: ArrayLike, normals: ArrayLike, fixture_yaw: float = 0.0
) -> FloatArray:
    """Unit wrench matrix W (3×n) of fixels in base axes about the fixture origin.

    positions: fixel positions in the fixture frame (n×2 or 2n values, m);
    normals: directions of the contact force ON the robot in the fixture frame
    (n×2 or 2n values, normalised here); fixture_yaw: rotation of the fixture
    frame about base z (rad). Column k is (n_x, n_y, p_x n_y − p_y n_x) with p, n
    rotated into base axes (the moment is unchanged by the rotation). For a
    circular fixel the contact point is p − r n, whose moment equals p's.
    """
    try:  # a board's fixed layout (tuples of numbers): checked once
        P, N = _cached_fixel_geometry(positions, normals)  # type: ignore[arg-type]
    except TypeError:  # not hashable
        P, N = _fixel_geometry(positions, normals)
    c, s = math.cos(fixture_yaw), math.sin(fixture_yaw)
    R = np.array([[c, -s], [s, c]])
    Pb = P @ R.T
    Nb = N @ R.T
    W = np.empty((3, P.shape[0]))
    W[0] = Nb[:, 0]
    W[1] = Nb[:, 1]
    W[2] = Pb[:, 0] * Nb[:, 1] - Pb[:, 1] * Nb[:, 0]
    return W


def _fixel_geometry(positions: ArrayLike, normals: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Fixel positions (n×2, m) and unit normals (n×2), checked; SequenceError."""
    try:
        P = np.asarray(positions, dtype=np.float64).reshape(-1, 2)
        N = np.asarray(normals, dtype=np.float64).reshape(-1, 2)
    except (TypeError, ValueError) as exc:
        raise SequenceError(f"fixel positions/normals must be pairs of numbers: {exc}") from exc
    if P.shape != N.shape or P.shape[0] < 1:
        raise SequenceError(
            f"fixel positions {P.shape} and normals {N.shape} must both be n×2 with n ≥ 1"
        )
    if not (all_finite(P) and all_finite(N)):
        raise SequenceError("fixel positions and normals must be finite")
    norms = np.linalg.norm(N, axis=1)
    if np.any(norms < 1e-12):
        raise SequenceError(f"fixel normal {int(np.argmin(norms)) + 1} is zero")
    return P, N / norms[:, None]


@functools.lru_cache(maxsize=64)
def _cached_fixel_geometry(
    positions: tuple[float, ...], normals: tuple[float, ...]
) -> tuple[FloatArray, FloatArray]:
    """:func:`_fixel_geometry` of a layout given as tuples, computed once (read-only)."""
    P, N = _fixel_geometry(positions, normals)
    return read_only(P.copy()), read_only(N)


def resolve_fixel_forces(W: ArrayLike, f_e: ArrayLike) -> FloatArray:
    """Fixel contact forces f = W⁻¹ f_e (N) from the sensed wrench f_e (N, N, N·m), eq. 73–74."""
    Wm = np.asarray(W, dtype=np.float64)
    fe = np.asarray(f_e, dtype=np.float64).reshape(-1)
    if Wm.shape != (3, 3) or fe.shape != (3,):
        raise SequenceError(f"need a 3×3 W and a 3-vector f_e, got {Wm.shape}, {fe.shape}")
    try:
        return np.asarray(np.linalg.solve(Wm, fe), dtype=np.float64)
    except np.linalg.LinAlgError as exc:
        raise SequenceError("the fixel wrench matrix W is singular (non-deterministic)") from exc


def fixel_tangent_matrix(
    positions: ArrayLike, normals: ArrayLike, fixture_yaw: float = 0.0
) -> FloatArray:
    """Unit wrench matrix T (3×n) of a tangential (friction) force at each fixel.

    The tangent is the normal turned by +90° in the plane; the moment is taken at
    the fixel centre p (a circular fixel's contact point p − r n adds −r per newton,
    5 mN·m/N at r = 5 mm, left out).
    """
    N = np.asarray(normals, dtype=np.float64).reshape(-1, 2)
    return fixel_wrench_matrix(positions, np.column_stack([-N[:, 1], N[:, 0]]), fixture_yaw)


def check_fixel_friction(positions: ArrayLike, normals: ArrayLike, friction: float) -> None:
    """SequenceError unless ``friction`` (μ) suits the fixel layout for
    :func:`fixel_force_lower_bounds` (finite, ≥ 0, and too small for friction alone to
    explain a wrench; the bound does not depend on the fixture's yaw)."""
    W = fixel_wrench_matrix(positions, normals)
    fixel_force_lower_bounds(W, fixel_tangent_matrix(positions, normals), np.zeros(3), friction)


def fixel_force_lower_bounds(
    W: ArrayLike, T: ArrayLike, f_e: ArrayLike, friction: float
) -> FloatArray:
    """The smallest normal force (N) each fixel can carry under the sensed wrench f_e.

    f_e = W f + T g with a friction force |g_k| ≤ ``friction`` · f_k at each fixel;
    for each k, min f_k over every (f, g) that explains f_e (a linear program in g,
    solved at the vertices of its feasible set). With no friction this is W⁻¹ f_e
    (eq. 73–74). Friction at one fixel would otherwise be read as force at another:
    a fixel that does not touch can look loaded. NaN where no (f, g) explains f_e.
    """
    f0 = resolve_fixel_forces(W, f_e)
    mu = float(friction)
    if not (math.isfinite(mu) and mu >= 0.0):
        raise SequenceError(f"fixel_friction must be a finite number ≥ 0, got {friction!r}")
    if mu == 0.0:
        return f0
    Wm = np.asarray(W, dtype=np.float64)
    M = np.linalg.solve(Wm, np.asarray(T, dtype=np.float64))  # f(g) = f0 − M g
    if mu * float(np.max(np.abs(M).sum(axis=1))) >= 1.0:
        # |g|∞ ≤ μ|f0|∞ / (1 − μ‖M‖∞) bounds the friction forces only below this
        raise SequenceError(
            f"fixel_friction {mu:g} is too large for this fixel layout: friction alone"
            f" could explain the wrench (μ‖W⁻¹T‖∞ = {mu * np.max(np.abs(M).sum(axis=1)):.3g} ≥ 1)"
        )
    eye = np.eye(3)
    A = np.vstack([eye + mu * M, -eye + mu * M])  # A g ≤ b: |g_k| ≤ μ f_k(g)
    b = np.concatenate([mu * f0, mu * f0])
    rows = np.array(list(itertools.combinations(range(6), 3)))
    As, bs = A[rows], b[rows]
    ok = np.abs(np.linalg.det(As)) > 1e-12
    vertices = np.linalg.solve(As[ok], bs[ok][..., None])[..., 0]
    scale = 1e-9 * max(1.0, float(np.max(np.abs(b))))
    feasible = vertices[np.all(vertices @ A.T <= b + scale, axis=1)]
    if feasible.size == 0:
        return np.full(3, np.nan)
    return np.asarray((f0[None, :] - feasible @ M.T).min(axis=0), dtype=np.float64)


# ----------------------------------------------------------------------------- validation


@dataclass(frozen=True)
class StrategyCheck:
    """What :func:`validate_strategy` measured.

    t1: Wᵀ v0 per fixel (m/s per N); eig_min: min Re eig(A) ((m/s)/N);
    g_tau_diag: diagonal of the torque-feedback gain (dimensionless); max_scale:
    largest factor on A keeping every stability limit; stable: the stability
    report passed; report: the whole stability report.
    """

    t1: tuple[float, ...]
    eig_min: float
    g_tau_diag: tuple[float, ...]
    max_scale: float
    stable: bool
    report: StabilityReport | None = field(default=None, compare=False)


def check_design_tests(
    A: ArrayLike, v0: ArrayLike, W: ArrayLike
) -> tuple[tuple[float, ...], float]:
    """Appendix A's test 1 (Wᵀ v0 ≥ 0 at some fixel) and test 3 (Re eig(A) > 0).

    A: accommodation matrix (9 values or 3×3, (m/s)/N); v0: the nominal twist actually
    commanded; W: unit fixel wrenches (3×3, SI). Returns (Wᵀ v0 per fixel, min Re eig(A));
    raises :class:`StrategyRejectedError` naming the failing test. Neither test depends
    on the arm's configuration.
    """
    Am = np.asarray(A, dtype=np.float64)
    if Am.size != 9 or not all_finite(Am):
        raise SequenceError(f"accommodation_matrix: expected 9 finite values, got {Am.size}")
    Am = Am.reshape(3, 3)
    if np.asarray(v0, dtype=np.float64).size != 3:
        raise SequenceError(f"nominal_twist: expected 3 values, got {np.asarray(v0).size}")
    t1 = check_nominal_twist(W, v0)
    if not t1.passed:
        bad = ", ".join(f"fixel {k + 1}: wᵀv0 = {t1.values[k]:.4g}" for k in t1.failing())
        raise StrategyRejectedError("test 1 (v0 contrary to every fixel, Wᵀ v0 < 0)", bad)
    eig = check_eigenvalues(Am)  # Appendix A's test 3, as fg design runs it
    if not eig.passed:
        raise StrategyRejectedError(
            "test 3 (Re eig(A) > 0)", f"min Re eig(A) = {eig.min_real:.4g}"
        )
    return t1.values, float(eig.min_real)


def validate_strategy(
    A: ArrayLike,
    v0: ArrayLike,
    W: ArrayLike,
    J: ArrayLike,
    controller: str,
    *,
    g_v: ArrayLike | None,
    b_des: ArrayLike | None,
    max_stable_gain: float,
    allow_unstable_gains: bool = False,
    nac_space: str = "cartesian",
    nac_admittance: str = "additive",
    compensation_time_constant: float = 0.0,
    period: float = 1e-3,
    drive: DriveModel | None = None,
) -> StrategyCheck:
    """Run test 1, test 3 and the force-feedback limit; raise :class:`StrategyRejectedError`.

    A: accommodation matrix (3×3 or 9, (m/s)/N); v0: nominal twist actually
    commanded (m/s, m/s, rad/s); W: unit fixel wrenches (3×3, SI); J: planar
    Jacobian at the current configuration; controller: "accommodation" (uses
    ``g_v``, N·m·s/rad per joint) or "nac" (uses ``b_des``, Cartesian or per joint
    as ``nac_space``; ``nac_admittance`` "designed" is checked with
    ``fg_nodes.core.stability.designed_nac_gain`` for the low-pass time constant
    ``compensation_time_constant`` (s) at the servo ``period`` (s) and the pinned-mode
    frequency of ``drive``); a failing stability limit is tolerated when
    ``allow_unstable_gains``.
    """
    t1, eig_min = check_design_tests(A, v0, W)
    for name, vec in (("g_v", g_v), ("b_des", b_des)):
        if vec is not None and np.asarray(vec, dtype=np.float64).size != 3:
            raise SequenceError(f"{name}: expected 3 values, got {np.asarray(vec).size}")
    try:
        rep = stability_report(
            np.asarray(A, dtype=np.float64).reshape(3, 3),
            J,
            max_stable_gain,
            controller,
            g_v=None if g_v is None else np.asarray(g_v, dtype=np.float64),
            b_des=None if b_des is None else np.asarray(b_des, dtype=np.float64),
            nac_space=nac_space,
            nac_admittance=nac_admittance,
            compensation_time_constant=compensation_time_constant,
            period=period,
            drive=drive,
        )
    except StabilityError as exc:
        raise StrategyRejectedError("force-feedback stability limit", str(exc)) from exc
    result = StrategyCheck(
        t1=t1,
        eig_min=eig_min,
        g_tau_diag=tuple(float(x) for x in np.diag(rep.G_tau)),
        max_scale=float(rep.max_scale()),
        stable=rep.passed,
        report=rep,
    )
    if not rep.passed and not allow_unstable_gains:
        fails = "; ".join(
            f"{c.name} = {c.value:.4g} (limit {c.lower:.4g} .. {c.limit:.4g})"
            for c in rep.failures()
        )
        raise StrategyRejectedError(
            "force-feedback stability limit",
            f"{fails}; max_stable_gain = {max_stable_gain}; set allow_unstable_gains to run anyway",
        )
    return result


# ----------------------------------------------------------------------------- detectors


def _positive(value: float, name: str) -> float:
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise SequenceError(f"{name} must be positive and finite, got {value!r}")
    return v


class CompletionDetector:
    """Fires when, averaged over the last ``hold`` s, every fixel force ≥ ``force`` (N) and
    the fixture's net speed ≤ ``speed`` (m/s).

    The average is what a contact at rest shows: under static joint friction a
    force-guided law hunts in three-fixel contact (the joints stick, the command
    winds up, they slip a few micrometres and stick again, a few times a second),
    and the share of two fixels on one face swings with it while both stay loaded
    on average. For the same reason the rest test takes the fixture's velocity as a
    vector: its mean over the window is the net displacement per second, which the
    micro-slips of a hunting contact (and the observer's noise on them) do not add up
    to. A scalar speed is averaged as it comes. ``hold`` = 0 judges each sample alone.
    """

    def __init__(self, force: float, speed: float, hold: float) -> None:
        """Thresholds: ``force`` N per fixel, ``speed`` m/s, ``hold`` s (hold may be 0)."""
        self.force = _positive(force, "completion_force")
        self.speed = _positive(speed, "completion_speed")
        h = float(hold)
        if not (math.isfinite(h) and h >= 0.0):
            raise SequenceError(f"completion_hold must be ≥ 0 s, got {hold!r}")
        self.hold = h
        self._window: deque[tuple[float, NDArray[np.float64], NDArray[np.float64]]] = deque()
        self._sum_f = np.zeros(3)
        self._sum_v: NDArray[np.float64] = np.zeros(1)
        self.held = 0.0

    def reset(self) -> None:
        """Forget the samples seen so far."""
        self._window.clear()
        self._sum_f = np.zeros(3)
        self._sum_v = np.zeros(1)
        self.held = 0.0

    def update(self, dt: float, fixel_forces: ArrayLike, speed: float | ArrayLike) -> bool:
        """Add one sample ``dt`` s long; True once the window of ``hold`` s is full and its
        means meet the thresholds. ``speed``: the fixture's speed (m/s, ≥ 0) or its planar
        velocity (m/s, a vector). A non-finite sample empties the window."""
        f = np.asarray(fixel_forces, dtype=np.float64).reshape(-1)
        v = np.asarray(speed, dtype=np.float64).reshape(-1)
        d = float(dt)
        if not (all_finite(f) and all_finite(v)):
            self.reset()
            return False
        if f.shape != self._sum_f.shape or v.shape != self._sum_v.shape:
            self.reset()
            self._sum_f, self._sum_v = np.zeros(f.shape), np.zeros(v.shape)
        self._window.append((d, d * f, d * v))
        self._sum_f = self._sum_f + d * f
        self._sum_v = self._sum_v + d * v
        self.held += d
        # drop the oldest samples while the rest still spans the hold time
        while len(self._window) > 1 and self.held - self._window[0][0] >= self.hold - 1e-12:
            d0, f0, v0 = self._window.popleft()
            self._sum_f = self._sum_f - f0
            self._sum_v = self._sum_v - v0
            self.held -= d0
        if self.held < self.hold - 1e-12 or self.held <= 0.0:
            return False
        mean_f = self._sum_f / self.held
        net = float(np.linalg.norm(self._sum_v / self.held))
        return bool(np.all(mean_f >= self.force) and net <= self.speed)


class ChatterDetector:
    """Sign-reversal rate and RMS of the first differences of the sensed wrench.

    Over a sliding window of ``window`` s, for each wrench component the first
    differences d_k = f_k − f_{k−1} are formed; a reversal is a sign change of
    consecutive differences. A window shows chatter when, on some component, the
    reversal rate (Hz) ≥ ``rate`` and the RMS of d exceeds ``amplitude`` (N, or
    N·m for a moment); the detector fires once that has held for ``hold`` s more:
    a sustained oscillation well above the sensor noise, as contact chatter
    makes, and not the bounce and ring-down of an impact (≈ 0.35 s on the plant
    at the default approach speed).
    """

    def __init__(
        self, window: float, rate: float, amplitude: float, dt: float, hold: float | None = None
    ) -> None:
        """``window`` s, ``rate`` Hz, ``amplitude`` N per sample difference, sample ``dt`` s;
        ``hold`` s the windows must keep showing chatter (default: one window)."""
        self.window = _positive(window, "chatter_window")
        self.rate = _positive(rate, "chatter_rate")
        self.amplitude = _positive(amplitude, "chatter_amplitude")
        self.dt = _positive(dt, "dt")
        self.n = max(3, int(round(self.window / self.dt)))
        h = self.window if hold is None else float(hold)
        if not (math.isfinite(h) and h >= 0.0):
            raise SequenceError(f"chatter_hold must be ≥ 0 s, got {hold!r}")
        self.hold = h
        self._hold_n = int(round(h / self.dt))
        self._buf: deque[FloatArray] = deque(maxlen=self.n)
        # the window's first differences, their signs and the reversals between
        # consecutive ones, kept as samples arrive (the reversal counts exactly)
        self._diffs: deque[FloatArray] = deque(maxlen=self.n - 1)
        self._last_sign: FloatArray | None = None
        self._flags: deque[NDArray[np.bool_]] = deque(maxlen=self.n - 2)
        self._reversals: NDArray[np.int64] | None = None
        #: consecutive samples whose window showed chatter
        self.persisted = 0
        self.reversal_rate: FloatArray = np.zeros(0)
        self._rms: FloatArray | None = np.zeros(0)

    def reset(self) -> None:
        """Empty the window."""
        self._buf.clear()
        self._diffs.clear()
        self._flags.clear()
        self._last_sign = None
        self._reversals = None
        self.persisted = 0
        self.reversal_rate = np.zeros(0)
        self._rms = np.zeros(0)

    @property
    def diff_rms(self) -> FloatArray:
        """RMS of the first differences per component over the last full window (N, N·m)."""
        if self._rms is None:
            d = np.asarray(self._diffs)
            self._rms = np.asarray(np.sqrt(np.mean(d * d, axis=0)), dtype=np.float64)
        return self._rms

    def mean(self) -> FloatArray | None:
        """The mean wrench over the window (the load the chattering contact carries on
        average), None while it is empty."""
        if not self._buf:
            return None
        return np.asarray(np.mean(np.asarray(self._buf), axis=0), dtype=np.float64)

    def update(self, f_e: ArrayLike) -> bool:
        """Add one wrench sample (N, N·m); True if the full window shows chatter."""
        x = np.asarray(f_e, dtype=np.float64).reshape(-1).copy()
        if self._buf and self._buf[-1].shape != x.shape:
            self.reset()
        if self._buf:
            d = x - self._buf[-1]
            sign = np.sign(d)
            if self._last_sign is not None:
                flag = sign * self._last_sign < 0
                if self._reversals is None:
                    self._reversals = np.zeros(x.shape, dtype=np.int64)
                if len(self._flags) == self._flags.maxlen:
                    self._reversals -= self._flags[0]
                self._flags.append(flag)
                self._reversals += flag
            self._diffs.append(d)
            self._last_sign = sign
        self._buf.append(x)
        if len(self._buf) < self.n or self._reversals is None:
            return False
        span = (len(self._diffs) - 1) * self.dt
        self.reversal_rate = np.asarray(self._reversals / span, dtype=np.float64)
        self._rms = None
        fast = self.reversal_rate >= self.rate
        hit = bool(fast.any()) and bool(np.any(fast & (self.diff_rms > self.amplitude)))
        self.persisted = self.persisted + 1 if hit else 0
        return hit and self.persisted > self._hold_n


# ----------------------------------------------------------------------------- sequences


@dataclass(frozen=True)
class StepSpec:
    """One step: ``name``, ``kind`` (hold | align | insert | done), ``duration`` (s),
    ``timeout`` (s, align and insert; None = the sequencer's ``timeout`` parameter).

    An insert step runs the force strategy with the nominal twist of the peg-in-slot
    insertion strategy (:class:`fg_nodes.core.peg.PegInsertion`) and ends when that
    strategy has named the peg on the slot's floor.

    ``duration``: how long a hold lasts; on an align step, a duration > 0 runs the
    force strategy for that long without the completion check (to let it settle at
    its equilibrium after an earlier align step completed), the failure detectors
    still armed, and at its end asks every fixel force, averaged over the step, to be
    ≥ the completion force (else the sequence fails naming the fixel);
    0 (default) ends the align
    step on completion. An align step takes a duration or a timeout, not both.
    """

    name: str
    kind: str
    duration: float = 0.0
    timeout: float | None = None


@dataclass(frozen=True)
class SequenceSpec:
    """A named list of steps."""

    name: str
    steps: tuple[StepSpec, ...]


def sequence_from_dict(data: Any, source: str = "sequence") -> SequenceSpec:
    """Build a SequenceSpec from parsed YAML; SequenceError names the bad step and field."""
    if not isinstance(data, dict) or not isinstance(data.get("steps"), list) or not data["steps"]:
        raise SequenceError(f"{source}: a sequence is a mapping with a non-empty 'steps' list")
    steps = []
    for k, item in enumerate(data["steps"]):
        where = f"{source}: step {k + 1}"
        if not isinstance(item, dict) or "kind" not in item:
            raise SequenceError(f"{where}: a step is a mapping with a 'kind'")
        extra = set(item) - {"name", "kind", "duration", "timeout"}
        if extra:
            raise SequenceError(f"{where}: unknown keys {sorted(extra)}")
        kind = str(item["kind"])
        if kind not in STEP_KINDS:
            raise SequenceError(f"{where}: kind {kind!r} is not one of {', '.join(STEP_KINDS)}")
        try:
            duration = float(item.get("duration", 0.0))
            timeout = None if item.get("timeout") is None else float(item["timeout"])
        except (TypeError, ValueError) as exc:
            raise SequenceError(f"{where}: duration/timeout must be numbers") from exc
        if not (math.isfinite(duration) and duration >= 0.0):
            raise SequenceError(f"{where}: duration must be ≥ 0 s, got {duration}")
        if timeout is not None and not (math.isfinite(timeout) and timeout > 0.0):
            raise SequenceError(f"{where}: timeout must be > 0 s, got {timeout}")
        if kind == "align" and duration > 0.0 and timeout is not None:
            raise SequenceError(
                f"{where}: an align step takes a duration (settle that long) or a timeout"
                " (until completion), not both"
            )
        steps.append(StepSpec(str(item.get("name", kind)), kind, duration, timeout))
    if steps[-1].kind != "done":
        raise SequenceError(f"{source}: the last step must be of kind 'done'")
    return SequenceSpec(str(data.get("name", source)), tuple(steps))


class Phase(enum.Enum):
    """Where the machine is: before start, running a step, or finished."""

    IDLE = "idle"
    RUNNING = "running"
    PAUSED = "paused"
    DONE = "done"
    FAILED = "failed"
    ABORTED = "aborted"


@dataclass(frozen=True)
class TickResult:
    """What the machine decided at one tick: the step to run now and whether it changed."""

    phase: Phase
    step: StepSpec | None
    index: int
    entered: bool
    outcome: str
    reason: str


@dataclass
class SequenceMachine:
    """Steps through a :class:`SequenceSpec`; time in s.

    ``start(t)`` begins step 0; ``update(t, ...)`` (once per tick) moves on when a
    hold's duration is over, an align step completes, or fails; ``step(t)``
    advances by hand; ``abort(reason)`` stops. ``pause(t)`` stops the clock of the
    running step (no detector runs, no step ends) until ``resume(t)``; the time paused
    counts neither towards a step's duration or timeout nor towards ``elapsed``.
    ``outcome`` is "" while running or paused, "converged" (a ``done`` step reached),
    "failed" or "aborted".
    """

    spec: SequenceSpec
    completion: CompletionDetector
    chatter: ChatterDetector
    timeout: float
    force_limit: float
    phase: Phase = Phase.IDLE
    index: int = -1
    step_start: float = 0.0
    start_time: float = 0.0
    outcome: str = ""
    reason: str = ""
    #: what ended a failed sequence: ``force_limit``, ``chatter`` or ``failed`` (others)
    cause: str = ""
    _entered: bool = field(default=False, repr=False)
    #: ∫ fixel forces dt (N·s) and the time (s) summed over the current step
    _step_forces: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3), repr=False)
    _step_time: float = field(default=0.0, repr=False)
    _paused_at: float = field(default=0.0, repr=False)

    def __post_init__(self) -> None:
        """Validate the failure limits (s, N)."""
        _positive(self.timeout, "timeout")
        _positive(self.force_limit, "force_limit")

    @property
    def current(self) -> StepSpec | None:
        """The running (or final) step, None before start."""
        if 0 <= self.index < len(self.spec.steps):
            return self.spec.steps[self.index]
        return None

    @property
    def state(self) -> str:
        """Status ``state``: the current step's name, or the phase when not in a step."""
        if (
            self.phase in (Phase.IDLE, Phase.PAUSED, Phase.FAILED, Phase.ABORTED)
            or self.current is None
        ):
            return self.phase.value
        return self.current.name

    @property
    def active(self) -> bool:
        """True while running or paused (a sequence under way)."""
        return self.phase in (Phase.RUNNING, Phase.PAUSED)

    def start(self, t: float) -> None:
        """Begin the sequence at time ``t`` (s); SequenceError if it is already under way."""
        if self.active:
            raise SequenceError(f"the sequence is already {self.phase.value}")
        self.phase = Phase.RUNNING
        self.outcome = ""
        self.reason = ""
        self.cause = ""
        self.start_time = float(t)
        self._enter(0, t)

    def _enter(self, index: int, t: float) -> None:
        self.index = index
        self.step_start = float(t)
        self._entered = True
        self.completion.reset()
        self.chatter.reset()
        self._step_forces = np.zeros(3)
        self._step_time = 0.0
        st = self.spec.steps[index]
        if st.kind == "done":
            self.phase = Phase.DONE
            self.outcome = "converged"
            self.reason = self.reason or f"sequence {self.spec.name} complete"

    def complete(self, t: float, reason: str) -> None:
        """End the running step as done (an insert step its strategy ended) for ``reason``."""
        if self.phase is not Phase.RUNNING:
            raise SequenceError(f"cannot complete: the sequence is {self.phase.value}")
        self.reason = reason
        self._enter(self.index + 1, t)

    def step(self, t: float) -> str:
        """Advance to the next step by hand; returns its name. SequenceError unless running."""
        if self.phase is not Phase.RUNNING:
            raise SequenceError(f"cannot step: the sequence is {self.phase.value}")
        self.reason = f"stepped by hand out of {self.spec.steps[self.index].name}"
        self._enter(self.index + 1, t)
        return self.spec.steps[self.index].name

    def pause(self, t: float) -> None:
        """Stop the running step's clock at time ``t`` (s); SequenceError unless running."""
        if self.phase is not Phase.RUNNING:
            raise SequenceError(f"cannot pause: the sequence is {self.phase.value}")
        self.phase = Phase.PAUSED
        self._paused_at = float(t)

    def resume(self, t: float) -> None:
        """Run the paused step on from time ``t`` (s); SequenceError unless paused."""
        if self.phase is not Phase.PAUSED:
            raise SequenceError(f"cannot resume: the sequence is {self.phase.value}")
        dt = max(0.0, float(t) - self._paused_at)
        self.step_start += dt
        self.start_time += dt
        self.phase = Phase.RUNNING
        self.completion.reset()
        self.chatter.reset()

    def abort(self, reason: str = "aborted") -> None:
        """Stop the sequence (outcome "aborted"); SequenceError unless running or paused."""
        if not self.active:
            raise SequenceError(f"cannot abort: the sequence is {self.phase.value}")
        self.phase = Phase.ABORTED
        self.outcome = "aborted"
        self.reason = reason

    def fail(self, reason: str, cause: str = "failed") -> None:
        """End the sequence with outcome "failed" for ``reason`` (from outside the detectors,
        e.g. a board that left the graph); a finished sequence keeps its outcome."""
        if self.phase in (Phase.FAILED, Phase.ABORTED, Phase.DONE):
            return
        self._fail(reason, cause)

    def _fail(self, reason: str, cause: str = "failed") -> None:
        self.phase = Phase.FAILED
        self.outcome = "failed"
        self.reason = reason
        self.cause = cause

    def update(
        self,
        t: float,
        dt: float,
        f_e: ArrayLike | None = None,
        fixel_forces: ArrayLike | None = None,
        speed: float | ArrayLike = 0.0,
    ) -> TickResult:
        """One tick at time ``t`` (s) lasting ``dt`` s with the sensed wrench f_e (N, N·m),
        the resolved fixel forces (N) and the fixture speed (m/s) or planar velocity (a
        vector, m/s; see :class:`CompletionDetector`)."""
        if self.phase is Phase.RUNNING:
            st = self.spec.steps[self.index]
            elapsed = t - self.step_start
            if st.kind == "hold" and elapsed >= st.duration - 1e-9:
                self._enter(self.index + 1, t)
            elif st.kind == "insert":
                # ended by the insertion strategy (complete()); the failure detectors armed
                fe = np.zeros(3) if f_e is None else np.asarray(f_e, dtype=np.float64)
                limit = st.timeout if st.timeout is not None else self.timeout
                if not self._wrench_fails(st, fe) and elapsed >= limit - 1e-9:
                    self._fail(f"timeout: step {st.name} ran {elapsed:.3f} s")
            elif st.kind == "align":
                fe = np.zeros(3) if f_e is None else np.asarray(f_e, dtype=np.float64)
                ff = np.full(3, np.nan) if fixel_forces is None else fixel_forces
                limit = st.timeout if st.timeout is not None else self.timeout
                if self._wrench_fails(st, fe):
                    pass  # failed: nothing more to check this tick
                elif self.chatter.update(fe):
                    k = int(np.argmax(self.chatter.reversal_rate))
                    self._fail(
                        f"chatter: wrench component {k} reverses at "
                        f"{self.chatter.reversal_rate[k]:.0f} Hz, RMS step "
                        f"{self.chatter.diff_rms[k]:.3g}",
                        "chatter",
                    )
                elif st.duration > 0.0:
                    ffa = np.asarray(ff, dtype=np.float64)
                    self._step_forces = self._step_forces + float(dt) * ffa
                    self._step_time += float(dt)
                    if elapsed >= st.duration - 1e-9:
                        # the forces the contact held over the step, on average
                        ffa = self._step_forces / max(self._step_time, 1e-12)
                        if all_finite(ffa) and np.all(ffa >= self.completion.force):
                            self._enter(self.index + 1, t)
                        else:
                            lost = [
                                str(i + 1)
                                for i, f in enumerate(ffa)
                                if not f >= self.completion.force
                            ]
                            self._fail(
                                f"step {st.name}: after {st.duration:g} s fixel"
                                f" {', '.join(lost)} below {self.completion.force:g} N on average"
                                f" ({', '.join(f'{f:.3g}' for f in ffa)} N)"
                            )
                elif self.completion.update(dt, ff, speed):
                    self.reason = (
                        f"all fixel forces ≥ {self.completion.force:g} N at rest on average over "
                        f"{self.completion.hold:g} s"
                    )
                    self._enter(self.index + 1, t)
                elif elapsed >= limit - 1e-9:
                    self._fail(f"timeout: step {st.name} ran {elapsed:.3f} s")
        entered = self._entered
        self._entered = False
        return TickResult(self.phase, self.current, self.index, entered, self.outcome, self.reason)

    def _wrench_fails(self, st: StepSpec, fe: FloatArray) -> bool:
        """Fail the step on a non-finite wrench or one above the force limit; whether it
        did."""
        fmag = float(np.hypot(fe[0], fe[1]))
        if not all_finite(fe):
            self._fail(f"non-finite wrench in step {st.name}")
        elif fmag > self.force_limit:
            self._fail(
                f"force limit: |f| = {fmag:.3g} N > {self.force_limit:.3g} N", "force_limit"
            )
        else:
            return False
        return True

    def elapsed(self, t: float) -> float:
        """Time (s) the sequence has run since it started, pauses left out (0 before)."""
        if self.index < 0:
            return 0.0
        if self.phase is Phase.PAUSED:
            t = self._paused_at
        return float(t) - self.start_time


def single_b_des(b: float, fixel_positions: ArrayLike) -> list[float]:
    """The thesis' single B_des ``b`` (N·s/m) as per-axis damping (b, b, b l²).

    l (m) is the farthest fixel's distance from the fixture origin (``fixel_positions``,
    (x, y) pairs in m): on the rotation the same damping acts at that lever
    (N·m·s/rad).
    """
    xy = np.asarray(fixel_positions, dtype=np.float64).reshape(-1, 2)
    if not (np.isfinite(b) and xy.size and all_finite(xy)):
        raise SequenceError(f"b_des: cannot expand {b!r} with fixel positions {xy.tolist()}")
    lever = float(np.max(np.hypot(xy[:, 0], xy[:, 1])))
    return [float(b), float(b), float(b) * lever**2]
