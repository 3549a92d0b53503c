"""The top drive: a PI speed controller driving the string's top through a rotor inertia.

The motor torque is ``T = Kp (Ω_ref − Ω) + Ki ∫(Ω_ref − Ω) dt``, saturated at the rated torque
with conditional integration (anti-windup). The reference follows the RPM setpoint through a
rate limit, as a real drive's ramp does. The proportional part acts on the unknown end-of-step
speed and is therefore implicit (it sits in the iteration matrix as a damper on the top twist
DOF); the integral part is committed once per accepted step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .case import TopDriveConfig

__all__ = ["TopDrive", "TopDriveState", "rpm_to_rad_s"]


def rpm_to_rad_s(rpm: float) -> float:
    """Convert rev/min to rad/s."""
    return rpm * 2.0 * math.pi / 60.0


@dataclass(frozen=True, slots=True)
class TopDriveState:
    """Controller state.

    Attributes:
        reference_rad_s: ramped speed reference Ω_ref (rad/s).
        integral_rad: ∫ (Ω_ref − Ω) dt (rad).
        torque_n_m: motor torque of the last accepted step (N·m).
    """

    reference_rad_s: float = 0.0
    integral_rad: float = 0.0
    torque_n_m: float = 0.0


class TopDrive:
    """PI speed-controlled top drive.

    Args:
        config: top-drive parameters from the case.
    """

    def __init__(self, config: TopDriveConfig) -> None:
        self.inertia_kg_m2 = config.inertia_kg_m2
        self.kp_n_m_s = config.kp_n_m_s_rad
        self.ki_n_m = config.ki_n_m_rad
        self.ramp_rad_s2 = rpm_to_rad_s(config.ramp_rpm_per_s)
        self.max_torque_n_m = config.max_torque_n_m

    def ramp(self, state: TopDriveState, setpoint_rad_s: float, dt_s: float) -> TopDriveState:
        """Move the reference toward the setpoint by at most one ramp increment."""
        delta = setpoint_rad_s - state.reference_rad_s
        limit = self.ramp_rad_s2 * dt_s
        delta = max(-limit, min(limit, delta))
        if delta == 0.0:
            return state
        return TopDriveState(state.reference_rad_s + delta, state.integral_rad, state.torque_n_m)

    def unsaturated_torque(self, state: TopDriveState, speed_rad_s: float) -> float:
        """PI torque before saturation (N·m)."""
        return (
            self.kp_n_m_s * (state.reference_rad_s - speed_rad_s) + self.ki_n_m * state.integral_rad
        )

    def torque(self, state: TopDriveState, speed_rad_s: float) -> float:
        """Delivered torque after saturation (N·m)."""
        t = self.unsaturated_torque(state, speed_rad_s)
        return max(-self.max_torque_n_m, min(self.max_torque_n_m, t))

    def commit(self, state: TopDriveState, speed_rad_s: float, dt_s: float) -> TopDriveState:
        """Accept a step: integrate the speed error unless the drive is saturated."""
        torque = self.torque(state, speed_rad_s)
        error = state.reference_rad_s - speed_rad_s
        saturated = abs(self.unsaturated_torque(state, speed_rad_s)) > self.max_torque_n_m
        integral = state.integral_rad if saturated else state.integral_rad + error * dt_s
        return TopDriveState(state.reference_rad_s, integral, torque)
