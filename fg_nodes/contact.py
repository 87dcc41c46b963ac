"""``fg experiment contact``: contact-state estimation of a held object at its insertion
site (the mobile robot paper's Figs. 5–11), from bags.

Each run is the ``contact`` node graph (``fg_nodes.graphs.contact``: the ``contact_rig``
puts the object in each of the six states in turn with the sensor's noise, the
``contact_estimator`` names the state and locates the contacts, the recorder keeps both)
at one noise level, a fraction of the sensor's limits (200 N, 20 N·m) as the paper's
Fig. 11 has it. From the bag: how often each state is named right, and the RMS error of a
single contact's located point (states 1–3; Fig. 11's curve).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fg_nodes.core.contact_state import STATES

__all__ = [
    "NOISE_LEVELS",
    "ContactRun",
    "InsertionResult",
    "contact_from_bag",
    "contact_markdown",
    "insertion_from_bag",
    "plot_contact",
    "run_contact",
]

#: the noise levels of the default sweep, fractions of the sensor's limits
NOISE_LEVELS = (0.0, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2)
#: the single-contact states whose located point Fig. 11 measures
SINGLE = (1, 2, 3)


@dataclass(frozen=True)
class ContactRun:
    """One run, read from its bag: the noise (fraction of the limits), the counts of
    (true state, estimated state), and per single-contact state the RMS distance (m) of
    the located contact point from the true one, over the readings whose state was named
    right (a reading taken for another state locates its contact on another feature)."""

    noise: float
    confusion: NDArrayInt
    rms_point: dict[int, float]
    bag: Path

    def accuracy(self, state: int) -> float:
        """The share of the readings of ``state`` named ``state``."""
        row = self.confusion[state]
        return float(row[state] / row.sum()) if row.sum() else math.nan


NDArrayInt = np.ndarray


def contact_from_bag(path: Path) -> ContactRun:
    """A :class:`ContactRun` from a ``contact`` graph's bag (``/contact/true_state``,
    ``/contact/state``, paired by stamp). ValueError for a bag without them."""
    import fg_msgs_py
    from fg_msgs_py.views import ContactState
    from fg_nodes.bag import BagReader

    reader = BagReader(path)
    custom = reader.metadata.custom_data or {}
    words = custom.get("experiment", "").split()
    try:
        noise = (
            float(words[2]) if len(words) >= 3 and words[:2] == ["contact", "noise"] else math.nan
        )
    except ValueError:
        noise = math.nan
    true: dict[int, ContactState] = {}
    est: dict[int, ContactState] = {}
    for topic, type_name, _, data in reader.messages(["/contact/true_state", "/contact/state"]):
        v = ContactState.from_msg(fg_msgs_py.deserialize(data, type_name))
        (true if topic == "/contact/true_state" else est)[v.stamp_ns] = v
    if not true or not est:
        raise ValueError(f"{path}: no /contact/true_state or no /contact/state")
    confusion = np.zeros((len(STATES), len(STATES)), dtype=int)
    errors: dict[int, list[float]] = {s: [] for s in SINGLE}
    for stamp, t in true.items():
        e = est.get(stamp)
        if e is None:
            continue
        confusion[t.state, e.state] += 1
        if t.state in SINGLE and e.state == t.state:
            errors[t.state].append(math.dist(e.points[:2], t.points[:2]))
    rms = {s: float(np.sqrt(np.mean(np.square(v)))) for s, v in errors.items() if v}
    return ContactRun(noise, confusion, rms, Path(path))


def run_contact(noise: float, bag_path: Path, *, samples: int = 100, seed: int = 0) -> ContactRun:
    """Run the ``contact`` graph at ``noise`` (a fraction of the sensor's limits) with
    ``samples`` readings per state, recording at ``bag_path``; read the run back."""
    from fg_nodes.graphs import contact
    from fg_nodes.runtime.compose import run_until_idle

    if not (math.isfinite(noise) and 0.0 <= noise <= 1.0):
        raise ValueError(
            f"the noise must be a fraction of the sensor's limits in [0, 1], got {noise}"
        )
    graph = contact(
        {
            "noise": repr(float(noise)),
            "samples": str(int(samples)),
            "seed": str(int(seed)),
            "bag_path": str(bag_path),
        }
    )
    run_until_idle(graph)
    return contact_from_bag(Path(bag_path))


def contact_markdown(runs: Sequence[ContactRun]) -> str:
    """Per run: the noise, each state's share named right, and Fig. 11's RMS errors."""
    head = "| noise (% of limits) | " + " | ".join(f"state {s}" for s in STATES)
    head += " | " + " | ".join(f"RMS point, state {s} (mm)" for s in SINGLE) + " |"
    lines = [head, "|" + "---|" * (1 + len(STATES) + len(SINGLE))]
    for r in runs:
        acc = " | ".join(f"{100 * r.accuracy(s):.0f} %" for s in STATES)
        rms = " | ".join(f"{1e3 * r.rms_point[s]:.2f}" if s in r.rms_point else "—" for s in SINGLE)
        lines.append(f"| {100 * r.noise:g} | {acc} | {rms} |")
    return "\n".join(lines) + "\n"


def plot_contact(runs: Sequence[ContactRun], path: Path) -> Path | None:
    """Fig. 11: the RMS error of a single contact's located point against the noise, and
    each state's share named right (None without runs)."""
    runs = sorted((r for r in runs if math.isfinite(r.noise)), key=lambda r: r.noise)
    if not runs:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    x = [100 * r.noise for r in runs]
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.6))
    for s in SINGLE:
        # where the state is named right in under half its readings the RMS is over a few
        # lucky readings: drawn hollow, off the curve
        good = [r.accuracy(s) >= 0.5 for r in runs]
        y = [1e3 * r.rms_point.get(s, math.nan) for r in runs]
        (line,) = a.plot(
            [v for v, g in zip(x, good, strict=True) if g],
            [v for v, g in zip(y, good, strict=True) if g],
            "o-",
            color=f"C{s}",
            label=f"state {s}",
        )
        a.plot(
            [v for v, g in zip(x, good, strict=True) if not g],
            [v for v, g in zip(y, good, strict=True) if not g],
            "o",
            mfc="none",
            color=line.get_color(),
        )
    a.set_xlabel("noise (% of the sensor's limits)")
    a.set_ylabel("RMS error of the contact point (mm)")
    a.set_title("Fig. 11: locating a single contact (hollow: named right < 50 %)", fontsize=9)
    a.legend(fontsize=8)
    a.grid(True, lw=0.3)
    for s in STATES:
        b.plot(x, [100 * r.accuracy(s) for r in runs], "o-", color=f"C{s}", label=f"state {s}")
    b.set_xlabel("noise (% of the sensor's limits)")
    b.set_ylabel("readings named right (%)")
    b.set_title("the state named from one reading")
    b.legend(fontsize=8)
    b.grid(True, lw=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


@dataclass(frozen=True)
class InsertionResult:
    """A ``contact_insert`` run, read from its bag: whether the sequencer ended the
    insertion and when (s), the object's bottom height against time (s, m) and the
    estimated states (one per answer of the estimator)."""

    inserted: bool
    inserted_at: float | None
    t: tuple[float, ...]
    y: tuple[float, ...]
    estimated: tuple[int, ...]
    bag: Path

    def summary(self) -> str:
        """``inserted: yes at T s`` or ``inserted: no``."""
        return f"inserted: yes at {self.inserted_at:.4f} s" if self.inserted else "inserted: no"


def insertion_from_bag(path: Path, *, recover: bool = False) -> InsertionResult:
    """An :class:`InsertionResult` from a ``contact_insert`` bag (``/contact/insertion_status``,
    ``/contact/object_pose``, ``/contact/state``); ValueError for a bag without them."""
    import fg_msgs_py
    from fg_msgs_py.views import ContactState
    from fg_nodes.bag import BagReader
    from fg_nodes.runtime.clock import stamp_ns

    status: dict[str, str] = {}
    t, y, est = [], [], []
    for topic, type_name, _, data in BagReader(path, recover=recover).messages(
        ["/contact/insertion_status", "/contact/object_pose", "/contact/state"]
    ):
        m = fg_msgs_py.deserialize(data, type_name)
        if topic == "/contact/insertion_status":
            status = {kv.key: kv.value for kv in m.status[0].values}
        elif topic == "/contact/object_pose":
            t.append(stamp_ns(m.header.stamp) * 1e-9)
            y.append(float(m.pose.position.y))
        else:
            est.append(ContactState.from_msg(m).state)
    if not status or not t:
        raise ValueError(f"{path}: no /contact/insertion_status or no /contact/object_pose")
    done = status.get("inserted") == "true"
    at = float(status["inserted_at"]) if done else None
    return InsertionResult(done, at, tuple(t), tuple(y), tuple(est), Path(path))
