"""``fg design``: output and exit codes."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
import yaml

from fg_nodes.cli import design as design_cli
from fg_nodes.core.accommodation import design_geometry
from fg_nodes.loaders import load_geometry
from fg_nodes.paths import config_path


def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    rc = design_cli.main(list(argv))
    out = capsys.readouterr()
    return rc, out.out, out.err


def _param_line(out: str) -> list[float]:
    m = re.search(r"^accommodation_matrix: \[(.*)\]$", out, re.M)
    assert m, out
    return [float(x) for x in m.group(1).split(",")]


def test_thesis_design_prints_everything_and_fails_si_test2(
    capsys: pytest.CaptureFixture[str],
) -> None:
    rc, out, _ = _run(capsys)
    assert rc == 1
    assert "rank W = 3: deterministic" in out
    assert re.search(r"tests in geometry units:\n  test 1 .*PASS", out)
    unit_block = out.split("tests in geometry units:")[1].split("tests re-run in SI")[0]
    assert unit_block.count("PASS") == 3 and "FAIL" not in unit_block
    si_block = out.split("tests re-run in SI")[1]
    assert re.search(r"test 2 .*FAIL", si_block)
    assert "SI test 2 (Gᵀ soh(A) ≤ 0) fails at fixel pair(s) (1,2), (2,2), (2,3)" in out
    rep = design_geometry(load_geometry())
    np.testing.assert_allclose(_param_line(out), rep.A_si.reshape(-1), rtol=1e-8)


def test_unit_consistent_velocity_scale_passes(capsys: pytest.CaptureFixture[str]) -> None:
    rc, out, _ = _run(capsys, "--velocity-scale", "0.05")
    assert rc == 0
    assert "FAIL" not in out and "result: PASS" in out


def test_nondeterministic_geometry(capsys: pytest.CaptureFixture[str]) -> None:
    path = str(config_path("geometry/nondeterministic.yaml"))
    rc, out, _ = _run(capsys, "--geometry", path)
    assert rc == 1
    assert "not deterministic: rank W = 2" in out


def test_bad_v0_and_bad_alpha(capsys: pytest.CaptureFixture[str]) -> None:
    rc, out, _ = _run(capsys, "--velocity-scale", "0.05", "--v0", "0.01", "0", "0")
    assert rc == 1 and "test 1 (Wᵀv0 < 0) fails" in out
    alpha = ["1", "0.3", "0", "0", "1", "0", "0", "0", "1"]
    rc, out, _ = _run(capsys, "--velocity-scale", "0.05", "--alpha", *alpha)
    assert rc == 0
    alpha[1] = "-0.3"
    rc, out, _ = _run(capsys, "--velocity-scale", "0.05", "--alpha", *alpha)
    assert rc == 1 and "unit test 2 (Gᵀ soh(A) ≤ 0) fails at fixel pair(s) (1,2)" in out


def test_objective_proposes_a_passing_alpha(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    out_file = tmp_path / "seq.yaml"
    rc, out, _ = _run(
        capsys,
        "--velocity-scale",
        "0.05",
        "--objective",
        "passivity",
        "--params-out",
        str(out_file),
    )
    assert rc == 0 and "proposed alpha (objective passivity" in out
    params = yaml.safe_load(out_file.read_text())["sequencer"]["ros__parameters"]
    np.testing.assert_allclose(params["accommodation_matrix"], _param_line(out), rtol=1e-8)
    assert params["nominal_twist"] == pytest.approx([-0.01, 0.02, 0.0])


def test_objective_with_thesis_scaling_finds_no_si_design(
    capsys: pytest.CaptureFixture[str],
) -> None:
    rc, out, _ = _run(capsys, "--objective", "passivity")
    assert rc == 1
    assert "no valid A exists for this geometry: the SI re-check" in out
    assert "c_v = 0.01 m" in out


def test_usage_errors(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    rc, _, err = _run(capsys, "--objective", "eig", "--alpha", *["1"] * 9)
    assert rc == 2 and "either --alpha or --objective" in err
    rc, _, err = _run(capsys, "--geometry", str(tmp_path / "none.yaml"))
    assert rc == 2 and "cannot read geometry file" in err
    with pytest.raises(SystemExit) as exc:
        design_cli.main(["--objective", "fastest"])
    assert exc.value.code == 2
