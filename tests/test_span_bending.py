"""Contact between the nodes bends the element: closed forms of a span on the wall.

Between its nodes an Euler–Bernoulli element deflects as the cubic Hermite interpolation of
its end displacements and slopes plus the clamped–clamped span's response to what loads it in
between. A span point at the middle therefore sits at its nodes' cubic, less its own gravity
sag w L⁴ / (384 EI), plus the push-back P L³ / (192 EI) of its wall force P (Roark's Formulas
for Stress and Strain, clamped–clamped beam: uniform load and central point load), and the
wall acts on it through k_c in series with that span (docs/model.md §4). References:

* a straight beam lying on a flat rigid wall under its own weight is straight: it touches along
  its length, carries its weight as a line load and no bending moment;
* a clamped span whose middle is pushed onto a wall at gap g below the axis by its weight:
  P = (w L⁴ / (384 EI) − g) / (L³ / (192 EI) + 1 / k_c), the middle at g + P / k_c, each clamp
  carrying (w L − P) / 2 and the end moment w L² / 12 − P L / 8.
"""

from __future__ import annotations

import numpy as np
import pytest

from drill_sim_ros.core.contact import span_compliance_m_n, span_points
from drill_sim_ros.core.model import HALF_BANDWIDTH, build_model
from drill_sim_ros.core.simulation import Simulation
from drill_sim_ros.core.static_equilibrium import solve_static
from drill_sim_ros.core.string_loads import section_load_map, section_loads

COLLAR = {"outer_diameter_m": 0.121, "inner_diameter_m": 0.057}
"""The paper's drill collar (Table 1): EI = 2.10×10⁶ N·m²."""


def _collar_section(length_m: float) -> list[dict[str, object]]:
    return [{"name": "collar", "length_m": length_m, "element_length_m": 10.0, **COLLAR}]


def test_a_collar_string_lying_in_a_horizontal_hole_rests_along_its_length(
    physics_case, stations
) -> None:
    """300 m of collars in mud in a horizontal 165 mm hole (22 mm clearance), 10 m elements
    with their mid-span points, the static start of ``Simulation``. Away from the guided top
    and the free bottom (MD 60–240 m) every node and every span point touches the wall with a
    penetration within its share of the weight (0 < δ ≤ w L / k_c), the contacts carry the
    weight (within 1 %) and the section's bending moment is below 2 % of w L² / 12. (With the
    points as rigid pads their sag proud of the chord — the model before the element bent
    under them — the points carried the string and the nodes hung 7 mm off the wall.)"""
    length = 300.0
    case = physics_case(
        sections=_collar_section(length),
        survey=stations((0, 90, 0), (length, 90, 0)),
        fluid_density_kg_m3=1200.0,
        added_mass_coefficient=1.0,
    )
    sim = Simulation(case)
    model, span, static = sim.model, sim.span, sim.static
    k_c = case.contact.stiffness_n_m
    sec = model.mesh.sections[0]
    w = sec.buoyed_weight_per_length_n_m
    element = 10.0
    clearance = 0.5 * (0.165 - 0.121)
    md = model.node_md_m
    nodes = np.nonzero((md > 60.0) & (md < 240.0))[0]
    q = static.q.reshape(-1, 6)
    node_depth = np.hypot(q[nodes, 1], q[nodes, 2]) - clearance
    assert np.all(node_depth > 0.0), node_depth
    assert np.all(node_depth <= w * element / k_c)
    # the points: their nodes' cubic and offset less the push-back of their force
    points = [k for k, e in enumerate(span.element) if md[e] > 60.0 and md[e + 1] < 240.0]
    assert len(points) >= 16
    compliance = span_compliance_m_n(element, sec.ei_n_m2)
    for k in points:
        b = 6 * int(span.element[k])
        y, z = span.interpolation[k, 1:3] @ static.q[b : b + 12] - span.offset_m[k]
        force = static.span_contact_force_n[k]
        depth = float(np.hypot(y, z)) - force * compliance - clearance
        assert 0.0 < depth <= w * element / k_c
        assert depth == pytest.approx(force / k_c, rel=1e-6)  # the wall's own indentation
    carried = static.contact_force_n[nodes].sum() + static.span_contact_force_n[points].sum()
    assert carried == pytest.approx(w * element * (nodes.size + len(points)) / 2.0, rel=0.01)
    moment_limit = 0.02 * w * element**2 / 12.0
    for node in nodes:
        loads = section_loads(section_load_map(model, int(node)), static.q)
        assert abs(loads[4]) < moment_limit and abs(loads[5]) < moment_limit


@pytest.mark.parametrize("gap_m", [0.003, 0.006])
def test_a_clamped_span_pushed_onto_the_wall_at_mid_span_matches_the_closed_form(
    physics_case, stations, gap_m: float
) -> None:
    """One 10 m collar element clamped at both ends on the axis of a horizontal hole whose
    clearance g (3 and 6 mm) is less than its sag w L⁴ / (384 EI) = 8.6 mm (steel in air):
    the static solve puts its middle on the wall with the closed-form P and deflection
    g + P / k_c (within 2 %), and the clamps carry (w L − P) / 2 and w L² / 12 − P L / 8."""
    case = physics_case(
        sections=[{"name": "collar", "length_m": 10.0, "element_length_m": 10.0, **COLLAR}],
        survey=stations((0, 90, 0), (10, 90, 0)),
        overrides={
            "well.hole_diameter_m": 0.121 + 2.0 * gap_m,
            "contact.between_nodes": "all",
        },
    )
    model = build_model(case)
    span = span_points(model, case)
    assert span.element.tolist() == [0]
    clamp = 1.0e14  # N/m, N·m/rad: every DOF of both nodes held at zero
    stiffness = model.stiffness_band.copy()
    stiffness[HALF_BANDWIDTH] += clamp
    sol = solve_static(model, stiffness, model.steady_load, case.contact.stiffness_n_m, span=span)
    sec = model.mesh.sections[0]
    w = sec.buoyed_weight_per_length_n_m
    ei = sec.ei_n_m2
    length = 10.0
    k_c = case.contact.stiffness_n_m
    sag = w * length**4 / (384.0 * ei)
    assert sag == pytest.approx(8.6e-3, abs=0.1e-3)
    p = (sag - gap_m) / (length**3 / (192.0 * ei) + 1.0 / k_c)
    assert sol.span_contact_force_n[0] == pytest.approx(p, rel=0.02)
    # the middle's deflection below the axis: its sag less the push-back of P
    rows = span.interpolation[0, 1:3]
    y, z = rows @ sol.q[:12] - span.offset_m[0]
    deflection = float(np.hypot(y, z)) - sol.span_contact_force_n[0] * length**3 / (192.0 * ei)
    assert deflection == pytest.approx(gap_m + p / k_c, rel=0.02)
    # the clamps' reactions on the nodes, in their frames (y the high side): up, the weight
    # less P shared; the end moments of the uniform load less the central force's
    reaction = -clamp * sol.q.reshape(2, 6)
    for node in (0, 1):
        assert reaction[node, 1] == pytest.approx((w * length - p) / 2.0, rel=0.02)
        moment = float(np.hypot(reaction[node, 4], reaction[node, 5]))
        assert moment == pytest.approx(w * length**2 / 12.0 - p * length / 8.0, rel=0.02)


def test_the_near_bit_point_lies_on_the_wall_on_the_default_case() -> None:
    """The default case at 60 rpm / 40 kN, drilling (window 9–12 s): the near-bit point md2140,
    35 m above the bit in the collars, is in wall contact — its orbit reaches the clearance —
    for most of the window (> 50 %; 100 % when written), as the collars lie on the low side
    along their length; with the spans as rigid pads 7 mm proud of their chords its nodes hung
    at 0.67 of the clearance and it never touched (0 %)."""
    from drill_sim_ros.core.case import load_case

    case = load_case()
    sim = Simulation(case)
    sim.set_setpoints(rpm=60.0, wob_n=40000.0)
    sim.advance(round(9.0 / sim.dt_s))
    sim.reset_statistics()
    sim.advance(round(3.0 / sim.dt_s))
    stats = sim.statistics()
    near_bit = next(p for p in stats.points if p.name == "md2140")
    clearance = float(sim.model.clearance_m[sim.telemetry_points[-1].node_index])
    node = 6 * sim.telemetry_points[-1].node_index
    radius = float(np.hypot(sim.state.q[node + 1], sim.state.q[node + 2]))
    assert radius >= 0.95 * clearance
    assert near_bit.contact_fraction > 0.5, near_bit
    assert stats.mean_wob_n > 20000.0  # drilling, not still tagging
