"""The roller-cone bit on a lobed bottom (paper eqs. 9–10)."""

from __future__ import annotations

import math

from .bit_model import (
    STUCK_SPEED_RAD_S,
    TORQUE_REGULARISATION_RAD_S,
    BitForces,
    BitKinematics,
    BitState,
    EvaluateByForces,
)
from .case import RollerConeBitConfig

__all__ = ["RollerConeBit"]


class RollerConeBit(EvaluateByForces):
    """Roller-cone bit on a lobed bottom (paper eqs. 9–10, MODEL.md §6).

    The formation is a contact spring K_f (with a damper) against a bottom whose height
    varies with n_b lobes around the hole — the pattern the cones leave — so that, in
    contact, W = K_f p with p = u_b − (s + δ/2 · sin(n_b φ_b)) oscillates at n_b times the
    bit frequency as in eq. (9), and the bit can lose contact (bounce) when p < 0. Torque
    eq. (10): T = (1/3) r_h μ_f W, regularised in the bit speed. The mean bottom s advances
    at ROP = D · W · Ω / 2π (a linear drillability law; D in m per N per revolution).

    Args:
        config: roller-cone parameters.
    """

    def __init__(self, config: RollerConeBitConfig) -> None:
        self.config = config
        self.blade_count = config.cones
        self._c4 = 0.0

    def initial_state(self, hole_depth_m: float, kin: BitKinematics, step: int) -> BitState:
        """Mean bottom at ``hole_depth_m`` plus the lobe half-amplitude (crests at the start MD)."""
        depth = hole_depth_m + 0.5 * self.config.lobe_amplitude_m
        return BitState(hole_depth_m=depth, max_angle_rad=kin.angle_rad)

    def set_c4(self, c4: float) -> None:
        """Remember c4 for :meth:`evaluate`."""
        self._c4 = c4

    def _bottom(self, state: BitState, angle_rad: float) -> tuple[float, float]:
        cfg = self.config
        half = 0.5 * cfg.lobe_amplitude_m
        n = cfg.cones
        return (
            state.hole_depth_m + half * math.sin(n * angle_rad),
            half * n * math.cos(n * angle_rad),
        )

    def forces(self, state: BitState, kin: BitKinematics) -> BitForces:
        """Formation spring on the lobed bottom and eq. (10) torque."""
        cfg = self.config
        bottom, _slope = self._bottom(state, kin.angle_rad)
        penetration = kin.md_m - bottom
        if penetration <= 0.0:
            return BitForces(0.0, 0.0, 0.0, (0.0,) * self.blade_count, False)
        wob = cfg.formation_stiffness_n_m * penetration
        wob += cfg.formation_damping_n_s_m * kin.axial_velocity_m_s
        wob = max(wob, 0.0)
        omega = kin.angular_velocity_rad_s
        shape = omega / math.sqrt(omega * omega + TORQUE_REGULARISATION_RAD_S**2)
        torque = cfg.radius_m * cfg.friction_coefficient * wob / 3.0 * shape
        per_rev = cfg.drillability_m_per_n_rev * wob
        return BitForces(wob, torque, per_rev, (penetration,) * self.blade_count, wob > 0.0)

    def tangent(
        self, state: BitState, kin: BitKinematics, forces: BitForces, c4: float
    ) -> tuple[float, float, float, float]:
        """Exact derivatives of :meth:`forces`."""
        if not forces.on_bottom:
            return (0.0, 0.0, 0.0, 0.0)
        cfg = self.config
        _bottom, slope = self._bottom(state, kin.angle_rad)
        dw_du = cfg.formation_stiffness_n_m + c4 * cfg.formation_damping_n_s_m
        dw_dphi = -cfg.formation_stiffness_n_m * slope
        omega = kin.angular_velocity_rad_s
        reg2 = TORQUE_REGULARISATION_RAD_S**2
        root = math.sqrt(omega * omega + reg2)
        shape = omega / root
        arm = cfg.radius_m * cfg.friction_coefficient / 3.0
        return (
            dw_du,
            dw_dphi,
            arm * shape * dw_du,
            arm * (shape * dw_dphi + forces.wob_n * reg2 / root**3 * c4),
        )

    def commit(
        self, state: BitState, kin: BitKinematics, forces: BitForces, dt_s: float
    ) -> BitState:
        """The mean bottom advances by the drillability law while the bit turns forward."""
        omega = max(kin.angular_velocity_rad_s, 0.0)
        rop = forces.depth_of_cut_m * omega / (2.0 * math.pi) if forces.on_bottom else 0.0
        return BitState(
            state.hole_depth_m + rop * dt_s, rop, max(state.max_angle_rad, kin.angle_rad)
        )

    def is_stuck(self, kin: BitKinematics, forces: BitForces) -> bool:
        """Stuck: on bottom and turning slower than about 1 rpm."""
        return forces.on_bottom and abs(kin.angular_velocity_rad_s) < STUCK_SPEED_RAD_S
