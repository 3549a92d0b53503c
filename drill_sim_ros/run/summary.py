"""What a run did and what it found: :class:`RunSummary`, its text and its JSON form.

Every run ends in one: ``drill-sim simulate`` (headless), the node on exit, ``drill-sim demo``,
each sweep point. :func:`summarize` builds it from a :class:`~drill_sim_ros.run.loop.RunLoop`;
the stop reason is typed (:class:`StopReason`).
"""

from __future__ import annotations

import enum
import math
from collections.abc import Sequence
from dataclasses import dataclass, fields, is_dataclass
from typing import TYPE_CHECKING, Any

from drill_sim_ros.core.statistics import NONCONVERGED_FRACTION_LIMIT
from drill_sim_ros.core.units import (
    acceleration_g,
    m_s_to_m_h,
    n_to_kn,
    rad_s_to_rpm,
)
from drill_sim_ros.run.stationarity import Stationarity, WindowBatch

if TYPE_CHECKING:
    from drill_sim_ros.core.statistics import RunStatistics
    from drill_sim_ros.run.loop import RunLoop

__all__ = [
    "CANNOT_DRILL_ROP_M_S",
    "RunSummary",
    "StopReason",
    "drilling_verdict",
    "format_summary",
    "summarize",
    "summary_to_dict",
]


class StopReason(enum.Enum):
    """Why a run ended."""

    COMPLETED = "completed"
    """A headless run stepped its whole duration."""
    DURATION_REACHED = "duration reached"
    """The node reached its ``duration_s``."""
    INTERRUPTED = "interrupted"
    """Stopped from outside: Ctrl-C, SIGINT / SIGTERM, a shut-down context, a wall limit."""
    DIVERGED = "diverged"
    """The solver diverged."""


@dataclass(frozen=True, slots=True)
class RunSummary:
    """What a run did and what it found.

    Attributes:
        case_name: name of the case that was run.
        sim_time_s: simulated time covered by the run (s).
        wall_time_s: wall-clock time spent stepping (s); excludes model build / static solve.
        real_time_factor: ``sim_time_s / wall_time_s`` (> 1 is faster than real time; the
            node: its achieved factor); ``nan`` when no wall time elapsed.
        steps: solver steps taken.
        dt_s: solver time step (s).
        n_nodes: mesh nodes.
        n_dofs: degrees of freedom.
        bag_path: directory of the recorded bag, or ``None`` when no bag was written.
        statistics: run statistics of the window after settling (see ``settle_s``).
        settle_s: run time at which the statistics window started (s).
        setup_time_s: wall-clock time to build the simulation (mesh, matrices, static
            equilibrium) (s).
        telemetry_samples: telemetry samples written or published.
        stop: why the run ended.
        stop_detail: the divergence message, the signal, ... ('' when there is none).
        stationarity: the statistics window's halves compared, or None when it is too short.
        batches: the window cut into equal parts for batch-means standard errors (only when
            asked for: ``drill-sim convergence``), else empty.
        hole_depth_m: the hole's depth at the end (m MD).
        drilled_m: new hole drilled in the run (m).
        string_length_m: the string's length at the end (m): a stand longer per connection.
        connections: connections made (back to drilling) in the run.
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
    settle_s: float = 0.0
    setup_time_s: float = 0.0
    telemetry_samples: int = 0
    stop: StopReason = StopReason.COMPLETED
    stop_detail: str = ""
    stationarity: Stationarity | None = None
    batches: tuple[WindowBatch, ...] = ()
    hole_depth_m: float = math.nan
    drilled_m: float = 0.0
    string_length_m: float = math.nan
    connections: int = 0

    @property
    def diverged(self) -> str | None:
        """The divergence message when the solver diverged, else None."""
        return self.stop_detail if self.stop is StopReason.DIVERGED else None

    @property
    def interrupted(self) -> bool:
        """Whether the run was stopped from outside."""
        return self.stop is StopReason.INTERRUPTED

    @property
    def stationary(self) -> bool | None:
        """Whether the statistics window is stationary (None: too short to tell)."""
        return None if self.stationarity is None else self.stationarity.stationary

    @property
    def settled(self) -> bool | None:
        """Whether the window's halves differ by no more than their sampling noise where
        they fail the 5 % rule (None: too short to tell)."""
        return None if self.stationarity is None else self.stationarity.settled


def summarize(
    run: RunLoop,
    *,
    case_name: str,
    stop: StopReason,
    stop_detail: str = "",
    bag_path: str | None = None,
    setup_time_s: float = 0.0,
    wall_time_s: float | None = None,
    real_time_factor: float | None = None,
    batches: int = 0,
) -> RunSummary:
    """The summary of a run so far.

    Args:
        run: the run loop.
        case_name: the case's name.
        stop: why it ended.
        stop_detail: the divergence message, the signal, ... .
        bag_path: the bag written, if any.
        setup_time_s: wall time of the simulation's build (s).
        wall_time_s: wall time to report (s); None = the run loop's stepping time.
        real_time_factor: factor to report; None = sim time / wall time.
        batches: cut the window into this many parts (``RunSummary.batches``); 0 = none.
    """
    sim = run.sim
    sim_s = run.stamp_ns * 1e-9
    wall = run.wall_s if wall_time_s is None else wall_time_s
    if real_time_factor is None:
        real_time_factor = sim_s / wall if wall > 0.0 else math.nan
    stats = sim.statistics()
    return RunSummary(
        case_name=case_name,
        sim_time_s=sim_s,
        wall_time_s=wall,
        real_time_factor=real_time_factor,
        steps=run.steps_done,
        dt_s=float(sim.dt_s),
        n_nodes=int(sim.n_nodes),
        n_dofs=int(sim.n_dofs),
        bag_path=bag_path,
        statistics=stats,
        settle_s=run.window_start_s,
        setup_time_s=setup_time_s,
        telemetry_samples=run.samples,
        stop=stop,
        stop_detail=stop_detail,
        stationarity=run.stationarity(stats),
        batches=run.window_batches(batches, stats) if batches >= 2 else (),
        hole_depth_m=float(sim.bit_state.hole_depth_m),
        drilled_m=float(sim.bit_state.hole_depth_m) - run.start_hole_depth_m,
        string_length_m=float(sim.string_length_m),
        connections=int(run.connections),
    )


def _fmt(value: float, spec: str = ".3f") -> str:
    """Format a float, writing ``n/a`` for nan / inf."""
    if value is None or not math.isfinite(value):
        return "n/a"
    return format(value, spec)


def _status_line(summary: RunSummary) -> str:
    stop = summary.stop
    if stop is StopReason.DIVERGED:
        return f"DIVERGED: {summary.stop_detail}"
    if stop is StopReason.INTERRUPTED:
        return "INTERRUPTED" + (f" ({summary.stop_detail})" if summary.stop_detail else "")
    if stop is StopReason.DURATION_REACHED:
        return "completed (duration reached)"
    return "completed"


def _stationarity_line(summary: RunSummary) -> str:
    s = summary.stationarity
    if s is None:
        return "  stationary: n/a (window too short to split)"
    worst = s.worst
    verdict = {"yes": "yes", "noise": "within noise", "no": "NO"}[s.verdict]
    tail = ""
    if worst is not None:
        noise = (
            f"noise {worst.noise_pct:.1f} %"
            if math.isfinite(worst.noise_pct)
            else "no noise estimate: halves under two 5 s batches"
        )
        tail = f"; largest change {worst.name} {_fmt(worst.change_pct, '.1f')} % ({noise})"
    return (
        f"  stationary: {verdict} (halves of {s.first_s:.3f} s / {s.second_s:.3f} s, "
        f"tolerance {s.tolerance_pct:g} % or the halves' noise{tail})"
    )


def format_summary(summary: RunSummary) -> str:
    """A short human-readable table of a run summary.

    Args:
        summary: the run summary.

    Returns:
        Multi-line text (no trailing newline): timing, the statistics window and whether it is
        stationary, per-point vibration indicators (RMS lateral acceleration y/z and peak
        resultant lateral acceleration in g, max contact force in kN, the share of the
        window's steps in wall contact), then surface / bit
        indicators in engineering units (kN, kN·m, m/h, rpm), and the solver's steps
        accepted without convergence (count and share of the window) with the largest final
        Newton correction ratio (≤ 1 converged).
    """
    st = summary.statistics
    lines: list[str] = []
    lines.append(f"case {summary.case_name!r}: {_status_line(summary)}")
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
    lines.append(_stationarity_line(summary))
    lines.append(
        f"  hole depth {summary.hole_depth_m:.2f} m MD (drilled {summary.drilled_m:.2f} m)   "
        f"string {summary.string_length_m:.2f} m   connections {summary.connections}"
    )
    if summary.bag_path is not None:
        lines.append(f"  bag: {summary.bag_path} ({summary.telemetry_samples} telemetry samples)")
    lines.append("")
    header = (
        f"  {'point':<12}{'MD m':>9}{'RMS y g':>10}{'RMS z g':>10}{'peak g':>9}{'max Fc kN':>11}"
        f"{'contact %':>11}  whirl"
    )
    lines.append(header)
    for p in st.points:
        ry, rz = p.rms_lateral_g
        lines.append(
            f"  {p.name:<12}{p.md_m:>9.1f}{_fmt(ry):>10}{_fmt(rz):>10}"
            f"{_fmt(acceleration_g(p.peak_lateral_acceleration_m_s2), '.2f'):>9}"
            f"{_fmt(n_to_kn(p.max_contact_force_n), '.2f'):>11}"
            f"{_fmt(100.0 * p.contact_fraction, '.1f'):>11}  {p.whirl.describe()}"
        )
    lines.append("")
    rows = [
        ("max contact force (kN)", _fmt(n_to_kn(st.max_contact_force_n), ".2f")),
        ("mean surface torque (kN·m)", _fmt(n_to_kn(st.mean_surface_torque_n_m), ".2f")),
        ("mean hook load (kN)", _fmt(n_to_kn(st.mean_hook_load_n), ".1f")),
        (
            "mean WOB surface / downhole (kN)",
            f"{_fmt(n_to_kn(st.mean_surface_wob_n), '.1f')} / "
            f"{_fmt(n_to_kn(st.mean_wob_n), '.1f')}",
        ),
        ("ROP (m/h)", _fmt(m_s_to_m_h(st.mean_rop_m_s), ".2f")),
        (
            "bit speed min / mean / max (rpm)",
            f"{_fmt(rad_s_to_rpm(st.bit_speed_min_rad_s), '.1f')} / "
            f"{_fmt(rad_s_to_rpm(st.bit_speed_mean_rad_s), '.1f')} / "
            f"{_fmt(rad_s_to_rpm(st.bit_speed_max_rad_s), '.1f')}",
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
        (
            "nonconverged steps (of the window)",
            f"{st.nonconverged_steps} ({_fmt(100.0 * st.nonconverged_fraction, '.3g')} %, "
            f"target <= {100.0 * NONCONVERGED_FRACTION_LIMIT:g} %)",
        ),
        ("largest Newton correction ratio (<= 1 converged)", _fmt(st.max_correction_ratio, ".3g")),
    ]
    if st.indefinite_matrices:
        rows.append(
            (
                "iteration matrices refused as indefinite (J0 used)",
                f"{st.indefinite_matrices} since the start",
            )
        )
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
        f"the bit is on bottom but does not drill (ROP {m_s_to_m_h(st.mean_rop_m_s):.2f} m/h "
        f"< 1): WOB {n_to_kn(st.mean_wob_n):.1f} kN is at or below the bit's frictional "
        "(wear-flat) limit"
    )


def _jsonable(value: Any) -> Any:
    """Convert dataclass-derived values to JSON-safe ones (nan / inf → ``None``)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, enum.Enum):
        return value.value
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    return value


def _dataclass_dict(obj: Any) -> dict[str, Any]:
    """Recursive dict of a (slots) dataclass instance."""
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
        Nested dict mirroring :class:`RunSummary` and :class:`RunStatistics` field names, the
        stop reason as its word, plus ``diverged`` (message or null), ``interrupted`` and
        ``stationary`` (true / false / null), ``settled`` (the same, with the halves'
        sampling noise allowed) and ``stationarity_verdict`` (``yes`` / ``noise`` / ``no`` /
        null); each compared metric carries its ``noise_pct`` and ``within_noise``.
    """
    out = _dataclass_dict(summary)
    out["diverged"] = summary.diverged
    out["interrupted"] = summary.interrupted
    out["stationary"] = summary.stationary
    out["settled"] = summary.settled
    out["stationarity_verdict"] = (
        None if summary.stationarity is None else summary.stationarity.verdict
    )
    if summary.stationarity is not None:
        metrics = out.get("stationarity", {}).get("metrics", [])
        for row, metric in zip(metrics, summary.stationarity.metrics, strict=False):
            row["within_noise"] = metric.within_noise
    return dict(_jsonable(out))
