"""``python -m fg_nodes`` is the ``fg`` command (``fg`` is also a shell builtin in bash and zsh)."""

from fg_nodes.cli import entry

raise SystemExit(entry())
