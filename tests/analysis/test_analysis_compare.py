"""``fg bag compare``: two recordings of one run are the same; another run is not."""

from __future__ import annotations

from pathlib import Path

import pytest

from fg_nodes.analysis.compare import compare_runs
from fg_nodes.cli.bag import main as bag_main
from fg_nodes.experiment import run_alignment


def test_same_run_same_messages_another_seed_differs(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    a = run_alignment("nac", bag_path=tmp_path / "a", max_time_s=0.05).bag_path
    b = run_alignment("nac", bag_path=tmp_path / "b", max_time_s=0.05).bag_path
    c = run_alignment("nac", bag_path=tmp_path / "c", max_time_s=0.05, seed=1).bag_path
    assert compare_runs(a, b) == []
    assert bag_main(["compare", str(a), str(b)]) == 0
    differences = compare_runs(c, a)
    assert any(d.startswith("/plant/jr3_raw:") for d in differences), differences
    assert bag_main(["compare", str(c), str(a)]) == 1
    assert "/plant/jr3_raw" in capsys.readouterr().out
    # a topic left out is reported, unless declared absent
    assert compare_runs(a, b, absent=("/tf",)) == ["/tf: expected absent, has 51 messages"]
