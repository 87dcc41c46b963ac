"""The second paper's insertion strategy on the AdeptOne: a rectangular peg into a slot.

With the plant's ``slot`` environment the fixture carries a chamfer-free rectangular peg
(``peg_size`` w × h; the middle of its tip face at ``peg_pose``'s (x, y) in the fixture
frame, its axis from tip to root at ``peg_pose``'s angle), and a slot (``slot_size``
W × D) waits at ``slot_pose`` in ``base_link``: the middle of its mouth and the angle of
the slot frame, whose y axis points out of the slot. The contacts are those of the
contact-state model (:class:`fg_nodes.core.contact_state.PegAtSite`) in the slot frame.

:class:`PegInsertion` is the sequencer's ``insert`` step: every ``every`` ticks it takes
the peg's pose from the arm's kinematics and the JR3's wrench, names the contact state
(:func:`fg_nodes.core.contact_state.estimate`, in the slot frame as the robot believes it
to be: ``slot_guess``), and gives the nominal twist of the fixture origin that
:class:`fg_nodes.core.insertion.InsertionStrategy` commands: into the slot in the direction
of least resistance. The sequencer runs it through the thesis' force strategy, v_cmd =
v0 + A f_e, with a diagonal A (``compliance``), under accommodation or NAC; ``feel``
false is the strategy without the estimate (straight down the slot's axis: the thesis'
own way, a constant nominal twist). The step ends when four fifths of the last
``settle_steps`` estimates name state 5, the peg on the slot's floor.

Units: m, rad, N, N·m, s; planar poses (x, y, θ) in ``base_link``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from fg_nodes.core.contact_state import ContactEstimate, FloatArray, Peg, _cross, _rot, estimate
from fg_nodes.core.insertion import InsertionStrategy

__all__ = ["PegInsertion"]


@dataclass
class PegInsertion:
    """The insert step's state and law (module docstring).

    ``peg_size`` (w, h) and ``peg_pose`` (tip-face middle x, y in the fixture frame; the
    axis's angle) as the plant has them; ``slot_guess`` (mouth x, y, frame angle) where the
    robot believes the slot is; ``slot_depth``; ``friction`` the estimator's μ;
    ``compliance`` (m/s per N, rad/s per N·m) the diagonal A; ``every`` ticks between
    estimates; the strategy's ``speed``, ``slide``, ``turn_gain``, ``preload``,
    ``settle_steps`` and ``feel``; the reading's ``force_noise`` (N) and
    ``moment_noise`` (N·m). ``estimated``: the states named so far; ``last``: the
    last estimate; ``v0``: the nominal twist in force (base_link, fixture origin)."""

    peg_size: tuple[float, float]
    peg_pose: tuple[float, float, float]
    slot_guess: tuple[float, float, float]
    slot_depth: float
    friction: float = 0.2
    compliance: tuple[float, float] = (2e-3, 2e-2)
    every: int = 10
    speed: float = 0.02
    slide: float = 0.03
    turn_gain: float = 2.0
    preload: float = 0.2
    settle_steps: int = 20
    feel: bool = True
    force_noise: float = 0.1
    moment_noise: float = 0.01
    estimated: list[int] = field(default_factory=list)
    last: ContactEstimate | None = None
    v0: FloatArray = field(default_factory=lambda: np.zeros(3))
    _ticks: int = 0

    def __post_init__(self) -> None:
        """Check the numbers and build the strategy."""
        w, h = self.peg_size
        if not (w > 0.0 and h > 0.0 and self.slot_depth > 0.0 and self.every >= 1):
            raise ValueError(
                f"peg_size {self.peg_size}, slot_depth {self.slot_depth} must be > 0 m and"
                f" every {self.every} ≥ 1 tick"
            )
        if not all(c >= 0.0 and math.isfinite(c) for c in self.compliance):
            raise ValueError(f"compliance {self.compliance} must be ≥ 0")
        self.peg = Peg(w=w, h=h, m=0.0, g=0.0)
        self.strategy = InsertionStrategy(
            site_guess=0.0,
            speed=self.speed,
            slide=self.slide,
            turn_gain=self.turn_gain,
            preload=self.preload,
            settle_steps=self.settle_steps,
            feel=self.feel,
        )
        # the feel-less start: straight down the slot's axis
        self.v0 = self._fixture_twist(np.array([0.0, -self.speed, 0.0]), None)

    @property
    def accommodation(self) -> FloatArray:
        """The diagonal A of the insert step's force strategy."""
        c, r = self.compliance
        return np.diag([c, c, r])

    def peg_in_slot(self, fixture: ArrayLike) -> tuple[FloatArray, float]:
        """The peg's tip-face middle and angle in the believed slot frame, for the
        fixture origin's pose (x, y, θ) in base_link."""
        x, y, th = (float(c) for c in np.asarray(fixture, dtype=np.float64).reshape(3))
        px, py, axis = self.peg_pose
        sx, sy, sa = self.slot_guess
        tip = np.array([x, y]) + _rot(th) @ np.array([px, py])
        return _rot(-sa) @ (tip - np.array([sx, sy])), th + axis - 0.5 * math.pi - sa

    def hand_wrench(self, fixture: ArrayLike, f_e: ArrayLike) -> tuple[FloatArray, float]:
        """The fixture's force on the peg (slot frame) and its moment about the peg root's
        middle, from the wrench the contacts put on the robot (f_x, f_y, m_z about the
        fixture origin, base_link): quasi-statically its opposite."""
        fe = np.asarray(f_e, dtype=np.float64).reshape(3)
        origin = np.asarray(fixture, dtype=np.float64).reshape(3)[:2]
        p_s, theta = self.peg_in_slot(fixture)
        sx, sy, sa = self.slot_guess
        root_s = p_s + _rot(theta) @ np.array([0.0, self.peg.h])
        root = np.array([sx, sy]) + _rot(sa) @ root_s
        m_root = float(fe[2]) + _cross(origin - root, fe[:2])
        return _rot(-sa) @ (-fe[:2]), -m_root

    def _fixture_twist(self, cmd: FloatArray, fixture: ArrayLike | None) -> FloatArray:
        """The fixture origin's twist (base_link) for the tip-face middle's commanded twist
        ``cmd`` (ẋ, ẏ, θ̇ in the slot frame)."""
        sa = self.slot_guess[2]
        v = _rot(sa) @ cmd[:2]
        if fixture is not None:
            th = float(np.asarray(fixture, dtype=np.float64).reshape(3)[2])
            px, py, _ = self.peg_pose
            r = -(_rot(th) @ np.array([px, py]))  # fixture origin - tip
            v = v + float(cmd[2]) * np.array([-r[1], r[0]])
        return np.array([float(v[0]), float(v[1]), float(cmd[2])])

    def estimate_in_base(self) -> ContactEstimate:
        """The last estimate with its points and normals in base_link (ValueError before
        the first)."""
        if self.last is None:
            raise ValueError("no contact estimate yet")
        sx, sy, sa = self.slot_guess
        return self.last.in_frame((sx, sy), sa)

    def tick(self, fixture: ArrayLike, f_e: ArrayLike) -> bool:
        """One control period from the fixture's pose and the sensed wrench; re-estimates
        every ``every`` ticks and updates ``v0``. Returns True once the insertion is over."""
        self._ticks += 1
        if (self._ticks - 1) % self.every:
            return False
        p_s, theta = self.peg_in_slot(fixture)
        F, M = self.hand_wrench(fixture, f_e)
        e = estimate(
            F,
            M,
            self.peg,
            p_s,
            theta,
            site_depth=self.slot_depth,
            friction_angle=math.atan(self.friction),
            force_noise=self.force_noise,
            moment_noise=self.moment_noise,
        )
        self.last = e
        self.estimated.append(e.state)
        if self.strategy.done(self.estimated):
            self.v0 = np.zeros(3)
            return True
        cmd = self.strategy.command(e, p_s, theta, self.peg.w)
        self.v0 = self._fixture_twist(cmd, fixture)
        return False
