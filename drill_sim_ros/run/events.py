"""Step-count arithmetic of a run: every event of a run falls on a whole solver step.

Telemetry is decimated by integer step counts (never interpolated), a duration is a whole
number of steps computed in integer nanoseconds, and the statistics window starts at a step.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from drill_sim_ros.core.units import NS_PER_S

if TYPE_CHECKING:
    from drill_sim_ros.core.case import Case

__all__ = [
    "default_settle_s",
    "steps_for_duration",
    "steps_to_multiple",
    "steps_until_ns",
    "telemetry_decimation",
]


def telemetry_decimation(telemetry_rate_hz: float, dt_s: float) -> int:
    """Solver steps between two telemetry samples.

    Args:
        telemetry_rate_hz: requested rate in sim time (Hz).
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
    duration_ns = round(duration_s * NS_PER_S)
    return max(1, (duration_ns + dt_ns // 2) // dt_ns)


def steps_until_ns(target_ns: int, now_ns: int, dt_ns: int) -> int:
    """Whole steps from ``now_ns`` until the first step at or after ``target_ns`` (≥ 1).

    Args:
        target_ns: the time to reach (ns).
        now_ns: the time now (ns).
        dt_ns: solver time step (ns).
    """
    return max(1, -(-(target_ns - now_ns) // dt_ns))


def steps_to_multiple(step: int, period: int) -> int:
    """Steps from ``step`` to the next multiple of ``period`` strictly after it (1 … period).

    Args:
        step: the step count now.
        period: the event period (steps, ≥ 1).
    """
    return period - step % period


def default_settle_s(case: Case, duration_s: float) -> float:
    """Default start of the statistics window: ``min(statistics_start_s, duration / 2)`` (s).

    Args:
        case: the case (uses ``case.operation.statistics_start_s``).
        duration_s: run duration (s).

    Returns:
        The sim time at which statistics are reset (s).
    """
    return min(float(case.operation.statistics_start_s), 0.5 * duration_s)
