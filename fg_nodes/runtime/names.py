"""ROS 2 name rules: validation and expansion of topic, service and node names (rcl's rules)."""

from __future__ import annotations

import re
from collections.abc import Iterable

_TOKEN = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_NODE_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


class InvalidNameError(ValueError):
    """A topic, service, node name or namespace breaks the ROS 2 naming rules."""


def validate_node_name(name: str) -> None:
    """Raise InvalidNameError unless ``name`` is a valid node name."""
    if not _NODE_NAME.match(name):
        raise InvalidNameError(
            f"invalid node name {name!r}: letters, digits and '_' only, not starting with a digit"
        )


def validate_namespace(ns: str) -> None:
    """Raise InvalidNameError unless ``ns`` is a valid absolute namespace."""
    if ns == "/":
        return
    if not ns.startswith("/") or ns.endswith("/"):
        raise InvalidNameError(
            f"invalid namespace {ns!r}: must start with '/' and not end with '/'"
        )
    for tok in ns[1:].split("/"):
        if not _TOKEN.match(tok):
            raise InvalidNameError(f"invalid namespace {ns!r}: bad token {tok!r}")


def normalize_namespace(ns: str | None) -> str:
    """Return an absolute namespace ('' and None mean '/')."""
    if not ns:
        return "/"
    if not ns.startswith("/"):
        ns = "/" + ns
    if len(ns) > 1:
        ns = ns.rstrip("/")
    validate_namespace(ns)
    return ns


def fully_qualified_node_name(namespace: str, name: str) -> str:
    """``/ns/name`` (or ``/name`` in the root namespace)."""
    return f"/{name}" if namespace == "/" else f"{namespace}/{name}"


def expand_topic_name(name: str, node_name: str, namespace: str) -> str:
    """Expand a topic or service name to its fully qualified form, then validate it.

    ``~`` is the node's private namespace, relative names join the node's namespace.
    """
    if not name:
        raise InvalidNameError("topic or service name must not be empty")
    if name.startswith("~"):
        private = fully_qualified_node_name(namespace, node_name)
        rest = name[1:]
        if rest and not rest.startswith("/"):
            raise InvalidNameError(f"invalid name {name!r}: '~' must be followed by '/'")
        fq = private + rest
    elif name.startswith("/"):
        fq = name
    else:
        fq = (namespace.rstrip("/") + "/" + name) if namespace != "/" else "/" + name
    validate_topic_name(fq)
    return fq


def validate_topic_name(fq: str) -> None:
    """Raise InvalidNameError unless ``fq`` is a valid fully qualified topic/service name."""
    if not fq.startswith("/") or (len(fq) > 1 and fq.endswith("/")) or "//" in fq:
        raise InvalidNameError(f"invalid topic or service name {fq!r}")
    for tok in fq[1:].split("/"):
        if not _TOKEN.match(tok):
            raise InvalidNameError(
                f"invalid topic or service name {fq!r}: token {tok!r} must be letters, digits, '_'"
                " and not start with a digit"
            )


def apply_remaps(fq: str, remaps: list[tuple[str, str]], node_name: str, namespace: str) -> str:
    """Apply the first remap rule whose (expanded) source equals ``fq``."""
    for src, dst in remaps:
        try:
            if expand_topic_name(src, node_name, namespace) == fq:
                return expand_topic_name(dst, node_name, namespace)
        except InvalidNameError:
            continue
    return fq


def did_you_mean(name: str, known: Iterable[str]) -> str:
    """`` (did you mean X?)`` with the closest of ``known`` to a misspelt ``name``, or ""."""
    import difflib

    close = difflib.get_close_matches(name, list(known), n=1)
    return f" (did you mean {close[0]}?)" if close else ""
