"""``fg experiment ddc``: the mobile robot paper's Table 2 run, its bag and its summary line."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from fg_nodes.cli.experiment import main
from fg_nodes.ddc import amplitude_from_bag, duration_for

pytestmark = pytest.mark.slow


def test_a_ddc_run_writes_its_bag_and_ends_with_the_amplitude(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    rc = main(["ddc", "--freq", "1", "--ddc", "off", "on", "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert rc == 0, out
    lines = out.strip().splitlines()
    pat = re.compile(
        r"^1 Hz, DDC (on|off): end-effector amplitude: x ([\d.e-]+) mm, y ([\d.e-]+) mm$"
    )
    found = {m.group(1): (float(m.group(2)), float(m.group(3))) for m in map(pat.match, lines) if m}
    assert set(found) == {"on", "off"}
    assert lines[-1].startswith("1 Hz, DDC on: end-effector amplitude:")
    # the numbers are the bags' own
    for mode in ("off", "on"):
        x, y = amplitude_from_bag(tmp_path / f"ddc_{mode}_1Hz")
        assert found[mode] == pytest.approx((x, y), rel=5e-3)
    assert found["on"][1] < found["off"][1] / 8.0
    assert "| 1 | off |" in out and "| 52 | 41 |" in out  # the paper's row beside ours


def test_the_bag_is_a_rosbag2_bag_with_the_mobile_topics(tmp_path: Path) -> None:
    from rosbags.highlevel import AnyReader

    from fg_nodes.ddc import DDC_TOPICS, run_ddc

    row = run_ddc(100.0, True, tmp_path / "b")
    with AnyReader([row.bag]) as reader:
        topics = {c.topic: c.msgtype for c in reader.connections}
        assert topics == DDC_TOPICS  # nothing on /diagnostics: no board had to report
        n = sum(1 for c, _, _ in reader.messages() if c.topic == "/mobile/imu")
    assert n == round(duration_for(100.0) * 1000) + 1  # ticks 0 to the end


def test_bad_frequencies_and_bags_are_refused_naming_them(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="frequency"):
        duration_for(0.0)
    with pytest.raises(Exception, match="nothing"):
        amplitude_from_bag(tmp_path / "nothing")


def test_a_reach_prints_the_zmp_against_the_footprint_from_its_bag(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from fg_nodes.ddc import reach_from_bag

    rc = main(["reach", "--guard", "on", "--max-time", "1.0", "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert rc == 0, out
    line = out.strip().splitlines()[-1]
    m = re.match(
        r"^guard on: zmp extreme (-?[\d.]+) m in footprint \[(-?[\d.]+), (-?[\d.]+)\] m;"
        r" would tip: no; guard slowed the motion (\d+) times",
        line,
    )
    assert m, line
    row = reach_from_bag(tmp_path / "reach_guard_on", True)
    assert float(m.group(1)) == pytest.approx(row.zmp_extreme, abs=1e-3)
    assert (tmp_path / "reach_zmp.png").stat().st_size > 0
