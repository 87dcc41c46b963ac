"""The live stability margin of a candidate gain set: the sequencer's own check, nothing sent.

:func:`stability_margin` merges the values a user is typing (text, parsed as ``ros2 param
set`` parses it) over the sequencer's current parameters and runs what the sequencer runs
on a set: the parameter model's rules, then the strategy check (Appendix A's tests and the
force-feedback stability limit, each G_τ element against its limit) at the arm's current
configuration. It returns every limit check with its margin, and the refusal the
sequencer would give, so the page can show it before anything reaches the board.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from functools import lru_cache
from typing import Any

import numpy as np
import yaml

from fg_nodes.core.control import ControlError
from fg_nodes.core.sequence import SequenceError
from fg_nodes.core.stability import StabilityError
from fg_nodes.params.model import ParamsError
from fg_nodes.params.sequencer import SequencerParams
from fg_nodes.runtime.parameters import ParameterError, ParameterType, parse_value_string
from fg_nodes.runtime.schema import ParamSpec

_DOUBLE_TYPES = (ParameterType.DOUBLE, ParameterType.DOUBLE_ARRAY)


@lru_cache(maxsize=1)
def _arm() -> Any:
    from fg_nodes.loaders import load_arm

    return load_arm()


def parse_text(spec: ParamSpec | None, text: str) -> Any:
    """The value a person means by ``text`` in the field of parameter ``spec``.

    YAML rules, as ``ros2 param set`` (:func:`parse_value_string`), with two readings a
    field's declared type makes plain: integers where doubles are declared are doubles
    (``35`` and ``[40, 40, 0.4]`` in a double-array field), and a string parameter takes
    the text as typed (``1.0`` stays a string). ValueError for a list YAML types mixed
    where no double is declared.
    """
    if spec is None:
        return parse_value_string(text)
    if spec.type is ParameterType.STRING:
        return text
    if spec.type in _DOUBLE_TYPES or spec.scalar:
        try:
            value = yaml.safe_load(text)
        except yaml.YAMLError:
            return text
        if value is None or isinstance(value, dict):
            return text  # as parse_value_string: YAML cannot type it
        if isinstance(value, bool):
            return value
        if isinstance(value, int):
            return float(value)
        if isinstance(value, list) and all(
            isinstance(v, int | float) and not isinstance(v, bool) for v in value
        ):
            return [float(v) for v in value]
        return value
    return parse_value_string(text)


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def stability_margin(
    current: Mapping[str, Any],
    edits: Mapping[str, str],
    q: Sequence[float] | None = None,
) -> dict[str, Any]:
    """The sequencer's verdict on ``current`` with ``edits`` (name → text) applied.

    ``q`` is the arm's configuration (rad, joints 1, 2, 4; default the set's
    ``joint_configuration``), where the sequencer runs its check. Returns a JSON-ready
    dict: ``ok`` (the sequencer would accept the set), ``reason`` (its refusal, naming the
    parameter or test), ``checks`` (each limit: name, value, limit, lower, margin, passed),
    ``max_scale`` (the factor on A that keeps every limit) and ``controller``.
    """
    values = {k: v for k, v in current.items() if k in SequencerParams.schema().params}
    out: dict[str, Any] = {"ok": False, "reason": "", "checks": [], "max_scale": None}
    specs = SequencerParams.schema().params
    for name, text in edits.items():
        if name not in specs:
            out["reason"] = f"sequencer has no parameter {name!r}"
            return out
        try:
            values[name] = parse_text(specs[name], text)
        except ParameterError as exc:  # a list YAML types mixed
            out["reason"] = f"{name}: {exc}"
            return out
    try:
        p = SequencerParams.from_values(values)
    except ParamsError as exc:
        out["reason"] = str(exc).removeprefix("sequencer: ")
        return out
    out["controller"] = p.controller
    qv = np.asarray(p.joint_configuration if q is None else q, dtype=np.float64)
    try:
        J = _arm().jacobian(qv)
        report = p.stability_report(J)
        out["checks"] = [
            {
                "name": c.name,
                "value": _finite(c.value),
                "limit": _finite(c.limit),
                "lower": _finite(c.lower),
                "margin": _finite(c.margin),
                "passed": c.passed,
            }
            for c in report.checks
        ]
        out["max_scale"] = _finite(report.max_scale())
        p.strategy_check(J)
    except (SequenceError, ControlError, StabilityError, np.linalg.LinAlgError) as exc:
        out["reason"] = str(exc)
        return out
    out["ok"] = True
    return out
