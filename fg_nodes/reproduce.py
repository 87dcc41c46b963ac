"""``fg reproduce``: the thesis' experiment families rerun, judged from their bags.

Each family lists the runs it needs (:class:`Job`: an alignment or a push, each writing
one bag) and, from those bags alone, compares the runs with the thesis' claims of
``configs/thesis/claims.yaml`` (Table II's numbers: ``configs/thesis/table2.yaml``):
one :class:`Comparison` per claim, the thesis' value beside ours, and a verdict,
*agrees* or *differs*, under the claim's tolerance. :func:`reproduce` runs the jobs (in
parallel processes with ``jobs`` > 1) and writes ``REPORT.md`` with the figures;
:func:`write_report` does the judging and writing again from bags already recorded, so
the report always says what the bags show.

Families: ``stability`` (section 3.2, Table I), ``breakaway`` (3.4, 4.2), ``ideal``
(4.4), ``alignment`` (5.2), ``batch`` (5.2-5.3, seeded random misalignments), ``gain``
(5.4) and ``table2`` (5.6). ``quick`` runs the
Table I presses, the breakaway pushes and the NAC alignment only.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

__all__ = [
    "FAMILIES",
    "Comparison",
    "FamilyReport",
    "Job",
    "ReproduceError",
    "load_claims",
    "plan",
    "reproduce",
    "run_job",
    "write_report",
]

#: the section 5.2 nominal-velocity multiple, and each alignment run's limit (s)
ALIGN_N = 3
ALIGN_MAX_S = 14.0
GAIN_B_DES = (33.0, 50.0, 75.0, 100.0)
GAIN_MAX_S = 10.0
TABLE2_N = (1, 2, 3, 4)
PUSH_RATE = 0.5


class ReproduceError(RuntimeError):
    """A family that cannot be run or judged (names it and the cause)."""


@dataclass(frozen=True)
class Job:
    """One run: ``kind`` ``alignment`` (keyword arguments of ``run_alignment``), ``push``
    (``law``, ``rate``), ``press`` (``g_v``, ``g_a``), ``impedance`` (``law``, ``case``) or
    ``ddc`` (``frequency``, ``ddc``), ``contact`` (``noise``, ``samples``) or
    ``cooperative`` (``ddc``, ``max_time``), recorded at ``bag``."""

    family: str
    name: str
    kind: str
    bag: Path
    kwargs: dict[str, Any] = field(default_factory=dict)


def run_job(job: Job) -> Path:
    """Run ``job`` and return its bag (top level, so a process pool can run it). The nodes
    log warnings and errors only: the report says what the runs did."""
    from fg_nodes.runtime import logging as fg_logging

    saved = fg_logging._default_level
    fg_logging.set_default_level("warn")
    try:
        return _run_job(job)
    finally:
        fg_logging.set_default_level(saved)


def _run_job(job: Job) -> Path:
    if job.kind == "alignment":
        from fg_nodes.experiment import run_alignment

        run_alignment(bag_path=job.bag, **job.kwargs)
    elif job.kind == "press":
        from fg_nodes.press import press_once, write_press_bag

        write_press_bag(press_once(job.kwargs["g_v"], job.kwargs["g_a"]), job.bag)
    elif job.kind == "impedance":
        from fg_nodes.impedance import impedance_once, write_impedance_bag

        law, case = job.kwargs["law"], job.kwargs["case"]
        write_impedance_bag(impedance_once(law, case), job.bag, law=law, case=case)
    elif job.kind == "push":
        from fg_nodes.push import push_once, write_push_bag

        _law, run = push_once(job.kwargs["law"], rate=job.kwargs["rate"])
        write_push_bag(run, job.bag)
    elif job.kind == "ddc":
        from fg_nodes.ddc import run_ddc

        run_ddc(job.kwargs["frequency"], job.kwargs["ddc"], job.bag)
    elif job.kind == "contact":
        from fg_nodes.contact import run_contact

        run_contact(job.kwargs["noise"], job.bag, samples=job.kwargs["samples"])
    elif job.kind == "cooperative":
        from fg_nodes.cooperative import run_cooperative

        run_cooperative(job.kwargs["ddc"], job.bag, max_time=job.kwargs["max_time"])
    else:
        raise ReproduceError(f"{job.family}/{job.name}: unknown job kind {job.kind!r}")
    return job.bag


@dataclass(frozen=True)
class Comparison:
    """One claim: the thesis' value and ours (as text), the verdict (``agrees``,
    ``differs``, or ``measured`` for a row of numbers the claims rest on) and a note."""

    claim: str
    thesis: str
    ours: str
    verdict: str
    note: str = ""
    #: the fit observation this claim is (docs/fidelity.md), "" for a prediction
    fit: str = ""


@dataclass
class FamilyReport:
    """What one family's bags show."""

    name: str
    title: str
    source: str
    comparisons: list[Comparison]
    figures: list[Path] = field(default_factory=list)
    missing: list[str] = field(default_factory=list)
    #: a sentence before the table (a claim its rows share)
    intro: str = ""
    #: whose results the family is set beside: the thesis, or the mobile robot paper
    reference: str = "thesis"


def load_claims(path: Path | None = None) -> dict[str, Any]:
    """The claims file (default ``configs/thesis/claims.yaml``)."""
    from fg_nodes.paths import config_path

    p = path or config_path("thesis/claims.yaml")
    try:
        doc = yaml.safe_load(p.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ReproduceError(f"cannot read the thesis' claims from {p}: {exc}") from exc
    if not isinstance(doc, dict):
        raise ReproduceError(f"{p}: expected a mapping of families")
    return doc


def _verdict(claim: dict[str, Any], ours: float | None) -> str:
    """agrees / differs for a numeric claim under its tolerance (differs without a value)."""
    if ours is None or not math.isfinite(ours):
        return "differs"
    value = float(claim["value"])
    if "agree_within" in claim:
        return "agrees" if abs(ours - value) <= float(claim["agree_within"]) else "differs"
    if "agree_factor" in claim and ours > 0 and value > 0:
        k = float(claim["agree_factor"])
        return "agrees" if value / k <= ours <= value * k else "differs"
    return "agrees" if ours == value else "differs"


def _tolerance(claim: dict[str, Any]) -> str:
    if "agree_within" in claim:
        return f"±{claim['agree_within']:g}"
    if "agree_factor" in claim:
        return f"within ×{claim['agree_factor']:g}"
    return ""


def _why(claim: dict[str, Any], verdict: str) -> str:
    where = claim.get("explained_in", "")
    return f"see {where}" if verdict == "differs" and where else ""


def _fmt(v: float | None, unit: str = "", digits: str = ".2f") -> str:
    return "—" if v is None else f"{format(v, digits)}{unit}"


# -- the families ------------------------------------------------------------------------
def _bag(out: Path, family: str, name: str) -> Path:
    return out / "bags" / family / name


def _press_name(g_v: float, g_a: float) -> str:
    return f"gv{g_v:g}_ga{g_a:g}"


def _stability_jobs(out: Path, quick: bool) -> list[Job]:
    from fg_nodes.press import table_one

    return [
        _job(out, "stability", _press_name(g_v, g_a), "press", g_v=g_v, g_a=g_a)
        for g_v, g_a, _r in table_one()
    ]


def press_response(bag: Path) -> tuple[str, float, float]:
    """(``stable`` | ``unstable``, the fraction of the press' second half without any
    contact, the force ripple std/mean of |f| there) of a press bag: a contact that opens
    once it has settled is chatter."""
    from fg_nodes.analysis import load_run

    return press_response_of(load_run(bag), bag)


def press_response_of(data: Any, bag: Path) -> tuple[str, float, float]:
    import numpy as np

    if data.contact is None or data.wrench is None or len(data.contact) < 4:
        raise ReproduceError(f"{bag}: not a press bag (no contact forces and wrench)")
    half = len(data.contact) // 2
    lost = float(np.mean(np.all(data.contact.values[half:] == 0.0, axis=1)))
    f = np.hypot(data.wrench.values[half:, 0], data.wrench.values[half:, 1])
    ripple = float(np.std(f) / max(float(np.mean(f)), 1e-9))
    return ("unstable" if lost > 0.0 else "stable"), lost, ripple


def _stability_report(out: Path, claims: dict[str, Any], quick: bool) -> FamilyReport:
    from fg_nodes.analysis import load_run

    fam = claims["stability"]
    claim = fam["claims"]["table_one"]
    rows = []
    panels = []
    for g_v, g_a, expected in claim["value"]:
        bag = _bag(out, "stability", _press_name(g_v, g_a))
        data = load_run(bag)
        ours, lost, ripple = press_response_of(data, bag)
        panels.append((f"G_v {g_v:g}, G_A {g_a:g} (thesis: {expected})", data.wrench))
        v = "agrees" if ours == expected else "differs"
        rows.append(
            Comparison(
                f"G_v = {g_v:g}, G_A = {g_a:g} (product {g_v * g_a:g})",
                str(expected),
                f"{ours} (contact open {lost:.0%} of the settled half, ripple {ripple:.1%})",
                v,
                _why(claim, v),
                claim.get("fit", ""),
            )
        )
    report = FamilyReport("stability", fam["title"], fam["source"], rows)
    report.intro = claim["text"]
    report.figures.append(_stability_figure(out, panels))
    return report


def _stability_figure(out: Path, panels: Sequence[tuple[str, Any]]) -> Path:
    import numpy as np

    plt = _pyplot()
    fig, axes = plt.subplots(2, 3, figsize=(10, 5), sharex=True, squeeze=False)
    for ax, (title, w) in zip(axes.flat, panels, strict=False):
        ax.plot(w.t, np.hypot(w.values[:, 0], w.values[:, 1]), lw=0.8)
        ax.set_title(title, fontsize=9)
        ax.set_ylabel("|f| (N)")
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    fig.suptitle("Table I: the press under force feedback, products 2.5 (top), 1.25 (bottom)")
    return _save(fig, out / "figures" / "stability.png")


#: the stability map's grid: G_v (N·m·s/rad) and products G_v·G_A
MAP_G_V = (12.5, 25.0, 50.0, 125.0, 250.0, 500.0)
MAP_PRODUCTS = (0.5, 1.0, 1.25, 1.5, 1.75, 2.0, 2.5, 3.5)


def _map_points() -> list[tuple[float, float, float]]:
    """(G_v, G_A, product) of every press of the map."""
    return [(g_v, p / g_v, p) for g_v in MAP_G_V for p in MAP_PRODUCTS]


def _stability_map_jobs(out: Path, quick: bool) -> list[Job]:
    if quick:
        return []
    return [
        _job(out, "stability_map", _press_name(g_v, g_a), "press", g_v=g_v, g_a=g_a)
        for g_v, g_a, _p in _map_points()
    ]


def _stability_map_report(out: Path, claims: dict[str, Any], quick: bool) -> FamilyReport:
    """Each G_v's boundary product (between its largest stable and smallest chattering
    press) beside the thesis' bracket, and whether the boundary is one product for all."""
    from fg_nodes.runtime.schema import board_schema

    fam = claims["stability_map"]
    bracket = fam["claims"]["boundary"]["value"]
    lo_t, hi_t = float(bracket[0]), float(bracket[1])
    spread_max = float(fam["claims"]["product"]["value"])
    predicted = float(board_schema("sequencer").params["max_stable_gain"].default)
    table_one_g_v = {float(row[0]) for row in claims["stability"]["claims"]["table_one"]["value"]}
    points: list[tuple[float, float, str]] = []
    missing: list[str] = []
    for g_v, g_a, _p in _map_points():
        bag = _bag(out, "stability_map", _press_name(g_v, g_a))
        if not bag.exists():
            missing.append(_not_run(f"stability_map/{_press_name(g_v, g_a)}", quick))
            continue
        points.append((g_v, g_a, press_response(bag)[0]))
    rows: list[Comparison] = []
    bounds: list[tuple[float, float]] = []
    for g_v in MAP_G_V:
        mine = sorted((g_v * g_a, r) for gv, g_a, r in points if gv == g_v)
        if not mine:
            continue
        stable = [p for p, r in mine if r == "stable"]
        chatter = [p for p, r in mine if r == "unstable"]
        top = max(stable) if stable else None
        bottom = min(chatter) if chatter else None
        ordered = top is not None and bottom is not None and top < bottom
        if top is not None and bottom is not None and top < bottom:
            bounds.append((top, bottom))
        ours = f"stable up to {_fmt(top, '', 'g')}, chatters from {_fmt(bottom, '', 'g')}"
        inside = bool(bounds) and ordered and lo_t <= bounds[-1][0] and bounds[-1][1] <= hi_t
        v = "agrees" if inside else "differs"
        rows.append(
            Comparison(
                f"G_v = {g_v:g}: the product at the chatter boundary",
                f"between {lo_t:g} (stable) and {hi_t:g} (chatters)",
                ours + ("" if ordered else " (not one boundary)"),
                v,
                _why(fam["claims"]["boundary"], v),
                # Table I's own G_v are what the drives were fitted on; the others predict
                "F1" if g_v in table_one_g_v else "",
            )
        )
    if bounds:
        mids = [0.5 * (a + b) for a, b in bounds]
        spread = max(mids) / min(mids)
        v = "agrees" if len(bounds) == len(MAP_G_V) and spread <= spread_max else "differs"
        rows.append(
            Comparison(
                "the limit is a product: one boundary G_v·G_A for every G_v",
                f"one product (Table I: every split of 2.5 chatters, of 1.25 holds;"
                f" ×{spread_max:g})",
                f"boundary midpoints {min(mids):.3g}–{max(mids):.3g} (×{spread:.2f});"
                f" the sequencer's check: {predicted:g}",
                v,
                _why(fam["claims"]["product"], v),
            )
        )
    report = FamilyReport("stability_map", fam["title"], fam["source"], rows, missing=missing)
    if points:
        report.figures.append(_stability_map_figure(out, points, predicted, lo_t, hi_t))
    return report


def _stability_map_figure(
    out: Path, points: Sequence[tuple[float, float, str]], predicted: float, lo: float, hi: float
) -> Path:
    import numpy as np

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 4.8))
    for resp, marker, color in (("stable", "o", "tab:green"), ("unstable", "x", "tab:red")):
        sel = [(gv, ga) for gv, ga, r in points if r == resp]
        if sel:
            ax.scatter(*zip(*sel, strict=True), marker=marker, color=color, label=resp, zorder=3)
    gv = np.geomspace(min(MAP_G_V) / 1.5, max(MAP_G_V) * 1.5, 50)
    ax.plot(gv, predicted / gv, "k-", lw=1.2, label=f"the check's limit G_v G_A = {predicted:g}")
    for p, style in ((lo, ":"), (hi, "--")):
        ax.plot(
            gv,
            p / gv,
            "k",
            ls=style,
            lw=0.8,
            label=f"thesis: {p:g} ({'holds' if p == lo else 'chatters'})",
        )
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("G_v (N·m·s/rad)")
    ax.set_ylabel("G_A (rad/(N·m·s))")
    ax.set_title("The press under force feedback: stable and chattering gains")
    ax.legend(fontsize=8, loc="upper right")
    return _save(fig, out / "figures" / "stability_map.png")


def _job(out: Path, family: str, name: str, kind: str, **kw: Any) -> Job:
    return Job(family, name, kind, _bag(out, family, name), kw)


def _alignment_job(out: Path, family: str, name: str, **kw: Any) -> Job:
    return _job(out, family, name, "alignment", **kw)


def _not_run(name: str, quick: bool) -> str:
    """A family's run whose bag is not there (``--quick`` leaves some out)."""
    return name + (" (not run with --quick)" if quick else "")


def _breakaway_jobs(out: Path, quick: bool) -> list[Job]:
    return [
        _job(out, "breakaway", law, "push", law=law, rate=PUSH_RATE)
        for law in ("off", "accommodation", "nac")
    ]


def push_series(bag: Path) -> tuple[list[int], list[float], list[float]]:
    """A push bag's ticks: log times (ns), push force (N) and joint 1's velocity (rad/s)
    (``/plant/push``, ``/plant/true_joint_states``)."""
    import fg_msgs_py
    from fg_nodes.analysis.compare import messages_by_topic

    topics = messages_by_topic(bag)
    try:
        joints = topics["/plant/true_joint_states"]
        pushes = dict(topics["/plant/push"])
    except KeyError as exc:
        raise ReproduceError(f"{bag}: not a push bag (no {exc.args[0]})") from exc
    ts, force, v1 = [], [], []
    for t, data in joints:
        w = fg_msgs_py.deserialize(pushes[t], "geometry_msgs/msg/WrenchStamped").wrench
        ts.append(t)
        force.append(math.hypot(w.force.x, w.force.y))
        v1.append(float(fg_msgs_py.deserialize(data, "sensor_msgs/msg/JointState").velocity[0]))
    return ts, force, v1


def push_onset(
    series: tuple[list[int], list[float], list[float]], speed: float, hold: float
) -> float | None:
    """The push force when joint 1 first moved faster than ``speed`` for ``hold`` s."""
    ts, force, v1 = series
    since: int | None = None
    for k, (t, v) in enumerate(zip(ts, v1, strict=True)):
        if abs(v) > speed:
            since = k if since is None else since
            if (t - ts[since]) / 1e9 >= hold - 1e-9:
                return force[since]
        else:
            since = None
    return None


def breakaway_from_bag(bag: Path, speed: float = 2e-3, hold: float = 0.02) -> float | None:
    """The push force (N) when joint 1 first moved faster than ``speed`` rad/s for ``hold``
    s, read from a push bag (``/plant/true_joint_states``, ``/plant/push``); None if it
    never did (the criterion of :func:`fg_nodes.core.rigs.push_breakaway`)."""
    return push_onset(push_series(bag), speed, hold)


def _breakaway_report(out: Path, claims: dict[str, Any], quick: bool) -> FamilyReport:
    fam = claims["breakaway"]
    c = fam["claims"]
    laws = ("off", "accommodation", "nac")
    series = {law: push_series(_bag(out, "breakaway", law)) for law in laws}
    forces = {law: push_onset(series[law], 2e-3, 0.02) for law in laws}
    off, acc, nac = forces["off"], forces["accommodation"], forces["nac"]
    ratio = None if off is None or acc is None else acc / off
    factor = None if acc is None or not nac else acc / nac
    half, twenty = c["accommodation_over_open_loop"], c["nac_factor"]
    rows = [
        Comparison(
            half["text"],
            f"{half['value']:g} ({_tolerance(half)})",
            f"{_fmt(ratio)} (open loop {_fmt(off, ' N')}, accommodation {_fmt(acc, ' N')})",
            v := _verdict(half, ratio),
            _why(half, v),
            half.get("fit", ""),
        ),
        Comparison(
            twenty["text"],
            f"{twenty['value']:g} ({_tolerance(twenty)})",
            f"{_fmt(factor, digits='.1f')} (NAC {_fmt(nac, ' N', '.3f')}, push {PUSH_RATE:g} N/s)",
            v := _verdict(twenty, factor),
            _why(twenty, v),
        ),
    ]
    report = FamilyReport("breakaway", fam["title"], fam["source"], rows)
    report.figures.append(_breakaway_figure(out, series, forces))
    return report


def _breakaway_figure(
    out: Path,
    series: dict[str, tuple[list[int], list[float], list[float]]],
    forces: dict[str, float | None],
) -> Path:
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    for law, colour in (("off", "tab:gray"), ("accommodation", "tab:red"), ("nac", "tab:blue")):
        _ts, f, v = series[law]
        label = f"{law} (breaks away at {_fmt(forces[law], ' N')})"
        ax.plot(f, v, color=colour, label=label)
    ax.set_xlabel("push force (N)")
    ax.set_ylabel("joint 1 velocity (rad/s)")
    ax.set_title("Friction breakaway under a rising push (Fig. 7-9)")
    ax.legend()
    return _save(fig, out / "figures" / "breakaway.png")


def _ideal_jobs(out: Path, quick: bool) -> list[Job]:
    from fg_nodes.impedance import CASES

    if quick:
        return []
    return [
        _job(out, "ideal", f"{law}_{case}", "impedance", law=law, case=case)
        for case in CASES
        for law in ("nac", "accommodation")
    ]


def _ideal_report(out: Path, claims: dict[str, Any], quick: bool) -> FamilyReport:
    from fg_nodes.impedance import (
        CASES,
        PUSH,
        ideal_response,
        oscillation_frequency,
        read_impedance_bag,
        relative_rms,
    )

    fam = claims["ideal"]
    c = fam["claims"]
    rows, missing = [], []
    traces: dict[str, tuple[Any, Any, Any]] = {}
    ratio = None
    for case, (k, b) in CASES.items():
        for law, claim in (
            ("nac", c["nac_follows"]),
            ("accommodation", c["accommodation_deviates"]),
        ):
            bag = _bag(out, "ideal", f"{law}_{case}")
            if not bag.exists():
                missing.append(_not_run(f"ideal/{law}_{case}", quick))
                continue
            t, q, f = read_impedance_bag(bag)
            ideal = ideal_response(t, q, f, k, b)
            traces[f"{law}_{case}"] = (t, q, ideal)
            dev = relative_rms(q, ideal)
            v = _verdict(claim, dev)
            rows.append(
                Comparison(
                    f"{law}, K_des = {k:g}, B_des = {b:g}: deviation from the ideal",
                    f"{claim['value']:g} ({_tolerance(claim)})",
                    f"{dev:.2f}",
                    v,
                    _why(claim, v),
                )
            )
            if law == "nac" and case == "stiffness":
                end = PUSH.start + PUSH.peak / PUSH.rate + PUSH.hold
                f_ideal = oscillation_frequency(t, ideal[:, 1], end)
                f_robot = oscillation_frequency(t, q[:, 1], end)
                if f_ideal is not None and f_robot:
                    ratio = f_ideal / f_robot
                rows.append(
                    Comparison(
                        c["frequency_ratio"]["text"],
                        f"{c['frequency_ratio']['value']:g} ({_tolerance(c['frequency_ratio'])})",
                        f"{_fmt(ratio, digits='.3f')} (joint 2: ideal"
                        f" {_fmt(f_ideal, ' Hz', '.3f')}, robot {_fmt(f_robot, ' Hz', '.3f')})",
                        v2 := _verdict(c["frequency_ratio"], ratio),
                        _why(c["frequency_ratio"], v2),
                    )
                )
    report = FamilyReport("ideal", fam["title"], fam["source"], rows, missing=missing)
    report.intro = (
        "Deviation: the RMS of (recorded − ideal) joint angles over the RMS of the ideal's motion"
    )
    if traces:
        report.figures.append(_ideal_figure(out, traces))
    return report


def _ideal_figure(out: Path, traces: dict[str, tuple[Any, Any, Any]]) -> Path:
    plt = _pyplot()
    names = list(traces)
    fig, axes = plt.subplots(len(names), 1, figsize=(7, 2.2 * len(names)), squeeze=False)
    for ax, name in zip(axes[:, 0], names, strict=True):
        t, q, ideal = traces[name]
        for j, colour in ((0, "tab:blue"), (1, "tab:red")):
            ax.plot(t, q[:, j] - q[0, j], color=colour, label=f"joint {j + 1}")
            ax.plot(t, ideal[:, j] - ideal[0, j], "--", color=colour, label=f"joint {j + 1} ideal")
        ax.set_title(name.replace("_", ", "), fontsize=9)
        ax.set_ylabel("Δq (rad)")
    axes[0, 0].legend(fontsize=7, ncol=4)
    axes[-1, 0].set_xlabel("time (s)")
    fig.suptitle("Impedance under a push: recorded (solid) against the ideal (dashed), Fig. 10-15")
    return _save(fig, out / "figures" / "ideal.png")


def _alignment_jobs(out: Path, quick: bool) -> list[Job]:
    ctrls = ("nac",) if quick else ("nac", "accommodation")
    return [
        _alignment_job(out, "alignment", c, controller=c, n=ALIGN_N, max_time_s=ALIGN_MAX_S)
        for c in ctrls
    ]


def _metrics(bag: Path) -> Any:
    from fg_nodes.analysis import compute_metrics, load_run

    return compute_metrics(load_run(bag))


def _alignment_report(out: Path, claims: dict[str, Any], quick: bool) -> FamilyReport:
    from fg_nodes.analysis import compute_metrics, load_run

    fam = claims["alignment"]
    c = fam["claims"]
    data: dict[str, Any] = {}
    runs: dict[str, Any] = {}
    missing = []
    for ctrl in ("nac", "accommodation"):
        bag = _bag(out, "alignment", ctrl)
        if bag.exists():
            data[ctrl] = load_run(bag)
            runs[ctrl] = compute_metrics(data[ctrl])
        else:
            missing.append(_not_run(f"alignment/{ctrl}", quick))
    rows: list[Comparison] = []
    nac = runs.get("nac")
    if nac is not None:
        start = next((t for t, kv in data["nac"].status if kv.get("state") == "align"), None)
        contact = (
            None if nac.first_contact_s is None or start is None else nac.first_contact_s - start
        )
        rows.append(_numeric(c["first_contact_s"], contact, " s"))
        converged = nac.outcome == "converged"
        rows.append(_boolean(c["nac_converges"], converged, _ending(nac)))
        after = nac.outcome_s - nac.first_contact_s if converged and nac.first_contact_s else None
        rows.append(_numeric(c["nac_after_contact_s"], after, " s"))
    acc = runs.get("accommodation")
    if acc is not None:
        rows.append(
            _boolean(c["accommodation_converges"], acc.outcome == "converged", _ending(acc))
        )
    if (
        nac is not None
        and acc is not None
        and nac.final_fx is not None
        and acc.final_fx is not None
    ):
        ratio = math.hypot(acc.final_fx, acc.final_fy) / max(
            math.hypot(nac.final_fx, nac.final_fy), 1e-9
        )
        note = (
            ""
            if acc.outcome == "converged"
            else "accommodation did not converge: forces of where it stopped"
        )
        cmp = _numeric(c["force_ratio"], ratio, "")
        rows.append(dataclasses.replace(cmp, note="; ".join(x for x in (cmp.note, note) if x)))
    report = FamilyReport("alignment", fam["title"], fam["source"], rows, missing=missing)
    if data:
        report.figures.append(_alignment_figure(out, data))
    return report


def _ending(m: Any) -> str:
    """How a run that did not converge ended: its failure, or still running at its end."""
    if m.outcome in ("failed", "aborted") and m.outcome_reason:
        return m.outcome_reason
    return f"not converged in {m.duration_s:g} s, still in step {m.outcome or 'align'}"


def _numeric(claim: dict[str, Any], ours: float | None, unit: str) -> Comparison:
    v = _verdict(claim, ours)
    return Comparison(
        claim["text"],
        f"{claim['value']:g}{unit} ({_tolerance(claim)})",
        _fmt(ours, unit),
        v,
        _why(claim, v),
        claim.get("fit", ""),
    )


def _boolean(claim: dict[str, Any], ours: bool, detail: str) -> Comparison:
    v = "agrees" if ours == bool(claim["value"]) else "differs"
    text = "yes" if ours else f"no ({detail})" if detail else "no"
    return Comparison(claim["text"], "yes" if claim["value"] else "no", text, v, _why(claim, v))


def _alignment_figure(out: Path, data: dict[str, Any]) -> Path:
    """Each controller's run in the thesis' section 5 layout (Figs. 16–22): joint angles,
    endpoint forces and torque, and velocity commands, one row per controller."""
    plt = _pyplot()
    fig, axes = plt.subplots(len(data), 3, figsize=(13, 3.2 * len(data)), squeeze=False)
    for row, (ctrl, run) in zip(axes, data.items(), strict=True):
        panels = (
            (run.joints, "q − q(0) (rad)", "joint angles from the start"),
            (run.wrench, "f_x, f_y (N), m_z (N·m)", "endpoint forces (Figs. 17, 19)"),
            (run.velocity_command, "commanded q̇ (rad/s)", "velocity commands (Figs. 21, 22)"),
        )
        for ax, (series, ylabel, title) in zip(row, panels, strict=True):
            if series is not None and len(series):
                v = series.values - series.values[0] if series is run.joints else series.values
                for i, label in enumerate(series.labels):
                    ax.plot(series.t, v[:, i], lw=0.8, label=label)
                ax.legend(fontsize=7, loc="best")
            ax.set_ylabel(ylabel, fontsize=8)
            ax.set_title(f"{ctrl}: {title}", fontsize=9)
            ax.grid(True, lw=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    return _save(fig, out / "figures" / "alignment.png")


#: the batch: runs per controller, the seed of the misalignments, and their spread about
#: the fitted block pose (m along the block's axes, rad)
BATCH_RUNS = 8
BATCH_SEED = 20261218
BATCH_SPREAD = (0.004, 0.004, 0.02)


def batch_misalignments(count: int = BATCH_RUNS, seed: int = BATCH_SEED) -> list[list[float]]:
    """``count`` block poses (x, y, θ in base_link, m and rad) drawn uniformly within
    ``BATCH_SPREAD`` of the thesis configuration's block, the block's own axes."""
    import numpy as np

    from fg_nodes.paths import config_path

    doc = yaml.safe_load(config_path("thesis/alignment.yaml").read_text())
    x, y, th = (float(v) for v in doc["plant"]["ros__parameters"]["block_pose"])
    rng = np.random.default_rng(seed)
    poses = []
    for _ in range(count):
        du, dv, dth = (float(rng.uniform(-s, s)) for s in BATCH_SPREAD)
        c, s_ = math.cos(th), math.sin(th)
        poses.append([x + c * du - s_ * dv, y + s_ * du + c * dv, th + dth])
    return poses


def _batch_jobs(out: Path, quick: bool) -> list[Job]:
    if quick:
        return []
    jobs = []
    for k, pose in enumerate(batch_misalignments()):
        for ctrl in ("nac", "accommodation"):
            jobs.append(
                _alignment_job(
                    out,
                    "batch",
                    f"{ctrl}_{k:02d}",
                    controller=ctrl,
                    n=ALIGN_N,
                    max_time_s=ALIGN_MAX_S,
                    overrides={"plant": {"block_pose": pose}},
                )
            )
    return jobs


def _batch_report(out: Path, claims: dict[str, Any], quick: bool) -> FamilyReport:
    import numpy as np

    fam = claims["batch"]
    c = fam["claims"]
    poses = batch_misalignments()
    results: dict[str, list[tuple[list[float], Any]]] = {"nac": [], "accommodation": []}
    missing = []
    for k, pose in enumerate(poses):
        for ctrl in results:
            bag = _bag(out, "batch", f"{ctrl}_{k:02d}")
            if bag.exists():
                results[ctrl].append((pose, _metrics(bag)))
            else:
                missing.append(_not_run(f"batch/{ctrl}_{k:02d}", quick))
    rows = []
    rate: dict[str, float | None] = {}
    for ctrl, runs in results.items():
        conv = [m for _, m in runs if m.outcome == "converged"]
        rate[ctrl] = len(conv) / len(runs) if runs else None
        times = [m.outcome_s - m.first_contact_s for m in conv if m.first_contact_s is not None]
        med = float(np.median(times)) if times else None
        rows.append(
            Comparison(
                f"{ctrl}: runs converged, convergence time after first contact",
                "—",
                f"{len(conv)} of {len(runs)}; median {_fmt(med, ' s')}"
                + (f", {min(times):.2f}-{max(times):.2f} s" if times else ""),
                "measured",
                "the batch's numbers, for the claims below",
            )
        )
    nac_rate, acc_rate = rate["nac"], rate["accommodation"]
    if nac_rate is not None:
        rows.append(_numeric(c["nac_converges_mostly"], nac_rate, ""))
    if nac_rate is not None and acc_rate is not None:
        rows.append(
            _boolean(
                c["nac_more_reliable"],
                nac_rate >= acc_rate,
                f"NAC {nac_rate:.0%}, accommodation {acc_rate:.0%}",
            )
        )
    report = FamilyReport("batch", fam["title"], fam["source"], rows, missing=missing)
    report.intro = (
        f"{BATCH_RUNS} block poses per controller, seed {BATCH_SEED}, within ±"
        f"{BATCH_SPREAD[0] * 1000:g} mm and ±{BATCH_SPREAD[2]:g} rad of the fitted block"
    )
    if any(results.values()):
        report.figures.append(_batch_figure(out, results))
    return report


def _batch_figure(out: Path, results: dict[str, list[tuple[list[float], Any]]]) -> Path:
    plt = _pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(9, 4), sharey=True, squeeze=False)
    for ax, (ctrl, runs) in zip(axes[0], results.items(), strict=True):
        for pose, m in runs:
            ok = m.outcome == "converged"
            ax.scatter(
                pose[0] * 1000,
                pose[2],
                marker="o" if ok else "x",
                c="tab:green" if ok else "tab:red",
            )
        ax.set_title(f"{ctrl}: o converged, x not", fontsize=10)
        ax.set_xlabel("block x (mm, base)")
    axes[0, 0].set_ylabel("block yaw (rad)")
    fig.suptitle("Convergence over the misalignments")
    return _save(fig, out / "figures" / "batch.png")


def _gain_jobs(out: Path, quick: bool) -> list[Job]:
    if quick:
        return []
    jobs = []
    for b in GAIN_B_DES:
        b_des = [b, b, 3.0]
        over = {"sequencer": {"b_des": b_des}, "host": {"b_des": b_des}}
        jobs.append(
            _alignment_job(
                out,
                "gain",
                f"b_des_{b:g}",
                controller="nac",
                n=ALIGN_N,
                max_time_s=GAIN_MAX_S,
                overrides=over,
            )
        )
    return jobs


def _gain_report(out: Path, claims: dict[str, Any], quick: bool) -> FamilyReport:
    fam = claims["gain"]
    claim = fam["claims"]["b_des"]
    expected = {float(k): str(v) for k, v in claim["value"].items()}
    rows, missing = [], []
    for b in GAIN_B_DES:
        bag = _bag(out, "gain", f"b_des_{b:g}")
        if not bag.exists():
            missing.append(_not_run(f"gain/b_des_{b:g}", quick))
            continue
        m = _metrics(bag)
        ours = "chatter" if m.chattering else "stable"
        end = "converged" if m.outcome == "converged" else _ending(m)
        detail = f"{ours} ({m.contact_losses} contact losses; {end})"
        v = "agrees" if ours == expected[b] else "differs"
        rows.append(
            Comparison(f"NAC on the block, B_des = {b:g}", expected[b], detail, v, _why(claim, v))
        )
    report = FamilyReport("gain", fam["title"], fam["source"], rows, missing=missing)
    report.intro = claim["text"]
    return report


def _doubled_a() -> list[float]:
    """The thesis' n = 6 row: the accommodation matrix doubled (configs/thesis/table2.yaml)."""
    from fg_nodes.runtime.schema import board_schema

    return [2.0 * float(x) for x in board_schema("sequencer").defaults()["accommodation_matrix"]]


def _table2_jobs(out: Path, quick: bool) -> list[Job]:
    if quick:
        return []
    seq = {"sequence": "alignment_equilibrium"}
    jobs = [
        _alignment_job(
            out,
            "table2",
            f"{c}_n{n}",
            controller=c,
            n=n,
            max_time_s=20.0,
            overrides={"sequencer": seq},
        )
        for c in ("nac", "accommodation")
        for n in TABLE2_N
    ]
    a2 = _doubled_a()
    jobs.append(
        _alignment_job(
            out,
            "table2",
            "nac_n6",
            controller="nac",
            n=6,
            max_time_s=20.0,
            overrides={
                "sequencer": {**seq, "accommodation_matrix": a2},
                "host": {"accommodation_matrix": a2},
            },
        )
    )
    return jobs


def _table2_report(out: Path, claims: dict[str, Any], quick: bool) -> FamilyReport:
    from fg_nodes.table2 import _figure, row_from_bag, thesis_table2

    fam = claims["table2"]
    claim = fam["claims"]["final_force"]
    thesis = thesis_table2()
    rows, table, missing = [], [], []
    runs = [(c, n) for c in ("nac", "accommodation") for n in TABLE2_N] + [("nac", 6)]
    for ctrl, n in runs:
        bag = _bag(out, "table2", f"{ctrl}_n{n}")
        if not bag.exists():
            missing.append(_not_run(f"table2/{ctrl}_n{n}", quick))
            continue
        ref = thesis.get(n, {}).get(ctrl)
        r = row_from_bag(bag, ctrl, n, ref)
        table.append(r)
        ours = r.final_force if r.outcome == "converged" else None
        if ref is None:
            v = "agrees" if r.outcome != "converged" else "differs"
            rows.append(
                Comparison(
                    f"{ctrl}, n = {n}",
                    "no result (did not follow)",
                    r.outcome,
                    v,
                    _why(claim, v),
                )
            )
            continue
        want = math.hypot(*ref)
        v = _verdict({"value": want, **claim}, ours)
        rows.append(
            Comparison(
                f"{ctrl}, n = {n}{' (A doubled)' if n == 6 else ''}: final force",
                f"{want:.1f} N ({ref[0]:g}, {ref[1]:g}; {_tolerance(claim)})",
                f"{_fmt(ours, ' N', '.1f')} ({r.outcome})",
                v,
                _why(claim, v),
                "F5" if (ctrl, n) == ("nac", 1) else "",
            )
        )
    report = FamilyReport("table2", fam["title"], fam["source"], rows, missing=missing)
    if table:
        fig = _figure(table, out / "figures" / "table2.png")
        if fig is not None:
            report.figures.append(fig)
    return report


def _ddc_jobs(out: Path, quick: bool) -> list[Job]:
    from fg_nodes.ddc import FREQUENCIES

    freqs = () if quick else FREQUENCIES
    return [
        _job(out, "ddc", f"{mode}_{f:g}Hz", "ddc", frequency=f, ddc=mode == "on")
        for f in freqs
        for mode in ("off", "on")
    ]


def _ddc_report(out: Path, claims: dict[str, Any], quick: bool) -> FamilyReport:
    from fg_nodes.ddc import DdcRow, amplitude_from_bag, paper_table2, plot_traces

    fam = claims["ddc"]
    amp_claim, red_claim = fam["claims"]["amplitude"], fam["claims"]["reduction"]
    paper = paper_table2()
    rows, missing, runs = [], [], []
    for f, (off_ref, on_ref) in sorted(paper.items()):
        got: dict[str, tuple[float, float]] = {}
        for mode, ref in (("off", off_ref), ("on", on_ref)):
            bag = _bag(out, "ddc", f"{mode}_{f:g}Hz")
            if not bag.exists():
                missing.append(_not_run(f"ddc/{mode}_{f:g}Hz", quick))
                continue
            x, y = amplitude_from_bag(bag)
            got[mode] = (x, y)
            runs.append(DdcRow(f, mode == "on", x, y, bag))
            ours = f"{x:.3g}, {y:.3g} mm"
            if ref is None:
                # "down to simulated sensor resolution": a hundredth of the run without DDC
                off = got.get("off")
                v = "agrees" if off is not None and max(x, y) < 0.01 * max(off) else "differs"
                paper_text = "down to sensor resolution"
            else:
                vx = _verdict({"value": ref[0], **amp_claim}, x)
                vy = _verdict({"value": ref[1], **amp_claim}, y)
                v = "agrees" if vx == vy == "agrees" else "differs"
                paper_text = f"{ref[0]:g}, {ref[1]:g} mm ({_tolerance(amp_claim)})"
            rows.append(
                Comparison(
                    f"{f:g} Hz, DDC {mode}: tip amplitude x, y",
                    paper_text,
                    ours,
                    v,
                    _why(amp_claim, v),
                )
            )
        if "off" in got and "on" in got and f in (0.5, 1.0):
            ratio = min(a / b for a, b in zip(got["off"], got["on"], strict=True) if b > 0)
            ref_ratio = min(a / b for a, b in zip(off_ref, on_ref or off_ref, strict=True))
            v = "agrees" if ratio >= float(red_claim["value"]) else "differs"
            rows.append(
                Comparison(
                    f"{f:g} Hz: DDC's reduction of the amplitude",
                    f"{ref_ratio:.0f}× (≥ {red_claim['value']:g}×: an order of magnitude)",
                    f"{ratio:.0f}×",
                    v,
                    _why(red_claim, v),
                )
            )
    report = FamilyReport(
        "ddc", fam["title"], fam["source"], rows, missing=missing, reference="paper"
    )
    shown = [r for r in runs if r.frequency in (0.06, 0.5)]
    if shown:
        fig = plot_traces(shown, out / "figures" / "ddc_traces.png")
        if fig is not None:
            report.figures.append(fig)
    return report


def _contact_jobs(out: Path, quick: bool) -> list[Job]:
    from fg_nodes.contact import NOISE_LEVELS

    samples = 30 if quick else 200
    return [
        _job(out, "contact", f"noise_{n:g}", "contact", noise=n, samples=samples)
        for n in NOISE_LEVELS
    ]


def _contact_report(out: Path, claims: dict[str, Any], quick: bool) -> FamilyReport:
    from fg_nodes.contact import NOISE_LEVELS, SINGLE, contact_from_bag, plot_contact

    fam = claims["contact"]
    c = fam["claims"]
    runs, missing = [], []
    for n in NOISE_LEVELS:
        bag = _bag(out, "contact", f"noise_{n:g}")
        if bag.exists():
            runs.append(contact_from_bag(bag))
        else:
            missing.append(_not_run(f"contact/noise_{n:g}", quick))
    rows: list[Comparison] = []
    low = [r for r in runs if 0.0 < r.noise <= float(c["identified"]["noise"])]
    if low:
        r = low[-1]
        worst = min(range(6), key=r.accuracy)
        share = r.accuracy(worst)
        ok = share >= float(c["identified"]["share"])
        detail = f"at {100 * r.noise:g} % noise the worst, state {worst}, named right in"
        detail += f" {100 * share:.0f} % of its readings"
        cmp = _boolean(c["identified"], ok, "")
        rows.append(dataclasses.replace(cmp, ours=f"{cmp.ours}: {detail}"))
    sweep = sorted((r for r in runs if r.noise > 0.0), key=lambda r: r.noise)
    if len(sweep) >= 3:
        # each state's RMS over the levels where it is named right in at least half its
        # readings (an RMS over a few lucky readings says nothing of the location's error)
        grows, parts = True, []
        for st in SINGLE:
            curve = [(r.noise, r.rms_point[st]) for r in sweep if r.accuracy(st) >= 0.5]
            grows = (
                grows and len(curve) >= 3 and all(a[1] < b[1] for a, b in itertools.pairwise(curve))
            )
            parts.append(
                f"state {st}: " + ", ".join(f"{1e3 * v:.1f} mm at {100 * n:g} %" for n, v in curve)
            )
        cmp = _boolean(c["error_grows"], grows, "")
        rows.append(dataclasses.replace(cmp, ours=f"{cmp.ours}: " + "; ".join(parts)))
    report = FamilyReport(
        "contact", fam["title"], fam["source"], rows, missing=missing, reference="paper"
    )
    if runs:
        fig = plot_contact(runs, out / "figures" / "contact.png")
        if fig is not None:
            report.figures.append(fig)
    return report


def _cooperative_jobs(out: Path, quick: bool) -> list[Job]:
    return [
        _job(out, "cooperative", f"ddc_{m}", "cooperative", ddc=m == "on", max_time=16.0)
        for m in (("on",) if quick else ("on", "off"))
    ]


def _cooperative_report(out: Path, claims: dict[str, Any], quick: bool) -> FamilyReport:
    from fg_nodes.cooperative import cooperative_from_bag, plot_cooperative

    fam = claims["cooperative"]
    c = fam["claims"]
    runs, missing = {}, []
    for m in ("on", "off"):
        bag = _bag(out, "cooperative", f"ddc_{m}")
        if bag.exists():
            runs[m] = cooperative_from_bag(bag)
        else:
            missing.append(_not_run(f"cooperative/ddc_{m}", quick))
    rows: list[Comparison] = []
    on = runs.get("on")
    if on is not None:
        at = f"at {on.inserted_at:.2f} s" if on.inserted_at is not None else ""
        cmp = _boolean(c["inserted"], on.inserted, "not in the run's time")
        rows.append(dataclasses.replace(cmp, ours=f"{cmp.ours} {at}".strip()))
        rows.append(_numeric(c["angle"], on.angle_at_insertion, " deg"))
        fa, fb = on.steady_vertical_force()
        rows.append(_numeric(c["master_force"], fa, " N"))
        rows.append(_numeric(c["slave_force"], fb, " N"))
    off = runs.get("off")
    if on is not None and off is not None:
        err = {m: r.tip_straying() for m, r in runs.items()}
        pitch = {m: r.vehicle_motion() for m, r in runs.items()}
        worse = all(err["off"][i] > err["on"][i] for i in (0, 1))
        detail = "; ".join(
            f"DDC {m}: tips off their set points by up to {e[0]:.2f}, {e[1]:.2f} mm after 1 s,"
            f" vehicles"
            f" pitched up to {pitch[m][0]:.3f}, {pitch[m][1]:.3f} mrad,"
            f" inserted {'yes' if runs[m].inserted else 'no'}"
            for m, e in err.items()
        )
        cmp = _boolean(c["ddc_helps"], worse, "")
        rows.append(dataclasses.replace(cmp, ours=f"{'yes' if worse else 'no'}: {detail}"))
    report = FamilyReport(
        "cooperative", fam["title"], fam["source"], rows, missing=missing, reference="paper"
    )
    if runs:
        fig = plot_cooperative(list(runs.values()), out / "figures" / "cooperative.png")
        if fig is not None:
            report.figures.append(fig)
    return report


Planner = Callable[[Path, bool], list[Job]]
Judge = Callable[[Path, dict[str, Any], bool], FamilyReport]

#: family name -> (the jobs it needs, the judge of its bags)
FAMILIES: dict[str, tuple[Planner, Judge]] = {
    "stability": (_stability_jobs, _stability_report),
    "stability_map": (_stability_map_jobs, _stability_map_report),
    "breakaway": (_breakaway_jobs, _breakaway_report),
    "ideal": (_ideal_jobs, _ideal_report),
    "alignment": (_alignment_jobs, _alignment_report),
    "batch": (_batch_jobs, _batch_report),
    "gain": (_gain_jobs, _gain_report),
    "table2": (_table2_jobs, _table2_report),
    "ddc": (_ddc_jobs, _ddc_report),
    "contact": (_contact_jobs, _contact_report),
    "cooperative": (_cooperative_jobs, _cooperative_report),
}


def _families(only: Sequence[str] | None) -> list[str]:
    names = list(only) if only else list(FAMILIES)
    bad = [n for n in names if n not in FAMILIES]
    if bad:
        raise ReproduceError(
            f"unknown famil{'ies' if len(bad) > 1 else 'y'} {', '.join(bad)}"
            f" (known: {', '.join(FAMILIES)})"
        )
    return names


def plan(out: Path, *, quick: bool = False, only: Sequence[str] | None = None) -> list[Job]:
    """Every job of the chosen families."""
    return [j for name in _families(only) for j in FAMILIES[name][0](Path(out), quick)]


# -- running and reporting ---------------------------------------------------------------
def run_jobs(
    todo: Sequence[Job],
    *,
    jobs: int = 1,
    scheduler: str | None = None,
    progress: Callable[[str], None] | None = None,
) -> list[str]:
    """Run ``todo``: here one by one (``jobs`` 1), in a local process pool (``jobs`` > 1)
    or on the Dask cluster whose scheduler is at ``scheduler`` (each run in a worker
    process). Returns one line per failed run; the others' bags are written."""
    say = progress or (lambda _s: None)
    t0 = time.monotonic()
    failed: list[str] = []

    def done(k: int, job: Job, err: BaseException | None) -> None:
        took = time.monotonic() - t0
        eta = took / k * (len(todo) - k)
        what = "done" if err is None else f"FAILED: {err}"
        say(f"[{k}/{len(todo)}] {job.family}/{job.name} {what} ({took:.0f} s, ETA {eta:.0f} s)")
        if err is not None:
            failed.append(f"{job.family}/{job.name}: {err}")

    if scheduler is not None:
        try:
            from distributed import Client
            from distributed import as_completed as dask_completed
        except ImportError as exc:
            raise ReproduceError(
                "--scheduler needs Dask distributed (pip install 'fg_nodes[cluster]')"
            ) from exc
        try:
            client = Client(scheduler, timeout=30)
        except (OSError, TimeoutError) as exc:
            raise ReproduceError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from exc
        with client:
            # pure=False: each job runs, even one equal to an earlier one
            futures = {client.submit(run_job, j, pure=False): j for j in todo}
            for k, fut in enumerate(dask_completed(list(futures)), 1):
                done(k, futures[fut], fut.exception())
    elif jobs <= 1:
        for k, job in enumerate(todo, 1):
            try:
                run_job(job)
            except Exception as exc:  # one failed run is one missing bag, reported
                done(k, job, exc)
            else:
                done(k, job, None)
    else:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            pending = {pool.submit(run_job, j): j for j in todo}
            for k, fut in enumerate(as_completed(pending), 1):
                done(k, pending[fut], fut.exception())
    return failed


def reproduce(
    out: Path,
    *,
    quick: bool = False,
    only: Sequence[str] | None = None,
    jobs: int = 1,
    scheduler: str | None = None,
    progress: Callable[[str], None] | None = None,
) -> Path:
    """Run the families' jobs (:func:`run_jobs`), then :func:`write_report`.

    A bag already in ``out`` is never overwritten: its job is skipped (delete the bag to
    run it again)."""
    out = Path(out)
    todo = [j for j in plan(out, quick=quick, only=only) if not j.bag.exists()]
    failed = run_jobs(todo, jobs=jobs, scheduler=scheduler, progress=progress)
    return write_report(out, quick=quick, only=only, failed=failed)


def write_report(
    out: Path,
    *,
    quick: bool = False,
    only: Sequence[str] | None = None,
    failed: Sequence[str] = (),
) -> Path:
    """Judge the bags under ``out`` and write ``out/REPORT.md``; returns its path."""
    out = Path(out)
    claims = load_claims()
    reports = []
    for name in _families(only):
        try:
            reports.append(FAMILIES[name][1](out, claims, quick))
        except (OSError, KeyError, ValueError, RuntimeError) as exc:
            raise ReproduceError(f"family {name}: cannot judge its bags: {exc}") from exc
    lines = [
        "# The thesis reproduced",
        "",
        "Each family's runs are recorded under `bags/<family>/`; every number below is read",
        "from those bags and set beside the thesis' (`configs/thesis/claims.yaml`,",
        "`configs/thesis/table2.yaml`), or the mobile field robot paper's for its family",
        "(`configs/mobile/table2.yaml`). Written by `python -m fg_nodes reproduce"
        + (" --quick" if quick else "")
        + "`; run it again to rerun what is missing or judge the bags again"
        " (`--report-only`).",
        "",
    ]
    total = {"agrees": 0, "differs": 0}
    fitted = {"agrees": 0, "differs": 0}
    for r in reports:
        for cmp in r.comparisons:
            tally = fitted if cmp.fit else total
            tally[cmp.verdict] = tally.get(cmp.verdict, 0) + 1
    lines += [
        f"{total['agrees']} claims agree, {total['differs']} differ (predictions); of the"
        f" observations the plant was fitted on, {fitted['agrees']} agree, {fitted['differs']}"
        " differ (marked fit F1-F5, docs/fidelity.md).",
        "",
    ]
    for r in reports:
        lines += [
            f"## {r.title}",
            "",
            f"{r.reference.capitalize()}: {r.source}."
            + (f" {r.intro[:1].upper()}{r.intro[1:]}." if r.intro else ""),
            "",
        ]
        if r.comparisons:
            lines += [
                f"| claim | {r.reference} | ours | verdict | note |",
                "|---|---|---|---|---|",
            ]
            for cmp in r.comparisons:
                note = "; ".join(x for x in (f"fit {cmp.fit}" if cmp.fit else "", cmp.note) if x)
                lines.append(
                    f"| {cmp.claim} | {cmp.thesis} | {cmp.ours} | {cmp.verdict} | {note} |"
                )
            lines.append("")
        for m in r.missing:
            lines.append(f"- not run: {m}")
        if r.missing:
            lines.append("")
        for fig in r.figures:
            lines += [f"![{r.name}]({fig.relative_to(out).as_posix()})", ""]
    if failed:
        lines += ["## Runs that failed", ""] + [f"- {f}" for f in failed] + [""]
    path = out / "REPORT.md"
    out.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines))
    return path


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig: Any, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    _pyplot().close(fig)
    return path
