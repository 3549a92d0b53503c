"""``drill-sim studies``: the paper's parameter studies, run and drawn in one command.

::

    drill-sim studies [--out docs/studies] [--sweep-dir sweeps/paper_studies] [--workers N]
                      [--scheduler tcp://HOST:PORT] [--duration S] [--skip-run] [--no-progress]

Runs the shipped paper-studies sweep (``drill_sim_ros/sweeps/paper_studies.yaml``: RPM
30/60/90/120 at 40 kN, WOB 10/20/40/60 kN at 60 rpm, rock ×0.5/×1/×2, build 3/4/6°/30 m, two
points again at dt/2) on the local cores (or on a Dask cluster with ``--scheduler``) into
``--sweep-dir`` (bags and per-point results; resumable: points with a current result are
skipped), then writes the paper-style figures (Figs 6–11, rock strength,
build rate) and ``results.csv`` / ``results.md`` into ``--out``
(:func:`drill_sim_ros.app.studies.write_studies`). ``--skip-run`` only redraws from the results
already in ``--sweep-dir``.

Exit codes: 0 all points ok; 2 invalid input or nothing to draw; 3 some points failed (the
figures are drawn from the others); 1 a worker died; 130 Ctrl-C (finished points kept).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path
from typing import Any

from drill_sim_ros.commands.common import (
    EXIT_OK,
    EXIT_POINTS_FAILED,
    EXIT_USAGE,
    add_set_argument,
    run_sweep_reporting,
)
from drill_sim_ros.commands.common import error as _err
from drill_sim_ros.commands.common import positive_float as _positive
from drill_sim_ros.commands.common import positive_int as _positive_int
from drill_sim_ros.core.errors import DrillSimError

__all__ = ["DEFAULT_OUT", "DEFAULT_SWEEP_DIR", "register"]

DEFAULT_OUT = "docs/studies"
"""Figures and tables (small, committed)."""

DEFAULT_SWEEP_DIR = "sweeps/paper_studies"
"""The sweep's working directory with the bags (git-ignored)."""

RUN_RECORD = "studies_run.json"
"""In the sweep directory: how the last ``drill-sim studies`` run ran (points, wall time,
workers), quoted by a later ``--skip-run`` redraw."""


def register(subparsers: Any) -> None:
    """Add the ``studies`` subcommand."""
    p = subparsers.add_parser(
        "studies",
        help="run the paper's parameter studies and write paper-style figures and tables",
        description="Run the paper-studies sweep (RPM, WOB, rock strength, build rate; cases "
        "in parallel on the local cores, resumable) and write figures in the style of the "
        "paper's Figs 6-11 plus rock-strength and build-rate figures, results.csv and "
        "results.md. See docs/paper_comparison.md.",
    )
    p.add_argument(
        "--out",
        "-o",
        default=DEFAULT_OUT,
        help=f"figures and tables directory (default {DEFAULT_OUT})",
    )
    p.add_argument(
        "--sweep-dir",
        default=DEFAULT_SWEEP_DIR,
        help="the sweep's working directory with the per-point bags and results "
        f"(default {DEFAULT_SWEEP_DIR}; keep it out of git)",
    )
    p.add_argument(
        "--workers", "-j", type=_positive_int, help="local worker processes (default: CPU cores)"
    )
    p.add_argument(
        "--comparison",
        metavar="PATH",
        help="where to write the claim-by-claim comparison with the paper (default "
        "paper_comparison.md beside the --out directory: docs/paper_comparison.md)",
    )
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run the points on this Dask scheduler (tcp://host:port) instead of local "
        "processes; the workers must see --sweep-dir (same machine or a shared filesystem) "
        "and have drill_sim_ros installed ('drill_sim_ros[sweep]')",
    )
    p.add_argument(
        "--duration",
        type=_positive,
        metavar="S",
        help="simulated time per point (s; default the sweep's 130 s); statistics "
        "from half of it when the sweep's 10 s would not fit",
    )
    p.add_argument(
        "--case",
        metavar="NAME|FILE",
        help="the case the studies vary: a shipped case (field, paper) or a case file "
        "(default: the sweep's, field); use its own --sweep-dir and --out",
    )
    add_set_argument(p, "one key of the case every point starts from (own --sweep-dir, --out)")
    p.add_argument(
        "--skip-run",
        action="store_true",
        help="run nothing: draw from the results already in --sweep-dir",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress output")
    p.set_defaults(func=_cmd_studies)


def _cmd_studies(args: argparse.Namespace) -> int:
    from drill_sim_ros.analysis.plotting import require_plotting
    from drill_sim_ros.analysis.sweep_report import write_report
    from drill_sim_ros.app.studies import write_studies
    from drill_sim_ros.sweep.runner import make_tasks, read_result
    from drill_sim_ros.sweep.spec import load_spec, paper_studies_path

    sweep_dir = Path(args.sweep_dir)
    out = Path(args.out)
    if sweep_dir.resolve() == out.resolve():
        _err("--out and --sweep-dir must differ (the bags stay out of the figures directory)")
        return EXIT_USAGE
    try:  # before the sweep: the figures are what this command is for
        require_plotting("drill-sim studies draws its figures with it")
    except DrillSimError as exc:
        _err(str(exc))
        return EXIT_USAGE
    try:
        from drill_sim_ros.core.case import parse_overrides

        extra = parse_overrides(args.sets, "<command line>", "--set")
        spec = load_spec(paper_studies_path(), base_case=args.case, base_overrides=extra)
        if args.duration is not None:
            changes: dict[str, Any] = {"duration_s": float(args.duration)}
            settle = spec.run.settle_s
            if settle is not None and settle >= float(args.duration):
                changes["settle_s"] = 0.5 * float(args.duration)
                print(
                    f"drill-sim: note: statistics from {changes['settle_s']:g} s "
                    f"(the sweep's {settle:g} s is past --duration)",
                    file=sys.stderr,
                )
            spec = spec.with_run(**changes)
    except DrillSimError as exc:
        _err(str(exc))
        return EXIT_USAGE

    code = EXIT_OK
    comparison = Path(args.comparison) if args.comparison else out.parent / "paper_comparison.md"
    made_by = f"Redrawn (`--skip-run`) from the sweep results in `{sweep_dir.as_posix()}`"
    record = sweep_dir / RUN_RECORD
    if args.skip_run:
        try:  # the last run's own statement of how it ran (written below)
            ran = json.loads(record.read_text(encoding="utf-8"))["ran"]
            made_by += f"; that sweep's run: {ran}."
        except (OSError, ValueError, KeyError, TypeError):
            made_by += "."
        fp = spec.fingerprint()
        results = []
        for task in make_tasks(spec, sweep_dir.resolve()):
            doc = read_result(sweep_dir / "points" / task.point_id / "result.json", fp)
            if doc is not None:
                results.append(doc)
        if len(results) < len(spec.points):
            print(
                f"drill-sim: note: {len(spec.points) - len(results)} of {len(spec.points)} "
                f"points have no current result in {sweep_dir} (run without --skip-run)",
                file=sys.stderr,
            )
    else:
        if not args.no_progress:
            where = (
                f"the Dask cluster at {args.scheduler}"
                if args.scheduler
                else f"{args.workers or 'all'} local workers"
            )
            print(
                f"studies: sweep {spec.name!r}, {len(spec.points)} points x "
                f"{spec.run.duration_s:g} s on {where} -> {sweep_dir}",
                file=sys.stderr,
            )
        outcome = run_sweep_reporting(
            spec,
            sweep_dir,
            workers=args.workers,
            scheduler=args.scheduler,
            progress=not args.no_progress,
            report=write_report,
        )
        if isinstance(outcome, int):
            return outcome
        results = outcome.results
        where = (
            f"the Dask cluster at {args.scheduler}"
            if args.scheduler
            else f"{min(args.workers or os.cpu_count() or 1, max(1, len(outcome.ran)))} local "
            f"worker processes on a {os.cpu_count()}-core machine"
        )
        ran_text = (
            f"{len(outcome.ran)} points run ({len(outcome.skipped)} kept from an earlier run) "
            f"in {outcome.wall_s:.0f} s on {where}"
        )
        made_by = f"This run: {ran_text}, then drawn."
        try:
            record.write_text(json.dumps({"ran": ran_text}) + "\n", encoding="utf-8")
        except OSError as exc:
            print(f"drill-sim: note: cannot write {record}: {exc}", file=sys.stderr)
        print(
            f"studies: {len(outcome.ran)} points run, {len(outcome.skipped)} kept, "
            f"{len(outcome.failed)} failed, in {outcome.wall_s:.1f} s"
            + (f" on {args.scheduler}" if args.scheduler else "")
        )
        for r in results:
            if r["status"] != "ok":
                print(f"  failed: {r['name']} ({r['point_id']}): {r['reason']}")
        if outcome.failed:
            code = EXIT_POINTS_FAILED
    if not any(r.get("status") == "ok" for r in results):
        _err(f"no finished point in {sweep_dir} to draw from")
        return EXIT_USAGE
    res = write_studies(spec, sweep_dir, results, out, comparison=comparison, made_by=made_by)
    print(
        f"studies: {len(res.figures)} figures and {', '.join(p.name for p in res.tables)} in {out}"
    )
    for study, names in res.studies.items():
        print(f"  {study}: {', '.join(names)}")
    return code
