"""``fg stability PARAMS.yaml``: force-feedback stability limits of a sequencer gain set.

Reads a ROS 2 parameters file (``/**:`` and/or ``<node>:`` with ``ros__parameters``)
holding the sequencer parameters ``controller``, ``accommodation_matrix``,
``nominal_twist``, ``nominal_twist_multiple``, ``g_v``, ``b_des``,
``max_stable_gain`` and ``joint_configuration`` (and, for NAC, ``nac_space``,
``nac_admittance``, ``nac_compensation_time_constant``, ``tick_period``,
``period_ticks`` when present); computes J at the configuration with
``fg_nodes.core.kinematics.ArmModel`` (or takes ``--jacobian``), then prints G_A,
G_τ (for the designed NAC law its product P, ``docs/stability.md``) and every
limit with its margin.

Exit status: 0 when every limit holds, 1 when one is exceeded ("this gain set
will chatter"), 2 on bad input.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from fg_nodes.core.stability import StabilityError, StabilityReport, stability_report

__all__ = ["ParamsFileError", "load_node_parameters", "main"]


class ParamsFileError(ValueError):
    """The parameters file is missing, unreadable or lacks a required parameter."""


def load_node_parameters(path: str | Path, node: str = "sequencer") -> dict[str, Any]:
    """Return the ``ros__parameters`` that apply to ``node`` in a ROS 2 params file.

    ``/**`` entries apply first, then entries for ``node``, ``/node`` or any
    ``/<ns>/node`` override them, as ROS 2 does.
    """
    p = Path(path)
    try:
        data = yaml.safe_load(p.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ParamsFileError(f"cannot read parameters file {p}: {exc.strerror}") from exc
    except yaml.YAMLError as exc:
        raise ParamsFileError(f"parameters file {p} is not valid YAML: {exc}") from exc
    if not isinstance(data, dict):
        raise ParamsFileError(f"parameters file {p} must be a mapping of node names")
    bare = node.strip("/").split("/")[-1]
    out: dict[str, Any] = {}
    found = False
    keys = sorted(data, key=lambda k: 0 if str(k) == "/**" else 1)
    for key in keys:
        name = str(key)
        if name != "/**" and name.strip("/").split("/")[-1] != bare:
            continue
        entry = data[key]
        if not isinstance(entry, dict) or not isinstance(entry.get("ros__parameters"), dict):
            raise ParamsFileError(f"entry {name!r} in {p} has no 'ros__parameters' mapping")
        out.update(entry["ros__parameters"])
        found = True
    if not found:
        raise ParamsFileError(f"parameters file {p} has no '/**' or '{bare}' entry")
    return out


def _floats(params: dict[str, Any], name: str, n: int | None) -> list[float]:
    if name not in params:
        raise ParamsFileError(f"parameter {name!r} is missing")
    val = params[name]
    seq = val if isinstance(val, list) else [val]
    try:
        out = [float(x) for x in seq]
    except (TypeError, ValueError) as exc:
        raise ParamsFileError(f"parameter {name!r} must be numbers, got {val!r}") from exc
    if n is not None and len(out) != n:
        raise ParamsFileError(f"parameter {name!r} must have {n} values, got {len(out)}")
    if not all(math.isfinite(x) for x in out):
        raise ParamsFileError(f"parameter {name!r} must be finite, got {val!r}")
    return out


def _jacobian(params: dict[str, Any], override: list[float] | None) -> tuple[np.ndarray, str]:
    if override is not None:
        return np.array(override, dtype=np.float64).reshape(3, 3), "--jacobian"
    q = _floats(params, "joint_configuration", 3)
    try:
        from fg_nodes.core.kinematics import ArmModel
    except ImportError as exc:
        raise ParamsFileError(
            "the robot model (fg_nodes.core.kinematics) is not available; pass --jacobian"
        ) from exc
    model = ArmModel.from_urdf()
    return np.asarray(model.jacobian(q), dtype=np.float64), f"ArmModel at q = {q} rad"


def _print(rep: StabilityReport, src: str) -> None:
    np.set_printoptions(precision=6, suppress=True)
    print(f"controller: {rep.controller}; Jacobian from {src}")
    print("G_A = J⁻¹ A J⁻ᵀ (rad/(N·m·s)):")
    print(rep.G_A + 0.0)
    if rep.admittance == "designed":
        print("P (designed NAC torque-feedback product, dimensionless, joints q1, q2, q4):")
    else:
        print("G_tau (dimensionless torque-feedback gain, joints q1, q2, q4):")
    print(rep.G_tau + 0.0)
    print(
        f"q1-q2 block: principal gains {rep.block.principal.round(6).tolist()}, "
        f"principal angle {math.degrees(rep.block.angle):.3f} deg"
    )
    print(f"{'check':<36}{'value':>14}{'limit':>14}{'margin':>14}  result")
    for c in rep.checks:
        lim = "inf" if math.isinf(c.limit) else f"{c.limit:.6g}"
        mark = "ok" if c.passed else "EXCEEDED"
        print(f"{c.name:<36}{c.value:>14.6g}{lim:>14}{c.margin:>14.6g}  {mark}")


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="fg stability",
        description="Force-feedback stability limits (thesis 3.2-3.3) of a sequencer gain set.",
    )
    p.add_argument("params", type=Path, help="ROS 2 parameters YAML file")
    p.add_argument(
        "--node", default="sequencer", help="node whose parameters apply (default sequencer)"
    )
    p.add_argument(
        "--jacobian", type=float, nargs=9, metavar="J", help="J row-major, overrides the model"
    )
    p.add_argument(
        "--nac-space",
        choices=("cartesian", "joint"),
        default=None,
        help="NAC form: Cartesian b_des (eq. 60-61) or per-joint b_des (eq. 68);"
        " default the file's nac_space, else cartesian",
    )
    p.add_argument(
        "--nac-admittance",
        choices=("additive", "designed"),
        default=None,
        help="NAC law: the thesis' additive command or the designed admittance;"
        " default the file's nac_admittance, else additive",
    )
    p.add_argument(
        "--compensation-time-constant",
        type=float,
        default=None,
        metavar="S",
        help="designed law's low-pass time constant, s; default the file's"
        " nac_compensation_time_constant, else 0",
    )
    p.add_argument("--max-stable-gain", type=float, help="override max_stable_gain")
    return p


def main(argv: Sequence[str]) -> int:
    """Run ``fg stability``; 0 if every limit holds, 1 if one is exceeded, 2 on bad input."""
    args = _parser().parse_args(list(argv))
    try:
        params = load_node_parameters(args.params, args.node)
        controller = str(params.get("controller", "accommodation"))
        if controller not in ("accommodation", "nac"):
            raise ParamsFileError(
                f"parameter 'controller' must be 'accommodation' or 'nac', got {controller!r}"
            )
        A = _floats(params, "accommodation_matrix", 9)
        limit = (
            [args.max_stable_gain]
            if args.max_stable_gain is not None
            else _floats(params, "max_stable_gain", None)
        )
        g_v = _floats(params, "g_v", 1)[0] if controller == "accommodation" else None
        b_des = _floats(params, "b_des", None) if controller == "nac" else None
        if b_des is not None and len(b_des) == 1:  # the thesis' single B_des, as the sequencer
            from fg_nodes.core.sequence import single_b_des
            from fg_nodes.runtime.schema import board_schema

            fixels = params.get(
                "fixel_positions", board_schema("sequencer").params["fixel_positions"].default
            )
            b_des = single_b_des(b_des[0], _floats({"f": fixels}, "f", None))
        J, src = _jacobian(params, args.jacobian)
        twist_line = None
        if "nominal_twist" in params:
            v0 = _floats(params, "nominal_twist", 3)
            n = params.get("nominal_twist_multiple", 1)
            if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= 6:
                raise ParamsFileError(f"parameter 'nominal_twist_multiple' must be 1..6, got {n!r}")
            twist_line = f"nominal twist: {n} × {v0} (m/s, m/s, rad/s)"
        space = args.nac_space or str(params.get("nac_space", "cartesian"))
        law = args.nac_admittance or str(params.get("nac_admittance", "additive"))
        tau_c = (
            args.compensation_time_constant
            if args.compensation_time_constant is not None
            else _floats(params, "nac_compensation_time_constant", 1)[0]
            if "nac_compensation_time_constant" in params
            else 0.0
        )
        period = 1e-3
        if "tick_period" in params:
            ticks = params.get("period_ticks", 1)
            if isinstance(ticks, bool) or not isinstance(ticks, int) or ticks < 1:
                raise ParamsFileError(f"parameter 'period_ticks' must be >= 1, got {ticks!r}")
            period = _floats(params, "tick_period", 1)[0] * ticks
        rep = stability_report(
            A,
            J,
            limit if len(limit) > 1 else limit[0],
            controller,
            g_v=g_v,
            b_des=b_des,
            nac_space=space,
            nac_admittance=law if controller == "nac" else "additive",
            compensation_time_constant=tau_c,
            period=period,
        )
    except (ParamsFileError, StabilityError) as exc:
        print(f"fg stability: {exc}", file=sys.stderr)
        return 2
    if twist_line:
        print(twist_line)
    _print(rep, src)
    print(f"largest factor on A that keeps every limit: {rep.max_scale():.6g}")
    if rep.passed:
        print("result: every limit holds (stable against a stiff environment)")
        return 0
    names = ", ".join(c.name for c in rep.failures())
    print(f"result: EXCEEDED ({names}): this gain set will chatter")
    if params.get("allow_unstable_gains") is True:
        print("note: allow_unstable_gains is true in this file; the sequencer would accept it")
    return 1
