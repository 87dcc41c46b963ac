"""The thesis' Table II rerun: final endpoint forces against the nominal-velocity multiple n.

``run_table2`` runs the alignment experiment (``fg_nodes.experiment.run_alignment``,
inproc, lock-step) for each controller and each n with the sequence
``alignment_equilibrium`` (after completion the force strategy runs on for 3 s,
so the final forces are its equilibrium, what Table II reports, and not the
forces at the moment of completion), analyses each bag
(``fg_nodes.analysis.compute_metrics``) and sets the final forces beside the
thesis' published values (``configs/thesis/table2.yaml``). Nothing here is
fitted to the thesis: its numbers are only printed next to the simulated ones.
"""

from __future__ import annotations

import contextlib
import csv
import io
import math
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from fg_nodes.params.sequencer import CONTROLLERS, check_experiment

__all__ = ["Table2Row", "run_table2", "table2_markdown", "thesis_table2", "write_table2"]

#: the multiples of the base nominal velocity in the thesis' Table II
THESIS_N = (1, 2, 3, 4, 6)

#: a run whose final |(f_x, f_y)| is below this (N) ended out of contact (e.g. thrown
#: off by a force-limit failure): it is left out of the figure
IN_CONTACT_N = 0.5

#: the final forces are the mean over this window (s) before the outcome: the last second
#: of the settle step, before the pose is held (NAC hunts at rest at 3-7 Hz under static
#: friction, so its equilibrium is the mean over several of those periods)
FINAL_WINDOW_S = 1.0


class Table2Error(ValueError):
    """A malformed Table II request or reference file."""


@dataclass(frozen=True)
class Table2Row:
    """One simulated run of the table: its outcome and final forces (N), and the thesis'."""

    n: int
    controller: str
    outcome: str
    final_fx: float | None
    final_fy: float | None
    peak_force: float | None
    aligned_s: float | None
    thesis_fx: float | None
    thesis_fy: float | None
    bag: Path

    @property
    def final_force(self) -> float | None:
        """|(f_x, f_y)| at the end (N)."""
        if self.final_fx is None or self.final_fy is None:
            return None
        return math.hypot(self.final_fx, self.final_fy)


def thesis_table2(
    path: Path | str | None = None,
) -> dict[int, dict[str, tuple[float, float] | None]]:
    """The thesis' Table II: ``{n: {controller: (f_x, f_y) or None}}`` (N)."""
    from fg_nodes.paths import config_path

    p = Path(path) if path is not None else config_path("thesis/table2.yaml")
    try:
        doc = yaml.safe_load(p.read_text())["table2"]
    except (OSError, yaml.YAMLError, KeyError, TypeError) as exc:
        raise Table2Error(f"cannot read the thesis' Table II from {p}: {exc}") from exc
    out: dict[int, dict[str, tuple[float, float] | None]] = {}
    for n, row in doc.items():
        entry: dict[str, tuple[float, float] | None] = {}
        for c in CONTROLLERS:
            v = row.get(c)
            if v is not None and (len(v) != 2 or not all(isinstance(x, int | float) for x in v)):
                raise Table2Error(f"{p}: Table II n = {n}, {c}: expected [f_x, f_y], got {v!r}")
            entry[c] = None if v is None else (float(v[0]), float(v[1]))
        out[int(n)] = entry
    return out


def run_table2(
    out_dir: Path,
    *,
    ns: Sequence[int] = THESIS_N,
    controllers: Sequence[str] = CONTROLLERS,
    seed: int = 0,
    max_time_s: float = 20.0,
    sequence: str = "alignment_equilibrium",
    on_row: Callable[[Table2Row], None] | None = None,
    run: Callable[..., Any] | None = None,
    jobs: int = 1,
) -> list[Table2Row]:
    """Run every (controller, n); bags in ``out_dir/<controller>_n<n>``; the rows in run order.

    ``jobs`` > 1 runs that many at once, each in a process of its own (the bags are the
    same as one by one: each run is deterministic).

    ``sequence``: the sequencer program (its ``settle`` step, if any, lets the
    strategy reach its equilibrium). ``on_row`` is called after each run
    (progress). ``run`` replaces ``run_alignment`` (same signature).
    """
    from fg_nodes.experiment import run_alignment

    for c in controllers:
        for n in ns:
            reason = check_experiment(c, n)
            if reason:
                raise Table2Error(reason)
    thesis = thesis_table2()
    out_dir = Path(out_dir)
    unique_ns = list(dict.fromkeys(int(n) for n in ns))
    todo = [(c, n) for c in controllers for n in unique_ns]
    rows: list[Table2Row] = []
    with contextlib.ExitStack() as stack:
        results: Iterable[Table2Row]
        if jobs > 1 and run is None and len(todo) > 1:
            pool = stack.enter_context(ProcessPoolExecutor(max_workers=jobs))
            futures = [
                pool.submit(
                    _table2_row,
                    run_alignment,
                    c,
                    n,
                    seed,
                    out_dir,
                    max_time_s,
                    sequence,
                    thesis.get(n, {}).get(c),
                )
                for c, n in todo
            ]
            results = (fut.result() for fut in futures)  # in run order, each as it is next
        else:
            runner = run or run_alignment
            results = (
                _table2_row(
                    runner, c, n, seed, out_dir, max_time_s, sequence, thesis.get(n, {}).get(c)
                )
                for c, n in todo
            )
        for row in results:
            rows.append(row)
            if on_row is not None:
                on_row(row)
    return rows


def _table2_row(
    runner: Callable[..., Any],
    c: str,
    n: int,
    seed: int,
    out_dir: Path,
    max_time_s: float,
    sequence: str,
    ref: tuple[float, float] | None,
) -> Table2Row:
    """Run one (controller, n) into ``out_dir/<controller>_n<n>`` and read its row."""
    bag = out_dir / f"{c}_n{n}"
    try:
        runner(
            c,
            n=n,
            seed=seed,
            bag_path=bag,
            max_time_s=max_time_s,
            overrides={"sequencer": {"sequence": sequence}},
        )
        return row_from_bag(bag, c, n, ref)
    except (RuntimeError, ValueError, OSError) as exc:  # one run failing is one row
        return Table2Row(n, c, f"error: {exc}", None, None, None, None, None, None, bag)


def row_from_bag(
    bag: Path, controller: str, n: int, ref: tuple[float, float] | None = None
) -> Table2Row:
    """The Table II row of the run recorded in ``bag`` (``ref``: the thesis' forces)."""
    from fg_nodes.analysis import MetricSettings, compute_metrics, load_run

    data = load_run(bag)
    m = compute_metrics(
        data, MetricSettings(final_window=FINAL_WINDOW_S, final_before_outcome=True)
    )
    # aligned: the align step's completion, the first status of the next step
    aligned = next(
        (t for t, kv in data.status if kv.get("state") not in ("", "idle", "hold", "align")),
        None,
    )
    # a run stopped by the force limit has no final force of its own: the window before
    # the trip is the approach to it
    tripped = m.outcome == "failed" and m.outcome_reason.startswith("force limit")
    return Table2Row(
        n=n,
        controller=controller,
        outcome=_outcome_label(m.outcome, m.outcome_reason),
        final_fx=None if tripped else m.final_fx,
        final_fy=None if tripped else m.final_fy,
        peak_force=m.peak_force,
        aligned_s=aligned if m.outcome == "converged" else None,
        thesis_fx=None if ref is None else ref[0],
        thesis_fy=None if ref is None else ref[1],
        bag=Path(bag),
    )


def _outcome_label(outcome: str, reason: str) -> str:
    """``failed (timeout)``, ``failed (force limit)``: a failure with what ended it."""
    if outcome == "failed" and reason:
        return f"failed ({reason.split(':', 1)[0].strip()})"
    return outcome


def _f(v: float | None, fmt: str = ".1f") -> str:
    return "—" if v is None else format(v, fmt)


def table2_markdown(rows: Sequence[Table2Row]) -> str:
    """The table: one line per (n, controller), simulated beside the thesis' forces.

    Final forces: the mean over the 0.2 s before the outcome (the force strategy's
    end); of a run that did not converge they are where it stopped, and a run the
    force limit stopped has none ("—"). A failure names what ended it.
    """
    lines = [
        "| n | controller | outcome | aligned at (s) | final f_x (N) | final f_y (N) "
        "| thesis f_x (N) | thesis f_y (N) | peak (N) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in sorted(rows, key=lambda r: (r.n, r.controller)):
        lines.append(
            f"| {r.n} | {r.controller} | {r.outcome} | {_f(r.aligned_s, '.2f')} "
            f"| {_f(r.final_fx)} | {_f(r.final_fy)} | {_f(r.thesis_fx)} | {_f(r.thesis_fy)} "
            f"| {_f(r.peak_force)} |"
        )
    ratios = []
    by = {(r.n, r.controller): r for r in rows}
    for n in sorted({r.n for r in rows}):
        nac, acc = by.get((n, "nac")), by.get((n, "accommodation"))
        if (
            nac
            and acc
            and nac.outcome == acc.outcome == "converged"
            and nac.final_force is not None
            and acc.final_force
        ):
            ratios.append(f"n = {n}: {nac.final_force / acc.final_force:.3f}")
    if any(r.controller == "nac" for r in rows) and any(
        r.controller == "accommodation" for r in rows
    ):
        lines += [
            "",
            "final |f| NAC / accommodation, where both converged: "
            + ("; ".join(ratios) if ratios else "no n"),
        ]
    if any(r.n == 6 for r in rows):
        lines += [
            "",
            "n = 6: the thesis doubled the accommodation matrix for this row; the simulated"
            " runs keep the experiment's matrix.",
        ]
    return "\n".join(lines) + "\n"


def write_table2(rows: Sequence[Table2Row], out_dir: Path) -> list[Path]:
    """``table2.md``, ``table2.csv`` and ``table2.png`` (final |f| against n) in ``out_dir``."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    md = out_dir / "table2.md"
    md.write_text("# Table II rerun (final endpoint forces)\n\n" + table2_markdown(rows))
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(
        [
            "n",
            "controller",
            "outcome",
            "aligned_s",
            "final_fx",
            "final_fy",
            "thesis_fx",
            "thesis_fy",
            "peak_force",
            "bag",
        ]
    )
    for r in rows:
        w.writerow(
            [
                r.n,
                r.controller,
                r.outcome,
                r.aligned_s,
                r.final_fx,
                r.final_fy,
                r.thesis_fx,
                r.thesis_fy,
                r.peak_force,
                str(r.bag),
            ]
        )
    csv_path = out_dir / "table2.csv"
    csv_path.write_text(buf.getvalue())
    files = [md, csv_path]
    png = _figure(rows, out_dir / "table2.png")
    if png is not None:
        files.append(png)
    return files


def _figure(rows: Sequence[Table2Row], path: Path) -> Path | None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:  # pragma: no cover - matplotlib is a dependency
        return None
    fig, ax = plt.subplots(figsize=(6, 4))
    for c, colour in zip(CONTROLLERS, ("tab:blue", "tab:red"), strict=True):
        mine = sorted((r for r in rows if r.controller == c), key=lambda r: r.n)
        # runs thrown off the block (final force ~0) are left out; x: ended in contact but
        # did not converge (e.g. jammed)
        pts = [
            (r.n, r.final_force, r.outcome == "converged")
            for r in mine
            if r.final_force is not None and r.final_force >= IN_CONTACT_N
        ]
        for conv, style, what in ((True, "o-", "converged"), (False, "x", "not converged")):
            sel = [(n, f) for n, f, ok in pts if ok is conv]
            if sel:
                ax.plot(
                    [p[0] for p in sel],
                    [p[1] for p in sel],
                    style,
                    color=colour,
                    ms=8,
                    label=f"{c}, simulated ({what})",
                )
        ref = [
            (r.n, math.hypot(r.thesis_fx, r.thesis_fy))
            for r in mine
            if r.thesis_fx is not None and r.thesis_fy is not None
        ]
        if ref:
            ax.plot(*zip(*ref, strict=True), "s--", color=colour, alpha=0.6, label=f"{c} (thesis)")
    ax.set_xlabel("nominal velocity multiple n")
    ax.set_ylabel("final |(f_x, f_y)| [N]")
    ax.set_title("Table II: final force against nominal velocity")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
