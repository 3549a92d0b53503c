"""Telemetry samples: what a vibration sub, the bit and the rig floor would report.

A :class:`TelemetrySample` is a frozen snapshot taken from the solver state after an accepted
step. It is the one thing the adapters (ROS node, bag writers, CLI summary) consume; they never
read the solver's arrays directly. SI units throughout, angles in rad, stamps in integer ns.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = [
    "BIT_FRAME_ID",
    "BitSample",
    "PointSample",
    "SurfaceSample",
    "TelemetrySample",
]


BIT_FRAME_ID = "borehole_bit"
"""Frame id of the borehole frame at the bit (x downhole tangent, y high side, z = x × y)."""


@dataclass(frozen=True, slots=True)
class PointSample:
    """Telemetry at one point of the string, in that point's borehole frame.

    Borehole frame: x = unit tangent (downhole), y = high side, z = x × y.

    Attributes:
        name: telemetry point name from the case (e.g. ``md1000``).
        frame_id: ROS frame id of the point's borehole frame (``borehole_<name>``).
        md_m: reference measured depth of the point (m).
        acceleration_m_s2: kinematic acceleration (axial x, lateral y, lateral z) (m/s²);
            gravity is not included (see docs: it is the vibration, not the specific force).
            Anti-aliased: the mean over the solver steps since the previous sample.
        angular_velocity_rad_s: (twist rate about x, bending rate about y, about z) (rad/s),
            the mean since the previous sample.
        lateral_displacement_m: (y, z) offset of the pipe centre from the hole axis (m), the
            mean since the previous sample.
        axial_displacement_m: displacement along the hole axis from the reference (m).
        contact_force_n: wall normal force at this node (N), 0 when not touching.
        loads: the string's section loads at the point (:mod:`.string_loads`): tension (N,
            positive in tension), shear y, z (N), torque (N·m, positive in the drilling
            sense), bending moments about y, z (N·m).
        burst: the last closed vibration burst (:data:`.vibration_sub.BURST_FIELDS`: RMS
            axial and lateral acceleration, peak lateral (m/s²), shock counts); empty
            before the first.
    """

    name: str
    frame_id: str
    md_m: float
    acceleration_m_s2: tuple[float, float, float]
    angular_velocity_rad_s: tuple[float, float, float]
    lateral_displacement_m: tuple[float, float]
    axial_displacement_m: float
    contact_force_n: float
    loads: tuple[float, float, float, float, float, float]
    burst: tuple[float, ...] = ()


@dataclass(frozen=True, slots=True)
class BitSample:
    """Telemetry at the bit.

    Attributes:
        axial_velocity_m_s: bit velocity along the hole axis, downhole positive (m/s).
        angular_velocity_rad_s: bit rotation rate, drilling direction positive (rad/s).
        depth_of_cut_m: total depth of cut per revolution-equivalent reported by the bit model (m).
        depth_of_cut_per_blade_m: depth of cut of each blade / cutter (m); empty if none.
        wob_n: downhole weight on bit, compressive positive (N).
        tob_n_m: torque on bit resisting rotation, positive (N·m).
        on_bottom: whether the bit is in contact with the rock.
        stuck: whether the bit is in the stick phase (angular velocity held near zero).
        rop_m_s: rate of penetration of the rock surface (m/s).
        bit_depth_m: current measured depth of the bit (m).
        hole_depth_m: current measured depth of the hole bottom (m).
        string_length_m: the string's length, top to bit (m): a stand longer after each
            connection.
        sensor: the bit's own vibration-sub channels, as a point named ``bit`` in the frame
            ``borehole_bit``: its anti-aliased acceleration, rotation rates and lateral
            offset in its hole (the bit free within its gauge clearance), the gauge pads'
            wall force, the section loads above it and its bursts; None where a sample
            carries none.
    """

    axial_velocity_m_s: float
    angular_velocity_rad_s: float
    depth_of_cut_m: float
    depth_of_cut_per_blade_m: tuple[float, ...]
    wob_n: float
    tob_n_m: float
    on_bottom: bool
    stuck: bool
    rop_m_s: float
    bit_depth_m: float
    hole_depth_m: float
    string_length_m: float = math.nan
    sensor: PointSample | None = None


@dataclass(frozen=True, slots=True)
class SurfaceSample:
    """Telemetry at the rig floor.

    Attributes:
        top_drive_speed_rad_s: top-drive (surface string) rotation rate (rad/s).
        top_drive_torque_n_m: motor torque delivered to the string (N·m).
        hook_load_n: tension carried by the hook (N), upward positive.
        surface_wob_n: off-bottom hook load minus current hook load (N).
        block_position_m: travelling-block position, downward positive from its start (m).
        block_velocity_m_s: travelling-block velocity, downward positive (m/s).
        rpm_setpoint: the speed setpoint currently applied after the ramp (rev/min).
        wob_setpoint_n: the weight-on-bit setpoint currently applied after the ramp (N).
    """

    top_drive_speed_rad_s: float
    top_drive_torque_n_m: float
    hook_load_n: float
    surface_wob_n: float
    block_position_m: float
    block_velocity_m_s: float
    rpm_setpoint: float
    wob_setpoint_n: float


@dataclass(frozen=True, slots=True)
class TelemetrySample:
    """One snapshot of everything the rig reports.

    Attributes:
        step: solver step count since the start of the run.
        time_ns: simulation time (integer ns) = step × dt_ns.
        points: one :class:`PointSample` per telemetry point, in case order.
        bit: the bit sample.
        surface: the rig-floor sample.
        max_contact_force_n: largest wall normal force along the whole string (N).
        contact_count: number of nodes touching the wall.
        newton_iterations: iterations used by the last step.
        converged: whether the last step met the convergence test within its iterations.
        burst_index: vibration-sub bursts closed since the run's start (0: none yet); each
            point's ``burst`` is the last one's (:mod:`.vibration_sub`).
        burst_end_ns: simulation time at which that burst closed (ns).
    """

    step: int
    time_ns: int
    points: tuple[PointSample, ...]
    bit: BitSample
    surface: SurfaceSample
    max_contact_force_n: float
    contact_count: int
    newton_iterations: int
    converged: bool
    burst_index: int = 0
    burst_end_ns: int = 0
