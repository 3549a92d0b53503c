"""Real-time-scaled stepping: how many solver steps are due, from a steady clock (no ROS).

Sim time advances at ``real_time_factor`` × wall time. The pacer keeps an *anchor* (a steady
clock reading and the step count at that moment) and computes, in integer steps,

    due = anchor_steps + floor(rtf · (now − anchor_wall) / dt) − steps_done

so sim time is never accumulated as a float and steps are never shortened or skipped. When the
solver cannot keep up the backlog grows; once it exceeds ``max_lag_s`` of wall time the anchor
is moved (the time is not caught up later in a burst): sim time simply falls behind and the
achieved factor, measured separately (:class:`RateMeter`), shows it.

``real_time_factor`` 0 means as fast as possible: :meth:`RealTimePacer.due_steps` returns
``None`` and the caller steps until its per-tick wall budget is spent.

:class:`TickClock` is the node's timer tick put together: pacing, the achieved factor, where
the tick's time goes, and when diagnostics are due.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from drill_sim_ros.core.units import NS_PER_S
from drill_sim_ros.run.diagnostics import RealTimeStatus

__all__ = ["RateMeter", "RealTimePacer", "TickClock", "TickCounters"]

_NS_PER_S = NS_PER_S


class RealTimePacer:
    """Integer step accounting against a steady clock.

    Args:
        dt_ns: solver step (ns).
        real_time_factor: sim time per wall time (≥ 0; 0 = as fast as possible).
        max_lag_s: wall-time backlog after which the pacer gives the lost time up (s).
    """

    def __init__(self, dt_ns: int, real_time_factor: float, max_lag_s: float = 0.25) -> None:
        if dt_ns <= 0:
            raise ValueError(f"dt_ns must be positive, got {dt_ns}")
        self.dt_ns = int(dt_ns)
        self.max_lag_ns = round(max_lag_s * _NS_PER_S)
        self._rtf = 0.0
        self._anchor_wall_ns = 0
        self._anchor_steps = 0
        self.set_factor(real_time_factor, 0, 0)
        self.lag_resets = 0

    @property
    def real_time_factor(self) -> float:
        """The target factor."""
        return self._rtf

    def set_factor(self, real_time_factor: float, now_ns: int, steps_done: int) -> None:
        """Change the target factor from now on (re-anchors).

        Args:
            real_time_factor: sim time per wall time (≥ 0, finite).
            now_ns: steady clock now (ns).
            steps_done: steps taken so far.
        """
        if not (math.isfinite(real_time_factor) and real_time_factor >= 0.0):
            raise ValueError(f"real_time_factor must be >= 0 and finite, got {real_time_factor}")
        self._rtf = float(real_time_factor)
        self.anchor(now_ns, steps_done)

    def anchor(self, now_ns: int, steps_done: int) -> None:
        """Start counting from here (at start, on resume, after a reset)."""
        self._anchor_wall_ns = int(now_ns)
        self._anchor_steps = int(steps_done)

    def due_wall_ns(self, steps_done: int) -> int | None:
        """Steady-clock time at which step ``steps_done`` was (or will be) due; None when
        running as fast as possible."""
        if self._rtf == 0.0:
            return None
        return self._anchor_wall_ns + round(
            (int(steps_done) - self._anchor_steps) * self.dt_ns / self._rtf
        )

    def due_steps(self, now_ns: int, steps_done: int) -> int | None:
        """Steps due now (≥ 0), or None when running as fast as possible.

        Args:
            now_ns: steady clock now (ns).
            steps_done: steps taken so far (same counter as given to :meth:`anchor`).
        """
        if self._rtf == 0.0:
            return None
        elapsed = int(now_ns) - self._anchor_wall_ns
        target = self._anchor_steps + math.floor(elapsed * self._rtf / self.dt_ns)
        due = target - int(steps_done)
        if due > 0 and self.max_lag_ns > 0:
            lag_ns = due * self.dt_ns / self._rtf
            if lag_ns > self.max_lag_ns:
                # Give up the backlog beyond max_lag: sim time falls behind for good.
                keep = math.floor(self.max_lag_ns * self._rtf / self.dt_ns)
                self._anchor_steps = int(steps_done) + keep
                self._anchor_wall_ns = int(now_ns)
                self.lag_resets += 1
                return keep
        return max(0, due)


class RateMeter:
    """Achieved real-time factor: Δ sim time / Δ wall time, while running.

    Paused time is excluded (call :meth:`pause` / :meth:`resume`). ``window()`` returns the
    factor since the previous ``window()`` call; ``total()`` since the start.
    """

    def __init__(self, now_ns: int) -> None:
        self._run_wall_ns = 0
        self._run_sim_ns = 0
        self._since_ns: int | None = int(now_ns)
        self._win_wall_ns = 0
        self._win_sim_ns = 0
        self._last_window = math.nan

    def add_sim(self, sim_ns: int) -> None:
        """Count sim time advanced (ns)."""
        self._run_sim_ns += sim_ns
        self._win_sim_ns += sim_ns

    def _accrue(self, now_ns: int) -> None:
        if self._since_ns is not None:
            d = int(now_ns) - self._since_ns
            self._run_wall_ns += d
            self._win_wall_ns += d
            self._since_ns = int(now_ns)

    def pause(self, now_ns: int) -> None:
        """Stop counting wall time."""
        self._accrue(now_ns)
        self._since_ns = None

    def resume(self, now_ns: int) -> None:
        """Count wall time again."""
        if self._since_ns is None:
            self._since_ns = int(now_ns)

    def stop_at(self, at_ns: int) -> None:
        """Stop counting wall time at ``at_ns`` (not before the last count: time is not
        taken back)."""
        if self._since_ns is not None:
            self._accrue(max(int(at_ns), self._since_ns))
            self._since_ns = None

    def window(self, now_ns: int) -> float:
        """Factor since the previous window (nan when no wall time ran; last value if paused)."""
        self._accrue(now_ns)
        if self._win_wall_ns > 0:
            self._last_window = self._win_sim_ns / self._win_wall_ns
        self._win_wall_ns = 0
        self._win_sim_ns = 0
        return self._last_window

    def total(self, now_ns: int) -> float:
        """Factor since the start (nan before any running wall time)."""
        self._accrue(now_ns)
        return self._run_sim_ns / self._run_wall_ns if self._run_wall_ns > 0 else math.nan

    @property
    def sim_s(self) -> float:
        """Sim time counted (s)."""
        return self._run_sim_ns / _NS_PER_S

    @property
    def wall_s(self) -> float:
        """Running wall time counted (s), up to the last call."""
        return self._run_wall_ns / _NS_PER_S


@dataclass(slots=True)
class TickCounters:
    """Where the time of the timer ticks goes (cumulative, ns and counts).

    Attributes:
        ticks: timer callbacks run.
        stepping_ticks: ticks that ran at least one solver step.
        late_ticks: ticks that ran out of wall budget before all due steps were done.
        dropped_ticks: timer periods that passed without a callback (the previous one ran
            long).
        steps: solver steps run.
        tick_ns: wall time inside the tick callbacks.
        solver_ns: wall time inside ``sim.step()``.
        publish_ns: wall time sampling, building, serialising, publishing, recording.
        wall_ns: wall time from the first tick to the last (the ticks' share denominators).
        max_tick_ns: longest tick callback.
    """

    ticks: int = 0
    stepping_ticks: int = 0
    late_ticks: int = 0
    dropped_ticks: int = 0
    steps: int = 0
    tick_ns: int = 0
    solver_ns: int = 0
    publish_ns: int = 0
    wall_ns: int = 0
    max_tick_ns: int = 0

    def as_dict(self) -> dict[str, float]:
        """Counts and shares: ``solver_share`` / ``publish_share`` of the tick time and of the
        wall time, mean and max tick (ms)."""
        busy = max(self.tick_ns, 1)
        wall = max(self.wall_ns, 1)
        return {
            "ticks": self.ticks,
            "stepping_ticks": self.stepping_ticks,
            "late_ticks": self.late_ticks,
            "dropped_ticks": self.dropped_ticks,
            "steps": self.steps,
            "solver_share_of_tick": self.solver_ns / busy,
            "publish_share_of_tick": self.publish_ns / busy,
            "solver_share_of_wall": self.solver_ns / wall,
            "publish_share_of_wall": self.publish_ns / wall,
            "tick_share_of_wall": self.tick_ns / wall,
            "mean_tick_ms": self.tick_ns / max(self.ticks, 1) / 1e6,
            "max_tick_ms": self.max_tick_ns / 1e6,
            "publish_us_per_step": self.publish_ns / max(self.steps, 1) / 1e3,
            "solver_us_per_step": self.solver_ns / max(self.steps, 1) / 1e3,
        }


class TickClock:
    """The node's steady timer: steps due per tick, counters, the achieved factor.

    Pacing and the achieved factor count from the first tick, not from construction (set-up
    and the first publications are not time the solver fell behind).

    Args:
        dt_ns: solver step (ns).
        real_time_factor: target factor (0 = as fast as possible).
        tick_hz: timer rate (Hz).
        diagnostics_rate_hz: wall-time diagnostics rate (Hz; 0 = none).
        burst_limit_steps: most steps per tick as fast as possible.
        now_ns: steady clock now (ns).
    """

    def __init__(
        self,
        dt_ns: int,
        real_time_factor: float,
        tick_hz: float,
        diagnostics_rate_hz: float,
        burst_limit_steps: int,
        now_ns: int,
    ) -> None:
        self.dt_ns = int(dt_ns)
        self.tick_hz = float(tick_hz)
        self.pacer = RealTimePacer(self.dt_ns, real_time_factor)
        self.meter = RateMeter(now_ns)
        self.counters = TickCounters()
        self.period_ns = round(_NS_PER_S / tick_hz)
        self.burst_limit = int(burst_limit_steps)
        self.last_tick_ns: int | None = None
        self.first_tick_ns: int | None = None
        self.stopped = False
        self._diag_period_ns = round(_NS_PER_S / diagnostics_rate_hz) if diagnostics_rate_hz else 0
        self._next_diag_ns = now_ns + self._diag_period_ns

    def begin(self, now_ns: int, steps_done: int, paused: bool) -> None:
        """Count a tick starting now (and the timer periods that passed without one)."""
        c = self.counters
        c.ticks += 1
        if self.last_tick_ns is not None:
            gap = now_ns - self.last_tick_ns
            if gap > 1.5 * self.period_ns:
                c.dropped_ticks += round(gap / self.period_ns) - 1
        else:
            self.first_tick_ns = now_ns
            self.pacer.anchor(now_ns, steps_done)
            self.meter = RateMeter(now_ns)
            if paused:
                self.meter.pause(now_ns)
        self.last_tick_ns = now_ns

    def budget(self, now_ns: int, steps_done: int) -> tuple[int, int | None, int] | None:
        """What this tick may step: (most steps, steps due or None, wall deadline in ns), or
        None when nothing is due.

        As fast as possible, a fifth of each period is left to the executor (services,
        setpoints, in-process subscribers: rclpy takes one message per subscription per wait)
        and no more steps than :attr:`burst_limit` are taken.
        """
        due = self.pacer.due_steps(now_ns, steps_done)
        if due == 0:
            return None
        if due is None:
            return self.burst_limit, None, now_ns + self.period_ns * 4 // 5
        return due, due, now_ns + self.period_ns

    def account(self, steps: int, solver_ns: int, output_ns: int, late: bool) -> None:
        """Count a stepping tick: steps taken, time in the solver and in the outputs."""
        c = self.counters
        c.steps += steps
        c.stepping_ticks += 1
        c.solver_ns += solver_ns
        c.publish_ns += output_ns
        if late:
            c.late_ticks += 1
        self.meter.add_sim(steps * self.dt_ns)

    def diagnostics_due(self, now_ns: int) -> bool:
        """Whether a wall-time diagnostics message is due now (then the next is scheduled)."""
        period = self._diag_period_ns
        if not period or now_ns < self._next_diag_ns:
            return False
        self._next_diag_ns += period * max(1, (now_ns - self._next_diag_ns) // period + 1)
        return True

    def end(self, start_ns: int, end_ns: int) -> None:
        """Count the tick's duration."""
        c = self.counters
        c.tick_ns += end_ns - start_ns
        c.max_tick_ns = max(c.max_tick_ns, end_ns - start_ns)
        if self.first_tick_ns is not None:
            c.wall_ns = end_ns - self.first_tick_ns

    def pause(self, now_ns: int) -> None:
        """Stop counting wall time."""
        self.meter.pause(now_ns)

    def resume(self, now_ns: int, steps_done: int) -> None:
        """Count wall time again, pacing from now (no catch-up of the paused time)."""
        if not self.stopped:
            self.meter.resume(now_ns)
        self.pacer.anchor(now_ns, steps_done)

    def stop(self, steps_done: int, now_ns: int) -> None:
        """The run has ended: stop counting wall time where its last step was due.

        A run that ends at its duration ends inside a tick, so its wall time is counted to
        when the last step was due (at most one tick before that tick's start), not to that
        tick's start or to whenever the outputs are closed: the achieved factors read after
        it (the final ``/diagnostics``, the summary) are the run's. Idempotent.

        Args:
            steps_done: steps taken.
            now_ns: steady clock now (ns).
        """
        if self.stopped:
            return
        self.stopped = True
        at = now_ns if self.last_tick_ns is None else self.last_tick_ns
        due = self.pacer.due_wall_ns(steps_done)
        if due is not None and self.last_tick_ns is not None:
            at = min(max(due, self.last_tick_ns - self.period_ns), self.last_tick_ns)
        self.meter.stop_at(at)

    def real_time_status(self, now_ns: int, paused: bool) -> RealTimeStatus:
        """The real-time part of the diagnostics (starts a new achieved-factor window)."""
        c = self.counters
        wall = max(c.wall_ns, 1)
        return RealTimeStatus(
            target_real_time_factor=self.pacer.real_time_factor,
            achieved_real_time_factor=self.meter.window(now_ns),
            achieved_real_time_factor_total=self.meter.total(now_ns),
            solver_share_of_wall=c.solver_ns / wall,
            publish_share_of_wall=c.publish_ns / wall,
            paused=paused,
            extra={
                "late_ticks": str(c.late_ticks),
                "dropped_ticks": str(c.dropped_ticks),
                "lag_resets": str(self.pacer.lag_resets),
            },
        )

    def bench(self, steps_done: int, ended: bool, now_ns: int) -> dict[str, Any]:
        """Counters of the run so far: achieved RTF, shares of the tick, late/dropped ticks.

        The achieved factor is sim time over wall time both taken at tick starts: the steps a
        tick takes count at the wall time they were due (docs/node.md, "Real-time scaling").

        Args:
            steps_done: steps taken.
            ended: the run has stopped (it ended inside a tick).
            now_ns: steady clock now, if no tick ran yet (ns).
        """
        if ended:
            self.stop(steps_done, now_ns)
        now = self.last_tick_ns if self.last_tick_ns is not None else now_ns
        total = self.meter.total(now)
        out: dict[str, Any] = dict(self.counters.as_dict())
        out.update(
            {
                "target_real_time_factor": self.pacer.real_time_factor,
                "achieved_real_time_factor": total,
                "sim_time_s": self.meter.sim_s,
                "wall_time_s": self.meter.wall_s,
                "lag_resets": self.pacer.lag_resets,
                "tick_hz": self.tick_hz,
                "dt_s": self.dt_ns / _NS_PER_S,
            }
        )
        return out
