"""The README's first command (``drill-sim demo``): the node, a short schedule, a bag, a summary.

:func:`run_main_job` starts ``drill_sim_node`` in-process on the embedded default case with
the default msg_config, plays a setpoint schedule against it in **sim** time (default: 60 rpm /
40 kN, a step to 120 rpm at 12 s), records every published message to a bag under ``bags/``,
stops by itself at ``duration_s`` of sim time and returns the summary text of
:func:`drill_sim_ros.app.headless.format_summary`.

The node runs on ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and its own ``ROS_DOMAIN_ID``
unless the environment sets them (network hygiene); the domain id is printed so that
``ros2 topic echo`` in another shell with the same id can watch it.
"""

from __future__ import annotations

from collections.abc import Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from drill_sim_ros.ros.schedule import ScheduleRow

__all__ = ["DEFAULT_SCHEDULE", "default_demo_bag_path", "run_main_job"]

DEFAULT_SCHEDULE: tuple[ScheduleRow, ...] = (
    ScheduleRow(0.0, 60.0, 40_000.0),
    ScheduleRow(12.0, 120.0, None),
)
"""60 rpm / 40 kN from the start, a step to 120 rpm at 12 s of sim time."""

DEFAULT_DURATION_S = 20.0


def default_demo_bag_path(now: datetime | None = None) -> Path:
    """``bags/demo_<UTC timestamp>``."""
    stamp = (now or datetime.now(UTC)).strftime("%Y%m%dT%H%M%SZ")
    return Path("bags") / f"demo_{stamp}"


def run_main_job(
    bag_dir: str | Path | None = None,
    schedule: Sequence[ScheduleRow] = DEFAULT_SCHEDULE,
    *,
    duration_s: float = DEFAULT_DURATION_S,
    real_time_factor: float = 1.0,
    case: str = "",
    msg_config: str = "",
    parameters: dict[str, Any] | None = None,
) -> tuple[str, Any]:
    """Run the node with a schedule, record a bag, stop by itself, summarise.

    Args:
        bag_dir: bag directory to create (must not exist); None = ``bags/demo_<timestamp>``.
        schedule: setpoint rows, times in sim seconds.
        duration_s: sim time to run (s).
        real_time_factor: target factor (0 = as fast as possible).
        case: case file ('' = embedded default).
        msg_config: msg_config file ('' = package default).
        parameters: further node parameters.

    Returns:
        (summary text, :class:`~drill_sim_ros.app.headless.RunSummary`).

    Raises:
        DrillSimError: bad case / msg_config / parameters, existing bag path, divergence.
    """
    from drill_sim_ros.app.headless import RunSummary, format_summary
    from drill_sim_ros.core.errors import SolverDivergedError
    from drill_sim_ros.ros.environment import isolate_ros_environment
    from drill_sim_ros.ros.sim_node import NodeSession

    isolate_ros_environment()
    path = Path(bag_dir) if bag_dir is not None else default_demo_bag_path()
    if path.parent != Path(""):
        path.parent.mkdir(parents=True, exist_ok=True)
    params: dict[str, Any] = {
        "case": case,
        "msg_config": msg_config,
        "real_time_factor": float(real_time_factor),
        "duration_s": float(duration_s),
        "record": True,
        "bag_path": str(path),
    }
    first = schedule[0] if schedule and schedule[0].time_s == 0.0 else None
    if first is not None and first.rpm is not None:
        params["rpm"] = float(first.rpm)
    if first is not None and first.wob_n is not None:
        params["wob_n"] = float(first.wob_n)
    params.update(parameters or {})
    session = NodeSession(params)
    node = session.node
    try:
        session.install_signal_handlers()
        node.schedule_setpoints((r.time_s, r.rpm, r.wob_n) for r in schedule)
        session.spin(timeout_s=max(120.0, 10.0 * duration_s / max(real_time_factor, 0.1)))
        interrupted = not node.done or node.stop_reason.endswith("received")
        sim = node.sim
        bench = node.bench_summary()
        summary = RunSummary(
            case_name=str(node.case.name),
            sim_time_s=node.stamp_ns * 1e-9,
            wall_time_s=float(bench["wall_time_s"]),
            real_time_factor=float(bench["achieved_real_time_factor"]),
            steps=int(node.steps_done),
            dt_s=float(sim.dt_s),
            n_nodes=int(sim.n_nodes),
            n_dofs=int(sim.n_dofs),
            bag_path=str(path),
            statistics=sim.statistics(),
            diverged=node.diverged,
            settle_s=min(float(node.case.operation.statistics_start_s), node.stamp_ns * 1e-9),
            setup_time_s=float(node.setup_time_s),
            telemetry_samples=int(node.steps_done // max(1, _min_decimation(node))),
            interrupted=interrupted,
        )
    finally:
        session.close()
    if summary.diverged is not None:
        err = SolverDivergedError(time_s=summary.sim_time_s, what=summary.diverged)
        err.summary = summary  # type: ignore[attr-defined]
        raise err
    return format_summary(summary), summary


def _min_decimation(node: Any) -> int:
    decimations = [d for d in node.output._sample_decimations if d > 0]
    return min(decimations) if decimations else 1
