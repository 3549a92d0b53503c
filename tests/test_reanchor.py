"""The moving reference (docs/model.md §3, "Moving reference"): the mesh re-anchored as the
string slides down the well.

References:

* the mapping is a change of reference, not of state: every wall gap, and so every contact
  force, is the same after it (to round-off), and a shift there and back is the identity;
* the high-side frame's twist about the tangent (``frame_twist_rad``): zero where the well keeps
  its plane, the turned angle for a frame turned about its tangent (closed form);
* a frictionless string slid down the default well at constant speed, off bottom and without
  rotation, stays on its static equilibrium: its wall force and bending moments against the
  static solution at the position it has reached (``solve_static`` on the re-anchored mesh);
  without re-anchoring the same slide drifts away from it, growing with the travel.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from drill_sim_ros.core.case import load_case, override_case
from drill_sim_ros.core.contact import contact_forces, span_points
from drill_sim_ros.core.model import band_matvec, build_model
from drill_sim_ros.core.reanchor import frame_twist_rad, map_state, shifted_mesh
from drill_sim_ros.core.simulation import Simulation
from drill_sim_ros.core.static_equilibrium import solve_static
from drill_sim_ros.core.string_loads import section_load_map, section_loads


def _turned(frame: np.ndarray, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    out = frame.copy()
    out[:, 1] = c * frame[:, 1] + s * frame[:, 2]
    out[:, 2] = -s * frame[:, 1] + c * frame[:, 2]
    return out


def test_the_frame_twist_is_the_turn_about_the_tangent() -> None:
    model = build_model(load_case())
    frame = model.node_frame[200]
    for angle in (0.0, 1e-4, -0.3, 2.0):
        assert frame_twist_rad(frame, _turned(frame, angle)) == pytest.approx(angle, abs=1e-12)
    # a frame further along a build in one vertical plane: turned about the binormal only
    bent = frame.copy()
    c, s = math.cos(0.01), math.sin(0.01)
    bent[:, 0] = c * frame[:, 0] - s * frame[:, 1]
    bent[:, 1] = s * frame[:, 0] + c * frame[:, 1]
    assert frame_twist_rad(frame, bent) == pytest.approx(0.0, abs=1e-12)
    assert frame_twist_rad(frame, _turned(bent, 0.2)) == pytest.approx(0.2, abs=1e-12)


def test_a_shifted_mesh_keeps_its_elements_and_refuses_to_leave_the_well() -> None:
    mesh = build_model(load_case()).mesh
    moved = shifted_mesh(mesh, 2.5)
    np.testing.assert_allclose(moved.node_md_m - mesh.node_md_m, 2.5)
    assert np.array_equal(moved.element_section, mesh.element_section)
    with pytest.raises(ValueError, match="rig floor"):
        shifted_mesh(mesh, -1.0)
    with pytest.raises(ValueError, match="finite"):
        shifted_mesh(mesh, math.nan)


@pytest.fixture(scope="module")
def drilling() -> Simulation:
    sim = Simulation(load_case())
    sim.reanchoring = False
    sim.advance(round(9.0 / sim.dt_s))  # drilling at 60 rpm / 40 kN, on the wall
    return sim


def test_reanchoring_keeps_every_wall_gap_and_goes_back_exactly(drilling: Simulation) -> None:
    sim = drilling
    k = sim._arrays
    q, v, a = sim.state.q.copy(), sim.state.v.copy(), sim.state.a.copy()

    def wall(state_q: np.ndarray, state_v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        out = np.zeros(sim.n_dofs)
        contact_forces(k.contact, state_q, state_v, sim.solver.c4, out, False)
        return k.contact.normal_force_n.copy(), k.contact.span.normal_force_n.copy()

    nodes, spans = wall(q, v)
    assert np.count_nonzero(nodes) > 50 and np.count_nonzero(spans) > 10
    old = sim.model
    new = build_model(sim.case, shifted_mesh(old.mesh, 1.7))
    q2, v2, a2 = map_state(old, new, q, v, a)
    np.testing.assert_allclose(q2[0::6], q[0::6] - 1.7, rtol=0, atol=1e-12)
    back = map_state(new, old, q2, v2, a2)
    for x, y in zip(back, (q, v, a), strict=True):
        np.testing.assert_allclose(x, y, rtol=0, atol=1e-12 * max(1.0, float(np.abs(y).max())))
    shift = sim.reanchor(1.7)
    assert shift == 1.7 and sim.anchor_shift_m == 1.7
    nodes2, spans2 = wall(sim.state.q, sim.state.v)
    np.testing.assert_allclose(nodes2, nodes, rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(spans2, spans, rtol=1e-9, atol=1e-6)
    # the bit is where it was, its hook load too
    assert sim.model.node_md_m[-1] + sim.state.q[sim._bit_dof] == pytest.approx(
        old.node_md_m[-1] + q[sim._bit_dof], abs=1e-9
    )
    sim.reanchor(-1.7)
    assert sim.anchor_shift_m == 0.0
    np.testing.assert_allclose(sim.state.q, q, rtol=0, atol=1e-12 * float(np.abs(q).max()))


def _slide_case():  # type: ignore[no-untyped-def]
    return override_case(
        load_case(),
        {
            "operation.rpm": 0.0, "hoist.off_bottom_m": 20.0, "hoist.tag_speed_m_s": 0.2,
            "contact.mu_static": 0.0, "contact.mu_kinetic": 0.0,
        },
        "slide",
    )  # fmt: skip


def _against_static(sim: Simulation) -> tuple[float, float]:
    """(wall force total vs static − 1, RMS bending-moment deviation / RMS static moment), the
    static solution where the string is: re-anchored by its travel first (at the start, the
    same state)."""
    if sim.reanchoring:
        sim.reanchor()
    model = sim.model
    mass, _damping, stiffness = sim._rig_matrices(model)
    static = solve_static(
        model, stiffness, model.steady_load, sim.case.contact.stiffness_n_m, mass,
        span=span_points(model, sim.case),
    )  # fmt: skip
    k = sim._arrays
    contact_forces(k.contact, sim.state.q, sim.state.v, sim.solver.c4, np.zeros(sim.n_dofs), False)
    wall = float(k.contact.normal_force_n.sum() + k.contact.span.normal_force_n.sum())
    wall_static = float(static.contact_force_n.sum() + static.span_contact_force_n.sum())
    maps = [section_load_map(model, i) for i in range(1, model.n_nodes - 1)]
    moment = np.array([np.hypot(*section_loads(m, sim.state.q)[4:6]) for m in maps])
    moment_static = np.array([np.hypot(*section_loads(m, static.q)[4:6]) for m in maps])
    deviation = float(np.sqrt(np.mean((moment - moment_static) ** 2) / np.mean(moment_static**2)))
    return wall / wall_static - 1.0, deviation


def test_a_rigid_slide_is_the_static_string_after_reanchoring() -> None:
    """The static string slid rigidly by s along its axial DOFs: in the fixed frames its
    elastic force grows with s (the curved well turns the axial DOFs into the chords), after
    re-anchoring by s it is the static one to round-off."""
    sim = Simulation(load_case())
    sim.reanchoring = False
    static_q = sim.static.q.copy()
    k0 = sim._k0

    def elastic(q: np.ndarray) -> np.ndarray:
        return band_matvec(sim._k0, q)

    base = elastic(static_q)
    false = []
    for s in (0.5, 1.0, 2.0):
        slid = static_q.copy()
        slid[0::6] += s
        false.append(float(np.abs(elastic(slid) - base)[1::6].max()))
    assert false[0] > 100.0  # N: the fixed frames' lateral force of half a metre of slide
    assert false[2] == pytest.approx(4.0 * false[0], rel=1e-6)  # linear in s
    slid = static_q.copy()
    slid[0::6] += 1.0
    sim.state = type(sim.state)(slid, np.zeros_like(slid), np.zeros_like(slid))
    assert sim.travel_since_anchor_m == pytest.approx(1.0, abs=1e-12)
    sim.reanchor()
    assert sim._k0 is not k0
    after = elastic(sim.state.q)
    lateral = np.abs(after - elastic(static_q))[1::6].max()
    assert lateral < 1e-3 * false[1]


def _slide(total_m: float, reanchoring: bool, check_every_s: float) -> list[tuple[float, ...]]:
    """A frictionless string lowered ``total_m`` down the well off bottom without rotation,
    the block started as a driller starts a trip (speed ramped over 20 s to 0.5 m/s, then
    held): (top-drive travel m, wall total vs static − 1, RMS bending deviation) every
    ``check_every_s`` of sim time, against the static string where it is."""
    case = override_case(
        load_case(),
        {"operation.rpm": 0.0, "hoist.off_bottom_m": total_m + 5.0,
         "contact.mu_static": 0.0, "contact.mu_kinetic": 0.0},
        "slide",
    )  # fmt: skip
    sim = Simulation(case)
    sim.reanchoring = reanchoring
    piece = round(0.05 / sim.dt_s)  # the block's speed set every 0.05 s
    per_check = round(check_every_s / 0.05)
    rows: list[tuple[float, ...]] = []
    k = 0
    while sim.top_md_m < total_m:
        sim.move_block(0.5 * min(1.0, k * 0.05 / 20.0))
        sim.advance(piece)
        k += 1
        if k % per_check == 0:
            rows.append((sim.top_md_m, *_against_static(sim)))
    assert sim.statistics().nonconverged_steps == 0
    return rows


def test_a_string_slid_30_m_down_the_build_stays_on_its_static_equilibrium() -> None:
    """30 m of frictionless slide along the default well's build (a trip into the hole: off
    bottom, no rotation, 0.5 m/s after a 20 s start): every 10 s the wall-force total is
    within 1 % of the static string's where the string is and the RMS bending-moment
    deviation within 1 %, without growing (measured when written: wall total within
    ±0.07 %, bending 0.4–0.9 %: the slide's own small vibration)."""
    rows = _slide(30.0, True, 10.0)
    assert rows[-1][0] > 28.0 and len(rows) >= 6
    for _travel, wall, bending in rows:
        assert abs(wall) < 0.01
        assert bending < 0.01
    assert rows[-1][2] < 2.0 * rows[1][2]  # no growth


def test_without_the_moving_reference_the_slide_drifts_off_its_static_equilibrium() -> None:
    """The same slide in the start's fixed frames: the bending deviation grows with the
    travel (measured when written: 4 % at 2.5 m, 17 % at 10 m) — what the moving reference
    takes away."""
    rows = _slide(10.0, False, 10.0)
    assert rows[-1][2] > 0.10 and rows[-1][2] > 2.0 * rows[0][2]


def _tripping_statistics(phase_m: float, reanchoring: bool = True) -> tuple[np.ndarray, float]:
    """Ten 1.5 s windows' RMS lateral acceleration per point (m/s²) of a 20 s run that rotates
    at 60 rpm while it is lowered at 0.2 m/s from 5 m off bottom (3 m of travel: six anchors),
    and the anchor shift it ended at."""
    case = override_case(
        load_case(), {"hoist.off_bottom_m": 5.0, "hoist.tag_speed_m_s": 0.2}, "trip"
    )
    sim = Simulation(case)
    sim.anchor_phase_m = phase_m
    sim.reanchoring = reanchoring
    sim.advance(round(5.0 / sim.dt_s))
    rows = []
    for _ in range(10):
        sim.reset_statistics()
        sim.advance(round(1.5 / sim.dt_s))
        stats = sim.statistics()
        assert stats.nonconverged_steps == 0
        rows.append([float(np.hypot(*p.rms_acceleration_m_s2[1:3])) for p in stats.points])
    return np.array(rows), sim.anchor_shift_m


def test_a_runs_statistics_do_not_depend_on_where_the_anchors_fall(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The anchors' lattice shifted by half its spacing (0.25 m): every point's RMS lateral
    acceleration agrees within three standard errors of the difference (batch means of ten
    1.5 s windows: the run's own noise). The test's power: anchors that kick the string — the
    fixed frames' force of the travel not taken back between anchors, so that each anchor
    removes half a metre's worth (0.5 kN at the kick-off) in one step, as before the slide
    force was — are seen at the build by more than four standard errors (measured when
    written: z ≤ 0.04 between the phases; md1530 0.31 against 0.98 m/s², z = 5.2, with
    kicking anchors)."""
    from drill_sim_ros.core import simulation, string_forces

    a, shift_a = _tripping_statistics(0.0)
    b, shift_b = _tripping_statistics(0.25)
    assert shift_a == pytest.approx(3.0) and shift_b == pytest.approx(3.25)

    def z(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        se = np.sqrt(x.var(0, ddof=1) / len(x) + y.var(0, ddof=1) / len(y))
        return np.abs(x.mean(0) - y.mean(0)) / se

    assert (z(a, b) < 3.0).all(), z(a, b)

    def none(model: object, tension: np.ndarray) -> np.ndarray:
        return np.zeros(6 * (tension.size + 1))

    monkeypatch.setattr(string_forces, "slide_force", none)
    monkeypatch.setattr(simulation, "slide_force", none)
    kicked, _ = _tripping_statistics(0.0)
    assert z(a, kicked).max() > 4.0, z(a, kicked)
