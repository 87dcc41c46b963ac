"""The thesis' impedance test (section 4.4, Fig. 10-15): NAC against its ideal response.

Joints 1 and 2 get a desired stiffness K_des and damping B_des (joint 4 held) under NAC and
under accommodation (the same law on the motors directly), at Table I's pose (elbow at
90°), on the thesis robot's friction, while an arbitrary push acts at the endpoint
(:func:`fg_nodes.core.rigs.impedance_push`). The ideal response is what a passive system
of the model inertia H, K_des and B_des does under the *sensed* endpoint forces,
integrated with fourth-order Runge-Kutta as the thesis' C program did
(:func:`ideal_response`); the runs are compared with it in the bag's joint angles.

Cases (section 4.4): ``both`` (K_des 6, B_des 20, Fig. 10-11), ``damping`` (K_des 0,
Fig. 12-13), ``stiffness`` (B_des 0, Fig. 14-15).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from fg_nodes.core.plant.plant import ExternalPush
from fg_nodes.core.rigs import ImpedanceLaw, ImpedanceRun, impedance_push
from fg_nodes.loaders import build_plant, load_thesis_plant_params
from fg_nodes.push import CLEAR_BLOCK, TABLE_ONE_POSE

FloatArray = NDArray[np.float64]

__all__ = ["CASES", "ideal_response", "impedance_law", "impedance_once", "read_impedance_bag"]

#: case -> (K_des, B_des) on joints 1 and 2 (N·m/rad, N·m·s/rad)
CASES: dict[str, tuple[float, float]] = {
    "both": (6.0, 20.0),
    "damping": (0.0, 20.0),
    "stiffness": (6.0, 0.0),
}
#: the arbitrary push: from 0.5 s rising at 8 N/s to 4 N, held 1 s, then let go
PUSH = ExternalPush(0.5, 8.0, 4.0, 1.0, (0.6, 0.8), (0.0, 0.0))
DURATION_S = 8.0


def impedance_law(kind: str, case: str, inertia: FloatArray) -> ImpedanceLaw:
    """The law ``kind`` (``nac`` | ``accommodation``) of ``case`` (module docstring)."""
    k, b = CASES[case]
    h = ((float(inertia[0, 0]), float(inertia[0, 1])), (float(inertia[1, 0]), float(inertia[1, 1])))
    if kind not in ("nac", "accommodation"):
        raise ValueError(f"kind must be nac or accommodation, got {kind!r}")
    return ImpedanceLaw(kind, (k, k), (b, b), inertia=h)  # type: ignore[arg-type]


def impedance_once(kind: str, case: str, *, duration: float = DURATION_S) -> ImpedanceRun:
    """One push of ``case`` under law ``kind``, ``duration`` s long."""
    plant = build_plant(
        load_thesis_plant_params().replace(
            initial_configuration=TABLE_ONE_POSE, block_pose=CLEAR_BLOCK
        )
    )
    inertia = plant.arm.inertia(np.array(TABLE_ONE_POSE))[:2, :2]
    return impedance_push(plant, impedance_law(kind, case, inertia), PUSH, duration=duration)


def write_impedance_bag(
    run: ImpedanceRun, path: Path, *, law: str | None = None, case: str | None = None
) -> Path:
    """Record ``run``: encoder angles on ``/joint_states``, the sensed wrench (base, about
    the fixture origin) on ``/jr3/wrench``, the push on ``/plant/push``. With the ``law``
    and the ``case`` (of :data:`CASES`) that made it, the bag's metadata records the law,
    K_des and B_des, so ``fg bag report`` compares the run with its ideal response."""
    from fg_nodes.push import new_rig_bag, write_joint_state, write_planar_wrench

    topics = {
        "/joint_states": "sensor_msgs/msg/JointState",
        "/jr3/wrench": "geometry_msgs/msg/WrenchStamped",
        "/plant/push": "geometry_msgs/msg/WrenchStamped",
    }
    dx, dy = run.direction
    custom: dict[str, str] = {}
    if law is not None:
        custom["law"] = law
    if case is not None:
        k, b = CASES[case]
        custom.update(case=case, k_des=repr(k), b_des=repr(b))
    with new_rig_bag(path, topics, "impedance", **custom) as w:
        for k, t in enumerate(run.t):
            ns = int(round(float(t) * 1e9))
            stamp = write_joint_state(w, "/joint_states", ns, run.q[k])
            write_planar_wrench(w, "/jr3/wrench", stamp, ns, run.sensed[k])
            p = float(run.push[k])
            write_planar_wrench(w, "/plant/push", stamp, ns, (dx * p, dy * p, 0.0))
    return Path(path)


def read_impedance_bag(bag: Path) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(t s, q rad (n, 3), sensed wrench (n, 3)) of an impedance bag, one row per tick."""
    import fg_msgs_py
    from fg_nodes.analysis.compare import messages_by_topic

    topics = messages_by_topic(bag)
    if "/joint_states" not in topics or "/jr3/wrench" not in topics:
        raise ValueError(f"{bag}: not an impedance bag (no /joint_states and /jr3/wrench)")
    wr = dict(topics["/jr3/wrench"])
    t, q, f = [], [], []
    for ns, data in topics["/joint_states"]:
        if ns not in wr:
            continue
        js = fg_msgs_py.deserialize(data, "sensor_msgs/msg/JointState")
        ws = fg_msgs_py.deserialize(wr[ns], "geometry_msgs/msg/WrenchStamped").wrench
        t.append(ns / 1e9)
        q.append(list(js.position))
        f.append([ws.force.x, ws.force.y, ws.torque.z])
    return np.array(t), np.array(q), np.array(f)


def ideal_response(
    t: FloatArray, q: FloatArray, sensed: FloatArray, k_des: float, b_des: float
) -> FloatArray:
    """Joints 1, 2 of the passive system H q̈ + B_des q̇ + K_des (q − q0) = Jᵀ f_e under the
    sensed wrench (zero-order hold between samples), from rest at the first sample, by RK4
    (rad, (n, 2)); H is the model inertia at the start pose, J taken at the measured q."""
    from fg_nodes.loaders import load_arm

    arm = load_arm()
    h_inv = np.linalg.inv(arm.inertia(q[0])[:2, :2])
    q0 = q[0, :2].copy()
    x = np.concatenate([q0, np.zeros(2)])
    out = np.empty((len(t), 2))
    out[0] = q0
    for i in range(len(t) - 1):
        dt = float(t[i + 1] - t[i])
        tau = (arm.jacobian(q[i]).T @ sensed[i])[:2]

        def f(s: FloatArray, tau: FloatArray = tau) -> FloatArray:
            acc = h_inv @ (tau - b_des * s[2:] - k_des * (s[:2] - q0))
            return np.concatenate([s[2:], acc])

        k1 = f(x)
        k2 = f(x + 0.5 * dt * k1)
        k3 = f(x + 0.5 * dt * k2)
        k4 = f(x + dt * k3)
        x = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        out[i + 1] = x[:2]
    return out


def oscillation_frequency(t: FloatArray, x: FloatArray, after: float) -> float | None:
    """Hz from the zero crossings of ``x`` (about its mean) after time ``after``; None with
    fewer than three."""
    sel = t >= after
    y = x[sel] - float(np.mean(x[sel]))
    ts = t[sel]
    idx = np.nonzero(np.signbit(y[1:]) != np.signbit(y[:-1]))[0]
    if len(idx) < 3:
        return None
    crossings = ts[idx]
    return float((len(crossings) - 1) / (2.0 * (crossings[-1] - crossings[0])))


def relative_rms(q: FloatArray, ideal: FloatArray) -> float:
    """RMS of the deviation from the ideal response over the RMS of the ideal's motion."""
    dev = q[:, :2] - ideal
    motion = ideal - ideal[0]
    return float(math.sqrt(np.mean(dev * dev)) / max(math.sqrt(np.mean(motion * motion)), 1e-12))
