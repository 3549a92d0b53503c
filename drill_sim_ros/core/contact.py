"""Wall contact: Hunt–Crossley normal law, Coulomb friction with a true stick state.

Normal force (Hunt & Crossley 1975, linear spring, n = 1; docs/model.md §4): for a penetration
δ = r − c > 0 of the node beyond its radial clearance c,

    F_n = max(0, k_c δ (1 + χ δ̇)),   χ = a(e) / v0,

with δ̇ the radial velocity and v0 the approach speed of the contact, stored per node when the
contact begins (clamped below at :data:`MIN_ONSET_SPEED_M_S`). ``a`` solves the exact
restitution relation of this law, ln((1 + a) / (1 − e a)) = a (1 + e)
(:func:`hunt_crossley_factor`, once per case), so a free impact rebounds with the case's
restitution e whatever the node's mass: no force jump at onset and no pull at lift-off.

Friction opposes the resultant slip of the contact point — axial sliding plus the
circumferential velocity (lateral velocity along the wall + r_o φ̇) — through the
elastic–plastic Coulomb law of :mod:`.stick`: below the static limit μ_s F_n the contact
sticks (no creep: its point moves only by a presliding displacement of micrometres), above it
slides with μ(|s|) F_n, the Stribeck curve falling from μ_s to μ_k.

Every evaluation also writes each node's tangent (the symmetric part: normal stiffness with
the Hunt–Crossley damping, the normal's turning, the stick law's consistent tangent) on its
(u, v, w, φ), which a hard step puts into the iteration matrix
(:func:`.integrator.refactor_with_tangent`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np
from numpy.typing import NDArray

from .banded import CONTACT_DOFS, FAST
from .case import ContactConfig
from .stick import MODE_FREE, MODE_HOLD, MODE_SLIP, return_map

__all__ = [
    "MIN_ONSET_SPEED_M_S",
    "WALL_STICK_DAMPING_RATIO",
    "WALL_STICK_STIFFNESS_FRACTION",
    "ContactArrays",
    "contact_arrays",
    "contact_commit",
    "contact_forces",
    "contact_restart",
    "friction_coefficient",
    "hunt_crossley_factor",
    "static_wall_forces",
]

FloatArray = NDArray[np.float64]

MIN_ONSET_SPEED_M_S = 0.1
"""Smallest approach speed v0 of the Hunt–Crossley damping χ = a / v0 (m/s).

A contact that starts at rest (the static start, a node rolling onto the wall) would otherwise
get an unbounded χ. Impacts at 0.1 m/s and above (a whirling string's: 0.1–1 m/s) rebound
with the case's e; slower ones keep χ = a / 0.1 s/m, Hunt and Crossley's own constant-χ
reading, and rebound more elastically (e ≈ 1 − 2 a v0 / 0.3), as slow impacts do."""

WALL_STICK_STIFFNESS_FRACTION = 0.05
"""κ: a node's wall-stick spring k_t as a fraction of its iteration-matrix inertia c1 · m.

Rigid on the motion's scale (presliding μ_s F_n / k_t: about 2 µm at 10 kN on a 50 kg node at
the default step) and, being of the inertia term's order, a stuck contact still contracts the
kept iteration until a hard step puts its exact tangent into the matrix."""

WALL_STICK_DAMPING_RATIO = 1.0
"""ζ of the wall-stick spring: damps its own ringing only (nothing while the contact slides).

Critical: at κ = 0.05 the spring's mode is resolved by the step (ω_t h ≈ 0.45) and, less
damped, rings at entry into stick with the amplitude μ_s F_n − μ_k F_n and breaks away early
(the belt benchmark's stick time −55 % at ζ = 0.5; 0.1 % at ζ = 1, tests/test_stick.py)."""


def hunt_crossley_factor(restitution: float) -> float:
    """a = χ v0 of the Hunt–Crossley law (n = 1) that rebounds with restitution e.

    Solves ln((1 + a) / (1 − e a)) = a (1 + e) for its positive root, 0 < a < 1/e, by
    bisection to round-off (the relation is exact for F = K δⁿ (1 + χ δ̇); it follows from
    integrating m v dv/dδ = −K δⁿ (1 + χ v) over the approach and the rebound).

    Args:
        restitution: coefficient of restitution e, 0 < e ≤ 1 (-).

    Returns:
        a (-); 0 for e = 1 (an elastic impact).

    Raises:
        ValueError: if e is not in (0, 1].
    """
    e = float(restitution)
    if not 0.0 < e <= 1.0:
        msg = f"restitution must be in (0, 1], got {e:g}"
        raise ValueError(msg)
    if e == 1.0:
        return 0.0

    def gap(a: float) -> float:
        return math.log((1.0 + a) / (1.0 - e * a)) - a * (1.0 + e)

    # gap < 0 just above 0 (its series starts −(1 − e)(1 + e)² a² / 2) and → +∞ at a → 1/e.
    lo = 0.0
    hi = 1.0 / e
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        if gap(mid) < 0.0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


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
def static_wall_forces(
    q: FloatArray,
    vel: FloatArray,
    clearance_m: FloatArray,
    stiffness_n_m: float,
    damping_n_s_m: float,
    force: FloatArray,
    normal_force_n: FloatArray,
) -> None:  # pragma: no cover
    """Add the frictionless penalty wall forces of the static solution to ``force``.

    Used only to find the static start (Newton on the static residual, and its damped
    pseudo-time relaxation, where ``damping_n_s_m`` is a numerical device on the radial
    velocity, not the dynamic contact law): a string at rest has no friction.

    Args:
        q: displacements (n,) in node frames.
        vel: velocities (n,) (pseudo-time; zeros for the static residual).
        clearance_m: radial clearance per node (m).
        stiffness_n_m: contact stiffness k_c (N/m).
        damping_n_s_m: radial damper of the pseudo-time relaxation (N·s/m).
        force: force vector (n,), accumulated into.
        normal_force_n: output normal force per node (N).
    """
    n_nodes = clearance_m.size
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
        fn = stiffness_n_m * (r - c) + damping_n_s_m * (ny * vel[b + 1] + nz * vel[b + 2])
        if fn <= 0.0:
            normal_force_n[i] = 0.0
            continue
        normal_force_n[i] = fn
        force[b + 1] += -fn * ny
        force[b + 2] += -fn * nz


class ContactArrays(NamedTuple):
    """The wall contact as the compiled step sees it (:func:`contact_forces`'s data).

    Attributes:
        clearance_m: radial clearance per node (m).
        contact_radius_m: contact surface radius per node (m).
        stiffness_n_m: contact stiffness k_c (N/m).
        hunt_crossley_a: a = χ v0 of the case's restitution (-).
        mu_static: static friction coefficient (-).
        mu_kinetic: kinetic friction coefficient (-).
        stribeck_m_s: Stribeck decay velocity (m/s).
        stick_stiffness_n_m: k_t per node, the stick spring (N/m).
        stick_damping_n_s_m: c_t per node (N·s/m), damping only the stick spring's ringing.
        onset_speed_m_s: state, approach speed v0 per node (m/s): of the contact while it
            lasts, else the node's current approach speed (:func:`contact_commit`).
        elastic_m: state, (n_nodes, 2) elastic (axial, circumferential) displacement from
            each node's anchor at the step's start (m).
        start_m: state, (n_nodes, 4) each node's (u, v, w, φ) at the step's start (m, rad).
        trial_m: output, (n_nodes, 2) the elastic displacement at the last evaluation.
        normal_force_n: output, normal force per node at the last evaluation (N).
        stuck: output, 1.0 where the node's friction held at the last evaluation, else 0.0.
        switched: state, 1.0 where the node's stick status changed within the step: it is
            then frozen for the step's remaining iterations (static friction above kinetic
            makes the law discontinuous at break-away, and an iteration could cycle).
        tangent: output, (n_nodes, 4, 4) tangent of the contact's −force on each node's
            (u, v, w, φ) at the last evaluation, velocity terms scaled by c4.
    """

    clearance_m: FloatArray
    contact_radius_m: FloatArray
    stiffness_n_m: float
    hunt_crossley_a: float
    mu_static: float
    mu_kinetic: float
    stribeck_m_s: float
    stick_stiffness_n_m: FloatArray
    stick_damping_n_s_m: FloatArray
    onset_speed_m_s: FloatArray
    elastic_m: FloatArray
    start_m: FloatArray
    trial_m: FloatArray
    normal_force_n: FloatArray
    stuck: FloatArray
    switched: FloatArray
    tangent: FloatArray


def contact_arrays(
    clearance_m: FloatArray,
    contact_radius_m: FloatArray,
    config: ContactConfig,
    node_mass_kg: FloatArray,
    c1: float,
) -> ContactArrays:
    """:class:`ContactArrays` of a model's nodes and the case's contact section.

    Args:
        clearance_m: radial clearance per node (m).
        contact_radius_m: contact surface radius per node (m).
        config: the case's contact parameters.
        node_mass_kg: each node's effective mass for its stick spring (kg): the smaller of
            the lateral mass and the twist inertia over r_o², so both directions of a
            contact's slip contract.
        c1: 1 / (β dt²) of the integrator (1/s²).

    Raises:
        ValueError: for a restitution outside (0, 1] (the case validator refuses it first).
    """
    c = config
    n = clearance_m.size
    k_t = WALL_STICK_STIFFNESS_FRACTION * c1 * node_mass_kg
    c_t = 2.0 * WALL_STICK_DAMPING_RATIO * np.sqrt(k_t * node_mass_kg)
    return ContactArrays(
        clearance_m, contact_radius_m, float(c.stiffness_n_m),
        hunt_crossley_factor(c.restitution), float(c.mu_static), float(c.mu_kinetic),
        float(c.stribeck_velocity_m_s), k_t, c_t, np.full(n, MIN_ONSET_SPEED_M_S),
        np.zeros((n, 2)), np.zeros((n, 4)), np.zeros((n, 2)), np.zeros(n), np.zeros(n),
        np.zeros(n), np.zeros((n, CONTACT_DOFS, CONTACT_DOFS)),
    )  # fmt: skip


@numba.njit(cache=True, error_model="numpy")
def contact_restart(contact: ContactArrays, q: FloatArray) -> None:  # pragma: no cover
    """Anchors at the state ``q`` with no elastic displacement (a run's start or reset).

    Args:
        contact: the contact data; its state is overwritten.
        q: displacements (n,).
    """
    for i in range(contact.start_m.shape[0]):
        b = 6 * i
        for k in range(4):
            contact.start_m[i, k] = q[b + k]
        for k in range(2):
            contact.elastic_m[i, k] = 0.0
            contact.trial_m[i, k] = 0.0
        contact.onset_speed_m_s[i] = MIN_ONSET_SPEED_M_S
        contact.stuck[i] = 0.0
        contact.switched[i] = 0.0
    contact.tangent[:] = 0.0


@numba.njit(cache=True, error_model="numpy", inline="always")
def contact_commit(
    contact: ContactArrays, q: FloatArray, vel: FloatArray
) -> None:  # pragma: no cover
    """Advance the contact state with an accepted step (its last force evaluation's verdict).

    The step's elastic displacements are kept and its end is the next step's start. A node
    pressing on the wall keeps the approach speed its contact began with; every other node
    takes its current approach speed (radial velocity, clamped below at
    :data:`MIN_ONSET_SPEED_M_S`): the v0 of a contact that begins in the next step.

    Args:
        contact: the contact data; its state is updated.
        q: displacements after the step (n,).
        vel: velocities after the step (n,).
    """
    start = contact.start_m
    onset = contact.onset_speed_m_s
    normal = contact.normal_force_n
    for i in range(start.shape[0]):
        b = 6 * i
        for k in range(4):
            start[i, k] = q[b + k]
        contact.elastic_m[i, 0] = contact.trial_m[i, 0]
        contact.elastic_m[i, 1] = contact.trial_m[i, 1]
        contact.switched[i] = 0.0
        if normal[i] > 0.0:
            continue
        y = q[b + 1]
        z = q[b + 2]
        r = math.sqrt(y * y + z * z)
        approach = 0.0
        if r > 1e-12:
            approach = (y * vel[b + 1] + z * vel[b + 2]) / r
        onset[i] = max(approach, MIN_ONSET_SPEED_M_S)


@numba.njit(cache=True, fastmath=FAST, error_model="numpy")
def _wall_forces(
    contact: ContactArrays, q: FloatArray, vel: FloatArray, c4: float, force: FloatArray
) -> int:  # pragma: no cover
    clearance_m = contact.clearance_m
    contact_radius_m = contact.contact_radius_m
    k_c = contact.stiffness_n_m
    hc_a = contact.hunt_crossley_a
    mu_s = contact.mu_static
    mu_k = contact.mu_kinetic
    v_s = contact.stribeck_m_s
    k_t = contact.stick_stiffness_n_m
    c_t = contact.stick_damping_n_s_m
    onset = contact.onset_speed_m_s
    elastic = contact.elastic_m
    trial = contact.trial_m
    start = contact.start_m
    normal_force_n = contact.normal_force_n
    stuck = contact.stuck
    switched = contact.switched
    tangent = contact.tangent
    n_nodes = clearance_m.size
    count = 0
    normal_force_n[0] = 0.0
    for i in range(1, n_nodes):
        b = 6 * i
        y = q[b + 1]
        z = q[b + 2]
        r2 = y * y + z * z
        c = clearance_m[i]
        fn = 0.0
        ny = 0.0
        nz = 0.0
        r = 0.0
        depth = 0.0
        chi = 0.0
        factor = 0.0
        if r2 > c * c and r2 > 1e-24:  # off the wall needs no square root (most nodes)
            r = math.sqrt(r2)
            depth = r - c
            ny = y / r
            nz = z / r
            chi = hc_a / onset[i]
            factor = 1.0 + chi * (ny * vel[b + 1] + nz * vel[b + 2])
            fn = k_c * depth * factor
        if fn <= 0.0:
            if normal_force_n[i] != 0.0:
                for r_ in range(CONTACT_DOFS):
                    for k in range(CONTACT_DOFS):
                        tangent[i, r_, k] = 0.0
            normal_force_n[i] = 0.0
            trial[i, 0] = 0.0
            trial[i, 1] = 0.0
            stuck[i] = 0.0
            continue
        count += 1
        normal_force_n[i] = fn
        ro = contact_radius_m[i]
        vt = -nz * vel[b + 1] + ny * vel[b + 2] + ro * vel[b + 3]
        va = vel[b]
        s = math.sqrt(va * va + vt * vt)
        sliding = (mu_k + (mu_s - mu_k) * math.exp(-s / v_s)) * fn
        du = q[b] - start[i, 0]
        dt_ = -nz * (q[b + 1] - start[i, 1]) + ny * (q[b + 2] - start[i, 2])
        dt_ += ro * (q[b + 3] - start[i, 3])
        if c <= 0.0:
            # A full-gauge node (the bit, a stabiliser at hole size): any lateral motion is
            # penetration, so there is no contact point for friction to act at; the wall
            # centres it (normal law only) and its drag is the bit's (docs/model.md §4).
            force[b + 1] += -fn * ny
            force[b + 2] += -fn * nz
            k_n = k_c * (factor + depth * chi * c4)
            turn = fn / r
            for r_ in range(CONTACT_DOFS):
                for k in range(CONTACT_DOFS):
                    tangent[i, r_, k] = 0.0
            tangent[i, 1, 1] = k_n * ny * ny + turn * (1.0 - ny * ny)
            tangent[i, 1, 2] = (k_n - turn) * ny * nz
            tangent[i, 2, 1] = tangent[i, 1, 2]
            tangent[i, 2, 2] = k_n * nz * nz + turn * (1.0 - nz * nz)
            trial[i, 0] = 0.0
            trial[i, 1] = 0.0
            stuck[i] = 0.0
            continue
        mode = MODE_FREE
        if switched[i] != 0.0:
            mode = MODE_HOLD if stuck[i] != 0.0 else MODE_SLIP
        fa, ft, xa, xt, kaa, kat, ktt, held = return_map(
            elastic[i, 0], elastic[i, 1], du, dt_, va, vt, k_t[i], c_t[i], mu_s * fn,
            sliding, c4, mode,
        )  # fmt: skip
        trial[i, 0] = xa
        trial[i, 1] = xt
        status = 1.0 if held else 0.0
        if status != stuck[i]:
            switched[i] = 1.0
        stuck[i] = status
        force[b] += fa
        force[b + 1] += -fn * ny - ft * nz
        force[b + 2] += -fn * nz + ft * ny
        force[b + 3] += ro * ft
        # Tangent of −force: K_n n nᵀ + (F_n / r)(I − n nᵀ) on (v, w), and G K Gᵀ of the
        # friction with G = [e_u, g_t], g_t = (0, −n_z, n_y, r_o) (symmetric parts only: the
        # friction's dependence on F_n and on the normal's direction is left to the iteration).
        k_n = k_c * (factor + depth * chi * c4)
        turn = fn / r
        gy = -nz
        gz = ny
        tangent[i, 0, 0] = kaa
        tangent[i, 0, 1] = kat * gy
        tangent[i, 0, 2] = kat * gz
        tangent[i, 0, 3] = kat * ro
        tangent[i, 1, 0] = kat * gy
        tangent[i, 2, 0] = kat * gz
        tangent[i, 3, 0] = kat * ro
        tangent[i, 1, 1] = k_n * ny * ny + turn * (1.0 - ny * ny) + ktt * gy * gy
        tangent[i, 1, 2] = k_n * ny * nz - turn * ny * nz + ktt * gy * gz
        tangent[i, 2, 1] = tangent[i, 1, 2]
        tangent[i, 2, 2] = k_n * nz * nz + turn * (1.0 - nz * nz) + ktt * gz * gz
        tangent[i, 1, 3] = ktt * gy * ro
        tangent[i, 3, 1] = tangent[i, 1, 3]
        tangent[i, 2, 3] = ktt * gz * ro
        tangent[i, 3, 2] = tangent[i, 2, 3]
        tangent[i, 3, 3] = ktt * ro * ro
    return count


@numba.njit(cache=True, error_model="numpy", inline="always")
def contact_forces(
    contact: ContactArrays, q: FloatArray, vel: FloatArray, c4: float, force: FloatArray
) -> int:  # pragma: no cover
    """Add the wall-contact forces of every node (but the guided top node) to ``force``.

    Args:
        contact: the contact data; its outputs (normal forces, trial elastic displacements,
            stick flags, tangents) are written.
        q: displacements (n,) in node frames.
        vel: velocities (n,).
        c4: ∂q̇/∂q of the integrator (1/s), for the tangent's velocity terms.
        force: force vector (n,), accumulated into.

    Returns:
        The number of nodes in contact.
    """
    return _wall_forces(contact, q, vel, c4, force)
