"""``fg design``: accommodation-matrix design for a fixel geometry (thesis Appendix A).

Prints W, the nominal-twist basis, v0, α, A in geometry units and in SI, and each
of the three tests (in geometry units and re-run in SI) with its values and
PASS/FAIL. Exit status: 0 when every test passes, 1 when a test fails or the
geometry is not deterministic, 2 on bad input.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import yaml
from numpy.typing import ArrayLike

from fg_nodes.core.accommodation import (
    OBJECTIVES,
    AccommodationDesignError,
    CheckSet,
    DesignReport,
    NoValidDesignError,
    design_geometry,
    friction_tolerance,
    propose_alpha,
)
from fg_nodes.core.fixels import (
    FixelError,
    FixelGeometry,
    NonDeterministicGeometryError,
    tangent_wrench,
    wrench_rank,
)
from fg_nodes.loaders import load_geometry

__all__ = ["main"]


def _fmt(values: ArrayLike, prec: int = 6) -> str:
    arr = np.asarray(values).reshape(-1)
    if np.iscomplexobj(arr):
        parts = []
        for z in arr:
            if abs(z.imag) <= 1e-12 * max(1.0, abs(z.real)):
                parts.append(f"{z.real:.{prec}g}")
            else:
                parts.append(f"{z.real:.{prec}g}{z.imag:+.{prec}g}j")
        return "[" + ", ".join(parts) + "]"
    return "[" + ", ".join(f"{float(x) + 0.0:.{prec}g}" for x in arr) + "]"


def _matrix(M: ArrayLike, indent: str = "  ") -> str:
    arr = np.asarray(M, dtype=np.float64) + 0.0  # no "-0"
    return "\n".join(indent + "  ".join(f"{x:>12.6g}" for x in row) for row in arr)


def _mark(ok: bool) -> str:
    return "PASS" if ok else "FAIL"


def _print_tests(ts: CheckSet, title: str) -> None:
    print(title)
    print(f"  test 1  Wᵀv0 < 0        {_fmt(ts.t1.values)}  {_mark(ts.t1.passed)}")
    print(f"          classes         {[c.value for c in ts.t1.classes]}")
    print(f"  test 2  Gᵀ soh(A) ≤ 0   {_fmt(ts.t2.values)}  {_mark(ts.t2.passed)}")
    print(f"  test 3  Re eig(A) > 0   {_fmt(ts.t3.eigenvalues)}  {_mark(ts.t3.passed)}")
    pd = "yes" if ts.t3.positive_definite else "no"
    print(
        f"          eig((A+Aᵀ)/2)   {_fmt(ts.t3.symmetric_eigenvalues)}  "
        f"(symmetric part positive definite: {pd}; reported, not tested)"
    )


def _report(geo: FixelGeometry, rep: DesignReport) -> None:
    src = f" ({geo.source})" if geo.source else ""
    print(f"geometry: {geo.name}{src}")
    print(f"  {len(geo.fixels)} fixels, spacing {geo.spacing:g} m per geometry unit")
    for k, f in enumerate(geo.fixels):
        print(f"  fixel {k + 1}: position {_fmt(f.position)}, normal {_fmt(f.normal)}")
    print("W (geometry units; column k = unit wrench f_x, f_y, m_z of fixel k):")
    print(_matrix(rep.unit.W))
    print("rank W = 3: deterministic")
    print("nominal-twist basis Bv = −(W_SIᵀ)⁻¹ (columns, m/s, m/s, rad/s):")
    print(_matrix(rep.basis_v0))
    print(f"v0 = {_fmt(rep.si.v0)} (m/s, m/s, rad/s)")
    print(f"alpha = {_fmt(rep.alpha)}")
    print("A (geometry units):")
    print(_matrix(rep.A))
    print(
        f"A_SI = diag(c_v, c_v, 1) A diag(1, 1, c_m), c_m = {rep.moment_scale:g} /m, "
        f"c_v = {rep.velocity_scale:g} m:"
    )
    print(_matrix(rep.A_si))
    print(f"accommodation_matrix: {_fmt(rep.accommodation_parameter(), 9)}")
    T = np.column_stack([tangent_wrench(f) for f in geo.fixels])
    mu = friction_tolerance(rep.unit.W, T, rep.A)
    print(f"friction tolerance of test 2 (geometry units): μ* = {mu:.6g}")
    _print_tests(rep.unit, "tests in geometry units:")
    _print_tests(rep.si, "tests re-run in SI (W_SI = diag(1, 1, spacing) W):")
    if abs(rep.velocity_scale - rep.spacing) > 1e-12 and not rep.si.t2.passed:
        print(
            f"note: c_v = {rep.velocity_scale:g} m differs from the spacing "
            f"{rep.spacing:g} m, which weights rotation against translation and does "
            f"not preserve test 2; --velocity-scale {rep.spacing:g} keeps every test"
        )


def _write_params(path: Path, rep: DesignReport, node: str) -> None:
    data = {
        node: {
            "ros__parameters": {
                "controller": "accommodation",
                "accommodation_matrix": rep.accommodation_parameter(),
                "nominal_twist": [float(x) for x in rep.si.v0],
            }
        }
    }
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="fg design",
        description="Design and check an accommodation matrix for a fixel geometry "
        "(Appendix A program with the SI re-check of eq. 21-23).",
    )
    p.add_argument(
        "--geometry", type=Path, help="geometry YAML (default configs/geometry/thesis.yaml)"
    )
    p.add_argument(
        "--v0", type=float, nargs=3, metavar=("VX", "VY", "WZ"), help="nominal twist, m/s m/s rad/s"
    )
    p.add_argument(
        "--alpha", type=float, nargs=9, metavar="A", help="design vector α (9 values, order 11..33)"
    )
    p.add_argument("--objective", choices=OBJECTIVES, help="propose α maximising this objective")
    p.add_argument("--total", type=float, default=3.0, help="Σα of a proposed α (default 3)")
    p.add_argument(
        "--velocity-scale", type=float, help="c_v on v_x, v_y, m (default from the geometry)"
    )
    p.add_argument("--seed", type=int, default=0, help="seed of the α search")
    p.add_argument(
        "--params-out", type=Path, help="write a sequencer params YAML with the SI result"
    )
    p.add_argument(
        "--node", default="sequencer", help="node name for --params-out (default sequencer)"
    )
    return p


def main(argv: Sequence[str]) -> int:
    """Run ``fg design``; return 0 if every test passes, 1 if one fails, 2 on bad input."""
    args = _parser().parse_args(list(argv))
    if args.alpha is not None and args.objective is not None:
        print("fg design: give either --alpha or --objective, not both", file=sys.stderr)
        return 2
    try:
        geo = load_geometry(args.geometry)
    except FixelError as exc:
        print(f"fg design: {exc}", file=sys.stderr)
        return 2
    if not geo.is_deterministic():
        print(f"geometry: {geo.name}")
        print("W (geometry units):")
        print(_matrix(geo.W))
        print(
            f"FAIL: geometry is not deterministic: rank W = {wrench_rank(geo.W)} with "
            f"{len(geo.fixels)} fixels (3 independent wrenches are needed); "
            "G is singular, so no accommodation matrix can be designed"
        )
        return 1
    v0 = args.v0 if args.v0 is not None else geo.nominal_twist
    if v0 is None:
        print("fg design: no nominal twist: pass --v0 or set nominal_twist", file=sys.stderr)
        return 2
    alpha = args.alpha
    try:
        if alpha is None and (args.objective is not None or geo.alpha is None):
            objective = args.objective or "passivity"
            alpha = propose_alpha(
                geo,
                v0,
                objective,
                total=args.total,
                seed=args.seed,
                require_si=True,
                velocity_scale=args.velocity_scale,
            )
            print(f"proposed alpha (objective {objective}, Σα = {args.total:g})")
        rep = design_geometry(geo, v0, alpha, velocity_scale=args.velocity_scale)
    except NoValidDesignError as exc:
        print(f"FAIL: {exc}")
        return 1
    except NonDeterministicGeometryError as exc:  # pragma: no cover - caught above
        print(f"FAIL: {exc}")
        return 1
    except (AccommodationDesignError, FixelError) as exc:
        print(f"fg design: {exc}", file=sys.stderr)
        return 2
    _report(geo, rep)
    if args.params_out is not None:
        _write_params(args.params_out, rep, args.node)
        print(f"wrote {args.params_out}")
    if rep.passed:
        print("result: PASS (all tests pass in geometry units and in SI)")
        return 0
    print("result: FAIL")
    for reason in rep.failures():
        print(f"  {reason}")
    return 1
