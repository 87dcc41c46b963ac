"""``fg bag``: inspect and repair rosbag2 MCAP bags.

- ``fg bag info <bag>`` prints what ``ros2 bag info`` prints (files, size,
  storage, distro, duration, start, end, counts and per-topic lines);
  times are shown in UTC.  ``--recover`` reads a truncated bag as far as it goes.
- ``fg bag reindex <bag>`` rebuilds a bag whose recorder was killed.
- ``fg bag play <bag> [--rate R] [--topics T ...] [--backend B]`` republishes a bag's
  messages on their topics in log-time order, publishing ``/clock`` from the
  bag's time (``--rate 0``: as fast as possible).
- ``fg bag compare <bag> <reference> [--absent T ...]`` says whether a bag holds the
  reference's messages byte for byte at the same log times (another backend's run).
- ``fg bag report <bag> [<bag> ...] [--out DIR] [--family F]`` reports on a run as its
  family (``fg_nodes.analysis.family``: the bag's metadata names it, or its topics do):
  an alignment run's metrics with ``summary.md``, ``summary.csv`` and PNG figures, and
  for the rigs' and the mobile robot's runs what each shows (default ``<bag>_report``
  beside the bag). Several bags are alignment runs compared in one table (one
  column/line per run, figures in ``./report/<bag name>/``).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from fg_nodes.analysis.family import FAMILIES
from fg_nodes.bag import BagError, BagInfo, BagReader, reindex


def format_size(n_bytes: int) -> str:
    """Return a byte count as ``ros2 bag info`` shows it (``42.4 KiB``)."""
    value = float(n_bytes)
    for unit in ("B", "KiB", "MiB", "GiB", "TiB"):
        if value < 1024.0 or unit == "TiB":
            return f"{n_bytes} B" if unit == "B" else f"{value:.1f} {unit}"
        value /= 1024.0
    raise AssertionError("unreachable")  # pragma: no cover


def format_duration(ns: int) -> str:
    """Return a duration in ns as seconds with nine decimals (``1.980683638s``)."""
    return f"{ns // 1_000_000_000}.{ns % 1_000_000_000:09d}s"


def format_time(ns: int) -> str:
    """Return a time in ns since the epoch as ``Dec 14 2026 23:21:39.475830260 (sec.nsec)`` UTC."""
    sec, nsec = divmod(ns, 1_000_000_000)
    stamp = time.strftime("%b %e %Y %H:%M:%S", time.gmtime(sec))
    return f"{stamp}.{nsec:09d} ({sec}.{nsec:09d})"


def format_info(info: BagInfo) -> str:
    """Return the ``fg bag info`` text for ``info``."""
    pad = " " * 19
    names = [f.path.name for f in info.files]
    lines = [""]
    lines.append("Files:             " + names[0])
    lines += [pad + n for n in names[1:]]
    lines.append("Bag size:          " + format_size(info.size_bytes))
    lines.append("Storage id:        " + info.storage_identifier)
    lines.append("ROS Distro:        " + (info.ros_distro or "unknown"))
    lines.append("Duration:          " + format_duration(info.duration_ns))
    if info.message_count:
        lines.append("Start:             " + format_time(info.start_ns))
        lines.append("End:               " + format_time(info.end_ns))
    lines.append(f"Messages:          {info.message_count}")
    topic_lines = [
        f"Topic: {t.name} | Type: {t.type} | Count: {t.message_count} | "
        f"Serialization Format: {t.serialization_format}"
        for t in info.topics
    ]
    if topic_lines:
        lines.append("Topic information: " + topic_lines[0])
        lines += [pad + t for t in topic_lines[1:]]
    else:
        lines.append("Topic information: ")
    lines.append("Service:           0")
    lines.append("Service information: ")
    if info.recovered:
        lines.append("")
        lines.append("Recovered from a truncated bag (run 'fg bag reindex' to repair it):")
        lines += ["  " + p for p in info.problems]
    return "\n".join(lines)


def _cmd_info(args: argparse.Namespace) -> int:
    reader = BagReader(args.bag, recover=args.recover)
    info = reader.info()
    if args.topic_name:
        print("\n".join(t.name for t in info.topics))
    else:
        print(format_info(info))
    return 0


def _cmd_reindex(args: argparse.Namespace) -> int:
    result = reindex(args.bag)
    md = result.metadata
    print(
        f"reindexed {args.bag}: {md.message_count} messages on {len(md.topics)} topics "
        f"in {len(md.files)} file(s)"
    )
    for f in result.rebuilt_files:
        print(f"  rebuilt {f.name}")
    for p in result.problems:
        print(f"  stopped at: {p}")
    if result.dropped_bytes:
        print(f"  dropped {result.dropped_bytes} unreadable bytes at the end")
    return 0


def _cmd_play(args: argparse.Namespace) -> int:
    from fg_nodes import runtime
    from fg_nodes.analysis.play import BagPlayer
    from fg_nodes.cli._graph import default_backend

    # other processes (fg topic echo, a recorder, a ROS peer) must be able to hear it
    runtime.init(args=[], backend=args.backend or default_backend())
    player = None
    try:
        player = BagPlayer(
            args.bag, rate=args.rate, topics=args.topics or None, clock=not args.no_clock
        )
        executor = runtime.SingleThreadedExecutor()
        executor.add_node(player)
        executor.spin_until(lambda: player is not None and player.done)
        print(f"played {player.published} messages from {args.bag}")
    except KeyboardInterrupt:
        pass
    finally:
        if player is not None:
            player.destroy_node()
        if runtime.ok():
            runtime.shutdown()
    return 0


def _cmd_compare(args: argparse.Namespace) -> int:
    from fg_nodes.analysis.compare import compare_runs

    differences = compare_runs(args.bag, args.reference, absent=args.absent or ())
    if differences:
        for line in differences:
            print(line)
        return 1
    print(f"{args.bag} records what {args.reference} records")
    return 0


def _cmd_report(args: argparse.Namespace) -> int:
    from fg_nodes.analysis.metrics import MetricSettings
    from fg_nodes.analysis.report import write_comparison

    settings = MetricSettings(
        contact_threshold=args.contact_threshold, final_window=args.final_window
    )
    if len(args.bags) == 1:
        from fg_nodes.analysis.family import family_report

        fam = family_report(
            args.bags[0], args.out, family=args.family, settings=settings, recover=args.recover
        )
        print(fam.markdown)
        for f in fam.files:
            print(f"wrote {f}")
        return 0
    if args.family not in (None, "alignment"):
        print("fg bag report: several bags are compared as alignment runs only", file=sys.stderr)
        return 2
    out = args.out if args.out is not None else Path("report")
    rep = write_comparison(args.bags, out, settings=settings, recover=args.recover)
    print(rep.markdown)
    for f in rep.files:
        print(f"wrote {f}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """Return the argparse parser of ``fg bag``."""
    parser = argparse.ArgumentParser(
        prog="fg bag", description="Inspect and repair rosbag2 MCAP bags."
    )
    sub = parser.add_subparsers(dest="command", metavar="{info,reindex,play,report}")
    info = sub.add_parser(
        "info",
        help="print a bag's files, size, duration, start, end and per-topic counts",
        description="Print information about a bag, like 'ros2 bag info' (times in UTC).",
    )
    info.add_argument("bag", help="bag directory (holding metadata.yaml)")
    info.add_argument("-t", "--topic-name", action="store_true", help="print only the topic names")
    info.add_argument(
        "--recover",
        action="store_true",
        help="read a truncated bag (recorder killed) up to its first broken record",
    )
    info.set_defaults(func=_cmd_info)
    rx = sub.add_parser(
        "reindex",
        help="rebuild metadata.yaml and a complete .mcap after a crash",
        description=(
            "Rebuild a bag whose recorder was killed: read each .mcap up to its first "
            "broken record, rewrite it with summary and footer, write metadata.yaml."
        ),
    )
    rx.add_argument("bag", help="bag directory")
    rx.set_defaults(func=_cmd_reindex)
    play = sub.add_parser(
        "play",
        help="republish a bag's messages on their topics, with /clock from the bag's time",
        description=(
            "Republish a bag's messages in log-time order; /clock follows the bag's time."
        ),
    )
    play.add_argument("bag", help="bag directory")
    play.add_argument(
        "--rate",
        type=float,
        default=1.0,
        help="log-time seconds per wall second (default 1; 0 = as fast as possible)",
    )
    play.add_argument("--topics", nargs="+", metavar="TOPIC", help="only these topics")
    play.add_argument(
        "--backend",
        default=None,
        help=(
            "runtime backend (default: $FG_BACKEND, else rclpy in a sourced ROS 2"
            " environment, else dds: what other processes hear)"
        ),
    )
    play.add_argument("--no-clock", action="store_true", help="do not publish /clock")
    play.set_defaults(func=_cmd_play)
    cmp_ = sub.add_parser(
        "compare",
        help="does a bag hold the messages of a reference bag (byte for byte, same log times)?",
        description=(
            "Compare two recordings of one run topic by topic: a run on another backend,"
            " machine or version against a reference. /robot_description is compared by"
            " bytes, /diagnostics without the host's wall-clock statuses. Exit 1 on a"
            " difference."
        ),
    )
    cmp_.add_argument("bag", help="bag directory")
    cmp_.add_argument("reference", help="the reference bag directory")
    cmp_.add_argument(
        "--absent", nargs="+", metavar="TOPIC", help="topics of the reference the bag may lack"
    )
    cmp_.set_defaults(func=_cmd_compare)
    rep = sub.add_parser(
        "report",
        help="print a run's metrics and write summary.md, summary.csv and PNG figures",
        description=(
            "Analyse a run's bag: first contact, convergence, final and peak forces, "
            "outcome, chatter; write a Markdown/CSV summary and thesis-style figures."
        ),
    )
    rep.add_argument("bags", nargs="+", metavar="bag", help="bag directory (several: compared)")
    rep.add_argument(
        "--out",
        type=Path,
        default=None,
        help="output directory (default <bag>_report beside the bag; ./report for several bags)",
    )
    rep.add_argument("--recover", action="store_true", help="read a truncated bag")
    rep.add_argument(
        "--family",
        choices=FAMILIES,
        default=None,
        help="report as this family (default: the bag's metadata or topics say)",
    )
    rep.add_argument(
        "--contact-threshold", type=float, default=0.5, help="contact force threshold [N]"
    )
    rep.add_argument(
        "--final-window", type=float, default=0.2, help="window of the final forces [s]"
    )
    rep.set_defaults(func=_cmd_report)
    return parser


def main(argv: Sequence[str]) -> int:
    """Run ``fg bag``; return the exit status (0 ok, 1 bag error, 2 usage error)."""
    parser = build_parser()
    try:
        args = parser.parse_args(list(argv))
    except SystemExit as exc:  # --help or a usage error
        return int(exc.code) if isinstance(exc.code, int) else 2
    if args.command is None:
        parser.print_help(sys.stderr)
        return 2
    from fg_nodes.analysis.series import AnalysisError

    try:
        status: int = args.func(args)
    except (BagError, AnalysisError) as exc:
        print(f"fg bag {args.command}: error: {exc}", file=sys.stderr)
        return 1
    return status
