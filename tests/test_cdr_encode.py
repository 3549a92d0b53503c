"""The direct CDR encoder writes exactly what rosbags' serializer writes.

Reference: ``TelemetryMessages.serialize(msgtype, build(sample))`` — rosbags' CDR serializer
with the Jazzy typestore, which the bag round-trip tests check against rosbags, mcap_ros2 and
rclpy readers. Frame ids of every length modulo 8 and 0–6 blades exercise every alignment.
"""

from __future__ import annotations

import pytest

from drill_sim_ros.bag.messages import TelemetryMessages
from drill_sim_ros.core.telemetry import BitSample, PointSample, SurfaceSample, TelemetrySample


def _sample(names: list[str], blades: int, time_ns: int) -> TelemetrySample:
    points = tuple(
        PointSample(
            name=n, frame_id=f"borehole_{n}", md_m=100.0 * k,
            acceleration_m_s2=(0.1 * k, -2.5, 3.25e-3), angular_velocity_rad_s=(6.28, 1e-3, -2e-3),
            lateral_displacement_m=(-0.021, 0.004), axial_displacement_m=0.43,
            contact_force_n=812.5, loads=(2.1e5, -31.5, 12.25, 6.3e3, -250.5, 1.41e3 + k),
        )
        for k, n in enumerate(names)
    )  # fmt: skip
    bit = BitSample(
        axial_velocity_m_s=0.012, angular_velocity_rad_s=7.1, depth_of_cut_m=0.017,
        depth_of_cut_per_blade_m=tuple(0.004 + 1e-4 * b for b in range(blades)), wob_n=39_800.0,
        tob_n_m=2_650.0, on_bottom=True, stuck=False, rop_m_s=0.0174, bit_depth_m=2175.9,
        hole_depth_m=2176.0,
        string_length_m=2175.0,
    )  # fmt: skip
    surface = SurfaceSample(
        top_drive_speed_rad_s=6.283, top_drive_torque_n_m=6_300.0, hook_load_n=255_000.0,
        surface_wob_n=41_000.0, block_position_m=0.31, block_velocity_m_s=0.017,
        rpm_setpoint=60.0, wob_setpoint_n=40_000.0,
    )  # fmt: skip
    return TelemetrySample(
        step=time_ns // 250_000, time_ns=time_ns, points=points, bit=bit, surface=surface,
        max_contact_force_n=6_000.0, contact_count=160, newton_iterations=2, converged=True,
    )  # fmt: skip


@pytest.mark.parametrize("blades", [0, 1, 4, 5, 6])
@pytest.mark.parametrize(
    "names", [["md1000"], ["a", "bb", "ccc", "dddd", "eeeee", "ffffff", "ggggggg", "hhhhhhhh"]]
)
def test_encode_equals_rosbags_serialization(names: list[str], blades: int) -> None:
    messages = TelemetryMessages(names, blades)
    for time_ns in (0, 1_234_567_890_123, 7 * 250_000):
        sample = _sample(names, blades, time_ns)
        encoded = messages.encode(sample)
        built = messages.build(sample)
        assert list(encoded) == list(built)
        for topic, (msgtype, message) in built.items():
            assert encoded[topic][0] == msgtype
            assert encoded[topic][1] == messages.serialize(msgtype, message), topic
