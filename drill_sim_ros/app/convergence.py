"""Time-step convergence study: rerun a case at successively smaller dt and compare indicators.

:func:`run_convergence` runs the same case at each time step of ``dts`` (default dt, dt/2, dt/4)
with :func:`~drill_sim_ros.app.headless.run_headless` (no bag), over the same duration and the same
statistics window (reset at ``settle_s``, same rule as ``drill-sim simulate``), and compares
between successive refinements:

* RMS lateral acceleration y and z at each telemetry point, the mean of its whole 1 s
  intervals' peak resultant lateral acceleration (a vibration sub's per-second burst peak) and
  the window's single largest value (g; shown, not judged: an extreme value), the lateral
  shock counts above each threshold (all points together),
* mean surface torque (N·m), mean hook load (N),
* bit speed range max − min (rad/s), stick-slip severity, stuck fraction, mean ROP (m/s).

Each run also reports how much the two halves of its own window differ (the stationarity
check's metrics), and each lateral metric its **batch-means standard error**: the window cut
into :data:`BATCHES` equal parts, the spread of the parts' values over √parts. That is the
sampling noise of a chaotic run (wall impacts and stick-slip come in bursts) against which a
change between time steps is read.

The relative change of a refinement is ``|fine − coarse| / |fine|`` in %, the finer run being
the better estimate. A refinement "passes" for a metric when the change is below
:data:`TOLERANCE_PCT` (5 %) **or** the absolute change is below that metric's noise floor
(:data:`ABSOLUTE_FLOORS`), so that near-zero indicators (e.g. a bit-speed range of a few mrad/s
without stick-slip) do not fail on meaningless relative changes. A change that fails that test
but is smaller than :data:`NOISE_SIGMAS` standard errors of the difference (the two runs'
errors combined) is marked ``noise``: no discretisation effect can be told from the sampling
noise at this window length — a longer window decides it. The verdict says which: converged
(every metric below the tolerance), converged within sampling noise, or not converged.

Every dt must be a whole number of nanoseconds (the simulation clock is integer ns); others are
refused with :class:`CaseError`.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from drill_sim_ros.app.headless import run_headless
from drill_sim_ros.app.provenance import source_revision
from drill_sim_ros.core.case import override_case
from drill_sim_ros.core.errors import CaseError, SolverDivergedError
from drill_sim_ros.core.statistics import SHOCK_THRESHOLDS_G, RunStatistics
from drill_sim_ros.core.units import acceleration_g, dt_to_ns
from drill_sim_ros.run.events import default_settle_s

if TYPE_CHECKING:
    from drill_sim_ros.core.case import Case
    from drill_sim_ros.run.stationarity import WindowBatch


__all__ = [
    "ABSOLUTE_FLOORS",
    "BATCHES",
    "ENSEMBLE_PERTURBATION",
    "INFO_SUFFIXES",
    "NOISE_SIGMAS",
    "TOLERANCE_PCT",
    "ChangeVerdict",
    "ConvergenceReport",
    "MemberRun",
    "batch_metrics",
    "case_with_dt",
    "checked_dt_ns",
    "ensemble_metrics",
    "format_convergence",
    "judge_change",
    "member_case",
    "metrics_from_statistics",
    "relative_change_pct",
    "run_convergence",
]

TOLERANCE_PCT = 5.0
"""A refinement passes when it changes a metric by less than this (%)."""

ABSOLUTE_FLOORS: dict[str, float] = {
    "rms_lat_g": 1e-3,
    "peak_lat_g": 1e-2,
    "shocks": 2.0,
    "stick_slip_severity": 0.01,
    "stuck_fraction": 0.005,
    "mean_surface_torque_n_m": 10.0,
    "mean_hook_load_n": 100.0,
    "bit_speed_range_rad_s": 0.05,
    "mean_rop_m_s": 1e-6,
}
"""Absolute changes below these count as converged, by metric kind (units of the metric)."""

BATCHES = 20
"""Equal parts each run's statistics window is cut into for the batch-means standard errors
(19 degrees of freedom; at a 400 s window, 20 s parts: several stick-slip periods and impact
bursts each, so the parts are nearly independent)."""

ENSEMBLE_PERTURBATION = 1e-10
"""Relative change of gravity from one ensemble member to the next (``--members``): far below
any physical effect (a site's g is known to ~1e-7), far above round-off; the chaotic motion
grows it into distinct trajectories that sample the run-to-run spread — which a window's batch
means miss when the motion wanders between regimes slower than a batch."""

NOISE_SIGMAS = 2.0
"""A change below this many standard errors of the difference is within sampling noise."""

INFO_SUFFIXES = (".peak_lat_g",)
"""Metrics shown but not judged: the window's single largest lateral acceleration is an
extreme value of the impact process, not a statistic that settles with the window's length;
its judged counterpart is the mean 1 s peak (``.peak_1s_lat_g``)."""


def checked_dt_ns(dt_s: float) -> int:
    """A time step of the study as whole nanoseconds (:func:`drill_sim_ros.core.units.dt_to_ns`).

    Args:
        dt_s: time step (s).

    Returns:
        The step in ns.

    Raises:
        CaseError: if dt is not positive and finite, or not a whole number of ns.
    """
    dt_ns = dt_to_ns(dt_s)
    if dt_ns is None:
        raise CaseError(
            "<convergence>",
            "solver.dt_s",
            f"must be a positive, whole number of nanoseconds, got {dt_s!r} s; "
            "the simulation clock is integer ns",
        )
    return dt_ns


def case_with_dt(case: Case, dt_s: float) -> Case:
    """The case with solver time step ``dt_s``, validated again as a whole (``override_case``).

    Args:
        case: the case.
        dt_s: new time step (s), a whole number of ns.

    Returns:
        The case itself when its step is already ``dt_s``, else the overridden case.

    Raises:
        CaseError: if dt is not a whole number of ns, or the case refuses it.
    """
    dt_ns = checked_dt_ns(dt_s)
    if dt_ns == int(case.solver.dt_ns):
        return case
    return override_case(case, {"solver.dt_s": dt_ns * 1e-9}, "<convergence>")


def metrics_from_statistics(stats: RunStatistics) -> dict[str, float]:
    """The compared indicators of one run.

    Args:
        stats: statistics of the window after settling.

    Returns:
        Ordered ``metric name → value``: ``<point>.rms_lat_y_g``, ``<point>.rms_lat_z_g`` and
        ``<point>.peak_lat_g`` (g) for each point, ``shocks_<T>g`` (lateral shocks above each
        threshold T, all points together), then ``mean_surface_torque_n_m`` (N·m),
        ``mean_hook_load_n`` (N), ``bit_speed_range_rad_s`` (rad/s), ``stick_slip_severity``
        (-), ``stuck_fraction`` (-), ``mean_rop_m_s`` (m/s).
    """
    out: dict[str, float] = {}
    for p in stats.points:
        out[f"{p.name}.rms_lat_y_g"] = acceleration_g(p.rms_acceleration_m_s2[1])
        out[f"{p.name}.rms_lat_z_g"] = acceleration_g(p.rms_acceleration_m_s2[2])
        out[f"{p.name}.peak_lat_g"] = acceleration_g(p.peak_lateral_acceleration_m_s2)
    shocks: dict[float, int] = {}
    for p in stats.points:
        for threshold, count in p.shock_counts:
            shocks[threshold] = shocks.get(threshold, 0) + count
    for threshold, count in sorted(shocks.items()):
        out[f"shocks_{threshold:g}g"] = float(count)
    out["mean_surface_torque_n_m"] = stats.mean_surface_torque_n_m
    out["mean_hook_load_n"] = stats.mean_hook_load_n
    out["bit_speed_range_rad_s"] = stats.bit_speed_max_rad_s - stats.bit_speed_min_rad_s
    out["stick_slip_severity"] = stats.stick_slip_severity
    out["stuck_fraction"] = stats.stuck_fraction
    out["mean_rop_m_s"] = stats.mean_rop_m_s
    return out


def _mean_and_error(xs: Sequence[float], ws: Sequence[float]) -> tuple[float, float]:
    """Weighted mean of ``xs`` and the standard error of the mean, s / √m (``nan`` for m < 2)."""
    w_sum = sum(ws)
    mean = sum(w * x for w, x in zip(ws, xs, strict=True)) / w_sum
    m = len(xs)
    if m < 2:
        return mean, math.nan
    var = sum((x - mean) ** 2 for x in xs) / (m - 1)
    return mean, math.sqrt(var / m)


def batch_metrics(
    batches: Sequence[WindowBatch], point_names: Sequence[str]
) -> tuple[dict[str, float], dict[str, float]]:
    """Values and batch-means standard errors of the lateral metrics of one window.

    Args:
        batches: the window's equal parts (``RunSummary.batches``).
        point_names: telemetry point names, in case order.

    Returns:
        ``(values, errors)``: ``values`` holds ``<point>.peak_1s_lat_g``, the mean of the
        window's whole 1 s intervals' peaks (g); ``errors`` the standard error (same unit) of
        ``<point>.rms_lat_y_g``, ``<point>.rms_lat_z_g``, ``<point>.peak_1s_lat_g`` and
        ``shocks_<T>g``. Empty with fewer than two parts.
    """
    values: dict[str, float] = {}
    errors: dict[str, float] = {}
    n = len(batches)
    if n < 2:
        return values, errors
    weights = [b.duration_s for b in batches]

    for k, name in enumerate(point_names):
        for axis, label in ((0, "y"), (1, "z")):
            ms = [acceleration_g(b.rms_lateral_m_s2[k][axis]) ** 2 for b in batches]
            mean_sq, se_sq = _mean_and_error(ms, weights)
            rms = math.sqrt(mean_sq)
            errors[f"{name}.rms_lat_{label}_g"] = se_sq / (2.0 * rms) if rms > 0 else 0.0
        peaks = [
            (acceleration_g(b.mean_interval_peak_m_s2[k]), b.duration_s)
            for b in batches
            if math.isfinite(b.mean_interval_peak_m_s2[k])
        ]
        if peaks:
            mean, se = _mean_and_error([p for p, _ in peaks], [w for _, w in peaks])
            values[f"{name}.peak_1s_lat_g"] = mean
            errors[f"{name}.peak_1s_lat_g"] = se
    for j, threshold in enumerate(SHOCK_THRESHOLDS_G):
        counts = [float(b.shocks[j]) for b in batches if j < len(b.shocks)]
        if len(counts) == n:
            _, se = _mean_and_error(counts, [1.0] * n)
            errors[f"shocks_{threshold:g}g"] = se * n  # the window's count is n × the mean
    return values, errors


def member_case(case: Case, member: int) -> Case:
    """The case of ensemble member ``member``: gravity × (1 + member·ENSEMBLE_PERTURBATION).

    Args:
        case: the case (member 0 runs it unchanged).
        member: the member's index (≥ 0).

    Returns:
        The case itself for member 0, else the overridden case (validated as a whole).

    Raises:
        CaseError: if the case refuses the perturbed value.
    """
    if member == 0:
        return case
    gravity = float(case.gravity_m_s2) * (1.0 + member * ENSEMBLE_PERTURBATION)
    return override_case(case, {"gravity_m_s2": gravity}, f"<convergence member {member}>")


@dataclass(frozen=True, slots=True)
class MemberRun:
    """What one run of the study keeps (one time step, one ensemble member).

    Attributes:
        metrics: the compared indicators (:func:`metrics_from_statistics` with the mean 1 s
            peaks); ``None`` when the run diverged.
        errors: batch-means standard errors of the lateral metrics (:func:`batch_metrics`).
        wall_s: wall-clock stepping time (s); ``nan`` when diverged.
        diverged: the divergence message, ``None`` when the run completed.
        unconverged: steps of the window accepted without convergence (-1 when diverged).
        fraction: their share of the window's steps.
        ratio: the window's largest final correction ratio.
        halves: ``(metric, change %)`` between the halves of the run's window.
    """

    metrics: dict[str, float] | None
    errors: dict[str, float]
    wall_s: float
    diverged: str | None
    unconverged: int
    fraction: float
    ratio: float
    halves: tuple[tuple[str, float], ...]


def _run_member(
    case: Case,
    duration_s: float,
    rpm: float | None,
    wob_n: float | None,
    settle_s: float,
    progress: bool,
) -> MemberRun:
    """One headless run of the study (no bag); a divergence is recorded, not raised."""
    try:
        summary = run_headless(
            case,
            duration_s,
            rpm=rpm,
            wob_n=wob_n,
            bag_path=None,
            progress=progress,
            settle_s=settle_s,
            batches=BATCHES,
        )
    except SolverDivergedError as err:
        return MemberRun(None, {}, math.nan, str(err), -1, math.nan, math.nan, ())
    metrics = metrics_from_statistics(summary.statistics)
    point_names = [p.name for p in summary.statistics.points]
    batch_values, batch_errors = batch_metrics(summary.batches, point_names)
    window = summary.stationarity
    return MemberRun(
        metrics=_with_batch_values(metrics, batch_values, point_names),
        errors=batch_errors,
        wall_s=summary.wall_time_s,
        diverged=None,
        unconverged=summary.statistics.nonconverged_steps,
        fraction=summary.statistics.nonconverged_fraction,
        ratio=summary.statistics.max_correction_ratio,
        halves=() if window is None else tuple((m.name, m.change_pct) for m in window.metrics),
    )


def _ignore_sigint() -> None:
    """Worker initializer: the parent handles Ctrl-C."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _run_members(
    cases: Sequence[Case],
    duration_s: float,
    rpm: float | None,
    wob_n: float | None,
    settle_s: float,
    progress: bool,
    workers: int,
) -> list[MemberRun]:
    """Every run of the study, in order; on ``workers`` spawned processes when above 1."""
    if workers == 1 or len(cases) == 1:
        return [_run_member(c, duration_s, rpm, wob_n, settle_s, progress) for c in cases]
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from drill_sim_ros.sweep.runner import stop_pool

    # spawn: workers import fresh (no fork of a parent holding threads); the kernels load
    # from the on-disk cache.
    pool = ProcessPoolExecutor(
        max_workers=min(workers, len(cases)),
        mp_context=multiprocessing.get_context("spawn"),
        initializer=_ignore_sigint,
    )
    futures = []
    try:
        futures = [
            pool.submit(_run_member, c, duration_s, rpm, wob_n, settle_s, False) for c in cases
        ]
        return [f.result() for f in futures]
    except BaseException:
        # Ctrl-C or a failed run: the runs still going are stopped, not waited for (minutes).
        stop_pool(pool, futures)
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def ensemble_metrics(
    members: Sequence[dict[str, float]], errors: Sequence[dict[str, float]]
) -> tuple[dict[str, float], dict[str, float]]:
    """Mean and standard error of each metric over an ensemble of runs at one time step.

    The error is the larger of two estimates of the mean's standard error: from the runs'
    own batch means, √(Σ σ_m²) / N, and from the spread between the runs, s / √N (N ≥ 2;
    s the sample standard deviation). The second also sees a slow wandering of a chaotic
    run between regimes, longer than a batch, which the first misses.

    Args:
        members: each run's metrics (same names).
        errors: each run's batch-means standard errors (a subset of the names; may be empty).

    Returns:
        ``(mean, error)`` by metric name; an error is ``nan`` where neither estimate exists
        (one run without a batch error).
    """
    n = len(members)
    mean: dict[str, float] = {}
    error: dict[str, float] = {}
    if n == 0:
        return mean, error
    for name in members[0]:
        mu, between = _mean_and_error([m[name] for m in members], [1.0] * n)
        mean[name] = mu
        within = math.nan
        if n == len(errors) and all(name in e for e in errors):
            within = math.sqrt(sum(e[name] ** 2 for e in errors)) / n
        finite = [v for v in (within, between) if math.isfinite(v)]
        error[name] = max(finite) if finite else math.nan
    return mean, error


def _floor(metric: str) -> float:
    """Absolute noise floor of a metric name (see :data:`ABSOLUTE_FLOORS`)."""
    if metric.endswith(("rms_lat_y_g", "rms_lat_z_g")):
        return ABSOLUTE_FLOORS["rms_lat_g"]
    if metric.endswith(("peak_lat_g", "peak_1s_lat_g")):
        return ABSOLUTE_FLOORS["peak_lat_g"]
    if metric.startswith("shocks_"):
        return ABSOLUTE_FLOORS["shocks"]
    return ABSOLUTE_FLOORS[metric]


def relative_change_pct(coarse: float, fine: float) -> float:
    """Relative change ``|fine − coarse| / |fine|`` in %.

    Args:
        coarse: value at the larger dt.
        fine: value at the smaller dt.

    Returns:
        The change in %; 0 when both are 0, ``inf`` when only ``fine`` is 0, ``nan`` when either
        value is not finite.
    """
    if not (math.isfinite(coarse) and math.isfinite(fine)):
        return math.nan
    diff = abs(fine - coarse)
    if diff == 0.0:
        return 0.0
    if fine == 0.0:
        return math.inf
    return 100.0 * diff / abs(fine)


@dataclass(frozen=True, slots=True)
class ConvergenceReport:
    """Outcome of a time-step convergence study.

    Attributes:
        case_name: case name.
        duration_s: simulated duration of each run (s).
        settle_s: start of the statistics window (s).
        dts_s: time steps, coarse to fine (s).
        wall_s: wall-clock stepping time of each run (s); ``nan`` for diverged runs.
        diverged: divergence message of each run, ``None`` when it completed.
        metrics: metric names, in table order.
        values: ``values[i][j]`` = metric ``j`` at ``dts_s[i]``; ``nan`` for diverged runs.
        changes_pct: ``changes_pct[k][j]`` = relative change (%) of metric ``j`` from
            ``dts_s[k]`` to ``dts_s[k + 1]``.
        passed: ``passed[k][j]``: refinement ``k`` changed metric ``j`` by less than the
            tolerance (or by less than its absolute floor).
        tolerance_pct: the relative tolerance (%).
        nonconverged_steps: steps of each run's window accepted without convergence
            (-1 for diverged runs).
        nonconverged_fraction: their share of the window; ``nan`` for diverged runs.
        max_correction_ratio: largest final Newton correction ratio of each run's window
            (≤ 1 converged); ``nan`` for diverged runs.
        window_halves_pct: for each run, ``(metric, change %)`` between the first and second
            half of its own window (the stationarity check's metrics): the sampling noise of
            a chaotic run, against which a change between time steps is read; empty for a
            diverged run or a window too short to split.
        errors: ``errors[i][j]`` = batch-means standard error of metric ``j`` at ``dts_s[i]``
            (its unit; ``nan`` where the metric has none).
        noise_pct: ``noise_pct[k][j]`` = :data:`NOISE_SIGMAS` standard errors of the change of
            refinement ``k`` (both runs' errors combined), relative to the finer value (%).
        within_noise: ``within_noise[k][j]``: the change failed the tolerance but is below
            ``noise_pct`` (no discretisation effect can be told from the sampling noise).
        info: ``info[j]``: metric ``j`` is shown, not judged (:data:`INFO_SUFFIXES`).
        members: runs per time step (the ensemble's size; 1: a single run).
        member_values: ``member_values[i][m][j]`` = metric ``j`` of member ``m`` at
            ``dts_s[i]`` (empty for a diverged time step); ``values`` holds their means.
    """

    case_name: str
    duration_s: float
    settle_s: float
    dts_s: tuple[float, ...]
    wall_s: tuple[float, ...]
    diverged: tuple[str | None, ...]
    metrics: tuple[str, ...]
    values: tuple[tuple[float, ...], ...]
    changes_pct: tuple[tuple[float, ...], ...]
    passed: tuple[tuple[bool, ...], ...]
    tolerance_pct: float = TOLERANCE_PCT
    nonconverged_steps: tuple[int, ...] = ()
    nonconverged_fraction: tuple[float, ...] = ()
    window_halves_pct: tuple[tuple[tuple[str, float], ...], ...] = ()
    max_correction_ratio: tuple[float, ...] = ()
    errors: tuple[tuple[float, ...], ...] = ()
    noise_pct: tuple[tuple[float, ...], ...] = ()
    within_noise: tuple[tuple[bool, ...], ...] = ()
    info: tuple[bool, ...] = ()
    members: int = 1
    member_values: tuple[tuple[tuple[float, ...], ...], ...] = ()

    @property
    def refinement_passed(self) -> tuple[bool, ...]:
        """Per refinement: both runs completed and every metric passed."""
        return tuple(
            all(row) and self.diverged[k] is None and self.diverged[k + 1] is None
            for k, row in enumerate(self.passed)
        )

    @property
    def converged(self) -> bool:
        """Every refinement passed for every metric (and no run diverged)."""
        return bool(self.passed) and all(self.refinement_passed)

    @property
    def converged_within_noise(self) -> bool:
        """Every metric of every refinement passed or changed by less than its noise."""
        if not self.passed or any(d is not None for d in self.diverged):
            return False
        if not self.within_noise:
            return self.converged
        return all(
            p or w
            for row_p, row_w in zip(self.passed, self.within_noise, strict=True)
            for p, w in zip(row_p, row_w, strict=True)
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe dict (nan / inf → ``None``)."""

        def clean(v: float) -> float | None:
            return v if math.isfinite(v) else None

        return {
            "case": self.case_name,
            "duration_s": self.duration_s,
            "settle_s": self.settle_s,
            "dts_s": list(self.dts_s),
            "wall_s": [clean(w) for w in self.wall_s],
            "diverged": list(self.diverged),
            "tolerance_pct": self.tolerance_pct,
            "values": {
                m: [clean(row[j]) for row in self.values] for j, m in enumerate(self.metrics)
            },
            "changes_pct": {
                m: [clean(row[j]) for row in self.changes_pct] for j, m in enumerate(self.metrics)
            },
            "refinement_passed": list(self.refinement_passed),
            "nonconverged_steps": list(self.nonconverged_steps),
            "nonconverged_fraction": [clean(f) for f in self.nonconverged_fraction],
            "max_correction_ratio": [clean(r) for r in self.max_correction_ratio],
            "window_halves_pct": [{m: clean(c) for m, c in run} for run in self.window_halves_pct],
            "errors": {
                m: [clean(row[j]) for row in self.errors] for j, m in enumerate(self.metrics)
            },
            "noise_pct": {
                m: [clean(row[j]) for row in self.noise_pct] for j, m in enumerate(self.metrics)
            },
            "within_noise": {
                m: [row[j] for row in self.within_noise] for j, m in enumerate(self.metrics)
            },
            "info": [m for m, i in zip(self.metrics, self.info, strict=True) if i],
            "members": self.members,
            "member_values": {
                m: [[clean(member[j]) for member in run] for run in self.member_values]
                for j, m in enumerate(self.metrics)
            },
            "converged": self.converged,
            "converged_within_noise": self.converged_within_noise,
        }


def run_convergence(
    case: Case,
    duration_s: float,
    dts: Sequence[float] | None = None,
    rpm: float | None = None,
    wob_n: float | None = None,
    settle_s: float | None = None,
    progress: bool = False,
    members: int = 1,
    workers: int = 1,
) -> ConvergenceReport:
    """Rerun a case at each time step and compare indicators between successive refinements.

    Args:
        case: the case.
        duration_s: simulated duration of each run (s).
        dts: time steps (s), coarse to fine, each a whole number of ns; ``None`` uses
            ``(dt, dt/2, dt/4)`` with the case's dt (refused if dt/4 is not whole ns).
        rpm: surface speed setpoint (rev/min); ``None`` uses the case's.
        wob_n: weight-on-bit setpoint (N); ``None`` uses the case's.
        settle_s: start of the statistics window (s); ``None`` uses the headless rule
            ``min(statistics_start_s, duration / 2)``.
        progress: show a progress bar per run (only on a terminal, one worker).
        members: runs per time step (≥ 1): member m's gravity is scaled by
            ``1 + m·ENSEMBLE_PERTURBATION`` (:func:`member_case`), and each metric is the
            members' mean with the ensemble's standard error (:func:`ensemble_metrics`).
        workers: processes running the members and time steps in parallel (≥ 1; 1 runs
            them in this process).

    Returns:
        The :class:`ConvergenceReport`. A run that diverges is recorded (``diverged``) and its
        values are ``nan``; the refinements involving it fail.

    Raises:
        CaseError: if fewer than two dts are given, a dt is not a whole number of ns, the
            window would start outside the run, or ``members`` / ``workers`` is below 1.
    """
    if members < 1:
        raise CaseError("<convergence>", "members", f"must be at least 1, got {members}")
    if workers < 1:
        raise CaseError("<convergence>", "workers", f"must be at least 1, got {workers}")
    if dts is None:
        base_ns = int(case.solver.dt_ns)
        dts = (base_ns * 1e-9, base_ns * 0.5e-9, base_ns * 0.25e-9)
    dts_ns = [checked_dt_ns(float(dt)) for dt in dts]
    if len(dts_ns) < 2:
        raise CaseError("<convergence>", "dts", "a convergence study needs at least two time steps")
    if settle_s is None:
        settle_s = default_settle_s(case, duration_s)
    elif not 0.0 <= settle_s < duration_s:
        raise CaseError(
            "<convergence>",
            "settle_s",
            f"the statistics window must start within the run: 0 <= settle < duration "
            f"({duration_s:g} s), got {settle_s:g} s",
        )

    tasks = [
        (case_with_dt(case, dt_ns * 1e-9), member) for dt_ns in dts_ns for member in range(members)
    ]
    runs = _run_members(
        [member_case(c, m) for c, m in tasks], duration_s, rpm, wob_n, settle_s, progress, workers
    )
    all_metrics: list[dict[str, float] | None] = []
    walls: list[float] = []
    diverged: list[str | None] = []
    unconverged: list[int] = []
    fractions: list[float] = []
    ratios: list[float] = []
    halves: list[tuple[tuple[str, float], ...]] = []
    run_errors: list[dict[str, float]] = []
    member_values: list[tuple[dict[str, float], ...]] = []
    for i in range(len(dts_ns)):
        group = runs[i * members : (i + 1) * members]
        failed = next((r.diverged for r in group if r.diverged is not None), None)
        if failed is not None:
            run_errors.append({})
            all_metrics.append(None)
            walls.append(math.nan)
            diverged.append(failed)
            unconverged.append(-1)
            fractions.append(math.nan)
            ratios.append(math.nan)
            halves.append(())
            member_values.append(())
            continue
        completed = [r.metrics for r in group if r.metrics is not None]
        mean, error = ensemble_metrics(completed, [r.errors for r in group])
        all_metrics.append(mean)
        run_errors.append(error)
        member_values.append(tuple(completed))
        unconverged.append(sum(r.unconverged for r in group))
        fractions.append(sum(r.fraction for r in group) / len(group))
        ratios.append(max(r.ratio for r in group))
        worst: dict[str, float] = {}
        for r in group:
            for name, change in r.halves:
                worst[name] = max(worst.get(name, change), change)
        halves.append(tuple(worst.items()))
        walls.append(sum(r.wall_s for r in group))
        diverged.append(None)

    names: list[str] = []
    for m in all_metrics:
        if m is not None:
            names = list(m)
            break
    values = tuple(
        tuple(math.nan if m is None else m.get(n, math.nan) for n in names) for m in all_metrics
    )
    errors = tuple(tuple(e.get(n, math.nan) for n in names) for e in run_errors)
    info = tuple(n.endswith(INFO_SUFFIXES) for n in names)
    changes: list[tuple[float, ...]] = []
    passed: list[tuple[bool, ...]] = []
    noise: list[tuple[float, ...]] = []
    in_noise: list[tuple[bool, ...]] = []
    for k in range(len(values) - 1):
        row_c: list[float] = []
        row_p: list[bool] = []
        row_n: list[float] = []
        row_w: list[bool] = []
        for j, name in enumerate(names):
            verdict = judge_change(
                name, values[k][j], values[k + 1][j], errors[k][j], errors[k + 1][j]
            )
            row_c.append(verdict.change_pct)
            row_p.append(verdict.passed)
            row_n.append(verdict.noise_pct)
            row_w.append(verdict.within_noise)
        changes.append(tuple(row_c))
        passed.append(tuple(row_p))
        noise.append(tuple(row_n))
        in_noise.append(tuple(row_w))
    return ConvergenceReport(
        case_name=str(case.name),
        duration_s=float(duration_s),
        settle_s=float(settle_s),
        dts_s=tuple(ns * 1e-9 for ns in dts_ns),
        wall_s=tuple(walls),
        diverged=tuple(diverged),
        metrics=tuple(names),
        values=values,
        changes_pct=tuple(changes),
        passed=tuple(passed),
        nonconverged_steps=tuple(unconverged),
        nonconverged_fraction=tuple(fractions),
        max_correction_ratio=tuple(ratios),
        window_halves_pct=tuple(halves),
        errors=errors,
        noise_pct=tuple(noise),
        within_noise=tuple(in_noise),
        info=info,
        members=members,
        member_values=tuple(
            tuple(tuple(m.get(n, math.nan) for n in names) for m in run) for run in member_values
        ),
    )


@dataclass(frozen=True, slots=True)
class ChangeVerdict:
    """One metric between two time steps.

    Attributes:
        change_pct: :func:`relative_change_pct` (%).
        passed: below the tolerance or the metric's absolute floor (always, for a metric
            that is shown, not judged).
        noise_pct: :data:`NOISE_SIGMAS` standard errors of the difference relative to the
            finer value (%); ``nan`` without errors.
        within_noise: not passed, but the change is below ``noise_pct``.
    """

    change_pct: float
    passed: bool
    noise_pct: float
    within_noise: bool


def judge_change(
    name: str, coarse: float, fine: float, coarse_error: float, fine_error: float
) -> ChangeVerdict:
    """Judge one metric's change between a time step and the next finer one.

    Args:
        name: the metric's name (its kind picks the absolute floor; :data:`INFO_SUFFIXES`
            are not judged).
        coarse: value at the larger dt (metric's unit).
        fine: value at the smaller dt.
        coarse_error: batch-means standard error of ``coarse`` (``nan`` when none).
        fine_error: the same of ``fine``.

    Returns:
        The :class:`ChangeVerdict`.
    """
    pct = relative_change_pct(coarse, fine)
    ok = math.isfinite(pct) and pct < TOLERANCE_PCT
    if not ok and math.isfinite(coarse) and math.isfinite(fine):
        ok = abs(fine - coarse) < _floor(name)
    sigma = math.hypot(coarse_error, fine_error)
    band = 100.0 * NOISE_SIGMAS * sigma / abs(fine) if fine != 0.0 else math.nan
    info = name.endswith(INFO_SUFFIXES)
    noisy = not ok and not info and math.isfinite(band) and pct < band
    return ChangeVerdict(pct, bool(ok or info), band, bool(noisy))


def _with_batch_values(
    metrics: dict[str, float], batch_values: dict[str, float], point_names: Sequence[str]
) -> dict[str, float]:
    """The run's metrics with each point's mean 1 s peak after its window peak."""
    out: dict[str, float] = {}
    for name, value in metrics.items():
        out[name] = value
        point = name.removesuffix(".peak_lat_g")
        if point != name and point in point_names:
            out[f"{point}.peak_1s_lat_g"] = batch_values.get(f"{point}.peak_1s_lat_g", math.nan)
    return out


def _cell(v: float, spec: str = ".5g") -> str:
    """Format a value compactly (``n/a`` for nan / inf)."""
    if not math.isfinite(v):
        return "n/a"
    return format(v, spec)


def format_convergence(report: ConvergenceReport) -> str:
    """A table of the study; the last line is the report as one JSON object.

    Args:
        report: the convergence report.

    Returns:
        Multi-line text: one line per dt (wall time, steps accepted without convergence and
        the largest correction ratio), one row per metric with its value at each dt and the
        change (%) of each refinement marked ``ok`` / ``FAIL``, then a verdict line, then the
        JSON line.
    """
    lines = [
        f"case {report.case_name!r}: {report.duration_s:g} s per run, statistics from "
        f"{report.settle_s:g} s, tolerance {report.tolerance_pct:g} % "
        f"(made at commit {source_revision()})",
    ]
    if report.members > 1:
        lines.append(
            f"  ensemble: {report.members} runs per dt (gravity x (1 + m x "
            f"{ENSEMBLE_PERTURBATION:g}), m = 0..{report.members - 1}); values are the members' "
            "means, errors the larger of the batch-means and the between-member estimate; "
            "wall and unconverged steps are the members' sums, the window halves their worst"
        )
    for k, (dt, wall, div) in enumerate(
        zip(report.dts_s, report.wall_s, report.diverged, strict=True)
    ):
        tail = f"DIVERGED: {div}" if div is not None else f"wall {wall:.2f} s"
        if div is None and k < len(report.nonconverged_steps):
            tail += (
                f", {report.nonconverged_steps[k]} steps not converged "
                f"({_cell(100.0 * report.nonconverged_fraction[k], '.3g')} %), largest "
                f"correction ratio {_cell(report.max_correction_ratio[k], '.3g')}"
            )
        lines.append(f"  dt {dt * 1e6:g} us: {tail}")
        if k < len(report.window_halves_pct) and report.window_halves_pct[k]:
            noise = ", ".join(f"{m} {_cell(c, '.3g')}" for m, c in report.window_halves_pct[k])
            lines.append(f"    window halves differ by (%): {noise}")
    dt_heads = [f"dt={dt * 1e6:g}us" for dt in report.dts_s]
    ch_heads = [
        f"{a * 1e6:g}->{b * 1e6:g} %"
        for a, b in zip(report.dts_s[:-1], report.dts_s[1:], strict=True)
    ]
    width = max([len("metric"), *(len(m) for m in report.metrics)])
    head = f"  {'metric':<{width}}" + "".join(f"{h:>14}" for h in dt_heads)
    head += "".join(f"{h:>26}" for h in ch_heads)
    lines.append(head)
    for j, name in enumerate(report.metrics):
        row = f"  {name:<{width}}" + "".join(f"{_cell(v[j]):>14}" for v in report.values)
        for k in range(len(report.changes_pct)):
            pct = report.changes_pct[k][j]
            band = report.noise_pct[k][j] if report.noise_pct else math.nan
            if report.info and report.info[j]:
                mark = "info"
            elif report.passed[k][j]:
                mark = "ok"
            elif report.within_noise and report.within_noise[k][j]:
                mark = "noise"
            else:
                mark = "FAIL"
            noise = f" (±{_cell(band, '.2g')})" if math.isfinite(band) else ""
            row += f"{_cell(pct, '.3g') + noise + ' ' + mark:>26}"
        lines.append(row)
    if report.converged:
        verdict = "CONVERGED"
    elif report.converged_within_noise:
        count = sum(sum(row) for row in report.within_noise)
        verdict = (
            f"CONVERGED WITHIN SAMPLING NOISE ({count} changes above {report.tolerance_pct:g} % "
            f"but below {NOISE_SIGMAS:g} standard errors of the difference, shown as ±)"
        )
    else:
        verdict = "NOT CONVERGED"
    marks = []
    for k, ok in enumerate(report.refinement_passed):
        completed = report.diverged[k] is None and report.diverged[k + 1] is None
        noisy = (
            completed
            and bool(report.within_noise)
            and all(p or w for p, w in zip(report.passed[k], report.within_noise[k], strict=True))
        )
        marks.append("ok" if ok else "noise" if noisy else "FAIL")
    per = ", ".join(
        f"{a * 1e6:g}->{b * 1e6:g} us {mark}"
        for a, b, mark in zip(report.dts_s[:-1], report.dts_s[1:], marks, strict=True)
    )
    lines.append(f"{verdict} ({per})")
    lines.append(json.dumps(report.to_dict(), allow_nan=False))
    return "\n".join(lines)
