"""colcon builds the package (ament_python) into the install tree that ``ros2 run`` expects.

Both ways a ROS user builds: ``colcon build`` (copies) and ``colcon build
--symlink-install`` (a develop install whose package is the source tree).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

from fg_nodes.executables import EXECUTABLES

REPO = Path(__file__).resolve().parents[2]


def _repo_files() -> list[Path]:
    out = subprocess.run(
        ["git", "ls-files", "-co", "--exclude-standard"], cwd=REPO, capture_output=True, text=True
    )
    if out.returncode != 0:
        pytest.skip("not a git checkout")
    return [
        REPO / line for line in out.stdout.splitlines() if line and not line.startswith("bags/")
    ]


@dataclass
class Build:
    """A colcon workspace after the build: its install tree and where Python finds fg_nodes."""

    mode: str
    install: Path
    pythonpath: Path
    egg_info: Path


@pytest.fixture(scope="module", params=["copy", "symlink"])
def build(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Build:
    colcon = shutil.which("colcon")
    if colcon is None:
        pytest.skip("colcon is not installed (pip install colcon-core colcon-ros)")
    mode = str(request.param)
    ws = tmp_path_factory.mktemp(f"ws_{mode}")
    src = ws / "src" / "fg_nodes"
    for f in _repo_files():
        if f.is_file():
            dst = src / f.relative_to(REPO)
            dst.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(f, dst)
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTEST")}
    extra = ["--symlink-install"] if mode == "symlink" else []
    res = subprocess.run(
        [colcon, "build", "--base-paths", "src", *extra],
        cwd=ws,
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
    )
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    install = ws / "install" / "fg_nodes"
    site = next((install / "lib").glob("python3*/site-packages"))
    if mode == "symlink":
        # colcon's pythonpath hook puts the build directory (the develop install) on the path
        develop = ws / "build" / "fg_nodes"
        assert (site / "fg-nodes.egg-link").read_text().split()[0] == str(develop)
        return Build(mode, install, develop, develop / "fg_nodes.egg-info")
    return Build(mode, install, site, next(site.glob("fg_nodes*.egg-info")))


def test_every_node_executable_is_in_lib(build: Build) -> None:
    lib = build.install / "lib" / "fg_nodes"
    entry_points = (build.egg_info / "entry_points.txt").read_text()
    for name, (entry, _cls) in EXECUTABLES.items():
        exe = lib / name
        assert exe.is_file(), f"{name} missing from {lib}"
        assert os.access(exe, os.X_OK)
        assert f"'console_scripts', '{name}'" in exe.read_text()
        assert f"{name} = {entry}" in entry_points
    # and an installed script really starts from the install tree
    env = dict(os.environ, PYTHONPATH=str(build.pythonpath))
    res = subprocess.run([str(lib / "fg"), "--help"], capture_output=True, text=True, env=env)
    assert res.returncode == 0 and "usage: fg" in res.stdout, res.stderr


def test_launch_files_configs_and_ament_index(build: Build) -> None:
    install_tree = build.install
    share = install_tree / "share" / "fg_nodes"
    launch_src = sorted(p.name for p in (REPO / "fg_nodes" / "launch").glob("*.launch.py"))
    assert launch_src
    assert sorted(p.name for p in (share / "launch").glob("*.launch.py")) == launch_src
    for cfg in (REPO / "configs").rglob("*"):
        if cfg.is_file():
            assert (share / "configs" / cfg.relative_to(REPO / "configs")).is_file(), cfg
    assert (share / "package.xml").is_file()
    assert (
        install_tree / "share" / "ament_index" / "resource_index" / "packages" / "fg_nodes"
    ).is_file()


def test_installed_package_runs_from_the_install_tree(build: Build) -> None:
    env = dict(os.environ, PYTHONPATH=str(build.pythonpath))
    code = "import fg_nodes, fg_nodes.paths as p; print(fg_nodes.__file__); print(p.configs_dir())"
    res = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=build.install
    )
    assert res.returncode == 0, res.stderr
    pkg_file, configs = res.stdout.split()
    assert pkg_file.startswith(str(build.pythonpath))
    if build.mode == "copy":
        assert Path(configs) == build.install / "share" / "fg_nodes" / "configs"
    else:  # the develop install finds the configs beside its package, as a checkout does
        assert (Path(configs) / "schema" / "plant.yaml").is_file()
