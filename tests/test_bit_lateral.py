"""The bit end laterally (issue 12 item 5): gauge contact of an under-gauge bit, and the lateral
resultant of the PDC cutters' forces.

Closed forms:

* the cutters' tangential forces ε A_i act against each cutter's motion, along
  (sin α_i, −cos α_i) in the bit node's (y, z) for α_i the cutter's angle (its blade's angle
  plus the bit's twist): their lateral resultant is ε Σ A_i (sin α_i, −cos α_i) — for two
  cutters on opposite blades ε (A₁ − A₂) (sin α₁, −cos α₁), zero when they cut alike (RGD:
  Richard, Germay & Detournay 2007, the cutting force ε A per cutter);
* a bit under gauge by g pushed sideways by δ > g touches with the wall law's elastic force
  k_c (δ − g) (at rest: the Hunt–Crossley damping is zero), and not at all for δ < g.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from drill_sim_ros.core.bit_model import BitKinematics
from drill_sim_ros.core.case import (
    CaseError,
    CutterConfig,
    PdcBitConfig,
    load_case,
    override_case,
)
from drill_sim_ros.core.contact import contact_arrays, contact_forces, contact_restart
from drill_sim_ros.core.kernel_cache import refresh_kernel_cache
from drill_sim_ros.core.model import DOF_PER_NODE, build_model
from drill_sim_ros.core.pdc_bit import PdcBit, circular_segment_area

DT = 2.0e-4
H0 = 10.0
TWO_PI = 2.0 * math.pi
EPS, ZETA = 60.0e6, 0.6
CUTTER_D, RAKE = 0.013, math.radians(20.0)


@pytest.fixture(autouse=True, scope="module")
def _fresh_kernels() -> None:
    refresh_kernel_cache()  # the kernels are called directly here, not via a Simulation


def _two_cutter_bit(step_m: float) -> PdcBitConfig:
    """Two cutters on one track, on opposite blades; the second set ``step_m`` higher, so it
    cuts shallower than the first by that much."""
    return PdcBitConfig(
        radius_m=0.0825, intrinsic_specific_energy_pa=EPS, zeta=ZETA, contact_strength_pa=60e6,
        wear_flat_length_m=0.0, friction_coefficient=0.6, gamma=1.0, predecessors=1,
        history_revolutions=4.0, contact_depth_m=1.0e-4,
        cutters=(CutterConfig(0.05, 0.0, 0.0, CUTTER_D, RAKE),
                 CutterConfig(0.05, math.pi, step_m, CUTTER_D, RAKE)),
    )  # fmt: skip


def _area(depth_m: float) -> float:
    """The raked cutter's engaged area at ``depth_m`` (the kernel's own formula)."""
    c = math.cos(RAKE)
    return c * circular_segment_area(0.5 * CUTTER_D, depth_m / c) if depth_m > 0 else 0.0


def _drilled(config: PdcBitConfig, omega: float = TWO_PI, v: float = 0.01):
    bit = PdcBit(config, DT)
    state = bit.initial_state(H0, BitKinematics(H0, v, 0.0, omega), 0)
    n = int(1.3 * TWO_PI / omega / DT)
    for k in range(1, n + 1):
        kin = BitKinematics(H0 + v * k * DT, v, omega * k * DT, omega)
        state = bit.commit(state, kin, bit.forces(state, kin), DT)
    k = n + 1
    kin = BitKinematics(H0 + v * k * DT, v, omega * k * DT, omega)
    return bit, kin, bit.forces(state, kin)


@pytest.mark.parametrize("step_mm", [0.0, 0.5, 1.5])
def test_lateral_force_is_the_vector_sum_of_the_cutter_forces(step_mm: float) -> None:
    bit, kin, forces = _drilled(_two_cutter_bit(step_mm * 1e-3))
    d1, d2 = bit.depth_m
    assert d1 > 0.0
    a1, a2 = _area(float(d1)), _area(float(d2))
    alpha = kin.angle_rad  # cutter 1's blade at 0, cutter 2's at π
    expected = EPS * (a1 - a2) * np.array([math.sin(alpha), -math.cos(alpha)])
    fy, fz = forces.lateral_n
    scale = EPS * (a1 + a2)
    assert fy == pytest.approx(expected[0], abs=1e-9 * scale)
    assert fz == pytest.approx(expected[1], abs=1e-9 * scale)
    assert math.hypot(fy, fz) == pytest.approx(EPS * abs(a1 - a2), abs=1e-9 * scale)
    if step_mm == 0.0:
        assert math.hypot(fy, fz) < 1e-9 * scale  # even engagement: no lateral force
    else:
        assert d2 < d1 and math.hypot(fy, fz) > 0.05 * scale


def test_an_under_gauge_bit_pushed_sideways_touches_with_the_wall_law() -> None:
    gauge = 1.0e-3
    case = override_case(load_case(), {"contact.bit_gauge_clearance_m": gauge}, "<gauge>")
    model = build_model(case)
    assert model.clearance_m[-1] == pytest.approx(gauge)
    full = build_model(load_case())
    assert full.clearance_m[-1] == 0.0  # the default: full gauge, centred
    k_c = case.contact.stiffness_n_m
    mass = np.full(model.n_nodes, 100.0)
    contact = contact_arrays(model.clearance_m, model.contact_radius_m, case.contact, mass, 0.3)
    b = DOF_PER_NODE * (model.n_nodes - 1)
    for push in (0.9e-3, 1.5e-3, 2.0e-3):
        q = np.zeros(model.n_dofs)
        v = np.zeros(model.n_dofs)
        q[b + 1] = -push * math.cos(0.3)  # towards the low side, a little off y
        q[b + 2] = push * math.sin(0.3)
        contact_restart(contact, q)
        out = np.zeros(model.n_dofs)
        contact_forces(contact, q, v, 8000.0, out, True)
        expected = k_c * max(push - gauge, 0.0)
        assert contact.normal_force_n[-1] == pytest.approx(expected, abs=1e-6 * k_c * gauge)
        # pushed back towards the axis, along the push
        assert math.hypot(out[b + 1], out[b + 2]) == pytest.approx(expected, rel=1e-9, abs=1e-6)
        if expected > 0.0:
            assert out[b + 1] > 0.0 and out[b + 2] < 0.0


def test_gauge_clearance_is_validated_naming_the_key() -> None:
    with pytest.raises(CaseError) as err:
        override_case(load_case(), {"contact.bit_gauge_clearance_m": -1e-3}, "<gauge>")
    assert "contact.bit_gauge_clearance_m" in str(err.value)
