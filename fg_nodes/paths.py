"""Where fg_nodes finds its configuration files, robot models and bags.

The same code runs from a source checkout (``pip install -e .``), from a plain
``pip install`` of the repository and from a colcon install tree, where the
configs live in ``share/fg_nodes/configs``.
"""

from __future__ import annotations

import os
from pathlib import Path

_PKG_DIR = Path(__file__).resolve().parent


class ConfigNotFoundError(FileNotFoundError):
    """A configuration file that fg_nodes needs could not be found."""


def configs_dir() -> Path:
    """Return the directory holding ``configs/`` (YAML parameter files, URDF, sensor models).

    Search order: ``$FG_CONFIGS``; the source checkout's ``configs/`` next to the
    package; an ament/colcon ``share/fg_nodes/configs``; the copy installed as
    package data.
    """
    env = os.environ.get("FG_CONFIGS")
    candidates: list[Path] = []
    if env:
        candidates.append(Path(env))
    candidates.append(_PKG_DIR.parent / "configs")
    # colcon install tree: <prefix>/lib/pythonX.Y/site-packages/fg_nodes -> <prefix>/share/fg_nodes
    for parent in _PKG_DIR.parents:
        candidates.append(parent / "share" / "fg_nodes" / "configs")
        if len(candidates) > 8:
            break
    candidates.append(_PKG_DIR / "data" / "configs")
    for c in candidates:
        if c.is_dir():
            return c
    raise ConfigNotFoundError(
        "fg_nodes configs directory not found; set FG_CONFIGS to the repository's configs/ "
        f"(looked in: {', '.join(str(c) for c in candidates)})"
    )


def config_path(name: str) -> Path:
    """Return the path of ``configs/<name>``, raising ConfigNotFoundError naming it if absent."""
    p = configs_dir() / name
    if not p.exists():
        raise ConfigNotFoundError(f"configuration file {name!r} not found in {p.parent}")
    return p


def bags_dir() -> Path:
    """Return the directory where experiments write their bags (``$FG_BAGS`` or ``./bags``)."""
    env = os.environ.get("FG_BAGS")
    return Path(env) if env else Path.cwd() / "bags"
