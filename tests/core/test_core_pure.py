"""``fg_nodes.core`` is numerics only: no middleware, no wire types, no files, no YAML."""

from __future__ import annotations

import ast
from pathlib import Path

import fg_nodes.core

CORE = Path(fg_nodes.core.__file__).parent
FORBIDDEN_MODULES = ("yaml", "pathlib", "os", "io", "fg_msgs_py", "rclpy", "cyclonedds")
FORBIDDEN_FG = ("fg_nodes.runtime", "fg_nodes.boards", "fg_nodes.paths", "fg_nodes.loaders")
FORBIDDEN_CALLS = ("open",)


def _imports(tree: ast.AST) -> list[str]:
    out: list[str] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module:
            out.append(node.module)
    return out


def test_core_imports_no_middleware_files_or_yaml() -> None:
    bad: list[str] = []
    for path in sorted(CORE.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for mod in _imports(tree):
            top = mod.split(".")[0]
            if top in FORBIDDEN_MODULES or mod.startswith(FORBIDDEN_FG):
                bad.append(f"{path.relative_to(CORE)} imports {mod}")
        for node in ast.walk(tree):
            if (
                isinstance(node, ast.Call)
                and isinstance(node.func, ast.Name)
                and node.func.id in FORBIDDEN_CALLS
            ):
                bad.append(f"{path.relative_to(CORE)}:{node.lineno} calls {node.func.id}()")
    assert not bad, "\n".join(bad)
