"""Shared fixtures of the bag tests: the Jazzy reference bag and real CDR payloads."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType

import pytest

FIXTURE_BAG = Path(__file__).resolve().parents[1] / "fixtures" / "jazzy_sample"


def load_helper() -> ModuleType:
    """Import tests/bag/bag_payloads.py by path (test modules are not a package)."""
    path = Path(__file__).with_name("bag_payloads.py")
    spec = importlib.util.spec_from_file_location("bag_payloads", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="session")
def payloads() -> ModuleType:
    """The payload helper module (JointState / WrenchStamped CDR from rosbags)."""
    return load_helper()


@pytest.fixture(scope="session")
def fixture_bag() -> Path:
    """The bag written by a real Jazzy ``ros2 bag record -s mcap``."""
    return FIXTURE_BAG
