"""Solver benchmark: pure stepping cost of a case, without any bag or telemetry output.

:func:`run_bench` builds the simulation, runs an untimed warm-up of :data:`WARMUP_STEPS` steps
(numba JIT compilation, first factorisation), then times ``duration_s`` of stepping with
``time.perf_counter`` via ``sim.advance`` in chunks of :data:`CHUNK_STEPS`. With ``repeats > 1``
the simulation is reset to its static initial state (untimed), warmed up again and re-timed, so
every repeat covers the same physics; the reported numbers are the median over repeats.

Each timed window is also a statistics window: the JSON reports, per repeat and over the
repeats, the steps accepted without convergence, their share of the window and the largest
final Newton correction ratio (so a speed-up that costs convergence shows in the same line).

:func:`~drill_sim_ros.core.case_scaling.scale_string_length` builds the half-length /
double-length benchmark cases (cost per step must grow linearly with the number of elements).
"""

from __future__ import annotations

import math
import resource
import statistics as _stats
import time
from typing import TYPE_CHECKING, Any

from drill_sim_ros.core.kernel_cache import codegen_target
from drill_sim_ros.core.simulation import Simulation
from drill_sim_ros.run.stationarity import compare_windows

if TYPE_CHECKING:
    from drill_sim_ros.core.case import Case
    from drill_sim_ros.core.statistics import RunStatistics

__all__ = [
    "CHUNK_STEPS",
    "WARMUP_STEPS",
    "peak_rss_mb",
    "run_bench",
]

WARMUP_STEPS = 200
"""Untimed steps before timing (JIT warm-up)."""

CHUNK_STEPS = 1000
"""Steps per ``sim.advance`` call while timing."""


def peak_rss_mb() -> float:
    """Peak resident set size of this process so far (MiB; Linux ``ru_maxrss`` is in KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _time_steps(sim: Simulation, n_steps: int) -> float:
    """Advance ``n_steps`` in chunks and return the wall time (s)."""
    t0 = time.perf_counter()
    left = n_steps
    while left > 0:
        k = min(CHUNK_STEPS, left)
        sim.advance(k)
        left -= k
    return time.perf_counter() - t0


def run_bench(
    case: Case,
    duration_s: float = 2.0,
    rpm: float | None = None,
    wob_n: float | None = None,
    repeats: int = 1,
    settle_s: float = 0.0,
) -> dict[str, Any]:
    """Time pure solver stepping of a case.

    With ``settle_s`` > 0 the run first advances (untimed) to that sim time — past the
    start-up, so the bit is drilling — and the repeats are consecutive windows after it;
    otherwise each repeat restarts from the static state.

    Args:
        case: the case.
        duration_s: simulated time per timed repeat (s), rounded to whole steps.
        rpm: surface speed setpoint (rev/min); ``None`` uses ``case.operation.rpm``.
        wob_n: weight-on-bit setpoint (N); ``None`` uses ``case.operation.wob_n``.
        repeats: timed repeats (≥ 1).
        settle_s: untimed sim time before the first timed window (s).

    Returns:
        ``rtf`` (median real-time factor, sim s per wall s), ``us_per_step`` (median wall µs per
        step), ``dt_s`` (s), ``dofs``, ``nodes``, ``steps`` (timed steps per repeat),
        ``sim_time_s`` (per repeat), ``wall_s`` (median wall time per repeat), ``setup_s``
        (build + static equilibrium, s), ``peak_rss_mb`` (MiB), ``case``, ``rpm``, ``wob_n``,
        ``repeats``, ``rtf_runs`` and ``us_per_step_runs`` (per repeat), ``median_rtf``;
        the solver's convergence over the timed steps: ``nonconverged_steps_runs``,
        ``nonconverged_fraction_runs`` and ``max_correction_ratio_runs`` (per repeat),
        ``nonconverged_fraction`` (median), ``nonconverged_fraction_max``,
        ``nonconverged_steps_max`` and ``max_correction_ratio`` (largest over the repeats);
        ``threads`` (the loop's: 2 with a step worker) and ``worker_task_fraction`` (the
        share of the timed steps whose K0 product the worker did; 0 with one thread);
        ``target``: the instruction-set target the kernels run on
        (:func:`~drill_sim_ros.core.kernel_cache.codegen_target`).

    Raises:
        ValueError: if ``duration_s`` is not positive or ``repeats`` < 1.
        SolverDivergedError: if the solver diverges.
    """
    if not (math.isfinite(duration_s) and duration_s > 0.0):
        raise ValueError(f"duration must be a positive number of seconds, got {duration_s}")
    if repeats < 1:
        raise ValueError(f"repeats must be >= 1, got {repeats}")
    rpm_v = float(case.operation.rpm if rpm is None else rpm)
    wob_v = float(case.operation.wob_n if wob_n is None else wob_n)

    t0 = time.perf_counter()
    sim = Simulation(case)
    setup_s = time.perf_counter() - t0
    dt_ns = int(sim.dt_ns)
    n_steps = max(1, (round(duration_s * 1e9) + dt_ns // 2) // dt_ns)

    walls: list[float] = []
    iterations: list[float] = []
    nonconverged: list[int] = []
    fractions: list[float] = []
    ratios: list[float] = []
    windows: list[RunStatistics] = []
    worker_tasks = 0
    settle_steps = round(settle_s * 1e9) // dt_ns
    if settle_steps > 0:
        sim.set_setpoints(rpm=rpm_v, wob_n=wob_v)
        sim.advance(settle_steps)
    for k in range(repeats):
        if settle_steps <= 0:
            if k > 0:
                sim.reset()
            sim.set_setpoints(rpm=rpm_v, wob_n=wob_v)
            sim.advance(WARMUP_STEPS)
        before = getattr(sim, "total_iterations", 0)
        sim.reset_statistics()  # untimed: the window is the timed steps
        tasks_before = sim.worker_tasks
        walls.append(_time_steps(sim, n_steps))
        worker_tasks += sim.worker_tasks - tasks_before
        iterations.append((getattr(sim, "total_iterations", 0) - before) / n_steps)
        window = sim.statistics()
        windows.append(window)
        nonconverged.append(int(window.nonconverged_steps))
        fractions.append(float(window.nonconverged_fraction))
        ratios.append(float(window.max_correction_ratio))

    sim_time_s = n_steps * dt_ns * 1e-9
    rtf_runs = [sim_time_s / w if w > 0.0 else math.inf for w in walls]
    us_runs = [w / n_steps * 1e6 for w in walls]
    median_rtf = float(_stats.median(rtf_runs))
    return {
        "mean_newton_iterations": float(_stats.mean(iterations)),
        "rtf": median_rtf,
        "us_per_step": float(_stats.median(us_runs)),
        "dt_s": float(sim.dt_s),
        "dofs": int(sim.n_dofs),
        "nodes": int(sim.n_nodes),
        "steps": n_steps,
        "sim_time_s": sim_time_s,
        "wall_s": float(_stats.median(walls)),
        "setup_s": setup_s,
        "peak_rss_mb": peak_rss_mb(),
        "case": str(case.name),
        "rpm": rpm_v,
        "wob_n": wob_v,
        "repeats": repeats,
        "rtf_runs": rtf_runs,
        "us_per_step_runs": us_runs,
        "median_rtf": median_rtf,
        "nonconverged_steps_runs": nonconverged,
        "nonconverged_fraction_runs": fractions,
        "max_correction_ratio_runs": ratios,
        "nonconverged_fraction": float(_stats.median(fractions)),
        "nonconverged_fraction_max": max(fractions),
        "nonconverged_steps_max": max(nonconverged),
        "max_correction_ratio": max(ratios),
        "threads": int(sim.threads),
        "worker_task_fraction": worker_tasks / (n_steps * repeats),
        "target": codegen_target(),
        **_stationarity(windows if settle_steps > 0 else []),
    }


def _stationarity(windows: list[RunStatistics]) -> dict[str, Any]:
    """``stationary`` (first against last timed window, as the halves of a run's window are
    compared; None with one window or windows after resets) and its worst metric."""
    if len(windows) < 2:
        return {"stationary": None, "stationarity_verdict": None, "stationarity_worst": None}
    verdict = compare_windows(windows[0], windows[-1])
    worst = verdict.worst
    described = None
    if worst is not None:
        described = {  # JSON: an undefined value (an SSI of a bit not turning) is null
            "metric": worst.name,
            "first": worst.first if math.isfinite(worst.first) else None,
            "second": worst.second if math.isfinite(worst.second) else None,
            "change_pct": worst.change_pct if math.isfinite(worst.change_pct) else None,
        }
    # Two short windows hold no batches for a noise estimate: the verdict is the 5 % rule.
    return {
        "stationary": verdict.stationary,
        "stationarity_verdict": verdict.verdict,
        "stationarity_worst": described,
    }
