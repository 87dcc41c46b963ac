"""Contact states of a rectangular object at a similarly shaped insertion site, and their
estimation from a force/torque reading (the mobile field robot paper, Figs. 5–11,
eq. 22–25).

Planar model, world frame x right, y up (m, N, N·m, rad). The **site** is a slot in a
surface at y = 0: walls at x = x_s ± W/2 and a floor at y = −D. The **object** (a peg) is
a w × h rectangle held at the middle of its top face by the hand, whose force/torque
sensor reads the wrench the hand applies to the object: force F (world axes) and moment
M about the sensor point. The object's pose is its bottom face's middle p and its angle
θ; its weight m g acts at its centre.

The paper's Fig. 5 shows six states of the object at the site; its text does not say
which is which (the figure is not in it). Ours, read from the paper's balance equations
(single contacts in states 1–3 with one friction relation, two contacts in states 4 and 5
with two):

=====  =================================================================================
state  contacts
=====  =================================================================================
0      none: the object in free space
1      a bottom corner of the object on the surface beside the slot (normal +y)
2      the slot's top edge against a side of the object (normal across that side)
3      a bottom corner of the object against a wall of the slot (normal ±x)
4      two points: a bottom corner against one wall and the slot's opposite top edge
       against the object's other side (the wedged, two-point contact)
5      two points: both bottom corners on the slot's floor (the object inserted)
=====  =================================================================================

In every contact the balance of eq. 22–25 holds: F + m g + Σ f_i = 0 and
M + (c − s) × m g + Σ (r_i − s) × f_i = 0, with each contact force f_i inside its friction
cone (|f_t| ≤ tan φ f_n, φ the friction angle; sliding on its edge, f_t / f_n = ± tan φ).

The **estimator** (:func:`estimate`) knows the object's pose (the arm's kinematics), the
site's shape and, roughly, where the site is; from one wrench reading it computes, for
each state, the contact force(s) and point(s) the balance asks for, scores how well
they fit the state (the force inside the state's friction cone, pushing not pulling, the
point on the object's feature of that state, the object deep enough in or out of the
slot) and returns the most likely state, its contact points and a confidence.
:class:`PegAtSite` is the quasi-static contact model that puts an object in each state:
penalty contacts (stiffness per contact) with sliding Coulomb friction against the
object's motion, and the sensor reading that holds the object still.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

__all__ = [
    "FEATURES",
    "STATES",
    "ContactEstimate",
    "ContactStateError",
    "Peg",
    "PegAtSite",
    "Site",
    "contact_point",
    "contact_point_rms",
    "estimate",
    "state_poses",
]

#: the states, by number, with what touches
STATES: dict[int, str] = {
    0: "no contact",
    1: "a corner on the surface beside the site",
    2: "the site's edge against a side of the object",
    3: "a corner against a wall of the site",
    4: "two points: a corner on one wall, the opposite edge on the other side",
    5: "two points: both corners on the site's floor",
}


class ContactStateError(ValueError):
    """A geometry or reading the contact model or the estimator cannot use."""


#: the vertical, up: the normal of the surface and of the site's floor
_UP = np.array([0.0, 1.0])


def _cross(a: FloatArray, b: FloatArray) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def _rot(theta: float) -> FloatArray:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


@dataclass(frozen=True)
class Peg:
    """The object: width ``w``, height ``h`` (m), mass ``m`` (kg)."""

    w: float = 0.1
    h: float = 0.3
    m: float = 2.0
    g: float = 9.81

    def __post_init__(self) -> None:
        """Reject non-physical sizes, naming them."""
        for name in ("w", "h"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0.0):
                raise ContactStateError(f"peg {name} must be > 0 m, got {v!r}")
        if not (math.isfinite(self.m) and self.m >= 0.0):
            raise ContactStateError(f"peg mass must be ≥ 0 kg, got {self.m!r}")

    def frame(self, p: FloatArray, theta: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(R, sensor point, centre) of the object at pose (p, θ)."""
        R = _rot(theta)
        return R, p + R @ np.array([0.0, self.h]), p + R @ np.array([0.0, 0.5 * self.h])

    def corners(self, p: FloatArray, theta: float) -> tuple[FloatArray, FloatArray]:
        """The bottom corners (left, right) at pose (p, θ)."""
        R = _rot(theta)
        return p + R @ np.array([-0.5 * self.w, 0.0]), p + R @ np.array([0.5 * self.w, 0.0])


@dataclass(frozen=True)
class Site:
    """The slot: width ``W`` (≥ the object's), depth ``D`` (m), centred at ``x`` (m)."""

    W: float = 0.104
    D: float = 0.2
    x: float = 0.0

    def __post_init__(self) -> None:
        """Reject non-physical sizes, naming them."""
        for name in ("W", "D"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0.0):
                raise ContactStateError(f"site {name} must be > 0 m, got {v!r}")

    def edges(self) -> tuple[FloatArray, FloatArray]:
        """The slot's top edges (left, right)."""
        return np.array([self.x - 0.5 * self.W, 0.0]), np.array([self.x + 0.5 * self.W, 0.0])


@dataclass
class PegAtSite:
    """The quasi-static contact model: the object at pose (p, θ) at the site, moving with
    ``velocity`` (m/s, the direction its contacts slide), held still by the hand.

    Contacts are penalties of ``stiffness`` (N/m) on the penetration of the object's
    corners into the site's solid (surface, walls, floor) and of the slot's top edges
    into the object, each with sliding Coulomb friction of coefficient ``mu`` against the
    contact's sliding velocity. :meth:`contacts` lists them; :meth:`reading` is the
    wrench (F, M about the sensor) the hand applies to hold the object in balance.
    """

    peg: Peg
    site: Site
    mu: float = 0.2
    stiffness: float = 1.0e5
    #: normal damping (N·s/m) on a contact's approach speed, for a dynamic object
    damping: float = 0.0
    #: the sliding speed (m/s) below which friction grows in proportion to it instead of
    #: at once (0: Coulomb's sign, the quasi-static model)
    slip_velocity: float = 0.0
    contacts_found: list[tuple[FloatArray, FloatArray]] = field(default_factory=list)

    def _solid_push(self, r: FloatArray) -> tuple[float, FloatArray] | None:
        """Penetration depth and outward normal of point ``r`` in the site's solid."""
        xl, xr = self.site.x - 0.5 * self.site.W, self.site.x + 0.5 * self.site.W
        x, y = float(r[0]), float(r[1])
        if y >= 0.0:
            return None
        if xl < x < xr:
            if y > -self.site.D:
                return None
            return -self.site.D - y, np.array([0.0, 1.0])
        # in a block beside the slot: out through the nearer of its top and its wall
        d_top = -y
        d_wall = xl - x if x <= xl else x - xr
        if d_top <= d_wall:
            return d_top, np.array([0.0, 1.0])
        return d_wall, np.array([1.0 if x <= xl else -1.0, 0.0])

    def _at(self, r: FloatArray, p: FloatArray, v: FloatArray, omega: float) -> FloatArray:
        """The velocity of the object's point ``r`` (p moving at v, turning at ω)."""
        if omega == 0.0:
            return v
        return np.asarray(v + omega * np.array([p[1] - r[1], r[0] - p[0]]), dtype=np.float64)

    def contacts(
        self, p: ArrayLike, theta: float, velocity: ArrayLike, omega: float = 0.0
    ) -> list[tuple[FloatArray, FloatArray]]:
        """The contacts (point, force on the object) at pose (p, θ), p moving at
        ``velocity`` and the object turning at ``omega`` (rad/s); also kept in
        ``contacts_found``."""
        p = np.asarray(p, dtype=np.float64)
        v = np.asarray(velocity, dtype=np.float64)
        out: list[tuple[FloatArray, FloatArray]] = []
        for c in self.peg.corners(p, theta):
            hit = self._solid_push(c)
            if hit is not None:
                out.append((c, self._force(hit[0], hit[1], self._at(c, p, v, omega))))
        R = _rot(theta)
        for e in self.site.edges():
            local = R.T @ (e - p)  # the edge in the object's frame (origin bottom middle)
            half = 0.5 * self.peg.w
            if not (0.0 < local[1] < self.peg.h and -half < local[0] < half):
                continue
            # inside the object: pushed out through the nearest of its sides and bottom
            # (n_obj: the force's direction on the object, from that face inwards)
            depth, n_obj = min(
                (float(local[0]) + half, R @ np.array([1.0, 0.0])),
                (half - float(local[0]), R @ np.array([-1.0, 0.0])),
                (float(local[1]), R @ np.array([0.0, 1.0])),
                key=lambda d: d[0],
            )
            # the object's side point at the edge (the edge lies ``depth`` inside it); the
            # force on the object along n_obj, from the side into the object
            point = e - depth * n_obj
            out.append((point, self._force(depth, n_obj, self._at(point, p, v, omega))))
        self.contacts_found = out
        return out

    def _force(self, depth: float, n: FloatArray, v: FloatArray) -> FloatArray:
        fn = self.stiffness * depth
        if self.damping > 0.0:  # a contact pulls not: the damping only slows the approach
            fn = max(0.0, fn - self.damping * float(v @ n))
        t = np.array([-n[1], n[0]])
        vt = float(v @ t)
        if self.slip_velocity > 0.0:
            slip = max(-1.0, min(1.0, vt / self.slip_velocity))
        else:
            slip = 1.0 if vt > 0 else -1.0 if vt < 0 else 0.0
        ft = -self.mu * fn * slip
        return np.asarray(fn * n + ft * t, dtype=np.float64)

    def reading(
        self, p: ArrayLike, theta: float, velocity: ArrayLike = (0.0, -1.0)
    ) -> tuple[FloatArray, float]:
        """The hand's wrench (F in N, M in N·m about the sensor) that holds the object in
        balance with its contacts and its weight at pose (p, θ)."""
        p = np.asarray(p, dtype=np.float64)
        _, s, c = self.peg.frame(p, theta)
        fg = np.array([0.0, -self.peg.m * self.peg.g])
        F = -fg.copy()
        M = -_cross(c - s, fg)
        for r, f in self.contacts(p, theta, np.asarray(velocity, dtype=np.float64)):
            F -= f
            M -= _cross(r - s, f)
        return F, M


@dataclass(frozen=True)
class ContactEstimate:
    """The estimator's answer: the most likely ``state``, its ``points`` (world, m), the
    contact ``forces`` on the object (N) and the contacts' unit ``normals`` (into the
    object), the ``confidence`` (0–1: how far the best state's fit stands above the next
    best's) and every state's ``scores`` (lower fits better; inf: impossible)."""

    state: int
    points: tuple[tuple[float, float], ...]
    forces: tuple[tuple[float, float], ...]
    confidence: float
    scores: dict[int, float]
    normals: tuple[tuple[float, float], ...] = ()

    def in_frame(self, origin: ArrayLike, angle: float) -> ContactEstimate:
        """The estimate with its points, forces and normals in the frame in which the
        estimator's frame has its origin at ``origin`` and is turned by ``angle`` (rad)."""
        o = np.asarray(origin, dtype=np.float64).reshape(2)
        R = _rot(angle)

        def turned(vs: tuple[tuple[float, float], ...]) -> tuple[tuple[float, float], ...]:
            return tuple((float(a), float(b)) for a, b in (R @ np.asarray(v) for v in vs))

        return dataclasses.replace(
            self,
            points=tuple(
                (float(a), float(b)) for a, b in (o + R @ np.asarray(r) for r in self.points)
            ),
            forces=turned(self.forces),
            normals=turned(self.normals),
        )


def _contact_sum(
    F: FloatArray, M: float, peg: Peg, p: FloatArray, theta: float
) -> tuple[FloatArray, FloatArray, FloatArray, float]:
    """(R, sensor point, the contacts' summed force on the object, its moment about the
    sensor) from the hand's wrench (F, M about the sensor) on ``peg`` at pose (p, θ): the
    balance with the object's weight."""
    R, s, c = peg.frame(p, theta)
    fg = np.array([0.0, -peg.m * peg.g])
    return R, s, -(F + fg), -(M + _cross(c - s, fg))


def _residual_score(fx: float, fy: float, m: float, lever: float, noise: float) -> float:
    """A force (fx, fy) and a moment m left unexplained, in units of the reading's noise
    (the moment over ``lever``)."""
    return (float(np.hypot(fx, fy)) / noise) ** 2 + (abs(m) / lever / noise) ** 2


def _cone_excess(f: FloatArray, n: FloatArray, tan_phi: float) -> float:
    """How far force ``f`` lies outside the friction cone about the inward normal ``n``
    (N; 0 inside); a pull counts its whole size."""
    fn = float(f @ n)
    if fn <= 0.0:
        return float(np.hypot(*f))
    return max(0.0, abs(_cross(n, f)) - tan_phi * fn)


def _line_hit(s: FloatArray, f: FloatArray, tau: float, a: FloatArray, d: FloatArray) -> FloatArray:
    """Where the line of action of ``f`` (the points r with (r − s) × f = τ) crosses the
    line a + u d (the point; the nearer end of it when they are parallel)."""
    den = _cross(d, f)
    if abs(den) < 1e-12 * max(1.0, float(np.hypot(*d)) * float(np.hypot(*f))):
        return a
    u = (tau - _cross(a - s, f)) / den
    return np.asarray(a + u * d, dtype=np.float64)


def _sliding(n: FloatArray, tan_phi: float) -> FloatArray:
    """The direction of a contact force with normal ``n`` sliding against insertion: the
    friction along the contact's tangent pushes the object up (none on a horizontal
    tangent's contact, whose normal is vertical: the object moves along it)."""
    t = np.array([-n[1], n[0]])
    if abs(t[1]) < 1e-9:
        return n
    return np.asarray(n + tan_phi * (t if t[1] > 0 else -t), dtype=np.float64)


def estimate(
    F: ArrayLike,
    M: float,
    peg: Peg,
    p: ArrayLike,
    theta: float,
    *,
    site_depth: float,
    surface_y: float = 0.0,
    friction_angle: float = math.atan(0.3),
    force_noise: float = 0.5,
    moment_noise: float | None = None,
    length_scale: float = 0.005,
) -> ContactEstimate:
    """The most likely contact state of ``peg`` at pose (p, θ) from the hand's wrench
    (F in N, M in N·m about the sensor): the site's surface at ``surface_y``, its floor
    ``site_depth`` below (m); ``friction_angle`` (rad) bounds the friction;
    ``force_noise`` (N) and ``moment_noise`` (N·m, default ``force_noise`` × 0.1 m) are
    the reading's noise; ``length_scale`` (m) weighs how far a contact lies from where
    its state puts it, widened by how far the moment's noise moves a force's line of
    action. The site's place along x is not needed.

    The contacts' sum is −(F + m g) and its moment about the sensor follows from M, so a
    single contact lies on one line of action. For states 1 and 3 the contact point is
    where that line crosses the object's bottom face, for state 2 where it crosses a side
    (the estimate, whose error grows with the reading's noise: Fig. 11); its distance
    from the state's own point (a bottom corner; the side at the surface's height) and
    the force's excess over the state's friction cone score the state. States 4 and 5
    have their contact points from the geometry and the two normal forces (with sliding
    friction against insertion in state 4, a shared tangential force inside the cones in
    state 5) from the three balance equations, scored by what is left over. The object's
    depth in the slot scores every state (at the surface for 1, in the slot for 2–4, on
    the floor for 5).
    """
    F = np.asarray(F, dtype=np.float64).reshape(2)
    p = np.asarray(p, dtype=np.float64).reshape(2)
    if not all(math.isfinite(float(x)) for x in (*F, M, *p, theta)):
        raise ContactStateError(f"non-finite reading or pose: F {F}, M {M}, p {p}, θ {theta}")
    if not (force_noise > 0.0 and length_scale > 0.0 and (moment_noise or 1.0) > 0.0):
        raise ContactStateError("force_noise, moment_noise and length_scale must be > 0")
    tan_phi = math.tan(friction_angle)
    R, s, fc, tau = _contact_sum(F, M, peg, p, theta)  # the contacts' force and moment
    size = float(np.hypot(*fc))
    lever = max(peg.h, peg.w)
    corners = peg.corners(p, theta)
    across, up = R @ np.array([1.0, 0.0]), R @ np.array([0.0, 1.0])
    depth = surface_y - min(float(corners[0][1]), float(corners[1][1]))
    fn = force_noise
    mn = 0.1 * force_noise if moment_noise is None else moment_noise
    ls = math.hypot(length_scale, mn / max(size, 1e-9))  # for points from the reading
    lk = length_scale  # for the pose's own geometry (the arm's kinematics)

    def at_surface(corner: FloatArray) -> FloatArray:
        """Where the object's side from ``corner`` meets the surface."""
        return np.asarray(corner + up * ((surface_y - float(corner[1])) / float(up[1])))

    def in_slot(score: float) -> float:
        """The score of a state that needs the object in the slot, above its floor: the
        pose's depth, known from the kinematics, rules the state out when it disagrees."""
        short = max(0.0, lk - depth) + max(0.0, depth - (site_depth - lk))
        return score + (1e3 * short / lk if short > 0.0 else 0.0)

    scores: dict[int, float] = {}
    answers: dict[int, tuple[list[FloatArray], list[FloatArray], list[FloatArray]]] = {}

    def keep(
        state: int,
        score: float,
        points: list[FloatArray],
        forces: list[FloatArray],
        normals: list[FloatArray],
    ) -> None:
        if score < scores.get(state, math.inf):
            scores[state] = score
            answers[state] = (points, forces, normals)

    keep(0, _residual_score(float(fc[0]), float(fc[1]), tau, lever, fn), [], [], [])
    if size > 3.0 * fn:  # a contact force to place
        # the line of action crosses the bottom face (well placed for a force across it:
        # state 1) and each side (for a force across the side: states 2, 3)
        bottom = _line_hit(s, fc, tau, corners[0], across)
        for i, corner in enumerate(corners):
            side = _line_hit(s, fc, tau, corner, up)
            # 1: a corner on the surface, pushed up
            sc = (float(np.hypot(*(bottom - corner))) / ls) ** 2
            sc += (_cone_excess(fc, _UP, tan_phi) / fn) ** 2
            keep(1, sc + (abs(float(corner[1]) - surface_y) / lk) ** 2, [bottom], [fc], [_UP])
            # 3: a corner against the wall beside it, pushed back into the slot
            n = np.array([1.0 if i == 0 else -1.0, 0.0])
            sc = (float(np.hypot(*(side - corner))) / ls) ** 2
            sc += (_cone_excess(fc, n, tan_phi) / fn) ** 2
            keep(3, in_slot(sc), [side], [fc], [n])
            # 2: the site's edge against this side, where the side meets the surface
            if abs(up[1]) > 1e-9:
                n_side = R @ np.array([1.0 if i == 0 else -1.0, 0.0])
                sc = (float(np.hypot(*(side - at_surface(corner)))) / ls) ** 2
                sc += (_cone_excess(fc, n_side, tan_phi) / fn) ** 2
                keep(2, in_slot(sc), [side], [fc], [n_side])

    # 4: a corner against its wall, the slot's opposite edge against the other side
    rhs = np.array([fc[0], fc[1], tau])
    for i, corner in enumerate(corners):
        other = corners[1 - i]
        if abs(up[1]) < 1e-9:
            break
        edge = at_surface(other)
        n1 = np.array([1.0 if i == 0 else -1.0, 0.0])
        n2 = R @ np.array([-1.0 if i == 0 else 1.0, 0.0])
        d1, d2 = _sliding(n1, tan_phi), _sliding(n2, tan_phi)
        A = np.array(
            [[d1[0], d2[0]], [d1[1], d2[1]], [_cross(corner - s, d1), _cross(edge - s, d2)]]
        )
        k, *_ = np.linalg.lstsq(A, rhs, rcond=None)
        k = np.maximum(k, 0.0)
        resid = A @ k - rhs
        sc = _residual_score(float(resid[0]), float(resid[1]), float(resid[2]), lever, fn)
        if k.min() < 3.0 * fn:
            sc += 1e3  # two contacts need two forces
        keep(4, in_slot(sc), [corner, edge], [k[0] * d1, k[1] * d2], [n1, n2])
    # 5: both corners on the floor; a tangential force shared inside both cones
    left, right = corners
    A = np.array(
        [
            [0.0, 0.0, 1.0],
            [1.0, 1.0, 0.0],
            [
                _cross(left - s, _UP),
                _cross(right - s, _UP),
                _cross(0.5 * (left + right) - s, np.array([1.0, 0.0])),
            ],
        ]
    )
    k, *_ = np.linalg.lstsq(A, rhs, rcond=None)
    resid = A @ k - rhs
    sc = _residual_score(float(resid[0]), float(resid[1]), float(resid[2]), lever, fn)
    sc += (max(0.0, -float(k[:2].min())) / fn) ** 2
    sc += (max(0.0, abs(float(k[2])) - tan_phi * float(k[0] + k[1])) / fn) ** 2
    if min(k[0], k[1]) < 3.0 * fn:
        sc += 1e3
    sc += (abs(depth - site_depth) / lk) ** 2
    floor_forces = [np.array([0.5 * k[2], k[0]]), np.array([0.5 * k[2], k[1]])]
    keep(5, sc, [left, right], floor_forces, [_UP, _UP])

    ranked = sorted(scores, key=lambda n: scores[n])
    best = ranked[0]
    gap = scores[ranked[1]] - scores[best] if len(ranked) > 1 else math.inf
    confidence = 1.0 if not math.isfinite(gap) else float(1.0 - math.exp(-0.5 * gap))
    pts, fs, ns = answers[best]
    return ContactEstimate(
        best,
        tuple((float(x[0]), float(x[1])) for x in pts),
        tuple((float(x[0]), float(x[1])) for x in fs),
        confidence,
        scores,
        tuple((float(x[0]), float(x[1])) for x in ns),
    )


#: the object's features a single contact lies on
FEATURES = ("bottom", "left side", "right side")


def contact_point(
    F: ArrayLike, M: float, peg: Peg, p: ArrayLike, theta: float, feature: str
) -> FloatArray:
    """Where a single contact on ``feature`` (one of :data:`FEATURES`) of the object at
    pose (p, θ) lies, from the hand's wrench (F, M about the sensor): the crossing of the
    contact force's line of action with that feature's line (m, world)."""
    if feature not in FEATURES:
        raise ContactStateError(f"feature must be one of {', '.join(FEATURES)}, got {feature!r}")
    pa = np.asarray(p, dtype=np.float64).reshape(2)
    R, s, fc, tau = _contact_sum(np.asarray(F, dtype=np.float64).reshape(2), M, peg, pa, theta)
    left, right = peg.corners(pa, theta)
    if feature == "bottom":
        return _line_hit(s, fc, tau, left, R @ np.array([1.0, 0.0]))
    return _line_hit(
        s, fc, tau, left if feature == "left side" else right, R @ np.array([0.0, 1.0])
    )


def contact_point_rms(
    model: PegAtSite,
    p: ArrayLike,
    theta: float,
    feature: str,
    noise: float,
    *,
    limits: tuple[float, float] = (200.0, 20.0),
    samples: int = 200,
    seed: int = 0,
) -> float:
    """The RMS error (m) of :func:`contact_point` for the single contact of ``model`` at
    pose (p, θ) on ``feature``, with white noise of ``noise`` × the sensor's ``limits``
    (N on each force axis, N·m on the moment) on ``samples`` seeded readings (Fig. 11:
    the noise as a fraction of the sensor's limits)."""
    F, M = model.reading(p, theta)
    found = model.contacts_found
    if len(found) != 1:
        raise ContactStateError(f"the pose has {len(found)} contacts, not one")
    true = found[0][0]
    rng = np.random.default_rng(seed)
    err = np.empty(int(samples))
    for k in range(int(samples)):
        Fn = F + noise * limits[0] * rng.standard_normal(2)
        Mn = M + noise * limits[1] * float(rng.standard_normal())
        err[k] = float(np.hypot(*(contact_point(Fn, Mn, model.peg, p, theta, feature) - true)))
    return float(np.sqrt(np.mean(err**2)))


def state_poses(peg: Peg, site: Site, depth: float = 5e-4) -> dict[int, tuple[FloatArray, float]]:
    """A pose (p, θ) of ``peg`` in each of the six states at ``site``, each contact
    ``depth`` (m) deep: 0 above the slot; 1 tilted over the surface beside it, a corner
    down; 2 tilted in the slot, a side on the slot's right edge; 3 in the slot, the left
    corner on the left wall, leaning away from it; 4 wedged, the left corner on the left
    wall and the right side on the right edge; 5 on the floor. Needs a slot wider than
    the object by less than a tenth of its width, and deeper than a third of its height."""
    clearance = site.W - peg.w
    if not (0.0 < clearance < 0.1 * peg.w) or peg.h / 3.0 > site.D:
        raise ContactStateError(
            f"state_poses needs 0 < W − w < w/10 and D ≥ h/3, got W {site.W}, w {peg.w},"
            f" D {site.D}, h {peg.h}"
        )
    half, mid = 0.5 * peg.w, peg.h / 6.0  # mid: how deep the object is in the slot
    wall = site.x - 0.5 * site.W

    def left_corner_at(x: float, y: float, th: float) -> FloatArray:
        return np.array([x, y]) - _rot(th) @ np.array([-half, 0.0])

    # state 4's tilt: the object spans the slot at the surface with its right side
    th4 = 0.0
    for _ in range(60):  # w cos θ + (mid + w/2 sin θ) sin θ = W + depth
        f = peg.w * math.cos(th4) + mid * math.sin(th4) - (site.W + depth)
        df = -peg.w * math.sin(th4) + mid * math.cos(th4)
        th4 -= f / df
    th1 = -2.0 * depth / half

    # state 2's tilt: the right side crosses the surface ``depth`` past the slot's edge
    def past_edge(th: float) -> float:
        yc = -mid - half * math.sin(th)  # the right corner's height, tilted by −th
        return half * math.cos(th) - yc * math.tan(th) - (0.5 * site.W + depth)

    th2 = 0.0
    for _ in range(60):  # secant steps of 1e-7 rad
        g = past_edge(th2)
        th2 -= g * 1e-7 / (past_edge(th2 + 1e-7) - g)
    return {
        0: (np.array([site.x, 0.2 * peg.h]), 0.0),
        1: (np.array([site.x + 0.5 * site.W + peg.w, depth]), th1),
        2: (np.array([site.x, -mid]), -th2),
        3: (left_corner_at(wall - depth, -mid, -0.02), -0.02),
        4: (left_corner_at(wall - depth, -mid, -th4), -th4),
        5: (np.array([site.x, -site.D - depth]), 0.0),
    }
