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
from conftest import imbalanced_string_case

from drill_sim_ros.core.model import DOF_PER_NODE
from drill_sim_ros.core.simulation import Simulation
from drill_sim_ros.core.statistics import StatisticsAccumulator
from drill_sim_ros.core.whirl import classify_whirl

DT_S = 2.5e-4
SETTLE_S = 8.0
"""After the spin-up ramp, this long for its transient to die (e^{-α t / 2} with α = 2 s⁻¹)."""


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


def test_imbalanced_string_spun_at_2_rev_s_whirls_forward_synchronously() -> None:
    """300 m vertical string, off bottom, e = 10 mm, spun up to 120 rpm: over the last
    second the point 5 m above the bottom reports forward whirl at the rotation frequency,
    2 Hz within 10 % (measured 2.0 Hz)."""
    case = imbalanced_string_case(
        **{"telemetry.points": [{"name": "near_bottom", "above_bit_m": 5.0}]}
    )
    sim = Simulation(case)
    sim.set_setpoints(rpm=120.0)
    sim.advance(round(1.0 / sim.dt_s))
    sim.reset_statistics()
    sim.advance(round(1.0 / sim.dt_s))
    whirl = sim.statistics().points[0].whirl
    assert whirl.direction == "forward"
    assert whirl.frequency_hz == pytest.approx(2.0, rel=0.1)


def _rotating_shaft_closed_form(x_m, omega, ei, mass, steel, e, alpha, beta, length):
    """Forward synchronous whirl W(x) of a uniform shaft with uniform eccentricity e, pinned
    at x = 0 and clamped at x = L, with damping C = α M + β K — the exact solution of
    EI (1 + iβΩ) W'''' + m (−Ω² + iαΩ) W = m_s e Ω² (Euler–Bernoulli, rotating frame; the
    continuous Jeffcott rotor, e.g. Genta, "Dynamics of Rotating Systems", §4): a particular
    constant and A cos λx + B sin λx + C cosh λx + D sinh λx fitted to the four end
    conditions. Near the first critical it is the Jeffcott law e r² / (1 − r²) times the
    first mode's shape and participation."""
    lam = (mass * (omega**2 - 1j * alpha * omega) / (ei * (1 + 1j * beta * omega))) ** 0.25
    particular = steel * e * omega**2 / (mass * (-(omega**2) + 1j * alpha * omega))

    def row(x: float, derivative: int) -> list[complex]:
        c, s, ch, sh = np.cos(lam * x), np.sin(lam * x), np.cosh(lam * x), np.sinh(lam * x)
        rows = ([c, s, ch, sh], [-s, c, sh, ch], [-c, -s, ch, sh])
        return [v * lam**derivative for v in rows[derivative]]

    matrix = np.array([row(0.0, 0), row(0.0, 2), row(length, 0), row(length, 1)])
    rhs = np.array([-particular, 0.0, -particular, 0.0])
    a, b, c, d = np.linalg.solve(matrix, rhs)
    x = x_m
    return abs(a * np.cos(lam * x) + b * np.sin(lam * x) + c * np.cosh(lam * x)
               + d * np.sinh(lam * x) + particular)  # fmt: skip


@pytest.mark.parametrize("speed_ratio", [0.5, 1.5])
def test_imbalanced_span_whirls_with_the_rotating_shaft_amplitude(
    physics_case, stations, speed_ratio: float
) -> None:
    """A 20 m span of 127 mm pipe (no gravity, no fluid), pinned by the top drive's guide and
    clamped below by a full-gauge 0.5 m bit, e = 3 mm, spun up to r = Ω/ω₁ = 0.5 and 1.5 of
    its first critical ω₁ = (3.9266/L)² √(EI/m): the midspan's steady forward orbit radius
    equals the exact rotating-shaft amplitude within 3 % (measured +1.7 % at r = 0.5 and
    −0.8 % at 1.5: the bit clamps through its wall contacts, a little softer than a perfect
    clamp, so ω₁ sits slightly low) and
    the whirl indicator reads forward at the rotation frequency. Lateral damping 2 s⁻¹ plus
    the fluid's 30 N·s/m² (both in the closed form) so the spin-up transient dies within the
    run."""
    length, hole, alpha, e = 20.0, 0.2, 2.0, 0.003
    sections = [
        {"name": "shaft", "length_m": length, "outer_diameter_m": 0.127,
         "inner_diameter_m": 0.1086, "element_length_m": 1.0},
        {"name": "bit", "length_m": 0.5, "outer_diameter_m": hole, "inner_diameter_m": 0.05,
         "element_length_m": 0.25},
    ]  # fmt: skip
    case = physics_case(
        sections=sections,
        survey=stations((0, 0, 0), (length + 0.5, 0, 0)),
        overrides={
            "gravity_m_s2": 1e-6, "well.hole_diameter_m": hole,
            "damping.lateral_alpha_1_s": alpha, "top_drive.ramp_rpm_per_s": 20.0,
            "operation.rpm": 0.0, "string.eccentricity_m": e,
            "contact.mu_static": 0.0, "contact.mu_kinetic": 0.0,  # the bit is a bearing here
            "contact.bit_gauge_clearance_m": 0.0,  # full gauge: the bit clamps the span
            "telemetry.points": [{"name": "midspan", "md_m": length / 2}],
        },
    )  # fmt: skip
    sim = Simulation(case)
    section = sim.model.mesh.sections[0]
    ei, mass = section.ei_n_m2, section.lateral_mass_per_length_kg_m
    omega_1 = (3.9266 / length) ** 2 * math.sqrt(ei / mass)
    omega = speed_ratio * omega_1
    sim.set_setpoints(rpm=omega * 60.0 / (2.0 * math.pi))
    sim.advance(round((omega * 60 / (2 * math.pi) / 20.0 + SETTLE_S) / sim.dt_s))  # ramp, settle
    sim.reset_statistics()
    node = sim.telemetry_points[0].node_index
    radii = []
    for _ in range(100):
        sim.advance(round(0.01 / sim.dt_s))
        q = sim.state.q
        radii.append(math.hypot(q[6 * node + 1], q[6 * node + 2]))
    # the lateral damping per metre: mass-proportional α m plus the fluid's viscous c_f
    damping_1_s = alpha + case.fluid.lateral_damping_n_s_m2 / mass
    expected = _rotating_shaft_closed_form(
        float(sim.model.node_md_m[node]), omega, ei, mass, section.steel_mass_per_length_kg_m,
        e, damping_1_s, sim.model.stiffness_beta_s, length,
    )  # fmt: skip
    assert np.mean(radii) == pytest.approx(expected, rel=0.03)
    assert (max(radii) - min(radii)) < 0.03 * expected  # steady: a circle
    whirl = sim.statistics().points[0].whirl
    assert whirl.direction == "forward"
    assert whirl.frequency_hz == pytest.approx(omega / (2.0 * math.pi), rel=0.02)
