"""The content of ``/diagnostics``: one builder for every producer (headless bags, the node).

Four statuses, ``hardware_id`` ``drill_sim``, every value a string (see ``docs/node.md``):

* ``drill_sim: real time`` — target and achieved real-time factor (the producer's own
  measurement: the node's pacing, a headless run's stepping time), sim time, stamp, steps,
  shares of the wall time; WARN when behind the target by more than 5 %;
* ``drill_sim: solver`` — the last step's Newton iterations and convergence, the statistics
  window's steps accepted without convergence (count and fraction) and largest final Newton
  correction ratio, refactorisations, dt; WARN when more than 0.1 % of the window's steps
  (:data:`~drill_sim_ros.core.statistics.NONCONVERGED_FRACTION_LIMIT`) were accepted without
  convergence, or the last step was; ERROR when diverged;
* ``drill_sim: drilling`` — stick-slip severity (statistics window and since the last
  diagnostics), stuck and axial-stick fractions, bounces, ROP, contacts, shocks, bit speed,
  WOB; WARN when SSI ≥ 1;
* ``drill_sim: setpoints`` — current setpoints, accepted / rejected counts, the last
  rejection; WARN for :data:`REJECTION_WARN_S` after a refusal.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from drill_sim_ros.core.statistics import NONCONVERGED_FRACTION_LIMIT
from drill_sim_ros.core.units import NS_PER_S, m_s_to_m_h

if TYPE_CHECKING:
    from drill_sim_ros.run.loop import RunLoop

__all__ = [
    "BEHIND_FRACTION",
    "REJECTION_WARN_S",
    "SSI_WARN",
    "STATUS_DRILLING",
    "STATUS_REAL_TIME",
    "STATUS_RIG",
    "STATUS_SETPOINTS",
    "STATUS_SOLVER",
    "DiagnosticStatus",
    "RealTimeStatus",
    "build_diagnostics",
]

DiagnosticStatus = tuple[str, int, str, dict[str, str]]
"""(name, level 0 OK / 1 WARN / 2 ERROR, message, key → value)."""

STATUS_REAL_TIME = "drill_sim: real time"
STATUS_SOLVER = "drill_sim: solver"
STATUS_DRILLING = "drill_sim: drilling"
STATUS_SETPOINTS = "drill_sim: setpoints"
STATUS_RIG = "drill_sim: rig"

REJECTION_WARN_S = 10.0
"""How long (wall s) a rejected setpoint keeps the setpoints status at WARN."""

BEHIND_FRACTION = 0.95
"""Below this fraction of the target factor the real-time status is WARN."""

SSI_WARN = 1.0
"""Stick-slip severity from which the drilling status is WARN (full stick-slip)."""

SHOCK_G = 25.0
"""The shock threshold counted in the drilling status (g)."""


@dataclass(frozen=True, slots=True)
class RealTimeStatus:
    """What the producer measured of its real-time behaviour.

    Attributes:
        target_real_time_factor: the target (0 = as fast as possible: headless runs).
        achieved_real_time_factor: sim time / wall time since the previous diagnostics.
        achieved_real_time_factor_total: sim time / wall time since the start.
        solver_share_of_wall: fraction of the wall time spent stepping.
        publish_share_of_wall: fraction of the wall time spent sampling and publishing /
            writing.
        paused: stepping is paused (the node's ``~/pause``).
        extra: the producer's own counters (the node: late / dropped ticks, lag resets).
    """

    target_real_time_factor: float
    achieved_real_time_factor: float
    achieved_real_time_factor_total: float
    solver_share_of_wall: float
    publish_share_of_wall: float
    paused: bool = False
    extra: Mapping[str, str] = field(default_factory=dict)


def _real_time(run: RunLoop, rt: RealTimeStatus) -> DiagnosticStatus:
    target = rt.target_real_time_factor
    window = rt.achieved_real_time_factor
    values = {
        "target_real_time_factor": f"{target:g}",
        "achieved_real_time_factor": f"{window:.4g}",
        "achieved_real_time_factor_total": f"{rt.achieved_real_time_factor_total:.4g}",
        "sim_time_s": f"{int(run.sim.time_ns) / NS_PER_S:.6f}",
        "stamp_s": f"{run.stamp_ns / NS_PER_S:.6f}",
        "paused": str(rt.paused).lower(),
        "steps": str(run.steps_done),
        **rt.extra,
        "solver_share_of_wall": f"{rt.solver_share_of_wall:.3f}",
        "publish_share_of_wall": f"{rt.publish_share_of_wall:.3f}",
    }
    if rt.paused:
        return (STATUS_REAL_TIME, 0, "paused", values)
    if target > 0 and math.isfinite(window) and window < BEHIND_FRACTION * target:
        return (
            STATUS_REAL_TIME,
            1,
            f"behind real time: achieved {window:.3g} of {target:g}",
            values,
        )
    return (STATUS_REAL_TIME, 0, "ok" if target > 0 else "as fast as possible", values)


def _solver_and_drilling(run: RunLoop) -> tuple[DiagnosticStatus, DiagnosticStatus]:
    sim = run.sim
    stats = sim.statistics()
    sample = sim.sample(peek=True)  # not a telemetry sample: the points' blocks go on
    solver_values = {
        "newton_iterations": str(sample.newton_iterations),
        "converged": str(bool(sample.converged)).lower(),
        "nonconverged_steps": str(stats.nonconverged_steps),
        "nonconverged_fraction": f"{stats.nonconverged_fraction:.4g}",
        "max_correction_ratio": f"{stats.max_correction_ratio:.4g}",
        "refactorizations": str(stats.refactorizations),
        "dt_s": f"{sim.dt_s:g}",
    }
    fraction = stats.nonconverged_fraction
    if run.diverged is not None:
        solver = (STATUS_SOLVER, 2, f"diverged: {run.diverged}", solver_values)
    elif fraction > NONCONVERGED_FRACTION_LIMIT:
        text = (
            f"{100.0 * fraction:.3g} % of the window's steps accepted without convergence "
            f"(limit {100.0 * NONCONVERGED_FRACTION_LIMIT:g} %)"
        )
        solver = (STATUS_SOLVER, 1, text, solver_values)
    elif not sample.converged:
        solver = (STATUS_SOLVER, 1, "last step accepted without convergence", solver_values)
    else:
        solver = (STATUS_SOLVER, 0, "ok", solver_values)
    shocks = sum(dict(p.shock_counts).get(SHOCK_G, 0) for p in stats.points)
    drilling_values = {
        "stick_slip_severity": f"{stats.stick_slip_severity:.4g}",
        "stick_slip_severity_window": f"{run.take_bit_speed_severity():.4g}",
        "stuck_fraction": f"{stats.stuck_fraction:.4g}",
        "axial_stick_fraction": f"{stats.axial_stick_fraction:.4g}",
        "bounce_count": str(stats.bounce_count),
        "rop_m_h": f"{m_s_to_m_h(stats.mean_rop_m_s):.4g}",
        "shocks_over_25g": str(shocks),
        "contact_count": str(sample.contact_count),
        "max_contact_force_n": f"{sample.max_contact_force_n:.6g}",
        "on_bottom": str(bool(sample.bit.on_bottom)).lower(),
        "bit_speed_rad_s": f"{sample.bit.angular_velocity_rad_s:.6g}",
        "wob_n": f"{sample.bit.wob_n:.6g}",
        "statistics_window_s": f"{stats.sim_time_s:.3f}",
    }
    for p in stats.points:  # the orbit of y + i z over the window (core/whirl.py)
        drilling_values[f"whirl_{p.name}"] = p.whirl.direction
        drilling_values[f"whirl_frequency_hz_{p.name}"] = f"{p.whirl.frequency_hz:.4g}"
    ssi = stats.stick_slip_severity
    if math.isfinite(ssi) and ssi >= SSI_WARN:
        drilling = (STATUS_DRILLING, 1, f"stick-slip (SSI {ssi:.2f})", drilling_values)
    else:
        drilling = (STATUS_DRILLING, 0, "ok", drilling_values)
    return solver, drilling


def _setpoints(run: RunLoop, now_ns: int) -> DiagnosticStatus:
    sim = run.sim
    values = {
        "rpm": f"{sim.rpm_setpoint:g}",
        "wob_n": f"{sim.wob_setpoint_n:g}",
        "accepted": str(run.accepted_count),
        "rejected": str(run.rejected_count),
    }
    rej = run.rejection
    if rej is not None:
        values.update(
            {
                "last_rejected_name": rej.name,
                "last_rejected_value": repr(rej.value),
                "last_rejected_reason": rej.reason,
                "last_rejected_source": rej.source,
                "last_rejected_stamp_s": f"{rej.stamp_ns / NS_PER_S:.6f}",
            }
        )
        if now_ns - rej.wall_ns < REJECTION_WARN_S * NS_PER_S:
            text = f"rejected {rej.name} = {rej.value!r}: {rej.reason}"
            return (STATUS_SETPOINTS, 1, text, values)
    return (STATUS_SETPOINTS, 0, "ok", values)


def build_diagnostics(
    run: RunLoop, real_time: RealTimeStatus, now_ns: int
) -> list[DiagnosticStatus]:
    """The five statuses of the run now.

    Reading the drilling statistics starts a new period for ``stick_slip_severity_window``.
    When the solver has diverged and its state can no longer be read, the solver status
    still reports the divergence (ERROR) and the unreadable statuses are left out.

    Args:
        run: the run loop.
        real_time: the producer's real-time measurement.
        now_ns: steady clock now (ns), for how long a rejection stays WARN.

    Returns:
        ``[real time, solver, drilling, setpoints, rig]`` as ``(name, level, message,
        values)``; the rig's: the hole and string, the connection in progress and the last one
        refused (WARN for :data:`REJECTION_WARN_S` after it).
    """
    real = _real_time(run, real_time)
    try:
        solver, drilling = _solver_and_drilling(run)
    except Exception:
        if run.diverged is None:
            raise
        # The diverged state may be unusable: still record the error.
        return [real, (STATUS_SOLVER, 2, f"diverged: {run.diverged}", {})]
    return [real, solver, drilling, _setpoints(run, now_ns), _rig(run, now_ns)]


def _rig(run: RunLoop, now_ns: int) -> DiagnosticStatus:
    sim = run.sim
    bit = sim.bit_state
    phase = run.connection_phase
    values = {
        "hole_depth_m": f"{bit.hole_depth_m:.4f}",
        "planned_td_m": f"{sim.case.well.survey.total_depth_m:g}",
        "string_length_m": f"{sim.string_length_m:.3f}",
        "top_drive_travel_m": f"{sim.top_md_m:.3f}",
        "stand_length_m": f"{sim.case.connection.stand_length_m:g}",
        "connection": phase.value,
        "connections": str(run.connections),
        "auto_connect": str(run.auto_connect).lower(),
    }
    if run.at_planned_td:
        values["at_planned_td"] = "true"
    refusal = run.connection_refusal
    if run.at_planned_td:
        planned = sim.case.well.survey.total_depth_m
        return (STATUS_RIG, 1, f"at the planned TD ({planned:g} m MD): picked up", values)
    if refusal is not None:
        values["last_connection_refused"] = refusal.reason
        if now_ns - run.connection_refusal_wall_ns < REJECTION_WARN_S * NS_PER_S:
            return (STATUS_RIG, 1, f"connection refused: {refusal.reason}", values)
    if phase.value != "none":
        return (STATUS_RIG, 0, f"connection: {phase.value}", values)
    return (STATUS_RIG, 0, "ok", values)
