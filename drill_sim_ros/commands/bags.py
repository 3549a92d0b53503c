"""``drill-sim record | play | report | recover``: bag jobs.

::

    drill-sim record DIR [--topics T ...] [--all] [--duration S] [--overwrite] [--compress]
                         [--log-time {header,receive}] [--use-sim-time]
    drill-sim play DIR [--rate R] [--loop] [--clock [HZ]] [--topics T ...] [--start-offset S]
                       [--delay S] [--wait-for-subscribers S]
    drill-sim report DIR [-o OUT] [--case FILE] [--settle S]
    drill-sim recover DIR [-o OUT] [--no-backup]

Exit codes: 0 ok (also record / play stopped by Ctrl-C or SIGTERM: the bag is closed); 2 bad
input (not a bag, damaged storage — with the ``recover`` hint —, unknown message types, an
existing output), printed as one ``drill-sim: error: ...`` line, never a traceback.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from drill_sim_ros.commands.common import EXIT_OK
from drill_sim_ros.commands.common import nonnegative_float as _nonnegative
from drill_sim_ros.commands.common import positive_float as _positive
from drill_sim_ros.core.errors import BagError, DrillSimError

__all__ = ["register"]


def register(subparsers: Any) -> None:
    """Add the ``record``, ``play``, ``report`` and ``recover`` subcommands."""
    rec = subparsers.add_parser(
        "record",
        help="record ROS 2 topics to an MCAP bag (like ros2 bag record)",
        description="Subscribe to the simulator node's topics (/drill/..., /diagnostics, "
        "/clock), or the chosen ones, and write the serialised messages to a rosbag2 (MCAP) "
        "bag until Ctrl-C, SIGTERM or --duration. Log time = header stamp when the message "
        "has one, else receive time.",
    )
    rec.add_argument("dir", metavar="DIR", help="bag directory to create")
    rec.add_argument("--topics", nargs="+", metavar="T", help="record exactly these topics")
    rec.add_argument(
        "--all",
        action="store_true",
        help="record every topic but /rosout and /parameter_events",
    )
    rec.add_argument("--duration", type=_positive, metavar="S", help="stop after S s (wall)")
    rec.add_argument("--overwrite", action="store_true", help="replace an existing bag at DIR")
    rec.add_argument("--compress", action="store_true", help="zstd-compress the MCAP chunks")
    rec.add_argument(
        "--log-time",
        choices=("header", "receive"),
        default="header",
        help="log time of each message: its header stamp where it has one (default) or the "
        "receive time",
    )
    rec.add_argument(
        "--use-sim-time",
        action="store_true",
        help="receive times from /clock instead of the wall clock",
    )
    rec.set_defaults(func=_cmd_record)

    play = subparsers.add_parser(
        "play",
        help="publish a bag's messages on their topics with their recorded timing",
        description="Replay a rosbag2 bag (any bag of message types rclpy can import): the "
        "recorded bytes on their topics, with the recorded QoS and timing scaled by --rate.",
    )
    play.add_argument("dir", metavar="DIR", help="bag directory")
    play.add_argument("--rate", type=_positive, default=1.0, metavar="R", help="speed factor")
    play.add_argument("--loop", action="store_true", help="start again at the end")
    play.add_argument(
        "--clock",
        type=_positive,
        nargs="?",
        const=100.0,
        default=None,
        metavar="HZ",
        help="publish /clock with the bag time (HZ, default 100); the bag's own /clock is "
        "then not replayed",
    )
    play.add_argument("--topics", nargs="+", metavar="T", help="play only these topics")
    play.add_argument(
        "--start-offset",
        type=_nonnegative,
        default=0.0,
        metavar="S",
        help="skip the first S s of bag time",
    )
    play.add_argument(
        "--delay",
        type=_nonnegative,
        default=0.0,
        metavar="S",
        help="wait S s after creating the publishers (discovery)",
    )
    play.add_argument(
        "--wait-for-subscribers",
        type=_nonnegative,
        default=0.0,
        metavar="S",
        help="wait up to S s until every topic has a subscriber",
    )
    play.add_argument(
        "--discovery",
        type=_nonnegative,
        default=None,
        metavar="S",
        help="before the first message, wait until the count of matched subscribers has not "
        "changed for S s (2 S while some topics have more subscribers than others), so "
        "subscribers already running get everything (default 3; 4.5 to 10 s in all, one "
        "DDS announcement period and more; 0: start at once)",
    )
    play.set_defaults(func=_cmd_play)

    rep = subparsers.add_parser(
        "report",
        help="paper-style PNG figures and an indicator summary of a bag",
        description="Read a bag (node, headless run or play recording) and write PNG figures "
        "in the style of the paper's Figs 6-11 plus summary.md and summary.json.",
    )
    rep.add_argument("dir", metavar="DIR", help="bag directory")
    rep.add_argument(
        "-o",
        "--output",
        metavar="OUT",
        default=None,
        help="output directory (default: DIR_report next to the bag; never inside it)",
    )
    rep.add_argument(
        "--case",
        metavar="NAME|FILE",
        default=None,
        help="case the bag was run with (a shipped case or a file), for the hole clearance "
        "circles (default: field, when its telemetry points match the bag)",
    )
    rep.add_argument(
        "--settle",
        type=_nonnegative,
        default=None,
        metavar="S",
        help="start of the indicator window in bag time (s); default min(case "
        "statistics_start_s, half the bag)",
    )
    rep.add_argument(
        "--namespace",
        metavar="NS",
        default=None,
        help="the rig to report on in a bag of several namespaced rigs (/rig1: its topics "
        "are /rig1/drill/...); default the bag's only one",
    )
    rep.set_defaults(func=_cmd_report)

    rcv = subparsers.add_parser(
        "recover",
        help="rebuild a readable bag from one whose writer was killed",
        description="Read what is on disk of a bag without metadata.yaml or whose MCAP has no "
        "footer (a writer killed before closing), and write a complete bag: MCAP with "
        "summary and metadata.yaml. A complete bag is left untouched.",
    )
    rcv.add_argument("dir", metavar="DIR", help="damaged bag directory")
    rcv.add_argument(
        "-o",
        "--output",
        metavar="OUT",
        default=None,
        help="write the recovered bag to a new directory OUT (the source is not touched); "
        "default: in place, the damaged files kept as *.orig",
    )
    rcv.add_argument(
        "--no-backup",
        action="store_true",
        help="in place: delete the damaged files instead of keeping them as *.orig",
    )
    rcv.set_defaults(func=_cmd_recover)


def _guard(what: str, path: str, exc: Exception) -> BagError:
    """An unexpected failure on a user's file, as a BagError (no traceback for bad input)."""
    return BagError(f"{what} {path}: {type(exc).__name__}: {exc}")


def _cmd_record(args: argparse.Namespace) -> int:
    from drill_sim_ros.ros.recorder import record

    record(
        args.dir,
        topics=args.topics,
        all_topics=args.all,
        duration_s=args.duration,
        overwrite=args.overwrite,
        compression=args.compress,
        log_time=args.log_time,
        use_sim_time=args.use_sim_time,
    )
    return EXIT_OK


def _cmd_play(args: argparse.Namespace) -> int:
    from drill_sim_ros.ros.player import DISCOVERY_SETTLE_S, play

    try:
        play(
            args.dir,
            rate=args.rate,
            loop=args.loop,
            clock_hz=0.0 if args.clock is None else args.clock,
            topics=args.topics,
            start_offset_s=args.start_offset,
            delay_s=args.delay,
            wait_for_subscribers_s=args.wait_for_subscribers,
            discovery_s=DISCOVERY_SETTLE_S if args.discovery is None else args.discovery,
        )
    except DrillSimError:
        raise
    except Exception as exc:
        raise _guard("cannot play bag", args.dir, exc) from exc
    return EXIT_OK


def _cmd_report(args: argparse.Namespace) -> int:
    from drill_sim_ros.analysis.bag_report import default_output, write_report

    out = Path(args.output) if args.output is not None else default_output(Path(args.dir))
    try:
        result = write_report(
            args.dir, out, case_path=args.case, settle_s=args.settle, namespace=args.namespace
        )
    except DrillSimError:
        raise
    except Exception as exc:
        raise _guard("cannot report on bag", args.dir, exc) from exc
    for figure in result.figures:
        print(figure)
    print(result.summary_md)
    print(result.summary_json)
    return EXIT_OK


def _cmd_recover(args: argparse.Namespace) -> int:
    from drill_sim_ros.bag.recover import recover

    try:
        result = recover(args.dir, output=args.output, backup=not args.no_backup)
    except DrillSimError:
        raise
    except Exception as exc:
        raise _guard("cannot recover bag", args.dir, exc) from exc
    print(result.describe())
    return EXIT_OK
