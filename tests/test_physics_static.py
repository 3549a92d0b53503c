"""Static equilibrium against closed forms (docs/model.md §3, §4, §9): hanging-string tension,
a string resting on the low side of a horizontal hole, and the tension side force N/R in a
curve (the soft-string model's main term).
"""

from __future__ import annotations

import numpy as np
import pytest

from drill_sim_ros.core.model import HALF_BANDWIDTH, build_model
from drill_sim_ros.core.simulation import Simulation
from drill_sim_ros.core.static_equilibrium import solve_static

U, V, W = 0, 1, 2


def test_hanging_string_tension_is_buoyed_weight_below(physics_case) -> None:
    """Vertical well, string off bottom hanging from the hook, fluid 1200 kg/m³.

    Closed form (statics of a hanging bar with buoyancy; docs/model.md §4, e.g. Mitchell & Miska,
    "Fundamentals of Drilling Engineering", buoyed weight): N(s) = ∫_s^L (ρ_s − ρ_f) A g ds'.
    A linear bar element with consistent loads is nodally exact, so its constant force is N at
    the element midpoint. Two sections (400 m pipe over 100 m collars). Hook load = total
    buoyed weight. Measured max error 1.6e-6 (tension), hook load 9e-7.
    """
    sections = [
        {
            "name": "pipe",
            "length_m": 400.0,
            "outer_diameter_m": 0.127,
            "inner_diameter_m": 0.1086,
            "element_length_m": 10.0,
        },
        {
            "name": "collar",
            "length_m": 100.0,
            "outer_diameter_m": 0.152,
            "inner_diameter_m": 0.0714,
            "element_length_m": 5.0,
        },
    ]
    case = physics_case(sections=sections, fluid_density_kg_m3=1200.0, added_mass_coefficient=1.0)
    sim = Simulation(case)
    model = sim.model
    g = case.gravity_m_s2
    rho_s = case.string.material.density_kg_m3
    areas = [s.area_m2 for s in model.mesh.sections]
    w = [(rho_s - 1200.0) * a * g for a in areas]
    for sec, wi in zip(model.mesh.sections, w, strict=True):
        assert sec.buoyed_weight_per_length_n_m == pytest.approx(wi, rel=1e-12)

    def weight_below(md: float) -> float:
        if md >= 400.0:
            return w[1] * (500.0 - md)
        return w[0] * (400.0 - md) + w[1] * 100.0

    mid = 0.5 * (model.node_md_m[:-1] + model.node_md_m[1:])
    expected = np.array([weight_below(x) for x in mid])
    np.testing.assert_allclose(sim.static.element_tension_n, expected, rtol=0.005)
    assert sim.sample().surface.hook_load_n == pytest.approx(weight_below(0.0), rel=0.005)
    assert float(np.abs(sim.static.q.reshape(-1, 6)[:, V : W + 1]).max()) < 1e-9


def test_string_rests_on_low_side_of_horizontal_hole(physics_case, stations) -> None:
    """Vertical to 100 m, build to 90° over 200 m, horizontal to 900 m; uniform 127 mm pipe in
    a 165 mm hole, fluid 1200 kg/m³; static start of ``Simulation``.

    Closed form (beam on a rigid flat support; Johancsik et al. 1984 soft-string model, no
    tension term in a straight horizontal hole): a uniform straight pipe lying on the wall
    carries no shear, so each interior node pushes with its tributary buoyed weight
    f_n = w L_e, toward the low side (v < 0: the high side y points up), and sits at
    |r| = c + f_n / k_c. Nodes 450–800 m MD (far from the build and the bit).
    Measured: f_n error 3e-13, |r| error < 1e-15 m, w = 0.
    """
    case = physics_case(
        900.0,
        5.0,
        survey=stations((0, 0, 0), (100, 0, 0), (300, 90, 0), (900, 90, 0)),
        fluid_density_kg_m3=1200.0,
        added_mass_coefficient=1.0,
    )
    sim = Simulation(case)
    model = sim.model
    md = model.node_md_m
    sel = (md > 450.0) & (md < 800.0)
    assert sel.sum() > 50
    q = sim.static.q.reshape(-1, 6)
    fn = sim.static.contact_force_n[sel]
    w = model.mesh.sections[0].buoyed_weight_per_length_n_m
    element = 5.0
    np.testing.assert_allclose(fn, w * element, rtol=0.03)
    assert np.all(q[sel, V] < 0.0)
    assert float(np.abs(q[sel, W]).max()) < 1e-3 * model.clearance_m[sel].min()
    clearance = 0.5 * (0.165 - 0.127)
    expected_r = clearance + w * element / case.contact.stiffness_n_m
    np.testing.assert_allclose(np.hypot(q[sel, V], q[sel, W]), expected_r, rtol=1e-3)


def _pulled_arc(physics_case, stations, gravity: float, fluid: float):
    """Vertical 50 m, build 0→60° over 300 m (R = 286.5 m), tangent to 500 m; the bit is
    pulled downhole with 200 kN while the hook holds the top."""
    case = physics_case(
        500.0,
        5.0,
        survey=stations((0, 0, 0), (50, 0, 0), (350, 60, 0), (500, 60, 0)),
        fluid_density_kg_m3=fluid,
        added_mass_coefficient=1.0 if fluid else 0.0,
        overrides={"gravity_m_s2": gravity},
    )
    model = build_model(case)
    stiffness = model.stiffness_band.copy()
    stiffness[HALF_BANDWIDTH, U] += case.hoist.hook_stiffness_n_m
    pull = 2.0e5
    force = model.steady_load.copy()
    force[6 * (model.n_nodes - 1) + U] += pull
    sol = solve_static(model, stiffness, force, case.contact.stiffness_n_m, model.mass_band)
    radius = 300.0 / np.radians(60.0)
    md = model.node_md_m
    nodes = np.nonzero((md > 100.0) & (md < 300.0))[0]
    return case, model, sol, radius, nodes, pull


def test_tension_in_a_circular_arc_presses_with_n_over_r(physics_case, stations) -> None:
    """A taut string in a circular arc (gravity ~0: g = 1e-6 m/s², no fluid).

    Closed form (docs/model.md §3; capstan / soft-string side force, Johancsik et al. 1984): the
    wall force per length is N/R toward the centre of curvature, i.e. the high side in a pure
    build (v > 0); per node f_n = N L_e / R. N is the pull (200 kN) within 0.05 %.
    Measured max error against N_node L_e / R: 3e-4 (chord vs. arc and the clearance offset).
    """
    _, _, sol, radius, nodes, pull = _pulled_arc(physics_case, stations, 1e-6, 0.0)
    tension = sol.element_tension_n
    np.testing.assert_allclose(tension, pull, rtol=5e-4)
    q = sol.q.reshape(-1, 6)
    assert np.all(q[nodes, V] > 0.0)
    node_tension = 0.5 * (tension[nodes - 1] + tension[nodes])
    np.testing.assert_allclose(sol.contact_force_n[nodes], node_tension * 5.0 / radius, rtol=0.01)


def test_soft_string_side_force_in_a_build_with_gravity(physics_case, stations) -> None:
    """Same pulled arc with gravity and a 1200 kg/m³ fluid.

    Closed form (Johancsik, Friesen & Dawson 1984 soft-string model, in-plane build, no
    friction at rest): side force per length toward the high side = N κ − w sin I, with
    N the local tension (taken from the solution), κ = 1/R, w the buoyed weight per length.
    Per node f_n = (N/R − w sin I) L_e. Measured max error 4e-4.
    """
    case, model, sol, radius, nodes, _ = _pulled_arc(physics_case, stations, 9.81, 1200.0)
    tension = sol.element_tension_n
    w = model.mesh.sections[0].buoyed_weight_per_length_n_m
    inclination = case.well.survey.inclination_azimuth_rad(model.node_md_m[nodes])[0]
    node_tension = 0.5 * (tension[nodes - 1] + tension[nodes])
    expected = (node_tension / radius - w * np.sin(inclination)) * 5.0
    assert np.all(expected > 0.0)
    assert np.all(sol.q.reshape(-1, 6)[nodes, V] > 0.0)
    np.testing.assert_allclose(sol.contact_force_n[nodes], expected, rtol=0.01)


def test_default_spans_do_not_buckle_between_wall_contacts() -> None:
    """Every element of the default case below the kick-off — the deviated part, which carries
    the WOB in compression — has a pinned Euler load π²EI/s² above the autodriller's WOB limit
    ``hoist.max_wob_n`` (docs/model.md §2), s the distance between its wall contacts: its
    length, or half of it where a contact point sits at its middle (``between_nodes``). A span
    that buckled between its contacts would bow through the wall. Closed form: Euler's pinned
    column. The vertical drill pipe above the kick-off (10 m, 60 kN) hangs in tension.
    """
    from drill_sim_ros.core.case import load_case
    from drill_sim_ros.core.contact import span_points
    from drill_sim_ros.core.model import build_model

    case = load_case(None)
    model = build_model(case)
    mesh = model.mesh
    with_point = set(span_points(model, case).element.tolist())
    inclination, _ = case.well.survey.inclination_azimuth_rad(mesh.node_md_m[:-1])
    limit_n = float(case.hoist.max_wob_n)
    lengths = np.diff(mesh.node_md_m)
    weakest = np.inf
    for e, length in enumerate(lengths):
        if inclination[e] < np.radians(1.0):  # vertical: the mesh's vertical_limit_deg
            continue
        sec = mesh.sections[int(mesh.element_section[e])]
        span = 0.5 * length if e in with_point else length
        euler_n = np.pi**2 * sec.youngs_modulus_pa * sec.inertia_m4 / span**2
        weakest = min(weakest, euler_n / limit_n)
    assert weakest > 1.0, weakest  # 4 m drill pipe without a point: 374 kN / 200 kN
    # a 10 m HWDP joint without its mid-point contact would not: 88 kN
    hwdp = next(s for s, n in zip(mesh.sections, mesh.section_names, strict=True) if n == "hwdp")
    assert np.pi**2 * hwdp.youngs_modulus_pa * hwdp.inertia_m4 / 10.0**2 < 0.5 * limit_n
    hwdp_elements = [
        e for e in range(lengths.size) if mesh.section_names[int(mesh.element_section[e])] == "hwdp"
    ]
    assert all(e in with_point for e in hwdp_elements if inclination[e] >= np.radians(1.0))
