"""Thin setup.py for colcon/ament_python; the metadata lives in pyproject.toml.

Under colcon the node executables (``ros2 run fg_nodes <node>``) are added as
console scripts, which setup.cfg sends to ``lib/fg_nodes``, and the launch
files and configs go to ``share/fg_nodes``. A plain ``pip install`` installs
only the ``fg`` command, so that node names such as ``host`` never shadow
system commands on PATH.
"""

import os
import re
import runpy
from pathlib import Path

from setuptools import find_packages, setup
from setuptools.dist import Distribution

HERE = Path(__file__).resolve().parent
# pyproject.toml says the same; colcon's --symlink-install runs this file without it
PACKAGES = find_packages(where=str(HERE), include=["fg_nodes*", "fg_msgs_py*"])
NAME = "fg_nodes"
VERSION = re.search(r"<version>([^<]+)</version>", (HERE / "package.xml").read_text()).group(1)
SCRIPTS = ["fg = fg_nodes.cli:entry", "fg-nodes = fg_nodes.cli:entry"]


def _colcon_build() -> bool:
    return any(k.startswith("COLCON") for k in os.environ) or "AMENT_PREFIX_PATH" in os.environ


def _rel(p: Path) -> str:
    return str(p.relative_to(HERE))


def _config_files() -> list[tuple[str, list[str]]]:
    out = []
    for d in sorted({p.parent for p in (HERE / "configs").rglob("*") if p.is_file()}):
        rel = d.relative_to(HERE)
        files = sorted(str(p.relative_to(HERE)) for p in d.iterdir() if p.is_file())
        out.append((f"share/fg_nodes/{rel}", files))
    return out


def _data_files() -> list[tuple[str, list[str]]]:
    return [
        ("share/ament_index/resource_index/packages", ["resource/fg_nodes"]),
        ("share/fg_nodes", ["package.xml"]),
        (
            "share/fg_nodes/launch",
            sorted(_rel(p) for p in (HERE / "fg_nodes/launch").glob("*.launch.py")),
        ),
        *_config_files(),
    ]


class _ColconDistribution(Distribution):
    """colcon reads the distribution with ast.literal_eval: keep python_requires a plain string."""

    def parse_config_files(self, *args, **kwargs):  # type: ignore[no-untyped-def]
        super().parse_config_files(*args, **kwargs)
        if self.python_requires is not None:
            self.python_requires = str(self.python_requires)
            self.metadata.python_requires = self.python_requires


if _colcon_build():
    executables = runpy.run_path(str(HERE / "fg_nodes" / "executables.py"))["console_scripts"]()
    setup(
        name=NAME,
        version=VERSION,
        packages=PACKAGES,
        entry_points={"console_scripts": SCRIPTS + executables},
        data_files=_data_files(),
        distclass=_ColconDistribution,
    )
else:
    setup(
        name=NAME,
        version=VERSION,
        packages=PACKAGES,
        entry_points={"console_scripts": SCRIPTS},
        data_files=_config_files(),
    )
