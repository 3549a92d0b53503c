"""The compiled stepping loop is the Python reference step, compiled.

Reference: the Python path (``NewmarkSolver.step`` with ``Simulation._nonlinear``, the Python
bit models, and the controllers and statistics called one by one) — the two must follow the
same trajectory through start-up, tagging and drilling to round-off, for every bit type and
however the steps are batched into compiled calls.
"""

from __future__ import annotations

import dataclasses
import itertools
from typing import Any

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
    assert a.nonconverged_fraction == b.nonconverged_fraction
    # The same ratio of the same compiled iteration (measured: identical to the last bit).
    assert a.max_correction_ratio == pytest.approx(b.max_correction_ratio, rel=1e-9)
    assert a.max_correction_ratio > 0.0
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
    ten times beyond it the compiled loop and the Python path both stop with
    SolverDivergedError (at 0.132 s when written). At 2e-3 s whether and when a run diverges
    is a chaotic outcome (it ran 10 s with 865 of 5000 steps reported unconverged on one
    target and diverged on another), so the test takes a step where nothing survives."""
    from drill_sim_ros.core.errors import SolverDivergedError

    mapping = scale_case_mapping(load_case_mapping(None), 0.4)
    mapping["solver"]["dt_s"] = 4.0e-3
    sim = Simulation(case_from_mapping(mapping, "coarse"))
    if not compiled:
        sim.use_python_path()
    with pytest.raises(SolverDivergedError) as info:
        sim.advance(2500)
    assert 0.0 < info.value.time_s <= 10.0
    assert sim.step_count < 2500
    assert info.value.time_s == pytest.approx((sim.step_count + 1) * sim.dt_s)
    assert np.isfinite(sim.state.q).all()


# ------------------------------------------------------------------ every bit type, any batching

_BITS: dict[str, dict[str, Any] | None] = {
    "pdc": None,  # the default case's bit
    # tests/test_bit_simulation.py's roller cone (eqs. 9–10 parameters of the default bit size)
    "roller_cone": {
        "type": "roller_cone", "radius_m": 0.0825, "cones": 3, "formation_stiffness_n_m": 5e7,
        "formation_damping_n_s_m": 2e4, "lobe_amplitude_m": 2e-3, "friction_coefficient": 0.25,
        "drillability_m_per_n_rev": 1.5e-7,
    },
    # the default case's PDC rock and bit values (ε, ζ, σ, μ, γ, l, a) on a stiff bottom
    "quasi_static": {
        "type": "quasi_static", "radius_m": 0.0825, "contact_stiffness_n_m": 2e8,
        "contact_damping_n_s_m": 1e4, "intrinsic_specific_energy_pa": 60e6, "zeta": 0.6,
        "contact_strength_pa": 60e6, "wear_flat_length_m": 1e-3, "friction_coefficient": 0.6,
        "gamma": 1.0, "blades": 4,
    },
    "off_bottom": {"type": "off_bottom"},
}  # fmt: skip

_SECONDS = 3.0
"""Start-up, zeroing and tagging take ≈ 1.85 s on this case: over a second of drilling."""

_SPLITS = {
    "single_steps": (1,),
    "uneven": (7, 13, 1, 29, 64, 997),
}


def _bit_case(bit: str):  # type: ignore[no-untyped-def]
    mapping = scale_case_mapping(load_case_mapping(None), 0.35)
    mapping["top_drive"]["ramp_rpm_per_s"] = 120.0
    mapping["hoist"]["tag_speed_m_s"] = 0.1
    if _BITS[bit] is not None:
        mapping["bit"] = _BITS[bit]
    return case_from_mapping(mapping, f"short-{bit}")


@pytest.fixture(scope="module")
def oracle():  # type: ignore[no-untyped-def]
    """The Python path's run for each bit type (computed once)."""
    runs: dict[str, Simulation] = {}

    def run(bit: str) -> Simulation:
        if bit not in runs:
            sim = Simulation(_bit_case(bit))
            sim.use_python_path()
            sim.advance(round(_SECONDS / sim.dt_s))
            runs[bit] = sim
        return runs[bit]

    return run


def _close(a: float, b: float, rel: float = 1e-9) -> bool:
    return a == pytest.approx(b, rel=rel, abs=1e-12)


@pytest.mark.parametrize("split", sorted(_SPLITS))
@pytest.mark.parametrize("bit", sorted(_BITS))
def test_compiled_loop_follows_the_python_path_for_every_bit_and_batching(
    bit: str,
    split: str,
    oracle,  # type: ignore[no-untyped-def]
) -> None:
    """Compiled loop vs the Python oracle: same state, bit forces, rig state and statistics
    to round-off after start-up, tagging and drilling, whatever the batch sizes."""
    python = oracle(bit)
    fused = Simulation(_bit_case(bit))
    assert fused.compiled and not python.compiled
    steps = round(_SECONDS / fused.dt_s)
    done = 0
    for batch in itertools.cycle(_SPLITS[split]):
        n = min(batch, steps - done)
        fused.advance(n)
        done += n
        if done == steps:
            break
    assert fused.step_count == python.step_count == steps
    stats_f, stats_p = fused.statistics(), python.statistics()
    if bit == "off_bottom":
        assert stats_f.off_bottom_fraction == 1.0
        assert fused.top_drive_state.reference_rad_s > 0.0, "the comparison must cover rotation"
    else:
        assert stats_f.off_bottom_fraction < 0.9, "the comparison must cover drilling"
    assert fused.total_iterations == python.total_iterations
    assert fused.hoist_state.phase == python.hoist_state.phase
    for name in ("q", "v", "a"):
        x, y = getattr(fused.state, name), getattr(python.state, name)
        scale = float(np.abs(y).max())
        assert np.abs(x - y).max() <= 1e-10 * scale, name
    bf, bp = fused.bit_forces, python.bit_forces
    assert bf.on_bottom == bp.on_bottom
    for x, y in zip(
        (bf.wob_n, bf.tob_n_m, bf.depth_of_cut_m, *bf.depth_of_cut_per_blade_m),
        (bp.wob_n, bp.tob_n_m, bp.depth_of_cut_m, *bp.depth_of_cut_per_blade_m),
        strict=True,
    ):
        assert _close(x, y)
    for view in ("bit_state", "top_drive_state", "hoist_state"):
        for key, x in dataclasses.asdict(getattr(fused, view)).items():
            y = dataclasses.asdict(getattr(python, view))[key]
            assert x == y if not isinstance(x, float) else _close(x, y), (view, key)
    sample_f, sample_p = fused.sample(), python.sample()
    assert sample_f.contact_count == sample_p.contact_count
    assert sample_f.bit.stuck == sample_p.bit.stuck
    assert sample_f.newton_iterations == sample_p.newton_iterations
    flat_f = dataclasses.asdict(stats_f)
    flat_p = dataclasses.asdict(stats_p)
    for key, x in flat_f.items():
        if key == "points":
            continue
        y = flat_p[key]
        assert x == y if isinstance(x, int) else _close(x, y), key
    for pf, pp in zip(stats_f.points, stats_p.points, strict=True):
        assert pf.shock_counts == pp.shock_counts
        assert pf.rms_acceleration_m_s2 == pytest.approx(pp.rms_acceleration_m_s2, rel=1e-9)
        assert _close(pf.max_contact_force_n, pp.max_contact_force_n)
        assert _close(pf.backward_whirl_fraction, pp.backward_whirl_fraction)
