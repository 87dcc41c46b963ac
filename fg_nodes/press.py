"""Table I's press (thesis section 3.2): the sensor pressed against a stiff face.

Joint 1 runs accommodation's explicit force-feedback loop
(:func:`fg_nodes.core.rigs.force_feedback_press`) with the thesis' G_v, G_A splits, at a
pose where joint 1's motion is normal to the block face and joint 2's tangent to it, so
the contact loads joint 1 only ("joints 1 and 2 correspond to x and y"). Two fixels
placed symmetrically about the joint-4 axis press on the face, so the plate does not
pivot on the wrist; joint friction is off, so nothing but the drives decides whether the
contact holds (Table I: a product G_v G_A of 2.5 chatters for every split, 1.25 holds).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from fg_nodes.core.plant import Plant, PlantParams
from fg_nodes.core.rigs import PressRun, force_feedback_press
from fg_nodes.loaders import build_plant

__all__ = ["press_once", "table_one", "table_one_plant", "write_press_bag"]

_ZERO3 = (0.0, 0.0, 0.0)


def table_one() -> list[tuple[float, float, str]]:
    """Table I's rows, (G_v N·m·s/rad, G_A rad/(N·m·s), the thesis' response ``stable`` or
    ``unstable``), from ``configs/thesis/claims.yaml``."""
    import yaml

    from fg_nodes.paths import config_path

    doc = yaml.safe_load(config_path("thesis/claims.yaml").read_text())
    rows = doc["stability"]["claims"]["table_one"]["value"]
    return [(float(g_v), float(g_a), str(r)) for g_v, g_a, r in rows]


def table_one_plant(ratio: float | None = None) -> tuple[Plant, np.ndarray]:
    """The plant posed for the press (module docstring) and its joint angles (rad); the
    block's face 0.1 mm from the fixels. ``ratio``: the drives' motor/link inertia ratio
    (default the plant's)."""
    base = PlantParams()
    q1, q2 = 0.0, math.pi / 2
    thf = -math.pi / 2  # fixture x axis along -y of base: the face normal
    q0 = np.array([q1, q2, thf - q1 - q2])
    changes: dict[str, object] = dict(
        initial_configuration=tuple(q0),
        friction_coulomb=_ZERO3,
        friction_static=_ZERO3,
        friction_viscous=_ZERO3,
        fixel_positions=(0.05, 0.0, 0.0, -0.05, 0.0, 0.05),
        block_size=(0.1, 0.16),
        block_pose=(5.0, 5.0, 0.0),
    )
    if ratio is not None:
        changes["drive_inertia_ratio"] = ratio
    probe = build_plant(base.replace(**changes))
    x, y, th = probe.ground_truth().fixture_pose
    r = base.fixel_radius
    lx, ly = -r - 1e-4, -0.08  # block corner in fixture coordinates
    c, s = math.cos(th), math.sin(th)
    changes["block_pose"] = (x + c * lx - s * ly, y + s * lx + c * ly, th)
    return build_plant(base.replace(**changes)), q0


def press_once(
    g_v: float, g_a: float, *, ratio: float | None = None, duration: float = 0.6
) -> PressRun:
    """One press of Table I's rig with joint 1's G_v, G_A."""
    plant, q0 = table_one_plant(ratio)
    return force_feedback_press(plant, q0, g_v=g_v, g_a=g_a, duration=duration)


def write_press_bag(run: PressRun, path: Path) -> Path:
    """Record ``run`` as a rosbag2 MCAP bag: link q on ``/plant/true_joint_states``, the
    true wrench on the robot on ``/plant/true_wrench``, the fixels' normal forces on
    ``/plant/contact_forces`` (a FixelForces view), as the plant node publishes them."""
    import fg_msgs_py
    from fg_msgs_py.views import FixelForces
    from fg_nodes.boards._common import view_msg
    from fg_nodes.push import new_rig_bag, write_joint_state, write_planar_wrench

    topics = {
        "/plant/true_joint_states": "sensor_msgs/msg/JointState",
        "/plant/true_wrench": "geometry_msgs/msg/WrenchStamped",
        "/plant/contact_forces": "std_msgs/msg/Float64MultiArray",
    }
    with new_rig_bag(path, topics, "press") as w:
        for k, t in enumerate(run.t):
            ns = int(round(float(t) * 1e9))
            stamp = write_joint_state(w, "/plant/true_joint_states", ns, run.q[k])
            write_planar_wrench(w, "/plant/true_wrench", stamp, ns, run.wrench[k])
            ff = view_msg(FixelForces, ns, [float(x) for x in run.contact[k]])
            w.write("/plant/contact_forces", fg_msgs_py.serialize(ff), ns)
    return Path(path)
