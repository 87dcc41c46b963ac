"""``fg experiment push``: the thesis' friction-rejection push (sections 3.4 and 4.2).

A push rising slowly at the endpoint, along the direction joint 1 moves it, until the arm
moves (:func:`fg_nodes.core.rigs.push_breakaway`), on the thesis robot
(:func:`fg_nodes.loaders.load_thesis_plant_params`, the fitted friction) at Table I's
pose (elbow at 90°, joint 1 moving the fixture along the base's x axis), clear of the
block. Three laws on joint 1, as in Fig. 7–9:

* ``off``: zero motor torque; the push breaks the static friction (Fig. 7);
* ``accommodation``: G_v·G_A at Table I's stable product 1.25 with a low G_v (the
  thesis: "about 15 % of the maximum stable value"; Table I's largest stable G_v is
  250, so 37.5) (Fig. 8; fit observation F3: about half of the open-loop force);
* ``nac``: the same G_A, B_des equal to that G_v, the inner K_v of the sequencer's
  default (Fig. 9; prediction P6: about 20 times less force than accommodation).

Every row reports the push force at breakaway; the ratios are printed beside the
thesis' ("about half", "about 20 times").
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from fg_nodes.core.plant import PlantParams
from fg_nodes.core.rigs import Joint1Law, push_breakaway
from fg_nodes.loaders import build_plant, load_thesis_plant_params

#: Table I's pose: joint 1 at 0, the elbow at 90°, the fixture turned to the base's axes
TABLE_ONE_POSE = (0.0, math.pi / 2, -math.pi)
#: far from the arm: nothing but the push loads the fixture
CLEAR_BLOCK = (5.0, 5.0, 0.0)
#: Table I's largest stable product G_v·G_A and largest stable G_v
STABLE_PRODUCT = 1.25
STABLE_GAIN = 250.0
LAWS = ("off", "accommodation", "nac")


@dataclass(frozen=True)
class PushRow:
    """One law's push: its gains and the push force (N) at breakaway (None: never moved)."""

    law: Joint1Law
    rate: float
    breakaway_force: float | None
    breakaway_time: float | None


def law(kind: str, *, k_v: float = 126.0, gain_fraction: float = 0.15) -> Joint1Law:
    """The thesis' law ``kind`` on joint 1 at Table I's pose (module docstring)."""
    g_v = gain_fraction * STABLE_GAIN
    g_a = STABLE_PRODUCT / g_v
    if kind == "off":
        return Joint1Law("off")
    if kind == "accommodation":
        return Joint1Law("accommodation", g_v=g_v, g_a=g_a)
    if kind == "nac":
        plant = build_plant(_params())
        h11 = float(plant.arm.inertia(np.array(TABLE_ONE_POSE))[0, 0])
        return Joint1Law("nac", g_a=g_a, b_des=g_v, k_v=k_v, inertia=h11)
    raise ValueError(f"law must be one of {', '.join(LAWS)}, got {kind!r}")


def _params() -> PlantParams:
    return load_thesis_plant_params().replace(
        initial_configuration=TABLE_ONE_POSE, block_pose=CLEAR_BLOCK
    )


def run_push(
    kinds: Sequence[str] = LAWS, *, rate: float = 0.5, peak: float = 30.0
) -> list[PushRow]:
    """Push once per law at ``rate`` N/s up to ``peak`` N; the rows in ``kinds`` order."""
    rows = []
    for kind in kinds:
        lw = law(kind)
        run = push_breakaway(build_plant(_params()), lw, rate=rate, peak=peak)
        rows.append(PushRow(lw, rate, run.breakaway_force, run.breakaway_time))
    return rows


def push_markdown(rows: Sequence[PushRow]) -> str:
    """The rows as a Markdown table with the ratios the thesis reports."""
    out = [
        "| law | gains | push rate (N/s) | breakaway force (N) | ratio | thesis |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        lw, f = r.law, r.breakaway_force
        same = {x.law.kind: x.breakaway_force for x in rows if x.rate == r.rate}
        off, acc = same.get("off"), same.get("accommodation")
        force = "did not move" if f is None else f"{f:.3f}"
        ratio, thesis = "", ""
        if lw.kind == "accommodation" and f is not None and off:
            ratio, thesis = f"{f / off:.2f} of open loop", "about 0.5 (Fig. 7–8)"
        if lw.kind == "nac" and f and acc is not None:
            ratio, thesis = f"1/{acc / f:.1f} of accommodation", "about 1/20 (Fig. 9)"
        gains = {
            "off": "τ₁ = 0",
            "accommodation": f"G_v {lw.g_v:g}, G_A {lw.g_a:.4g}",
            "nac": f"B_des {lw.b_des:g}, G_A {lw.g_a:.4g}, K_v {lw.k_v:g}",
        }[lw.kind]
        out.append(f"| {lw.kind} | {gains} | {r.rate:g} | {force} | {ratio} | {thesis} |")
    return "\n".join(out) + "\n"
