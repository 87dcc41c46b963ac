"""fg bag info / reindex: output modelled on ros2 bag info, clear errors, --help."""

from __future__ import annotations

import shutil
from pathlib import Path
from types import ModuleType

import pytest

from fg_nodes.bag import BagWriter
from fg_nodes.cli import bag as bag_cli
from fg_nodes.cli import main as fg_main


def test_info_on_the_jazzy_fixture(fixture_bag: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert bag_cli.main(["info", str(fixture_bag)]) == 0
    out = capsys.readouterr().out
    lines = out.splitlines()
    assert "Files:             jazzy_sample_0.mcap" in lines
    assert "Storage id:        mcap" in lines
    assert "ROS Distro:        jazzy" in lines
    assert "Duration:          1.980683638s" in lines
    assert "Messages:          200" in lines
    assert any(
        line.startswith("Start:") and line.endswith("(1797290499.475830260)") for line in lines
    )
    assert any(
        line.startswith("End:") and line.endswith("(1797290501.456513898)") for line in lines
    )
    size = (fixture_bag / "jazzy_sample_0.mcap").stat().st_size
    assert f"Bag size:          {size / 1024:.1f} KiB" in lines
    assert (
        "Topic information: Topic: /fg/wrench | Type: geometry_msgs/msg/WrenchStamped | "
        "Count: 100 | Serialization Format: cdr"
    ) in lines
    assert (
        "                   Topic: /fg/joint_states | Type: sensor_msgs/msg/JointState | "
        "Count: 100 | Serialization Format: cdr"
    ) in lines


def test_info_through_the_fg_dispatcher(
    fixture_bag: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert fg_main(["bag", "info", "-t", str(fixture_bag)]) == 0
    assert capsys.readouterr().out.split() == ["/fg/wrench", "/fg/joint_states"]


def test_errors_are_clear_and_nonzero(
    tmp_path: Path, fixture_bag: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert bag_cli.main(["info", str(tmp_path / "nope")]) == 1
    err = capsys.readouterr().err
    assert "fg bag info: error:" in err and "nope" in err and "does not exist" in err
    bag = tmp_path / "bag"
    shutil.copytree(fixture_bag, bag)
    (bag / "jazzy_sample_0.mcap").write_bytes(b"garbage" * 10)
    assert bag_cli.main(["info", str(bag)]) == 1
    assert "not an MCAP file" in capsys.readouterr().err
    assert bag_cli.main(["reindex", str(tmp_path / "nope")]) == 1
    assert "does not exist" in capsys.readouterr().err
    assert bag_cli.main(["frobnicate"]) == 2
    assert bag_cli.main([]) == 2


@pytest.mark.parametrize("argv", [["--help"], ["info", "--help"], ["reindex", "--help"]])
def test_help(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    assert bag_cli.main(argv) == 0
    assert "usage: fg bag" in capsys.readouterr().out


def test_reindex_and_recover_from_the_command_line(
    tmp_path: Path, payloads: ModuleType, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = tmp_path / "bag"
    with BagWriter(bag, chunk_size=2048) as w:
        payloads.add_topics(w)
        for topic, data, ns in payloads.stream(100):
            w.write(topic, data, ns)
    raw = (bag / "bag_0.mcap").read_bytes()
    (bag / "bag_0.mcap").write_bytes(raw[: len(raw) * 2 // 3])
    assert bag_cli.main(["info", str(bag)]) == 1
    assert "truncated" in capsys.readouterr().err
    assert bag_cli.main(["info", "--recover", str(bag)]) == 0
    out = capsys.readouterr().out
    assert "Recovered from a truncated bag" in out
    count = int(next(x for x in out.splitlines() if x.startswith("Messages:")).split()[1])
    assert 0 < count < 200
    assert bag_cli.main(["reindex", str(bag)]) == 0
    out = capsys.readouterr().out
    assert f"reindexed {bag}: {count} messages on 2 topics" in out
    assert "rebuilt bag_0.mcap" in out
    assert bag_cli.main(["info", str(bag)]) == 0
    assert f"Messages:          {count}" in capsys.readouterr().out.splitlines()
