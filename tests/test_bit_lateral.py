"""The bit end laterally: gauge contact of an under-gauge bit, the lateral resultant of the PDC
cutters' forces, and the bit end free in its hole.

Closed forms:

* the cutters' tangential forces ε A_i act against each cutter's motion, along
  (sin α_i, −cos α_i) in the bit node's (y, z) for α_i the cutter's angle (its blade's angle
  plus the bit's twist): their lateral resultant is ε Σ A_i (sin α_i, −cos α_i) — for two
  cutters on opposite blades ε (A₁ − A₂) (sin α₁, −cos α₁), zero when they cut alike (RGD:
  Richard, Germay & Detournay 2007, the cutting force ε A per cutter);
* a bit under gauge by g pushed sideways by δ > g touches with the wall law's elastic force
  k_c (δ − g) (at rest: the Hunt–Crossley damping is zero), and not at all for δ < g;
* an imbalanced shaft pinned above and free below (the bit clear of its wall) whirls forward
  synchronously with the exact rotating-shaft amplitude: EI (1 + iβΩ) W⁗ + m (−Ω² + iαΩ) W
  = m_s e Ω² on each uniform segment (the continuous Jeffcott rotor; Genta, "Dynamics of
  Rotating Systems", §4), W and W″ zero at the pin, W, its slope, EI W″ and EI W‴ continuous between
  the segments, W″ and W‴ zero at the free end.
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
from drill_sim_ros.core.simulation import Simulation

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
    gauge = 1.5e-3
    case = override_case(load_case(), {"contact.bit_gauge_clearance_m": gauge}, "<gauge>")
    model = build_model(case)
    # both nodes of the 2 m bit element, its top (beside the stabiliser) included
    np.testing.assert_allclose(model.clearance_m[-2:], gauge)
    # the field case's bit is free by 1 mm, the paper's full gauge (docs/model.md §4)
    np.testing.assert_allclose(build_model(load_case()).clearance_m[-2:], 1e-3)
    assert build_model(load_case("paper")).clearance_m[-1] == 0.0
    k_c = case.contact.stiffness_n_m
    mass = np.full(model.n_nodes, 100.0)
    contact = contact_arrays(model.clearance_m, model.contact_radius_m, case.contact, mass, 0.3)
    b = DOF_PER_NODE * (model.n_nodes - 1)
    for push in (1.4e-3, 2.0e-3, 2.5e-3):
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


def _pinned_free_whirl(segments, omega: float, e: float, beta: float) -> complex:
    """The free end's forward whirl W(L) of a shaft of uniform ``segments`` (length, EI,
    lateral mass, steel mass, damping per mass α + c_f / m), pinned at x = 0 and free at its
    end, spun at Ω with eccentricity e on every segment (module docstring's closed form)."""
    n = len(segments)
    matrix = np.zeros((4 * n, 4 * n), dtype=complex)
    rhs = np.zeros(4 * n, dtype=complex)

    def basis(lam: complex, x: float, derivative: int) -> np.ndarray:
        c, s_, ch, sh = np.cos(lam * x), np.sin(lam * x), np.cosh(lam * x), np.sinh(lam * x)
        rows = ([c, s_, ch, sh], [-s_, c, sh, ch], [-c, -s_, ch, sh], [s_, -c, sh, ch])
        return np.array(rows[derivative]) * lam**derivative

    params = []
    for length, ei, mass, steel, alpha in segments:
        lam = (mass * (omega**2 - 1j * alpha * omega) / (ei * (1 + 1j * beta * omega))) ** 0.25
        particular = steel * e * omega**2 / (mass * (-(omega**2) + 1j * alpha * omega))
        params.append((length, ei, lam, particular))
    _, _, lam0, p0 = params[0]
    matrix[0, 0:4] = basis(lam0, 0.0, 0)  # pinned: W(0) = 0 ...
    rhs[0] = -p0
    matrix[1, 0:4] = basis(lam0, 0.0, 2)  # ... and W''(0) = 0
    row = 2
    for k in range(n - 1):
        length, ei, lam, p = params[k]
        _, ei_next, lam_next, p_next = params[k + 1]
        a, b = 4 * k, 4 * (k + 1)
        for derivative, scale, scale_next in (
            (0, 1, 1),
            (1, 1, 1),
            (2, ei, ei_next),
            (3, ei, ei_next),
        ):
            matrix[row, a : a + 4] = scale * basis(lam, length, derivative)
            matrix[row, b : b + 4] = -scale_next * basis(lam_next, 0.0, derivative)
            if derivative == 0:
                rhs[row] = p_next - p
            row += 1
    length, _, lam, p = params[-1]
    matrix[row, 4 * (n - 1) :] = basis(lam, length, 2)  # free: no moment, no shear
    matrix[row + 1, 4 * (n - 1) :] = basis(lam, length, 3)
    coef = np.linalg.solve(matrix, rhs)
    return complex(coef[4 * (n - 1) :] @ basis(lam, length, 0) + p)


def test_a_bit_free_in_its_hole_whirls_with_the_pinned_free_shaft_amplitude(
    physics_case, stations
) -> None:
    """20 m of 127 mm pipe (no gravity, no fluid) pinned by the top drive's guide, ending in a
    0.1 m, 200 mm bit under gauge by 20 mm — free in its hole — with e = 3 mm, spun at 40 rpm:
    the bit's steady forward orbit radius is the closed-form free end's within 3 %, it never
    touches its wall, and its sensor row reads forward whirl at the rotation frequency. (A
    full-gauge bit clamps the same shaft instead: tests/test_whirl.py.)"""
    length, hole, gauge, alpha, e = 20.0, 0.2, 0.02, 2.0, 0.003
    bit_length = 0.1
    sections = [
        {"name": "shaft", "length_m": length, "outer_diameter_m": 0.127,
         "inner_diameter_m": 0.1086, "element_length_m": 1.0},
        {"name": "bit", "length_m": bit_length, "outer_diameter_m": hole,
         "inner_diameter_m": 0.05, "element_length_m": bit_length},
    ]  # fmt: skip
    rpm = 40.0
    case = physics_case(
        sections=sections,
        survey=stations((0, 0, 0), (length + bit_length, 0, 0)),
        overrides={
            "gravity_m_s2": 1e-6, "well.hole_diameter_m": hole,
            "contact.bit_gauge_clearance_m": gauge,
            "damping.lateral_alpha_1_s": alpha, "top_drive.ramp_rpm_per_s": 20.0,
            "operation.rpm": 0.0, "string.eccentricity_m": e,
        },
    )  # fmt: skip
    sim = Simulation(case)
    omega = rpm * 2.0 * math.pi / 60.0
    sim.set_setpoints(rpm=rpm)
    sim.advance(round((rpm / 20.0 + 6.0) / sim.dt_s))  # the ramp, then the transient dies
    sim.reset_statistics()
    bit = DOF_PER_NODE * (sim.model.n_nodes - 1)
    radii = []
    for _ in range(100):
        sim.advance(round(0.015 / sim.dt_s))
        radii.append(math.hypot(sim.state.q[bit + 1], sim.state.q[bit + 2]))
    fluid = case.fluid.lateral_damping_n_s_m2
    segments = [
        (sec_length, sec.ei_n_m2, sec.lateral_mass_per_length_kg_m,
         sec.steel_mass_per_length_kg_m, alpha + fluid / sec.lateral_mass_per_length_kg_m)
        for sec_length, sec in zip((length, bit_length), sim.model.mesh.sections, strict=True)
    ]  # fmt: skip
    expected = abs(_pinned_free_whirl(segments, omega, e, sim.model.stiffness_beta_s))
    assert expected < 0.5 * gauge  # the closed form's bit is clear of its wall
    assert np.mean(radii) == pytest.approx(expected, rel=0.03)
    assert (max(radii) - min(radii)) < 0.03 * expected  # steady: a circle
    bit_row = sim.statistics().points[-1]
    assert bit_row.name == "bit" and bit_row.contact_fraction == 0.0
    assert bit_row.whirl.direction == "forward"
    assert bit_row.whirl.frequency_hz == pytest.approx(omega / (2.0 * math.pi), rel=0.02)
