"""The whirl indicator: direction and frequency of the orbit of y + i z (core/whirl.py).

Closed forms: a circular orbit r e^{i 2π f t} turns 2π f T in T (forward when f has the sign
of the rotation), coherence 1; a pipe rocking on the wall, θ = θ0 sin(2π f t), turns by 0 net
(coherence 0). Physics: an imbalanced string spun at Ω whirls forward and synchronously
(the unbalance response, Genta, "Dynamics of Rotating Systems"; Jansen 1991).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from drill_sim_ros.core.model import DOF_PER_NODE
from drill_sim_ros.core.simulation import Simulation
from drill_sim_ros.core.statistics import StatisticsAccumulator
from drill_sim_ros.core.whirl import classify_whirl

DT_S = 2.5e-4


def _orbit_statistics(phase: np.ndarray, radius_m: float, spin_rad_s: float):
    """Run the compiled accumulator over an orbit at node 1; the point's statistics."""
    acc = StatisticsAccumulator(("p",), (100.0,), DT_S)
    n = 2 * DOF_PER_NODE
    q = np.zeros(n)
    v = np.zeros(n)
    a = np.zeros(n)
    v[DOF_PER_NODE + 3] = spin_rad_s
    for theta in phase:
        q[DOF_PER_NODE + 1] = radius_m * math.cos(theta)
        q[DOF_PER_NODE + 2] = radius_m * math.sin(theta)
        acc.add_state(
            q, v, a, np.zeros(2), np.array([1], dtype=np.int64), td_torque_n_m=0.0,
            hook_load_n=0.0, surface_wob_n=0.0, wob_n=0.0, tob_n_m=0.0, rop_m_s=0.0,
            bit_omega_rad_s=spin_rad_s, on_bottom=False, stuck=False,
            near_bit_axial_velocity_m_s=0.0, converged=True, correction_ratio=0.0,
        )  # fmt: skip
    return acc.result().points[0].whirl


@pytest.mark.parametrize(("f_hz", "spin", "expected"), [(2.0, 12.6, "forward"),
                                                         (-6.7, 12.6, "backward"),
                                                         (6.7, -12.6, "backward")])  # fmt: skip
def test_circular_orbit_reads_its_direction_and_frequency(
    f_hz: float, spin: float, expected: str
) -> None:
    t = DT_S * np.arange(8000)
    whirl = _orbit_statistics(2 * math.pi * f_hz * t, 0.01, spin)
    assert whirl.direction == expected
    assert whirl.frequency_hz == pytest.approx(abs(f_hz), rel=1e-3)
    assert whirl.coherence == pytest.approx(1.0, abs=1e-9)


def test_rocking_on_the_wall_and_resting_on_the_axis_are_not_whirl() -> None:
    t = DT_S * np.arange(8000)
    rocking = _orbit_statistics(math.pi + 0.3 * np.sin(2 * math.pi * 3.0 * t), 0.03, 6.3)
    assert rocking.direction == "none"
    assert rocking.coherence < 0.05
    centred = _orbit_statistics(2 * math.pi * 2.0 * t, 1e-4, 6.3)  # under 1 mm: not counted
    assert centred.direction == "none" and centred.counted_fraction == 0.0


def test_classify_refuses_nothing_counted() -> None:
    assert classify_whirl(0.0, 0.0, 0.0, 0, 100, DT_S).direction == "none"


def test_imbalanced_string_spun_at_2_rev_s_whirls_forward_synchronously(physics_case) -> None:
    """300 m vertical string, off bottom, e = 10 mm, spun up to 120 rpm: over the last
    second the point 5 m above the bottom reports forward whirl at the rotation frequency,
    2 Hz within 10 % (measured 2.0 Hz)."""
    case = physics_case(
        300.0,
        5.0,
        fluid_density_kg_m3=1200.0,
        added_mass_coefficient=1.0,
        overrides={
            "string.eccentricity_m": 0.01,
            "top_drive.ramp_rpm_per_s": 240.0,
            "operation.rpm": 0.0,
            "telemetry.points": [{"name": "near_bottom", "above_bit_m": 5.0}],
        },
    )
    sim = Simulation(case)
    sim.set_setpoints(rpm=120.0)
    sim.advance(round(1.0 / sim.dt_s))
    sim.reset_statistics()
    sim.advance(round(1.0 / sim.dt_s))
    whirl = sim.statistics().points[0].whirl
    assert whirl.direction == "forward"
    assert whirl.frequency_hz == pytest.approx(2.0, rel=0.1)
