"""The cooperative insertion (the mobile robot paper's Figs. 12–16) from its bags.

``fg experiment cooperative --ddc on off`` runs the ``cooperative`` graph once per DDC
setting (:func:`run_cooperative`) and reads each bag (:func:`cooperative_from_bag`): when
and at what angle the segment was inserted, the vertical force each robot carried while
the segment hung in free space on its way down (the paper's steady state: 10 N each, half
the 20 N segment), how far the vehicles moved and how far each tip strayed from its set
point. :func:`plot_cooperative` draws Fig. 15 (both robots' endpoint positions and
forces) and Fig. 16 (the segment's position and orientation) from the same bags.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from fg_nodes.core.cooperative import CooperativeSetup

__all__ = [
    "ROBOTS",
    "CooperativeResult",
    "cooperative_from_bag",
    "cooperative_markdown",
    "plot_cooperative",
    "run_cooperative",
]

FloatArray = NDArray[np.float64]

#: the master's and the slave's namespaces in the cooperative graph
ROBOTS = ("/robot_a", "/robot_b")


@dataclass(frozen=True)
class CooperativeResult:
    """One cooperative run read from its bag.

    ``t`` (s) per tick; ``tips`` (n × 2 × 3: each robot's tip x, y, φ in the world),
    ``forces`` (n × 2 × 3: what each hand applies to the segment, F_x, F_y up, M_z, in
    its robot's frame, from the wrists' sensors), ``vehicles`` (n × 2 × 3: each vehicle's
    x_v, y_v, θ_v in its own frame), ``segment`` (n × 3: the bottom middle's x, y and the
    axis's angle from the horizontal, rad), ``true_states`` (n), ``tip_error`` (n × 2: each
    tip's distance from its servo's set point, m); ``inserted_at`` (s) and the angle then
    (deg), from the sequencer's status; ``ddc`` as the sequencer commanded it.
    """

    bag: Path
    ddc: bool
    t: FloatArray
    tips: FloatArray
    forces: FloatArray
    vehicles: FloatArray
    segment: FloatArray
    true_states: FloatArray
    tip_error: FloatArray
    inserted_at: float | None
    steps: int

    @property
    def inserted(self) -> bool:
        """The sequencer ended the insertion."""
        return self.inserted_at is not None

    @property
    def angle_at_insertion(self) -> float:
        """The segment's axis from the horizontal when the insertion ended (deg; NaN if it
        did not)."""
        if self.inserted_at is None:
            return math.nan
        k = int(np.searchsorted(self.t, self.inserted_at))
        return math.degrees(float(self.segment[min(k, len(self.t) - 1), 2]))

    def approach(self) -> tuple[float, float]:
        """The free-space part of the way down, (start, end) s: from 1 s (the grasps
        loaded) to the first contact with the stage."""
        touch = np.nonzero(self.true_states > 0)[0]
        end = float(self.t[touch[0]]) if touch.size else float(self.t[-1])
        return min(1.0, end), end

    def steady_vertical_force(self) -> tuple[float, float]:
        """Each robot's vertical force on the segment (N, up) averaged over the second half
        of the approach: the paper's steady state."""
        a, b = self.approach()
        sel = (self.t >= 0.5 * (a + b)) & (self.t <= b)
        if not sel.any():
            return math.nan, math.nan
        return (float(self.forces[sel, 0, 1].mean()), float(self.forces[sel, 1, 1].mean()))

    def tip_straying(self, after: float = 1.0) -> tuple[float, float]:
        """Each tip's largest distance from its set point after ``after`` s (mm): past the
        start's turn of the segment to the stage's angle, which the plan commands faster
        than the arms follow, this is what the base's motion and the contacts do."""
        sel = self.t > after
        if not sel.any():
            return math.nan, math.nan
        e = self.tip_error[sel]
        return float(1e3 * e[:, 0].max()), float(1e3 * e[:, 1].max())

    def vehicle_motion(self) -> tuple[float, float]:
        """Each vehicle's largest pitch away from its start (mrad)."""
        d = self.vehicles[:, :, 2] - self.vehicles[0, :, 2]
        return (float(1e3 * np.abs(d[:, 0]).max()), float(1e3 * np.abs(d[:, 1]).max()))

    def peak_force(self) -> tuple[float, float]:
        """Each hand's largest force on the segment (N)."""
        f = np.hypot(self.forces[:, :, 0], self.forces[:, :, 1])
        return float(f[:, 0].max()), float(f[:, 1].max())

    def summary(self) -> list[str]:
        """The two lines of ``fg experiment cooperative``: ``inserted: yes|no at ANGLE
        deg`` and ``steady vertical force: robot_a A N, robot_b B N``."""
        fa, fb = self.steady_vertical_force()
        if self.inserted:
            first = f"inserted: yes at {self.angle_at_insertion:.1f} deg"
        else:
            first = f"inserted: no at {math.degrees(float(self.segment[-1, 2])):.1f} deg"
        return [first, f"steady vertical force: robot_a {fa:.2f} N, robot_b {fb:.2f} N"]


def _stamp(m: object) -> float:
    from fg_nodes.runtime.clock import stamp_ns

    return stamp_ns(m.header.stamp) * 1e-9  # type: ignore[attr-defined]


def cooperative_from_bag(path: Path, *, recover: bool = False) -> CooperativeResult:
    """A :class:`CooperativeResult` from a ``cooperative`` bag; ValueError for a bag
    without its topics."""
    import fg_msgs_py
    from fg_msgs_py.views import ContactState, JointSetPoint, TipState
    from fg_nodes.bag import BagReader
    from fg_nodes.boards._common import yaw_of
    from fg_nodes.core.mobile import MobileArm

    su = CooperativeSetup()
    mounts = su.mounts()
    topics = ["/truss/segment", "/truss/true_state", "/truss/insertion_status"]
    for r in ROBOTS:
        topics += [f"{r}/mobile/{x}" for x in ("tip_state", "ft_sensor", "vehicle", "command")]
    cols: dict[str, list[object]] = {k: [] for k in topics}
    status: dict[str, str] = {}
    for topic, type_name, _, data in BagReader(path, recover=recover).messages(topics):
        m = fg_msgs_py.deserialize(data, type_name)
        if topic == "/truss/insertion_status":
            status = {kv.key: kv.value for kv in m.status[0].values}
        else:
            cols[topic].append(m)
    n = min(len(v) for k, v in cols.items() if k != "/truss/insertion_status")
    if n == 0 or not status:
        missing = [k for k, v in cols.items() if not v] or ["/truss/insertion_status"]
        raise ValueError(f"{path}: not a cooperative bag (no messages on {', '.join(missing)})")
    t = np.array([_stamp(m) for m in cols["/truss/segment"][:n]])
    tips = np.zeros((n, 2, 3))
    forces = np.zeros((n, 2, 3))
    vehicles = np.zeros((n, 2, 3))
    err = np.zeros((n, 2))
    arm = MobileArm(su.arm)
    for i, (r, mount) in enumerate(zip(ROBOTS, mounts, strict=True)):
        for k in range(n):
            v = TipState.from_msg(cols[f"{r}/mobile/tip_state"][k])
            tips[k, i] = mount.to_world((*v.pose, *v.velocity))[:3]
            w = cols[f"{r}/mobile/ft_sensor"][k].wrench  # type: ignore[attr-defined]
            forces[k, i] = (-w.force.x, -w.force.y, -w.torque.z)
            vehicles[k, i] = cols[f"{r}/mobile/vehicle"][k].position  # type: ignore[attr-defined]
        # each tip's distance from its set point (the command of the tick before)
        last: tuple[float, ...] | None = None
        for k in range(n):
            if k > 0:
                cmd = JointSetPoint.from_msg(cols[f"{r}/mobile/command"][k - 1]).q_des
                if cmd != last:
                    q = np.concatenate([vehicles[k, i], np.asarray(cmd)])
                    want = mount.to_world((*arm.tip_pose(q), 0.0, 0.0, 0.0))[:2]
                    last = cmd
                err[k, i] = float(np.hypot(*(tips[k, i, :2] - want)))
    segment = np.array(
        [
            (m.pose.position.x, m.pose.position.y, yaw_of(m.pose.orientation))  # type: ignore[attr-defined]
            for m in cols["/truss/segment"][:n]
        ]
    )
    states = np.array(
        [ContactState.from_msg(m).state for m in cols["/truss/true_state"][:n]], dtype=float
    )
    done = status.get("inserted") == "true"
    return CooperativeResult(
        Path(path),
        status.get("ddc") == "true",
        t,
        tips,
        forces,
        vehicles,
        segment,
        states,
        err,
        float(status["inserted_at"]) if done else None,
        int(status.get("steps", "0") or 0),
    )


def run_cooperative(ddc: bool, bag: Path, *, max_time: float = 16.0) -> CooperativeResult:
    """Run the ``cooperative`` graph in one process with DDC on or off, recording to
    ``bag``, and read the run from the bag."""
    from fg_nodes.graphs import cooperative
    from fg_nodes.runtime.compose import run_until_idle

    graph = cooperative(
        {"ddc": "on" if ddc else "off", "max_time": repr(max_time), "bag_path": str(bag)}
    )
    run_until_idle(graph)
    return cooperative_from_bag(bag)


def cooperative_markdown(runs: list[CooperativeResult]) -> str:
    """A table of the runs: insertion, angle, steady vertical forces, peak forces, vehicle
    pitch and the tips' largest distance from their set points."""
    lines = [
        "| DDC | inserted | angle (deg) | steady F_y robot_a, robot_b (N) | peak force (N) |"
        " vehicle pitch (mrad) | tip off its set point after 1 s, max (mm) |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in runs:
        fa, fb = r.steady_vertical_force()
        pa, pb = r.peak_force()
        va, vb = r.vehicle_motion()
        ea, eb = r.tip_straying()
        at = f"yes at {r.inserted_at:.2f} s" if r.inserted_at is not None else "no"
        lines.append(
            f"| {'on' if r.ddc else 'off'} | {at} | {r.angle_at_insertion:.1f} |"
            f" {fa:.2f}, {fb:.2f} | {pa:.1f}, {pb:.1f} | {va:.3f}, {vb:.3f} |"
            f" {ea:.2f}, {eb:.2f} |"
        )
    return "\n".join(lines) + "\n"


def plot_cooperative(runs: list[CooperativeResult], out: Path) -> Path | None:
    """Fig. 15 (each robot's endpoint position and force, one column per run) and Fig. 16
    (the segment's position and orientation); None without matplotlib."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    fig, axes = plt.subplots(5, len(runs), figsize=(6 * len(runs), 13), squeeze=False)
    for j, r in enumerate(runs):
        title = f"DDC {'on' if r.ddc else 'off'}"
        for i, name in enumerate(("master (robot_a)", "slave (robot_b)")):
            ax = axes[2 * i, j]
            ax.plot(r.t, r.tips[:, i, 0], label="x")
            ax.plot(r.t, r.tips[:, i, 1], label="y")
            ax.set_ylabel(f"{name}\nendpoint (m)")
            ax.legend(loc="upper right")
            ax = axes[2 * i + 1, j]
            ax.plot(r.t, r.forces[:, i, 0], label="F_x")
            ax.plot(r.t, r.forces[:, i, 1], label="F_y")
            ax.set_ylabel(f"{name}\nforce on segment (N)")
            ax.legend(loc="upper right")
        ax = axes[4, j]
        ax.plot(r.t, r.segment[:, 1], label="bottom y (m)")
        ax.set_ylabel("segment")
        ax2 = ax.twinx()
        ax2.plot(r.t, np.degrees(r.segment[:, 2]), "C3", label="axis (deg)")
        ax2.set_ylabel("axis from horizontal (deg)")
        if r.inserted_at is not None:
            for row in axes[:, j]:
                row.axvline(r.inserted_at, color="0.5", lw=0.8, ls="--")
        ax.set_xlabel("time (s)")
        axes[0, j].set_title(title)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=90)
    plt.close(fig)
    return out
