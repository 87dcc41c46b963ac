"""``fg bag report`` for every kind of run: the family of a bag, and what its run shows.

A bag says which experiment wrote it in its metadata (``custom_data.experiment``, written
by the recorder and the rigs); a bag that ``ros2 bag record`` wrote has none, and its
topics tell instead (:func:`detect_family`). Each family has its report
(:func:`family_report`): what the run shows in the terms of the thesis or the mobile
robot paper, as Markdown, with its figure:

- ``alignment``: first contact, convergence, final and peak forces, outcome, chatter
  (:func:`fg_nodes.analysis.report.write_report`) and the section 5 traces;
- ``press`` (Table I's rig): stable or chattering, the share of the press' second half
  without contact, the force ripple;
- ``push`` (Figs. 7–9): the push force at which joint 1 breaks away;
- ``impedance`` (Figs. 10–15): the motion under the push and, when the bag records the
  law's K_des and B_des, its RMS deviation from the ideal response;
- ``ddc`` (the mobile robot paper's Table 2): the end effector's amplitude;
- ``mobile_reach``: the ZMP against the footprint and the tip-over guard's slowings;
- ``contact`` (the mobile robot paper's Figs. 5–11): how often each contact state was
  named right, and the RMS error of a single contact's located point;
- ``contact_insert``: whether and when the object was inserted by feeling its way, and
  the states it went through;
- ``peg_insert``: whether the AdeptOne inserted its peg into the slot, and when;
- ``cooperative`` (Figs. 12–16): whether and at what angle the two robots inserted the
  truss segment, the vertical force each carried, the vehicles' pitch and the tips'
  distance from their set points.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from fg_nodes.analysis.series import AnalysisError
from fg_nodes.bag import BagReader

__all__ = ["FAMILIES", "FamilyReport", "detect_family", "family_report"]

#: the families a bag can be of
FAMILIES = (
    "alignment",
    "press",
    "push",
    "impedance",
    "ddc",
    "mobile_reach",
    "contact",
    "contact_insert",
    "cooperative",
    "peg_insert",
)

_PRESS_TOPICS = {"/plant/true_joint_states", "/plant/true_wrench", "/plant/contact_forces"}


@dataclass(frozen=True)
class FamilyReport:
    """What :func:`family_report` produced: the family, the text and the files written."""

    family: str
    markdown: str
    files: tuple[Path, ...]


def detect_family(bag: Path | str, *, recover: bool = False) -> str:
    """The family of ``bag``: its metadata's experiment when it names one, else read from
    its topics. Raises :class:`fg_nodes.bag.BagError` for an unreadable bag and
    AnalysisError for a bag of no known family."""
    reader = BagReader(bag, recover=recover)
    experiment = (reader.metadata.custom_data or {}).get("experiment", "").split()
    if experiment and experiment[0] in FAMILIES:
        return experiment[0]
    topics = set(reader.topics())
    if "/truss/insertion_status" in topics or "/truss/segment" in topics:
        return "cooperative"
    if "/plant/slot_state" in topics:
        return "peg_insert"
    if "/contact/insertion_status" in topics:
        return "contact_insert"
    if "/contact/true_state" in topics or "/contact/state" in topics:
        return "contact"
    if "/mobile/sequencer_status" in topics:
        return "mobile_reach"
    if "/mobile/tip" in topics:
        return "ddc"
    if "/plant/push" in topics:
        return "push" if "/plant/true_joint_states" in topics else "impedance"
    if "/sequencer/status" in topics or "/sequencer/command" in topics or "/jr3/wrench" in topics:
        return "alignment"
    if topics >= _PRESS_TOPICS:
        return "press"
    if topics & {"/plant/true_joint_states", "/joint_states", "/plant/true_wrench"}:
        return "alignment"
    raise AnalysisError(
        f"{bag}: no known experiment in its metadata and none of the topics a family needs"
        f" (it has {', '.join(sorted(topics)) or 'no topics'})"
    )


def family_report(
    bag: Path | str,
    out_dir: Path | str | None = None,
    *,
    family: str | None = None,
    recover: bool = False,
    settings: Any = None,
) -> FamilyReport:
    """Report on ``bag`` as its family (``family`` overrides the detection): the text
    (also in ``summary.md``) and the figures, in ``out_dir`` (default ``<bag>_report``)."""
    bag = Path(bag)
    fam = family or detect_family(bag, recover=recover)
    if fam not in FAMILIES:
        raise AnalysisError(f"unknown family {fam!r}; known: {', '.join(FAMILIES)}")
    out = Path(out_dir) if out_dir is not None else bag.parent / f"{bag.name}_report"
    if fam == "alignment":
        from fg_nodes.analysis.report import write_report

        rep = write_report(bag, out, settings=settings, recover=recover)
        return FamilyReport(fam, rep.markdown, rep.files)
    out.mkdir(parents=True, exist_ok=True)
    text, figures = _REPORTS[fam](bag, out, recover)
    md = f"# Run {bag.name} ({fam})\n\n{text}\n"
    (out / "summary.md").write_text(md)
    return FamilyReport(fam, md, (out / "summary.md", *figures))


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _series_figure(
    out: Path, name: str, title: str, t: Any, rows: list[tuple[Any, str]], marks: list[float]
) -> Path:
    plt = _pyplot()
    fig, axes = plt.subplots(len(rows), 1, figsize=(6.4, 1.9 * len(rows) + 0.6), sharex=True)
    axes = list(axes) if len(rows) > 1 else [axes]
    for ax, (values, label) in zip(axes, rows, strict=True):
        ax.plot(t, values, lw=0.9, color="black")
        ax.set_ylabel(label, fontsize=8)
        ax.grid(True, lw=0.3)
        for m in marks:
            ax.axvline(m, color="tab:red", lw=0.8, ls="--")
    axes[0].set_title(title, fontsize=10)
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    path = out / name
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def _press(bag: Path, out: Path, recover: bool) -> tuple[str, list[Path]]:
    import numpy as np

    from fg_nodes.analysis.series import load_run
    from fg_nodes.reproduce import ReproduceError, press_response_of

    data = load_run(bag, recover=recover)
    try:
        verdict, lost, ripple = press_response_of(data, bag)
    except ReproduceError as exc:
        raise AnalysisError(str(exc)) from exc
    text = (
        f"- contact: **{'chatter' if verdict == 'unstable' else 'stable'}**"
        f" (no fixel in contact for {100 * lost:.1f} % of the press' second half)\n"
        f"- force ripple over the second half: std/mean of |f| = {ripple:.3f}\n"
    )
    assert data.wrench is not None and data.contact is not None
    f = np.hypot(data.wrench.values[:, 0], data.wrench.values[:, 1])
    fig = _series_figure(
        out,
        "press.png",
        "press between stiff objects (Table I's rig)",
        data.wrench.t,
        [(f, "|f| [N]"), (data.contact.values.sum(axis=1), "contact forces [N]")],
        [],
    )
    return text, [fig]


def _push(bag: Path, out: Path, recover: bool) -> tuple[str, list[Path]]:
    from fg_nodes.reproduce import ReproduceError, push_onset, push_series

    try:
        series = push_series(bag)
    except ReproduceError as exc:
        raise AnalysisError(str(exc)) from exc
    onset = push_onset(series, 2e-3, 0.02)
    ts, force, v1 = series
    t = [x / 1e9 for x in ts]
    if onset is None:
        text = f"- joint 1 never broke away: the push rose to {max(force):.3f} N\n"
        marks: list[float] = []
    else:
        at = t[force.index(onset)]
        text = (
            f"- joint 1 broke away at a push of **{onset:.3f} N** (t = {at:.3f} s;"
            " moving faster than 2 mrad/s for 20 ms)\n"
        )
        marks = [at]
    fig = _series_figure(
        out,
        "push.png",
        "push at the endpoint (Figs. 7–9)",
        t,
        [(force, "push [N]"), (v1, "joint 1 velocity [rad/s]")],
        marks,
    )
    return text, [fig]


def _impedance(bag: Path, out: Path, recover: bool) -> tuple[str, list[Path]]:
    from fg_nodes.impedance import ideal_response, read_impedance_bag, relative_rms

    t, q, f = read_impedance_bag(bag)
    if not len(t):
        raise AnalysisError(f"{bag}: no joint angles with a sensed wrench")
    custom = BagReader(bag, recover=recover).metadata.custom_data or {}
    rows = [(q[:, 0], "q1 [rad]"), (q[:, 1], "q2 [rad]")]
    text = f"- {len(t)} samples over {t[-1] - t[0]:.3f} s\n"
    try:
        k, b = float(custom["k_des"]), float(custom["b_des"])
    except (KeyError, ValueError):
        text += "- the bag does not record K_des and B_des: no ideal response to compare\n"
    else:
        ideal = ideal_response(t, q, f, k, b)
        dev = relative_rms(q, ideal)
        law = custom.get("law", "the law")
        text += (
            f"- {law}, K_des = {k:g} N·m/rad, B_des = {b:g} N·m·s/rad: RMS deviation from the"
            f" ideal response **{dev:.3f}** (of the ideal's own motion)\n"
        )
        rows += [(ideal[:, 0], "ideal q1 [rad]"), (ideal[:, 1], "ideal q2 [rad]")]
    fig = _series_figure(out, "impedance.png", "push under an impedance law", t, rows, [])
    return text, [fig]


def _ddc(bag: Path, out: Path, recover: bool) -> tuple[str, list[Path]]:
    from fg_nodes.ddc import SETTLE_S, amplitude_from_bag, tip_error_from_bag

    try:
        t, err = tip_error_from_bag(bag)
        settle = SETTLE_S if t[-1] > SETTLE_S else 0.0
        x, y = amplitude_from_bag(bag, settle=settle)
    except ValueError as exc:
        raise AnalysisError(str(exc)) from exc
    custom = BagReader(bag, recover=recover).metadata.custom_data or {}
    when = f"after {SETTLE_S:g} s" if settle else "over the whole run"
    text = (
        f"- end-effector amplitude {when}: x {x:.3g} mm, y {y:.3g} mm"
        f" ({custom.get('experiment', 'ddc')})\n"
    )
    fig = _series_figure(
        out,
        "tip_error.png",
        "end-effector error in the vehicle frame",
        t,
        [(1e3 * err[:, 0], "x error [mm]"), (1e3 * err[:, 1], "y error [mm]")],
        [SETTLE_S],
    )
    return text, [fig]


def _reach(bag: Path, out: Path, recover: bool) -> tuple[str, list[Path]]:
    from fg_nodes.ddc import plot_reach, reach_from_bag

    try:
        row = reach_from_bag(bag)
    except ValueError as exc:
        raise AnalysisError(str(exc)) from exc
    fig = plot_reach([row], out / "reach_zmp.png", None)
    return f"- {row.summary()}\n", [] if fig is None else [fig]


def _contact(bag: Path, out: Path, recover: bool) -> tuple[str, list[Path]]:
    from fg_nodes.contact import contact_from_bag, contact_markdown, plot_contact

    try:
        run = contact_from_bag(bag)
    except ValueError as exc:
        raise AnalysisError(str(exc)) from exc
    fig = plot_contact([run], out / "contact.png")
    return contact_markdown([run]), [] if fig is None else [fig]


def _contact_insert(bag: Path, out: Path, recover: bool) -> tuple[str, list[Path]]:
    from fg_nodes.contact import insertion_from_bag

    try:
        run = insertion_from_bag(bag, recover=recover)
    except ValueError as exc:
        raise AnalysisError(str(exc)) from exc
    text = (
        f"- {run.summary()} (the object's bottom at y = {1e3 * run.y[-1]:.1f} mm at the end)\n"
        f"- states estimated on the way: {', '.join(str(s) for s in sorted(set(run.estimated)))}\n"
    )
    n = min(len(run.t), len(run.estimated))
    fig = _series_figure(
        out,
        "insertion.png",
        "insertion by feeling the way",
        run.t[:n],
        [([1e3 * v for v in run.y[:n]], "bottom y [mm]"), (run.estimated[:n], "estimated state")],
        [] if run.inserted_at is None else [run.inserted_at],
    )
    return text, [fig]


def _cooperative(bag: Path, out: Path, recover: bool) -> tuple[str, list[Path]]:
    from fg_nodes.cooperative import cooperative_from_bag, cooperative_markdown, plot_cooperative

    try:
        run = cooperative_from_bag(bag, recover=recover)
    except ValueError as exc:
        raise AnalysisError(str(exc)) from exc
    fig = plot_cooperative([run], out / "cooperative.png")
    text = cooperative_markdown([run]) + "".join(f"- {line}\n" for line in run.summary())
    return text, [] if fig is None else [fig]


def _peg(bag: Path, out: Path, recover: bool) -> tuple[str, list[Path]]:
    from fg_nodes.peg import peg_from_bag, peg_markdown

    try:
        run = peg_from_bag(bag, recover=recover)
    except ValueError as exc:
        raise AnalysisError(str(exc)) from exc
    return peg_markdown([run]) + f"- {run.summary()}\n", []


_REPORTS: dict[str, Callable[[Path, Path, bool], tuple[str, list[Path]]]] = {
    "peg_insert": _peg,
    "contact": _contact,
    "cooperative": _cooperative,
    "contact_insert": _contact_insert,
    "press": _press,
    "push": _push,
    "impedance": _impedance,
    "ddc": _ddc,
    "mobile_reach": _reach,
}
