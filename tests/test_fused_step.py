"""The compiled stepping loop is the Python reference step, compiled.

Reference: the Python path (``NewmarkSolver.step`` with ``Simulation._nonlinear`` and the
controllers, bit history and statistics called one by one) — the two must follow the same
trajectory through start-up, tagging and PDC drilling to round-off, however the steps are
batched into compiled calls.
"""

from __future__ import annotations

import numpy as np
import pytest

from drill_sim_ros.core.case import case_from_mapping, load_case_mapping
from drill_sim_ros.core.case_scaling import scale_case_mapping
from drill_sim_ros.core.simulation import Simulation


@pytest.fixture(scope="module")
def short_case():  # type: ignore[no-untyped-def]
    mapping = scale_case_mapping(load_case_mapping(None), 0.4)
    mapping["top_drive"]["ramp_rpm_per_s"] = 120.0
    mapping["hoist"]["tag_speed_m_s"] = 0.1
    return case_from_mapping(mapping, "short")


def test_fused_and_python_steps_agree_through_drilling(short_case) -> None:  # type: ignore[no-untyped-def]
    fused = Simulation(short_case)
    python = Simulation(short_case)
    python.use_python_path()
    assert fused.compiled and not python.compiled
    steps = int(4.0 / fused.dt_s)
    # uneven batches: one step, an odd batch, then the rest (exercises the buffer hand-back)
    fused.step()
    fused.advance(37)
    fused.advance(steps - 38)
    python.advance(steps)
    assert fused.step_count == python.step_count == steps
    assert fused.sample().bit.on_bottom, "the comparison must cover PDC drilling"
    assert fused.hoist_state.phase == python.hoist_state.phase
    assert fused.total_iterations == python.total_iterations
    scale_q = float(np.abs(python.state.q).max())
    assert np.abs(fused.state.q - python.state.q).max() <= 1e-9 * scale_q
    assert np.abs(fused.state.v - python.state.v).max() <= 1e-6
    # The compiled step reports the bit forces of its last Newton iterate, the Python path
    # re-evaluates at the final state: equal within the Newton tolerance.
    assert fused.sample().bit.wob_n == pytest.approx(python.sample().bit.wob_n, rel=1e-3)


def test_compiled_loop_statistics_and_rig_state_match_the_python_path(short_case) -> None:  # type: ignore[no-untyped-def]
    fused = Simulation(short_case)
    python = Simulation(short_case)
    python.use_python_path()
    steps = int(3.0 / fused.dt_s)
    fused.advance(steps)
    python.advance(steps)
    a, b = fused.statistics(), python.statistics()
    assert a.steps == b.steps == steps
    assert a.nonconverged_steps == b.nonconverged_steps
    assert a.bounce_count == b.bounce_count
    assert a.mean_hook_load_n == pytest.approx(b.mean_hook_load_n, rel=1e-9)
    assert a.mean_surface_torque_n_m == pytest.approx(b.mean_surface_torque_n_m, rel=1e-6)
    assert a.bit_speed_mean_rad_s == pytest.approx(b.bit_speed_mean_rad_s, rel=1e-6)
    assert a.mean_wob_n == pytest.approx(b.mean_wob_n, rel=1e-3)
    assert a.points[0].rms_acceleration_m_s2 == pytest.approx(
        b.points[0].rms_acceleration_m_s2, rel=1e-6
    )
    ta, tb = fused.top_drive_state, python.top_drive_state
    assert ta.integral_rad == pytest.approx(tb.integral_rad, rel=1e-9)
    assert fused.bit_state.hole_depth_m == pytest.approx(python.bit_state.hole_depth_m, abs=1e-12)
    assert fused.bit_state.rop_m_s == pytest.approx(python.bit_state.rop_m_s, rel=1e-6, abs=1e-12)


@pytest.mark.parametrize("compiled", [True, False])
def test_a_step_too_large_diverges_with_a_typed_error_and_keeps_the_steps_before(
    compiled: bool,
) -> None:
    """docs/model.md (convergence study): the frozen-matrix iteration diverges at dt ≳ 4e-4 s;
    far beyond it the compiled loop and the Python path both stop with SolverDivergedError."""
    from drill_sim_ros.core.errors import SolverDivergedError

    mapping = scale_case_mapping(load_case_mapping(None), 0.4)
    mapping["solver"]["dt_s"] = 2.0e-3
    sim = Simulation(case_from_mapping(mapping, "coarse"))
    if not compiled:
        sim.use_python_path()
    with pytest.raises(SolverDivergedError) as info:
        sim.advance(5000)
    assert 0.0 < info.value.time_s <= 10.0
    assert sim.step_count < 5000
    assert info.value.time_s == pytest.approx((sim.step_count + 1) * sim.dt_s)
    assert np.isfinite(sim.state.q).all()
