"""Bag -> metrics, tables and figures of alignment runs (reads bags only, never live state).

- :func:`load_run` reads a run's joint angles, endpoint forces, fixel forces and
  sequencer status from its bag (:mod:`fg_nodes.analysis.series`);
- :func:`compute_metrics` gives first contact, convergence, final forces, peak
  force, outcome and chatter indicators (:mod:`fg_nodes.analysis.metrics`);
- :func:`write_figures` / :func:`write_report` / :func:`write_comparison` write
  thesis-style PNG figures and a Markdown/CSV summary (one run, or several side
  by side); :class:`BagPlayer` republishes a bag (``fg bag play``).
"""

from fg_nodes.analysis.metrics import (
    MetricSettings,
    RunMetrics,
    compute_metrics,
    metrics_csv,
    metrics_markdown,
)
from fg_nodes.analysis.series import AnalysisError, RunData, Series, load_run

__all__ = [
    "AnalysisError",
    "BagPlayer",
    "MetricSettings",
    "Report",
    "RunData",
    "RunMetrics",
    "Series",
    "compute_metrics",
    "load_run",
    "metrics_csv",
    "metrics_markdown",
    "write_comparison",
    "write_figures",
    "write_report",
]


def __getattr__(name: str) -> object:
    """Import the matplotlib- and runtime-dependent parts only when they are used."""
    if name == "write_figures":
        from fg_nodes.analysis.figures import write_figures

        return write_figures
    if name in ("write_report", "write_comparison", "Report"):
        from fg_nodes.analysis import report

        return getattr(report, name)
    if name == "BagPlayer":
        from fg_nodes.analysis.play import BagPlayer

        return BagPlayer
    raise AttributeError(f"module 'fg_nodes.analysis' has no attribute {name!r}")
