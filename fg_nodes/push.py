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
from pathlib import Path
from typing import Any

import numpy as np

from fg_nodes.core.kinematics import ArmModel
from fg_nodes.core.plant import PlantParams
from fg_nodes.core.rigs import Joint1Law, PushRun, push_breakaway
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
    """One law's push: its gains, the push force (N) at breakaway (None: never moved) and
    the bag it was recorded in (None: not recorded)."""

    law: Joint1Law
    rate: float
    breakaway_force: float | None
    breakaway_time: float | None
    bag: Path | None = None


#: topics of a push bag: the plant's truth, as the alignment graph's plant publishes it
PUSH_TOPICS = {
    "/plant/true_joint_states": "sensor_msgs/msg/JointState",
    "/plant/true_wrench": "geometry_msgs/msg/WrenchStamped",
    "/plant/push": "geometry_msgs/msg/WrenchStamped",
}


def new_rig_bag(path: Path, topics: dict[str, str], experiment: str, **custom: str) -> Any:
    """A new :class:`fg_nodes.bag.BagWriter` at ``path`` with ``topics`` (name -> type)
    added, their definitions and hashes from fg_msgs_py: the bag of a rig run. Its
    metadata's ``custom_data`` holds ``experiment`` and ``custom`` (the run's settings)."""
    import fg_msgs_py
    from fg_nodes.bag import BagWriter

    Path(path).parent.mkdir(parents=True, exist_ok=True)
    w = BagWriter(path, custom_data={"experiment": experiment, **custom})
    for topic, type_name in topics.items():
        w.add_topic(
            topic,
            type_name,
            fg_msgs_py.msgdef(type_name),
            type_hash=fg_msgs_py.type_hash(type_name),
        )
    return w


def write_joint_state(
    w: Any,
    topic: str,
    ns: int,
    q: Sequence[float],
    qdot: Sequence[float] = (),
    effort: Sequence[float] = (),
    names: Sequence[str] = ("j1", "j2", "j4"),
) -> Any:
    """Write a rig's joints (default j1, j2, j4: rad, rad/s, N·m) at ``ns`` as a JointState
    on ``topic`` of the bag writer ``w``; returns the stamp, for the tick's other messages."""
    import fg_msgs_py
    from fg_msgs_py.sensor_msgs.msg import JointState
    from fg_nodes.runtime.clock import time_msg

    js = JointState(
        name=list(names),
        position=[float(x) for x in q],
        velocity=[float(x) for x in qdot],
        effort=[float(x) for x in effort],
    )
    js.header.stamp = time_msg(ns)
    w.write(topic, fg_msgs_py.serialize(js), ns)
    return js.header.stamp


def write_planar_wrench(w: Any, topic: str, stamp: Any, ns: int, f: Sequence[float]) -> None:
    """Write the planar wrench (f_x, f_y, m_z; base_link, N, N·m) on ``topic`` of ``w``."""
    import fg_msgs_py
    from fg_nodes.boards._common import wrench_msg

    fx, fy, mz = (float(x) for x in f)
    ws = wrench_msg(stamp, "base_link", (fx, fy, 0.0, 0.0, 0.0, mz))
    w.write(topic, fg_msgs_py.serialize(ws), ns)


def write_push_bag(run: PushRun, path: Path) -> Path:
    """Record ``run`` as a rosbag2 MCAP bag at ``path``: link q, q̇ and motor torque on
    ``/plant/true_joint_states``, the true wrench on the robot and the push force (base
    frame, about the fixture origin) on ``/plant/true_wrench`` and ``/plant/push``."""
    with new_rig_bag(path, PUSH_TOPICS, "push") as w:
        dx, dy = run.direction
        for k, t in enumerate(run.t):
            ns = int(round(float(t) * 1e9))
            stamp = write_joint_state(
                w, "/plant/true_joint_states", ns, run.q[k], run.qdot[k], run.torque[k]
            )
            write_planar_wrench(w, "/plant/true_wrench", stamp, ns, run.wrench[k])
            p = float(run.push[k])
            write_planar_wrench(w, "/plant/push", stamp, ns, (dx * p, dy * p, 0.0))
    return Path(path)


def law(kind: str, arm: ArmModel, *, k_v: float = 126.0, gain_fraction: float = 0.15) -> Joint1Law:
    """The thesis' law ``kind`` on joint 1 at Table I's pose (module docstring); NAC's
    model inertia H₁₁ is ``arm``'s there."""
    g_v = gain_fraction * STABLE_GAIN
    g_a = STABLE_PRODUCT / g_v
    if kind == "off":
        return Joint1Law("off")
    if kind == "accommodation":
        return Joint1Law("accommodation", g_v=g_v, g_a=g_a)
    if kind == "nac":
        h11 = float(arm.inertia(np.array(TABLE_ONE_POSE))[0, 0])
        return Joint1Law("nac", g_a=g_a, b_des=g_v, k_v=k_v, inertia=h11)
    raise ValueError(f"law must be one of {', '.join(LAWS)}, got {kind!r}")


def _params() -> PlantParams:
    return load_thesis_plant_params().replace(
        initial_configuration=TABLE_ONE_POSE, block_pose=CLEAR_BLOCK
    )


def push_once(kind: str, *, rate: float = 0.5, peak: float = 30.0) -> tuple[Joint1Law, PushRun]:
    """One push of law ``kind`` (module docstring) at ``rate`` N/s up to ``peak`` N."""
    plant = build_plant(_params())
    lw = law(kind, plant.arm)
    return lw, push_breakaway(plant, lw, rate=rate, peak=peak)


def run_push(
    kinds: Sequence[str] = LAWS,
    *,
    rate: float = 0.5,
    peak: float = 30.0,
    out_dir: Path | None = None,
) -> list[PushRow]:
    """Push once per law at ``rate`` N/s up to ``peak`` N; the rows in ``kinds`` order.

    With ``out_dir`` each run is recorded in ``out_dir/<law>_rate<rate>``
    (:func:`write_push_bag`)."""
    rows = []
    for kind in kinds:
        lw, run = push_once(kind, rate=rate, peak=peak)
        bag = None
        if out_dir is not None:
            bag = write_push_bag(run, Path(out_dir) / f"{kind}_rate{rate:g}")
        rows.append(PushRow(lw, rate, run.breakaway_force, run.breakaway_time, bag))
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
