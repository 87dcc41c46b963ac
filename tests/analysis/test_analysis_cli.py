"""``fg bag report`` writes a summary and PNG figures; ``fg bag play`` republishes a bag."""

from __future__ import annotations

import time
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pytest

import fg_msgs_py
from fg_nodes.analysis.play import BagPlayer, qos_from_bag
from fg_nodes.analysis.series import AnalysisError
from fg_nodes.bag import BagReader
from fg_nodes.boards.recorder import Recorder
from fg_nodes.cli.bag import main as bag_main
from fg_nodes.examples.toy_lockstep import ToyController, ToyPlant
from fg_nodes.runtime import SingleThreadedExecutor, qos_profile_lockstep, stamp_ns
from fg_nodes.runtime.context import create_context

from .test_analysis_metrics import write_run

TOY = ("/toy/force", "/toy/state")


def test_report_writes_summary_and_figures(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    write_run(tmp_path / "run", duration=1.6)
    out = tmp_path / "out"
    assert bag_main(["report", str(tmp_path / "run"), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "| first_contact_s | s | 0.4 |" in text and "success" in text
    assert (out / "summary.md").read_text().count("|") > 40
    assert (out / "summary.csv").read_text().startswith("run,duration_s,")
    for name in ("joint_angles.png", "endpoint_forces.png", "contact_forces.png"):
        png = out / name
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert png.stat().st_size > 10_000
        img = mpimg.imread(png)
        assert img.shape[0] > 300 and img.shape[1] > 500
        assert float(np.std(img[..., :3])) > 0.05  # drawn, not blank
        assert int((img[..., :3].sum(axis=2) < 0.5).sum()) > 1000  # dark curve pixels


def test_report_errors_name_the_problem(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert bag_main(["report", str(tmp_path / "missing")]) == 1
    assert "missing" in capsys.readouterr().err


def record_toy(bag: Path) -> None:
    ctx = create_context([])
    rec = Recorder(
        context=ctx,
        cli_args=["--ros-args", "-p", f"bag_path:={bag}", "-p", "topics:=[/toy/state, /toy/force]"],
    )
    plant = ToyPlant(context=ctx, cli_args=["--ros-args", "-p", "ticks:=200"])
    ctrl = ToyController(context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    for n in (rec, plant, ctrl):
        ex.add_node(n)
    ex.spin_until_idle()
    ctx.shutdown()


def test_play_then_record_is_identical(tmp_path: Path) -> None:
    src, dst = tmp_path / "src", tmp_path / "dst"
    record_toy(src)
    ctx = create_context([])
    rec = Recorder(
        context=ctx,
        cli_args=["--ros-args", "-p", f"bag_path:={dst}", "-p", "use_sim_time:=true"],
    )
    player = BagPlayer(src, rate=0.0, context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(rec)
    ex.add_node(player)
    assert ex.spin_until(lambda: player.done, 10.0)
    ex.spin_until_idle()
    ctx.shutdown()
    original = [m for m in BagReader(src) if m.topic in TOY]
    replayed = [m for m in BagReader(dst) if m.topic in TOY]
    assert len(original) == 201 + 41
    assert replayed == original
    src_topics, dst_topics = BagReader(src).topics(), BagReader(dst).topics()
    for t in TOY:
        assert dst_topics[t].offered_qos_profiles == src_topics[t].offered_qos_profiles
    clock = [m for m in BagReader(dst) if m.topic == "/clock"]
    stamps = [stamp_ns(fg_msgs_py.deserialize(m.data, m.type_name).clock) for m in clock]
    assert stamps == sorted({m.log_time_ns for m in original})
    assert [m.log_time_ns for m in clock] == stamps


def test_play_rate_paces_log_time(tmp_path: Path) -> None:
    src = tmp_path / "src"
    record_toy(src)  # 0.2 s of log time
    ctx = create_context([])
    player = BagPlayer(src, rate=2.0, context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(player)
    t0 = time.monotonic()
    assert ex.spin_until(lambda: player.done, 10.0)
    elapsed = time.monotonic() - t0
    assert 0.1 - 0.005 <= elapsed < 2.0
    assert player.published == 242
    ctx.shutdown()


def test_play_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    src = tmp_path / "src"
    record_toy(src)
    ctx = create_context([])
    with pytest.raises(AnalysisError, match="/nope"):
        BagPlayer(src, topics=["/nope"], context=ctx)
    with pytest.raises(AnalysisError, match="rate"):
        BagPlayer(src, rate=-1.0, context=ctx)
    ctx.shutdown()
    assert bag_main(["play", str(src), "--topics", "/nope", "--backend", "inproc"]) == 1
    assert "/nope" in capsys.readouterr().err
    assert bag_main(["play", str(src), "--rate", "0", "--backend", "inproc"]) == 0
    assert "played 242 messages" in capsys.readouterr().out


def test_qos_round_trip() -> None:
    assert qos_from_bag(qos_profile_lockstep.to_bag_dict()) == qos_profile_lockstep


def test_report_compares_runs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    write_run(tmp_path / "calm", duration=1.6)
    write_run(tmp_path / "chatter", duration=1.6, chatter_cycles=5, chatter_at_end=True)
    out = tmp_path / "cmp"
    assert (
        bag_main(["report", str(tmp_path / "calm"), str(tmp_path / "chatter"), "--out", str(out)])
        == 0
    )
    text = capsys.readouterr().out
    assert "| metric | unit | calm | chatter |" in text
    assert "| chattering |  | no | yes |" in text and "| contact_losses |  | 0 | 5 |" in text
    lines = (out / "summary.csv").read_text().splitlines()
    assert [line.split(",")[0] for line in lines] == ["run", "calm", "chatter"]
    for run in ("calm", "chatter"):
        assert (out / run / "endpoint_forces.png").stat().st_size > 10_000
    assert bag_main(["report", str(tmp_path / "calm"), str(tmp_path / "calm")]) == 1
    assert "must differ" in capsys.readouterr().err
