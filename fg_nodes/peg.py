"""The second paper's insertion strategy on the AdeptOne, from its bags.

``fg experiment peg --feel on off`` runs the ``peg_insert`` graph (the alignment graph's
plant and boards with the plant's slot environment and the sequence ``insert``:
``fg_nodes.core.peg``) once with the strategy feeling its way by the estimated contact
state and once pushing straight down the slot's axis, the thesis' force strategy with a
constant nominal twist. :func:`peg_from_bag` reads a run: whether the sequencer ended
the insertion and when, the contact state the plant's contacts made at the end and the
largest contact force on the way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

__all__ = ["PegResult", "peg_from_bag", "peg_markdown", "run_peg"]


@dataclass(frozen=True)
class PegResult:
    """One peg-in-slot run: ``feel`` (from the bag's experiment), ``inserted_at`` (s,
    None: not inserted), the sequence's ``outcome`` and ``reason``, the plant's true
    contact state at the end, the largest sensed force |(f_x, f_y)| (N) and the bag."""

    bag: Path
    feel: bool
    inserted_at: float | None
    outcome: str
    reason: str
    final_state: int
    peak_force: float

    def summary(self) -> str:
        """``inserted: yes at T s`` or ``inserted: no``."""
        if self.inserted_at is None:
            return "inserted: no"
        return f"inserted: yes at {self.inserted_at:.3f} s"


def peg_from_bag(path: Path, *, recover: bool = False) -> PegResult:
    """A :class:`PegResult` from a ``peg_insert`` bag; ValueError without its topics."""
    import fg_msgs_py
    from fg_msgs_py.views import ContactState
    from fg_nodes.bag import BagReader

    reader = BagReader(path, recover=recover)
    experiment = (reader.metadata.custom_data or {}).get("experiment", "")
    status: dict[str, str] = {}
    done_at: float | None = None
    state, peak = 0, 0.0
    for topic, type_name, t, data in reader.messages(
        ["/sequencer/status", "/plant/slot_state", "/jr3/wrench"]
    ):
        m = fg_msgs_py.deserialize(data, type_name)
        if topic == "/sequencer/status":
            status = {kv.key: kv.value for kv in m.status[0].values}
            if done_at is None and status.get("state") == "done":
                done_at = t * 1e-9
        elif topic == "/plant/slot_state":
            state = ContactState.from_msg(m).state
        else:
            peak = max(peak, math.hypot(m.wrench.force.x, m.wrench.force.y))
    if not status:
        raise ValueError(f"{path}: no /sequencer/status: not a peg_insert bag")
    return PegResult(
        Path(path),
        "feel off" not in experiment,
        done_at if status.get("outcome") == "converged" else None,
        status.get("outcome", ""),
        status.get("reason", ""),
        state,
        peak,
    )


def run_peg(feel: bool, bag: Path, *, max_time: float = 12.0) -> PegResult:
    """Run the ``peg_insert`` graph in one process, recording to ``bag``; its result."""
    from fg_nodes.graphs import peg_insert
    from fg_nodes.runtime.compose import run_until_idle

    graph = peg_insert(
        {"feel": "true" if feel else "false", "max_time": repr(max_time), "bag_path": str(bag)}
    )
    run_until_idle(graph)
    return peg_from_bag(bag)


def peg_markdown(runs: list[PegResult]) -> str:
    """A table of the runs."""
    lines = [
        "| strategy | inserted | outcome | contact state at the end | peak force (N) |",
        "|---|---|---|---|---|",
    ]
    for r in runs:
        name = "feel (least resistance)" if r.feel else "straight down (constant v0)"
        at = f"yes at {r.inserted_at:.2f} s" if r.inserted_at is not None else "no"
        lines.append(
            f"| {name} | {at} | {r.outcome or 'running'} | {r.final_state} | {r.peak_force:.1f} |"
        )
    return "\n".join(lines) + "\n"
