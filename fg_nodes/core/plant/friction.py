"""Joint friction with true sticking: Coulomb + viscous + static breakaway.

Each drive's motor inertia carries the friction of its joint.  A regularised
(smooth) friction law lets a body creep under any torque; this one does not.
It is a two-state machine evaluated once per integration substep:

* **stuck** (velocity exactly 0): friction balances the net applied torque
  ``τ_n`` as long as ``|τ_n| <= τ_s`` (static friction), so the velocity stays
  exactly zero — no creep.  When ``|τ_n| > τ_s`` the joint breaks away and
  slides with Coulomb friction ``−sign(τ_n)·τ_c``.
* **sliding**: friction is ``−sign(v)·τ_c − b·v``.  If friction would change
  the velocity's sign, the motion has stopped inside this substep: the
  velocity is set to exactly 0 and the state becomes stuck (the next substep
  re-checks breakaway against ``τ_s``).  If the applied torque alone reverses
  the motion, the body passes through rest and stays there unless
  ``|τ_n| > τ_s``.  With all friction coefficients zero the update is the
  plain frictionless one (no energy is lost at velocity reversals).

This is the velocity-level (impulse) form of the Karnopp model with a zero
velocity band; it is exact at rest and first order in the substep while sliding.
All torques in N·m, velocities in rad/s, inertia in kg·m², ``dt`` in s.
"""

from __future__ import annotations

import math


def friction_velocity_update(
    v: float,
    stuck: bool,
    tau_net: float,
    inertia: float,
    dt: float,
    coulomb: float,
    static: float,
    viscous: float,
) -> tuple[float, bool, float]:
    """Advance one substep of a body with friction; return (v_new, stuck_new, friction_torque).

    ``tau_net`` is every torque on the body except friction (N·m), ``inertia`` its
    inertia (kg·m²).  ``friction_torque`` is the friction actually applied over the
    substep (N·m), equal to ``−tau_net`` while stuck.
    """
    if stuck:
        if abs(tau_net) <= static:
            return 0.0, True, -tau_net
        f = -math.copysign(coulomb, tau_net)
        v_new = (tau_net + f) * dt / inertia
        return v_new, False, f
    if v == 0.0:
        # sliding state at exactly zero speed (e.g. after a reset): decide like stuck
        if abs(tau_net) <= static:
            return 0.0, True, -tau_net
        f = -math.copysign(coulomb, tau_net)
        return (tau_net + f) * dt / inertia, False, f
    v_free = v + tau_net * dt / inertia
    if v_free * v <= 0.0:
        # the applied torque alone reverses the motion within this substep: the body
        # passes through rest, where static friction decides whether it stays there
        if abs(tau_net) <= static:
            return 0.0, True, -v * inertia / dt - tau_net
        f = -math.copysign(coulomb, v_free)
        v_new = v_free + f * dt / inertia
        if v_new * v_free <= 0.0:
            return 0.0, True, -v * inertia / dt - tau_net
        return v_new, False, f
    f = -math.copysign(coulomb, v) - viscous * v
    v_new = v_free + f * dt / inertia
    if v_new * v <= 0.0:
        # friction stopped the body within the substep: it sticks exactly at rest
        return 0.0, True, -v * inertia / dt - tau_net
    return v_new, False, f
