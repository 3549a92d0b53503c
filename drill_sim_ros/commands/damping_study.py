"""``drill-sim damping-study``: the damping weighed, run and tabulated in one command.

::

    drill-sim damping-study [--out docs/damping_sensitivity.md] [--sweep-dir sweeps/damping]
                            [--workers N] [--scheduler tcp://HOST:PORT] [--duration S]
                            [--members N] [--skip-run] [--no-progress]

Runs the field case with each unstated dissipation varied alone and the paper case
(:mod:`drill_sim_ros.app.damping_study`) at 120 rpm / 40 kN and 60 rpm / 60 kN, as ensembles,
on the local cores or a Dask cluster (resumable: finished points are kept), and writes the
table. Exit codes as ``drill-sim studies``.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Any

from drill_sim_ros.commands.common import (
    EXIT_OK,
    EXIT_POINTS_FAILED,
    EXIT_USAGE,
    run_sweep_reporting,
)
from drill_sim_ros.commands.common import error as _err
from drill_sim_ros.commands.common import positive_float as _positive
from drill_sim_ros.commands.common import positive_int as _positive_int
from drill_sim_ros.core.errors import DrillSimError

__all__ = ["DEFAULT_OUT", "DEFAULT_SWEEP_DIR", "register"]

DEFAULT_OUT = "docs/damping_sensitivity.md"
"""Where the table goes without ``--out``."""
DEFAULT_SWEEP_DIR = "sweeps/damping"
"""The sweeps' working directory without ``--sweep-dir`` (one subdirectory per base case)."""


def register(subparsers: Any) -> None:
    """Add the ``damping-study`` subcommand."""
    p = subparsers.add_parser(
        "damping-study",
        help="weigh the damping the paper does not state: a sensitivity table by ensembles",
        description="Run the field case with its restitution, stiffness-proportional damping, "
        "fluid drag and wall stick stiffness each varied alone, and the paper case, at 120 rpm "
        "/ 40 kN and 60 rpm / 60 kN as ensembles, and write the table (mean and spread of "
        "the near-bit and build vibration, contact, whirl, shocks, SSI, ROP). See "
        "docs/model.md, section 3 'Damping'.",
    )
    p.add_argument("--out", "-o", default=DEFAULT_OUT, help=f"the table (default {DEFAULT_OUT})")
    p.add_argument(
        "--sweep-dir",
        default=DEFAULT_SWEEP_DIR,
        help=f"the sweeps' working directory (default {DEFAULT_SWEEP_DIR}; keep it out of git)",
    )
    p.add_argument(
        "--workers", "-j", type=_positive_int, help="local worker processes (default: CPU cores)"
    )
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run the points on this Dask scheduler (tcp://host:port) instead of locally",
    )
    p.add_argument(
        "--duration", type=_positive, metavar="S", help="simulated time per run (s; default 40)"
    )
    p.add_argument(
        "--members", type=_positive_int, metavar="N", help="ensemble members (default 3)"
    )
    p.add_argument(
        "--skip-run", action="store_true", help="run nothing: tabulate the results in --sweep-dir"
    )
    p.add_argument("--no-progress", action="store_true", help="no progress output")
    p.set_defaults(func=_cmd_damping_study)


def _cmd_damping_study(args: argparse.Namespace) -> int:
    from drill_sim_ros.app import damping_study as study
    from drill_sim_ros.sweep.runner import make_tasks, read_result

    duration = float(args.duration) if args.duration is not None else study.DURATION_S
    members = int(args.members) if args.members is not None else study.MEMBERS
    settle = study.SETTLE_S if duration > study.SETTLE_S else 0.25 * duration
    try:
        specs = study.damping_specs(duration, members, settle)
    except DrillSimError as exc:
        _err(str(exc))
        return EXIT_USAGE
    root = Path(args.sweep_dir)
    results: list[dict[str, Any]] = []
    ran = failed = 0
    wall = 0.0
    code = EXIT_OK
    for spec in specs:
        sweep_dir = root / spec.name
        if args.skip_run:
            fp = spec.fingerprint()
            for task in make_tasks(spec, sweep_dir.resolve()):
                doc = read_result(sweep_dir / "points" / task.point_id / "result.json", fp)
                if doc is not None:
                    results.append(doc)
            continue
        if not args.no_progress:
            print(
                f"damping-study: {spec.name}, {len(spec.points)} points x {duration:g} s "
                f"-> {sweep_dir}",
                file=sys.stderr,
            )
        outcome = run_sweep_reporting(
            spec,
            sweep_dir,
            workers=args.workers,
            scheduler=args.scheduler,
            progress=not args.no_progress,
        )
        if isinstance(outcome, int):
            return outcome
        results.extend(outcome.results)
        ran += len(outcome.ran)
        failed += len(outcome.failed)
        wall += outcome.wall_s
        if outcome.failed:
            code = EXIT_POINTS_FAILED
    if not any(r.get("status") == "ok" for r in results):
        _err(f"no finished point in {root} to tabulate")
        return EXIT_USAGE
    where = (
        f"the Dask cluster at {args.scheduler}"
        if args.scheduler
        else f"{args.workers or os.cpu_count() or 1} local worker processes on a "
        f"{os.cpu_count()}-core machine"
    )
    made_by = (
        f"Tabulated (`--skip-run`) from the results in `{root.as_posix()}`."
        if args.skip_run
        else f"{ran} runs ({failed} failed) in {wall:.0f} s on {where}."
    )
    out = study.write_damping_table(results, Path(args.out), made_by, duration, settle, members)
    print(f"damping-study: {len(results)} results -> {out}")
    return code
