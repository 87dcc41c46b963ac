"""``fg experiment ddc``: the mobile field robot paper's position control (its Table 2).

The arm of Table 1 on its compliant vehicle (:mod:`fg_nodes.core.mobile`) holds a fixed
pose while the ground oscillates under the vehicle; the end effector's excursion in the
vehicle frame is measured with and without dynamic disturbance compensation (DDC), at the
paper's base frequencies 0.06, 0.1, 0.5, 1 and 100 Hz, with its 8 kg end-point payload.
Each run is the ``ddc`` node graph (``fg_nodes.graphs.ddc``: ``mobile_plant``,
``mobile_servo_board`` with its ``ddc`` parameter, and the recorder) run in one process
in lock-step, as ``fg launch ddc`` runs it.

The paper's base oscillation has a roll of 11° and a pitch of 2°; the planar model has one
base angle, the one in the arm's plane, and takes the pitch (``PITCH_DEG``): a roll turns
the arm's plane about its own horizontal axis, out of the planar model. The pose held,
``POSE``, is not given in the paper (Fig. 13 shows no arm): shoulder up 45°, elbow −90°,
wrist 45°, the tip 1.44 m out and 0.42 m above the shoulder (the boards' default).

The recorder's bag holds the boards' topics (``DDC_TOPICS``, and ``/diagnostics`` once a
board has something to report; docs/graph.md): among them
``/mobile/joint_states`` (θ1–θ3, rad, rad/s, N·m), ``/mobile/vehicle`` (the vehicle's
true x_v, y_v, θ_v, m, rad), ``/mobile/imu`` (sensor_msgs/Imu: the vehicle sensor's
attitude, angular rate and linear acceleration), ``/mobile/tip`` and
``/mobile/tip_desired`` (geometry_msgs/PoseStamped, vehicle frame) and ``/mobile/zmp``
(PoseStamped, world frame: the ZMP's x on the ground line, the footprint's ends in y, z).
The amplitudes are read back from the bag.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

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
    "/clock": "rosgraph_msgs/msg/Clock",
    "/mobile/sensors": "std_msgs/msg/Float64MultiArray",
    "/mobile/motor_torques": "std_msgs/msg/Float64MultiArray",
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


def tip_error_from_bag(path: Path) -> tuple[Any, Any]:
    """(t s, tip error (n×2) m) in the vehicle frame, from a ddc bag: each ``/mobile/tip``
    against the ``/mobile/tip_desired`` of the same stamp (the latest before it if none)."""
    import fg_msgs_py
    from fg_nodes.bag import BagReader
    from fg_nodes.runtime.clock import stamp_ns

    desired: dict[int, tuple[float, float]] = {}
    tips: list[tuple[int, tuple[float, float]]] = []
    for topic, type_name, _, data in BagReader(path).messages(
        ["/mobile/tip", "/mobile/tip_desired"]
    ):
        m = fg_msgs_py.deserialize(data, type_name)
        ns = stamp_ns(m.header.stamp)
        xy = (float(m.pose.position.x), float(m.pose.position.y))
        if topic == "/mobile/tip_desired":
            desired[ns] = xy
        else:
            tips.append((ns, xy))
    if not desired or not tips:
        raise ValueError(f"{path}: no /mobile/tip or no /mobile/tip_desired")
    stamps = sorted(desired)
    ts, rows = [], []
    for ns, xy in sorted(tips):
        d = desired.get(ns)
        if d is None:
            i = int(np.searchsorted(stamps, ns, side="right")) - 1
            if i < 0:
                continue
            d = desired[stamps[i]]
        ts.append(ns * 1e-9)
        rows.append((xy[0] - d[0], xy[1] - d[1]))
    if not rows:
        raise ValueError(f"{path}: no /mobile/tip after the first /mobile/tip_desired")
    return np.asarray(ts), np.asarray(rows)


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
    seed: int = 0,
    overrides: dict[str, dict[str, Any]] | None = None,
) -> DdcRow:
    """Run the ``ddc`` graph holding its pose at base ``frequency`` Hz with DDC on or off,
    recording its bag at ``bag_path``, and read the tip's amplitude back from the bag.
    ``overrides`` sets ``{node: {parameter: value}}`` (e.g. another robot file)."""
    from fg_nodes.graphs import ddc as ddc_graph
    from fg_nodes.runtime.compose import run_until_idle

    duration = duration_for(frequency)
    graph = ddc_graph(
        {
            "freq": repr(float(frequency)),
            "ddc": "on" if ddc else "off",
            "pitch": repr(float(pitch_deg)),
            "seed": str(int(seed)),
            "bag_path": str(bag_path),
            "max_time": repr(duration),
        },
        overrides=overrides,
    )
    run_until_idle(graph)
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


@dataclass(frozen=True)
class ReachRow:
    """One reach of ``fg experiment reach``, read from its bag: the ZMP's extreme (m, world
    frame, farthest out of the footprint's middle; NaN: a tire left the ground), the
    footprint (m), whether the ZMP left it, the guard's slowings and the final joint
    angles (rad)."""

    guard: bool
    zmp_extreme: float
    footprint: tuple[float, float]
    tipped: bool
    trips: int
    first_trip: float | None
    final_angles: tuple[float, float, float]
    bag: Path
    #: the ZMP's x against time (s, m), as the bag has it
    zmp_t: tuple[float, ...] = ()
    zmp_x: tuple[float, ...] = ()

    def summary(self) -> str:
        """The run's summary line."""
        ft = "" if self.first_trip is None else f", first at {self.first_trip:.3f} s"
        angles = ", ".join(f"{math.degrees(a):.1f}" for a in self.final_angles)
        return (
            f"zmp extreme {self.zmp_extreme:.3f} m in footprint [{self.footprint[0]:.3f},"
            f" {self.footprint[1]:.3f}] m; would tip: {'yes' if self.tipped else 'no'};"
            f" guard slowed the motion {self.trips} times{ft}; final angles ({angles}) deg"
        )


def reach_from_bag(path: Path, guard: bool | None = None) -> ReachRow:
    """A reach's :class:`ReachRow` from its bag (``/mobile/zmp``,
    ``/mobile/sequencer_status``, ``/mobile/joint_states``); whether the guard ran is read
    from the status (a guarded run predicts the ZMP) unless ``guard`` says."""
    import fg_msgs_py
    from fg_nodes.bag import BagReader
    from fg_nodes.runtime.clock import stamp_ns

    zmp: list[tuple[float, float, float]] = []
    zmp_t: list[float] = []
    status: dict[str, str] = {}
    last: tuple[float, float, float] | None = None
    for topic, type_name, _, data in BagReader(path).messages(
        ["/mobile/zmp", "/mobile/sequencer_status", "/mobile/joint_states"]
    ):
        m = fg_msgs_py.deserialize(data, type_name)
        if topic == "/mobile/zmp":
            p = m.pose.position
            zmp.append((float(p.x), float(p.y), float(p.z)))
            zmp_t.append(stamp_ns(m.header.stamp) * 1e-9)
        elif topic == "/mobile/joint_states":
            q = [float(x) for x in m.position]
            last = (q[0], q[1], q[2])
        elif m.status:
            status = {kv.key: kv.value for kv in m.status[0].values}
    if not zmp or last is None:
        raise ValueError(f"{path}: no /mobile/zmp or no /mobile/joint_states")
    z = np.asarray(zmp)
    x, lo, hi = z[:, 0], z[:, 1], z[:, 2]
    tipped = bool((np.isnan(x) | (x < lo) | (x > hi)).any())
    mid = 0.5 * (lo + hi)
    nan = bool(np.isnan(x).any())
    extreme = math.nan if nan else float(x[int(np.argmax(np.abs(x - mid)))])
    first = status.get("first_trip", "")
    if guard is None:
        guard = bool(status.get("predicted_zmp", ""))
    return ReachRow(
        guard,
        extreme,
        (float(lo[0]), float(hi[0])),
        tipped,
        int(status.get("trips", "0") or 0),
        float(first) if first else None,
        last,
        Path(path),
        tuple(zmp_t),
        tuple(float(v) for v in x),
    )


def run_reach(
    guard: bool,
    bag_path: Path,
    *,
    duration: float = 3.0,
    args: dict[str, str] | None = None,
) -> ReachRow:
    """Run the ``mobile_reach`` graph (launch arguments ``args``) for ``duration`` s of
    simulated time with the guard on or off, and read the run back from its bag."""
    from fg_nodes.graphs import mobile_reach
    from fg_nodes.runtime.compose import run_until_idle

    graph = mobile_reach(
        {
            **(args or {}),
            "guard": "true" if guard else "false",
            "bag_path": str(bag_path),
            "max_time": repr(float(duration)),
        }
    )
    run_until_idle(graph)
    return reach_from_bag(Path(bag_path), guard)


def plot_reach(rows: Sequence[ReachRow], path: Path, margin: float | None) -> Path | None:
    """The ZMP of each reach against time, with the footprint and (``margin`` m, if
    given) the guard's band."""
    if not rows:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 3.5))
    for r in rows:
        ax.plot(r.zmp_t, r.zmp_x, lw=1, label=f"guard {'on' if r.guard else 'off'}")
    lo, hi = rows[0].footprint
    ax.axhline(hi, color="k", lw=0.8, label="footprint")
    ax.axhline(lo, color="k", lw=0.8)
    if margin:
        ax.axhspan(hi - margin, hi, color="0.85", label="guard margin")
        ax.axhspan(lo, lo + margin, color="0.85")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("ZMP x (m, world)")
    ax.set_title("tip-over guard: the zero-moment point during the reach")
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)
