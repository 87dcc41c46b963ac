"""Point (round fixel) contact against a fixed rectangular block, penalty method.

The block's corner frame ``(x_b, y_b, θ_b)`` is given in ``base_link``; the block
occupies ``[−L_x, 0] × [0, L_y]`` in that frame, so the corner at its origin is the
one the fixels align to (fixels 2, 3 on its +x face, fixel 1 on its −y face).

A fixel is a circle of radius r.  Its penetration is ``r − distance`` to the
rectangle (or ``r + depth`` when the centre is inside).  The normal force is a
spring-damper ``k·p + b·ṗ`` clipped at zero (contacts only push), the tangential
force Coulomb ``μ·f_n`` regularised linearly below the slip speed ``v_ε``.
Lengths m, forces N, velocities m/s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field


@dataclass(frozen=True)
class Block:
    """Fixed rectangular block: corner pose (m, m, rad) in base_link and size (m)."""

    x: float
    y: float
    theta: float
    length_x: float
    length_y: float
    _cos: float = field(init=False, repr=False, compare=False)
    _sin: float = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        """Keep the corner frame's cos θ and sin θ (the block never moves)."""
        object.__setattr__(self, "_cos", math.cos(self.theta))
        object.__setattr__(self, "_sin", math.sin(self.theta))

    def penetration(self, px: float, py: float, radius: float) -> tuple[float, float, float]:
        """Return (penetration m, normal_x, normal_y) for a circle at (px, py) in base_link.

        The normal (unit, base_link) points out of the block towards the circle, i.e.
        along the force the block exerts on the circle.  Penetration ≤ 0 means no contact.
        """
        c, s = self._cos, self._sin
        dxw, dyw = px - self.x, py - self.y
        ux = c * dxw + s * dyw
        uy = -s * dxw + c * dyw
        qx = min(max(ux, -self.length_x), 0.0)
        qy = min(max(uy, 0.0), self.length_y)
        ex, ey = ux - qx, uy - qy
        d2 = ex * ex + ey * ey
        if d2 > 0.0:
            d = math.sqrt(d2)
            pen = radius - d
            nx, ny = ex / d, ey / d
        else:
            faces = (
                (ux + self.length_x, -1.0, 0.0),
                (-ux, 1.0, 0.0),
                (uy, 0.0, -1.0),
                (self.length_y - uy, 0.0, 1.0),
            )
            depth, nx, ny = min(faces, key=lambda f: f[0])
            pen = radius + depth
        return pen, c * nx - s * ny, s * nx + c * ny


def contact_force(
    pen: float,
    nx: float,
    ny: float,
    vx: float,
    vy: float,
    stiffness: float,
    damping: float,
    mu: float,
    slip_velocity: float,
) -> tuple[float, float, float, float]:
    """Penalty force (f_x, f_y) on the fixel in N, with its normal and tangential parts.

    ``pen`` (m) and the unit normal come from :meth:`Block.penetration`; (vx, vy) is the
    fixel's velocity in base_link (m/s).  Returns (f_x, f_y, f_normal ≥ 0, f_tangential).
    """
    if pen <= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    vn = vx * nx + vy * ny
    fn = stiffness * pen - damping * vn
    if fn <= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    tx, ty = -ny, nx
    vt = vx * tx + vy * ty
    ratio = vt / slip_velocity
    ratio = 1.0 if ratio > 1.0 else (-1.0 if ratio < -1.0 else ratio)
    ft = -mu * fn * ratio
    return fn * nx + ft * tx, fn * ny + ft * ty, fn, ft
