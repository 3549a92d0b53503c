"""The bit end of the string: the boundary between the FE string and a bit–rock model.

The interface is the one the paper uses for its coupling (§1, §3): the string's terminal node
drives the bit model with its axial position and rotation (and rates), the bit model returns
the weight and torque on bit as boundary forces, with its history advanced only when a step is
accepted. Models here:

* ``off_bottom`` — the bit end is free (no rock).
* ``quasi_static`` — a simple documented reaction for a bit resting on bottom: a stiff
  contact spring–damper against the hole bottom, which the bit removes at the rate given by the
  Detournay (2008) bit relations without any delay: W = W_c + W_f with the wear-flat friction
  part W_f = min(W, σ a l) and cutting part W_c = ζ ε a d, so d = W_c / (ζ ε a) per
  revolution and T = ε a² d / 2 + μ γ a W_f / 2. The bit–rock issue replaces this with the
  state-dependent-delay PDC and the roller-cone models.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from .case import BitConfig, PdcBitConfig, QuasiStaticBitConfig, RollerConeBitConfig

__all__ = [
    "BV_HOLE_DEPTH",
    "BV_MAX_ANGLE",
    "BV_ROP",
    "BV_SIZE",
    "BitForces",
    "BitKinematics",
    "BitModel",
    "BitState",
    "OffBottomBit",
    "QuasiStaticBit",
    "RollerConeBit",
    "make_bit",
]

FloatArray = NDArray[np.float64]
STUCK_SPEED_RAD_S = 0.1
"""Bit speed below which the bit counts as stuck (≈ 1 rpm)."""
TORQUE_REGULARISATION_RAD_S = 0.05
"""Bit torque is T · tanh-like(ω / ω_r) so the static torque is reached within ±0.05 rad/s."""


@dataclass(frozen=True, slots=True)
class BitKinematics:
    """The terminal node's motion, in the bit's borehole frame.

    Attributes:
        md_m: current bit MD = reference MD + axial displacement (m).
        axial_velocity_m_s: downhole positive (m/s).
        angle_rad: twist angle of the bit (rad), unbounded.
        angular_velocity_rad_s: rotation rate (rad/s).
    """

    md_m: float
    axial_velocity_m_s: float
    angle_rad: float
    angular_velocity_rad_s: float


@dataclass(frozen=True, slots=True)
class BitForces:
    """What the rock does to the bit.

    Attributes:
        wob_n: weight on bit, compressive positive (N) — acts uphole on the string.
        tob_n_m: torque on bit, resisting drilling rotation positive (N·m).
        depth_of_cut_m: depth of cut per revolution (m).
        depth_of_cut_per_blade_m: per-blade depth of cut (m).
        on_bottom: whether the bit touches the rock.
    """

    wob_n: float
    tob_n_m: float
    depth_of_cut_m: float
    depth_of_cut_per_blade_m: tuple[float, ...]
    on_bottom: bool


@dataclass(frozen=True, slots=True)
class BitState:
    """Bit-model state carried between steps.

    Attributes:
        hole_depth_m: MD of the hole bottom (m).
        rop_m_s: rate at which the hole bottom advanced in the last step (m/s).
        max_angle_rad: running maximum of the bit angle (rad): cutters do not cut backwards.
    """

    hole_depth_m: float
    rop_m_s: float = 0.0
    max_angle_rad: float = 0.0

    @classmethod
    def from_array(cls, values: FloatArray) -> BitState:
        """View of a ``BV_*`` array."""
        return cls(float(values[BV_HOLE_DEPTH]), float(values[BV_ROP]), float(values[BV_MAX_ANGLE]))

    def to_array(self, out: FloatArray) -> None:
        """Write into a ``BV_*`` array."""
        out[BV_HOLE_DEPTH] = self.hole_depth_m
        out[BV_ROP] = self.rop_m_s
        out[BV_MAX_ANGLE] = self.max_angle_rad


BV_HOLE_DEPTH = 0
"""Slot of :class:`BitState`'s array form: hole depth (m)."""
BV_ROP = 1
"""Slot: rate of penetration (m/s)."""
BV_MAX_ANGLE = 2
"""Slot: running maximum of the bit angle (rad)."""
BV_SIZE = 3


class BitModel(Protocol):
    """What the string needs from a bit model."""

    blade_count: int

    def initial_state(self, hole_depth_m: float, kin: BitKinematics, step: int) -> BitState:
        """State for a flat-bottomed hole at ``hole_depth_m`` (resets any history)."""
        ...

    def set_c4(self, c4: float) -> None:
        """Tell the model ∂q̇/∂q of the integrator (for velocity terms of its tangent)."""
        ...

    def evaluate(
        self, state: BitState, kin: BitKinematics, tangent: FloatArray
    ) -> tuple[float, float]:
        """Fast path inside the Newton loop: (WOB, TOB) and the 2×2 tangent into ``tangent``."""
        ...

    def forces(self, state: BitState, kin: BitKinematics) -> BitForces:
        """Forces for a trial motion (called at every Newton iteration; must not mutate)."""
        ...

    def commit(
        self, state: BitState, kin: BitKinematics, forces: BitForces, dt_s: float
    ) -> BitState:
        """Advance the bit's history with an accepted step."""
        ...

    def is_stuck(self, kin: BitKinematics, forces: BitForces) -> bool:
        """Whether the bit is in its stick phase."""
        ...

    def tangent(
        self, state: BitState, kin: BitKinematics, forces: BitForces, c4: float
    ) -> tuple[float, float, float, float]:
        """∂(WOB, TOB)/∂(u_b, φ_b) at a trial motion, velocity terms scaled by c4 = ∂q̇/∂q.

        Returns:
            (∂W/∂u, ∂W/∂φ, ∂T/∂u, ∂T/∂φ) in N/m, N/rad, N·m/m, N·m/rad.
        """
        ...


class _EvaluateByForces:
    """``evaluate`` for the bit models written in Python: their forces, then their tangent."""

    _c4 = 0.0

    def forces(self, state: BitState, kin: BitKinematics) -> BitForces:
        raise NotImplementedError

    def tangent(
        self, state: BitState, kin: BitKinematics, forces: BitForces, c4: float
    ) -> tuple[float, float, float, float]:
        raise NotImplementedError

    def evaluate(
        self, state: BitState, kin: BitKinematics, tangent: FloatArray
    ) -> tuple[float, float]:
        """(WOB, TOB) and the tangent, via :meth:`forces` and :meth:`tangent`."""
        forces = self.forces(state, kin)
        t = self.tangent(state, kin, forces, self._c4)
        tangent[0, 0], tangent[0, 1], tangent[1, 0], tangent[1, 1] = t
        return forces.wob_n, forces.tob_n_m


class OffBottomBit(_EvaluateByForces):
    """A free bit end: no rock, no forces."""

    blade_count = 0
    _c4 = 0.0

    def initial_state(self, hole_depth_m: float, kin: BitKinematics, step: int) -> BitState:
        """No rock: the hole depth is only reported."""
        return BitState(hole_depth_m=hole_depth_m, max_angle_rad=kin.angle_rad)

    def set_c4(self, c4: float) -> None:
        """Nothing to scale."""
        self._c4 = c4

    def forces(self, state: BitState, kin: BitKinematics) -> BitForces:
        """No forces."""
        return BitForces(0.0, 0.0, 0.0, (), False)

    def commit(
        self, state: BitState, kin: BitKinematics, forces: BitForces, dt_s: float
    ) -> BitState:
        """Nothing to remember."""
        return state

    def is_stuck(self, kin: BitKinematics, forces: BitForces) -> bool:
        """A free bit is never stuck by rock."""
        return False

    def tangent(
        self, state: BitState, kin: BitKinematics, forces: BitForces, c4: float
    ) -> tuple[float, float, float, float]:
        """No forces, no tangent."""
        return (0.0, 0.0, 0.0, 0.0)


class QuasiStaticBit(_EvaluateByForces):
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


class RollerConeBit(_EvaluateByForces):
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


def make_bit(config: BitConfig, dt_s: float) -> BitModel:
    """Build the bit model a case asks for.

    Args:
        config: the case's bit section.
        dt_s: solver step (s).
    """
    if isinstance(config, PdcBitConfig):
        from .pdc_bit import PdcBit  # local: pdc_bit imports this module

        return PdcBit(config, dt_s)
    if isinstance(config, RollerConeBitConfig):
        return RollerConeBit(config)
    if isinstance(config, QuasiStaticBitConfig):
        return QuasiStaticBit(config)
    return OffBottomBit()
