"""Thesis-style PNG figures of a run (matplotlib, Agg backend).

- ``joint_angles.png``: q1, q2, q4 (rad) against time (s), one panel per joint;
- ``endpoint_forces.png``: f_x, f_y (N) and m_z (N·m) against time (s), the
  layout of the thesis' section 5 force plots, with first contact, the forces'
  settling and the sequencer's outcome marked (and named in a legend);
- ``contact_forces.png``: the fixel contact forces (N), when the bag has them;
- ``velocity_commands.png``: the sequencer's commanded joint velocities (rad/s), when the
  bag has ``/sequencer/command`` (the velocity commands of the thesis' Figs. 21 and 22);
- ``thesis_traces.png``: the thesis' section 5 layout in one page: joint angles, endpoint
  forces and torque, and velocity commands, one column each, sharing the time axis.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from fg_nodes.analysis.metrics import RunMetrics
from fg_nodes.analysis.series import RunData, Series

_UNITS = {"f_x": "N", "f_y": "N", "m_z": "N·m"}


def _panels(
    series: Series, title: str, units: list[str], metrics: RunMetrics | None, out: Path
) -> Path:
    k = series.values.shape[1]
    fig, axes = plt.subplots(k, 1, figsize=(6.4, 1.9 * k + 0.6), sharex=True, squeeze=False)
    for i in range(k):
        ax = axes[i][0]
        ax.plot(series.t, series.values[:, i], lw=0.9, color="black")
        ax.set_ylabel(f"{series.labels[i]} [{units[i]}]")
        ax.grid(True, lw=0.3)
        ax.ticklabel_format(axis="y", useOffset=False)  # values as they are, no "1e-5 + c"
        if metrics is not None:
            marks = (
                (metrics.first_contact_s, "first contact", "tab:blue", "--"),
                (metrics.settled_s, "forces settled", "tab:green", ":"),
                (metrics.outcome_s, f"outcome: {metrics.outcome}", "tab:red", "-."),
            )
            for t, label, colour, style in marks:
                if t is not None:
                    ax.axvline(t, color=colour, lw=0.8, ls=style, label=label)
            if i == 0 and any(t is not None for t, *_ in marks):
                ax.legend(loc="best", fontsize=7, framealpha=0.8)
    axes[-1][0].set_xlabel("time [s]")
    axes[0][0].set_title(f"{title} ({series.topic})", fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out


def write_figures(data: RunData, metrics: RunMetrics | None, out_dir: Path | str) -> list[Path]:
    """Write the run's PNG figures into ``out_dir`` (created if needed); return their paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths: list[Path] = []
    if data.joints is not None and len(data.joints):
        n = data.joints.values.shape[1]
        paths.append(
            _panels(data.joints, "Joint angles", ["rad"] * n, None, out / "joint_angles.png")
        )
    if data.wrench is not None and len(data.wrench):
        units = [_UNITS.get(label, "") for label in data.wrench.labels]
        paths.append(
            _panels(data.wrench, "Endpoint forces", units, metrics, out / "endpoint_forces.png")
        )
    if data.contact is not None and len(data.contact):
        n = data.contact.values.shape[1]
        paths.append(
            _panels(data.contact, "Fixel forces", ["N"] * n, metrics, out / "contact_forces.png")
        )
    cmd = data.velocity_command
    if cmd is not None and len(cmd):
        paths.append(
            _panels(cmd, "Velocity commands", ["rad/s"] * 3, metrics, out / "velocity_commands.png")
        )
    traces = _thesis_traces(data, metrics, out / "thesis_traces.png")
    if traces is not None:
        paths.append(traces)
    return paths


def _thesis_traces(data: RunData, metrics: RunMetrics | None, out: Path) -> Path | None:
    """Joint angles, endpoint forces and velocity commands side by side (None without
    joint angles and forces)."""
    columns = [
        (data.joints, "joint angles", "rad"),
        (data.wrench, "endpoint forces and torque", None),
        (data.velocity_command, "velocity commands", "rad/s"),
    ]
    present = [(s, title, unit) for s, title, unit in columns if s is not None and len(s)]
    if len(present) < 2:
        return None
    rows = max(s.values.shape[1] for s, _, _ in present)
    fig, axes = plt.subplots(
        rows,
        len(present),
        figsize=(4.2 * len(present), 1.7 * rows + 0.8),
        sharex=True,
        squeeze=False,
    )
    for j, (series, title, unit) in enumerate(present):
        for i in range(rows):
            ax = axes[i][j]
            if i >= series.values.shape[1]:
                ax.set_visible(False)
                continue
            label = series.labels[i]
            ax.plot(series.t, series.values[:, i], lw=0.8, color="black")
            ax.set_ylabel(f"{label} [{unit or _UNITS.get(label, '')}]", fontsize=8)
            ax.grid(True, lw=0.3)
            ax.tick_params(labelsize=7)
            ax.ticklabel_format(axis="y", useOffset=False)
            if metrics is not None and metrics.first_contact_s is not None:
                ax.axvline(metrics.first_contact_s, color="tab:blue", lw=0.7, ls="--")
            if metrics is not None and metrics.outcome_s is not None:
                ax.axvline(metrics.outcome_s, color="tab:red", lw=0.7, ls="-.")
        axes[0][j].set_title(title, fontsize=9)
        axes[-1][j].set_xlabel("time [s]", fontsize=8)
    fig.suptitle(
        "the run in the thesis' section 5 layout (dashed: first contact; dash-dot: outcome)",
        fontsize=9,
    )
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out
