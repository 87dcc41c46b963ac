"""Backend selection: real rosidl classes under ROS 2 (rclpy), else fg_msgs_py's own classes.

:func:`rosidl_enabled` is true iff the environment variable ``FG_BACKEND`` is ``rclpy``, or it is
unset/empty/``auto`` in a sourced ROS 2 environment (``AMENT_PREFIX_PATH`` set) where
``import rclpy`` succeeds. Any other value (``dds``, ``inproc``, …) selects the pure-Python
classes, and so does ``auto`` beside an rclpy installed from the package index into a plain
virtual environment: there the rclpy backend is chosen explicitly (``FG_BACKEND=rclpy``).
The generated public modules (``fg_msgs_py.<pkg>.msg`` and
``.srv``, and the package ``__init__`` re-exports) resolve each name through :func:`resolve`.
"""

from __future__ import annotations

import importlib
import os
import sys
from typing import Any

_rclpy_importable: bool | None = None
#: the pure-Python classes already resolved, (pkg, iface, name) -> class: they do not depend
#: on the environment, only whether they are chosen does
_pure: dict[tuple[str, str, str], Any] = {}
#: what :func:`classes` returned, by (pkg, iface, names, rosidl)
_classes: dict[tuple[str, str, tuple[str, ...], bool], tuple[Any, ...]] = {}


def _rclpy_available() -> bool:
    global _rclpy_importable
    if "rclpy" in sys.modules:
        return sys.modules["rclpy"] is not None
    if _rclpy_importable is None:
        try:
            importlib.import_module("rclpy")
        except ImportError:
            _rclpy_importable = False
        else:
            _rclpy_importable = True
    return _rclpy_importable


def reset_cache() -> None:
    """Forget the cached result of the ``import rclpy`` probe (for tests)."""
    global _rclpy_importable
    _rclpy_importable = None


def rosidl_enabled() -> bool:
    """Return True if message names resolve to the real rosidl classes (see module doc)."""
    backend = os.environ.get("FG_BACKEND", "").strip().lower()
    if backend == "rclpy":
        return True
    if backend not in ("", "auto"):
        return False
    return bool(os.environ.get("AMENT_PREFIX_PATH", "").strip()) and _rclpy_available()


def resolve(pkg: str, iface: str, name: str, names: list[str]) -> Any:
    """Return the class ``name`` of ``<pkg>/<iface>`` for the active backend.

    Raises AttributeError if ``name`` is not one of ``names`` (the types fg_msgs_py provides).
    """
    rosidl = rosidl_enabled()
    cls = None if rosidl else _pure.get((pkg, iface, name))
    if cls is not None:
        return cls
    if name not in names:
        raise AttributeError(f"module 'fg_msgs_py.{pkg}.{iface}' has no attribute {name!r}")
    return _lookup(pkg, iface, (name,), rosidl)[0]


def classes(pkg: str, iface: str, *names: str) -> tuple[Any, ...]:
    """Several classes of ``<pkg>/<iface>`` (names fg_msgs_py provides) for the active
    backend, with one backend check for all of them (for code that builds messages on
    every tick)."""
    rosidl = rosidl_enabled()
    key = (pkg, iface, names, rosidl)
    found = _classes.get(key)
    if found is None:
        found = _classes[key] = _lookup(pkg, iface, names, rosidl)
    return found


def _lookup(pkg: str, iface: str, names: tuple[str, ...], rosidl: bool) -> tuple[Any, ...]:
    if not rosidl:
        out = tuple(_pure.get((pkg, iface, n)) for n in names)
        if all(c is not None for c in out):
            return out
        mod = importlib.import_module(f"fg_msgs_py.{pkg}._{iface}")
        for n in names:
            _pure[(pkg, iface, n)] = getattr(mod, n)
        return tuple(_pure[(pkg, iface, n)] for n in names)
    try:
        mod = importlib.import_module(f"{pkg}.{iface}")
    except ImportError as exc:
        raise ImportError(
            f"rosidl backend selected (FG_BACKEND={os.environ.get('FG_BACKEND', 'auto')!r}) "
            f"but the ROS 2 interface module {pkg}.{iface} cannot be imported; source the "
            "ROS 2 setup or set FG_BACKEND to a pure-Python backend"
        ) from exc
    return tuple(getattr(mod, n) for n in names)
