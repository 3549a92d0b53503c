"""One solver step compiled end to end: Newmark + modified Newton + the string's forces.

This is the hot loop of :class:`~.simulation.Simulation` for the default configuration
(``jacobian: reuse`` with a PDC bit or a free bit end). It does exactly what
:meth:`.integrator.NewmarkSolver.step` does with the simulation's Python force callback —
predictor, held string forces, per-iteration wall contact, PDC bit (with its rank-2 tangent
through the Woodbury update), top-drive saturation, banded solves, the convergence test — but
in one compiled call, so a step pays no Python dispatch per iteration. The Python path stays
as the reference implementation (and for the other bit models); a test checks that both give
the same trajectory.
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

from .banded import BlockFactor, block_cholesky_solve, block_symv
from .contact import wall_contact_forces
from .integrator import (
    _correction_ratio,
    _incremental_rhs,
    _low_rank_correct,
    _predict,
    _predicted_residual,
    _update,
)
from .pdc_bit import _pdc_forces
from .string_forces import string_nonlinear_forces

__all__ = ["fused_step"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

STATUS_OK = 0
STATUS_NONFINITE = 1
STATUS_GROWING = 2


@numba.njit(cache=True, error_model="numpy")
def _iteration_forces(
    q: FloatArray,
    v: FloatArray,
    string_force: FloatArray,
    out: FloatArray,
    clearance: FloatArray,
    contact_radius: FloatArray,
    contact_params: FloatArray,
    normal_force: FloatArray,
    has_bit: bool,
    bit_dof: int,
    bit_md_ref: float,
    hist_angle: FloatArray,
    hist_surface: FloatArray,
    hist_step: FloatArray,
    hist_head: int,
    hist_count: int,
    cutter_radius: FloatArray,
    cutter_half_diameter: FloatArray,
    cutter_cos_rake: FloatArray,
    cutter_height: FloatArray,
    pred_angle: FloatArray,
    pred_height: FloatArray,
    bit_params: FloatArray,
    bit_max_angle: float,
    depth_out: FloatArray,
    delay_out: FloatArray,
    bit_out: FloatArray,
    tangent: FloatArray,
    td_params: FloatArray,
) -> int:  # pragma: no cover
    """out = held string forces + contact + bit + top-drive saturation; returns contacts."""
    for i in range(out.size):
        out[i] = string_force[i]
    count = wall_contact_forces(
        q, v, clearance, contact_radius, contact_params[0], contact_params[1],
        contact_params[2], contact_params[3], contact_params[4], contact_params[5],
        out, normal_force,
    )  # fmt: skip
    if has_bit:
        b = bit_dof
        _pdc_forces(
            hist_angle, hist_surface, hist_step, hist_head, hist_count,
            cutter_radius, cutter_half_diameter, cutter_cos_rake, cutter_height,
            pred_angle, pred_height,
            bit_md_ref + q[b], q[b + 3], bit_max_angle, v[b + 3],
            bit_params[0], bit_params[1], bit_params[2], bit_params[3], bit_params[4],
            bit_params[5], bit_params[6], bit_params[7], bit_params[8], bit_params[9],
            depth_out, delay_out, bit_out,
        )  # fmt: skip
        out[b] -= bit_out[0]
        out[b + 3] -= bit_out[1]
        tangent[0, 0] = bit_out[2]
        tangent[0, 1] = bit_out[3]
        tangent[1, 0] = bit_out[4]
        tangent[1, 1] = bit_out[5]
    # top drive: td_params = (kp, reference, ki·integral, max torque)
    linear = td_params[0] * (td_params[1] - v[3]) + td_params[2]
    if linear > td_params[3]:
        out[3] += td_params[3] - linear
    elif linear < -td_params[3]:
        out[3] += -td_params[3] - linear
    return count


@numba.njit(cache=True, error_model="numpy")
def fused_step(
    q0: FloatArray,
    v0: FloatArray,
    a0: FloatArray,
    q: FloatArray,
    v: FloatArray,
    a: FloatArray,
    dq: FloatArray,
    work: FloatArray,
    delta: FloatArray,
    rhs: FloatArray,
    fnl: FloatArray,
    fnl_new: FloatArray,
    linear: FloatArray,
    f_ext: FloatArray,
    k0_rows: FloatArray,
    blocks: BlockFactor,
    damping: FloatArray,
    z: FloatArray,
    s: FloatArray,
    dofs: IntArray,
    corr: FloatArray,
    solver_params: FloatArray,
    max_iterations: int,
    axial_force_row: FloatArray,
    torque_row: FloatArray,
    reference_tension: FloatArray,
    node_to_chord: FloatArray,
    kg4: FloatArray,
    kt4: FloatArray,
    gy4: FloatArray,
    imbalance: FloatArray,
    string_force: FloatArray,
    axial_force: FloatArray,
    torque: FloatArray,
    clearance: FloatArray,
    contact_radius: FloatArray,
    contact_params: FloatArray,
    normal_force: FloatArray,
    has_bit: bool,
    bit_dof: int,
    bit_md_ref: float,
    hist_angle: FloatArray,
    hist_surface: FloatArray,
    hist_step: FloatArray,
    hist_head: int,
    hist_count: int,
    cutter_radius: FloatArray,
    cutter_half_diameter: FloatArray,
    cutter_cos_rake: FloatArray,
    cutter_height: FloatArray,
    pred_angle: FloatArray,
    pred_height: FloatArray,
    bit_params: FloatArray,
    bit_max_angle: float,
    depth_out: FloatArray,
    delay_out: FloatArray,
    bit_out: FloatArray,
    tangent: FloatArray,
    td_params: FloatArray,
    report: FloatArray,
) -> int:  # pragma: no cover
    """Advance one step in place; returns a status (0 ok, 1 non-finite, 2 growing).

    ``solver_params`` = (dt, β_R, c1, c4, tolerance). ``report`` receives
    (iterations, converged, ratio, contact count, last max |δ|).
    """
    dt = solver_params[0]
    beta_r = solver_params[1]
    c1 = solver_params[2]
    c4 = solver_params[3]
    tol = solver_params[4]
    _predict(q0, v0, a0, dt, beta_r, q, v, a, dq, work)
    for i in range(string_force.size):
        string_force[i] = 0.0
    string_nonlinear_forces(
        q, v, a, axial_force_row, torque_row, reference_tension, node_to_chord, kg4, kt4, gy4,
        imbalance, True, string_force, axial_force, torque,
    )  # fmt: skip
    contacts = _iteration_forces(
        q, v, string_force, fnl, clearance, contact_radius, contact_params, normal_force,
        has_bit, bit_dof, bit_md_ref, hist_angle, hist_surface, hist_step, hist_head,
        hist_count, cutter_radius, cutter_half_diameter, cutter_cos_rake, cutter_height,
        pred_angle, pred_height, bit_params, bit_max_angle, depth_out, delay_out, bit_out,
        tangent, td_params,
    )  # fmt: skip
    block_symv(k0_rows, work, delta)
    _predicted_residual(linear, delta, damping, a0, dt, f_ext, fnl, rhs)
    for k in range(corr.size):
        corr[k] = 0.0
    ratio = np.inf
    previous = np.inf
    iterations = 0
    status = STATUS_OK
    size = 0.0
    for it in range(1, max_iterations + 1):
        iterations = it
        block_cholesky_solve(blocks, rhs, delta)
        if has_bit:
            _low_rank_correct(delta, z, s, tangent, dofs, corr)
        if not _update(delta, dq, q, v, a, q0, c1, c4, linear, rhs, dofs, corr):
            status = STATUS_NONFINITE
            break
        ratio, size = _correction_ratio(delta, dq, tol)
        if ratio <= 1.0:
            break
        if it >= 2 and size > 10.0 * previous and size > 1e-3:
            status = STATUS_GROWING
            break
        previous = size
        if it == max_iterations:
            break
        contacts = _iteration_forces(
            q, v, string_force, fnl_new, clearance, contact_radius, contact_params,
            normal_force, has_bit, bit_dof, bit_md_ref, hist_angle, hist_surface, hist_step,
            hist_head, hist_count, cutter_radius, cutter_half_diameter, cutter_cos_rake,
            cutter_height, pred_angle, pred_height, bit_params, bit_max_angle, depth_out,
            delay_out, bit_out, tangent, td_params,
        )  # fmt: skip
        _incremental_rhs(fnl, fnl_new, rhs, dofs, corr)
        for i in range(fnl.size):
            fnl[i] = fnl_new[i]
    report[0] = iterations
    report[1] = 1.0 if ratio <= 1.0 else 0.0
    report[2] = ratio
    report[3] = contacts
    report[4] = size
    return status
