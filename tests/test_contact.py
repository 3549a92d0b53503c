"""Wall contact laws against closed forms, through the production kernels and solver.

References (each a closed form of the law as docs/model.md §4 states it):
* Hunt–Crossley with n = 1, F = k δ (1 + χ δ̇), χ = a / v0: integrating m v dv/dδ = −k δ (1 + χ v)
  over approach and rebound gives the exact restitution relation
  ln((1 + a) / (1 − e a)) = a (1 + e) and the largest penetration
  δ_max² = 2 m v0² (a − ln(1 + a)) / (k a²).
"""

from __future__ import annotations

import math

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


def _drop(mass_kg: float, v0_m_s: float, e: float, dt_s: float) -> tuple[float, float, int, int]:
    """One free node (node 1 of a 2-node, 12-DOF system) flying into the wall at v0.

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
    contact = contact_arrays(
        clearance, np.array([0.05, 0.05]), config, np.full(2, mass_kg), solver.c1
    )
    c4 = solver.c4

    def forces(q: FloatArray, v: FloatArray, a: FloatArray, out: FloatArray) -> None:
        out[:] = 0.0
        contact_forces(contact, q, v, c4, out)

    # Approach along a lateral direction at 30° (both DOFs move), 0.5 mm off the wall.
    direction = np.array([math.cos(0.5), math.sin(0.5)])
    q = np.zeros(n)
    v = np.zeros(n)
    q[b + 1 : b + 3] = (clearance[1] - 5e-4) * direction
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
    ("mass_kg", "v0_m_s", "e"), [(700.0, 0.3, 0.5), (300.0, 0.5, 0.3), (700.0, 0.1, 0.7)]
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


def test_a_contact_keeps_the_approach_speed_it_began_with() -> None:
    config = ContactConfig(K_C, 0.5, 0.3, 0.2, 0.05)
    contact = contact_arrays(
        np.array([1.0, 0.01]), np.array([0.05, 0.05]), config, np.full(2, 50.0), 6.4e7
    )
    assert contact.onset_speed_m_s[1] == MIN_ONSET_SPEED_M_S  # at rest: the floor
    q = np.zeros(12)
    v = np.zeros(12)
    out = np.zeros(12)
    q[7] = 0.0099  # 0.1 mm off the wall, approaching at 0.2 m/s
    v[7] = 0.2
    contact_forces(contact, q, v, 8000.0, out)
    contact_commit(contact, q, v)
    assert contact.onset_speed_m_s[1] == pytest.approx(0.2)
    q[7] = 0.0101  # in contact, nearly stopped: the force uses v0 = 0.2 m/s
    v[7] = 0.01
    contact_forces(contact, q, v, 8000.0, out)
    a = hunt_crossley_factor(0.5)
    assert contact.normal_force_n[1] == pytest.approx(K_C * 1e-4 * (1.0 + a / 0.2 * 0.01))
    contact_commit(contact, q, v)
    assert contact.onset_speed_m_s[1] == pytest.approx(0.2)  # kept while the contact lasts
    q[7] = 0.0099  # off the wall again, at rest: back to the floor
    v[7] = 0.0
    contact_forces(contact, q, v, 8000.0, out)
    contact_commit(contact, q, v)
    assert contact.onset_speed_m_s[1] == MIN_ONSET_SPEED_M_S
