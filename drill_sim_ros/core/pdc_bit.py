"""PDC bit–rock interaction with state-dependent delays (paper §3, eqs. 6–8; MODEL.md §6).

For every cutter i and each of its N_r predecessors j on the same radial track (the cutters
that swept that track before it: Φ_ij = (θ_j − θ_i) mod 2π, its own previous pass being
Φ = 2π), the delay t_ij solves φ̂(t) − φ̂(t − t_ij) = Φ_ij on the bit's history (see
:mod:`.delay_history`), and the depth of cut is eq. (8),

    d_i = max(0, min_j [ (u(t) − h_i) − (s(t − t_ij) − h_j) ]),

u the bit position (MD), h the cutters' profile heights, s the surface left at that angle.

Forces (Richard, Germay & Detournay 2007; Detournay, Richard & Shepherd 2008): each engaged
cutter carries a tangential cutting force ε A_i and an axial one ζ ε A_i, with A_i the engaged
area — the circular segment of the cutter face at depth d_i, projected on the plane normal to
the cutting direction (a back rake θ turns the circle into an ellipse of semi-axes R and
R cos θ, so A = cos θ · segment(R, d / cos θ)). The wear flats add W_f = σ a l and
T_f = μ γ a W_f / 2 while the bit is in contact (ramped in over ``contact_depth_m`` of cut
so the force is continuous). The torque is regularised in the bit speed,
T = (T_c + T_f) · ω / sqrt(ω² + ω_r²), so a stuck bit resists up to its static torque.

Defaults (default case): ε = 60 MPa, ζ = 0.6, σ = 60 MPa, μ = 0.6, γ = 1, 4 blades — the
Richard–Germay–Detournay-type set used in public axial–torsional codes (MODEL.md §6);
bit radius 82.5 mm; wear flat 1 mm; 13 mm cutters, 20° back rake. Once the deepest cut exceeds
the cutters' exposure (buried cutters) the bit body bears on the rock through a stiff contact
(2×10⁸ N/m) with the wear-flat friction law, so WOB is not capped at full engagement.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

from .banded import FAST
from .bit_model import (
    BV_HOLE_DEPTH,
    BV_MAX_ANGLE,
    BV_ROP,
    BV_SIZE,
    STUCK_SPEED_RAD_S,
    TORQUE_REGULARISATION_RAD_S,
    BitForces,
    BitKinematics,
    BitState,
)
from .case import PdcBitConfig
from .delay_history import DelayHistory, history_lookup, history_push

__all__ = ["PdcBit", "circular_segment_area", "pdc_commit", "predecessor_angles"]

FloatArray = NDArray[np.float64]
BODY_STIFFNESS_N_M = 2.0e8
"""Bit body against rock once the cutters are buried (same order as the wall contact)."""
_TRACK_TOLERANCE = 0.25
"""Cutters whose radii differ by less than this fraction of a cutter diameter share a track."""


def circular_segment_area(radius_m: float, depth_m: float) -> float:
    """Area of a circle of radius R cut at depth h from its edge (closed form), m².

    A = R² acos((R − h)/R) − (R − h) sqrt(2Rh − h²), for 0 ≤ h ≤ 2R.
    """
    h = min(max(depth_m, 0.0), 2.0 * radius_m)
    r = radius_m
    return r * r * math.acos((r - h) / r) - (r - h) * math.sqrt(max(2.0 * r * h - h * h, 0.0))


def predecessor_angles(config: PdcBitConfig) -> tuple[FloatArray, FloatArray]:
    """Predecessor angles Φ_ij and their profile heights for each cutter.

    Returns:
        (angles (n_c, N_r) rad, heights (n_c, N_r) m); fewer predecessors on a track than N_r
        are padded with the track's own previous pass (Φ = 2π) repeated, which leaves the
        minimum of eq. (8) unchanged.
    """
    cutters = config.cutters
    n_r = config.predecessors
    angles = np.zeros((len(cutters), n_r))
    heights = np.zeros((len(cutters), n_r))
    for i, ci in enumerate(cutters):
        found: list[tuple[float, float]] = []
        for cj in cutters:
            if abs(cj.radius_m - ci.radius_m) <= _TRACK_TOLERANCE * ci.diameter_m:
                phi = (cj.blade_angle_rad - ci.blade_angle_rad) % (2.0 * math.pi)
                found.append((phi if phi > 1e-9 else 2.0 * math.pi, cj.profile_height_m))
        found.sort()
        for k in range(n_r):
            phi, height = found[min(k, len(found) - 1)]
            angles[i, k] = phi
            heights[i, k] = height
    return angles, heights


@numba.njit(cache=True, fastmath=FAST, error_model="numpy")
def _pdc_forces(
    angle: FloatArray,
    surface: FloatArray,
    step: FloatArray,
    head: int,
    count: int,
    radius: FloatArray,
    half_diameter: FloatArray,
    cos_rake: FloatArray,
    height: FloatArray,
    pred_angle: FloatArray,
    pred_height: FloatArray,
    md_now: float,
    phi_now: float,
    phi_max: float,
    omega: float,
    epsilon: float,
    zeta: float,
    wear_flat_force: float,
    wear_flat_torque_arm: float,
    contact_depth: float,
    omega_reg: float,
    c4: float,
    now_step: float,
    exposure: float,
    body_stiffness: float,
    depth_out: FloatArray,
    delay_out: FloatArray,
    out: FloatArray,
) -> None:  # pragma: no cover
    """Forces and tangent of the PDC bit; see the module docstring for the physics.

    ``out`` receives (W, T, ∂W/∂u, ∂W/∂φ, ∂T/∂u, ∂T/∂φ, on_bottom, d_max).
    """
    advancing = phi_now > phi_max
    phi_hat = phi_now if advancing else phi_max
    w_cut = 0.0
    t_cut = 0.0
    dw_du = 0.0
    dw_dphi = 0.0
    dt_du = 0.0
    dt_dphi_cut = 0.0
    d_max = 0.0
    d_max_slope = 0.0
    # Cutters on a full-redundancy layout share their predecessor angles: look each distinct
    # angle up once (a small cache scanned linearly) instead of once per cutter.
    cache_n = 0
    cache_key = np.empty(64)
    cache_s = np.empty(64)
    cache_st = np.empty(64)
    cache_slope = np.empty(64)
    cache_found = np.empty(64, dtype=np.bool_)
    for i in range(radius.size):
        best = np.inf
        best_slope = 0.0
        best_step = now_step
        for j in range(pred_angle.shape[1]):
            key = pred_angle[i, j]
            hit = -1
            for c in range(cache_n):
                if cache_key[c] == key:
                    hit = c
                    break
            if hit >= 0:
                s, st, slope, found = (
                    cache_s[hit],
                    cache_st[hit],
                    cache_slope[hit],
                    cache_found[hit],
                )
            else:
                s, st, slope, found = history_lookup(
                    angle, surface, step, head, count, phi_hat - key
                )
                if cache_n < 64:
                    cache_key[cache_n] = key
                    cache_s[cache_n] = s
                    cache_st[cache_n] = st
                    cache_slope[cache_n] = slope
                    cache_found[cache_n] = found
                    cache_n += 1
            if not found:
                continue
            d = md_now - s + pred_height[i, j] - height[i]
            if d < best:
                best = d
                best_slope = slope
                best_step = st
        delay_out[i] = now_step - best_step
        if not (best > 0.0 and best < np.inf):
            # No cut, or no predecessor pass in the history (cannot happen with the span the
            # bit sizes it for): the cutter rests on its own groove, d = 0.
            depth_out[i] = 0.0
            continue
        depth_out[i] = best
        if best > d_max:
            d_max = best
            d_max_slope = best_slope
        r = half_diameter[i]
        c = cos_rake[i]
        h = best / c
        if h >= 2.0 * r:
            area = c * math.pi * r * r
            darea = 0.0
        else:
            area = c * (r * r * math.acos((r - h) / r) - (r - h) * math.sqrt(2.0 * r * h - h * h))
            darea = 2.0 * math.sqrt(2.0 * r * h - h * h)
        w_cut += zeta * epsilon * area
        t_cut += epsilon * area * radius[i]
        dw_du += zeta * epsilon * darea
        dt_du += epsilon * darea * radius[i]
        if advancing:
            dw_dphi -= zeta * epsilon * darea * best_slope
            dt_dphi_cut -= epsilon * darea * radius[i] * best_slope
    level = d_max / contact_depth
    dlevel_du = 1.0 / contact_depth
    dlevel_dphi = -d_max_slope / contact_depth if advancing else 0.0
    if level >= 1.0:
        level = 1.0
        dlevel_du = 0.0
        dlevel_dphi = 0.0
    w_f = wear_flat_force * level
    # Bit body on rock once the deepest cut exceeds the cutters' exposure (buried cutters).
    excess = d_max - exposure
    w_body = body_stiffness * excess if excess > 0.0 else 0.0
    dbody_du = body_stiffness if excess > 0.0 else 0.0
    dbody_dphi = -body_stiffness * d_max_slope if (excess > 0.0 and advancing) else 0.0
    w_f += w_body
    t_static = t_cut + wear_flat_torque_arm * w_f
    root = math.sqrt(omega * omega + omega_reg * omega_reg)
    shape = omega / root
    slope_g = omega_reg * omega_reg / (root * root * root)
    dwf_du = wear_flat_force * dlevel_du + dbody_du
    dwf_dphi = wear_flat_force * dlevel_dphi + dbody_dphi
    out[0] = w_cut + w_f
    out[1] = t_static * shape
    out[2] = dw_du + dwf_du
    out[3] = dw_dphi + dwf_dphi
    out[4] = shape * (dt_du + wear_flat_torque_arm * dwf_du)
    out[5] = t_static * slope_g * c4 + shape * (dt_dphi_cut + wear_flat_torque_arm * dwf_dphi)
    out[6] = 1.0 if d_max > 0.0 else 0.0
    out[7] = d_max


@numba.njit(cache=True, error_model="numpy")
def pdc_commit(
    hist_angle: FloatArray,
    hist_surface: FloatArray,
    hist_step: FloatArray,
    cursor: NDArray[np.int64],
    bit_vec: FloatArray,
    clock: NDArray[np.int64],
    angle_rad: float,
    md_m: float,
    dt_s: float,
    resolution_rad: float,
    lead_rad: float,
) -> None:  # pragma: no cover
    """Push an accepted step into the history; hole depth and ROP from one revolution back.

    Args:
        hist_angle: history ring of angles (rad).
        hist_surface: history ring of surfaces (m).
        hist_step: history ring of steps.
        cursor: the history's (head, count), updated.
        bit_vec: the bit state's ``BV_*`` array, updated.
        clock: the bit's step counter (1,), incremented.
        angle_rad: bit angle after the step (rad).
        md_m: bit MD after the step (m).
        dt_s: step (s).
        resolution_rad: the history's resolution (rad).
        lead_rad: smallest predecessor angle (rad).
    """
    clock[0] += 1
    step = clock[0]
    phi_hat = max(bit_vec[BV_MAX_ANGLE], angle_rad)
    head, count = history_push(
        hist_angle, hist_surface, hist_step, cursor[0], cursor[1], phi_hat, md_m, float(step),
        resolution_rad, lead_rad,
    )  # fmt: skip
    cursor[0] = head
    cursor[1] = count
    now_surface = hist_surface[head]
    back, back_step, _slope, found = history_lookup(
        hist_angle, hist_surface, hist_step, head, count, phi_hat - 2.0 * math.pi
    )
    rop = 0.0
    if found and step - back_step > 0.5:
        rop = max(now_surface - back, 0.0) / ((step - back_step) * dt_s)
    bit_vec[BV_HOLE_DEPTH] = max(bit_vec[BV_HOLE_DEPTH], now_surface)
    bit_vec[BV_ROP] = rop
    bit_vec[BV_MAX_ANGLE] = phi_hat


class PdcBit:
    """PDC bit model (see module docstring).

    Args:
        config: PDC parameters and cutter layout.
        dt_s: solver step (s), for delays reported in seconds.
    """

    def __init__(self, config: PdcBitConfig, dt_s: float) -> None:
        self.config = config
        self.dt_s = dt_s
        cutters = config.cutters
        self.radius = np.array([c.radius_m for c in cutters])
        self.half_diameter = np.array([0.5 * c.diameter_m for c in cutters])
        self.cos_rake = np.array([math.cos(c.back_rake_rad) for c in cutters])
        self.height = np.array([c.profile_height_m for c in cutters])
        self.pred_angle, self.pred_height = predecessor_angles(config)
        blade_angles = sorted({round(c.blade_angle_rad, 9) for c in cutters})
        self.blade_count = len(blade_angles)
        blade_of = [blade_angles.index(round(c.blade_angle_rad, 9)) for c in cutters]
        # Per-blade depth of cut = mean over the blade's cutters (a matrix, built once).
        self._blade_mean = np.zeros((self.blade_count, len(cutters)))
        for i, b in enumerate(blade_of):
            self._blade_mean[b, i] = 1.0
        self._blade_mean /= self._blade_mean.sum(axis=1, keepdims=True)
        a = config.radius_m
        self.wear_flat_force_n = config.contact_strength_pa * a * config.wear_flat_length_m
        self.wear_flat_arm_m = config.friction_coefficient * config.gamma * a / 2.0
        span = max(float(self.pred_angle.max()), 2.0 * math.pi) * config.history_revolutions
        lead = float(self.pred_angle.min())
        self.history = DelayHistory(span, 2.0 * math.pi / 2048.0, lead)
        self._span_rad = span
        self.depth_m = np.zeros(len(cutters))
        self.delay_steps = np.zeros(len(cutters))
        self._out = np.zeros(8)
        # Cutter exposure: the depth at which the first cutter is buried (face height × cos θ);
        # deeper, the bit body meets the rock.
        self.exposure_m = float(np.min(2.0 * self.half_diameter * self.cos_rake))
        cfg = config
        self._params = np.array(
            [
                cfg.intrinsic_specific_energy_pa,
                cfg.zeta,
                self.wear_flat_force_n,
                self.wear_flat_arm_m,
                cfg.contact_depth_m,
                TORQUE_REGULARISATION_RAD_S,
                0.0,
                0.0,
                self.exposure_m,
                BODY_STIFFNESS_N_M,
            ]
        )
        self._c4 = 0.0
        self.clock = np.zeros(1, dtype=np.int64)
        """The bit's step counter (steps committed), shared with the compiled loop."""
        self._vec = np.zeros(BV_SIZE)

    @property
    def _step(self) -> int:
        return int(self.clock[0])

    def kernel_params(self) -> FloatArray:
        """Scalar parameters of :func:`_pdc_forces` for the compiled step (updated in place)."""
        p = self._params
        p[7] = float(self._step + 1)
        return p

    def kernel_out(self) -> FloatArray:
        """The output buffer the compiled step writes (W, T, tangent, on_bottom, d_max)."""
        return self._out

    def set_c4(self, c4: float) -> None:
        """∂q̇/∂q of the integrator, for the tangent's velocity terms."""
        self._c4 = c4
        self._params[6] = c4

    def initial_state(self, hole_depth_m: float, kin: BitKinematics, step: int) -> BitState:
        """A flat-bottomed hole at ``hole_depth_m``; history filled with it."""
        self.history.reset_flat(kin.angle_rad, hole_depth_m, step, self._span_rad)
        self.clock[0] = step
        return BitState(hole_depth_m=hole_depth_m, rop_m_s=0.0, max_angle_rad=kin.angle_rad)

    def evaluate(
        self, state: BitState, kin: BitKinematics, tangent: FloatArray
    ) -> tuple[float, float]:
        """Fast path inside the Newton loop: (WOB, TOB) and the tangent."""
        out = self._compute(state, kin)
        tangent[0, 0], tangent[0, 1], tangent[1, 0], tangent[1, 1] = out[2], out[3], out[4], out[5]
        return float(out[0]), float(out[1])

    def forces(self, state: BitState, kin: BitKinematics) -> BitForces:
        """Cutting and wear-flat forces at a trial motion (history untouched)."""
        out = self._compute(state, kin)
        per_blade = self._blade_mean @ self.depth_m
        return BitForces(
            float(out[0]), float(out[1]), float(per_blade.sum()), tuple(per_blade.tolist()),
            out[6] > 0.0,
        )  # fmt: skip

    def last_forces(self) -> BitForces:
        """:class:`BitForces` of the last evaluation (by :meth:`forces`, :meth:`evaluate` or the
        compiled step), without evaluating again."""
        out = self._out
        per_blade = self._blade_mean @ self.depth_m
        return BitForces(
            float(out[0]), float(out[1]), float(per_blade.sum()), tuple(per_blade.tolist()),
            out[6] > 0.0,
        )  # fmt: skip

    def _compute(self, state: BitState, kin: BitKinematics) -> FloatArray:
        h = self.history
        out = self._out
        _pdc_forces(
            h.angle, h.surface, h.step, h.head, h.count,
            self.radius, self.half_diameter, self.cos_rake, self.height,
            self.pred_angle, self.pred_height,
            kin.md_m, kin.angle_rad, state.max_angle_rad, kin.angular_velocity_rad_s,
            self.config.intrinsic_specific_energy_pa, self.config.zeta,
            self.wear_flat_force_n, self.wear_flat_arm_m, self.config.contact_depth_m,
            TORQUE_REGULARISATION_RAD_S, self._c4, float(self._step + 1),
            self.exposure_m, BODY_STIFFNESS_N_M,
            self.depth_m, self.delay_steps, out,
        )  # fmt: skip
        return out

    def tangent(
        self, state: BitState, kin: BitKinematics, forces: BitForces, c4: float
    ) -> tuple[float, float, float, float]:
        """(∂W/∂u, ∂W/∂φ, ∂T/∂u, ∂T/∂φ) from the last :meth:`forces` call."""
        out = self._out
        return (float(out[2]), float(out[3]), float(out[4]), float(out[5]))

    def commit(
        self, state: BitState, kin: BitKinematics, forces: BitForces, dt_s: float
    ) -> BitState:
        """Push the accepted step into the history; ROP from one revolution of surface."""
        vec = self._vec
        state.to_array(vec)
        h = self.history
        pdc_commit(
            h.angle, h.surface, h.step, h.cursor, vec, self.clock, kin.angle_rad, kin.md_m,
            dt_s, h.resolution_rad, h.lead_rad,
        )  # fmt: skip
        return BitState.from_array(vec)

    def is_stuck(self, kin: BitKinematics, forces: BitForces) -> bool:
        """Stuck: on bottom and turning slower than about 1 rpm."""
        return forces.on_bottom and abs(kin.angular_velocity_rad_s) < STUCK_SPEED_RAD_S

    def delays_s(self) -> FloatArray:
        """Delay of each cutter's governing predecessor at the last evaluation (s)."""
        return self.delay_steps * self.dt_s
