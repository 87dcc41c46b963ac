"""A plain (non-editable) install of the wheel finds its configs outside the source checkout."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.slow


def test_wheel_ships_the_configs(tmp_path: Path) -> None:
    wheels = tmp_path / "wheels"
    res = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", str(REPO), "--no-deps", "-q", "-w", str(wheels)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    if res.returncode != 0 and "No module named pip" in res.stderr:
        pytest.skip("pip is not available")
    assert res.returncode == 0, res.stderr[-2000:]
    (wheel,) = wheels.glob("fg_nodes-*.whl")
    prefix = tmp_path / "prefix"
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "install",
            "-q",
            "--no-deps",
            "--no-build-isolation",
            "--ignore-installed",  # else pip uninstalls the environment's own fg_nodes
            "--prefix",
            str(prefix),
            str(wheel),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert res.returncode == 0, res.stderr[-2000:]
    (site,) = prefix.glob("lib/python3*/site-packages")
    env = {k: v for k, v in os.environ.items() if k != "FG_CONFIGS"}
    env["PYTHONPATH"] = str(site)
    # run from elsewhere: the installed package, not the checkout, must answer
    probe = (
        "import fg_nodes, fg_nodes.paths as p, fg_nodes.runtime.schema as s;"
        "print(fg_nodes.__file__); print(p.configs_dir());"
        "print(len(s.board_schema('sequencer').params))"
    )
    res = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, cwd=tmp_path, env=env
    )
    assert res.returncode == 0, res.stderr[-2000:]
    pkg, configs, count = res.stdout.split()
    assert Path(pkg).is_relative_to(site)
    assert Path(configs) == prefix / "share" / "fg_nodes" / "configs"
    assert int(count) > 20
    for name in ("adeptone.urdf", "plant.yaml", "thesis/alignment_nac.yaml"):
        assert (Path(configs) / name).read_bytes() == (REPO / "configs" / name).read_bytes()
