"""Hook, travelling block and autodriller (MODEL.md §5).

The string's top hangs from the hook through a stiff spring–damper (drilling line and derrick).
The start-up is the driller's routine: hold the block while the string comes up to speed off
bottom, "zero" the WOB there (the filtered hook load, rotating, block stationary, becomes the
off-bottom reference — ``ZEROING``), lower at the tagging speed until the bit takes weight
(``TAGGING``), then drill with a PI law on the surface WOB = off-bottom hook load − hook load,
whose reference ramps to the WOB setpoint (``DRILLING``). Surface WOB is what the rig can
measure; downhole WOB differs from it by the friction along the string, which is why both
are reported.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from enum import Enum

from .case import HoistConfig

__all__ = ["Hoist", "HoistPhase", "HoistState"]


class HoistPhase(Enum):
    """What the autodriller is doing."""

    HOLD = "hold"
    ZEROING = "zeroing"
    TAGGING = "tagging"
    DRILLING = "drilling"


@dataclass(frozen=True, slots=True)
class HoistState:
    """Block and controller state.

    Attributes:
        phase: autodriller phase.
        block_position_m: block position, downward positive from the start (m).
        block_velocity_m_s: commanded block velocity for the coming step (m/s).
        integral_m_s: integral part of the block-velocity command (m/s).
        wob_reference_n: ramped surface-WOB reference (N).
        off_bottom_hook_load_n: reference hook load off bottom (N), "zeroed" while tagging.
        filtered_hook_load_n: low-pass filtered hook load while tagging (N).
    """

    phase: HoistPhase
    block_position_m: float
    block_velocity_m_s: float
    integral_m_s: float
    wob_reference_n: float
    off_bottom_hook_load_n: float
    filtered_hook_load_n: float

    def surface_wob_n(self, hook_load_n: float) -> float:
        """Surface WOB = off-bottom hook load − hook load (N)."""
        return self.off_bottom_hook_load_n - hook_load_n


class Hoist:
    """Hook spring and autodriller.

    Args:
        config: hoist parameters from the case.
    """

    def __init__(self, config: HoistConfig) -> None:
        self.stiffness_n_m = config.hook_stiffness_n_m
        self.damping_n_s_m = config.hook_damping_n_s_m
        self.kp_m_s_per_n = config.kp_m_s_per_n
        self.ki_1_s_per_n = config.ki_1_s_per_n
        self.wob_ramp_n_s = config.wob_ramp_n_per_s
        self.tag_speed_m_s = config.tag_speed_m_s
        self.max_speed_m_s = config.max_block_speed_m_s
        self.filter_time_s = 0.2
        self.zeroing_time_s = 1.0

    def hook_load(self, state: HoistState, top_u_m: float, top_udot_m_s: float) -> float:
        """Hook load (N): tension of the hook spring–damper, upward on the string."""
        return self.stiffness_n_m * (top_u_m - state.block_position_m) + self.damping_n_s_m * (
            top_udot_m_s - state.block_velocity_m_s
        )

    def hook_force_constant(self, state: HoistState, dt_s: float) -> float:
        """Block-side part of the hook force on the top axial DOF at the end of the step (N)."""
        end = state.block_position_m + state.block_velocity_m_s * dt_s
        return self.stiffness_n_m * end + self.damping_n_s_m * state.block_velocity_m_s

    def command(
        self,
        state: HoistState,
        wob_setpoint_n: float,
        hook_load_n: float,
        bit_on_bottom: bool,
        dt_s: float,
        rotation_settled_s: float = 0.0,
    ) -> HoistState:
        """Choose the block velocity for the coming step.

        While tagging, the hook load is low-pass filtered; when the bit touches bottom that
        value becomes the off-bottom reference (the driller "zeroes" WOB rotating off bottom,
        moving at the tagging speed) and the PI law on surface WOB takes over.

        Args:
            state: current state.
            wob_setpoint_n: WOB setpoint (N).
            hook_load_n: hook load of the last accepted step (N).
            bit_on_bottom: whether the bit touched the rock in the last step.
            dt_s: step (s).
            rotation_settled_s: how long the top drive has been at its speed setpoint (s).
        """
        if state.phase is HoistPhase.HOLD:
            return replace(state, block_velocity_m_s=0.0)
        if state.phase is HoistPhase.ZEROING:
            weight = min(1.0, dt_s / self.filter_time_s)
            filtered = state.filtered_hook_load_n + weight * (
                hook_load_n - state.filtered_hook_load_n
            )
            phase = HoistPhase.ZEROING
            if rotation_settled_s >= self.zeroing_time_s:
                phase = HoistPhase.TAGGING
            return HoistState(
                phase,
                state.block_position_m,
                0.0,
                state.integral_m_s,
                state.wob_reference_n,
                filtered,
                filtered,
            )
        if state.phase is HoistPhase.TAGGING:
            if bit_on_bottom:
                return replace(
                    state,
                    phase=HoistPhase.DRILLING,
                    integral_m_s=0.0,
                    wob_reference_n=max(state.surface_wob_n(hook_load_n), 0.0),
                    block_velocity_m_s=0.0,
                )
            return HoistState(
                state.phase,
                state.block_position_m,
                self.tag_speed_m_s,
                state.integral_m_s,
                state.wob_reference_n,
                state.off_bottom_hook_load_n,
                state.filtered_hook_load_n,
            )
        surface_wob = state.surface_wob_n(hook_load_n)
        delta = wob_setpoint_n - state.wob_reference_n
        limit = self.wob_ramp_n_s * dt_s
        reference = state.wob_reference_n + max(-limit, min(limit, delta))
        error = reference - surface_wob
        integral = state.integral_m_s + self.ki_1_s_per_n * error * dt_s
        integral = max(-self.max_speed_m_s, min(self.max_speed_m_s, integral))
        velocity = integral + self.kp_m_s_per_n * error
        velocity = max(-self.max_speed_m_s, min(self.max_speed_m_s, velocity))
        return HoistState(
            state.phase,
            state.block_position_m,
            velocity,
            integral,
            reference,
            state.off_bottom_hook_load_n,
            state.filtered_hook_load_n,
        )

    def commit(self, state: HoistState, dt_s: float) -> HoistState:
        """Accept a step: the block has moved by its velocity × dt."""
        return HoistState(
            state.phase,
            state.block_position_m + state.block_velocity_m_s * dt_s,
            state.block_velocity_m_s,
            state.integral_m_s,
            state.wob_reference_n,
            state.off_bottom_hook_load_n,
            state.filtered_hook_load_n,
        )
