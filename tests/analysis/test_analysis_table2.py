"""The Table II rerun: rows from real runs, the thesis' numbers beside them, the files."""

from __future__ import annotations

from pathlib import Path

import pytest

from fg_nodes.analysis import compute_metrics, load_run
from fg_nodes.table2 import (
    FINAL_WINDOW_S,
    Table2Error,
    Table2Row,
    run_table2,
    table2_markdown,
    thesis_table2,
    write_table2,
)


def test_thesis_table_is_the_published_one() -> None:
    t = thesis_table2()
    assert sorted(t) == [1, 2, 3, 4, 6]
    assert t[1] == {"accommodation": None, "nac": (1.7, -3.0)}
    assert t[4]["accommodation"] == (28.0, -47.0)


def test_malformed_reference_is_named(tmp_path: Path) -> None:
    bad = tmp_path / "t.yaml"
    bad.write_text("table2:\n  1: {nac: [1.0]}\n")
    with pytest.raises(Table2Error, match=r"n = 1, nac: expected \[f_x, f_y\]"):
        thesis_table2(bad)


def _row(n: int, controller: str, fx: float, fy: float, outcome: str = "converged") -> Table2Row:
    return Table2Row(n, controller, outcome, fx, fy, 10.0, 5.0, None, None, Path("x"))


def test_ratio_only_where_both_converged() -> None:
    text = table2_markdown(
        [
            _row(2, "nac", 3.0, -4.0),
            _row(2, "accommodation", 6.0, -8.0),
            _row(3, "nac", 3.0, -4.0),
            _row(3, "accommodation", 6.0, -8.0, outcome="failed"),  # jammed: no equilibrium
        ]
    )
    ratios = text.split("where both converged: ")[1]
    assert ratios.startswith("n = 2: 0.500") and "n = 3" not in ratios
    only_failed = table2_markdown(
        [_row(3, "nac", 3.0, -4.0), _row(3, "accommodation", 6.0, -8.0, "failed")]
    )
    assert "where both converged: no n" in only_failed


@pytest.mark.slow
def test_rows_come_from_the_runs_bags(tmp_path: Path) -> None:
    seen: list[Table2Row] = []
    rows = run_table2(tmp_path, ns=[1], controllers=["nac"], max_time_s=3.0, on_row=seen.append)
    assert rows == seen and len(rows) == 1
    (r,) = rows
    data = load_run(tmp_path / "nac_n1")
    m = compute_metrics(data)
    assert r.outcome == m.outcome
    # the final forces are the wrench's mean over the window before the outcome (or the end)
    end = m.outcome_s if m.outcome_s is not None else float(data.wrench.t[-1])
    sel = (data.wrench.t >= end - FINAL_WINDOW_S) & (data.wrench.t <= end)
    assert (r.final_fx, r.final_fy) == pytest.approx(
        (float(data.wrench.values[sel, 0].mean()), float(data.wrench.values[sel, 1].mean()))
    )
    assert (r.thesis_fx, r.thesis_fy) == (1.7, -3.0)
    files = write_table2(rows, tmp_path / "out")
    assert [f.name for f in files] == ["table2.md", "table2.csv", "table2.png"]
    assert "| 1 | nac |" in files[0].read_text()
    with pytest.raises(Table2Error, match=r"nominal_twist_multiple: 7 is above the maximum 6"):
        run_table2(tmp_path, ns=[7])


def test_a_failure_names_what_ended_it() -> None:
    from fg_nodes.table2 import _outcome_label

    assert _outcome_label("failed", "timeout: step align ran 15.000 s") == "failed (timeout)"
    assert _outcome_label("failed", "force limit: |f| = 85 N > 80 N") == "failed (force limit)"
    assert _outcome_label("converged", "all fixel forces ≥ 0.5 N") == "converged"
