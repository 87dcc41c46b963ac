"""The suite's tiers: a plain ``pytest`` is the quick tier; ``--slow`` adds the system tests.

Tests marked ``slow`` (whole experiments, one process per node, every board on rclpy)
are deselected unless ``--slow`` is given; ``.ci/run`` and the README's test command
give it, so CI runs everything.
"""

from __future__ import annotations

import pytest


def pytest_addoption(parser: pytest.Parser) -> None:
    """``--slow``: run the slow system tests too."""
    parser.addoption(
        "--slow", action="store_true", default=False, help="also run the tests marked slow"
    )


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Deselect the ``slow`` tests unless ``--slow`` (or a ``-m`` naming them) is given."""
    if config.getoption("--slow") or "slow" in (config.getoption("-m") or ""):
        return
    keep = [i for i in items if i.get_closest_marker("slow") is None]
    dropped = [i for i in items if i.get_closest_marker("slow") is not None]
    if dropped:
        config.hook.pytest_deselected(items=dropped)
        items[:] = keep
