"""Headless runs: step a :class:`Simulation` as fast as possible, record a bag, summarise.

:func:`run_headless` is what ``drill-sim simulate`` calls. It builds the simulation, applies the
setpoints, writes the well path once at t = 0, then steps to the requested duration and writes

* one :class:`~drill_sim_ros.core.telemetry.TelemetrySample` every
  ``round(1 / (telemetry_rate_hz · dt))`` solver steps (decimation by integer step count, so a
  1 s run at dt = 0.2 ms and 200 Hz writes exactly 200 samples per topic: after steps 25, 50,
  …, 5000 — no sample at t = 0),
* diagnostics every ``round(1 / dt)`` steps (1 Hz sim time) and once more at the end of the run
  if the last step is not on that grid.

Statistics are reset once the simulation time reaches ``settle_s`` so that the summary describes
the settled window only (the spin-up transient is excluded).

Divergence policy: when the solver raises :class:`SolverDivergedError`, the run stops, the bag
is closed (it stays readable, with everything up to the last accepted step plus a final ERROR
diagnostics message), and the **same exception is re-raised** with the partial
:class:`RunSummary` attached as ``err.summary`` (its ``diverged`` field holds the message).
A returned summary therefore always describes a completed run (``diverged is None``).
:class:`KeyboardInterrupt` is handled the same way: the bag is closed and the interrupt is
re-raised with ``.summary`` attached (``interrupted=True``).
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from drill_sim_ros.bag.writer import TelemetryBagWriter
from drill_sim_ros.core.errors import BagError, SolverDivergedError
from drill_sim_ros.core.simulation import Simulation
from drill_sim_ros.core.statistics import G_M_S2, RunStatistics

if TYPE_CHECKING:
    from drill_sim_ros.core.case import Case

__all__ = [
    "PROGRESS_INTERVAL_S",
    "RunSummary",
    "default_settle_s",
    "format_summary",
    "run_headless",
    "steps_for_duration",
    "summary_to_dict",
    "telemetry_decimation",
]

PROGRESS_INTERVAL_S = 0.1
"""Sim time between progress-bar updates (s)."""

DIAGNOSTICS_RATE_HZ = 1.0
"""Diagnostics rate in sim time (Hz)."""

_RAD_S_TO_RPM = 60.0 / (2.0 * math.pi)


@dataclass(frozen=True, slots=True)
class RunSummary:
    """What a headless run did and what it found.

    Attributes:
        case_name: name of the case that was run.
        sim_time_s: simulated time covered by the run (s).
        wall_time_s: wall-clock time spent stepping (s); excludes model build / static solve.
        real_time_factor: ``sim_time_s / wall_time_s`` (dimensionless; > 1 is faster than real
            time); ``nan`` when no wall time elapsed.
        steps: solver steps taken.
        dt_s: solver time step (s).
        n_nodes: mesh nodes.
        n_dofs: degrees of freedom.
        bag_path: directory of the recorded bag, or ``None`` when no bag was written.
        statistics: run statistics of the window after settling (see ``settle_s``).
        diverged: the solver-divergence message when the run stopped early, else ``None``.
        settle_s: sim time at which the statistics were reset (s).
        setup_time_s: wall-clock time to build the simulation (mesh, matrices, static
            equilibrium) (s).
        telemetry_samples: telemetry samples written to the bag.
        interrupted: whether the run was stopped by the user (Ctrl-C).
    """

    case_name: str
    sim_time_s: float
    wall_time_s: float
    real_time_factor: float
    steps: int
    dt_s: float
    n_nodes: int
    n_dofs: int
    bag_path: str | None
    statistics: RunStatistics
    diverged: str | None = None
    settle_s: float = 0.0
    setup_time_s: float = 0.0
    telemetry_samples: int = 0
    interrupted: bool = False


def telemetry_decimation(telemetry_rate_hz: float, dt_s: float) -> int:
    """Solver steps between two telemetry samples.

    Args:
        telemetry_rate_hz: requested telemetry rate in sim time (Hz).
        dt_s: solver time step (s).

    Returns:
        ``max(1, round(1 / (telemetry_rate_hz · dt_s)))``; the rate actually written is
        ``1 / (decimation · dt_s)``.

    Raises:
        ValueError: if the rate is not a positive finite number.
    """
    if not (math.isfinite(telemetry_rate_hz) and telemetry_rate_hz > 0.0):
        raise ValueError(f"telemetry rate must be a positive number of Hz, got {telemetry_rate_hz}")
    return max(1, round(1.0 / (telemetry_rate_hz * dt_s)))


def steps_for_duration(duration_s: float, dt_ns: int) -> int:
    """Number of whole solver steps that covers ``duration_s`` (rounded to the nearest step).

    Computed in integer nanoseconds so that e.g. 1 s at 0.2 ms is exactly 5000 steps.

    Args:
        duration_s: simulated duration (s).
        dt_ns: solver time step (ns).

    Returns:
        The step count, at least 1.

    Raises:
        ValueError: if the duration is not a positive finite number.
    """
    if not (math.isfinite(duration_s) and duration_s > 0.0):
        raise ValueError(f"duration must be a positive number of seconds, got {duration_s}")
    duration_ns = round(duration_s * 1e9)
    return max(1, (duration_ns + dt_ns // 2) // dt_ns)


def default_settle_s(case: Case, duration_s: float) -> float:
    """Default start of the statistics window: ``min(statistics_start_s, duration / 2)`` (s).

    Args:
        case: the case (uses ``case.operation.statistics_start_s``).
        duration_s: run duration (s).

    Returns:
        The sim time at which statistics are reset (s).
    """
    return min(float(case.operation.statistics_start_s), 0.5 * duration_s)


def _next_multiple(step: int, period: int) -> int:
    """Smallest multiple of ``period`` strictly greater than ``step``."""
    return (step // period + 1) * period


def _progress_bar(enabled: bool, total_s: float, desc: str) -> Any:
    """A tqdm bar over sim seconds when enabled and stderr is a terminal, else ``None``."""
    if not enabled:
        return None
    isatty = getattr(sys.stderr, "isatty", None)
    if isatty is None or not isatty():
        return None
    from tqdm import tqdm

    return tqdm(
        total=round(total_s, 6),
        desc=desc,
        unit="s",
        unit_scale=False,
        bar_format="{l_bar}{bar}| {n:.2f}/{total:.2f} s sim [{elapsed}<{remaining}{postfix}]",
        file=sys.stderr,
        leave=True,
    )


def _status(
    level: int, message: str, values: dict[str, str], name: str = "drill_sim: solver"
) -> tuple[str, int, str, dict[str, str]]:
    """One diagnostics status, as ``TelemetryBagWriter.write_diagnostics`` takes it.

    Args:
        level: 0 = OK, 1 = WARN, 2 = ERROR (``diagnostic_msgs/DiagnosticStatus`` levels).
        message: human-readable status line.
        values: key → value strings.
        name: status name.

    Returns:
        ``(name, level, message, values)``.
    """
    return (name, level, message, values)


def _diagnostics(
    sim: Simulation, wall_s: float, sim_s: float, error: str | None = None
) -> list[tuple[str, int, str, dict[str, str]]]:
    """Build the diagnostics status list for the current solver state."""
    sample = sim.sample()
    stats = sim.statistics()
    rtf = sim_s / wall_s if wall_s > 0.0 else math.nan
    values = {
        "real_time_factor": f"{rtf:.4g}",
        "sim_time_s": f"{sim_s:.6f}",
        "step": str(sim.step_count),
        "newton_iterations": str(sample.newton_iterations),
        "converged": str(bool(sample.converged)).lower(),
        "contact_count": str(sample.contact_count),
        "stick_slip_severity": f"{stats.stick_slip_severity:.4g}",
        "bounce_count": str(stats.bounce_count),
        "stuck_fraction": f"{stats.stuck_fraction:.4g}",
        "axial_stick_fraction": f"{stats.axial_stick_fraction:.4g}",
        "rop_m_h": f"{stats.mean_rop_m_s * 3600.0:.4g}",
        "shocks_over_25g": str(sum(dict(p.shock_counts).get(25.0, 0) for p in stats.points)),
        "nonconverged_steps": str(stats.nonconverged_steps),
    }
    if error is not None:
        return [_status(2, f"solver diverged: {error}", values)]
    if not sample.converged:
        return [_status(1, "last step accepted without convergence", values)]
    return [_status(0, "ok", values)]


def run_headless(
    case: Case,
    duration_s: float,
    rpm: float | None = None,
    wob_n: float | None = None,
    bag_path: str | Path | None = None,
    telemetry_rate_hz: float = 200.0,
    progress: bool = True,
    settle_s: float | None = None,
    compression: bool = False,
) -> RunSummary:
    """Run a case without ROS, as fast as the solver allows, optionally recording a bag.

    Args:
        case: the case to run.
        duration_s: simulated duration (s); rounded to a whole number of solver steps.
        rpm: surface speed setpoint (rev/min); ``None`` uses ``case.operation.rpm``.
        wob_n: weight-on-bit setpoint (N); ``None`` uses ``case.operation.wob_n``.
        bag_path: directory of the rosbag2 (MCAP) bag to write; ``None`` writes no bag. The
            writer refuses to overwrite an existing path.
        telemetry_rate_hz: telemetry rate in sim time (Hz), realised by step decimation.
        progress: show a tqdm progress bar (only when stderr is a terminal).
        settle_s: sim time after which statistics are collected (s); ``None`` uses
            :func:`default_settle_s`. 0 keeps the whole run.
        compression: compress the bag chunks (zstd).

    Returns:
        The :class:`RunSummary` of the completed run.

    Raises:
        SolverDivergedError: the solver diverged; the bag is closed and readable and the
            partial summary is attached as ``err.summary``.
        KeyboardInterrupt: the user interrupted; bag closed, partial summary as ``.summary``.
        BagError: the bag path already exists or cannot be written.
        CaseError, SetpointError: invalid case or setpoints.
        ValueError: non-positive duration or telemetry rate.
    """
    if bag_path is not None:
        bag_path = Path(bag_path)
        if bag_path.exists():
            raise BagError(f"bag path {str(bag_path)!r} already exists; refusing to overwrite it")
    t_setup = time.perf_counter()
    sim = Simulation(case)
    sim.set_setpoints(
        rpm=float(case.operation.rpm if rpm is None else rpm),
        wob_n=float(case.operation.wob_n if wob_n is None else wob_n),
    )
    setup_time_s = time.perf_counter() - t_setup

    dt_s = float(sim.dt_s)
    dt_ns = int(sim.dt_ns)
    n_steps = steps_for_duration(duration_s, dt_ns)
    sample_every = telemetry_decimation(telemetry_rate_hz, dt_s)
    diag_every = telemetry_decimation(DIAGNOSTICS_RATE_HZ, dt_s)
    progress_every = max(1, round(PROGRESS_INTERVAL_S / dt_s))
    if settle_s is None:
        settle_s = default_settle_s(case, n_steps * dt_s)
    settle_step = max(0, round(settle_s * 1e9 / dt_ns)) if settle_s > 0.0 else 0
    if settle_step >= n_steps:
        settle_step = 0  # a window past the end would leave no statistics: keep the whole run

    start_step = int(sim.step_count)
    start_time_ns = int(sim.time_ns)
    state: dict[str, Any] = {"wall": 0.0, "samples": 0}

    def make_summary(diverged: str | None = None, interrupted: bool = False) -> RunSummary:
        sim_s = (int(sim.time_ns) - start_time_ns) * 1e-9
        wall = float(state["wall"])
        return RunSummary(
            case_name=str(case.name),
            sim_time_s=sim_s,
            wall_time_s=wall,
            real_time_factor=sim_s / wall if wall > 0.0 else math.nan,
            steps=int(sim.step_count) - start_step,
            dt_s=dt_s,
            n_nodes=int(sim.n_nodes),
            n_dofs=int(sim.n_dofs),
            bag_path=None if bag_path is None else str(bag_path),
            statistics=sim.statistics(),
            diverged=diverged,
            settle_s=settle_step * dt_s,
            setup_time_s=setup_time_s,
            telemetry_samples=int(state["samples"]),
            interrupted=interrupted,
        )

    bar = _progress_bar(progress, n_steps * dt_s, str(case.name))
    try:
        if bag_path is None:
            _step_loop(
                sim,
                None,
                n_steps,
                sample_every,
                diag_every,
                progress_every,
                settle_step,
                bar,
                state,
            )
        else:
            names = [p.name for p in sim.telemetry_points]
            with TelemetryBagWriter(
                bag_path, names, int(sim.blade_count), compression=compression
            ) as writer:
                writer.write_well_path(int(sim.time_ns), sim.well_path_ned_m())
                _step_loop(
                    sim,
                    writer,
                    n_steps,
                    sample_every,
                    diag_every,
                    progress_every,
                    settle_step,
                    bar,
                    state,
                )
    except SolverDivergedError as err:
        err.summary = make_summary(diverged=str(err))  # type: ignore[attr-defined]
        raise
    except KeyboardInterrupt as err:
        err.summary = make_summary(interrupted=True)  # type: ignore[attr-defined]
        raise
    finally:
        if bar is not None:
            bar.close()
    return make_summary()


def _step_loop(
    sim: Simulation,
    writer: TelemetryBagWriter | None,
    n_steps: int,
    sample_every: int,
    diag_every: int,
    progress_every: int,
    settle_step: int,
    bar: Any,
    state: dict[str, Any],
) -> None:
    """Advance ``n_steps`` in chunks that end exactly on the next event.

    Events (all on integer step counts relative to the start): telemetry sample, diagnostics,
    progress update, statistics reset at ``settle_step``, end of run. ``state["wall"]`` holds
    the wall time spent so far and ``state["samples"]`` the samples written; both stay valid
    if stepping raises.
    """
    start = int(sim.step_count)
    start_ns = int(sim.time_ns)
    done = 0
    last_diag = 0
    last_bar = 0
    t0 = time.perf_counter()
    try:
        while done < n_steps:
            target = n_steps
            if writer is not None:
                target = min(
                    target,
                    _next_multiple(done, sample_every),
                    _next_multiple(done, diag_every),
                )
            if bar is not None:
                target = min(target, _next_multiple(done, progress_every))
            if done < settle_step:
                target = min(target, settle_step)
            try:
                sim.advance(target - done)
            finally:
                done = int(sim.step_count) - start
                state["wall"] = time.perf_counter() - t0
            if done == settle_step:
                sim.reset_statistics()
            if writer is not None:
                if done % sample_every == 0:
                    writer.write_sample(sim.sample())
                    state["samples"] += 1
                if done % diag_every == 0:
                    sim_s = (int(sim.time_ns) - start_ns) * 1e-9
                    writer.write_diagnostics(
                        int(sim.time_ns), _diagnostics(sim, state["wall"], sim_s)
                    )
                    last_diag = done
            if bar is not None and (done % progress_every == 0 or done == n_steps):
                bar.update((done - last_bar) * sim.dt_s)
                last_bar = done
                if done == n_steps:
                    bar.n = bar.total  # no float round-off at 100 %
                wall = state["wall"]
                bar.set_postfix_str(
                    f"RTF {(done * sim.dt_s / wall) if wall > 0 else math.nan:.3g}", refresh=False
                )
    except SolverDivergedError as err:
        if writer is not None:
            sim_s = (int(sim.time_ns) - start_ns) * 1e-9
            try:
                status = _diagnostics(sim, state["wall"], sim_s, error=str(err))
            except Exception:  # the solver state may be unusable: still record the error
                status = [_status(2, f"solver diverged: {err}", {})]
            writer.write_diagnostics(int(sim.time_ns), status)
        raise
    if writer is not None and last_diag != done:
        sim_s = (int(sim.time_ns) - start_ns) * 1e-9
        writer.write_diagnostics(int(sim.time_ns), _diagnostics(sim, state["wall"], sim_s))


def _fmt(value: float, spec: str = ".3f") -> str:
    """Format a float, writing ``n/a`` for nan / inf."""
    if value is None or not math.isfinite(value):
        return "n/a"
    return format(value, spec)


def format_summary(summary: RunSummary) -> str:
    """A short human-readable table of a run summary.

    Args:
        summary: the run summary.

    Returns:
        Multi-line text (no trailing newline): timing, per-point vibration indicators (RMS
        lateral acceleration y/z and peak resultant lateral acceleration in g, max contact
        force in kN), then surface / bit indicators in engineering units (kN, kN·m, m/h, rpm).
    """
    st = summary.statistics
    lines: list[str] = []
    status = "completed"
    if summary.diverged is not None:
        status = f"DIVERGED: {summary.diverged}"
    elif summary.interrupted:
        status = "INTERRUPTED"
    lines.append(f"case {summary.case_name!r}: {status}")
    lines.append(
        f"  sim time {summary.sim_time_s:.3f} s   wall time {summary.wall_time_s:.2f} s   "
        f"real-time factor {_fmt(summary.real_time_factor, '.3g')}"
    )
    lines.append(
        f"  steps {summary.steps} at dt {summary.dt_s * 1e6:g} us   nodes {summary.n_nodes}   "
        f"dofs {summary.n_dofs}   setup {summary.setup_time_s:.2f} s"
    )
    lines.append(
        f"  statistics window: from {summary.settle_s:.3f} s, {st.sim_time_s:.3f} s "
        f"({st.steps} steps)"
    )
    if summary.bag_path is not None:
        lines.append(f"  bag: {summary.bag_path} ({summary.telemetry_samples} telemetry samples)")
    lines.append("")
    header = (
        f"  {'point':<12}{'MD m':>9}{'RMS y g':>10}{'RMS z g':>10}{'peak g':>9}{'max Fc kN':>11}"
    )
    lines.append(header)
    for p in st.points:
        ry, rz = p.rms_lateral_g
        lines.append(
            f"  {p.name:<12}{p.md_m:>9.1f}{_fmt(ry):>10}{_fmt(rz):>10}"
            f"{_fmt(p.peak_lateral_acceleration_m_s2 / G_M_S2, '.2f'):>9}"
            f"{_fmt(p.max_contact_force_n / 1e3, '.2f'):>11}"
        )
    lines.append("")
    rows = [
        ("max contact force (kN)", _fmt(st.max_contact_force_n / 1e3, ".2f")),
        ("mean surface torque (kN·m)", _fmt(st.mean_surface_torque_n_m / 1e3, ".2f")),
        ("mean hook load (kN)", _fmt(st.mean_hook_load_n / 1e3, ".1f")),
        (
            "mean WOB surface / downhole (kN)",
            f"{_fmt(st.mean_surface_wob_n / 1e3, '.1f')} / {_fmt(st.mean_wob_n / 1e3, '.1f')}",
        ),
        ("ROP (m/h)", _fmt(st.mean_rop_m_s * 3600.0, ".2f")),
        (
            "bit speed min / mean / max (rpm)",
            f"{_fmt(st.bit_speed_min_rad_s * _RAD_S_TO_RPM, '.1f')} / "
            f"{_fmt(st.bit_speed_mean_rad_s * _RAD_S_TO_RPM, '.1f')} / "
            f"{_fmt(st.bit_speed_max_rad_s * _RAD_S_TO_RPM, '.1f')}",
        ),
        ("stick-slip severity", _fmt(st.stick_slip_severity, ".3f")),
        ("bounce count", str(st.bounce_count)),
        ("stuck fraction", _fmt(st.stuck_fraction, ".3f")),
        ("axial stick fraction (near bit)", _fmt(st.axial_stick_fraction, ".3f")),
        ("off-bottom fraction", _fmt(st.off_bottom_fraction, ".3f")),
        (
            "lateral shocks > 5/10/25 g (all points)",
            "/".join(
                str(sum(dict(p.shock_counts).get(g, 0) for p in st.points))
                for g in (5.0, 10.0, 25.0)
            ),
        ),
        ("nonconverged steps", str(st.nonconverged_steps)),
    ]
    width = max(len(k) for k, _ in rows)
    lines.extend(f"  {k:<{width}}  {v}" for k, v in rows)
    verdict = drilling_verdict(st)
    if verdict:
        lines.append(f"  note: {verdict}")
    return "\n".join(lines)


CANNOT_DRILL_ROP_M_S = 1.0 / 3600.0
"""Below 1 m/h on bottom the bit is said not to drill."""


def drilling_verdict(st: RunStatistics) -> str | None:
    """A one-line verdict when the run did not drill (``None`` when it did or was off bottom).

    Args:
        st: statistics of the window.
    """
    if st.steps == 0 or st.off_bottom_fraction > 0.5:
        return None
    if not math.isfinite(st.mean_rop_m_s) or st.mean_rop_m_s >= CANNOT_DRILL_ROP_M_S:
        return None
    return (
        f"the bit is on bottom but does not drill (ROP {st.mean_rop_m_s * 3600.0:.2f} m/h < 1): "
        f"WOB {st.mean_wob_n / 1e3:.1f} kN is at or below the bit's frictional (wear-flat) limit"
    )


def _jsonable(value: Any) -> Any:
    """Convert dataclass-derived values to JSON-safe ones (nan / inf → ``None``)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    return value


def _dataclass_dict(obj: Any) -> dict[str, Any]:
    """Shallow-recursive dict of a (slots) dataclass instance."""
    from dataclasses import fields, is_dataclass

    out: dict[str, Any] = {}
    for f in fields(obj):
        v = getattr(obj, f.name)
        if is_dataclass(v) and not isinstance(v, type):
            v = _dataclass_dict(v)
        elif isinstance(v, Sequence) and not isinstance(v, str):
            v = [
                _dataclass_dict(x) if is_dataclass(x) and not isinstance(x, type) else x for x in v
            ]
        out[f.name] = v
    return out


def summary_to_dict(summary: RunSummary) -> dict[str, Any]:
    """A JSON-serialisable dict of a summary (SI units, nan / inf written as ``null``).

    Args:
        summary: the run summary.

    Returns:
        Nested dict mirroring :class:`RunSummary` and :class:`RunStatistics` field names.
    """
    return dict(_jsonable(_dataclass_dict(summary)))
