"""``fg experiment alignment``: run the thesis' force-guided alignment end to end.

Composes plant, servo_board, jr3_board, sequencer, host and recorder in one
process (inproc, lock-step: the result depends only on the configuration and
the seed), writes the bag under ``bags/``, prints a summary and writes the
thesis-style figures next to the bag. With ``--processes`` each node runs as
its own process on the dds backend (domain ``ROS_DOMAIN_ID``, loopback only),
as ``ros2 launch`` would start them (``--backend rclpy``: on the real rclpy);
the bag holds the same messages, and
each node's log is in ``<bag>_logs/``. Two such runs at once need two
different ``ROS_DOMAIN_ID`` values (the nodes find each other by name).

``fg experiment table2`` reruns the thesis' Table II: the alignment for each
controller and each nominal-velocity multiple n, the final forces printed
beside the thesis' (``configs/thesis/table2.yaml``), with ``table2.md``,
``table2.csv`` and ``table2.png`` in the output directory.

``fg experiment push`` runs the thesis' friction-rejection push (Fig. 7-9) on one joint
of the plant and prints the push force at which the arm breaks away under each law.

``fg experiment ddc --freq F ... --ddc on|off ...`` runs the mobile field robot paper's Table 2: the
arm on its compliant vehicle holding a pose under base oscillation, with and without
dynamic disturbance compensation (``fg_nodes.ddc``); each run ends its summary with
``end-effector amplitude: x X mm, y Y mm``, read from its bag.

``fg experiment reach --guard on off`` runs the mobile arm's reach under the tip-over
guard and without it (the ``mobile_reach`` graph: ``fg_nodes.ddc.run_reach``) and prints,
from each bag, the zero-moment point's extreme against the footprint, whether the vehicle
tipped, and how often the guard slowed the motion; ``reach_zmp.png`` shows the ZMP.

``fg experiment contact --noise F ...`` runs the contact-state estimator on the contact
rig (the ``contact`` graph: ``fg_nodes.contact``) at each noise level, a fraction of the
sensor's limits, and prints from each bag how often each of the six states was named
right and the RMS error of a single contact's located point (the paper's Fig. 11,
``contact_fig11.png``).

``fg experiment insert --feel on off`` inserts a held object into its site by feeling its
way (the ``contact_insert`` graph: the contact rig moved by the ``contact_sequencer``'s
twist through a compliant wrist, the estimator between them) and ends each run with
``inserted: yes at T s`` or ``inserted: no``, read from its bag.

``fg experiment peg --feel on off`` runs the second paper's insertion strategy on the
AdeptOne (the ``peg_insert`` graph: a rectangular peg on the fixture, a slot beside
where the robot believes it is): feeling its way by the estimated contact state, or
pushing straight down the slot's axis under the thesis' force strategy; each run ends
with ``inserted: yes at T s`` or ``inserted: no``, read from its bag.

``fg experiment cooperative --ddc on off`` runs two mobile robots inserting a truss
segment into a slanted stage (the ``cooperative`` graph: the master under position
control, the slave carrying half the segment's weight under force control, the plan
feeling its way by the contact state; ``fg_nodes.cooperative``) and ends each run with
``inserted: yes|no at ANGLE deg`` and ``steady vertical force: robot_a A N, robot_b B N``,
read from its bag; ``cooperative.png`` draws the paper's Figs. 15 and 16.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from fg_nodes.params.sequencer import ALIGNMENT_MULTIPLE, CONTROLLERS, twist_multiples

if TYPE_CHECKING:
    from fg_nodes.analysis import RunMetrics


def _positive_seconds(text: str) -> float:
    """``--max-time``: a finite number of seconds > 0 (argparse turns the error into one line)."""
    import math

    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of seconds") from None
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"must be a finite time > 0 s, got {text}")
    return value


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="fg experiment", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="name", required=True)
    a = sub.add_parser("alignment", help="Peshkin–Schimmels alignment with NAC or accommodation")
    a.add_argument("--controller", choices=CONTROLLERS, default="nac")
    a.add_argument(
        "--n",
        type=int,
        default=ALIGNMENT_MULTIPLE,
        choices=twist_multiples(),
        metavar=f"{twist_multiples()[0]}..{twist_multiples()[-1]}",
        help=f"nominal-twist multiple (thesis section 5.6; default {ALIGNMENT_MULTIPLE},"
        " the section 5.2 runs)",
    )
    a.add_argument("--seed", type=int, default=0, help="plant noise seed")
    a.add_argument(
        "--max-time", type=_positive_seconds, default=20.0, help="simulated-time limit [s]"
    )
    a.add_argument("--bag", type=Path, default=None, help="bag directory (default bags/<name>)")
    a.add_argument("--no-plots", action="store_true", help="skip the figures")
    a.add_argument("--quiet", action="store_true", help="no progress bar")
    a.add_argument(
        "--processes",
        action="store_true",
        help="one process per node (as ros2 launch) on ROS_DOMAIN_ID; same bag as inproc",
    )
    a.add_argument(
        "--realtime",
        action="store_true",
        help="hardware-like: one process per node, the boards on wall-clock timers with the"
        " latest inputs instead of lock-step; reports tick lateness and missed ticks",
    )
    a.add_argument(
        "--rtf",
        type=float,
        default=1.0,
        metavar="F",
        help="with --realtime: simulated seconds per wall second (default 1: the 1 kHz servo)",
    )
    a.add_argument(
        "--backend",
        choices=("inproc", "rclpy", "dds"),
        default=None,
        help=(
            "in one process inproc (default) or rclpy; with --processes dds (default) or"
            " rclpy, the real rclpy (pip install -e '.[rclpy]')"
        ),
    )
    t = sub.add_parser(
        "table2", help="the thesis' Table II: final forces against the nominal-velocity multiple"
    )
    t.add_argument(
        "--n",
        type=int,
        nargs="+",
        default=[1, 2, 3, 4, 6],
        choices=twist_multiples(),
        metavar="N",
        help="nominal-twist multiples (default the thesis' 1 2 3 4 6)",
    )
    t.add_argument(
        "--controllers", nargs="+", choices=CONTROLLERS, default=list(CONTROLLERS), metavar="C"
    )
    t.add_argument("--seed", type=int, default=0, help="plant noise seed")
    t.add_argument(
        "--max-time",
        type=_positive_seconds,
        default=20.0,
        help="simulated-time limit per run [s]",
    )
    t.add_argument(
        "--out", type=Path, default=None, help="output directory (default bags/table2_<time>)"
    )
    t.add_argument(
        "--jobs",
        type=int,
        default=1,
        metavar="N",
        help="runs at once, each in its own process (default 1; the bags do not change)",
    )
    u = sub.add_parser(
        "push", help="the thesis' friction-rejection push (Fig. 7-9): force at breakaway per law"
    )
    u.add_argument(
        "--laws",
        nargs="+",
        choices=("off", "accommodation", "nac"),
        default=["off", "accommodation", "nac"],
        metavar="LAW",
    )
    u.add_argument(
        "--rate",
        type=float,
        nargs="+",
        default=[0.5],
        metavar="N_PER_S",
        help="push rise rates, N/s (default 0.5)",
    )
    u.add_argument(
        "--out", type=Path, default=None, help="bag directory (default bags/push_<time>)"
    )
    d = sub.add_parser(
        "ddc",
        help="the mobile robot paper's Table 2: an arm's tip under base oscillation, DDC on/off",
    )
    d.add_argument(
        "--freq",
        type=float,
        nargs="+",
        default=[1.0],
        metavar="HZ",
        help="base oscillation frequencies, Hz (the paper's: 0.06 0.1 0.5 1 100)",
    )
    d.add_argument("--ddc", nargs="+", choices=("on", "off"), default=["on"])
    d.add_argument(
        "--pitch", type=float, default=None, help="in-plane base amplitude, degrees (default 2)"
    )
    d.add_argument("--out", type=Path, default=None, help="bag directory (default bags/ddc_<time>)")
    c = sub.add_parser(
        "contact", help="contact states of a held object at its site, named from F/T readings"
    )
    c.add_argument(
        "--noise",
        type=float,
        nargs="+",
        default=None,
        metavar="FRACTION",
        help="the reading's noise as fractions of the sensor's limits (default 0 … 0.2)",
    )
    c.add_argument("--samples", type=int, default=100, help="readings per state (default 100)")
    c.add_argument("--seed", type=int, default=0)
    c.add_argument(
        "--out", type=Path, default=None, help="bag directory (default bags/contact_<time>)"
    )
    i = sub.add_parser("insert", help="a held object inserted by feeling its way, or not")
    i.add_argument("--feel", nargs="+", choices=("on", "off"), default=["on"])
    i.add_argument("--start", type=float, nargs=3, default=None, metavar=("X", "Y", "THETA"))
    i.add_argument("--guess", type=float, default=None, help="the site's rough x, m")
    i.add_argument("--noise", type=float, default=0.01, help="fraction of the sensor's limits")
    i.add_argument("--max-time", type=_positive_seconds, default=10.0)
    i.add_argument(
        "--out", type=Path, default=None, help="bag directory (default bags/insert_<time>)"
    )
    pg = sub.add_parser(
        "peg", help="the AdeptOne inserts a peg into a slot, feeling its way or straight down"
    )
    pg.add_argument("--feel", nargs="+", choices=("on", "off"), default=["off", "on"])
    pg.add_argument(
        "--max-time", type=_positive_seconds, default=12.0, help="simulated time, s (default 12)"
    )
    pg.add_argument(
        "--out", type=Path, default=None, help="bag directory (default bags/peg_<time>)"
    )
    co = sub.add_parser(
        "cooperative", help="two mobile robots insert a truss segment, with and without DDC"
    )
    co.add_argument("--ddc", nargs="+", choices=("on", "off"), default=["off", "on"])
    co.add_argument(
        "--max-time", type=_positive_seconds, default=16.0, help="simulated time, s (default 16)"
    )
    co.add_argument(
        "--out", type=Path, default=None, help="bag directory (default bags/cooperative_<time>)"
    )
    r = sub.add_parser(
        "reach", help="the mobile arm's reach with and without the sequencer's tip-over guard"
    )
    r.add_argument("--guard", nargs="+", choices=("on", "off"), default=["off", "on"])
    r.add_argument("--robot", type=Path, default=None, help="robot file (default configs/mobile)")
    r.add_argument("--start", type=float, nargs=3, default=None, metavar="RAD")
    r.add_argument("--target", type=float, nargs=3, default=None, metavar="RAD")
    r.add_argument("--duration", type=_positive_seconds, default=2.0, help="reach time, s")
    r.add_argument("--margin", type=float, default=0.05, help="guard margin, m (default 0.05)")
    r.add_argument(
        "--max-time", type=_positive_seconds, default=3.0, help="simulated time, s (default 3)"
    )
    r.add_argument(
        "--out", type=Path, default=None, help="bag directory (default bags/reach_<time>)"
    )
    return p


def _reach(args: argparse.Namespace) -> int:
    import time

    from fg_nodes.bag import BagError
    from fg_nodes.ddc import plot_reach, run_reach

    out = Path(args.out or _bags() / time.strftime("reach_%Y%m%dT%H%M%SZ", time.gmtime()))
    launch: dict[str, str] = {"duration": repr(args.duration), "margin": repr(args.margin)}
    if args.robot is not None:
        launch["robot"] = str(args.robot)
    for name in ("start", "target"):
        if getattr(args, name) is not None:
            launch[name] = ",".join(repr(x) for x in getattr(args, name))
    rows = []
    for mode in args.guard:
        print(f"running the reach, guard {mode} ...", file=sys.stderr, flush=True)
        try:
            row = run_reach(
                mode == "on", out / f"reach_guard_{mode}", duration=args.max_time, args=launch
            )
        except (OSError, ValueError, BagError) as exc:
            print(f"fg experiment reach: {exc}", file=sys.stderr)
            return 2
        rows.append(row)
        print(f"wrote {row.bag}")
    fig = plot_reach(rows, out / "reach_zmp.png", args.margin)
    if fig is not None:
        print(f"wrote {fig}")
    for row in rows:
        print(f"guard {'on' if row.guard else 'off'}: {row.summary()}")
    return 0


def _contact(args: argparse.Namespace) -> int:
    import time

    from fg_nodes.bag import BagError
    from fg_nodes.contact import NOISE_LEVELS, contact_markdown, plot_contact, run_contact

    out = Path(args.out or _bags() / time.strftime("contact_%Y%m%dT%H%M%SZ", time.gmtime()))
    if args.samples < 1:
        print(f"fg experiment contact: --samples must be ≥ 1, got {args.samples}", file=sys.stderr)
        return 2
    runs = []
    for noise in args.noise or NOISE_LEVELS:
        print(f"running at {100 * noise:g} % noise ...", file=sys.stderr, flush=True)
        try:
            run = run_contact(
                noise, out / f"contact_{noise:g}", samples=args.samples, seed=args.seed
            )
        except (OSError, ValueError, BagError) as exc:
            print(f"fg experiment contact: {exc}", file=sys.stderr)
            return 2
        runs.append(run)
        print(f"wrote {run.bag}")
    (out / "contact.md").write_text(contact_markdown(runs))
    fig = plot_contact(runs, out / "contact_fig11.png")
    if fig is not None:
        print(f"wrote {fig}")
    print(contact_markdown(runs), end="")
    return 0


def _insert(args: argparse.Namespace) -> int:
    import time

    from fg_nodes.analysis.family import family_report
    from fg_nodes.analysis.series import AnalysisError
    from fg_nodes.bag import BagError
    from fg_nodes.contact import insertion_from_bag
    from fg_nodes.graphs import contact_insert
    from fg_nodes.runtime.compose import run_until_idle

    out = Path(args.out or _bags() / time.strftime("insert_%Y%m%dT%H%M%SZ", time.gmtime()))
    launch = {"noise": repr(args.noise), "max_time": repr(args.max_time)}
    if args.start is not None:
        launch["start"] = ",".join(repr(x) for x in args.start)
    if args.guess is not None:
        launch["guess"] = repr(args.guess)
    lines = []
    for mode in args.feel:
        bag = out / f"insert_feel_{mode}"
        print(f"inserting, feel {mode} ...", file=sys.stderr, flush=True)
        try:
            graph = contact_insert(
                {**launch, "feel": "true" if mode == "on" else "false", "bag_path": str(bag)}
            )
            run_until_idle(graph)
            rep = family_report(bag, family="contact_insert")
        except (OSError, ValueError, BagError, AnalysisError) as exc:
            print(f"fg experiment insert: {exc}", file=sys.stderr)
            return 2
        print(f"wrote {bag}")
        for f in rep.files[1:]:
            print(f"wrote {f}")
        lines.append(f"feel {mode}: {insertion_from_bag(bag).summary()}")
    for line in lines:
        print(line)
    return 0


def _peg(args: argparse.Namespace) -> int:
    import time

    from fg_nodes.bag import BagError
    from fg_nodes.peg import peg_markdown, run_peg

    out = Path(args.out or _bags() / time.strftime("peg_%Y%m%dT%H%M%SZ", time.gmtime()))
    runs = []
    for mode in args.feel:
        bag = out / f"peg_feel_{mode}"
        print(f"inserting the peg, feel {mode} ...", file=sys.stderr, flush=True)
        try:
            runs.append(run_peg(mode == "on", bag, max_time=args.max_time))
        except (OSError, ValueError, BagError) as exc:
            print(f"fg experiment peg: {exc}", file=sys.stderr)
            return 2
        print(f"wrote {bag}")
    (out / "peg.md").write_text(peg_markdown(runs))
    print(peg_markdown(runs), end="")
    for run in runs:
        print(f"feel {'on' if run.feel else 'off'}: {run.summary()}")
    return 0


def _cooperative(args: argparse.Namespace) -> int:
    import time

    from fg_nodes.bag import BagError
    from fg_nodes.cooperative import cooperative_markdown, plot_cooperative, run_cooperative

    out = Path(args.out or _bags() / time.strftime("cooperative_%Y%m%dT%H%M%SZ", time.gmtime()))
    runs = []
    for mode in args.ddc:
        bag = out / f"cooperative_ddc_{mode}"
        print(
            f"inserting the truss segment, DDC {mode} ({args.max_time:g} s simulated) ...",
            file=sys.stderr,
            flush=True,
        )
        try:
            runs.append(run_cooperative(mode == "on", bag, max_time=args.max_time))
        except (OSError, ValueError, BagError) as exc:
            print(f"fg experiment cooperative: {exc}", file=sys.stderr)
            return 2
        print(f"wrote {bag}")
    (out / "cooperative.md").write_text(cooperative_markdown(runs))
    fig = plot_cooperative(runs, out / "cooperative.png")
    if fig is not None:
        print(f"wrote {fig}")
    print(cooperative_markdown(runs), end="")
    for run in runs:
        print(f"DDC {'on' if run.ddc else 'off'}:")
        for line in run.summary():
            print(line)
    return 0


def _bags() -> Path:
    from fg_nodes.paths import bags_dir

    return bags_dir()


def _ddc(args: argparse.Namespace) -> int:
    import time

    from fg_nodes.bag import BagError
    from fg_nodes.ddc import PITCH_DEG, plot_traces, run_ddc, table_markdown
    from fg_nodes.paths import bags_dir

    out = args.out or bags_dir() / time.strftime("ddc_%Y%m%dT%H%M%SZ", time.gmtime())
    pitch = PITCH_DEG if args.pitch is None else args.pitch
    rows = []
    for f in args.freq:
        for mode in args.ddc:
            bag = Path(out) / f"ddc_{mode}_{f:g}Hz"
            print(f"running {f:g} Hz, DDC {mode} ...", file=sys.stderr, flush=True)
            try:
                row = run_ddc(f, mode == "on", bag, pitch_deg=pitch)
            except (OSError, ValueError, BagError) as exc:
                print(f"fg experiment ddc: {exc}", file=sys.stderr)
                return 2
            rows.append(row)
            print(f"wrote {row.bag}")
    (Path(out) / "ddc_table2.md").write_text(table_markdown(rows))
    fig = plot_traces(rows, Path(out) / "ddc_traces.png")
    if fig is not None:
        print(f"wrote {fig}")
    print(table_markdown(rows), end="")
    for row in rows:
        print(f"{row.frequency:g} Hz, DDC {'on' if row.ddc else 'off'}: {row.summary()}")
    return 0


def _push(args: argparse.Namespace) -> int:
    import time

    from fg_nodes.bag import BagError
    from fg_nodes.paths import bags_dir
    from fg_nodes.push import push_markdown, run_push

    out = args.out
    if out is None:
        out = bags_dir() / time.strftime("push_%Y%m%dT%H%M%SZ", time.gmtime())
    rows = []
    for rate in args.rate:
        try:  # the rig refuses a bad rate (RigError, a ValueError) before it runs
            rows += run_push(args.laws, rate=rate, out_dir=out)
        except (OSError, ValueError, BagError) as exc:
            print(f"fg experiment push: {exc}", file=sys.stderr)
            return 2
    print(push_markdown(rows), end="")
    for row in rows:
        print(f"wrote {row.bag}")
    return 0


def _table2(args: argparse.Namespace) -> int:
    import time

    from fg_nodes.paths import bags_dir
    from fg_nodes.table2 import (
        Table2Error,
        Table2Row,
        run_table2,
        table2_markdown,
        write_table2,
    )

    out = args.out
    if out is None:
        out = bags_dir() / time.strftime("table2_%Y%m%dT%H%M%SZ", time.gmtime())
    total = len(set(args.n)) * len(args.controllers)
    finished: list[Table2Row] = []

    def on_row(row: Table2Row) -> None:
        finished.append(row)
        write_table2(finished, out)  # the table so far survives an interrupted run
        force = "—" if row.final_force is None else f"{row.final_force:.2f} N"
        print(
            f"[{len(finished)}/{total}] {row.controller} n={row.n}: {row.outcome},"
            f" final |f| {force}"
        )
        sys.stdout.flush()

    try:
        rows = run_table2(
            out,
            ns=args.n,
            controllers=args.controllers,
            seed=args.seed,
            max_time_s=args.max_time,
            on_row=on_row,
            jobs=max(1, args.jobs),
        )
    except (Table2Error, ValueError, FileNotFoundError) as exc:
        print(f"fg experiment: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("fg experiment: interrupted; the finished runs' bags are kept", file=sys.stderr)
        return 130
    print(table2_markdown(rows), end="")
    for path in write_table2(rows, out):
        print(f"wrote {path}")
    return 0


def main(argv: list[str]) -> int:
    """Run ``fg experiment``; returns 0 when the alignment converged (table2: when it ran)."""
    args = _parser().parse_args(argv)
    if args.name == "table2":
        os.environ["FG_BACKEND"] = "inproc"  # its runs are in-process, on inproc
        return _table2(args)
    if args.name == "push":
        return _push(args)
    if args.name == "ddc":
        return _ddc(args)
    if args.name == "reach":
        return _reach(args)
    if args.name == "contact":
        return _contact(args)
    if args.name == "insert":
        return _insert(args)
    if args.name == "cooperative":
        return _cooperative(args)
    if args.name == "peg":
        return _peg(args)
    if args.realtime:
        if not (math.isfinite(args.rtf) and 1e-3 <= args.rtf <= 1e3):
            print(f"fg experiment: --rtf must be in [0.001, 1000], got {args.rtf}", file=sys.stderr)
            return 2
        args.processes = True  # a wall-clock run is a run of processes
    allowed = ("dds", "rclpy") if args.processes else ("inproc", "rclpy")
    env = os.environ.get("FG_BACKEND", "").strip().lower()
    backend = args.backend or (env if env in allowed else allowed[0])
    if backend not in allowed:
        how = "with --processes" if args.processes else "in one process"
        print(
            f"fg experiment: {how} the backend is {' or '.join(allowed)}, not {backend}",
            file=sys.stderr,
        )
        return 2
    os.environ["FG_BACKEND"] = backend  # this process's messages follow its backend
    from fg_nodes.experiment import ExperimentError, ProgressBar, run_alignment

    bar = None if args.quiet else ProgressBar(args.max_time)

    def progress(t: float, status: object) -> None:
        if bar is not None:
            state = getattr(status, "state", "") if status is not None else ""
            bar.update(t, f"t={t:6.2f} s {state}")

    from fg_nodes.runtime.processes import sigterm_as_interrupt

    try:
        with sigterm_as_interrupt():
            result = run_alignment(
                args.controller,
                n=args.n,
                seed=args.seed,
                bag_path=args.bag,
                max_time_s=args.max_time,
                progress=progress,
                processes=args.processes,
                backend=backend,
                overrides=realtime_overrides(args.rtf) if args.realtime else None,
            )
        if bar is not None:
            bar.finish(f"t={result.sim_time_s:6.2f} s: ended")
    except (ValueError, FileNotFoundError, ExperimentError) as exc:
        print(f"fg experiment: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("fg experiment: interrupted; the bag keeps what was recorded", file=sys.stderr)
        return 130
    finally:
        if bar is not None:
            bar.close()
    print(f"bag: {result.bag_path}")
    print(f"simulated {result.sim_time_s:.3f} s in {result.wall_time_s:.1f} s wall")
    m = _summary(result.bag_path, plots=not args.no_plots)
    if args.realtime:
        for board, text in wall_timing_from_bag(result.bag_path).items():
            print(f"{board + ':':<19}{text}")
    return 0 if m.outcome == "converged" else 1


#: the boards that tick on wall-clock timers in a --realtime run
REALTIME_BOARDS = ("plant", "jr3_board", "sequencer", "servo_board")


def realtime_overrides(rtf: float) -> dict[str, dict[str, Any]]:
    """The parameters that put the ticking boards on wall-clock timers at ``rtf``."""
    return {b: {"timing": "wallclock", "real_time_factor": float(rtf)} for b in REALTIME_BOARDS}


def wall_timing_from_bag(bag: Path) -> dict[str, str]:
    """Each board's last tick-timing report on ``/diagnostics`` in ``bag``: board -> text."""
    import fg_msgs_py
    from fg_nodes.bag import BagReader
    from fg_nodes.boards._common import TIMING_STATUS

    out: dict[str, str] = {}
    for _topic, type_name, _t, data in BagReader(bag).messages(["/diagnostics"]):
        for st in fg_msgs_py.deserialize(data, type_name).status:
            if st.name.endswith(f": {TIMING_STATUS}"):
                out[st.name.removesuffix(f": {TIMING_STATUS}")] = str(st.message)
    return out


def _summary(bag: Path, plots: bool) -> RunMetrics:
    """Print the run's metrics (from the bag only); write summary and figures beside the bag."""
    from fg_nodes.analysis import compute_metrics, load_run

    if plots:
        from fg_nodes.analysis.report import write_report

        report = write_report(bag)
        m = report.metrics
        files = report.files
    else:
        m = compute_metrics(load_run(bag))
        files = ()

    def f(v: float | None, unit: str) -> str:
        return "—" if v is None else f"{v:.3f} {unit}"

    print(
        f"outcome:           {m.outcome}" + (f" ({m.outcome_reason})" if m.outcome_reason else "")
    )
    print(f"first contact:     {f(m.first_contact_s, 's')}")
    converged = m.outcome_s if m.outcome == "converged" else None
    print(
        f"converged at:      {f(converged, 's')}"
        + ("" if converged is not None else " (not converged)")
    )
    print(f"forces settled at: {f(m.settled_s, 's')}")
    print(f"final f_x, f_y:    {f(m.final_fx, 'N')}, {f(m.final_fy, 'N')}")
    print(f"final m_z:         {f(m.final_mz, 'N·m')}")
    print(f"peak force:        {f(m.peak_force, 'N')}")
    print(
        f"chattering:        {'yes' if m.chattering else 'no'} ({m.contact_losses} contact"
        f" losses, {m.contact_losses_at_end} in the second before the outcome)"
    )
    for path in files:
        print(f"wrote {path}")
    return m
