"""``fg bag report``: a run's metrics (printed, Markdown and CSV) and its figures."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from fg_nodes.analysis.figures import write_figures
from fg_nodes.analysis.metrics import (
    MetricSettings,
    RunMetrics,
    compute_metrics,
    metrics_csv,
    metrics_markdown,
)
from fg_nodes.analysis.series import AnalysisError, load_run


@dataclass(frozen=True)
class Report:
    """What :func:`write_report` produced: the metrics, the summary text and the files."""

    metrics: RunMetrics
    markdown: str
    files: tuple[Path, ...]


def write_report(
    bag: Path | str,
    out_dir: Path | str | None = None,
    *,
    settings: MetricSettings | None = None,
    recover: bool = False,
) -> Report:
    """Analyse ``bag``; write ``summary.md``, ``summary.csv`` and the PNG figures to ``out_dir``.

    ``out_dir`` defaults to ``<bag>_report`` beside the bag (the bag directory itself holds
    only what the recorder wrote), as ``fg experiment`` writes it.
    """
    bag = Path(bag)
    data = load_run(bag, recover=recover)
    metrics = compute_metrics(data, settings)
    out = Path(out_dir) if out_dir is not None else bag.parent / f"{bag.name}_report"
    out.mkdir(parents=True, exist_ok=True)
    rows = {bag.name: metrics}
    md = f"# Run {bag.name}\n\n" + metrics_markdown(rows)
    (out / "summary.md").write_text(md)
    (out / "summary.csv").write_text(metrics_csv(rows))
    figures = write_figures(data, metrics, out)
    return Report(metrics, md, (out / "summary.md", out / "summary.csv", *figures))


def write_comparison(
    bags: list[Path | str],
    out_dir: Path | str,
    *,
    settings: MetricSettings | None = None,
    recover: bool = False,
) -> Report:
    """Analyse several runs: each run's figures in ``out_dir/<bag name>/``, one summary table.

    The table (``summary.md``, ``summary.csv`` in ``out_dir``) has one column
    (Markdown) or line (CSV) per run, e.g. NAC against accommodation. The
    returned :attr:`Report.metrics` is the first run's.
    """
    if not bags:
        raise AnalysisError("no bag to report on")
    names = [Path(b).name for b in bags]
    if len(set(names)) != len(names):
        raise AnalysisError(f"bag names must differ to share one table: {', '.join(names)}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rows: dict[str, RunMetrics] = {}
    files: list[Path] = []
    for bag, name in zip(bags, names, strict=True):
        data = load_run(bag, recover=recover)
        rows[name] = compute_metrics(data, settings)
        files += write_figures(data, rows[name], out / name)
    md = "# Runs " + ", ".join(names) + "\n\n" + metrics_markdown(rows)
    (out / "summary.md").write_text(md)
    (out / "summary.csv").write_text(metrics_csv(rows))
    return Report(rows[names[0]], md, (out / "summary.md", out / "summary.csv", *files))
