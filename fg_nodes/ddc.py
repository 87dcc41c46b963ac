"""``fg experiment ddc``: the mobile field robot paper's position control (its Table 2).

The arm of Table 1 on its compliant vehicle (:mod:`fg_nodes.core.mobile`) holds a fixed
pose while the ground oscillates under the vehicle; the end effector's excursion in the
vehicle frame is measured with and without dynamic disturbance compensation (DDC), at the
paper's base frequencies 0.06, 0.1, 0.5, 1 and 100 Hz, with its 8 kg end-point payload.

The paper's base oscillation has a roll of 11° and a pitch of 2°; the planar model has one
base angle, the one in the arm's plane, and takes the pitch (``PITCH_DEG``): a roll turns
the arm's plane about its own horizontal axis, out of the planar model. The pose held,
``POSE``, is not given in the paper (Fig. 13 shows no arm): shoulder up 45°, elbow −90°,
wrist 45°, the tip 1.44 m out and 0.42 m above the shoulder.

Each run writes a rosbag2 MCAP bag: ``/mobile/joint_states`` (θ1–θ3, rad, rad/s, N·m),
``/mobile/vehicle`` (the vehicle's true x_v, y_v, θ_v, m, rad), ``/mobile/imu``
(sensor_msgs/Imu: the vehicle sensor's attitude, angular rate and linear acceleration),
``/mobile/tip`` and ``/mobile/tip_desired`` (geometry_msgs/PoseStamped, vehicle frame)
and ``/mobile/zmp`` (PoseStamped, world frame: the ZMP's x on the ground line). The
amplitudes are read back from the bag.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from fg_nodes.core.mobile import BaseOscillation, DDCController, MobileArm, MobileParams, simulate

#: the paper's base frequencies (Table 2), Hz
FREQUENCIES = (0.06, 0.1, 0.5, 1.0, 100.0)
#: the in-plane base oscillation: the paper's pitch amplitude, degrees
PITCH_DEG = 2.0
#: the pose held (rad): shoulder, elbow, wrist
POSE = (math.pi / 4, -math.pi / 2, math.pi / 4)
#: time for the ramp-in (1 s) and the controller's own transients to pass, s
SETTLE_S = 4.0


def paper_table2(
    path: Path | str | None = None,
) -> dict[float, tuple[tuple[float, float], tuple[float, float] | None]]:
    """The paper's Table 2 (``configs/mobile/table2.yaml``): base frequency (Hz) -> ((x, y)
    without DDC, (x, y) with DDC or None: "down to simulated sensor resolution"), mm."""
    import yaml

    from fg_nodes.paths import config_path

    p = Path(path) if path is not None else config_path("mobile/table2.yaml")
    try:
        doc = yaml.safe_load(p.read_text())["table2"]
        out = {}
        for f, row in doc.items():
            on, off = row.get("with_ddc"), row["without_ddc"]
            out[float(f)] = (
                (float(off[0]), float(off[1])),
                None if on is None else (float(on[0]), float(on[1])),
            )
    except (OSError, yaml.YAMLError, KeyError, TypeError, IndexError, ValueError) as exc:
        raise ValueError(f"cannot read the paper's Table 2 from {p}: {exc}") from exc
    return out


DDC_TOPICS = {
    "/mobile/joint_states": "sensor_msgs/msg/JointState",
    "/mobile/vehicle": "sensor_msgs/msg/JointState",
    "/mobile/imu": "sensor_msgs/msg/Imu",
    "/mobile/tip": "geometry_msgs/msg/PoseStamped",
    "/mobile/tip_desired": "geometry_msgs/msg/PoseStamped",
    "/mobile/zmp": "geometry_msgs/msg/PoseStamped",
}


@dataclass(frozen=True)
class DdcRow:
    """One run: the base frequency (Hz), DDC on or off, the tip's amplitude (x, y; mm, from
    the bag) and the bag."""

    frequency: float
    ddc: bool
    x_mm: float
    y_mm: float
    bag: Path

    def summary(self) -> str:
        """The run's last summary line."""
        return f"end-effector amplitude: x {self.x_mm:.3g} mm, y {self.y_mm:.3g} mm"


def duration_for(frequency: float, periods: float = 2.0) -> float:
    """The simulated time of a run at ``frequency`` Hz: settling, then ``periods`` periods
    (at least 1 s)."""
    if not frequency > 0.0 or not math.isfinite(frequency):
        raise ValueError(f"the base frequency must be a positive number of Hz, got {frequency}")
    return SETTLE_S + max(periods / frequency, 1.0)


def _pose_msg(stamp: Any, frame: str, x: float, y: float) -> Any:
    from fg_msgs_py.geometry_msgs.msg import PoseStamped

    m = PoseStamped()
    m.header.stamp = stamp
    m.header.frame_id = frame
    m.pose.position.x, m.pose.position.y = float(x), float(y)
    m.pose.orientation.w = 1.0
    return m


def write_ddc_bag(run: Any, path: Path, frequency: float, ddc: bool) -> Path:
    """Record a :class:`fg_nodes.core.mobile.MobileRun` as a bag at ``path``."""
    import fg_msgs_py
    from fg_msgs_py.sensor_msgs.msg import Imu
    from fg_nodes.push import new_rig_bag, write_joint_state
    from fg_nodes.runtime.clock import time_msg

    experiment = f"ddc {'on' if ddc else 'off'} {frequency:g} Hz"
    with new_rig_bag(path, DDC_TOPICS, experiment) as w:
        first = time_msg(0)
        tip_d = _pose_msg(first, "vehicle", *run.tip_d)
        w.write("/mobile/tip_desired", fg_msgs_py.serialize(tip_d), 0)
        for k, t in enumerate(run.t):
            ns = int(round(float(t) * 1e9))
            stamp = write_joint_state(
                w,
                "/mobile/joint_states",
                ns,
                run.q[k, 3:],
                run.v[k, 3:],
                run.tau[k],
                names=("theta1", "theta2", "theta3"),
            )
            write_joint_state(
                w,
                "/mobile/vehicle",
                ns,
                run.q[k, :3],
                run.v[k, :3],
                names=("x_v", "y_v", "theta_v"),
            )
            d, dd, ddd = run.imu[k, :3], run.imu[k, 3:6], run.imu[k, 6:]
            imu = Imu()
            imu.header.stamp = stamp
            imu.header.frame_id = "vehicle"
            imu.orientation.z = math.sin(0.5 * float(d[2]))
            imu.orientation.w = math.cos(0.5 * float(d[2]))
            imu.angular_velocity.z = float(dd[2])
            imu.linear_acceleration.x = float(ddd[0])
            imu.linear_acceleration.y = float(ddd[1])
            w.write("/mobile/imu", fg_msgs_py.serialize(imu), ns)
            tip = _pose_msg(stamp, "vehicle", *run.tip[k])
            w.write("/mobile/tip", fg_msgs_py.serialize(tip), ns)
            zmp = _pose_msg(stamp, "world", float(run.zmp[k]), 0.0)
            w.write("/mobile/zmp", fg_msgs_py.serialize(zmp), ns)
    return Path(path)


def tip_error_from_bag(path: Path) -> tuple[Any, Any]:
    """(t s, tip error (n×2) m) in the vehicle frame, from a ddc bag."""
    import fg_msgs_py
    from fg_nodes.bag import BagReader

    desired: tuple[float, float] | None = None
    ts, rows = [], []
    for topic, type_name, _, data in BagReader(path).messages(
        ["/mobile/tip", "/mobile/tip_desired"]
    ):
        m = fg_msgs_py.deserialize(data, type_name)
        xy = (float(m.pose.position.x), float(m.pose.position.y))
        if topic == "/mobile/tip_desired":
            desired = xy
        else:
            ts.append(m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec)
            rows.append(xy)
    if desired is None or not rows:
        raise ValueError(f"{path}: no /mobile/tip or no /mobile/tip_desired")
    return np.asarray(ts), np.asarray(rows) - np.asarray(desired)


def plot_traces(rows: Sequence[DdcRow], path: Path) -> Path | None:
    """The paper's Fig. 13: the tip's x and y error against time, DDC off and on, one row
    of plots per base frequency run both ways (None if there is none)."""
    freqs = sorted(
        {
            r.frequency
            for r in rows
            if any(o.frequency == r.frequency and o.ddc != r.ddc for o in rows)
        }
    )
    if not freqs:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(freqs), 2, figsize=(10, 2.8 * len(freqs)), squeeze=False)
    for i, f in enumerate(freqs):
        for r in (r for r in rows if r.frequency == f):
            t, e = tip_error_from_bag(r.bag)
            for j in range(2):
                axes[i][j].plot(t, 1e3 * e[:, j], label=f"DDC {'on' if r.ddc else 'off'}", lw=1)
        for j, name in enumerate("xy"):
            ax = axes[i][j]
            ax.set_title(f"{f:g} Hz base oscillation: end-effector {name} error")
            ax.set_xlabel("time (s)")
            ax.set_ylabel("mm")
            ax.axvline(SETTLE_S, color="0.7", lw=0.8, ls="--")
            ax.legend(loc="upper right")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def amplitude_from_bag(path: Path, settle: float = SETTLE_S) -> tuple[float, float]:
    """Half the peak-to-peak of the tip's (x, y) error after ``settle`` s, from a ddc bag, mm.

    Raises :class:`fg_nodes.bag.BagError` for an unreadable bag and ValueError for a bag
    without the tip's topics.
    """
    t, err = tip_error_from_bag(path)
    e = err[t >= settle]
    if not len(e):
        raise ValueError(f"{path}: no /mobile/tip after {settle} s")
    amp = 0.5 * (e.max(axis=0) - e.min(axis=0)) * 1e3
    return float(amp[0]), float(amp[1])


def run_ddc(
    frequency: float,
    ddc: bool,
    bag_path: Path,
    *,
    pitch_deg: float = PITCH_DEG,
    params: MobileParams | None = None,
) -> DdcRow:
    """Run the held pose at base ``frequency`` Hz with DDC on or off, write its bag, and
    read the tip's amplitude back from it."""
    duration = duration_for(frequency)
    arm = MobileArm(params)
    controller = DDCController(arm, np.array(POSE), ddc=ddc)
    # the plant's substep resolves the oscillation: at least 20 substeps per base period
    substeps = max(10, math.ceil(20 * frequency * 1e-3))
    run = simulate(
        arm,
        controller,
        BaseOscillation(math.radians(pitch_deg), frequency),
        duration,
        substeps=substeps,
    )
    write_ddc_bag(run, bag_path, frequency, ddc)
    x, y = amplitude_from_bag(bag_path)
    return DdcRow(frequency, ddc, x, y, Path(bag_path))


def table_markdown(rows: Sequence[DdcRow]) -> str:
    """The runs beside the paper's Table 2 (mm)."""
    lines = [
        "| base Hz | DDC | x (mm) | y (mm) | paper x (mm) | paper y (mm) |",
        "|---|---|---|---|---|---|",
    ]
    paper = paper_table2()
    for r in rows:
        ref_row = paper.get(r.frequency)
        ref = None if ref_row is None else ref_row[1 if r.ddc else 0]
        sx, sy = (
            ("resolution", "resolution")
            if ref_row is not None and ref is None
            else (("–", "–") if ref is None else (f"{ref[0]:g}", f"{ref[1]:g}"))
        )
        lines.append(
            f"| {r.frequency:g} | {'on' if r.ddc else 'off'} | {r.x_mm:.3g} | {r.y_mm:.3g}"
            f" | {sx} | {sy} |"
        )
    return "\n".join(lines) + "\n"
