"""The rig's stepping loop compiled: controllers, solver step, bit history and statistics.

:func:`advance_rig` runs ``n_steps`` whole steps of :class:`~.simulation.Simulation` in one
compiled call, in exactly the order of the Python reference path
(:meth:`.simulation.Simulation._python_step`): top-drive ramp, autodriller command, external
load, the compiled solver step (:func:`.fused_step.fused_step`), then the commits — top-drive
integral, block and hook load, the PDC bit's angle history and ROP — and the run statistics.
Every update is the same compiled function the Python path calls, so the two paths agree to
round-off (a test checks it); what the loop saves is the Python between the steps (≈ 45 µs
a step measured, a quarter of a step's cost), which is what lets the node keep up with real
time. The loop stops early, before committing, at a step the solver cannot take.

State lives in arrays owned by the Python objects (``TD_*``, ``HS_*``, ``BV_*`` slots, the
history cursor, the statistics sums), updated in place, so the adapters read it between calls.
"""

from __future__ import annotations

from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

from .bit_model import BV_MAX_ANGLE, BV_ROP, STUCK_SPEED_RAD_S
from .fused_step import fused_step
from .hoist import (
    HS_HOOK_LOAD,
    HS_OFF_BOTTOM_HOOK_LOAD,
    hoist_command,
    hoist_commit,
    hoist_force_constant,
)
from .integrator import prepare_linear
from .pdc_bit import pdc_commit
from .statistics import accumulate_step
from .top_drive import (
    TD_AT_SPEED_S,
    TD_INTEGRAL,
    TD_REFERENCE,
    TD_TORQUE,
    top_drive_commit,
    top_drive_ramp,
)

__all__ = ["OUT_ITERATIONS", "OUT_STATUS", "OUT_STEPS", "advance_rig", "compiled_entry"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

OUT_STEPS = 0
"""Slot of ``counts``: steps completed by the call."""
OUT_STATUS = 1
"""Slot: solver status of the step that stopped the call (0 when all ran)."""
OUT_ITERATIONS = 2
"""Slot: Newton iterations of the completed steps."""

_U0 = 0
_PHI0 = 3


@numba.njit(cache=True, error_model="numpy")
def advance_rig(
    n_steps: int,
    state: tuple[Any, ...],
    scratch: tuple[Any, ...],
    solver: tuple[Any, ...],
    dofs: IntArray,
    refresh: IntArray,
    max_iterations: int,
    model: tuple[Any, ...],
    has_bit: bool,
    bit_dof: int,
    bit_md_ref: float,
    bit: tuple[Any, ...],
    cursor: IntArray,
    clock: IntArray,
    rig: tuple[Any, ...],
    rpm_setpoint_rad_s: float,
    wob_setpoint_n: float,
    statistics: tuple[Any, ...],
    point_nodes: IntArray,
    report: FloatArray,
    counts: IntArray,
) -> None:  # pragma: no cover
    """Advance up to ``n_steps`` steps in place (see the module docstring).

    Args:
        n_steps: steps to take.
        state: (q, v, a) of the current state, overwritten with the final one, then three
            scratch vectors of the same size.
        scratch: (dq, work, delta, rhs, fnl, fnl_new, f_ext), each (n,).
        solver: (tracked linear forces, K0ᵀ band, Mᵀ band, K0 node row blocks, J0 factor in
            node blocks, damping diagonal, Woodbury Z, S, correction,
            (dt, β_R, c1, c4, tolerance)).
        dofs: boundary DOFs of the low-rank bit tangent.
        refresh: the solver's (linear forces valid, steps since recomputed).
        max_iterations: Newton iteration limit.
        model: (axial-force row, torque row, reference tension, node-to-chord map, K_G, K_T,
            G element blocks, imbalance, held string force, axial force, torque, clearance,
            contact radius, contact parameters, normal force, gravity load).
        has_bit: whether a PDC bit is on the end (else a free end).
        bit_dof: the bit node's first DOF.
        bit_md_ref: the bit node's reference MD (m).
        bit: (history angle, surface, step rings, cutter radius, half diameter, cos rake,
            height, predecessor angles, heights, kernel parameters, depth out, delay out,
            force out, 2×2 tangent, bit state ``BV_*``, (history resolution, lead)).
        cursor: the history's (head, count).
        clock: the bit's step counter.
        rig: (top-drive state, its parameters, its iteration parameters, hoist state, its
            parameters).
        rpm_setpoint_rad_s: top-drive speed setpoint (rad/s).
        wob_setpoint_n: WOB setpoint (N).
        statistics: the accumulator's arrays (:meth:`.StatisticsAccumulator.arrays`).
        point_nodes: telemetry point nodes.
        report: the last step's (iterations, converged, ratio, contacts, last max |δ|).
        counts: receives ``OUT_*`` (steps done, status, iterations).
    """
    q0, v0, a0, q1, v1, a1 = state
    qa, va, aa = q0, v0, a0
    dq, work, delta, rhs, fnl, fnl_new, f_ext = scratch
    linear, stiffness_t, mass_t, k0_rows, blocks, damping, z, s, corr, solver_params = solver
    (
        axial_row, torque_row, reference_tension, node_to_chord, kg4, kt4, gy4, imbalance,
        string_force, axial_force, torque, clearance, contact_radius, contact_params,
        normal_force, gravity,
    ) = model  # fmt: skip
    (
        h_angle, h_surface, h_step, c_radius, c_half, c_cos, c_height, p_angle, p_height,
        bit_params, depth_out, delay_out, bit_out, tangent, bit_vec, hist_params,
    ) = bit  # fmt: skip
    td, td_params, td_iter, hs, hs_params = rig
    dt = solver_params[0]
    beta_r = solver_params[1]
    counts[OUT_STEPS] = 0
    counts[OUT_STATUS] = 0
    counts[OUT_ITERATIONS] = 0
    done = 0
    for _ in range(n_steps):
        top_drive_ramp(td, td_params, rpm_setpoint_rad_s, dt)
        hoist_command(hs, hs_params, wob_setpoint_n, bit_out[6] > 0.0, dt, td[TD_AT_SPEED_S])
        for i in range(f_ext.size):
            f_ext[i] = gravity[i]
        f_ext[_PHI0] += td_params[0] * td[TD_REFERENCE] + td_params[1] * td[TD_INTEGRAL]
        f_ext[_U0] += hoist_force_constant(hs, hs_params, dt)
        td_iter[0] = td_params[0]
        td_iter[1] = td[TD_REFERENCE]
        td_iter[2] = td_params[1] * td[TD_INTEGRAL]
        td_iter[3] = td_params[3]
        if has_bit:
            bit_params[7] = float(clock[0] + 1)
        prepare_linear(refresh, q0, v0, a0, mass_t, stiffness_t, damping, beta_r, work, linear)
        status = fused_step(
            q0, v0, a0, q1, v1, a1, dq, work, delta, rhs, fnl, fnl_new, linear, f_ext,
            k0_rows, blocks, damping, z, s, dofs, corr, solver_params,
            max_iterations, axial_row, torque_row, reference_tension, node_to_chord, kg4, kt4,
            gy4, imbalance, string_force, axial_force, torque, clearance, contact_radius,
            contact_params, normal_force, has_bit, bit_dof, bit_md_ref, h_angle, h_surface,
            h_step, cursor[0], cursor[1], c_radius, c_half, c_cos, c_height, p_angle, p_height,
            bit_params, bit_vec[BV_MAX_ANGLE], depth_out, delay_out, bit_out, tangent, td_iter,
            report,
        )  # fmt: skip
        if status != 0:
            refresh[0] = 0
            counts[OUT_STATUS] = status
            break
        counts[OUT_ITERATIONS] += int(report[0])
        top_drive_commit(td, td_params, v1[_PHI0], dt)
        hoist_commit(hs, hs_params, q1[_U0], v1[_U0], dt)
        if has_bit:
            pdc_commit(
                h_angle, h_surface, h_step, cursor, bit_vec, clock, q1[bit_dof + 3],
                bit_md_ref + q1[bit_dof], dt, hist_params[0], hist_params[1],
            )  # fmt: skip
        on_bottom = bit_out[6] > 0.0
        omega = v1[bit_dof + 3]
        accumulate_step(
            q1, v1, a1, normal_force, point_nodes, statistics, td[TD_TORQUE], hs[HS_HOOK_LOAD],
            hs[HS_OFF_BOTTOM_HOOK_LOAD] - hs[HS_HOOK_LOAD], bit_out[0], bit_out[1],
            bit_vec[BV_ROP], omega, on_bottom, on_bottom and abs(omega) < STUCK_SPEED_RAD_S,
            v1[bit_dof], report[1] > 0.5,
        )  # fmt: skip
        q0, q1 = q1, q0
        v0, v1 = v1, v0
        a0, a1 = a1, a0
        done += 1
    counts[OUT_STEPS] = done
    if done % 2 == 1:
        # The newest state sits in the scratch vectors: hand it back in the state vectors.
        for i in range(qa.size):
            qa[i] = q0[i]
            va[i] = v0[i]
            aa[i] = a0[i]


def compiled_entry(dispatcher: Any) -> Any:
    """The compiled entry point of a numba function with exactly one signature, else itself.

    Calling it skips the dispatcher's type resolution of the arguments (≈ 10 µs for the
    long argument lists of the step kernels).
    """
    if len(dispatcher.signatures) == 1:
        return dispatcher.overloads[dispatcher.signatures[0]].entry_point
    return dispatcher
