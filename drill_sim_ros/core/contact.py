"""Wall contact with resultant-slip friction (paper eq. 5; docs/model.md, "Wall contact").

Normal force: penalty spring k_c (r − c) plus a contact damper, for r beyond the clearance c.
Friction opposes the resultant slip of the contact point — axial sliding plus the
circumferential velocity (lateral velocity along the wall + r_o φ̇) — with a coefficient that
falls from static to kinetic (exponential Stribeck curve) and is regularised near zero slip,
``s / sqrt(s² + v_r²)``, so the force is smooth and the iteration converges.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np
from numpy.typing import NDArray

from .banded import FAST
from .case import ContactConfig

__all__ = [
    "ContactArrays",
    "contact_arrays",
    "contact_forces",
    "friction_coefficient",
    "wall_contact_forces",
]

FloatArray = NDArray[np.float64]


@numba.njit(cache=True, error_model="numpy")
def friction_coefficient(
    slip_m_s: float, mu_static: float, mu_kinetic: float, stribeck_m_s: float
) -> float:  # pragma: no cover
    """μ(v) = μ_k + (μ_s − μ_k) exp(−|v| / v_s).

    Args:
        slip_m_s: slip speed (m/s).
        mu_static: static coefficient (-).
        mu_kinetic: kinetic coefficient (-).
        stribeck_m_s: decay velocity v_s (m/s).

    Returns:
        The friction coefficient (-).
    """
    return mu_kinetic + (mu_static - mu_kinetic) * math.exp(-abs(slip_m_s) / stribeck_m_s)


@numba.njit(cache=True, fastmath=FAST, error_model="numpy")
def wall_contact_forces(
    q: FloatArray,
    vel: FloatArray,
    clearance_m: FloatArray,
    contact_radius_m: FloatArray,
    stiffness_n_m: float,
    damping_n_s_m: float,
    mu_static: float,
    mu_kinetic: float,
    stribeck_m_s: float,
    regularisation_m_s: float,
    force: FloatArray,
    normal_force_n: FloatArray,
) -> int:  # pragma: no cover
    """Add wall-contact forces of every node (but the guided top node) to ``force``.

    Args:
        q: displacements (n,) in node frames.
        vel: velocities (n,).
        clearance_m: radial clearance per node (m).
        contact_radius_m: contact surface radius per node (m).
        stiffness_n_m: contact stiffness k_c (N/m).
        damping_n_s_m: contact damping (N·s/m), acting only while the normal force is positive.
        mu_static: static friction coefficient.
        mu_kinetic: kinetic friction coefficient.
        stribeck_m_s: Stribeck decay velocity (m/s).
        regularisation_m_s: friction regularisation velocity v_r (m/s).
        force: external force vector (n,), accumulated into.
        normal_force_n: output normal force per node (N).

    Returns:
        The number of nodes in contact.
    """
    n_nodes = clearance_m.size
    count = 0
    normal_force_n[0] = 0.0
    for i in range(1, n_nodes):
        b = 6 * i
        y = q[b + 1]
        z = q[b + 2]
        r = math.sqrt(y * y + z * z)
        c = clearance_m[i]
        if r <= c or r < 1e-12:
            normal_force_n[i] = 0.0
            continue
        ny = y / r
        nz = z / r
        vy = vel[b + 1]
        vz = vel[b + 2]
        fn = stiffness_n_m * (r - c) + damping_n_s_m * (ny * vy + nz * vz)
        if fn <= 0.0:
            normal_force_n[i] = 0.0
            continue
        count += 1
        normal_force_n[i] = fn
        ro = contact_radius_m[i]
        vt = -nz * vy + ny * vz + ro * vel[b + 3]
        va = vel[b]
        s = math.sqrt(va * va + vt * vt)
        mu = mu_kinetic + (mu_static - mu_kinetic) * math.exp(-s / stribeck_m_s)
        scale = mu * fn / math.sqrt(s * s + regularisation_m_s * regularisation_m_s)
        fa = -scale * va
        ft = -scale * vt
        force[b] += fa
        force[b + 1] += -fn * ny - ft * nz
        force[b + 2] += -fn * nz + ft * ny
        force[b + 3] += ro * ft
    return count


class ContactArrays(NamedTuple):
    """The wall contact as the compiled step sees it (:func:`wall_contact_forces`'s inputs).

    Attributes:
        clearance_m: radial clearance per node (m).
        contact_radius_m: contact surface radius per node (m).
        stiffness_n_m: contact stiffness k_c (N/m).
        damping_n_s_m: contact damping (N·s/m).
        mu_static: static friction coefficient (-).
        mu_kinetic: kinetic friction coefficient (-).
        stribeck_m_s: Stribeck decay velocity (m/s).
        regularisation_m_s: friction regularisation velocity (m/s).
        normal_force_n: output, normal force per node at the last evaluation (N).
    """

    clearance_m: FloatArray
    contact_radius_m: FloatArray
    stiffness_n_m: float
    damping_n_s_m: float
    mu_static: float
    mu_kinetic: float
    stribeck_m_s: float
    regularisation_m_s: float
    normal_force_n: FloatArray


def contact_arrays(
    clearance_m: FloatArray, contact_radius_m: FloatArray, config: ContactConfig
) -> ContactArrays:
    """:class:`ContactArrays` of a model's nodes and the case's contact section.

    Args:
        clearance_m: radial clearance per node (m).
        contact_radius_m: contact surface radius per node (m).
        config: the case's contact parameters.
    """
    c = config
    return ContactArrays(
        clearance_m, contact_radius_m, float(c.stiffness_n_m), float(c.damping_n_s_m),
        float(c.mu_static), float(c.mu_kinetic), float(c.stribeck_velocity_m_s),
        float(c.regularisation_velocity_m_s), np.zeros(clearance_m.size),
    )  # fmt: skip


@numba.njit(cache=True, error_model="numpy", inline="always")
def contact_forces(
    contact: ContactArrays, q: FloatArray, vel: FloatArray, force: FloatArray
) -> int:  # pragma: no cover
    """:func:`wall_contact_forces` with the parameters of ``contact``; returns the contacts.

    Args:
        contact: the contact data; its ``normal_force_n`` is written.
        q: displacements (n,).
        vel: velocities (n,).
        force: force vector (n,), accumulated into.
    """
    c = contact
    return wall_contact_forces(
        q, vel, c.clearance_m, c.contact_radius_m, c.stiffness_n_m, c.damping_n_s_m,
        c.mu_static, c.mu_kinetic, c.stribeck_m_s, c.regularisation_m_s, force,
        c.normal_force_n,
    )  # fmt: skip
