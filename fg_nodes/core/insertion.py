"""Insertion in the direction of least resistance (the mobile robot paper's "feeling its
way" to the target site, its Fig. 12 surrogate sensing), on the planar contact model.

The hand moves the held object with a commanded twist (ẋ, ẏ, θ̇) through a compliant
wrist: the object's twist is the command plus the wrist's compliance times the contact
wrench on it (the accommodation law of the thesis' eq. 11, A diagonal). The strategy sees
only what the robot has: the object's pose, a rough estimate of the site's place (``site
guess``, as from a camera before the object occludes it) and, every step, the contact
state estimated from the force/torque reading (:func:`fg_nodes.core.contact_state.estimate`).

Every step it commands the insertion direction (down, at ``speed``) with what would push
into the estimated contacts taken out (each contact normal's inward component removed
but for a ``preload`` share that keeps the contact loaded: the direction of least
resistance), a slide while a corner sits on the surface (state 1: away from that corner,
over the slot, or towards the site guess when the object lies flat on the surface), and a
turn of the object back to the site's orientation. It stops when the estimator has named
state 5 (the object on the slot's floor) in four fifths of the last ``settle_steps``
steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from fg_nodes.core.contact_state import (
    ContactEstimate,
    FloatArray,
    Peg,
    PegAtSite,
    _cross,
    estimate,
)

__all__ = ["InsertionRun", "InsertionStrategy", "insert", "true_state", "wrist_step"]


@dataclass
class InsertionRun:
    """What :func:`insert` did, one row per step: the object's pose (x, y, θ), the true
    and the estimated contact state, the largest contact force (N); ``inserted``: the
    object reached the floor and the estimator said so; ``steps`` taken."""

    poses: list[tuple[float, float, float]] = field(default_factory=list)
    true_states: list[int] = field(default_factory=list)
    estimated: list[int] = field(default_factory=list)
    max_force: list[float] = field(default_factory=list)
    inserted: bool = False

    @property
    def steps(self) -> int:
        """Steps taken."""
        return len(self.poses)


def true_state(model: PegAtSite, contacts: list[tuple[FloatArray, FloatArray]]) -> int:
    """The state the contact model's contacts make (for the record; the strategy never
    sees it)."""
    if not contacts:
        return 0
    floor = -model.site.D
    on_floor = [r for r, _ in contacts if abs(float(r[1]) - floor) < 2e-3]
    if len(on_floor) >= 2:
        return 5
    if all(float(r[1]) > -2e-3 for r, _ in contacts):
        return 1  # on the surface (a corner, or the bottom over the slot's edge)
    if len(contacts) >= 2:
        return 4
    # one contact below the surface: a corner pushed across by a wall, or an edge
    ((_, f),) = contacts
    return 3 if abs(float(f[0])) >= abs(float(f[1])) else 2


@dataclass(frozen=True)
class InsertionStrategy:
    """The strategy's command from one estimate (module docstring): ``speed`` (m/s) down,
    ``slide`` (m/s) along the surface, ``turn_gain`` (1/s) back to θ = 0, ``preload``
    (the share of a push into a contact kept), ``settle_steps`` (the window of the stop
    rule), ``feel`` (false: ignore the estimate, straight down)."""

    site_guess: float
    speed: float = 0.05
    slide: float = 0.01
    turn_gain: float = 2.0
    preload: float = 0.2
    settle_steps: int = 20
    feel: bool = True

    def command(self, e: ContactEstimate, p: FloatArray, theta: float, width: float) -> FloatArray:
        """The commanded twist (ẋ, ẏ, θ̇) for estimate ``e`` of the object (``width`` m)
        at pose (p, θ)."""
        v = np.array([0.0, -self.speed])
        for normal in e.normals if self.feel else ():
            n = np.asarray(normal, dtype=np.float64)
            into = float(v @ n)
            if into < 0.0:  # keep ``preload`` of it, so the contact stays loaded
                v = v - (1.0 - self.preload) * into * n
        if self.feel and e.state == 1 and e.points:
            # a corner on the surface: the slot lies past the object's other corner when the
            # contact is at a corner, else (the object flat on the surface) towards the guess
            off = float(p[0]) - e.points[0][0]
            way = np.sign(off) if abs(off) > 0.25 * width else np.sign(self.site_guess - p[0])
            v[0] += self.slide * float(way)
        return np.array([v[0], v[1], -self.turn_gain * theta])

    def done(self, estimated: list[int]) -> bool:
        """Whether the estimates so far (oldest first) end the insertion: four fifths of
        the last ``settle_steps`` name state 5."""
        recent = estimated[-self.settle_steps :]
        return len(recent) == self.settle_steps and recent.count(5) >= 0.8 * self.settle_steps


def wrist_step(
    peg: Peg,
    contacts: list[tuple[FloatArray, FloatArray]],
    p: FloatArray,
    theta: float,
    command: FloatArray,
    compliance: tuple[float, float],
    dt: float,
) -> tuple[FloatArray, float, FloatArray]:
    """One step ``dt`` (s) of the compliant wrist: the object's twist is ``command`` plus
    ``compliance`` (m/s per N, rad/s per N·m) times the wrench of ``contacts`` (point,
    force on the object) about the centre of ``peg`` at pose (p, θ); returns the new pose
    and the twist."""
    _, _, c = peg.frame(p, theta)
    wf = np.sum([f for _, f in contacts], axis=0) if contacts else np.zeros(2)
    wm = sum(_cross(r - c, f) for r, f in contacts) if contacts else 0.0
    twist = np.array(
        [
            command[0] + compliance[0] * wf[0],
            command[1] + compliance[0] * wf[1],
            command[2] + compliance[1] * wm,
        ]
    )
    return p + dt * twist[:2], theta + dt * float(twist[2]), twist


def insert(
    model: PegAtSite,
    start: ArrayLike,
    theta0: float,
    site_guess: float,
    *,
    speed: float = 0.05,
    slide: float = 0.01,
    turn_gain: float = 2.0,
    compliance: tuple[float, float] = (2e-4, 5e-3),
    dt: float = 0.002,
    max_steps: int = 6000,
    settle_steps: int = 20,
    preload: float = 0.2,
    feel: bool = True,
    noise: tuple[float, float] = (0.0, 0.0),
    seed: int = 0,
) -> InsertionRun:
    """Insert ``model``'s object from pose (``start``, ``theta0``) into its site, knowing
    the site's x only as ``site_guess`` (m), with :class:`InsertionStrategy` (``speed``,
    ``slide``, ``turn_gain``, ``preload``, ``settle_steps``, ``feel``) and the wrist of
    :func:`wrist_step` (``compliance``, steps of ``dt`` s); ``noise``: the reading's white
    noise (N, N·m); the estimator is told the site's depth and the friction. The
    ``contact_insert`` graph runs the same loop as boards."""
    rng = np.random.default_rng(seed)
    peg, site = model.peg, model.site
    strategy = InsertionStrategy(site_guess, speed, slide, turn_gain, preload, settle_steps, feel)
    p = np.asarray(start, dtype=np.float64).reshape(2).copy()
    th = float(theta0)
    run = InsertionRun()
    twist = np.array([0.0, -speed, 0.0])
    for _ in range(int(max_steps)):
        F, M = model.reading(p, th, twist[:2])
        contacts = model.contacts_found
        run.poses.append((float(p[0]), float(p[1]), th))
        run.true_states.append(true_state(model, contacts))
        run.max_force.append(max((float(np.hypot(*f)) for _, f in contacts), default=0.0))
        Fn = F + noise[0] * rng.standard_normal(2)
        Mn = M + noise[1] * float(rng.standard_normal())
        e = estimate(
            Fn,
            Mn,
            peg,
            p,
            th,
            site_depth=site.D,
            friction_angle=math.atan(model.mu),
            force_noise=max(noise[0], 0.5),
            moment_noise=max(noise[1], 0.05),
        )
        run.estimated.append(e.state)
        if strategy.done(run.estimated):
            run.inserted = True
            break
        cmd = strategy.command(e, p, th, peg.w)
        p, th, twist = wrist_step(peg, contacts, p, th, cmd, compliance, dt)
    return run
