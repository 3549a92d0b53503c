"""Connections (docs/model.md §7, "Connections"): a stand made up at the top of the string.

References:

* the stand's mesh: three 9.144 m joints of the top section's pipe (API Spec 5DP range 2),
  the nodes below it where they were in the hole;
* the hook takes the stand's weight: its buoyed weight is its length × the drill pipe's
  weight per metre (steel 7850 kg/m³ less the 1200 kg/m³ mud, on the pipe body's area:
  the case's Table 1 values) — the hook load grows by that, within the pipe's axial wave;
* nothing below the top moves when the stand is added (the string is in slips): the bit's
  MD and hole depth, the wall forces;
* the whole routine as a driller runs it — pick up, spin down, slips, back to bottom — and
  drilling goes on with the longer string, every step converged.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from drill_sim_ros.core.case import load_case, override_case
from drill_sim_ros.core.connection import (
    ConnectionPhase,
    lengthened_case,
    plan_connection,
    stand_mesh,
)
from drill_sim_ros.core.errors import CaseError, RigOperationError
from drill_sim_ros.core.hoist import HS_BLOCK_POSITION, HoistPhase
from drill_sim_ros.core.integrator import MechanicalState
from drill_sim_ros.core.mesh import build_mesh
from drill_sim_ros.core.simulation import Simulation
from drill_sim_ros.run.loop import RunLoop
from drill_sim_ros.run.schedule import parse_schedule_csv, schedule_from_rows

_LOWERED_M = 29.0  # how far the string is lowered before the test (m): a stand + pick-up


def _lowered(overrides: dict[str, object] | None = None) -> Simulation:
    """A simulation whose string has been lowered 29 m down the well (the static string slid
    rigidly, re-anchored, the hook keeping its load) with its bit 0.05 m off bottom: the top
    drive has come down a stand, as after drilling one."""
    case = override_case(
        load_case(),
        {"hoist.off_bottom_m": _LOWERED_M + 0.05, "connection.slips_time_s": 5.0,
         "connection.pickup_m": 0.3, "connection.spin_down_s": 3.0, **(overrides or {})},
        "connection test",
    )  # fmt: skip
    sim = Simulation(case)
    q = sim.state.q.copy()
    q[0::6] += _LOWERED_M
    sim.state = MechanicalState(q, np.zeros_like(q), np.zeros_like(q))
    sim._arrays.rig.hoist.state[HS_BLOCK_POSITION] += _LOWERED_M
    sim.reanchor()
    return sim


def test_a_stand_is_three_joints_of_the_top_pipe_above_the_string() -> None:
    case = load_case()
    mesh = build_mesh(case)
    longer = stand_mesh(mesh, case)
    stand = case.connection.stand_length_m
    assert stand == pytest.approx(3 * 9.144)
    np.testing.assert_allclose(longer.node_md_m[:4], [0.0, 9.144, 18.288, 27.432], atol=1e-12)
    np.testing.assert_allclose(longer.node_md_m[3:], mesh.node_md_m + stand, atol=1e-12)
    assert longer.node_tool_joint[:4].all()
    assert longer.node_contact_radius_m[0] == pytest.approx(0.5 * 0.1334)  # NC40 joint
    assert (longer.element_section[:3] == 0).all()
    assert np.array_equal(longer.element_section[3:], mesh.element_section)
    grown = lengthened_case(case)
    assert grown.string.total_length_m == pytest.approx(case.string.total_length_m + stand)
    # points given from the top ride down with their pipe
    assert grown.telemetry_points[0].md_m == pytest.approx(case.telemetry_points[0].md_m + stand)


def test_connection_keys_are_checked_and_the_stand_must_be_whole_joints() -> None:
    case = load_case()
    with pytest.raises(CaseError, match=r"connection\.stand_length_m.*whole number"):
        override_case(case, {"connection.stand_length_m": 20.0}, "t")
    with pytest.raises(CaseError, match=r"connection\.pickup_speed_m_s"):
        override_case(case, {"connection.pickup_speed_m_s": 5.0}, "t")  # > max block speed
    with pytest.raises(CaseError, match=r"connection\.slips_time_s"):
        override_case(case, {"connection.slips_time_s": -1.0}, "t")
    with pytest.raises(CaseError, match=r"connection\.colour"):
        override_case(case, {"connection.colour": 1.0}, "t")
    two = override_case(case, {"connection.stand_length_m": 2 * 9.144}, "t")
    assert stand_mesh(build_mesh(two), two).n_nodes == build_mesh(two).n_nodes + 2


def test_the_plan_falls_on_whole_steps() -> None:
    case = load_case()
    dt = case.solver.dt_s
    plan = plan_connection(case, 1000, dt)
    cfg = case.connection
    assert plan.pickup_steps * dt * plan.pickup_speed_m_s == pytest.approx(cfg.pickup_m)
    assert plan.slips_step - plan.spin_down_step == round(cfg.spin_down_s / dt)
    assert plan.resume_step - plan.slips_step == round(cfg.slips_time_s / dt)
    assert plan.phase(1000) is ConnectionPhase.PICKUP
    assert plan.phase(plan.slips_step) is ConnectionPhase.SLIPS
    assert plan.phase(plan.resume_step) is ConnectionPhase.TO_BOTTOM
    assert plan.next_event_step(plan.resume_step) is None


def test_a_stand_cannot_be_added_before_the_top_drive_has_come_down_one() -> None:
    sim = Simulation(load_case())
    with pytest.raises(RigOperationError, match=r"come down 0\.00 m of the 27\.432 m stand"):
        sim.add_stand()
    loop = RunLoop(sim)
    with pytest.raises(RigOperationError, match=r"needs 28\.93 m .*\[service\]"):
        loop.request_connection("service")
    assert loop.connection_refusal is not None
    assert loop.connection_phase is ConnectionPhase.NONE


def test_adding_a_stand_moves_nothing_below_it_and_the_hook_takes_its_weight() -> None:
    sim = _lowered()
    sim.hold_block()
    sim.set_setpoints(rpm=0.0)
    sim.advance(round(2.0 / sim.dt_s))
    before = sim.sample(peek=True)
    hook = sim.hoist_state.hook_load_n
    n, length = sim.n_nodes, sim.string_length_m
    shape = sim.string_shape_ned_m()
    wall = sim._arrays.contact.normal_force_n.copy()
    sim.add_stand()
    assert sim.n_nodes == n + 3 and sim.connections == 1
    assert sim.string_length_m == pytest.approx(length + 3 * 9.144)
    after = sim.sample(peek=True)
    assert after.bit.bit_depth_m == pytest.approx(before.bit.bit_depth_m, abs=1e-12)
    assert after.bit.hole_depth_m == before.bit.hole_depth_m
    np.testing.assert_allclose(sim.string_shape_ned_m()[3:], shape, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(sim._arrays.contact.normal_force_n[3:], wall)
    # the stand's buoyed weight: 27.432 m of 101.6 × 82 mm pipe, (7850 − 1200) kg/m³ · g
    area = math.pi / 4 * (0.101**2 - 0.082**2)
    weight = 27.432 * area * (7850.0 - 1200.0) * 9.81
    assert sim.hoist_state.hook_load_n - hook == pytest.approx(weight, rel=1e-6)
    sim.advance(round(1.0 / sim.dt_s))
    assert sim.hoist_state.hook_load_n - hook == pytest.approx(weight, rel=0.3)
    assert sim.statistics().nonconverged_steps == 0


def test_a_connection_picks_up_stops_adds_a_stand_and_drills_on() -> None:
    sim = _lowered()
    key = sim.well_path_key
    loop = RunLoop(sim, auto_connect=True, stop_after_steps=round(32.0 / sim.dt_s))
    phases = []
    while not loop.finished:
        loop.advance(max_steps=round(0.5 / sim.dt_s))
        phases.append((loop.connection_phase, sim.hoist_state.phase, sim.sample(peek=True)))
    seen = [p[0] for p in phases]
    for phase in ConnectionPhase:
        assert phase in seen
    assert loop.connections == 1 and sim.connections == 1
    assert sim.n_nodes == 290
    # picked up: off bottom, no WOB; in slips: not turning
    pickup = [s for c, _, s in phases if c is ConnectionPhase.SLIPS]
    assert all(not s.bit.on_bottom and s.bit.wob_n == 0.0 for s in pickup)
    assert all(abs(s.surface.top_drive_speed_rad_s) < 0.05 for s in pickup)
    # back to drilling at the setpoint, deeper than before
    last = phases[-1][2]
    assert phases[-1][1] is HoistPhase.DRILLING and last.bit.on_bottom
    assert last.bit.hole_depth_m > phases[0][2].bit.hole_depth_m
    assert sim.rpm_setpoint == 60.0
    assert sim.statistics().nonconverged_steps == 0
    # the well path is sent again and is the hole: from the rig floor to its bottom
    assert sim.well_path_key != key
    survey = sim.case.well.survey
    path = sim.well_path_ned_m()
    np.testing.assert_allclose(path[0], survey.position_ned_m(0.0), atol=1e-9)
    np.testing.assert_allclose(path[-1], survey.position_ned_m(last.bit.hole_depth_m), atol=1e-9)
    assert np.all(np.linalg.norm(np.diff(path, axis=0), axis=1) > 0.0)  # MDs increase


def test_a_schedule_row_can_make_a_connection() -> None:
    rows = schedule_from_rows([{"time_s": 3, "op": "connection"}, {"time_s": 0, "rpm": 60}], "t")
    assert rows[1].connection and rows[1].rpm is None and not rows[0].connection
    csv_rows = parse_schedule_csv("time_s,rpm,wob_n,op\n0,60,,\n5,,,connection\n")
    assert [r.connection for r in csv_rows] == [False, True]
    with pytest.raises(CaseError, match=r"rows\[0\]\.op: unknown operation 'trip'"):
        schedule_from_rows([{"time_s": 3, "op": "trip"}], "t")
    sim = Simulation(load_case())
    seen: list[tuple[str, object]] = []
    loop = RunLoop(
        sim, stop_after_steps=10, on_scheduled_setpoint=lambda n, v, r: seen.append((n, r))
    )
    loop.schedule(
        schedule_from_rows([{"time_s": 0, "rpm": 60}, {"time_s": 0, "op": "connection"}], "t")
    )
    loop.advance()
    assert seen[0] == ("rpm", None)
    assert seen[1][0] == "connection" and isinstance(seen[1][1], RigOperationError)


def test_simulate_drill_m_drills_that_far_and_refuses_to_pass_the_planned_td() -> None:
    """``drill-sim simulate --drill-m``: 5 cm of new hole (the start-up tags bottom at ≈ 4 s),
    the summary says how far; a depth beyond the planned TD (2475 m MD) is refused, exit 2."""
    import contextlib
    import io
    import json

    from drill_sim_ros.cli import main

    assert main(["simulate", "--drill-m", "300", "--no-bag"]) == 2
    assert main(["simulate", "--no-bag"]) == 2

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        rc = main(["simulate", "--drill-m", "0.05", "--no-bag", "--no-progress", "--json"])
    assert rc == 0
    summary = json.loads(out.getvalue().strip().splitlines()[-1])
    assert 0.05 <= summary["drilled_m"] < 0.06  # checked every 0.1 s at ≈ 0.1 m/h·s
    assert summary["connections"] == 0 and summary["string_length_m"] == 2175.0


def test_at_the_planned_td_the_driller_picks_up_and_holds() -> None:
    """A well planned 8 cm below the starting hole (TD 2175.53 m MD; the static string's bit
    hangs at 2175.43 m, 2 cm off bottom): once the hole reaches it the block picks up
    ``connection.pickup_m`` and holds; no connection is possible there."""
    case = override_case(load_case(), {"well.survey.td_md_m": 2175.53}, "td")
    sim = Simulation(case)
    loop = RunLoop(sim, stop_after_steps=round(24.0 / sim.dt_s))
    loop.advance()
    assert loop.at_planned_td
    assert sim.hoist_state.phase is HoistPhase.HOLD
    sample = sim.sample(peek=True)
    assert sample.bit.hole_depth_m >= 2175.53 and not sample.bit.on_bottom
    reason = loop.connection_refusal_reason()
    assert reason is not None and "planned TD" in reason
