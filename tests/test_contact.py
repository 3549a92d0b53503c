"""Wall contact laws against closed forms, through the production kernels and solver.

References (each a closed form of the law as docs/model.md §4 states it):
* Hunt–Crossley with n = 1, F = k δ (1 + χ δ̇), χ = a / v0: integrating m v dv/dδ = −k δ (1 + χ v)
  over approach and rebound gives the exact restitution relation
  ln((1 + a) / (1 − e a)) = a (1 + e) and the largest penetration
  δ_max² = 2 m v0² (a − ln(1 + a)) / (k a²).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

from drill_sim_ros.core.case import CaseError, ContactConfig, case_from_mapping, load_case_mapping
from drill_sim_ros.core.contact import (
    MIN_ONSET_SPEED_M_S,
    contact_arrays,
    contact_commit,
    contact_forces,
    contact_restart,
    hunt_crossley_factor,
)
from drill_sim_ros.core.integrator import MechanicalState, NewmarkSolver
from drill_sim_ros.core.model import HALF_BANDWIDTH

FloatArray = NDArray[np.float64]
K_C = 2.0e8  # the default wall stiffness (N/m)


@pytest.mark.parametrize("e", [0.1, 0.3, 0.5, 0.7, 0.9, 1.0])
def test_hunt_crossley_factor_solves_the_exact_restitution_relation(e: float) -> None:
    a = hunt_crossley_factor(e)
    if e == 1.0:
        assert a == 0.0
        return
    assert 0.0 < a < 1.0 / e
    # the relation itself, to round-off
    assert math.log((1.0 + a) / (1.0 - e * a)) == pytest.approx(a * (1.0 + e), rel=1e-12)


def test_hunt_crossley_factor_refuses_restitution_outside_0_1() -> None:
    for bad in (0.0, -0.1, 1.01):
        with pytest.raises(ValueError, match="restitution"):
            hunt_crossley_factor(bad)


@pytest.mark.parametrize(
    ("key", "value", "named"),
    [
        ("damping_n_s_m", 1.0e5, "contact.restitution"),  # the linear damper it replaced
        ("regularisation_velocity_m_s", 0.005, "stick"),  # the regularised friction
        ("restitution", 0.0, "> 0"),  # e must be in (0, 1]
    ],
)
def test_former_and_impossible_contact_keys_are_refused_naming_the_key(
    key: str, value: float, named: str
) -> None:
    mapping = load_case_mapping(None)
    mapping["contact"][key] = value
    with pytest.raises(CaseError) as info:
        case_from_mapping(mapping, "old")
    assert info.value.key == f"contact.{key}"
    assert named in str(info.value)


def _drop(
    mass_kg: float, v0_m_s: float, e: float, dt_s: float, onset_phase: float = 0.0
) -> tuple[float, float, int, int]:
    """One free node (node 1 of a 2-node, 12-DOF system) flying into the wall at v0.

    It starts 0.5 mm off the wall plus ``onset_phase`` of a step's flight, so that it touches
    that far into a step (0: at 0.5 mm / v0 exactly, a whole number of steps at 0.02 m/s).

    The production contact kernel (:func:`contact_forces`, :func:`contact_commit`) and the
    production Newmark/Newton solver; the contact's tangent enters the iteration matrix the
    production way (``contact_tangent``: on a hard step and every few steps).

    Returns:
        (e_out = −v_sep / v0, δ_max m, steps in contact, steps not converged).
    """
    n = 12
    kd = HALF_BANDWIDTH
    mass = np.zeros((kd + 1, n))
    mass[kd, :] = mass_kg
    mass[kd, 3:6] = mass[kd, 9:12] = 10.0  # rotary inertia, never loaded here
    stiffness = np.zeros((kd + 1, n))
    solver = NewmarkSolver(mass, stiffness, np.zeros(n), 0.0, dt_s)
    b = 6
    config = ContactConfig(K_C, e, 0.0, 0.0, 0.05)
    clearance = np.array([1.0, 0.01])
    contact = contact_arrays(clearance, np.array([0.05, 0.05]), config, np.full(2, mass_kg), 0.3)
    c4 = solver.c4

    def forces(q: FloatArray, v: FloatArray, a: FloatArray, out: FloatArray) -> None:
        out[:] = 0.0
        contact_forces(contact, q, v, c4, out, True)

    # Approach along a lateral direction at 30° (both DOFs move), 0.5 mm off the wall.
    direction = np.array([math.cos(0.5), math.sin(0.5)])
    q = np.zeros(n)
    v = np.zeros(n)
    q[b + 1 : b + 3] = (clearance[1] - 5e-4 - onset_phase * v0_m_s * dt_s) * direction
    v[b + 1 : b + 3] = v0_m_s * direction
    state = MechanicalState(q, v, np.zeros(n))
    contact_restart(contact, state.q)
    contact_commit(contact, state.q, state.v)
    assert contact.onset_speed_m_s[1] == pytest.approx(v0_m_s)
    deepest = 0.0
    in_contact = 0
    unconverged = 0
    for k in range(1, int(0.05 / dt_s)):
        state, report = solver.step(
            state, np.zeros(n), forces, k * dt_s, contact_tangent=contact.tangent
        )
        contact_commit(contact, state.q, state.v)
        unconverged += not report.converged
        depth = float(np.hypot(state.q[b + 1], state.q[b + 2])) - clearance[1]
        deepest = max(deepest, depth)
        in_contact += contact.normal_force_n[1] > 0.0
        if depth < -1e-3:
            break
    radial = float(direction @ state.v[b + 1 : b + 3])
    return -radial / v0_m_s, deepest, in_contact, unconverged


@pytest.mark.parametrize(
    ("mass_kg", "v0_m_s", "e"),
    [
        (700.0, 0.3, 0.5),
        (300.0, 0.5, 0.3),
        (700.0, 0.1, 0.7),
        # slow impacts: no velocity floor acts on them (measured when written: 0.5019, 0.302)
        (700.0, 0.02, 0.5),
        (300.0, 0.02, 0.3),
    ],
)
def test_a_node_dropped_on_the_wall_rebounds_with_the_restitution_converged_in_dt(
    mass_kg: float, v0_m_s: float, e: float
) -> None:
    a = hunt_crossley_factor(e)
    delta_max = math.sqrt(2.0 * mass_kg * v0_m_s**2 * (a - math.log1p(a)) / (K_C * a * a))
    h = 2.5e-4  # the default step
    e_h, deep_h, steps_h, bad_h = _drop(mass_kg, v0_m_s, e, h)
    e_h2, deep_h2, _, bad_h2 = _drop(mass_kg, v0_m_s, e, h / 2.0)
    assert steps_h >= 10, "the impact must last many steps for the check to mean something"
    assert bad_h == bad_h2 == 0
    assert e_h == pytest.approx(e, rel=0.02)
    assert e_h2 == pytest.approx(e, rel=0.02)
    assert e_h == pytest.approx(e_h2, rel=0.01)  # converged in dt
    # the discrete sampling of the peak reads it a little low (≤ 1 % at ≥ 10 steps)
    assert deep_h == pytest.approx(delta_max, rel=0.02)
    assert deep_h2 == pytest.approx(delta_max, rel=0.01)


@pytest.mark.parametrize("phase", [0.0, 0.25, 0.5, 0.75])
@pytest.mark.parametrize("e", [0.3, 0.5])
def test_a_slow_impact_of_the_lightest_node_rebounds_with_the_restitution(
    e: float, phase: float
) -> None:
    # 160 kg, the field case's lightest node (11–12 steps of contact at the default step), at
    # 0.02 m/s, touching the wall at a step boundary or a quarter, half, three quarters into a
    # step: e within 2 % wherever the onset falls (measured when written: +1.2 / +0.6 / +0.5 /
    # +0.7 % at e = 0.3, +1.5 / +0.6 / +0.5 / +0.8 % at e = 0.5), nothing unconverged.
    e_out, _deep, steps, bad = _drop(160.0, 0.02, e, 2.5e-4, phase)
    assert steps >= 10 and bad == 0
    assert e_out == pytest.approx(e, rel=0.02)


def test_a_contact_keeps_the_approach_speed_it_began_with() -> None:
    config = ContactConfig(K_C, 0.5, 0.3, 0.2, 0.05)
    contact = contact_arrays(
        np.array([1.0, 0.01]), np.array([0.05, 0.05]), config, np.full(2, 50.0), 0.3
    )
    assert contact.onset_speed_m_s[1] == MIN_ONSET_SPEED_M_S  # at rest: the floor
    q = np.zeros(12)
    v = np.zeros(12)
    out = np.zeros(12)
    q[7] = 0.0099  # 0.1 mm off the wall, approaching at 0.2 m/s
    v[7] = 0.2
    contact_forces(contact, q, v, 8000.0, out, True)
    contact_commit(contact, q, v)
    assert contact.onset_speed_m_s[1] == pytest.approx(0.2)
    q[7] = 0.0101  # in contact, nearly stopped: the force uses v0 = 0.2 m/s
    v[7] = 0.01
    contact_forces(contact, q, v, 8000.0, out, True)
    a = hunt_crossley_factor(0.5)
    assert contact.normal_force_n[1] == pytest.approx(K_C * 1e-4 * (1.0 + a / 0.2 * 0.01))
    contact_commit(contact, q, v)
    assert contact.onset_speed_m_s[1] == pytest.approx(0.2)  # kept while the contact lasts
    q[7] = 0.0099  # off the wall again, at rest: back to the floor
    v[7] = 0.0
    contact_forces(contact, q, v, 8000.0, out, True)
    contact_commit(contact, q, v)
    assert contact.onset_speed_m_s[1] == MIN_ONSET_SPEED_M_S


def test_a_resting_contact_struck_takes_the_strike_speed_as_its_v0() -> None:
    # A contact that began at rest (v0 at its floor) and is then driven into the wall at
    # 0.3 m/s: its damping term is bounded by a (F_n = (1 + a) k_c δ, not k_c δ (1 + a
    # 0.3 / 0.01)) and its v0 becomes the strike's, so it rebounds as an impact at 0.3 m/s.
    config = ContactConfig(K_C, 0.5, 0.3, 0.2, 0.05)
    contact = contact_arrays(
        np.array([1.0, 0.01]), np.array([0.05, 0.05]), config, np.full(2, 50.0), 0.3
    )
    q = np.zeros(12)
    v = np.zeros(12)
    out = np.zeros(12)
    q[7] = 0.01001  # resting 10 µm into the wall, at rest
    contact_forces(contact, q, v, 8000.0, out, True)
    contact_commit(contact, q, v)
    assert contact.onset_speed_m_s[1] == MIN_ONSET_SPEED_M_S
    v[7] = 0.3
    contact_forces(contact, q, v, 8000.0, out, True)
    a = hunt_crossley_factor(0.5)
    assert contact.normal_force_n[1] == pytest.approx(K_C * 1e-5 * (1.0 + a))
    # the velocity term is saturated: the tangent is the spring's k_c (1 + a) only
    assert contact.tangent[1, 1, 1] == pytest.approx(K_C * (1.0 + a))
    contact_commit(contact, q, v)
    assert contact.onset_speed_m_s[1] == pytest.approx(0.3)
    v[7] = 0.1  # slower than its v0 now: the law's χ = a / 0.3
    contact_forces(contact, q, v, 8000.0, out, True)
    assert contact.normal_force_n[1] == pytest.approx(K_C * 1e-5 * (1.0 + a / 0.3 * 0.1))


def test_an_evaluation_without_tangents_gives_the_same_forces_and_keeps_them() -> None:
    # Two nodes; node 1 pressed 0.1 mm into the wall and sliding. The forces and the law's
    # state do not depend on the flag; without it the tangent keeps its last values, with it
    # every node's is written — zero for one that left the wall meanwhile.
    config = ContactConfig(K_C, 0.5, 0.3, 0.2, 0.05)

    def fresh() -> Any:
        return contact_arrays(
            np.array([1.0, 0.01]), np.array([0.05, 0.05]), config, np.full(2, 50.0), 0.3
        )

    q = np.zeros(12)
    v = np.zeros(12)
    q[7] = 0.0101
    v[6] = 0.3  # axial slip
    v[9] = 2.0  # spinning
    with_t, without_t = fresh(), fresh()
    f1, f2 = np.zeros(12), np.zeros(12)
    contact_forces(with_t, q, v, 8000.0, f1, True)
    contact_forces(without_t, q, v, 8000.0, f2, False)
    assert np.array_equal(f1, f2) and np.any(f1 != 0.0)
    assert np.array_equal(with_t.trial_m, without_t.trial_m)
    assert np.array_equal(with_t.stuck, without_t.stuck)
    assert np.any(with_t.tangent[1] != 0.0) and not np.any(without_t.tangent != 0.0)
    # pressed deeper without tangents: the forces move, node 1's tangent stays as it was ...
    kept = with_t.tangent.copy()
    q[7] = 0.0102
    contact_forces(with_t, q, v, 8000.0, f1, False)
    assert with_t.normal_force_n[1] == pytest.approx(2.0 * 20000.0)  # k_c · 0.2 mm
    assert np.array_equal(with_t.tangent, kept)
    # ... and off the wall it is cleared in either mode (no stale tangent off the wall)
    q[7] = 0.0099
    contact_forces(with_t, q, v, 8000.0, f1, False)
    assert not np.any(with_t.tangent != 0.0)


# ------------------------------------------------------------------------- between the nodes


def _default_model_and_span(
    mode: str = "auto", planar: bool = False, shape: str = "straight"
) -> tuple[object, object, object]:
    from drill_sim_ros.core.contact import span_points
    from drill_sim_ros.core.model import build_model

    mapping = load_case_mapping(None)
    mapping["contact"]["between_nodes"] = mode
    mapping["string"]["stress_free_shape"] = shape
    if planar:  # a build in a vertical plane: the curve's inside is the high side
        mapping["well"]["survey"]["azimuth_end_deg"] = mapping["well"]["survey"][
            "azimuth_start_deg"
        ]
    case = case_from_mapping(mapping, f"between-{mode}")
    model = build_model(case)
    return case, model, span_points(model, case)


@pytest.mark.parametrize("shape", ["chord", "straight"])
def test_span_point_in_a_curve_carries_the_closed_form_force(shape: str) -> None:
    """A drill-pipe element of the default build (4°/30 m, here without the turn: a vertical
    plane) with both nodes on the high-side wall (inside of the curve). Stress-free along its
    chord (``chord``), its middle cuts into the wall by the arc's sagitta R (1 − cos α),
    α = L / 2R, less the element's own gravity sag w sin(I) L⁴ / (384 EI) (the fixed–fixed
    beam under its lateral weight) and less c (1 − cos α) (the nodes' offset turned into the
    chord frame), so the span point carries F = k_p × that penetration, k_p the wall in series
    with the element's bending under a mid-span force, (1/k_c + L³/(192 EI))⁻¹, and its nodal
    forces are that force's resultant (closed forms: circle geometry, Roark's fixed–fixed
    uniform load and central point load). A straight stress-free pipe with its tangents on the
    hole's (``straight``, zero rotations) bows with the arc instead — its cubic middle is L²/8R
    off the chord, the sagitta to 1e-7 m — so the same point sags off the wall and carries
    nothing."""
    from drill_sim_ros.core.contact import static_span_forces

    case, model, span = _default_model_and_span(
        "auto" if shape == "chord" else "all", planar=True, shape=shape
    )
    frames = model.node_frame
    md = model.node_md_m
    inclination, _ = case.well.survey.inclination_azimuth_rad(md)
    names = model.mesh.section_names
    chosen = None
    for k, e in enumerate(span.element):
        e = int(e)
        if names[int(model.mesh.element_section[e])] != "drill_pipe":
            continue
        if np.radians(30.0) < inclination[e] and inclination[e + 1] < np.radians(60.0):
            chosen = (k, e)
            break
    assert chosen is not None
    k, e = chosen
    arc = float(md[e + 1] - md[e])
    turn = math.acos(float(np.clip(frames[e][:, 0] @ frames[e + 1][:, 0], -1.0, 1.0)))
    radius = arc / turn
    alpha = arc / (2.0 * radius)
    sec = model.mesh.sections[int(model.mesh.element_section[e])]
    clearance = 0.5 * case.well.hole_diameter_m - sec.contact_radius_m
    chord = float(model.element_length_m[e])
    inc_mid = 0.5 * (inclination[e] + inclination[e + 1])
    sag = sec.buoyed_weight_per_length_n_m * math.sin(inc_mid) * chord**4 / (384 * sec.ei_n_m2)
    penetration = radius * (1 - math.cos(alpha)) - sag - clearance * (1 - math.cos(alpha))
    assert penetration > 1e-3  # the chord really cuts the wall: 4.6 mm
    q = np.zeros(model.n_dofs)
    q[6 * e + 1] = clearance  # both nodes on the high-side wall
    q[6 * (e + 1) + 1] = clearance
    force = np.zeros(model.n_dofs)
    normal = np.zeros(span.element.size)
    static_span_forces(span, q, force, normal)
    if shape == "straight":
        assert normal[k] == 0.0
        assert np.all(force == 0.0)
        return
    k_p = 1.0 / (1.0 / K_C + chord**3 / (192.0 * sec.ei_n_m2))
    assert normal[k] == pytest.approx(k_p * penetration, rel=2e-3)
    # the nodal forces are the point force's resultant: F toward the low side, in NED
    resultant = frames[e] @ force[6 * e : 6 * e + 3] + frames[e + 1] @ force[6 * e + 6 : 6 * e + 9]
    low_side = -0.5 * (frames[e][:, 1] + frames[e + 1][:, 1])
    low_side /= np.linalg.norm(low_side)
    assert np.linalg.norm(resultant) == pytest.approx(normal[k], rel=1e-6)
    assert resultant @ low_side == pytest.approx(normal[k], rel=1e-5)
    # the dynamic law at rest gives the same normal force (Hunt–Crossley factor 1 at δ̇ = 0)
    contact = contact_arrays(
        model.clearance_m, model.contact_radius_m, case.contact, np.full(model.n_nodes, 50.0),
        case.string.material.poisson_ratio, span,
    )  # fmt: skip
    contact_restart(contact, q)
    contact_forces(contact, q, np.zeros_like(q), 8000.0, np.zeros_like(q), True)
    assert contact.span.normal_force_n[k] == pytest.approx(normal[k], rel=1e-9)


def test_static_start_touches_between_the_nodes() -> None:
    """With contact between the nodes, no chord of the default string's static state cuts the
    wall by more than a contact's elastic indentation; at the nodes only (``none``) spans sit
    millimetres in the rock between their nodes (a 10 m collar's own sag on the low side,
    w L⁴ / 384 EI ≈ 7 mm in 22 mm clearance; a soft string's 4 m build chords by their
    sagitta, 4.7 mm at 4°/30 m)."""
    from drill_sim_ros.core.contact import SpanPoints, span_compliance_m_n
    from drill_sim_ros.core.simulation import Simulation

    def worst_penetration(sim: Simulation, span: SpanPoints) -> float:
        # The point's place is its nodes' cubic and offset less its element's bending under
        # its force, F L³ / (192 EI) (its force is span.stiffness_n_m × the cubic's reach).
        q = sim.static.q
        force = sim.static.span_contact_force_n if span is sim.span else np.zeros(len(span.element))
        worst = 0.0
        for k, e in enumerate(span.element):
            b = 6 * int(e)
            y, z = span.interpolation[k, 1:3] @ q[b : b + 12] - span.offset_m[k]
            sec = sim.model.mesh.sections[int(sim.model.mesh.element_section[e])]
            bend = force[k] * span_compliance_m_n(float(sim.model.element_length_m[e]), sec.ei_n_m2)
            worst = max(worst, float(np.hypot(y, z)) - bend - float(span.clearance_m[k]))
        return worst

    _, _, all_points = _default_model_and_span("auto")
    auto = Simulation(case_from_mapping(load_case_mapping(None), "auto"))
    # every collar's middle (their own sag, 22 mm clearance) touches; the HWDP's middles are
    # held off by their tool joints (docs/model.md §2: a 16 mm step against a 10 mm sag)
    touching = auto.static.span_contact_force_n > 0
    collar = np.array(
        [auto.model.mesh.section_names[auto.model.mesh.element_section[e]] == "drill_collar"
         for e in auto.span.element]
    )  # fmt: skip
    assert touching.sum() >= 20 and np.all(touching[collar])
    assert worst_penetration(auto, auto.span) < 1e-4  # 0.1 mm: F / k_c of a 20 kN contact
    mapping = load_case_mapping(None)
    mapping["contact"]["between_nodes"] = "none"
    nodes_only = Simulation(case_from_mapping(mapping, "none"))
    assert nodes_only.span.element.size == 0
    assert worst_penetration(nodes_only, all_points) > 3e-3


def test_between_nodes_refuses_an_unknown_mode_naming_the_key() -> None:
    mapping = load_case_mapping(None)
    mapping["contact"]["between_nodes"] = "sometimes"
    with pytest.raises(CaseError) as info:
        case_from_mapping(mapping, "bad")
    assert info.value.key == "contact.between_nodes"
    assert "auto" in str(info.value)
