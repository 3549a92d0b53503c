"""Headless runs: step a :class:`Simulation` as fast as possible, record a bag, summarise.

:func:`run_headless` is what ``drill-sim simulate`` calls. It builds the simulation, applies the
setpoints, writes the well path once at t = 0, then runs the
:class:`~drill_sim_ros.run.loop.RunLoop` to the requested duration and writes

* one :class:`~drill_sim_ros.core.telemetry.TelemetrySample` every
  ``round(1 / (telemetry_rate_hz · dt))`` solver steps (decimation by integer step count, so a
  1 s run at dt = 0.2 ms and 200 Hz writes exactly 200 samples per topic: after steps 25, 50,
  …, 5000 — no sample at t = 0),
* diagnostics (:mod:`~drill_sim_ros.run.diagnostics`, the node's layout; the real-time status
  carries this run's own achieved factor) every ``round(1 / dt)`` steps (1 Hz sim time) and
  once more at the end of the run if the last step is not on that grid.

Statistics are reset once the simulation time reaches ``settle_s`` so that the summary describes
the settled window only (the spin-up transient is excluded); the summary says whether that
window is stationary.

Divergence policy: when the solver raises :class:`SolverDivergedError`, the run stops, the bag
is closed (it stays readable, with everything up to the last accepted step plus a final ERROR
diagnostics message), and the **same exception is re-raised** with the partial
:class:`~drill_sim_ros.run.summary.RunSummary` attached as ``err.summary`` (stop reason
``diverged``). A returned summary therefore always describes a completed run.
:class:`KeyboardInterrupt` is handled the same way: the bag is closed and the interrupt is
re-raised with ``.summary`` attached (stop reason ``interrupted``).
"""

from __future__ import annotations

import contextlib
import math
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from drill_sim_ros.bag.messages import (
    DIAGNOSTIC_ARRAY,
    PATH,
    TOPIC_DIAGNOSTICS,
    TOPIC_WELL_PATH,
    TelemetryMessages,
)
from drill_sim_ros.bag.writer import TelemetryBagWriter
from drill_sim_ros.core.errors import (
    BagError,
    DrillSimError,
    RigOperationError,
    SetpointError,
    SolverDivergedError,
)
from drill_sim_ros.core.simulation import Simulation
from drill_sim_ros.run.diagnostics import RealTimeStatus, build_diagnostics
from drill_sim_ros.run.events import default_settle_s, steps_for_duration, telemetry_decimation
from drill_sim_ros.run.loop import RunLoop
from drill_sim_ros.run.schedule import ScheduleRow
from drill_sim_ros.run.summary import RunSummary, StopReason, summarize

if TYPE_CHECKING:
    from drill_sim_ros.core.case import Case
    from drill_sim_ros.core.telemetry import TelemetrySample
    from drill_sim_ros.live_view import LiveView

__all__ = ["DIAGNOSTICS_RATE_HZ", "PROGRESS_INTERVAL_S", "run_headless"]

PROGRESS_INTERVAL_S = 0.1
"""Sim time between progress-bar updates (s)."""

DIAGNOSTICS_RATE_HZ = 1.0
"""Diagnostics rate in sim time (Hz)."""


def _progress_bar(enabled: bool, total_s: float, desc: str) -> Any:
    """A tqdm bar over sim seconds when enabled, stderr is a terminal and tqdm is installed
    (it is optional), else ``None``."""
    if not enabled:
        return None
    isatty = getattr(sys.stderr, "isatty", None)
    if isatty is None or not isatty():
        return None
    try:
        from tqdm import tqdm
    except ImportError:
        return None
    return tqdm(
        total=round(total_s, 6),
        desc=desc,
        unit="s",
        unit_scale=False,
        bar_format="{l_bar}{bar}| {n:.2f}/{total:.2f} s sim [{elapsed}<{remaining}{postfix}]",
        file=sys.stderr,
        leave=True,
    )


class _LiveSink:
    """The bag writer's interface, serving on the live view instead (no bag is written)."""

    def __init__(self, live: LiveView, messages: TelemetryMessages) -> None:
        self.live = live
        self.messages = messages
        self._last_burst = 0

    def write_sample(self, sample: TelemetrySample) -> None:
        new_burst = sample.burst_index > 0 and sample.burst_index != self._last_burst
        for topic, (msgtype, raw) in self.messages.encode(sample, bursts=new_burst).items():
            self.live.publish(topic, msgtype, raw, sample.time_ns)
        if new_burst:
            self._last_burst = sample.burst_index

    def write_well_path(self, time_ns: int, positions_ned_m: Any) -> None:
        path = self.messages.well_path(time_ns, positions_ned_m)
        raw = self.messages.serialize(PATH, path)
        self.live.publish(TOPIC_WELL_PATH, PATH, raw, time_ns)

    def write_diagnostics(self, time_ns: int, status: Any) -> None:
        message = self.messages.diagnostics(time_ns, status)
        raw = self.messages.serialize(DIAGNOSTIC_ARRAY, message)
        self.live.publish(TOPIC_DIAGNOSTICS, DIAGNOSTIC_ARRAY, raw, time_ns)


class _HeadlessOutput:
    """The run's outputs: telemetry samples and diagnostics into the bag and / or the live
    view, the progress bar; setpoints from the live view.

    Args:
        writer: the open bag writer, or None.
        bar: the progress bar, or None.
        sample_every: steps between telemetry samples.
        progress_every: steps between progress updates.
        n_steps: steps of the whole run.
        live: the Foxglove live view, or None.
    """

    def __init__(
        self,
        writer: TelemetryBagWriter | None,
        bar: Any,
        sample_every: int,
        progress_every: int,
        n_steps: int,
        live: LiveView | None = None,
        messages: TelemetryMessages | None = None,
    ) -> None:
        self.writer = writer
        self.live = live
        self.sinks: list[Any] = [] if writer is None else [writer]
        if live is not None:
            if writer is not None:
                writer.tap = live.publish  # the bag's exact bytes, served as written
            elif messages is not None:
                self.sinks.append(_LiveSink(live, messages))
        self.bar = bar
        self.sample_every = sample_every
        self.progress_every = progress_every
        self.n_steps = n_steps
        self.run: RunLoop | None = None
        self._last_bar = 0
        self._last_diag = (0, 0)  # (sim ns, wall ns) at the previous diagnostics
        self._well_path_key: tuple[int, int] | None = None

    @property
    def periods(self) -> tuple[int, ...]:
        """The step periods at which the run loop must call :meth:`after_steps`."""
        periods = []
        if self.sinks:
            periods.append(self.sample_every)
        if self.bar is not None:
            periods.append(self.progress_every)
        return tuple(periods)

    def after_steps(self, sim: Simulation, stamp_offset_ns: int) -> TelemetrySample | None:
        """Write the sample due at this step, update the progress bar (the run loop's output
        callback)."""
        _ = stamp_offset_ns  # a headless run never resets
        done = int(sim.step_count)
        if self.live is not None and self.run is not None:
            _apply_live_setpoints(self.run, self.live)
        sample = None
        if self.sinks and done % self.sample_every == 0:
            sample = sim.sample()
            for sink in self.sinks:
                sink.write_sample(sample)
            if sim.well_path_key != self._well_path_key:
                self.write_well_path(sim)
        bar = self.bar
        if bar is not None and (done % self.progress_every == 0 or done == self.n_steps):
            bar.update((done - self._last_bar) * sim.dt_s)
            self._last_bar = done
            if done == self.n_steps:
                bar.n = bar.total  # no float round-off at 100 %
            wall = self.run.wall_s if self.run is not None else 0.0
            bar.set_postfix_str(
                f"RTF {(done * sim.dt_s / wall) if wall > 0 else math.nan:.3g}", refresh=False
            )
        return sample

    def write_well_path(self, sim: Simulation) -> None:
        """Write the hole drilled so far (again after each connection and each
        ``WELL_PATH_STEP_M`` of new hole)."""
        self._well_path_key = sim.well_path_key
        for sink in self.sinks:
            sink.write_well_path(int(sim.time_ns), sim.well_path_ned_m())

    def write_diagnostics(self, run: RunLoop) -> None:
        """Write the diagnostics of the run now into the bag (and the live view)."""
        if not self.sinks:
            return
        now = time.perf_counter_ns()
        sim_ns = run.stamp_ns
        wall_ns = max(round(run.wall_s * 1e9), 0)
        d_sim, d_wall = sim_ns - self._last_diag[0], wall_ns - self._last_diag[1]
        self._last_diag = (sim_ns, wall_ns)
        wall = max(wall_ns, 1)
        status = RealTimeStatus(
            target_real_time_factor=0.0,
            achieved_real_time_factor=d_sim / d_wall if d_wall > 0 else math.nan,
            achieved_real_time_factor_total=sim_ns / wall_ns if wall_ns > 0 else math.nan,
            solver_share_of_wall=run.solver_ns / wall,
            publish_share_of_wall=run.output_ns / wall,
        )
        diagnostics = build_diagnostics(run, status, now)
        for sink in self.sinks:
            sink.write_diagnostics(int(run.sim.time_ns), diagnostics)


def _apply_live_setpoints(run: RunLoop, live: LiveView) -> None:
    """Setpoints sent from Foxglove, through the same validation as the ROS topics (a refusal
    keeps the previous setpoint, is printed and shows in the diagnostics)."""
    for name, value, source in live.take_setpoints():
        try:
            run.set_setpoint(name, run.check_setpoint(name, value, source), source)
        except SetpointError as err:
            print(f"drill-sim: warning: setpoint refused ({source}): {err}", file=sys.stderr)


def _say_refused(name: str, value: float, refusal: DrillSimError | None) -> None:
    """A schedule row the run refused: said on stderr (the bag's /diagnostics has it too)."""
    if refusal is not None:
        print(f"drill-sim: schedule: {refusal}", file=sys.stderr)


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
    batches: int = 0,
    live: LiveView | None = None,
    drill_m: float | None = None,
    schedule: Sequence[ScheduleRow] = (),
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
        progress: show a tqdm progress bar (only when stderr is a terminal and tqdm is
            installed).
        settle_s: sim time after which statistics are collected (s); ``None`` uses
            :func:`~drill_sim_ros.run.events.default_settle_s`. 0 keeps the whole run.
        compression: compress the bag chunks (zstd).
        batches: cut the statistics window into this many equal parts in the summary
            (``RunSummary.batches``, for batch-means standard errors); 0 = none.
        live: serve the telemetry on this Foxglove live view too (every sample at the
            telemetry rate, the diagnostics) and take setpoints from it; None = none.
        drill_m: drill this many metres of new hole, making connections as the top drive
            comes down each stand, and stop there (``duration_s`` is then the most sim time
            it may take); None = run for ``duration_s``.
        schedule: setpoint and connection rows played in sim time (:mod:`..run.schedule`).

    Returns:
        The :class:`RunSummary` of the completed run.

    Raises:
        SolverDivergedError: the solver diverged; the bag is closed and readable and the
            partial summary is attached as ``err.summary``.
        KeyboardInterrupt: the user interrupted; bag closed, partial summary as ``.summary``.
        BagError: the bag path already exists or cannot be written.
        CaseError, SetpointError: invalid case or setpoints.
        ValueError: non-positive duration or telemetry rate.
        RigOperationError: ``drill_m`` would drill beyond the planned TD.
    """
    if drill_m is not None and not (math.isfinite(drill_m) and drill_m > 0.0):
        raise RigOperationError("drill", f"the depth to drill must be > 0 m, got {drill_m!r}")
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
    if drill_m is not None:
        planned = case.well.survey.total_depth_m
        start = float(sim.bit_state.hole_depth_m)
        if start + drill_m > planned:
            reason = (
                f"{drill_m:g} m below the hole's {start:.2f} m MD would pass the planned TD "
                f"{planned:g} m MD (well.survey.td_md_m)"
            )
            raise RigOperationError("drill", reason)

    dt_s = float(sim.dt_s)
    n_steps = steps_for_duration(duration_s, int(sim.dt_ns))
    sample_every = telemetry_decimation(telemetry_rate_hz, dt_s)
    diag_every = telemetry_decimation(DIAGNOSTICS_RATE_HZ, dt_s)
    progress_every = max(1, round(PROGRESS_INTERVAL_S / dt_s))
    if settle_s is None:
        settle_s = default_settle_s(case, n_steps * dt_s)
    settle_step = max(0, round(settle_s * 1e9 / sim.dt_ns)) if settle_s > 0.0 else 0
    if settle_step >= n_steps:
        settle_step = 0  # a window past the end would leave no statistics: keep the whole run

    writer: TelemetryBagWriter | None = None
    if bag_path is not None:
        names = [p.name for p in sim.telemetry_points]
        writer = TelemetryBagWriter(bag_path, names, int(sim.blade_count), compression=compression)
    bar = _progress_bar(progress, n_steps * dt_s, str(case.name))
    messages = None
    if live is not None and writer is None:
        messages = TelemetryMessages([p.name for p in sim.telemetry_points], int(sim.blade_count))
    out = _HeadlessOutput(writer, bar, sample_every, progress_every, n_steps, live, messages)

    run = RunLoop(
        sim,
        settle_step=settle_step,
        stop_after_steps=n_steps,
        output=out.after_steps if out.periods else None,
        output_every=out.periods,
        diagnostics_every=diag_every if out.sinks else 0,
        on_diagnostics=out.write_diagnostics,
        window_midpoint_step=settle_step + (n_steps - settle_step) // 2,
        on_scheduled_setpoint=_say_refused,
        auto_connect=drill_m is not None,
        drill_m=drill_m,
    )
    out.run = run
    run.schedule(schedule)

    def summary(stop: StopReason, detail: str = "") -> RunSummary:
        return summarize(
            run,
            case_name=str(case.name),
            stop=stop,
            stop_detail=detail,
            bag_path=None if bag_path is None else str(bag_path),
            setup_time_s=setup_time_s,
            batches=batches,
        )

    try:
        with writer if writer is not None else contextlib.nullcontext():
            out.write_well_path(sim)
            try:
                run.advance()
            except SolverDivergedError:
                out.write_diagnostics(run)  # the final ERROR status
                raise
            if run.steps_done % diag_every != 0:
                out.write_diagnostics(run)
    except SolverDivergedError as err:
        err.summary = summary(StopReason.DIVERGED, str(err))  # type: ignore[attr-defined]
        raise
    except KeyboardInterrupt as err:
        err.summary = summary(StopReason.INTERRUPTED, "Ctrl-C")  # type: ignore[attr-defined]
        raise
    finally:
        if bar is not None:
            bar.close()
    return summary(StopReason.COMPLETED)
