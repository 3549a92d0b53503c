"""The ``quasi_static`` bit: a bit resting on a bottom it removes without delay.

A stiff contact spring–damper against the hole bottom, which the bit removes at the rate given
by the Detournay (2008) bit relations without any delay: W = W_c + W_f with the wear-flat
friction part W_f = min(W, σ a l) and cutting part W_c = ζ ε a d, so d = W_c / (ζ ε a) per
revolution and T = ε a² d / 2 + μ γ a W_f / 2.
"""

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
from .case import QuasiStaticBitConfig

__all__ = ["QuasiStaticBit"]


class QuasiStaticBit(EvaluateByForces):
    """Bit on a bottom that it removes by the delay-free Detournay relations.

    Args:
        config: bit parameters from the case.
    """

    def __init__(self, config: QuasiStaticBitConfig) -> None:
        self.radius_m = config.radius_m
        self.stiffness_n_m = config.contact_stiffness_n_m
        self.damping_n_s_m = config.contact_damping_n_s_m
        self.epsilon_pa = config.intrinsic_specific_energy_pa
        self.zeta = config.zeta
        self.sigma_pa = config.contact_strength_pa
        self.wear_flat_m = config.wear_flat_length_m
        self.mu = config.friction_coefficient
        self.gamma = config.gamma
        self.blade_count = config.blades
        self._c4 = 0.0

    def initial_state(self, hole_depth_m: float, kin: BitKinematics, step: int) -> BitState:
        """Flat bottom at ``hole_depth_m``."""
        return BitState(hole_depth_m=hole_depth_m, max_angle_rad=kin.angle_rad)

    def set_c4(self, c4: float) -> None:
        """Remember c4 for :meth:`evaluate`."""
        self._c4 = c4

    def forces(self, state: BitState, kin: BitKinematics) -> BitForces:
        """WOB from the bottom contact, TOB and depth of cut from the Detournay relations."""
        penetration = kin.md_m - state.hole_depth_m
        if penetration <= 0.0:
            return BitForces(0.0, 0.0, 0.0, (0.0,) * self.blade_count, False)
        wob = self.stiffness_n_m * penetration + self.damping_n_s_m * kin.axial_velocity_m_s
        wob = max(wob, 0.0)
        a = self.radius_m
        w_friction = min(wob, self.sigma_pa * a * self.wear_flat_m)
        w_cutting = wob - w_friction
        depth = w_cutting / (self.zeta * self.epsilon_pa * a)
        torque_static = (
            self.epsilon_pa * a * a * depth / 2.0 + self.mu * self.gamma * a * w_friction / 2.0
        )
        omega = kin.angular_velocity_rad_s
        torque = torque_static * omega / math.sqrt(omega * omega + TORQUE_REGULARISATION_RAD_S**2)
        per_blade = (depth / self.blade_count,) * self.blade_count
        return BitForces(wob, torque, depth, per_blade, wob > 0.0)

    def commit(
        self, state: BitState, kin: BitKinematics, forces: BitForces, dt_s: float
    ) -> BitState:
        """The hole bottom advances by d · Ω / 2π while the bit turns forward on bottom."""
        omega = max(kin.angular_velocity_rad_s, 0.0)
        rop = forces.depth_of_cut_m * omega / (2.0 * math.pi) if forces.on_bottom else 0.0
        return BitState(state.hole_depth_m + rop * dt_s, rop, state.max_angle_rad)

    def tangent(
        self, state: BitState, kin: BitKinematics, forces: BitForces, c4: float
    ) -> tuple[float, float, float, float]:
        """Exact derivatives of :meth:`forces` (the contact spring–damper and the torque law)."""
        if not forces.on_bottom:
            return (0.0, 0.0, 0.0, 0.0)
        dw_du = self.stiffness_n_m + c4 * self.damping_n_s_m
        a = self.radius_m
        if forces.wob_n > self.sigma_pa * a * self.wear_flat_m:
            dts_dw = a / (2.0 * self.zeta)
        else:
            dts_dw = self.mu * self.gamma * a / 2.0
        omega = kin.angular_velocity_rad_s
        reg2 = TORQUE_REGULARISATION_RAD_S**2
        root = math.sqrt(omega * omega + reg2)
        shape = omega / root
        slope = reg2 / root**3
        torque_static = forces.tob_n_m / shape if shape != 0.0 else 0.0
        return (dw_du, 0.0, dts_dw * dw_du * shape, torque_static * slope * c4)

    def is_stuck(self, kin: BitKinematics, forces: BitForces) -> bool:
        """Stuck: on bottom and turning slower than about 1 rpm."""
        return forces.on_bottom and abs(kin.angular_velocity_rad_s) < STUCK_SPEED_RAD_S
