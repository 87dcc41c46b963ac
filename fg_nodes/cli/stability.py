"""``fg stability PARAMS.yaml``: the sequencer's verdict on a gain set, with its stability limits.

Reads a ROS 2 parameters file the way the sequencer node does (``/**``, ``sequencer``,
``/ns/sequencer`` sections; later sections win), takes the sequencer's parameters from it
over the sequencer's defaults (``configs/schema/sequencer.yaml``; anything else in the file
is ignored and listed) and judges them with the sequencer's own model and check
(:class:`fg_nodes.params.sequencer.SequencerParams`): the schema, the fixel layout,
Appendix A's tests 1 and 3, and the force-feedback stability limit at
``joint_configuration`` (J from ``fg_nodes.core.kinematics.ArmModel``, or ``--jacobian``).
It prints G_A, G_τ (for the designed NAC law its product P, ``docs/stability.md``), every
limit with its margin and the verdict the sequencer gives at that configuration.

Exit status: 0 when every limit holds, 1 when one is exceeded ("this gain set will
chatter"; the sequencer still accepts it with ``allow_unstable_gains``), 2 when the
sequencer refuses the set before any limit (a bad value, test 1 or 3) or the file cannot
be read.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from fg_nodes.core.sequence import SequenceError
from fg_nodes.core.stability import StabilityError, StabilityReport
from fg_nodes.params import ParamsError
from fg_nodes.params.sequencer import SequencerParams
from fg_nodes.runtime.parameters import ParameterError, load_params_file, node_key_matches

__all__ = ["ParamsFileError", "Verdict", "load_node_parameters", "main", "sequencer_verdict"]


class ParamsFileError(ValueError):
    """The parameters file is missing, unreadable or has no section for the node."""


def load_node_parameters(path: str | Path, node: str = "sequencer") -> dict[str, Any]:
    """The parameters a ROS 2 params file gives node ``node`` (``/ns/name``, or a bare name).

    The file is read as the nodes read it (:func:`fg_nodes.runtime.parameters.load_params_file`);
    ``/**`` sections apply first, then the node's own. A bare name takes the sections of
    that node in any namespace.
    """
    p = Path(path)
    if not p.is_file():
        raise ParamsFileError(f"cannot read parameters file {p}: no such file")
    try:
        doc = load_params_file(p)
    except ParameterError as exc:
        raise ParamsFileError(str(exc)) from exc
    fqn = node if node.startswith("/") else "/" + node
    bare = not node.startswith("/")

    def applies(key: str) -> bool:
        if node_key_matches(key, fqn):
            return True
        return bare and "*" not in key and key.rstrip("/").rsplit("/", 1)[-1] == node

    keys = sorted((k for k in doc if applies(k)), key=lambda k: k != "/**")
    if not keys:
        name = fqn.rsplit("/", 1)[-1]
        raise ParamsFileError(f"parameters file {p} has no '/**' or '{name}' entry")
    out: dict[str, Any] = {}
    for key in keys:
        out.update(doc[key])
    return out


@dataclass(frozen=True)
class Verdict:
    """The sequencer's judgement of a parameter set at one Jacobian.

    params: the set as the sequencer reads it; report: its stability limits; refusal: ""
    when the sequencer accepts the set, else its reason; before_limits: the refusal came
    from a rule the limits do not enter (a design test, the fixel layout).
    """

    params: SequencerParams
    report: StabilityReport
    refusal: str = ""
    before_limits: bool = False

    @property
    def accepted(self) -> bool:
        """True when the sequencer node would run with this set."""
        return not self.refusal


def sequencer_verdict(values: dict[str, Any], J: Any | None = None) -> Verdict:
    """The sequencer's verdict on ``values`` (its parameters; the rest take their defaults).

    ``J``: the Jacobian (default: the arm model's at ``joint_configuration``). The same
    model and check as the node's (:class:`SequencerParams`). Raises ParamsError when a
    value breaks its spec, so that no report can be made.
    """
    try:
        params = SequencerParams.from_values(values)
        early = ""
    except ParamsError as exc:
        params = SequencerParams.from_values(values, validate=False)
        early = str(exc)
    if J is None:
        from fg_nodes.loaders import load_arm

        J = load_arm().jacobian(list(params.joint_configuration))
    if early:
        try:
            rep = params.stability_report(J)
        except StabilityError as exc:
            raise ParamsError(early) from exc
        return Verdict(params, rep, early, before_limits=True)
    check = params.strategy_check(J, allow_unstable_gains=True)
    assert check.report is not None
    if check.stable or params.allow_unstable_gains:
        return Verdict(params, check.report)
    try:  # the node's refusal, in its words
        params.strategy_check(J)
    except SequenceError as exc:
        return Verdict(params, check.report, str(exc))
    return Verdict(params, check.report)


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
        choices=SequencerParams.choices("nac_space"),
        default=None,
        help="NAC form: Cartesian b_des (eq. 60-61) or per-joint b_des (eq. 68);"
        " default the file's nac_space, else cartesian",
    )
    p.add_argument(
        "--nac-admittance",
        choices=SequencerParams.choices("nac_admittance"),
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
    """Run ``fg stability``; 0 if every limit holds, 1 if one is exceeded, 2 if refused."""
    args = _parser().parse_args(list(argv))
    try:
        found = load_node_parameters(args.params, args.node)
    except ParamsFileError as exc:
        print(f"fg stability: {exc}", file=sys.stderr)
        return 2
    known = SequencerParams.schema().params
    values = {k: v for k, v in found.items() if k in known}
    ignored = sorted(set(found) - set(known))
    overrides = {
        "nac_space": args.nac_space,
        "nac_admittance": args.nac_admittance,
        "nac_compensation_time_constant": args.compensation_time_constant,
        "max_stable_gain": args.max_stable_gain,
    }
    values.update({k: v for k, v in overrides.items() if v is not None})
    J = None
    src = "ArmModel at q = joint_configuration"
    if args.jacobian is not None:
        J = np.array(args.jacobian, dtype=np.float64).reshape(3, 3)
        src = "--jacobian"
    try:
        verdict = sequencer_verdict(values, J)
    except (ParamsError, SequenceError) as exc:
        print(f"fg stability: {exc}", file=sys.stderr)
        print(f"verdict: the sequencer refuses this set: {exc}")
        return 2
    rep = verdict.report
    if J is None:
        src = f"ArmModel at q = {list(verdict.params.joint_configuration)} rad"
    _report(verdict.params, rep, src, ignored)
    if verdict.before_limits:
        print(f"verdict: the sequencer refuses this set: {verdict.refusal}")
        print(f"fg stability: {verdict.refusal}", file=sys.stderr)
        return 2
    if rep.passed:
        print("result: every limit holds (stable against a stiff environment)")
    else:
        names = ", ".join(c.name for c in rep.failures())
        print(f"result: EXCEEDED ({names}): this gain set will chatter")
    if verdict.refusal:
        print(f"verdict: the sequencer refuses this set: {verdict.refusal}")
    elif rep.passed:
        print("verdict: the sequencer accepts this set")
    else:
        print("verdict: the sequencer accepts this set (allow_unstable_gains is true)")
    return 0 if rep.passed else 1


def _report(params: SequencerParams, rep: StabilityReport, src: str, ignored: list[str]) -> None:
    """Print the set's twist, its stability report and the factor on A."""
    if ignored:
        print(f"not sequencer parameters, ignored: {', '.join(ignored)}")
    print(
        f"nominal twist: {params.nominal_twist_multiple} × {list(params.nominal_twist)}"
        " (m/s, m/s, rad/s)"
    )
    _print(rep, src)
    print(f"largest factor on A that keeps every limit: {rep.max_scale():.6g}")
