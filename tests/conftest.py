"""The suite's tiers: a plain ``pytest`` is the quick tier; ``--slow`` adds the system tests.

Tests marked ``slow`` (whole experiments, one process per node, every board on rclpy)
are deselected unless ``--slow`` is given; ``.ci/run`` and the README's test command
give it, so CI runs everything.

The fixture ``schema_typestore`` gives a rosbags type store that knows a type from a bag's
``ros2msg`` schema text alone, as a reader of the bag would.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import pytest


@pytest.fixture
def schema_typestore() -> Callable[[str, str], Any]:
    """``store(schema, name)``: a rosbags Jazzy type store with ``name`` and every type its
    ``ros2msg`` schema text defines registered from that text."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    def store(schema: str, name: str) -> Any:
        ts = get_typestore(Stores.ROS2_JAZZY)
        parts = schema.split("=" * 80 + "\n")
        types = dict(get_types_from_msg(parts[0], name))
        for part in parts[1:]:
            head, _, body = part.partition("\n")
            pkg, short = head.removeprefix("MSG: ").split("/")
            types.update(get_types_from_msg(body, f"{pkg}/msg/{short}"))
        ts.register(types)
        return ts

    return store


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
