"""Time-step convergence study: rerun a case at successively smaller dt and compare indicators.

:func:`run_convergence` runs the same case at each time step of ``dts`` (default dt, dt/2, dt/4)
with :func:`~drill_sim_ros.app.headless.run_headless` (no bag), over the same duration and the same
statistics window (reset at ``settle_s``, same rule as ``drill-sim simulate``), and compares
between successive refinements:

* RMS lateral acceleration y and z and the peak lateral acceleration at each telemetry
  point (g), the lateral shock counts above each threshold (all points together),
* mean surface torque (N·m), mean hook load (N),
* bit speed range max − min (rad/s), stick-slip severity, stuck fraction, mean ROP (m/s).

Each run also reports how much the two halves of its own window differ (the stationarity
check's metrics): the sampling noise a change between time steps is to be read against.

The relative change of a refinement is ``|fine − coarse| / |fine|`` in %, the finer run being
the better estimate. A refinement "passes" for a metric when the change is below
:data:`TOLERANCE_PCT` (5 %) **or** the absolute change is below that metric's noise floor
(:data:`ABSOLUTE_FLOORS`), so that near-zero indicators (e.g. a bit-speed range of a few mrad/s
without stick-slip) do not fail on meaningless relative changes.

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
from drill_sim_ros.core.statistics import RunStatistics
from drill_sim_ros.core.units import acceleration_g, dt_to_ns
from drill_sim_ros.run.events import default_settle_s

if TYPE_CHECKING:
    from drill_sim_ros.core.case import Case


__all__ = [
    "ABSOLUTE_FLOORS",
    "TOLERANCE_PCT",
    "ConvergenceReport",
    "case_with_dt",
    "checked_dt_ns",
    "format_convergence",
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


def _floor(metric: str) -> float:
    """Absolute noise floor of a metric name (see :data:`ABSOLUTE_FLOORS`)."""
    if metric.endswith(("rms_lat_y_g", "rms_lat_z_g")):
        return ABSOLUTE_FLOORS["rms_lat_g"]
    if metric.endswith("peak_lat_g"):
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

    @property
    def refinement_passed(self) -> tuple[bool, ...]:
        """Per refinement: every metric passed."""
        return tuple(all(row) for row in self.passed)

    @property
    def converged(self) -> bool:
        """Every refinement passed for every metric (and no run diverged)."""
        return bool(self.passed) and all(self.refinement_passed)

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
            "converged": self.converged,
        }


def run_convergence(
    case: Case,
    duration_s: float,
    dts: Sequence[float] | None = None,
    rpm: float | None = None,
    wob_n: float | None = None,
    settle_s: float | None = None,
    progress: bool = False,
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
        progress: show a progress bar per run (only on a terminal).

    Returns:
        The :class:`ConvergenceReport`. A run that diverges is recorded (``diverged``) and its
        values are ``nan``; the refinements involving it fail.

    Raises:
        CaseError: if fewer than two dts are given, a dt is not a whole number of ns, or the
            window would start outside the run.
    """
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

    all_metrics: list[dict[str, float] | None] = []
    walls: list[float] = []
    diverged: list[str | None] = []
    unconverged: list[int] = []
    fractions: list[float] = []
    ratios: list[float] = []
    halves: list[tuple[tuple[str, float], ...]] = []
    for dt_ns in dts_ns:
        run_case = case_with_dt(case, dt_ns * 1e-9)
        try:
            summary = run_headless(
                run_case,
                duration_s,
                rpm=rpm,
                wob_n=wob_n,
                bag_path=None,
                progress=progress,
                settle_s=settle_s,
            )
        except SolverDivergedError as err:
            all_metrics.append(None)
            walls.append(math.nan)
            diverged.append(str(err))
            unconverged.append(-1)
            fractions.append(math.nan)
            ratios.append(math.nan)
            halves.append(())
            continue
        all_metrics.append(metrics_from_statistics(summary.statistics))
        unconverged.append(summary.statistics.nonconverged_steps)
        fractions.append(summary.statistics.nonconverged_fraction)
        ratios.append(summary.statistics.max_correction_ratio)
        window = summary.stationarity
        halves.append(
            () if window is None else tuple((m.name, m.change_pct) for m in window.metrics)
        )
        walls.append(summary.wall_time_s)
        diverged.append(None)

    names: list[str] = []
    for m in all_metrics:
        if m is not None:
            names = list(m)
            break
    values = tuple(
        tuple(math.nan if m is None else m.get(n, math.nan) for n in names) for m in all_metrics
    )
    changes: list[tuple[float, ...]] = []
    passed: list[tuple[bool, ...]] = []
    for k in range(len(values) - 1):
        row_c: list[float] = []
        row_p: list[bool] = []
        for j, name in enumerate(names):
            a, b = values[k][j], values[k + 1][j]
            pct = relative_change_pct(a, b)
            ok = math.isfinite(pct) and pct < TOLERANCE_PCT
            if not ok and math.isfinite(a) and math.isfinite(b):
                ok = abs(b - a) < _floor(name)
            row_c.append(pct)
            row_p.append(bool(ok))
        changes.append(tuple(row_c))
        passed.append(tuple(row_p))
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
    )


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
    head += "".join(f"{h:>18}" for h in ch_heads)
    lines.append(head)
    for j, name in enumerate(report.metrics):
        row = f"  {name:<{width}}" + "".join(f"{_cell(v[j]):>14}" for v in report.values)
        for k in range(len(report.changes_pct)):
            pct = report.changes_pct[k][j]
            mark = "ok" if report.passed[k][j] else "FAIL"
            row += f"{_cell(pct, '.3g') + ' ' + mark:>18}"
        lines.append(row)
    verdict = "CONVERGED" if report.converged else "NOT CONVERGED"
    per = ", ".join(
        f"{a * 1e6:g}->{b * 1e6:g} us {'ok' if ok else 'FAIL'}"
        for a, b, ok in zip(
            report.dts_s[:-1], report.dts_s[1:], report.refinement_passed, strict=True
        )
    )
    lines.append(f"{verdict} ({per})")
    lines.append(json.dumps(report.to_dict(), allow_nan=False))
    return "\n".join(lines)
