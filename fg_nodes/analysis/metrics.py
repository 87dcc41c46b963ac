"""Metrics of an alignment run computed from its bag.

Definitions (times in s of the run's log time, forces in N, moments in N·m):

- ``first_contact_s``: the first sample at which a fixel's contact force exceeds
  ``contact_threshold`` (contact topic), or else the planar endpoint force
  |(f_x, f_y)| does (wrench topic);
- ``final_fx``, ``final_fy``, ``final_mz``: the mean endpoint force over the last
  ``final_window`` s (with ``final_before_outcome``: the ``final_window`` s before
  the outcome, i.e. the controller's end, leaving out the pose hold after it);
- ``settled_s``: the earliest time from which every later sample of f_x, f_y
  and m_z stays within its tolerance of the final value (tolerance
  max(``abs_tol``, ``rel_tol``·|final|) per component), searched from first
  contact on; None if the run never settles;
- ``peak_force``: the largest planar force |(f_x, f_y)|; ``peak_mz`` the largest |m_z|;
- ``outcome``, ``outcome_reason``, ``outcome_s``: the last non-empty ``outcome``
  in ``/sequencer/status`` (else its last ``state``) and when it first appeared;
- chatter indicators: ``contact_losses`` counts the returns from contact to no
  contact after first contact, ``contact_losses_at_end`` those in the last
  ``chatter_tail`` s before the run's end (its outcome, else its last sample);
  ``chatter_rms`` is the RMS of the planar force minus its moving average over
  ``chatter_window`` s, after first contact; ``chattering`` is
  ``contact_losses_at_end >= min_losses`` or an outcome reason that names chatter
  (the sequencer's detector): contact is still being lost and regained when the
  run ends, the sustained contact instability of the thesis' Table I — the few
  bounces after an impact that die out are counted in ``contact_losses`` but are
  not chatter.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import asdict, dataclass, fields
from typing import Any

import numpy as np

from fg_nodes.analysis.series import AnalysisError, FloatArray, RunData


@dataclass(frozen=True)
class MetricSettings:
    """Detection settings of :func:`compute_metrics` (units in the module docstring)."""

    contact_threshold: float = 0.5
    final_window: float = 0.2
    abs_tol: tuple[float, float, float] = (0.5, 0.5, 0.05)
    rel_tol: float = 0.05
    chatter_window: float = 0.01
    min_losses: int = 3
    chatter_tail: float = 1.0
    final_before_outcome: bool = False

    def __post_init__(self) -> None:
        for name in (
            "contact_threshold",
            "final_window",
            "rel_tol",
            "chatter_window",
            "chatter_tail",
        ):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v >= 0):
                raise AnalysisError(f"{name} must be a finite number >= 0, got {v!r}")
        if len(self.abs_tol) != 3 or any(not (t >= 0) for t in self.abs_tol):
            raise AnalysisError(f"abs_tol must be 3 values >= 0, got {self.abs_tol!r}")
        if self.min_losses < 1:
            raise AnalysisError(f"min_losses must be >= 1, got {self.min_losses}")


@dataclass(frozen=True)
class RunMetrics:
    """The metrics of one run (see the module docstring)."""

    duration_s: float
    first_contact_s: float | None
    settled_s: float | None
    settled_after_contact_s: float | None
    final_fx: float | None
    final_fy: float | None
    final_mz: float | None
    peak_force: float | None
    peak_mz: float | None
    outcome: str
    outcome_reason: str
    outcome_s: float | None
    contact_losses: int
    contact_losses_at_end: int
    chatter_rms: float | None
    chattering: bool

    def as_dict(self) -> dict[str, Any]:
        """The metrics as a plain dict."""
        return asdict(self)


UNITS = {
    "duration_s": "s",
    "first_contact_s": "s",
    "settled_s": "s",
    "settled_after_contact_s": "s",
    "final_fx": "N",
    "final_fy": "N",
    "final_mz": "N·m",
    "peak_force": "N",
    "peak_mz": "N·m",
    "outcome": "",
    "outcome_reason": "",
    "outcome_s": "s",
    "contact_losses": "",
    "contact_losses_at_end": "",
    "chatter_rms": "N",
    "chattering": "",
}


def _in_contact(data: RunData, threshold: float) -> tuple[FloatArray, np.ndarray] | None:
    if data.contact is not None and len(data.contact):
        return data.contact.t, np.any(data.contact.values > threshold, axis=1)
    if data.wrench is not None and len(data.wrench):
        f = np.hypot(data.wrench.values[:, 0], data.wrench.values[:, 1])
        return data.wrench.t, f > threshold
    return None


def converged_time(
    t: FloatArray, values: FloatArray, final: FloatArray, tol: FloatArray, start: float
) -> float | None:
    """Earliest time ≥ ``start`` (s) from which every row of ``values`` stays within ``tol``."""
    ok = np.all(np.abs(values - final) <= tol, axis=1) & (t >= start)
    bad = np.nonzero(~ok & (t >= start))[0]
    if bad.size == 0:
        idx = np.nonzero(t >= start)[0]
        return float(t[idx[0]]) if idx.size else None
    last_bad = int(bad[-1])
    if last_bad + 1 >= t.shape[0]:
        return None
    return float(t[last_bad + 1])


def moving_average(x: FloatArray, n: int) -> FloatArray:
    """Centred moving average of ``x`` over ``n`` samples (edges use the available samples)."""
    if n <= 1 or x.size == 0:
        return x.copy()
    kernel = np.ones(n)
    num = np.convolve(x, kernel, mode="same")
    den = np.convolve(np.ones_like(x), kernel, mode="same")
    return np.asarray(num / den, dtype=float)


def compute_metrics(data: RunData, settings: MetricSettings | None = None) -> RunMetrics:
    """Compute :class:`RunMetrics` of a run read by :func:`fg_nodes.analysis.load_run`."""
    s = settings or MetricSettings()
    if data.wrench is None and data.contact is None and data.joints is None:
        raise AnalysisError(
            f"{data.path}: no joint, wrench or contact topic to analyse (topics: "
            f"{', '.join(data.topics) or 'none'})"
        )
    times = [x.t for x in (data.joints, data.wrench, data.contact) if x is not None and len(x)]
    t0 = min(float(t[0]) for t in times) if times else 0.0
    t1 = max(float(t[-1]) for t in times) if times else 0.0

    first_contact = None
    losses = losses_at_end = 0
    loss_times = np.zeros(0)
    contact = _in_contact(data, s.contact_threshold)
    if contact is not None:
        ct, inc = contact
        hits = np.nonzero(inc)[0]
        if hits.size:
            first = int(hits[0])
            first_contact = float(ct[first])
            after = inc[first:].astype(np.int8)
            lost = np.nonzero(np.diff(after) == -1)[0] + first + 1  # first sample off contact
            losses = int(lost.size)
            loss_times = ct[lost]

    outcome, reason, outcome_s = "", "", None
    for t, kv in data.status:
        value = kv.get("outcome", "")
        if value and value != outcome:
            outcome, reason, outcome_s = value, kv.get("reason", ""), t
    if not outcome and data.status:
        outcome = data.status[-1][1].get("state", "")
        outcome_s = data.status[-1][0] if outcome else None

    final = converged = peak = peak_mz = rms = None
    if data.wrench is not None and len(data.wrench):
        wt, wv = data.wrench.t, data.wrench.values
        window = wt >= wt[-1] - s.final_window
        if s.final_before_outcome and outcome_s is not None:
            before = wt <= outcome_s
            near = before & (wt >= outcome_s - s.final_window)
            window = near if np.any(near) else before if np.any(before) else window
        final = wv[window].mean(axis=0)
        tol = np.maximum(np.asarray(s.abs_tol, dtype=float), s.rel_tol * np.abs(final))
        start = first_contact if first_contact is not None else float(wt[0])
        converged = converged_time(wt, wv, final, tol, start)
        planar = np.hypot(wv[:, 0], wv[:, 1])
        peak = float(planar.max())
        peak_mz = float(np.abs(wv[:, 2]).max())
        if first_contact is not None:
            sel = wt >= first_contact
            x = planar[sel]
            if x.size > 1:
                dt = float(np.median(np.diff(wt[sel]))) or 1.0
                n = max(1, int(round(s.chatter_window / dt)))
                rms = float(np.sqrt(np.mean((x - moving_average(x, n)) ** 2)))

    # the run's end is its outcome (the settle time after it, whose length the runner
    # chooses, is left out); a sequence failed for chatter is chattering
    end = outcome_s if outcome_s is not None and outcome not in ("", "running") else t1
    losses_at_end = int(
        np.count_nonzero((loss_times >= end - s.chatter_tail) & (loss_times <= end))
    )
    chattering = losses_at_end >= s.min_losses or reason.startswith("chatter")
    return RunMetrics(
        duration_s=t1 - t0,
        first_contact_s=first_contact,
        settled_s=converged,
        settled_after_contact_s=(
            None if converged is None or first_contact is None else converged - first_contact
        ),
        final_fx=None if final is None else float(final[0]),
        final_fy=None if final is None else float(final[1]),
        final_mz=None if final is None else float(final[2]),
        peak_force=peak,
        peak_mz=peak_mz,
        outcome=outcome,
        outcome_reason=reason,
        outcome_s=outcome_s,
        contact_losses=losses,
        contact_losses_at_end=losses_at_end,
        chatter_rms=rms,
        chattering=chattering,
    )


def _fmt(v: Any) -> str:
    if v is None:
        return "—"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def metrics_markdown(rows: dict[str, RunMetrics]) -> str:
    """A Markdown table: one row per metric, one column per run (``rows``: run name -> metrics)."""
    names = list(rows)
    out = ["| metric | unit | " + " | ".join(names) + " |", "|---|---|" + "---|" * len(names)]
    for f in fields(RunMetrics):
        vals = [_fmt(getattr(rows[n], f.name)) for n in names]
        out.append(f"| {f.name} | {UNITS[f.name]} | " + " | ".join(vals) + " |")
    return "\n".join(out) + "\n"


def metrics_csv(rows: dict[str, RunMetrics]) -> str:
    """CSV with a header ``run,<metric>...`` and one line per run (empty cells for None)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    keys = [f.name for f in fields(RunMetrics)]
    w.writerow(["run", *keys])
    for name, m in rows.items():
        d = m.as_dict()
        w.writerow([name, *("" if d[k] is None else d[k] for k in keys)])
    return buf.getvalue()
