"""Linear FE model against closed forms (docs/model.md): natural frequencies, cantilever
deflection, Euler buckling and Greenhill torque from the geometric stiffnesses.

All checks assemble dense K, M (small models) from the banded storage of ``build_model`` and
impose the textbook boundary conditions by deleting DOFs. DOF order per node is
(u, v, w, φ, θy, θz) in the node borehole frame.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg as sl
from scipy.optimize import brentq

from drill_sim_ros.core.model import build_model

U, V, W, PHI, THY, THZ = range(6)
E_PA = 2.1e11
RHO_KG_M3 = 7850.0
G_PA = E_PA / (2.0 * (1.0 + 0.3))


def _free(n_dofs: int, fixed: set[int]) -> np.ndarray:
    return np.array([i for i in range(n_dofs) if i not in fixed])


def _assembled(model, name: str) -> np.ndarray:
    """Dense assembly of a per-element node-frame matrix (element DOFs 6e … 6e+11)."""
    mats = getattr(model, name)
    n = model.n_dofs
    out = np.zeros((n, n))
    for e in range(model.n_elements):
        out[6 * e : 6 * e + 12, 6 * e : 6 * e + 12] += mats[e]
    return out


def _modes_by_energy(freq, vecs, mass, kinds, wanted, count, share=0.99):
    """The first ``count`` modes whose kinetic energy sits (≥ share) on DOF kinds ``wanted``."""
    out = []
    for j in range(freq.size):
        p = vecs[:, j]
        energy = p * (mass @ p)
        if energy[np.isin(kinds, wanted)].sum() / energy.sum() >= share:
            out.append(float(freq[j]))
            if len(out) == count:
                break
    return np.array(out)


def test_axial_and_torsional_frequencies_fixed_free(physics_case, band_to_dense) -> None:
    """Uniform fixed–free bar, first three axial and torsional modes.

    Closed form (Blevins, "Formulas for Natural Frequency and Mode Shape", Table 8-1, bar /
    shaft fixed–free): f_n = (2n − 1) c / (4 L), c = sqrt(E/ρ) axial, sqrt(G/ρ) torsion.
    500 m of 127 mm pipe, 5 m elements, top node fully fixed; the consistent-mass linear
    elements are within 0.03 % at n = 3 (measured: 1.0e-5, 9.3e-5, 2.6e-4, both families).
    """
    length = 500.0
    model = build_model(physics_case(length, 5.0))
    k = band_to_dense(model.stiffness_band)
    m = band_to_dense(model.mass_band)
    keep = _free(model.n_dofs, set(range(6)))
    kk, mm = k[np.ix_(keep, keep)], m[np.ix_(keep, keep)]
    w2, vecs = sl.eigh(kk, mm)
    freq = np.sqrt(np.abs(w2)) / (2.0 * math.pi)
    kinds = keep % 6
    n = np.arange(1, 4)
    for wanted, wave_speed in (
        (U, math.sqrt(E_PA / RHO_KG_M3)),
        (PHI, math.sqrt(G_PA / RHO_KG_M3)),
    ):
        exact = (2 * n - 1) * wave_speed / (4.0 * length)
        found = _modes_by_energy(freq, vecs, mm, kinds, [wanted], 3)
        assert found.size == 3
        np.testing.assert_allclose(found, exact, rtol=0.01)


def test_lateral_frequencies_pinned_pinned(physics_case, band_to_dense) -> None:
    """Pinned–pinned Euler–Bernoulli beam, first three bending frequencies (each twice: v, w).

    Closed form (Blevins, Table 8-1, pinned–pinned beam): f_n = (nπ/L)² sqrt(EI/(ρA)) / (2π).
    Bare 20 m beam, 0.5 m elements, no fluid; v = w = 0 at both ends, u and φ fixed at the top
    (they do not couple). Rotary inertia ρI (in the model) lowers f_3 by ~2e-4 (measured
    −2.2e-5, −8.6e-5, −1.9e-4).
    """
    length = 20.0
    model = build_model(physics_case(length, 0.5))
    sec = model.mesh.sections[0]
    last = 6 * (model.n_nodes - 1)
    keep = _free(model.n_dofs, {U, PHI, V, W, last + V, last + W})
    k = band_to_dense(model.stiffness_band)[np.ix_(keep, keep)]
    m = band_to_dense(model.mass_band)[np.ix_(keep, keep)]
    w2, vecs = sl.eigh(k, m)
    freq = np.sqrt(np.abs(w2)) / (2.0 * math.pi)
    found = _modes_by_energy(freq, vecs, m, keep % 6, [V, W, THY, THZ], 6)
    n = np.arange(1, 4)
    exact = (
        (n * math.pi / length) ** 2
        * math.sqrt(sec.ei_n_m2 / sec.lateral_mass_per_length_kg_m)
        / (2.0 * math.pi)
    )
    np.testing.assert_allclose(found[0::2], exact, rtol=0.01)
    np.testing.assert_allclose(found[1::2], exact, rtol=0.01)


@pytest.mark.parametrize("direction", [V, W])
def test_cantilever_tip_deflection(physics_case, band_to_dense, direction: int) -> None:
    """Cantilever with a lateral tip load P.

    Closed form (Timoshenko & Gere, "Mechanics of Materials", cantilever with end load):
    δ = P L³ / (3 E I), tip slope P L² / (2 E I). Cubic Hermite elements are nodally exact for
    point loads (measured error 1e-11). Slope sign: θz = v', θy = −w' (right-hand rule).
    """
    length = 20.0
    model = build_model(physics_case(length, 1.0))
    ei = model.mesh.sections[0].ei_n_m2
    last = 6 * (model.n_nodes - 1)
    keep = _free(model.n_dofs, set(range(6)))
    k = band_to_dense(model.stiffness_band)[np.ix_(keep, keep)]
    load = 1000.0
    f = np.zeros(model.n_dofs)
    f[last + direction] = load
    q = np.zeros(model.n_dofs)
    q[keep] = np.linalg.solve(k, f[keep])
    assert q[last + direction] == pytest.approx(load * length**3 / (3.0 * ei), rel=0.005)
    slope = load * length**2 / (2.0 * ei)
    if direction == V:
        assert q[last + THZ] == pytest.approx(slope, rel=0.005)
    else:
        assert q[last + THY] == pytest.approx(-slope, rel=0.005)


def _bending_dofs(model, fixed_kinds_at_ends: tuple[int, ...]) -> np.ndarray:
    last_node = model.n_nodes - 1
    return np.array(
        [
            i
            for i in range(model.n_dofs)
            if i % 6 in (V, W, THY, THZ)
            and not (i // 6 in (0, last_node) and i % 6 in fixed_kinds_at_ends)
        ]
    )


def test_euler_buckling_load_from_geometric_stiffness(physics_case, band_to_dense) -> None:
    """Pinned–pinned column, all elements at the same compressive force P.

    Closed form (Timoshenko & Gere, "Theory of Elastic Stability", §2.1): P_cr = π² E I / L².
    ``geometric_axial`` is per newton of tension, so compression P gives K − P K_G and the
    buckling load is the lowest eigenvalue of K φ = P K_G φ on the bending DOFs (v = w = 0 at
    both ends). Measured error 5e-8 (40 elements). Buckling must *emerge*: K − P K_G is
    positive definite just below P_cr and indefinite just above.
    """
    length = 20.0
    model = build_model(physics_case(length, 0.5))
    ei = model.mesh.sections[0].ei_n_m2
    dofs = _bending_dofs(model, (V, W))
    k = band_to_dense(model.stiffness_band)[np.ix_(dofs, dofs)]
    kg = _assembled(model, "geometric_axial")[np.ix_(dofs, dofs)]
    loads = sl.eigh(k, kg, eigvals_only=True)
    p_cr = math.pi**2 * ei / length**2
    assert loads[0] == pytest.approx(p_cr, rel=0.02)
    assert loads[1] == pytest.approx(p_cr, rel=0.02)  # the other bending plane
    assert np.linalg.eigvalsh(k - 0.98 * p_cr * kg).min() > 0.0
    assert np.linalg.eigvalsh(k - 1.02 * p_cr * kg).min() < 0.0


def _critical_torque(model, band_to_dense, fixed: tuple[int, ...]) -> float:
    """Smallest |T| at which K + T K_T becomes singular (K_T symmetric: ±T pairs)."""
    dofs = _bending_dofs(model, fixed)
    k = band_to_dense(model.stiffness_band)[np.ix_(dofs, dofs)]
    kt = _assembled(model, "geometric_torque")[np.ix_(dofs, dofs)]
    mu = sl.eigh(kt, k, eigvals_only=True)  # K_T φ = μ K φ  ⇒  T = −1/μ
    return 1.0 / float(np.abs(mu).max())


def test_greenhill_torque_clamped_shaft(physics_case, band_to_dense) -> None:
    """Clamped–clamped shaft under torque (v = w = θy = θz = 0 at both ends).

    Closed form (Greenhill 1883; Ziegler, "Principles of Structural Stability"): with
    both ends clamped the end work terms vanish, so every torque type (axial, semi- and
    quasi-tangential) gives the same T_cr = s E I / L, s = 2 x₁ with tan x₁ = x₁
    (x₁ = 4.4934, s = 8.9868). Measured FE value 8.98685 (40 elements), error 4e-6.
    """
    length = 20.0
    model = build_model(physics_case(length, 0.5))
    ei = model.mesh.sections[0].ei_n_m2
    x1 = brentq(lambda x: math.tan(x) - x, 4.4, 4.6)
    t_cr = _critical_torque(model, band_to_dense, (V, W, THY, THZ))
    assert t_cr == pytest.approx(2.0 * x1 * ei / length, rel=0.01)


def test_greenhill_torque_pinned_matches_its_variational_closed_form(
    physics_case, band_to_dense
) -> None:
    """Pinned shaft: the FE value is converged to the closed form of the functional it uses.

    ``geometric_torque`` discretises U_T = (T/2) ∫ (v' w'' − w' v'') dx. With u = v + i w,
    τ = T/(EI), the Euler–Lagrange equation is u'''' + iτ u''' = 0 and the natural end
    conditions (pinned: u = 0, end slopes free) are u'' + i(τ/2) u' = 0 — a bending moment of
    half the torque times the slope. Solving with u = A + Bx + Cx² + D e^{−iτx} gives
    e^{−is} = (6i − s)/(6i + s), s = τL, whose lowest root solves s = π + 2 atan(6/s):
    s = 4.91129 (derivation in this docstring; cf. Ziegler, op. cit., on how the end-moment law
    changes Greenhill's pinned result). Measured: 4.911289 (0.5 m elements), 4.911288 (0.25 m).
    """
    length = 20.0
    s_exact = brentq(lambda s: s - math.pi - 2.0 * math.atan(6.0 / s), 3.0, 6.0)
    for element in (0.5, 0.25):
        model = build_model(physics_case(length, element))
        ei = model.mesh.sections[0].ei_n_m2
        t_cr = _critical_torque(model, band_to_dense, (V, W))
        assert t_cr * length / ei == pytest.approx(s_exact, rel=1e-4)


@pytest.mark.xfail(
    strict=True,
    reason=(
        "geometric_torque (T/2 ∫ v'w'' − w'v'') with pinned ends gives the converged "
        "T_cr = 4.9113 EI/L, 21.8 % below Greenhill's 2π EI/L = 6.2832 EI/L: its natural end "
        "condition applies half the torque-slope moment (EI u'' = −i T u'/2) instead of "
        "Greenhill's full one (EI u'' = −i T u'). A modelling choice to document or change, "
        "not a discretisation error."
    ),
)
def test_greenhill_torque_pinned_shaft_2pi(physics_case, band_to_dense) -> None:
    """Pinned shaft (v = w = 0 at both ends, slopes free) under end torque.

    Closed form (Greenhill 1883; Timoshenko & Gere, "Theory of Elastic Stability", buckling
    of shafts under torsion):
    T_cr = 2π E I / L (the closed form for a shaft under torque, quoted for the semi-tangential
    torque after Ziegler). Expected within 2 %.
    """
    length = 20.0
    model = build_model(physics_case(length, 0.5))
    ei = model.mesh.sections[0].ei_n_m2
    t_cr = _critical_torque(model, band_to_dense, (V, W))
    assert t_cr == pytest.approx(2.0 * math.pi * ei / length, rel=0.02)
