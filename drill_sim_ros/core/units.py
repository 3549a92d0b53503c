"""Unit conversions at the edges (case files, CLI, plots, reports): the only place they live.

Everything inside the solver is SI (m, s, kg, N, rad); names carry the unit (``wob_n``,
``omega_rad_s``). These helpers convert to and from the units people read and type.
"""

from __future__ import annotations

import math

__all__ = [
    "G_M_S2",
    "M_S_TO_M_H",
    "NS_PER_S",
    "N_PER_KN",
    "RAD_S_PER_RPM",
    "RPM_PER_RAD_S",
    "acceleration_g",
    "dt_to_ns",
    "kn_to_n",
    "m_s_to_m_h",
    "n_to_kn",
    "rad_s_to_rpm",
    "rpm_to_rad_s",
]

G_M_S2 = 9.80665
"""Standard gravity (m/s²), the unit ``g`` of accelerations and shock thresholds (CGPM 1901)."""

RAD_S_PER_RPM = 2.0 * math.pi / 60.0
"""rad/s per rev/min."""

RPM_PER_RAD_S = 60.0 / (2.0 * math.pi)
"""rev/min per rad/s."""

N_PER_KN = 1000.0
"""N per kN."""

M_S_TO_M_H = 3600.0
"""m/h per m/s (rate of penetration)."""

NS_PER_S = 1_000_000_000
"""Nanoseconds per second (stamps and the simulation clock are integer ns)."""


def rpm_to_rad_s(rpm: float) -> float:
    """Rotation speed: rev/min → rad/s.

    Computed as rpm · 2π / 60 (not rpm · RAD_S_PER_RPM): the order the solver's setpoints have
    always used, so results stay identical to the last bit.
    """
    return rpm * 2.0 * math.pi / 60.0


def rad_s_to_rpm(omega_rad_s: float) -> float:
    """Rotation speed: rad/s → rev/min."""
    return omega_rad_s * RPM_PER_RAD_S


def kn_to_n(force_kn: float) -> float:
    """Force: kN → N."""
    return force_kn * N_PER_KN


def n_to_kn(force_n: float) -> float:
    """Force: N → kN."""
    return force_n / N_PER_KN


def m_s_to_m_h(speed_m_s: float) -> float:
    """Rate of penetration: m/s → m/h."""
    return speed_m_s * M_S_TO_M_H


def acceleration_g(acceleration_m_s2: float) -> float:
    """Acceleration: m/s² → multiples of standard gravity g."""
    return acceleration_m_s2 / G_M_S2


def dt_to_ns(dt_s: float) -> int | None:
    """A time step as whole nanoseconds, or None when it is not a whole number of ns.

    The simulation clock is an integer step count × integer ns (stamps never drift), so every
    time step must be a whole number of nanoseconds. The test allows 1e-6 relative round-off
    of the decimal input (2.5e-4 s is 250000.00000000003 ns in binary).

    Args:
        dt_s: time step (s).

    Returns:
        The step in ns (≥ 1), or None when ``dt_s`` is not positive, finite and whole in ns.
    """
    if not (math.isfinite(dt_s) and dt_s > 0.0):
        return None
    nanoseconds = dt_s * 1e9
    whole = round(nanoseconds)
    if whole < 1 or abs(nanoseconds - whole) > 1e-6 * nanoseconds:
        return None
    return int(whole)
