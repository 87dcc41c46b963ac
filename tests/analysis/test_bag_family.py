"""``fg bag report`` tells a bag's family from its metadata, or from its topics when
``ros2 bag record`` wrote it, and reports what each kind of run shows."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from fg_nodes.analysis.family import detect_family, family_report
from fg_nodes.analysis.series import AnalysisError
from fg_nodes.bag import BagReader, BagWriter
from fg_nodes.cli.bag import main as bag_main
from fg_nodes.ddc import amplitude_from_bag
from fg_nodes.graphs import ddc, mobile_reach
from fg_nodes.runtime.compose import run_until_idle


def _strip_metadata(bag: Path, out: Path) -> Path:
    """The bag as ``ros2 bag record`` would have written it: no custom data."""
    reader = BagReader(bag)
    w = BagWriter(out)
    for name, info in reader.topics().items():
        w.add_topic(name, info.type, info.msgdef, type_hash=info.type_description_hash)
    with w:
        for topic, _type, t_ns, data in reader.messages():
            w.write(topic, data, t_ns)
    return out


@pytest.fixture(scope="module")
def mobile_bags(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("family")
    bags = {"ddc": root / "ddc", "mobile_reach": root / "reach"}
    run_until_idle(ddc({"freq": "1", "bag_path": str(bags["ddc"]), "max_time": "0.5"}))
    run_until_idle(mobile_reach({"bag_path": str(bags["mobile_reach"]), "max_time": "0.5"}))
    return bags


def test_the_family_comes_from_the_metadata_and_else_from_the_topics(
    mobile_bags: dict[str, Path], tmp_path: Path
) -> None:
    for family, bag in mobile_bags.items():
        assert detect_family(bag) == family
        assert BagReader(bag).metadata.custom_data["experiment"].startswith(family)
        plain = _strip_metadata(bag, tmp_path / f"plain_{family}")
        assert not BagReader(plain).metadata.custom_data
        assert detect_family(plain) == family


def test_a_ddc_bag_reports_its_amplitude_as_the_bag_says(
    mobile_bags: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = mobile_bags["ddc"]
    rc = bag_main(["report", str(bag), "--out", str(tmp_path / "rep")])
    out = capsys.readouterr().out
    assert rc == 0, out
    x, y = amplitude_from_bag(bag, settle=0.0)  # the run is shorter than the settling
    assert f"end-effector amplitude over the whole run: x {x:.3g} mm, y {y:.3g} mm" in out
    assert (tmp_path / "rep" / "tip_error.png").exists()
    rep = family_report(bag, tmp_path / "rep2")
    assert rep.family == "ddc" and rep.files[0].read_text() == rep.markdown
    assert x > 0.0 and y > 0.0


def test_a_reach_bag_reports_the_zmp_and_the_guard(
    mobile_bags: dict[str, Path], tmp_path: Path
) -> None:
    rep = family_report(mobile_bags["mobile_reach"], tmp_path / "rep")
    assert "zmp extreme" in rep.markdown and "would tip: no" in rep.markdown
    assert any(f.name == "reach_zmp.png" for f in rep.files)


def test_the_rigs_bags_report_as_their_families(tmp_path: Path) -> None:
    from fg_nodes.impedance import impedance_once, write_impedance_bag
    from fg_nodes.press import press_once, write_press_bag

    press = write_press_bag(press_once(125.0, 0.02), tmp_path / "press")
    assert detect_family(press) == "press"
    assert "chatter" in family_report(press).markdown  # Table I: product 2.5 chatters
    imp = write_impedance_bag(
        impedance_once("nac", "damping", duration=1.0), tmp_path / "imp", law="nac", case="damping"
    )
    rep = family_report(imp)
    assert rep.family == "impedance" and "RMS deviation from the ideal response" in rep.markdown
    plain = _strip_metadata(imp, tmp_path / "imp_plain")
    rep = family_report(plain)
    assert rep.family == "impedance" and "no ideal response" in rep.markdown


def test_a_bag_of_no_family_is_refused_naming_its_topics(tmp_path: Path) -> None:
    src = Path(__file__).resolve().parents[1] / "fixtures" / "jazzy_sample"
    bag = tmp_path / "jazzy"
    shutil.copytree(src, bag)
    with pytest.raises(AnalysisError, match="/fg/wrench"):
        detect_family(bag)
    with pytest.raises(AnalysisError, match="no joint, wrench or contact topic"):
        family_report(bag, tmp_path / "r", family="alignment")


def test_a_contact_bag_reports_how_often_each_state_was_named(tmp_path: Path) -> None:
    from fg_nodes.contact import run_contact

    run = run_contact(0.0, tmp_path / "contact", samples=5)
    assert detect_family(run.bag) == "contact"
    plain = _strip_metadata(run.bag, tmp_path / "plain")
    assert detect_family(plain) == "contact"
    rep = family_report(run.bag)
    assert "| 0 | 100 % | 100 % | 100 % | 100 % | 100 % | 100 % |" in rep.markdown
