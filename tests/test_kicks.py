"""Lateral kicks (``operation.kicks``, ``core/kicks.py``): an impulse on one node in one step.

Closed form: the impulse–momentum theorem. A string at rest struck sideways by J gains the
lateral momentum J (eᵀ M v, e the unit translation along the blow): the integrator's weights
of the step force J / dt over the two steps it enters sum to one, and the elastic and support
forces of two steps add ≈ nothing to a string that has barely moved.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from drill_sim_ros.core.case import CaseError, override_case
from drill_sim_ros.core.model import DOF_PER_NODE
from drill_sim_ros.core.simulation import Simulation

V, W = 1, 2


def _hanging(physics_case, kicks: list[dict[str, float]]):
    """300 m of pipe hanging in a vertical hole, not rotating, off bottom; the kicks given."""
    base = physics_case(300.0, 5.0, overrides={"operation.rpm": 0.0})
    return override_case(base, {"operation.kicks": kicks}, "<kicks>")


def _lateral_momentum(sim: Simulation, dense_mass: np.ndarray, axis: int) -> float:
    e = np.zeros(sim.n_dofs)
    e[axis::DOF_PER_NODE] = 1.0
    return float(e @ dense_mass @ sim.state.v)


def test_a_kick_gives_the_string_its_impulse_as_lateral_momentum(
    physics_case, band_to_dense
) -> None:
    """J = 200 N·s at 150 m, 60° from y towards z: after the two steps the force enters,
    the string's lateral momentum is J (cos 60°, sin 60°) within 1 %; before it, zero."""
    impulse, angle = 200.0, 60.0
    case = _hanging(
        physics_case,
        [{"time_s": 0.01, "md_m": 150.0, "impulse_n_s": impulse, "direction_deg": angle}],
    )
    sim = Simulation(case)
    mass = band_to_dense(sim.model.mass_band)
    kick_step = round(0.01 / sim.dt_s)
    sim.advance(kick_step)
    assert abs(_lateral_momentum(sim, mass, W)) < 1e-9 * impulse
    sim.advance(2)
    py, pz = _lateral_momentum(sim, mass, V), _lateral_momentum(sim, mass, W)
    assert py == pytest.approx(impulse * math.cos(math.radians(angle)), rel=0.01)
    assert pz == pytest.approx(impulse * math.sin(math.radians(angle)), rel=0.01)
    # the struck node moves most, the blow's way
    v = sim.state.v
    node = int(np.argmin(np.abs(sim.model.node_md_m - 150.0)))
    speed = np.hypot(v[V::DOF_PER_NODE], v[W::DOF_PER_NODE])
    assert int(np.argmax(speed)) == node
    b = DOF_PER_NODE * node
    assert math.degrees(math.atan2(v[b + W], v[b + V])) == pytest.approx(angle, abs=1e-6)


def test_a_kick_acts_once_and_again_after_a_reset(physics_case) -> None:
    case = _hanging(physics_case, [{"time_s": 0.005, "md_m": 100.0, "impulse_n_s": 50.0}])
    sim = Simulation(case)
    sim.advance(400)  # past the kick, in one call that it splits
    first = sim.state.q.copy()
    load = sim._arrays.string.steady_load_n.copy()
    sim.reset()
    for _ in range(4):
        sim.advance(100)
    assert np.array_equal(sim.state.q, first)  # the same blow, at the same step
    assert np.array_equal(sim._arrays.string.steady_load_n, load)  # and the load restored
    quiet = Simulation(_hanging(physics_case, []))
    quiet.advance(400)
    assert np.max(np.abs(quiet.state.q[V::DOF_PER_NODE])) < 1e-9  # no blow, no motion
    assert np.max(np.abs(first[V::DOF_PER_NODE])) > 1e-4


@pytest.mark.parametrize(
    ("kick", "key"),
    [
        ({"time_s": -1.0, "md_m": 10.0, "impulse_n_s": 1.0}, "operation.kicks[0].time_s"),
        ({"time_s": 1.0, "md_m": 900.0, "impulse_n_s": 1.0}, "operation.kicks[0].md_m"),
        ({"time_s": 1.0, "md_m": 10.0, "impulse_n_s": 0.0}, "operation.kicks[0].impulse_n_s"),
        ({"time_s": 1.0, "md_m": 10.0}, "operation.kicks[0].impulse_n_s"),
        ({"time_s": 1.0, "md_m": 10.0, "impulse_n_s": 1.0, "force": 2}, "operation.kicks[0].force"),
    ],
)
def test_kicks_are_validated_naming_the_key(physics_case, kick, key: str) -> None:
    with pytest.raises(CaseError) as err:
        _hanging(physics_case, [kick])
    assert key in str(err.value)
