"""Run statistics: the indicators drilling engineers read off a run (MODEL.md §8).

Accumulated at the full solver rate (never from decimated telemetry), so RMS values and shock
counts do not depend on publish rates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import NDArray

__all__ = [
    "G_M_S2",
    "SHOCK_THRESHOLDS_G",
    "PointStatistics",
    "RunStatistics",
    "StatisticsAccumulator",
    "stick_slip_severity",
]

G_M_S2 = 9.80665
"""Standard gravity (m/s²), used to express accelerations in g (ISO 80000-3)."""

SHOCK_THRESHOLDS_G: tuple[float, ...] = (5.0, 10.0, 25.0)
"""Lateral shock thresholds (g) counted per point; 25 g is a common MWD shock level."""

_WHIRL_SECTORS = 36


@numba.njit(cache=True, error_model="numpy")
def _accumulate_points(
    q: NDArray[np.float64],
    v: NDArray[np.float64],
    a: NDArray[np.float64],
    normal_force_n: NDArray[np.float64],
    nodes: NDArray[np.int64],
    thresholds: NDArray[np.float64],
    sum_sq: NDArray[np.float64],
    peak: NDArray[np.float64],
    above: NDArray[np.bool_],
    shocks: NDArray[np.int64],
    max_fc: NDArray[np.float64],
    contact_steps: NDArray[np.int64],
    sectors: NDArray[np.bool_],
    last_angle: NDArray[np.float64],
    backward: NDArray[np.int64],
) -> float:  # pragma: no cover
    for k in range(nodes.size):
        b = 6 * nodes[k]
        for j in range(3):
            sum_sq[k, j] += a[b + j] * a[b + j]
        lat = math.sqrt(a[b + 1] ** 2 + a[b + 2] ** 2)
        if lat > peak[k]:
            peak[k] = lat
        for j in range(thresholds.size):
            now = lat > thresholds[j]
            if now and not above[k, j]:
                shocks[k, j] += 1
            above[k, j] = now
        fc = normal_force_n[nodes[k]]
        if fc > max_fc[k]:
            max_fc[k] = fc
        if fc > 0.0:
            contact_steps[k] += 1
            angle = math.atan2(q[b + 2], q[b + 1])
            sector = int((angle + math.pi) / (2.0 * math.pi) * sectors.shape[1])
            sector = min(max(sector, 0), sectors.shape[1] - 1)
            sectors[k, sector] = True
            if not math.isnan(last_angle[k]):
                d = angle - last_angle[k]
                d = (d + math.pi) % (2.0 * math.pi) - math.pi
                if d * v[b + 3] < -1e-12:
                    backward[k] += 1
            last_angle[k] = angle
        else:
            last_angle[k] = math.nan
    best = 0.0
    for i in range(normal_force_n.size):
        if normal_force_n[i] > best:
            best = normal_force_n[i]
    return best


def stick_slip_severity(omega_min: float, omega_max: float, omega_mean: float) -> float:
    """Industry stick-slip index SSI = (max − min) / (2 · mean) of bit speed.

    Args:
        omega_min: minimum bit speed over the window (rad/s).
        omega_max: maximum bit speed over the window (rad/s).
        omega_mean: mean bit speed over the window (rad/s).

    Returns:
        The dimensionless SSI; ``nan`` when the mean speed is not positive.
    """
    if not omega_mean > 0.0:
        return math.nan
    return (omega_max - omega_min) / (2.0 * omega_mean)


@dataclass(frozen=True, slots=True)
class PointStatistics:
    """Indicators at one telemetry point.

    Attributes:
        name: telemetry point name.
        md_m: measured depth (m).
        rms_acceleration_m_s2: RMS of (axial, lateral y, lateral z) acceleration (m/s²).
        peak_lateral_acceleration_m_s2: largest resultant lateral acceleration (m/s²).
        shock_counts: ((threshold_g, count), ...): upward crossings of the resultant lateral
            acceleration through each threshold.
        max_contact_force_n: largest wall normal force at this node (N).
        contact_fraction: fraction of steps in wall contact.
        whirl_coverage: fraction of 10° sectors of the wall visited while in contact (0..1).
        backward_whirl_fraction: fraction of in-contact steps whose orbit turns against the
            string rotation.
    """

    name: str
    md_m: float
    rms_acceleration_m_s2: tuple[float, float, float]
    peak_lateral_acceleration_m_s2: float
    shock_counts: tuple[tuple[float, int], ...]
    max_contact_force_n: float
    contact_fraction: float
    whirl_coverage: float
    backward_whirl_fraction: float

    @property
    def rms_lateral_g(self) -> tuple[float, float]:
        """RMS lateral acceleration (y, z) in g."""
        return (
            self.rms_acceleration_m_s2[1] / G_M_S2,
            self.rms_acceleration_m_s2[2] / G_M_S2,
        )


@dataclass(frozen=True, slots=True)
class RunStatistics:
    """Indicators of a run (or of the window since the last reset).

    Attributes:
        sim_time_s: simulated time covered by the window (s).
        steps: solver steps in the window.
        points: per-point statistics, in case order.
        max_contact_force_n: largest wall normal force anywhere (N).
        mean_surface_torque_n_m: mean top-drive torque (N·m).
        mean_hook_load_n: mean hook load (N).
        mean_surface_wob_n: mean surface WOB (N).
        mean_wob_n: mean downhole WOB (N).
        mean_tob_n_m: mean torque on bit (N·m).
        mean_rop_m_s: mean rate of penetration (m/s).
        bit_speed_min_rad_s: minimum bit speed (rad/s).
        bit_speed_max_rad_s: maximum bit speed (rad/s).
        bit_speed_mean_rad_s: mean bit speed (rad/s).
        stick_slip_severity: (max − min) / (2 · mean) bit speed.
        stuck_fraction: fraction of steps with the bit stuck.
        off_bottom_fraction: fraction of steps with the bit off bottom.
        bounce_count: number of on-bottom → off-bottom transitions after first tagging bottom.
        axial_stick_fraction: fraction of steps with the string's axial motion stuck at the
            near-bit telemetry point (|axial velocity| below 1 mm/s while on bottom).
        nonconverged_steps: steps accepted at the iteration limit without meeting the test.
        refactorizations: Jacobian factorisations performed.
    """

    sim_time_s: float
    steps: int
    points: tuple[PointStatistics, ...]
    max_contact_force_n: float
    mean_surface_torque_n_m: float
    mean_hook_load_n: float
    mean_surface_wob_n: float
    mean_wob_n: float
    mean_tob_n_m: float
    mean_rop_m_s: float
    bit_speed_min_rad_s: float
    bit_speed_max_rad_s: float
    bit_speed_mean_rad_s: float
    stick_slip_severity: float
    stuck_fraction: float
    off_bottom_fraction: float
    bounce_count: int
    axial_stick_fraction: float
    nonconverged_steps: int
    refactorizations: int


class StatisticsAccumulator:
    """Accumulates :class:`RunStatistics` step by step at the full solver rate.

    Args:
        names: telemetry point names.
        md_m: telemetry point MDs (m).
        dt_s: solver step (s).
    """

    def __init__(self, names: tuple[str, ...], md_m: tuple[float, ...], dt_s: float) -> None:
        self._names = names
        self._md_m = md_m
        self._dt_s = dt_s
        self.reset()

    def reset(self) -> None:
        """Start a new window."""
        n = len(self._names)
        self._steps = 0
        self._sum_sq = np.zeros((n, 3))
        self._peak_lat = np.zeros(n)
        self._above = np.zeros((n, len(SHOCK_THRESHOLDS_G)), dtype=bool)
        self._shocks = np.zeros((n, len(SHOCK_THRESHOLDS_G)), dtype=np.int64)
        self._max_fc = np.zeros(n)
        self._contact_steps = np.zeros(n, dtype=np.int64)
        self._sectors = np.zeros((n, _WHIRL_SECTORS), dtype=bool)
        self._last_angle = np.full(n, np.nan)
        self._thresholds = np.asarray(SHOCK_THRESHOLDS_G) * G_M_S2
        self._backward_steps = np.zeros(n, dtype=np.int64)
        self._max_fc_all = 0.0
        self._sum_td_torque = 0.0
        self._sum_hook = 0.0
        self._sum_swob = 0.0
        self._sum_wob = 0.0
        self._sum_tob = 0.0
        self._sum_rop = 0.0
        self._omega_min = math.inf
        self._omega_max = -math.inf
        self._sum_omega = 0.0
        self._stuck_steps = 0
        self._off_steps = 0
        self._axial_stick_steps = 0
        self._bounces = 0
        self._was_on_bottom = False
        self._tagged = False
        self.nonconverged_steps = 0
        self.refactorizations = 0

    def add_state(
        self,
        q: np.ndarray,
        v: np.ndarray,
        a: np.ndarray,
        normal_force_n: np.ndarray,
        point_nodes: np.ndarray,
        *,
        td_torque_n_m: float,
        hook_load_n: float,
        surface_wob_n: float,
        wob_n: float,
        tob_n_m: float,
        rop_m_s: float,
        bit_omega_rad_s: float,
        on_bottom: bool,
        stuck: bool,
        near_bit_axial_velocity_m_s: float,
    ) -> None:
        """Add one accepted step.

        Args:
            q: displacements of all DOFs (n,).
            v: velocities (n,).
            a: accelerations (n,).
            normal_force_n: wall normal force per node (N).
            point_nodes: node index of each telemetry point.
            td_torque_n_m: top-drive torque (N·m).
            hook_load_n: hook load (N).
            surface_wob_n: surface WOB (N).
            wob_n: downhole WOB (N).
            tob_n_m: torque on bit (N·m).
            rop_m_s: rate of penetration (m/s).
            bit_omega_rad_s: bit rotation rate (rad/s).
            on_bottom: bit in contact with rock.
            stuck: bit in stick phase.
            near_bit_axial_velocity_m_s: axial velocity of the bit (m/s).
        """
        self._steps += 1
        self._max_fc_all = max(
            self._max_fc_all,
            _accumulate_points(
                q,
                v,
                a,
                normal_force_n,
                point_nodes,
                self._thresholds,
                self._sum_sq,
                self._peak_lat,
                self._above,
                self._shocks,
                self._max_fc,
                self._contact_steps,
                self._sectors,
                self._last_angle,
                self._backward_steps,
            ),
        )
        self._sum_td_torque += td_torque_n_m
        self._sum_hook += hook_load_n
        self._sum_swob += surface_wob_n
        self._sum_wob += wob_n
        self._sum_tob += tob_n_m
        self._sum_rop += rop_m_s
        if bit_omega_rad_s < self._omega_min:
            self._omega_min = bit_omega_rad_s
        if bit_omega_rad_s > self._omega_max:
            self._omega_max = bit_omega_rad_s
        self._sum_omega += bit_omega_rad_s
        self._stuck_steps += int(stuck)
        self._off_steps += int(not on_bottom)
        if on_bottom and abs(near_bit_axial_velocity_m_s) < 1e-3:
            self._axial_stick_steps += 1
        if on_bottom:
            self._tagged = True
        elif self._was_on_bottom and self._tagged:
            self._bounces += 1
        self._was_on_bottom = on_bottom

    def result(self) -> RunStatistics:
        """The statistics of the current window."""
        n = max(self._steps, 1)
        rms = np.sqrt(self._sum_sq / n)
        points = []
        for k, name in enumerate(self._names):
            contact = int(self._contact_steps[k])
            points.append(
                PointStatistics(
                    name=name,
                    md_m=self._md_m[k],
                    rms_acceleration_m_s2=(float(rms[k, 0]), float(rms[k, 1]), float(rms[k, 2])),
                    peak_lateral_acceleration_m_s2=float(self._peak_lat[k]),
                    shock_counts=tuple(
                        (g, int(self._shocks[k, j])) for j, g in enumerate(SHOCK_THRESHOLDS_G)
                    ),
                    max_contact_force_n=float(self._max_fc[k]),
                    contact_fraction=contact / n,
                    whirl_coverage=float(self._sectors[k].mean()),
                    backward_whirl_fraction=float(self._backward_steps[k]) / max(contact, 1),
                )
            )
        mean_omega = self._sum_omega / n
        omin = self._omega_min if self._steps else math.nan
        omax = self._omega_max if self._steps else math.nan
        return RunStatistics(
            sim_time_s=self._steps * self._dt_s,
            steps=self._steps,
            points=tuple(points),
            max_contact_force_n=self._max_fc_all,
            mean_surface_torque_n_m=self._sum_td_torque / n,
            mean_hook_load_n=self._sum_hook / n,
            mean_surface_wob_n=self._sum_swob / n,
            mean_wob_n=self._sum_wob / n,
            mean_tob_n_m=self._sum_tob / n,
            mean_rop_m_s=self._sum_rop / n,
            bit_speed_min_rad_s=omin,
            bit_speed_max_rad_s=omax,
            bit_speed_mean_rad_s=mean_omega,
            stick_slip_severity=stick_slip_severity(omin, omax, mean_omega),
            stuck_fraction=self._stuck_steps / n,
            off_bottom_fraction=self._off_steps / n,
            bounce_count=self._bounces,
            axial_stick_fraction=self._axial_stick_steps / n,
            nonconverged_steps=self.nonconverged_steps,
            refactorizations=self.refactorizations,
        )
